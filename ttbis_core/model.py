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

from dataclasses import replace
from functools import lru_cache

import numpy as np
from scipy import linalg, sparse
from threadpoolctl import ThreadpoolController

from . import irregularity as irr_mod
from . import kernel
from .assembly import Assembler, add_point_force_stiffness
from .structure import add_structure
from .vehicles import add_vehicle, train_length

GRAVITY = 9.81  # m/s^2


@lru_cache(maxsize=1)
def _blas_pools():
    """The process's BLAS thread pools, found once (the search takes ~0.3 ms)."""
    return ThreadpoolController()


def one_blas_thread():
    """Context manager: BLAS on one thread, for small dense problems where threads contend."""
    return _blas_pools().limit(limits=1)


def hertz_stiffness(load, contact):
    """Linearised Hertz stiffness ``dP/d delta`` at load ``P`` for ``delta = G P^(2/3)``."""
    G = contact.hertz_G * contact.wheel_radius**-0.149
    return 1.5 * load ** (1.0 / 3.0) / G


class System:
    """One scenario, assembled. Build it with :func:`assemble`."""

    def __init__(self, scenario):
        self.scenario = scenario
        asm = Assembler()
        g = GRAVITY
        self.structure = add_structure(asm, scenario)
        self.n_structure = asm.size
        self.contacts = add_vehicle(asm, scenario, g)
        self.names = list(asm.names)
        self.mass = np.array(asm.mass)
        self.K0 = asm.stiffness()
        self.C0 = asm.damping()
        weight = np.array(asm.gravity)
        self._attach_contacts()
        self.q_static = self._statics(weight)
        if not scenario.gravity:
            weight[:] = 0.0
            self.q_static[:] = 0.0
            for c in self.contacts:
                if not c.fixed_force:
                    c.preload = 0.0
        self.f0 = weight - self.K0 @ self.q_static
        self.K_geometric = self._geometric_stiffness(asm)
        self.K0 = self.K0 + self.K_geometric
        self._pack()

    # ------------------------------------------------------------------ set-up
    @property
    def n(self):
        """Number of second-order DOFs."""
        return len(self.names)

    @property
    def x0(self):
        """Initial state ``[q, q']`` (the train at rest in equilibrium, structure unloaded)."""
        return np.zeros(2 * self.n)

    @property
    def t_end(self):
        """End time of the passage (s)."""
        return self.scenario.duration

    def _attach_contacts(self):
        for c in self.contacts:
            beam = self.structure.contact[c.side]
            c.extra["beam"] = beam

    def _statics(self, weight):
        """Vehicle equilibrium under gravity on rigid track; sets contact preloads and Hertz k."""
        n = self.n
        q = np.zeros(n)
        vehicle = np.arange(self.n_structure, n)
        if vehicle.size == 0:
            return q
        hertz = self.scenario.contact is not None and self.scenario.contact.stiffness == 0
        if hertz:
            for c in self.contacts:
                c.k = hertz_stiffness(1.0e5, self.scenario.contact)
        for _ in range(10):
            K = self.K0.copy()
            for c in self.contacts:
                a = self._vector(c)
                K += c.k * np.outer(a, a)
            Kvv = K[np.ix_(vehicle, vehicle)]
            with one_blas_thread():
                q[vehicle] = linalg.solve(Kvv, weight[vehicle], assume_a="sym")
            change = 0.0
            for c in self.contacts:
                c.preload = c.k * (self._vector(c) @ q)
                if hertz:
                    k_new = hertz_stiffness(c.preload, self.scenario.contact)
                    change = max(change, abs(k_new / c.k - 1.0))
                    c.k = k_new
            if change < 1e-12:
                break
        return q

    def _geometric_stiffness(self, asm):
        """Geometric stiffness of the static preloads (suspension elements and contacts).

        The static forces are those of the static solution (zero without gravity);
        ``scenario.geometric_stiffness = False`` leaves them out, as the paper's
        printed equations do. The matrix is constant: the static forces are.
        """
        if not self.scenario.geometric_stiffness:
            return np.zeros((self.n, self.n))
        q = self.q_static
        K = asm.geometric_stiffness(lambda element: element.k * element.elongation(q))
        for c in self.contacts:
            if c.body is not None and c.preload:
                add_point_force_stiffness(K, c.body, c.point, "z", c.preload)
        return K

    def _vector(self, c):
        a = np.zeros(self.n)
        for dof, coef in c.e:
            a[dof] += coef
        return a

    def _pack(self):
        """Arrays for the compiled kernels."""
        sc = self.scenario
        KC = sparse.csr_matrix(np.hstack([self.K0, self.C0]))
        self._sys = (
            1.0 / self.mass,
            self.f0,
            KC.data,
            KC.indices.astype(np.int64),
            KC.indptr.astype(np.int64),
            float(sc.speed),
        )
        self._dense = (self.K0, self.C0, self.f0, float(sc.speed))
        cs = self.contacts
        e_ptr = np.cumsum([0] + [len(c.e) for c in cs]).astype(np.int64)
        e_dof = np.array([d for c in cs for d, _ in c.e], dtype=np.int64)
        e_coef = np.array([v for c in cs for _, v in c.e], dtype=float)
        beams = [c.extra["beam"] for c in cs]
        has_profile = sc.irregularity is not None and sc.irregularity.enabled
        self._contacts = (
            np.array([c.x0 for c in cs], dtype=float),
            np.array([c.k for c in cs], dtype=float),
            np.array([c.c for c in cs], dtype=float),
            np.array([c.preload for c in cs], dtype=float),
            np.array([b.start for b in beams], dtype=np.int64),
            np.array([b.modes for b in beams], dtype=np.int64),
            np.array([b.length for b in beams], dtype=float),
            np.array([c.side if has_profile else -1 for c in cs], dtype=np.int64),
            self._twins(),
            e_ptr,
            e_dof.reshape(-1),
            e_coef.reshape(-1),
        )
        self._prof = self._profile_arrays(has_profile)
        self._probes, self.channels = self._probe_arrays()

    def _twins(self):
        """For each contact, an earlier one at the same place on an identical beam, else -1."""
        first, twins = {}, []
        for i, c in enumerate(self.contacts):
            beam = c.extra["beam"]
            j = first.setdefault((c.x0, beam.length, beam.modes), i) if beam.start >= 0 else i
            twins.append(j if j != i else -1)
        return np.array(twins, dtype=np.int64)

    def _profile_arrays(self, on):
        sc = self.scenario
        if not on:
            empty = np.zeros((2, 2))
            return (False, 0.0, 1.0, empty, empty)
        x0 = [c.x0 for c in self.contacts]
        x_lo = min(x0) - 1.0
        x_hi = max(x0) + sc.speed * sc.duration + 1.0
        start, dx, r, dr = irr_mod.sampled(sc.irregularity, x_lo, x_hi)
        return (True, start, dx, r, dr)

    def _probe_arrays(self):
        """Output channels as sparse rows over ``[X, dX/dt]`` plus the contact forces."""
        n = self.n
        rows, names = [], []
        vehicle = range(self.n_structure, n)
        for i in vehicle:
            rows.append([(i, 1.0)])
            names.append(self.names[i])
        for i in vehicle:
            rows.append([(3 * n + i, 1.0)])  # dX/dt = [q', q''], q'' of DOF i at 2n + n + i
            names.append(self.names[i] + ".acc")
        for name, beam in self.structure.probes.items():
            shape = np.sin(np.arange(1, beam.modes + 1) * np.pi / 2.0)
            mid = [(beam.start + i, s) for i, s in enumerate(shape) if s != 0.0]
            rows += [mid, [(3 * n + k, s) for k, s in mid]]
            names += [name, name + ".acc"]
        names += [c.name for c in self.contacts]
        ptr = np.cumsum([0] + [len(r) for r in rows]).astype(np.int64)
        idx = np.array([k for r in rows for k, _ in r], dtype=np.int64)
        coef = np.array([v for r in rows for _, v in r], dtype=float)
        return (ptr, idx, coef), names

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

    def rhs(self, t, X):
        """State-space right-hand side ``dX/dt`` at time ``t`` (for any ODE solver)."""
        return self._evaluate(t, X)[0]

    def contact_forces(self, t, X):
        """Wheel-rail contact forces (N, compression positive) at state ``X``."""
        return self._evaluate(t, X)[1]

    def matrices(self, t=0.0):
        """Dense ``K(t)``, ``C(t)`` and load ``f(t)`` with the contacts where they are at ``t``."""
        geo = self._geometry_buffers()
        return kernel.linearization(float(t), self.n, self._dense, self._contacts, self._prof, geo)

    def state_matrix(self, t=0.0):
        """The first-order state matrix ``A(t)`` of ``dX/dt = A X + b``."""
        K, C, _ = self.matrices(t)
        n = self.n
        minv = 1.0 / self.mass
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -minv[:, None] * K
        A[n:, n:] = -minv[:, None] * C
        return A

    def sample_times(self, count=4):
        """Times at which the stability check places the train.

        The front axle is put at ``k / count`` of the way from the bridge entrance to
        the point where the last axle leaves it; the configurations do not depend
        on the speed, so neither does the limit when the contacts are undamped.
        """
        sc = self.scenario
        span = sc.bridge.length + train_length(sc.vehicle)
        return [span * k / count / sc.speed for k in range(count + 1)]

    def _stability_key(self):
        """What the eigenvalues depend on: the scenario less its run settings."""
        sc = self.scenario
        speed = sc.speed if any(c.c for c in self.contacts) else 1.0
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
        if key not in _STABILITY:
            if len(_STABILITY) > 256:
                _STABILITY.clear()
            damped_contacts = any(c.c for c in self.contacts)
            if 2 * self.n <= EXACT_STATES or damped_contacts:
                _STABILITY[key] = self._exact_limit()
            else:
                _STABILITY[key] = self._disk_limit()
        return _STABILITY[key]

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
        contains the left half-disk of radius :data:`RK4_DISK`.
        """
        with one_blas_thread():
            top = self._extreme_eigenvalues(1.0 / np.sqrt(self.mass))
        highest = float(max(top))
        return highest, RK4_DISK / highest, None

    def _extreme_eigenvalues(self, s):
        """sqrt of the top eigenvalue of ``s K s`` and the top eigenvalue of ``s C s``, per time."""
        top = []
        for t in self.sample_times():
            K, C, _ = self.matrices(t)
            for mat, root in ((K, True), (C, False)):
                lam = linalg.eigvalsh(s[:, None] * mat * s[None, :], driver="ev")[-1]
                top.append(np.sqrt(max(lam, 0.0)) if root else lam)
        return top

    @property
    def highest_frequency(self):
        """Largest eigenvalue modulus ``|lambda|`` of ``A(t)`` over the sample times (rad/s)."""
        return self._stability()[0]

    @property
    def rk4_limit(self):
        """Largest time step (s) for which RK4 is stable at every sample time."""
        return self._stability()[1]

    @property
    def accuracy_limit(self):
        """Largest RK4 step (s) for converged outputs (:func:`accuracy_step`), or None.

        None for large systems, whose stability limit comes from a bound rather
        than from every eigenvalue: there the accuracy is not estimated.
        """
        lam = self._stability()[2]
        return None if lam is None else accuracy_step(lam, self.scenario.duration)


_STABILITY = {}
#: systems up to this many states get the exact eigenvalue check
EXACT_STATES = 300
#: radius of the largest left half-disk inside RK4's stability region (at 123 degrees)
RK4_DISK = 2.615


#: tolerated worst-case phase error (rad) that RK4 accumulates on the least resolved mode
PHASE_TOLERANCE = 0.01


def accuracy_step(lam, duration, tolerance=PHASE_TOLERANCE):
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
    """
    lam = lam[np.abs(lam) > 1e-9 * np.max(np.abs(lam))]
    omega = np.abs(lam)
    zeta = np.maximum(-lam.real / omega, 0.0)
    radians = np.minimum(1.0 / np.maximum(zeta, 1e-12), omega * duration)
    return float(np.min((120.0 * tolerance / radians) ** 0.25 / omega))


def rk4_step_limit(lam):
    """Largest ``dt`` with ``|R(lambda dt)| <= 1`` for RK4's ``R(z) = sum z^k / k!, k <= 4``."""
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


@lru_cache(maxsize=32)
def assemble(scenario):
    """Assemble a scenario into a :class:`System` (cached per scenario)."""
    return System(scenario)
