"""The creep contact (``contact.lateral = "creep"``) on the discrete track (issue 12).

The rails are laterally rigid: Kalker's linear creep forces and the coned wheels'
gravitational stiffness act between each wheelset and its (profiled) rail, constant terms of
the vehicle's own ``K`` and ``C``, whose yaw coupling makes them non-symmetric. The step then
factors the vehicle by a banded LU and solves the wheels' system by a dense LU (both with
partial pivoting, :mod:`ttbis_core.coupled.band`). What is shown (measured on this machine,
the numbers in each test):

* the two LU solves against NumPy and SciPy on random non-symmetric systems (backward
  stable; the dense solves' answers to their condition); the LU path forced on the
  symmetric spring contact gives the Cholesky path's run (1.1e-9 of the peaks), with the
  Hertz law too;
* the start is in equilibrium: the first step's lateral accelerations are those of the
  profile moving under the wheels, proportional to the step (1.98 times at twice the step),
  1.9e-3 of what the profile's load would give on an unbalanced start;
* Newton's law on the outputs: the wheels' lateral forces sum to the vehicle's lateral
  inertia force at every stored step (1.1e-10; 4.6e-11 with the Hertz contact through 42
  lift-offs: the Newton of :mod:`ttbis_core.coupled.hertz` on the non-symmetric system);
* on a very stiff line the car body's sway, roll and yaw and the wheels' lateral forces
  follow the paper model's RK4 on rigid rails with creep (1.8e-5 and 3.2e-4 of their peaks);
* hunting: 10 % below the linear critical speed of :mod:`ttbis_core.stability` (59.8 m/s) a
  lateral bump's motion decays, 10 % above it grows at about the least damped mode's rate,
  and that run warns (``HuntingWarning``), as on the paper's track;
* german-low at the defaults (83.3 m/s, above the critical speed: it hunts): the car body's
  lateral acceleration and the wheels' lateral forces change by less than 4e-5 of their
  peaks at dt / 2 and with twice the elements per spacing.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest
from scipy import linalg, sparse
from test_discrete_lateral import (
    COARSE,
    COMPARED,
    COMPARED_FAST,
    LATERAL,
    LEFT,
    RIGHT,
    RIGID_RUN,
    SPECTRUM,
    VERY_STIFF,
    _differences,
    _flat,
    _frame,
    _masses,
    _peak,
    _profile_file,
    _rigid_frame,
)

import ttbis_core as tt
from ttbis_core import stability
from ttbis_core.coupled import CoupledSystem, band, integrate
from ttbis_core.coupled.system import rigid_variant
from ttbis_core.errors import HuntingWarning

CREEP = {"contact.lateral": "creep"}
HERTZ = {"contact.model": "hertz", "contact.stiffness": 0.0}
#: below the critical speed (59.8 m/s): the comparisons with the rigid track
BELOW = 50.0


# ------------------------------------------------------------------ the LU solves
def _banded(n, kl, ku, rng):
    """A random non-symmetric matrix of ``kl`` sub- and ``ku`` super-diagonals."""
    A = np.zeros((n, n))
    for d in range(-kl, ku + 1):
        if abs(d) < n:
            A += np.diag(rng.standard_normal(n - abs(d)), d)
    return A


@pytest.mark.parametrize(
    ("n", "kl", "ku"),
    [(30, 3, 5), (40, 7, 2), (25, 4, 0), (25, 0, 4), (12, 0, 0), (6, 9, 9), (63, 19, 19)],
)
def test_the_banded_lu_solves_as_a_dense_solve(n, kl, ku):
    """Random entries, no diagonal dominance: the row interchanges are needed and taken.

    Measured: residuals 1e-16 of ``|A| |y|``, the dense solve's answer to 1e-16 of the
    matrix's condition number.
    """
    rng = np.random.default_rng(n + 10 * kl + 100 * ku)
    A = _banded(n, kl, ku, rng)
    lower, got_kl, got_ku = band.general_band(sparse.csr_matrix(A))
    assert (got_kl, got_ku) == (min(kl, n - 1), min(ku, n - 1))
    factors, pivots = band.lu_band_factor(lower, got_kl)
    for _ in range(3):
        x = rng.standard_normal(n)
        got = x.copy()
        band.lu_band_solve(factors, pivots, got_kl, got)
        expected = np.linalg.solve(A, x)
        # backward stable (a small residual), and the dense solve's answer to its condition
        assert np.max(np.abs(A @ got - x)) <= 1e-13 * np.max(np.abs(A) @ np.abs(got))
        error = np.max(np.abs(got - expected)) / np.max(np.abs(expected))
        assert error <= 1e-14 * np.linalg.cond(A)
    assert np.any(pivots != np.arange(n)) or kl == 0


def test_a_singular_band_is_refused_with_its_pivot():
    A = np.diag([1.0, 2.0, 0.0, 3.0])
    with pytest.raises(tt.ParameterError, match="singular \\(pivot 2 of 4\\)"):
        band.lu_band_factor(band.general_band(sparse.csr_matrix(A))[0], 0, "test matrix")


@pytest.mark.parametrize("m", [1, 2, 5, 16, 64])
def test_the_dense_lu_solves_as_scipy(m):
    rng = np.random.default_rng(m)
    A = rng.standard_normal((m, m))
    x = rng.standard_normal(m)
    got = x.copy()
    assert band.lu_solve(A.copy(), got)
    expected = linalg.lu_solve(linalg.lu_factor(A), x)
    assert np.max(np.abs(got - expected)) <= 1e-12 * np.max(np.abs(expected))
    assert np.max(np.abs(got - np.linalg.solve(A, x))) <= 1e-12 * np.max(np.abs(expected))
    assert not band.lu_solve(np.zeros((m, m)), np.ones(m))


@pytest.mark.parametrize("law", ["linear", "hertz"])
def test_the_lu_path_on_a_symmetric_vehicle_is_the_cholesky_path(monkeypatch, law):
    """The spring contact's run by the non-symmetric path equals its symmetric run.

    The path is forced (``CoupledSystem.symmetric`` False): the vehicle factored by the
    banded LU, the wheels' system assembled in full and solved by LU (or by the Hertz
    Newton on the full matrix); fra-5, 0.3 s. Measured: accelerations 1.1e-9 of their
    peaks, every other channel 3e-10 (linear and Hertz alike): rounding, amplified by the
    Woodbury correction, which cancels most of ``z`` under the stiff contacts (``k`` about
    1e3 times the vehicle's own stiffness).
    """
    contact = HERTZ if law == "hertz" else {}
    overrides = {**COARSE, **SPECTRUM, **contact, "duration": 0.3}
    symmetric = _frame(overrides)
    monkeypatch.setattr(CoupledSystem, "symmetric", property(lambda self: False))
    forced = _frame(overrides)
    for name in symmetric.columns:
        scale = _peak(symmetric[name]) + 1e-30
        assert _peak(forced[name] - symmetric[name]) <= 1e-8 * scale, name


# ------------------------------------------------------------------ the run with creep
def test_the_creep_start_is_in_equilibrium_with_a_lateral_profile(tmp_path):
    """The static state at ``t = 0`` is that of the non-symmetric creep stiffness: no jump.

    Lateral profiles alone (sums of sines, 3.5 mm), the car on the bridge at 50 m/s, less a
    flat-profile run. Without the profile in the static state the first step would carry
    its load unbalanced (``M^-1 g r_y``: the longitudinal creep's yaw moment on the
    wheelsets, 8.0 rad/s^2 here) whatever the step; what it carries is the profile moving
    under the wheels over one step, proportional to the step (measured 1.5e-2 rad/s^2 at
    1e-4 s, 1.9e-3 of the unbalanced start, 1.98 times that at 2e-4 s). At rest at
    ``t = 0`` the wheels' lateral forces sum to 0 (1e-14 of their largest, 350 N). Without
    lateral profiles (the flat run) the first step's sway and yaw accelerations are 1.3e-3
    (m/s^2, rad/s^2), 1.7e-4 of it.
    """
    profile = _profile_file(tmp_path / "lateral.csv", RIGHT, LEFT)
    first, smooth = {}, {}
    for dt in (2e-4, 1e-4):
        # the static state at rest, the subject here (the default start adds its motion)
        run = {**COARSE, **CREEP, "dt": dt, "speed": BELOW, "duration": 2 * dt}
        run["track.start"] = "rest"
        frame = _frame({**run, **profile}, x_start=30.0)
        plain = _frame({**run, **_flat(tmp_path)}, x_start=30.0)
        acc = frame.filter(regex=r"\.acc$")
        first[dt] = _peak((acc - plain[acc.columns]).iloc[1])
        smooth[dt] = _peak(plain.filter(regex=r"\.(sway|yaw)\.acc$").iloc[1])
        forces = (frame[LATERAL] - plain[LATERAL]).iloc[0]
        assert _peak(forces) > 100.0  # the profile loads the wheels
        assert abs(forces.sum()) < 1e-9 * _peak(forces)
    system = CoupledSystem(tt.load_case("discrete", {**run, **profile}), x_start=30.0)
    mass = system.M.diagonal()
    unbalanced = _peak(system.lateral_loads @ system.lateral_roughness(0.0) / mass)
    assert unbalanced > 1.0  # rad/s^2: what an unbalanced start would be
    assert first[1e-4] < 1e-2 * unbalanced
    assert smooth[1e-4] < 1e-3 * unbalanced  # without lateral profiles: nothing either
    assert first[2e-4] / first[1e-4] == pytest.approx(2.0, rel=0.05)


#: a cosine weld dip 1.5 mm deep over 0.5 m at x = 10 m: the Hertz wheels lift off
WELD = {
    **HERTZ,
    "irregularity.weld_depth": 1.5e-3,
    "irregularity.weld_wavelength": 0.5,
    "irregularity.weld_x": 10.0,
}


@pytest.mark.parametrize("law", ["linear", "hertz"])
def test_with_creep_the_wheels_lateral_forces_are_the_vehicles_lateral_inertia_force(law):
    """Newton's law on the outputs: ``sum_c Y_c = sum_b m_b y_b''`` at every stored step.

    The creep forces and the gravitational stiffness are the only lateral forces on the
    vehicle from outside; fra-5, 0.5 s. Linear contact at 50 m/s: measured 1.1e-10 of the
    peak (6.7e4 N). Hertz contact at 83.3 m/s (hunting) with a weld dip on top: the wheels
    lift off 42 times, and the creep forces of the flying wheels are held as the linear
    creep model holds them (from the static loads): 4.6e-11 of the peak (1.1e6 N).
    """
    extra = WELD if law == "hertz" else {"speed": BELOW}
    overrides = {**COARSE, **SPECTRUM, **CREEP, **extra, "duration": 0.5}
    sc = tt.load_case("discrete", overrides)
    system = CoupledSystem(sc)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # hunting at 83.3 m/s
        _, (Y, *_), info = integrate(sc, system=system)
    frame = pd.DataFrame(Y, columns=system.channels)
    inertia = sum(m * frame[f"{b}.sway.acc"] for b, m in _masses(sc).items())
    forces = frame[LATERAL].sum(axis=1)
    assert _peak(inertia) > 1e4
    assert _peak(forces - inertia) < 1e-6 * _peak(inertia)
    if law == "hertz":
        assert info["losses"][1] > 0  # the wheels lift off


def test_with_creep_on_a_very_stiff_line_the_car_moves_as_on_rigid_rails():
    """The discrete track with creep tends to the paper model's RK4 on rigid rails with creep.

    fra-5 (vertical and lateral) at 50 m/s (below the critical speed), 0.6 s, dt = 1e-4 s,
    the first axle at the bridge entrance. Measured, as fractions of the rigid run's peaks:
    very stiff line (pads, ballast, subgrade, girders x 1e4, rail EI x 100): sway, roll,
    yaw 6.6e-6, 1.8e-5, 5.0e-6; their accelerations 2.9e-5, 1.2e-4, 1.8e-5; lateral forces
    at most 3.2e-4 (the tolerances, 1e-4 and 1e-3, those of the spring contact's test:
    what is left is the stiff line's residual vertical flexibility, which moves the wheels'
    contact points through their roll, not the integrators: at dt = 5e-5 s for both runs
    the differences change by less than 3 %). On the reference track: sway, roll, yaw
    0.020, 0.040, 0.021.
    """
    run = {**RIGID_RUN, **CREEP, "speed": BELOW}
    reference = _rigid_frame(run)
    stiff = _frame({**run, **VERY_STIFF}, x_start=0.0)
    slow = _differences(stiff, reference, COMPARED)
    fast = _differences(stiff, reference, COMPARED_FAST)
    assert max(slow.values()) < 1e-4, slow
    assert max(fast.values()) < 1e-3, fast
    flexible = _differences(_frame(run, x_start=0.0), reference, COMPARED)
    assert all(flexible[n] > 20 * slow[n] for n in COMPARED), flexible


# ------------------------------------------------------------------ hunting
def _bump(x):
    """A lateral cosine bump of both rails: 1 mm over 2 m from x = 10 m (past the fade-in)."""
    s = np.clip((x - 10.0) / 2.0, 0.0, 1.0)
    return 0.5e-3 * (1.0 - np.cos(2.0 * np.pi * s))


def _envelope_rate(frame, dt, channel, start, stop, window=0.1):
    """Least-squares growth rate (1/s) of a channel's peaks per ``window`` over a span."""
    t = np.arange(len(frame)) * dt
    values = np.abs(frame[channel].to_numpy())
    starts = np.arange(start, stop - 1e-9, window)
    peaks = [values[(t >= a) & (t < a + window)].max() for a in starts]
    return float(np.polyfit(starts, np.log(peaks), 1)[0]), peaks


def test_a_lateral_bump_decays_below_the_critical_speed_and_grows_above(tmp_path):
    """Hunting on laterally rigid rails: the rigid-track car's linear critical speed holds.

    :func:`ttbis_core.stability.critical_speed` gives 59.8 m/s for the case's car with
    creep; the least damped lateral mode (the bogies' sway, 4.5 / 5.0 Hz) has Re lambda =
    -1.68 1/s at 0.9 of it and +1.58 1/s at 1.1. The girders are made equal (their EI
    differ by 7 %, which rolls the car on the bridge and forces a lateral response); after
    the bump has passed every axle the front bogie's sway acceleration, fitted over 0.7-1.6
    s in peaks per 0.1 s, decays at -1.46 1/s and grows at +1.71 1/s (the envelope also
    holds the rear bogie's mode and the line's end at 80 m: within 15 % of Re lambda), and
    only the run above warns.
    """
    profile = _profile_file(tmp_path / "bump.csv", _bump, _bump)
    equal = {"bridge.left.EI": tt.load_case("discrete").bridge.right.EI}
    run = {**COARSE, **CREEP, **profile, **equal, "duration": 1.6, "output_every": 5}
    base = tt.load_case("discrete", run)
    critical = stability.critical_speed(rigid_variant(base), 50.0, 70.0, tolerance=0.05)
    assert critical == pytest.approx(59.8, abs=0.1)
    for factor, sign in ((0.9, -1.0), (1.1, 1.0)):
        sc = tt.with_overrides(base, {"speed": factor * critical})
        mode = stability.least_damped_lateral(rigid_variant(sc))
        real = -mode.zeta * 2 * np.pi * mode.frequency / np.sqrt(1.0 - mode.zeta**2)
        system = CoupledSystem(sc)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            _, (Y, *_), info = integrate(sc, system=system)
        hunting = [w for w in caught if issubclass(w.category, HuntingWarning)]
        assert bool(hunting) == (sign > 0)
        assert (info["growth_rate"] > 0) == (sign > 0)
        if sign > 0:
            assert info["growth_rate"] == pytest.approx(real, rel=1e-6)
        frame = pd.DataFrame(Y, columns=system.channels)
        rate, peaks = _envelope_rate(frame, sc.dt * 5, "bogie0.1.sway.acc", 0.7, 1.6)
        assert np.sign(rate) == sign and np.sign(real) == sign
        assert rate == pytest.approx(real, rel=0.2)
        assert (peaks[-1] / peaks[0]) ** sign > 2.0


# ------------------------------------------------------------------ convergence
def test_with_creep_a_spectrum_converges_at_the_defaults():
    """german-low at the defaults (83.3 m/s, 1e-4 s, 2 elements per spacing), with creep.

    Above the critical speed (it hunts: car-body sway acceleration 1.349 m/s^2, lateral
    forces up to 135 kN), and still converged: against dt / 2 and 4 elements per spacing
    the car body's sway, roll and yaw accelerations change by at most 3.4e-5 and 6e-7 of
    their peaks, the wheels' lateral forces by 2.5e-5 and 4.5e-6.
    """
    overrides = {**CREEP, "irregularity.spectrum": "german-low"}
    peaks = {}
    for name, extra in (
        ("default", {}),
        ("dt/2", {"dt": 5e-5}),
        ("mesh", {"track.elements_per_spacing": 4}),
    ):
        sc = tt.load_case("discrete", {**overrides, **extra})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # hunting, and a contact that goes tensile
            peaks[name] = tt.simulate(sc, history=False).peaks()
    channels = ["car0.sway.acc", "car0.roll.acc", "car0.yaw.acc", *LATERAL]
    assert peaks["default"]["car0.sway.acc"] == pytest.approx(1.349, rel=0.01)
    for name in ("dt/2", "mesh"):
        for channel in channels:
            change = abs(peaks[name][channel] / peaks["default"][channel] - 1.0)
            assert change < 0.005, (name, channel, change)


def test_the_lu_path_is_taken_with_the_creep_forces_only():
    """The vehicle's Newmark matrix is non-symmetric with creep (its yaw coupling), exactly
    symmetric with the springs: the step's path follows (``Operators.symmetric``)."""
    for lateral, symmetric in (("spring", True), ("creep", False)):
        system = CoupledSystem(tt.load_case("discrete", {"contact.lateral": lateral}))
        nl = system.n_line
        K, C = system.K[nl:, nl:], system.C[nl:, nl:]
        skew = max(abs(K - K.T).max() / abs(K).max(), abs(C - C.T).max() / abs(C).max())
        assert (skew == 0.0) == symmetric and system.symmetric == symmetric
        ops = system.operators(1e-4)[0]
        assert ops.symmetric == symmetric and (ops.vehicle_pivots.size == 0) == symmetric


def test_simulate_reports_the_growth_rate_of_a_hunting_run():
    """``simulate`` keeps the discrete track's growth rate in ``info``, as on the paper's."""
    sc = tt.load_case("discrete", {**COARSE, **CREEP, "duration": 0.02})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = tt.simulate(sc, history=False)
    assert any(issubclass(w.category, HuntingWarning) for w in caught)
    assert result.info["growth_rate"] > 0  # 300 km/h, above the 59.8 m/s critical speed
