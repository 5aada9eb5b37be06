"""The non-linear Hertz contact with lift-off on the discrete track (:mod:`.coupled.hertz`).

* Through a lift-off: a cosine weld dip 1.5 mm deep over 0.5 m on both rails at 300 km/h
  throws the wheelsets off the rails; the model (Newton on the wheels' small system inside
  the Woodbury step) against the independent planar reference of
  :mod:`ttbis_core.reference_coupled` (Newton on the whole sparse system, its own Hertz law
  in series with the rail element, the weld's exact cosine): car body 8e-8, girder 1.3e-7,
  contact force 5.9e-5 of their peaks (the model samples the weld on a grid).
* The Hertz force never pulls: 0 in the air, where the linear spring pulls to -94 kN; the
  losses are listed (9 over 24.3 ms in total on the 0.35 s run).
* The landing impacts converge with the step: peak contact force 238 460 / 234 019 / 233 993 N
  at dt = 1e-4 / 5e-5 / 2.5e-5 s; a run with landings at a step coarser than 5e-5 s says so
  (``AccuracyWarning``, ``info["converged"] = False``).
* Without lift-off the two laws agree to second order: the paper case at 300 km/h, peak contact
  force 128 668 N (Hertz) against 127 986 N (linear), +0.53 % (the Hertz spring stiffens under
  load); car body acceleration and girder within 1e-4.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from test_discrete_reference import OVERRIDES

import ttbis_core as tt
from ttbis_core.errors import AccuracyWarning
from ttbis_core.line import LineSpec, build_line
from ttbis_core.model import WHEEL_LOADS
from ttbis_core.reference_coupled import passage

HERTZ = {"contact.model": "hertz", "contact.stiffness": 0.0}
DEPTH, WAVELENGTH, WELD_X = 1.5e-3, 0.5, 5.0
WELD = {
    **HERTZ,
    "irregularity.spectrum": "none",
    "irregularity.weld_depth": DEPTH,
    "irregularity.weld_wavelength": WAVELENGTH,
    "irregularity.weld_x": WELD_X,
    "duration": 0.35,
}


def _run(overrides, case="discrete"):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return tt.simulate(tt.load_case(case, overrides))


def _contacts(result):
    return list(result.peaks().filter(regex=WHEEL_LOADS).index)


def _weld_height(x):
    """The weld's cosine dip (m, positive down), written here from its definition."""
    u = x - WELD_X
    return (
        0.5 * DEPTH * (1 + np.cos(2 * np.pi * u / WAVELENGTH)) if abs(u) < WAVELENGTH / 2 else 0.0
    )


def test_hertz_through_a_lift_off_matches_the_planar_reference():
    smooth = {k: v for k, v in OVERRIDES.items() if k not in ("irregularity", "contact.stiffness")}
    overrides = {**smooth, **WELD, "duration": 0.12, "dt": 1e-4, "speed": 83.33}
    result = _run(overrides)
    sc = result.scenario
    tr, br = sc.track, sc.bridge
    girder = (br.right.EI, br.right.mu, br.right.damping)
    line = build_line(
        LineSpec(
            spacing=tr.spacing, approach_before=25.0, approach_after=25.0, spans=1,
            span_length=20.0, elements_per_spacing=1, rail_ends="hinged", rail_EI=tr.rail.EI,
            rail_mu=tr.rail.mu, rail_damping=tr.rail.damping, kp=tr.kp, cp=tr.cp, ms=tr.ms,
            kb=tr.kb, cb=tr.cb, mba=tr.mba, kf=tr.kf, cf=tr.cf, girders=(girder, girder),
        )
    )  # fmt: skip
    G = sc.contact.hertz_G * sc.contact.wheel_radius**-0.149  # Zhai's G = G0 r^-0.149
    steps = round(sc.duration / sc.dt)
    ref = passage(
        line, sc.vehicle.car, 1.2e9, sc.speed, result.info["x_start"], sc.dt, steps,
        hertz_G=G, rail_height=_weld_height, vehicle_beta=1.0 / 12.0,  # the car's default
    )  # fmt: skip
    assert ref["contact.1"].min() == 0.0 and len(result.info["contact_losses"]) >= 2  # lifted
    for channel, theirs, tolerance in (
        ("car0.bounce", "car.bounce", 1e-6),  # measured 8e-8
        ("bridge.right.mid", "bridge.mid", 1e-6),  # measured 1.3e-7
        ("contact0.1.right", "contact.1", 3e-4),  # measured 5.9e-5
    ):
        ours, expected = result.frame[channel].to_numpy(), ref[theirs]
        assert np.max(np.abs(ours - expected)) < tolerance * np.max(np.abs(expected)), channel


@pytest.fixture(scope="module")
def weld():
    return _run(WELD)


def test_the_hertz_force_never_pulls_where_the_linear_spring_does(weld):
    losses = weld.info["contact_losses"]
    assert weld.minima()[_contacts(weld)].min() == 0.0
    assert len(losses) == 9  # measured: 9 losses, 24.3 ms in the air in total
    assert losses["duration"].sum() == pytest.approx(0.0243, abs=5e-4)
    first = losses.iloc[0]
    flying = weld.frame.loc[
        (weld.frame.index > first["start"])
        & (weld.frame.index < first["start"] + first["duration"]),
        first["wheel"],
    ]
    assert len(flying) > 0 and (flying == 0.0).all()  # no force at all in the air
    linear = _run({**WELD, "contact.model": "linear"})
    assert linear.minima()[_contacts(linear)].min() < -5e4  # measured -94 kN


def test_landing_impacts_converge_with_the_step_and_a_coarse_step_says_so(weld):
    peaks = {}
    for dt in (5e-5, 2.5e-5):
        result = _run({**WELD, "dt": dt, "output_every": round(1e-3 / dt)})
        peaks[dt] = result.peaks()[_contacts(result)].max()
        assert result.info["converged"]
    assert peaks[5e-5] == pytest.approx(peaks[2.5e-5], rel=1e-3)  # measured 0.011 %
    coarse = weld.peaks()[_contacts(weld)].max()  # at 1e-4 s: measured +1.9 %
    assert coarse > peaks[2.5e-5] * 1.005
    assert weld.info["converged"] is False
    with pytest.warns(AccuracyWarning, match="landed"):
        tt.simulate(tt.load_case("discrete", WELD))


def test_without_lift_off_hertz_and_linear_agree_to_second_order():
    runs = {m: _run({"contact.model": m, "contact.stiffness": 0.0}) for m in ("linear", "hertz")}
    linear, hertz = (runs[m].peaks() for m in ("linear", "hertz"))
    contacts = _contacts(runs["hertz"])
    assert runs["hertz"].info["contact_losses"].empty
    ratio = hertz[contacts].max() / linear[contacts].max()
    assert 1.0 < ratio < 1.01  # measured +0.53 %: the Hertz spring stiffens under load
    for channel in ("car0.bounce.acc", "bridge.right.mid"):
        assert hertz[channel] == pytest.approx(linear[channel], rel=1e-4)
