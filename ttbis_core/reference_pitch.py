"""Independent reference: the car's pitch plane on one modal beam (half the 3-D car).

With equal girders under both rails, no track and no irregularity, the 3-D car
moves only in its vertical plane and both sides are alike, so one side is half
the car (half of every mass and pitch inertia, the per-side suspension) riding
one simply supported beam. Everything here is written from the equations of
motion, without the assembler or the compiled kernel of the model.

Degrees of freedom, in this order (the model's names)::

    car0.bounce, car0.pitch,
    bogie0.1.bounce, bogie0.1.pitch, bogie0.2.bounce, bogie0.2.pitch,
    wheelset0.1.bounce, ..., wheelset0.4.bounce

``z`` is downward positive and pitch nose up positive, so a point ``a`` ahead of
a body's centre of gravity moves down by ``z - a theta``. Bogie 1 is at ``+l_b``
from the car centre, bogie 2 at ``-l_b``; wheelsets 1, 2 sit at ``+l_w, -l_w``
from bogie 1, wheelsets 3, 4 likewise under bogie 2. The vehicle DOFs are
measured from the static equilibrium on rigid track, the beam starts unloaded.

Per side (half of every mass and pitch inertia), with ``d_j = z_c - x_j theta_c -
z_j`` the compression of the secondary spring over bogie ``j`` (``x_j = +-l_b``)
and ``e_w = z_j - x_w theta_j - z_w`` that of the primary spring over wheelset
``w`` (``x_w = +-l_w``)::

    m_c z_c''     = -sum_j (k_2 d_j + c_2 d_j')
    J_c theta_c'' =  sum_j x_j (k_2 d_j + c_2 d_j') - S_c theta_c
    m_b z_j''     =  k_2 d_j + c_2 d_j' - sum_w (k_1 e_w + c_1 e_w')
    J_b theta_j'' =  sum_w x_w (k_1 e_w + c_1 e_w') - S_b theta_j
    m_w z_w''     =  k_1 e_w + c_1 e_w' - (F_w - P_0)

The longitudinal springs act only in yaw, so they do not appear. ``S_c`` and
``S_b`` are the geometric stiffnesses of the static spring loads (see
:func:`preload_pitch_stiffness`). The contact force is ``F_w = P_0 + k_H (z_w -
w(x_w, t))`` with ``w = 0`` off the span, and each beam mode obeys ``(mu L / 2)
(q_i'' + 2 zeta_i w_i q_i' + w_i^2 q_i) = sum_w sin(i pi x_w / L) F_w`` (the ratios
``zeta_i`` from :func:`modal_damping_ratios`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp
from scipy.linalg import eigh

from .params import Bridge, Train

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .params import Beam, Car, Contact, Scenario

GRAVITY = 9.81  # m/s^2

#: the DOFs of the half car, in the order of its matrices
DOFS = (
    "car0.bounce",
    "car0.pitch",
    "bogie0.1.bounce",
    "bogie0.1.pitch",
    "bogie0.2.bounce",
    "bogie0.2.pitch",
    "wheelset0.1.bounce",
    "wheelset0.2.bounce",
    "wheelset0.3.bounce",
    "wheelset0.4.bounce",
)
_CAR_Z, _CAR_PITCH = 0, 1
_BOGIE_Z, _BOGIE_PITCH = (2, 4), (3, 5)
_WHEELS = np.array([6, 7, 8, 9])

__all__ = [
    "DOFS",
    "contact_stiffness",
    "half_car",
    "modal_damping_ratios",
    "output_times",
    "pitch_frequencies",
    "pitch_matrices",
    "preload_pitch_stiffness",
    "static_wheel_load",
]


# --------------------------------------------------------------------------- statics
def static_wheel_load(car: Car) -> float:
    """Static load (N) of one wheel on rigid track.

    Parameters
    ----------
    car : Car
        The car's parameters.

    Returns
    -------
    float
        ``(m_body + 2 m_bogie + 4 m_wheelset) g / 8``.
    """
    return (car.body.mass + 2.0 * car.bogie.mass + 4.0 * car.wheelset.mass) * GRAVITY / 8.0


def contact_stiffness(load: float, contact: Contact) -> float:
    """Vertical stiffness (N/m) of a wheel-rail contact at ``load``.

    Parameters
    ----------
    load : float
        Wheel load P0 (N).
    contact : Contact
        The contact's parameters.

    Returns
    -------
    float
        ``contact.stiffness`` if it is set, else the linearised Hertz stiffness
        ``dP / d delta = 1.5 P0^(1/3) / G`` of ``delta = G P^(2/3)``, ``G = hertz_G
        r^-0.149`` with ``r`` the wheel radius.
    """
    if contact.stiffness > 0:
        return contact.stiffness
    G = contact.hertz_G * contact.wheel_radius**-0.149
    return 1.5 * load ** (1.0 / 3.0) / G


def preload_pitch_stiffness(car: Car) -> dict[str, float]:
    """Geometric pitch stiffness (N m/rad, per side) of the static suspension loads.

    A spring of static compression ``N`` pushes on a body with the dead load
    ``N`` (upward on the body above it, downward on the body below it) at its
    attachment point. A point at height ``h`` above the CG of a body pitched by
    ``theta`` drops by ``h theta^2 / 2``, so an upward load ``F`` there stores
    ``F h theta^2 / 2``: pitch stiffness ``F h``. For the car body over its two
    secondary springs (``F = N_2`` upward, ``h = -(h_c - H_2)``) that is ``-N_2 (h_c -
    H_2)`` each. A bogie gets ``-N_2 (H_2 - h_b)`` from its secondary spring above
    (a downward load above the CG) and ``-N_1 (h_b - H_1)`` from each primary spring
    below (an upward load below the CG): both destabilize. (Written as ``-N d``
    with ``d = h_b - H_2`` the secondary term would have the wrong sign: the load
    on the bogie is downward.)

    Parameters
    ----------
    car : Car
        The car's parameters.

    Returns
    -------
    dict
        ``{"car": S_c, "bogie": S_b}``, the change of each body's pitch stiffness.
    """
    secondary = car.body.mass * GRAVITY / 4.0
    primary = (car.body.mass / 2.0 + car.bogie.mass) * GRAVITY / 4.0
    H2, H1 = car.secondary.height, car.primary.height
    body = -2.0 * secondary * (car.body.height - H2)
    bogie = -secondary * (H2 - car.bogie.height) - 2.0 * primary * (car.bogie.height - H1)
    return {"car": body, "bogie": bogie}


# --------------------------------------------------------------------------- equations
def _add_spring(f, x, dx, stage, upper, arm, lower):
    """Add the forces of one vertical spring-damper to the generalized forces ``f``.

    The spring joins the point ``arm`` ahead of the upper body's CG (``upper`` =
    indices of its bounce and pitch) to the centre of the lower body (index
    ``lower``); its compression is ``z_u - arm theta_u - z_l``.
    """
    z, pitch = upper
    compression = x[z] - arm * x[pitch] - x[lower]
    rate = dx[z] - arm * dx[pitch] - dx[lower]
    push = stage.kz * compression + stage.cz * rate
    f[z] -= push
    f[pitch] += arm * push
    f[lower] += push


def _suspension_loads(car, geo, x, dx):
    """Generalized forces of the suspension on the half car (the equations above)."""
    lb, lw = car.bogie_semi_spacing, car.axle_semi_spacing
    f = np.zeros(len(DOFS))
    f[_CAR_PITCH] -= geo["car"] * x[_CAR_PITCH]
    for j, xj in enumerate((lb, -lb)):
        bogie = (_BOGIE_Z[j], _BOGIE_PITCH[j])
        f[bogie[1]] -= geo["bogie"] * x[bogie[1]]
        _add_spring(f, x, dx, car.secondary, (_CAR_Z, _CAR_PITCH), xj, bogie[0])
        for i, xw in enumerate((lw, -lw)):
            _add_spring(f, x, dx, car.primary, bogie, xw, _WHEELS[2 * j + i])
    return f


def _masses(car):
    """Half of each mass and pitch inertia, in the order of :data:`DOFS`."""
    body, bogie = car.body, car.bogie
    full = [body.mass, body.Iy] + [bogie.mass, bogie.Iy] * 2 + [car.wheelset.mass] * 4
    return np.array(full) / 2.0


def pitch_matrices(scenario: Scenario) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, stiffness and damping matrices of the half car (suspension only).

    The stiffness and damping are the columns of the suspension's generalized
    forces for unit displacements and unit velocities; the wheel-rail contacts
    are not included. The geometric stiffness of the preloads is included
    unless the scenario's ``geometric_stiffness`` is off.

    Parameters
    ----------
    scenario : Scenario
        A 3-D scenario (one car).

    Returns
    -------
    tuple of numpy.ndarray
        ``(M, K, C)``, each ``10 x 10`` in the order of :data:`DOFS`.
    """
    car = _car(scenario)
    geo = preload_pitch_stiffness(car)
    if not getattr(scenario, "geometric_stiffness", True):
        geo = dict.fromkeys(geo, 0.0)
    n = len(DOFS)
    unit, zero = np.eye(n), np.zeros(n)
    K = -np.column_stack([_suspension_loads(car, geo, unit[j], zero) for j in range(n)])
    C = -np.column_stack([_suspension_loads(car, geo, zero, unit[j]) for j in range(n)])
    return np.diag(_masses(car)), K, C


def pitch_frequencies(scenario: Scenario) -> np.ndarray:
    """Undamped natural frequencies (Hz) of the half car on rigid track.

    Each wheel rests on its contact spring ``k_H`` (see :func:`contact_stiffness`) on
    rigid ground.

    Parameters
    ----------
    scenario : Scenario
        A 3-D scenario (one car).

    Returns
    -------
    numpy.ndarray
        The ten frequencies, ascending.
    """
    M, K, _ = pitch_matrices(scenario)
    kH = contact_stiffness(static_wheel_load(_car(scenario)), scenario.contact)
    K = K.copy()
    K[_WHEELS, _WHEELS] += kH
    lam = eigh(K, M, eigvals_only=True)
    return np.sqrt(lam) / (2.0 * math.pi)


# --------------------------------------------------------------------------- passage
def _car(scenario):
    """The car of a one-car 3-D scenario."""
    if not isinstance(scenario.vehicle, Train) or scenario.vehicle.cars != 1:
        raise ValueError("the pitch-plane reference needs a 3-D scenario with one car")
    return scenario.vehicle.car


def _check_symmetric(scenario):
    """Refuse scenarios in which the car leaves its vertical plane."""
    if not scenario.gravity:
        raise ValueError("the pitch-plane reference needs gravity (the static loads)")
    bridge = scenario.bridge
    if not isinstance(bridge, Bridge) or scenario.with_track:
        raise ValueError("the pitch-plane reference needs the two-beam bridge without track")
    if bridge.right != bridge.left:
        raise ValueError("the pitch-plane reference needs equal right and left girders")
    irr = scenario.irregularity
    if irr is not None and irr.enabled:
        raise ValueError("the pitch-plane reference assumes a smooth track (irregularity off)")


def modal_damping_ratios(girder: Beam, omega: np.ndarray) -> np.ndarray:
    """Damping ratio of each beam mode.

    ``constant`` (the default): the girder's ratio ``zeta`` in every mode.
    ``mass``: the mass-proportional damping ``c = 2 mu zeta omega_1`` per unit
    length, whose modal ratio is ``zeta omega_1 / omega_i``.

    Parameters
    ----------
    girder : Beam
        The girder's parameters (``damping``, and ``damping_model`` if it has one).
    omega : numpy.ndarray
        Circular frequencies of the modes (rad/s), mode 1 first.

    Returns
    -------
    numpy.ndarray
        One ratio per mode.
    """
    model = getattr(girder, "damping_model", "constant")
    if model == "constant":
        return np.full(omega.shape, girder.damping)
    if model == "mass":
        return girder.damping * omega[0] / omega
    raise ValueError(f"the pitch-plane reference has no {model!r} beam damping")


@dataclass(frozen=True)
class _Beam:
    """One side's beam (girder with the rail fixed to it) in sine modes."""

    length: float
    modal_mass: float
    omega: np.ndarray  # circular frequencies (rad/s)
    zeta: np.ndarray  # damping ratio of each mode

    @classmethod
    def of(cls, scenario):
        bridge, rail = scenario.bridge, scenario.track.rail
        EI = bridge.right.EI + rail.EI
        mu = bridge.right.mu + rail.mu
        i = np.arange(1, bridge.modes + 1)
        omega = (i * np.pi / bridge.length) ** 2 * math.sqrt(EI / mu)
        zeta = modal_damping_ratios(bridge.right, omega)
        return cls(bridge.length, mu * bridge.length / 2.0, omega, zeta)

    def shapes(self, x):
        """``sin(i pi x / L)`` for each position (rows), zero off the span."""
        i = np.arange(1, self.omega.size + 1)
        on = (x > 0.0) & (x < self.length)
        return np.sin(np.outer(x, i) * np.pi / self.length) * on[:, None]


@dataclass(frozen=True)
class _Passage:
    """The half car and its beam, ready for the right-hand side."""

    inverse_mass: np.ndarray
    K: np.ndarray
    C: np.ndarray
    beam: _Beam
    wheel_x0: np.ndarray  # positions of wheelsets 1-4 at t = 0 (m)
    speed: float
    P0: float
    kH: float

    @classmethod
    def of(cls, scenario):
        car = _car(scenario)
        M, K, C = pitch_matrices(scenario)
        lb, lw = car.bogie_semi_spacing, car.axle_semi_spacing
        x0 = np.array([0.0, -2.0 * lw, -2.0 * lb, -2.0 * lb - 2.0 * lw])
        P0 = static_wheel_load(car)
        kH = contact_stiffness(P0, scenario.contact)
        return cls(1.0 / np.diag(M), K, C, _Beam.of(scenario), x0, scenario.speed, P0, kH)

    def contact_forces(self, t, x, q):
        """Wheel-rail forces (N, compression positive) and the mode shapes under the wheels."""
        phi = self.beam.shapes(self.wheel_x0 + self.speed * t)
        return self.P0 + self.kH * (x[_WHEELS] - phi @ q), phi

    def accelerations(self, t, y):
        """``(x'', q'', contact forces)`` at time ``t`` and state ``y = [x, q, x', q']``."""
        n = len(DOFS)
        m = (y.size - 2 * n) // 2
        x, q = y[:n], y[n : n + m]
        dx, dq = y[n + m : 2 * n + m], y[2 * n + m :]
        F, phi = self.contact_forces(t, x, q)
        load = -self.K @ x - self.C @ dx
        load[_WHEELS] -= F - self.P0
        b = self.beam
        ddq = phi.T @ F / b.modal_mass - 2.0 * b.zeta * b.omega * dq - b.omega**2 * q
        return load * self.inverse_mass, ddq, F

    def rhs(self, t, y):
        """State-space right-hand side."""
        ddx, ddq, _ = self.accelerations(t, y)
        half = y.size // 2
        return np.concatenate([y[half:], ddx, ddq])

    def breakpoints(self, t_end):
        """Start, end and the times at which a wheel enters or leaves the span."""
        edges = {0.0, t_end}
        for x in (0.0, self.beam.length):
            for t in (x - self.wheel_x0) / self.speed:
                if 0.0 < t < t_end:
                    edges.add(float(t))
        return sorted(edges)


def output_times(scenario: Scenario) -> np.ndarray:
    """The times (s) at which :func:`ttbis_core.simulate` stores its history.

    Parameters
    ----------
    scenario : Scenario
        Any scenario.

    Returns
    -------
    numpy.ndarray
        Every ``output_every``-th step of ``dt`` from 0 to the duration.
    """
    steps = max(int(np.ceil(scenario.duration / scenario.dt - 1e-9)), 1)
    every = scenario.output_every * scenario.dt
    return np.arange(steps // scenario.output_every + 1) * every


def _integrate(passage, n_state, t, rtol):
    """DOP853 from rest, restarted at every entry and exit of a wheel; states at ``t``."""
    state = np.zeros(n_state)
    out = np.empty((t.size, n_state))
    edges = passage.breakpoints(max(float(t.max()), 1e-12))
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        sol = solve_ivp(
            passage.rhs, (a, b), state, method="DOP853", rtol=rtol, atol=1e-16, dense_output=True
        )
        if not sol.success:
            raise RuntimeError(f"pitch-plane reference failed: {sol.message}")
        inside = (t >= a) & (t <= b)
        out[inside] = sol.sol(t[inside]).T
        state = sol.y[:, -1]
    return out


def half_car(scenario: Scenario, rtol: float = 1e-10, t: ArrayLike | None = None) -> pd.DataFrame:
    """The car's pitch plane crossing the modal beam, solved independently with DOP853.

    Parameters
    ----------
    scenario : Scenario
        One car, the two-beam bridge with equal girders, no track, no irregularity.
    rtol : float
        Relative tolerance of DOP853 (the absolute tolerance is 1e-16).
    t : array_like, optional
        Times (s); by default the output times of :func:`ttbis_core.simulate`.

    Returns
    -------
    pandas.DataFrame
        Indexed by time: the ten DOFs of :data:`DOFS` (m, rad), ``car0.bounce.acc``
        and ``car0.pitch.acc`` (m/s^2, rad/s^2), ``bridge.right.mid`` (m) and
        ``contact0.1.right`` (N).
    """
    _check_symmetric(scenario)
    passage = _Passage.of(scenario)
    t = output_times(scenario) if t is None else np.atleast_1d(np.asarray(t, dtype=float))
    n, m = len(DOFS), scenario.bridge.modes
    Y = _integrate(passage, 2 * (n + m), t, rtol)
    extra = [passage.accelerations(ti, yi) for ti, yi in zip(t, Y, strict=True)]
    columns = {name: Y[:, k] for k, name in enumerate(DOFS)}
    columns["car0.bounce.acc"] = np.array([e[0][_CAR_Z] for e in extra])
    columns["car0.pitch.acc"] = np.array([e[0][_CAR_PITCH] for e in extra])
    columns["bridge.right.mid"] = Y[:, n : n + m] @ np.sin(np.arange(1, m + 1) * np.pi / 2.0)
    columns["contact0.1.right"] = np.array([e[2][0] for e in extra])
    return pd.DataFrame(columns, index=pd.Index(t, name="time"))
