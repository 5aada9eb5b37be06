"""A regular train over a multi-span viaduct resonates near v = n0 D (issue 12, part B, 4).

Six of the paper's cars (D = 25.16 m between car centres) over three simply supported spans of
25 m on the discrete track, smooth rails. ``n0`` is the lowest natural frequency of the line
(the girders with the track on them: 3.42 Hz). Measured peak girder accelerations at mid-span
of span 2 at 0.8, 0.9, 1.0, 1.1 and 1.2 times ``n0 D`` = 86.1 m/s: 1.53, 3.37, 5.97, 3.74 and
2.23 m/s^2 (the girders' damping fitted at the loaded girder's frequencies; 1.54, 3.40, 6.04,
3.77, 2.22 before).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.sparse.linalg import eigsh

import ttbis_core as tt
from ttbis_core.coupled import CoupledSystem
from ttbis_core.vehicles import car_centre_spacing, train_length

BASE = {
    "bridge.spans": 3,
    "track.approach": 10.0,
    "vehicle.cars": 6,
    "track.elements_per_spacing": 1,
    "dt": 5e-4,
    "irregularity": False,
}


def _peak(speed, length):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = tt.load_case("viaduct", {**BASE, "speed": speed, "duration": length / speed})
        return tt.simulate(sc, history=False).peaks()["bridge.right.span2.mid.acc"]


def test_the_first_resonance_speed_is_n0_d():
    sc = tt.load_case("viaduct", BASE)
    line = CoupledSystem(sc).line
    lam = eigsh(line.K, k=1, M=line.M, sigma=0, which="LM", return_eigenvectors=False)[0]
    n0 = np.sqrt(lam) / (2 * np.pi)
    assert n0 == pytest.approx(3.42, rel=0.01)
    resonance = n0 * car_centre_spacing(sc.vehicle)
    length = 3 * 25.0 + 10.0 + train_length(sc.vehicle)  # until the last axle leaves
    at, below, above = (_peak(f * resonance, length) for f in (1.0, 0.8, 1.2))
    assert at > 2.0 * max(below, above)  # measured 5.97 against 1.53 and 2.23 m/s^2


def test_every_span_reports_its_rail_sleeper_and_girder_at_mid_span():
    """Rail, sleeper and girder deflection at each span's mid-span, as the issue asks.

    With a wheelset standing over a span's mid-span the layers under it are compressed: the
    rail deflects more than its sleeper, the sleeper more than the girder.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = tt.simulate(tt.load_case("viaduct", {**BASE, "duration": 1.2, "output_every": 1}))
    frame, sc = result.frame, result.scenario
    for side in ("right", "left"):
        for part in ("rail", "sleeper", "bridge"):
            assert frame[f"{part}.{side}.span1.mid"].equals(frame[f"{part}.{side}.mid"])
    first_axle = frame["position"]
    for j in range(1, sc.bridge.spans + 1):
        mid = (j - 0.5) * sc.bridge.length
        at = (first_axle - mid).abs().idxmin()  # the first wheelset over mid-span j
        rail, sleeper, girder = (
            frame.at[at, f"{p}.right.span{j}.mid"] for p in ("rail", "sleeper", "bridge")
        )
        assert rail > sleeper > girder > 0.0, (j, rail, sleeper, girder)
