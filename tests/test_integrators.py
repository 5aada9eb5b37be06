"""Time integration: RK4's order, Newmark, SciPy on the same right-hand side, dt limits, NaNs."""

import re

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import ttbis_core as tt
from ttbis_core import kernel
from ttbis_core import reference as ref

# the wheels leave the bridge onto the rigid approach at 300 km/h and the linear contact
# goes tensile for a moment; that is the model's documented limit, not these tests' subject
pytestmark = pytest.mark.filterwarnings("ignore::ttbis_core.ContactLossWarning")


def _order(errors):
    """Observed orders ``log2(e_k / e_{k+1})`` for step sizes halving."""
    errors = np.asarray(errors)
    return np.log2(errors[:-1] / errors[1:])


def _on_grid(frame, reference):
    """The reference history at the times of ``frame`` (a subset of its own times)."""
    return reference.reindex(frame.index, method="nearest", tolerance=1e-9)


def _max_rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


# --------------------------------------------------------------------------- order
def test_rk4_fourth_order_against_closed_form():
    """Moving force while it is on the span (smooth forcing): error vs Fryba's solution.

    Measured errors 1.5e-7, 9.8e-9, 6.0e-10 m: orders 3.94 and 4.02.
    """
    errors = []
    for dt in (2e-3, 1e-3, 5e-4):
        sc = tt.load_case("moving-force", {"dt": dt, "duration": 0.8})
        sc = tt.with_overrides(sc, {"output_every": round(4e-3 / dt)})
        frame = tt.simulate(sc).frame
        exact = ref.fryba_midspan(sc, frame.index.to_numpy())
        errors.append(np.max(np.abs(frame["bridge.mid"].to_numpy() - exact)))
    assert np.all((_order(errors) > 3.7) & (_order(errors) < 4.3))
    assert errors[-1] < 1e-9


PAPER_CHANNELS = ("car0.bounce", "car0.bounce.acc", "bridge.right.mid", "wheelset0.1.bounce")


def test_rk4_fourth_order_on_paper_case(smooth_paper):
    """The 3-D case with track on a smooth track, 0.5 s, against dt = 2.5e-5 s.

    Measured orders 3.99-4.03 on every channel below (dt 4e-4, 2e-4, 1e-4 s). With
    the irregularity on, the linearly interpolated profile has a kink every 0.3 ms
    at this speed and the order is not 4; the default dt is justified by the
    peak-convergence test below instead.
    """
    base = tt.with_overrides(smooth_paper, {"duration": 0.5})
    fine = tt.simulate(tt.with_overrides(base, {"dt": 2.5e-5, "output_every": 16})).frame
    errors = {name: [] for name in PAPER_CHANNELS}
    for dt in (4e-4, 2e-4, 1e-4):
        sc = tt.with_overrides(base, {"dt": dt, "output_every": round(4e-4 / dt)})
        frame = tt.simulate(sc).frame
        ref_frame = _on_grid(frame, fine)
        for name in PAPER_CHANNELS:
            errors[name].append(_max_rel(frame[name], ref_frame[name]))
    for name, err in errors.items():
        order = _order(err)
        assert np.all((order > 3.7) & (order < 4.3)), (name, err, order)


def test_newmark_second_order_against_closed_form():
    errors = []
    for dt in (1e-3, 5e-4, 2.5e-4):
        sc = tt.load_case("moving-force", {"dt": dt, "duration": 0.8, "method": "newmark"})
        sc = tt.with_overrides(sc, {"output_every": round(2e-3 / dt)})
        frame = tt.simulate(sc).frame
        exact = ref.fryba_midspan(sc, frame.index.to_numpy())
        errors.append(np.max(np.abs(frame["bridge.mid"].to_numpy() - exact)))
    order = _order(errors)
    assert np.all((order > 1.8) & (order < 2.2)), order


# --------------------------------------------------------------------------- cross checks
@pytest.mark.parametrize("with_track", [True, False], ids=["TTBIS", "TBI"])
def test_rk4_and_newmark_agree_on_paper_case(paper, with_track):
    """Measured: 1.1e-7 (car body), 1.6e-7 / 2.2e-7 (bridge), 9e-5 (car body acceleration)."""
    base = tt.with_overrides(paper, {"with_track": with_track, "duration": 1.0})
    rk4 = tt.simulate(base).frame
    newmark = tt.simulate(
        tt.with_overrides(base, {"method": "newmark", "dt": 1e-4, "output_every": 10})
    ).frame
    newmark = _on_grid(rk4, newmark)
    assert len(newmark.dropna()) == len(rk4)
    for name in ("car0.bounce", "bridge.right.mid", "bridge.left.mid", "car0.pitch"):
        assert _max_rel(newmark[name], rk4[name]) < 5e-3
        assert _max_rel(newmark[name], rk4[name]) < 1e-5
    assert _max_rel(newmark["car0.bounce.acc"], rk4["car0.bounce.acc"]) < 1e-3


def _channel(system, Y, name):
    """A channel of the state history computed from the DOF names (not the model's probes)."""
    if name in system.names:
        return Y[system.names.index(name)]
    beam = name.rsplit(".", 1)[0]  # bridge.right.mid -> bridge.right
    dofs = [i for i, dof in enumerate(system.names) if dof.startswith(beam + ".q")]
    shape = np.sin(np.arange(1, len(dofs) + 1) * np.pi / 2)
    return shape @ Y[dofs]


def test_solve_ivp_on_public_rhs_matches_simulate(paper):
    """SciPy's DOP853 on ``System.rhs`` (the reference path) against the compiled RK4.

    0.3 s of the shipped paper case (irregularity on) at its default dt. Measured:
    7.9e-9 on the car body, 3.6e-8 on the girder, 5.6e-6 on the rail.
    """
    sc = tt.with_overrides(paper, {"duration": 0.3})
    system = tt.assemble(sc)
    frame = tt.simulate(sc).frame
    t = frame.index.to_numpy()
    sol = solve_ivp(
        system.rhs,
        (0.0, system.t_end),
        system.x0,
        method="DOP853",
        rtol=1e-10,
        atol=1e-12,
        t_eval=t,
    )
    assert sol.success
    for name, tol in (("car0.bounce", 1e-6), ("bridge.right.mid", 1e-6), ("rail.right.mid", 1e-4)):
        assert _max_rel(frame[name].to_numpy(), _channel(system, sol.y, name)) < tol, name


def test_compiled_rk4_equals_rk4_on_public_rhs(paper):
    """The compiled RK4 evaluates the contact geometry once per time level and shares it
    between stages; textbook RK4 on ``System.rhs`` (geometry recomputed at every stage)
    must give the same states. 40 steps, the leading wheelset 1.7 m onto the span,
    irregularity on. Measured: 1.6e-17 relative; the mid-step geometry in stage 4 instead
    would give 7e-3."""
    steps = 40
    sc = tt.with_overrides(paper, {"duration": steps * paper.dt, "output_every": 1})
    system = tt.assemble(sc)
    frame = tt.simulate(sc).frame
    X, dt = system.x0.copy(), sc.dt
    for n in range(steps):
        t = n * dt
        k1 = system.rhs(t, X)
        k2 = system.rhs(t + dt / 2, X + dt / 2 * k1)
        k3 = system.rhs(t + dt / 2, X + dt / 2 * k2)
        k4 = system.rhs(t + dt, X + dt * k3)
        X = X + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    vehicle = [name for name in system.names if name in frame.columns]
    ours = frame[vehicle].iloc[-1].to_numpy()
    textbook = X[[system.names.index(name) for name in vehicle]]
    assert len(vehicle) == 31
    assert np.max(np.abs(ours - textbook)) < 1e-12 * np.max(np.abs(textbook))


def test_wheelset_twins_share_mode_shapes_exactly(paper_system):
    """The left wheel of each wheelset reuses the right wheel's mode shapes: same values
    bit for bit as evaluating them itself, on and off the span."""
    system = paper_system
    inputs = system.kernel_inputs()
    contacts = inputs.contacts
    twins = contacts.twin
    assert np.count_nonzero(twins >= 0) == 4
    alone = contacts._replace(twin=np.full_like(twins, -1))
    speed = system.scenario.speed
    for t in np.linspace(0.0, system.t_end, 13):
        shared = kernel.geometry_buffers(contacts)
        separate = kernel.geometry_buffers(contacts)
        kernel.geometry(t, speed, contacts, inputs.profile, shared)
        kernel.geometry(t, speed, alone, inputs.profile, separate)
        for a, b in zip(shared, separate, strict=True):
            np.testing.assert_array_equal(a, b)


# --------------------------------------------------------------------------- default dt
@pytest.mark.parametrize("with_track", [True, False], ids=["TTBIS", "TBI"])
def test_default_dt_is_converged(paper, with_track):
    """The shipped dt: peaks of a 10 s passage within 0.1 % of dt / 4 (measured <= 2e-5)."""
    sc = tt.with_overrides(paper, {"with_track": with_track})
    coarse = tt.simulate(sc, history=False).peaks()
    fine = tt.simulate(tt.with_overrides(sc, {"dt": sc.dt / 4}), history=False).peaks()
    names = ["car0.bounce", "car0.bounce.acc", "car0.pitch", "bridge.right.mid", "bridge.left.mid"]
    for name in names:
        assert abs(coarse[name] / fine[name] - 1) < 1e-3, name
    assert sc.duration == 10.0 and sc.dt <= tt.assemble(sc).rk4_limit


# --------------------------------------------------------------------------- stability
def test_unstable_dt_is_refused_with_the_limit(paper):
    system = tt.assemble(paper)
    limit = system.rk4_limit
    assert 5e-4 < limit < 2e-3  # measured 9.59e-4 s, set by the wheels on the rails
    above = tt.with_overrides(paper, {"dt": limit * 1.01, "duration": 0.05})
    with pytest.raises(tt.UnstableTimeStepError) as info:
        tt.simulate(above)
    message = str(info.value)
    assert f"{limit:.3g}" in message and "newmark" in message
    below = tt.with_overrides(paper, {"dt": limit * 0.999, "duration": 0.05})
    res = tt.simulate(below)
    assert np.isfinite(res.peaks()).all()


def test_rk4_runs_accurately_just_below_its_limit(smooth_paper):
    """At 0.98 of the limit a 1 s passage stays bounded and close to the default dt's."""
    sc = tt.with_overrides(smooth_paper, {"duration": 1.0})
    limit = tt.assemble(sc).rk4_limit
    ok = tt.simulate(tt.with_overrides(sc, {"dt": 0.98 * limit})).peaks()
    good = tt.simulate(sc).peaks()
    assert ok["car0.bounce"] == pytest.approx(good["car0.bounce"], rel=1e-3)


def test_divergence_names_time_and_channel(paper, monkeypatch):
    """With the limit check defeated, dt = 3x the limit blows up and stops the run."""
    limit = tt.assemble(paper).rk4_limit
    sc = tt.with_overrides(paper, {"dt": 3 * limit, "duration": 1.0})
    monkeypatch.setattr(tt.System, "rk4_limit", property(lambda self: 1.0))
    with pytest.raises(tt.DivergenceError) as info:
        tt.simulate(sc)
    message = str(info.value)
    match = re.search(r"t = ([0-9.eE+-]+) s", message)
    assert match and 0 < float(match.group(1)) < 1.0
    channels = tt.assemble(sc).channels
    assert any(name in message for name in channels)


def test_newmark_is_stable_beyond_rk4_limit(paper):
    limit = tt.assemble(paper).rk4_limit
    sc = tt.with_overrides(paper, {"dt": 3 * limit, "duration": 0.3, "method": "newmark"})
    assert np.isfinite(tt.simulate(sc).peaks()).all()
