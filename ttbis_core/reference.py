"""Independent reference solutions for the validation cases.

Everything here is written from the governing equations directly, without the
assembler or the compiled kernel, so that a test comparing the model with these
functions compares two independent implementations of the same mechanics:

* :func:`fryba_midspan`: the closed-form response of a simply supported beam in
  sine modes to a constant force crossing it (Fryba 1972), undamped or with the
  model's modal damping, including the free vibration after the force has left;
* :func:`sprung_mass`: Biggs' one-axle sprung mass on the modal beam, integrated
  with SciPy's DOP853 at a tight tolerance;
* :func:`rigid_beam`: Yang & Wu's two-axle suspended rigid beam (bounce and
  pitch), likewise;
* :func:`static_midspan`: the static influence line of the mid-span deflection
  (exact, or as the truncated sine series the modal model converges to);
* :func:`moving_force_amplification`: the dynamic amplification of the moving
  force, peak mid-span deflection over the static one.

Conventions are the model's: ``z`` downward positive, ``w(x, t) = sum_i sin(i pi
x / L) q_i(t)`` with modal mass ``mu L / 2``, modal damping ``2 zeta omega_i``
times the modal mass, vehicle DOFs measured from static equilibrium on rigid
ground, contact force ``F = P0 + k delta + c d(delta)/dt`` (compression
positive) with ``delta`` the vehicle displacement at the axle minus the beam's
under it, and ``d(delta)/dt`` including the convective part ``v dw/dx``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp

from .params import Bridge, MovingForce, RigidBeamVehicle, Span, SprungMass

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .params import Scenario

GRAVITY = 9.81  # m/s^2, the value the model uses

__all__ = [
    "GRAVITY",
    "fryba_midspan",
    "moving_force_amplification",
    "output_times",
    "rigid_beam",
    "sprung_mass",
    "static_midspan",
]


# --------------------------------------------------------------------------- helpers
def output_times(scenario: Scenario) -> np.ndarray:
    """Times (s) at which :func:`ttbis_core.simulate` stores the history of ``scenario``.

    Parameters
    ----------
    scenario : Scenario
        Any scenario.

    Returns
    -------
    numpy.ndarray
        ``0, every * dt, 2 * every * dt, ...`` up to the end of the run.
    """
    steps = max(int(np.ceil(scenario.duration / scenario.dt - 1e-9)), 1)
    every = scenario.output_every
    return np.arange(steps // every + 1) * every * scenario.dt


def _span(scenario):
    """The single span of a 2-D scenario."""
    if not isinstance(scenario.bridge, Span):
        raise ValueError("this reference solution needs a single-span (2-D) scenario")
    return scenario.bridge


def _modal_constants(span):
    """Mode numbers, modal mass, circular frequencies and damping ratio of a span."""
    j = np.arange(1, span.modes + 1)
    omega = (j * np.pi / span.length) ** 2 * math.sqrt(span.EI / span.mu)
    return j, span.mu * span.length / 2.0, omega, span.damping


def _midspan_shape(modes):
    """``sin(i pi / 2)`` for ``i = 1..modes``."""
    return np.sin(np.arange(1, modes + 1) * np.pi / 2.0)


def _no_irregularity(scenario):
    irr = scenario.irregularity
    if irr is not None and irr.enabled:
        raise ValueError("the reference solutions assume a smooth track (irregularity off)")


def _times(scenario, t):
    return output_times(scenario) if t is None else np.atleast_1d(np.asarray(t, dtype=float))


# --------------------------------------------------------------------------- moving force
def _forced_mode(A, omega, Omega, zeta, t):
    """``q`` and ``q'`` of ``q'' + 2 zeta omega q' + omega^2 q = A sin(Omega t)`` from rest."""
    if zeta == 0.0 and abs(omega**2 - Omega**2) <= 1e-12 * omega**2:
        # undamped resonance: the limit of Fryba's formula
        q = A / (2.0 * omega**2) * (np.sin(omega * t) - omega * t * np.cos(omega * t))
        dq = A / 2.0 * t * np.sin(omega * t)
        return q, dq
    det = (omega**2 - Omega**2) ** 2 + (2.0 * zeta * omega * Omega) ** 2
    B = A * (omega**2 - Omega**2) / det
    D = -2.0 * zeta * omega * Omega * A / det
    wd = omega * math.sqrt(1.0 - zeta**2)
    c1 = -D
    c2 = (zeta * omega * c1 - B * Omega) / wd
    decay = np.exp(-zeta * omega * t)
    cos_d, sin_d = np.cos(wd * t), np.sin(wd * t)
    q = B * np.sin(Omega * t) + D * np.cos(Omega * t) + decay * (c1 * cos_d + c2 * sin_d)
    dq = (
        B * Omega * np.cos(Omega * t)
        - D * Omega * np.sin(Omega * t)
        + decay * ((wd * c2 - zeta * omega * c1) * cos_d - (wd * c1 + zeta * omega * c2) * sin_d)
    )
    return q, dq


def _free_mode(q1, dq1, omega, zeta, tau):
    """Free damped vibration ``tau`` seconds after the state ``(q1, dq1)``."""
    wd = omega * math.sqrt(1.0 - zeta**2)
    decay = np.exp(-zeta * omega * tau)
    return decay * (q1 * np.cos(wd * tau) + (dq1 + zeta * omega * q1) / wd * np.sin(wd * tau))


def fryba_modal(scenario: Scenario, t: ArrayLike | None = None) -> np.ndarray:
    """Modal coordinates ``q_i(t)`` of the moving-force case, in closed form.

    While the force ``P`` is on the span (``0 <= t <= L / v``), each mode obeys
    ``(mu L / 2) (q'' + 2 zeta w q' + w^2 q) = P sin(W t)`` with ``W = i pi v / L``;
    undamped this is Fryba's ``q_i = (2 P / (mu L)) / (w^2 - W^2) (sin W t -
    (W / w) sin w t)``. After the force has left the span, each mode vibrates
    freely from its state at ``t = L / v``.

    Parameters
    ----------
    scenario : Scenario
        A moving-force scenario (single span, :class:`~ttbis_core.params.MovingForce`).
    t : array_like, optional
        Times (s); by default the output times of :func:`ttbis_core.simulate`.

    Returns
    -------
    numpy.ndarray
        Shape ``(len(t), modes)``.
    """
    span = _span(scenario)
    if not isinstance(scenario.vehicle, MovingForce):
        raise ValueError("fryba_modal needs a moving-force scenario")
    t = _times(scenario, t)
    j, m, omega, zeta = _modal_constants(span)
    A = scenario.vehicle.force / m
    t_exit = span.length / scenario.speed
    out = np.empty((t.size, span.modes))
    on = t <= t_exit
    for i in range(span.modes):
        Omega = j[i] * np.pi * scenario.speed / span.length
        q, _ = _forced_mode(A, omega[i], Omega, zeta, t[on])
        q1, dq1 = _forced_mode(A, omega[i], Omega, zeta, np.array([t_exit]))
        out[on, i] = q
        out[~on, i] = _free_mode(q1[0], dq1[0], omega[i], zeta, t[~on] - t_exit)
    return out


def fryba_midspan(scenario: Scenario, t: ArrayLike | None = None) -> np.ndarray:
    """Mid-span deflection (m, downward) of a beam crossed by a constant force.

    Closed form with the scenario's number of modes (see :func:`fryba_modal`),
    valid for all ``t >= 0``: forced while the force is on the span, free
    vibration afterwards. The force acts whether or not gravity is on, as in
    the model.

    Parameters
    ----------
    scenario : Scenario
        A moving-force scenario.
    t : array_like, optional
        Times (s); by default the output times of :func:`ttbis_core.simulate`.

    Returns
    -------
    numpy.ndarray
        The deflection at each time.
    """
    q = fryba_modal(scenario, t)
    return q @ _midspan_shape(q.shape[1])


def moving_force_amplification(
    scenario: Scenario, speeds: ArrayLike, samples: int = 4001
) -> np.ndarray:
    """Dynamic amplification of the moving force: peak over static mid-span deflection.

    The peak is taken over the forced phase and the free vibration until the
    force has left plus one period of the first mode, on ``samples`` points.

    Parameters
    ----------
    scenario : Scenario
        A moving-force scenario.
    speeds : array_like
        Speeds (m/s).
    samples : int
        Time samples per speed.

    Returns
    -------
    numpy.ndarray
        ``max |w(L/2, t)| / (P L^3 / (48 EI))`` for each speed.
    """
    from dataclasses import replace

    span = _span(scenario)
    static = scenario.vehicle.force * span.length**3 / (48.0 * span.EI)
    period = 2.0 * span.length**2 / math.pi / math.sqrt(span.EI / span.mu)
    out = []
    for v in np.atleast_1d(speeds):
        sc = replace(scenario, speed=float(v))
        t = np.linspace(0.0, span.length / v + period, samples)
        out.append(np.max(np.abs(fryba_midspan(sc, t))) / static)
    return np.array(out)


# --------------------------------------------------------------------------- statics
def beam_rigidity(scenario: Scenario, side: str = "right") -> float:
    """Flexural rigidity (N m^2) of the beam whose static deflection the loads cause.

    Parameters
    ----------
    scenario : Scenario
        A single-span or a two-beam scenario.
    side : str
        ``"right"`` or ``"left"`` girder of a two-beam bridge (ignored for a single span).

    Returns
    -------
    float
        The single span's ``EI``; for the two-beam bridge, the girder's under ``side``
        plus the rail's without track (the rail is fixed to the girder), the girder's
        alone with track (the rail's own bending, about 3e-4 of the girder's, is
        neglected: the layers pass the loads on to the girder).

    Raises
    ------
    ValueError
        For a bridge of another type.
    """
    bridge = scenario.bridge
    if isinstance(bridge, Span):
        return bridge.EI
    if not isinstance(bridge, Bridge):
        raise ValueError(f"unknown bridge type {type(bridge).__name__}")
    EI = getattr(bridge, side).EI
    if not scenario.with_track:
        EI += scenario.track.rail.EI
    return EI


def static_midspan(
    scenario: Scenario,
    loads_positions: Iterable[tuple[float, float]],
    side: str = "right",
    modes: int | None = None,
) -> float:
    """Static mid-span deflection (m, downward) of the span under point loads.

    Uses the influence line ``P x (3 L^2 - 4 x^2) / (48 EI)`` for ``x <= L / 2``
    (mirrored for ``x > L / 2``); a load off the span (``x <= 0`` or ``x >= L``)
    contributes nothing. With ``modes`` given, returns instead the sum of the
    first ``modes`` terms of its sine series, ``sum_i 2 P sin(i pi x / L) sin(i pi
    / 2) / (EI (i pi / L)^4 L)``: what a modal model with that many modes gives
    statically.

    Parameters
    ----------
    scenario : Scenario
        Supplies the span length and the rigidity (see :func:`beam_rigidity`).
    loads_positions : iterable of (float, float)
        ``(P, x)`` pairs: load (N, downward) and position from the left support (m).
    side : str
        ``"right"`` or ``"left"`` beam of a two-beam bridge.
    modes : int, optional
        Number of sine terms; ``None`` for the exact influence line.

    Returns
    -------
    float
    """
    L = scenario.bridge.length
    EI = beam_rigidity(scenario, side)
    total = 0.0
    for P, x in loads_positions:
        if not 0.0 < x < L:
            continue
        if modes is None:
            a = min(x, L - x)
            total += P * a * (3.0 * L**2 - 4.0 * a**2) / (48.0 * EI)
        else:
            i = np.arange(1, modes + 1)
            k4 = (i * np.pi / L) ** 4
            terms = 2.0 * P * np.sin(i * np.pi * x / L) * np.sin(i * np.pi / 2.0) / (EI * k4 * L)
            total += float(np.sum(terms))
    return total


# --------------------------------------------------------------------------- sprung vehicles
class _ModalBeam:
    """The span's modal equations, written out for the hand-made right-hand sides."""

    def __init__(self, span):
        self.L = span.length
        self.n = span.modes
        _, self.m, self.omega, zeta = _modal_constants(span)
        self.c = 2.0 * zeta * self.omega  # per unit modal mass
        self.i = np.arange(1, self.n + 1)

    def shapes(self, x):
        """``sin(i pi x / L)`` and its x-derivative; zeros off the span."""
        if not 0.0 < x < self.L:
            return np.zeros(self.n), np.zeros(self.n)
        k = self.i * np.pi / self.L
        return np.sin(k * x), k * np.cos(k * x)

    def accelerations(self, q, dq, load):
        """``q''`` under generalized loads ``load`` (N)."""
        return load / self.m - self.c * dq - self.omega**2 * q


def _breakpoints(x0s, L, v, t_end):
    """Times at which an axle enters or leaves the span, inside ``(0, t_end)``."""
    times = {0.0, t_end}
    for x0 in x0s:
        for x in (0.0, L):
            t = (x - x0) / v
            if 0.0 < t < t_end:
                times.add(t)
    return sorted(times)


def _piecewise_solve(fun, n_state, x0s, scenario, t, rtol):
    """Integrate ``fun`` from rest, restarting at every entry and exit of an axle."""
    L, v = scenario.bridge.length, scenario.speed
    t_end = max(float(np.max(t)), 1e-12)
    edges = _breakpoints(x0s, L, v, t_end)
    state = np.zeros(n_state)
    out = np.empty((t.size, n_state))
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        sol = solve_ivp(
            fun, (a, b), state, method="DOP853", rtol=rtol, atol=1e-16, dense_output=True
        )
        if not sol.success:
            raise RuntimeError(f"reference integration failed: {sol.message}")
        inside = (t >= a) & (t <= b)
        if inside.any():
            out[inside] = sol.sol(t[inside]).T
        state = sol.y[:, -1]
    return out


def _contact_force(P0, k, c, u, du, beam, q, dq, x, v, convective=True):
    """Contact force and the mode shapes under the axle."""
    phi, dphi = beam.shapes(x)
    delta = u - phi @ q
    ddelta = du - phi @ dq - (v * (dphi @ q) if convective else 0.0)
    return P0 + k * delta + c * ddelta, phi


def _frame(t, columns):
    return pd.DataFrame(columns, index=pd.Index(t, name="time"))


def sprung_mass(
    scenario: Scenario,
    rtol: float = 1e-10,
    t: ArrayLike | None = None,
    convective: bool = True,
) -> pd.DataFrame:
    """Biggs' sprung mass crossing the modal beam, solved independently with DOP853.

    The equations, written by hand from the model's definitions: beam modes
    ``(mu L / 2)(q_i'' + 2 zeta w_i q_i' + w_i^2 q_i) = sin(i pi x / L) F`` while
    the axle is on the span (``x = v t``); mass ``m z'' = P0 - F`` with ``z`` from
    its static equilibrium on rigid ground, ``F = P0 + k (z - w) + c (z' - w_t - v
    w_x)`` and ``P0 = m g`` (0 without gravity). The wheel is massless.

    Parameters
    ----------
    scenario : Scenario
        A sprung-mass scenario (``load_case("biggs")``).
    rtol : float
        Relative tolerance of DOP853 (the absolute tolerance is 1e-16).
    t : array_like, optional
        Times (s); by default the output times of :func:`ttbis_core.simulate`.
    convective : bool
        Keep the convective part ``v w_x`` of the damper's relative velocity (as
        the model does); False drops it, to show that it matters.

    Returns
    -------
    pandas.DataFrame
        Indexed by time, columns ``bridge.mid``, ``vehicle.bounce``,
        ``vehicle.bounce.acc``, ``contact.1``.
    """
    span = _span(scenario)
    veh = scenario.vehicle
    if not isinstance(veh, SprungMass):
        raise ValueError("sprung_mass needs a sprung-mass scenario")
    _no_irregularity(scenario)
    beam = _ModalBeam(span)
    v, n = scenario.speed, span.modes
    P0 = veh.mass * GRAVITY if scenario.gravity else 0.0

    def forces(time, y):
        q, z, dq, dz = y[:n], y[n], y[n + 1 : 2 * n + 1], y[2 * n + 1]
        F, phi = _contact_force(P0, veh.k, veh.c, z, dz, beam, q, dq, v * time, v, convective)
        return F, beam.accelerations(q, dq, phi * F), (P0 - F) / veh.mass

    def fun(time, y):
        _, ddq, ddz = forces(time, y)
        return np.concatenate([y[n + 1 :], ddq, [ddz]])

    t = _times(scenario, t)
    Y = _piecewise_solve(fun, 2 * n + 2, [0.0], scenario, t, rtol)
    extra = np.array([forces(ti, yi)[::2] for ti, yi in zip(t, Y, strict=True)])
    return _frame(
        t,
        {
            "bridge.mid": Y[:, :n] @ _midspan_shape(n),
            "vehicle.bounce": Y[:, n],
            "vehicle.bounce.acc": extra[:, 1],
            "contact.1": extra[:, 0],
        },
    )


def rigid_beam(
    scenario: Scenario,
    rtol: float = 1e-10,
    t: ArrayLike | None = None,
    convective: bool = True,
) -> pd.DataFrame:
    """Yang & Wu's two-axle suspended rigid beam, solved independently with DOP853.

    Bounce ``z`` (down) and pitch ``theta`` (nose up) of a rigid beam of mass
    ``m`` and pitch inertia ``I`` on two axle suspensions ``d`` apart. The front
    axle starts at the bridge entrance (``x_1 = v t``), the rear one ``d`` behind
    it (``x_2 = v t - d``). With ``u_1 = z - theta d / 2``, ``u_2 = z + theta d /
    2`` and ``F_c = P0 / 2 + k (u_c - w(x_c)) + c (u_c' - w_t(x_c) - v w_x(x_c))``:
    ``m z'' = P0 - F_1 - F_2``, ``I theta'' = (d / 2)(F_1 - F_2)`` and each beam mode
    is loaded by ``sum_c sin(i pi x_c / L) F_c``; ``P0 = m g`` (0 without gravity).

    Parameters
    ----------
    scenario : Scenario
        A rigid-beam scenario (``load_case("yang-wu")``).
    rtol : float
        Relative tolerance of DOP853 (the absolute tolerance is 1e-16).
    t : array_like, optional
        Times (s); by default the output times of :func:`ttbis_core.simulate`.
    convective : bool
        Keep the convective part ``v w_x`` of the dampers' relative velocity (as
        the model does); False drops it, to show that it matters.

    Returns
    -------
    pandas.DataFrame
        Indexed by time, columns ``bridge.mid``, ``vehicle.bounce``,
        ``vehicle.pitch``, ``vehicle.bounce.acc``, ``vehicle.pitch.acc``,
        ``contact.1``, ``contact.2``.
    """
    span = _span(scenario)
    veh = scenario.vehicle
    if not isinstance(veh, RigidBeamVehicle):
        raise ValueError("rigid_beam needs a rigid-beam scenario")
    _no_irregularity(scenario)
    beam = _ModalBeam(span)
    v, n, half = scenario.speed, span.modes, veh.axle_spacing / 2.0
    P0 = veh.mass * GRAVITY if scenario.gravity else 0.0
    arms = (half, -half)  # front, rear: position ahead of the centre
    x0s = (0.0, -veh.axle_spacing)

    def forces(time, y):
        q, z, th = y[:n], y[n], y[n + 1]
        dq, dz, dth = y[n + 2 : 2 * n + 2], y[2 * n + 2], y[2 * n + 3]
        F, load = np.empty(2), np.zeros(n)
        for a in range(2):
            u, du = z - arms[a] * th, dz - arms[a] * dth
            x = x0s[a] + v * time
            F[a], phi = _contact_force(P0 / 2.0, veh.k, veh.c, u, du, beam, q, dq, x, v, convective)
            load += phi * F[a]
        ddz = (P0 - F.sum()) / veh.mass
        ddth = (arms[0] * F[0] + arms[1] * F[1]) / veh.pitch_inertia
        return F, beam.accelerations(q, dq, load), ddz, ddth

    def fun(time, y):
        _, ddq, ddz, ddth = forces(time, y)
        return np.concatenate([y[n + 2 :], ddq, [ddz, ddth]])

    t = _times(scenario, t)
    Y = _piecewise_solve(fun, 2 * n + 4, x0s, scenario, t, rtol)
    extra = [forces(ti, yi) for ti, yi in zip(t, Y, strict=True)]
    F = np.array([e[0] for e in extra])
    return _frame(
        t,
        {
            "bridge.mid": Y[:, :n] @ _midspan_shape(n),
            "vehicle.bounce": Y[:, n],
            "vehicle.pitch": Y[:, n + 1],
            "vehicle.bounce.acc": np.array([e[2] for e in extra]),
            "vehicle.pitch.acc": np.array([e[3] for e in extra]),
            "contact.1": F[:, 0],
            "contact.2": F[:, 1],
        },
    )
