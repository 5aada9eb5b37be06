"""The discrete track as a part of the model: parameters, refusals, start, outputs."""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pytest

import ttbis_core as tt
from ttbis_core.coupled import START_MARGIN, CoupledSystem
from ttbis_core.errors import ParameterError
from ttbis_core.model import WHEEL_LOADS
from ttbis_core.params import MovingForce
from ttbis_core.parts.discrete_track import transition_table
from ttbis_core.registry import kinds, model_part

#: a coarse, short run on smooth rails for the tests that are not about convergence
COARSE = {"irregularity": False, "track.elements_per_spacing": 2, "dt": 2e-4, "output_every": 1}


def _run(overrides):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return tt.simulate(tt.load_case("discrete", {**COARSE, **overrides}))


def test_the_paper_case_keeps_the_paper_track():
    sc = tt.load_case("paper")
    assert sc.track.model == "paper" and sc.bridge.spans == 1 and not sc.bridge.continuous
    assert model_part(sc).kind == "paper"
    assert set(kinds("track")) == {"paper", "discrete"}
    discrete = tt.load_case("discrete")
    assert model_part(discrete).kind == "discrete"
    assert discrete.track.kp == sc.track.kp and discrete.vehicle == sc.vehicle  # shared files


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"method": "rk4"}, "set method = 'newmark'"),
        ({"with_track": False}, "set with_track = true"),
        ({"track.rail_theory": "timoshenko"}, "rail_kGA"),
    ],
)
def test_a_scenario_the_discrete_track_cannot_take_is_refused(overrides, message):
    with pytest.raises(ParameterError, match=message):
        tt.load_case("discrete", overrides)


def test_several_spans_need_the_discrete_track():
    with pytest.raises(ParameterError, match="needs track.model = 'discrete'"):
        tt.load_case("paper", {"bridge.spans": 3})
    assert tt.load_case("discrete", {"bridge.spans": 3}).bridge.spans == 3


def test_a_vehicle_or_bridge_that_cannot_use_the_track_is_refused():
    sc = tt.load_case("discrete")
    with pytest.raises(ParameterError, match="needs a 3-D vehicle"):
        replace(sc, vehicle=MovingForce(force=1e5), contact=None)
    span = tt.load_case("biggs").bridge
    with pytest.raises(ParameterError, match="needs a bridge of kind two-beams"):
        replace(sc, bridge=span)


def test_the_train_starts_on_the_approach_in_static_equilibrium():
    """Crawling on smooth rails nothing moves: the start is the coupled static solution."""
    result = _run({"speed": 0.01, "duration": 0.1})
    frame, sc = result.frame, result.scenario
    car = sc.vehicle.car
    length = 2 * (car.bogie_semi_spacing + car.axle_semi_spacing)
    x0 = -sc.track.approach + START_MARGIN + length
    assert result.info["x_start"] == pytest.approx(x0) and x0 < 0
    assert frame["position"].iloc[0] == pytest.approx(x0)
    assert frame["position"].iloc[-1] == pytest.approx(x0 + 0.01 * 0.1)
    forces = frame.filter(regex=WHEEL_LOADS)
    weight = sum(c.preload for c in tt.assemble(tt.load_case("paper")).contacts)
    assert forces.iloc[0].sum() == pytest.approx(weight, rel=1e-12)  # the train's weight
    assert (forces - forces.iloc[0]).abs().max().max() < 1e-5 * forces.iloc[0].min()
    assert (frame["car0.bounce"] - frame["car0.bounce"].iloc[0]).abs().max() < 1e-9
    # on the flexible approach the car sits lower than on rigid track, by the rail's deflection
    assert 0 < frame["rail0.1.right"].iloc[0] < frame["car0.bounce"].iloc[0] < 2e-3


def test_outputs_are_declared_with_the_paper_model_names():
    result = _run({"duration": 0.01, "bridge.spans": 2})
    names = set(result.frame.columns)
    paper = tt.assemble(tt.load_case("paper")).channels
    shared = [c for c in paper if not c.startswith(("rail.", "sleeper."))]
    shared = [c for c in shared if not (c.startswith("bridge.") and c.endswith(".acc"))]
    # the wheels' lateral forces too, on smooth rails as with lateral profiles (below)
    assert any(c.endswith(".lateral") for c in shared)
    assert set(shared) <= names
    for side in ("right", "left"):
        assert {f"rail.{side}.mid", f"sleeper.{side}.mid", f"ballast.{side}.max"} <= names
        assert {f"bridge.{side}.span1.mid", f"bridge.{side}.span2.mid.acc"} <= names
        assert f"rail.{side}.mid.acc" not in names  # not converged: not reported
    assert {"rail0.1.right", "rail0.4.left", "position"} <= names
    assert [c.name for c in result.outputs] == list(result.frame.columns)
    assert result.output("ballast.right.max").unit == "N"
    assert result.output("position").unit == "m"


def test_the_transition_table_steps_at_the_abutments():
    track = replace(tt.load_case("discrete").track, transition_length=10.0, transition_kf=3e8)
    table = transition_table(track, 50.0)
    xs = [x for x, _ in table]
    assert xs == sorted(xs) and len(set(xs)) == len(xs)
    k = dict(table)
    assert k[-10.0] == k[0.0] == k[50.0] == k[60.0] == track.kf
    transition = {"track.transition_length": 10.0, "track.transition_kf": 3e8}
    line = CoupledSystem(tt.load_case("discrete", {**COARSE, **transition})).line
    ks = line.subgrade_k
    behind = (line.sleeper_x > -10.0) & (line.sleeper_x < 0.0)
    assert np.all(ks[behind] > track.kf) and ks[behind].max() == pytest.approx(3e8, rel=0.05)
    assert transition_table(tt.load_case("discrete").track, 50.0) == ()


def test_a_history_too_large_for_memory_is_refused_before_the_run():
    sc = tt.load_case("discrete", {**COARSE, "duration": 1e4})
    with pytest.raises(tt.TooLargeError, match="output_every"):
        tt.simulate(sc)


@pytest.mark.parametrize("case", ["paper", "discrete", "viaduct"])
def test_each_track_part_draws_its_line(case):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ttbis_core.discrete_plot import line_schematic

    fig = line_schematic(tt.load_case(case))
    assert fig.axes[0].lines or fig.axes[0].collections
    plt.close(fig)


def test_a_run_beyond_the_time_budget_is_refused_before_it_starts():
    sc = tt.load_case("discrete", {**COARSE, "duration": 100.0, "output_every": 1000})
    with pytest.raises(tt.TooLargeError, match="budget"):
        tt.simulate(sc, max_seconds=1.0)


def test_a_timoshenko_rail_adds_its_shear_deflection_under_the_wheels():
    """UIC60's shear rigidity (kappa G A about 2.5e8 N) lowers the rail under each wheel.

    Measured over the first 0.3 s: rail under wheel 0.1 +33 um (+0.6 %), car body +34 um, the
    girder unchanged (2e-5), the contact force +4.8 %, the most loaded sleeper's ballast +11 %.
    """
    eb = _run({"duration": 0.3}).peaks()
    shear = {"duration": 0.3, "track.rail_theory": "timoshenko", "track.rail_kGA": 2.5e8}
    tim = _run(shear).peaks()
    assert tim["bridge.right.mid"] == pytest.approx(eb["bridge.right.mid"], rel=1e-3)
    under = tim["rail0.1.right"] - eb["rail0.1.right"]
    assert 1e-5 < under < 1e-4
    assert tim["car0.bounce"] - eb["car0.bounce"] == pytest.approx(under, rel=0.2)
    assert 1.0 < tim["contact0.1.right"] / eb["contact0.1.right"] < 1.1


def test_continuous_girders_deflect_less_than_simply_supported_spans():
    viaduct = {"bridge.spans": 3, "track.approach": 25.0, "bridge.length": 20.0, "duration": 0.45}
    simple = _run(viaduct).peaks()
    continuous = _run({**viaduct, "bridge.continuous": True}).peaks()
    for j in (1, 2):
        name = f"bridge.right.span{j}.mid"
        assert 0 < continuous[name] < 0.8 * simple[name]


@pytest.mark.parametrize("overrides", [{"contact.lateral": "creep"}])
def test_what_the_discrete_track_did_not_model_runs_now(overrides):
    # (the Hertz contact, refused here before, runs now: tests/test_discrete_hertz.py; so
    # does the creep contact, refused before: tests/test_discrete_creep.py)
    with pytest.warns(UserWarning, match="above the linear critical speed"):  # it hunts
        result = tt.simulate(tt.load_case("discrete", {"duration": 0.01, **overrides}))
    assert np.all(np.isfinite(result.peaks())) and result.peaks()["contact0.1.right"] > 0


def test_a_spectrum_with_lateral_rail_profiles_runs_on_the_discrete_track():
    """Refused before (the rails move vertically only); now the lateral springs follow them.

    (tests/test_discrete_lateral.py shows what it computes.)
    """
    result = _run({"irregularity": True, "irregularity.spectrum": "german-high", "duration": 0.2})
    frame = result.frame
    assert result.scenario.irregularity.spectrum == "german-high"
    assert frame["car0.sway"].abs().max() > 0 and frame["contact0.1.right.lateral"].abs().max() > 0
    # with them the wheels' lateral forces, declared as the paper model declares them
    paper = tt.assemble(tt.load_case("paper"))
    lateral = [c for c in paper.outputs if c.name.endswith(".lateral")]
    assert len(lateral) == 8 and all(result.output(c.name) == c for c in lateral)


def test_a_sweep_leaves_discrete_runs_to_size_themselves(monkeypatch):
    """The paper model's size estimate says nothing of the line: a sweep does not refuse by it."""
    from ttbis_core.sweep import plan

    monkeypatch.setenv("TTBIS_MAX_SECONDS", "1")  # the paper-model estimate of a viaduct: 315 s
    base = tt.load_case("viaduct")
    with pytest.raises(tt.TooLargeError):
        tt.limits.check(base, True)  # what the plan would have refused it with
    (point,) = plan.plan(base, [{"speed": 80.0}], history=True)
    assert point.error is None


def test_a_step_coarser_than_the_convergence_study_warns():
    """Newmark runs at any step: a coarse one is said to be so, as RK4's accuracy check does."""
    from ttbis_core.simulate import discrete_accuracy_step

    sc = tt.load_case("discrete", {"duration": 0.01})
    assert discrete_accuracy_step(sc) == pytest.approx(1e-4)  # 300 km/h: 72 steps a sleeper
    fast = tt.with_overrides(sc, {"speed": 150.0})
    assert discrete_accuracy_step(fast) == pytest.approx(0.6 / (72 * 150.0), rel=0.02)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert tt.simulate(sc).info["converged"] is True
    with pytest.warns(tt.AccuracyWarning, match="coarser than the 0.0001 s"):
        coarse = tt.simulate(tt.with_overrides(sc, {"dt": 1e-3}))
    assert coarse.info["converged"] is False and coarse.info["accuracy_dt"] == pytest.approx(1e-4)
