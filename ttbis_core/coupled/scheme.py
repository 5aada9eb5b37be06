"""Newmark's parameter of the vehicle's DOFs: Fox and Goodwin's ``beta = 1/12``, and its checks.

The line's DOFs take the average acceleration (``beta = 1/4``, ``gamma = 1/2``): the rails'
finite elements have non-physical frequencies far above any step, which only an
unconditionally stable scheme rides over. The vehicle's DOFs have no such modes: their
highest frequency is a wheelset's on its contact springs (about 185 Hz), and the average
acceleration's period error of second order, ``(omega dt)^2 / 12`` per radian, is their
largest error. The undamped wheelset yaw (42.6 Hz on laterally rigid rails with spring
contacts: the primary suspension has no longitudinal damping) rings through a run and
drifts in phase; the wheels' resonance on the track is carried by the wheelset's mass.

With ``track.vehicle_scheme = "fox-goodwin"`` the vehicle's DOFs take ``beta = 1/12``
(``gamma = 1/2``; L. Fox and E. T. Goodwin, Proc. Cambridge Philos. Soc. 45, 1949, 373-388;
T. J. R. Hughes, *The Finite Element Method*, Dover 2000, chapter 9): its undamped period
error is of fourth order, ``(omega dt)^4 / 480`` per radian. Newmark's parameters may differ
from DOF to DOF when each DOF keeps its own kinematic relations and the equations of motion
hold at the end of the step for all (T. Belytschko and R. Mullen, Int. J. Numer. Methods
Eng. 12, 1978, 1575-1586, partition the nodes of a mesh between two schemes so): the
step's matrix is then ``K + C diag(q0) + M diag(p0)``, and since the line and the vehicle
are coupled by the contact springs only (no mass and no damper across), it stays
block-diagonal plus the contacts' low-rank part, each block symmetric: the step's
algorithm is unchanged (:mod:`ttbis_core.coupled.stepper`).

Fox and Goodwin's scheme is stable for ``omega dt < sqrt(6)`` only: every run checks the
vehicle's partition, its contacts on rigid rails (a wheel's stiffest support), by the
spectral radius of its step's amplification matrix (:func:`check_vehicle_step`), which holds
for damping and for the non-symmetric creep matrices alike. The coupled step has the line's
and the vehicle's stability together: measured on a wheel on its contact spring on a rail
mass on its pad, the radius is 1 until the wheel's own limit, for rail masses of 1 to
100 kg and contact springs of 1e9 to 1e11 N/m (``tests/test_vehicle_scheme.py``).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph

from ..errors import UnstableTimeStepError
from ..params import VEHICLE_BETA
from .stepper import newmark_coefficients

#: a spectral radius above its bound (1, or a growing mode's exact growth over the step) by
#: more than this share is the scheme's own growth (a neutrally stable step's rounding is
#: about 1e-13, a growing mode's period error of the growth about 1e-8 at 1e-4 s)
RADIUS_TOLERANCE = 1e-3


def amplification(M, C, K, dt: float, beta: float) -> np.ndarray:
    """The amplification matrix of a Newmark step (``gamma = 1/2``) of ``M y'' + C y' + K y = 0``.

    Parameters
    ----------
    M, C, K : numpy.ndarray
        Dense mass, damping and stiffness (``n x n``; ``C`` and ``K`` may be non-symmetric).
    dt : float
        Time step (s).
    beta : float
        Newmark's ``beta``.

    Returns
    -------
    numpy.ndarray
        ``(3 n, 3 n)``: the state ``[y, v, a]`` after a step, from the state before.
    """
    p0, p1, p2, q0, q1, q2 = newmark_coefficients(float(dt), float(beta))
    n = M.shape[0]
    eye, zero = np.eye(n), np.zeros((n, n))
    inertia = np.hstack([p0 * eye, p1 * eye, p2 * eye])  # p0 y + p1 v + p2 a
    damping = np.hstack([q0 * eye, q1 * eye, q2 * eye])
    Y = np.linalg.solve(K + q0 * C + p0 * M, M @ inertia + C @ damping)
    A = p0 * (Y - np.hstack([eye, zero, zero])) - np.hstack([zero, p1 * eye, p2 * eye])
    V = np.hstack([zero, eye, 0.5 * dt * eye]) + 0.5 * dt * A
    return np.vstack([Y, V, A])


def frequency_error(x, beta: float):
    """Relative error of the discrete frequency of an undamped mode, Newmark ``gamma = 1/2``.

    The step's eigenvalues of a mode ``omega`` are ``exp(+-i Omega dt)`` with ``cos(Omega dt) =
    (1 - (1/2 - beta) x^2) / (1 + beta x^2)``, ``x = omega dt``: ``Omega / omega - 1`` is
    ``-x^2 / 12`` to leading order for ``beta = 1/4`` and ``x^4 / 480`` for ``beta = 1/12``.

    Parameters
    ----------
    x : float or numpy.ndarray
        ``omega dt``, within the stability limit (``x^2 (1/4 - beta) < 1``).
    beta : float
        Newmark's ``beta``.

    Returns
    -------
    float or numpy.ndarray
        ``|Omega / omega - 1|`` (0 at ``x = 0``).
    """
    x = np.asarray(x, dtype=float)
    safe = np.where(x > 0, x, 1.0)
    # 1 - cos(Omega dt) = x^2 / (2 (1 + beta x^2)) exactly: Omega dt = 2 arcsin(sqrt of its
    # half), without the cancellation of arccos near 1
    half = np.clip(safe / (2.0 * np.sqrt(1.0 + beta * safe**2)), 0.0, 1.0)
    error = np.abs(2.0 * np.arcsin(half) / safe - 1.0)
    return np.where(x > 0, error, 0.0)[()]


def vehicle_on_rigid_rails(system):
    """The vehicle's dense ``M``, ``C`` and ``K``, its contacts as springs to rigid rails.

    Parameters
    ----------
    system : ttbis_core.coupled.CoupledSystem
        The assembled discrete-track system.

    Returns
    -------
    tuple of numpy.ndarray
        ``(M, C, K)`` over the vehicle's DOFs (``K`` with ``k_c e_c e_c^T`` of each contact).
    """
    nl, n = system.n_line, system.n
    car = slice(nl, n)
    M, C = system.M[car, car].toarray(), system.C[car, car].toarray()
    K = system.K[car, car].toarray()
    for c in system.contacts:
        e = np.zeros(n - nl)
        for d, v in c.e:
            e[d - nl] += v
        K += c.k * np.outer(e, e)
    return M, C, K


def _groups(M, C, K):
    """The groups of DOFs coupled to one another (each car), as arrays of DOFs."""
    pattern = sparse.csr_matrix((M != 0) | (C != 0) | (K != 0))
    count, label = csgraph.connected_components(pattern, directed=False)
    return [np.flatnonzero(label == g) for g in range(count)]


def vehicle_step_radius(system, dt: float) -> tuple[float, float, float]:
    """The spectral radius of the vehicle's step on rigid rails, its bound, its top frequency.

    Parameters
    ----------
    system : ttbis_core.coupled.CoupledSystem
        The assembled discrete-track system.
    dt : float
        Time step (s).

    Returns
    -------
    tuple of float
        ``(radius, bound, frequency)``: the largest modulus of the amplification matrix's
        eigenvalues (:func:`amplification`) over the vehicle's cars at the scheme's
        ``beta`` (1 for a neutrally stable step); the largest of the exact motion over a
        step, ``|exp(lambda dt)|`` of the eigenvalues of the cars' state matrices, or 1
        (above 1 only when a mode grows: the creep model above its critical speed); and
        the highest undamped frequency (Hz) of the vehicle on rigid rails.
    """
    beta = VEHICLE_BETA[system.scenario.track.vehicle_scheme]
    M, C, K = vehicle_on_rigid_rails(system)
    radius, bound, omega = 0.0, 1.0, 0.0
    seen = set()  # the cars of a train are alike: each distinct car's matrices once
    for dofs in _groups(M, C, K):
        g = np.ix_(dofs, dofs)
        key = (len(dofs), M[g].tobytes(), C[g].tobytes(), K[g].tobytes())
        if key in seen:
            continue
        seen.add(key)
        lam = np.linalg.eigvals(amplification(M[g], C[g], K[g], dt, beta))
        radius = max(radius, float(np.abs(lam).max()))
        stiffness, damping = np.linalg.solve(M[g], K[g]), np.linalg.solve(M[g], C[g])
        n = len(dofs)
        state = np.block([[np.zeros((n, n)), np.eye(n)], [-stiffness, -damping]])
        growth = float(np.linalg.eigvals(state).real.max())
        bound = max(bound, math.exp(growth * dt))
        omega = max(omega, math.sqrt(float(np.abs(np.linalg.eigvals(stiffness)).max())))
    return radius, bound, omega / (2.0 * math.pi)


def check_vehicle_step(system, dt: float) -> float:
    """Stop a run whose step is beyond the stability of the vehicle's scheme.

    Parameters
    ----------
    system : ttbis_core.coupled.CoupledSystem
        The assembled discrete-track system.
    dt : float
        Time step (s).

    Returns
    -------
    float
        The spectral radius (:func:`vehicle_step_radius`): ``omega dt`` of the vehicle's
        highest frequency is below the scheme's limit, ``1 / sqrt(1/4 - beta)`` (``sqrt(6)``
        for Fox and Goodwin's), and the radius at most its bound (1, or the growth of a mode
        that grows) times ``1 +`` :data:`RADIUS_TOLERANCE`.

    Raises
    ------
    UnstableTimeStepError
        When the vehicle's step on rigid rails amplifies a mode more than its motion does,
        or its highest frequency is beyond the scheme's limit.
    """
    scheme = system.scenario.track.vehicle_scheme
    radius, bound, frequency = vehicle_step_radius(system, dt)
    beta = VEHICLE_BETA[scheme]
    if beta >= 0.25 or frequency == 0.0:  # unconditionally stable, or no vehicle DOFs
        return radius
    x_limit = 1.0 / math.sqrt(0.25 - beta)
    limit = x_limit / (2.0 * math.pi * frequency)
    if dt < limit and radius <= bound * (1.0 + RADIUS_TOLERANCE):
        return radius
    raise UnstableTimeStepError(
        f"dt = {dt:.4g} s is beyond the stability limit of the vehicle's scheme "
        f"(track.vehicle_scheme = {scheme!r}, Newmark beta = {beta:.4g}: stable for omega dt "
        f"< {x_limit:.4g}, and the vehicle's highest frequency on rigid "
        f"rails is {frequency:.4g} Hz; the step's spectral radius is {radius:.6g}); use "
        f"dt <= {0.9 * limit:.3g} s or track.vehicle_scheme = 'average' (unconditionally "
        "stable)"
    )
