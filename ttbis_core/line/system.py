"""The built line: its matrices, DOF maps, shape functions, probes and static solution.

Sign conventions are the package's: z down, deflections positive downward, a layer's spring
force and a support reaction positive in compression, bending moments positive sagging
(``M = -EI dtheta/dx``, tension at the bottom fibre).
"""

from __future__ import annotations

import re
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from ..errors import ParameterError
from .assemble import GRAVITY, assemble, subgrade_stiffness
from .elements import shape_functions, shear_parameter
from .mesh import SIDES
from .spec import LineSpec

_PROBE = re.compile(r"^(rail|bridge|sleeper|ballast)\.(right|left)(?:\.span(\d+))?\.mid$")
_LAYERS = ("pad", "ballast", "subgrade")


def _side(side: str) -> int:
    """Index of ``side`` (0 right, 1 left), or a ParameterError."""
    if side not in SIDES:
        raise ParameterError(f"side = {side!r} is not allowed; choose one of {list(SIDES)}")
    return SIDES.index(side)


def _zero_held(dofs: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Held points (negative numbers) as DOF 0 with weight 0."""
    held = dofs < 0
    return np.where(held, 0, dofs), np.where(held, 0.0, weights)


class Line:
    """A finite-element track line with its bridge (see :func:`build_line`).

    Parameters
    ----------
    spec : LineSpec
        The line.

    Attributes
    ----------
    spec : LineSpec
        The line's specification.
    M, K, C : scipy.sparse.csr_matrix
        Mass (kg), stiffness (N/m) and damping (N s/m) over the ``n`` DOFs, symmetric.
    n : int
        Number of DOFs.
    bandwidth : int
        Half-bandwidth of ``K`` (largest ``|i - j|`` of a non-zero).
    x_nodes : ndarray
        Rail node x (m), the same on both sides.
    sleeper_x : ndarray
        Sleeper x (m).
    rail_dofs : dict
        ``side -> (n_nodes, 2)`` int: deflection and rotation DOF of each rail node (negative:
        held, the hinged rail ends).
    sleeper_dofs, ballast_dofs : dict
        ``side -> (n_sleepers,)`` int: the sleeper and ballast DOF of each sleeper.
    girder_dofs : dict
        ``side -> list`` over spans of ``(dofs, x)``: the deflection DOF (negative at the held
        bearings) and x (m) of each girder node of the span.
    fixed_names : tuple of str
        Names of the held points (see :class:`~ttbis_core.line.mesh.Mesh`), in the order of
        :attr:`R`'s rows.
    continuations : tuple of Continuation or None
        With ``rail_ends = "track"``, the track beyond the start and the end, condensed on
        the rail end nodes (:mod:`ttbis_core.line.continuation`); else None.
    R : scipy.sparse.csr_matrix
        ``(held points, n)``: the force on each held point (compression positive) is ``R @ u``
        for the deflections ``u``, plus the loads that go straight into it
        (:meth:`held_share`, :meth:`gravity_on_supports`).
    RC, RM : scipy.sparse.csr_matrix
        ``(held points, n)``: the damping and inertia parts of the force on each held point in
        motion, ``R @ u + RC @ v + RM @ a`` (the consistent mass couples a bearing to the
        girder nodes next to it).
    """

    def __init__(self, spec: LineSpec) -> None:
        self.spec = spec
        mesh, full = assemble(spec)
        self._mesh = mesh
        n = mesh.n
        self.n = n
        self.K = full["K"][:n, :n].tocsr()
        self.M = full["M"][:n, :n].tocsr()
        self.C = full["C"][:n, :n].tocsr()
        self.R, self.RC, self.RM = ((-full[m][n:, :n]).tocsr() for m in ("K", "C", "M"))
        self._weight = GRAVITY * (full["M"] @ full["r"])
        coo = self.K.tocoo()
        self.bandwidth = int(np.max(np.abs(coo.row - coo.col))) if coo.nnz else 0
        self.x_nodes = mesh.x_nodes
        self.sleeper_x = mesh.sleeper_x
        self.rail_dofs = mesh.rail_dofs
        self.sleeper_dofs = mesh.sleeper_dofs
        self.ballast_dofs = mesh.ballast_dofs
        self.girder_dofs = mesh.girder_dofs
        self.fixed_names = mesh.fixed_names
        self.continuations = full["continuations"]
        self._element_table: dict = {}

    # ------------------------------------------------------------------ shapes
    def _beam_shape(self, side: str, x, beam: str, order: int):
        """As :meth:`_raw_shape`, held points as DOF 0 with weight 0."""
        dofs, weights = self._raw_shape(side, x, beam, (order,))
        return _zero_held(dofs, weights[0])

    def _elements(self, beam: str, side: str) -> tuple:
        """``(left x, length, dofs (ne, 4), EI, kGA)`` of a beam's elements (kept per line)."""
        key = (beam, side)
        if key not in self._element_table:
            s = _side(side)
            if beam == "rail":
                d = self.rail_dofs[side]
                dofs = np.column_stack([d[:-1], d[1:]])
                table = (self.x_nodes[:-1], np.diff(self.x_nodes), dofs, self.spec.rail_EI,
                         self.rail_shear_rigidity)  # fmt: skip
            else:
                if not self.spec.spans:
                    raise ParameterError("LineSpec.spans = 0: the line has no girder to sample")
                mesh = self._mesh
                table = (mesh.girder_x[side], mesh.girder_length[side],
                         mesh.girder_elements[side], self.spec.girders[s][0], None)  # fmt: skip
            self._element_table[key] = table
        return self._element_table[key]

    def _raw_shape(self, side: str, x, beam: str, orders: tuple):
        """DOFs (negative: held) and weights of a beam's deflection (0), slope (1), moment (2)."""
        left, length, dofs, EI, kGA = self._elements(beam, side)
        x = np.asarray(x, dtype=float)
        start, end = left[0], left[-1] + length[-1]
        tol = 1e-9 * max(1.0, abs(end - start))
        if not (np.all(x >= start - tol) and np.all(x <= end + tol)):  # NaN fails too
            raise ParameterError(
                f"x = {x!r} is out of range: the {beam} runs over {start:g} <= x <= {end:g} m"
            )
        e = np.clip(np.searchsorted(left, x, side="right") - 1, 0, left.size - 1)
        xi = np.clip((x - left[e]) / length[e], 0.0, 1.0)
        phi = shear_parameter(length[e], EI, kGA)
        Nw, dNw, _, dNt = shape_functions(xi, length[e], phi)
        found = (Nw, dNw, -EI * dNt)
        return dofs[e], [found[order] for order in orders]

    @cached_property
    def rail_shear_rigidity(self) -> float | None:
        """The rail's shear rigidity kappa G A (N) as the elements use it.

        Returns
        -------
        float or None
            ``spec.rail_kGA`` for Timoshenko rails, None for Euler-Bernoulli.
        """
        return self.spec.rail_kGA if self.spec.rail_theory == "timoshenko" else None

    def rail_shape(self, side: str, x) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The rail's deflection and slope at x as linear combinations of DOFs.

        Parameters
        ----------
        side : str
            ``"right"`` or ``"left"``.
        x : float or ndarray
            Position(s) along the line (m), within the rail.

        Returns
        -------
        dofs : ndarray
            int, shape ``(4,)`` (or ``(m, 4)`` for m positions): the element's DOFs; a held
            DOF (hinged rail end) appears as DOF 0 with zero weights.
        N : ndarray
            Weights of the deflection ``w(x) = N . u[dofs]`` (the consistent load of a force P
            at x is ``P N`` on ``dofs``).
        dN : ndarray
            Weights of the slope ``dw/dx`` (1/m).
        """
        dofs, (N, dN) = self._raw_shape(side, x, "rail", (0, 1))
        held = dofs < 0
        return np.where(held, 0, dofs), np.where(held, 0.0, N), np.where(held, 0.0, dN)

    def girder_shape(self, side: str, x) -> tuple[np.ndarray, np.ndarray]:
        """The girder's deflection at x (``0 <= x <= bridge length``) as a combination of DOFs.

        Parameters
        ----------
        side : str
            ``"right"`` or ``"left"``.
        x : float or ndarray
            Position(s) on the bridge (m).

        Returns
        -------
        dofs, N : ndarray
            As :meth:`rail_shape` (held bearings as DOF 0 with zero weight).
        """
        return self._beam_shape(side, x, "girder", 0)

    def rail_moment(self, side: str, x) -> tuple[np.ndarray, np.ndarray]:
        """The rail's bending moment (N m, sagging positive) at x as a combination of DOFs.

        Exact at the nodes for loads applied at nodes; x on a node is taken in the element to
        its right (the last element at the line's end).

        Parameters
        ----------
        side : str
            ``"right"`` or ``"left"``.
        x : float or ndarray
            Position(s) (m).

        Returns
        -------
        dofs, weights : ndarray
            ``M(x) = weights . u[dofs]``.
        """
        return self._beam_shape(side, x, "rail", 2)

    def girder_moment(self, side: str, x) -> tuple[np.ndarray, np.ndarray]:
        """The girder's bending moment (N m, sagging positive) at x, as :meth:`rail_moment`.

        Parameters
        ----------
        side : str
            ``"right"`` or ``"left"``.
        x : float or ndarray
            Position(s) on the bridge (m).

        Returns
        -------
        dofs, weights : ndarray
            ``M(x) = weights . u[dofs]``.
        """
        return self._beam_shape(side, x, "girder", 2)

    def held_share(self, beam: str, side: str, x: float, P: float = 1.0) -> np.ndarray:
        """The part of a force P at x that its consistent load puts straight on held points.

        A force in an element next to a bearing (or a hinged rail end) loads that held point
        directly; add this share to ``R @ u`` for the full support forces.

        Parameters
        ----------
        beam : str
            ``"rail"`` or ``"girder"``.
        side : str
            ``"right"`` or ``"left"``.
        x : float
            Position of the force (m).
        P : float
            The force (N, down positive).

        Returns
        -------
        ndarray
            Force (N) on each held point, in the order of :attr:`fixed_names`.
        """
        if beam not in ("rail", "girder"):
            raise ParameterError(f"beam = {beam!r} is not allowed; choose 'rail' or 'girder'")
        dofs, (N,) = self._raw_shape(side, float(x), beam, (0,))
        share = np.zeros(len(self.fixed_names))
        held = dofs < 0
        np.add.at(share, -dofs[held] - 1, P * N[held])
        return share

    # ------------------------------------------------------------------ probes
    def probe(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """An output as a linear combination of DOFs.

        Parameters
        ----------
        name : str
            ``{part}.{side}.mid`` (span 1) or ``{part}.{side}.span{j}.mid`` (span j >= 1):
            ``part`` is ``rail`` or ``bridge`` (the deflection at mid-span, interpolated by the
            shape functions) or ``sleeper`` or ``ballast`` (the one nearest mid-span, the
            first of two equally near).

        Returns
        -------
        dofs, weights : ndarray
            The output is ``weights . u[dofs]`` (m).

        Raises
        ------
        ParameterError
            For an unknown name or a span the line does not have.
        """
        match = _PROBE.match(name) if isinstance(name, str) else None
        if match is None:
            raise ParameterError(
                f"probe name {name!r} is not known; use '<part>.<side>.mid' or "
                "'<part>.<side>.span<j>.mid' with part rail, bridge, sleeper or ballast"
            )
        part, side, span = match.group(1), match.group(2), int(match.group(3) or 1)
        if not 1 <= span <= self.spec.spans:
            raise ParameterError(
                f"probe {name!r}: span {span} is out of range: the line has "
                f"{self.spec.spans} span(s)"
            )
        x = (span - 0.5) * self.spec.span_length
        if part == "rail":
            dofs, N, _ = self.rail_shape(side, x)
            return dofs, N
        if part == "bridge":
            return self.girder_shape(side, x)
        i = int(np.argmin(np.abs(self.sleeper_x - x)))
        dofs = (self.sleeper_dofs if part == "sleeper" else self.ballast_dofs)[side]
        return np.array([dofs[i]]), np.array([1.0])

    def layer_force(self, kind: str, side: str, i: int) -> tuple[np.ndarray, np.ndarray]:
        """The spring force (N, compression positive) of one layer under sleeper i.

        Parameters
        ----------
        kind : str
            ``"pad"`` (rail to sleeper), ``"ballast"`` (sleeper to ballast) or
            ``"subgrade"`` (ballast to girder or ground).
        side : str
            ``"right"`` or ``"left"``.
        i : int
            Sleeper index, ``0 <= i < len(sleeper_x)``.

        Returns
        -------
        dofs, weights : ndarray
            The force is ``weights . u[dofs]`` (the spring's elastic force; a held end, the
            ground or a bearing, appears as DOF 0 with zero weight).
        """
        if not (isinstance(i, (int, np.integer)) and 0 <= i < self.sleeper_x.size):
            raise ParameterError(
                f"sleeper index i = {i!r} is out of range: must be an integer in "
                f"[0, {self.sleeper_x.size - 1}]"
            )
        top, bottom, k = self._layer(kind, side)
        return _zero_held(np.array([top[i], bottom[i]]), np.array([k[i], -k[i]]))

    def _layer(self, kind: str, side: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Top and bottom DOF (negative: held) and stiffness of one layer's springs."""
        if kind not in _LAYERS:
            raise ParameterError(f"layer kind = {kind!r} is not allowed; choose one of {_LAYERS}")
        _side(side)
        mesh, ns = self._mesh, self.sleeper_x.size
        rail = self.rail_dofs[side][:: self.spec.elements_per_spacing, 0]
        ends = {
            "pad": (rail, mesh.sleeper_dofs[side], np.full(ns, self.spec.kp)),
            "ballast": (
                mesh.sleeper_dofs[side],
                mesh.ballast_dofs[side],
                np.full(ns, self.spec.kb),
            ),
            "subgrade": (mesh.ballast_dofs[side], mesh.support_dofs[side], self.subgrade_k),
        }
        return ends[kind]

    def layer_forces(self, kind: str, side: str) -> sp.csr_matrix:
        """The spring forces of one layer under every sleeper, as a sparse matrix.

        Parameters
        ----------
        kind : str
            ``"pad"``, ``"ballast"`` or ``"subgrade"`` (see :meth:`layer_force`).
        side : str
            ``"right"`` or ``"left"``.

        Returns
        -------
        scipy.sparse.csr_matrix
            ``(n_sleepers, n)``: row i times ``u`` is the force (N, compression positive) of
            the layer's spring under sleeper i, the row of :meth:`layer_force`.
        """
        top, bottom, k = self._layer(kind, side)
        rows = np.repeat(np.arange(k.size), 2)
        dofs = np.column_stack([top, bottom]).ravel()
        weights = np.column_stack([k, -k]).ravel()
        free = dofs >= 0
        shape = (k.size, self.n)
        return sp.csr_matrix((weights[free], (rows[free], dofs[free])), shape=shape)

    @cached_property
    def subgrade_k(self) -> np.ndarray:
        """Subgrade stiffness under each sleeper (N/m per rail seat)."""
        return subgrade_stiffness(self.spec, self.sleeper_x)

    def support_reaction(self, side: str, k: int) -> tuple[np.ndarray, np.ndarray]:
        """The force on bearing k (0 ... spans) of a girder, compression positive.

        Parameters
        ----------
        side : str
            ``"right"`` or ``"left"``.
        k : int
            Support index from the bridge entrance (0) to the exit (``spans``).

        Returns
        -------
        dofs, weights : ndarray
            The force is ``weights . u[dofs]`` (a row of :attr:`R`).
        """
        name = f"bridge.{side}.support{k}"
        if name not in self.fixed_names:
            raise ParameterError(
                f"support {name!r} does not exist: side right or left, k in [0, "
                f"{self.spec.spans}] (spans >= 1)"
            )
        row = self.R.getrow(self.fixed_names.index(name))
        return row.indices.astype(np.int64), row.data.copy()

    # ------------------------------------------------------------------ loads, statics
    def gravity_load(self) -> np.ndarray:
        """Self-weight of the line's masses (N, z down positive) on the DOFs.

        Returns
        -------
        ndarray
            ``g M r`` over the DOFs, ``r`` a rigid unit shift down, with the coupling to the
            held points (consistent loads of the rail and girder elements).
        """
        return self._weight[: self.n].copy()

    def gravity_on_supports(self) -> np.ndarray:
        """Self-weight (N) that goes straight into each held point (consistent share).

        Returns
        -------
        ndarray
            One value per held point (order of :attr:`fixed_names`).
        """
        return self._weight[self.n :].copy()

    @cached_property
    def _lu(self):
        """Sparse LU factorisation of K (made on first use)."""
        return splu(sp.csc_matrix(self.K))

    def static(self, f: np.ndarray) -> np.ndarray:
        """Static deflections ``K^-1 f``.

        Parameters
        ----------
        f : ndarray
            Loads (N, N m) on the DOFs, shape ``(n,)`` or ``(n, k)``.

        Returns
        -------
        ndarray
            Deflections and rotations, the shape of ``f``.

        Raises
        ------
        ParameterError
            For a load of the wrong size or not finite.
        """
        f = np.asarray(f, dtype=float)
        if f.shape[:1] != (self.n,) or not np.all(np.isfinite(f)):
            raise ParameterError(
                f"load f of shape {f.shape} must be finite with {self.n} rows (one per DOF)"
            )
        return self._lu.solve(f)


def build_line(spec: LineSpec) -> Line:
    """Build the line's matrices and DOF maps.

    Parameters
    ----------
    spec : LineSpec
        The line (validated on construction).

    Returns
    -------
    Line
        Matrices, maps, shape functions and probes.

    Raises
    ------
    ParameterError
        When ``spec`` is not a :class:`LineSpec` or its regions cannot be meshed.
    """
    if not isinstance(spec, LineSpec):
        raise ParameterError(f"spec = {spec!r} must be a LineSpec")
    return Line(spec)
