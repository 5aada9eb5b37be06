"""End-to-end test of notebook 03 in JupyterLab and headless Chromium.

The panels' wiring (a slider moved, the panel recomputes, the figure and the printed peaks
change, the values agree with ``ttbis_core``) is tested in-process by ``test_widgets.py``.
This test keeps what only a browser shows, doing what a user does:

1. start JupyterLab from the installed environment on a free loopback port with a token of
   its own and private configuration folders, on a temporary copy of ``notebooks/``;
2. open notebook 03 in headless Chromium (Debian's ``/usr/bin/chromium``, driven by
   Playwright), run all cells from the *Run* menu and check that no cell shows an error;
3. check that the panel's widgets rendered: its sliders, its printed peaks and its figure;
4. drag the speed slider's handle with the mouse and check that the figure is redrawn within
   :data:`MAX_REDRAW_SECONDS` of the release and that the printed speed and peaks change;
5. save screenshots of the panel before and after the drag in ``test-artifacts/browser/``
   (or ``$TTBIS_ARTIFACTS/browser/``); the folder and the times are printed even without
   ``-s``.

Without ``/usr/bin/chromium`` the test is skipped, unless the environment variable ``CI`` is
set: then it fails.
"""

from __future__ import annotations

import os
import sys

import pytest

try:
    from . import browser_util as bu
except ImportError:
    import browser_util as bu

pytestmark = pytest.mark.browser

NOTEBOOK = "03_tbi_vs_ttbis.ipynb"
"""The notebook opened."""

SLIDERS = ("speed", "track.kp")
"""Override names of the sliders its panel must render."""

DRAGGED = "speed"
"""The slider dragged."""

MAX_REDRAW_SECONDS = 3.0
"""Longest accepted time from releasing the slider to the redrawn figure."""

RUN_ALL_TIMEOUT = 150.0
"""Seconds allowed for running all cells of the notebook."""

REDRAW_TIMEOUT = 30.0
"""Seconds to wait for a redraw before reporting that none happened."""


@pytest.fixture
def chromium():
    """Path of the browser; skip without it, except under CI."""
    if not os.access(bu.CHROMIUM, os.X_OK):
        message = f"{bu.CHROMIUM} is missing: install Debian's chromium package"
        if bu.ci_is_set():
            pytest.fail(message + " (CI is set, so a missing browser is an error)")
        pytest.skip(message)
    return bu.CHROMIUM


@pytest.fixture
def say(capsys):
    """``say(text)``: print to the terminal whether or not pytest captures output."""

    def say(text):
        with capsys.disabled():
            sys.stdout.write(f"\n[browser] {NOTEBOOK}: {text}")
            sys.stdout.flush()

    return say


def printed(text):
    """Return the ``name = value`` lines of a panel's text as a dict of strings."""
    pairs = (line.split(" = ", 1) for line in (text or "").splitlines() if " = " in line)
    return {key.strip(): value.strip() for key, value in pairs}


def run_all(session, say):
    """Open the notebook, run all cells and fail on any cell showing an error."""
    session.open()
    say(f"all cells ran in {session.run_all(timeout=RUN_ALL_TIMEOUT):.1f} s")
    problems = session.cell_problems()
    errors = [f"--- cell {p['cell']}:\n{p['text']}" for p in problems if p["kind"] == "error"]
    if errors:
        pytest.fail("cells show errors after Run All:\n" + "\n".join(errors), pytrace=False)
    for p in problems:
        say(f"stderr in cell {p['cell']}: {p['text'][:200]}")


def rendered_panel(session):
    """Return the panel of the dragged slider after checking that all its widgets show."""
    panel = session.panel_for(DRAGGED)
    if panel.count() == 0:
        pytest.fail(f"no panel (.ttbis-panel) holds the slider {DRAGGED!r}", pytrace=False)
    state = session.wait_for_panel(panel)
    if state["errors"]:
        pytest.fail("the panel shows an error:\n" + "\n".join(state["errors"]), pytrace=False)
    missing = [s for s in SLIDERS if not panel.locator(f".{bu.slider_class(s)}").is_visible()]
    assert not missing, f"sliders not rendered: {missing}"
    assert state["loaded"], "the panel shows no figure (.ttbis-figure img)"
    assert printed(state["text"]).get("peak car0.bounce"), "the panel prints no peaks"
    return panel


def drag_and_check(session, panel, shots, say):
    """Drag the slider, save screenshots and check the redraw's time, figure and text."""
    session.screenshot(panel, shots / "03-before.png")
    redraw = session.drag_slider(panel, DRAGGED, fraction=0.25, timeout=REDRAW_TIMEOUT)
    session.screenshot(panel, shots / "03-after.png")
    before, after = printed(redraw.before["text"]), printed(redraw.after["text"])
    change = f"{DRAGGED} {before.get(DRAGGED)} -> {after.get(DRAGGED)}"
    elapsed = after.get("elapsed")
    say(f"{change}: redrawn {redraw.seconds:.3f} s after the release (elapsed = {elapsed})")
    assert redraw.seconds <= MAX_REDRAW_SECONDS, f"redraw took {redraw.seconds:.2f} s"
    assert after[DRAGGED] != before[DRAGGED], f"the panel still prints {change}"
    peaks = [k for k in after if k.startswith("peak ") and after[k] == before.get(k)]
    assert not peaks, f"printed peaks unchanged by the drag: {peaks}"
    late = [p["text"] for p in session.cell_problems() if p["kind"] == "error"]
    assert not late, "errors after the drag:\n" + "\n".join(late)


def failure_screenshot(session, path, say):
    """Save a picture of the whole page, if there still is one, to ``path``."""
    try:
        session.page.screenshot(path=str(path), full_page=True)
        say(f"failure screenshot {path}")
    except Exception as exc:  # the page may be gone
        say(f"no failure screenshot ({type(exc).__name__})")


def test_notebook_03_renders_and_redraws_on_a_drag(chromium, say):
    """Run notebook 03 in JupyterLab, check its panel rendered, drag a slider, time the redraw."""
    shots = bu.artifacts_dir()
    (shots / "03-failure.png").unlink(missing_ok=True)
    say(f"screenshots go to {shots}")
    with (
        bu.JupyterLabServer(bu.REPO_ROOT / "notebooks") as lab,
        bu.chromium_context(chromium) as browser,
    ):
        session = bu.NotebookSession(browser, lab, NOTEBOOK)
        try:
            run_all(session, say)
            drag_and_check(session, rendered_panel(session), shots, say)
        except BaseException:
            failure_screenshot(session, shots / "03-failure.png", say)
            raise
        finally:
            session.close()
            if session.console_errors:
                say(f"browser console errors: {session.console_errors[:5]}")
            if browser.ttbis_blocked:
                say(f"blocked requests to other hosts: {sorted(set(browser.ttbis_blocked))}")
