"""Assembly of the line's sparse mass, stiffness and damping matrices.

Every part is a set of small blocks with their DOF numbers (:mod:`ttbis_core.line.mesh`):
rail and girder beam elements (4 x 4), the pad, ballast and subgrade spring-dampers
(2 x 2, ``k [[1, -1], [-1, 1]]`` between their two ends) and the sleeper and ballast masses
(1 x 1). The blocks are summed in one vectorised COO pass over the DOFs and the held points
together; the held rows give the support reactions and the self-weight that goes straight
into the supports.

Damping:

* rail: stiffness-proportional, ``C = (2 zeta / omega_pp) K_rail``, the ratio ``rail_damping``
  at the rail's pinned-pinned frequency between sleepers ``omega_pp = (pi / spacing)^2
  sqrt(EI / mu)`` (about 1.4 kHz for a UIC60 rail at 0.6 m). The rail's own material damping is
  small and the track's damping is in its pads, ballast and subgrade; a stiffness-proportional
  term damps the mesh's highest, non-physical modes most and leaves the low-frequency response
  of the track (ratio ``zeta f / f_pp``) nearly undamped;
* girders: Rayleigh, ``C = a0 M_g + a1 K_g``, the ratio ``zeta`` of each girder at its first
  bending frequency ``f1`` of one span (simply supported, ``(pi / 2 L^2) sqrt(EI / mu)``; also
  the first frequency of equal continuous spans) and at ``f2 = girder_f2``, by default
  ``max(30 Hz, 1.5 f1, f3)`` with ``f3 = 9 f1``: the frequency range EN 1991-2 asks a dynamic
  analysis to cover, within which the ratio stays at or below ``zeta``;
* layers: the pad, ballast and subgrade dashpots ``cp``, ``cb``, ``cf``.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

from ..errors import ParameterError
from .continuation import flipped, line_ends
from .elements import element_matrices
from .mesh import SIDES, Mesh, build_mesh
from .spec import LineSpec

#: gravitational acceleration (m/s^2), the value the model uses
GRAVITY = 9.81

__all__ = [
    "GRAVITY",
    "Blocks",
    "assemble",
    "carried_mass",
    "girder_rayleigh",
    "rail_stiffness_factor",
    "subgrade_stiffness",
    "translation_vector",
]


class Blocks:
    """Element blocks collected for one COO summation.

    Attributes
    ----------
    dofs : list of ndarray
        ``(ne, m)`` DOF numbers of each group (negative: held point).
    K, M, C : list of ndarray
        ``(ne, m, m)`` stiffness, mass and damping blocks of each group.
    """

    def __init__(self) -> None:
        self.dofs: list[np.ndarray] = []
        self.K: list[np.ndarray] = []
        self.M: list[np.ndarray] = []
        self.C: list[np.ndarray] = []
        self._rows_cols: tuple[np.ndarray, np.ndarray] | None = None

    def add(self, dofs: np.ndarray, K=None, M=None, C=None) -> None:
        """Add a group of blocks (a missing matrix is zero).

        Parameters
        ----------
        dofs : ndarray
            ``(ne, m)`` DOF numbers.
        K, M, C : ndarray, optional
            ``(ne, m, m)`` blocks.
        """
        zero = np.zeros(dofs.shape + dofs.shape[-1:])
        self._rows_cols = None
        self.dofs.append(np.asarray(dofs, dtype=np.int64))
        for store, block in ((self.K, K), (self.M, M), (self.C, C)):
            store.append(zero if block is None else np.broadcast_to(block, zero.shape))

    def matrix(self, which: str, size: int, n: int) -> sp.csr_matrix:
        """The sum of one kind of blocks as a ``size x size`` CSR matrix.

        Parameters
        ----------
        which : str
            ``"K"``, ``"M"`` or ``"C"``.
        size : int
            DOFs plus held points.
        n : int
            Number of DOFs: held point ``-d - 1`` becomes row ``n - d - 1``.

        Returns
        -------
        scipy.sparse.csr_matrix
            The assembled matrix over the DOFs, then the held points.
        """
        rows, cols = self._pattern(n)
        vals = [block.reshape(len(dofs), -1).ravel() for dofs, block in
                zip(self.dofs, getattr(self, which), strict=True)]  # fmt: skip
        coo = sp.coo_matrix((np.concatenate(vals), (rows, cols)), shape=(size, size))
        return coo.tocsr()

    def _pattern(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Row and column of every block entry (held point ``-d - 1`` as ``n - d - 1``)."""
        if self._rows_cols is None:
            rows, cols = [], []
            for dofs in self.dofs:
                index = np.where(dofs < 0, n - dofs - 1, dofs)
                m = dofs.shape[1]
                rows.append(np.repeat(index, m, axis=1).ravel())
                cols.append(np.tile(index, (1, m)).ravel())
            self._rows_cols = (np.concatenate(rows), np.concatenate(cols))
        return self._rows_cols


def rail_stiffness_factor(spec: LineSpec) -> float:
    """``a1`` of the rail's damping ``C = a1 K_rail`` (s).

    Parameters
    ----------
    spec : LineSpec
        The line.

    Returns
    -------
    float
        ``2 rail_damping / omega_pp``, ``omega_pp = (pi / spacing)^2 sqrt(EI / mu)``.
    """
    omega_pp = (math.pi / spec.spacing) ** 2 * math.sqrt(spec.rail_EI / spec.rail_mu)
    return 2.0 * spec.rail_damping / omega_pp


def carried_mass(spec: LineSpec) -> float:
    """The track's mass per length on one girder: the rail, and sleeper and ballast per bay.

    Parameters
    ----------
    spec : LineSpec
        The line (``rail_mu``, ``ms``, ``mba``, ``spacing``).

    Returns
    -------
    float
        ``rail_mu + (ms + mba) / spacing`` (kg/m).
    """
    return spec.rail_mu + (spec.ms + spec.mba) / spec.spacing


def girder_rayleigh(spec: LineSpec, EI: float, mu: float, zeta: float) -> tuple[float, float]:
    """Rayleigh coefficients ``(a0, a1)`` of a girder: ``C = a0 M + a1 K``.

    The ratio is fitted at the frequencies of the loaded girder, the track's mass on it
    (:func:`carried_mass`) included: the bridge's ``f1`` (a simply supported span) and
    ``f2`` (by default max(30 Hz, 1.5 f1, f3), ``f3 = 9 f1``). ``M`` is the girder's own
    mass, so ``a0`` is scaled by the loaded over the girder's mass: a mode of the loaded
    girder then has ``zeta_j = a0' / (2 omega_j) + a1 omega_j / 2`` with ``a0'`` the
    two-frequency fit, ``zeta`` at ``f1`` and ``f2`` exactly (the track's own dashpots add
    to it).

    Parameters
    ----------
    spec : LineSpec
        The line (span length, ``girder_f2``).
    EI, mu, zeta : float
        The girder's flexural rigidity (N m^2), mass per length (kg/m), damping ratio.

    Returns
    -------
    tuple of float
        ``a0`` (1/s) and ``a1`` (s), the ratio ``zeta`` at ``f1`` and ``f2``.

    Raises
    ------
    ParameterError
        When ``girder_f2`` is set but not above the girder's first frequency.
    """
    loaded = mu + carried_mass(spec)
    f1 = math.pi / (2.0 * spec.span_length**2) * math.sqrt(EI / loaded)
    f2 = spec.girder_f2 or max(30.0, 1.5 * f1, 9.0 * f1)
    if f2 <= f1:
        raise ParameterError(
            f"LineSpec.girder_f2 = {spec.girder_f2:g} Hz is out of range: must be above the "
            f"girder's first frequency {f1:.4g} Hz (or 0 for the default)"
        )
    w1, w2 = 2 * math.pi * f1, 2 * math.pi * f2
    return 2 * zeta * w1 * w2 / (w1 + w2) * loaded / mu, 2 * zeta / (w1 + w2)


def _spring(k: np.ndarray) -> np.ndarray:
    """``(ns, 2, 2)`` blocks ``k [[1, -1], [-1, 1]]``."""
    return np.asarray(k, dtype=float).reshape(-1, 1, 1) * np.array([[1.0, -1.0], [-1.0, 1.0]])


def subgrade_stiffness(spec: LineSpec, x: np.ndarray) -> np.ndarray:
    """Subgrade stiffness per rail seat at x: the table linearly interpolated, or ``kf``.

    Parameters
    ----------
    spec : LineSpec
        The line.
    x : ndarray
        Positions (m), the sleepers'.

    Returns
    -------
    ndarray
        N/m per rail seat; constant beyond the table's first and last stations.
    """
    if not spec.subgrade:
        return np.full(x.shape, spec.kf)
    xs, ks = np.array(spec.subgrade).T
    return np.interp(x, xs, ks)


def _add_rail(blocks: Blocks, spec: LineSpec, mesh: Mesh, side: str) -> None:
    """The rail's beam elements of one side."""
    d = mesh.rail_dofs[side]
    dofs = np.column_stack([d[:-1], d[1:]])
    kGA = spec.rail_kGA if spec.rail_theory == "timoshenko" else None
    K, M = element_matrices(np.diff(mesh.x_nodes), spec.rail_EI, spec.rail_mu, kGA)
    blocks.add(dofs, K=K, M=M, C=rail_stiffness_factor(spec) * K)


def _add_girder(blocks: Blocks, spec: LineSpec, mesh: Mesh, s: int, side: str) -> None:
    """The girder's beam elements of one side (every span)."""
    EI, mu, zeta = spec.girders[s]
    K, M = element_matrices(mesh.girder_length[side], EI, mu)
    a0, a1 = girder_rayleigh(spec, EI, mu, zeta)
    blocks.add(mesh.girder_elements[side], K=K, M=M, C=a0 * M + a1 * K)


def _add_layers(blocks: Blocks, spec: LineSpec, mesh: Mesh, side: str) -> None:
    """Pads, sleepers, ballast and subgrade of one side."""
    ns = mesh.sleeper_x.size
    rail_w = mesh.rail_dofs[side][:: spec.elements_per_spacing, 0]
    sleeper, ballast = mesh.sleeper_dofs[side], mesh.ballast_dofs[side]
    kf = subgrade_stiffness(spec, mesh.sleeper_x)
    layers = (
        (rail_w, sleeper, np.full(ns, spec.kp), spec.cp),
        (sleeper, ballast, np.full(ns, spec.kb), spec.cb),
        (ballast, mesh.support_dofs[side], kf, spec.cf),
    )
    for top, bottom, k, c in layers:
        blocks.add(np.column_stack([top, bottom]), K=_spring(k), C=_spring(np.full(ns, c)))
    for dofs, mass in ((sleeper, spec.ms), (ballast, spec.mba)):
        blocks.add(dofs[:, None], M=np.full((ns, 1, 1), mass))


def translation_vector(mesh: Mesh) -> np.ndarray:
    """1 on every deflection DOF and held point, 0 on rotations: a rigid downward shift.

    Parameters
    ----------
    mesh : Mesh
        The line's numbering.

    Returns
    -------
    ndarray
        Length ``n + number of held points`` (DOFs first).
    """
    r = np.zeros(mesh.n + len(mesh.fixed_names))
    r[mesh.n :] = 1.0
    for side in SIDES:
        for dofs in (
            mesh.rail_dofs[side][:, 0],
            mesh.sleeper_dofs[side],
            mesh.ballast_dofs[side],
            mesh.girder_elements[side][:, 0],
            mesh.girder_elements[side][:, 2],
        ):
            r[np.where(dofs < 0, mesh.n - dofs - 1, dofs)] = 1.0
    return r


def assemble(spec: LineSpec) -> tuple[Mesh, dict]:
    """The mesh and the matrices over the DOFs and held points of the line.

    Parameters
    ----------
    spec : LineSpec
        The line.

    Returns
    -------
    mesh : Mesh
        The numbering.
    matrices : dict
        ``"K"``, ``"M"``, ``"C"``: CSR matrices of size ``n + held points`` (DOFs first);
        ``"r"``: :func:`translation_vector`; ``"continuations"``: the track beyond the start
        and the end (:func:`ttbis_core.line.continuation.line_ends`) with
        ``rail_ends = "track"``, else None.
    """
    mesh = build_mesh(spec)
    blocks = Blocks()
    for s, side in enumerate(SIDES):
        _add_rail(blocks, spec, mesh, side)
        _add_layers(blocks, spec, mesh, side)
        if spec.spans:
            _add_girder(blocks, spec, mesh, s, side)
    ends = None
    if spec.rail_ends == "track":
        ends = line_ends(spec, mesh.sleeper_x, subgrade_stiffness(spec, mesh.sleeper_x[[0, -1]]))
        _add_rail_ends(blocks, mesh, ends)
    size = mesh.n + len(mesh.fixed_names)
    matrices = {which: blocks.matrix(which, size, mesh.n) for which in ("K", "M", "C")}
    matrices["r"] = translation_vector(mesh)
    matrices["continuations"] = ends
    return mesh, matrices


def _add_rail_ends(blocks: Blocks, mesh: Mesh, ends) -> None:
    """The track beyond each rail end, condensed on the end node (:mod:`.continuation`)."""
    start, end = ends
    for side in SIDES:
        d = mesh.rail_dofs[side]
        blocks.add(d[:1], K=flipped(start.stiffness)[None])
        blocks.add(d[-1:], K=end.stiffness[None])
