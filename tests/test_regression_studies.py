"""Regression tests of the numbers of notebooks 03-07 (their "paper vs ours" tables).

Each notebook's closing table is recomputed here with the same ``ttbis_core`` calls the
notebook makes, at the notebook's resolution (notebook 04: the sweep of 149 speeds for both
models), and compared row by row with the values stored in ``tests/regression/<notebook>.csv``.
Every study is computed once per test session and shared by its tests.

The tests, one set per notebook ``nn`` (03 ... 07):

``test_<nn>_<study>[<row>]``
    Our value against the stored one: ``|new - stored| <= rel_tol * |stored|`` with the
    row's ``rel_tol``. The runs are deterministic (fixed irregularity seed), so values from
    simulations have ``rel_tol = 1e-6`` and closed-form values ``1e-9``; speeds and wagon
    counts picked from a grid have ``rel_tol = 0`` (exact). A failure names the row, the
    stored value, the new value and the relative change. The paper's value is checked too.
``test_<nn>_<study>_paper[<row>]``
    For the rows with ``agreement_expected = true`` only: our value against the paper's,
    ``|ours - paper| <= paper_rel_tol * |paper|``. Rows whose difference from the paper is
    large have ``agreement_expected = false``, and their ``why`` says why.
``test_rows_complete[<nn>]``
    The rows the study computes are the rows stored, no more and no fewer.

The CSV columns: ``row`` (the test id), ``quantity`` and ``unit`` (as in the notebook's
table), ``paper`` (the paper's value, empty where it quotes none), ``value`` (ours),
``rel_tol``, ``agreement_expected``, ``paper_rel_tol`` and ``why`` (from the notebook's
table where it gives a reason).

How the paper tolerances were chosen: ``paper_rel_tol`` is the smallest of 0.1, 1, 5, 10
and 15 % that is at least 1.25 times the difference from the paper when the values were
stored, and not finer than the precision to which the paper prints its value (half a unit
of its last digit); wagon counts must match exactly. A row that would need more than 15 %,
or whose difference the notebook explains by a difference between the models, has
``agreement_expected = false`` instead of a wider tolerance.

Updating the stored values
--------------------------
After a deliberate change of the physics, a parameter or a study, run from the repository
root::

    python tests/regression/update.py              # every notebook
    python tests/regression/update.py 04 06        # some notebooks
    python tests/regression/update.py --dry-run    # print the changes, write nothing

It recomputes the tables, prints the stored and the new value of every row with the
relative change, and rewrites the CSVs. The columns chosen by hand (``rel_tol``,
``agreement_expected``, ``paper_rel_tol``, ``why``) are kept for the rows that already
exist; new rows get a default ``rel_tol`` and ``agreement_expected = false``, to be
reviewed. Rows that expect agreement with the paper but no longer meet their tolerance are
flagged: decide whether the tolerance or the expectation must change, and say why in
``why``. Check the printed changes before committing the CSVs.
"""

from __future__ import annotations

import csv
import math
import re
import warnings
from pathlib import Path

import pandas as pd
import pytest

import ttbis_core as tt
from ttbis_core import studies

STORE = Path(__file__).resolve().parent / "regression"
COLUMNS = [
    "row",
    "quantity",
    "unit",
    "paper",
    "value",
    "rel_tol",
    "agreement_expected",
    "paper_rel_tol",
    "why",
]
EDITED = ("rel_tol", "agreement_expected", "paper_rel_tol", "why")

SIMULATED_TOL = 1e-6  # peaks and peak times of deterministic passages
CLOSED_FORM_TOL = 1e-9  # frequencies, critical speeds, crossing time
GRID_TOL = 0.0  # speeds and wagon counts picked from a grid: exact


# --------------------------------------------------------------------------- the studies
def table_03():
    """Notebook 03: TBI and TTBIS at 300 km/h and the bridge's Table 5.

    Returns
    -------
    pandas.DataFrame
        The notebook's table (:func:`ttbis_core.report.compare` columns).
    """
    sc = tt.load_case("paper")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tt.ContactLossWarning)
        runs = studies.track_pair(sc)
    return studies.track_versus_paper(runs, sc)


def table_04():
    """Notebook 04: the speed sweep, 2-150 m/s at 1 m/s, both models (298 passages)."""
    sc = tt.load_case("paper")
    table = studies.speed_sweep(studies.SPEEDS, progress=False)
    return studies.speed_versus_paper(table, sc)


def table_05():
    """Notebook 05: the histories for spans of 20, 40, 60 and 80 m, both models."""
    sc = tt.load_case("paper")
    spans = studies.span_runs((20.0, 40.0, 60.0, 80.0), speed=sc.speed)
    return studies.span_versus_paper(spans)


def table_06():
    """Notebook 06: the rail-pad stiffness at 0.1 ... 10 times the reference, with track."""
    kp = studies.stiffness_runs("track.kp", studies.FACTORS)
    return studies.stiffness_versus_paper(kp, studies.FACTORS)


def table_07():
    """Notebook 07: trains of 1 to 8 cars; the five-car train and the bridge's residual."""
    trains = studies.wagon_runs(range(1, 9))
    bridge = studies.wagon_table(trains)
    return studies.wagons_versus_paper(trains[5], bridge)


NOTEBOOKS = {
    "03": ("03_tbi_vs_ttbis", "track", table_03),
    "04": ("04_speed_sweep", "speed", table_04),
    "05": ("05_bridge_length", "span", table_05),
    "06": ("06_track_stiffness", "stiffness", table_06),
    "07": ("07_multiple_wagons", "wagons", table_07),
}


# --------------------------------------------------------------------------- rows
def slug(text):
    """A test id from a table's quantity.

    ``"max car-body bounce, TTBIS"`` gives ``max-car-body-bounce-TTBIS``. Dots are kept
    between digits (``0.1``) and dropped elsewhere.
    """
    text = re.sub(r"(?<!\d)\.|\.(?!\d)", " ", text)
    return re.sub(r"[^A-Za-z0-9._]+", "-", text).strip("-")


def default_rel_tol(number, unit):
    """The default ``rel_tol`` of a new row (see the module's docstring)."""
    if number == "03" and unit in ("Hz", "m/s", "s"):
        return CLOSED_FORM_TOL
    if (number == "04" and unit == "m/s") or (number == "07" and unit == "wagons"):
        return GRID_TOL
    return SIMULATED_TOL


def compute(number):
    """Recompute a notebook's table.

    Parameters
    ----------
    number : str
        The notebook, ``"03"`` ... ``"07"``.

    Returns
    -------
    pandas.DataFrame
        Indexed by row id, columns ``quantity, unit, paper, value, why``.
    """
    _, study, make = NOTEBOOKS[number]
    table = make()
    ids = [f"{number}-{study}-{slug(q)}" for q in table["quantity"]]
    if len(set(ids)) != len(ids):
        raise ValueError(f"notebook {number}: two rows share an id: {ids}")
    out = pd.DataFrame(
        {
            "quantity": table["quantity"].to_numpy(),
            "unit": table["unit"].to_numpy(),
            "paper": table["paper"].astype(float).to_numpy(),
            "value": table["ours"].astype(float).to_numpy(),
            "why": table["why"].to_numpy(),
        },
        index=pd.Index(ids, name="row"),
    )
    return out


def csv_path(number):
    """The CSV of stored values of notebook ``number``."""
    return STORE / f"{NOTEBOOKS[number][0]}.csv"


def _float(text):
    return float(text) if text.strip() else math.nan


def read_rows(number):
    """The stored rows of a notebook.

    Parameters
    ----------
    number : str
        The notebook, ``"03"`` ... ``"07"``.

    Returns
    -------
    list of dict
        One per row, keys :data:`COLUMNS`, numbers as floats (NaN where empty) and
        ``agreement_expected`` as a bool; empty if there is no CSV yet.
    """
    path = csv_path(number)
    if not path.exists():
        return []
    with open(path, newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    for r in rows:
        for key in ("paper", "value", "rel_tol", "paper_rel_tol"):
            r[key] = _float(r[key])
        r["agreement_expected"] = r["agreement_expected"].strip().lower() == "true"
    return rows


def _text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)


def write_rows(number, rows):
    """Write a notebook's CSV.

    Parameters
    ----------
    number : str
        The notebook, ``"03"`` ... ``"07"``.
    rows : list of dict
        Keys :data:`COLUMNS`; floats are written exactly (``repr``), NaN as empty.
    """
    STORE.mkdir(parents=True, exist_ok=True)
    with open(csv_path(number), "w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS, lineterminator="\n")
        writer.writeheader()
        for r in rows:
            writer.writerow({c: _text(r[c]) for c in COLUMNS})


def relative_change(new, old):
    """``(new - old) / |old|`` (0 when both are equal, infinite when only ``old`` is 0)."""
    if new == old:
        return 0.0
    return (new - old) / abs(old) if old else math.copysign(math.inf, new - old)


def within(new, old, rel_tol):
    """``|new - old| <= rel_tol * |old|`` (NaN equals NaN: both quote nothing)."""
    if math.isnan(old) or math.isnan(new):
        return math.isnan(old) and math.isnan(new)
    return abs(new - old) <= rel_tol * abs(old)


def regression_message(row, new):
    """The failure text of a row whose new value left its tolerance."""
    old = row["value"]
    return (
        f"{row['row']} ({row['quantity']}): stored {old!r} {row['unit']}, new {new!r} "
        f"{row['unit']}, relative change {relative_change(new, old):+.3e} "
        f"(rel_tol {row['rel_tol']:g}). If the change is intended, regenerate the stored "
        "values with tests/regression/update.py"
    )


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="session")
def computed():
    """``computed(number)``: notebook ``number``'s table, computed once per session.

    A study that raises is not run again for its other rows: they raise the same error.
    """
    cache = {}

    def get(number):
        if number not in cache:
            try:
                cache[number] = compute(number)
            except Exception as exc:  # computed once: the study's other rows fail the same way
                cache[number] = exc
        if isinstance(cache[number], Exception):
            raise cache[number]
        return cache[number]

    return get


def _params(number, paper_only=False):
    rows = read_rows(number)
    if paper_only:
        rows = [r for r in rows if r["agreement_expected"]]
    return [pytest.param(r, id=r["row"]) for r in rows]


def _check_regression(number, row, computed):
    table = computed(number)
    assert row["row"] in table.index, (
        f"{row['row']} is stored but notebook {number}'s study no longer computes it"
    )
    new = table.loc[row["row"]]
    assert within(float(new["value"]), row["value"], row["rel_tol"]), regression_message(
        row, float(new["value"])
    )
    assert within(float(new["paper"]), row["paper"], 0.0), (
        f"{row['row']}: the paper's value changed from {row['paper']!r} to {new['paper']!r}"
    )


def _check_paper(number, row, computed):
    ours = float(computed(number).loc[row["row"], "value"])
    change = relative_change(ours, row["paper"])
    assert within(ours, row["paper"], row["paper_rel_tol"]), (
        f"{row['row']} ({row['quantity']}): ours {ours!r} {row['unit']}, paper "
        f"{row['paper']!r} {row['unit']}, difference {100 * change:+.2f} % exceeds the "
        f"expected agreement of {100 * row['paper_rel_tol']:g} % ({row['why']})"
    )


# --------------------------------------------------------------------------- tests
@pytest.mark.parametrize("number", list(NOTEBOOKS))
def test_rows_complete(number, computed):
    """The study computes exactly the stored rows."""
    stored = [r["row"] for r in read_rows(number)]
    assert stored, f"no stored values in {csv_path(number).name}: run tests/regression/update.py"
    new = list(computed(number).index)
    missing = [r for r in new if r not in stored]
    gone = [r for r in stored if r not in new]
    assert not missing and not gone, (
        f"notebook {number}: rows computed but not stored {missing}, stored but not computed "
        f"{gone}; run tests/regression/update.py"
    )


@pytest.mark.parametrize("row", _params("03"))
def test_03_tbi_vs_ttbis(row, computed):
    """Notebook 03's numbers against the stored ones."""
    _check_regression("03", row, computed)


@pytest.mark.parametrize("row", _params("03", paper_only=True))
def test_03_tbi_vs_ttbis_paper(row, computed):
    """Notebook 03's numbers against the paper's, where agreement is expected."""
    _check_paper("03", row, computed)


@pytest.mark.parametrize("row", _params("04"))
def test_04_speed_sweep(row, computed):
    """Notebook 04's numbers against the stored ones."""
    _check_regression("04", row, computed)


@pytest.mark.parametrize("row", _params("04", paper_only=True))
def test_04_speed_sweep_paper(row, computed):
    """Notebook 04's numbers against the paper's, where agreement is expected."""
    _check_paper("04", row, computed)


@pytest.mark.parametrize("row", _params("05"))
def test_05_bridge_length(row, computed):
    """Notebook 05's numbers against the stored ones."""
    _check_regression("05", row, computed)


@pytest.mark.parametrize("row", _params("05", paper_only=True))
def test_05_bridge_length_paper(row, computed):
    """Notebook 05's numbers against the paper's, where agreement is expected."""
    _check_paper("05", row, computed)


@pytest.mark.parametrize("row", _params("06"))
def test_06_track_stiffness(row, computed):
    """Notebook 06's numbers against the stored ones."""
    _check_regression("06", row, computed)


@pytest.mark.parametrize("row", _params("06", paper_only=True))
def test_06_track_stiffness_paper(row, computed):
    """Notebook 06's numbers against the paper's, where agreement is expected."""
    _check_paper("06", row, computed)


@pytest.mark.parametrize("row", _params("07"))
def test_07_multiple_wagons(row, computed):
    """Notebook 07's numbers against the stored ones."""
    _check_regression("07", row, computed)


@pytest.mark.parametrize("row", _params("07", paper_only=True))
def test_07_multiple_wagons_paper(row, computed):
    """Notebook 07's numbers against the paper's, where agreement is expected."""
    _check_paper("07", row, computed)
