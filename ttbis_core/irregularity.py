"""Track irregularity: the rails' vertical and lateral profiles the wheels run on.

``irregularity.spectrum`` chooses the random profile: ``"paper"``, the paper's Eq. 14
(vertical only, below); a standard spectrum (``"german-low"``, ``"german-high"``,
``"fra-1"`` ... ``"fra-6"``, ``"chinese"``: vertical and lateral profiles of both rails,
:mod:`ttbis_core.profiles` and :mod:`ttbis_core.spectra`); ``"measured"``, a CSV file
(:mod:`ttbis_core.measured`); or ``"none"``. ``w(x)`` fades the chosen profile in over
``ramp`` metres after ``x = 0`` so that a train that starts in static equilibrium starts
without a jump; the local defects (:mod:`ttbis_core.rail_defects`) are added after it. The
model takes the vertical profiles of the right and left rails and, when the profile has them
(:func:`has_lateral`), their lateral profiles too (:func:`sampled`), which move the rails
under the lateral contacts; :func:`rail_profiles` gives all four at any x (x forward, y to
the right, z down).

**The paper's Eq. 14.** The profile of each rail is a sum of cosines with random phases,

    r(x) = w(x) sum_k sqrt(4 S(omega_k) d_omega) cos(omega_k x - phi_k),
    S(omega) = A_r (omega / omega_0)^(-2),

with ``N`` wavenumbers ``omega_k`` at the centres of equal bins spanning the
wavelengths ``[wavelength_min, wavelength_max]``. The paper does not state
``A_r``, ``N`` nor the band: we set ``A_r`` from the profile's standard
deviation ``sigma`` (the variance of the sum is ``sum 2 S d_omega``), which
makes the reference wavenumber ``omega_0`` immaterial (and the paper's ``sqrt(4 S
d_omega)``, the amplitude of a two-sided ``S``, immaterial too). Positive ``r`` is a dip
(downward), like every vertical displacement here. The right rail uses the first draw of
the seeded generator, the left rail the second: the two are independent.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import numpy as np

from . import measured, profiles, rail_defects
from .cache import ResultCache
from .cosine_sum import RESTART
from .cosine_sum import cosine_sum as _cosine_sum
from .cosine_sum import cosine_sum_uniform as _cosine_sum_uniform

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


def fade(x: ArrayLike, ramp: float) -> tuple[np.ndarray, np.ndarray]:
    """The fade-in ``w`` (0 for ``x <= 0``, 1 from ``x = ramp``, a half cosine between) and ``w'``.

    Parameters
    ----------
    x : array_like
        Positions (m) from the start of the fade.
    ramp : float
        Its length (m); 0 for a step at ``x = 0``.

    Returns
    -------
    w, dw : numpy.ndarray
        The window and its derivative (1/m).
    """
    return _window(np.asarray(x, dtype=float), ramp)


#: the rails every (4, n) array has, in order; the first 2 are the vertical profiles
RAILS = profiles.RAILS
#: the number of rails the model takes: the vertical profiles of the right and left rails
VERTICAL = 2
#: grid samples evaluated at a time: bounds the temporaries of a long grid (a multiple of RESTART)
CHUNK = 64 * RESTART


def profile(
    irr: Irregularity, x: ArrayLike, uniform: tuple[float, float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Vertical profiles ``r(x)`` and slopes ``r'(x)`` of both rails, shape (2, len(x)) each.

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
    return _profiles(irr, x, uniform, VERTICAL)


def rail_profiles_and_slopes(
    irr: Irregularity, x: ArrayLike, uniform: tuple[float, float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The four rails of :data:`RAILS` and their slopes, shape (4, len(x)) each.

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
    values, slopes : numpy.ndarray
        Rows ``vertical.right``, ``vertical.left`` (m, positive down), ``lateral.right``,
        ``lateral.left`` (m, positive to the right), and their slopes ``d/dx``. The paper's
        Eq. 14 is vertical only: its lateral rows are 0.

    Raises
    ------
    ParameterError
        For a measured profile that does not cover ``x`` (where ``x >= 0``).
    """
    return _profiles(irr, x, uniform, len(RAILS))


def has_lateral(irr: Irregularity) -> bool:
    """Whether the chosen profile moves the rails laterally as well as vertically.

    Parameters
    ----------
    irr : Irregularity
        The irregularity.

    Returns
    -------
    bool
        True for a standard spectrum (alignment and gauge) and a measured profile; False
        for the paper's Eq. 14 (vertical only) and for ``"none"``.
    """
    return irr.spectrum not in ("paper", "none")


def rail_profiles(
    irr: Irregularity, x: ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The vertical and lateral profiles of the right and left rails at ``x``.

    Parameters
    ----------
    irr : Irregularity
        The irregularity (its ``enabled`` flag is not read).
    x : array_like
        Positions along the track (m); the fade-in starts at ``x = 0``.

    Returns
    -------
    vertical_right, vertical_left, lateral_right, lateral_left : numpy.ndarray
        Each of the length of ``x`` (m): vertical positive down, lateral positive to the
        right (x forward, y right, z down). Slopes: :func:`rail_profiles_and_slopes`.
    """
    values, _ = rail_profiles_and_slopes(irr, x)
    return values[0], values[1], values[2], values[3]


def _profiles(irr, x, uniform, count):
    """The first ``count`` rails and slopes at ``x`` (``uniform``: its ``(x0, dx)``)."""
    x = np.ascontiguousarray(x, dtype=float)
    if irr.spectrum == "measured" and x.size:
        x_pos = x[x >= 0]
        if x_pos.size:
            measured.check_coverage(measured.read(irr.measured_file), x_pos.min(), x_pos.max())
    r = np.empty((count, x.size))
    dr = np.empty((count, x.size))
    _evaluate(irr, x, (uniform, 0), r, dr)
    return r, dr


@functools.lru_cache(maxsize=64)
def _terms(irr):
    """Wavenumbers, amplitudes and the phases of both rails (the paper's Eq. 14)."""
    return wavenumbers(irr)[0], amplitudes(irr), phases(irr)


def _paper(irr, x, where, count):
    """The paper's Eq. 14 on the right and left rails (its lateral rows 0)."""
    w, amp, phi = _terms(irr)
    (uniform, j0) = where
    raw = np.zeros((count, x.size))
    slope = np.zeros((count, x.size))
    for side in range(2):
        if uniform is None:
            _cosine_sum(x, w, amp, phi[side], raw[side], slope[side])
        else:
            x0, dx = uniform
            _cosine_sum_uniform(x0, dx, j0, w, amp, phi[side], raw[side], slope[side])
    return raw, slope


def _raw(irr, x, where, count):
    """The rails of the chosen profile before the fade-in, and their slopes."""
    name = irr.spectrum
    if name == "paper":
        return _paper(irr, x, where, count)
    if name == "measured":
        return measured.rails(measured.read(irr.measured_file), x, count)
    if name == "none":
        return np.zeros((count, x.size)), np.zeros((count, x.size))
    (uniform, j0) = where
    return profiles.rails(irr, x, None if uniform is None else (*uniform, j0), count)


def _evaluate(irr, x, where, r, dr):
    """Fill ``r`` and ``dr`` (shape (rails, len(x))) with the profiles at ``x``.

    ``where = (uniform, j0)``: ``uniform = (x0, dx)`` when ``x[i] = x0 + (j0 + i) dx``,
    else None. The fade-in multiplies the chosen profile; the defects are added after it.
    """
    raw, slope = _raw(irr, x, where, r.shape[0])
    win, dwin = _window(x, irr.ramp)
    r[:] = win * raw
    dr[:] = win * slope + dwin * raw
    rail_defects.add_defects(irr, x, r, dr)


def _uniform(irr, start, dx, n, count):
    """The first ``count`` rails on ``x = start + dx * arange(n)``, :data:`CHUNK` at a time."""
    r = np.empty((count, n))
    dr = np.empty((count, n))
    for j0 in range(0, n, CHUNK):
        j1 = min(n, j0 + CHUNK)
        x = start + dx * np.arange(j0, j1, dtype=float)
        _evaluate(irr, x, ((start, dx), j0), r[:, j0:j1], dr[:, j0:j1])
    return r, dr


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
    return _uniform(irr, start, dx, n, VERTICAL)


def uniform_rail_profiles(
    irr: Irregularity, start: float, dx: float, n: int
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`rail_profiles_and_slopes` on ``x = start + dx * arange(n)`` (the fast path).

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
    values, slopes : numpy.ndarray
        Shape (4, n) each, rows as in :data:`RAILS`.

    Raises
    ------
    ParameterError
        For a measured profile that does not cover the grid (where ``x >= 0``).
    """
    if irr.spectrum == "measured" and n:
        last = start + dx * (n - 1)
        if last >= 0:
            table = measured.read(irr.measured_file)
            measured.check_coverage(table, max(start, 0.0), last)
    return _uniform(irr, start, dx, n, len(RAILS))


def shortest_wavelength(irr: Irregularity) -> float:
    """The shortest wavelength or defect length (m) the sampled profile must resolve.

    Parameters
    ----------
    irr : Irregularity
        The irregularity.

    Returns
    -------
    float
        ``wavelength_min`` (paper), the band's shortest (standard spectra), twice the
        smallest sample spacing (measured), or 1 m with no random profile; and no more
        than the shortest defect.
    """
    name = irr.spectrum
    if name == "paper":
        random = irr.wavelength_min
    elif name == "measured":
        random = measured.shortest_wavelength(measured.read(irr.measured_file))
    elif name == "none":
        random = 1.0
    else:
        random = profiles.band(irr)[0]
    return min(random, rail_defects.shortest_length(irr))


#: sampled profiles by (irregularity, start), bounded in bytes
_GRIDS = ResultCache(256 * 2**20, name="irregularity grids")


def _key(irr, start, count=VERTICAL):
    """The cache key of a grid of ``count`` rails; a measured profile's names the file's version."""
    key = (irr, start) if count == VERTICAL else (irr, start, count)
    if irr.spectrum == "measured":
        return (*key, measured.stamp(irr.measured_file))
    return key


def _grid_plan(irr, start, blocks, count=VERTICAL):
    """``(blocks, dx, samples)`` of the grid :func:`_grid` would compute, or None if cached."""
    key = _key(irr, start, count)
    cached = _GRIDS[key] if key in _GRIDS else None
    if cached is not None and cached[0] >= blocks:
        return None
    blocks = max(blocks, 2 * cached[0] if cached else blocks)
    dx = shortest_wavelength(irr) * GRID_FRACTION
    return blocks, dx, int(np.ceil(blocks * GRID_BLOCK / dx)) + 1


def _grid(irr, start, blocks, count=VERTICAL):
    """The sampled profiles from ``start`` over at least ``blocks`` blocks (grown as needed)."""
    plan = _grid_plan(irr, start, blocks, count)
    key = _key(irr, start, count)
    if plan is not None:
        blocks, dx, n = plan
        r, dr = _uniform(irr, start, dx, n, count)
        r.setflags(write=False)
        dr.setflags(write=False)
        entry = (blocks, dx, r, dr)
        _GRIDS[key] = entry  # not kept if it alone exceeds the cache's bound
        return entry[1:]
    return _GRIDS[key][1:]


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
    irr: Irregularity, x_min: float, x_max: float, lateral: bool = False
) -> tuple[float, float, np.ndarray, np.ndarray]:
    """The profiles on a uniform grid covering ``[x_min, x_max]`` (cached).

    The grid starts at a multiple of :data:`GRID_BLOCK` and spans whole blocks, with a
    spacing of :data:`GRID_FRACTION` of the shortest wavelength (:func:`shortest_wavelength`);
    a cached grid of the same irregularity and start is reused, or grown (at least doubled)
    when too short.

    Parameters
    ----------
    irr : Irregularity
        The irregularity.
    x_min, x_max : float
        The stretch of track the wheels cover (m).
    lateral : bool
        False: the vertical profiles of the right and left rails (what the model takes);
        True: all four rails of :data:`RAILS` (for a lateral contact).

    Returns
    -------
    x0 : float
        First position of the grid (m).
    dx : float
        Grid spacing (m).
    r, dr : numpy.ndarray
        Profiles and slopes at ``x0 + dx * arange(n)``, shape (2, n) each (4 with
        ``lateral``), read-only.

    Raises
    ------
    ParameterError
        For a measured profile that does not cover ``[max(x_min, 0), x_max]``.
    """
    if irr.spectrum == "measured" and x_max >= 0:  # the fade-in is 0 before x = 0
        measured.check_coverage(measured.read(irr.measured_file), max(x_min, 0.0), x_max)
    start, blocks = _extent(x_min, x_max)
    dx, r, dr = _grid(irr, start, blocks, len(RAILS) if lateral else VERTICAL)
    return start, dx, r, dr
