"""The fast discrete-track step gives the same numbers as a plain one (issue 12, speed).

The compiled Newmark loop solves the line's two uncoupled sides interleaved, multiplies by
the pivots' reciprocals, sums the inertia and damping products in any order and solves the
wheels' small system by its own Cholesky. Each piece is checked against SciPy or NumPy, and
a short coupled run against a plain Newmark written here from the system's matrices (a
sparse LU of the whole matrix with the wheels' stiffness at every step: no banded factor,
no Woodbury update, no window of the line's inverse).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy import linalg, sparse
from scipy.sparse import linalg as splinalg

import ttbis_core as tt
from ttbis_core import coupled
from ttbis_core.coupled import band


def _banded_spd(sizes, b, rng):
    """A symmetric positive definite matrix of uncoupled banded blocks, as its lower band."""
    blocks = []
    for size in sizes:
        A = np.zeros((size, size))
        for d in range(1, min(b, size - 1) + 1):
            off = rng.uniform(-1.0, 1.0, size - d)
            A += np.diag(off, -d) + np.diag(off, d)
        A += np.eye(size) * (2.0 * (b + 1))  # diagonally dominant
        blocks.append(A)
    A = linalg.block_diag(*blocks)
    return A, band.lower_band(sparse.csr_matrix(A), b)


@pytest.mark.parametrize("sizes", [(40, 40), (37, 61), (61, 37), (90,), (3, 50), (50, 3, 40)])
def test_the_split_solve_is_the_banded_solve(sizes):
    rng = np.random.default_rng(12)
    A, lower = _banded_spd(sizes, 5, rng)
    L = band.factor(lower)
    h = band.split_point(L)
    x = rng.standard_normal(A.shape[0])
    got = x.copy()
    band.solve_split(L, 1.0 / L[:, 0], h, got)
    expected = linalg.solveh_banded(lower.T, x, lower=True)
    assert np.max(np.abs(got - expected)) <= 1e-13 * np.max(np.abs(expected))


def test_the_split_point_is_the_block_boundary_nearest_the_middle():
    rng = np.random.default_rng(3)
    for sizes, split in (((37, 50), 37), ((30, 30), 30), ((10, 20, 30), 30), ((60,), 60)):
        _, lower = _banded_spd(sizes, 4, rng)
        assert band.split_point(band.factor(lower)) == split


def test_the_small_cholesky_solves_as_numpy_and_refuses_an_indefinite_matrix():
    rng = np.random.default_rng(5)
    for m in (1, 2, 8, 33):
        B = rng.standard_normal((m, m))
        A = B @ B.T + m * np.eye(m)
        x = rng.standard_normal(m)
        got = x.copy()
        assert band.spd_solve(A.copy(), got)
        np.testing.assert_allclose(got, np.linalg.solve(A, x), rtol=1e-12, atol=1e-14)
    assert not band.spd_solve(np.array([[1.0, 2.0], [2.0, 1.0]]), np.ones(2))


def _plain_newmark(system, dt, nsteps):
    """Newmark of the whole coupled system, one sparse LU per step, each DOF its own beta.

    The line's DOFs at beta = 1/4, the vehicle's at its scheme's (``track.vehicle_scheme``:
    1/12 for Fox and Goodwin's); gamma = 1/2. Per DOF: a1 = (y1 - y~) / (b dt^2), v1 = v~ +
    dt/2 a1, with the predictors y~ = y + dt v + (1/2 - b) dt^2 a and v~ = v + dt/2 a.
    """
    beta = {"fox-goodwin": 1.0 / 12.0, "average": 0.25}[system.scenario.track.vehicle_scheme]
    b = np.concatenate([np.full(system.n_line, 0.25), np.full(system.n - system.n_line, beta)])
    to_acc, to_vel = sparse.diags(1.0 / (b * dt**2)), sparse.diags(1.0 / (2.0 * b * dt))
    M, C = system.M, system.C
    y, v, acc = system.y0.copy(), system.v0.copy(), system.a0.copy()  # the moving start
    vehicle, contact = [y[system.n_line :].copy()], []

    def force(t, y):
        k, p0 = system.contact_laws(t)  # the Hertz spring in series with the rail element
        return p0 + k * (system.contact_vectors(t).T @ y - system.roughness(t))

    contact.append(force(0.0, y))
    for step in range(1, nsteps + 1):
        t = step * dt
        S = system.stiffness(t) + C @ to_vel + M @ to_acc
        y_pred, v_pred = y + dt * v + (0.5 - b) * dt**2 * acc, v + 0.5 * dt * acc
        rhs = system.load(t) + M @ (to_acc @ y_pred) + C @ (to_vel @ y_pred - v_pred)
        y_new = splinalg.spsolve(sparse.csc_matrix(S), rhs)
        acc_new = to_acc @ (y_new - y_pred)
        v = v_pred + 0.5 * dt * acc_new
        y, acc = y_new, acc_new
        vehicle.append(y[system.n_line :].copy())
        contact.append(force(t, y))
    return np.array(vehicle), np.array(contact)


@pytest.mark.parametrize("vehicle_scheme", ["fox-goodwin", "average"])
def test_the_compiled_step_is_a_plain_newmark_step(vehicle_scheme):
    overrides = {
        "track.vehicle_scheme": vehicle_scheme,
        "duration": 0.03,
        "dt": 2e-4,
        "track.elements_per_spacing": 1,
        "track.approach": 10.0,
        "output_every": 1,
    }
    sc = tt.load_case("discrete", overrides)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        system, (Y, *_), info = coupled.integrate(sc)
    nsteps = Y.shape[0] - 1
    vehicle, contact = _plain_newmark(system, sc.dt, nsteps)
    nv = system.n - system.n_line
    got_contact = Y[:, [system.channels.index(c.name) for c in system.contacts]]
    assert info["columns"] > 0  # the wheels crossed elements: new columns of the inverse
    for got, expected in ((Y[:, :nv], vehicle), (got_contact, contact)):
        scale = np.max(np.abs(expected), axis=0)
        live = scale > 1e-6 * scale.max()  # the vertical channels, not the rounding in sway
        error = np.max(np.abs(got - expected), axis=0)[live] / scale[live]
        assert np.max(error) < 1e-8, np.max(error)
