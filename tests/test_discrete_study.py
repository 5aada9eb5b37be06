"""The discrete-track studies' tables (:mod:`ttbis_core.discrete_study`), on their own numbers.

The lateral comparison: both tracks carry the same car over the same lateral rail profiles
(``german-low``, seed 1); the paper's rails bend laterally in their modes, the discrete
track's do not move laterally. Measured (discrete / paper): car body sway, roll and yaw
accelerations 0.984 / 1.072 / 0.979; the largest lateral wheel force over the run 0.72
(the paper's, 41.9 kN, comes as the wheels leave the bridge onto its rigid exit); with every
wheel on the span 0.95 (30.0 against 31.5 kN).
"""

import numpy as np
import pytest

from ttbis_core import discrete_study


@pytest.fixture(scope="module")
def lateral():
    runs = discrete_study.track_models({"irregularity.spectrum": "german-low", "duration": 1.0})
    return runs, discrete_study.lateral_table(runs)


def test_the_car_body_moves_laterally_alike_on_both_tracks(lateral):
    _, table = lateral
    ratio = table["discrete / paper"]
    for channel in discrete_study.LATERAL_CHANNELS:
        assert ratio[channel] == pytest.approx(1.0, abs=0.1)  # measured within 7.2 %
    assert ratio["car0.sway.acc"] == pytest.approx(1.0, abs=0.03)  # measured -1.6 %


def test_on_the_span_the_wheels_lateral_forces_agree(lateral):
    runs, table = lateral
    on_span = table.loc["the same, every wheel on the span (kN)"]
    overall = table.loc["largest wheel lateral force (kN)"]
    assert (on_span[["paper", "discrete"]] <= overall[["paper", "discrete"]]).all()
    assert on_span["discrete / paper"] == pytest.approx(1.0, abs=0.08)  # measured -4.8 %
    # the window is where every wheel is on the span: the discrete run's first axle
    # position, the paper's speed times time
    discrete = runs["discrete"]
    lateral_forces = discrete.frame.filter(regex=r"\.lateral$").abs()
    x = discrete.frame["position"]
    length = 2 * (discrete.scenario.vehicle.car.bogie_semi_spacing)
    length += 2 * discrete.scenario.vehicle.car.axle_semi_spacing
    window = (x >= length) & (x <= discrete.scenario.bridge.length)
    expected = lateral_forces[window.to_numpy()].max().max() / 1e3
    assert on_span["discrete"] == pytest.approx(expected, rel=1e-12)
    assert np.isfinite(table.to_numpy()).all()


def test_the_line_ends_table_compares_the_rail_end_variants():
    table = discrete_study.line_ends_table(duration=1.2)
    assert list(table.index) == list(discrete_study.RAIL_ENDS)
    assert (table["crossings"] == 4).all()  # the front bogie has rolled off by 1.2 s
    assert not table.loc["track", "warned"] and table.loc[["hinged", "clamped"], "warned"].all()
    assert table.loc["track", "after_min"] > 0.0  # 10 kN
    assert table.loc["track", "after_max"] < 1.1 * table.loc["track", "on_line_max"]
    assert (table.loc[["hinged", "clamped"], "after_min"] < 0.0).all()  # -143 / -78 kN


def test_the_start_table_compares_the_starts():
    """Measured (first 20 ms, default pads): 2.09 against 4.68 m/s^2, loads 65.6-69.3 kN
    against 63.8-71.5 kN."""
    table = discrete_study.start_table(discrete_study.start_runs())
    assert list(table.index) == ["moving", "rest"]
    moving, rest = table.loc["moving"], table.loc["rest"]
    assert moving["wheelset_acc_max"] < 0.6 * rest["wheelset_acc_max"]
    assert rest["load_min"] < moving["load_min"] < moving["load_max"] < rest["load_max"]


def test_the_scheme_table_reads_the_runs_it_is_given():
    runs = discrete_study.scheme_runs(duration=0.3)
    table = discrete_study.scheme_table(runs)
    errors = discrete_study.scheme_errors(runs)
    assert list(table.index) == list(discrete_study.SCHEMES)
    assert table["converged"].all()  # 0.3 s is short for the yaw's drift
    # the channel's error history peaks at the table's worst over the four wheelsets, or below
    assert (errors.max() <= table["yaw_error_pct"] + 1e-12).all()
    assert (
        table.loc["average", "phase_drift_rad"] > 1e3 * table.loc["fox-goodwin", "phase_drift_rad"]
    )
    assert errors.index.equals(runs["average"][0].frame.index)
