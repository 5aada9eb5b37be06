"""Physics corrections: geometric stiffness, running minima, beam damping models.

Each test checks the model's output against a closed form written here, and would
fail without the correction it guards.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import ttbis_core as tt
from ttbis_core.assembly import Assembler
from ttbis_core.damping import modal_ratios
from ttbis_core.params import Beam, Body

GRAVITY = 9.81  # m/s^2


# --------------------------------------------------------------------------- geometric stiffness
def _body_on_two_springs(k, b, d, mass, Ix):
    """A body (bounce, roll) on two vertical springs a height d below its centre of gravity."""
    asm = Assembler()
    body = Body(mass=mass, Ix=Ix, Iy=Ix, Iz=Ix, height=1.0)
    handle = asm.add_body("b", body, ("bounce", "roll"), GRAVITY)
    for y in (b, -b):
        asm.add_ground_spring(handle, (0.0, y, d), "z", k)
    K = asm.stiffness()
    weight = np.array(asm.gravity)
    q = np.linalg.solve(K, weight)  # static sag under gravity

    def tension(element):
        return element.k * element.elongation(q)

    return asm, handle, K, K + asm.geometric_stiffness(tension), q


@pytest.mark.parametrize("d", [0.8, 0.3, -0.5])
def test_roll_frequency_of_a_body_on_two_springs(d):
    """omega^2 = (2 k b^2 - m g d) / Ix: the weight acting a height d above the springs."""
    k, b, mass, Ix = 2.65e5, 0.95, 4.0e4, 1.15e5
    asm, body, K_el, K, q = _body_on_two_springs(k, b, d, mass, Ix)
    M = np.diag(asm.mass)
    omega2 = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    expected_roll = (2 * k * b**2 - mass * GRAVITY * d) / Ix
    expected_bounce = 2 * k / mass
    np.testing.assert_allclose(omega2, np.sort([expected_roll, expected_bounce]), rtol=1e-12)
    # the static force of each spring is half the weight, in compression
    for element in asm.elements:
        assert element.k * element.elongation(q) == pytest.approx(-mass * GRAVITY / 2, rel=1e-12)
    # without the geometric term the roll frequency would be that of the springs alone
    elastic = np.linalg.eigvals(np.linalg.solve(M, K_el)).real
    assert np.max(np.abs(np.sort(elastic) - np.sort(omega2))) > 1e-3 * expected_roll


def test_car_body_loses_weight_times_height_of_roll_stiffness():
    """The paper car: K_geometric[car0.roll] = -m_c g (h_c - h_2) = -3.28e5 N m/rad."""
    sc = tt.load_case("paper", {"with_track": False})
    system = tt.assemble(sc)
    car = sc.vehicle.car
    i = system.names.index("car0.roll")
    expected = -car.body.mass * GRAVITY * (car.body.height - car.secondary.height)
    assert system.K_geometric[i, i] == pytest.approx(expected, rel=1e-12)
    off = tt.assemble(tt.with_overrides(sc, {"geometric_stiffness": False}))
    assert not off.K_geometric.any()
    np.testing.assert_allclose(system.K0 - off.K0, system.K_geometric, rtol=0, atol=1e-6)


def test_geometric_stiffness_vanishes_without_gravity():
    system = tt.assemble(tt.load_case("paper", {"gravity": False}))
    assert not system.K_geometric.any()


def test_sway_and_roll_change_with_the_geometric_stiffness():
    """Car-body roll under unequal girders grows when the preloads' moment is included."""
    sc = tt.load_case("paper", {"with_track": False, "irregularity": False, "duration": 1.5})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tt.ContactLossWarning)
        on = tt.simulate(sc).peaks()
        off = tt.simulate(tt.with_overrides(sc, {"geometric_stiffness": False})).peaks()
    assert on["car0.roll"] > 1.05 * off["car0.roll"]
    assert on["car0.bounce"] == pytest.approx(off["car0.bounce"], rel=1e-3)  # vertical: no effect


# --------------------------------------------------------------------------- running minima
def test_minimum_of_a_channel_that_never_crosses_zero():
    """The wheel-rail force stays compressive at 30 m/s: its minimum is the smallest sample."""
    sc = tt.load_case("paper", {"speed": 30.0, "duration": 2.0})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tt.ContactLossWarning)
        result = tt.simulate(sc)
    name = "contact0.1.right"
    history = result.frame[name]
    assert history.min() > 0  # the premise: never tensile
    low = result.minima()[name]
    static = tt.assemble(sc).contacts[0].preload  # 67.4 kN
    assert low > 0.25 * static  # measured 19.8 kN, not the 0 it used to be
    assert low <= history.min()  # the running minimum sees every step, the history every 4th
    assert low == pytest.approx(history.min(), rel=2e-3)


def test_minimum_of_a_constant_positive_channel_is_its_value():
    """The prescribed moving force is constant and positive: its minimum equals its peak."""
    result = tt.simulate(tt.load_case("moving-force"))
    contact = result.minima()["contact.1"]
    assert contact > 0
    assert contact == pytest.approx(result.peaks()["contact.1"], rel=1e-12)


# --------------------------------------------------------------------------- damping models
def _beam(model, f1=0.0, f2=0.0):
    return Beam(
        EI=2.07e10, mu=1.0e4, damping=0.02, damping_model=model, rayleigh_f1=f1, rayleigh_f2=f2
    )


def _assembled_ratios(beam, length=50.0, modes=6):
    """Modal damping ratios c_i / (2 sqrt(k_i m_i)) of a beam as assembled."""
    j = np.arange(1, modes + 1)
    omegas = (j * np.pi / length) ** 2 * math.sqrt(beam.EI / beam.mu)
    asm = Assembler()
    asm.add_beam("b", beam.EI, beam.mu, length, modes, modal_ratios(beam, omegas))
    K, C, m = np.diag(asm.stiffness()), np.diag(asm.damping()), np.array(asm.mass)
    return C / (2 * np.sqrt(K * m)), np.sqrt(K / m)


def test_constant_damping_ratio_in_every_mode():
    zeta, _ = _assembled_ratios(_beam("constant"))
    np.testing.assert_allclose(zeta, 0.02, rtol=1e-14)


def test_mass_proportional_damping_ratio_falls_as_one_over_j_squared():
    """The paper's 2 mu omega w': zeta_j = zeta_1 / j^2 on a simply supported beam."""
    zeta, _ = _assembled_ratios(_beam("mass"))
    j = np.arange(1, 7)
    np.testing.assert_allclose(zeta, 0.02 / j**2, rtol=1e-13)


@pytest.mark.parametrize("band", [(0.0, 0.0), (1.0, 30.0)])
def test_rayleigh_damping_hits_the_ratio_at_both_frequencies(band):
    """zeta(omega) = alpha / (2 omega) + beta omega / 2 equals zeta at f_a and f_b, less between."""
    beam = _beam("rayleigh", *band)
    zeta, omegas = _assembled_ratios(beam)
    wa = 2 * np.pi * band[0] if band[0] else omegas[0]
    wb = 2 * np.pi * band[1] if band[1] else omegas[-1]
    # closed form through the two anchors, solved here from its 2x2 system
    alpha, beta = np.linalg.solve([[1 / (2 * wa), wa / 2], [1 / (2 * wb), wb / 2]], [0.02, 0.02])
    np.testing.assert_allclose(zeta, alpha / (2 * omegas) + beta * omegas / 2, rtol=1e-12)
    inside = (omegas > wa) & (omegas < wb)
    assert np.all(zeta[inside] < 0.02)
    if not band[0]:
        assert zeta[0] == pytest.approx(0.02, rel=1e-12)
        assert zeta[-1] == pytest.approx(0.02, rel=1e-12)


def test_paper_girders_use_the_papers_mass_proportional_damping():
    """In the assembled paper system, girder mode j of the TBI beam has 0.01 / j^2."""
    sc = tt.load_case("paper", {"with_track": False})
    system = tt.assemble(sc)
    assert sc.bridge.right.damping_model == "mass"
    dofs = [i for i, n in enumerate(system.names) if n.startswith("bridge.right.q")]
    K, C, m = (np.diag(a)[dofs] for a in (system.K0, system.C0, np.diag(system.mass)))
    zeta = C / (2 * np.sqrt(K * m))
    np.testing.assert_allclose(zeta, 0.01 / np.arange(1, len(dofs) + 1) ** 2, rtol=1e-12)


def test_damping_model_is_validated():
    with pytest.raises(tt.ParameterError, match="damping_model"):
        tt.load_case("paper", {"bridge.damping_model": "viscous"})
