"""The step's inertia and damping products, the line's two sides in pairs (issue 12, speed).

:func:`ttbis_core.coupled.stepper.product_layout` pairs the rows of the line's two mirror
sides, so :func:`ttbis_core.coupled.stepper._inertia_damping_add` sums a row of each side
in one pass over one list of columns. Checked against SciPy's ``f + M x + C y``: on random
matrices whose sides mirror each other's pattern (paired) or not (every row unpaired), and
on the case ``discrete``'s own ``M`` and ``C``.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import sparse

import ttbis_core as tt
from ttbis_core import coupled
from ttbis_core.coupled import stepper


def _block(size, rng, density=0.3):
    """A random sparse square block with a full diagonal."""
    A = sparse.random(size, size, density=density, random_state=rng) + sparse.eye(size)
    return sparse.csr_matrix(A)


def _system(h, vehicle, rng, mirror=True):
    """``M`` and ``C``: two line sides of ``h`` rows (one pattern if ``mirror``), a vehicle."""
    side = _block(h, rng)
    other = side.copy() if mirror else _block(h, rng)
    other.data = rng.standard_normal(other.data.size)  # same pattern, other values
    M = sparse.block_diag([side, other, _block(vehicle, rng)], format="csr")
    C = M.copy()
    C.data = rng.standard_normal(C.data.size)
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


@pytest.mark.parametrize("mirror", [True, False])
def test_the_paired_products_are_scipys(mirror):
    rng = np.random.default_rng(3)
    h, vehicle = 40, 9
    M, C = _system(h, vehicle, rng, mirror)
    layout = _layout(M, C, 2 * h, h)
    assert layout.pairs == (h if mirror else 0)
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
