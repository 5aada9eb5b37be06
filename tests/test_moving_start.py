"""The discrete track's start: the static solution moving on with the wheels (``track.start``).

The train starts at speed, so at ``t = 0`` every DOF has the velocity of the static
solution as the wheels move on, and the accelerations that balance the equations of
motion. Checked here:

* a single moving force on a rail on closely spaced supports: the rail's velocity at
  ``t = 0`` against the moving static deflection of the beam on an elastic foundation,
  ``v P beta^2 / k exp(-beta |xi|) sin(beta |xi|) sign(xi)`` (and the deflection against
  ``P beta / (2 k) exp(-beta |xi|) (cos + sin)``);
* the start transient: at rest (``"rest"``, as the paper's model starts), the rail under
  each wheel has its static deflection but not the velocity of that moving shape, a kick
  that rings the wheels on the track at high frequency; it was what the step's error
  peaked on with stiff pads. The moving start halves the wheels' accelerations in the first
  20 ms and converges the case with pads of 1.2e9 N/m at its default step.

The independent references that start the same way, each by its own code: the planar car
of :mod:`ttbis_core.reference_coupled` (``tests/test_discrete_reference.py``,
``tests/test_discrete_hertz.py``) and the plain Newmark of
``tests/test_discrete_speed_equivalence.py``.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

import ttbis_core as tt
from ttbis_core import load_trains
from ttbis_core.cases import with_overrides
from ttbis_core.convergence import check_convergence
from ttbis_core.coupled import CoupledSystem
from ttbis_core.params import LoadTrainVehicle

#: a 170 kN axle at 60 m/s on supports 0.1 m apart (beta s = 0.13), no irregularity
P, SPEED, SPACING = 1.7e5, 60.0, 0.1
KP, KB, KF = 2e7, 4e7, 1.3e7
CLOSE_SUPPORTS = {
    "track.spacing": SPACING,
    "track.kp": KP,
    "track.kb": KB,
    "track.kf": KF,
    "track.elements_per_spacing": 1,
    "irregularity": False,
    "speed": SPEED,
}
WHEELSETS = [f"wheelset0.{i}.bounce.acc" for i in range(1, 5)]


def _quiet(function, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return function(*args, **kw)


def test_a_moving_force_starts_with_the_moving_deflection_of_the_closed_form(monkeypatch):
    """Measured: deflection within 1.7e-6 and velocity within 3.5e-6 of their peaks."""
    monkeypatch.setattr(load_trains, "get", lambda name, span=None: load_trains.regular(1, 1.0, P))
    sc = dataclasses.replace(
        _quiet(tt.load_case, "discrete", CLOSE_SUPPORTS),
        vehicle=LoadTrainVehicle(train="HSLM-A1", model="moving-force"),
        contact=None,
    )
    system = CoupledSystem(sc)
    k = 1.0 / (1.0 / KP + 1.0 / KB + 1.0 / KF) / SPACING  # the layers in series, smeared
    beta = (k / (4.0 * sc.track.rail.EI)) ** 0.25
    force = P / 2  # half the axle on each rail
    xi = system.mesh_x - system.x_start  # from the force, positive ahead of it
    near = np.abs(xi) < 4.0 / beta
    a = beta * np.abs(xi[near])
    deflection = force * beta / (2 * k) * np.exp(-a) * (np.cos(a) + np.sin(a))
    velocity = SPEED * force * beta**2 / k * np.exp(-a) * np.sin(a) * np.sign(xi[near])
    assert np.abs(velocity).max() > 0.03  # m/s: the rail ahead goes down as the force comes
    for side in (0, 1):
        w = np.r_[system.mesh_dofs[side, :, 0], system.mesh_dofs[side, -1, 2]][near]
        assert np.abs(system.y0[w] - deflection).max() < 1e-5 * deflection.max()
        assert np.abs(system.v0[w] - velocity).max() < 2e-5 * np.abs(velocity).max()


def test_the_start_satisfies_the_equations_of_motion_and_rest_is_zero():
    system = CoupledSystem(tt.load_case("discrete"))
    residual = (
        system.M @ system.a0
        + system.C @ system.v0
        + system.stiffness(0.0) @ system.y0
        - system.load(0.0)
    )
    assert np.abs(system.v0).max() > 0.1  # m/s, the rails under the wheels
    assert np.abs(residual).max() < 1e-12 * np.abs(system.load(0.0)).max()
    rest = CoupledSystem(tt.load_case("discrete", {"track.start": "rest"}))
    assert not rest.v0.any() and not rest.a0.any()
    np.testing.assert_array_equal(rest.y0, system.y0)


def _start_transient(kp, start):
    """The wheelsets' largest acceleration in the first 20 ms and its step error (0.05 s)."""
    sc = tt.load_case("discrete", {"track.kp": kp, "track.start": start})
    peak = _quiet(tt.simulate, sc, history=False).peak[WHEELSETS].min()
    short = with_overrides(sc, {"duration": 0.05, "output_every": 1})
    coarse = _quiet(tt.simulate, short).frame[WHEELSETS]
    fine = _quiet(tt.simulate, with_overrides(short, {"dt": sc.dt / 4, "output_every": 4}))
    fine = fine.frame[WHEELSETS].iloc[: len(coarse)].to_numpy()
    first = coarse[coarse.index < 0.02].abs().to_numpy().max()
    return first, np.abs(coarse.to_numpy() - fine).max() / peak


@pytest.mark.parametrize("kp", [1.2e8, 1.2e9])
def test_the_moving_start_takes_out_the_kick_of_a_start_at_rest(kp):
    """Measured (m/s^2; step error of the smallest whole-run peak, dt against dt / 4).

    ========  ==================  ==================
    kp (N/m)  moving              rest
    ========  ==================  ==================
    1.2e8     2.09 (0.16 %)       4.68 (0.38 %)
    1.2e9     4.24 (0.10 %)       8.78 (0.60 %)
    ========  ==================  ==================
    """
    moving, rest = _start_transient(kp, "moving"), _start_transient(kp, "rest")
    assert moving[0] < 0.6 * rest[0]
    assert moving[1] < 0.5 * rest[1]
    assert moving[1] < 0.25e-2


def test_stiff_pads_converge_at_the_default_step():
    """Pads of 1.2e9 N/m: 0.60 % from the start at rest, 0.17 % moving (the girders)."""
    check = _quiet(check_convergence, tt.load_case("discrete", {"track.kp": 1.2e9}))
    assert check.converged, check.summary()
    assert check.table["step"].max() < 0.3e-2
