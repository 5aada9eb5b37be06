"""Damping of beam modes: how one damping ratio is spread over the modes of a beam.

Three models, chosen per beam by ``damping_model``:

``constant``
    The same ratio ``zeta`` in every mode (common modal-analysis practice).
``mass``
    Mass-proportional damping ``c(x) = 2 mu omega_d``, the paper's Eqs. 4-5
    (``2 mu omega w'``), with ``omega_d = zeta omega_1``: mode ``j`` gets
    ``zeta omega_1 / omega_j``, which is ``zeta / j^2`` for a simply supported beam.
``rayleigh``
    ``C = alpha M + beta K`` with the ratio ``zeta`` at two frequencies ``f_a`` and
    ``f_b`` (the Eurocode practice): ``zeta_j = alpha / (2 omega_j) + beta omega_j / 2``
    with ``alpha = 2 zeta omega_a omega_b / (omega_a + omega_b)`` and
    ``beta = 2 zeta / (omega_a + omega_b)``. A frequency given as 0 means the beam's
    first mode (``f_a``) or its highest mode kept (``f_b``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .params import Beam, Span


def modal_ratios(beam: Beam | Span, omegas: ArrayLike) -> np.ndarray:
    """Damping ratio of each mode of a beam.

    Parameters
    ----------
    beam : Beam or Span
        Parameters with ``damping``, ``damping_model``, ``rayleigh_f1`` and ``rayleigh_f2``.
    omegas : array_like
        Circular frequencies of the beam's modes (rad/s), ascending, all > 0.

    Returns
    -------
    numpy.ndarray
        The damping ratio of each mode.
    """
    omegas = np.asarray(omegas, dtype=float)
    zeta = beam.damping
    if beam.damping_model == "constant":
        return np.full(omegas.shape, zeta)
    if beam.damping_model == "mass":
        return zeta * omegas[0] / omegas
    wa = 2.0 * np.pi * beam.rayleigh_f1 if beam.rayleigh_f1 > 0 else omegas[0]
    wb = 2.0 * np.pi * beam.rayleigh_f2 if beam.rayleigh_f2 > 0 else omegas[-1]
    alpha = 2.0 * zeta * wa * wb / (wa + wb)
    beta = 2.0 * zeta / (wa + wb)
    return alpha / (2.0 * omegas) + beta * omegas / 2.0
