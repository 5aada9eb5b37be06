"""The rails' lateral profiles on the discrete track (laterally rigid rails).

Each wheel's lateral spring (``contact.lateral = "spring"``) is anchored at its rail's lateral
profile ``r_y(x_c)``: a load ``g_c r_y`` on the vehicle, as in the paper model's kernel. What
is shown (measured on this machine, the numbers in each test):

* a shift of the whole track by ``d`` shifts the standing car by ``d`` and loads no wheel
  (1e-11 of ``d``); on lateral profiles the crawling car starts in its static state: the
  static solution at ``t = 0`` holds the lateral profile, nothing jumps;
* Newton's law on the outputs: the wheels' lateral forces sum to the vehicle's lateral inertia
  force at every step (4e-11 of its peak, fra-5);
* with a very stiff line the car body's sway, roll and yaw and the wheels' lateral forces are
  those of the same car on rigid rails integrated by the paper model's RK4 (2e-5 and 3e-4 of
  their peaks); on the reference track the vertical flexibility changes the roll (8 %);
* lateral profiles alone leave bounce, pitch and each wheelset's total vertical contact force
  at their smooth-rail values, and mirroring them mirrors sway, roll and yaw;
* a standard spectrum runs at the defaults, its car-body lateral acceleration converged.
"""

from __future__ import annotations

import importlib
import warnings
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

import ttbis_core as tt
from ttbis_core.coupled import CoupledSystem, integrate
from ttbis_core.coupled.system import rigid_variant

simulate_module = importlib.import_module("ttbis_core.simulate")

#: a coarse, short run for the tests that are not about convergence
COARSE = {"track.elements_per_spacing": 1, "dt": 2e-4, "output_every": 1}
SPECTRUM = {"irregularity.spectrum": "fra-5"}
BODIES = ("car0", "bogie0.1", "bogie0.2", *(f"wheelset0.{i}" for i in range(1, 5)))
AXLES = range(1, 5)
LATERAL = [f"contact0.{a}.{s}.lateral" for a in AXLES for s in ("right", "left")]


def _frame(overrides, x_start=None):
    """The history of a run of the case ``discrete`` (its first axle at ``x_start``)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the very stiff line's unusual values
        sc = tt.load_case("discrete", overrides)
        system = CoupledSystem(sc, x_start=x_start)
        _, (Y, *_), _ = integrate(sc, system=system)
    return pd.DataFrame(Y, columns=system.channels)


def _peak(x):
    return float(np.max(np.abs(np.asarray(x))))


def _profile_file(path, lateral_right, lateral_left, x=None):
    """A measured profile with zero vertical rails and the given lateral ones (m)."""
    x = np.arange(-40.0, 120.0, 0.02) if x is None else x
    table = {
        "x": x,
        "vertical.right": 0.0 * x,
        "vertical.left": 0.0 * x,
        "lateral.right": lateral_right(x),
        "lateral.left": lateral_left(x),
    }
    pd.DataFrame(table).to_csv(path, index=False)
    return {"irregularity.spectrum": "measured", "irregularity.measured_file": str(path)}


def _flat(path):
    """Smooth rails as a measured profile: the lateral profiles sampled, all zero."""
    return _profile_file(path / "flat.csv", lambda x: 0 * x, lambda x: 0 * x)


def _sines(amplitudes, wavelengths, phase):
    def profile(x):
        return sum(
            a * np.sin(2 * np.pi * x / w + phase * j)
            for j, (a, w) in enumerate(zip(amplitudes, wavelengths, strict=True))
        )

    return profile


#: lateral profiles of the right and left rails (m): sums of sines, 3.5 and 3.1 mm at most
RIGHT = _sines((2e-3, 1e-3, 0.5e-3), (25.0, 11.0, 4.0), 0.3)
LEFT = _sines((1.5e-3, 1.2e-3, 0.4e-3), (30.0, 9.0, 5.0), 1.1)
AMPLITUDE = 3.5e-3


def _masses(scenario):
    car = scenario.vehicle.car
    return {
        "car0": car.body.mass,
        **{f"bogie0.{i}": car.bogie.mass for i in (1, 2)},
        **{f"wheelset0.{i}": car.wheelset.mass for i in AXLES},
    }


def test_a_shifted_track_shifts_the_standing_car_and_loads_no_wheel(tmp_path):
    """Both rails shifted by ``d``: every body sways ``d`` more than on the plain track (exact).

    The car stands on the bridge, whose right and left girders differ (their EI by 7 %): it
    rolls there, and its wheels' lateral springs carry a little; a shift of the track adds a
    rigid translation ``d`` of every body and nothing else (measured 1.1e-11 of ``d``).
    """
    d = 2e-3
    shift = _profile_file(tmp_path / "shift.csv", lambda x: d + 0 * x, lambda x: d + 0 * x)
    # crawling, every axle past the fade-in (5 m): the static state at every step
    crawl = {**COARSE, "speed": 0.01, "duration": 0.04}
    frame = _frame({**crawl, **shift}, x_start=30.0)
    plain = _frame({**crawl, **_flat(tmp_path)}, x_start=30.0)
    k = tt.load_case("discrete").contact.lateral_stiffness
    for body in BODIES:
        sway = f"{body}.sway"
        assert _peak(frame[sway] - plain[sway] - d) < 1e-9 * d
        for rotation in ("roll", "yaw"):
            assert _peak(frame[f"{body}.{rotation}"] - plain[f"{body}.{rotation}"]) < 1e-9 * d
    assert _peak(frame[LATERAL] - plain[LATERAL]) < 1e-9 * k * d
    jump = k * d / tt.load_case("discrete").vehicle.car.wheelset.mass  # an unbalanced start
    acc = frame.filter(regex=r"\.acc$")
    assert _peak(acc - plain[acc.columns]) < 1e-9 * jump


def test_the_start_is_in_equilibrium_with_a_lateral_profile(tmp_path):
    """The static state at ``t = 0`` holds the lateral profile: crawling, nothing jumps.

    Lateral profiles alone (sums of sines, vertical rails flat), the car crawling on the
    bridge at ``v``. Without the profile in the static state each wheelset would start with
    an unbalanced force ``k r_y`` (3.5e4 N for the 3.5 mm of these profiles), an
    acceleration ``k r_y / m`` of 20 m/s^2 whatever ``v``. What is left beyond the
    smooth-rail run's accelerations is the start at rest: the crawling car's static state
    moves at ``v r_y'``, which rings the wheelsets' lateral modes at ``omega v r_y'``
    (measured 5.9e-4 m/s^2 at 0.01 m/s, 3e-5 of the unbalanced start), so it falls with
    ``v`` (ten times at a tenth of the speed), where an unbalanced start would not.
    """
    profile = _profile_file(tmp_path / "lateral.csv", RIGHT, LEFT)
    sc = tt.load_case("discrete")
    jump = sc.contact.lateral_stiffness * AMPLITUDE / sc.vehicle.car.wheelset.mass
    beyond = {}
    for speed in (0.01, 0.001):
        crawl = {**COARSE, "speed": speed, "duration": 0.04}
        frame = _frame({**crawl, **profile}, x_start=30.0)
        plain = _frame({**crawl, **_flat(tmp_path)}, x_start=30.0)
        forces = frame[LATERAL] - plain[LATERAL]
        assert _peak(forces) > 1e3  # the profile loads the wheels
        assert _peak(frame["car0.sway"] - plain["car0.sway"]) > 1e-4  # and moves the car
        assert abs(forces.sum(axis=1).iloc[0]) < 1e-9 * _peak(forces)  # at rest at t = 0
        acc = frame.filter(regex=r"\.acc$")
        beyond[speed] = _peak(acc - plain[acc.columns])
    assert beyond[0.01] < 1e-4 * jump
    assert beyond[0.01] / beyond[0.001] == pytest.approx(10.0, rel=0.05)


@pytest.mark.parametrize("law", ["linear", "hertz"])
def test_the_wheels_lateral_forces_are_the_vehicles_lateral_inertia_force(law):
    """Newton's law on the outputs: ``sum_c Y_c = sum_b m_b y_b''`` at every stored step.

    The lateral springs are the only lateral forces on the vehicle from outside (the geometric
    stiffness of the preloads acts within it); measured 4.4e-11 of the peak (2.0e5 N), fra-5;
    4.0e-11 with the Hertz contact, whose wheels lift off on this profile (the lateral
    springs hold them all the same).
    """
    contact = {"contact.model": "hertz", "contact.stiffness": 0.0} if law == "hertz" else {}
    overrides = {**COARSE, **SPECTRUM, **contact, "duration": 0.5}
    sc = tt.load_case("discrete", overrides)
    frame = _frame(overrides)
    inertia = sum(m * frame[f"{b}.sway.acc"] for b, m in _masses(sc).items())
    forces = frame[LATERAL].sum(axis=1)
    assert _peak(inertia) > 1e5  # the profile excites the car: peak about 2e5 N
    assert _peak(forces - inertia) < 1e-6 * _peak(inertia)


#: the line stiffened: pads, ballast, subgrade and girders x 1e4, the rails' EI x 100
VERY_STIFF = {
    "track.kp": 1.2e12,
    "track.kb": 2.4e12,
    "track.kf": 7.75e11,
    "bridge.right.EI": 2.07e14,
    "bridge.left.EI": 2.07e14,
    "track.rail.EI": 6.623803e8,
    "track.start": "rest",  # as the references on rigid rails start
}
RIGID_RUN = {**SPECTRUM, "duration": 0.6, "output_every": 1}
COMPARED = ["car0.sway", "car0.roll", "car0.yaw"]
COMPARED_FAST = ["car0.sway.acc", "car0.roll.acc", "car0.yaw.acc", *LATERAL]


def _rigid_frame(overrides):
    """The same car on rigid rails (no segment) by the paper model's RK4, from x = 0."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the very stiff line's unusual values
        sc = tt.load_case("discrete", overrides)
    system = tt.assemble(replace(rigid_variant(sc), irregularity=sc.irregularity, dt=sc.dt))
    rigid = system.with_segments([[] for _ in system.contacts])
    Y, *_ = simulate_module.integrate(rigid)
    return pd.DataFrame(Y, columns=rigid.channels)


def _differences(frame, reference, names):
    return {n: _peak(frame[n] - reference[n]) / _peak(reference[n]) for n in names}


def test_on_a_very_stiff_line_the_car_moves_laterally_as_on_rigid_rails():
    """The discrete track tends to the rigid one: car body and lateral forces against RK4.

    Both runs start with the first axle at the bridge entrance (the profile fades in after
    it), fra-5 (vertical and lateral), 0.6 s at 300 km/h, dt = 1e-4 s. Measured, as
    fractions of the rigid run's peaks:

    * very stiff line (:data:`VERY_STIFF`): sway, roll, yaw 1.7e-5, 1.9e-5, 0.9e-5; their
      accelerations 1.7e-4, 3.3e-4, 0.8e-4; lateral forces at most 2.6e-4 (the tolerances
      are 1e-4 and 1e-3). With layers and girders x 100 they are 100 to 400 times larger
      (sway 5.3e-3, sway acceleration 7.1e-2): what is left is the line's vertical
      flexibility, which moves the wheels' roll through the right and left vertical contact
      forces, not the integrators (halving both steps changes the differences by less than
      2 %);
    * the reference track: sway 0.11, roll 0.083, yaw 0.026, their accelerations 0.052,
      0.13, 0.045, lateral forces up to 0.21. With equal girders (the reference's differ by
      7 % in EI, which rolls the car as it crosses) sway 0.038, roll 0.028, the lateral
      forces unchanged: the wheelsets roll on the vertically flexible track, which moves
      their contact points laterally.
    """
    reference = _rigid_frame(RIGID_RUN)
    stiff = _frame({**RIGID_RUN, **VERY_STIFF}, x_start=0.0)
    slow = _differences(stiff, reference, COMPARED)
    fast = _differences(stiff, reference, COMPARED_FAST)
    assert max(slow.values()) < 1e-4, slow
    assert max(fast.values()) < 1e-3, fast
    flexible = _differences(_frame(RIGID_RUN, x_start=0.0), reference, COMPARED)
    assert all(flexible[n] > 20 * slow[n] for n in COMPARED), flexible
    assert flexible["car0.roll"] > 0.03  # measured 0.083


def test_lateral_profiles_alone_leave_the_vertical_channels_and_mirror(tmp_path):
    """Vertical rails flat: bounce, pitch, each wheelset's total load as on smooth rails.

    With equal girders the car and the line are symmetric about the track's centre plane
    (the reference bridge's girders differ), so a lateral excitation moves them
    antisymmetrically: bounce and pitch of every body and the sum of each wheelset's right
    and left contact forces stay at their smooth-rail values (measured 2e-14 m, 5e-12 of the
    static wheel load); the right-minus-left forces do change (up to 0.49 of the wheel load:
    the lateral forces act at the rail head, below the axle). Mirroring the track (the right
    rail's profile becomes the left's, with y reversed) reverses sway, roll and yaw and swaps
    the wheels (measured 3.5e-11 of the peaks).
    """
    right, left = RIGHT, LEFT
    # the right and left girders made equal: the line as symmetric as the car
    run = {**COARSE, "duration": 0.4, "bridge.left.EI": tt.load_case("discrete").bridge.right.EI}
    plain = _profile_file(tmp_path / "plain.csv", right, left)
    mirror = _profile_file(tmp_path / "mirror.csv", lambda x: -left(x), lambda x: -right(x))
    smooth = _frame({**run, "irregularity": False})
    lateral = _frame({**run, **plain})
    mirrored = _frame({**run, **mirror})
    wheel_load = smooth["contact0.1.right"].iloc[0]
    for body in BODIES:
        for motion in ("bounce", "pitch") if not body.startswith("wheelset") else ("bounce",):
            name = f"{body}.{motion}"
            assert _peak(lateral[name] - smooth[name]) < 1e-9 * _peak(smooth[name]) + 1e-15
    for a in AXLES:
        pair = [f"contact0.{a}.right", f"contact0.{a}.left"]
        total = lateral[pair].sum(axis=1) - smooth[pair].sum(axis=1)
        assert _peak(total) < 1e-9 * wheel_load
        difference = lateral[pair[0]] - lateral[pair[1]]
        assert _peak(difference) > 1e-3 * wheel_load  # the roll moves the load across
    for body in BODIES:
        for motion in ("sway", "roll", "yaw"):
            name = f"{body}.{motion}"
            assert _peak(mirrored[name] + lateral[name]) < 1e-9 * _peak(lateral[name])
    for a in AXLES:
        for one, other in (("right", "left"), ("left", "right")):
            force, swapped = f"contact0.{a}.{one}", f"contact0.{a}.{other}"
            assert _peak(mirrored[force] - lateral[swapped]) < 1e-9 * wheel_load
            lateral_force = lateral[swapped + ".lateral"]
            assert _peak(mirrored[force + ".lateral"] + lateral_force) < 1e-9 * _peak(lateral_force)


#: the car body's lateral acceleration peak (m/s^2) at the defaults with fra-5, measured
SWAY_ACC_PEAK = 0.6335


def test_a_standard_spectrum_runs_at_the_defaults_and_converges():
    """fra-5 on the case ``discrete``: the car body's lateral acceleration, converged.

    Peak ``car0.sway.acc`` 0.633493 m/s^2 at the defaults (dt = 1e-4 s, 2 elements per
    sleeper spacing), 0.633492 at dt / 2, 0.633493 with 4 elements: within 2e-6 (roll 2e-5,
    yaw 1.3e-5, the first wheel's lateral force 2.3e-5).
    """
    peaks = {}
    for name, extra in (
        ("default", {}),
        ("dt/2", {"dt": 5e-5}),
        ("mesh", {"track.elements_per_spacing": 4}),
    ):
        sc = tt.load_case("discrete", {**SPECTRUM, **extra})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            peaks[name] = tt.simulate(sc, history=False).peaks()
    base = peaks["default"]["car0.sway.acc"]
    assert base == pytest.approx(SWAY_ACC_PEAK, rel=0.01)  # non-zero: the profile acts
    for name in ("dt/2", "mesh"):
        for channel in ("car0.sway.acc", "car0.roll.acc", "car0.yaw.acc", LATERAL[0]):
            change = abs(peaks[name][channel] / peaks["default"][channel] - 1.0)
            assert change < 0.005, (name, channel, change)


def test_the_creep_contact_runs_on_the_laterally_rigid_rails():
    """Refused before (its yaw coupling makes the vehicle's matrices non-symmetric): the
    step takes the LU path now (tests/test_discrete_creep.py shows what it computes)."""
    system = CoupledSystem(tt.load_case("discrete", {**SPECTRUM, "contact.lateral": "creep"}))
    assert not system.symmetric and system.profile.lateral_on
    assert not system.operators(1e-4)[0].symmetric
