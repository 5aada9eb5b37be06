"""'Paper vs ours' tables, printed at fixed precision so nbval can check them."""

from __future__ import annotations

import math
from collections.abc import Iterable

import pandas as pd


def compare(rows: Iterable[tuple]) -> pd.DataFrame:
    """A table of quoted versus computed values.

    Parameters
    ----------
    rows : list of tuple
        ``(quantity, paper, ours, unit, why)``; ``why`` explains a difference.

    Returns
    -------
    pandas.DataFrame
        Columns ``quantity, unit, paper, ours, difference_%, why``.
    """
    records = []
    for quantity, paper, ours, unit, why in rows:
        diff = 100.0 * (ours - paper) / abs(paper) if paper else math.nan
        if math.isclose(ours, paper, rel_tol=1e-12):
            diff = 0.0
        records.append(
            {
                "quantity": quantity,
                "unit": unit,
                "paper": paper,
                "ours": ours,
                "difference_%": diff,
                "why": why,
            }
        )
    return pd.DataFrame(records)


def show(table: pd.DataFrame, digits: int = 4) -> None:
    """Print a table at fixed precision (stable text for ``# NBVAL_CHECK_OUTPUT``).

    Parameters
    ----------
    table : pandas.DataFrame
        For example :func:`compare`'s table; printed without its index.
    digits : int
        Significant digits of the floating-point numbers.
    """
    fmt = f"{{:.{digits}g}}".format
    with pd.option_context("display.max_colwidth", 80, "display.width", 200):
        print(table.to_string(index=False, float_format=fmt))
