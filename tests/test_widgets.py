"""In-process tests of the interactive panels of notebooks 03 and 04.

The panels are built by running, in this process, the very cell of each notebook that builds
``panel`` (ipywidgets without a kernel or a browser). A test sets a slider's ``value`` as the
browser would on release and checks what comes out: the redraw, the cached scenario, the
printed peaks against a fresh :func:`ttbis_core.simulate` run and the PNG of the displayed
figure. ``test_browser.py`` keeps what only a browser shows.
"""

from __future__ import annotations

import html
import io
import json
import re
from pathlib import Path

import matplotlib
import pytest
from matplotlib.figure import Figure

import ttbis_core as tt
from ttbis_core import plotting, studies, widgets

matplotlib.use("Agg")

pytestmark = [
    pytest.mark.filterwarnings("ignore::ttbis_core.errors.ContactLossWarning"),
    pytest.mark.filterwarnings("ignore::ttbis_core.errors.AccuracyWarning"),
]

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
PAPER = tt.load_case("paper")
SPEED, KP = PAPER.speed, PAPER.track.kp

MOVES = {
    "03-speed": ("track_panel", "speed", 120.0, {"speed": 120.0, "track.kp": KP}),
    "03-kp": ("track_panel", "track.kp", 3.0, {"speed": SPEED, "track.kp": 3.0 * KP}),
    "04-speed": ("sweep_panel", "speed", 120.0, {"speed": 120.0}),
}
"""Slider moves: panel fixture, slider, new value and the overrides it must give."""


def panel_cell(notebook):
    """Return the source of the notebook's code cell that builds ``panel``.

    Parameters
    ----------
    notebook : str
        File name in ``notebooks/``.

    Returns
    -------
    str
        The cell's source.
    """
    cells = json.loads((NOTEBOOKS / notebook).read_text())["cells"]
    sources = ("".join(c["source"]) for c in cells if c["cell_type"] == "code")
    return next(s for s in sources if "widgets.Panel(" in s)


def build_panel(notebook, **names):
    """Run a notebook's panel cell with the notebook's modules and ``names`` defined.

    Parameters
    ----------
    notebook : str
        File name in ``notebooks/``.
    **names
        Variables the cell reads (``sc``, ``table``, ...).

    Returns
    -------
    ttbis_core.widgets.Panel
        The panel the cell builds.
    """
    namespace = {"tt": tt, "plotting": plotting, "studies": studies, "widgets": widgets, **names}
    exec(panel_cell(notebook), namespace)
    return namespace["panel"]


def slider(panel, name):
    """Return the panel's slider for the override ``name``."""
    return next(s for s in panel.sliders if s.ttbis_name == name)


def printed(panel):
    """Return the panel's printed ``name = value`` lines as a dict of strings."""
    text = html.unescape(re.sub(r"</?pre>", "", panel.text.value))
    return dict(line.split(" = ", 1) for line in text.splitlines())


def printed_peaks(panel):
    """Return the peaks the panel prints, by output name."""
    lines = printed(panel).items()
    return {key.removeprefix("peak "): float(v) for key, v in lines if key.startswith("peak ")}


def simulated_peaks(overrides, names):
    """Return the peaks of a fresh run of the paper case, rounded as the panel prints them.

    Parameters
    ----------
    overrides : dict
        Overrides of the ``paper`` case.
    names : list of str
        Output names.

    Returns
    -------
    dict
        Name -> peak rounded to the panel's ``%.6e``.
    """
    peaks = tt.simulate(tt.load_case("paper", overrides)).peaks()
    return {name: float(f"{peaks[name]:.6e}") for name in names}


def is_cached(panel, overrides):
    """Tell whether the panel's own cache holds the paper case with ``overrides``."""
    return tt.load_case("paper", overrides) in panel.cache


def cache_counts(panel):
    """Return the panel cache's ``(hits, misses, values)``."""
    return panel.cache.hits, panel.cache.misses, len(panel.cache)


@pytest.fixture(autouse=True)
def empty_cache():
    """Start every test with every cache of the package empty."""
    tt.clear_caches()


@pytest.fixture
def shown(monkeypatch):
    """PNG bytes of every figure the panels display, in order (skip without ipywidgets)."""
    pytest.importorskip("ipywidgets")
    ipython_display = pytest.importorskip("IPython.display")
    pngs = []

    def display(*objects, **kwargs):
        for fig in (o for o in objects if isinstance(o, Figure)):
            buffer = io.BytesIO()
            fig.savefig(buffer, format="png")
            pngs.append(buffer.getvalue())

    monkeypatch.setattr(ipython_display, "display", display)
    return pngs


@pytest.fixture(scope="module")
def sweep_table():
    """A two-speed version of notebook 04's sweep table (the panel's right-hand curves)."""
    return studies.speed_sweep([60.0, 120.0], progress=False, map=1)


@pytest.fixture
def track_panel(shown):
    """Notebook 03's panel: speed and pad stiffness, with and without track."""
    return build_panel("03_tbi_vs_ttbis.ipynb", sc=PAPER)


@pytest.fixture
def sweep_panel(shown, sweep_table):
    """Notebook 04's panel: speed, histories and the swept peak curves."""
    marks = studies.critical_speeds(PAPER, vmax=150)
    return build_panel("04_speed_sweep.ipynb", table=sweep_table, marks=marks)


@pytest.mark.parametrize(("panel", "name", "value", "overrides"), MOVES.values(), ids=MOVES)
def test_a_move_recomputes_and_redraws(panel, name, value, overrides, request, shown):
    """A moved slider runs the new scenario, prints its peaks and shows a new figure."""
    panel = request.getfixturevalue(panel)
    slider(panel, name).value = value
    assert panel.redraws == 2
    assert is_cached(panel, overrides)
    expected = simulated_peaks(overrides, panel.peak_names)
    assert printed_peaks(panel) == pytest.approx(expected, rel=1e-9)
    assert len(shown) == 2 and shown[1] != shown[0]


def test_a_bad_value_shows_an_error_in_the_panel(track_panel, shown):
    """A pad stiffness of 0 prints the user error, draws nothing, and the panel recovers."""
    kp = slider(track_panel, "track.kp")
    kp.min = 0.0
    kp.value = 0.0
    assert "out of range" in printed(track_panel)["error"]
    assert track_panel.redraws == 1 and len(shown) == 1
    kp.value = 2.0
    assert "error" not in printed(track_panel) and len(shown) == 2


def test_an_unchanged_value_does_not_recompute(track_panel, shown):
    """Setting a slider to its current value neither simulates nor redraws."""
    before = cache_counts(track_panel)
    slider(track_panel, "speed").value = SPEED
    assert cache_counts(track_panel) == before
    assert track_panel.redraws == 1 and len(shown) == 1


def test_a_revisited_setting_comes_from_the_cache(track_panel, shown):
    """Moving back to a computed setting redraws the same figure without simulating."""
    speed = slider(track_panel, "speed")
    speed.value = 120.0
    misses = track_panel.cache.misses
    speed.value = SPEED
    assert track_panel.cache.misses == misses
    assert track_panel.redraws == 3 and shown[2] == shown[0]


def test_the_panel_cache_is_bounded_in_bytes(shown):
    """A panel keeps what it computed up to its bound in bytes; clear_caches empties it."""
    import matplotlib.pyplot as plt

    one = tt.simulate(PAPER).nbytes
    panel = widgets.Panel(
        "paper",
        [widgets.slider("speed", SPEED, 2.0, 150.0, 1.0)],
        draw=lambda result: plt.figure(),
        peaks=["car0.bounce"],
        max_bytes=int(1.5 * one),
    )
    slider(panel, "speed").value = 120.0
    assert panel.redraws == 2 and len(shown) == 2
    assert len(panel.cache) == 1 and panel.cache.nbytes <= panel.cache.max_bytes
    assert is_cached(panel, {"speed": 120.0}) and not is_cached(panel, {"speed": SPEED})
    tt.clear_caches()
    assert len(panel.cache) == 0 and panel.cache.nbytes == 0


def test_drawing_does_not_simulate(sweep_panel, monkeypatch):
    """The draw function takes the computed data: redrawing a setting runs no passage."""
    import matplotlib.pyplot as plt

    from ttbis_core import kernel

    data = sweep_panel.data()

    def refuse(*args, **kwargs):
        raise AssertionError("a draw function ran a passage")

    monkeypatch.setattr(kernel, "rk4", refuse)
    monkeypatch.setattr(kernel, "newmark", refuse)
    plt.close(sweep_panel.draw(data))
    plt.close(sweep_panel.snapshot())
    assert sweep_panel.cache.misses == 1
