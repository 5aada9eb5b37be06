"""The compiled time loop of the coupled vehicle and line: Newmark with a low-rank update.

The equations, ``y = [line DOFs, vehicle DOFs]``:

    M y'' + C y' + K0 y + sum_c F_c a_c = f0 + sum_c g_c r_y,c(x_c),
    F_c = P0_c + k_c (a_c . y - r_c(x_c)),   x_c = x0_c + v t,

with ``a_c`` the wheel's vector ``e_c`` on the vehicle DOFs and minus the rail's shape
functions at ``x_c`` on the line's (zero off the line: rigid ground), ``P0_c`` the static
wheel load and ``k_c`` the linearised Hertz stiffness; ``g_c r_y,c`` is the load of the
wheel's lateral spring (in ``K0``) anchored at its rail's lateral profile ``r_y,c`` (the
rails are laterally rigid; zero without lateral profiles). A prescribed moving force (a load
train's axle half on a rail) is a contact with ``k_c = 0`` and no ``e_c``: ``P0_c`` is the
force, which enters the load only (its row of the wheels' system is the identity's, so
its ``w_c`` is 0). Newmark's average acceleration on the line's DOFs
(beta = 1/4, gamma = 1/2, unconditionally stable, no numerical damping) and Fox and
Goodwin's beta = 1/12 on the vehicle's (``track.vehicle_scheme``, the default; or 1/4 as the
line's: :mod:`ttbis_core.coupled.scheme`) solve at every step

    (S0 + U diag(k) U^T) y_{n+1} = b_{n+1},   S0 = K0 + C / (2 beta dt) + M / (beta dt^2),

``beta`` that of each DOF's block (:func:`newmark_coefficients`), where ``S0`` is constant
(block-diagonal: the line and the vehicle, each banded, factored once; no mass and no
damper couples them, so each block is symmetric) and ``U = [a_c]`` moves with the wheels.
By the Woodbury identity

    y = z - S0^-1 U w,   z = S0^-1 b,   (diag(1/k) + U^T S0^-1 U) w = U^T z,

a step costs one banded solve of the line, one of the vehicle and a dense system of one row
per wheel. The vehicle's solve is a product with its ``S0^-1``, kept dense from the factor,
over each row's non-zero columns (the cars of a train are uncoupled, so a row reaches its
own car: independent sums that vectorise, where the banded substitution is a chain of
dependent ones; :func:`_inverse_product`). With the creep forces (``contact.lateral =
"creep"``) the vehicle's ``K`` and ``C`` are not symmetric (the yaw coupling of the creep
forces): the identity holds for any invertible ``S0``, the vehicle's block is then factored
by a banded LU with partial pivoting (the inverse is taken from it) and the wheels' system,
whose vehicle part ``E^T S0_v^-1 E`` is not symmetric, is assembled in full and solved by a
dense LU (``Operators.symmetric``); the line's part and everything else are the same, and
the symmetric path is unchanged (its results bit for bit, its cost the same, when it was
made). Measured (CPU per step, the best of 5): the case ``discrete`` 39 us with creep as
with the springs; the 8-car viaduct 205 us against 193 us (the wheels' LU of 64 rows).

Once every wheel is far beyond the line's end (past the continuation's tabulated bays,
where its shapes on the line are 0), the line and the vehicle are uncoupled and the line
vibrates freely: it then takes one step of ``ratio * dt`` every ``ratio`` steps, with its
own factor, and holds its state in between, while the vehicle goes on at ``dt``
(:class:`FreeLine`; the vehicle's channels are the same bit for bit, the line's move by the
longer step's error, of second order: ``tests/test_free_line.py``).

``U^T S0^-1 U`` needs the entries of the line's ``S0^-1`` between the rail
DOFs under the wheels: each rail DOF's column is solved once, when a wheel first needs it,
and kept on the DOFs within ``window`` of it in the line's numbering along x (beyond, the
entries are below 1e-10 of the diagonal: see :func:`ttbis_core.coupled.system.window_size`).
At every step each wheel's row ``S0^-1 a_c`` over its window is summed once from the kept
columns of its element's DOFs (:func:`_influence`); the wheels' system reads its entries
from those rows and the correction ``S0^-1 U w`` adds them, so neither is a second solve.

Where the microseconds of a step go, timed inside the step by the cycle counter at the
loop's ``# part:`` markers (``benchmarks/bench_step_parts.py``; CPU time on a shared 2-core
machine). The case ``discrete`` (2,567 DOFs, 8 wheels), about 25.5 us a step: the inertia
and damping products 8.4 us, the line's solve 7.8 us, the vector update and the pairs'
layout 3.5 us, the outputs 1.3 us, the wheels' rows, system and corrections and the wheel
geometry about 4.5 us. The viaduct (7,624 DOFs, 64 wheels), about 102 us: products 28,
line solve 23, update 12, the wheels' rows over their windows 10, the wheels' system 8,
outputs 5, the vehicle's solve 4, corrections 5, geometry 4 us. What made them so:

* the line's solve is generated with the entries in flight in local variables, the two
  uncoupled sides interleaved, by regions of rows each packed with its own bandwidth (5
  on the approaches, 9 on the bridge: :func:`ttbis_core.coupled.band.region_solver`;
  alone 8.3 against 11.2 us and 23.5 against 31.8 us with one bandwidth, 21 us by the
  plain loops of :func:`ttbis_core.coupled.band.solve_split`);
* ``M`` and ``C`` are read together, the rows of the line's two mirror sides in pairs, and
  only below the diagonal, each entry used for its transpose too (:class:`Products`; the
  four arguments of a column side by side, :func:`_pair_up`; alone 10.2 against 12.8 us
  and 28.8 against 37.4 us for the whole rows), their columns and row pointers unsigned
  (an unsigned index needs no check for a negative one: 7.4 against 10.4 us alone, the
  same sums); they read their entries from memory and do not vectorise (a dense-diagonal
  storage of the band, ELLPACK rows, 32-bit indices and the products fused into the
  update were measured, and none is faster);
* the update writes the next step's inertia and damping arguments as two contiguous
  vectors (it vectorises; writing them straight into the pairs' layout was 3 us slower);
* the window of the line's inverse ends where its entries fall below 1e-10 of the
  diagonal (58 DOFs; 104 at 1e-14, where a column's decay meets its rounding);
* the vehicle is solved by its inverse's rows, each over its own car
  (:func:`_inverse_product`), the wheels' system by a Cholesky on the envelope of its
  lower triangle (a long train's wheels couple only with their neighbours; the line's
  part of its entries only between wheels of one side), the vehicle's correction on each
  row's non-zero wheels;
* the per-wheel work is done in one call for all the wheels (the wheels' rows, the wheels
  beyond the line: a call per wheel with arrays for arguments costs about 90 ns) and
  inner loops run over array views (no negative-index checks).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from scipy import sparse

from ..kernel import _buffers, _profile, _record
from .band import address, lu_solve, solve_column, spd_solve
from .bubble import flexibility
from .hertz import solve as hertz_solve

STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_NEWTON = 2
#: Newton's tolerance on the Hertz forces, in static wheel loads
HERTZ_TOLERANCE = 1e-10


class Mesh(NamedTuple):
    """The rails' elements along the line and the window of the line's inverse.

    Attributes
    ----------
    x : numpy.ndarray
        Node positions (m), increasing; element ``e`` spans ``x[e]..x[e + 1]``.
    dofs : numpy.ndarray
        ``(2, elements, 4)`` int64: the line DOFs of each rail element, per side.
    coef : numpy.ndarray
        ``(2, elements, 4, 4)``: shape function ``i`` of an element is
        ``sum_p coef[s, e, i, p] xi^p``, ``xi = (x - x[e]) / (x[e + 1] - x[e])``.
    rail_index : numpy.ndarray
        For every line DOF its number among the rail DOFs, -1 for the others.
    window : int
        A rail DOF ``q``'s column of ``S0^-1`` is kept on the DOFs ``q - window`` to
        ``q + window`` (the line is numbered along x; beyond, it is below 1e-10 of the
        diagonal, :data:`ttbis_core.coupled.system.WINDOW_TOLERANCE`).
    rail_EI : float
        The rails' flexural rigidity (N m^2), for the element's own deflection under a
        wheel (:mod:`ttbis_core.coupled.bubble`).
    rail_kGA : float
        The rails' shear rigidity (N); 0 for Euler-Bernoulli.
    beyond_transfer, beyond_flexibility, beyond_length : numpy.ndarray
        The track beyond the start (index 0) and the end (1) of the line
        (:class:`ttbis_core.line.continuation.Continuation`'s ``transfer``, ``flexibility``,
        ``length``, stacked); empty when the wheels ride rigid ground beyond the line.
    beyond_per_bay : int
        Elements per bay of the continuations (0: none).
    """

    x: np.ndarray
    dofs: np.ndarray
    coef: np.ndarray
    rail_index: np.ndarray
    window: int
    rail_EI: float
    rail_kGA: float
    beyond_transfer: np.ndarray
    beyond_flexibility: np.ndarray
    beyond_length: np.ndarray
    beyond_per_bay: int


class Wheels(NamedTuple):
    """The wheel-rail contacts.

    Attributes
    ----------
    x0 : numpy.ndarray
        Position of each wheel at ``t = 0`` (m).
    side : numpy.ndarray
        0 right, 1 left (int64).
    rough : numpy.ndarray
        Rail of the wheel's irregularity profile, -1 for smooth rails (int64).
    k : numpy.ndarray
        Contact stiffness (N/m).
    p0 : numpy.ndarray
        Static wheel load (N).
    e_ptr, e_dof, e_coef : numpy.ndarray
        The vectors ``e_c`` in compressed rows (global DOF numbers).
    hertz : numpy.ndarray
        ``G^(-3/2)`` of each wheel's non-linear Hertz law (N/m^(3/2)); all 0 for the
        linearised law (:mod:`ttbis_core.coupled.hertz`).
    delta0 : numpy.ndarray
        Each wheel's static Hertz compression ``G P0^(2/3)`` (m; 0 for the linearised law).
    lateral : numpy.ndarray
        Rail of the wheel's lateral profile, -1 without one (int64).
    g_ptr, g_dof, g_coef : numpy.ndarray
        The loads ``g_c`` a unit lateral displacement of the wheel's rail exerts (its
        lateral spring's anchor moved), in compressed rows (global DOF numbers).
    """

    x0: np.ndarray
    side: np.ndarray
    rough: np.ndarray
    k: np.ndarray
    p0: np.ndarray
    e_ptr: np.ndarray
    e_dof: np.ndarray
    e_coef: np.ndarray
    hertz: np.ndarray
    delta0: np.ndarray
    lateral: np.ndarray
    g_ptr: np.ndarray
    g_dof: np.ndarray
    g_coef: np.ndarray


class Operators(NamedTuple):
    """The constant matrices of a step.

    Attributes
    ----------
    line_factor : numpy.ndarray
        Banded Cholesky factor of the line's ``S0``.
    vehicle_factor : numpy.ndarray
        Banded Cholesky factor of the vehicle's ``S0``; its banded LU factors when it is
        not symmetric (``symmetric`` False).
    n_line : int
        Line DOFs (they come first).
    m_data, c_data : numpy.ndarray
        ``M`` and ``C`` as CSR on one pattern (the union of theirs).
    indices, indptr : numpy.ndarray
        The pattern.
    vehicle_wheels : numpy.ndarray
        ``S0_v^-1 E`` (vehicle DOFs x wheels).
    wheel_coupling : numpy.ndarray
        ``E^T S0_v^-1 E`` (wheels x wheels).
    f0 : numpy.ndarray
        Constant load (the vehicle's weights less its static elastic forces).
    dt : float
        Time step (s).
    speed : float
        Train speed (m/s).
    line_inverse_diagonal : numpy.ndarray
        ``1 / line_factor[:, 0]``.
    line_split : int
        First row of the line's second uncoupled block (its other side), for
        :func:`ttbis_core.coupled.band.solve_split`.
    products : Products
        ``M`` and ``C`` laid out for the step's products (:func:`product_layout`).
    line_scaled : numpy.ndarray
        The line's factor scaled by its pivots (:func:`ttbis_core.coupled.band.scaled_factor`).
    line_solver : numba.core.ccallback.CFunc
        The line's split solve by regions of their own bandwidth
        (:func:`ttbis_core.coupled.band.region_solver`).
    line_packed, line_regions : numpy.ndarray
        The scaled factor packed in those regions and their table
        (:func:`ttbis_core.coupled.band.regions`).
    symmetric : bool
        True when the vehicle's ``S0`` is symmetric (positive definite): ``vehicle_factor``
        is then its banded Cholesky factor and the wheels' system is solved by Cholesky.
        False with the creep forces: ``vehicle_factor`` holds its banded LU factors
        (:func:`ttbis_core.coupled.band.lu_band_factor`), the wheels' system is solved by
        LU with partial pivoting (:func:`ttbis_core.coupled.band.lu_solve`).
    vehicle_pivots : numpy.ndarray
        The row interchanges of the vehicle's LU (int64; empty for the Cholesky).
    vehicle_lower : int
        Sub-diagonals of the vehicle's ``S0`` (for its LU; 0 for the Cholesky).
    vehicle_inverse : numpy.ndarray
        The vehicle's ``S0^-1`` (dense), by which the step solves: a product over each
        row's non-zero columns (:func:`_inverse_product`).
    vehicle_reach : numpy.ndarray
        ``(vehicle DOFs, 2)`` int64: the columns ``lo..hi-1`` outside which a row of
        ``vehicle_inverse`` is 0 (the cars of a train are uncoupled: a row reaches its car).
    vehicle_beta : float
        Newmark's ``beta`` of the vehicle's DOFs (``gamma = 1/2``): their ``S0`` is
        ``K + C / (2 beta dt) + M / (beta dt^2)`` (:func:`newmark_coefficients`).
    """

    line_factor: np.ndarray
    vehicle_factor: np.ndarray
    n_line: int
    m_data: np.ndarray
    c_data: np.ndarray
    indices: np.ndarray
    indptr: np.ndarray
    vehicle_wheels: np.ndarray
    wheel_coupling: np.ndarray
    f0: np.ndarray
    dt: float
    speed: float
    line_inverse_diagonal: np.ndarray
    line_split: int
    products: Products
    line_scaled: np.ndarray
    line_solver: object
    line_packed: np.ndarray
    line_regions: np.ndarray
    symmetric: bool
    vehicle_pivots: np.ndarray
    vehicle_lower: int
    vehicle_inverse: np.ndarray
    vehicle_reach: np.ndarray
    vehicle_beta: float


class Extras(NamedTuple):
    """Channels beyond the probes: the largest of groups of rows (most loaded sleeper).

    Attributes
    ----------
    group_ptr : numpy.ndarray
        Rows of each group (groups + 1).
    row_ptr, row_idx, row_coef : numpy.ndarray
        The rows over the line DOFs, compressed. The pointers and indices are uint64
        (as :class:`Products`': no check for a negative index).
    """

    group_ptr: np.ndarray
    row_ptr: np.ndarray
    row_idx: np.ndarray
    row_coef: np.ndarray


class Products(NamedTuple):
    """``M`` and ``C`` for the products ``M x + C y`` of a step, the two sides in pairs.

    The line's two sides are mirror blocks: rows ``i`` and ``i + h`` (``h`` = ``pairs``)
    have the same pattern, columns ``j`` and ``j + h``, and ``M`` and ``C`` are symmetric
    there. A pair of rows is summed in one pass over the columns below the diagonal, four
    sums (``M`` and ``C`` of each side) reading one row of ``pair_data`` and one row of the
    arguments laid out by :func:`_pair_up`; each entry below the diagonal is read once and
    used twice, for its row and, by symmetry, for its column's row (half the matrix read
    from memory: measured 10.2 against 12.8 us for the case ``discrete``, 28.8 against
    37.4 us for the viaduct). The rows from ``2 h`` on (the vehicle; every row when the
    sides differ or are not symmetric, ``h = 0``) are in compressed rows of their own.

    Attributes
    ----------
    pairs : int
        ``h``: rows ``0..h-1`` paired with ``h..2h-1``.
    pair_diagonal : numpy.ndarray
        ``(h, 4)``: the diagonal of ``M`` and ``C`` at row ``i``, then at row ``i + h``.
    pair_data : numpy.ndarray
        ``(nnz, 4)``: ``M`` and ``C`` of row ``i``, then of row ``i + h``, along the
        pattern of rows ``0..h-1`` below the diagonal.
    pair_indices, pair_indptr : numpy.ndarray
        That pattern (the columns below the row) and its row pointers, uint64: an
        unsigned index needs no check for a negative one (the products 7.4 against
        10.4 us alone for the case ``discrete``).
    rest_data : numpy.ndarray
        ``(nnz, 2)``: ``M`` and ``C`` of rows ``2 h..n-1``.
    rest_indices, rest_indptr : numpy.ndarray
        Their pattern, rows counted from ``2 h`` (columns uint64, row pointers int64).
    """

    pairs: int
    pair_diagonal: np.ndarray
    pair_data: np.ndarray
    pair_indices: np.ndarray
    pair_indptr: np.ndarray
    rest_data: np.ndarray
    rest_indices: np.ndarray
    rest_indptr: np.ndarray


class FreeLine(NamedTuple):
    """The line's own, longer step once no wheel is on it or near it.

    When every wheel has rolled beyond the line's end and beyond the continuation's
    tabulated bays (:func:`beyond`: their shapes are then 0), the line and the vehicle are
    uncoupled: the line vibrates freely. From step ``start`` to step ``stop`` it takes one
    Newmark step of ``ratio * dt`` every ``ratio`` steps (its own factor ``scaled``) and
    holds its state in between; the vehicle goes on at ``dt``. After ``stop`` (the last
    multiple of ``ratio`` before the end) the line steps ``dt`` again. ``start`` and
    ``ratio`` are chosen so that every stored step is one of the line's steps
    (:func:`ttbis_core.coupled.free_line`).

    Attributes
    ----------
    start : int
        The last step taken at ``dt`` before the free phase (``nsteps + 1``: none).
    stop : int
        The last step of the free phase (``start`` when there is none).
    ratio : int
        The line's step over ``dt``.
    scaled : numpy.ndarray
        The scaled factor (:func:`ttbis_core.coupled.band.scaled_factor`) of the line's
        Newmark matrix at ``ratio * dt``.
    packed : numpy.ndarray
        That factor packed in the regions of ``Operators.line_regions``
        (:func:`ttbis_core.coupled.band.pack`).
    """

    start: int
    stop: int
    ratio: int
    scaled: np.ndarray
    packed: np.ndarray


#: a paired block whose entries differ from its transpose's by more than this fraction of
#: its largest entry is not symmetric (the assembled line is, to rounding: 6e-17 measured)
PAIR_SYMMETRY_TOLERANCE = 1e-12


def _symmetric(A):
    """True when the sparse ``A`` equals its transpose to :data:`PAIR_SYMMETRY_TOLERANCE`."""
    skew = abs(A - A.T)
    return skew.nnz == 0 or skew.max() <= PAIR_SYMMETRY_TOLERANCE * abs(A).max()


def product_layout(m_data, c_data, indices, indptr, n_line, split):
    """Lay out ``M`` and ``C`` (CSR on one pattern) for the step's products.

    Parameters
    ----------
    m_data, c_data : numpy.ndarray
        ``M`` and ``C`` on the pattern ``indices``, ``indptr`` (sorted columns).
    indices, indptr : numpy.ndarray
        The pattern.
    n_line : int
        Line DOFs (they come first).
    split : int
        First row of the line's second side.

    Returns
    -------
    Products
        Paired when rows ``0..split-1`` and ``split..n_line-1`` are mirror blocks of
        ``split`` rows each (columns within their block, the same pattern), ``M`` and ``C``
        are symmetric on them (to rounding: their lower triangle is used, as the line's
        Cholesky factor uses that of ``S0``) and the rows after them reach no column before
        them; else every row in the rest.
    """
    h = split
    paired = 2 * h == n_line and h > 0
    if paired:
        first, second = slice(indptr[0], indptr[h]), slice(indptr[h], indptr[2 * h])
        paired = np.array_equal(np.diff(indptr[: h + 1]), np.diff(indptr[h : 2 * h + 1]))
        paired = paired and np.array_equal(indices[first] + h, indices[second])
        paired = paired and (indices[first].size == 0 or indices[first].max() < h)
        after = indices[indptr[2 * h] :]
        paired = paired and (after.size == 0 or after.min() >= 2 * h)  # the rest's own columns
    rows = np.repeat(np.arange(indptr.size - 1), np.diff(indptr))
    if paired:
        block = slice(0, indptr[2 * h])
        where = (rows[block], indices[block])
        matrices = [
            sparse.csr_matrix((d[block], where), shape=(2 * h,) * 2) for d in (m_data, c_data)
        ]
        paired = all(_symmetric(A) for A in matrices)
    h = h if paired else 0
    a, b = indptr[0], indptr[h]
    lower = np.flatnonzero(indices[a:b] < rows[a:b]) + a
    diagonal = np.flatnonzero(indices[a:b] == rows[a:b]) + a
    pair_diagonal = np.zeros((h, 4))
    pair_data = np.zeros((lower.size, 4))
    for k, (data, shift) in enumerate(((m_data, 0), (c_data, 0), (m_data, b - a), (c_data, b - a))):
        pair_diagonal[rows[diagonal], k] = data[diagonal + shift]
        pair_data[:, k] = data[lower + shift]
    rest = slice(indptr[2 * h], indptr[-1])
    return Products(
        h,
        pair_diagonal,
        pair_data,
        np.ascontiguousarray(indices[lower], dtype=np.uint64),
        np.searchsorted(lower, indptr[: h + 1]).astype(np.uint64),
        np.ascontiguousarray(np.stack([m_data[rest], c_data[rest]], axis=1)),
        np.ascontiguousarray(indices[rest], dtype=np.uint64),
        np.ascontiguousarray(indptr[2 * h :] - indptr[2 * h], dtype=np.int64),
    )


@njit(cache=True, fastmath=True)
def _inertia_damping_add(out, f, products, xy, x, y, skip):
    """``out = f + M x + C y``, the paired rows then the rest (:class:`Products`).

    ``xy`` holds ``x`` and ``y`` of the paired rows in their layout (:func:`_pair_up`).
    A paired row sums its entries below the diagonal and its diagonal, and adds each
    entry's share to its column's row (symmetry), whose sum began earlier. Rows below
    ``skip`` are left as they are (the line's rows at a step it holds, :class:`FreeLine`;
    the paired rows are all the line's).
    """
    h = products.pairs
    uh = np.uint64(h)  # unsigned: the columns read need no check for a negative index
    paired = h if skip == 0 else 0  # the rows the loops below sum
    diagonal, data = products.pair_diagonal, products.pair_data
    indices, indptr = products.pair_indices, products.pair_indptr
    for i in range(2 * paired):
        out[i] = f[i]
    for i in range(paired):
        x0, y0, x1, y1 = xy[i, 0], xy[i, 1], xy[i, 2], xy[i, 3]
        s0 = diagonal[i, 0] * x0 + diagonal[i, 1] * y0
        s1 = diagonal[i, 2] * x1 + diagonal[i, 3] * y1
        for p in range(indptr[i], indptr[i + 1]):
            j = indices[p]
            m0, c0, m1, c1 = data[p, 0], data[p, 1], data[p, 2], data[p, 3]
            s0 += m0 * xy[j, 0] + c0 * xy[j, 1]
            s1 += m1 * xy[j, 2] + c1 * xy[j, 3]
            out[j] += m0 * x0 + c0 * y0  # the entry's transpose, in row j
            out[j + uh] += m1 * x1 + c1 * y1
        out[i] += s0
        out[i + h] += s1
    data, indices, indptr = products.rest_data, products.rest_indices, products.rest_indptr
    for r in range(max(0, skip - 2 * h), indptr.size - 1):
        i = 2 * h + r
        sm, sc = f[i], 0.0
        for p in range(indptr[r], indptr[r + 1]):
            j = indices[p]
            sm += data[p, 0] * x[j]
            sc += data[p, 1] * y[j]
        out[i] = sm + sc


@njit(cache=True, fastmath=True)
def _inverse_product(inverse, reach, x, scratch):
    """``x = inverse x`` in place, each row over its non-zero columns ``reach[i]``.

    The vehicle's solve by its inverse: the rows are independent sums over contiguous
    views (they vectorise), where a banded substitution is a chain of dependent ones
    (measured, the 8-car train's 248 DOFs: 1.9 against 7.1 us).
    """
    for j in range(x.size):
        scratch[j] = x[j]
    for i in range(x.size):
        lo, hi = reach[i, 0], reach[i, 1]
        row, part = inverse[i, lo:hi], scratch[lo:hi]
        s = 0.0
        for j in range(row.size):
            s += row[j] * part[j]
        x[i] = s


@njit(cache=True)
def _newmark_update(b, y, v, acc, inertia, damping, lo, hi, h, c0, c2, n0, n1, n2):
    """Rows ``lo..hi-1``: Newmark's new state from the solution ``b`` of a step ``h``.

    ``c0 = 4 / h^2`` and ``c2 = 4 / h`` of the step taken; ``n0, n1, n2`` (``4 / h'^2``,
    ``2 / h'``, ``4 / h'``) of the next one, for its inertia and damping arguments.
    """
    for i in range(lo, hi):
        a_new = c0 * (b[i] - y[i]) - c2 * v[i] - acc[i]
        v[i] += 0.5 * h * (acc[i] + a_new)
        acc[i] = a_new
        y[i] = b[i]
        inertia[i] = n0 * y[i] + n2 * v[i] + acc[i]
        damping[i] = n1 * y[i] + v[i]


@njit(cache=True)
def newmark_coefficients(h, beta):
    """Newmark's coefficients (``gamma = 1/2``) of a step ``h`` for DOFs of parameter ``beta``.

    Parameters
    ----------
    h : float
        Time step (s).
    beta : float
        Newmark's ``beta``: 1/4 the average acceleration, 1/12 Fox and Goodwin's.

    Returns
    -------
    numpy.ndarray
        ``(p0, p1, p2, q0, q1, q2)``: the new acceleration is ``p0 (y1 - y) - p1 v - p2 a``
        and the step's right-hand side takes ``M (p0 y + p1 v + p2 a)`` and
        ``C (q0 y + q1 v + q2 a)`` (with ``S0 = K + q0 C + p0 M``).
    """
    return np.array(
        [
            1.0 / (beta * h * h),
            1.0 / (beta * h),
            0.5 / beta - 1.0,
            0.5 / (beta * h),
            0.5 / beta - 1.0,
            h * (0.25 / beta - 1.0),
        ]
    )


@njit(cache=True)
def _newmark_rows(b, y, v, acc, inertia, damping, lo, hi, h, coef):
    """Rows ``lo..hi-1``: Newmark's new state from the solution ``b``, any ``beta``.

    ``coef`` from :func:`newmark_coefficients`; the next step's inertia and damping
    arguments are those of the same step (the vehicle's rows, which never change step).
    """
    p0, p1, p2 = coef[0], coef[1], coef[2]
    for i in range(lo, hi):
        a_new = p0 * (b[i] - y[i]) - p1 * v[i] - p2 * acc[i]
        v[i] += 0.5 * h * (acc[i] + a_new)
        acc[i] = a_new
        y[i] = b[i]
    _newmark_arguments(y, v, acc, inertia, damping, lo, hi, coef)


@njit(cache=True)
def _newmark_arguments(y, v, acc, inertia, damping, lo, hi, coef):
    """Rows ``lo..hi-1``: the next step's inertia and damping arguments, any ``beta``.

    ``inertia = p0 y + p1 v + p2 a`` and ``damping = q0 y + q1 v + q2 a``, ``coef`` from
    :func:`newmark_coefficients`.
    """
    p0, p1, p2, q0, q1, q2 = coef[0], coef[1], coef[2], coef[3], coef[4], coef[5]
    for i in range(lo, hi):
        inertia[i] = p0 * y[i] + p1 * v[i] + p2 * acc[i]
        damping[i] = q0 * y[i] + q1 * v[i] + q2 * acc[i]


@njit(cache=True)
def _pair_up(x, y, xy):
    """``xy[j] = (x[j], y[j], x[j + h], y[j + h])``: the paired rows' arguments together.

    Row ``j`` of ``xy`` is what a pair of rows reads of column ``j`` (one cache line for
    all four), so the products read a quarter of the lines they would from ``x`` and ``y``.
    """
    h = xy.shape[0]
    for j in range(h):
        xy[j, 0] = x[j]
        xy[j, 1] = y[j]
        xy[j, 2] = x[j + h]
        xy[j, 3] = y[j + h]


@njit(cache=True)
def beyond(x, side, mesh, dofs, shape):
    """A wheel at ``x`` beyond the line's ends, on the track that goes on there.

    The statically condensed continuation (:mod:`ttbis_core.line.continuation`): the
    wheel's rail moves with the line's end node through the transfer ``t(d)`` (``d`` the
    distance past the end), in series with the flexibility ``f(d)`` of the continuation
    held at that node and of its element. Beyond the tabulated bays the transfer has
    decayed to rounding and the last bay's flexibility repeats.

    Parameters
    ----------
    x : float
        Wheel position (m), outside ``mesh.x[0]..mesh.x[-1]``.
    side : int
        0 right, 1 left.
    mesh : Mesh
        Its continuations (``beyond_*``).
    dofs : numpy.ndarray
        Receives 4 line DOFs (the end node's deflection and rotation, then 0, 0).
    shape : numpy.ndarray
        Receives their 4 weights (the transfer; 0, 0).

    Returns
    -------
    float
        ``f`` (m/N).
    """
    beta = np.zeros(1)
    rows = np.zeros(1, dtype=np.int64)
    positions, sides = np.full(1, x), np.full(1, side)
    _beyond_rows(positions, sides, rows, 1, mesh, dofs.reshape(1, 4), shape.reshape(1, 4), beta)
    return beta[0]


@njit(cache=True)
def _beyond_rows(x, side, rows, count, mesh, dofs, shape, beta):
    """:func:`beyond` for the wheels ``rows[:count]``, at ``x[c]`` on ``side[c]``.

    Each wheel's DOFs, weights and flexibility go into its rows of ``dofs``, ``shape`` and
    ``beta``. All of a step's wheels beyond the line in one call: a call per wheel, with
    the mesh's arrays for arguments, cost more than the work (measured: 64 wheels 8-10 us
    a step against 1.3 us in one loop).
    """
    xs = mesh.x
    ne = xs.size - 1
    n = mesh.beyond_transfer.shape[1]
    per_bay = mesh.beyond_per_bay
    transfer, table = mesh.beyond_transfer, mesh.beyond_flexibility
    for k in range(count):
        c = rows[k]
        end = 1 if x[c] >= xs[ne] else 0
        d = x[c] - xs[ne] if end == 1 else xs[0] - x[c]
        h = mesh.beyond_length[end]
        e = int(d / h)
        xi = d / h - e
        far = e >= n
        if far:
            e = n - per_bay + (e - n) % per_bay
        node = ne - 1 if end == 1 else 0
        first = 2 if end == 1 else 0
        dofs[c, 0] = mesh.dofs[side[c], node, first]
        dofs[c, 1] = mesh.dofs[side[c], node, first + 1]
        dofs[c, 2], dofs[c, 3] = 0, 0
        sign = 1.0 if end == 1 else -1.0  # the slope along d is -theta at the start
        shape[c, 0], shape[c, 1], shape[c, 2], shape[c, 3] = 0.0, 0.0, 0.0, 0.0
        if not far:
            for i in range(2):
                v = 0.0
                for p in range(transfer.shape[3] - 1, -1, -1):
                    v = v * xi + transfer[end, e, i, p]
                shape[c, i] = v if i == 0 else sign * v
        f = 0.0
        for p in range(table.shape[2] - 1, -1, -1):
            f = f * xi + table[end, e, p]
        beta[c] = f + flexibility(xi, h, mesh.rail_EI, mesh.rail_kGA)


@njit(cache=True)
def locate(t, mesh, wheels, speed, active, dofs, shape, on, beta, positions, rows):
    """Where every wheel is at ``t``: its rail element's DOFs, shape functions, flexibility.

    Parameters
    ----------
    t : float
        Time (s).
    mesh : Mesh
        The rails' elements.
    wheels : Wheels
        The contacts.
    speed : float
        Train speed (m/s).
    active : numpy.ndarray
        Each wheel's element at the last call (int64), updated: the scan starts there.
    dofs : numpy.ndarray
        Receives ``(wheels, 4)`` line DOFs.
    shape : numpy.ndarray
        Receives ``(wheels, 4)`` shape function values.
    on : numpy.ndarray
        Receives whether each wheel's rail moves with the line's DOFs (bool): on the line,
        or beyond it on the continuation (:func:`beyond`); else the rail is rigid.
    beta : numpy.ndarray
        Receives the flexibility in series under each wheel (m/N): the clamped element's
        on the line (:func:`ttbis_core.coupled.bubble.flexibility`), the continuation's
        beyond it, 0 on rigid ground.
    positions, rows : numpy.ndarray
        Scratch (float, int64; a row per wheel): the wheels' positions and those beyond
        the line on the continuation (:func:`_beyond_rows`, one call for them all).
    """
    xs = mesh.x
    ne = xs.size - 1
    outside = 0
    for c in range(wheels.x0.size):
        x = wheels.x0[c] + speed * t
        positions[c] = x
        inside = x > xs[0] and x < xs[ne]
        on[c] = inside or mesh.beyond_per_bay > 0
        beta[c] = 0.0
        if not inside:
            if mesh.beyond_per_bay > 0:
                rows[outside] = c
                outside += 1
                continue
            for i in range(4):
                dofs[c, i] = 0
                shape[c, i] = 0.0
            continue
        e = active[c]
        while e + 1 < ne and x >= xs[e + 1]:
            e += 1
        while e > 0 and x < xs[e]:
            e -= 1
        active[c] = e
        xi = (x - xs[e]) / (xs[e + 1] - xs[e])
        beta[c] = flexibility(xi, xs[e + 1] - xs[e], mesh.rail_EI, mesh.rail_kGA)
        s = wheels.side[c]
        for i in range(4):
            dofs[c, i] = mesh.dofs[s, e, i]
            v = 0.0
            for p in range(3, -1, -1):
                v = v * xi + mesh.coef[s, e, i, p]
            shape[c, i] = v
    if outside > 0:
        _beyond_rows(positions, wheels.side, rows, outside, mesh, dofs, shape, beta)


@njit(cache=True)
def _column(q, mesh, ops, columns, have, scratch):
    """Make sure rail DOF ``q``'s column of the line's ``S0^-1`` is kept (solve it once)."""
    r = mesh.rail_index[q]
    if have[r]:
        return
    W = mesh.window
    solve_column(ops.line_factor, q, W, scratch)
    for m in range(-W, W + 1):
        p = q + m
        columns[r, m + W] = scratch[p] if 0 <= p < scratch.size else 0.0
    have[r] = True


@njit(cache=True)
def _span(mesh):
    """The largest range of the line DOFs of a rail element that carry a shape function."""
    widest = 0
    for side in range(mesh.dofs.shape[0]):
        for e in range(mesh.dofs.shape[1]):
            lo, hi = mesh.rail_index.size, -1
            for i in range(4):
                if np.any(mesh.coef[side, e, i] != 0.0):  # else a held DOF (DOF 0, no shape)
                    lo = min(lo, mesh.dofs[side, e, i])
                    hi = max(hi, mesh.dofs[side, e, i])
            widest = max(widest, hi - lo)
    return widest


@njit(cache=True, fastmath=True)
def _influence(on, k, dofs, shape, W, rail_index, columns, U, first, size):
    """Each wheel's rail part of ``S0^-1 a_c`` (sign reversed) over its window, into ``U[c]``.

    ``U[c, p - first[c]] = sum_i shape[c, i] S0^-1[p, dofs[c, i]]`` for the line DOFs ``p``
    within the window of the element's DOFs (``size[c]`` of them from ``first[c]``): the
    wheel's entries of ``U^T S0^-1 U`` against every other wheel and its share of the
    correction ``S0^-1 U w`` are then read from one short row. ``size[c]`` is 0 for a
    wheel off the line (``on[c]`` False), a prescribed force (``k[c]`` 0) and a wheel
    whose shapes are all 0 (far beyond the line). ``W`` is the window, ``rail_index`` the
    mesh's (arrays, not the mesh: the call passes no large structure); all the wheels in
    one call (a call per wheel cost about 90 ns, measured).
    """
    for c in range(on.size):
        lo, hi = rail_index.size, -1
        for i in range(4):
            if shape[c, i] != 0.0:  # a held DOF has a zero shape
                lo = min(lo, dofs[c, i])
                hi = max(hi, dofs[c, i])
        size[c] = 0
        if not (on[c] and k[c] > 0.0 and hi >= 0):
            continue
        first[c] = lo - W
        size[c] = hi - lo + 2 * W + 1
        u = U[c]
        for p in range(size[c]):
            u[p] = 0.0
        for i in range(4):
            if shape[c, i] != 0.0:
                q = dofs[c, i]
                column = columns[rail_index[q]]
                shift = q - W - first[c]
                part = u[shift : shift + 2 * W + 1]  # a view: its index is never negative
                scale = shape[c, i]
                for m in range(2 * W + 1):
                    part[m] += scale * column[m]


@njit(cache=True)
def _nonzero_reach(A):
    """Per row of ``A`` the columns ``lo..hi-1`` outside which it is zero (``0, 0`` if all)."""
    reach = np.zeros((A.shape[0], 2), dtype=np.int64)
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            if A[i, j] != 0.0:
                if reach[i, 1] == 0:
                    reach[i, 0] = j
                reach[i, 1] = j + 1
    return reach


@njit(cache=True)
def _coupling(c, d, dofs, shape, U, first, size):
    """``a_c^T S0^-1 a_d`` on the line (its window): wheel ``c``'s shape against ``U[d]``."""
    h = 0.0
    for i in range(4):
        if shape[c, i] != 0.0:
            p = dofs[c, i] - first[d]
            if 0 <= p < size[d]:
                h += shape[c, i] * U[d, p]
    return h


@njit(cache=True)
def _wheel_matrix(
    H, g, wheels, wheel_coupling, dofs, shape, U, first, size, W, kc, beta, hertz, full
):
    """The wheels' matrix ``diag(f) + U^T S0^-1 U``, its lower triangle or in full.

    ``H[c, d] = a_c^T S0^-1 a_d``: the vehicle's ``E^T S0_v^-1 E`` (``wheel_coupling``)
    plus the line's part from the rows ``U`` (:func:`_influence`); on the diagonal each
    wheel's flexibility ``f``: ``1 / k'`` of its linear law, or its rail element's ``beta``
    for the Hertz law (whose own flexibility the Newton adds). A prescribed force
    (``k_c = 0``) is a row and column of the identity and its ``g_c`` is 0. The lower
    triangle is all the Cholesky of a symmetric vehicle reads; ``full`` for the LU of a
    non-symmetric one (creep). The line's part of a pair is summed only when wheel ``c``'s
    DOFs fall in wheel ``d``'s window (else it adds exactly 0: a long train's wheels meet
    only their neighbours' windows).
    """
    nc = g.size
    for c in range(nc):
        last = nc if full else c + 1
        if wheels.k[c] == 0.0:  # a prescribed force: w = 0, a row of the identity
            g[c] = 0.0
            for d in range(last):
                H[c, d] = 1.0 if c == d else 0.0
            continue
        # c's DOFs with a shape, from its window (:func:`_influence`; none: lo > hi)
        lo, hi = (first[c] + W, first[c] + size[c] - W - 1) if size[c] > 0 else (1, 0)
        for d in range(last):
            if wheels.k[d] == 0.0:
                H[c, d] = 0.0
                continue
            h = wheel_coupling[c, d]
            meet = size[d] > 0 and hi >= first[d] and lo < first[d] + size[d]
            if meet and wheels.side[c] == wheels.side[d]:  # the sides: uncoupled
                h += _coupling(c, d, dofs, shape, U, first, size)
            H[c, d] = h
        H[c, c] += beta[c] if hertz else 1.0 / kc[c]


@njit(cache=True)
def _roughness(t, wheels, prof, speed, r):
    """The irregularity under every wheel."""
    for c in range(wheels.x0.size):
        r[c] = 0.0
        if prof.on and wheels.rough[c] >= 0:
            r[c] = _profile(
                prof.x0, prof.dx, prof.r, prof.dr, wheels.rough[c], wheels.x0[c] + speed * t
            )[0]


@njit(cache=True)
def _lateral_profile(t, wheels, prof, speed, rough):
    """The lateral profile of every wheel's rail under it, into ``rough[:, 2]``."""
    for c in range(wheels.x0.size):
        rough[c, 2] = 0.0
        if prof.lateral_on and wheels.lateral[c] >= 0:
            x = wheels.x0[c] + speed * t
            side = wheels.lateral[c]
            rough[c, 2] = _profile(prof.x0, prof.dx, prof.lateral, prof.dlateral, side, x)[0]


@njit(cache=True)
def _add_lateral_loads(b, wheels, rough):
    """``b += sum_c g_c r_y,c``: each wheel's lateral spring anchored at its rail's profile."""
    for c in range(wheels.x0.size):
        for p in range(wheels.g_ptr[c], wheels.g_ptr[c + 1]):
            b[wheels.g_dof[p]] += wheels.g_coef[p] * rough[c, 2]


@njit(cache=True)
def _laws(wheels, beta, k, p0):
    """Each wheel's contact law in series with its rail element (see :mod:`.bubble`).

    ``k' = k / (1 + k beta)``, ``P0' = P0 / (1 + k beta)``; a prescribed force (``k = 0``)
    keeps its force.
    """
    for c in range(wheels.x0.size):
        soft = 1.0 + wheels.k[c] * beta[c]
        k[c] = wheels.k[c] / soft
        p0[c] = wheels.p0[c] / soft


@njit(cache=True)
def _record_losses(t, force, in_air, losses, loss_count):
    """Open a loss row for a wheel that left the rail at ``t``, close it when it lands."""
    for c in range(force.size):
        flying = force[c] <= 0.0
        if flying and in_air[c] < 0:
            k = loss_count[0]
            loss_count[0] += 1
            in_air[c] = k if k < losses.shape[0] else losses.shape[0]
            if k < losses.shape[0]:
                losses[k, 0] = c
                losses[k, 1] = t
                losses[k, 2] = np.nan
        elif not flying and in_air[c] >= 0:
            if in_air[c] < losses.shape[0]:
                losses[in_air[c], 2] = t
            in_air[c] = -1


@njit(cache=True)
def _extras(y, wheels, dofs, shape, on, r, beta, k, p0, extras, x_first, out, groups):
    """Contact forces, rail deflection under each wheel, largest group rows, position.

    The groups' rows are the line's: ``groups`` False (a step at which the line holds its
    state, :class:`FreeLine`) leaves their largest as they were.
    """
    nc = wheels.x0.size
    for c in range(nc):
        rail = 0.0
        if on[c]:
            for i in range(4):
                rail += shape[c, i] * y[dofs[c, i]]
        wheel = 0.0
        for p in range(wheels.e_ptr[c], wheels.e_ptr[c + 1]):
            wheel += wheels.e_coef[p] * y[wheels.e_dof[p]]
        force = p0[c] + k[c] * (wheel - rail - r[c])
        out[c] = force
        out[nc + c] = rail + beta[c] * force
    k = 2 * nc
    one = np.uint64(1)  # the rows are unsigned (:class:`Extras`)
    for g in range(extras.group_ptr.size - 1 if groups else 0):
        best = -np.inf
        for row in range(extras.group_ptr[g], extras.group_ptr[g + 1]):
            s = 0.0
            for p in range(extras.row_ptr[row], extras.row_ptr[row + one]):
                s += extras.row_coef[p] * y[extras.row_idx[p]]
            best = max(best, s)
        out[k + g] = best
    out[k + extras.group_ptr.size - 1] = x_first


@njit(cache=True)
def run(
    y0,
    v0,
    acc0,
    nsteps,
    every,
    mesh,
    wheels,
    ops,
    prof,
    probes,
    extras,
    x_first0,
    nchan,
    window_store,
    losses,
    loss_count,
    free,
):
    """Integrate the coupled system from the state ``y0, v0, acc0`` for ``nsteps``.

    Parameters
    ----------
    y0 : numpy.ndarray
        Static displacements at ``t = 0`` (line then vehicle DOFs).
    v0, acc0 : numpy.ndarray
        Velocities and accelerations at ``t = 0`` (those of the static solution moving
        with the wheels: :attr:`ttbis_core.coupled.CoupledSystem.v0`); ``acc0`` must
        satisfy the equations of motion at ``t = 0``.
    nsteps : int
        Number of steps; steps ``0..nsteps`` are recorded.
    every : int
        Store every ``every``-th step in the history.
    mesh : Mesh
        The rails' elements and the window.
    wheels : Wheels
        The contacts.
    ops : Operators
        The constant matrices and factors.
    prof : Profile
        The irregularity (:class:`ttbis_core.layouts.Profile`).
    probes : Probes
        The linear output channels (:class:`ttbis_core.layouts.Probes`): an index below
        ``n`` reads ``y``, one from ``3 n`` reads ``y''``.
    extras : Extras
        The group-maximum channels.
    x_first0 : float
        Position of the first axle at ``t = 0`` (m).
    nchan : int
        Number of channels: probes, contact forces, rail under the wheels, groups,
        position.
    window_store : numpy.ndarray
        ``(rail DOFs, 2 window + 1)`` storage of the inverse's columns.
    losses : numpy.ndarray
        ``(capacity, 3)``: receives the Hertz contacts' losses as rows ``(contact, start,
        end)`` (s; ``end`` NaN while the wheel is still in the air), as
        :func:`ttbis_core.kernel.rk4` records them.
    loss_count : numpy.ndarray
        One int64: receives the number of losses (more than ``capacity`` when some were
        not stored).
    free : FreeLine
        The line's free phase, once no wheel is on it or near it (none: ``start`` past
        ``nsteps``).

    Returns
    -------
    buffers : tuple of numpy.ndarray
        ``(Y, peak, tpeak, low, tlow, last)`` as :func:`ttbis_core.kernel.rk4` returns.
    status : int
        :data:`STATUS_OK`, :data:`STATUS_NONFINITE` or :data:`STATUS_NEWTON` (the Hertz
        forces did not converge).
    step : int
        The last step recorded.
    columns : int
        Columns of the line's inverse solved.
    """
    dt, speed, nl = ops.dt, ops.speed, ops.n_line
    n = y0.size
    nv = n - nl
    nc = wheels.x0.size
    a0, a1, a2 = 4.0 / (dt * dt), 2.0 / dt, 4.0 / dt
    start, stop, ratio = free.start, free.stop, free.ratio
    dt_free = ratio * dt  # the line's step in its free phase
    f0, f1, f2 = 4.0 / (dt_free * dt_free), 2.0 / dt_free, 4.0 / dt_free
    X = np.zeros(2 * n)  # [y, y'] and [., y'']: the probes read y and y'' (never dX[:n])
    dX = np.zeros(2 * n)
    y, v, acc = X[:n], X[n:], dX[n:]
    y[:] = y0
    v[:] = v0
    acc[:] = acc0
    b = np.empty(n)
    # the inertia and damping arguments of the next step
    inertia = a0 * y + a2 * v + acc
    damping = a1 * y + v
    vehicle_coef = newmark_coefficients(dt, ops.vehicle_beta)
    _newmark_arguments(y, v, acc, inertia, damping, nl, n, vehicle_coef)  # the vehicle's
    xy = np.empty((ops.products.pairs, 4))
    _pair_up(inertia, damping, xy)
    scratch = np.empty(nl)
    active = np.zeros(nc, dtype=np.int64)
    positions = np.empty(nc)  # locate's scratch
    vehicle_scratch = np.empty(nv)
    outside = np.empty(nc, dtype=np.int64)
    dofs = np.zeros((nc, 4), dtype=np.int64)
    shape = np.zeros((nc, 4))
    on = np.zeros(nc, dtype=np.bool_)
    beta = np.zeros(nc)
    kc = np.empty(nc)  # the contact laws with the rail element in series
    pc = np.empty(nc)
    hertz_run = nc > 0 and wheels.hertz.max() > 0.0  # every wheel on the Hertz law
    force = wheels.p0.copy()  # the Hertz forces, from the static ones
    s_free = np.empty(nc)
    zeros = np.zeros(nc)
    in_air = np.zeros(nc, dtype=np.int64) - 1  # the loss row of a wheel in the air
    tolerance = HERTZ_TOLERANCE * max(1.0, wheels.p0.max()) if nc > 0 else 0.0
    loss_count[0] = 0
    r = np.zeros(nc)
    g = np.empty(nc)
    first = np.zeros(nc, dtype=np.int64)
    size = np.zeros(nc, dtype=np.int64)
    U = np.empty((nc, _span(mesh) + 2 * mesh.window + 1))
    W, rail_index = mesh.window, mesh.rail_index
    reach = _nonzero_reach(ops.vehicle_wheels)
    H = np.empty((nc, nc))
    have = np.zeros(window_store.shape[0], dtype=np.bool_)
    nextra = nchan - (probes.ptr.size - 1)
    extra = np.empty(nextra)
    buf = _buffers(nsteps, every, nchan)
    rough = np.zeros((nc, 3))  # column 2: the lateral profile (the lateral force channels)
    line_steps = True  # whether the line takes a step (not in a free phase's holds)
    for step in range(nsteps + 1):
        t = step * dt
        # part: wheel geometry and contact laws
        locate(t, mesh, wheels, speed, active, dofs, shape, on, beta, positions, outside)
        _laws(wheels, beta, kc, pc)
        _roughness(t, wheels, prof, speed, r)
        if prof.lateral_on:
            _lateral_profile(t, wheels, prof, speed, rough)
        if step > 0:
            free_now = start < step <= stop  # the line's step ends here: ratio * dt
            line_steps = not free_now or (step - start) % ratio == 0  # else it holds
            # right-hand side: loads at t plus the inertia and damping of the last state
            # part: inertia and damping products
            skip = 0 if line_steps else nl
            _inertia_damping_add(b, ops.f0, ops.products, xy, inertia, damping, skip)
            # part: wheel loads
            if prof.lateral_on:
                _add_lateral_loads(b, wheels, rough)
            for c in range(nc if not hertz_run else 0):  # Hertz: the forces come below
                w = pc[c] - kc[c] * r[c]
                if on[c]:
                    for i in range(4):
                        b[dofs[c, i]] += w * shape[c, i]
                for p in range(wheels.e_ptr[c], wheels.e_ptr[c + 1]):
                    b[wheels.e_dof[p]] -= w * wheels.e_coef[p]
            # z = S0^-1 b, block by block
            # part: line solve
            if line_steps:
                scaled = free.scaled if free_now else ops.line_scaled
                packed = free.packed if free_now else ops.line_packed
                regions = ops.line_regions
                ops.line_solver(
                    address(scaled),
                    address(b),
                    nl,
                    ops.line_split,
                    address(packed),
                    address(regions),
                    regions.shape[0],
                    packed.size,
                )
            # part: vehicle solve
            _inverse_product(ops.vehicle_inverse, ops.vehicle_reach, b[nl:], vehicle_scratch)
            # the wheels' small system
            # part: wheels' right-hand side and new columns
            for c in range(nc):
                s = 0.0
                for p in range(wheels.e_ptr[c], wheels.e_ptr[c + 1]):
                    s += wheels.e_coef[p] * b[wheels.e_dof[p]]
                if on[c] and wheels.k[c] > 0.0:
                    for i in range(4):
                        if shape[c, i] != 0.0:  # a held DOF has a zero shape
                            s -= shape[c, i] * b[dofs[c, i]]
                            if not have[mesh.rail_index[dofs[c, i]]]:  # solved once
                                _column(dofs[c, i], mesh, ops, window_store, have, scratch)
                g[c] = s
            # part: wheels' rows over their windows
            _influence(on, wheels.k, dofs, shape, W, rail_index, window_store, U, first, size)
            # part: wheels' matrix
            _wheel_matrix(
                H,
                g,
                wheels,
                ops.wheel_coupling,
                dofs,
                shape,
                U,
                first,
                size,
                W,
                kc,
                beta,
                hertz_run,
                not ops.symmetric,
            )
            # part: wheels' solve
            if hertz_run:
                for c in range(nc):
                    s_free[c] = wheels.delta0[c] + g[c] - r[c]
                    for d in range(c if ops.symmetric else 0):  # the upper triangle
                        H[d, c] = H[c, d]  # (for the Newton's products)
                if hertz_solve(s_free, H, wheels.hertz, force, tolerance) < 0:
                    return buf, STATUS_NEWTON, step, int(have.sum())
                _record_losses(step * dt, force, in_air, losses, loss_count)
                w = force
            else:
                solved = spd_solve(H, g) if ops.symmetric else lu_solve(H, g)
                if not solved:
                    g[:] = np.nan  # not positive definite, or singular: the run stops as non-finite
                w = g
            # y = z - S0^-1 U w: on the line, the rows U[c] under the wheels
            # part: line correction
            for c in range(nc):
                if size[c] > 0:
                    lo = max(0, first[c])
                    u = U[c, lo - first[c] : min(nl, first[c] + size[c]) - first[c]]
                    line = b[lo : lo + u.size]
                    for p in range(u.size):
                        line[p] += w[c] * u[p]
            # part: vehicle correction
            for i in range(nv):
                s = 0.0
                for c in range(reach[i, 0], reach[i, 1]):  # the others' entries are 0
                    s += ops.vehicle_wheels[i, c] * w[c]
                b[nl + i] -= s
            # part: update and the pairs' layout
            if line_steps:  # the step taken, then the line's next one
                h, c0, c2 = (dt_free, f0, f2) if free_now else (dt, a0, a2)
                n0, n1, n2 = (f0, f1, f2) if start <= step < stop else (a0, a1, a2)
                _newmark_update(b, y, v, acc, inertia, damping, 0, nl, h, c0, c2, n0, n1, n2)
                _pair_up(inertia, damping, xy)
            _newmark_rows(b, y, v, acc, inertia, damping, nl, n, dt, vehicle_coef)
        # part: outputs
        if hertz_run:  # the forces as solved: a zero spring with the force as its preload
            k_now, p_now = zeros, force
        else:
            k_now, p_now = kc, pc
        x_first = x_first0 + speed * t
        _extras(
            y, wheels, dofs, shape, on, r, beta, k_now, p_now, extras, x_first, extra, line_steps
        )
        if not _record(step, t, X, dX, extra, probes, buf, every, rough):
            return buf, STATUS_NONFINITE, step, int(have.sum())
        if not math.isfinite(extra[0]):
            return buf, STATUS_NONFINITE, step, int(have.sum())
    return buf, STATUS_OK, nsteps, int(have.sum())
