"""The lateral rail profiles on the discrete track against an independent reference.

The reference shares no code with ``ttbis_core``'s vehicle or line: the car's mass, damping
and stiffness come from the Lagrangian model of ``tests/lagrange_car.py`` (sympy, from the
parameter values only), the rails are rigid, each wheel's lateral spring is anchored at its
rail's lateral profile (the generalized force ``k r_y(x) d(delta)/dq`` of the spring's own
elongation ``delta``), the profile is the sum of sines written here with the fade-in of its
definition (``w = (1 - cos(pi x / ramp)) / 2`` over the first ``ramp`` metres), and SciPy's
DOP853 integrates it. The model runs the discrete track made very stiff (pads, ballast and
subgrade x 100 beyond the reference's, girders x 1e4, rails x 100 in bending), so that its
rails hardly move; it reads the same profile from a measured CSV sampled every 2 cm.

Measured, 0.6 s at 300 km/h, as fractions of the reference's peaks: car body sway, roll and
yaw 4.0e-5 / 4.2e-5 / 1.0e-5; the wheels' lateral forces at most 8.0e-4 at the model's
1e-4 s (4.7e-4 at 5e-5 s, 3.9e-4 at 2.5e-5 s: the rest, like the car body's 3.4e-5, is the
very stiff line's remaining vertical flexibility, which rolls the wheelsets). The bounds are
about three times these.
"""

import math
import warnings

import numpy as np
import pytest
from lagrange_car import Rail, car_bodies, car_elements, derive
from scipy.integrate import solve_ivp
from test_discrete_lateral import LEFT, RIGHT, VERY_STIFF, _frame, _profile_file

import ttbis_core as tt

RUN = {"duration": 0.6, "output_every": 1}
CAR = ("car0.sway", "car0.roll", "car0.yaw")
AXLES = range(1, 5)
SIDES = ("right", "left")


def _fade(x, ramp):
    s = np.clip(np.asarray(x) / ramp, 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(math.pi * s)


def _lateral_springs(scenario, names):
    """Per wheel ``(axle, side)``: ``d u / d q`` of its lateral spring's rail-level point.

    From the Lagrangian model's own element: its elongation ``delta = r_y - u`` (rail
    minus wheel point), differentiated at rest.
    """
    bodies = car_bodies(scenario.vehicle.car)
    symbols = {name: s for b in bodies for name, s in zip(b.names, b.q.values(), strict=True)}
    rows = {}
    for e in car_elements(scenario, bodies):
        if not (isinstance(e.lower, Rail) and e.axis == "y"):
            continue
        axle = int(e.upper.name.rsplit(".", 1)[1])
        side = "right" if e.upper_point[1] > 0 else "left"  # y to the right
        delta = e.elongation()
        rows[(axle, side)] = np.array(
            [
                -float(delta.diff(symbols[n]).subs(dict.fromkeys(delta.free_symbols, 0)))
                for n in names
            ]
        )
    assert sorted(rows) == sorted((a, s) for a in AXLES for s in SIDES)
    return rows


def _reference(scenario, t):
    """Sway, roll, yaw and the wheels' lateral forces of the car on rigid profiled rails."""
    car = derive(scenario)
    names = car.names
    assert np.max(np.abs(car.gradient)) < 1e-6  # the Lagrangian car at rest in equilibrium
    rows = _lateral_springs(scenario, names)
    k = scenario.contact.lateral_stiffness
    ramp, v = scenario.irregularity.ramp, scenario.speed
    lb, lw = scenario.vehicle.car.bogie_semi_spacing, scenario.vehicle.car.axle_semi_spacing
    behind = {1: 0.0, 2: 2 * lw, 3: 2 * lb, 4: 2 * lb + 2 * lw}  # behind the first axle (m)
    profile = {"right": RIGHT, "left": LEFT}

    def r_y(a, side, time):
        x = v * time - behind[a]
        return profile[side](x) * _fade(x, ramp)

    M, C, K = car.mass, car.damping, car.stiffness  # the lateral springs are in K
    Minv = np.linalg.inv(M)
    n = len(names)

    def rhs(time, state):
        q, dq = state[:n], state[n:]
        load = sum(k * rows[(a, s)] * r_y(a, s, time) for a in AXLES for s in SIDES)
        return np.concatenate([dq, Minv @ (load - C @ dq - K @ q)])

    sol = solve_ivp(rhs, (0.0, t[-1]), np.zeros(2 * n), "DOP853", t_eval=t, rtol=1e-10, atol=1e-14)
    assert sol.success
    q = sol.y[:n]
    out = {name: q[names.index(name)] for name in CAR}
    for a in AXLES:
        for side in SIDES:
            u = rows[(a, side)] @ q
            out[f"contact0.{a}.{side}.lateral"] = -k * (u - r_y(a, side, t))
    return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    path = tmp_path_factory.mktemp("lateral") / "profile.csv"
    profile = _profile_file(path, RIGHT, LEFT)
    frame = _frame({**RUN, **VERY_STIFF, **profile}, x_start=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenario = tt.load_case("discrete", {**RUN, **VERY_STIFF, **profile})
    t = np.arange(len(frame)) * scenario.dt * scenario.output_every
    return frame, _reference(scenario, t)


def test_the_car_body_moves_as_on_rigid_profiled_rails(runs):
    frame, reference = runs
    for name in CAR:
        peak = np.max(np.abs(reference[name]))
        assert peak > 0
        off = np.max(np.abs(frame[name].to_numpy() - reference[name])) / peak
        assert off < 1.5e-4, (name, off)


def test_the_wheels_lateral_forces_are_the_references(runs):
    frame, reference = runs
    for a in AXLES:
        for side in SIDES:
            name = f"contact0.{a}.{side}.lateral"
            peak = np.max(np.abs(reference[name]))
            off = np.max(np.abs(frame[name].to_numpy() - reference[name])) / peak
            assert off < 2.5e-3, (name, off)
