"""Assembly of mass, stiffness and damping from elements.

The builder collects degrees of freedom (DOFs) with their masses, then elements.
A spring-damper element is described by the vector ``a`` that maps the DOFs to
its elongation, ``delta = a . q``; it contributes ``k a a^T`` to the stiffness
and ``c a a^T`` to the damping, so the assembled matrices are symmetric by
construction. Rigid bodies map a point to its displacement with the small-angle
rule ``u = r + theta x p``.

Sign convention (used everywhere): x forward along the track, y to the right,
z downward. Roll is about x (right side down positive), pitch about y (nose up
positive), yaw about z (nose right positive).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy import sparse

if TYPE_CHECKING:
    from .params import Body

RIGID_DOFS = ("bounce", "sway", "roll", "pitch", "yaw")
WHEELSET_DOFS = ("bounce", "sway", "roll", "yaw")
_INERTIA = {"bounce": "mass", "sway": "mass", "roll": "Ix", "pitch": "Iy", "yaw": "Iz"}
AXES = {"x": 0, "y": 1, "z": 2}
ROTATIONS = ("roll", "pitch", "yaw")  # about x, y, z


@dataclass(frozen=True)
class BodyHandle:
    """Where a rigid body's DOFs sit in the global vector.

    Attributes
    ----------
    name : str
        The body's name, the prefix of its DOF names (``car0``, ``bogie0.1``...).
    dofs : dict
        ``{DOF name: global index}`` for the DOFs the body has (names from
        :data:`RIGID_DOFS`).
    """

    name: str
    dofs: dict  # dof name -> global index

    def point(self, p: Sequence[float]) -> tuple[list[tuple[int, float]], ...]:
        """Displacement map of body point ``p`` = (px, py, pz) relative to the CG.

        Small rotations, ``u = r + theta x p``; a DOF the body does not have is left out.

        Parameters
        ----------
        p : sequence of float
            ``(px, py, pz)`` (m) from the centre of gravity (x forward, y right, z down).

        Returns
        -------
        tuple of list
            Three sparse rows, the point's displacement along x, y and z, each a list of
            ``(dof, coefficient)``.
        """
        px, py, pz = p
        d = self.dofs
        rows = ([], [], [])
        # u = r + theta x p, with theta = (roll, pitch, yaw)
        terms = (
            (0, "pitch", pz),
            (0, "yaw", -py),
            (1, "sway", 1.0),
            (1, "yaw", px),
            (1, "roll", -pz),
            (2, "bounce", 1.0),
            (2, "roll", py),
            (2, "pitch", -px),
        )
        for axis, dof, coef in terms:
            if dof in d and coef != 0.0:
                rows[axis].append((d[dof], coef))
        return rows


@dataclass(frozen=True)
class BeamHandle:
    """A beam's modal DOFs: ``w(x) = sum_i sin(i pi x / L) q_i``.

    Attributes
    ----------
    name : str
        The beam's name (``bridge.right``, ``rail.left``...), the prefix of its DOF names.
    start : int
        Global index of ``q_1``; ``q_i`` is at ``start + i - 1``.
    modes : int
        Number of sine modes.
    length : float
        Span ``L`` (m).
    """

    name: str
    start: int
    modes: int
    length: float


@dataclass(frozen=True)
class Element:
    """A linear spring-damper: elongation map ``a``, stiffness, damping, body attachments.

    Attributes
    ----------
    a : list of (int, float)
        ``(dof, coefficient)`` pairs: the elongation is ``sum(coef * q[dof])``.
    k : float
        Stiffness (N/m, or the generalized stiffness of a modal DOF).
    c : float
        Damping (N s/m, or generalized).
    ends : tuple
        The element's attachments to rigid bodies, ``(BodyHandle, point, axis, sign)``
        each (see :meth:`Assembler.add_element`); empty for a modal or layer element.
    """

    a: list  # (dof, coefficient)
    k: float
    c: float
    ends: tuple  # (BodyHandle, point, axis, sign)

    def elongation(self, q: Sequence[float]) -> float:
        """Elongation of the element at displacements ``q``.

        Parameters
        ----------
        q : sequence of float
            Displacements of every DOF.

        Returns
        -------
        float
            ``sum(coef * q[dof] for dof, coef in a)``.
        """
        return sum(coef * q[dof] for dof, coef in self.a)


def rotation_hessian(p: Sequence[float], e: Sequence[float]) -> np.ndarray:
    """Second derivative of ``e . u2`` in the rotations, ``u2 = theta x (theta x p) / 2``.

    ``u2`` is the second-order displacement of a body point ``p`` (from the
    centre of gravity) under the small rotation ``theta = (roll, pitch, yaw)``:
    ``e . u2 = ((theta . p)(theta . e) - (theta . theta)(p . e)) / 2``, whose
    Hessian is ``(p e^T + e p^T) / 2 - (p . e) I``.

    Parameters
    ----------
    p : sequence of float
        The point ``(px, py, pz)`` (m) from the centre of gravity.
    e : sequence of float
        The direction ``(ex, ey, ez)``, e.g. a unit vector of an axis.

    Returns
    -------
    numpy.ndarray
        Symmetric 3 x 3, over ``(roll, pitch, yaw)``.
    """
    p, e = np.asarray(p, dtype=float), np.asarray(e, dtype=float)
    return 0.5 * (np.outer(p, e) + np.outer(e, p)) - (p @ e) * np.eye(3)


def point_force_entries(
    body: BodyHandle, p: Sequence[float], axis: str, scale: float
) -> list[tuple[int, int, float]]:
    """Entries ``(row, column, value)`` of ``scale * rotation_hessian(p, e_axis)`` on ``body``.

    They sit on the body's rotation DOFs; a rotation the body does not have is
    left out.

    Parameters
    ----------
    body : BodyHandle
        The body the point belongs to.
    p : sequence of float
        The point (m) from the body's centre of gravity.
    axis : str
        ``"x"``, ``"y"`` or ``"z"``: the direction of the force.
    scale : float
        The force (N) times the sign of its end (see :func:`add_point_force_stiffness`).

    Returns
    -------
    list of (int, int, float)
        Global row, global column and value, up to nine entries.
    """
    e = np.zeros(3)
    e[AXES[axis]] = 1.0
    H = scale * rotation_hessian(p, e)
    idx = [body.dofs.get(r) for r in ROTATIONS]
    return [
        (di, dj, H[i, j])
        for i, di in enumerate(idx)
        for j, dj in enumerate(idx)
        if di is not None and dj is not None
    ]


def add_point_force_stiffness(
    K: np.ndarray, body: BodyHandle, p: Sequence[float], axis: str, scale: float
) -> None:
    """Add ``scale * rotation_hessian(p, e_axis)`` on ``body``'s rotation DOFs into ``K``.

    For an element end, ``scale`` is its tension times the sign of the end; for a
    wheel pressed on a rail with compression ``P0`` (the rail's displacement minus
    the wheel's is the element's elongation, tension ``-P0``), it is ``P0``.

    Parameters
    ----------
    K : numpy.ndarray
        Dense stiffness matrix, changed in place.
    body : BodyHandle
        The body the point belongs to.
    p : sequence of float
        The point (m) from the body's centre of gravity.
    axis : str
        ``"x"``, ``"y"`` or ``"z"``: the direction of the force.
    scale : float
        As above (N).
    """
    for di, dj, value in point_force_entries(body, p, axis, scale):
        K[di, dj] += value


def summed(
    rows: Sequence[int], cols: Sequence[int], values: Sequence[float], n: int
) -> sparse.csr_matrix:
    """An ``n x n`` CSR matrix from entries, duplicates summed in the order given.

    The sum runs in the order of the entries, as ``K[i, j] += value`` would run
    on a dense matrix, so the two give the same numbers bit for bit. Entries
    that sum to exactly zero are dropped.

    Parameters
    ----------
    rows, cols : sequence of int
        Row and column of each entry.
    values : sequence of float
        The entries.
    n : int
        Size of the matrix.

    Returns
    -------
    scipy.sparse.csr_matrix
        With sorted indices and no explicit zeros.
    """
    rows = np.asarray(rows, dtype=np.int64)
    cols = np.asarray(cols, dtype=np.int64)
    keys, where = np.unique(rows * n + cols, return_inverse=True)
    data = np.zeros(keys.size)
    np.add.at(data, where, np.asarray(values, dtype=float))
    keep = data != 0.0
    keys, data = keys[keep], data[keep]
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(keys // n, minlength=n), out=indptr[1:])
    return sparse.csr_matrix((data, keys % n, indptr), shape=(n, n))


def outer_entries(
    items: Sequence[tuple[list[tuple[int, float]], float]],
) -> tuple[list[int], list[int], list[float]]:
    """Entries of ``sum value a a^T`` over ``(a, value)`` items, in the order of the items.

    Parameters
    ----------
    items : sequence of (list of (int, float), float)
        A sparse vector ``a`` as ``(dof, coefficient)`` pairs and its weight (a stiffness
        or a damping).

    Returns
    -------
    rows, cols, values : list
        The entries, for :func:`summed` (duplicates are not summed here).
    """
    rows, cols, values = [], [], []
    for a, value in items:
        for di, ci in a:
            for dj, cj in a:
                rows.append(di)
                cols.append(dj)
                values.append(value * (ci * cj))
    return rows, cols, values


class Assembler:
    """Builder: add DOFs, bodies, beams and elements, then ask for matrices.

    Attributes
    ----------
    names : list of str
        Name of every DOF, in the order of the global vector.
    mass : list of float
        Generalized mass of every DOF (kg, kg m^2 or modal mass).
    gravity : list of float
        Generalized gravity load of every DOF (N, z downward); 0 but for bounce DOFs.
    """

    def __init__(self) -> None:
        self.names = []
        self.mass = []
        self.gravity = []  # generalized gravity load per DOF (N), z downward
        self._k = []  # (a, k)
        self._c = []  # (a, c)
        self._elements = []  # every element, with its attachments to rigid bodies

    # ------------------------------------------------------------------ DOFs
    def add_dof(self, name: str, mass: float, weight: float = 0.0) -> int:
        """Add one DOF with its (generalized) mass.

        Parameters
        ----------
        name : str
            The DOF's name (``car0.bounce``, ``bridge.right.q1``...).
        mass : float
            Its generalized mass, > 0.
        weight : float
            Its generalized gravity load (N, z downward).

        Returns
        -------
        int
            The DOF's global index.

        Raises
        ------
        ValueError
            When ``mass`` is not positive.
        """
        if not mass > 0:
            raise ValueError(f"DOF {name} needs a positive mass, got {mass}")
        self.names.append(name)
        self.mass.append(float(mass))
        self.gravity.append(float(weight))
        return len(self.names) - 1

    def add_body(self, name: str, body: Body, dofs: Sequence[str], g: float = 0.0) -> BodyHandle:
        """Add a rigid body with the listed DOFs (names from ``RIGID_DOFS``).

        Parameters
        ----------
        name : str
            The body's name; its DOFs are called ``name.dof``.
        body : Body
            Mass and inertias (the inertia of each DOF: ``mass`` for bounce and sway,
            ``Ix``, ``Iy``, ``Iz`` for roll, pitch and yaw).
        dofs : sequence of str
            The body's DOFs, e.g. :data:`RIGID_DOFS` or :data:`WHEELSET_DOFS`.
        g : float
            Gravity (m/s^2): the bounce DOF carries the weight ``mass * g``.

        Returns
        -------
        BodyHandle
        """
        index = {}
        for dof in dofs:
            inertia = getattr(body, _INERTIA[dof])
            weight = body.mass * g if dof == "bounce" else 0.0
            index[dof] = self.add_dof(f"{name}.{dof}", inertia, weight)
        return BodyHandle(name, index)

    def add_beam(
        self,
        name: str,
        EI: float,
        mu: float,
        length: float,
        modes: int,
        damping: float | np.ndarray = 0.0,
    ) -> BeamHandle:
        """Add a simply supported Euler-Bernoulli beam in ``modes`` sine modes.

        Modal mass ``mu L / 2``, modal stiffness ``EI (i pi / L)^4 L / 2`` and
        modal damping ``2 zeta_i omega_i`` times the modal mass, with ``damping``
        the ratio ``zeta_i`` of every mode (a number) or of each mode (an array,
        see :func:`ttbis_core.damping.modal_ratios`).

        Parameters
        ----------
        name : str
            The beam's name; its DOFs are called ``name.q1``, ``name.q2``...
        EI : float
            Flexural rigidity (N m^2); 0 for a distributed mass without bending
            stiffness (sleepers, ballast), which gets no modal element.
        mu : float
            Mass per unit length (kg/m).
        length : float
            Span ``L`` (m).
        modes : int
            Number of sine modes.
        damping : float or array_like
            Damping ratio of every mode, or one per mode.

        Returns
        -------
        BeamHandle
        """
        start = len(self.names)
        zeta = np.broadcast_to(np.asarray(damping, dtype=float), (modes,))
        for i in range(1, modes + 1):
            m_i = mu * length / 2.0
            k_i = EI * (i * np.pi / length) ** 4 * length / 2.0
            dof = self.add_dof(f"{name}.q{i}", m_i)
            if k_i > 0:
                self.add_element([(dof, 1.0)], k_i, 2.0 * zeta[i - 1] * np.sqrt(k_i * m_i))
        return BeamHandle(name, start, modes, length)

    # ------------------------------------------------------------------ elements
    def add_element(
        self, a: list[tuple[int, float]], k: float, c: float = 0.0, ends: Sequence[tuple] = ()
    ) -> int:
        """Add a spring-damper whose elongation is ``sum(coef * q[dof] for dof, coef in a)``.

        Parameters
        ----------
        a : list of (int, float)
            The elongation map, ``(dof, coefficient)`` pairs.
        k : float
            Stiffness.
        c : float
            Damping.
        ends : sequence of tuple
            The element's attachments to rigid bodies as ``(body, point, axis, sign)``:
            the elongation grows by ``sign`` times the point's displacement along the
            unit vector of ``axis``. They are what the geometric stiffness of the
            element's static force needs (:meth:`geometric_stiffness`).

        Returns
        -------
        int
            The element's index (in :attr:`elements`).
        """
        self._elements.append(Element(a, float(k), float(c), tuple(ends)))
        if k:
            self._k.append((a, float(k)))
        if c:
            self._c.append((a, float(c)))
        return len(self._elements) - 1

    def add_spring(
        self,
        body_a: BodyHandle,
        p_a: Sequence[float],
        body_b: BodyHandle,
        p_b: Sequence[float],
        axis: str,
        k: float,
        c: float = 0.0,
    ) -> int:
        """A spring-damper along ``axis`` from point ``p_a`` of body A to ``p_b`` of body B.

        Its elongation is the displacement of B's point minus A's along ``axis``.

        Parameters
        ----------
        body_a, body_b : BodyHandle
            The two bodies.
        p_a, p_b : sequence of float
            The attachment points (m), each from its body's centre of gravity.
        axis : str
            ``"x"``, ``"y"`` or ``"z"``.
        k : float
            Stiffness (N/m).
        c : float
            Damping (N s/m).

        Returns
        -------
        int
            The element's index.
        """
        i = AXES[axis]
        rows_a, rows_b = body_a.point(p_a), body_b.point(p_b)
        a = [(dof, -coef) for dof, coef in rows_a[i]] + list(rows_b[i])
        ends = ((body_a, tuple(p_a), axis, -1.0), (body_b, tuple(p_b), axis, 1.0))
        return self.add_element(a, k, c, ends)

    def add_ground_spring(
        self, body: BodyHandle, p: Sequence[float], axis: str, k: float, c: float = 0.0
    ) -> int:
        """A spring-damper along ``axis`` from a body point to fixed ground beyond it.

        The ground lies on the +``axis`` side of the point (below it, for ``z``), so
        the elongation is minus the point's displacement along ``axis``.

        Parameters
        ----------
        body : BodyHandle
            The body.
        p : sequence of float
            The attachment point (m) from the body's centre of gravity.
        axis : str
            ``"x"``, ``"y"`` or ``"z"``.
        k : float
            Stiffness (N/m).
        c : float
            Damping (N s/m).

        Returns
        -------
        int
            The element's index.
        """
        a = [(dof, -coef) for dof, coef in body.point(p)[AXES[axis]]]
        return self.add_element(a, k, c, ((body, tuple(p), axis, -1.0),))

    def add_layer(self, upper: BeamHandle, lower: BeamHandle, k: float, c: float) -> None:
        """A continuous spring-damper layer (per unit length) between two beams.

        Both beams share the sine modes, so the layer couples mode ``i`` of one
        only to mode ``i`` of the other: ``integral k (w_u - w_l)^2 dx / 2``. One
        element per mode, of stiffness ``k L / 2`` and damping ``c L / 2``.

        Parameters
        ----------
        upper, lower : BeamHandle
            The two beams, of the same length and number of modes.
        k : float
            Stiffness per unit length (N/m^2).
        c : float
            Damping per unit length (N s/m^2).
        """
        half = upper.length / 2.0
        for i in range(upper.modes):
            a = [(upper.start + i, 1.0), (lower.start + i, -1.0)]
            self.add_element(a, k * half, c * half)

    # ------------------------------------------------------------------ matrices
    @property
    def size(self) -> int:
        """Number of DOFs added so far."""
        return len(self.names)

    def _matrix(self, items, sparse_format):
        matrix = summed(*outer_entries(items), self.size)
        return matrix if sparse_format else matrix.toarray()

    def stiffness(self, sparse: bool = False) -> np.ndarray | sparse.csr_matrix:
        """Assembled constant stiffness matrix (symmetric), dense or as CSR with ``sparse``.

        Parameters
        ----------
        sparse : bool
            Return a CSR matrix instead of a dense array.

        Returns
        -------
        numpy.ndarray or scipy.sparse.csr_matrix
            ``sum k a a^T`` over the elements, :attr:`size` x :attr:`size`.
        """
        return self._matrix(self._k, sparse)

    def damping(self, sparse: bool = False) -> np.ndarray | sparse.csr_matrix:
        """Assembled constant damping matrix (symmetric), dense or as CSR with ``sparse``.

        Parameters
        ----------
        sparse : bool
            Return a CSR matrix instead of a dense array.

        Returns
        -------
        numpy.ndarray or scipy.sparse.csr_matrix
            ``sum c a a^T`` over the elements, :attr:`size` x :attr:`size`.
        """
        return self._matrix(self._c, sparse)

    def geometric_entries(
        self, tension: Callable[[Element], float]
    ) -> tuple[list[int], list[int], list[float]]:
        """Entries ``(rows, cols, values)`` of :meth:`geometric_stiffness`, in element order.

        Parameters
        ----------
        tension : callable
            ``tension(element)``: the element's static tension (N; negative in
            compression).

        Returns
        -------
        rows, cols, values : list
            The entries, for :func:`summed`.
        """
        rows, cols, values = [], [], []
        for element in self._elements:
            N = tension(element)
            if N != 0.0:
                for body, p, axis, sign in element.ends:
                    for i, j, value in point_force_entries(body, p, axis, N * sign):
                        rows.append(i)
                        cols.append(j)
                        values.append(value)
        return rows, cols, values

    def geometric_stiffness(
        self, tension: Callable[[Element], float], sparse: bool = False
    ) -> np.ndarray | sparse.csr_matrix:
        """Geometric stiffness of the elements' static forces, dense or as CSR with ``sparse``.

        An element carrying a static tension ``N`` (``tension(element)``, N; negative
        in compression) whose end is a point ``p`` of a rigid body stores
        ``N sign e . u2(p)`` of second-order potential when the body rotates,
        ``u2`` the second-order displacement of the point (see
        :func:`rotation_hessian`): the force, fixed in direction, does work on
        the second-order motion of its point. Gravity acts at the centres of
        gravity, whose displacements are DOFs, so it adds nothing here. A body
        whose centre of gravity is a height ``h`` above vertical springs that
        carry its weight ``W`` thus loses ``W h`` of roll and pitch stiffness.

        Parameters
        ----------
        tension : callable
            ``tension(element)``: the element's static tension (N).
        sparse : bool
            Return a CSR matrix instead of a dense array.

        Returns
        -------
        numpy.ndarray or scipy.sparse.csr_matrix
            Symmetric, :attr:`size` x :attr:`size`, non-zero on rotation DOFs only.
        """
        matrix = summed(*self.geometric_entries(tension), self.size)
        return matrix if sparse else matrix.toarray()

    @property
    def elements(self) -> tuple[Element, ...]:
        """Every element added, in order."""
        return tuple(self._elements)
