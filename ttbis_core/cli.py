"""Command line: ``python -m ttbis_core run | modes | params | sweep | figures``.

A thin layer over the Python functions. A user error prints one line to
stderr and exits with status 2; no traceback. Warnings print as one line each,
``warning: <Category>: message``, on stderr. Every subcommand reads its
``NAME=VALUE`` options with :func:`parse_assignments` and checks that its
``--out`` file can be written before it computes anything.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import warnings
from pathlib import Path

from .cases import CASES, describe, load_case, override_names, provenance, unknown_name_message
from .errors import ParameterError, TTBISError
from .sweep import add_parser as add_sweep_parser
from .sweep import parse_grid_spec, parse_value
from .sweep import run_cli as run_sweep_cli

PARAMS_HINT = "every name: python -m ttbis_core params --case NAME"
COLUMNS = ("name", "value", "unit", "range", "typical", "source", "doc")


def parse_assignments(items, option="--set", parse=parse_value):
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


def check_output(path, option="--out"):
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


def _scenario(args):
    """The case of ``args`` with its ``--set`` overrides, after checking ``--out``."""
    sets = parse_assignments(args.set)
    check_output(args.out)
    return load_case(args.case, sets), sets


def _run(args):
    from .simulate import simulate

    scenario, _ = _scenario(args)
    if args.peaks_only and args.out:
        raise TTBISError("--out writes the history, which --peaks-only does not keep")
    res = simulate(scenario, history=not args.peaks_only, max_seconds=args.max_seconds)
    if args.out:
        res.frame.to_csv(args.out, index_label="time")
    print(res.peaks().to_string(float_format=lambda v: f"{v:.6e}"))
    return 0


def _modes(args):
    from .modes import bridge_modes

    scenario, _ = _scenario(args)
    table = bridge_modes(scenario)
    if args.out:
        table.to_csv(args.out, index=False)
    print(table.to_string(index=False))
    return 0


def _cell(value, number=lambda v: f"{v:.6g}"):
    """A table cell: numbers by ``number``, booleans in TOML spelling, girders by name."""
    if isinstance(value, dict):
        return "; ".join(f"{key}: {_cell(v, number)}" for key, v in value.items())
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return number(value)
    return str(value)


def _print_table(rows, width=60):
    """Aligned columns; sources longer than ``width`` characters are cut (the CSV has them)."""
    cells = [[_cell(row[c]) for c in COLUMNS] for row in rows]
    source = COLUMNS.index("source")
    for line in cells:
        if len(line[source]) > width:
            line[source] = line[source][: width - 3] + "..."
    table = [list(COLUMNS), *cells]
    widths = [max(len(line[i]) for line in table) for i in range(len(COLUMNS) - 1)]
    for line in table:
        padded = [text.ljust(w) for text, w in zip(line, widths, strict=False)]
        print("  ".join([*padded, line[-1]]).rstrip())


def _write_table(rows, path):
    """The rows as CSV, values and sources in full."""
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows({**row, "value": _cell(row["value"], repr)} for row in rows)


def _params(args):
    scenario, sets = _scenario(args)
    rows = describe(scenario, provenance(args.case), overridden=sets)
    if args.out:
        _write_table(rows, args.out)
    _print_table(rows)
    return 0


def _sweep(args):
    """``sweep``: the checks of ``--set``, ``--grid``, ``--out`` and names first, then the sweep."""
    fixed = parse_assignments(args.fixed, "--set")
    grid = parse_assignments(args.grid, "--grid", parse_grid_spec)
    check_output(args.out)
    base = load_case(args.case, fixed)
    valid = set(override_names(base))
    unknown = [name for name in grid if name not in valid]
    if unknown:
        raise ParameterError(unknown_name_message(base, unknown[0]))
    return run_sweep_cli(args)


def _figures(args):
    from .figures import regenerate

    regenerate(out=args.out)
    return 0


def _case_options(parser, out_help):
    """``--case``, ``--set`` and ``--out``, shared by run, modes and params."""
    parser.add_argument(
        "--case", default="paper", help=f"one of {', '.join(CASES)}, or a .toml file"
    )
    parser.add_argument(
        "--set",
        action="append",
        metavar="NAME=VALUE",
        help=f"override a parameter (repeatable; {PARAMS_HINT})",
    )
    parser.add_argument("--out", help=out_help)


def _run_options(parser):
    """``--peaks-only`` and ``--max-seconds`` of ``run`` (see :mod:`ttbis_core.limits`)."""
    parser.add_argument(
        "--peaks-only",
        action="store_true",
        help="keep the peaks only, no history (for long runs; --out is then refused)",
    )
    parser.add_argument(
        "--max-seconds",
        type=float,
        default=None,
        metavar="S",
        help="refuse a run estimated to take longer (default 600 s, or TTBIS_MAX_SECONDS)",
    )


def build_parser():
    """The argument parser of ``python -m ttbis_core``."""
    p = argparse.ArgumentParser(prog="python -m ttbis_core", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    for name, func, help_, out_help in (
        ("run", _run, "simulate one passage, print the peaks, write the history as CSV", None),
        ("modes", _modes, "bridge frequencies and critical speeds (paper's Table 5)", None),
        (
            "params",
            _params,
            "list every parameter of a case: value, unit, range, typical range, source, doc",
            "CSV file to write the table to",
        ),
    ):
        epilog = None if name == "params" else PARAMS_HINT
        sp = sub.add_parser(name, help=help_, description=help_, epilog=epilog)
        _case_options(sp, out_help or "CSV file to write")
        sp.set_defaults(func=func)
        if name == "run":
            _run_options(sp)
    sp = sub.add_parser("figures", help="run every notebook headless and rewrite figures/")
    sp.add_argument("--out", default="figures", help="folder to write to (default: ./figures)")
    sp.set_defaults(func=_figures)
    add_sweep_parser(sub).set_defaults(func=_sweep)
    return p


def _warning_text(warning):
    """``<Category>: message`` of a recorded warning, on one line."""
    return f"{warning.category.__name__}: {' '.join(str(warning.message).split())}"


def _dispatch(args):
    """Run the subcommand; returns the exit status and the error line (None on success)."""
    try:
        return args.func(args), None
    except BrokenPipeError:  # e.g. piped into head: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0, None
    except TTBISError as exc:
        return 2, f"error: {exc}"
    except OSError as exc:
        return 1, f"error: {exc}"
    except KeyboardInterrupt:
        return 130, "interrupted"


def main(argv=None):
    """Entry point; returns the exit status.

    Warnings are printed after the command, one line each (``warning: <Category>:
    message``); after a user error only the error line is printed, the warnings that came
    before it appended to it.
    """
    args = build_parser().parse_args(argv)
    with warnings.catch_warnings(record=True) as caught:
        status, error = _dispatch(args)
    texts = list(dict.fromkeys(_warning_text(w) for w in caught))
    if error is None:
        for text in texts:
            print(f"warning: {text}", file=sys.stderr)
    else:
        after = f" (after warning: {'; '.join(texts)})" if texts else ""
        print(f"{error}{after}", file=sys.stderr)
    return status
