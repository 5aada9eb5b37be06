"""Outputs are declared, not parsed; results are immutable; every cache can be emptied.

Every column of a run's frame has a declaration (:class:`ttbis_core.model.Channel`: name,
unit, label, quantity), made by the model for every built-in case, and the plots and
tables read their units and labels from those declarations: a test changes one
declaration through a fake Result and sees the label change. A :class:`ttbis_core.Result`
cannot be changed through what it hands out, and :func:`ttbis_core.clear_caches` empties
the caches of the package.
"""

from __future__ import annotations

import dataclasses
import pickle

import matplotlib
import pandas as pd
import pytest

import ttbis_core as tt
from ttbis_core import model, plotting, studies
from ttbis_core.cases import CASES
from ttbis_core.model import Channel
from ttbis_core.simulate import Result, ResultCache

matplotlib.use("Agg")

pytestmark = [
    pytest.mark.filterwarnings("ignore::ttbis_core.errors.ContactLossWarning"),
    pytest.mark.filterwarnings("ignore::ttbis_core.errors.AccuracyWarning"),
]

UNITS = {
    "displacement": "m",
    "rotation": "rad",
    "acceleration": "m/s^2",
    "angular acceleration": "rad/s^2",
    "force": "N",
}
"""The unit of each declared quantity."""

VARIANTS = {
    **{case: {} for case in CASES},
    "paper-tbi": {"with_track": False},
    "paper-3-cars": {"cars": 3},
}
"""Every built-in case, and the paper's case without track and with a train."""


def short_run(name):
    """Return a short run (0.3 s) of a built-in case or of a variant of the paper's case.

    Parameters
    ----------
    name : str
        A key of :data:`VARIANTS`.

    Returns
    -------
    ttbis_core.Result
    """
    case = name if name in CASES else "paper"
    return tt.simulate(tt.load_case(case, {**VARIANTS[name], "duration": 0.3}))


@pytest.fixture(scope="module")
def paper_run():
    """A short run of the paper's case."""
    return short_run("paper")


def relabelled(result, name, **changes):
    """Return ``result`` with the declaration of ``name`` changed (a fake Result).

    Parameters
    ----------
    result : ttbis_core.Result
        The run.
    name : str
        The output whose declaration changes.
    **changes
        New field values of its :class:`~ttbis_core.model.Channel`.

    Returns
    -------
    ttbis_core.Result
        The same histories and peaks, with the changed declaration.
    """
    outputs = [dataclasses.replace(c, **changes) if c.name == name else c for c in result.outputs]
    return Result(
        result.scenario,
        result.frame,
        result.peaks(),
        result.peak_times(),
        result.steps,
        result.wall_time,
        result.info,
        result.minima(),
        outputs,
    )


# --------------------------------------------------------------------------- declarations
@pytest.mark.parametrize("name", VARIANTS)
def test_every_column_is_declared(name):
    """Every frame column has a declaration with a non-empty unit and label, in order."""
    result = short_run(name)
    assert [c.name for c in result.outputs] == list(result.frame.columns)
    for channel in result.outputs:
        assert isinstance(channel, Channel)
        assert channel.unit.strip() and channel.label.strip(), channel
        assert UNITS[channel.quantity] == channel.unit, channel
    assert result.output(result.outputs[0].name) == result.outputs[0]


@pytest.mark.parametrize("name", VARIANTS)
def test_the_system_declares_its_channels_in_order(name):
    """``System.outputs`` follows ``System.channels``, name for name."""
    case = name if name in CASES else "paper"
    system = tt.assemble(tt.load_case(case, VARIANTS[name]))
    assert [c.name for c in system.outputs] == list(system.channels)


def test_the_declared_units(paper_run):
    """Vehicle DOFs in m or rad, their accelerations, mid-spans in m, contact forces in N."""
    unit = {c.name: c.unit for c in paper_run.outputs}
    assert unit["car0.bounce"] == "m" and unit["car0.sway"] == "m"
    assert unit["car0.pitch"] == "rad" and unit["wheelset0.1.roll"] == "rad"
    assert unit["car0.bounce.acc"] == "m/s^2" and unit["bogie0.2.yaw.acc"] == "rad/s^2"
    assert unit["bridge.right.mid"] == "m" and unit["rail.left.mid.acc"] == "m/s^2"
    assert unit["contact0.1.right"] == "N"
    assert paper_run.output("car0.bounce").label == "car body bounce"
    assert paper_run.output("bridge.right.mid").label == "right bridge midpoint"


def test_labels_come_from_the_declarations(paper_run):
    """A changed declaration changes the axis label, the panel title and the unit."""
    fake = relabelled(paper_run, "car0.bounce", label="body heave", unit="mm")
    assert plotting.label("car0.bounce", paper_run) == "car body bounce (m)"
    assert plotting.label("car0.bounce", fake) == "body heave (mm)"
    assert plotting.unit("car0.bounce", fake) == "mm"
    fig = plotting.histories({"fake": fake}, ["car0.bounce", "car0.bounce.acc"])
    axes = fig.axes
    assert axes[0].get_ylabel() == "body heave (mm)"
    assert axes[0].get_title(loc="left") == "(a) body heave"
    assert axes[1].get_ylabel() == "car body bounce acc. (m/s$^2$)"
    matplotlib.pyplot.close(fig)


def test_sweep_tables_are_labelled_by_name(paper_run):
    """A sweep table's ``peak.<name>`` columns are labelled from the declarations by name."""
    table = pd.DataFrame(
        {
            "with_track": [False, False, True, True],
            "speed": [10.0, 20.0, 10.0, 20.0],
            "peak.car0.bounce": [1e-2, 2e-2, 1e-2, 3e-2],
        }
    )
    fake = relabelled(paper_run, "car0.bounce", label="body heave")
    fig = plotting.plot_sweep(table, "speed", ["car0.bounce"], ncols=1, outputs=fake)
    assert fig.axes[0].get_ylabel() == "peak body heave (m)"
    matplotlib.pyplot.close(fig)
    table.attrs["outputs"] = {c.name: c for c in paper_run.outputs}
    fig = plotting.plot_sweep(table, "speed", ["car0.bounce"], ncols=1)
    assert fig.axes[0].get_ylabel() == "peak car body bounce (m)"
    matplotlib.pyplot.close(fig)
    assert plotting.unit("time.car0.bounce", paper_run) == "s"


def test_small_peaks_put_their_scale_in_the_axis_label(paper_run):
    """Peaks of order 1e-3 show the power of ten in the label, not as an offset text."""
    table = pd.DataFrame(
        {"with_track": [False] * 3, "speed": [1.0, 2.0, 3.0], "peak.car0.sway": [1e-3, 4e-3, 2e-3]}
    )
    fig = plotting.plot_sweep(table, "speed", ["car0.sway"], ncols=1, outputs=paper_run)
    ax = fig.axes[0]
    fig.canvas.draw()
    assert ax.get_ylabel() == "peak car body sway (lateral) ($10^{-3}$ m)"
    assert ax.yaxis.get_offset_text().get_text() == ""
    matplotlib.pyplot.close(fig)


def test_close_marks_share_one_label():
    """Critical speeds closer than a few per cent of the axis share a label."""
    marks = {"R1: 18.1 m/s": 18.1, "L1: 18.7 m/s": 18.7, "R2: 72.3 m/s": 72.3}
    groups = plotting.merged_marks(marks, span=148.0)
    assert groups == [([18.1, 18.7], "R1: 18.1, L1: 18.7 m/s"), ([72.3], "R2: 72.3 m/s")]


# --------------------------------------------------------------------------- immutability
def test_results_are_immutable(paper_run):
    """Attributes cannot be set; frame, series and info changed by a caller stay unchanged."""
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper_run.steps = 1
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper_run.frame = None
    first = float(paper_run.frame.iloc[3, 0])
    frame = paper_run.frame
    frame.iloc[3, 0] = first + 1.0
    frame["extra"] = 0.0
    assert float(paper_run.frame.iloc[3, 0]) == first
    assert "extra" not in paper_run.frame.columns
    peaks = paper_run.peaks()
    peaks.iloc[0] = -1.0
    handed_out = paper_run.peak
    handed_out.iloc[0] = -1.0
    assert paper_run.peaks().iloc[0] >= 0.0
    with pytest.raises(TypeError):
        paper_run.info["converged"] = False


def test_results_pickle(paper_run):
    """A result survives pickling (for processes): same frame, peaks, info and outputs."""
    back = pickle.loads(pickle.dumps(paper_run))
    pd.testing.assert_frame_equal(back.frame, paper_run.frame)
    pd.testing.assert_series_equal(back.peaks(), paper_run.peaks())
    assert dict(back.info).keys() == dict(paper_run.info).keys()
    assert back.outputs == paper_run.outputs


def test_contact_loss_is_recorded_by_the_run():
    """``info["contact_loss"]`` is the run's own warning message, or None."""
    with pytest.warns(tt.ContactLossWarning) as caught:
        result = tt.simulate(tt.load_case("paper", {"duration": 1.2}))
    assert result.info["contact_loss"] == str(caught[0].message)
    smooth = tt.simulate(tt.load_case("biggs"))
    assert smooth.info["contact_loss"] is None


def test_studies_do_not_write_into_results():
    """A study's passage keeps the run's info as the run made it."""
    result = studies.simulate("paper", {"duration": 1.2})
    assert isinstance(result.info["contact_loss"], str)
    again = studies.simulate("paper", {"duration": 1.2})
    assert again is result


# --------------------------------------------------------------------------- caches
def test_a_cache_keeps_to_its_bound_in_bytes(paper_run):
    """The least recently used values go first once the estimated bytes exceed the bound."""
    size = paper_run.nbytes
    assert size >= paper_run.frame.memory_usage(index=True).sum()
    cache = ResultCache(int(2.5 * size))
    for key in "abc":
        cache.get(key, lambda: paper_run)
    assert len(cache) == 2 and "a" not in cache and cache.nbytes <= cache.max_bytes
    cache.get("b", lambda: pytest.fail("b is cached"))
    cache.get("d", lambda: paper_run)
    assert "c" not in cache and "b" in cache
    huge = ResultCache(size // 2)
    assert huge.get("x", lambda: paper_run) is paper_run and len(huge) == 0
    assert cache.hits == 1 and cache.misses == 4


def test_clear_caches_empties_every_cache(paper_run):
    """Result caches, assembled systems, stability limits and irregularity grids are emptied."""
    cache = ResultCache(2**30)
    cache.get("run", lambda: paper_run)
    studies.cached_simulate(paper_run.scenario)
    assert tt.assemble(paper_run.scenario).rk4_limit > 0
    assert len(model.SYSTEMS) > 0 and len(model._STABILITY) > 0
    tt.clear_caches()
    assert len(cache) == 0 and len(studies.RUNS) == 0
    assert len(model.SYSTEMS) == 0
    assert len(model._STABILITY) == 0
    from ttbis_core import irregularity, limits

    assert len(irregularity._GRIDS) == 0
    assert limits._unit.cache_info().currsize == 0


def test_the_package_caches_are_bounded_in_bytes():
    """Systems, stability limits and irregularity grids are held in byte-bounded caches."""
    from ttbis_core import irregularity
    from ttbis_core.cache import ResultCache

    for cache in (model.SYSTEMS, model._STABILITY, irregularity._GRIDS):
        assert isinstance(cache, ResultCache) and 0 < cache.max_bytes < 2**31
    sc = tt.load_case("paper", {"duration": 0.05})
    system = tt.assemble(sc)
    assert tt.assemble(sc) is system  # cached
    assert system.nbytes > 10_000  # its sparse matrices and kernel arrays
    assert model.SYSTEMS.nbytes >= system.nbytes
    small = ResultCache(system.nbytes // 2)
    small.put("too big", system)
    assert len(small) == 0  # a value larger than the bound is not kept
