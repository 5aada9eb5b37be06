"""The discrete track in its limits against the paper's models (issue 12, part B, 4).

* A very stiff track (pads, ballast and subgrade 10^4 times stiffer, sleeper and ballast
  masses 1 g, undamped layers), the rail hinged at the abutments and no approach: the rail
  rides on the girder, whose rigidity and mass it adds, as in the paper's TBI model; the
  wheels behind the bridge stand on rigid ground as there. Measured: car body bounce 0.07 %,
  girder mid-span 0.013 % (right) and 0.0006 % (left) from the TBI model with 32 modes.
* With the paper's track layers, 30 m of track on embankment each side (smooth rails):
  measured car body bounce +1.8 % (+0.46 mm), girders -0.5 %. The car body stands on the
  flexible approach 0.62 mm lower than on the paper's rigid one (the local track deflection
  under its wheels, which the paper's 4 sine modes of the span do not capture), more than
  the car body's difference; the girders carry the same train through a softer, spread
  track. The contact forces differ in kind: the paper's model jumps to 297 kN and goes
  tensile (-169 kN) at the bridge ends, the discrete track stays between 54.7 and 77.0 kN
  (the defaults: 2 rail elements per spacing with the element's own flexibility).
"""

from __future__ import annotations

import warnings

import pytest

import ttbis_core as tt
from ttbis_core import coupled
from ttbis_core.coupled import CoupledSystem
from ttbis_core.model import WHEEL_LOADS

RUN = {"irregularity": False, "duration": 0.9, "dt": 1e-4, "output_every": 10}
UNDAMPED = {"bridge.damping": 0.0, "track.rail.damping": 0.0}
STIFF = {
    "track.kp": 1.2e12,
    "track.kb": 2.4e12,
    "track.kf": 7.75e11,
    "track.ms": 1e-3,
    "track.mba": 1e-3,
    "track.cp": 0.0,
    "track.cb": 0.0,
    "track.cf": 0.0,
    "track.approach": 0.0,
    "track.start": "rest",  # the paper's model starts at rest at the bridge entrance
}


def _quiet(function, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return function(*args, **kw)


def test_a_very_stiff_track_without_approach_is_the_paper_tbi_model():
    sc = _quiet(
        tt.load_case, "discrete", {**RUN, **UNDAMPED, **STIFF, "track.elements_per_spacing": 2}
    )
    system = CoupledSystem(sc, {"rail_ends": "hinged"})
    assert system.x_start == 0.0  # no approach: the first axle starts at the bridge entrance
    _, out, _ = coupled.integrate(sc, system=system)
    ours = dict(zip(system.channels, out[1], strict=True))
    tbi = {**RUN, **UNDAMPED, "with_track": False, "modes": 32}
    paper = _quiet(tt.simulate, tt.load_case("paper", tbi)).peaks()
    assert ours["car0.bounce"] == pytest.approx(paper["car0.bounce"], rel=2e-3)  # measured 0.07 %
    assert ours["car0.pitch"] == pytest.approx(paper["car0.pitch"], rel=2e-3)
    for girder in ("bridge.right.mid", "bridge.left.mid"):
        assert ours[girder] == pytest.approx(paper[girder], rel=5e-4)  # measured <= 0.013 %


@pytest.fixture(scope="module")
def ttbis():
    discrete = _quiet(tt.simulate, tt.load_case("discrete", RUN))
    paper = _quiet(tt.simulate, tt.load_case("paper", {"irregularity": False, "duration": 0.95}))
    return discrete, paper


def test_the_paper_track_layers_agree_on_car_body_and_girders_as_far_as_the_local_track_explains(
    ttbis,
):
    discrete, paper = ttbis
    ours, theirs = discrete.peaks(), paper.peaks()
    local = discrete.frame["car0.bounce"].iloc[0]  # the car on the flexible approach
    assert 4e-4 < local < 1e-3  # measured 0.62 mm
    difference = ours["car0.bounce"] - theirs["car0.bounce"]
    assert 0 < difference < local  # measured 0.46 mm (+1.8 %)
    assert ours["car0.bounce.acc"] == pytest.approx(theirs["car0.bounce.acc"], rel=0.02)
    for girder in ("bridge.right.mid", "bridge.left.mid"):
        assert ours[girder] == pytest.approx(theirs[girder], rel=0.01)  # measured -0.50 %


def test_the_contact_forces_stay_compressive_where_the_paper_model_goes_tensile(ttbis):
    discrete, paper = ttbis
    low_ours = discrete.minima().filter(regex=WHEEL_LOADS).min()
    low_theirs = paper.minima().filter(regex=WHEEL_LOADS).min()
    assert low_theirs < -1e5 and low_ours > 4e4  # measured -169 kN and +54.7 kN
    assert discrete.info["contact_loss"] is None
