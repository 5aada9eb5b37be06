"""The vehicle's Newmark parameter on the discrete track: Fox and Goodwin's beta = 1/12.

The vehicle's DOFs take ``beta = 1/12`` (``track.vehicle_scheme = "fox-goodwin"``, the
default), the line's ``beta = 1/4`` (:mod:`ttbis_core.coupled.scheme`). Checked here:

* the discrete frequency's error against its closed forms' leading terms, ``x^2 / 12`` and
  ``x^4 / 480`` (``x = omega dt``), and against the eigenvalues of a step;
* a wheel on its contact spring on a rail mass on its pad, each DOF by its own ``beta``
  (hand-written here): the coupled step is stable up to the wheel's own limit;
* the vehicle's stability check against the step's spectral radius, and its error;
* the outputs: over 3 s the undamped wheelset yaw (42.6 Hz) no longer drifts, and the
  run's drift measure says so.

The model against an independent reference with the same per-DOF scheme is in
``tests/test_discrete_reference.py`` (both schemes, within 1e-7 of the peaks).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import ttbis_core as tt
from ttbis_core import coupled
from ttbis_core.coupled import scheme
from ttbis_core.errors import UnstableTimeStepError

FOX_GOODWIN, AVERAGE = 1.0 / 12.0, 0.25


@pytest.mark.parametrize("x", [0.01, 0.03, 0.1])
def test_the_frequency_error_has_its_closed_forms_leading_terms(x):
    assert scheme.frequency_error(x, AVERAGE) == pytest.approx(x**2 / 12, rel=0.01)
    assert scheme.frequency_error(x, FOX_GOODWIN) == pytest.approx(x**4 / 480, rel=0.01)


@pytest.mark.parametrize("beta", [AVERAGE, FOX_GOODWIN])
def test_the_frequency_error_is_that_of_a_steps_eigenvalues(beta):
    omega, dt = 2 * np.pi * 42.6, 1.5e-4
    T = scheme.amplification(np.eye(1), np.zeros((1, 1)), np.array([[omega**2]]), dt, beta)
    lam = np.linalg.eigvals(T)
    lam = lam[np.abs(lam) > 0.5]  # the pair exp(+-i Omega dt); the third is 0 (a = -omega^2 y)
    discrete = np.max(np.abs(np.angle(lam))) / dt
    assert np.max(np.abs(lam)) == pytest.approx(1.0, abs=1e-12)  # neutrally stable
    assert abs(discrete / omega - 1) == pytest.approx(scheme.frequency_error(omega * dt, beta))


def _two_dof_radius(m_wheel, m_rail, k_contact, k_pad, c_pad, dt, betas):
    """Spectral radius of a step of the wheel (DOF 0) and the rail (DOF 1), each its own beta.

    Written out per DOF: y1 = y + dt v + dt^2 ((1/2 - b) a + b a1), v1 = v + dt/2 (a + a1),
    and M a1 + C v1 + K y1 = 0. The step's map of (y, v, a) is built column by column.
    """
    M = np.diag([m_wheel, m_rail])
    K = np.array([[k_contact, -k_contact], [-k_contact, k_contact + k_pad]])
    C = np.diag([0.0, c_pad])
    b = np.asarray(betas)
    # a1 = (y1 - y~) / (b dt^2) and v1 = v~ + (y1 - y~) / (2 b dt): solve for y1
    S = K + C / (2 * b * dt) + M / (b * dt**2)
    T = np.zeros((6, 6))
    for j in range(6):
        state = np.zeros(6)
        state[j] = 1.0
        y, v, a = state[:2], state[2:4], state[4:]
        y_pred, v_pred = y + dt * v + (0.5 - b) * dt**2 * a, v + 0.5 * dt * a
        y1 = np.linalg.solve(S, M @ (y_pred / (b * dt**2)) + C @ (y_pred / (2 * b * dt) - v_pred))
        a1 = (y1 - y_pred) / (b * dt**2)
        T[:, j] = np.concatenate([y1, v_pred + 0.5 * dt * a1, a1])
    return np.max(np.abs(np.linalg.eigvals(T)))


@pytest.mark.parametrize("m_rail", [1.0, 10.0, 100.0])
@pytest.mark.parametrize("k_contact", [1e9, 1e10, 1e11])
def test_the_wheel_at_fox_goodwin_on_a_rail_at_the_average_is_stable(m_rail, k_contact):
    m_wheel = 900.0
    limit = math.sqrt(6.0) / math.sqrt(k_contact / m_wheel)  # the wheel on a rigid rail
    for dt in (1e-5, 1e-4, 0.5 * limit, 0.9 * limit):
        for c_pad in (0.0, 5e4):
            radius = _two_dof_radius(m_wheel, m_rail, k_contact, 1.2e8, c_pad, dt, (1 / 12, 1 / 4))
            assert radius <= 1.0 + 1e-9, (dt, c_pad, radius)


@pytest.fixture(scope="module")
def system():
    return coupled.coupled_system(tt.load_case("discrete", {"duration": 0.2}))


def test_the_stability_check_is_the_steps_spectral_radius(system):
    radius, bound, frequency = scheme.vehicle_step_radius(system, 1e-4)
    assert bound == 1.0 and radius == pytest.approx(1.0, abs=1e-9)
    assert 150 < frequency < 220  # a wheelset on its contact springs
    limit = math.sqrt(6.0) / (2 * math.pi * frequency)
    assert scheme.vehicle_step_radius(system, 0.98 * limit)[0] <= 1.0 + 1e-9
    assert scheme.vehicle_step_radius(system, 1.02 * limit)[0] > 1.01


def test_a_step_beyond_the_limit_stops_the_run_with_the_step_to_take(system):
    coarse = tt.load_case("discrete", {"duration": 0.05, "dt": 3e-3})
    with (
        warnings.catch_warnings(),
        pytest.raises(UnstableTimeStepError, match=r"use dt <= 0\.0019"),
    ):
        warnings.simplefilter("ignore")  # the step's accuracy warning comes first
        tt.simulate(coarse, history=False)
    average = tt.load_case("discrete", {"duration": 0.05, "track.vehicle_scheme": "average"})
    # unconditionally stable: no error, and the radius is 1
    assert scheme.check_vehicle_step(coupled.coupled_system(average), 3e-3) <= 1.0 + 1e-9


def test_a_growing_creep_mode_is_not_taken_for_the_schemes_growth():
    sc = tt.load_case("discrete", {"duration": 0.05, "contact.lateral": "creep"})
    creep = coupled.coupled_system(sc)
    radius, bound, _ = scheme.vehicle_step_radius(creep, 1e-4)
    assert bound > 1.0 and radius > 1.0  # this car hunts at 83.3 m/s on these creep forces
    assert scheme.check_vehicle_step(creep, 1e-4) == radius


def _yaw_error(vehicle_scheme, duration=3.0, dt=1e-4):
    """The wheelsets' yaw accelerations at dt against dt/4, over their peak; the drift."""
    runs = []
    for step in (dt, dt / 4):
        overrides = {"duration": duration, "dt": step, "output_every": round(dt / step)}
        sc = tt.load_case("discrete", {**overrides, "track.vehicle_scheme": vehicle_scheme})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            runs.append(tt.simulate(sc))
    yaw = [c for c in runs[0].frame if c.startswith("wheelset") and c.endswith(".yaw.acc")]
    base, fine = (r.frame[yaw].to_numpy() for r in runs)
    error = np.max(np.abs(base - fine), axis=0) / np.max(np.abs(fine), axis=0)
    return float(error.max()), runs[0].info


def test_fox_goodwin_takes_the_drift_out_of_the_undamped_wheelset_yaw():
    error, info = _yaw_error("fox-goodwin")
    assert error < 0.001  # measured 0.02 % (the average acceleration's 0.76 %, below)
    assert info["converged"] and info["lateral_phase_drift"] < 1e-5
    error_average, info_average = _yaw_error("average")
    assert error_average > 0.005 and not info_average["converged"]


def test_a_train_of_like_cars_has_its_cars_radius():
    # the radius is taken once per distinct car: a train's is its car's, at any step
    one = coupled.coupled_system(tt.load_case("viaduct", {"vehicle.cars": 1, "duration": 0.1}))
    three = coupled.coupled_system(tt.load_case("viaduct", {"vehicle.cars": 3, "duration": 0.1}))
    for dt in (1e-4, 2.5e-3):
        r1, r3 = scheme.vehicle_step_radius(one, dt), scheme.vehicle_step_radius(three, dt)
        assert r3 == pytest.approx(r1, rel=1e-9)
    assert scheme.vehicle_step_radius(three, 2.5e-3)[0] > 1.01  # beyond the limit: seen
