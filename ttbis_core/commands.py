"""What every subcommand shares: exit statuses, ``NAME=VALUE`` options, ``--out`` checks.

:mod:`ttbis_core.cli` applies the exit-status policy; the subcommands defined in their own
modules (``assess_cli``, ``profile_cli``, ``indices_cli``, ``deck_acceleration_cli``,
``convergence_cli``) declare and read their options with these functions, so that every
subcommand parses and refuses its input the same way.
"""

from __future__ import annotations

import argparse
import contextlib
import os
from collections.abc import Callable
from pathlib import Path

from .errors import TTBISError
from .sweep import parse_value
from .sweep.executors import dask_map

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


def add_set_option(parser: argparse.ArgumentParser, help: str | None = None) -> None:
    """Add ``--set NAME=VALUE`` (repeatable; read it with :func:`parse_assignments`).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser.
    help : str, optional
        Its help text (default: override a parameter of the case).
    """
    parser.add_argument(
        "--set",
        action="append",
        metavar="NAME=VALUE",
        help=help or "override a parameter of the case (repeatable)",
    )


def add_case_options(
    parser: argparse.ArgumentParser,
    default: str = "paper",
    case_help: str | None = None,
    set_help: str | None = None,
) -> None:
    """Add ``--case`` and ``--set``: the case a subcommand runs and its overrides.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser.
    default : str
        The case when ``--case`` is not given.
    case_help, set_help : str, optional
        Help texts (defaults: a built-in case or a .toml file; :func:`add_set_option`'s).
    """
    parser.add_argument(
        "--case", default=default, help=case_help or "a built-in case or a .toml file"
    )
    add_set_option(parser, set_help)


class CommandFailed(Exception):
    """The command ran but did not succeed (exit status 1), e.g. every run of a sweep failed."""


def parse_assignments(
    items: list[str] | None, option: str = "--set", parse: Callable[[str], object] = parse_value
) -> dict:
    """Read ``NAME=VALUE`` options, refusing a name given twice.

    Parameters
    ----------
    items : list of str or None
        The option's texts, e.g. ``["speed=50", "with_track=false"]``.
    option : str
        The option's name, for messages.
    parse : callable
        Converts the text of a value (default :func:`ttbis_core.sweep.parse_value`).

    Returns
    -------
    dict
        ``{"speed": 50, "with_track": False}``, in the order given.

    Raises
    ------
    TTBISError
        For a text without ``=`` or without a name, a name given twice (naming both values)
        or a value ``parse`` refuses.
    """
    values, texts = {}, {}
    for item in items or []:
        name, sep, text = item.partition("=")
        name, text = name.strip(), text.strip()
        if not sep or not name:
            raise TTBISError(f"{option} {item!r}: expected NAME=VALUE")
        if name in texts:
            raise TTBISError(
                f"{option} {name} is given twice ({name}={texts[name]} and {name}={text}); "
                "give it once"
            )
        texts[name] = text
        try:
            values[name] = parse(text)
        except TTBISError as exc:
            raise TTBISError(f"{option} {name}: {exc}") from None
    return values


def check_output(path: str | os.PathLike | None, option: str = "--out") -> None:
    """Refuse an output path that cannot be written, before any computation.

    Parameters
    ----------
    path : str or os.PathLike or None
        The file to be written (nothing is checked for None).
    option : str
        The option's name, for the message.

    Raises
    ------
    TTBISError
        One line naming the path and why: a directory, a missing or non-directory parent,
        or no permission.
    """
    if path is None:
        return
    target = Path(path)
    folder = target.parent
    if target.is_dir():
        reason = "it is a directory"
    elif not folder.is_dir():
        reason = (
            f"directory {folder} does not exist"
            if not folder.exists()
            else f"{folder} is not a directory"
        )
    elif target.exists() and not os.access(target, os.W_OK):
        reason = "no permission to write it"
    elif not target.exists() and not os.access(folder, os.W_OK | os.X_OK):
        reason = f"no permission to create files in {folder}"
    else:
        return
    raise TTBISError(f"{option} {path}: cannot write: {reason}")


def sweep_map(args) -> contextlib.AbstractContextManager:
    """A context giving the ``map`` of the way of running a sweep that the options chose.

    Parameters
    ----------
    args : argparse.Namespace
        With ``dask`` (a scheduler address or None) and ``workers`` (a count or None).

    Returns
    -------
    context manager
        Gives Dask's ``map`` for ``--dask``, else the number of worker processes (None:
        all cores), as :func:`ttbis_core.sweep` takes them.

    Raises
    ------
    TTBISError
        For ``--workers`` below 1.
    """
    if args.dask is not None:
        return dask_map(args.dask)
    if args.workers is not None and args.workers < 1:
        raise TTBISError(f"--workers must be at least 1, got {args.workers}")
    return contextlib.nullcontext(args.workers)
