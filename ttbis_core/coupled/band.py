"""Banded matrices: storage, Cholesky factor and solve, and LU for non-symmetric ones (compiled).

A symmetric matrix of half-bandwidth ``b`` (``A[i, j] = 0`` for ``|i - j| > b``) is kept in
its lower band, ``band[j, d] = A[j + d, j]`` for ``d = 0..b`` (LAPACK's lower storage,
transposed so that a column's band is contiguous in memory). Its
Cholesky factor ``A = L L^T`` has the same band, so factoring costs ``n b^2`` and a solve
``4 n b`` operations: for a line ordered along x that is a fixed small number per DOF.
"""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
from pathlib import Path

import numpy as np
from numba import carray, cfunc, njit, types
from numba.extending import intrinsic
from scipy import sparse

from ..errors import ParameterError


def half_bandwidth(A: sparse.spmatrix) -> int:
    """The largest ``|i - j|`` over the non-zeros of ``A``.

    Parameters
    ----------
    A : scipy.sparse matrix
        Square.

    Returns
    -------
    int
        0 for a diagonal (or empty) matrix.
    """
    coo = sparse.coo_matrix(A)
    if coo.nnz == 0:
        return 0
    return int(np.max(np.abs(coo.row.astype(np.int64) - coo.col)))


def lower_band(A: sparse.spmatrix, b: int | None = None) -> np.ndarray:
    """The lower band of symmetric ``A``: ``band[j, d] = A[j + d, j]``.

    Parameters
    ----------
    A : scipy.sparse matrix
        Symmetric, square (only its lower triangle is read).
    b : int, optional
        Half-bandwidth (default :func:`half_bandwidth`).

    Returns
    -------
    numpy.ndarray
        Shape ``(n, b + 1)``.
    """
    b = half_bandwidth(A) if b is None else b
    coo = sparse.tril(sparse.coo_matrix(A)).tocoo()
    band = np.zeros((A.shape[0], b + 1))
    np.add.at(band, (coo.col, coo.row - coo.col), coo.data)
    return band


@njit(cache=True)
def _factor(band):
    """Cholesky factor of a lower band in place; returns the first column with a pivot <= 0."""
    n, b1 = band.shape
    for j in range(n):
        last = min(b1 - 1, n - 1 - j)
        for k in range(max(0, j - b1 + 1), j):
            ljk = band[k, j - k]
            if ljk == 0.0:
                continue
            for i in range(0, min(b1 - 1 - (j - k), last) + 1):
                band[j, i] -= band[k, i + j - k] * ljk
        pivot = band[j, 0]
        if not pivot > 0.0:
            return j
        root = math.sqrt(pivot)
        band[j, 0] = root
        for i in range(1, last + 1):
            band[j, i] /= root
    return -1


def factor(band: np.ndarray, what: str = "matrix") -> np.ndarray:
    """The banded Cholesky factor ``L`` of a symmetric positive definite lower band.

    Parameters
    ----------
    band : numpy.ndarray
        Lower band (see :func:`lower_band`); not changed.
    what : str
        What the matrix is, for the error message.

    Returns
    -------
    numpy.ndarray
        ``L`` in the same storage.

    Raises
    ------
    ParameterError
        When the matrix is not positive definite (a DOF without mass or restraint).
    """
    L = np.ascontiguousarray(band, dtype=float).copy()
    bad = _factor(L)
    if bad >= 0:
        raise ParameterError(
            f"the {what} is not positive definite (pivot {bad} of {L.shape[0]}): a DOF "
            "without mass, or a negative stiffness; check the parameters"
        )
    return L


@njit(cache=True, fastmath=True)
def solve(L, x):
    """Solve ``L L^T y = x`` in place (``x`` becomes ``y``) with the banded factor ``L``.

    Parameters
    ----------
    L : numpy.ndarray
        Banded Cholesky factor from :func:`factor`, shape ``(n, b + 1)``.
    x : numpy.ndarray
        Right-hand side (``n``), overwritten with the solution.
    """
    n, b1 = L.shape
    for j in range(n):
        xj = x[j] / L[j, 0]
        x[j] = xj
        for i in range(1, min(b1, n - j)):
            x[j + i] -= L[j, i] * xj
    for j in range(n - 1, -1, -1):
        s = x[j]
        for i in range(1, min(b1, n - j)):
            s -= L[j, i] * x[j + i]
        x[j] = s / L[j, 0]


@njit(cache=True, fastmath=True)
def solve_column(L, q, reach, x):
    """The column ``q`` of ``A^-1`` near ``q``, for an inverse that decays along the band.

    Solves ``L L^T x = e_q`` with the forward pass stopped ``2 reach`` rows after ``q`` and
    the backward pass started there and stopped ``reach`` rows before ``q``: the entries
    within ``reach`` of ``q`` are those of the full solve wherever the column has decayed
    below rounding within ``reach`` (the caller's window), at a cost of ``6 reach b``
    instead of ``4 n b``. Entries outside ``[q - reach, q + reach]`` are left undefined.

    Parameters
    ----------
    L : numpy.ndarray
        Banded Cholesky factor from :func:`factor`, shape ``(n, b + 1)``.
    q : int
        The column.
    reach : int
        Rows on each side of ``q`` wanted.
    x : numpy.ndarray
        Work and result (``n``).
    """
    n, b1 = L.shape
    stop = min(n, q + 2 * reach + 1)
    start = max(0, q - reach)
    for j in range(q, stop):
        x[j] = 0.0
    x[q] = 1.0
    for j in range(q, stop):
        xj = x[j] / L[j, 0]
        x[j] = xj
        for i in range(1, min(b1, stop - j)):
            x[j + i] -= L[j, i] * xj
    for j in range(stop - 1, start - 1, -1):
        s = x[j] if j >= q else 0.0
        for i in range(1, min(b1, stop - j)):
            s -= L[j, i] * x[j + i]
        x[j] = s / L[j, 0]


def split_point(L: np.ndarray) -> int:
    """The row nearest the middle before which the band never reaches past it.

    Rows ``0..h-1`` and ``h..n-1`` of a factor split there are uncoupled: the two blocks
    of a block-diagonal matrix (the line's two sides).

    Parameters
    ----------
    L : numpy.ndarray
        Lower band (or its factor), shape ``(n, b + 1)``.

    Returns
    -------
    int
        ``h`` in ``1..n``; ``n`` when no row splits the matrix.
    """
    n, b1 = L.shape
    nonzero = L[:, 1:] != 0.0
    last = np.where(nonzero.any(axis=1), b1 - 1 - np.argmax(nonzero[:, ::-1], axis=1), 0)
    reach = np.maximum.accumulate(np.arange(n) + last)  # deepest row met by rows <= j
    ok = np.flatnonzero(reach[:-1] < np.arange(1, n)) + 1
    if ok.size == 0:
        return n
    return int(ok[np.argmin(np.abs(ok - n / 2))])


@njit(cache=True, fastmath=True)
def _forward(L, inv, x, lo, hi):
    """Forward pass of rows ``lo..hi-1`` of a block ending at ``hi``."""
    b1 = L.shape[1]
    for j in range(lo, hi):
        xj = x[j] * inv[j]
        x[j] = xj
        for i in range(1, min(b1, hi - j)):
            x[j + i] -= L[j, i] * xj


@njit(cache=True, fastmath=True)
def _backward(L, inv, x, lo, hi):
    """Backward pass of rows ``hi-1..lo`` of a block ending at ``hi``."""
    b1 = L.shape[1]
    for j in range(hi - 1, lo - 1, -1):
        s = x[j]
        for i in range(1, min(b1, hi - j)):
            s -= L[j, i] * x[j + i]
        x[j] = s * inv[j]


@njit(cache=True, fastmath=True)
def solve_split(L, inv, h, x):
    """Solve ``L L^T y = x`` in place for a factor of two uncoupled blocks split at ``h``.

    The rows of the two blocks are taken in pairs (row ``j`` and row ``h + j``) while both
    have their full band inside their block, then the rest of each block alone.

    Parameters
    ----------
    L : numpy.ndarray
        Banded Cholesky factor from :func:`factor`, shape ``(n, b + 1)``.
    inv : numpy.ndarray
        ``1 / L[:, 0]``.
    h : int
        First row of the second block (:func:`split_point`); ``n`` for a single block.
    x : numpy.ndarray
        Right-hand side (``n``), overwritten with the solution.
    """
    n, b1 = L.shape
    m = max(0, min(h, n - h) - b1)
    for j in range(m):
        k = h + j
        x0 = x[j] * inv[j]
        x1 = x[k] * inv[k]
        x[j] = x0
        x[k] = x1
        for i in range(1, b1):
            x[j + i] -= L[j, i] * x0
            x[k + i] -= L[k, i] * x1
    _forward(L, inv, x, m, h)
    _forward(L, inv, x, h + m, n)
    _backward(L, inv, x, h + m, n)
    _backward(L, inv, x, m, h)
    for j in range(m - 1, -1, -1):
        k = h + j
        s0 = x[j]
        s1 = x[k]
        for i in range(1, b1):
            s0 -= L[j, i] * x[j + i]
            s1 -= L[k, i] * x[k + i]
        x[j] = s0 * inv[j]
        x[k] = s1 * inv[k]


@njit(cache=True)
def spd_solve(A, x):
    """Solve ``A y = x`` in place for a small dense symmetric positive definite ``A``.

    Cholesky on the envelope of ``A``'s lower triangle: a row's entries before its first
    non-zero stay zero in the factor and are skipped (a product with them adds exactly 0,
    so the result is the full Cholesky's, bit for bit, at the cost of the envelope: the
    wheels of a long train couple only with their neighbours). Down each column the loops
    stop after the last row whose envelope reaches it, so the cost is the envelope's, not
    ``m^2`` (the 8-car train's 64 wheels, cars uncoupled: measured 6.6 against 2.3 us).
    One small index array is allocated; ``A``'s lower triangle is overwritten by the
    factor.

    Parameters
    ----------
    A : numpy.ndarray
        ``(m, m)``, symmetric positive definite (its lower triangle is read).
    x : numpy.ndarray
        Right-hand side (``m``), overwritten with the solution.

    Returns
    -------
    bool
        False when a pivot is not positive (``x`` is then undefined).
    """
    m = x.size
    index = np.empty(2 * m, dtype=np.int64)
    start = index[:m]  # first non-zero of each row (the diagonal at most)
    stop = index[m:]  # one past the last row whose envelope holds the column
    for i in range(m):
        k = 0
        while k < i and A[i, k] == 0.0:
            k += 1
        start[i] = k
        stop[i] = i + 1
        for j in range(k, i):
            stop[j] = i + 1
    for j in range(m):
        s = A[j, j]
        for k in range(start[j], j):
            s -= A[j, k] * A[j, k]
        if not s > 0.0:
            return False
        d = math.sqrt(s)
        A[j, j] = d
        for i in range(j + 1, stop[j]):
            if start[i] > j:
                continue  # A[i, j] is 0 and stays 0
            s = A[i, j]
            for k in range(max(start[i], start[j]), j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s / d
    for i in range(m):
        s = x[i]
        for k in range(start[i], i):
            s -= A[i, k] * x[k]
        x[i] = s / A[i, i]
    for i in range(m - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, stop[i]):
            if start[k] <= i:
                s -= A[k, i] * x[k]
        x[i] = s / A[i, i]
    return True


# ---------------------------------------------------------------------------------------
# Non-symmetric matrices (the vehicle with the creep forces): banded and dense LU with
# partial pivoting.
#
# A general banded matrix of ``kl`` sub- and ``ku`` super-diagonals is kept column by
# column, ``band[j, kl + ku + i - j] = A[i, j]`` (LAPACK's ``gbtrf`` storage, transposed so
# that a column is contiguous): the first ``kl`` entries of a column are room for the fill
# of the row interchanges, which widen ``U`` to ``kl + ku`` super-diagonals. Factoring
# costs about ``n kl (kl + ku)`` and a solve ``n (3 kl + 2 ku)`` operations: for the
# vehicle (its DOFs numbered car by car) a fixed small number per DOF, as the Cholesky.


def general_band(A: sparse.spmatrix) -> tuple[np.ndarray, int, int]:
    """The band of a square, not necessarily symmetric ``A`` in the LU's storage.

    Parameters
    ----------
    A : scipy.sparse matrix
        Square.

    Returns
    -------
    band : numpy.ndarray
        Shape ``(n, 2 kl + ku + 1)``: ``band[j, kl + ku + i - j] = A[i, j]``, the first
        ``kl`` entries of every column zero (room for the fill).
    kl, ku : int
        Sub- and super-diagonals of ``A`` (the largest ``i - j`` and ``j - i`` of its
        non-zeros).
    """
    coo = sparse.coo_matrix(A)
    offset = coo.row.astype(np.int64) - coo.col
    kl = int(max(0, offset.max(initial=0)))
    ku = int(max(0, -offset.min(initial=0)))
    band = np.zeros((A.shape[0], 2 * kl + ku + 1))
    np.add.at(band, (coo.col, kl + ku + offset), coo.data)
    return band, kl, ku


@njit(cache=True)
def _lu_band_factor(band, kl, pivots):
    """LU with partial pivoting of a general band in place; the first zero pivot or -1."""
    n, width = band.shape
    top = width - 1 - kl  # kl + ku: the row of the diagonal in a column's storage
    for j in range(n):
        below = min(kl, n - 1 - j)
        p = 0
        for i in range(1, below + 1):
            if abs(band[j, top + i]) > abs(band[j, top + p]):
                p = i
        pivots[j] = j + p
        if band[j, top + p] == 0.0:
            return j
        last = min(n - 1, j + top)  # the rightmost column rows j and j + p may reach
        if p != 0:
            for col in range(j, last + 1):
                r = top + j - col
                band[col, r], band[col, r + p] = band[col, r + p], band[col, r]
        pivot = band[j, top]
        for i in range(1, below + 1):
            band[j, top + i] /= pivot
        for col in range(j + 1, last + 1):
            r = top + j - col
            a = band[col, r]
            if a != 0.0:
                for i in range(1, below + 1):
                    band[col, r + i] -= band[j, top + i] * a
    return -1


def lu_band_factor(
    band: np.ndarray, kl: int, what: str = "matrix"
) -> tuple[np.ndarray, np.ndarray]:
    """The LU factors with partial pivoting of a general band (LAPACK's ``gbtrf``).

    Parameters
    ----------
    band : numpy.ndarray
        From :func:`general_band`; not changed.
    kl : int
        Its sub-diagonals.
    what : str
        What the matrix is, for the error message.

    Returns
    -------
    factors : numpy.ndarray
        ``U`` (``kl + ku`` super-diagonals) and the multipliers of ``L`` in the same storage.
    pivots : numpy.ndarray
        Row ``j`` was interchanged with row ``pivots[j]`` at step ``j`` (int64).

    Raises
    ------
    ParameterError
        When the matrix is singular (a zero pivot).
    """
    factors = np.ascontiguousarray(band, dtype=float).copy()
    pivots = np.zeros(factors.shape[0], dtype=np.int64)
    bad = _lu_band_factor(factors, kl, pivots)
    if bad >= 0:
        raise ParameterError(
            f"the {what} is singular (pivot {bad} of {factors.shape[0]}): a DOF without mass "
            "or restraint; check the parameters"
        )
    return factors, pivots


@njit(cache=True, fastmath=True)
def lu_band_solve(factors, pivots, kl, x):
    """Solve ``A y = x`` in place with the banded LU factors of :func:`lu_band_factor`.

    Parameters
    ----------
    factors : numpy.ndarray
        From :func:`lu_band_factor`, shape ``(n, 2 kl + ku + 1)``.
    pivots : numpy.ndarray
        Its row interchanges.
    kl : int
        Sub-diagonals of ``A``.
    x : numpy.ndarray
        Right-hand side (``n``), overwritten with the solution.
    """
    n, width = factors.shape
    top = width - 1 - kl
    for j in range(n):  # L: the interchanges and multipliers of each column in turn
        p = pivots[j]
        xj = x[p]
        x[p] = x[j]
        x[j] = xj
        for i in range(1, min(kl, n - 1 - j) + 1):
            x[j + i] -= factors[j, top + i] * xj
    for j in range(n - 1, -1, -1):  # U, column by column
        xj = x[j] / factors[j, top]
        x[j] = xj
        for r in range(max(0, top - j), top):
            x[j - top + r] -= factors[j, r] * xj


@njit(cache=True)
def lu_solve(A, x):
    """Solve ``A y = x`` in place for a small dense ``A`` by LU with partial pivoting.

    The wheels' system with the creep forces, whose vehicle part is not symmetric (LAPACK's
    ``getrf`` and ``getrs`` in a few loops: no allocation). ``A`` is overwritten by its
    factors.

    Parameters
    ----------
    A : numpy.ndarray
        ``(m, m)``.
    x : numpy.ndarray
        Right-hand side (``m``), overwritten with the solution.

    Returns
    -------
    bool
        False when ``A`` is singular (a zero pivot; ``x`` is then undefined).
    """
    m = x.size
    for j in range(m):
        p = j
        for i in range(j + 1, m):
            if abs(A[i, j]) > abs(A[p, j]):
                p = i
        if A[p, j] == 0.0:
            return False
        if p != j:
            for k in range(m):
                A[j, k], A[p, k] = A[p, k], A[j, k]
            x[j], x[p] = x[p], x[j]
        pivot = A[j, j]
        for i in range(j + 1, m):
            factor = A[i, j] / pivot
            A[i, j] = factor
            if factor != 0.0:
                for k in range(j + 1, m):
                    A[i, k] -= factor * A[j, k]
                x[i] -= factor * x[j]
    for i in range(m - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, m):
            s -= A[i, k] * x[k]
        x[i] = s / A[i, i]
    return True


# ---------------------------------------------------------------------------------------
# The split solve with its chains in registers, generated for each bandwidth it needs.
#
# A row of the solve is short (``b`` products) and the next row needs its result, so the
# loops above spend their time on loads and stores of the few entries in flight and on
# loop control. With ``b`` fixed, the entries in flight are ``b`` local variables per
# block, rotated from row to row (a register window), and the loop body is straight code.
# The factor is scaled by its pivots (``A[j, i] = L[j, i] / L[j, 0]``, ``A[j, 0] =
# 1 / L[j, 0]``), so each row's dependence on the last is one fused multiply-add.

#: largest half-bandwidth solved with its entries in registers (two blocks of ``b`` entries
#: in flight fit the 32 vector registers of x86-64 with AVX-512 up to about 14)
MAX_ROTATED = 14


def scaled_factor(L: np.ndarray) -> np.ndarray:
    """The factor scaled by its pivots, for :func:`region_solver`.

    Parameters
    ----------
    L : numpy.ndarray
        Banded Cholesky factor from :func:`factor`, shape ``(n, b + 1)``.

    Returns
    -------
    numpy.ndarray
        ``A[j, 0] = 1 / L[j, 0]`` and ``A[j, i] = L[j, i] / L[j, 0]`` (C-ordered).
    """
    inv = 1.0 / L[:, 0]
    A = L * inv[:, None]
    A[:, 0] = inv
    return np.ascontiguousarray(A)


@njit(cache=True, fastmath={"contract"})
def _forward_scaled(A, x, lo, hi):
    """Forward pass of rows ``lo..hi-1`` of a block ending at ``hi`` (scaled factor)."""
    b1 = A.shape[1]
    for j in range(lo, hi):
        xj = x[j]
        x[j] = xj * A[j, 0]
        for i in range(1, min(b1, hi - j)):
            x[j + i] -= A[j, i] * xj


@njit(cache=True, fastmath={"contract"})
def _backward_scaled(A, x, lo, hi):
    """Backward pass of rows ``hi-1..lo`` of a block ending at ``hi`` (scaled factor)."""
    b1 = A.shape[1]
    for j in range(hi - 1, lo - 1, -1):
        s = x[j] * A[j, 0]
        for i in range(min(b1, hi - j) - 1, 0, -1):
            s -= A[j, i] * x[j + i]
        x[j] = s


def _window(name, b):
    """``name0, ..., name{b-1}``."""
    return ", ".join(f"{name}{k}" for k in range(b))


def _source_directory() -> Path | None:
    """A writable directory for the generated sources (numba caches their compiled code
    beside them), or None: then each process compiles its solver again (about 1 s)."""
    root = os.environ.get("NUMBA_CACHE_DIR") or os.environ.get("XDG_CACHE_HOME")
    base = Path(root) if root else Path.home() / ".cache"
    directory = base / "ttbis" / "band"
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return directory if os.access(directory, os.W_OK) else None


def _source_file(source: str) -> str | None:
    """The generated source written once to a file named by its hash (atomically)."""
    directory = _source_directory()
    if directory is None:
        return None
    digest = hashlib.sha256(source.encode()).hexdigest()[:16]
    path = directory / f"split_solve_{digest}.py"
    try:
        if not path.exists() or path.read_text() != source:
            with tempfile.NamedTemporaryFile("w", dir=directory, delete=False) as tmp:
                tmp.write(source)
            os.replace(tmp.name, path)
    except OSError:  # unreadable or unwritable: compile in memory
        return None
    return str(path)


@intrinsic
def address(typingctx, array):
    """The data pointer of a contiguous array (compiled code only), for :func:`region_solver`.

    Parameters
    ----------
    typingctx : numba.core.typing.Context
        Numba's typing context (given by numba, not by the caller).
    array : numpy.ndarray
        A C-contiguous array.

    Returns
    -------
    tuple
        The signature and the code generator (numba's intrinsic protocol); in compiled code
        ``address(array)`` is a pointer to the array's first element.
    """
    signature = types.CPointer(array.dtype)(array)

    def codegen(context, builder, sig, args):
        return context.make_array(sig.args[0])(context, builder, args[0]).data

    return signature, codegen


# ---------------------------------------------------------------------------------------
# The split solve by regions of rows, each with its own bandwidth.
#
# The line's factor has the bridge's half-bandwidth (9 on the cases' lines: the girder's
# DOFs between the rail's), but on the approaches its columns reach 5 rows. Cut into
# regions of rows, each stored with its own bandwidth (:func:`regions`), the solve reads
# and multiplies only the band that is there. A region's forward pass starts from the
# pending sums in ``x`` and leaves its own there (the rows after it), its backward pass
# starts from the last solved entries, so the regions chain exactly; a row beyond a
# region's bandwidth is 0 in its columns, so the result is the one-bandwidth solve's.

#: rows per block of the cut (a region is a run of blocks of one bandwidth)
REGION_ROWS = 32
#: the region solver's C signature: ``(A, x, n, h, P, R, regions, size)``: the full scaled
#: factor, the right-hand side, the sides' split, the packed regions and their table
_REGION_SIGNATURE = types.void(
    types.CPointer(types.float64),
    types.CPointer(types.float64),
    types.intp,
    types.intp,
    types.CPointer(types.float64),
    types.CPointer(types.int64),
    types.intp,
    types.intp,
)


def envelope_reach(pattern) -> np.ndarray:
    """How far below the diagonal each column of a Cholesky factor can reach: its envelope.

    Row ``i``'s first non-zero ``f_i`` bounds the factor's: the fill stays in the envelope,
    so column ``j`` reaches at most the last row ``i`` with ``f_i <= j``. From the pattern
    alone, this holds for any values on it (the line's Newmark matrix at any step).

    Parameters
    ----------
    pattern : scipy.sparse matrix
        Square, symmetric pattern (its values are not read).

    Returns
    -------
    numpy.ndarray
        ``reach[j]``, int64: rows below the diagonal (0: none).
    """
    P = sparse.csr_matrix(pattern)
    n = P.shape[0]
    rows = np.repeat(np.arange(n), np.diff(P.indptr))
    first = np.arange(n)
    np.minimum.at(first, rows, P.indices)  # each row's first column (the diagonal at most)
    last = np.zeros(n, dtype=np.int64)
    np.maximum.at(last, first, np.arange(n))  # the last row starting at each column
    return np.maximum.accumulate(last) - np.arange(n)


def regions(
    A: np.ndarray, h: int, reach: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Cut the scaled factor of two mirror sides into regions of their own bandwidth.

    Rows ``0..m-1`` of each side (``m = h - b - 1``; the last rows are solved by the
    plain loops) are cut into blocks of :data:`REGION_ROWS`; a block's bandwidth is the
    largest reach of its columns on either side, and consecutive blocks of one bandwidth
    make a region.

    Parameters
    ----------
    A : numpy.ndarray
        Scaled factor (:func:`scaled_factor`), ``(n, b + 1)``.
    h : int
        First row of the second side (:func:`split_point`).
    reach : numpy.ndarray, optional
        Each column's reach (:func:`envelope_reach` of the matrix's pattern: then the
        regions hold the factor of any matrix on that pattern, :func:`pack`); by default
        the factor's own non-zeros.

    Returns
    -------
    packed : numpy.ndarray
        Each region's rows of the first side, then of the second, with their bandwidth's
        ``w + 1`` columns (C order, one after the other).
    table : numpy.ndarray
        ``(regions, 5)`` int64: first row, end row, bandwidth ``w``, the offsets of the
        two sides' rows in ``packed``. No regions (the plain loops solve everything) when
        the two sides differ in length, are short, or the band is wider than
        :data:`MAX_ROTATED`.
    """
    n, b1 = A.shape
    m = h - b1
    if 2 * h != n or m < REGION_ROWS or b1 - 1 > MAX_ROTATED:
        return np.zeros(1), np.zeros((0, 5), dtype=np.int64)
    if reach is None:
        nonzero = (A[:, 1:] != 0.0)[:, ::-1]
        reach = np.where(nonzero.any(axis=1), b1 - 1 - np.argmax(nonzero, axis=1), 0)
    reach = np.minimum(np.maximum(reach[:h], reach[h:]), b1 - 1)
    starts = np.arange(0, m, REGION_ROWS)
    width = np.maximum(np.maximum.reduceat(reach[:m], starts), 1)
    cuts = np.flatnonzero(np.diff(width)) + 1
    table, packed, offset = [], [], 0
    for first, last in zip(np.r_[0, cuts], np.r_[cuts, starts.size], strict=True):
        lo, hi = int(starts[first]), int(min(m, starts[last - 1] + REGION_ROWS))
        w = int(width[first])
        sides = [np.ascontiguousarray(A[s + lo : s + hi, : w + 1]) for s in (0, h)]
        table.append((lo, hi, w, offset, offset + sides[0].size))
        packed += [sides[0].ravel(), sides[1].ravel()]
        offset += 2 * sides[0].size
    return np.concatenate(packed), np.array(table, dtype=np.int64)


def pack(A: np.ndarray, h: int, table: np.ndarray) -> np.ndarray:
    """The scaled factor ``A`` packed in the regions ``table`` of another of its pattern.

    Parameters
    ----------
    A : numpy.ndarray
        Scaled factor (:func:`scaled_factor`), ``(n, b + 1)``: the line's at another step
        (the free line's, :class:`ttbis_core.coupled.stepper.FreeLine`).
    h : int
        First row of the second side.
    table : numpy.ndarray
        The regions (:func:`regions`) of a factor of the same pattern.

    Returns
    -------
    numpy.ndarray
        ``A``'s rows in those regions, as :func:`regions` packs them.

    Raises
    ------
    ValueError
        When ``A`` has an entry beyond a region's bandwidth (another pattern).
    """
    packed = []
    for lo, hi, w, _, _ in table:
        for s in (0, h):
            rows = A[s + lo : s + hi]
            if np.any(rows[:, w + 1 :] != 0.0):
                raise ValueError(f"the factor reaches beyond the region {lo}..{hi}'s band {w}")
            packed.append(np.ascontiguousarray(rows[:, : w + 1]).ravel())
    return np.concatenate(packed) if packed else np.zeros(1)


def _region_source(b: int, widths: tuple[int, ...]) -> str:
    """Python source of the region solve for a factor of half-bandwidth ``b``.

    Each bandwidth in ``widths`` has its forward and backward passes with the entries in
    flight in local variables (``p..`` the first side, ``q..`` the second): a region's
    rows of both sides are taken together, the rows after the last region by the loops of
    :func:`_forward_scaled` and :func:`_backward_scaled`.
    """
    blocks = (("p", "y0", "F0"), ("q", "y1", "F1"))
    lines = [
        "def solve(a_ptr, x_ptr, n, h, p_ptr, r_ptr, nr, size):",
        f"    A = carray(a_ptr, (n, {b + 1}))",
        "    x = carray(x_ptr, (n,))",
        "    P = carray(p_ptr, (size,))",
        "    R = carray(r_ptr, (max(nr, 1), 5))",
        "    x0, x1, A0, A1 = x[:h], x[h:], A[:h], A[h:]",
        "    m = R[nr - 1, 1] if nr > 0 else 0",
    ]
    add = lines.append

    def region(k: str) -> None:
        add(f"        lo, hi, w, o0, o1 = R[{k}, 0], R[{k}, 1], R[{k}, 2], R[{k}, 3], R[{k}, 4]")
        add("        rows = hi - lo")
        add("        y0, y1 = x0[lo:], x1[lo:]")

    def views(w: int, indent: str) -> None:
        add(f"{indent}F0 = P[o0 : o0 + rows * {w + 1}].reshape((rows, {w + 1}))")
        add(f"{indent}F1 = P[o1 : o1 + rows * {w + 1}].reshape((rows, {w + 1}))")

    add("    for k in range(nr):")
    region("k")
    for i, w in enumerate(widths):
        add(f"        {'if' if i == 0 else 'elif'} w == {w}:")
        views(w, "            ")
        for s, ys, _ in blocks:  # the pending sums of rows j..j+w-1
            add(f"            {_window(s, w)} = " + ", ".join(f"{ys}[{k}]" for k in range(w)))
        add("            for j in range(rows):")
        for s, ys, Fs in blocks:
            add(f"                {ys}[j] = {s}0 * {Fs}[j, 0]")
        for s, ys, Fs in blocks:
            new = [f"{s}{k + 1} - {Fs}[j, {k + 1}] * {s}0" for k in range(w - 1)]
            new.append(f"{ys}[j + {w}] - {Fs}[j, {w}] * {s}0")
            add(f"                {_window(s, w)} = " + ", ".join(new))
        for s, ys, _ in blocks:
            add(f"            {', '.join(f'{ys}[rows + {k}]' for k in range(w))} = {_window(s, w)}")
    add("    _forward_scaled(A0, x0, m, h)")
    add("    _forward_scaled(A1, x1, m, n - h)")
    add("    _backward_scaled(A0, x0, m, h)")
    add("    _backward_scaled(A1, x1, m, n - h)")
    add("    for k in range(nr - 1, -1, -1):")
    region("k")
    for i, w in enumerate(widths):
        add(f"        {'if' if i == 0 else 'elif'} w == {w}:")
        views(w, "            ")
        for s, ys, _ in blocks:  # the last w solved entries
            solved = ", ".join(f"{ys}[rows + {k}]" for k in range(w))
            add(f"            {_window(s, w)} = {solved}")
        add("            for j in range(rows - 1, -1, -1):")
        for s, ys, Fs in blocks:
            terms = "".join(f" - {Fs}[j, {i}] * {s}{i - 1}" for i in range(w, 0, -1))
            add(f"                {s}new = {ys}[j] * {Fs}[j, 0]{terms}")
        for s, ys, _ in blocks:
            add(f"                {ys}[j] = {s}new")
            shifted = [f"{s}new"] + [f"{s}{k}" for k in range(w - 1)]
            add(f"                {_window(s, w)} = " + ", ".join(shifted))
    return "\n".join(lines) + "\n"


_REGION_SOLVERS: dict[tuple[int, tuple[int, ...]], object] = {}


def region_solver(b: int, widths: tuple[int, ...]):
    """The compiled region solve (made once per process, ``b`` and ``widths``).

    Parameters
    ----------
    b : int
        Half-bandwidth of the full factor (its tail rows are solved by the plain loops).
    widths : tuple of int
        The regions' bandwidths (:func:`regions`' table), each at most
        :data:`MAX_ROTATED`.

    Returns
    -------
    numba.core.ccallback.CFunc
        ``solve(A_ptr, x_ptr, n, h, P_ptr, R_ptr, regions, size)``: solves ``L L^T y = x``
        in place for the scaled factor ``A`` of two sides split at ``h``, ``P`` and ``R``
        its packed regions and their table (:func:`regions`), ``size`` the length of
        ``P``; call it from compiled code with :func:`address`.
    """
    widths = tuple(sorted(set(int(w) for w in widths)))
    if any(not 1 <= w <= MAX_ROTATED for w in widths):
        raise ValueError(f"region bandwidths {widths} must be within 1..{MAX_ROTATED}")
    key = (int(b), widths)
    if key not in _REGION_SOLVERS:
        namespace = {
            "__name__": __name__,
            "carray": carray,
            "max": max,
            "_forward_scaled": _forward_scaled,
            "_backward_scaled": _backward_scaled,
        }
        source = _region_source(b, widths)
        path = _source_file(source)
        exec(compile(source, path or f"<band region solve b={b}>", "exec"), namespace)
        solver = cfunc(_REGION_SIGNATURE, fastmath={"contract"}, cache=path is not None)
        _REGION_SOLVERS[key] = solver(namespace["solve"])
    return _REGION_SOLVERS[key]
