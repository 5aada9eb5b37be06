"""The Eurocode check on the discrete track: influence lines, the runs' length, the envelope.

The finite-element path of :func:`ttbis_core.assess.assess` (``moving-force-track``, and
``interaction`` on a discrete-track case) is checked against the exact modal solution of
the bare span (:mod:`ttbis_core.moving_loads`, which shares no code with the line): on a
track made stiff and massless, with the rails hinged at the abutments, no approach and the
run started at rest (the modal solution's bridge is at rest when the first axle enters).
"""

import numpy as np
import pytest

from ttbis_core import load_case, load_trains, moving_loads
from ttbis_core.assess import ACCELERATION, CAR_BODY, DEFLECTION, UNFILTERED, assess
from ttbis_core.errors import ParameterError
from ttbis_core.line import build_line
from ttbis_core.line.influence import influence_line, static_peak
from ttbis_core.params import Span
from ttbis_core.registry import model_part

#: the discrete track made stiff and massless over one bare span: the modal solution's beam
BARE = {
    "bridge.spans": 1,
    "track.approach": 0.0,
    "track.rail_ends": "hinged",
    "track.start": "rest",
    "track.kp": 1e11,
    "track.kb": 1e11,
    "track.kf": 1e11,
    "track.ms": 0.01,
    "track.mba": 0.01,
    "track.rail.mu": 0.01,
    "track.cp": 0.0,
    "track.cb": 0.0,
    "track.cf": 0.0,
}


def _line(overrides, **changes):
    scenario = load_case("viaduct-hslm", overrides)
    return scenario, build_line(model_part(scenario).line_spec(scenario, **changes))


def _right_span(scenario, damping=0.01):
    g = scenario.bridge.right
    return Span(length=scenario.bridge.length, EI=g.EI, mu=g.mu, modes=10, damping=damping)


def _half(train):
    return load_trains.LoadTrain(
        train.name, train.positions, 0.5 * train.loads, train.source, train.family
    )


def test_the_influence_line_by_reciprocity_is_the_direct_static_solution():
    _, line = _line({"bridge.spans": 2, "track.approach": 10.0})
    x = np.array([-4.1, 3.3, 12.5, 17.1, 31.7, 52.0])
    il = influence_line(line, "bridge.right.span2.mid", x)
    dofs, weights = line.probe("bridge.right.span2.mid")
    for xi, value in zip(x, il, strict=True):
        load = np.zeros(line.n)
        for side in ("right", "left"):
            d, N, _ = line.rail_shape(side, xi)
            np.add.at(load, d, 0.5 * N)
        direct = weights @ line.static(load)[dofs]
        assert value == pytest.approx(direct, rel=1e-9, abs=1e-20)
    assert abs(il[2]) < 0.1 * il[4]  # span 1's mid-span barely moves span 2
    assert influence_line(line, "bridge.right.span2.mid", [-50.0, 200.0]).tolist() == [0, 0]


def test_a_trains_static_deflection_on_the_bare_span_is_the_beams():
    scenario, line = _line(BARE, rail_ends="hinged", approach_before=0.0, approach_after=0.0)
    train = load_trains.get("HSLM-A1", span=25.0)
    ours = static_peak(line, "bridge.right.mid", train.positions, train.loads)
    beam = moving_loads.static_peak(_right_span(scenario), _half(train), 12.5)
    # the sleepers carry the axle to the girder 0.3 m either side of it: 0.03 % less
    assert ours == pytest.approx(beam, rel=1e-3)
    assert ours < beam


def test_the_static_peak_refuses_axles_that_do_not_match_their_loads():
    _, line = _line(BARE)
    with pytest.raises(ParameterError, match="one value per axle"):
        static_peak(line, "bridge.right.mid", [0.0, 3.0], [1e5])


def test_after_exit_counts_every_span_and_the_start_on_the_approach():
    for spans, approach in ((5, 100.0), (2, 500.0)):
        sc = load_case(
            "viaduct-hslm",
            {"bridge.spans": spans, "track.approach": approach, "after_exit": 0.5},
        )
        train = load_trains.get("HSLM-A1", span=25.0).length
        start = min(0.0, -approach + 5.0 + train)  # the last axle 5 m onto the line
        travel = sc.duration * sc.speed - 0.5 * sc.speed
        assert travel == pytest.approx(spans * 25.0 + train - start, rel=1e-12)


@pytest.fixture(scope="module")
def bare():
    speeds = "250,300"
    fe = assess(
        "viaduct-hslm", "HSLM-A1", speeds, BARE, model="moving-force-track", map=1, progress=False
    )
    modal = assess("viaduct-hslm", "HSLM-A1", speeds, BARE, model="moving-force", progress=False)
    return fe, modal


def test_moving_forces_on_a_bare_track_are_the_exact_modal_solution(bare):
    fe, modal = bare
    assert (fe.envelope["status"] == "ok").all()
    # measured: deflection +0.45 % / 0.00 %, acceleration -0.12 % / -1.07 % (the girders'
    # Rayleigh damping against the constant ratio, a filter against 3 modes counted)
    assert fe.envelope[DEFLECTION].to_numpy() == pytest.approx(
        modal.envelope[DEFLECTION].to_numpy(), rel=0.01
    )
    assert fe.envelope[ACCELERATION].to_numpy() == pytest.approx(
        modal.envelope[ACCELERATION].to_numpy(), rel=0.02
    )
    assert (fe.envelope[ACCELERATION] <= fe.envelope[UNFILTERED]).all()
    assert fe.info["f1"] == pytest.approx(modal.info["f1"], rel=1e-4)
    assert fe.info["frequency_limit"] == pytest.approx(modal.info["frequency_limit"], rel=1e-4)


def test_the_dynamic_factor_divides_by_the_lines_static_deflection(bare):
    fe, _ = bare
    scenario = load_case("viaduct-hslm", BARE)
    train = load_trains.get("HSLM-A1", span=25.0)
    beam = moving_loads.static_peak(_right_span(scenario), _half(train), 12.5)
    assert fe.static["HSLM-A1"] == pytest.approx(beam, rel=1e-3)
    factor = next(c for c in fe.checks if "Phi_2" in c.name)
    assert factor.value == pytest.approx(fe.envelope[DEFLECTION].max() / beam, rel=1e-3)
    text = fe.summary()
    assert "low-passed" in text and "influence lines" in text


def test_the_interaction_model_runs_on_the_discrete_track(bare):
    a = assess("viaduct-hslm", "HSLM-A1", "300", BARE, model="interaction", map=1, progress=False)
    row, forces = a.envelope.iloc[0], bare[0].envelope.iloc[1]
    assert row["status"] == "ok" and row[CAR_BODY] > 0.0
    # the axles' masses and suspensions off resonance: measured 3.3 % below the moving
    # forces (the unsprung masses also roll onto the line from the rigid ground at the
    # abutment, which the run warns of)
    assert row[DEFLECTION] == pytest.approx(forces[DEFLECTION], rel=0.05)
    assert row[DEFLECTION] < forces[DEFLECTION]
    assert a.static["HSLM-A1"] == pytest.approx(bare[0].static["HSLM-A1"], rel=1e-12)


def test_continuous_girders_and_a_case_without_the_track_are_refused():
    with pytest.raises(ParameterError, match="continuous"):
        assess("viaduct-hslm", "HSLM-A1", "300", {"bridge.continuous": True}, progress=False)
    with pytest.raises(ParameterError, match="discrete track"):
        assess("hslm", "HSLM-A1", "300", model="moving-force-track", progress=False)
