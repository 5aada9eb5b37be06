"""The Eurocode check on the discrete track: influence lines, the runs' length, the envelope.

The finite-element path of :func:`ttbis_core.assess.assess` (``moving-force-track``, and
``interaction`` on a discrete-track case) is checked against the exact modal solution of
the bare span (:mod:`ttbis_core.moving_loads`, which shares no code with the line): on a
track made stiff and massless, with the rails hinged at the abutments, no approach and the
run started at rest (the modal solution's bridge is at rest when the first axle enters).
"""

import warnings

import numpy as np
import pytest

from ttbis_core import deck_acceleration, load_case, load_trains, moving_loads
from ttbis_core.assess import (
    ACCELERATION,
    CAR_BODY,
    DECK_STEPS,
    DEFLECTION,
    UNFILTERED,
    _without_coarse_step,
    assess,
)
from ttbis_core.errors import ParameterError
from ttbis_core.line import build_line
from ttbis_core.line.influence import influence_line, static_peak
from ttbis_core.params import Span
from ttbis_core.reference_continuous import two_span_response
from ttbis_core.registry import model_part
from ttbis_core.simulate import _check_discrete_accuracy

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


def test_the_static_peak_is_the_largest_of_the_exact_influence_line_on_a_dense_grid():
    # the search reads a table first, then the exact influence line: against a brute-force
    # maximum over every position of the train 2 mm apart, read exactly
    _, line = _line({"bridge.spans": 2, "track.approach": 10.0})
    positions, loads = np.array([0.0, 3.0, 16.5, 19.5]), np.array([1.7e5, 1.7e5, 1.9e5, 1.9e5])
    probe = "bridge.left.span2.mid"
    front = np.arange(line.x_nodes[0], line.x_nodes[-1] + positions[-1], 2e-3)
    axles = front[:, None] - positions[None, :]
    response = influence_line(line, probe, axles.ravel()).reshape(axles.shape) @ loads
    dense = np.abs(response).max()
    ours = static_peak(line, probe, positions, loads)
    assert dense <= ours <= dense * (1 + 1e-6)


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
    # measured at assess's step: deflection +0.39 % / 0.00 %, acceleration -0.09 % / -0.79 %
    # (at 1e-4 s: +0.44 % / 0.00 %, -0.12 % / -1.07 %; the girders' Rayleigh damping against
    # the constant ratio, a filter against 3 modes counted)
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


@pytest.mark.parametrize(
    "model, columns",
    [
        ("moving-force-track", (DEFLECTION, ACCELERATION)),
        ("interaction", (DEFLECTION, ACCELERATION, CAR_BODY)),
    ],
)
def test_the_load_trains_take_a_step_of_the_frequency_limit_and_agree_with_the_fine_one(
    model, columns
):
    # the default track, 2 spans: HSLM-A1 at its resonance (235 km/h) and off it (420 km/h),
    # at assess's own step against the discrete track's general 1e-4 s, every step stored;
    # measured, moving forces: -0.04 % / -0.01 % (deflection), -0.07 % / -0.27 % (low-passed
    # acceleration); interaction: 0.00 % / -0.01 %, +0.03 % / -0.16 %, car body -0.09 % / +0.01 %
    spans = {"bridge.spans": 2, "track.approach": 20.0}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        own = assess(
            "viaduct-hslm", "HSLM-A1", "235,420", spans, model=model, map=1, progress=False
        )
    told = [str(w.message) for w in caught if "runs gave warnings" in str(w.message)]
    left = int((own.envelope["warnings"] != "").sum())
    assert told == ([f"{left} of 2 runs gave warnings (see the warnings column)"] if left else [])
    fine = assess(
        "viaduct-hslm",
        "HSLM-A1",
        "235,420",
        {**spans, "dt": 1e-4, "output_every": 1},
        model=model,
        map=1,
        progress=False,
    )
    f_limit = own.info["frequency_limit"]
    assert any(f"1/{DECK_STEPS} of the period of {f_limit:.1f} Hz" in n for n in own.info["notes"])
    assert any("the user's" in n for n in fine.info["notes"])
    for column in columns:
        tolerance = 0.001 if column == DEFLECTION else 0.005
        assert own.envelope[column].to_numpy() == pytest.approx(
            fine.envelope[column].to_numpy(), rel=tolerance
        )
    assert not own.envelope["warnings"].str.contains("coarser than").any()  # assess's own step


def test_only_the_step_warning_is_dropped_from_a_runs_warnings():
    # the warning as simulate words it and the sweep records it (category: message, joined)
    scenario = load_case("viaduct-hslm", {"dt": 6e-4})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        _check_discrete_accuracy(scenario)
    (step,) = [f"{w.category.__name__}: {' '.join(str(w.message).split())}" for w in caught]
    assert step.startswith("AccuracyWarning: dt = 0.0006 s is coarser than")
    for text, left in (
        (step, ""),
        (f"UserWarning: a; {step}", "UserWarning: a"),
        (f"{step}; UserWarning: b", "UserWarning: b"),
        (f"UserWarning: a; {step}; UserWarning: b", "UserWarning: a; UserWarning: b"),
        (float("nan"), ""),
    ):
        assert _without_coarse_step(text) == left


def test_a_coarse_step_of_the_users_is_warned_of():
    coarse = assess(
        "viaduct-hslm",
        "HSLM-A1",
        "420",
        {"bridge.spans": 2, "track.approach": 20.0, "dt": 1e-3, "output_every": 1},
        model="moving-force-track",
        map=1,
        progress=False,
    )
    assert "coarser than" in coarse.envelope["warnings"].iloc[0]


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


def _two_span_reference(scenario, train, speed, zeta, f_limit, fs):
    """The largest mid-span deflection and low-passed acceleration of both girders, each
    continuous over two spans under half of every axle, by the modal reference."""
    L, deflection, acceleration = scenario.bridge.length, 0.0, 0.0
    tail = 2.0 / (np.pi / (2 * L**2) * np.sqrt(scenario.bridge.right.EI / scenario.bridge.right.mu))
    times = np.arange(0.0, (2 * L + train.positions[-1]) / speed + tail, 1.0 / fs)
    for side in ("right", "left"):
        g = getattr(scenario.bridge, side)
        # the line's Rayleigh damping: zeta at f1 and at max(30 Hz, 1.5 f1, 9 f1)
        f1 = np.pi / (2 * L**2) * np.sqrt(g.EI / g.mu)
        w1, w2 = 2 * np.pi * f1, 2 * np.pi * max(30.0, 9 * f1)
        w, a, _ = two_span_response(
            L,
            g.EI,
            g.mu,
            2 * zeta * w1 * w2 / (w1 + w2),
            2 * zeta / (w1 + w2),
            train.positions,
            0.5 * train.loads,
            speed,
            [L / 2, 1.5 * L],
            times,
            modes=6,  # to 40 Hz: the filter's gain is 0.003 at the seventh (58 Hz)
        )
        low = deck_acceleration.design(f_limit, fs)
        deflection = max(deflection, np.abs(w).max())
        acceleration = max(acceleration, max(np.abs(low.apply(c)).max() for c in a.T))
    return deflection, acceleration


def test_continuous_girders_on_a_bare_track_are_the_two_span_modal_reference():
    # two spans continuous over the middle support, against the exact modes of the
    # continuous beam integrated by SciPy (ttbis_core.reference_continuous); measured at
    # 235 / 300 km/h: deflection +0.02 % / -0.03 %, low-passed acceleration -0.17 % / +1.22 %
    overrides = {**BARE, "bridge.spans": 2, "bridge.continuous": True}
    a = assess(
        "viaduct-hslm",
        "HSLM-A1",
        "235,300",
        overrides,
        model="moving-force-track",
        map=1,
        progress=False,
    )
    assert (a.envelope["status"] == "ok").all()
    assert any("2 continuous span(s)" in n for n in a.info["notes"])
    assert a.info["frequency_limit"] == 30.0  # f3 of the continuous girder: 14.5 Hz
    scenario = load_case("viaduct-hslm", overrides)
    train = load_trains.get("HSLM-A1", span=25.0)
    fs = DECK_STEPS * a.info["frequency_limit"]
    for _, row in a.envelope.iterrows():
        deflection, acceleration = _two_span_reference(
            scenario, train, row["speed"], a.info["damping"], a.info["frequency_limit"], fs
        )
        assert row[DEFLECTION] == pytest.approx(deflection, rel=0.01)
        assert row[ACCELERATION] == pytest.approx(acceleration, rel=0.02)


def test_the_fast_path_refuses_continuous_girders_and_the_track_model_a_case_without_track():
    with pytest.raises(ParameterError, match="continuous"):
        assess("viaduct-hslm", "HSLM-A1", "300", {"bridge.continuous": True}, progress=False)
    with pytest.raises(ParameterError, match="discrete track"):
        assess("hslm", "HSLM-A1", "300", model="moving-force-track", progress=False)
