"""Assembly: element matrices, symmetry, the moving contacts' linearization, beam modes."""

import math

import numpy as np
import pytest

import ttbis_core as tt
from ttbis_core.assembly import RIGID_DOFS, WHEELSET_DOFS, Assembler
from ttbis_core.params import Body

GRAVITY = 9.81  # m/s^2


def _body(mass=1000.0):
    return Body(mass=mass, Ix=100.0, Iy=200.0, Iz=300.0, height=1.0)


def _index(system, name):
    return system.names.index(name)


def _beam_dofs(system, beam):
    return [i for i, n in enumerate(system.names) if n.startswith(beam + ".q")]


# --------------------------------------------------------------------------- elements
def test_point_map_is_small_rotation_cross_product():
    """u = r + theta x p with theta = (roll, pitch, yaw), checked term by term."""
    asm = Assembler()
    body = asm.add_body("b", _body(), RIGID_DOFS)
    ux, uy, uz = (dict(row) for row in body.point((2.0, 0.5, -1.0)))
    d = body.dofs
    assert ux == {d["pitch"]: -1.0, d["yaw"]: -0.5}  # pitch * pz - yaw * py
    assert uy == {d["sway"]: 1.0, d["yaw"]: 2.0, d["roll"]: 1.0}  # sway + yaw px - roll pz
    assert uz == {d["bounce"]: 1.0, d["roll"]: 0.5, d["pitch"]: -2.0}  # bounce + roll py - pitch px


def test_vertical_spring_between_two_bodies_by_hand():
    """k a a^T with a = e_B - e_A; lever arms: roll by py, pitch by -px."""
    k, c = 3.0e5, 2.0e3
    asm = Assembler()
    upper = asm.add_body("upper", _body(), RIGID_DOFS)
    lower = asm.add_body("lower", _body(), WHEELSET_DOFS)
    asm.add_spring(upper, (2.0, 0.5, -1.0), lower, (0.3, -0.7, 0.2), "z", k, c)
    a = np.zeros(asm.size)
    a[upper.dofs["bounce"]] = -1.0
    a[upper.dofs["roll"]] = -0.5
    a[upper.dofs["pitch"]] = +2.0
    a[lower.dofs["bounce"]] = +1.0
    a[lower.dofs["roll"]] = -0.7  # a wheelset has no pitch: its -px term is absent
    np.testing.assert_array_equal(asm.stiffness(), k * np.outer(a, a))
    np.testing.assert_array_equal(asm.damping(), c * np.outer(a, a))
    K = asm.stiffness()
    assert K[upper.dofs["roll"], upper.dofs["pitch"]] == -1.0 * k  # (-0.5)(2.0) k, by hand


def test_lateral_spring_lever_arms():
    """A y spring at height pz: roll enters with -pz, yaw with px."""
    k = 1.0e5
    asm = Assembler()
    body = asm.add_body("b", _body(), RIGID_DOFS)
    asm.add_ground_spring(body, (1.5, 0.0, 0.8), "y", k)
    K = asm.stiffness()
    d = body.dofs
    assert K[d["sway"], d["sway"]] == k
    assert K[d["roll"], d["roll"]] == pytest.approx(k * 0.8**2, rel=1e-15)
    assert K[d["yaw"], d["yaw"]] == pytest.approx(k * 1.5**2, rel=1e-15)
    # a = (sway 1, yaw px, roll -pz): opposite signs for roll and yaw
    assert K[d["roll"], d["yaw"]] == pytest.approx(-k * 0.8 * 1.5, rel=1e-15)
    assert K[d["sway"], d["roll"]] == pytest.approx(-k * 0.8, rel=1e-15)
    assert K[d["sway"], d["yaw"]] == pytest.approx(k * 1.5, rel=1e-15)


def test_car_body_suspension_stiffness_by_hand(paper_system, paper):
    """Secondary suspension seen by the car body: 4 springs per direction."""
    car = paper.vehicle.car
    sec = car.secondary
    arm = car.body.height - sec.height  # stage below the body's centre of gravity: 0.8 m
    K = paper_system.K0
    i = {dof: _index(paper_system, f"car0.{dof}") for dof in RIGID_DOFS}
    assert K[i["bounce"], i["bounce"]] == pytest.approx(4 * sec.kz, rel=1e-14)
    assert K[i["sway"], i["sway"]] == pytest.approx(4 * sec.ky, rel=1e-14)
    # the weight carried by the springs 0.8 m below the centre of gravity takes W h of roll
    # and pitch stiffness (geometric stiffness); the longitudinal springs act at the centre
    # of gravity's height, so they add no pitch stiffness (no body can surge)
    weight_arm = car.body.mass * GRAVITY * arm
    roll = 4 * sec.kz * sec.semi_spacing**2 + 4 * sec.ky * arm**2 - weight_arm
    pitch = 4 * sec.kz * car.bogie_semi_spacing**2 - weight_arm
    yaw = 4 * sec.ky * car.bogie_semi_spacing**2 + 4 * sec.kx * sec.semi_spacing**2
    assert K[i["roll"], i["roll"]] == pytest.approx(roll, rel=1e-14)  # 1.243e6 N m
    assert K[i["pitch"], i["pitch"]] == pytest.approx(pitch, rel=1e-14)  # 8.083e7 N m
    assert K[i["yaw"], i["yaw"]] == pytest.approx(yaw, rel=1e-14)
    assert K[i["sway"], i["roll"]] == pytest.approx(-4 * sec.ky * arm, rel=1e-14)
    assert K[i["bounce"], i["pitch"]] == pytest.approx(0.0, abs=1e-6)  # symmetric bogies


# --------------------------------------------------------------------------- global matrices
@pytest.mark.parametrize("case", ["paper", "paper-tbi", "biggs", "yang-wu"])
def test_constant_matrices_symmetric_and_mass_positive(case):
    name, overrides = ("paper", {"with_track": False}) if case == "paper-tbi" else (case, {})
    system = tt.assemble(tt.load_case(name, overrides))
    for mat in (system.K0, system.C0):
        assert np.max(np.abs(mat - mat.T)) <= 1e-12 * np.max(np.abs(mat))  # measured exactly 0
    assert system.mass.ndim == 1 and np.all(system.mass > 0)
    assert len(system.names) == system.n == system.mass.size


def test_dof_count_of_the_paper_car(paper_system):
    """31 vehicle DOFs: car body and two bogies with 5 each, four wheelsets with 4."""
    vehicle = [n for n in paper_system.names if not n.split(".")[-1].startswith("q")]
    assert len(vehicle) == 31
    assert paper_system.n == 31 + 8 * 4  # rail, sleeper, ballast, girder per side, 4 modes


def test_contact_matrices_symmetric_without_contact_damping(paper_system):
    t = 0.3  # the front axle at 25 m: all four axles on the bridge
    K, C, f = paper_system.matrices(t)
    assert np.max(np.abs(K - K.T)) <= 1e-12 * np.max(np.abs(K))  # measured exactly 0
    np.testing.assert_array_equal(C, paper_system.C0)
    assert not np.allclose(K, paper_system.K0)  # the wheels do couple to the rails


def test_contact_damping_makes_stiffness_unsymmetric():
    """The damper's convective term c v dw/dx gives an unsymmetric K(t) (Yang & Wu)."""
    system = tt.assemble(tt.load_case("yang-wu"))
    K, _, _ = system.matrices(0.8)
    assert np.max(np.abs(K - K.T)) > 1e-4 * np.max(np.abs(K))  # measured 1.1e-3


@pytest.mark.parametrize("case", ["paper", "yang-wu", "biggs"])
def test_linearization_reproduces_rhs(case):
    """rhs(t, X) = A(t) X + b(t) exactly (the model is linear in the state)."""
    overrides = {"vehicle.c": 5.0e4} if case == "biggs" else {}
    system = tt.assemble(tt.load_case(case, overrides))
    rng = np.random.default_rng(1)
    t = 0.3
    X = 1e-3 * rng.standard_normal(2 * system.n)
    zero = system.rhs(t, np.zeros(2 * system.n))
    linear = system.rhs(t, X) - zero
    A = system.state_matrix(t)
    assert np.max(np.abs(linear - A @ X)) <= 1e-12 * np.max(np.abs(linear))
    _, _, f = system.matrices(t)
    n = system.n
    assert np.max(np.abs(zero[n:] - f / system.mass)) <= 1e-12 * np.max(np.abs(zero[n:]))


def test_undamped_paper_system_is_positive_definite(paper_system):
    """Eigenvalues of M^-1/2 K(t) M^-1/2 (real: K is symmetric) are all positive."""
    s = 1.0 / np.sqrt(paper_system.mass)
    for t in (0.0, 0.3, 0.5):
        K, _, _ = paper_system.matrices(t)
        lam = np.linalg.eigvalsh(s[:, None] * K * s[None, :])
        assert lam.min() > 0  # measured 4.6 (rad/s)^2: the car's lowest mode, 0.34 Hz
        A = paper_system.state_matrix(t)
        A[paper_system.n :, paper_system.n :] = 0.0  # drop the damping
        mu = np.linalg.eigvals(A)
        assert np.max(np.abs(mu.real)) < 1e-6 * np.max(np.abs(mu))  # purely imaginary
        assert np.max(np.abs(mu)) == pytest.approx(math.sqrt(lam.max()), rel=1e-9)


# --------------------------------------------------------------------------- beams and layers
@pytest.mark.parametrize("with_track", [False, True], ids=["TBI", "TTBIS"])
def test_girder_modal_mass_and_stiffness(paper, with_track):
    sc = tt.with_overrides(paper, {"with_track": with_track})
    system = tt.assemble(sc)
    L, rail = sc.bridge.length, sc.track.rail
    for side in ("right", "left"):
        beam = getattr(sc.bridge, side)
        EI, mu = (beam.EI, beam.mu) if with_track else (beam.EI + rail.EI, beam.mu + rail.mu)
        dofs = _beam_dofs(system, f"bridge.{side}")
        assert len(dofs) == sc.bridge.modes
        # the subgrade layer adds to the girder's diagonal with track
        layer_k = sc.track.kf / sc.track.spacing * L / 2 if with_track else 0.0
        layer_c = sc.track.cf / sc.track.spacing * L / 2 if with_track else 0.0
        for i, dof in enumerate(dofs, start=1):
            m = mu * L / 2
            assert system.mass[dof] == pytest.approx(m, rel=1e-15)
            bending = EI * (i * math.pi / L) ** 4 * L / 2
            assert system.K0[dof, dof] == pytest.approx(bending + layer_k, rel=1e-13)
            # mass-proportional damping (the paper's 2 mu omega w'): ratio / i^2 in mode i
            zeta = beam.damping / i**2 if beam.damping_model == "mass" else beam.damping
            modal = 2 * zeta * math.sqrt(bending * m)
            assert system.C0[dof, dof] == pytest.approx(modal + layer_c, rel=1e-12)


def test_layers_couple_mode_i_only_to_mode_i(paper_system, paper):
    """Pads, ballast and subgrade: diagonal blocks -k L / (2 spacing) between the layers."""
    track, L = paper.track, paper.bridge.length
    pairs = [
        ("rail", "sleeper", track.kp, track.cp),
        ("sleeper", "ballast", track.kb, track.cb),
        ("ballast", "bridge", track.kf, track.cf),
    ]
    K, C = paper_system.K0, paper_system.C0
    for side in ("right", "left"):
        for upper, lower, k, c in pairs:
            a = _beam_dofs(paper_system, f"{upper}.{side}")
            b = _beam_dofs(paper_system, f"{lower}.{side}")
            expected = -np.eye(len(a)) * L / 2 / track.spacing
            np.testing.assert_allclose(K[np.ix_(a, b)], k * expected, rtol=1e-14, atol=0)
            np.testing.assert_allclose(C[np.ix_(a, b)], c * expected, rtol=1e-14, atol=0)
        rail = _beam_dofs(paper_system, f"rail.{side}")
        girder = _beam_dofs(paper_system, f"bridge.{side}")
        assert np.all(K[np.ix_(rail, girder)] == 0.0)
    right = _beam_dofs(paper_system, "rail.right") + _beam_dofs(paper_system, "bridge.right")
    left = _beam_dofs(paper_system, "rail.left") + _beam_dofs(paper_system, "bridge.left")
    assert np.all(K[np.ix_(right, left)] == 0.0)  # the two sides meet only through the car


def test_sleeper_and_ballast_masses(paper_system, paper):
    track, L = paper.track, paper.bridge.length
    for layer, m in (("sleeper", track.ms), ("ballast", track.mba)):
        dofs = _beam_dofs(paper_system, f"{layer}.right")
        np.testing.assert_allclose(paper_system.mass[dofs], m / track.spacing * L / 2, rtol=1e-15)
