"""The one set-up call of every notebook, and how its tables are shown.

``TTBIS_TEST=1`` (set by the test run) is the one switch between test runs and
interactive runs: progress bars are off and figures are not shown twice. The
physics and the resolution of the studies are the same in both.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd
    from pandas.io.formats.style import Styler


@dataclass(frozen=True)
class Session:
    """What a notebook needs to know about how it runs.

    Attributes
    ----------
    test : bool
        A test run (``TTBIS_TEST`` set, not ``0``): no progress bars.
    """

    test: bool

    @property
    def progress(self) -> bool:
        """Show progress bars (interactive runs only)."""
        return not self.test


def setup(contact_warnings: bool = False) -> Session:
    """Set the plotting style and return the :class:`Session`.

    Parameters
    ----------
    contact_warnings : bool
        Show :class:`~ttbis_core.errors.ContactLossWarning` for every run. Off by
        default in notebooks: in the paper's model every wheel leaving the span
        meets a slope discontinuity and the linear contact goes briefly tensile
        (notebook 03 shows it); each result still records it in
        ``result.info["contact_loss"]``.

    Returns
    -------
    Session
        Whether this is a test run (``TTBIS_TEST``).
    """
    import warnings

    import matplotlib as mpl

    from .errors import ContactLossWarning

    if not contact_warnings:
        warnings.simplefilter("ignore", ContactLossWarning)

    mpl.rcParams.update(
        {
            "figure.figsize": (9.0, 4.0),
            "figure.dpi": 90,
            "axes.grid": True,
            "grid.alpha": 0.3,
            "axes.spines.top": False,
            "axes.spines.right": False,
            "legend.frameon": False,
        }
    )
    return Session(test=os.environ.get("TTBIS_TEST", "") not in ("", "0"))


def table(frame: pd.DataFrame, digits: int = 4) -> Styler:
    """A table for display in a notebook: a 'paper vs ours' table or any other DataFrame.

    Numbers are shown at ``digits`` significant digits, text columns left-aligned and
    wrapped between words (a printed table wraps mid-word in a narrow notebook).

    Parameters
    ----------
    frame : pandas.DataFrame
        For example :func:`ttbis_core.report.compare`'s table.
    digits : int
        Significant digits of the numbers.

    Returns
    -------
    pandas.io.formats.style.Styler
        Shown as an HTML table when it is a cell's last expression.
    """
    numbers = list(frame.select_dtypes("number").columns)
    left = [
        {"selector": cell, "props": "text-align: left; white-space: normal"}
        for cell in "th td".split()
    ]
    return (
        frame.style.format(f"{{:.{digits}g}}", subset=numbers, na_rep="-")
        .set_table_styles({column: left for column in frame.columns if column not in numbers})
        .hide(axis="index")
    )
