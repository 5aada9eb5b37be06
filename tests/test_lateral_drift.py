"""The run says when an undamped lateral mode of the vehicle drifts too far in phase.

On laterally rigid rails with spring contacts the case ``discrete``'s wheelset yaw at
42.6 Hz has no damping (the primary suspension has none longitudinally): it rings through
the run, and the average acceleration's period error drifts its phase by
``omega T (omega dt)^2 / 12`` (``track.vehicle_scheme = "average"``, pinned here: Fox and
Goodwin's scheme, the default, drifts by ``omega T (omega dt)^4 / 480``, 1e-6 rad over
3 s, ``tests/test_vehicle_scheme.py``).
:func:`ttbis_core.simulate.lateral_phase_drift` computes that drift from the vehicle's
modes; above :data:`ttbis_core.simulate.PHASE_DRIFT_LIMIT` the run warns and says it is
not converged. Checked against the step's error measured here (the wheelsets' yaw
accelerations at dt against dt / 4, of their peak):

=====================================  ==========  ===========  ==============
run (dt = 1e-4 s)                      drift rad   yaw error    rule says
=====================================  ==========  ===========  ==============
case discrete, 1.6 s                   0.026       0.38 %       converged
case discrete, 3 s                     0.048       0.76 %       not converged
at 60 m/s, 2.6 s                       0.042       0.17 %       not converged
=====================================  ==========  ===========  ==============

The error per radian depends on how strongly the train excites the mode: 15-16 % per
radian on the case discrete (the limit's), 4 % at 60 m/s, 5-6 % with the german-low
spectrum, 5 % over the viaduct's 10 s (0.80 % at 0.16 rad, measured with ``converge``).
So the rule can warn where the channels are within 0.5 % (at 60 m/s), never the reverse
in these runs.
"""

from __future__ import annotations

import math
import warnings

import pytest

import ttbis_core as tt
from ttbis_core.cases import with_overrides
from ttbis_core.coupled import CoupledSystem
from ttbis_core.errors import AccuracyWarning
from ttbis_core.simulate import PHASE_DRIFT_LIMIT, _check_lateral_drift, lateral_phase_drift

YAW = [f"wheelset0.{i}.yaw.acc" for i in range(1, 5)]
AVERAGE = {"track.vehicle_scheme": "average"}  # the scheme whose drift the limit was set on
#: the worst step error per radian of drift measured (case discrete), the limit's basis
WORST_PER_RADIAN = 0.16


def _yaw_error(overrides):
    """The rule's verdict and drift, and the yaw accelerations' error against dt / 4."""
    sc = tt.load_case("discrete", {**AVERAGE, **overrides, "output_every": 10})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        coarse = tt.simulate(sc)
        fine = tt.simulate(with_overrides(sc, {"dt": sc.dt / 4, "output_every": 40}))
    a, b = coarse.frame[YAW], fine.frame[YAW]
    error = ((a - b).abs().max() / b.abs().max()).max()
    return coarse.info["converged"], coarse.info["lateral_phase_drift"], error


@pytest.mark.parametrize(
    "overrides, converged",
    [
        ({"duration": 1.6}, True),
        ({"duration": 3.0}, False),
        ({"duration": 2.6, "speed": 60.0}, False),
    ],
)
def test_the_verdict_follows_the_phase_drift_and_bounds_the_error(overrides, converged):
    said, drift, error = _yaw_error(overrides)
    assert said is converged
    assert (drift <= PHASE_DRIFT_LIMIT) is converged
    assert error <= WORST_PER_RADIAN * drift  # within what the limit assumes
    if converged:
        assert error < 0.005
    elif "speed" not in overrides:
        assert error > 0.005  # the case discrete: the warning is needed


def test_the_drift_is_that_of_the_undamped_wheelset_yaw_and_creep_damps_it():
    sc = tt.load_case("discrete", {**AVERAGE, "duration": 1.6})
    drift, frequency, zeta = lateral_phase_drift(CoupledSystem(sc), sc.dt, sc.duration)
    assert frequency == pytest.approx(42.59, abs=0.01) and zeta < 1e-6
    omega = 2 * math.pi * frequency
    # the leading term of the exact discrete frequency's error (next term: 3/20 (omega dt)^2)
    assert drift == pytest.approx(omega * 1.6 * (omega * sc.dt) ** 2 / 12, rel=2e-4)
    fox_goodwin = tt.load_case("discrete", {"duration": 1.6})  # the default scheme
    drift_fg = lateral_phase_drift(CoupledSystem(fox_goodwin), sc.dt, sc.duration)[0]
    assert drift_fg == pytest.approx(omega * 1.6 * (omega * sc.dt) ** 4 / 480, rel=2e-3)
    creep = tt.load_case("discrete", {**AVERAGE, "duration": 1.6, "contact.lateral": "creep"})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        damped = lateral_phase_drift(CoupledSystem(creep), sc.dt, sc.duration)
    # the creep forces damp the yaw (zeta 0.16): its drift is 1.4 % of the springs' (measured)
    assert damped[2] > 0.1 and damped[0] < 0.03 * drift


def test_a_long_run_warns_and_names_the_step():
    sc = tt.load_case("discrete", {**AVERAGE, "duration": 0.05})
    system = CoupledSystem(sc)
    drift = lateral_phase_drift(system, sc.dt, 3.0)[0]
    assert drift > PHASE_DRIFT_LIMIT
    info = {"converged": True}
    with pytest.warns(AccuracyWarning, match=r"42.6 Hz .* use dt <= 8.3e-05 s"):
        _check_lateral_drift(system, with_overrides(sc, {"duration": 3.0}), info)
    assert info["converged"] is False and info["lateral_phase_drift"] == pytest.approx(drift)
