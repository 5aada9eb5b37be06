"""The paper's case at 300 km/h on the discrete track (issue 12, part B, 4).

No wheel-rail force goes tensile; the sleeper-passing frequency ``v / spacing`` is the
strongest line of the contact force's spectrum; the peak contact force converges with the
element size and the step, and at the default step (1e-4 s) and mesh (2 rail elements per
sleeper spacing, the element's own flexibility under each wheel included:
:mod:`ttbis_core.coupled.bubble`) every reported channel is within 0.5 % of its peak of a run
at a quarter of the step and of a run with four times the elements.

Measured on the case ``discrete`` (irregular rails, the whole 0.95 s run), peak contact force
(N) and, in brackets, the smallest:

=====================  ================  ================  ================
elements per spacing    dt = 2e-4 s       dt = 1e-4 s       dt = 2.5e-5 s
=====================  ================  ================  ================
1                       128054 (6733)     127933 (6854)     127896 (6894)
2                       128103 (6744)     127983 (6863)     127947 (6904)
4                       128072 (6746)     127952 (6863)     127917 (6905)
8                                         127956 (6863)
=====================  ================  ================  ================

(The train starts moving on with its static deflection, ``track.start = "moving"``; from
rest every peak was 7 N lower and every smallest 2 N higher. The vehicle's DOFs take Fox and
Goodwin's scheme, ``track.vehicle_scheme``; at the average acceleration the row of 2 elements
was 128142 (6698), 127993 (6851), 127948 (6904).)

(Before the element's own flexibility was added the same table ran from 125833 N at 1 element
to 127979 N at 8: the element size showed; now it is below 0.04 % from 1 to 8 elements and the
step rules the rest.) Worst channel over the first 0.5 s at the default step and mesh: 0.19 %
(girder acceleration; 0.26 %, a wheelset's, from rest) against 2.5e-5 s, 0.09 % against 8
elements (with 1 element: 0.43 %); at 2e-4 s 0.61 % (girder acceleration), at 5e-4 s with 1
element 5.0 %.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import ttbis_core as tt
from ttbis_core.model import WHEEL_LOADS

TOLERANCE = 0.005  # of each channel's peak
SHORT = {"duration": 0.5}  # the convergence runs: approach, bridge entrance, half the span


def _run(overrides):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return tt.simulate(tt.load_case("discrete", overrides))


def _errors(coarse, fine):
    """max |coarse - fine| over the history, over the fine run's peak, per channel."""
    a, b = coarse.frame.drop(columns="position"), fine.frame.drop(columns="position")
    return ((a - b).abs().max() / b.abs().max()).sort_values(ascending=False)


def test_no_contact_force_goes_tensile_at_300_kmh():
    result = _run({})
    sc = result.scenario
    assert sc.speed == pytest.approx(300 / 3.6) and sc.irregularity.enabled
    low = result.minima().filter(regex=WHEEL_LOADS)
    assert low.min() > 0.05 * 62e3  # measured 6.9 kN: the irregularity unloads, never lifts
    assert result.info["contact_loss"] is None
    # the whole run on the line: the first axle ends short of the exit track's end
    assert result.frame["position"].iloc[-1] < 50.0 + sc.track.approach - 1.0


def test_the_sleeper_passing_frequency_leads_the_contact_force_spectrum():
    result = _run({"irregularity": False, "track.elements_per_spacing": 2, "output_every": 2})
    force = result.frame["contact0.1.right"]
    y = force[force.index > 0.1].to_numpy()
    y = (y - y.mean()) * np.hanning(y.size)
    f = np.fft.rfftfreq(y.size, 2 * result.scenario.dt)
    amplitude = np.abs(np.fft.rfft(y))
    band = (f > 20.0) & (f < 1000.0)
    strongest = f[band][np.argmax(amplitude[band])]
    sc = result.scenario
    assert strongest == pytest.approx(sc.speed / sc.track.spacing, rel=0.01)  # 138.9 Hz


@pytest.fixture(scope="module")
def default_run():
    return _run(SHORT)


@pytest.mark.parametrize(
    "finer",
    [{"dt": 2.5e-5, "output_every": 40}, {"track.elements_per_spacing": 8}],
    ids=["quarter-step", "four-times-the-elements"],
)
def test_every_channel_converged_at_the_default_step_and_mesh(default_run, finer):
    fine = _run({**SHORT, **finer})
    err = _errors(default_run, fine)
    assert len(err) == len(default_run.frame.columns) - 1
    assert err.iloc[0] < TOLERANCE, f"{err.index[0]} is off by {err.iloc[0]:.2%} of its peak"
    contact = [c for c in err.index if c.startswith("contact")]
    peak = default_run.peaks()[contact].max()
    assert peak == pytest.approx(fine.peaks()[contact].max(), rel=TOLERANCE)


def test_a_coarser_step_and_mesh_is_further_off(default_run):
    # five times the step, half the elements: 5.0 % (at 2e-4 s, 0.61 %)
    coarse = _run({**SHORT, "dt": 5e-4, "output_every": 2, "track.elements_per_spacing": 1})
    assert _errors(coarse, default_run).iloc[0] > 2 * TOLERANCE
