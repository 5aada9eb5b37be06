"""``python -m ttbis_core converge``: is a scenario converged at its step and mesh?

``converge --case discrete --set speed=60 --set duration=0.8`` runs the scenario at its
``dt``, at ``dt / 2`` and ``dt / 4`` and, on the discrete track, with four times the rail
elements (:func:`ttbis_core.convergence.check_convergence`), and prints the verdict, the
largest difference per kind of quantity and the channels off by more than the tolerance
(``--all`` for every channel); ``--out`` writes the whole table as CSV. The exit status is
0 when every channel is within the tolerance, 1 when some are not (the table says which).

:func:`add_parser` adds the subcommand to a parser's subparsers; :func:`run` runs it; the
exit statuses and the warnings' lines are the command line's (:mod:`ttbis_core.cli`).
"""

from __future__ import annotations

import argparse

import pandas as pd

from .cases import load_case
from .commands import EXIT_OK, CommandFailed, add_case_options, check_output, parse_assignments
from .convergence import TOLERANCE, check_convergence

_SHOWN = ["quantity", "peak", "step", "order", "mesh", "converged"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``converge`` subcommand.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``parser.add_subparsers()``.

    Returns
    -------
    argparse.ArgumentParser
        The subcommand's parser; its ``func`` default is :func:`run`.
    """
    help_ = "is a scenario converged? the same run at dt/2, dt/4 and a finer mesh, per channel"
    p = subparsers.add_parser("converge", help=help_, description=help_)
    add_case_options(p, default="discrete")
    p.add_argument(
        "--tolerance",
        type=float,
        default=TOLERANCE,
        help=f"of each channel's peak (default {TOLERANCE})",
    )
    p.add_argument("--all", action="store_true", help="print every channel, not only the failing")
    p.add_argument("--out", default=None, help="CSV file for the whole table")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``converge``: the check, its verdict and table; the file.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of :func:`add_parser`.

    Returns
    -------
    int
        0 when every channel is converged.

    Raises
    ------
    CommandFailed
        When some channel is not (exit status 1), after the table is printed and written.
    TTBISError
        For bad input, and ``OSError`` when the file cannot be written: the exit statuses
        2 and 1 of :func:`ttbis_core.cli.execute`, which also prints the run's warnings.
    """
    check_output(args.out)
    check = check_convergence(load_case(args.case, parse_assignments(args.set)), args.tolerance)
    if args.out:
        check.table.to_csv(args.out)
    for line in check.summary():
        print(line)
    table = check.table if args.all else check.table[~check.table["converged"]]
    if not table.empty:
        with pd.option_context("display.width", 200, "display.max_rows", None):
            print(table[_SHOWN].to_string(float_format=lambda v: f"{v:.4g}"))
    if not check.converged:
        failing = int((~check.table["converged"]).sum())
        raise CommandFailed(f"{failing} channel(s) not within {args.tolerance:.2%} of their peak")
    return EXIT_OK
