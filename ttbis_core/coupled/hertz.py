"""The wheels' non-linear Hertz contact in a Newmark step of the discrete track: Newton.

With the line and the vehicle linear and the contact forces ``P`` as unknowns, a Newmark step
is ``S0 y = b - U P`` (``S0`` constant, ``U = [a_c]`` the contacts' vectors), so
``y = z - S0^-1 U P`` with ``z = S0^-1 b``. Each wheel's Hertz compression is

    delta_c = delta0_c + a_c . z - r_c - sum_d (A)_cd P_d,
    A = U^T S0^-1 U + diag(beta),

(``delta0 = G P0^(2/3)`` the static compression, ``r`` the irregularity, ``beta`` the rail
element's own flexibility, :mod:`ttbis_core.coupled.bubble`), and the law is

    P_c = (max(delta_c, 0) / G)^(3/2):

no tension, the wheel lifts off when ``delta_c <= 0`` and lands when it closes again. The
step's ``nc`` forces solve ``F(P) = P - h(s - A P) = 0`` (``s = delta0 + a . z - r``), a
small dense system solved here by Newton from the last step's forces, with the Jacobian
``I + diag(h'(delta)) A``; a lifted wheel's row is the identity (``P_c = 0``). Newton
needs no symmetry of ``A``: with the creep forces (``contact.lateral = "creep"``) the
vehicle's part of ``A`` is not symmetric and the same iteration solves it (the Jacobian
is solved by LAPACK's general LU).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Newton's iterations at most in a step
MAX_ITERATIONS = 50


@njit(cache=True)
def solve(s, A, hertz, force, tolerance):
    """The Hertz forces of a step: ``P = hertz * max(s - A P, 0)^(3/2)``, by Newton in place.

    Parameters
    ----------
    s : numpy.ndarray
        Free compression of each wheel (m): ``delta0 + a . z - r``.
    A : numpy.ndarray
        ``(nc, nc)`` flexibility of the contacts (m/N), every entry read: symmetric, or
        not with the creep forces (``A[c, d]`` wheel ``c``'s compression per newton of
        wheel ``d``'s force).
    hertz : numpy.ndarray
        ``G^(-3/2)`` of each wheel (N/m^(3/2)).
    force : numpy.ndarray
        The last step's forces on entry (the start), the step's on return (N).
    tolerance : float
        Largest force change (N) at which the iteration stops.

    Returns
    -------
    int
        Iterations taken, or -1 when Newton did not converge in :data:`MAX_ITERATIONS`.
    """
    nc = s.size
    J = np.empty((nc, nc))
    F = np.empty(nc)
    for iteration in range(1, MAX_ITERATIONS + 1):
        for c in range(nc):
            delta = s[c]
            for d in range(nc):
                delta -= A[c, d] * force[d]
            if delta > 0.0:
                root = np.sqrt(delta)
                F[c] = force[c] - hertz[c] * delta * root
                slope = 1.5 * hertz[c] * root
            else:
                F[c] = force[c]
                slope = 0.0
            for d in range(nc):
                J[c, d] = slope * A[c, d]
            J[c, c] += 1.0
        step = np.linalg.solve(J, F)
        change = 0.0
        for c in range(nc):
            force[c] -= step[c]
            change = max(change, abs(step[c]))
        if change <= tolerance:
            return iteration
    return -1
