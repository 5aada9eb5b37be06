"""The paper's parametric studies: speed, span, track stiffness and multiple wagons.

Each study is a function that computes and returns data: a tidy sweep table (one row per
passage, from :func:`ttbis_core.sweep.sweep`), a ``{label: Result}`` dict of time
histories or a DataFrame. Nothing here draws: :mod:`ttbis_core.plotting` draws these
tables and dicts. The ``*_pair`` functions compute what an interactive panel
(:class:`ttbis_core.widgets.Panel`) shows for one setting, from its scenario; the
``*_versus_paper`` functions put our numbers next to the ones the paper's text quotes
(:data:`ttbis_core.paper.QUOTED`).

Every passage of a study runs with ``dt = min(dt of the case, SAFETY x RK4 stability
limit, RK4 accuracy limit)`` (see :func:`stable_dt`): the case's step where it is stable
and converged, a smaller one for stiff settings (short spans, stiff pads). Passages are
cached in :data:`RUNS`, bounded in bytes (:func:`ttbis_core.clear_caches` empties it).

Sweeps are run for both structure models, TBI (``with_track = False``) and TTBIS
(``with_track = True``), so every table has a ``with_track`` column.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from . import paper, plotting, report
from .cases import load_case, with_overrides
from .errors import ContactLossWarning
from .model import Channel, assemble
from .modes import beam_frequency, bridge_modes, characteristic_length
from .params import flatten
from .simulate import ResultCache
from .simulate import simulate as simulate_scenario
from .sweep import grid_points
from .sweep import sweep as run_sweep
from .vehicles import car_centre_spacing

if TYPE_CHECKING:
    from .params import Scenario
    from .simulate import Result

CASE = "paper"
REFERENCE_SPEED = 300.0 / 3.6  # m/s, the paper's reference speed
SAFETY = 0.8  # fraction of the RK4 stability limit used when the case's dt is beyond it

SPEEDS = list(range(2, 151))  # m/s, the paper's 2-150 m/s at 1 m/s steps
LENGTHS = [float(L) for L in range(5, 151)]  # m, the paper's 5-150 m at 1 m steps
FACTORS = (0.1, 0.5, 1.0, 2.0, 10.0)  # multiples of k_p and k_b in the track study

CAR_BODY = ["car0.bounce", "car0.sway", "car0.bounce.acc", "car0.sway.acc"]
ROTATION = ["car0.pitch", "car0.roll", "car0.pitch.acc", "car0.roll.acc"]
BRIDGE = ["bridge.right.mid", "bridge.left.mid"]
SWEPT = CAR_BODY + ROTATION + BRIDGE
PANEL = ["car0.bounce", "car0.bounce.acc", "bridge.right.mid"]

MODELS = plotting.MODELS
_SHORT = {False: "TBI", True: "TTBIS"}

RUNS_BYTES = 512 * 2**20
"""Bound of :data:`RUNS` in bytes (a 10 s passage of the paper's case is about 6 MB)."""

RUNS = ResultCache(RUNS_BYTES, name="studies")
"""The studies' passages by scenario (:func:`cached_simulate`)."""


# --------------------------------------------------------------------------- parameters
def reference_value(name: str, case: str = CASE) -> object:
    """The value of parameter ``name`` (a dotted field path) in the case as shipped.

    Parameters
    ----------
    name : str
        Dotted parameter name (``track.kp``).
    case : str
        Case name.

    Returns
    -------
    object
        The value.
    """
    return flatten(load_case(case))[name]


def parameters(
    overrides: Mapping | None = None, case: str = CASE, names: Sequence[str] | None = None
) -> pd.DataFrame:
    """The parameters a study uses, read from ``data/`` (value and unit).

    Parameters
    ----------
    overrides : dict, optional
        Applied to the case first (e.g. the study's fixed settings).
    case : str
        Case name.
    names : list of str, optional
        Names or prefixes to show (default: run settings, bridge, track stiffnesses, train).

    Returns
    -------
    pandas.DataFrame
        :func:`ttbis_core.plotting.parameter_table` of those parameters.
    """
    names = names or [
        "speed",
        "duration",
        "dt",
        "method",
        "with_track",
        "bridge.",
        "track.kp",
        "track.kb",
        "vehicle.cars",
        "vehicle.gap",
        "irregularity.enabled",
        "irregularity.sigma",
    ]
    return plotting.parameter_table(load_case(case, overrides), names)


def declared_outputs(case: str = CASE, base: Mapping | None = None) -> dict[str, Channel]:
    """The output declarations of a case, for both structure models, by name.

    Parameters
    ----------
    case : str
        Case name.
    base : dict, optional
        Overrides (the number of cars changes the outputs).

    Returns
    -------
    dict
        ``{name: Channel}`` of every channel of the TBI and the TTBIS system.
    """
    found = {}
    for with_track in (False, True):
        system = assemble(load_case(case, {**(base or {}), "with_track": with_track}))
        found.update({c.name: c for c in system.outputs})
    return found


# --------------------------------------------------------------------------- time step
def stable_dt(scenario: Scenario, safety: float = SAFETY) -> float:
    """``min(scenario.dt, safety x RK4 stability limit, RK4 accuracy limit)``.

    The accuracy limit (:attr:`ttbis_core.System.accuracy_limit`) keeps every reported
    channel converged where a setting raises the system's frequencies (stiff pads,
    short spans).

    Parameters
    ----------
    scenario : Scenario
        The setting.
    safety : float
        Fraction of the stability limit used.

    Returns
    -------
    float
        The time step (s); the scenario's own for Newmark.
    """
    if scenario.method != "rk4":
        return scenario.dt
    system = assemble(scenario)
    accuracy = system.accuracy_limit or np.inf
    return float(min(scenario.dt, safety * system.rk4_limit, accuracy))


def with_stable_dt(
    points: Iterable[Mapping], case: str = CASE, base: Mapping | None = None
) -> list[dict]:
    """The grid points with a ``dt`` entry each: the case's dt, or less where it is unstable.

    The stability limit depends on the configuration, not on the speed, and is cached per
    configuration, so this is cheap for a speed sweep and a few seconds for a span sweep.

    Parameters
    ----------
    points : iterable of dict
        Overrides of each point.
    case : str
        Case name.
    base : dict, optional
        Fixed overrides applied first.

    Returns
    -------
    list of dict
        The points, each with ``dt`` (:func:`stable_dt`).
    """
    points = [dict(p) for p in points]
    for p in points:
        p["dt"] = stable_dt(load_case(case, {**(base or {}), **p}))
    return points


def stability_table(scenarios: Mapping[str, Scenario]) -> pd.DataFrame:
    """DOFs, highest eigenfrequency and RK4 step limit of each scenario.

    Parameters
    ----------
    scenarios : dict
        ``{label: Scenario}``.

    Returns
    -------
    pandas.DataFrame
        Indexed by variant: ``DOFs``, ``highest |lambda| (rad/s)``, ``as frequency (Hz)``,
        ``RK4 limit (s)``.
    """
    rows = {}
    for name, sc in scenarios.items():
        system = assemble(sc)
        rows[name] = {
            "DOFs": system.n,
            "highest |lambda| (rad/s)": system.highest_frequency,
            "as frequency (Hz)": system.highest_frequency / (2.0 * np.pi),
            "RK4 limit (s)": system.rk4_limit,
        }
    out = pd.DataFrame.from_dict(rows, orient="index")
    out.index.name = "variant"
    return out


# --------------------------------------------------------------------------- running
def both_models(
    grid: Mapping[str, Sequence],
    *,
    base: Mapping | None = None,
    case: str = CASE,
    outputs: Sequence[str] = SWEPT,
    progress: bool = True,
    map: object = None,
) -> pd.DataFrame:
    """Sweep ``grid`` for TBI and TTBIS, with a stable ``dt`` at every point.

    Parameters
    ----------
    grid : dict
        ``name -> list of values`` (all combinations).
    base : dict, optional
        Fixed overrides of every run.
    case : str
        Case name.
    outputs : list of str
        Output columns (or patterns) to tabulate.
    progress : bool
        Progress bar.
    map : optional
        Where the runs go (see :func:`ttbis_core.sweep.sweep`); default local processes.

    Returns
    -------
    pandas.DataFrame
        The sweep table: ``with_track``, the grid's columns, ``dt``, ``peak.*``, ``time.*``,
        ``status``, ``warnings`` (see :func:`warning_counts`); ``attrs["outputs"]`` holds
        the outputs' declarations (:func:`declared_outputs`). Failed runs raise (a study is not
        complete without them).
    """
    points = with_stable_dt(grid_points({"with_track": [False, True], **grid}), case, base)
    with warnings.catch_warnings():
        # the sweep's one-line summary of the runs' warnings: warning_counts() reports them
        warnings.filterwarnings("ignore", message=r".* runs gave warnings")
        table = run_sweep(
            load_case(case, base), points, map=map, outputs=outputs, progress=progress
        )
    bad = table[table["status"] != "ok"]
    if len(bad):
        raise RuntimeError(f"{len(bad)} runs failed, first: {bad['status'].iloc[0]}")
    table.attrs["outputs"] = declared_outputs(case, base)
    return table


def warning_counts(table: pd.DataFrame, by: str = "with_track") -> pd.DataFrame:
    """How many runs of a sweep warned of a tensile wheel-rail force, per ``by`` value.

    Parameters
    ----------
    table : pandas.DataFrame
        A sweep table with a ``warnings`` column.
    by : str
        The column to group by.

    Returns
    -------
    pandas.DataFrame
        ``runs`` and ``tensile contact`` per value (per model for ``with_track``).
    """
    lost = table["warnings"].fillna("").str.contains("tensile")
    out = pd.DataFrame(
        {"runs": table.groupby(by).size(), "tensile contact": lost.groupby(table[by]).sum()}
    )
    if by == "with_track":
        out.index = [MODELS[bool(v)] for v in out.index]
    return out


def speed_sweep(speeds: Iterable[float] = SPEEDS, **kwargs: object) -> pd.DataFrame:
    """Peaks for each speed (m/s), both models (Fig. 14-16): 2 x len(speeds) passages.

    Parameters
    ----------
    speeds : iterable of float
        Speeds (m/s).
    **kwargs
        Passed to :func:`both_models`.

    Returns
    -------
    pandas.DataFrame
        The sweep table.
    """
    return both_models({"speed": [float(v) for v in speeds]}, **kwargs)


def span_sweep(
    lengths: Iterable[float] = LENGTHS, speed: float = REFERENCE_SPEED, **kwargs: object
) -> pd.DataFrame:
    """Peaks for each span (m) at ``speed``, both models (Fig. 20-21).

    The bridge beams keep the reference beams' EI and mu, so their frequencies fall as
    ``1 / L^2`` (the paper does not say how the bridge changes with its span).

    Parameters
    ----------
    lengths : iterable of float
        Spans (m).
    speed : float
        Speed (m/s).
    **kwargs
        Passed to :func:`both_models`.

    Returns
    -------
    pandas.DataFrame
        The sweep table.
    """
    base = {**kwargs.pop("base", {}), "speed": float(speed)}
    return both_models({"bridge.length": [float(L) for L in lengths]}, base=base, **kwargs)


def cached_simulate(scenario: Scenario) -> Result:
    """:func:`ttbis_core.simulate` of exactly ``scenario``, cached in :data:`RUNS`.

    Parameters
    ----------
    scenario : Scenario
        The scenario (scenarios hash).

    Returns
    -------
    Result
        Shared with later calls for the same scenario (results are immutable).
    """
    return RUNS.get(scenario, lambda: simulate_scenario(scenario))


def simulate(case: str = CASE, overrides: Mapping | None = None) -> Result:
    """One passage with a stable ``dt`` (:func:`stable_dt`), cached (:func:`cached_simulate`).

    Contact-loss warnings are not printed; the result keeps the message in
    ``result.info["contact_loss"]``, and :func:`contact_loss` tabulates where and when the
    contacts went tensile.

    Parameters
    ----------
    case : str
        Case name.
    overrides : dict, optional
        Overrides of the case.

    Returns
    -------
    Result
    """
    sc = load_case(case, overrides)
    dt = stable_dt(sc)
    if dt != sc.dt:
        sc = load_case(case, {**(overrides or {}), "dt": dt})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactLossWarning)
        return cached_simulate(sc)


LATERAL = ["car0.sway", "car0.roll", "car0.yaw", "car0.sway.acc", "car0.roll.acc"]


def geometric_stiffness_effect(
    columns: Sequence[str] = LATERAL, case: str = CASE, base: Mapping | None = None
) -> pd.DataFrame:
    """Peaks with and without the geometric stiffness of the preloads, both models.

    The paper's printed equations leave out the linearised moment of the static
    preloads; ours include it (``geometric_stiffness = True``).

    Parameters
    ----------
    columns : sequence of str
        Outputs compared.
    case : str
        Case name.
    base : dict, optional
        Fixed overrides.

    Returns
    -------
    pandas.DataFrame
        Indexed by model (TBI, TTBIS) and output: the peaks with (``on``) and without
        (``off``) it and their ratio.
    """
    rows = {}
    for with_track in (False, True):
        peaks = {
            flag: simulate(
                case, {**(base or {}), "with_track": with_track, "geometric_stiffness": flag}
            ).peaks()[columns]
            for flag in (True, False)
        }
        for col in columns:
            rows[(_SHORT[with_track], col)] = {
                "on": peaks[True][col],
                "off": peaks[False][col],
                "on / off": peaks[True][col] / peaks[False][col],
            }
    table = pd.DataFrame(rows).T
    table.index.names = ["model", "output"]
    return table


def runs(
    settings: Mapping[str, Mapping], case: str = CASE, base: Mapping | None = None
) -> dict[str, Result]:
    """``{label: Result}`` for ``settings = {label: overrides}`` (see :func:`simulate`).

    Parameters
    ----------
    settings : dict
        ``{label: overrides}``.
    case : str
        Case name.
    base : dict, optional
        Overrides applied before each setting's.

    Returns
    -------
    dict
        ``{label: Result}``.
    """
    return {label: simulate(case, {**(base or {}), **ov}) for label, ov in settings.items()}


def span_runs(
    lengths: Iterable[float] = (20.0, 40.0, 60.0, 80.0), speed: float = REFERENCE_SPEED
) -> dict[str, dict[str, Result]]:
    """Histories for a few spans, both models (Fig. 17-19).

    Parameters
    ----------
    lengths : iterable of float
        Spans (m).
    speed : float
        Speed (m/s).

    Returns
    -------
    dict
        ``{model: {"L = .. m": Result}}``.
    """
    lengths = list(lengths)
    return {
        MODELS[wt]: runs(
            {f"L = {L:g} m": {"bridge.length": float(L)} for L in lengths},
            base={"speed": float(speed), "with_track": wt},
        )
        for wt in (False, True)
    }


def factor_label(name: str, factor: float) -> str:
    """``"0.1 x k_p"`` for ``track.kp`` and 0.1.

    Parameters
    ----------
    name : str
        A stiffness parameter (``track.kp``, ``track.kb``).
    factor : float
        Multiple of its reference value.

    Returns
    -------
    str
    """
    return f"{factor:g} x k_{name.split('.')[-1][1:]}"


def stiffness_runs(
    name: str,
    factors: Iterable[float] = FACTORS,
    speed: float = REFERENCE_SPEED,
    base: Mapping | None = None,
) -> dict[str, Result]:
    """Histories with parameter ``name`` at ``factors`` times its reference, with track.

    Parameters
    ----------
    name : str
        The parameter (``track.kp``, ``track.kb``).
    factors : iterable of float
        Multiples of its reference value.
    speed : float
        Speed (m/s).
    base : dict, optional
        Fixed overrides.

    Returns
    -------
    dict
        ``{factor label: Result}`` (:func:`factor_label`).
    """
    ref = reference_value(name)
    return runs(
        {factor_label(name, f): {name: f * ref} for f in factors},
        base={**(base or {}), "speed": float(speed), "with_track": True},
    )


def time_steps(results: Mapping[object, Result]) -> pd.DataFrame:
    """The time step each run used and the RK4 stability limit of its system.

    Parameters
    ----------
    results : dict
        ``{label: Result}``.

    Returns
    -------
    pandas.DataFrame
        Indexed by label: ``dt (s)``, ``RK4 limit (s)``.
    """
    rows = {
        str(label): {"dt (s)": r.scenario.dt, "RK4 limit (s)": assemble(r.scenario).rk4_limit}
        for label, r in results.items()
    }
    return pd.DataFrame.from_dict(rows, orient="index")


def local_track_deflection(
    factors: Iterable[float] = FACTORS, name: str = "track.kp", case: str = CASE
) -> pd.DataFrame:
    """Static deflection of a rail on its track under one static wheel load (no bridge).

    A back-of-the-envelope check, independent of the model: the rail as an infinite
    Euler-Bernoulli beam on a Winkler foundation whose modulus is the pad, ballast and
    subgrade springs in series, smeared over the sleeper spacing: ``y = P beta / (2 k)``,
    ``beta = (k / 4 EI)^(1/4)``. ``P`` is the model's static wheel load.

    Parameters
    ----------
    factors : iterable of float
        Multiples of the parameter's reference value.
    name : str
        The stiffness varied (``track.kp``).
    case : str
        Case name.

    Returns
    -------
    pandas.DataFrame
        Indexed by setting: ``wheel load (N)``, ``foundation modulus (N/m^2)``,
        ``deflection (m)``.
    """
    rows = []
    ref = reference_value(name, case)
    for f in factors:
        sc = load_case(case, {name: f * ref})
        tr = sc.track
        k = 1.0 / (1.0 / tr.kp + 1.0 / tr.kb + 1.0 / tr.kf) / tr.spacing
        beta = (k / (4.0 * tr.rail.EI)) ** 0.25
        load = assemble(sc).contacts[0].preload
        rows.append(
            {
                "setting": factor_label(name, f),
                "wheel load (N)": load,
                "foundation modulus (N/m^2)": k,
                "deflection (m)": load * beta / (2.0 * k),
            }
        )
    return pd.DataFrame(rows).set_index("setting")


def wagon_runs(
    counts: Iterable[int] = range(1, 9), speed: float = REFERENCE_SPEED
) -> dict[int, Result]:
    """Histories of trains of ``counts`` cars (motor car plus ``n - 1`` wagons).

    Parameters
    ----------
    counts : iterable of int
        Numbers of cars.
    speed : float
        Speed (m/s).

    Returns
    -------
    dict
        ``{n: Result}``.
    """
    return {n: simulate(CASE, {"cars": int(n), "speed": float(speed)}) for n in counts}


def contact_loss(results: Mapping[object, Result]) -> pd.DataFrame:
    """The most tensile wheel-rail force of each run that had one, where and when.

    Parameters
    ----------
    results : dict
        ``{label: Result}``.

    Returns
    -------
    pandas.DataFrame
        Indexed by run: ``contact``, ``min force (N)`` (negative: tension; over every step),
        ``static (N)``, ``t (s)`` of the lowest stored value and ``x (m)``, the wheel's
        position along the track then (the bridge spans ``0 <= x <= L``), and ``L (m)``.
        Empty when no contact went tensile.
    """
    rows = {}
    for label, r in results.items():
        contacts = {c.name: c.x0 for c in assemble(r.scenario).contacts}
        low = r.minima()[list(contacts)]
        if low.min() >= 0:
            continue
        name = low.idxmin()
        history = r.frame[name]
        t = float(history.idxmin())
        rows[str(label)] = {
            "contact": name,
            "min force (N)": float(low[name]),
            "static (N)": float(history.iloc[0]),
            "t (s)": t,
            "x (m)": contacts[name] + r.scenario.speed * t,
            "L (m)": r.scenario.bridge.length,
        }
    columns = ["contact", "min force (N)", "static (N)", "t (s)", "x (m)", "L (m)"]
    return pd.DataFrame.from_dict(rows, orient="index", columns=columns)


# --------------------------------------------------------------------------- panel settings
def track_pair(scenario: Scenario) -> dict[str, Result]:
    """The setting with both structure models: ``{TBI: Result, TTBIS: Result}``.

    The scenario's own model is run as it is (:func:`ttbis_core.simulate`), the other one
    with ``with_track`` switched, everything else the same. Not cached: a panel caches
    what it computes.

    Parameters
    ----------
    scenario : Scenario
        The setting (either model).

    Returns
    -------
    dict
        ``{plotting.TBI: Result, plotting.TTBIS: Result}``, TBI first.
    """
    own = simulate_scenario(scenario)
    other = simulate_scenario(with_overrides(scenario, {"with_track": not scenario.with_track}))
    tbi, ttbis = (other, own) if scenario.with_track else (own, other)
    return {plotting.TBI: tbi, plotting.TTBIS: ttbis}


def time_step_pair(scenario: Scenario, reference_dt: float = 1e-4) -> dict[str, Result]:
    """The setting at its own time step and at ``reference_dt``.

    The reference run stores its history at the same times (``output_every`` scaled).

    Parameters
    ----------
    scenario : Scenario
        The setting.
    reference_dt : float
        The finer time step (s).

    Returns
    -------
    dict
        ``{"dt = <dt> s": Result, "dt = <reference_dt> s": Result}``, the setting first.
    """
    every = max(1, int(round(scenario.dt * scenario.output_every / reference_dt)))
    result = simulate_scenario(scenario)
    reference = simulate_scenario(
        with_overrides(scenario, {"dt": reference_dt, "output_every": every})
    )
    return {f"dt = {scenario.dt:.3g} s": result, f"dt = {reference_dt:.3g} s": reference}


def reference_solution_pair(
    scenario: Scenario,
    solution: Callable[[Scenario], pd.DataFrame],
    ours: str = "ttbis (RK4)",
    label: str = "reference",
) -> dict[str, object]:
    """Our run of the setting and an independent reference solution of it.

    Parameters
    ----------
    scenario : Scenario
        The setting.
    solution : callable
        ``solution(scenario) -> DataFrame`` indexed by time, e.g.
        :func:`ttbis_core.reference.sprung_mass`.
    ours : str
        Label of our run.
    label : str
        Label of the reference.

    Returns
    -------
    dict
        ``{ours: Result, label: DataFrame}``.
    """
    return {ours: simulate_scenario(scenario), label: solution(scenario)}


def reference_setting_pair(
    scenario: Scenario, reference: Mapping, label: str = "reference"
) -> dict[str, Result]:
    """The setting and the same setting with ``reference`` overrides applied on top.

    Parameters
    ----------
    scenario : Scenario
        The setting.
    reference : dict
        Overrides of the reference setting (e.g. the reference pad and ballast
        stiffnesses).
    label : str
        Label of the reference run.

    Returns
    -------
    dict
        ``{label: Result, "this setting": Result}``, the reference first.
    """
    ref = simulate_scenario(with_overrides(scenario, reference))
    return {label: ref, "this setting": simulate_scenario(scenario)}


def factor_transforms(names: Iterable[str], case: str = CASE) -> dict[str, Callable]:
    """Panel transforms for sliders that show a factor of the reference value.

    Parameters
    ----------
    names : iterable of str
        Parameters (``track.kp``, ``track.kb``).
    case : str
        Case whose values are the references.

    Returns
    -------
    dict
        ``{name: f(factor) -> {name: factor x reference}}``.
    """
    return {name: _Factor(name, reference_value(name, case)) for name in names}


class _Factor:
    """``factor -> {name: factor x reference}`` (a class, so the reference is bound)."""

    def __init__(self, name, reference):
        self.name, self.reference = name, reference

    def __call__(self, factor):
        return {self.name: float(factor) * self.reference}


class StableDt:
    """Panel transform: ``value -> {name: value, "dt": dt}`` with a ``dt`` stable for both models.

    For sliders whose parameter moves the RK4 stability limit (the span): ``dt`` is
    :func:`stable_dt` of the setting, the smaller of TBI's and TTBIS's.

    Parameters
    ----------
    name : str
        The slider's parameter (``bridge.length``).
    case : str
        Case name.
    base : dict, optional
        Fixed overrides.

    Attributes
    ----------
    name : str
        The slider's parameter.
    case : str
        Case name.
    base : dict
        Fixed overrides.
    """

    def __init__(self, name: str, case: str = CASE, base: Mapping | None = None) -> None:
        self.name, self.case, self.base = name, case, dict(base or {})

    def __call__(self, value: float) -> dict:
        """The overrides of a slider value.

        Parameters
        ----------
        value : float
            The slider's value.

        Returns
        -------
        dict
            ``{name: value, "dt": dt}``.
        """
        ov = {**self.base, self.name: value}
        dt = min(stable_dt(load_case(self.case, {**ov, "with_track": wt})) for wt in (False, True))
        return {self.name: value, "dt": dt}


def panel_dt(corners: Iterable[Mapping], case: str = CASE) -> float:
    """One ``dt`` stable for every slider setting: the smallest over ``corners``.

    Parameters
    ----------
    corners : iterable of dict
        Overrides of the extreme settings.
    case : str
        Case name.

    Returns
    -------
    float
        The time step (s).
    """
    return min(stable_dt(load_case(case, ov)) for ov in corners)


# --------------------------------------------------------------------------- resonance
def critical_speeds(scenario: Scenario | None = None, vmax: float = np.inf) -> dict[str, float]:
    """Critical speeds ``v = d f_j`` (Eq. 20, i = 1) up to ``vmax``, as plot marks.

    Parameters
    ----------
    scenario : Scenario, optional
        Default: the paper's case.
    vmax : float
        Largest speed (m/s).

    Returns
    -------
    dict
        ``{"R1: 18.1 m/s": 18.1, ...}``.
    """
    modes = bridge_modes(scenario or load_case(CASE))
    modes = modes[modes["critical_speed_m_s"] <= vmax]
    return {
        f"{r.beam[0].upper()}{r.mode}: {r.critical_speed_m_s:.1f} m/s": r.critical_speed_m_s
        for r in modes.itertuples()
    }


def resonant_lengths(
    scenario: Scenario | None = None,
    speed: float = REFERENCE_SPEED,
    lmax: float = np.inf,
    modes: Iterable[int] = (1, 2),
) -> dict[str, float]:
    """Spans at which ``d f_j(L) = v`` (Eq. 20, i = 1) with EI and mu fixed, as plot marks.

    ``f_j(L) = f_j(1 m) / L^2``, so ``L = sqrt(d f_j(1 m) / v)``.

    Parameters
    ----------
    scenario : Scenario, optional
        Default: the paper's case.
    speed : float
        Speed (m/s).
    lmax : float
        Longest span (m).
    modes : iterable of int
        Mode numbers.

    Returns
    -------
    dict
        ``{"R1: 23.3 m": 23.3, ...}``.
    """
    sc = scenario or load_case(CASE)
    d = characteristic_length(sc)
    modes = list(modes)
    out = {}
    for side in ("right", "left"):
        beam = getattr(sc.bridge, side)
        for j in modes:
            L = float(np.sqrt(d * beam_frequency(beam.EI, beam.mu, 1.0, j) / speed))
            if L <= lmax:
                out[f"{side[0].upper()}{j}: {L:.1f} m"] = L
    return out


def band_edges(values: Iterable[float], lo: float, hi: float) -> list[float]:
    """Band limits halfway between successive values (e.g. critical speeds) within [lo, hi].

    Parameters
    ----------
    values : iterable of float
        The values.
    lo, hi : float
        The range.

    Returns
    -------
    list of float
        ``[lo, midpoints..., hi]``.
    """
    v = sorted(x for x in values if lo < x < hi)
    return [lo] + [0.5 * (a + b) for a, b in zip(v[:-1], v[1:], strict=True)] + [hi]


def band_peaks(
    table: pd.DataFrame, x: str, column: str, edges: Sequence[float], by: str = "with_track"
) -> pd.DataFrame:
    """The most prominent local maximum of ``peak.<column>`` in each band of ``x``.

    A local maximum's prominence is its height above the higher of the two lowest points
    between it and a higher curve value (:func:`scipy.signal.find_peaks`); a band's
    peak is its most prominent one, so a curve still rising at a band's edge does not
    count as a peak there.

    Parameters
    ----------
    table : pandas.DataFrame
        A sweep table.
    x : str
        The swept parameter's column.
    column : str
        The output (without ``peak.``).
    edges : sequence of float
        Band limits (:func:`band_edges`).
    by : str
        Column with one curve per value.

    Returns
    -------
    pandas.DataFrame
        Columns ``by, band, x, value, prominence``; band ``k`` is
        ``edges[k] <= x <= edges[k+1]``; NaN where a band has no local maximum.
    """
    from scipy.signal import find_peaks

    rows = []
    for key, group in table.groupby(by, sort=True):
        g = group.sort_values(x)
        xs, ys = g[x].to_numpy(float), g[f"peak.{column}"].to_numpy(float)
        where, props = find_peaks(ys, prominence=0.0)
        for k, (a, b) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
            inside = [(p, i) for i, p in enumerate(where) if a <= xs[p] <= b]
            row = {by: key, "band": k, x: np.nan, "value": np.nan, "prominence": np.nan}
            if inside:
                p, i = max(inside, key=lambda pi: props["prominences"][pi[1]])
                row.update({x: xs[p], "value": ys[p], "prominence": props["prominences"][i]})
            rows.append(row)
    return pd.DataFrame(rows)


def speed_bands(
    scenario: Scenario | None = None, vmin: float = 2.0, vmax: float = 150.0
) -> list[float]:
    """Speed bands around the right beam's critical speeds ``v_cr,j`` up to ``vmax``.

    Parameters
    ----------
    scenario : Scenario, optional
        Default: the paper's case.
    vmin, vmax : float
        The speed range (m/s).

    Returns
    -------
    list of float
        Band edges (:func:`band_edges`).
    """
    modes = bridge_modes(scenario or load_case(CASE))
    right = modes[modes["beam"] == "right"]["critical_speed_m_s"]
    return band_edges(right, vmin, vmax)


def residual(result: Result, column: str = "bridge.right.mid") -> float:
    """Largest ``|column|`` after the last axle has left the bridge (free vibration).

    Parameters
    ----------
    result : Result
        A run.
    column : str
        The output.

    Returns
    -------
    float
    """
    f = result.frame[column]
    return float(f[f.index > plotting.crossing_time(result.scenario)].abs().max())


def wagon_table(results: Mapping[int, Result], column: str = "bridge.right.mid") -> pd.DataFrame:
    """Peak during the run and residual amplitude after the train left, per number of cars.

    Parameters
    ----------
    results : dict
        ``{cars: Result}`` (:func:`wagon_runs`).
    column : str
        The output.

    Returns
    -------
    pandas.DataFrame
        Indexed by wagons: ``cars``, ``peak``, ``peak time (s)``, ``leaves at (s)``,
        ``residual``; ``attrs`` name the ``column`` and hold its declaration.
    """
    rows = []
    for n, r in results.items():
        rows.append(
            {
                "cars": n,
                "wagons": n - 1,
                "peak": float(r.peaks()[column]),
                "peak time (s)": float(r.peak_times()[column]),
                "leaves at (s)": plotting.crossing_time(r.scenario),
                "residual": residual(r, column),
            }
        )
    table = pd.DataFrame(rows).set_index("wagons")
    table.attrs["column"] = column
    declared = plotting.declaration(column, results)
    table.attrs["outputs"] = {} if declared is None else {column: declared}
    return table


def loading_frequencies(scenario: Scenario | None = None) -> pd.DataFrame:
    """The train as a periodic load: car spacing, loading frequency, bridge f1 and their ratio.

    With cars ``s`` apart at speed ``v`` the loads repeat every ``T = s / v`` (loading
    frequency ``f_v = v / s``). After the train has left, mode 1 rings with the sum of one
    contribution per car, each delayed by ``T``: ``N`` equal contributions cancel when
    ``N f_1 T`` is a whole number, i.e. for ``N = k f_v / f_1`` cars.

    Parameters
    ----------
    scenario : Scenario, optional
        Default: the paper's case.

    Returns
    -------
    pandas.DataFrame
        One row per beam.
    """
    sc = scenario or load_case(CASE)
    s = car_centre_spacing(sc.vehicle)
    v = sc.speed
    rows = []
    for side in ("right", "left"):
        beam = getattr(sc.bridge, side)
        f1 = beam_frequency(beam.EI, beam.mu, sc.bridge.length, 1)
        rows.append(
            {
                "beam": side,
                "car spacing s (m)": s,
                "speed v (m/s)": v,
                "T = s/v (s)": s / v,
                "f_v = v/s (Hz)": v / s,
                "f_1 (Hz)": f1,
                "f_1 / f_v": f1 / (v / s),
                "cars for cancellation (k=1)": (v / s) / f1,
                "cars for cancellation (k=2)": 2 * (v / s) / f1,
            }
        )
    return pd.DataFrame(rows).set_index("beam")


def car_peaks(result: Result, motion: str = "bounce") -> pd.DataFrame:
    """Peak and time of the peak of ``car<k>.<motion>`` for every car of a train.

    Parameters
    ----------
    result : Result
        A run of a train.
    motion : str
        The car-body motion.

    Returns
    -------
    pandas.DataFrame
        Indexed by car label: ``peak``, ``time (s)``.
    """
    peaks, times = result.peaks(), result.peak_times()
    rows = {
        plotting.car_label(k): {
            "peak": float(peaks[f"car{k}.{motion}"]),
            "time (s)": float(times[f"car{k}.{motion}"]),
        }
        for k in range(result.scenario.vehicle.cars)
    }
    return pd.DataFrame.from_dict(rows, orient="index")


def wagons_label(cars: int) -> str:
    """``N_w = 3`` for a train of 4 cars (the paper's number of wagons behind the motor car).

    Parameters
    ----------
    cars : int
        Cars in the train.

    Returns
    -------
    str
    """
    return f"N_w = {cars - 1}"


# --------------------------------------------------------------------------- paper vs ours
def _row(key, ours, why, quantity, index=None):
    value, unit, _ = paper.QUOTED[key]
    if index is not None:
        value = value[index]
    return (quantity, float(value), float(ours), unit, why)


def _peak_of(table, column, with_track):
    g = table[table["with_track"] == with_track]
    i = g[f"peak.{column}"].idxmax()
    return g.loc[i, f"peak.{column}"], g.loc[i]


WHY_MEASURE = "ours agrees with Fig. 10 at 83 m/s; 14a must show another measure"
WHY_GIRDER = "girder EI and mu reconstructed: Table 5 fixes only EI/mu"
WHY_TRACK = "our girders (1e4 kg/m each) outweigh the track: it barely changes them"
WHY_PLATEAU = "ours: broad plateau 45-100 m/s, no single peak"
WHY_SECOND = "Table 5 v_cr,2 is mode 2 (node at midspan); girder reconstructed"


def track_versus_paper(runs: dict, scenario: Scenario | None = None) -> pd.DataFrame:
    """Notebook 03's paper-vs-ours table: the reference passage with and without track.

    Parameters
    ----------
    runs : dict
        ``{plotting.TBI: Result, plotting.TTBIS: Result}`` of the reference passage
        (:func:`track_pair`).
    scenario : Scenario, optional
        The reference case (default: the ``paper`` case): its crossing time and Table 5.

    Returns
    -------
    pandas.DataFrame
        One row per quantity the paper quotes (:func:`ttbis_core.report.compare`): car-body
        bounce, acceleration and sway of both models, the sway ratio, the crossing time,
        and Table 5's frequencies and critical speeds of both beams.
    """
    sc = scenario or load_case(CASE)
    columns = ["car0.bounce", "car0.bounce.acc", "car0.sway"]
    tbi = runs[plotting.TBI].peaks()[columns]
    ttbis = runs[plotting.TTBIS].peaks()[columns]
    q = paper.quoted
    why = {
        "car0.bounce": "reconstructed bridge mass and car",
        "car0.bounce.acc": "seeded irregularity, suspension damping",
        "car0.sway": "ours couples roll and sway at CG height",
    }
    units = {"car0.bounce": "m", "car0.bounce.acc": "m/s^2", "car0.sway": "m"}
    names = {"car0.bounce": "bounce", "car0.bounce.acc": "bounce acc.", "car0.sway": "sway"}
    rows = [
        (f"{model}: car-body {names[c]}", q(f"ref.{key}.{c}"), peaks[c], units[c], why[c])
        for c in columns
        for model, key, peaks in (("TBI", "tbi", tbi), ("TTBIS", "ttbis", ttbis))
    ]
    ratio = q("ref.ttbis.car0.sway") / q("ref.tbi.car0.sway")
    sway = ("sway TTBIS / TBI", ratio, ttbis["car0.sway"] / tbi["car0.sway"], "-")
    rows.append(sway + ("roll-driven sway barely feels the track",))
    rows.append(("crossing time (L + d) / v", 0.84, plotting.crossing_time(sc), "s", ""))
    table5 = bridge_modes(sc)
    for side in ("right", "left"):
        beam = table5[table5["beam"] == side]
        pairs = zip(beam["mode"], q(f"table5.{side}.f"), beam["frequency_hz"], strict=True)
        rows += [
            (f"Table 5 {side}: f{j}", f, ours, "Hz", "EI reconstructed from Table 5")
            for j, f, ours in pairs
        ]
        pairs = zip(beam["mode"], q(f"table5.{side}.v"), beam["critical_speed_m_s"], strict=True)
        rows += [
            (f"Table 5 {side}: v_cr{j}", v, ours, "m/s", "v = 20 m * f") for j, v, ours in pairs
        ]
    table = report.compare(rows)
    table["difference_%"] = table["difference_%"].round(6) + 0.0  # no rounding noise
    return table


def speed_versus_paper(table: pd.DataFrame, scenario: Scenario | None = None) -> pd.DataFrame:
    """Paper vs ours for the speed sweep (Fig. 14-16).

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`speed_sweep`.
    scenario : Scenario, optional
        The case whose critical speeds split the bands (default the paper's).

    Returns
    -------
    pandas.DataFrame
        :func:`ttbis_core.report.compare`'s table.
    """
    edges = speed_bands(scenario, table["speed"].min(), table["speed"].max())
    acc = band_peaks(table, "speed", "car0.bounce.acc", edges)
    bridge = band_peaks(table, "speed", "bridge.right.mid", edges)
    rows = []
    for wt in (False, True):
        m = _SHORT[wt].lower()
        value, at = _peak_of(table, "car0.bounce", wt)
        rows.append(
            _row(f"speed.{m}.car0.bounce", value, WHY_MEASURE, f"max car-body bounce, {_SHORT[wt]}")
        )
    for wt in (False, True):
        _, at = _peak_of(table, "car0.bounce", wt)
        rows.append(
            _row("speed.car0.bounce.at", at["speed"], "", f"speed of that max, {_SHORT[wt]}")
        )
    for band, name in ((0, "first"), (1, "second")):
        for wt in (False, True):
            m = _SHORT[wt].lower()
            r = acc[(acc["with_track"] == wt) & (acc["band"] == band)].iloc[0]
            rows.append(
                _row(
                    f"speed.{m}.acc.{name}",
                    r["speed"],
                    WHY_PLATEAU if band else "",
                    f"{name} car-body acc. peak (speed), {_SHORT[wt]}",
                )
            )
    for wt in (False, True):
        m = _SHORT[wt].lower()
        value, _ = _peak_of(table, "bridge.right.mid", wt)
        rows.append(
            _row(
                f"speed.{m}.bridge.mid",
                value,
                WHY_TRACK if wt else WHY_GIRDER,
                f"max right bridge midpoint, {_SHORT[wt]}",
            )
        )
    for band, name in ((0, "first"), (1, "second")):
        for wt in (False, True):
            r = bridge[(bridge["with_track"] == wt) & (bridge["band"] == band)].iloc[0]
            rows.append(
                _row(
                    f"speed.bridge.{name}",
                    r["speed"],
                    WHY_SECOND if band else "",
                    f"{name} bridge peak (speed), {_SHORT[wt]}",
                )
            )
    return report.compare(rows)


def span_versus_paper(
    histories: Mapping[str, Mapping[str, Result]],
    lengths: Sequence[float] = (20.0, 40.0, 60.0, 80.0),
) -> pd.DataFrame:
    """Paper vs ours for the four spans of Fig. 17.

    Parameters
    ----------
    histories : dict
        From :func:`span_runs`.
    lengths : sequence of float
        The spans (m), in the order of the paper's quoted values.

    Returns
    -------
    pandas.DataFrame
        :func:`ttbis_core.report.compare`'s table.
    """
    why_value = "EI, mu kept fixed with L (not stated); static sag grows as L^3"
    why_late = "tiny sag: our max comes after the car has left (irregularity)"
    values, times = [], []
    for model, group in histories.items():
        short = "TTBIS" if model == MODELS[True] else "TBI"
        for i, L in enumerate(lengths):
            r = group[f"L = {L:g} m"]
            where = f"L = {L:g} m, {short}"
            t = r.peak_times()["car0.bounce"]
            late = t > plotting.crossing_time(r.scenario)
            values.append(
                _row(
                    "span.car0.bounce",
                    r.peaks()["car0.bounce"],
                    why_value,
                    f"max car-body bounce, {where}",
                    i,
                )
            )
            times.append(
                _row(
                    "span.car0.bounce.at",
                    t,
                    why_late if late else "",
                    f"time of that max, {where}",
                    i,
                )
            )
    return report.compare(values + times)


def stiffness_versus_paper(
    kp_runs: Mapping[str, Result], factors: Iterable[float] = FACTORS
) -> pd.DataFrame:
    """Paper vs ours for the pad-stiffness study (Fig. 22).

    Parameters
    ----------
    kp_runs : dict
        From :func:`stiffness_runs` for ``track.kp``.
    factors : iterable of float
        The factors run.

    Returns
    -------
    pandas.DataFrame
        :func:`ttbis_core.report.compare`'s table.
    """
    why_soft = "4 span modes: no local rail bending; a soft pad adds ~1 mm (see above)"
    why_other = "as the reference passage: car and bridge data partly reconstructed"
    rows = []
    for column, soft, other, what in (
        ("car0.bounce", "kp0.1.car0.bounce", "kp.car0.bounce", "max car-body bounce"),
        ("car0.bounce.acc", "kp0.1.car0.bounce.acc", "kp.car0.bounce.acc", "max car-body acc."),
    ):
        for f in factors:
            r = kp_runs[factor_label("track.kp", f)]
            key = soft if f == 0.1 else other
            rows.append(
                _row(
                    key,
                    r.peaks()[column],
                    why_soft if f == 0.1 else why_other,
                    f"{what}, {factor_label('track.kp', f)}",
                )
            )
    return report.compare(rows)


def wagons_versus_paper(train: Result, table: pd.DataFrame) -> pd.DataFrame:
    """Paper vs ours for the motor car and four wagons (Fig. 24) and the bridge (Fig. 26).

    Parameters
    ----------
    train : Result
        The five-car run.
    table : pandas.DataFrame
        From :func:`wagon_table`.

    Returns
    -------
    pandas.DataFrame
        :func:`ttbis_core.report.compare`'s table.
    """
    rows = []
    n = train.scenario.vehicle.cars
    why = "Table 1 (train) missing: published car data; our bridge is reconstructed"
    for k in range(n):
        rows.append(
            _row(
                "wagons.bounce",
                train.peaks()[f"car{k}.bounce"],
                why if k else "",
                f"max car-body bounce, {plotting.car_label(k)}",
                k,
            )
        )
    for k in range(n):
        rows.append(
            _row(
                "wagons.bounce.at",
                train.peak_times()[f"car{k}.bounce"],
                "",
                f"time of that max, {plotting.car_label(k)}",
                k,
            )
        )
    smallest = sorted(table["residual"].nsmallest(2).index)
    for i, w in enumerate(smallest):
        rows.append(
            _row(
                "wagons.bridge.min",
                w,
                "ours: free vibration after the train left",
                f"wagons with the smallest bridge response ({i + 1})",
                i,
            )
        )
    return report.compare(rows)
