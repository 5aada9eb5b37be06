"""The assembled system of one scenario: matrices, contacts, statics, outputs.

:func:`assemble` turns a :class:`~ttbis_core.params.Scenario` into a
:class:`System`, whose public state-space right-hand side ``rhs(t, X)`` (with
``X = [q, q']``), initial state ``x0`` and end time ``t_end`` let any
integrator (SciPy's ``solve_ivp`` included) solve exactly the model that the
built-in RK4 solves.

Vehicle DOFs are measured from the vehicle's static equilibrium on rigid track,
structure DOFs from the unloaded structure. The train starts with its first
axle at the bridge entrance, at rest relative to its equilibrium, so the
initial state is zero.
"""

from __future__ import annotations

import contextlib
import copy
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cached_property, lru_cache
from typing import TYPE_CHECKING

import numpy as np
from scipy import linalg, sparse
from scipy.sparse import csgraph
from scipy.sparse import linalg as splinalg
from threadpoolctl import ThreadpoolController

from . import creep, kernel, layouts
from . import irregularity as irr_mod
from .assembly import ROTATIONS, Assembler, outer_entries, point_force_entries, summed
from .cache import ResultCache, nbytes
from .errors import ParameterError
from .layouts import KernelInputs, Segment
from .structure import add_structure
from .vehicles import SIDES, add_vehicle, train_length

if TYPE_CHECKING:
    from .params import Contact, Scenario

GRAVITY = 9.81  # m/s^2


@lru_cache(maxsize=1)
def _blas_pools():
    """The process's BLAS thread pools, found once (the search takes ~0.3 ms)."""
    return ThreadpoolController()


def one_blas_thread() -> contextlib.AbstractContextManager:
    """Context manager: BLAS on one thread, for small dense problems where threads contend.

    Returns
    -------
    context manager
        Limits every BLAS pool of the process to one thread until it exits (from
        :mod:`threadpoolctl`).
    """
    return _blas_pools().limit(limits=1)


def hertz_constant(contact: Contact) -> float:
    """Zhai's Hertz constant ``G = hertz_G r^-0.149`` of ``delta = G P^(2/3)``.

    Parameters
    ----------
    contact : Contact
        Its ``hertz_G`` and ``wheel_radius`` ``r``.

    Returns
    -------
    float
        ``G`` (m/N^(2/3)).
    """
    return contact.hertz_G * contact.wheel_radius**-0.149


def hertz_stiffness(load: float, contact: Contact) -> float:
    """Linearised Hertz stiffness ``dP/d delta`` at load ``P`` for ``delta = G P^(2/3)``.

    Parameters
    ----------
    load : float
        Wheel load ``P`` (N, compression positive).
    contact : Contact
        Its ``hertz_G`` and ``wheel_radius`` ``r``: ``G = hertz_G r^-0.149``.

    Returns
    -------
    float
        ``1.5 P^(1/3) / G`` (N/m).
    """
    return 1.5 * load ** (1.0 / 3.0) / hertz_constant(contact)


# ---------------------------------------------------------------------- output declarations
@dataclass(frozen=True)
class Channel:
    """The declaration of one output channel: what a column of ``Result.frame`` holds.

    Plots and tables read a channel's unit and label from here, never from its name.

    Attributes
    ----------
    name : str
        The column name (``car0.bounce``, ``bridge.right.mid.acc``, ``contact0.1.right``).
    unit : str
        SI unit as plain text: ``m``, ``rad``, ``m/s^2``, ``rad/s^2``, ``N``.
    label : str
        What it is, in words, without the unit (``car body bounce``).
    quantity : str
        The kind of quantity: ``displacement``, ``rotation``, ``acceleration``,
        ``angular acceleration`` or ``force``.
    """

    name: str
    unit: str
    label: str
    quantity: str


#: motions of a rigid body's DOF: their words in a label
_MOTION_WORDS = {"sway": "sway (lateral)"}
#: body kinds of the vehicles' DOF names (``car0``, ``bogie0.1``, ``wheelset0.3``) in words
_BODY_WORDS = {
    "car": "car body",
    "bogie": "bogie",
    "wheelset": "wheelset",
    "unsprung": "unsprung mass",  # of a load train's axle (interaction model)
    "sprung": "sprung mass",
}


def body_label(body: str) -> str:
    """The words for a vehicle body of the model, from the name the vehicle builders give it.

    Parameters
    ----------
    body : str
        ``car0``, ``car2``, ``bogie0.1``, ``wheelset0.3`` or ``vehicle`` (2-D vehicles).

    Returns
    -------
    str
        ``car body`` (car 0 of a train), ``car body 2``, ``bogie 0.1``, ``wheelset 0.3``,
        ``vehicle``.
    """
    kind = body.rstrip("0123456789.")
    number = body[len(kind) :]
    words = _BODY_WORDS.get(kind, kind)
    if kind == "car" and number == "0":
        return words
    return f"{words} {number}".strip()


def dof_output(name: str) -> Channel:
    """The declaration of a vehicle DOF's displacement channel (``body.motion``).

    Parameters
    ----------
    name : str
        The DOF's name, ``<body>.<motion>`` as :meth:`ttbis_core.assembly.Assembler.add_body`
        makes it (``car0.bounce``, ``bogie0.1.pitch``, ``vehicle.bounce``).

    Returns
    -------
    Channel
        In rad for a rotation (roll, pitch, yaw), else in m.
    """
    body, motion = name.rsplit(".", 1)
    rotation = motion in ROTATIONS
    return Channel(
        name,
        "rad" if rotation else "m",
        f"{body_label(body)} {_MOTION_WORDS.get(motion, motion)}",
        "rotation" if rotation else "displacement",
    )


def acceleration_of(channel: Channel) -> Channel:
    """The declaration of the acceleration (``<name>.acc``) of a displacement channel.

    Parameters
    ----------
    channel : Channel
        A displacement (m) or rotation (rad) channel.

    Returns
    -------
    Channel
        Unit per second squared, label with ``acc.``.
    """
    angular = channel.quantity == "rotation"
    return Channel(
        channel.name + ".acc",
        channel.unit + "/s^2",
        channel.label + " acc.",
        "angular acceleration" if angular else "acceleration",
    )


def midspan_output(name: str, beam: str) -> Channel:
    """The declaration of a beam's mid-span deflection channel.

    Parameters
    ----------
    name : str
        The channel's name (``bridge.right.mid``, ``rail.left.mid``, ``bridge.mid``).
    beam : str
        The beam's name (``bridge.right``, ``rail.left``, ``bridge`` for a single span).

    Returns
    -------
    Channel
        In m, downward positive.
    """
    layer, _, side = beam.partition(".")
    label = f"{side} {layer} midpoint" if side else "midspan deflection"
    return Channel(name, "m", label, "displacement")


#: the vertical wheel-rail (or load-beam) contact force channels, not the wheels'
#: ``<contact>.lateral`` forces: ``result.peaks().filter(regex=WHEEL_LOADS)``
WHEEL_LOADS = r"^contact[\w.]*\.(right|left)$"


def contact_output(index: int, contact) -> Channel:
    """The declaration of a wheel-rail (or load-beam) contact force channel.

    Parameters
    ----------
    index : int
        The contact's position in :attr:`System.contacts`.
    contact : ttbis_core.vehicles.WheelContact
        The contact; its ``name`` is the channel's name.

    Returns
    -------
    Channel
        In N, compression positive.
    """
    body = getattr(contact.body, "name", None)
    if "label" in contact.extra:
        label = contact.extra["label"]
    elif body is None:
        label = f"contact force, axle {index + 1}"
    else:
        label = f"contact force, {body_label(body)}, {SIDES[contact.side][0]}"
    return Channel(contact.name, "N", label, "force")


def lateral_output(contact) -> Channel:
    """The declaration of a wheel's lateral contact force channel (``<contact>.lateral``).

    Parameters
    ----------
    contact : ttbis_core.vehicles.WheelContact
        A wheel of a train.

    Returns
    -------
    Channel
        In N, the force of the rail on the wheel, positive to the right (+y).
    """
    label = f"lateral contact force, {body_label(contact.body.name)}, {SIDES[contact.side][0]}"
    return Channel(contact.name + ".lateral", "N", label, "force")


class System:
    """One scenario, assembled. Build it with :func:`assemble`.

    The constant matrices are kept sparse (CSR): ``K`` (elastic plus geometric),
    ``C`` and ``K_geometric_sparse``. Every car couples to the others only
    through the structure, so assembly, statics and the stability limit grow in
    proportion to the number of cars. Their dense forms :attr:`K0`, :attr:`C0`
    and :attr:`K_geometric` are built on first use. ``setup_times`` holds the
    seconds each stage of the set-up took.

    The equations are ``M q'' + C q' + K q = f0 - sum_c F_c a_c`` (see
    :mod:`ttbis_core.kernel`), ``M = diag(mass)``, with the state ``X = [q, q']``.

    Parameters
    ----------
    scenario : Scenario
        The scenario to assemble.

    Attributes
    ----------
    scenario : Scenario
        The scenario assembled.
    setup_times : dict
        ``{"assembly", "statics", "packing"}``: seconds each stage of the set-up took.
    structure : Structure
        Handles of the beams (the wheels' beams and the reported ones).
    n_structure : int
        Number of structure DOFs; they come first, the vehicle's follow.
    contacts : list of WheelContact
        The wheel-rail contacts, with their preloads and (Hertz) stiffnesses from the
        statics.
    names : list of str
        Name of every DOF, in the order of ``q``.
    mass : numpy.ndarray
        Generalized mass of every DOF (the diagonal of ``M``).
    C : scipy.sparse.csr_matrix
        Constant damping.
    K : scipy.sparse.csr_matrix
        Constant stiffness, elastic plus geometric.
    K_geometric_sparse : scipy.sparse.csr_matrix
        Geometric stiffness of the static preloads (zero when the scenario's
        ``geometric_stiffness`` is off or without gravity).
    q_static : numpy.ndarray
        Static displacement of the vehicle on rigid track (zero on structure DOFs, and
        everywhere without gravity); ``q`` is measured from it.
    f0 : numpy.ndarray
        Constant load: the weights less the elastic forces of ``q_static``.
    outputs : tuple of Channel
        The declaration (name, unit, label, quantity) of every output channel of the
        kernels, in order: vehicle DOFs, their accelerations (``.acc``), the mid-span
        displacements and accelerations of the reported beams, the lateral contact forces
        of a train's wheels (``<contact>.lateral``), the contact forces.
    wheels : list of WheelTerms
        With ``contact.lateral = "creep"``, each wheel's creep coefficients and where its
        creep forces act (:class:`ttbis_core.creep.WheelTerms`); else empty. Their
        stiffness and damping (per speed) are in :attr:`K` and :attr:`C`.
    channels : list of str
        The names of :attr:`outputs`, in the same order.
    """

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        _check_contact_model(scenario)
        self.setup_times = {}
        with self._timed("assembly"):
            asm = Assembler()
            self.structure = add_structure(asm, scenario)
            self.n_structure = asm.size
            self.contacts = add_vehicle(asm, scenario, GRAVITY)
            self.names = list(asm.names)
            self.mass = np.array(asm.mass)
            elastic = asm.stiffness(sparse=True)
            self.C = asm.damping(sparse=True)
            weight = np.array(asm.gravity)
            self._attach_contacts()
        with self._timed("statics"):
            self._equilibrium(elastic, weight)
            self.K_geometric_sparse = self._geometric_stiffness(asm)
            self.K = _without_zeros(elastic + self.K_geometric_sparse)
            self.wheels = self._creep_wheels()
            if self.wheels:
                K_creep, C_creep = self._creep_matrices()
                self.K = _without_zeros(self.K + K_creep)
                self.C = _without_zeros(self.C + C_creep)
        with self._timed("packing"):
            self._pack()

    @contextlib.contextmanager
    def _timed(self, stage):
        start = time.perf_counter()
        yield
        self.setup_times[stage] = time.perf_counter() - start

    # ------------------------------------------------------------------ set-up
    @property
    def nbytes(self) -> int:
        """Estimated memory (bytes) of the system's arrays and matrices (dense ones once built)."""
        return sum(nbytes(value) for value in vars(self).values())

    @property
    def n(self) -> int:
        """Number of second-order DOFs."""
        return len(self.names)

    @property
    def x0(self) -> np.ndarray:
        """Initial state ``[q, q']`` (the train at rest in equilibrium, structure unloaded)."""
        return np.zeros(2 * self.n)

    @property
    def t_end(self) -> float:
        """End time of the passage (s)."""
        return self.scenario.duration

    @cached_property
    def K0(self) -> np.ndarray:
        """Constant stiffness (elastic plus geometric), dense (built on first use)."""
        return self.K.toarray()

    @cached_property
    def C0(self) -> np.ndarray:
        """Constant damping, dense (built on first use)."""
        return self.C.toarray()

    @cached_property
    def K_geometric(self) -> np.ndarray:
        """Geometric stiffness of the static preloads, dense (built on first use)."""
        return self.K_geometric_sparse.toarray()

    def _attach_contacts(self):
        """Each contact's segments: its side's top beam over ``0 < x < L``."""
        for c in self.contacts:
            beam = self.structure.contact[c.side]
            table = [Segment(0.0, beam.length, beam.start, beam.modes, beam.length)]
            c.extra["segments"] = table if beam.start >= 0 else []

    def _equilibrium(self, elastic, weight):
        """Static solution, contact preloads and the static load ``f0``."""
        self.q_static = self._statics(elastic, weight)
        if not self.scenario.gravity:
            weight[:] = 0.0
            self.q_static[:] = 0.0
            for c in self.contacts:
                if not c.fixed_force:
                    c.preload = 0.0
        if self.n <= DENSE_STATICS:
            self.f0 = weight - elastic.toarray() @ self.q_static
        else:
            self.f0 = weight - elastic @ self.q_static

    def _statics(self, K, weight):
        """Vehicle equilibrium under gravity on rigid track; sets contact preloads and Hertz k.

        On rigid track the vehicle DOFs do not couple to the structure, and the cars
        not to each other: the vehicle block is solved alone (:meth:`_vehicle_solve`).
        """
        n, ns = self.n, self.n_structure
        q = np.zeros(n)
        if n == ns:
            return q
        hertz = self.scenario.contact is not None and self.scenario.contact.stiffness == 0
        if hertz:
            for c in self.contacts:
                c.k = hertz_stiffness(1.0e5, self.scenario.contact)
        vehicle = K[ns:, ns:]
        for _ in range(10):
            q[ns:] = self._vehicle_solve(vehicle, weight[ns:])
            change = 0.0
            for c in self.contacts:
                c.preload = c.k * _dot(c.e, q)
                if hertz:
                    k_new = hertz_stiffness(c.preload, self.scenario.contact)
                    change = max(change, abs(k_new / c.k - 1.0))
                    c.k = k_new
            if change < 1e-12:
                break
        return q

    def _vehicle_solve(self, vehicle, weight):
        """Vehicle displacements under ``weight`` with the wheels on springs to rigid ground.

        Solves ``(K_vv + sum_c k_c e_c e_c^T) q = w``: densely (LAPACK's symmetric
        solver) up to :data:`DENSE_STATICS` DOFs, else by a sparse LU whose cost
        grows with the number of cars.
        """
        ns = self.n_structure
        springs = [(c.e, c.k) for c in self.contacts] + self._static_lateral_restraints()
        if self.n <= DENSE_STATICS:
            Kvv = vehicle.toarray()
            for e, k in springs:
                idx = [d - ns for d, _ in e]
                vec = np.array([coef for _, coef in e])
                Kvv[np.ix_(idx, idx)] += k * np.outer(vec, vec)
            with one_blas_thread():
                return linalg.solve(Kvv, weight, assume_a="sym")
        springs = [([(d - ns, coef) for d, coef in e], k) for e, k in springs]
        Kvv = vehicle + summed(*outer_entries(springs), vehicle.shape[0])
        return splinalg.splu(Kvv.tocsc()).solve(weight)

    def _static_lateral_restraints(self):
        """With creep, the lateral springs per wheel for the statics only.

        The creep forces and the gravitational stiffness follow from the static loads, so
        they are added after the statics; without a lateral restraint the statics' matrix
        would be singular (the car free to sway). The weights have no lateral component,
        so the restraint changes no static displacement; it only keeps the solve regular.
        """
        contact = self.scenario.contact
        if contact is None or contact.lateral != "creep":
            return []
        return [
            (c.body.point(c.point)[1], contact.lateral_stiffness)
            for c in self.contacts
            if c.body is not None and not c.fixed_force
        ]

    def _geometric_stiffness(self, asm):
        """Geometric stiffness of the static preloads (suspension elements and contacts).

        The static forces are those of the static solution (zero without gravity);
        ``scenario.geometric_stiffness = False`` leaves them out, as the paper's
        printed equations do. The matrix is constant: the static forces are.
        """
        if not self.scenario.geometric_stiffness:
            return sparse.csr_matrix((self.n, self.n))
        q = self.q_static
        rows, cols, values = asm.geometric_entries(lambda el: el.k * el.elongation(q))
        for c in self.contacts:
            if c.body is not None and c.preload:
                for i, j, value in point_force_entries(c.body, c.point, "z", c.preload):
                    rows.append(i)
                    cols.append(j)
                    values.append(value)
        return summed(rows, cols, values, self.n)

    def _creep_wheels(self):
        """The wheels' creep terms (:class:`ttbis_core.creep.WheelTerms`), with creep only."""
        contact = self.scenario.contact
        if contact is None or contact.lateral != "creep":
            return []
        wheels = []
        for c in self.contacts:
            if c.body is None or c.fixed_force:
                continue
            load = max(c.preload, 0.0)
            coefficients = creep.creep_coefficients(load, contact) if load > 0 else None
            wheels.append(
                creep.WheelTerms(
                    c.body.point(c.point)[1],
                    c.body.dofs["sway"],
                    c.body.dofs["yaw"],
                    load,
                    coefficients or creep.Creep(0.0, 0.0, 0.0, 0.0, None, None),
                )
            )
        return wheels

    def _creep_matrices(self):
        """Stiffness and damping of the creep forces and the gravitational stiffness."""
        sc = self.scenario
        contact, car = sc.contact, sc.vehicle.car
        K, C = ([], [], []), ([], [], [])
        for wheel in self.wheels:
            k, c = creep.wheel_matrix_entries(
                wheel, sc.speed, contact.conicity, contact.wheel_radius, car.contact_semi_spacing
            )
            for terms, entries in ((K, k), (C, c)):
                for i, j, value in entries:
                    _append(terms, i, j, value)
        return summed(*K, self.n), summed(*C, self.n)

    def _lateral_terms(self):
        """Per wheel (by contact index): its lateral force as a row over ``X``, what its
        rail's lateral irregularity ``r_y`` adds to it (N/m), and the generalized forces
        ``g`` that ``r_y`` exerts (``(dof, coefficient)``), for both lateral laws."""
        sc = self.scenario
        if sc.contact is None:
            return {}
        lam, r0 = sc.contact.conicity, sc.contact.wheel_radius
        k = sc.contact.lateral_stiffness
        wheels = iter(self.wheels)
        terms = {}
        for i, c in enumerate(self.contacts):
            if c.body is None or c.fixed_force:
                continue
            if self.wheels:
                w, semi = next(wheels), sc.vehicle.car.contact_semi_spacing
                terms[i] = (
                    creep.lateral_force_row(w, sc.speed, lam, semi, self.n),
                    creep.lateral_rail_coefficient(w, lam, semi),
                    creep.rail_excitation(w, lam, r0, semi),
                )
            else:
                u = c.body.point(c.point)[1]
                terms[i] = ([(d, -k * v) for d, v in u], k, [(d, k * v) for d, v in u])
        return terms

    def _pack(self):
        """Arrays for the compiled kernels."""
        sc = self.scenario
        KC = _without_zeros(sparse.hstack([self.K, self.C], format="csr"))
        self._sys = layouts.SystemArrays(
            1.0 / self.mass,
            self.f0,
            KC.data,
            KC.indices.astype(np.int64),
            KC.indptr.astype(np.int64),
            float(sc.speed),
        )
        has_profile = sc.irregularity is not None and sc.irregularity.enabled
        self._lateral = self._lateral_terms()
        self._contacts = self._contact_layout(has_profile)
        self._prof = self._profile_arrays(has_profile)
        self._probes, self.outputs = self._probe_arrays()
        self.channels = [c.name for c in self.outputs]

    def _contact_layout(self, has_profile):
        """The contacts' layout, their segments from ``extra["segments"]``."""
        cs = self.contacts
        e_ptr = np.cumsum([0] + [len(c.e) for c in cs]).astype(np.int64)
        e_dof = np.array([d for c in cs for d, _ in c.e], dtype=np.int64)
        e_coef = np.array([v for c in cs for _, v in c.e], dtype=float)
        seg_ptr, segments = layouts.pack_segments([c.extra["segments"] for c in cs])
        g = [self._lateral[i][2] if i in self._lateral else [] for i in range(len(cs))]
        hertz, delta0 = self._hertz_arrays()
        return layouts.Contacts(
            np.array([c.x0 for c in cs], dtype=float),
            np.array([c.k for c in cs], dtype=float),
            np.array([c.c for c in cs], dtype=float),
            np.array([c.preload for c in cs], dtype=float),
            hertz,
            delta0,
            np.array([_is_wheel(c) and c.preload > 0 for c in cs], dtype=np.bool_),
            np.array([c.side if has_profile else -1 for c in cs], dtype=np.int64),
            self._twins(),
            e_ptr,
            e_dof.reshape(-1),
            e_coef.reshape(-1),
            seg_ptr,
            segments,
            np.cumsum([0] + [len(r) for r in g]).astype(np.int64),
            np.array([d for r in g for d, _ in r], dtype=np.int64),
            np.array([v for r in g for _, v in r], dtype=float),
        )

    @property
    def hertz(self) -> bool:
        """True when the wheel-rail contacts follow the non-linear Hertz law (with lift-off)."""
        return uses_hertz(self.scenario)

    def _hertz_arrays(self):
        """Per contact ``G^(-3/2)`` and the static compression (see :func:`hertz_arrays`)."""
        return hertz_arrays(self.scenario, self.contacts)

    @cached_property
    def _dense(self):
        """Dense constant matrices for :meth:`matrices` and Newmark (built on first use)."""
        return layouts.DenseSystem(self.K0, self.C0, self.f0, float(self.scenario.speed))

    def _twins(self):
        """For each contact, an earlier one at the same place on identical segments, else -1.

        Identical: the same ``x_start``, ``x_end``, modes and length in every segment (the
        beams may differ); mode shapes depend on nothing else.
        """
        first, twins = {}, []
        for i, c in enumerate(self.contacts):
            table = tuple((s.x_start, s.x_end, s.modes, s.length) for s in c.extra["segments"])
            j = first.setdefault((c.x0, table), i) if table else i
            twins.append(j if j != i else -1)
        return np.array(twins, dtype=np.int64)

    def kernel_inputs(self, dense: bool = False) -> KernelInputs:
        """The named layouts the compiled kernels take (:mod:`ttbis_core.layouts`).

        Parameters
        ----------
        dense : bool
            Also the dense constant system (built on first use: ``n x n`` matrices), for
            Newmark and :func:`ttbis_core.kernel.linearization`.

        Returns
        -------
        KernelInputs
            The constant system, the contacts and their segments, the irregularity
            profile, the output probes, and the dense system (None unless ``dense``).
        """
        return KernelInputs(
            self._sys, self._contacts, self._prof, self._probes, self._dense if dense else None
        )

    def with_segments(self, tables: Sequence[Sequence[Segment]]) -> System:
        """A copy of this system whose contacts run over other segments.

        Everything else (matrices, statics, outputs) is shared with this system, so the
        new segments must lie on its beams; the cached stability limits are those of the
        scenario. This system is not changed.

        Parameters
        ----------
        tables : sequence of sequence of Segment
            Per contact, in the order of :attr:`contacts`, its segments in order along the
            line (an empty one: rigid everywhere).

        Returns
        -------
        System
            The copy.

        Raises
        ------
        ValueError
            For a number of tables other than the number of contacts, or segments out of
            order (see :func:`ttbis_core.layouts.pack_segments`).
        """
        if len(tables) != len(self.contacts):
            raise ValueError(f"{len(tables)} segment tables for {len(self.contacts)} contacts")
        new = copy.copy(self)
        new.contacts = [copy.copy(c) for c in self.contacts]
        for c, table in zip(new.contacts, tables, strict=True):
            c.extra = {**c.extra, "segments": [Segment(*s) for s in table]}
        new._contacts = new._contact_layout(bool(self._prof.on))
        return new

    def _profile_arrays(self, on):
        sc = self.scenario
        if not on:
            empty = np.zeros((2, 2))
            return layouts.Profile(False, 0.0, 1.0, empty, empty, False, empty, empty)
        x_lo, x_hi = profile_extent(sc, [c.x0 for c in self.contacts])
        irr = sc.irregularity
        rails = irr_mod.sampled(irr, x_lo, x_hi, lateral=irr_mod.has_lateral(irr))
        start, dx, r, dr = rails
        vertical, lateral = (r[:2], dr[:2]), (r[2:], dr[2:])
        if not len(lateral[0]):  # the paper's Eq. 14: vertical only
            lateral = (np.zeros_like(r), np.zeros_like(r))
        lateral_on = bool(np.any(lateral[0]))
        return layouts.Profile(True, start, dx, *vertical, lateral_on, *lateral)

    def _probe_arrays(self):
        """Output channels as sparse rows over ``[X, dX/dt]`` plus the contact forces.

        Returns the rows and the :class:`Channel` declaration of every channel, in order.
        """
        n = self.n
        rows, outputs = [], []
        vehicle = range(self.n_structure, n)
        for i in vehicle:
            rows.append([(i, 1.0)])
            outputs.append(dof_output(self.names[i]))
        for i in vehicle:
            rows.append([(3 * n + i, 1.0)])  # dX/dt = [q', q''], q'' of DOF i at 2n + n + i
            outputs.append(acceleration_of(outputs[i - self.n_structure]))
        for name, beam in self.structure.probes.items():
            shape = np.sin(np.arange(1, beam.modes + 1) * np.pi / 2.0)
            mid = [(beam.start + i, s) for i, s in enumerate(shape) if s != 0.0]
            rows += [mid, [(3 * n + k, s) for k, s in mid]]
            deflection = midspan_output(name, beam.name)
            outputs += [deflection, acceleration_of(deflection)]
        rail = [-1] * len(rows)
        rail_coef = [0.0] * len(rows)
        for i, (row, k_rail, _) in self._lateral.items():
            rows.append(row)
            rail.append(i)
            rail_coef.append(k_rail)
            outputs.append(lateral_output(self.contacts[i]))
        outputs += [contact_output(i, c) for i, c in enumerate(self.contacts)]
        ptr = np.cumsum([0] + [len(r) for r in rows]).astype(np.int64)
        idx = np.array([k for r in rows for k, _ in r], dtype=np.int64)
        coef = np.array([v for r in rows for _, v in r], dtype=float)
        rails = (np.array(rail, dtype=np.int64), np.array(rail_coef, dtype=float))
        return layouts.Probes(ptr, idx, coef, *rails), tuple(outputs)

    # ------------------------------------------------------------------ public
    def _geometry_buffers(self):
        """Buffers for the contact geometry, made by the plain-NumPy body of the kernel's
        allocator (calling the compiled one from Python costs more than it allocates)."""
        return kernel.geometry_buffers.py_func(self._contacts)

    def _evaluate(self, t, X):
        """``(dX/dt, contact forces)`` at time ``t`` and state ``X``."""
        out = np.empty(2 * self.n)
        force = np.empty(len(self.contacts))
        X = np.ascontiguousarray(X, dtype=float)
        geo = self._geometry_buffers()
        kernel.derivative(float(t), X, out, force, self._sys, self._contacts, self._prof, geo)
        return out, force

    def rhs(self, t: float, X: np.ndarray) -> np.ndarray:
        """State-space right-hand side ``dX/dt`` at time ``t`` (for any ODE solver).

        Parameters
        ----------
        t : float
            Time (s); the contacts are at ``x0 + speed * t``.
        X : array_like
            State ``[q, q']``, length ``2 n``.

        Returns
        -------
        numpy.ndarray
            ``[q', q'']``, length ``2 n``.
        """
        return self._evaluate(t, X)[0]

    def contact_forces(self, t: float, X: np.ndarray) -> np.ndarray:
        """Wheel-rail contact forces (N, compression positive) at state ``X``.

        Parameters
        ----------
        t : float
            Time (s).
        X : array_like
            State ``[q, q']``, length ``2 n``.

        Returns
        -------
        numpy.ndarray
            ``F_c = P0_c + k_c delta_c + c_c d(delta_c)/dt`` for each contact, in the order
            of :attr:`contacts`.
        """
        return self._evaluate(t, X)[1]

    def matrices(self, t: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Dense ``K(t)``, ``C(t)`` and load ``f(t)`` with the contacts where they are at ``t``.

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        K, C, f : numpy.ndarray
            ``M q'' + C q' + K q = f`` (see :func:`ttbis_core.kernel.linearization`).
        """
        geo = self._geometry_buffers()
        return kernel.linearization(float(t), self.n, self._dense, self._contacts, self._prof, geo)

    def sparse_matrices(self, t: float = 0.0) -> tuple[sparse.csr_matrix, sparse.csr_matrix]:
        """Sparse ``K(t)`` and ``C(t)`` (CSR): the matrices of :meth:`matrices`, without the load.

        Each contact adds ``k a a^T + c a b^T`` to the stiffness and ``c a a^T`` to the
        damping, ``a`` mapping the DOFs to its compression (the wheel's ``e`` less the
        mode shapes of the beam under it) and ``b`` the rate of the mode shapes the
        moving contact sees, as in :func:`ttbis_core.kernel.linearization`. With the
        contacts' vectors as the columns of sparse ``A`` and ``B`` that is
        ``K + A diag(k) A^T + A diag(c) B^T``: sparse products, whose cost grows with
        the number of cars.

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        K, C : scipy.sparse.csr_matrix
            Stiffness and damping at ``t``, without explicit zeros.
        """
        geo = self._geometry_buffers()
        kernel.geometry(float(t), float(self.scenario.speed), self._contacts, self._prof, geo)
        A, B = self._contact_vectors(geo)
        k = sparse.diags(np.array([c.k for c in self.contacts], dtype=float))
        c = sparse.diags(np.array([c.c for c in self.contacts], dtype=float))
        K = _without_zeros(self.K + A @ k @ A.T + A @ c @ B.T)
        C = _without_zeros(self.C + A @ c @ A.T)
        return K, C

    def _contact_vectors(self, geo):
        """The contacts' ``a`` and ``b`` (see :meth:`sparse_matrices`) as sparse columns."""
        on, phi, dphi = geo.on, geo.phi, geo.dphi
        seg = self._contacts.segments
        speed = float(self.scenario.speed)
        a_terms, b_terms = ([], [], []), ([], [], [])
        for i, c in enumerate(self.contacts):
            for dof, coef in c.e:
                _append(a_terms, dof, i, coef)
            if on[i]:
                start = int(seg.beam_start[geo.segment[i]])
                for m in range(int(seg.modes[geo.segment[i]])):
                    _append(a_terms, start + m, i, -phi[i, m])
                    _append(b_terms, start + m, i, -speed * dphi[i, m])
        shape = (self.n, len(self.contacts))
        return tuple(
            sparse.csr_matrix((values, (rows, cols)), shape=shape)
            for rows, cols, values in (a_terms, b_terms)
        )

    def state_matrix(self, t: float = 0.0) -> np.ndarray:
        """The first-order state matrix ``A(t)`` of ``dX/dt = A X + b``.

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        numpy.ndarray
            Dense ``2 n x 2 n``: ``[[0, I], [-M^-1 K(t), -M^-1 C(t)]]``.
        """
        K, C, _ = self.matrices(t)
        n = self.n
        minv = 1.0 / self.mass
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -minv[:, None] * K
        A[n:, n:] = -minv[:, None] * C
        return A

    def sample_times(self, count: int = 4) -> list[float]:
        """Times at which the stability check places the train.

        The front axle is put at ``k / count`` of the way from the bridge entrance to
        the point where the last axle leaves it; the configurations do not depend
        on the speed, so neither does the limit when the contacts are undamped.

        Parameters
        ----------
        count : int
            Number of intervals.

        Returns
        -------
        list of float
            ``count + 1`` times (s), from 0 to the last axle's exit.
        """
        sc = self.scenario
        span = sc.bridge.length + train_length(sc.vehicle)
        return [span * k / count / sc.speed for k in range(count + 1)]

    def _stability_key(self):
        """What the eigenvalues depend on: the scenario less its run settings."""
        sc = self.scenario
        speed = sc.speed if any(c.c for c in self.contacts) or self.asymmetric else 1.0
        return replace(
            sc,
            case="",
            speed=speed,
            dt=1.0,
            duration=1.0,
            output_every=1,
            method="rk4",
            irregularity=None,
        )

    def _stability(self):
        key = self._stability_key()
        if key in _STABILITY:
            return _STABILITY[key]
        limits = self._limits()
        if self.hertz:  # stable up to hertz_peak static loads, accurate at the static one
            stiff = self.stiffened(self.scenario.contact.hertz_peak)._limits()
            limits = (stiff[0], stiff[1], limits[2])
        _STABILITY[key] = limits
        return limits

    def _limits(self):
        """``(highest |lambda|, RK4 limit, eigenvalues or None)`` of this system."""
        damped_contacts = any(c.c for c in self.contacts)
        if 2 * self.n <= EXACT_STATES or damped_contacts or self.asymmetric:
            return self._exact_limit()
        return self._disk_limit()

    @property
    def asymmetric(self) -> bool:
        """True when the constant matrices are not symmetric (the creep forces make them so)."""
        contact = self.scenario.contact
        return contact is not None and contact.lateral == "creep"

    def stiffened(self, ratio: float) -> System:
        """A copy whose Hertz contacts have the linearised stiffness at ``ratio`` static loads.

        The Hertz stiffness ``dP/d delta = 1.5 P^(1/3) / G`` grows with the force: the
        step limit of the non-linear contact is that of the linear system with every
        wheel at the largest force it reaches, ``ratio`` times its static load. Only the
        contact stiffnesses of the copy differ (the kernels' contact layout with them).

        Parameters
        ----------
        ratio : float
            Contact force over static wheel load (> 0).

        Returns
        -------
        System
            The copy; this system is not changed.
        """
        new = copy.copy(self)
        new.contacts = [copy.copy(c) for c in self.contacts]
        for c in new.contacts:
            if _is_wheel(c):
                c.k *= ratio ** (1.0 / 3.0)
        new._contacts = new._contact_layout(bool(self._prof.on))
        new.__dict__.pop("_dense", None)
        return new

    def _exact_limit(self):
        """From all eigenvalues of ``A(t)`` (dense; cheap for a few hundred states)."""
        with one_blas_thread():
            lam = [np.linalg.eigvals(self.state_matrix(t)) for t in self.sample_times()]
        lam = np.concatenate(lam)
        return float(np.max(np.abs(lam))), rk4_step_limit(lam), lam

    def _disk_limit(self):
        """A sufficient limit from two symmetric extreme eigenvalues (large systems).

        For ``M x'' + C x' + K x = 0`` with symmetric ``K`` and ``C``, every
        eigenvalue has ``|lambda| <= max(omega_max, gamma_max)``, where
        ``omega_max^2`` and ``gamma_max`` are the largest eigenvalues of
        ``M^-1/2 K M^-1/2`` and ``M^-1/2 C M^-1/2``; RK4's stability region
        contains the left half-disk of radius :data:`RK4_DISK`. The two
        eigenvalues come from the sparse matrices, block by independent block
        (:func:`top_eigenvalue`): exact, as the dense check of the whole system
        would give them.
        """
        with one_blas_thread():
            top = self._extreme_eigenvalues(sparse.diags(1.0 / np.sqrt(self.mass)))
        highest = float(max(top))
        return highest, RK4_DISK / highest, None

    def _extreme_eigenvalues(self, s):
        """sqrt of the top eigenvalue of ``s K s`` and the top eigenvalue of ``s C s``, per time."""
        top = []
        for t in self.sample_times():
            K, C = self.sparse_matrices(t)
            top.append(np.sqrt(max(top_eigenvalue(s @ K @ s), 0.0)))
            top.append(top_eigenvalue(s @ C @ s))
        return top

    @property
    def highest_frequency(self) -> float:
        """Largest eigenvalue modulus ``|lambda|`` of ``A(t)`` over the sample times (rad/s)."""
        return self._stability()[0]

    @property
    def rk4_limit(self) -> float:
        """Largest time step (s) for which RK4 is stable at every sample time."""
        return self._stability()[1]

    @property
    def accuracy_limit(self) -> float | None:
        """Largest RK4 step (s) for converged outputs (:func:`accuracy_step`), or None.

        None for large systems, whose stability limit comes from a bound rather
        than from every eigenvalue: there the accuracy is not estimated.
        """
        lam = self._stability()[2]
        return None if lam is None else accuracy_step(lam, self.scenario.duration)


#: stability limits and eigenvalues per configuration, bounded in bytes
_STABILITY = ResultCache(64 * 2**20, name="stability limits")
#: systems up to this many states get the exact eigenvalue check
EXACT_STATES = 300
#: systems up to this many DOFs (18 cars) get dense statics (LAPACK, as the results published
#: with the package were computed), larger ones a sparse solve
DENSE_STATICS = 600
#: radius of the largest left half-disk inside RK4's stability region (at 123 degrees)
RK4_DISK = 2.615
#: independent blocks up to this size get dense eigenvalues, larger ones Lanczos and a proof
DENSE_BLOCK = 800
#: relative margins tried, in turn, above a Lanczos estimate of the top eigenvalue
CERTIFY_MARGINS = (1e-10, 1e-7, 1e-4)


def _without_zeros(matrix):
    """``matrix`` as CSR without explicit zeros, indices sorted."""
    matrix = sparse.csr_matrix(matrix)
    matrix.eliminate_zeros()
    matrix.sort_indices()
    return matrix


def uses_hertz(scenario: Scenario) -> bool:
    """Whether a scenario's wheels follow the non-linear Hertz law with lift-off.

    Parameters
    ----------
    scenario : Scenario
        The scenario (``contact`` None for a load train: its own springs).

    Returns
    -------
    bool
        ``contact.model == "hertz"``.
    """
    contact = scenario.contact
    return contact is not None and contact.model == "hertz"


def hertz_arrays(scenario: Scenario, contacts: list) -> tuple[np.ndarray, np.ndarray]:
    """Per contact ``G^(-3/2)`` and the static compression ``G P0^(2/3)`` of the Hertz law.

    Parameters
    ----------
    scenario : Scenario
        The scenario (its ``contact``).
    contacts : list
        The contacts (``preload``, ``k``, ``fixed_force``).

    Returns
    -------
    hertz, delta0 : numpy.ndarray
        Zeros for a linear contact law and for prescribed forces.
    """
    nc = len(contacts)
    hertz, delta0 = np.zeros(nc), np.zeros(nc)
    if uses_hertz(scenario):
        G = hertz_constant(scenario.contact)
        for i, c in enumerate(contacts):
            if _is_wheel(c):
                hertz[i] = G**-1.5
                delta0[i] = G * max(c.preload, 0.0) ** (2.0 / 3.0)
    return hertz, delta0


def _is_wheel(contact) -> bool:
    """A contact whose force follows from the statics (not a prescribed moving force)."""
    return not contact.fixed_force and contact.k > 0


def _check_contact_model(scenario):
    """Refuse the combinations of contact model and integrator that are not implemented."""
    contact = scenario.contact
    if contact is not None and contact.model == "hertz" and scenario.method != "rk4":
        raise ParameterError(
            f"method = {scenario.method!r} linearises the contacts at every step; "
            "contact.model = 'hertz' (non-linear, with lift-off) runs with method = 'rk4' only "
            "on the paper's track (track.model = 'discrete' runs it with newmark)"
        )


def _dot(entries, q):
    """``sum(coef * q[dof])`` over sparse ``(dof, coef)`` entries."""
    return sum(coef * q[dof] for dof, coef in entries)


def _append(terms, row, col, value):
    """Append one entry to ``terms = (rows, cols, values)``."""
    terms[0].append(row)
    terms[1].append(col)
    terms[2].append(value)


def profile_extent(scenario: Scenario, x0: Sequence[float]) -> tuple[float, float]:
    """Stretch of track ``(x_min, x_max)`` that wheels starting at ``x0`` cover in a run.

    Parameters
    ----------
    scenario : Scenario
        Its ``speed`` and ``duration``.
    x0 : sequence of float
        Positions of the wheels at ``t = 0`` (m).

    Returns
    -------
    tuple of float
        From 1 m behind the rearmost wheel to 1 m beyond where the front wheel is at the
        end of the run.
    """
    return min(x0) - 1.0, max(x0) + scenario.speed * scenario.duration + 1.0


def top_eigenvalue(A: sparse.spmatrix) -> float:
    """Largest eigenvalue of the symmetric sparse matrix ``A``, block by independent block.

    The DOFs split into groups that ``A`` does not couple (the connected components
    of its graph: each car off the bridge is one); the eigenvalues of ``A`` are
    those of the groups' blocks. Blocks of equal size are solved together by
    dense LAPACK; a block larger than :data:`DENSE_BLOCK` by
    :func:`certified_top_eigenvalue`. The cost grows with the number of blocks.

    Parameters
    ----------
    A : scipy.sparse matrix or array_like
        Symmetric.

    Returns
    -------
    float
        The largest eigenvalue (an upper bound proven to within rounding for blocks
        solved by :func:`certified_top_eigenvalue`).
    """
    A = sparse.csr_matrix(A)
    count, labels = csgraph.connected_components(A, directed=False)
    sizes = np.bincount(labels, minlength=count)
    top = -np.inf
    for size in np.unique(sizes):
        members = np.flatnonzero(sizes == size)
        if size > DENSE_BLOCK:
            for m in members:
                block = A[labels == m][:, labels == m]
                top = max(top, certified_top_eigenvalue(block))
        else:
            top = max(top, _top_of_equal_blocks(A, labels, members, size))
    return float(top)


def _top_of_equal_blocks(A, labels, members, size):
    """Largest eigenvalue of the blocks of ``A`` on the groups ``members``, all of ``size``."""
    slot = np.full(labels.max() + 1, -1)
    slot[members] = np.arange(members.size)
    order = np.argsort(labels, kind="stable")
    position = np.empty(labels.size, dtype=np.int64)
    position[order] = np.arange(labels.size) - np.searchsorted(labels[order], labels[order])
    coo = A.tocoo()
    pick = slot[labels[coo.row]] >= 0
    blocks = np.zeros((members.size, size, size))
    blocks[slot[labels[coo.row[pick]]], position[coo.row[pick]], position[coo.col[pick]]] = (
        coo.data[pick]
    )
    return float(np.linalg.eigvalsh(blocks)[:, -1].max())


def certified_top_eigenvalue(A: sparse.spmatrix) -> float:
    """An upper bound, proven to within rounding, of the largest eigenvalue of symmetric ``A``.

    Lanczos (:func:`scipy.sparse.linalg.eigsh`) estimates the eigenvalue
    ``theta``; the bound ``mu = theta (1 + margin)`` is then proven by
    Sylvester's law of inertia: ``mu I - A`` factors as ``L D L^T`` (sparse LU
    with diagonal pivots) with every pivot of ``D`` positive, so no eigenvalue of
    ``A`` exceeds ``mu``. The smallest margin of :data:`CERTIFY_MARGINS` that
    passes is used; if none does, the dense eigenvalues decide.

    Parameters
    ----------
    A : scipy.sparse matrix
        Symmetric, square.

    Returns
    -------
    float
        ``mu``, or the largest dense eigenvalue when no margin is proven.
    """
    n = A.shape[0]
    theta = splinalg.eigsh(A, k=1, which="LA", return_eigenvectors=False, tol=1e-12)[0]
    scale = max(abs(theta), float(abs(A).max()))
    for margin in CERTIFY_MARGINS:
        mu = theta + margin * scale
        if _positive_definite(mu * sparse.identity(n, format="csc") - A):
            return float(mu)
    return float(np.linalg.eigvalsh(A.toarray())[-1])


def _positive_definite(A):
    """Whether symmetric sparse ``A`` is positive definite: all pivots of ``L D L^T`` positive."""
    try:
        lu = splinalg.splu(
            sparse.csc_matrix(A),
            permc_spec="MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )
    except RuntimeError:  # exactly singular
        return False
    symmetric = np.array_equal(lu.perm_r, lu.perm_c)
    return bool(symmetric and np.all(lu.U.diagonal() > 0.0))


#: tolerated worst-case phase error (rad) that RK4 accumulates on the least resolved mode
PHASE_TOLERANCE = 0.01


def accuracy_step(lam: np.ndarray, duration: float, tolerance: float = PHASE_TOLERANCE) -> float:
    """Largest RK4 step whose accumulated phase error stays within ``tolerance`` in every mode.

    RK4 advances a mode of frequency ``omega`` with a relative phase error of about
    ``(omega dt)^4 / 120`` per radian. A mode with damping ratio ``zeta`` rings for
    about ``1 / zeta`` radians once excited (the wheelsets on their Hertz springs
    ring at about 185 Hz with zeta ~ 0.01 after each bridge end), at most for the
    ``omega T`` radians of a run of ``duration`` T, so its phase error adds up to
    ``(omega dt)^4 / 120 * min(1 / zeta, omega T)``. The step keeps the largest of
    these within ``tolerance``: a worst case, which assumes every mode excited.
    Calibrated on the paper's case (tests/test_convergence.py): at this step every
    reported channel is within 0.5 % of its peak of a run at a quarter of the step.

    Parameters
    ----------
    lam : numpy.ndarray
        Eigenvalues of the state matrix (complex, rad/s); those below ``1e-9`` of the
        largest modulus are ignored.
    duration : float
        Length of the run ``T`` (s).
    tolerance : float
        Accumulated phase error allowed (rad).

    Returns
    -------
    float
        The step (s).
    """
    lam = lam[np.abs(lam) > 1e-9 * np.max(np.abs(lam))]
    omega = np.abs(lam)
    zeta = np.maximum(-lam.real / omega, 0.0)
    radians = np.minimum(1.0 / np.maximum(zeta, 1e-12), omega * duration)
    return float(np.min((120.0 * tolerance / radians) ** 0.25 / omega))


def rk4_step_limit(lam: np.ndarray) -> float:
    """Largest ``dt`` with ``|R(lambda dt)| <= 1`` for RK4's ``R(z) = sum z^k / k!, k <= 4``.

    A mode that grows physically (``Re lambda > 0``) may grow at its own rate
    ``exp(Re lambda dt)``. The step is found by 60 bisections of ``[0, 4 / max |lambda|]``.

    Parameters
    ----------
    lam : numpy.ndarray
        Eigenvalues of the state matrix (complex, rad/s); those below ``1e-9`` of the
        largest modulus are ignored.

    Returns
    -------
    float
        The stability limit (s), from below.
    """
    lam = lam[np.abs(lam) > 1e-9 * np.max(np.abs(lam))]

    def stable(dt):
        # a mode that grows physically (Re lambda > 0, e.g. a moving damper's convective
        # term) may grow at its own rate exp(Re z); anything faster is numerical
        z = lam * dt
        amp = np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)
        return np.all(amp <= np.maximum(1.0, np.exp(z.real)) + 1e-12)

    lo, hi = 0.0, 4.0 / np.max(np.abs(lam))
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


#: assembled systems by scenario, bounded in bytes (each estimated when it is stored)
SYSTEMS = ResultCache(256 * 2**20, name="assembled systems")


def assemble(scenario: Scenario) -> System:
    """Assemble a scenario into a :class:`System` (cached per scenario).

    Parameters
    ----------
    scenario : Scenario
        The scenario (hashable; systems are kept in :data:`SYSTEMS`, at most 256 MiB).

    Returns
    -------
    System
        The same object for an equal scenario while it is cached.
    """
    return SYSTEMS.get(scenario, lambda: System(scenario))
