"""Every reported channel is converged at the default step (issue: physics corrections, 4).

The default ``dt`` of the paper's case must give every column of the frame within
0.5 % of its peak of a run at a quarter of the step, with and without track. The RK4
accuracy limit (:attr:`ttbis_core.System.accuracy_limit`) says when a step is too
coarse for that, and the run warns.
"""

from __future__ import annotations

import warnings

import pytest

import ttbis_core as tt

TOLERANCE = 0.005  # of each channel's peak


def _pair(overrides, dt=None):
    """The frames of a run at ``dt`` (default: the case's) and of one at a quarter of it."""
    sc = tt.load_case("paper", overrides)
    dt = dt or sc.dt
    every = sc.output_every * sc.dt / dt  # compare at the same stored times
    coarse = tt.with_overrides(sc, {"dt": dt, "output_every": max(1, round(every))})
    fine = tt.with_overrides(coarse, {"dt": dt / 4, "output_every": 4 * coarse.output_every})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return tt.simulate(coarse), tt.simulate(fine)


def _errors(coarse, fine):
    """max |coarse - fine| over the history, over the fine run's peak, per channel."""
    diff = (coarse.frame - fine.frame).abs().max()
    return (diff / fine.peaks()).sort_values(ascending=False)


@pytest.mark.parametrize("with_track", [False, True], ids=["TBI", "TTBIS"])
def test_every_channel_converged_at_the_default_step(with_track):
    coarse, fine = _pair({"with_track": with_track})
    assert coarse.info["converged"] is True
    err = _errors(coarse, fine)
    # measured worst: TBI wheelset bounce acceleration 0.23 %, TTBIS rail acceleration 0.31 %
    assert err.iloc[0] < TOLERANCE, f"{err.index[0]} is off by {err.iloc[0]:.2%} of its peak"
    assert len(err) == len(coarse.frame.columns)


def test_the_old_default_step_was_not_converged_and_now_warns():
    """At 5e-4 s (the previous default) contact forces and rail accelerations are off by 3-7 %."""
    sc = tt.load_case("paper", {"dt": 5e-4, "output_every": 2})
    with pytest.warns(tt.AccuracyWarning, match="use dt <="):
        result = tt.simulate(tt.with_overrides(sc, {"duration": 0.05}))
    assert result.info["converged"] is False
    coarse, fine = _pair({"duration": 2.0}, dt=5e-4)
    err = _errors(coarse, fine)
    assert err.iloc[0] > 2 * TOLERANCE  # measured 7 % (rail.right.mid.acc)
    assert coarse.info["accuracy_dt"] < 5e-4


def test_accuracy_limit_shrinks_with_stiffer_pads():
    """Ten times stiffer pads raise the track's frequency: the limit falls below the default."""
    base = tt.assemble(tt.load_case("paper"))
    stiff = tt.assemble(tt.load_case("paper", {"track.kp": 10 * base.scenario.track.kp}))
    assert stiff.accuracy_limit < base.scenario.dt < base.accuracy_limit
