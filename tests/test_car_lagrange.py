"""The car's M, K and C against an independent derivation by Lagrange's equations.

``lagrange_car`` derives the matrices with sympy from the kinetic energy, the potential
energy (springs with their static preloads, and gravity) and the Rayleigh dissipation
function, about the static equilibrium, from the parameter values alone. Here they are
compared entry by entry with the vehicle block of the assembled model at ``t = 0``, when
every wheel stands on the rigid approach. Mutated scenarios show that the comparison
catches a swapped inertia, a wrong lever arm, semi-spacing or height.
"""

import numpy as np
import pytest
from lagrange_car import GRAVITY, derive

import ttbis_core as tt

RTOL = 1e-9  # of the largest entry of each matrix
SHOWN = 8  # worst entries named in a failure message


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def scenario():
    """One car on rigid ground: no track, no irregularity."""
    return tt.load_case("paper", {"with_track": False, "irregularity": False})


@pytest.fixture(scope="module")
def derived(scenario):
    """The sympy derivation from the scenario's parameters (about 2 s)."""
    return derive(scenario)


@pytest.fixture(scope="module")
def model(scenario):
    """The assembled model's vehicle matrices."""
    return vehicle_matrices(scenario)


def vehicle_matrices(scenario):
    """``{"names", "M", "K", "C"}`` of the assembled model's vehicle DOFs at ``t = 0``."""
    system = tt.assemble(scenario)
    vehicle = slice(system.n_structure, system.n)
    K, C, _ = system.matrices(0.0)
    return {
        "names": system.names[vehicle],
        "M": np.diag(system.mass[vehicle]),
        "K": K[vehicle, vehicle],
        "C": C[vehicle, vehicle],
    }


def derived_matrix(derived, which, names):
    """The derived ``M``, ``K`` or ``C`` in the DOF order of ``names``."""
    matrix = {"M": derived.mass, "K": derived.stiffness, "C": derived.damping}[which]
    order = [derived.names.index(name) for name in names]
    return matrix[np.ix_(order, order)]


def mismatches(actual, expected, names, rtol=RTOL):
    """Entries where ``actual`` and ``expected`` differ by more than ``rtol`` of the largest.

    Returns
    -------
    list of tuple
        ``(row name, column name, actual, expected)``, worst first.
    """
    scale = max(np.abs(expected).max(), np.abs(actual).max())
    error = np.abs(actual - expected)
    rows, cols = np.nonzero(error > rtol * scale)
    worst = np.argsort(-error[rows, cols])
    return [
        (names[rows[k]], names[cols[k]], actual[rows[k], cols[k]], expected[rows[k], cols[k]])
        for k in worst
    ]


def report(bad):
    """The worst mismatching entries, one per line."""
    lines = [f"  [{r}, {c}]: model {a:.9g}, Lagrange {e:.9g}" for r, c, a, e in bad[:SHOWN]]
    return f"{len(bad)} entries differ:\n" + "\n".join(lines)


def compare(model, derived, which):
    """Mismatches of the model's matrix ``which`` against the derivation."""
    names = model["names"]
    return mismatches(model[which], derived_matrix(derived, which, names), names)


# --------------------------------------------------------------------------- the derivation
def test_dofs_are_the_models(model, derived):
    """Both have the car's 31 DOFs under the same names."""
    assert len(derived.names) == 31
    assert sorted(derived.names) == sorted(model["names"])


def test_preloads_are_static_equilibrium(derived, scenario):
    """dV/dq = 0 at rest: the spring preloads balance the weights in every DOF."""
    car = scenario.vehicle.car
    weight = (car.body.mass + 2 * car.bogie.mass + 4 * car.wheelset.mass) * GRAVITY
    assert np.max(np.abs(derived.gradient)) < 1e-12 * weight


@pytest.mark.parametrize("which", ["M", "K", "C"])
def test_derived_matrices_are_symmetric(derived, which):
    matrix = derived_matrix(derived, which, derived.names)
    np.testing.assert_array_equal(matrix, matrix.T)


# --------------------------------------------------------------------------- entry by entry
@pytest.mark.parametrize("which", ["M", "K", "C"])
def test_model_matches_lagrange(model, derived, which):
    """Every vehicle entry of M, K (with geometric stiffness) and C at t = 0."""
    bad = compare(model, derived, which)
    assert not bad, report(bad)


def car_body_roll_stiffness(car):
    """``4 kz b^2 + 4 ky (h_c - H)^2 - m g (h_c - H)`` of the secondary stage, by hand."""
    s = car.secondary
    arm = car.body.height - s.height
    return 4 * s.kz * s.semi_spacing**2 + 4 * s.ky * arm**2 - car.body.mass * GRAVITY * arm


@pytest.mark.parametrize("source", ["Lagrange", "model"])
def test_car_body_roll_stiffness_by_hand(model, derived, scenario, source):
    """K[car0.roll, car0.roll]: springs' roll stiffness less the body's m g h."""
    names = model["names"]
    K = model["K"] if source == "model" else derived_matrix(derived, "K", names)
    i = names.index("car0.roll")
    expected = car_body_roll_stiffness(scenario.vehicle.car)
    assert K[i, i] == pytest.approx(expected, rel=1e-12)


# --------------------------------------------------------------------------- sensitivity
def swapped(part, a, b):
    """Overrides that swap the inertias ``a`` and ``b`` of ``car.{part}``."""

    def overrides(car):
        body = getattr(car, part)
        return {f"car.{part}.{a}": getattr(body, b), f"car.{part}.{b}": getattr(body, a)}

    return overrides


def changed(name, delta):
    """Overrides that add ``delta`` to ``car.{name}``."""

    def overrides(car):
        value = car
        for field in name.split("."):
            value = getattr(value, field)
        return {f"car.{name}": value + delta}

    return overrides


MUTATIONS = {
    "body_Ix_Iz_swapped": (swapped("body", "Ix", "Iz"), "M"),
    "bogie_Iy_Iz_swapped": (swapped("bogie", "Iy", "Iz"), "M"),
    "secondary_semi_spacing": (changed("secondary.semi_spacing", 0.05), "KC"),
    "primary_semi_spacing": (changed("primary.semi_spacing", 0.05), "KC"),
    "bogie_semi_spacing": (changed("bogie_semi_spacing", 0.1), "KC"),
    "axle_semi_spacing": (changed("axle_semi_spacing", 0.05), "KC"),
    "contact_semi_spacing": (changed("contact_semi_spacing", 0.01), "K"),
    "body_height": (changed("body.height", 0.05), "KC"),
    "bogie_height": (changed("bogie.height", 0.05), "KC"),
    "secondary_height": (changed("secondary.height", 0.05), "KC"),
    "primary_height": (changed("primary.height", 0.05), "K"),
}
CASES = [(m, which) for m, (_, matrices) in MUTATIONS.items() for which in matrices]


@pytest.mark.parametrize(("mutation", "which"), CASES, ids=[f"{m}-{w}" for m, w in CASES])
def test_mutated_model_disagrees(scenario, model, derived, mutation, which):
    """The derivation from the original parameters flags an entry that the mutation changed.

    Requiring the flagged entry to be one the mutation changed keeps the test meaningful
    even if some entries of the unmutated model were wrong.
    """
    overrides = MUTATIONS[mutation][0](scenario.vehicle.car)
    mutated = vehicle_matrices(tt.with_overrides(scenario, overrides))
    names = mutated["names"]
    changed_entries = {e[:2] for e in mismatches(mutated[which], model[which], names)}
    flagged = [e for e in compare(mutated, derived, which) if e[:2] in changed_entries]
    assert flagged, f"{mutation} went unnoticed in {which}"
