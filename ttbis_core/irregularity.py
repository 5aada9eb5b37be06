"""Random vertical track irregularity (the paper's Eq. 14).

The profile of each rail is a sum of cosines with random phases,

    r(x) = w(x) sum_k sqrt(4 S(omega_k) d_omega) cos(omega_k x - phi_k),
    S(omega) = A_r (omega / omega_0)^(-2),

with ``N`` wavenumbers ``omega_k`` at the centres of equal bins spanning the
wavelengths ``[wavelength_min, wavelength_max]``. The paper does not state
``A_r``, ``N`` nor the band: we set ``A_r`` from the profile's standard
deviation ``sigma`` (the variance of the sum is ``sum 2 S d_omega``), which
makes the reference wavenumber ``omega_0`` immaterial. ``w(x)`` fades the
profile in over ``ramp`` metres after ``x = 0`` so that a train that starts in
static equilibrium starts without a jump. Positive ``r`` is a dip (downward),
like every vertical displacement here. The right rail uses the first draw of
the seeded generator, the left rail the second: the two are independent.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from .cache import ResultCache

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .params import Irregularity

#: grid spacing as a fraction of the shortest wavelength; the kernel interpolates r and r'
#: with cubic Hermite polynomials (error of order (pi / 20)^4 / 384, about 1.6e-5 of an amplitude)
GRID_FRACTION = 1.0 / 20.0
#: the grid is extended in blocks of this length so that cached grids are reused across speeds
GRID_BLOCK = 250.0


def wavenumbers(irr: Irregularity) -> tuple[np.ndarray, float]:
    """Wavenumbers (rad/m) at the bin centres and the bin width.

    Parameters
    ----------
    irr : Irregularity
        Its ``terms``, ``wavelength_min`` and ``wavelength_max``.

    Returns
    -------
    omega : numpy.ndarray
        ``terms`` wavenumbers, ascending, at the centres of equal bins spanning
        ``[2 pi / wavelength_max, 2 pi / wavelength_min]``.
    d_omega : float
        The width of a bin (rad/m).
    """
    w_lo = 2.0 * np.pi / irr.wavelength_max
    w_hi = 2.0 * np.pi / irr.wavelength_min
    dw = (w_hi - w_lo) / irr.terms
    return w_lo + (np.arange(irr.terms) + 0.5) * dw, dw


def amplitudes(irr: Irregularity) -> np.ndarray:
    """Cosine amplitudes with ``A_r`` chosen so that the profile's std is ``sigma``.

    Parameters
    ----------
    irr : Irregularity
        Its ``sigma`` and the band (see :func:`wavenumbers`).

    Returns
    -------
    numpy.ndarray
        ``sqrt(4 S(omega_k) d_omega)`` for each wavenumber (m), with ``sum amp^2 / 2 =
        sigma^2``.
    """
    w, dw = wavenumbers(irr)
    shape = w**-2.0  # S / (A_r omega_0^2)
    scale = irr.sigma**2 / np.sum(2.0 * shape * dw)  # A_r omega_0^2
    return np.sqrt(4.0 * scale * shape * dw)


def phases(irr: Irregularity) -> np.ndarray:
    """Random phases of the right and left rails, shape (2, N).

    Parameters
    ----------
    irr : Irregularity
        Its ``seed`` and ``terms`` (N).

    Returns
    -------
    numpy.ndarray
        Uniform in ``[0, 2 pi)`` from :func:`numpy.random.default_rng` seeded with
        ``seed``: row 0 (right rail) is the first draw, row 1 (left rail) the second.
    """
    rng = np.random.default_rng(irr.seed)
    return rng.uniform(0.0, 2.0 * np.pi, size=(2, irr.terms))


def _window(x, ramp):
    """Fade-in ``w(x)`` and its derivative."""
    if ramp == 0:
        w = (x >= 0).astype(float)
        return w, np.zeros_like(x)
    s = np.clip(x / ramp, 0.0, 1.0)
    w = 0.5 - 0.5 * np.cos(np.pi * s)
    dw = np.where((x > 0) & (x < ramp), 0.5 * np.pi / ramp * np.sin(np.pi * s), 0.0)
    return w, dw


@njit(cache=True)
def _cosine_sum(x, w, amp, phi, r, dr):
    """``r = sum amp cos(w x - phi)`` and its x-derivative, at every point of ``x``."""
    for j in range(x.size):
        s = 0.0
        d = 0.0
        for k in range(w.size):
            arg = w[k] * x[j] - phi[k]
            s += amp[k] * math.cos(arg)
            d -= amp[k] * w[k] * math.sin(arg)
        r[j] = s
        dr[j] = d


#: the rotation that advances a term by one grid step restarts from exact values this often
RESTART = 4096
#: terms advanced together over the grid (their rotation state stays in the L1 cache)
TERM_BLOCK = 64
#: grid samples evaluated at a time: bounds the temporaries of a long grid (a multiple of RESTART)
CHUNK = 64 * RESTART


@njit(cache=True)
def _cosine_sum_uniform(x0, dx, j0, w, amp, phi, r, dr):
    """:func:`_cosine_sum` on ``x = x0 + j dx`` for ``j = j0, j0 + 1, ...``, by rotations.

    Each term is advanced from one sample to the next by a complex rotation and
    restarted from exact values every :data:`RESTART` samples (no drift); ``j0``
    must be a multiple of :data:`RESTART`. The terms are taken in blocks of
    :data:`TERM_BLOCK`, each block swept over the samples, and every sample adds
    its terms in order, so the sums do not depend on the blocking nor on ``j0``.
    """
    r[:] = 0.0
    dr[:] = 0.0
    c = np.empty(TERM_BLOCK)
    s = np.empty(TERM_BLOCK)
    cs = np.empty(TERM_BLOCK)
    sn = np.empty(TERM_BLOCK)
    aw = np.empty(TERM_BLOCK)
    start = x0 + j0 * dx
    for k0 in range(0, w.size, TERM_BLOCK):
        m = min(TERM_BLOCK, w.size - k0)
        for i in range(m):
            k = k0 + i
            c[i], s[i] = math.cos(w[k] * start - phi[k]), math.sin(w[k] * start - phi[k])
            cs[i], sn[i] = math.cos(w[k] * dx), math.sin(w[k] * dx)
            aw[i] = amp[k] * w[k]
        for jj in range(r.size):
            acc = r[jj]
            dacc = dr[jj]
            for i in range(m):
                acc += amp[k0 + i] * c[i]
                dacc -= aw[i] * s[i]
                ci = c[i]
                c[i] = ci * cs[i] - s[i] * sn[i]
                s[i] = s[i] * cs[i] + ci * sn[i]
            r[jj] = acc
            dr[jj] = dacc
            j = j0 + jj
            if j % RESTART == RESTART - 1:  # restart from exact values: no drift of the rotation
                xr = x0 + (j + 1) * dx
                for i in range(m):
                    arg = w[k0 + i] * xr - phi[k0 + i]
                    c[i], s[i] = math.cos(arg), math.sin(arg)


def profile(
    irr: Irregularity, x: ArrayLike, uniform: tuple[float, float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Profiles ``r(x)`` and slopes ``r'(x)`` of both rails, shape (2, len(x)) each.

    Parameters
    ----------
    irr : Irregularity
        The irregularity (its ``enabled`` flag is not read).
    x : array_like
        Positions along the track (m); the fade-in starts at ``x = 0``.
    uniform : tuple of float, optional
        ``(x0, dx)`` when ``x = x0 + dx * arange(n)``: faster evaluation by rotations.

    Returns
    -------
    r, dr : numpy.ndarray
        The profiles (m, positive downward) and their slopes ``dr/dx``, row 0 the right
        rail, row 1 the left.
    """
    x = np.ascontiguousarray(x, dtype=float)
    r = np.empty((2, x.size))
    dr = np.empty((2, x.size))
    _evaluate(irr, _terms(irr), x, (uniform, 0), r, dr)
    return r, dr


def _terms(irr):
    """Wavenumbers, amplitudes and the phases of both rails."""
    return wavenumbers(irr)[0], amplitudes(irr), phases(irr)


def _evaluate(irr, terms, x, where, r, dr):
    """Fill ``r`` and ``dr`` (shape (2, len(x))) with the profiles at ``x``.

    ``where = (uniform, j0)``: ``uniform = (x0, dx)`` when ``x[i] = x0 + (j0 + i) dx``,
    else None.
    """
    w, amp, phi = terms
    (uniform, j0) = where
    win, dwin = _window(x, irr.ramp)
    raw = np.empty(x.size)
    slope = np.empty(x.size)
    for side in range(2):
        if uniform is None:
            _cosine_sum(x, w, amp, phi[side], raw, slope)
        else:
            _cosine_sum_uniform(uniform[0], uniform[1], j0, w, amp, phi[side], raw, slope)
        r[side] = win * raw
        dr[side] = win * slope + dwin * raw


def uniform_profile(
    irr: Irregularity, start: float, dx: float, n: int
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`profile` on ``x = start + dx * arange(n)``, :data:`CHUNK` samples at a time.

    Only the results take memory in proportion to ``n`` (32 bytes a sample); the
    work is ``2 n`` times the number of terms.

    Parameters
    ----------
    irr : Irregularity
        The irregularity.
    start : float
        First position (m).
    dx : float
        Grid spacing (m).
    n : int
        Number of samples.

    Returns
    -------
    r, dr : numpy.ndarray
        Shape (2, n) each, as for :func:`profile`.
    """
    terms = _terms(irr)
    r = np.empty((2, n))
    dr = np.empty((2, n))
    for j0 in range(0, n, CHUNK):
        j1 = min(n, j0 + CHUNK)
        x = start + dx * np.arange(j0, j1, dtype=float)
        _evaluate(irr, terms, x, ((start, dx), j0), r[:, j0:j1], dr[:, j0:j1])
    return r, dr


#: sampled profiles by (irregularity, start), bounded in bytes
_GRIDS = ResultCache(256 * 2**20, name="irregularity grids")


def _grid_plan(irr, start, blocks):
    """``(blocks, dx, samples)`` of the grid :func:`_grid` would compute, or None if cached."""
    cached = _GRIDS[(irr, start)] if (irr, start) in _GRIDS else None
    if cached is not None and cached[0] >= blocks:
        return None
    blocks = max(blocks, 2 * cached[0] if cached else blocks)
    dx = irr.wavelength_min * GRID_FRACTION
    return blocks, dx, int(np.ceil(blocks * GRID_BLOCK / dx)) + 1


def _grid(irr, start, blocks):
    """The sampled profiles from ``start`` over at least ``blocks`` blocks (grown as needed)."""
    plan = _grid_plan(irr, start, blocks)
    if plan is not None:
        blocks, dx, n = plan
        r, dr = uniform_profile(irr, start, dx, n)
        r.setflags(write=False)
        dr.setflags(write=False)
        entry = (blocks, dx, r, dr)
        _GRIDS[(irr, start)] = entry  # not kept if it alone exceeds the cache's bound
        return entry[1:]
    return _GRIDS[(irr, start)][1:]


def _extent(x_min, x_max):
    """Start and number of blocks of the grid covering ``[x_min, x_max]``."""
    start = GRID_BLOCK * np.floor(x_min / GRID_BLOCK)
    return float(start), int(np.ceil((x_max - start) / GRID_BLOCK)) + 1


def new_samples(irr: Irregularity, x_min: float, x_max: float) -> int:
    """Grid samples :func:`sampled` would have to compute for ``[x_min, x_max]`` (0 if cached).

    Parameters
    ----------
    irr : Irregularity
        The irregularity.
    x_min, x_max : float
        The stretch of track (m).

    Returns
    -------
    int
        Samples of the grid that would be computed (a grown grid is computed whole), or 0
        when a cached grid covers the stretch.
    """
    plan = _grid_plan(irr, *_extent(x_min, x_max))
    return 0 if plan is None else plan[2]


def sampled(
    irr: Irregularity, x_min: float, x_max: float
) -> tuple[float, float, np.ndarray, np.ndarray]:
    """The profiles on a uniform grid covering ``[x_min, x_max]`` (cached).

    The grid starts at a multiple of :data:`GRID_BLOCK` and spans whole blocks, with a
    spacing of :data:`GRID_FRACTION` of the shortest wavelength; a cached grid of the same
    irregularity and start is reused, or grown (at least doubled) when too short.

    Parameters
    ----------
    irr : Irregularity
        The irregularity.
    x_min, x_max : float
        The stretch of track the wheels cover (m).

    Returns
    -------
    x0 : float
        First position of the grid (m).
    dx : float
        Grid spacing (m).
    r, dr : numpy.ndarray
        Profiles and slopes at ``x0 + dx * arange(n)``, shape (2, n) each, read-only.
    """
    start, blocks = _extent(x_min, x_max)
    dx, r, dr = _grid(irr, start, blocks)
    return start, dx, r, dr
