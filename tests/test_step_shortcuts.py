"""Three shortcuts of the discrete track's step, each checked on what it must not change.

* The window of the line's inverse drops the entries below
  :data:`ttbis_core.coupled.system.WINDOW_TOLERANCE` of the diagonal: the outputs must be
  those of a window that keeps everything above rounding (1e-16), to the level of
  rounding, and the window must be shorter than that one (else nothing is tested).
* The vehicle's solve is a product with its inverse over each row's non-zero columns: it
  must solve the vehicle's Newmark matrix (assembled again here, by SciPy), and for a
  train its rows must reach only their own car (the cars are uncoupled).
* The wheels beyond the line are located in one call: a wheel on the track beyond gets
  the same DOFs, weights and flexibility as the public one-wheel :func:`beyond`.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.sparse.linalg import spsolve

import ttbis_core as tt
from ttbis_core import coupled
from ttbis_core.coupled import stepper
from ttbis_core.coupled import system as coupled_system

SHORT = {"duration": 0.4, "output_every": 5}


def _history(case, overrides):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        system, out, info = coupled.integrate(tt.load_case(case, overrides), True)
    return out[0], system, info


def test_the_window_of_the_inverse_moves_no_channel_beyond_rounding(monkeypatch):
    Y, system, info = _history("discrete", SHORT)
    monkeypatch.setattr(coupled_system, "WINDOW_TOLERANCE", 1e-16)
    Y_wide, _, info_wide = _history("discrete", SHORT)
    assert info["window"] < 0.7 * info_wide["window"]
    peak = np.abs(Y_wide).max(axis=0)
    units = np.array([c.unit for c in system.outputs])
    largest = np.array([peak[units == u].max() for u in units])
    seen = peak > 1e-6 * largest  # channels that are not rounding themselves
    assert seen.sum() > 100
    error = np.abs(Y - Y_wide).max(axis=0)[seen] / peak[seen]
    assert error.max() < 1e-6


@pytest.mark.parametrize(
    ("case", "overrides"), [("discrete", {}), ("viaduct", {"vehicle.cars": 3})]
)
def test_the_vehicle_is_solved_by_its_inverse(case, overrides):
    system = coupled.coupled_system(tt.load_case(case, overrides))
    dt = 1e-4
    ops = system.operators(dt)[0]
    nl = system.n_line
    beta = 1.0 / 12.0  # the vehicle's default scheme, Fox and Goodwin's
    S = (system.K + system.C / (2 * beta * dt) + system.M / (beta * dt**2)).tocsc()[nl:, nl:]
    rng = np.random.default_rng(3)
    x = rng.standard_normal(S.shape[0])
    got = x.copy()
    stepper._inverse_product(ops.vehicle_inverse, ops.vehicle_reach, got, np.empty(x.size))
    expected = spsolve(S, x)
    assert np.abs(got - expected).max() < 1e-12 * np.abs(expected).max()
    cars = system.scenario.vehicle.cars
    per_car = S.shape[0] // cars
    reach = ops.vehicle_reach
    for i in range(S.shape[0]):  # a row reaches its own car's DOFs at most
        car = i // per_car
        assert car * per_car <= reach[i, 0] < reach[i, 1] <= (car + 1) * per_car


def test_the_wheels_beyond_the_line_are_located_as_one_by_one():
    system = coupled.coupled_system(tt.load_case("discrete", {}))
    ops, mesh, wheels = system.operators(1e-4)
    nc = wheels.x0.size
    start, end = mesh.x[0], mesh.x[-1]
    # the first axle before the line, just past its end (the others on it), in the
    # continuation's tabulated bays and far beyond them (every wheel beyond)
    checked = 0
    for first in (start - 3.0, end + 2.0, end + 15.0, end + 40.0, end + 300.0):
        t = (first - wheels.x0[0]) / ops.speed
        active = np.zeros(nc, dtype=np.int64)
        dofs, shape = np.zeros((nc, 4), dtype=np.int64), np.zeros((nc, 4))
        on, beta = np.zeros(nc, dtype=np.bool_), np.zeros(nc)
        scratch = np.empty(nc), np.empty(nc, dtype=np.int64)
        stepper.locate(t, mesh, wheels, ops.speed, active, dofs, shape, on, beta, *scratch)
        for c in range(nc):
            x = wheels.x0[c] + ops.speed * t
            if start < x < end:
                continue
            one_dofs, one_shape = np.zeros(4, dtype=np.int64), np.zeros(4)
            f = stepper.beyond(x, wheels.side[c], mesh, one_dofs, one_shape)
            assert on[c] and beta[c] == f > 0
            np.testing.assert_array_equal(dofs[c], one_dofs)
            np.testing.assert_array_equal(shape[c], one_shape)
            checked += 1
    assert checked > 3 * nc
