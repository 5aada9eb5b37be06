"""Command line: ``python -m ttbis_core run | modes | params | sweep | figures | ...``.

The subcommands: ``run``, ``modes``, ``params``, ``sweep``, ``figures``, ``assess``,
``trains``, ``profile``, ``indices``.

A thin layer over the Python functions, and the one place where arguments are parsed.
Every subcommand reads its ``NAME=VALUE`` options (``--set``, and ``--grid`` of ``sweep``)
with :func:`parse_assignments`, and checks that its ``--out`` file can be written and that
the parameters it names exist before it computes anything; an unknown name gets the same
short "did you mean" in every subcommand. Warnings print after the command as one line
each, ``warning: <Category>: message``, on stderr; after an error they are appended to
its line.

Exit status
-----------
0
    success; also a sweep in which some runs failed (a warning says how many, the table's
    status column says why)
1
    a failure that is not the input's: the operating system refused (a full disk, a
    file that vanished, ...) or every run of a sweep failed; one line on stderr (a bug
    also ends with 1, with its traceback)
2
    a user error: a bad option, case, name or value, an unwritable --out; one line on
    stderr, no traceback
130
    interrupted (Ctrl-C); a sweep's finished runs are kept in its --out store

The policy is the same for every subcommand and applied in one place, :func:`execute`.
"""

from __future__ import annotations

import argparse
import csv
import os
import re
import sys
import textwrap
import warnings
from importlib import import_module

from . import assess_cli, convergence_cli, deck_acceleration_cli, indices_cli, profile_cli
from .cases import CASES, describe, load_case, provenance
from .commands import (
    EXIT_FAILURE,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    CommandFailed,
    add_case_options,
    check_output,
    parse_assignments,
    sweep_map,
)
from .errors import TTBISError
from .sweep import check_names, parse_grid_spec

__all__ = [
    "EXIT_FAILURE",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "EXIT_USAGE",
    "CommandFailed",
    "build_parser",
    "check_output",
    "execute",
    "main",
    "parse_assignments",
]

PARAMS_HINT = "every name: python -m ttbis_core params --case NAME"
COLUMNS = ("name", "value", "unit", "range", "typical", "source", "doc")


def _scenario(args):
    """The case of ``args`` with its ``--set`` overrides, after checking ``--out``."""
    sets = parse_assignments(args.set)
    check_output(args.out)
    return load_case(args.case, sets), sets


def _run(args):
    """``run``: one passage; prints the peaks, writes the history."""
    from .simulate import simulate

    scenario, _ = _scenario(args)
    if args.peaks_only and args.out:
        raise TTBISError("--out writes the history, which --peaks-only does not keep")
    res = simulate(scenario, history=not args.peaks_only, max_seconds=args.max_seconds)
    if args.out:
        res.frame.to_csv(args.out, index_label="time")
    print(res.peaks().to_string(float_format=lambda v: f"{v:.6e}"))
    return EXIT_OK


def _modes(args):
    """``modes``: the bridge's frequencies and critical speeds."""
    from .modes import bridge_modes

    scenario, _ = _scenario(args)
    table = bridge_modes(scenario)
    if args.out:
        table.to_csv(args.out, index=False)
    print(table.to_string(index=False))
    return EXIT_OK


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
    """``params``: every parameter of a case."""
    scenario, sets = _scenario(args)
    rows = describe(scenario, provenance(args.case), overridden=sets)
    if args.out:
        _write_table(rows, args.out)
    _print_table(rows)
    return EXIT_OK


def _sweep(args):
    """``sweep``: ``--set``, ``--grid``, ``--out`` and the names checked first, then the runs."""
    fixed = parse_assignments(args.set, "--set")
    grid = parse_assignments(args.grid, "--grid", parse_grid_spec)
    both = sorted(set(grid) & set(fixed))
    if both:
        raise TTBISError(f"{', '.join(both)} given both in --set and --grid")
    check_output(args.out)
    base = load_case(args.case, fixed)
    check_names(base, grid)
    table = _run_sweep(args, base, grid)
    if args.out is None:
        table.to_csv(sys.stdout, index=False)
    _judge_runs(table)
    return EXIT_OK


def _run_sweep(args, base, grid):
    """The sweep's table; an interrupt says where the finished runs are."""
    run = import_module(".sweep", __package__).sweep  # at call time, so it can be replaced
    try:
        with sweep_map(args) as map_spec:
            return run(
                base,
                grid,
                map=map_spec,
                outputs=args.outputs,
                progress=not args.no_progress,
                store=args.out,
            )
    except KeyboardInterrupt:
        if args.out is None:
            raise
        raise KeyboardInterrupt("interrupted; finished runs are kept in the store") from None


def _judge_runs(table):
    """Fail when every run failed; warn when some did."""
    failed = table[table["status"] != "ok"]
    if len(table) and len(failed) == len(table):
        first = failed["status"].iloc[0].removeprefix("error: ")
        raise CommandFailed(f"every run failed; first: {first}")
    if len(failed):
        warnings.warn(
            f"{len(failed)} of {len(table)} runs failed (see the status column)", stacklevel=2
        )


def _figures(args):
    """``figures``: every notebook, headless."""
    from .figures import regenerate

    regenerate(out=args.out)
    return EXIT_OK


def _case_options(parser, out_help, case_help=None, set_help=None):
    """``--case``, ``--set`` and ``--out``, shared by run, modes, params and sweep."""
    add_case_options(
        parser,
        case_help=case_help or f"one of {', '.join(CASES)}, or a .toml file",
        set_help=set_help or f"override a parameter (repeatable; {PARAMS_HINT})",
    )
    parser.add_argument("--out", metavar="PATH", help=out_help)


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


def add_sweep_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``sweep`` subcommand to an argparse subparsers object.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers()``.

    Returns
    -------
    argparse.ArgumentParser
        The new subparser; its ``func`` runs the sweep (run it with :func:`execute`).
    """
    parser = subparsers.add_parser(
        "sweep",
        help="run one passage per grid point and tabulate the peaks",
        description="Run one passage per grid point and write the peaks as a CSV table. "
        "With --out the table is also a store: re-running the same command resumes.",
        epilog=PARAMS_HINT,
    )
    _case_options(
        parser,
        "CSV table and store (default: stdout)",
        case_help=f"one of {', '.join(CASES)}, or a .toml file (default paper)",
        set_help="fixed override applied to every run (repeatable)",
    )
    parser.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="NAME=SPEC",
        help="swept parameter; SPEC is start:stop:step (stop included) or a comma list "
        "(e.g. speed=2:150:1, with_track=true,false); repeat for a product grid",
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", help="local processes (default all)")
    where.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="Dask scheduler address, or 'local' for a local cluster on this machine",
    )
    parser.add_argument(
        "--outputs",
        action="append",
        metavar="PATTERN",
        help="output column or glob pattern, e.g. 'car0.*' (repeatable; default all)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=_sweep)
    return parser


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors follow the exit-status policy: one line, status 2."""

    def error(self, message):
        """Print ``error: <message>`` and exit with :data:`EXIT_USAGE`."""
        self.exit(EXIT_USAGE, f"error: {_one_line(message)} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m ttbis_core``.

    Returns
    -------
    argparse.ArgumentParser
        With one subparser per subcommand, each with its handler as ``func``.
    """
    p = _Parser(
        prog="python -m ttbis_core",
        description=__doc__.splitlines()[0],
        epilog=exit_status_help(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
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
    add_sweep_parser(sub)
    assess_cli.add_parser(sub)
    assess_cli.add_trains_parser(sub)
    profile_cli.add_parser(sub)
    indices_cli.add_parser(sub)
    deck_acceleration_cli.add_parser(sub)
    convergence_cli.add_parser(sub)
    return p


def exit_status_help() -> str:
    """The exit statuses of the module documentation, as plain text for ``--help``.

    Returns
    -------
    str
        One paragraph per status, e.g. ``"  2    a user error: ..."``.
    """
    section = __doc__.split("Exit status\n-----------\n", 1)[1]
    lines = ["exit status, the same for every subcommand:"]
    for code, text in re.findall(r"^(\d+)\n((?:    .*\n)+)", section, flags=re.M):
        lines.append(
            textwrap.fill(
                _one_line(text), width=79, initial_indent=f"  {code:<5}", subsequent_indent=" " * 7
            )
        )
    return "\n".join(lines)


def _one_line(text):
    """``text`` with every run of white space, line ends included, as one space."""
    return " ".join(str(text).split())


def _warning_text(warning):
    """``<Category>: message`` of a recorded warning, on one line."""
    return f"{warning.category.__name__}: {_one_line(warning.message)}"


def _dispatch(args):
    """Run the subcommand; returns the exit status and the error line (None on success)."""
    try:
        return args.func(args), None
    except BrokenPipeError:  # e.g. piped into head: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK, None
    except TTBISError as exc:
        return EXIT_USAGE, f"error: {_one_line(exc)}"
    except (OSError, CommandFailed) as exc:
        return EXIT_FAILURE, f"error: {_one_line(exc)}"
    except KeyboardInterrupt as exc:
        return EXIT_INTERRUPTED, _one_line(exc) or "interrupted"


def execute(args: argparse.Namespace) -> int:
    """Run a parsed command under the exit-status policy of the module documentation.

    Warnings are printed after the command, one line each (``warning: <Category>:
    message``); after an error only the error line is printed, the warnings that came
    before it appended to it.

    Parameters
    ----------
    args : argparse.Namespace
        From :func:`build_parser` (or any parser with :func:`add_sweep_parser`): the
        subcommand's handler is ``args.func``.

    Returns
    -------
    int
        The exit status: 0, 1, 2 or 130.
    """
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


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m ttbis_core`` and the ``ttbis`` script.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default: the process's).

    Returns
    -------
    int
        The exit status (see :func:`execute`); a malformed command line exits with 2.
    """
    return execute(build_parser().parse_args(argv))
