"""The 3-D car's pitch plane against an independent half-car reference.

With equal girders, no track and no irregularity the 3-D car stays in its
vertical plane and both sides are alike, so one side is half the car on one
beam: :mod:`ttbis_core.reference_pitch` writes that half car from its equations
of motion (DOP853 at rtol 1e-10). The longitudinal suspension springs act only
in yaw and the static spring loads add a geometric pitch stiffness; a model that
makes the longitudinal springs pitch springs (bogie pitch 6.9 Hz instead of 4.8
Hz) or leaves out the geometric stiffness fails here.

The history bounds are a few times what ``dt = 1.25e-4`` s gives (measured values
in the comments, max |difference| over the reference's peak).
"""

import warnings
from dataclasses import fields

import numpy as np
import pytest
from scipy.linalg import eigh

import ttbis_core as tt
from ttbis_core import reference_pitch as ref

GRAVITY = 9.81

# measured at 300 km/h and 40 m/s with dt = 1.25e-4 s; the same models with the
# longitudinal springs at the stage heights differ by 0.013-0.016 (car pitch) and
# 0.53-0.58 (bogie pitch), without the geometric stiffness by 4e-3 and 3e-2
BOUNDS = {
    "car0.pitch": 1e-7,  # 6.4e-9, 1.5e-11
    "bogie0.1.pitch": 5e-6,  # 4.3e-7, 6.7e-8
    "bogie0.2.pitch": 5e-6,  # 2.7e-7, 5.7e-8
    "car0.bounce": 1e-7,  # 6.6e-9, 4.2e-12
    "bridge.right.mid": 1e-7,  # 3.0e-9, 1.1e-10
    "contact0.1.right": 1e-3,  # 2.2e-4, 7.3e-5 (after wheel 1 leaves the span)
    "car0.bounce.acc": 2e-5,  # 2.1e-6, 3.6e-7
    "car0.pitch.acc": 2e-5,  # 2.3e-6, 6.0e-7
}


def symmetric_case(overrides=None):
    """The paper's car without track on two equal girders (the right one twice)."""
    right = tt.load_case("paper").bridge.right
    values = {"with_track": False, "irregularity": False, "duration": 1.5, "dt": 1.25e-4}
    values.update({f"bridge.left.{f.name}": getattr(right, f.name) for f in fields(right)})
    values.update(overrides or {})
    return tt.load_case("paper", values)


def relative_difference(values, reference):
    """max |values - reference| over max |reference|."""
    values, reference = np.asarray(values), np.asarray(reference)
    return float(np.max(np.abs(values - reference)) / np.max(np.abs(reference)))


@pytest.fixture(scope="module", params=[None, 40.0], ids=["300kmh", "40ms"])
def passage(request):
    """``(model history, reference history)`` at the paper's speed or at 40 m/s."""
    sc = symmetric_case(None if request.param is None else {"speed": request.param})
    with warnings.catch_warnings():
        # a wheel goes tensile just past the bridge exit; both models are linear there
        warnings.simplefilter("ignore", tt.ContactLossWarning)
        model = tt.simulate(sc).frame
    return model, ref.half_car(sc)


# --------------------------------------------------------------------------- the premise
def test_the_symmetric_car_stays_in_its_plane(passage):
    model, _ = passage
    for dof in ("sway", "roll", "yaw"):
        assert np.max(np.abs(model[f"car0.{dof}"])) < 1e-12
    np.testing.assert_array_equal(model["contact0.1.left"], model["contact0.1.right"])


def test_reference_runs_on_the_model_output_times(passage):
    model, reference = passage
    np.testing.assert_allclose(reference.index, model.index, rtol=0, atol=1e-12)


# --------------------------------------------------------------------------- histories
@pytest.mark.parametrize("channel", list(BOUNDS))
def test_history_matches_half_car(passage, channel):
    model, reference = passage
    assert relative_difference(model[channel], reference[channel]) < BOUNDS[channel]


# --------------------------------------------------------------------------- frequencies
def model_pitch_frequencies(sc):
    """Frequencies (Hz) of the model's pitch-plane vehicle block at t = 0 (rigid track)."""
    system = tt.assemble(sc)
    K, _, _ = system.matrices(0.0)
    idx = [system.names.index(name) for name in ref.DOFS]
    lam = eigh(K[np.ix_(idx, idx)], np.diag(system.mass[idx]), eigvals_only=True)
    return np.sqrt(lam) / (2.0 * np.pi)


def test_pitch_frequencies_match_the_model():
    sc = symmetric_case()
    np.testing.assert_allclose(model_pitch_frequencies(sc), ref.pitch_frequencies(sc), rtol=1e-6)


def test_bogie_pitch_frequency_in_closed_form():
    """Bogie pitch is coupled only to the wheelsets, which are nearly rigid at 4.8 Hz.

    The secondary spring pushes down on the bogie at 0.4 m above its CG and each
    primary spring up at 0.17 m below it: both dead loads lower the pitch
    stiffness, by the load times the distance of the point from the CG.
    """
    sc = symmetric_case()
    car = sc.vehicle.car
    N2 = car.body.mass * GRAVITY / 4.0
    N1 = (car.body.mass / 2.0 + car.bogie.mass) * GRAVITY / 4.0
    geometric = -N2 * (car.secondary.height - car.bogie.height)
    geometric -= 2.0 * N1 * (car.bogie.height - car.primary.height)
    assert ref.preload_pitch_stiffness(car)["bogie"] == pytest.approx(geometric, rel=1e-14)
    kH = ref.contact_stiffness(ref.static_wheel_load(car), sc.contact)
    k_wheel = car.primary.kz * kH / (car.primary.kz + kH)  # primary and contact in series
    stiffness = 2.0 * k_wheel * car.axle_semi_spacing**2 + geometric
    expected = np.sqrt(stiffness / (car.bogie.Iy / 2.0)) / (2.0 * np.pi)
    bogie_pitch = ref.pitch_frequencies(sc)[2:4]  # the two bogies, 4.79 Hz
    np.testing.assert_allclose(bogie_pitch, expected, rtol=1e-3)
