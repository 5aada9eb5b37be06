"""The train on the discrete track against an independent reference (issue 12, part B, 4).

:mod:`ttbis_core.reference_coupled` writes a planar car (body and bogies in bounce and pitch,
wheelsets in bounce) by hand, puts it on both rails of the same finite-element line through
hand-written Hermite rail shapes, and integrates it by Newmark with the whole sparse matrix
factored by SciPy at every step. The model's Newmark factors the line once and adds the moving
wheels as a low-rank update with a window of the inverse: the same scheme, so the two agree to
rounding when the 3-D car moves in its vertical plane (alike girders, smooth rails, no
geometric stiffness). Both schemes of the car's DOFs (``track.vehicle_scheme``: Fox and
Goodwin's ``beta = 1/12``, the default, and the average acceleration) are compared, each
against the reference's own per-DOF Newmark at the same ``beta``.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import ttbis_core as tt
from ttbis_core.line import LineSpec, build_line
from ttbis_core.reference_coupled import passage

OVERRIDES = {
    "bridge.length": 20.0,
    "track.approach": 25.0,
    "track.rail_ends": "hinged",  # as the reference's line: rigid ground beyond its ends
    "track.elements_per_spacing": 1,
    "irregularity": False,
    "geometric_stiffness": False,
    "contact.stiffness": 1.2e9,
    "bridge.EI": 2.07e10,
    "duration": 0.4,
    "dt": 2e-4,
    "output_every": 1,
}


SCHEMES = {"fox-goodwin": 1.0 / 12.0, "average": 0.25}  # the car's Newmark beta, by name


@pytest.fixture(scope="module", params=list(SCHEMES))
def pair(request):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = tt.load_case("discrete", {**OVERRIDES, "track.vehicle_scheme": request.param})
        result = tt.simulate(sc)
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
    steps = round(sc.duration / sc.dt)
    ref = passage(
        line, sc.vehicle.car, 1.2e9, sc.speed, result.info["x_start"], sc.dt, steps,
        vehicle_beta=SCHEMES[request.param],
    )  # fmt: skip
    return result, ref


@pytest.mark.parametrize(
    ("channel", "reference"),
    [
        ("car0.bounce", "car.bounce"),
        ("bridge.right.mid", "bridge.mid"),
        ("contact0.1.right", "contact.1"),
    ],
)
def test_the_model_agrees_with_the_planar_reference(pair, channel, reference):
    result, ref = pair
    ours = result.frame[channel].to_numpy()
    theirs = ref[reference]
    assert ours.shape == theirs.shape
    scale = np.max(np.abs(theirs))
    assert np.max(np.abs(ours - theirs)) < 1e-7 * scale, channel


def test_the_car_stays_in_its_vertical_plane(pair):
    result, _ = pair
    peaks = result.peaks()
    lateral = [c for c in peaks.index if c.endswith((".sway", ".roll", ".yaw"))]
    assert lateral and peaks[lateral].max() < 1e-12
