"""The convergence check of any scenario (:mod:`ttbis_core.convergence`) and its subcommand.

What it must show, on the model's outputs: the observed order of the step's error is the
integrator's (RK4 4 on the paper's track, Newmark 2 on the discrete track); the built-in
discrete case at its defaults is converged over its first 0.5 s (as the convergence study of
``tests/test_discrete_physics.py`` says: 0.20 %), and the coarse sweep settings (2e-4 s, one
element per spacing) are not, by the accelerations, while displacements stay within 0.5 %.

Measured (this machine): the case ``discrete`` over 0.5 s, worst 0.19 % (girder
acceleration; 0.26 %, a wheelset's, when the train started at rest); at 2e-4 s and 1
element, worst 0.77 % (girder acceleration), displacements 0.09 %, forces 0.20 %; the paper
case over 1 s, observed order 4.00 (median).
"""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd
import pytest

import ttbis_core as tt
from ttbis_core.convergence import TOLERANCE, check_convergence

SHORT = {"duration": 0.5}
COARSE = {"dt": 2e-4, "output_every": 5, "track.elements_per_spacing": 1}


@pytest.fixture(scope="module")
def default_check():
    return check_convergence(tt.load_case("discrete", SHORT))


@pytest.fixture(scope="module")
def coarse_check():
    with pytest.warns(tt.AccuracyWarning, match="coarser than"):
        return check_convergence(tt.load_case("discrete", {**SHORT, **COARSE}))


def test_the_discrete_defaults_are_converged(default_check):
    check = default_check
    assert check.converged
    assert check.table["worst"].iloc[0] < TOLERANCE  # 0.19 %
    assert check.table["mesh"].notna().all()  # the mesh was refined too
    assert "position" not in check.table.index
    assert check.summary()[0].startswith("converged at dt = 0.0001 s, 2 element(s)")


def test_newmark_shows_second_order(default_check):
    order = default_check.table["order"].dropna()
    assert len(order) > 50
    assert order.median() == pytest.approx(2.0, abs=0.05)  # measured 2.000


def test_the_coarse_settings_fail_by_the_accelerations_only(coarse_check):
    check = coarse_check
    assert not check.converged
    worst = check.table.iloc[0]
    assert worst["quantity"] == "acceleration" and worst["worst"] > TOLERANCE  # 0.77 %
    quantities = check.by_quantity()
    assert quantities.loc["displacement", "converged"]  # 0.09 %
    assert not quantities.loc["acceleration", "converged"]
    assert check.summary()[0].startswith("NOT converged at dt = 0.0002 s, 1 element(s)")


def test_rk4_shows_fourth_order_on_the_paper_track():
    check = check_convergence(tt.load_case("paper", {"duration": 1.0}))
    assert check.method == "rk4" and check.table["mesh"].isna().all()  # modes kept
    assert check.table["order"].median() == pytest.approx(4.0, abs=0.1)  # measured 4.00
    assert check.converged  # the default step 2.5e-4 s: worst 0.31 % (rail acceleration)


def test_the_differences_are_the_channels_own():
    """The table's difference is max |coarse - fine| / peak, recomputed from the runs here."""
    sc = tt.load_case("paper", {"duration": 0.3, "dt": 5e-4})
    check = check_convergence(sc)
    quarter = {"dt": sc.dt / 4, "output_every": 4 * sc.output_every}
    fine = tt.simulate(tt.with_overrides(sc, quarter))
    channel = "contact0.1.right"
    a, b = check.base.frame[channel], fine.frame[channel]
    assert np.allclose(a.index, b.index)
    expected = (a - b).abs().max() / b.abs().max()
    assert check.table.loc[channel, "step"] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("tolerance", [0.0, 1.0, float("nan"), -0.1])
def test_a_bad_tolerance_is_refused(tolerance):
    with pytest.raises(tt.ParameterError, match="tolerance"):
        check_convergence(tt.load_case("paper", {"duration": 0.01}), tolerance)


def _cli(*argv):
    """The exit status of ``converge ARGV`` on a throwaway parser, under the policy."""
    from ttbis_core import cli, convergence_cli

    parser = argparse.ArgumentParser(prog="ttbis")
    convergence_cli.add_parser(parser.add_subparsers(dest="command"))
    return cli.execute(parser.parse_args(["converge", *argv]))


def test_the_subcommand_says_converged_or_not_by_its_status(tmp_path, capsys):
    short = ["--case", "paper", "--set", "duration=0.3"]
    out = tmp_path / "check.csv"
    assert _cli(*short, "--out", str(out)) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("converged at dt = 0.00025 s:")
    table = pd.read_csv(out, index_col=0)
    assert {"quantity", "step", "order", "mesh", "worst", "converged"} <= set(table.columns)
    assert _cli(*short, "--set", "dt=8e-4") == 1  # RK4 near its stability limit: not converged
    captured = capsys.readouterr()
    assert captured.out.startswith("NOT converged") and "not within 0.50%" in captured.err
    assert _cli(*short, "--tolerance", "2") == 2
    assert "tolerance" in capsys.readouterr().err
