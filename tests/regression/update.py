"""Regenerate the stored values of the notebooks' regression tests from the current code.

Usage (from the repository root)::

    python tests/regression/update.py              # every notebook, 03 ... 07
    python tests/regression/update.py 04 06        # some notebooks
    python tests/regression/update.py --dry-run    # print the changes, write nothing

For every row it prints the stored value, the new value and the relative change, and marks
rows that are new, gone, changed beyond their ``rel_tol``, or that expect agreement with the
paper but no longer meet their ``paper_rel_tol``. The columns chosen by hand (``rel_tol``,
``agreement_expected``, ``paper_rel_tol``, ``why``) are kept for the rows that exist; new
rows get a default ``rel_tol``, ``agreement_expected = false`` and the ``why`` of the
notebook's table. See the docstring of ``tests/test_regression_studies.py``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import test_regression_studies as reg  # noqa: E402  (the tests' own study code)


def merge(number, stored, new):
    """The rows to store: the new values, with the hand-chosen columns of the stored rows.

    Parameters
    ----------
    number : str
        The notebook, ``"03"`` ... ``"07"``.
    stored : list of dict
        The rows read from the CSV (:func:`test_regression_studies.read_rows`).
    new : pandas.DataFrame
        The recomputed table (:func:`test_regression_studies.compute`).

    Returns
    -------
    rows : list of dict
        In the order of ``new``.
    report : list of tuple
        ``(row, old, new, relative change, flag)`` per row, gone rows included.
    """
    old = {r["row"]: r for r in stored}
    rows, lines = [], []
    for row_id, r in new.iterrows():
        value, quoted = float(r["value"]), float(r["paper"])
        if row_id in old:
            kept = {k: old[row_id][k] for k in reg.EDITED}
            before = old[row_id]["value"]
            change = reg.relative_change(value, before)
            flag = "" if reg.within(value, before, kept["rel_tol"]) else "CHANGED"
        else:
            kept = {
                "rel_tol": reg.default_rel_tol(number, r["unit"]),
                "agreement_expected": False,
                "paper_rel_tol": math.nan,
                "why": r["why"],
            }
            before, change, flag = math.nan, math.nan, "NEW"
        if kept["agreement_expected"] and not reg.within(value, quoted, kept["paper_rel_tol"]):
            flag = (flag + " " if flag else "") + "PAPER TOLERANCE EXCEEDED"
        rows.append(
            {"row": row_id, "quantity": r["quantity"], "unit": r["unit"], "paper": quoted}
            | {"value": value}
            | kept
        )
        lines.append((row_id, before, value, change, flag))
    for row_id in old:
        if row_id not in new.index:
            lines.append((row_id, old[row_id]["value"], math.nan, math.nan, "GONE"))
    return rows, lines


def show(number, lines, seconds):
    """Print the old and new value of every row."""
    name = reg.NOTEBOOKS[number][0]
    print(f"\n{name} ({seconds:.1f} s)")
    width = max(len(r[0]) for r in lines)
    print(f"{'row':<{width}}  {'stored':>14}  {'new':>14}  {'rel. change':>11}  flag")
    for row_id, old, new, change, flag in lines:
        old, new = _number(old, "14.7g"), _number(new, "14.7g")
        print(f"{row_id:<{width}}  {old:>14}  {new:>14}  {_number(change, '+11.2e'):>11}  {flag}")


def _number(value, spec):
    return "-" if math.isnan(value) else format(value, spec)


def main(argv=None):
    """Recompute the chosen notebooks' tables and rewrite their CSVs."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="*", help="notebook numbers, 03 ... 07 (default: all)")
    parser.add_argument("--dry-run", action="store_true", help="print only, write nothing")
    args = parser.parse_args(argv)
    unknown = [n for n in args.notebooks if n not in reg.NOTEBOOKS]
    if unknown:
        parser.error(f"unknown notebooks {unknown}; choose from {list(reg.NOTEBOOKS)}")
    flagged = 0
    for number in args.notebooks or list(reg.NOTEBOOKS):
        start = time.perf_counter()
        new = reg.compute(number)
        rows, lines = merge(number, reg.read_rows(number), new)
        show(number, lines, time.perf_counter() - start)
        flagged += sum(1 for line in lines if line[4])
        if not args.dry_run:
            reg.write_rows(number, rows)
    done = "dry run, nothing written" if args.dry_run else "CSVs written: review the flags"
    print(f"\n{flagged} rows flagged ({done})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
