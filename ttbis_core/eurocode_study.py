"""The Eurocode dynamic check of a span as data, for notebook 10: closed forms against ours.

* :func:`span_overrides`: the ``hslm`` case's overrides for a span given by its length,
  first frequency ``n0`` and mass (``EI`` from ``n0 = (pi / 2 L^2) sqrt(EI / mu)``);
* :func:`check_span`: the whole check of such a span (:func:`ttbis_core.assess.assess`,
  moving forces, the fast exact path);
* :func:`resonance_table`: per HSLM-A train, the closed-form resonance speeds
  ``v_i = n0 D / i`` (EN 1991-2, 6.4.6; Fryba) against the speed of the envelope's peak;
* :func:`interaction_table`: the resonant peak under moving forces, moving forces with the
  code's additional damping, moving forces with the damping of the suspension dashpots
  (``Delta zeta = c n / (4 omega_1 m_1)``), and the simplified interaction model;
* :func:`cars_table`: the project's 3-D cars on the same span against moving forces of
  their own static axle loads (exact);
* :func:`assessments_table`: several assessments side by side (notebook 09: a viaduct's
  spans simply supported or continuous).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from . import eurocode, load_trains, moving_loads
from .assess import ACCELERATION, DEFLECTION, Assessment, assess
from .cases import load_case, with_overrides
from .errors import ContactLossWarning
from .model import assemble
from .simulate import simulate

__all__ = [
    "assessments_table",
    "axle_loads",
    "cars_table",
    "check_span",
    "dashpot_damping",
    "interaction_table",
    "resonance_table",
    "span_overrides",
]


def span_overrides(length: float, n0: float, mu: float = 15000.0) -> dict[str, float]:
    """Overrides of the ``hslm`` case for a span of given length, first frequency and mass.

    Parameters
    ----------
    length : float
        Span (m).
    n0 : float
        First natural frequency (Hz).
    mu : float
        Mass per length (kg/m).

    Returns
    -------
    dict
        ``bridge.length``, ``bridge.mu`` and ``bridge.EI = mu (2 L^2 n0 / pi)^2``.
    """
    EI = mu * (2.0 * length**2 * n0 / math.pi) ** 2
    return {"bridge.length": float(length), "bridge.mu": float(mu), "bridge.EI": EI}


def check_span(
    length: float,
    n0: float,
    damping: float | None = None,
    line_speed: float = 300.0,
    mu: float = 15000.0,
    trains: str = "HSLM-A",
    step: float = 5.0,
) -> Assessment:
    """The Eurocode check of a simply supported span under moving forces (exact, fast).

    Parameters
    ----------
    length : float
        Span (m).
    n0 : float
        First natural frequency (Hz).
    damping : float, optional
        Damping ratio; None: EN 1991-2's for prestressed concrete plus the additional
        damping of moving-force analyses below 30 m.
    line_speed : float
        Maximum line speed (km/h): speeds from 40 km/h up to 1.2 times it.
    mu : float
        Mass per length (kg/m).
    trains : str
        A family or a comma list of trains.
    step : float
        Speed step (km/h).

    Returns
    -------
    Assessment
        See :func:`ttbis_core.assess.assess`.
    """
    overrides = span_overrides(length, n0, mu)
    if damping is not None:
        overrides["bridge.damping"] = float(damping)
    top = 1.2 * line_speed
    speeds = list(np.arange(40.0, top + 1e-9, step))
    return assess("hslm", trains, speeds, overrides, progress=False)


def resonance_table(assessment: Assessment, orders: Sequence[int] = (1, 2, 3)) -> pd.DataFrame:
    """Closed-form resonance speeds of each HSLM-A train against the envelope's peaks.

    A train of axles (or bogies) a coach length ``D`` apart loads mode 1 in resonance when
    a coach passes in ``i`` periods: ``v_i = n0 D / i``.

    Parameters
    ----------
    assessment : Assessment
        A moving-force assessment of a single span.
    orders : sequence of int
        The orders ``i`` listed.

    Returns
    -------
    pandas.DataFrame
        One row per train: ``D`` (m), ``v_i`` (km/h) for each order, the speed of the
        largest deflection in the envelope (km/h), the order it lies nearest and the
        deflection (mm).
    """
    n0 = assessment.info["f1"]
    env = assessment.envelope
    rows = []
    for name, group in env.groupby("train", sort=False):
        D = load_trains.get(name).parameters.get("coach_length")
        if D is None:
            continue
        best = group.loc[group[DEFLECTION].idxmax()]
        closed = {f"v_{i} (km/h)": 3.6 * n0 * D / i for i in orders}
        nearest = min(orders, key=lambda i: abs(3.6 * n0 * D / i - best["speed_kmh"]))
        rows.append(
            {
                "train": name,
                "D (m)": D,
                **closed,
                "peak at (km/h)": best["speed_kmh"],
                "nearest order": nearest,
                "peak deflection (mm)": 1e3 * best[DEFLECTION],
            }
        )
    return pd.DataFrame(rows)


def dashpot_damping(scenario: object) -> float:
    """The damping ratio the suspension dashpots of a load train add to mode 1 of a span.

    Under a sprung mass that the span barely moves (its bounce far below ``n0``) each
    axle's dashpot ``c`` acts from the beam to a fixed point; over the mean number ``n``
    of axles on the span (axles per train length times ``L``), with ``sin^2`` averaging
    1/2, it adds ``Delta zeta = c n / (4 omega_1 m_1)``, ``m_1 = mu L / 2``.

    Parameters
    ----------
    scenario : Scenario
        A single span under a ``load-train`` vehicle.

    Returns
    -------
    float
        ``Delta zeta`` (a ratio).
    """
    span, vehicle = scenario.bridge, scenario.vehicle
    train = load_trains.get(vehicle.train, span=span.length)
    omega = (math.pi / span.length) ** 2 * math.sqrt(span.EI / span.mu)
    on_span = train.axles / train.length * span.length
    return vehicle.suspension_c * on_span / (4.0 * omega * span.mu * span.length / 2.0)


def _resonant_peak(scenario, speeds, column):
    """Largest peak of ``column`` over the speeds (m/s)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactLossWarning)
        runs = [simulate(with_overrides(scenario, {"speed": v}), history=False) for v in speeds]
    return max(run.peaks()[column] for run in runs)


def interaction_table(
    speeds: Sequence[float] = (88.5, 89.0, 89.5, 90.0, 90.5),
    overrides: dict | None = None,
    modes: int = 1,
) -> pd.DataFrame:
    """Resonant peaks of the ``hslm`` case: moving forces, added damping, interaction.

    Parameters
    ----------
    speeds : sequence of float
        Speeds around the resonance (m/s); the largest peak over them is reported.
    overrides : dict, optional
        Overrides of the ``hslm`` case (train, span...).
    modes : int
        Modes of the span (1: the resonant mode alone, free of the span-end impacts of the
        interaction model's unsprung masses, which ring in the higher modes).

    Returns
    -------
    pandas.DataFrame
        One row per model: damping ratio, peak deflection (mm) and acceleration (m/s^2),
        and the deflection relative to moving forces.
    """
    base = load_case("hslm", {**(overrides or {}), "modes": modes, "dt": 5e-4})
    zeta = base.bridge.damping
    code = eurocode.additional_damping(base.bridge.length)
    dashpots = dashpot_damping(base)
    forces = with_overrides(base, {"vehicle.model": "moving-force"})
    models = {
        "moving forces": (forces, zeta),
        "moving forces + EN 1991-2 additional damping": (forces, zeta + code),
        "moving forces + suspension dashpots' damping": (forces, zeta + dashpots),
        "interaction (unsprung + sprung mass per axle)": (
            with_overrides(base, {"vehicle.model": "interaction"}),
            zeta,
        ),
    }
    rows = []
    for label, (sc, ratio) in models.items():
        sc = with_overrides(sc, {"bridge.damping": ratio})
        rows.append(
            {
                "model": label,
                "damping": ratio,
                "peak deflection (mm)": 1e3 * _resonant_peak(sc, speeds, "bridge.mid"),
                "peak acceleration (m/s^2)": _resonant_peak(sc, speeds, "bridge.mid.acc"),
            }
        )
    table = pd.DataFrame(rows)
    first = table["peak deflection (mm)"].iloc[0]
    table["vs moving forces"] = table["peak deflection (mm)"] / first - 1.0
    return table


def axle_loads(scenario: object) -> load_trains.LoadTrain:
    """The static axle loads of a scenario's vehicle as a train of moving forces.

    Parameters
    ----------
    scenario : Scenario
        Any scenario (e.g. ``hslm-3d``): its contacts' static forces (from the statics),
        summed over the wheels of an axle.

    Returns
    -------
    LoadTrain
        Positions from the front axle (m) and loads (N), family ``"real"``.
    """
    contacts = assemble(scenario).contacts
    x0 = np.array([c.x0 for c in contacts])
    preload = np.array([c.preload for c in contacts])
    axles = np.unique(x0)[::-1]
    loads = np.array([preload[x0 == x].sum() for x in axles])
    source = f"static axle loads of the vehicle of case {scenario.case!r}"
    return load_trains.LoadTrain("axle loads", axles[0] - axles, loads, source, "real")


def cars_table(speeds: Sequence[float], cars: int = 8) -> pd.DataFrame:
    """3-D cars over the ``hslm`` span against moving forces of their static axle loads.

    Parameters
    ----------
    speeds : sequence of float
        m/s.
    cars : int
        Number of cars of the ``hslm-3d`` case.

    Returns
    -------
    pandas.DataFrame
        One row per speed: ``speed`` (m/s), peak mid-span deflection (mm) and acceleration
        (m/s^2) of the 3-D cars and of the moving forces (exact, the span's modes), and the
        ratios.
    """
    base = load_case("hslm-3d", {"cars": cars})
    forces = moving_loads.peaks(base.bridge, axle_loads(base), speeds, tail=base.after_exit)
    rows = []
    for v, (_, exact) in zip(speeds, forces.iterrows(), strict=True):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ContactLossWarning)
            run = simulate(with_overrides(base, {"speed": float(v)}), history=False).peaks()
        rows.append(
            {
                "speed (m/s)": float(v),
                "3-D cars: deflection (mm)": 1e3 * run["bridge.mid"],
                "forces: deflection (mm)": 1e3 * exact["peak.bridge.mid"],
                "3-D cars: acceleration (m/s^2)": run["bridge.mid.acc"],
                "forces: acceleration (m/s^2)": exact["peak.bridge.mid.acc"],
            }
        )
    table = pd.DataFrame(rows)
    table["deflection ratio"] = table.iloc[:, 1] / table.iloc[:, 2]
    table["acceleration ratio"] = table.iloc[:, 3] / table.iloc[:, 4]
    return table


def assessments_table(assessments: Mapping[str, Assessment]) -> pd.DataFrame:
    """Several assessments side by side: frequencies, peaks, their speeds, dynamic factor.

    Parameters
    ----------
    assessments : mapping of str to Assessment
        Label to assessment (:func:`ttbis_core.assess.assess`).

    Returns
    -------
    pandas.DataFrame
        One row per label: ``f1 (Hz)``, ``frequency limit (Hz)``, the largest dynamic
        deflection (mm), the static deflection of the train that gives it (mm) and their
        ratio (``dynamic factor``: of that train, which need not be the largest ratio over
        the trains), the largest deck acceleration (m/s^2), and the train and speed (km/h)
        of each peak.
    """
    rows = {}
    for name, a in assessments.items():
        env = a.envelope
        top_d, top_a = env.loc[env[DEFLECTION].idxmax()], env.loc[env[ACCELERATION].idxmax()]
        static = a.static.get(top_d["train"], np.nan)
        rows[name] = {
            "f1 (Hz)": a.info["f1"],
            "frequency limit (Hz)": a.info["frequency_limit"],
            "static deflection (mm)": 1e3 * static,
            "deflection (mm)": 1e3 * top_d[DEFLECTION],
            "dynamic factor": top_d[DEFLECTION] / static,
            "at (train, km/h)": f"{top_d['train']}, {top_d['speed_kmh']:.0f}",
            "deck acceleration (m/s^2)": top_a[ACCELERATION],
            "acceleration at (train, km/h)": f"{top_a['train']}, {top_a['speed_kmh']:.0f}",
        }
    return pd.DataFrame.from_dict(rows, orient="index")
