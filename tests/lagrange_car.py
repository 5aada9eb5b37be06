"""An independent Lagrangian model of one car (car body, two bogies, four wheelsets) in sympy.

It shares no code with ``ttbis_core``: it reads only the parameter values of a scenario and
derives the mass, stiffness and damping matrices about the static equilibrium from the
kinetic energy ``T``, the potential energy ``V`` and the Rayleigh dissipation function ``D``.

Axes: x forward, y right, z down; roll, pitch and yaw are right-handed rotations about x, y
and z. A point ``p`` (relative to its body's centre of gravity, CG) of a displaced body is at
``r + R p`` with ``R = Rz(yaw) Ry(pitch) Rx(roll)`` exact. Each spring-damper acts along a
fixed global axis ``e``; its elongation from the static configuration is
``delta = e . (P_lower - P_upper)``. ``V = sum (N0 delta + k delta^2 / 2) - sum m g z_CG``
with the static tension ``N0`` (negative in compression); its Hessian at rest is the
stiffness including the geometric stiffness of the preloads.
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import sympy as sp

GRAVITY = 9.81  # m/s^2, along +z
RIGID_DOFS = ("bounce", "sway", "roll", "pitch", "yaw")
WHEELSET_DOFS = ("bounce", "sway", "roll", "yaw")
AXES = {"x": 0, "y": 1, "z": 2}


# --------------------------------------------------------------------------- bodies
@dataclass(frozen=True)
class RigidBody:
    """A rigid body of the car with its generalized coordinates and velocities.

    Parameters
    ----------
    name : str
        Body name, the prefix of its DOF names (``car0``, ``bogie0.1``, ``wheelset0.3``).
    params : object
        The scenario's body parameters (``mass``, ``Ix``, ``Iy``, ``Iz``, ``height``).
    dofs : tuple of str
        The body's DOFs; the others are held at zero.
    """

    name: str
    params: object
    dofs: tuple

    @cached_property
    def q(self):
        """``{dof: coordinate symbol}``."""
        return {dof: sp.Symbol(f"{self.name}.{dof}") for dof in self.dofs}

    @cached_property
    def v(self):
        """``{dof: velocity symbol}``."""
        return {dof: sp.Symbol(f"{self.name}.{dof}'") for dof in self.dofs}

    @property
    def names(self):
        """DOF names, ``{body}.{dof}``."""
        return [f"{self.name}.{dof}" for dof in self.dofs]

    def coordinate(self, dof):
        """The coordinate of ``dof``, 0 if the body lacks it."""
        return self.q.get(dof, sp.S.Zero)

    def rate(self, dof):
        """The velocity of ``dof``, 0 if the body lacks it."""
        return self.v.get(dof, sp.S.Zero)

    def rotation(self):
        """Exact rotation matrix ``Rz(yaw) Ry(pitch) Rx(roll)``."""
        roll, pitch, yaw = (self.coordinate(d) for d in ("roll", "pitch", "yaw"))
        return sp.rot_ccw_axis3(yaw) * sp.rot_ccw_axis2(pitch) * sp.rot_ccw_axis1(roll)

    def displacement(self, point):
        """Displacement ``r + R p - p`` of the body point ``p`` from its static position."""
        p = sp.Matrix(point)
        r = sp.Matrix([0, self.coordinate("sway"), self.coordinate("bounce")])
        return r + self.rotation() * p - p

    def kinetic_energy(self):
        """``T = m |r'|^2 / 2 + w^T diag(Ix, Iy, Iz) w / 2``, ``w`` the angle rates."""
        par = self.params
        u = sp.Matrix([0, self.rate("sway"), self.rate("bounce")])
        w = sp.Matrix([self.rate(d) for d in ("roll", "pitch", "yaw")])
        inertia = sp.diag(par.Ix, par.Iy, par.Iz)
        return par.mass * u.dot(u) / 2 + (w.T * inertia * w)[0] / 2

    def gravity_potential(self):
        """``-m g z_CG`` (z down)."""
        return -self.params.mass * GRAVITY * self.coordinate("bounce")


class Rail:
    """The rigid rail: it does not move."""

    name = "rail"

    def displacement(self, point):
        """Zero displacement."""
        return sp.zeros(3, 1)


# --------------------------------------------------------------------------- elements
@dataclass(frozen=True)
class SpringDamper:
    """A linear spring-damper along a fixed global axis between two body points.

    Parameters
    ----------
    upper, lower : RigidBody or Rail
        The bodies it joins; ``delta = e . (P_lower - P_upper)``.
    upper_point, lower_point : tuple of float
        Attachment points relative to each body's CG (z down).
    axis : {"x", "y", "z"}
        Direction of action.
    k, c : float
        Stiffness and damping.
    tension : float
        Static tension ``N0`` (negative in compression).
    """

    upper: object
    lower: object
    upper_point: tuple
    lower_point: tuple
    axis: str
    k: float
    c: float
    tension: float = 0.0

    def elongation(self):
        """``delta = e . (P_lower - P_upper)`` from the static configuration, exact."""
        i = AXES[self.axis]
        lower = self.lower.displacement(self.lower_point)[i]
        upper = self.upper.displacement(self.upper_point)[i]
        return lower - upper

    def potential(self):
        """``N0 delta + k delta^2 / 2``, with ``delta`` to second order in the coordinates.

        The Hessian at rest needs no higher order of ``delta``.
        """
        delta = second_order(self.elongation())
        return self.tension * delta + self.k * delta**2 / 2

    def dissipation(self, velocity):
        """``c delta'^2 / 2`` at rest, with ``delta' = sum d delta / dq_i (0) q_i'``.

        Parameters
        ----------
        velocity : dict
            ``{coordinate symbol: velocity symbol}``.
        """
        delta = self.elongation()
        rate = sum(_at_rest(delta.diff(s)) * velocity[s] for s in delta.free_symbols)
        return self.c * rate**2 / 2


def stage(upper, lower, px, suspension, load):
    """The six spring-dampers of one suspension stage between ``upper`` and ``lower``.

    Parameters
    ----------
    upper, lower : RigidBody
        Upper and lower body; the lower body's centre is at ``x = px`` on the upper body.
    px : float
        Longitudinal offset of the lower body's centre from the upper body's CG.
    suspension : object
        The stage parameters (``kz, cz, ky, cy, kx, cx, semi_spacing, height``).
    load : float
        Compression of each vertical spring at rest (N).

    Returns
    -------
    list of SpringDamper
        Vertical and lateral elements at the stage height; longitudinal elements at each
        body's own CG height (so they act in yaw, not in pitch).
    """
    s = suspension
    upper_z = upper.params.height - s.height
    lower_z = lower.params.height - s.height
    elements = []
    for y in (s.semi_spacing, -s.semi_spacing):
        at_stage = ((px, y, upper_z), (0.0, y, lower_z))
        at_cg = ((px, y, 0.0), (0.0, y, 0.0))
        elements += [
            SpringDamper(upper, lower, *at_stage, "z", s.kz, s.cz, tension=-load),
            SpringDamper(upper, lower, *at_stage, "y", s.ky, s.cy),
            SpringDamper(upper, lower, *at_cg, "x", s.kx, s.cx),
        ]
    return elements


def wheel_rail_stiffness(contact, load):
    """Vertical contact stiffness: linearised Hertz ``1.5 P0^(1/3) / G`` unless given.

    Parameters
    ----------
    contact : object
        The scenario's contact parameters.
    load : float
        Static wheel load ``P0`` (N).

    Returns
    -------
    float
    """
    if contact.stiffness > 0:
        return contact.stiffness
    G = contact.hertz_G * contact.wheel_radius**-0.149
    return 1.5 * load ** (1.0 / 3.0) / G


def wheel_rail(wheelset, car, contact, load):
    """Vertical (preloaded) and lateral springs from each wheel's rail-level point to the rail."""
    k_vertical = wheel_rail_stiffness(contact, load)
    elements = []
    for y in (car.contact_semi_spacing, -car.contact_semi_spacing):
        point = (0.0, y, wheelset.params.height)
        elements += [
            SpringDamper(wheelset, Rail(), point, point, "z", k_vertical, 0.0, tension=-load),
            SpringDamper(wheelset, Rail(), point, point, "y", contact.lateral_stiffness, 0.0),
        ]
    return elements


# --------------------------------------------------------------------------- the car
def car_bodies(car):
    """Car body, bogie 1 and its wheelsets 1, 2, bogie 2 and its wheelsets 3, 4."""
    bodies = [RigidBody("car0", car.body, RIGID_DOFS)]
    for b in (1, 2):
        bodies.append(RigidBody(f"bogie0.{b}", car.bogie, RIGID_DOFS))
        for w in (2 * b - 1, 2 * b):
            bodies.append(RigidBody(f"wheelset0.{w}", car.wheelset, WHEELSET_DOFS))
    return bodies


def static_loads(car):
    """Compression of a secondary spring, a primary spring and a wheel-rail contact (N)."""
    body, bogie, wheelset = car.body.mass, car.bogie.mass, car.wheelset.mass
    secondary = body * GRAVITY / 4
    primary = (body / 2 + bogie) * GRAVITY / 4
    wheel = (body + 2 * bogie + 4 * wheelset) * GRAVITY / 8
    return secondary, primary, wheel


def car_elements(scenario, bodies):
    """Every spring-damper of the car and its wheel-rail contacts."""
    car = scenario.vehicle.car
    by_name = {b.name: b for b in bodies}
    secondary, primary, wheel = static_loads(car)
    lb, lw = car.bogie_semi_spacing, car.axle_semi_spacing
    elements = []
    for b, xb in ((1, lb), (2, -lb)):
        bogie = by_name[f"bogie0.{b}"]
        elements += stage(by_name["car0"], bogie, xb, car.secondary, secondary)
        for w, xw in ((2 * b - 1, lw), (2 * b, -lw)):
            wheelset = by_name[f"wheelset0.{w}"]
            elements += stage(bogie, wheelset, xw, car.primary, primary)
            elements += wheel_rail(wheelset, car, scenario.contact, wheel)
    return elements


# --------------------------------------------------------------------------- derivation
def _at_rest(expr):
    """``expr`` with every symbol set to zero."""
    return expr.xreplace(dict.fromkeys(expr.free_symbols, 0))


def second_order(expr):
    """The second-order Taylor polynomial of ``expr`` about zero in all its symbols."""
    symbols = sorted(expr.free_symbols, key=str)
    poly = _at_rest(expr)
    for i, a in enumerate(symbols):
        da = expr.diff(a)
        poly += _at_rest(da) * a
        for b in symbols[i:]:
            weight = sp.Rational(1, 2) if a == b else 1
            poly += weight * _at_rest(da.diff(b)) * a * b
    return poly


def taylor_at_rest(expr, symbols):
    """Gradient and Hessian at zero of the polynomial ``expr`` in ``symbols``.

    Parameters
    ----------
    expr : sympy.Expr
        A polynomial in ``symbols`` with numeric coefficients.
    symbols : list of sympy.Symbol

    Returns
    -------
    gradient : numpy.ndarray
    hessian : numpy.ndarray
    """
    n = len(symbols)
    gradient, hessian = np.zeros(n), np.zeros((n, n))
    for monomial, coeff in sp.Poly(expr, *symbols).terms():
        factors = [i for i, power in enumerate(monomial) for _ in range(power)]
        if len(factors) == 1:
            gradient[factors[0]] += float(coeff)
        elif len(factors) == 2 and factors[0] == factors[1]:
            hessian[factors[0], factors[0]] += 2.0 * float(coeff)
        elif len(factors) == 2:
            hessian[factors[0], factors[1]] += float(coeff)
            hessian[factors[1], factors[0]] += float(coeff)
    return gradient, hessian


@dataclass(frozen=True)
class CarMatrices:
    """The derived linear model of one car, in the DOF order of ``names``."""

    names: list
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    gradient: np.ndarray  # dV/dq at rest: zero in static equilibrium


def derive(scenario):
    """Mass, stiffness and damping of the scenario's car by Lagrange's equations.

    Parameters
    ----------
    scenario : ttbis_core.params.Scenario
        A 3-D case; only its ``vehicle.car`` and ``contact`` parameter values are read.

    Returns
    -------
    CarMatrices
        ``M``, ``K``, ``C``: the Hessians of ``T`` and ``D`` in the velocities and of
        ``V`` in the coordinates, at rest; ``gradient`` is ``dV/dq`` at rest.
    """
    bodies = car_bodies(scenario.vehicle.car)
    q = [s for b in bodies for s in b.q.values()]
    v = [s for b in bodies for s in b.v.values()]
    velocity = dict(zip(q, v, strict=True))
    elements = car_elements(scenario, bodies)
    V = sp.Add(*(e.potential() for e in elements), *(b.gravity_potential() for b in bodies))
    T = sp.Add(*(b.kinetic_energy() for b in bodies))
    D = sp.Add(*(e.dissipation(velocity) for e in elements if e.c != 0))
    gradient, K = taylor_at_rest(V, q)
    return CarMatrices(
        names=[n for b in bodies for n in b.names],
        mass=taylor_at_rest(T, v)[1],
        stiffness=K,
        damping=taylor_at_rest(D, v)[1],
        gradient=gradient,
    )
