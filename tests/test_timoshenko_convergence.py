"""Timoshenko rails: the run says its wheel channels are not converged, and they are not.

The rail element's own shear flexibility under a wheel (``l / (4 kGA)`` at mid-element, 0
at its nodes, :mod:`ttbis_core.coupled.bubble`) is 0.35 of the wheel's contact flexibility
at the defaults with kGA = 2.5e8 N; as the wheel crosses each element it varies, and the
wheelset accelerations and contact forces converge only slowly with the mesh (measured with
``converge``: 5.4, 3.4 and 2.0 % of their peaks off at 2, 4 and 8 elements per spacing,
against four times the elements). A run with Timoshenko rails whose ratio exceeds
:data:`ttbis_core.simulate.TIMOSHENKO_SHEAR_RATIO` warns and reports
``info["converged"] = False``. What must be shown, on the model's outputs: that such a run
is indeed not converged by the mesh (the convergence check, over 0.5 s: 4.4 %), while the
same run on Euler-Bernoulli rails is (0.26 %); and that a shear rigidity high enough makes
the warning go.
"""

from __future__ import annotations

import warnings

import pytest

import ttbis_core as tt
from ttbis_core.convergence import TOLERANCE, check_convergence

TIMOSHENKO = {"track.rail_theory": "timoshenko", "track.rail_kGA": 2.5e8}
SHORT = {"duration": 0.5}


def _accuracy_warnings(overrides):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = tt.simulate(tt.load_case("discrete", {"duration": 0.02, **overrides}))
    return result, [w for w in caught if issubclass(w.category, tt.AccuracyWarning)]


def test_timoshenko_rails_at_the_default_mesh_warn_and_are_not_converged():
    result, caught = _accuracy_warnings(TIMOSHENKO)
    assert len(caught) == 1 and "Timoshenko rails" in str(caught[0].message)
    assert "euler-bernoulli" in str(caught[0].message)  # what to change
    assert result.info["converged"] is False
    assert result.info["timoshenko_shear_ratio"] == pytest.approx(0.35, abs=0.01)


def test_euler_bernoulli_and_a_stiff_shear_rail_do_not_warn():
    for overrides in ({}, {**TIMOSHENKO, "track.rail_kGA": 1e12}):
        result, caught = _accuracy_warnings(overrides)
        assert caught == [], overrides
        assert result.info["converged"] is True


def test_the_warning_is_the_models_own_mesh_convergence():
    with pytest.warns(tt.AccuracyWarning, match="Timoshenko rails"):
        check = check_convergence(tt.load_case("discrete", {**SHORT, **TIMOSHENKO}))
    assert not check.converged
    worst = check.table.iloc[0]
    assert worst["quantity"] == "acceleration" and worst.name.startswith("wheelset")
    assert worst["mesh"] > 4 * TOLERANCE  # measured 4.4 %
    assert worst["mesh"] > 2 * worst["step"]  # the mesh, not the step
    bernoulli = check_convergence(tt.load_case("discrete", SHORT))
    assert bernoulli.converged  # measured 0.26 %
