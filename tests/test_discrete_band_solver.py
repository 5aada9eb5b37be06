"""The generated split solve of the line's banded factor solves as SciPy (issue 12, speed).

:func:`ttbis_core.coupled.band.regions` cuts the rows of the line's two mirror sides into
regions of their own bandwidth and :func:`ttbis_core.coupled.band.region_solver` makes a
solve for those bandwidths with the entries in flight in local variables (the rows after
the regions, and everything when there are none, by plain loops). Checked against
:func:`scipy.linalg.solveh_banded` on matrices of mirror sides whose bandwidth varies
along them, on sides of different lengths, on one and three blocks and on blocks shorter
than the band; and on the case ``discrete``'s own factor, whose approaches reach 5 rows
and its bridge 9.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from numba import njit
from scipy import linalg, sparse

import ttbis_core as tt
from ttbis_core import coupled
from ttbis_core.coupled import band


def _banded_spd(sizes, b, rng, narrow=None):
    """A symmetric positive definite matrix of uncoupled banded blocks, as its lower band.

    ``narrow`` (a function of the row in its block) gives a row's own bandwidth, at most
    ``b``: the blocks' bands vary along them as the line's do.
    """
    blocks = []
    for size in sizes:
        A = np.zeros((size, size))
        for d in range(1, min(b, size - 1) + 1):
            off = rng.uniform(-1.0, 1.0, size - d)
            if narrow is not None:
                off[[narrow(i) < d for i in range(size - d)]] = 0.0
            A += np.diag(off, -d) + np.diag(off, d)
        blocks.append(A + np.eye(size) * (2.0 * (b + 1)))  # diagonally dominant
    return band.lower_band(sparse.csr_matrix(linalg.block_diag(*blocks)), b)


@njit
def _solve(solver, A, x, h, packed, table):
    solver(
        band.address(A),
        band.address(x),
        x.size,
        h,
        band.address(packed),
        band.address(table),
        table.shape[0],
        packed.size,
    )


def _region_solve(L, x):
    """``x`` solved by the region solve of the factor ``L``, and the regions' table."""
    A, h = band.scaled_factor(L), band.split_point(L)
    packed, table = band.regions(A, h)
    solver = band.region_solver(L.shape[1] - 1, tuple(table[:, 2]))
    got = x.copy()
    _solve(solver, A, got, h, packed, table)
    return got, table


def _approach_bridge_approach(i):
    """Rows' bandwidth along a side: 3 on its first and last 100 rows, else the band's."""
    return 3 if i < 100 or i >= 220 else 99


@pytest.mark.parametrize("b", [1, 7, 9, band.MAX_ROTATED, band.MAX_ROTATED + 3])
def test_the_region_solve_is_scipys_banded_solve(b):
    rng = np.random.default_rng(b)
    cases = [((320, 320), _approach_bridge_approach), ((40, 40), None), ((37, 61), None)]
    cases += [((61, 37), None), ((90,), None), ((3, 50), None), ((50, 3, 40), None)]
    cases += [((b + 2, b + 3), None), ((200, 200), None)]
    for sizes, narrow in cases:
        lower = _banded_spd(sizes, b, rng, narrow)
        L = band.factor(lower)
        x = rng.standard_normal(lower.shape[0])
        got, table = _region_solve(L, x)
        expected = linalg.solveh_banded(lower.T, x, lower=True)
        assert np.max(np.abs(got - expected)) <= 1e-13 * np.max(np.abs(expected)), sizes
        mirror = len(sizes) == 2 and sizes[0] == sizes[1]
        long = sizes[0] - b - 1 >= band.REGION_ROWS
        assert (table.shape[0] > 0) == (mirror and long and b <= band.MAX_ROTATED), sizes
        if narrow is not None and b > 3 and table.shape[0] > 0:
            # the approaches' rows solved with their own band (the blocks that hold a
            # change of band, or the fill of the wide columns before it, take the wider)
            widths, rows = table[:, 2], table[:, 1] - table[:, 0]
            assert widths.min() == 3 and widths.max() == b
            assert rows[widths == 3].sum() >= 4 * band.REGION_ROWS


def test_the_case_discrete_is_solved_by_regions_of_its_own_bandwidth():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        system = coupled.coupled_system(tt.load_case("discrete", {"duration": 0.01}))
    L = system.line_factor(1e-4)
    got, table = _region_solve(L, np.random.default_rng(2).standard_normal(L.shape[0]))
    x = np.random.default_rng(2).standard_normal(L.shape[0])
    assert table[:, 2].min() == 5 and table[:, 2].max() == L.shape[1] - 1 == 9
    expected = x.copy()
    band.solve(L, expected)  # the plain banded Cholesky solve
    assert np.max(np.abs(got - expected)) <= 1e-13 * np.max(np.abs(expected))


def test_a_factor_of_another_pattern_is_not_packed_in_the_regions():
    rng = np.random.default_rng(6)
    L = band.factor(_banded_spd((320, 320), 7, rng, _approach_bridge_approach))
    A, h = band.scaled_factor(L), band.split_point(L)
    _, table = band.regions(A, h)
    wide = band.scaled_factor(band.factor(_banded_spd((320, 320), 7, rng)))
    with pytest.raises(ValueError, match="beyond the region"):
        band.pack(wide, h, table)


def test_the_solver_is_made_once_per_set_of_bandwidths():
    assert band.region_solver(9, (5, 9, 5)) is band.region_solver(9, (9, 5))
    assert band.region_solver(9, (5, 9)) is not band.region_solver(9, (7, 9))
    with pytest.raises(ValueError, match="bandwidths"):
        band.region_solver(20, (5, 20))


def test_without_a_writable_cache_directory_the_solver_is_compiled_in_memory(monkeypatch):
    monkeypatch.setattr(band, "_source_directory", lambda: None)
    monkeypatch.setattr(band, "_REGION_SOLVERS", {})
    rng = np.random.default_rng(4)
    lower = _banded_spd((300, 300), 4, rng, _approach_bridge_approach)
    x = rng.standard_normal(lower.shape[0])
    got, table = _region_solve(band.factor(lower), x)
    assert table.shape[0] > 0
    expected = linalg.solveh_banded(lower.T, x, lower=True)
    assert np.max(np.abs(got - expected)) <= 1e-13 * np.max(np.abs(expected))


def _full_cholesky_solve(A, x):
    """The textbook dense Cholesky solve, every entry (plain Python, the reference)."""
    m = len(x)
    L = np.zeros((m, m))
    for j in range(m):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        L[j, j] = np.sqrt(s)
        for i in range(j + 1, m):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / L[j, j]
    y = np.array(x, dtype=float)
    for i in range(m):
        for k in range(i):
            y[i] -= L[i, k] * y[k]
        y[i] /= L[i, i]
    for i in range(m - 1, -1, -1):
        for k in range(i + 1, m):
            y[i] -= L[k, i] * y[k]
        y[i] /= L[i, i]
    return y


def test_the_envelope_cholesky_is_the_full_one_bit_for_bit():
    # the wheels' system of a long train: blocks per car, coupled to the neighbours only
    rng = np.random.default_rng(8)
    m, block = 40, 8
    A = np.zeros((m, m))
    for start in range(0, m, block):
        B = rng.standard_normal((block, block))
        A[start : start + block, start : start + block] = B @ B.T + block * np.eye(block)
    for start in range(block, m, block):  # the last wheels of a car near the next car's first
        A[start, start - 1] = A[start - 1, start] = 0.3
    x = rng.standard_normal(m)
    got = x.copy()
    assert band.spd_solve(A.copy(), got)
    np.testing.assert_array_equal(got, _full_cholesky_solve(A, x))
    np.testing.assert_allclose(got, np.linalg.solve(A, x), rtol=1e-12)


def test_the_envelope_of_the_pattern_bounds_the_factor():
    # a random sparse symmetric positive definite matrix: its dense Cholesky's non-zeros
    rng = np.random.default_rng(9)
    n = 60
    A = sparse.random(n, n, density=0.04, random_state=rng)
    A = (A + A.T + 2.0 * n * sparse.eye(n)).toarray()
    L = np.linalg.cholesky(A)
    reach = band.envelope_reach(sparse.csr_matrix(A))
    for j in range(n):
        below = np.flatnonzero(L[j + 1 :, j] != 0.0)
        assert (below.max() + 1 if below.size else 0) <= reach[j]
    first = [int(np.flatnonzero(A[i])[0]) for i in range(n)]
    assert reach[0] == max(i for i in range(n) if first[i] <= 0)  # tight at a row's start


def test_the_free_lines_factor_fits_the_regions_of_the_lines():
    """The line's factor at another step (the free phase's) packs in the same regions."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        system = coupled.coupled_system(tt.load_case("discrete", {"duration": 0.01}))
    ops = system.operators(1e-4)[0]
    for dt in (5e-4, 1e-2):
        A = band.scaled_factor(system.line_factor(dt))
        packed = band.pack(A, ops.line_split, ops.line_regions)
        assert packed.size == ops.line_packed.size
        got = np.random.default_rng(1).standard_normal(A.shape[0])
        expected = got.copy()
        band.solve(system.line_factor(dt), expected)
        solver = ops.line_solver
        _solve(solver, A, got, ops.line_split, packed, ops.line_regions)
        assert np.max(np.abs(got - expected)) <= 1e-13 * np.max(np.abs(expected))
