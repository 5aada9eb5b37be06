"""Studies of the discrete track as data: the paper's model against it, passage and speeds.

Compute, then draw: these functions run passages and return results and tables;
:mod:`ttbis_core.discrete_plot` draws them.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Mapping

import pandas as pd

from .cases import load_case, with_overrides
from .model import WHEEL_LOADS
from .registry import part_of
from .simulate import Result, simulate

#: the channels the comparisons report: car body, girders, a contact force, the ballast
CHANNELS = (
    "car0.bounce",
    "car0.bounce.acc",
    "bridge.right.mid",
    "bridge.right.mid.acc",
    "contact0.1.right",
    "ballast.right.max",
)
#: the car body's lateral channels the lateral comparison reports
LATERAL_CHANNELS = ("car0.sway.acc", "car0.roll.acc", "car0.yaw.acc")
#: the vehicle's schemes :func:`scheme_runs` compares (``track.vehicle_scheme``), the default
#: first
SCHEMES = ("fox-goodwin", "average")
#: the channel the schemes are compared on: the undamped wheelset yaw's acceleration
SCHEME_CHANNEL = "wheelset0.1.yaw.acc"


def scheme_runs(
    overrides: Mapping[str, object] | None = None, duration: float = 3.0, refine: int = 4
) -> dict[str, tuple[Result, Result]]:
    """The case ``discrete`` with each vehicle scheme, at its step and at ``dt / refine``.

    Parameters
    ----------
    overrides : mapping, optional
        Applied to the case ``discrete``.
    duration : float
        Run time (s): the undamped wheelset yaw drifts in phase with it.
    refine : int
        The finer run's step is ``dt / refine`` (stored every ``refine`` steps, at the
        coarser run's times).

    Returns
    -------
    dict
        ``{scheme: (run, finer run)}`` for ``track.vehicle_scheme`` ``"fox-goodwin"`` (the
        default) and ``"average"``.
    """
    sc = load_case("discrete", {**dict(overrides or {}), "duration": duration, "output_every": 1})
    finer = {"dt": sc.dt / refine, "output_every": refine}
    runs = {}
    for scheme in SCHEMES:
        base = with_overrides(sc, {"track.vehicle_scheme": scheme})
        runs[scheme] = (_quiet(base), _quiet(with_overrides(base, finer)))
    return runs


def scheme_errors(
    runs: Mapping[str, tuple[Result, Result]], channel: str = SCHEME_CHANNEL
) -> pd.DataFrame:
    """Each scheme's step error on ``channel`` through the run, in % of its peak.

    Parameters
    ----------
    runs : mapping
        ``{scheme: (run, finer run)}``, as :func:`scheme_runs` returns.
    channel : str
        The channel compared.

    Returns
    -------
    pandas.DataFrame
        Indexed by time (s), a column per scheme: ``|run - finer| / max|finer|`` (%).
    """
    columns = {}
    for scheme, (base, fine) in runs.items():
        a, b = base.frame[channel], fine.frame[channel].reindex(base.frame.index, method="nearest")
        columns[scheme] = 100.0 * (a - b).abs() / b.abs().max()
    return pd.DataFrame(columns)


def scheme_table(runs: Mapping[str, tuple[Result, Result]]) -> pd.DataFrame:
    """What each vehicle scheme gives over the run: the yaw's error, its drift, the verdict.

    Parameters
    ----------
    runs : mapping
        ``{scheme: (run, finer run)}``, as :func:`scheme_runs` returns.

    Returns
    -------
    pandas.DataFrame
        Index the schemes; columns ``yaw_error_pct`` (the wheelsets' yaw accelerations' largest
        step error, % of their peak), ``phase_drift_rad`` (``info["lateral_phase_drift"]``)
        and ``converged`` (``info["converged"]``).
    """
    rows = {}
    for scheme, (base, fine) in runs.items():
        yaw = base.frame.filter(regex=r"^wheelset.*\.yaw\.acc$").columns
        a, b = base.frame[yaw], fine.frame[yaw].reindex(base.frame.index, method="nearest")
        rows[scheme] = {
            "yaw_error_pct": float(100.0 * ((a - b).abs().max() / b.abs().max()).max()),
            "phase_drift_rad": base.info["lateral_phase_drift"],
            "converged": bool(base.info["converged"]),
        }
    table = pd.DataFrame.from_dict(rows, orient="index")
    table.index.name = "vehicle_scheme"
    return table


#: a coarser step and mesh for speed sweeps (every channel within 0.56 % of its peak of the
#: default's, measured on the case discrete over its first 0.5 s; 0.61 % with the vehicle
#: at the average acceleration)
SWEEP = {"dt": 2e-4, "track.elements_per_spacing": 1, "output_every": 5}


def _quiet(scenario, history=True):
    """``simulate`` without the contact-loss warning (recorded in ``info``)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return simulate(scenario, history=history)


def track_models(overrides: Mapping[str, object] | None = None) -> dict[str, Result]:
    """The reference passage on the paper's track and on the discrete track.

    Parameters
    ----------
    overrides : mapping, optional
        Applied to both cases (``speed``, ``irregularity``...).

    Returns
    -------
    dict
        ``{"paper": Result, "discrete": Result}``: the case ``paper`` (RK4, rigid approaches)
        run for the case ``discrete``'s duration, and the case ``discrete``.
    """
    discrete = load_case("discrete", overrides)
    paper = load_case("paper", {**dict(overrides or {}), "duration": discrete.duration})
    return {"paper": _quiet(paper), "discrete": _quiet(discrete)}


def peak_table(runs: Mapping[str, Result], channels: Iterable[str] = CHANNELS) -> pd.DataFrame:
    """Largest and smallest value of each channel per track model.

    Parameters
    ----------
    runs : mapping
        ``{model: Result}`` (see :func:`track_models`).
    channels : iterable of str
        Channels (those a model lacks, such as the ballast force of the paper's, are NaN).

    Returns
    -------
    pandas.DataFrame
        Rows ``(channel, "peak" | "minimum")``, one column per model, and ``discrete / paper``.
    """
    channels = list(channels)
    data = {}
    for model, result in runs.items():
        peak = result.peaks().reindex(channels)
        low = result.minima().reindex(channels)
        data[model] = pd.concat({"peak": peak, "minimum": low}).swaplevel().sort_index()
    table = pd.DataFrame(data).reindex(pd.MultiIndex.from_product([channels, ["peak", "minimum"]]))
    if {"paper", "discrete"} <= set(table.columns):
        table["discrete / paper"] = table["discrete"] / table["paper"]
    return table


def lateral_table(runs: Mapping[str, Result]) -> pd.DataFrame:
    """The lateral response per track model: car body, and the wheels' lateral forces.

    Parameters
    ----------
    runs : mapping
        ``{model: Result}`` (see :func:`track_models`) with lateral rail profiles.

    Returns
    -------
    pandas.DataFrame
        One column per model (and ``discrete / paper``); rows the peaks of
        :data:`LATERAL_CHANNELS` (m/s^2, rad/s^2), the largest lateral force of any wheel
        over the run (kN) and while every wheel is on the span (kN): the paper's track
        ends at the abutments, where its vertical forces jump.
    """
    rows = {}
    for model, result in runs.items():
        sc, frame = result.scenario, result.frame
        x = frame["position"] if "position" in frame else sc.speed * frame.index.to_series()
        length = part_of(sc.vehicle).length_on(sc.vehicle, sc.bridge)
        on_span = ((x >= length) & (x <= sc.bridge.length)).to_numpy()
        lateral = frame.filter(regex=r"\.lateral$").abs()
        rows[model] = {
            **result.peaks().reindex(list(LATERAL_CHANNELS)).to_dict(),
            "largest wheel lateral force (kN)": lateral.max().max() / 1e3,
            "the same, every wheel on the span (kN)": lateral[on_span].max().max() / 1e3,
        }
    table = pd.DataFrame(rows)
    if {"paper", "discrete"} <= set(table.columns):
        table["discrete / paper"] = table["discrete"] / table["paper"]
    return table


def speed_sweep(
    speeds: Iterable[float], channels: Iterable[str] = CHANNELS, coarse: bool = True
) -> pd.DataFrame:
    """Peaks of the reference passage on both track models over a range of speeds.

    Parameters
    ----------
    speeds : iterable of float
        Speeds (m/s); the duration keeps the first axle on the discrete line.
    channels : iterable of str
        Channels reported.
    coarse : bool
        Run the discrete track at :data:`SWEEP`'s step and mesh.

    Returns
    -------
    pandas.DataFrame
        Index ``speed``; columns ``(model, channel)``: the peak of each, and
        ``(model, "contact minimum")``, the smallest wheel-rail force.
    """
    channels = list(channels)
    base = load_case("discrete", SWEEP if coarse else None)
    travel = base.speed * base.duration  # what the first axle covers in the case
    rows = {}
    for v in speeds:
        runs = {}
        discrete = with_overrides(base, {"speed": v, "duration": travel / v})
        paper = load_case("paper", {"speed": v, "duration": travel / v})
        for model, sc in (("paper", paper), ("discrete", discrete)):
            result = _quiet(sc, history=False)
            runs[(model, "contact minimum")] = result.minima().filter(regex=WHEEL_LOADS).min()
            for ch in channels:
                runs[(model, ch)] = result.peaks().get(ch, float("nan"))
        rows[float(v)] = runs
    table = pd.DataFrame.from_dict(rows, orient="index")
    table.index.name = "speed"
    table.columns = pd.MultiIndex.from_tuples(table.columns)
    return table


#: the step at which the Hertz wheels' landings converge (see ``simulate.DISCRETE_IMPACT_STEP``)
LANDING_STEP = 5e-5


def contact_laws(speed: float = 90.0, overrides: Mapping[str, object] | None = None) -> dict:
    """The reference passage on the discrete track with the linear and the Hertz contact.

    Parameters
    ----------
    speed : float
        Speed (m/s); the duration keeps the first axle on the line (as :func:`speed_sweep`).
    overrides : mapping, optional
        Applied to both runs.

    Returns
    -------
    dict
        ``{"linear": Result, "hertz": Result}`` at :data:`LANDING_STEP` (the linearised
        Hertz spring at the static load against the law with lift-off).
    """
    base = load_case("discrete")
    travel = base.speed * base.duration
    common = {"speed": speed, "duration": travel / speed, "dt": LANDING_STEP, "output_every": 20}
    common.update(overrides or {})
    return {
        law: _quiet(
            load_case("discrete", {**common, "contact.model": law, "contact.stiffness": 0.0})
        )
        for law in ("linear", "hertz")
    }


def contact_table(runs: Mapping[str, Result]) -> pd.DataFrame:
    """Wheel-rail forces of runs: largest, smallest, and the losses of contact.

    Parameters
    ----------
    runs : mapping of str to Result
        Runs by label (from :func:`contact_laws`).

    Returns
    -------
    pandas.DataFrame
        Index the labels; columns ``largest (kN)``, ``smallest (kN)``, ``losses`` (intervals
        with no compressive force: the Hertz wheel in the air, or the linear spring pulling)
        and ``time without contact (ms)``.
    """
    rows = {}
    for label, result in runs.items():
        contacts = result.peaks().filter(regex=WHEEL_LOADS).index
        losses = result.info["contact_losses"]
        rows[label] = {
            "largest (kN)": result.peaks()[contacts].max() / 1e3,
            "smallest (kN)": result.minima()[contacts].min() / 1e3,
            "losses": 0 if losses is None else len(losses),
            "time without contact (ms)": 0.0 if losses is None else losses["duration"].sum() * 1e3,
        }
    return pd.DataFrame.from_dict(rows, orient="index")


#: a light viaduct for sweeps and sliders: 3 of the viaduct's spans, 6 cars, short approaches,
#: smooth rails, a coarse step and mesh (the girders' response is low-frequency)
LIGHT_VIADUCT = {
    "bridge.spans": 3,
    "track.approach": 10.0,
    "vehicle.cars": 6,
    "track.elements_per_spacing": 1,
    "dt": 5e-4,
    "output_every": 4,
    "irregularity": False,
}


def first_frequency(scenario: object) -> float:
    """The lowest natural frequency of the scenario's line (Hz): its girders' first bending.

    Parameters
    ----------
    scenario : Scenario
        On the discrete track.

    Returns
    -------
    float
        From the line's stiffness and mass (track on the girders included).
    """
    import numpy as np
    from scipy.sparse.linalg import eigsh

    from .coupled import CoupledSystem

    line = CoupledSystem(scenario).line
    lam = eigsh(line.K, k=1, M=line.M, sigma=0, which="LM", return_eigenvectors=False)[0]
    return float(np.sqrt(lam) / (2 * np.pi))


def resonance_speeds(scenario: object, orders: Iterable[int] = (1, 2, 3)) -> pd.Series:
    """The resonance speeds ``n0 D / i`` of a regular train of cars over the viaduct.

    Parameters
    ----------
    scenario : Scenario
        On the discrete track; its train's car spacing is ``D``.
    orders : iterable of int
        The orders ``i``.

    Returns
    -------
    pandas.Series
        Speed (m/s) by order.
    """
    from .vehicles import car_centre_spacing

    n0 = first_frequency(scenario)
    D = car_centre_spacing(scenario.vehicle)
    return pd.Series({i: n0 * D / i for i in orders}, name="speed (m/s)")


def viaduct_passage(scenario: object) -> Result:
    """One passage over the viaduct until the last axle has left it.

    Parameters
    ----------
    scenario : Scenario
        On the discrete track; its duration is replaced.

    Returns
    -------
    Result
        The passage.
    """
    from .vehicles import train_length

    sc = scenario
    length = sc.bridge.spans * sc.bridge.length + train_length(sc.vehicle) + 5.0
    return _quiet(with_overrides(sc, {"duration": length / sc.speed}))


def viaduct_sweep(
    speeds: Iterable[float], overrides: Mapping[str, object] | None = None
) -> pd.DataFrame:
    """Peak girder deflection and acceleration at every span's mid-span over a range of speeds.

    Parameters
    ----------
    speeds : iterable of float
        Speeds (m/s).
    overrides : mapping, optional
        Applied to the case ``viaduct`` (default :data:`LIGHT_VIADUCT`).

    Returns
    -------
    pandas.DataFrame
        Index ``speed``; columns ``bridge.right.span{j}.mid`` and ``.acc`` for each span.
    """
    base = load_case("viaduct", LIGHT_VIADUCT if overrides is None else overrides)
    names = [f"bridge.right.span{j}.mid" for j in range(1, base.bridge.spans + 1)]
    names += [n + ".acc" for n in names]
    rows = {}
    for v in speeds:
        peaks = viaduct_passage(with_overrides(base, {"speed": v})).peaks()
        rows[float(v)] = peaks[names]
    table = pd.DataFrame.from_dict(rows, orient="index")
    table.index.name = "speed"
    return table


#: the rail end variants :func:`line_ends_table` compares, the default first
RAIL_ENDS = ("track", "hinged", "clamped")


def line_ends_table(
    duration: float = 1.6, overrides: Mapping[str, object] | None = None
) -> pd.DataFrame:
    """The wheel loads of the case ``discrete`` as its wheels roll off the line's end.

    The issue's benchmark passage (1.6 s) runs every wheel off the end of the exit track
    after 1.02 s. Each variant of ``track.rail_ends``: the condensed track beyond the line
    (``track``, the default), or rigid ground beyond with the rails hinged or clamped.

    Parameters
    ----------
    duration : float
        Run time (s); the first axle reaches the line's end at 1.02 s.
    overrides : mapping, optional
        Applied to the case ``discrete``.

    Returns
    -------
    pandas.DataFrame
        Index ``rail_ends``; columns ``crossings`` (wheels that roll off), ``on_line_max``
        (kN, the largest wheel load before the first axle is within 5 m of the end),
        ``after_min`` and ``after_max`` (kN, from then on) and ``warned`` (whether the run
        says it is not converged: rigid ground beyond).
    """
    sc = load_case("discrete", {**dict(overrides or {}), "duration": duration})
    rows = {}
    for ends in RAIL_ENDS:
        result = _quiet(with_overrides(sc, {"track.rail_ends": ends}))
        loads = result.frame.filter(regex=WHEEL_LOADS) / 1e3
        near = result.info["t_leave"] - 5.0 / sc.speed
        before, after = loads[loads.index < near], loads[loads.index >= near]
        rows[ends] = {
            "crossings": len(result.info["line_end_crossings"]),
            "on_line_max": before.max().max(),
            "after_min": after.min().min(),
            "after_max": after.max().max(),
            "warned": not result.info["converged"],
        }
    table = pd.DataFrame.from_dict(rows, orient="index")
    table.index.name = "rail_ends"
    return table


#: the train's starts :func:`start_runs` compares (``track.start``), the default first
STARTS = ("moving", "rest")
#: the first part of a run that :func:`start_table` reads as the start (s)
START_WINDOW = 0.02


def start_runs(
    overrides: Mapping[str, object] | None = None, duration: float = 0.05
) -> dict[str, Result]:
    """The first moments of the case ``discrete`` from each start, every step stored.

    Parameters
    ----------
    overrides : mapping, optional
        Applied to the case ``discrete``.
    duration : float
        Run time (s).

    Returns
    -------
    dict
        ``{start: Result}`` for ``track.start`` ``"moving"`` (the default: the static
        solution moving on with the wheels) and ``"rest"`` (at rest, as the paper's model).
    """
    sc = load_case("discrete", {**dict(overrides or {}), "duration": duration, "output_every": 1})
    return {start: _quiet(with_overrides(sc, {"track.start": start})) for start in STARTS}


def start_table(runs: Mapping[str, Result], window: float = START_WINDOW) -> pd.DataFrame:
    """What the start does to the wheels over its first ``window`` seconds.

    Parameters
    ----------
    runs : mapping
        ``{start: Result}``, as :func:`start_runs` returns.
    window : float
        The first part of each run read (s).

    Returns
    -------
    pandas.DataFrame
        Index the starts; columns ``wheelset_acc_max`` (m/s^2, the largest wheelset bounce
        acceleration), ``load_min`` and ``load_max`` (kN, the wheel loads).
    """
    rows = {}
    for start, result in runs.items():
        first = result.frame[result.frame.index < window]
        rows[start] = {
            "wheelset_acc_max": first.filter(regex=r"^wheelset.*\.bounce\.acc$").abs().max().max(),
            "load_min": first.filter(regex=WHEEL_LOADS).min().min() / 1e3,
            "load_max": first.filter(regex=WHEEL_LOADS).max().max() / 1e3,
        }
    table = pd.DataFrame.from_dict(rows, orient="index")
    table.index.name = "start"
    return table
