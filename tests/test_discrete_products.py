"""The step's inertia and damping products, the line's two sides in pairs (issue 12, speed).

:func:`ttbis_core.coupled.stepper.product_layout` pairs the rows of the line's two mirror
sides, so :func:`ttbis_core.coupled.stepper._inertia_damping_add` sums a row of each side
in one pass over the columns below the diagonal, using each entry for its transpose too.
Checked against SciPy's ``f + M x + C y``: on random matrices whose sides mirror each
other's pattern and are symmetric (paired), or not (every row unpaired), and on the case
``discrete``'s own ``M`` and ``C`` (symmetric to rounding).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import sparse

import ttbis_core as tt
from ttbis_core import coupled
from ttbis_core.coupled import stepper


def _block(size, rng, density=0.3, symmetric=True):
    """A random sparse square block with a full diagonal (symmetric: as the line's)."""
    A = sparse.random(size, size, density=density, random_state=rng)
    A = A + A.T if symmetric else A
    return sparse.csr_matrix(A + sparse.eye(size))


def _system(h, vehicle, rng, mirror=True, symmetric=True):
    """``M`` and ``C``: two line sides of ``h`` rows (one pattern if ``mirror``), a vehicle.

    The values of the second side and of ``C`` are functions of each entry of the first
    side's ``M`` (the same pattern, other values, symmetric when it is); ``symmetric``
    False makes the sides' blocks non-symmetric.
    """
    side = _block(h, rng, symmetric=symmetric)
    other = side.copy() if mirror else _block(h, rng, symmetric=symmetric)
    other.data = np.sin(3.0 * other.data) + other.data**2  # same pattern, other values
    M = sparse.block_diag([side, other, _block(vehicle, rng)], format="csr")
    C = M.copy()
    C.data = np.cos(5.0 * C.data) - 0.5
    C.eliminate_zeros()
    return M, C


def _layout(M, C, n_line, split):
    pattern = sparse.csr_matrix(abs(M) + abs(C))
    pattern.sort_indices()
    rows = np.repeat(np.arange(M.shape[0]), np.diff(pattern.indptr))
    m = np.asarray(M[rows, pattern.indices]).ravel()
    c = np.asarray(C[rows, pattern.indices]).ravel()
    idx, ptr = pattern.indices.astype(np.int64), pattern.indptr.astype(np.int64)
    return stepper.product_layout(m, c, idx, ptr, n_line, split)


def _products(layout, f, x, y):
    """The kernel's ``f + M x + C y``, the paired rows' arguments laid out as the step does."""
    xy = np.empty((layout.pairs, 4))
    stepper._pair_up(x, y, xy)
    out = np.empty_like(f)
    stepper._inertia_damping_add(out, f, layout, xy, x, y, 0)
    return out


@pytest.mark.parametrize(
    ("mirror", "symmetric"),
    [(True, True), (False, True), (True, False)],
    ids=["mirror sides", "other sides", "mirror sides, not symmetric"],
)
def test_the_paired_products_are_scipys(mirror, symmetric):
    rng = np.random.default_rng(3)
    h, vehicle = 40, 9
    M, C = _system(h, vehicle, rng, mirror, symmetric)
    assert (abs(M - M.T).max() == 0) == symmetric
    layout = _layout(M, C, 2 * h, h)
    assert layout.pairs == (h if mirror and symmetric else 0)
    f, x, y = rng.standard_normal((3, 2 * h + vehicle))
    expected = f + M @ x + C @ y
    got = _products(layout, f, x, y)
    assert np.max(np.abs(got - expected)) <= 1e-14 * np.max(np.abs(expected))


def _reaching(M):
    """``M`` with a row after the sides reaching a column of the first side (that alone)."""
    M = M.tolil()
    M[M.shape[0] - 3, 3] = 0.5
    return sparse.csr_matrix(M)


@pytest.mark.parametrize(
    "split, change",
    [(29, lambda M: M), (30, _reaching)],
    ids=["a split that is not the middle", "a later row reaching into the sides"],
)
def test_unpairable_rows_pair_nothing_and_their_products_are_scipys(split, change):
    rng = np.random.default_rng(5)
    M, C = _system(30, 4, rng)
    M = change(M)
    layout = _layout(M, C, 60, split)
    assert layout.pairs == 0
    f, x, y = rng.standard_normal((3, 64))
    got = _products(layout, f, x, y)
    assert np.allclose(got, f + M @ x + C @ y, rtol=0, atol=1e-13)


def test_the_case_discrete_pairs_its_sides_and_its_products_are_scipys():
    sc = tt.load_case("discrete", {"duration": 0.01})
    system = coupled.coupled_system(sc)
    ops, _, _ = system.operators(sc.dt)
    assert ops.products.pairs == ops.n_line // 2 == ops.line_split
    rng = np.random.default_rng(11)
    f, x, y = rng.standard_normal((3, system.n))
    M, C = sparse.csr_matrix(system.M), sparse.csr_matrix(system.C)
    expected = f + M @ x + C @ y
    got = _products(ops.products, f, x, y)
    assert np.max(np.abs(got - expected)) <= 1e-13 * np.max(np.abs(expected))
