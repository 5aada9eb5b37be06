"""The track beyond the line's ends: a semi-infinite discrete track, condensed statically.

The line is a finite piece of a track that goes on. With ``rail_ends = "track"`` each rail
end is joined to a static model of that continuation: the same rail (its elements as the
line's last bay's), supported at every sleeper by the pad, ballast and subgrade in series,

    k_s = 1 / (1 / kp + 1 / kb + 1 / kf),

``kf`` the subgrade's at that end, for twice the :data:`DECAYS` decay lengths it tabulates.
Condensed on the end node's deflection ``w`` and slope ``phi = dw/dd`` (``d`` the distance
from the end, away from the line), it gives

* the end stiffness ``K_end = K_bb - K_bi K_ii^-1 K_ib`` (2 x 2), added to the line at that
  node: statically the line ends as if the track went on;
* for a wheel at ``d`` beyond the end, the statically exact deflection under it,
  ``w(d) = t(d) . (w, phi) + f(d) P``: the transfer ``t = N_b(d) - K_bi K_ii^-1 N_i(d)``
  of the end node's motion, and the flexibility ``f = N_i^T K_ii^-1 N_i`` of the
  continuation held at the end (plus the element's own, :mod:`ttbis_core.coupled.bubble`).
  The wheel then rides the line's end node through ``t`` (the force ``t P`` on it) in series
  with ``f``: at the end (``d = 0``) ``t = (1, 0)`` and ``f = 0``, exactly the line's own
  rail at its last node, so a wheel rolls off the line (or onto it) without a step or a kink.

Per continuation element, ``t`` (two cubics) and ``f`` (a sextic) are polynomials in the
element coordinate ``xi``; :class:`Continuation` holds their coefficients. The continuation
carries no mass and no damping: the track beyond the line answers statically (its inertia
under a passing wheel is what a longer line adds; see README).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse import linalg as splinalg

from .elements import element_matrices, shape_functions, shear_parameter

#: the tabulated length of the continuation, in decay lengths ``1 / beta`` of the beam on
#: an elastic foundation with the supports smeared (``exp(-30)``: the transfer is rounding)
DECAYS = 30.0


@dataclass(frozen=True)
class Continuation:
    """One end's continuation, in its coordinate ``d >= 0`` away from the line.

    Attributes
    ----------
    stiffness : numpy.ndarray
        ``(2, 2)`` on the end node's ``(w, phi)``, ``phi = dw/dd``.
    transfer : numpy.ndarray
        ``(elements, 2, 4)``: ``t_k(xi) = sum_p transfer[e, k, p] xi^p`` in element ``e``.
    flexibility : numpy.ndarray
        ``(elements, 7)``: ``f(xi) = sum_p flexibility[e, p] xi^p`` (m/N).
    length : float
        Element length (m).
    per_bay : int
        Elements per bay: beyond the table its last ``per_bay`` elements repeat.
    """

    stiffness: np.ndarray
    transfer: np.ndarray
    flexibility: np.ndarray
    length: float
    per_bay: int


def _shape_polynomials(length: float, phi: float) -> np.ndarray:
    """``C[j, p]``: the deflection shape function ``j`` as ``sum_p C[j, p] xi^p``."""
    xi = np.linspace(0.0, 1.0, 4)
    Nw = shape_functions(xi, length, phi)[0]  # (4 points, 4 functions)
    vander = np.vander(xi, 4, increasing=True)
    return np.linalg.solve(vander, Nw).T


def _stiffness(bay, per_bay, bays, EI, kGA, k_support):
    """The continuation's stiffness over its nodes' ``(w, phi)``, node 0 the line's end."""
    h = bay / per_bay
    n_el = bays * per_bay
    K_e = element_matrices(np.full(1, h), EI, 1.0, kGA)[0][0]
    rows, cols, vals = [], [], []
    for e in range(n_el):
        dofs = np.arange(2 * e, 2 * e + 4)
        rows.append(np.repeat(dofs, 4))
        cols.append(np.tile(dofs, 4))
        vals.append(K_e.ravel())
    supported = 2 * per_bay * np.arange(1, bays + 1)  # the w DOF of every sleeper but the end's
    rows.append(supported)
    cols.append(supported)
    vals.append(np.full(supported.size, k_support))
    n = 2 * (n_el + 1)
    K = sp.csc_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    )
    return K, h


def continuation(
    bay: float,
    per_bay: int,
    EI: float,
    kGA: float | None,
    kp: float,
    kb: float,
    kf: float,
    bays: int | None = None,
    table_bays: int | None = None,
) -> Continuation:
    """The condensed static continuation of a rail end.

    Parameters
    ----------
    bay : float
        Sleeper spacing of the continuation (m): the line's last bay at that end.
    per_bay : int
        Rail elements per bay (the line's).
    EI : float
        The rail's flexural rigidity (N m^2).
    kGA : float or None
        Its shear rigidity (N; None for Euler-Bernoulli).
    kp, kb, kf : float
        Pad, ballast and subgrade stiffness per rail seat (N/m), in series at every sleeper.
    bays : int, optional
        Bays modelled (default twice ``table_bays``).
    table_bays : int, optional
        Bays tabulated (default :data:`DECAYS` decay lengths, at least 10 bays).

    Returns
    -------
    Continuation
    """
    k_support = 1.0 / (1.0 / kp + 1.0 / kb + 1.0 / kf)
    if table_bays is None:
        beta = (k_support / (bay * 4.0 * EI)) ** 0.25
        table_bays = max(10, math.ceil(DECAYS / (beta * bay)))
    bays = 2 * table_bays if bays is None else bays
    K, h = _stiffness(bay, per_bay, bays, EI, kGA, k_support)
    n = K.shape[0]
    inner = np.arange(2, n)
    K_ii = K[inner][:, inner].tocsc()
    K_ib = K[inner][:, :2].toarray()
    inverse = splinalg.splu(K_ii).solve(np.eye(inner.size))  # (n - 2) x (n - 2), dense
    G = inverse @ K_ib  # K_ii^-1 K_ib
    stiffness = K[:2, :2].toarray() - K_ib.T @ G
    phi = float(shear_parameter(np.full(1, h), np.full(1, EI), kGA)[0])
    C = _shape_polynomials(h, phi)  # (4 functions, 4 powers)
    n_table = table_bays * per_bay
    transfer = np.empty((n_table, 2, 4))
    flexibility = np.zeros((n_table, 7))
    for e in range(n_table):
        dofs = np.arange(2 * e, 2 * e + 4)
        tau = np.zeros((4, 2))  # each local DOF's share of t
        block = np.zeros((4, 4))  # K_ii^-1 on the element's inner DOFs
        for j, d in enumerate(dofs):
            if d < 2:
                tau[j, d] = 1.0
            else:
                tau[j] = -G[d - 2]
                for k, d2 in enumerate(dofs):
                    if d2 >= 2:
                        block[j, k] = inverse[d - 2, d2 - 2]
        transfer[e] = tau.T @ C
        for j in range(4):
            for k in range(4):
                flexibility[e] += block[j, k] * np.convolve(C[j], C[k])
    return Continuation(stiffness, transfer, flexibility, float(h), int(per_bay))


def flipped(stiffness: np.ndarray) -> np.ndarray:
    """The end stiffness on ``(w, theta)`` of a line's start, where ``phi = -theta``.

    Parameters
    ----------
    stiffness : numpy.ndarray
        ``(2, 2)`` on ``(w, phi)``.

    Returns
    -------
    numpy.ndarray
        ``(2, 2)`` on ``(w, theta)``.
    """
    sign = np.diag([1.0, -1.0])
    return sign @ stiffness @ sign


def line_ends(spec, sleeper_x: np.ndarray, kf: np.ndarray) -> tuple[Continuation, Continuation]:
    """The continuations of a line's start and end (``spec.rail_ends == "track"``).

    Parameters
    ----------
    spec : LineSpec
        The line: its rail, layers and elements per spacing.
    sleeper_x : numpy.ndarray
        The line's sleepers (m): each continuation's bay is the line's bay at that end.
    kf : numpy.ndarray
        The subgrade stiffness at the first and the last sleeper (N/m).

    Returns
    -------
    (Continuation, Continuation)
        Beyond the start (``d`` backwards from the first node) and beyond the end.
    """
    kGA = spec.rail_kGA if spec.rail_theory == "timoshenko" else None
    bays = (sleeper_x[1] - sleeper_x[0], sleeper_x[-1] - sleeper_x[-2])
    args = (spec.elements_per_spacing, spec.rail_EI, kGA, spec.kp, spec.kb)
    return tuple(continuation(b, *args, float(k)) for b, k in zip(bays, kf, strict=True))
