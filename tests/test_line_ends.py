"""Wheels that roll onto or off the discrete track's line, and the track beyond its ends.

The line is a finite piece of a track that goes on. By default (``track.rail_ends =
"track"``) its rails end on the statically condensed track beyond
(:mod:`ttbis_core.line.continuation`), on which the wheels ride once past the line's ends,
smooth there; with ``"hinged"`` or ``"clamped"`` the wheels ride rigid ground beyond, and a
wheel that crosses an end meets a stiffness step of the model, not of the track.

Measured on the case ``discrete`` run for 1.6 s (the issue's benchmark passage: every wheel
rolls off the end of the exit track after 1.02 s):

=================  ===========================  =====================  ====================
rail ends          wheel loads after 0.95 s     worst channel, dt/4    warning
=================  ===========================  =====================  ====================
track (default)    10 to 135 kN (on the line:   0.38 % (converged)     none
                   6.9 to 128 kN)
hinged             -147 to 280 kN               3.8 %                  AccuracyWarning
clamped            -78 to 227 kN                3.6 %                  AccuracyWarning
=================  ===========================  =====================  ====================

On smooth rails, the loads after 0.95 s are 62.5 to 70.4 kN on the condensed track (hinged:
-56 to 198 kN).
"""

from __future__ import annotations

import warnings

import pytest

import ttbis_core as tt
from ttbis_core.convergence import check_convergence
from ttbis_core.model import WHEEL_LOADS
from ttbis_core.simulate import line_end_crossings


def _run(case, overrides):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = tt.simulate(tt.load_case(case, overrides))
    return result, [w for w in caught if issubclass(w.category, tt.AccuracyWarning)]


def _loads(result, after=0.0):
    loads = result.frame.filter(regex=WHEEL_LOADS)
    return loads[loads.index >= after]


def test_the_reference_case_keeps_every_wheel_on_the_line():
    result, caught = _run("discrete", {"duration": 0.95, "dt": 2e-4, "output_every": 5})
    assert result.info["line_end_crossings"] == []


@pytest.mark.parametrize("ends", ["hinged", "clamped"])
def test_on_rigid_ground_beyond_the_line_a_crossing_is_said(ends):
    result, caught = _run("discrete", {"duration": 1.1, "track.rail_ends": ends})
    crossings = result.info["line_end_crossings"]
    assert result.info["converged"] is False
    assert len(caught) == 1 and "rolls off the line" in str(caught[0].message)
    # the first and second wheelsets (2.5 m apart), both rails: at the first axle's t_leave
    assert [c[2] for c in crossings] == ["off"] * 4
    assert crossings[0][1] == pytest.approx(result.info["t_leave"], rel=1e-12)  # 1.02 s
    sc = result.scenario
    assert crossings[2][1] - crossings[0][1] == pytest.approx(2.5 / sc.speed, rel=1e-9)
    # what it warns of: the forces at the crossing are the boundary's, far above the line's
    on_line = _loads(result)[lambda f: f.index < 0.95].abs().max().max()
    assert _loads(result).abs().max().max() > 1.7 * on_line  # 280 / 227 kN against 128 kN
    assert _loads(result).min().min() < 0.0  # tensile: -147 / -78 kN


def test_on_the_track_beyond_the_line_a_wheel_rolls_off_smoothly():
    rough, caught = _run("discrete", {"duration": 1.6})
    assert rough.scenario.track.rail_ends == "track"  # the default
    assert len(rough.info["line_end_crossings"]) == 8 and caught == []
    assert rough.info["converged"] is True
    on_line = _loads(rough)[lambda f: f.index < 0.95]
    after = _loads(rough, 0.95)
    assert after.min().min() > 0.0  # 10 kN: never tensile
    assert after.max().max() < 1.1 * on_line.max().max()  # 135 against 128 kN
    smooth, _ = _run("discrete", {"duration": 1.6, "irregularity": False})
    static = _loads(smooth).iloc[0]
    ratio = _loads(smooth, 0.95) / static
    assert ratio.min().min() > 0.9 and ratio.max().max() < 1.1  # 62.5 to 70.4 kN


def test_rolling_off_onto_the_track_beyond_is_converged():
    check = check_convergence(tt.load_case("discrete", {"duration": 1.3}))
    assert check.converged, check.summary()[0]  # 1.6 s: worst 0.38 %


def test_cars_behind_a_short_approach_roll_onto_the_line_smoothly():
    """The last car rolls onto the line at 0.24 s: 65.5 to 69.5 kN (hinged: 39.7 to 84.2)."""
    runs = {}
    for ends in ("track", "hinged"):
        result, caught = _run(
            "discrete", {"duration": 0.3, "vehicle.cars": 3, "track.rail_ends": ends}
        )
        crossings = result.info["line_end_crossings"]
        assert crossings and {c[2] for c in crossings} == {"onto"}
        assert not crossings[0][0].startswith("contact0.")  # the first car starts on the line
        assert any(c[0].startswith("contact2.") for c in crossings)
        runs[ends] = result.frame.filter(regex=r"^contact2\.\d\.(right|left)$")
        assert (caught == []) == (ends == "track")
    for ends, band in (("track", 0.05), ("hinged", 0.2)):
        ratio = runs[ends] / runs[ends].iloc[0]
        smooth = ratio.min().min() > 1 - band and ratio.max().max() < 1 + band
        assert smooth == (ends == "track")


def test_prescribed_forces_are_no_crossings():
    sc = tt.load_case("viaduct-hslm", {"duration": 0.05})
    system = tt.coupled.coupled_system(sc)
    assert system.contacts and all(not c.e for c in system.contacts)  # moving forces
    assert line_end_crossings(system, 100.0) == []
