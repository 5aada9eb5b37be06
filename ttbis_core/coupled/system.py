"""The coupled vehicle and discrete line of one scenario: matrices, contacts, statics, outputs.

The line (rails on discrete pads, sleepers, ballast, subgrade, girders) comes from
:func:`ttbis_core.line.build_line`; the vehicle (its DOFs, matrices, wheel contacts, static
wheel loads, linearised Hertz stiffness and geometric stiffness) from the paper model's own
assembly on rigid track (:func:`ttbis_core.model.assemble`), so a car is the same car on either
track. Vehicle DOFs are measured from the vehicle's static equilibrium on rigid track (as in
the paper's model), line DOFs from the unloaded line. At ``t = 0`` the train stands on the
approach in the static equilibrium of the whole coupled system under gravity. A load train
(:mod:`ttbis_core.parts.load_train`) comes the same way: as moving forces its axles are
contacts with no vehicle DOFs and no stiffness (half the axle load on each rail, in the load
vector only); as the interaction model each axle is an unsprung and a sprung mass, whose
contact springs ride the rails like the train's wheels.

The rails are laterally rigid: a 3-D car's wheelsets are held laterally by the lateral
wheel-rail springs of ``contact.lateral = "spring"`` (in the vehicle's ``K``), each
anchored at its rail's lateral profile ``r_y(x_c)`` when the irregularity has one (a
standard spectrum, a measured profile): a load ``g_c r_y(x_c)`` on the vehicle DOFs per
wheel, the paper model's ``g`` (:class:`ttbis_core.layouts.Contacts`). The vertical
profiles act on the flexible rails.

**The creep contact.** With ``contact.lateral = "creep"`` the wheelsets are held laterally
by Kalker's linear creep forces and the gravitational stiffness of their coned wheels
(:mod:`ttbis_core.creep`) instead of the springs. On laterally rigid rails these act
between each wheelset and a fixed rail, so they are constant terms of the vehicle's own
``K`` and ``C``, as the vehicle system on rigid track assembles them (from its static wheel
loads, per speed), and their rails' lateral profiles are loads ``g_c r_y`` as the springs'
are (the gravitational force and the rolling-radius difference follow ``u - r_y``). Their
yaw coupling makes ``K`` and ``C`` non-symmetric: the static solution at ``t = 0`` is the
sparse LU's as before, now of the non-symmetric coupled stiffness, which the creep and
gravitational stiffness make regular (the paper model's lateral springs for its statics
only are not needed: the coupled static state with the creep matrices is well posed, and it
is the state the run starts from, so nothing jumps); the step factors the vehicle by LU
(:class:`~ttbis_core.coupled.stepper.Operators`).

**Lateral channels.** The wheels' lateral forces (``<contact>.lateral``, the paper model's
channels, the same rows) are reported on every run, as the paper model does: even on smooth
rails the two girders' different EI roll the car and load the lateral springs. The vertical
contact forces alone are ``filter(regex=ttbis_core.model.WHEEL_LOADS)``.
"""

from __future__ import annotations

import time
from dataclasses import replace
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph
from scipy.sparse import linalg as splinalg

from .. import irregularity as irr_mod
from ..cache import nbytes
from ..errors import ParameterError
from ..layouts import Probes, Profile
from ..model import Channel, acceleration_of, assemble, hertz_arrays, uses_hertz
from ..params import START_MARGIN, VEHICLE_BETA
from ..registry import model_part
from ..vehicles import SIDES, train_length
from . import band
from .bubble import flexibilities
from .stepper import (
    Extras,
    Mesh,
    Operators,
    Wheels,
    _nonzero_reach,
    beyond,
    newmark_coefficients,
    product_layout,
)

if TYPE_CHECKING:
    from ..params import Scenario

#: line points whose acceleration is reported: the girders'. The rail's and the sleepers'
#: accelerations under passing wheels hold the line's highest, mesh-made frequencies, which
#: average-acceleration Newmark neither damps nor resolves (measured on the case discrete:
#: rail.right.mid.acc off by 15 % of its peak at dt = 2e-4 s and still 9 % at 1e-4 s against
#: 5e-5 s), so they are not reported.
ACCELERATIONS = ("bridge",)
#: entries of the line's inverse below this fraction of the diagonal are dropped (window).
#: Measured: a column decays about 30 times per 8 DOFs down to about 1e-14, then slowly (the
#: rounding of its solve): 1e-14 took 104 DOFs (case discrete), 1e-12 66, 1e-10 58; every
#: channel above 1e-6 of its unit's largest peak moved by at most 1.6e-7 of its peak at
#: 1e-10 and 1.0e-7 at 1e-12 (case discrete 1.6 s, viaduct 1.5 s), the level of rounding
WINDOW_TOLERANCE = 1e-10
#: a vehicle matrix whose entries differ from its transpose's by more than this fraction of
#: its largest entry is factored by LU (the creep forces make it so; an assembled spring-
#: damper matrix is symmetric to rounding)
SYMMETRY_TOLERANCE = 1e-12
#: a real part of the vehicle's eigenvalues below this fraction of their largest modulus is
#: rounding (a rigid-body mode), as in the paper model's check
GROWTH_TOLERANCE = 1e-9
#: the wheels are moved this fraction of the shortest rail element each way for the static
#: solution's velocity at t = 0 (central differences of the stiffness and the load, whose
#: entries are polynomials of the positions: no solve cancels). A wheel on a node, where
#: the shapes change element, makes the error first order: measured, the velocities within
#: 4e-7 and the accelerations within 2e-6 of their largest of those at 1e-7 and 1e-8
START_SHIFT = 1e-6
#: points (in xi) at which the rails' shape functions are sampled, and a check point
_XI = np.array([0.0625, 0.375, 0.625, 0.9375])
_XI_CHECK = 0.5


def rigid_variant(scenario: Scenario) -> Scenario:
    """The scenario on the paper's track: its vehicle system gives the vehicle's matrices.

    Parameters
    ----------
    scenario : Scenario
        A scenario on the discrete track.

    Returns
    -------
    Scenario
        The same vehicle and contact on the paper's track, one span, smooth rails.
    """
    return replace(
        scenario,
        case="",
        track=replace(scenario.track, model="paper"),
        bridge=replace(scenario.bridge, spans=1, continuous=False),
        irregularity=None,
        method="rk4",
    )


def start_position(scenario: Scenario, x_line_start: float) -> float:
    """Where the first axle stands at ``t = 0`` (m from the bridge entrance).

    The last axle :data:`START_MARGIN` past the start of the line; on an approach too short
    for that, the first axle at the bridge entrance, as in the paper's model (the axles
    behind the line then stand on rigid ground).

    Parameters
    ----------
    scenario : Scenario
        Its vehicle.
    x_line_start : float
        Start of the line (m, negative).

    Returns
    -------
    float
        The first axle's position (m, at most 0).
    """
    x = x_line_start + START_MARGIN + train_length(scenario.vehicle)
    return x if x <= 0.0 else 0.0


def _polynomials(line, side, x):
    """``(dofs, coef)`` of every rail element of a side: its shape functions as cubics in xi."""
    left, h = x[:-1], np.diff(x)
    values = []
    for xi in _XI:
        dofs, N, _ = line.rail_shape(side, left + xi * h)
        values.append(np.asarray(N, dtype=float))
    values = np.stack(values, axis=1)  # (elements, points, 4)
    vander = np.vander(_XI, 4, increasing=True)
    coef = np.linalg.solve(vander[None], values).transpose(0, 2, 1)  # (elements, 4, powers)
    check_dofs, check, _ = line.rail_shape(side, left + _XI_CHECK * h)
    fitted = coef @ (_XI_CHECK ** np.arange(4))
    if not np.array_equal(check_dofs, dofs) or not np.allclose(
        fitted, check, rtol=1e-9, atol=1e-12
    ):
        raise ValueError("the line's rail shape functions are not cubic within an element")
    return np.asarray(dofs, dtype=np.int64), coef


def rail_mesh(line, rank: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rails' elements: node positions, DOFs and shape-function polynomials per side.

    Parameters
    ----------
    line : ttbis_core.line.Line
        The line.
    rank : numpy.ndarray
        New number of every DOF of the line (see :func:`side_order`).

    Returns
    -------
    x : numpy.ndarray
        Node positions (m).
    dofs : numpy.ndarray
        ``(2, elements, 4)``; a held DOF (hinged rail end) as DOF 0 with a zero shape.
    coef : numpy.ndarray
        ``(2, elements, 4, 4)`` (see :class:`~ttbis_core.coupled.stepper.Mesh`).
    """
    x = np.asarray(line.x_nodes, dtype=float)
    tables = [_polynomials(line, side, x) for side, _ in SIDES]
    dofs = rank[np.stack([t[0] for t in tables])]
    coef = np.stack([t[1] for t in tables])
    return x, dofs, coef


def beyond_tables(line) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """The line's continuations stacked for the compiled step (empty: rigid ground beyond).

    Parameters
    ----------
    line : ttbis_core.line.Line
        The line (``line.continuations`` with ``rail_ends = "track"``).

    Returns
    -------
    tuple
        ``(transfer (2, elements, 2, 4), flexibility (2, elements, 7), length (2,),
        per_bay)`` as :class:`~ttbis_core.coupled.stepper.Mesh` takes them, start then end.
    """
    ends = line.continuations
    if ends is None:
        return np.zeros((2, 0, 2, 4)), np.zeros((2, 0, 7)), np.ones(2), 0
    n = min(e.transfer.shape[0] for e in ends)
    transfer = np.stack([e.transfer[:n] for e in ends])
    flexibility = np.stack([e.flexibility[:n] for e in ends])
    return transfer, flexibility, np.array([e.length for e in ends]), int(ends[0].per_bay)


def _smooth_beyond(start, dx, r, dr, ends, ramp):
    """The profiles faded out beyond the line's ends over ``ramp`` (the fade-in's length).

    The track beyond the line is modelled statically (:mod:`ttbis_core.line.continuation`):
    massless and undamped, it would ring under an irregularity; smooth there, it carries
    the wheels that leave the line (or have yet to roll onto it) at their static loads.
    """
    x = start + dx * np.arange(r.shape[1])
    w_start, dw_start = irr_mod.fade(x - (ends[0] - ramp), ramp)
    w_end, dw_end = irr_mod.fade(ends[1] + ramp - x, ramp)
    w, dw = w_start * w_end, dw_start * w_end - w_start * dw_end
    return w * r, w * dr + dw * r


def side_order(line) -> np.ndarray:
    """A numbering of the line's DOFs side by side: ``order[new] = old``.

    The two sides of the line (rail, sleepers, ballast and girder under each rail) are not
    coupled; numbered one after the other, each along x, the line's half-bandwidth is about
    halved (17 to 9 for the case ``discrete``), and so is the work of a banded solve.

    Parameters
    ----------
    line : ttbis_core.line.Line
        The line.

    Returns
    -------
    numpy.ndarray
        The old DOF number of each new one: by connected component of ``K + M + C``, in
        the line's order (along x) within each.
    """
    pattern = (abs(line.K) + abs(line.M) + abs(line.C)).tocsr()
    _, label = csgraph.connected_components(pattern, directed=False)
    first = np.full(label.max() + 1, pattern.shape[0])
    np.minimum.at(first, label, np.arange(label.size))
    return np.lexsort((np.arange(label.size), first[label])).astype(np.int64)


def _rail_index(line, n_line, rank):
    """For every line DOF its number among the rail DOFs (-1 for the others)."""
    rail = np.concatenate([np.asarray(line.rail_dofs[s], dtype=np.int64).ravel() for s, _ in SIDES])
    rail = rank[rail[rail >= 0]]  # held DOFs (hinged rail ends) are negative
    index = np.full(n_line, -1, dtype=np.int64)
    index[rail] = np.arange(rail.size)
    return index


def window_size(factor: np.ndarray, rail: np.ndarray, samples: int = 9) -> int:
    """DOFs (in the line's numbering) beyond which a rail DOF's column of ``S0^-1`` is negligible.

    The columns of ``S0^-1`` at ``samples`` rail DOFs spread along the line (the first and
    the last among them) are solved; the window is the largest distance in DOF numbers at
    which an entry still exceeds :data:`WINDOW_TOLERANCE` of the column's diagonal, plus one.
    The line is numbered along x, so the window is a stretch of line around the DOF.

    Parameters
    ----------
    factor : numpy.ndarray
        Banded factor of the line's ``S0``.
    rail : numpy.ndarray
        The rail DOFs.
    samples : int
        Columns sampled.

    Returns
    -------
    int
        The window, at most the number of line DOFs.
    """
    n = factor.shape[0]
    widest = 1
    col = np.empty(n)
    rail = np.sort(rail)
    for q in rail[np.unique(np.linspace(0, rail.size - 1, samples).astype(int))]:
        col[:] = 0.0
        col[q] = 1.0
        band.solve(factor, col)
        big = np.flatnonzero(np.abs(col) > WINDOW_TOLERANCE * abs(col[q]))
        widest = max(widest, int(np.max(np.abs(big - q))) + 1)
    return min(widest, n)


class _VehicleFactor:
    """The vehicle's Newmark matrix factored: banded Cholesky, or banded LU when not symmetric.

    ``symmetric`` False (the creep forces) or a matrix that is not symmetric to rounding
    takes the LU with partial pivoting (:func:`ttbis_core.coupled.band.lu_band_factor`).
    """

    def __init__(self, S, symmetric):
        what = "vehicle's Newmark matrix"
        skew = abs(S - S.T)
        asymmetry = skew.max() / abs(S).max() if skew.nnz else 0.0  # (none: no vehicle DOFs)
        self.symmetric = bool(symmetric) and asymmetry <= SYMMETRY_TOLERANCE
        if self.symmetric:
            self.factor = band.factor(band.lower_band(S), what)
            self.pivots, self.lower = np.zeros(0, dtype=np.int64), 0
        else:
            full, self.lower, _ = band.general_band(S)
            self.factor, self.pivots = band.lu_band_factor(full, self.lower, what)

    def solve(self, x):
        """Solve ``S y = x`` in place."""
        if self.symmetric:
            band.solve(self.factor, x)
        else:
            band.lu_band_solve(self.factor, self.pivots, self.lower, x)


def _compressed_columns(A: sparse.spmatrix) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(ptr, row, value)`` of the columns of ``A`` (int64, int64, float)."""
    A = sparse.csc_matrix(A)
    A.sort_indices()
    return A.indptr.astype(np.int64), A.indices.astype(np.int64), A.data.astype(float)


class CoupledSystem:
    """The train and the discrete line of one scenario, assembled for the integrator.

    Parameters
    ----------
    scenario : Scenario
        On ``track.model = "discrete"``.
    spec_changes : dict, optional
        Fields of the line's specification set otherwise (``{"rail_ends": "hinged"}``),
        for studies of the model's limits.
    x_start : float, optional
        The first axle's position at ``t = 0`` (default :func:`start_position`).

    Attributes
    ----------
    scenario : Scenario
        The scenario.
    spec : ttbis_core.line.LineSpec
        The line's specification (from the track part, with ``spec_changes``).
    line : ttbis_core.line.Line
        The line.
    mesh_x, mesh_dofs, mesh_coef : numpy.ndarray
        The rails' elements (see :func:`rail_mesh`).
    beyond : tuple
        The track beyond the line's ends for the compiled step (:func:`beyond_tables`).
    profile : ttbis_core.layouts.Profile
        The sampled irregularity, the rails' lateral profiles included.
    lateral_loads : scipy.sparse.csr_matrix
        ``n x contacts``: column ``c`` is the load ``g_c`` a unit lateral displacement of
        wheel ``c``'s rail exerts on the vehicle DOFs (the paper model's ``g``; empty
        columns for a contact without a lateral spring).
    vehicle : ttbis_core.model.System
        The vehicle on rigid track, whose matrices, contacts and statics are used.
    n_line, n : int
        Line DOFs, all DOFs.
    order, rank : numpy.ndarray
        The line's DOFs renumbered side by side (:func:`side_order`): ``order[new] = old``,
        ``rank[old] = new``; every line DOF here is a new number.
    names : list of str
        Vehicle DOF names (their global numbers follow the line's).
    M, C, K : scipy.sparse.csr_matrix
        Mass, damping and constant stiffness (line and vehicle; no contact).
    f0 : numpy.ndarray
        Constant load (the vehicle's weights less its static elastic forces).
    contacts : list of WheelContact
        The wheels, with positions along the line at ``t = 0`` and global ``e``.
    x_start : float
        The first axle's position at ``t = 0`` (m).
    y0 : numpy.ndarray
        The static displacements at ``t = 0``.
    v0, a0 : numpy.ndarray
        The velocities and accelerations at ``t = 0``: the static solution moving with
        the wheels (:meth:`_moving_start`), from which the run starts.
    outputs : tuple of Channel
        Declaration of every output channel, in the order of the frame's columns.
    channels : list of str
        Their names.
    probes : ttbis_core.layouts.Probes
        The linear channels as sparse rows over ``[y, y', y', y'']``; a wheel's lateral
        force (``<contact>.lateral``, as in the paper model) adds ``rail_coef`` times its
        rail's lateral profile.
    extras : Extras
        The rows of the group-maximum channels (the most loaded sleeper).
    setup_times : dict
        Seconds each stage of the set-up took.
    rigid_approaches : bool
        False: the rails run on past the bridge ends (for the contact-loss message).
    """

    rigid_approaches = False

    def __init__(
        self, scenario: Scenario, spec_changes: dict | None = None, x_start: float | None = None
    ) -> None:
        from ..line import build_line

        self.scenario = scenario
        self.setup_times = {}
        tick = time.perf_counter()
        part = model_part(scenario)
        if part is None or part.kind != "discrete":
            raise ParameterError("CoupledSystem needs a scenario with track.model = 'discrete'")
        self.spec = part.line_spec(scenario, **(spec_changes or {}))
        self.line = build_line(self.spec)
        self.vehicle = assemble(rigid_variant(scenario))
        tick = self._lap("line and vehicle", tick)
        self.n_line = self.line.n
        self._matrices()
        x_nodes = np.asarray(self.line.x_nodes, dtype=float)
        self.x_start = start_position(scenario, x_nodes[0]) if x_start is None else x_start
        self._contacts()
        self._lateral_terms()
        self.mesh_x, self.mesh_dofs, self.mesh_coef = rail_mesh(self.line, self.rank)
        self.beyond = beyond_tables(self.line)
        self._beyond_mesh = None
        tick = self._lap("rail shapes", tick)
        self.y0, factor, load = self._statics()
        self.v0, self.a0 = self._moving_start(factor, load)
        tick = self._lap("statics", tick)
        self._probes()
        self._lap("outputs", tick)

    @property
    def nbytes(self) -> int:
        """Estimated memory (bytes) of the system's arrays and matrices, the line's included."""
        line = (self.line.K, self.line.M, self.line.C, self.line.R)
        return sum(nbytes(value) for value in vars(self).values()) + nbytes(line)

    def _lap(self, stage, tick):
        now = time.perf_counter()
        self.setup_times[stage] = now - tick
        return now

    # ------------------------------------------------------------------ assembly
    def _matrices(self):
        """Block-diagonal M, C, K of the line and the vehicle; the constant load."""
        vs, nl = self.vehicle, self.n_line
        ns = vs.n_structure
        self.names = vs.names[ns:]
        line = self.line
        Kv, Cv = vs.K[ns:, ns:], vs.C[ns:, ns:]
        Mv = sparse.diags(vs.mass[ns:])
        self.order = side_order(line)
        self.rank = np.empty_like(self.order)
        self.rank[self.order] = np.arange(self.order.size)
        o = self.order
        self.M = sparse.block_diag([line.M[o][:, o], Mv], format="csr")
        self.C = sparse.block_diag([line.C[o][:, o], Cv], format="csr")
        self.K = sparse.block_diag([line.K[o][:, o], Kv], format="csr")
        self.n = self.M.shape[0]
        self.f0 = np.concatenate([np.zeros(nl), vs.f0[ns:]])

    def _contacts(self):
        """The vehicle's contacts, moved to the start and renumbered to global DOFs."""
        shift = self.n_line - self.vehicle.n_structure
        self.contacts = [
            replace(c, x0=c.x0 + self.x_start, e=[(d + shift, v) for d, v in c.e], extra={})
            for c in self.vehicle.contacts
        ]
        if any(c.c for c in self.contacts):
            raise ParameterError("contact damping is not modelled on the discrete track")

    def _coupled_index(self, k: int) -> int:
        """The index over ``[y, y', y', y'']`` of the vehicle system's state index ``k``.

        The vehicle system's state runs over ``[q, q', q', q'']`` of its ``N`` DOFs, the
        structure's first; a vehicle DOF ``i`` of it is ``n_line + i - n_structure`` here.
        """
        vs = self.vehicle
        block, dof = divmod(int(k), vs.n)
        if dof < vs.n_structure:
            raise ValueError(f"state index {k} of the vehicle system is not a vehicle DOF")
        return block * self.n + self.n_line + dof - vs.n_structure

    def _lateral_terms(self):
        """The wheels' lateral loads and force channels, from the vehicle system's own.

        The vehicle system's contacts are :attr:`contacts` in the same order; its
        ``g`` vectors (:class:`~ttbis_core.layouts.Contacts`) and its ``<contact>.lateral``
        probe rows and rail coefficients (:class:`~ttbis_core.layouts.Probes`) are mapped
        to the coupled numbering.
        """
        vs = self.vehicle
        inputs = vs.kernel_inputs()
        g = inputs.contacts
        rows, cols = [], []
        for c in range(len(self.contacts)):
            for p in range(g.g_ptr[c], g.g_ptr[c + 1]):
                rows.append(self._coupled_index(g.g_dof[p]))
                cols.append(c)
        self.lateral_loads = sparse.csr_matrix(
            (np.asarray(g.g_coef, dtype=float), (rows, cols)), shape=(self.n, len(self.contacts))
        )
        probes, by_name = inputs.probes, {name: j for j, name in enumerate(vs.channels)}
        self._lateral_rows = []
        for c, contact in enumerate(self.contacts):
            j = by_name.get(contact.name + ".lateral")
            if j is None:
                continue
            if probes.rail[j] != c:
                raise ValueError(f"the lateral channel of {contact.name} reads another rail")
            span = slice(probes.ptr[j], probes.ptr[j + 1])
            row = [
                (self._coupled_index(k), float(v))
                for k, v in zip(probes.idx[span], probes.coef[span], strict=True)
            ]
            self._lateral_rows.append((row, c, float(probes.rail_coef[j]), vs.outputs[j]))

    def contact_vectors(self, t: float) -> sparse.csr_matrix:
        """The contacts' vectors ``a_c`` (columns) where the wheels are at ``t``.

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        scipy.sparse.csr_matrix
            ``n x contacts``: ``e_c`` on the vehicle DOFs, minus the rail's shape functions
            at the wheel on the line's (none off the line).
        """
        rows, cols, vals = [], [], []
        x_nodes = self.mesh_x
        for j, c in enumerate(self.contacts):
            for d, v in c.e:
                rows.append(d)
                cols.append(j)
                vals.append(v)
            x = c.x0 + self.scenario.speed * t
            if x_nodes[0] < x < x_nodes[-1]:
                dofs, N, _ = self.line.rail_shape(SIDES[c.side][0], x)
                dofs = self.rank[dofs]
            elif self.beyond[3] > 0:  # on the track beyond the line
                dofs, N = self._beyond(x, c.side)[:2]
            else:
                continue
            rows += list(dofs)
            cols += [j] * len(dofs)
            vals += list(-np.asarray(N, dtype=float))
        return sparse.csr_matrix((vals, (rows, cols)), shape=(self.n, len(self.contacts)))

    def _beyond(self, x: float, side: int) -> tuple[np.ndarray, np.ndarray, float]:
        """A wheel's line DOFs, weights and flexibility beyond the line (:func:`.beyond`)."""
        if self._beyond_mesh is None:  # built once: the compiled call unboxes it each time
            self._beyond_mesh = self._mesh(np.zeros(0, dtype=np.int64), 0)
        dofs, shape = np.zeros(4, dtype=np.int64), np.zeros(4)
        f = beyond(float(x), int(side), self._beyond_mesh, dofs, shape)
        return dofs, shape, f

    def _mesh(self, index: np.ndarray, window: int) -> Mesh:
        """The compiled step's :class:`~ttbis_core.coupled.stepper.Mesh`."""
        kGA = self.line.rail_shear_rigidity
        return Mesh(
            self.mesh_x,
            self.mesh_dofs,
            self.mesh_coef,
            index,
            window,
            float(self.spec.rail_EI),
            0.0 if kGA is None else float(kGA),
            *self.beyond,
        )

    def roughness(self, t: float) -> np.ndarray:
        """The irregularity under every wheel at ``t`` (m).

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        numpy.ndarray
            One value per contact (zeros for smooth rails).
        """
        prof = self.profile
        return self._sampled(t, prof.r, prof.dr) if prof.on else np.zeros(len(self.contacts))

    def lateral_roughness(self, t: float) -> np.ndarray:
        """The lateral profile ``r_y`` of every wheel's rail under it at ``t`` (m, +y).

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        numpy.ndarray
            One value per contact (zeros without lateral profiles).
        """
        prof = self.profile
        if not prof.lateral_on:
            return np.zeros(len(self.contacts))
        return self._sampled(t, prof.lateral, prof.dlateral)

    def _sampled(self, t, r, dr):
        """The profile ``r`` (slope ``dr``) of every wheel's rail under it at ``t``."""
        from ..kernel import _profile

        prof, v = self.profile, self.scenario.speed
        return np.array(
            [_profile(prof.x0, prof.dx, r, dr, c.side, c.x0 + v * t)[0] for c in self.contacts]
        )

    def flexibility(self, t: float) -> np.ndarray:
        """Flexibility of the clamped rail element under every wheel at ``t`` (m/N).

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        numpy.ndarray
            One value per contact (:mod:`ttbis_core.coupled.bubble`); beyond the line the
            continuation's (:func:`~ttbis_core.coupled.stepper.beyond`), 0 on rigid ground.
        """
        x_nodes = self.mesh_x
        kGA = self.line.rail_shear_rigidity
        out = np.zeros(len(self.contacts))
        for j, c in enumerate(self.contacts):
            x = c.x0 + self.scenario.speed * t
            if x_nodes[0] < x < x_nodes[-1]:
                e = min(int(np.searchsorted(x_nodes, x, side="right")) - 1, x_nodes.size - 2)
                length = x_nodes[e + 1] - x_nodes[e]
                out[j] = flexibilities((x - x_nodes[e]) / length, length, self.spec.rail_EI, kGA)
            elif self.beyond[3] > 0:
                out[j] = self._beyond(x, c.side)[2]
        return out

    def contact_laws(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Each wheel's stiffness and static force with its rail element in series at ``t``.

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        k, P0 : numpy.ndarray
            ``k / (1 + k beta)`` (N/m) and ``P0 / (1 + k beta)`` (N) per contact
            (:mod:`ttbis_core.coupled.bubble`).
        """
        k = np.array([c.k for c in self.contacts])
        p0 = np.array([c.preload for c in self.contacts])
        soft = 1.0 + k * self.flexibility(t)
        return k / soft, p0 / soft

    def load(self, t: float) -> np.ndarray:
        """The load vector at ``t``: ``f0 - sum_c (P0_c - k_c r_c) a_c + sum_c g_c r_y,c``.

        ``k_c`` and ``P0_c`` are the laws of :meth:`contact_laws` (the rail element in
        series); ``g_c r_y,c`` is the load of wheel ``c``'s lateral spring anchored at its
        rail's lateral profile (:attr:`lateral_loads`, :meth:`lateral_roughness`).

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        numpy.ndarray
            Length :attr:`n`.
        """
        return self._contact_terms(t)[1]

    def _contact_terms(self, t: float) -> tuple[sparse.csr_matrix, np.ndarray]:
        """The wheels' part of the stiffness, ``sum_c k_c a_c a_c^T``, and the load at ``t``."""
        A = self.contact_vectors(t)
        k, p0 = self.contact_laws(t)
        lateral = self.lateral_loads @ self.lateral_roughness(t)
        load = self.f0 - A @ (p0 - k * self.roughness(t)) + lateral
        return sparse.csr_matrix(A @ sparse.diags(k) @ A.T), load

    def stiffness(self, t: float) -> sparse.csr_matrix:
        """``K + sum_c k_c a_c a_c^T`` with the wheels where they are at ``t``.

        ``k_c`` is the law of :meth:`contact_laws` (the rail element in series).

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        scipy.sparse.csr_matrix
            ``n x n``; symmetric but with the creep forces (:attr:`symmetric`).
        """
        return sparse.csr_matrix(self.K + self._contact_terms(t)[0])

    def _statics(self):
        """The coupled static solution under gravity at ``t = 0``, its factor and load."""
        sc = self.scenario
        has_profile = sc.irregularity is not None and sc.irregularity.enabled
        if has_profile:
            irr = sc.irregularity
            end = max(c.x0 for c in self.contacts) + sc.speed * sc.duration + 1.0
            lateral = irr_mod.has_lateral(irr)
            start, dx, r, dr = irr_mod.sampled(
                irr, min(c.x0 for c in self.contacts) - 1.0, end, lateral=lateral
            )
            if self.beyond[3] > 0:  # the track beyond the line is smooth (its fade-out)
                r, dr = _smooth_beyond(start, dx, r, dr, self.mesh_x[[0, -1]], irr.ramp)
            # copies: the same (writable) array type with or without lateral profiles
            ry, dry = (np.array(r[2:]), np.array(dr[2:])) if lateral else (0 * r, 0 * r)
            on = bool(np.any(ry)) and self.lateral_loads.nnz > 0
            self.profile = Profile(True, start, dx, r[:2], dr[:2], on, ry, dry)
        else:
            empty = np.zeros((2, 2))
            self.profile = Profile(False, 0.0, 1.0, empty, empty, False, empty, empty)
        return self._static_at(0.0)

    def _static_at(self, t):
        """The static solution at ``t``, the stiffness's factor and the load."""
        wheels, load = self._contact_terms(t)
        lu = splinalg.splu(sparse.csc_matrix(self.K + wheels))
        y = lu.solve(load)
        if not np.all(np.isfinite(y)):
            raise ParameterError("the static solution of the train on the line is not finite")
        return y, lu, load

    def _moving_start(self, factor, load) -> tuple[np.ndarray, np.ndarray]:
        """The velocities and accelerations at ``t = 0``: the static solution moving on.

        The train starts at speed, so the static deflection under it travels with the
        wheels (``track.start = "moving"``, the default): every DOF starts with the
        velocity of the static solution as the wheels move on, ``d y_s / dt = K^-1 (f' -
        K' y_s)`` (``K'`` and ``f'`` central differences over :data:`START_SHIFT` of the
        shortest element each way), and the accelerations that then satisfy the equations
        of motion, ``M a = f - K y - C v`` at ``t = 0``. Started at rest instead
        (``"rest"``: zeros), the rail under each wheel has its static deflection but not
        the velocity of that moving shape: a kick at ``t = 0`` that rings the wheels on
        the track at high frequency. ``factor`` and ``load`` are the static solution's.
        """
        if self.scenario.track.start == "rest":
            return np.zeros(self.n), np.zeros(self.n)
        speed = self.scenario.speed
        tau = START_SHIFT * float(np.diff(self.mesh_x).min()) / speed
        # K(t) y(t) = f(t): y' = K^-1 (f' - K' y), the matrix and the load differenced
        # (their entries are polynomials of the wheels' positions: no solve cancels)
        (ahead, f_ahead), (behind, f_behind) = self._contact_terms(tau), self._contact_terms(-tau)
        dK, df = (ahead - behind) / (2.0 * tau), (f_ahead - f_behind) / (2.0 * tau)
        v = factor.solve(df - dK @ self.y0)
        residual = load - self.stiffness(0.0) @ self.y0 - self.C @ v
        a = splinalg.splu(sparse.csc_matrix(self.M)).solve(residual)
        if not (np.all(np.isfinite(v)) and np.all(np.isfinite(a))):
            raise ParameterError("the moving static state at t = 0 is not finite")
        return v, a

    # ------------------------------------------------------------------ outputs
    def _probes(self):
        """Linear probes (vehicle DOFs, accelerations, line points) and the other channels."""
        nl, n = self.n_line, self.n
        vs = self.vehicle
        nv = n - nl
        rows, outputs = [], []
        vehicle_outputs = vs.outputs[: 2 * nv]
        for i in range(nv):
            rows.append([(nl + i, 1.0)])
        for i in range(nv):
            rows.append([(3 * n + nl + i, 1.0)])
        outputs += list(vehicle_outputs)
        for name, channel in self._line_probes():
            dofs, weights = self.line.probe(name)
            dofs = self.rank[dofs]
            row = [(int(d), float(w)) for d, w in zip(dofs, weights, strict=True) if w != 0.0]
            rows.append(row)
            outputs.append(channel)
            if name.split(".")[0] in ACCELERATIONS:
                rows.append([(3 * n + d, w) for d, w in row])
                outputs.append(acceleration_of(channel))
        rail = [-1] * len(rows)
        rail_coef = [0.0] * len(rows)
        for row, c, k_rail, channel in self._lateral_rows:  # the wheels' lateral forces
            rows.append(row)
            rail.append(c)
            rail_coef.append(k_rail)
            outputs.append(channel)
        by_name = {o.name: o for o in vs.outputs}
        contact = [by_name[c.name] for c in self.contacts]
        outputs += list(contact)
        outputs += [
            Channel(
                c.name.replace("contact", "rail", 1),
                "m",
                "rail deflection under " + ch.label.removeprefix("contact force, "),
                "displacement",
            )
            for c, ch in zip(self.contacts, contact, strict=True)
        ]
        groups, group_outputs = self._group_rows()
        outputs += group_outputs
        outputs.append(
            Channel("position", "m", "first axle past the bridge entrance", "displacement")
        )
        ptr = np.cumsum([0] + [len(r) for r in rows]).astype(np.int64)
        idx = np.array([k for r in rows for k, _ in r], dtype=np.int64)
        coef = np.array([v for r in rows for _, v in r], dtype=float)
        rails = (np.array(rail, dtype=np.int64), np.array(rail_coef, dtype=float))
        self.probes = Probes(ptr, idx, coef, *rails)
        self.extras = groups
        self.outputs = tuple(outputs)
        self.channels = [c.name for c in self.outputs]

    def _line_probes(self):
        """``(probe name, channel)`` of the line points reported at mid-span."""
        spans = self.scenario.bridge.spans
        out = []
        for side, _ in SIDES:
            out.append(
                (
                    f"rail.{side}.mid",
                    Channel(f"rail.{side}.mid", "m", f"{side} rail midpoint", "displacement"),
                )
            )
            out.append(
                (
                    f"sleeper.{side}.mid",
                    Channel(f"sleeper.{side}.mid", "m", f"{side} sleeper midpoint", "displacement"),
                )
            )
            out.append(
                (
                    f"bridge.{side}.mid",
                    Channel(f"bridge.{side}.mid", "m", f"{side} bridge midpoint", "displacement"),
                )
            )
            for j in range(1, spans + 1):
                for part, what in (("rail", "rail"), ("sleeper", "sleeper"), ("bridge", "girder")):
                    name = f"{part}.{side}.span{j}.mid"
                    label = f"{side} {what} midpoint, span {j}"
                    out.append((name, Channel(name, "m", label, "displacement")))
        return out

    def _group_rows(self):
        """The ballast force of every sleeper per side: the channel is the largest."""
        rows, group_ptr, outputs = [], [0], []
        for side, _ in SIDES:
            for i in range(len(self.line.sleeper_x)):
                dofs, weights = self.line.layer_force("ballast", side, i)
                dofs = self.rank[dofs]
                rows.append(
                    list(
                        zip(
                            np.asarray(dofs, dtype=np.int64),
                            np.asarray(weights, dtype=float),
                            strict=True,
                        )
                    )
                )
            group_ptr.append(len(rows))
            outputs.append(
                Channel(
                    f"ballast.{side}.max",
                    "N",
                    f"{side} sleeper-ballast force, most loaded sleeper",
                    "force",
                )
            )
        ptr = np.cumsum([0] + [len(r) for r in rows]).astype(np.uint64)
        idx = np.array([k for r in rows for k, _ in r], dtype=np.uint64)
        coef = np.array([v for r in rows for _, v in r], dtype=float)
        return Extras(np.array(group_ptr, dtype=np.uint64), ptr, idx, coef), outputs

    # ------------------------------------------------------------------ integrator inputs
    def line_factor(self, dt: float, S=None) -> np.ndarray:
        """Banded Cholesky factor of the line's Newmark matrix ``K + 2/dt C + 4/dt^2 M``.

        Parameters
        ----------
        dt : float
            Time step (s).
        S : scipy.sparse matrix, optional
            The whole system's Newmark matrix at ``dt``, when already formed.

        Returns
        -------
        numpy.ndarray
            The factor's lower band (:func:`ttbis_core.coupled.band.factor`).
        """
        if S is None:
            S = sparse.csr_matrix(self.K + (2.0 / dt) * self.C + (4.0 / dt**2) * self.M)
        nl = self.n_line
        return band.factor(band.lower_band(S[:nl, :nl]), "line's Newmark matrix")

    def operators(self, dt: float) -> tuple[Operators, Mesh, Wheels]:
        """The constant operators of a Newmark step of ``dt``, the mesh and the wheels.

        Parameters
        ----------
        dt : float
            Time step (s).

        Returns
        -------
        tuple
            ``(Operators, Mesh, Wheels)`` for :func:`ttbis_core.coupled.stepper.run`.
        """
        nl = self.n_line
        S = sparse.csr_matrix(self.K + (2.0 / dt) * self.C + (4.0 / dt**2) * self.M)
        line_factor = self.line_factor(dt, S)
        beta = VEHICLE_BETA[self.scenario.track.vehicle_scheme]
        coef = newmark_coefficients(float(dt), beta)
        car = slice(nl, self.n)
        S_vehicle = self.K[car, car] + coef[3] * self.C[car, car] + coef[0] * self.M[car, car]
        vehicle = _VehicleFactor(sparse.csr_matrix(S_vehicle), self.symmetric)
        E = np.zeros((self.n - nl, len(self.contacts)))
        for j, c in enumerate(self.contacts):
            for d, v in c.e:
                E[d - nl, j] += v
        inverse = np.eye(self.n - nl)  # the vehicle's S0^-1, by which the step solves
        for j in range(inverse.shape[1]):
            col = np.ascontiguousarray(inverse[:, j])
            vehicle.solve(col)
            inverse[:, j] = col
        Z = inverse @ E
        index = _rail_index(self.line, nl, self.rank)
        window = window_size(line_factor, np.flatnonzero(index >= 0))
        pattern = sparse.csr_matrix(abs(self.M) + abs(self.C))
        pattern.sort_indices()
        rows = np.repeat(np.arange(self.n), np.diff(pattern.indptr))
        m_data = np.asarray(self.M[rows, pattern.indices]).ravel()
        c_data = np.asarray(self.C[rows, pattern.indices]).ravel()
        indices, indptr = pattern.indices.astype(np.int64), pattern.indptr.astype(np.int64)
        split = band.split_point(line_factor)
        scaled = band.scaled_factor(line_factor)
        line = slice(0, nl)
        envelope = abs(self.K[line, line]) + abs(self.C[line, line]) + abs(self.M[line, line])
        reach = band.envelope_reach(envelope)  # the free line's factor fits it too
        packed, regions = band.regions(scaled, split, reach)
        ops = Operators(
            line_factor,
            vehicle.factor,
            nl,
            m_data,
            c_data,
            indices,
            indptr,
            np.ascontiguousarray(Z),
            np.ascontiguousarray(E.T @ Z),
            self.f0,
            float(dt),
            float(self.scenario.speed),
            1.0 / line_factor[:, 0],
            split,
            product_layout(m_data, c_data, indices, indptr, nl, split),
            scaled,
            band.region_solver(line_factor.shape[1] - 1, tuple(regions[:, 2])),
            packed,
            regions,
            vehicle.symmetric,
            vehicle.pivots,
            vehicle.lower,
            np.ascontiguousarray(inverse),
            _nonzero_reach(inverse),
            beta,
        )
        mesh = self._mesh(index, window)
        cs = self.contacts
        e_ptr = np.cumsum([0] + [len(c.e) for c in cs]).astype(np.int64)
        wheels = Wheels(
            np.array([c.x0 for c in cs]),
            np.array([c.side for c in cs], dtype=np.int64),
            np.array([c.side if self.profile.on else -1 for c in cs], dtype=np.int64),
            np.array([c.k for c in cs]),
            np.array([c.preload for c in cs]),
            e_ptr,
            np.array([d for c in cs for d, _ in c.e], dtype=np.int64),
            np.array([v for c in cs for _, v in c.e], dtype=float),
            *hertz_arrays(self.scenario, self.contacts),
            np.array([c.side if self.profile.lateral_on else -1 for c in cs], dtype=np.int64),
            *_compressed_columns(self.lateral_loads),
        )
        return ops, mesh, wheels

    @property
    def symmetric(self) -> bool:
        """True when the vehicle's matrices are symmetric: without the creep forces.

        With ``contact.lateral = "creep"`` the creep forces' yaw coupling makes the
        vehicle's ``K`` and ``C`` non-symmetric (:mod:`ttbis_core.creep`), and the step
        takes the LU path (:class:`~ttbis_core.coupled.stepper.Operators`).
        """
        return not self.vehicle.asymmetric

    @cached_property
    def growth_rate(self) -> float | None:
        """With the creep forces, the largest real part of the vehicle's eigenvalues (1/s).

        The rails are laterally rigid, so the lateral modes are those of the vehicle on
        rigid rails: the eigenvalues of the vehicle system's state matrix
        (:meth:`ttbis_core.model.System.state_matrix`) at ``t = 0``, its first axle at the
        bridge entrance and the others on the rigid approach. Positive above the linear
        critical speed (a hunting mode grows, :func:`ttbis_core.stability.critical_speed`);
        rigid-body modes give rounding.

        Returns
        -------
        float or None
            None without the creep forces (no mode grows).
        """
        if self.symmetric:
            return None
        lam = np.linalg.eigvals(self.vehicle.state_matrix(0.0))
        worst = float(lam.real.max())
        return worst if worst > GROWTH_TOLERANCE * float(np.abs(lam).max()) else 0.0

    @property
    def hertz(self) -> bool:
        """True when the wheels follow the non-linear Hertz law with lift-off."""
        return uses_hertz(self.scenario)

    @property
    def t_leave(self) -> float:
        """Time (s) at which the first axle reaches the end of the line."""
        return (self.mesh_x[-1] - self.x_start) / self.scenario.speed
