"""Load trains on the discrete track: moving forces on the rails, the interaction model's wheels.

The references share no code with the coupled integrator: the paper's two-girder model
(its own assembly and integrator) under the same force, the line's static solution
(``Line.static``) under the axle loads placed on the rails by hand, the axle loads of the
train's table, and the closed-form first frequency of a simply supported girder carrying the
track's mass. Measured differences are in the comments; the bounds are a few times them.
"""

import dataclasses
import warnings

import numpy as np
import pytest

import ttbis_core as tt
from ttbis_core import load_trains
from ttbis_core.coupled import CoupledSystem
from ttbis_core.errors import ParameterError
from ttbis_core.params import LoadTrainVehicle, SprungMass
from ttbis_core.vehicles import SIDES

#: a coarse, short run of the viaduct for the tests that are not about convergence
COARSE = {"track.elements_per_spacing": 2, "dt": 2e-4, "output_every": 1}
#: HSLM-A1's coach length D (m), EN 1991-2 Table E.4 (the train's regular spacing)
D_A1 = 18.0


def _quiet(function, *args):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return function(*args)


def _simulate(case, overrides):
    return _quiet(tt.simulate, tt.load_case(case, overrides))


def test_the_case_runs_hslm_a1_as_moving_forces_on_the_viaduct():
    sc = tt.load_case("viaduct-hslm")
    assert sc.track.model == "discrete" and sc.bridge.spans == 5
    assert sc.vehicle.train == "HSLM-A1" and sc.vehicle.model == "moving-force"
    assert sc.duration <= 2.0  # a short default


def test_a_vehicle_that_cannot_ride_the_rails_is_still_refused():
    sc = tt.load_case("viaduct-hslm")
    with pytest.raises(ParameterError, match="or a load train"):
        dataclasses.replace(sc, vehicle=SprungMass(mass=5750.0, k=1.6e6, c=0.0), contact=None)


@pytest.mark.parametrize("model", ["moving-force", "interaction"])
def test_a_single_axle_matches_the_paper_two_girder_model(monkeypatch, model):
    """One axle of 170 kN at 30 m/s over the paper's 50 m girders, track 100 times stiffer.

    The discrete line has no approach (hinged rails at the abutments); the paper's model runs
    the same axle, half on each rail, on its track in the span's sine modes (its own assembly
    and Newmark). With a stiff track the two carry the same masses on the girders and the
    girders see the same load. Measured: 0.15 % (moving force) and 0.19 % (the axle's
    unsprung and sprung masses) of the peak on both girders.
    """
    monkeypatch.setattr(load_trains, "get", lambda name, span=None: load_trains.regular(1, 1.0, P))
    P = 1.7e5
    stiff = {
        "track.kp": 1.2e10,
        "track.kb": 2.4e10,
        "track.kf": 7.75e9,
        "irregularity": False,
        "speed": 30.0,
        "duration": 1.7,
    }
    one = LoadTrainVehicle(train="HSLM-A1", model=model)
    discrete = dataclasses.replace(
        tt.load_case(
            "discrete",
            # at rest at the bridge entrance, as the paper's model starts
            {**stiff, "track.approach": 0.0, "track.rail_ends": "hinged", "track.start": "rest"},
        ),
        vehicle=one,
        contact=None,
    )
    paper = dataclasses.replace(
        tt.load_case("paper", {**stiff, "method": "newmark", "dt": 2.5e-4}),
        vehicle=one,
        contact=None,
    )
    ours, theirs = _quiet(tt.simulate, discrete).frame, _quiet(tt.simulate, paper).frame
    for side, _ in SIDES:
        a, b = ours[f"bridge.{side}.mid"], theirs[f"bridge.{side}.mid"]
        b_at_a = np.interp(a.index, b.index, b.to_numpy())
        peak = np.abs(b).max()
        assert peak > 0.01  # about 16 mm under the force
        assert np.max(np.abs(a.to_numpy() - b_at_a)) < 5e-3 * peak


def _rail_loads(line, positions, loads):
    """Each axle's load half on each rail, as consistent nodal loads of the line (by hand)."""
    f = np.zeros(line.n)
    for x, p in zip(positions, loads, strict=True):
        for side, _ in SIDES:
            dofs, N, _ = line.rail_shape(side, x)
            np.add.at(f, dofs, 0.5 * p * np.asarray(N))
    return f


def _girder_mids(line, u):
    return {
        f"bridge.{side}.span{j}.mid": float(np.dot(w, u[d]))
        for side, _ in SIDES
        for j in (1, 2)
        for d, w in [line.probe(f"bridge.{side}.span{j}.mid")]
    }


def test_the_start_is_the_static_deflection_under_the_axle_loads():
    """HSLM-A1 standing with its first axle 40 m into a two-span viaduct (no approach).

    The coupled statics against ``Line.static`` under the axle loads put on the rails by
    hand, at every girder's mid-span. Measured: 8e-11 relative at most.
    """
    sc = tt.load_case("viaduct-hslm", {**COARSE, "bridge.spans": 2, "track.approach": 0.0})
    system = CoupledSystem(sc, x_start=40.0)
    train = load_trains.get("HSLM-A1")
    x = 40.0 - np.asarray(train.positions)
    on = (x > 0.0) & (x < 50.0)
    line = system.line
    expected = _girder_mids(line, line.static(_rail_loads(line, x[on], train.loads[on])))
    ours = _girder_mids(line, system.y0[system.rank])
    for name, value in expected.items():
        assert value > 1e-4, name  # every girder carries axles
        assert ours[name] == pytest.approx(value, rel=1e-9), name


def test_crawling_the_girders_follow_the_static_influence_line():
    """HSLM-A1 crawling at 1 m/s onto a 25 m span: after 20 s, the static deflection.

    Measured: 0.13 % (right girder) and 0.02 % (left) of the static mid-span deflection.
    """
    result = _simulate(
        "viaduct-hslm",
        {"bridge.spans": 1, "track.approach": 0.0, "speed": 1.0, "duration": 20.0, "dt": 5e-3},
    )
    train = load_trains.get("HSLM-A1")
    x = 20.0 - np.asarray(train.positions)
    on = (x > 0.0) & (x < 25.0)
    system = CoupledSystem(result.scenario)
    line = system.line
    u = line.static(_rail_loads(line, x[on], train.loads[on]))
    last = result.frame.iloc[-1]
    for side, _ in SIDES:
        dofs, w = line.probe(f"bridge.{side}.mid")
        static = float(np.dot(w, u[dofs]))
        assert static > 1e-3
        assert last[f"bridge.{side}.mid"] == pytest.approx(static, rel=1e-2)


def test_the_interaction_model_starts_with_the_axle_loads_on_the_rails():
    """At t = 0 each axle's two contact forces sum to its load (HSLM-A1's table).

    An axle is one bounce DOF on the two rails, whose girders differ: the rail that deflects
    less takes a little more than half. Measured: 4.4e-5 of the load off the half.
    """
    result = _simulate("viaduct-hslm", {**COARSE, "vehicle.model": "interaction", "duration": 0.05})
    frame = result.frame
    train = load_trains.get("HSLM-A1")
    first = frame.iloc[0]
    for i, load in enumerate(train.loads, start=1):
        right, left = first[f"contact.{i}.right"], first[f"contact.{i}.left"]
        assert right + left == pytest.approx(load, rel=1e-9)
        assert right == pytest.approx(0.5 * load, rel=2e-4)
    assert np.all(np.isfinite(frame.to_numpy()))
    assert frame.filter(like="unsprung").shape[1] > 0
    k = result.scenario.vehicle.contact_k
    contacts = CoupledSystem(result.scenario).contacts  # the given spring, not Hertz's
    assert all(c.k == pytest.approx(0.5 * k, rel=1e-12) for c in contacts)


def _first_frequency(sc, side):
    """Closed form of a simply supported girder carrying the track's mass (Hz)."""
    girder, track = getattr(sc.bridge, side), sc.track
    mu = girder.mu + track.rail.mu + (track.ms + track.mba) / track.spacing
    return np.pi / (2.0 * sc.bridge.length**2) * np.sqrt(girder.EI / mu)


def test_hslm_a1_resonates_near_n0_d():
    """Peak mid-span acceleration of the first span at 0.85, 1 and 1.15 times n0 D (3 s).

    Measured on the right girder (n0 = 3.42 Hz, n0 D = 61.6 m/s): 0.66, 2.52 and 1.48 m/s^2.
    """
    overrides = {**COARSE, "bridge.spans": 2, "track.approach": 0.0, "duration": 3.0}
    sc = tt.load_case("viaduct-hslm", overrides)
    v_res = _first_frequency(sc, "right") * D_A1
    peaks = [
        _simulate("viaduct-hslm", {**overrides, "speed": f * v_res})
        .frame["bridge.right.span1.mid.acc"]
        .abs()
        .max()
        for f in (0.85, 1.0, 1.15)
    ]
    assert peaks[1] > 2.5 * peaks[0] and peaks[1] > 1.3 * peaks[2]
