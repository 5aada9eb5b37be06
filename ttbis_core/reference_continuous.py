"""Independent reference: moving forces on a beam continuous over two equal spans, in its modes.

Shares no code with the model. A uniform Euler-Bernoulli beam over two spans of length ``L``
(``0 <= x <= 2 L``), pinned at ``x = 0, L, 2 L``, has two families of exact modes:

* antisymmetric about the middle support, every simply supported span's mode:
  ``phi(x) = sin(n pi x / L)``, ``beta_n = n pi / L``;
* symmetric, each span a propped cantilever (pinned at its end, clamped by symmetry at the
  middle support): on ``0 <= x <= L``, ``phi(x) = sin(beta x) - (sin(beta L) / sinh(beta L))
  sinh(beta x)`` with ``tan(beta L) = tanh(beta L)``, mirrored on the second span.

``omega = beta^2 sqrt(EI / mu)``. Each mode's coordinate obeys ``q'' + 2 zeta omega q' +
omega^2 q = sum_k P_k phi(x_k(t)) / m`` with ``m = mu int phi^2 dx`` (over both spans) and
the axles at ``x_k = v t - a_k`` while on the beam, started at rest; Rayleigh damping
``zeta = alpha / (2 omega) + beta_R omega / 2``. The modal equations are integrated by
SciPy's ``solve_ivp``; deflection and acceleration at a point are sums over the modes.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

__all__ = ["shapes", "two_span_modes", "two_span_response"]


def _propped_roots(count):
    """The first ``count`` roots of ``tan(z) = tanh(z)``, z > 0 (z near (k + 1/4) pi)."""
    roots = []
    for k in range(1, count + 1):
        lo, hi = k * np.pi + 1e-9, k * np.pi + np.pi / 2 - 1e-9
        roots.append(brentq(lambda z: np.tan(z) - np.tanh(z), lo, hi, xtol=1e-14))
    return np.array(roots)


def two_span_modes(length, count):
    """The ``count`` lowest modes of the two-span beam: wavenumbers and shape constants.

    Parameters
    ----------
    length : float
        Each span's length L (m).
    count : int
        Modes kept.

    Returns
    -------
    tuple of numpy.ndarray
        ``(beta, ratio)`` by increasing beta (1/m): ``ratio`` is ``sin(beta L) / sinh(beta L)``
        of a symmetric mode and NaN for an antisymmetric one (see :func:`shapes`).
    """
    L = float(length)
    anti = np.arange(1, count + 1) * np.pi / L
    z = _propped_roots(count)
    beta = np.concatenate([anti, z / L])
    ratio = np.concatenate([np.full(count, np.nan), np.sin(z) / np.sinh(z)])
    order = np.argsort(beta)[:count]
    return beta[order], ratio[order]


def shapes(x, length, beta, ratio):
    """Every mode's shape at every x: shape ``(modes, len(x))``.

    Parameters
    ----------
    x : array_like
        Positions on the beam (m), ``0 <= x <= 2 L``.
    length : float
        Each span's length L (m).
    beta, ratio : numpy.ndarray
        From :func:`two_span_modes`.

    Returns
    -------
    numpy.ndarray
        ``sin(beta x)`` (antisymmetric) or the mirrored propped cantilever's shape.
    """
    x = np.atleast_1d(np.asarray(x, dtype=float))[None, :]
    b, r = beta[:, None], ratio[:, None]
    s = np.where(x <= length, x, 2 * length - x)
    propped = np.sin(b * s) - np.nan_to_num(r) * np.sinh(b * s)
    return np.where(np.isnan(r), np.sin(b * x), propped)


def two_span_response(length, EI, mu, alpha, beta_r, positions, loads, speed, points, times, modes):
    """Deflection and acceleration at ``points`` of the two-span beam under moving forces.

    Parameters
    ----------
    length : float
        Each span's length L (m).
    EI, mu : float
        Flexural rigidity (N m^2) and mass per length (kg/m).
    alpha, beta_r : float
        Rayleigh damping: ``zeta = alpha / (2 omega) + beta_r omega / 2``.
    positions, loads : array_like
        Axle distances behind the first axle (m) and axle loads (N, downwards).
    speed : float
        m/s; the first axle at x = 0 at t = 0.
    points : array_like
        x of the outputs (m).
    times : array_like
        Output times (s), increasing from 0.
    modes : int
        Modes kept (:func:`two_span_modes`).

    Returns
    -------
    tuple of numpy.ndarray
        ``(w, a, frequencies)``: deflection (m, downwards) and acceleration (m/s^2) of shape
        ``(times, points)``, and the modes' frequencies (Hz).
    """
    L = float(length)
    beta, ratio = two_span_modes(L, modes)
    omega = beta**2 * np.sqrt(EI / mu)
    zeta = alpha / (2 * omega) + beta_r * omega / 2
    grid = np.linspace(0.0, 2 * L, 8001)
    mass = mu * np.trapezoid(shapes(grid, L, beta, ratio) ** 2, grid, axis=1)
    a_k, P = np.asarray(positions, float), np.asarray(loads, float)

    def force(t):
        x = speed * t - a_k
        on = (x >= 0.0) & (x <= 2 * L)
        return shapes(x[on], L, beta, ratio) @ P[on] / mass

    def rhs(t, y):
        q, dq = y[:modes], y[modes:]
        return np.concatenate([dq, force(t) - 2 * zeta * omega * dq - omega**2 * q])

    times = np.asarray(times, float)
    sol = solve_ivp(
        rhs,
        (0.0, times[-1]),
        np.zeros(2 * modes),
        t_eval=times,
        method="DOP853",
        rtol=1e-9,
        atol=1e-13,
        max_step=2 * np.pi / omega.max() / 8,
    )
    q, dq = sol.y[:modes], sol.y[modes:]
    ddq = np.array([force(t) for t in times]).T - 2 * (zeta * omega)[:, None] * dq
    ddq -= (omega**2)[:, None] * q
    at = shapes(points, L, beta, ratio)  # (modes, points)
    return q.T @ at, ddq.T @ at, omega / (2 * np.pi)
