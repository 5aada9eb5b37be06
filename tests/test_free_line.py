"""The line's free vibration at a longer step, once every wheel is far beyond its end.

When the last wheel has rolled past the line's end and past the continuation's tabulated
bays, the line and the vehicle are uncoupled (the wheels' shapes on the line are 0): the
line vibrates freely and takes one Newmark step of ``ratio * dt`` every ``ratio`` steps
(:class:`ttbis_core.coupled.stepper.FreeLine`, :func:`ttbis_core.coupled.free_line`). What
must be shown, on the model's outputs:

* the uncoupling is exact: every vehicle and contact channel is the same, bit for bit,
  with the free phase as without it (any coupling left would move them);
* the line's channels differ from the run at ``dt`` throughout by the free step's error,
  which is of second order (halving the free step divides it by about 4) and far below
  the 0.5 % of a channel's peak that a converged run allows;
* the free phase starts on a stored step, past the time at which the last wheel is far,
  and its ratio divides the history's stride, so every stored step is one of the line's.
"""

from __future__ import annotations

import numpy as np
import pytest

import ttbis_core as tt
from ttbis_core import coupled
from ttbis_core.convergence import TOLERANCE

#: the case ``discrete`` run on 0.45 s past the time its last wheel is far beyond the line
#: (every 20th step stored: ratios 2, 4 and 5 divide it)
LONG = {"duration": 2.0, "output_every": 20}
VEHICLE = ("car", "bogie", "wheelset", "contact")


def _run(overrides, ratio):
    sc = tt.load_case("discrete", overrides)
    system, out, info = coupled.integrate(sc, True, free_ratio=ratio)
    names = [c.name for c in system.outputs]
    return out[0], out[1], names, info


@pytest.fixture(scope="module")
def runs():
    return {ratio: _run(LONG, ratio) for ratio in (1, 2, 4, 5)}


def _split(names):
    vehicle = [j for j, n in enumerate(names) if n.startswith(VEHICLE)]
    line = [j for j, n in enumerate(names) if n.startswith(("rail", "sleeper", "bridge"))]
    return vehicle, line


def test_the_free_phase_is_used_and_reported(runs):
    _, _, _, info = runs[5]
    free = info["free_line"]
    assert free is not None and free["ratio"] == 5
    assert 1.5 < free["start"] < 1.6 and free["stop"] == pytest.approx(2.0)
    assert runs[1][3]["free_line"] is None


def test_the_vehicle_is_uncoupled_from_the_free_line_bit_for_bit(runs):
    Y1, peak1, names, _ = runs[1]
    vehicle, _ = _split(names)
    assert len(vehicle) > 50
    for ratio in (2, 4, 5):
        Y, peak, _, _ = runs[ratio]
        assert np.array_equal(Y[:, vehicle], Y1[:, vehicle])
        assert np.array_equal(peak[vehicle], peak1[vehicle])


def test_the_free_lines_error_is_second_order_and_small(runs):
    Y1, peak1, names, _ = runs[1]
    _, line = _split(names)
    assert len(line) >= 10

    def error(ratio):  # the worst line channel, of its peak
        Y = runs[ratio][0]
        return float(np.max(np.abs(Y[:, line] - Y1[:, line]).max(axis=0) / peak1[line]))

    e2, e4, e5 = error(2), error(4), error(5)
    # measured: 5.8e-4 of the peak at ratio 5 (the girder's acceleration, whose free
    # vibration is 58 % of its peak: a phase drift of a 7.5 Hz part, bounded by the
    # girder's damping), 7.3e-5 at 2
    assert 0.0 < e5 < 0.2 * TOLERANCE
    assert 3.0 < e4 / e2 < 5.0  # second order: 4


def test_the_free_phase_starts_on_a_stored_step_after_the_last_wheel_is_far():
    sc = tt.load_case("discrete", LONG)
    system = coupled.coupled_system(sc)
    ops, mesh, wheels = system.operators(sc.dt)
    nsteps = round(sc.duration / sc.dt)
    reach = mesh.beyond_transfer.shape[1] * mesh.beyond_length[1]
    for every, ratio in ((10, 5), (3, 3), (4, 4), (7, 1), (1, 1), (12, 4), (nsteps + 1, 5)):
        free = coupled.free_line(system, ops, mesh, wheels, nsteps, every, 5)
        if ratio == 1:
            assert free.start > nsteps
            continue
        assert free.ratio == ratio
        if every <= nsteps:
            assert free.start % every == 0 and every % free.ratio == 0
        assert wheels.x0.min() + sc.speed * free.start * sc.dt >= mesh.x[-1] + reach
        grid = every if every <= nsteps else 1  # the first stored step after that
        assert wheels.x0.min() + sc.speed * (free.start - grid - 1) * sc.dt < mesh.x[-1] + reach
        assert (free.stop - free.start) % free.ratio == 0 and nsteps - free.stop < free.ratio


def test_a_run_that_ends_before_the_wheels_are_far_has_no_free_phase():
    result = tt.simulate(tt.load_case("discrete", {"duration": 0.2}))
    assert result.info["free_line"] is None


def test_no_free_phase_on_rigid_ground_or_beyond_the_longest_free_step():
    hinged = tt.simulate(tt.load_case("discrete", {**LONG, "track.rail_ends": "hinged"}))
    assert hinged.info["free_line"] is None  # the wheels leave the ringing track at once
    coarse = tt.simulate(tt.load_case("discrete", {**LONG, "dt": 2e-4}))
    free = coarse.info["free_line"]
    assert free["ratio"] * 2e-4 <= coupled.FREE_LINE_STEP and free["ratio"] == 2


def test_hertz_wheels_are_uncoupled_from_the_free_line_too():
    hertz = {**LONG, "contact.model": "hertz", "contact.stiffness": 0.0}
    Y1, peak1, names, _ = _run(hertz, 1)
    Y5, peak5, _, info = _run(hertz, 5)
    vehicle, _ = _split(names)
    assert info["free_line"] is not None
    assert np.array_equal(Y5[:, vehicle], Y1[:, vehicle])


@pytest.mark.parametrize("bad", [0, -5, 2.5, True])
def test_a_bad_free_ratio_is_refused_with_its_range(bad):
    sc = tt.load_case("discrete", {"duration": 0.01})
    with pytest.raises(tt.ParameterError, match="free_ratio.*at least 1"):
        coupled.integrate(sc, False, free_ratio=bad)
