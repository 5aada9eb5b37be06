"""The Eurocode dynamic assessment of a bridge: load trains at every speed, envelopes, checks.

:func:`assess` runs every train of a list at every speed over a case's bridge and returns an
:class:`Assessment`: the envelope (one row per train and speed, the peaks of the deck's
deflection and acceleration), each train's static deflection, the governing train and speed
of each quantity, the dynamic factor and the checks of :mod:`ttbis_core.eurocode`, each with
value, limit, verdict, clause and status. :meth:`Assessment.write` writes ``envelope.csv``,
``envelope.png`` and ``summary.md``.

Three models (``model``):

* ``moving-force``: constant axle loads, the exact modal solution of
  :mod:`ttbis_core.moving_loads` (the fast path; the case's vehicle is not used, its bridge
  is: a single span, or each of the paper's two girders under half of every axle, their
  track ignored);
* ``interaction``: the case's ``load-train`` vehicle with ``model = "interaction"`` (per axle
  an unsprung and a sprung mass), every train and speed through :func:`ttbis_core.sweep.sweep`
  (all cores or Dask, with a progress bar);
* ``3d``: the case's own 3-D train of 31-DOF cars (its vehicle data; ``trains`` is not used),
  through the same sweep;
* ``moving-force-track``: the axle loads as moving forces on a case's discrete track and
  finite-element girders (``track.model = "discrete"``, e.g. ``viaduct-hslm``), through the
  sweep; ``interaction`` and ``3d`` run there too. Each run lasts until the last axle has left
  the last span; the deck is the largest of both girders' mid-spans over every span; its
  acceleration is low-passed at the EN 1990 A2 limit in each run
  (:mod:`ttbis_core.deck_acceleration`); the static deflection of the dynamic factor comes
  from the line's influence lines (:mod:`ttbis_core.line.influence`).

Continuous girders are assessed on the discrete track (``moving-force-track``, ``interaction``,
``3d``), with f1 and f3 from the eigen-analysis of the continuous girder
(:func:`ttbis_core.deck_acceleration.continuous_frequencies`); the exact modal solution
(``moving-force``) refuses them (its modes are a simply supported span's). The load trains
on the discrete track (moving forces, interaction) take a step of :data:`DECK_STEPS` per
period of the frequency limit unless ``dt`` is given: the deck's and car bodies' channels
converge there, about 4 times faster than at the track's own step.

Damping: EN 1991-2 Table 6.6 for the span and ``material``, plus the additional damping of
Eq. (6.13) for moving forces below 30 m, unless the user gives ``bridge.damping``. Frequency
range: the modes up to max(30 Hz, 1.5 f1, f3) are counted for the acceleration (no filter).
"""

from __future__ import annotations

import math
import re
import time
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from . import deck_acceleration, eurocode, load_trains, moving_loads
from .assess_plot import envelope_plot
from .cases import load_case, with_overrides
from .errors import ParameterError
from .params import Span
from .registry import kind_of
from .sweep import parse_grid_spec
from .sweep import sweep as run_sweep
from .sweep.table import warn_runs

#: the models of :func:`assess`
MODELS = ("moving-force", "moving-force-track", "interaction", "3d")
#: the main columns of the envelope
DEFLECTION, ACCELERATION = "peak.bridge.mid", "peak.bridge.mid.acc"
CAR_BODY = "peak.car_body.acc"
_MAX_MODES = 200  # modes looked at when counting those up to the frequency limit
_DAMPING_KEYS = ("bridge.damping", "bridge.right.damping", "bridge.left.damping")
# outputs kept from a sweep: the deck's (one span, or each girder) and the car bodies'
_DECK = {"single-span": ["bridge.mid", "bridge.mid.acc"], "two-beams": ["bridge.*.mid*"]}
_BODIES = {"interaction": "sprung*.bounce.acc", "3d": "car*.bounce.acc", "moving-force-track": ""}
# their peak columns in a sweep's table
_BODY_PEAKS = {
    "interaction": r"^peak\.sprung\d+\.bounce\.acc$",
    "3d": r"^peak\.car\d+\.bounce\.acc$",
}
# the discrete track's deck: each girder's mid-span of every span, its accelerations low-passed
_FE_DECK = ["bridge.*.mid", "bridge.*.span*.mid", "bridge.*.mid.acc", "deck.*"]
_FE_DEFLECTION = r"^peak\.bridge\.\w+\.(span\d+\.)?mid$"
#: the finite-element deck's largest acceleration before the EN 1990 A2 low-pass
UNFILTERED = "peak.bridge.mid.acc.unfiltered"
#: time steps per period of the EN 1990 A2 frequency limit for the load trains on the discrete
#: track (``moving-force-track`` and ``interaction``, unless ``dt`` is given), measured against
#: the same runs at 1e-4 s, every step stored. Moving forces (HSLM-A1, A5, A10 over 5 x 25 m
#: spans at 150 to 420 km/h, 21 runs): deflection within 0.04 %, low-passed deck acceleration
#: 0.36 % (unfiltered 0.34 %), 4.0 times faster. Interaction (HSLM-A1, A10 at 235 to 420 km/h,
#: 8 runs): deflection 0.02 %, deck acceleration 0.17 %, car body 0.14 %, 3.7 times faster.
#: tests/test_assess_track.py checks two runs of each. Not the 3-D cars: see README.
DECK_STEPS = 50
# what the step of DECK_STEPS was measured to give, by model
_MEASURED = {
    "moving-force-track": "each run's deflection and low-passed deck acceleration within "
    "0.04 % and 0.36 % (HSLM-A1, A5, A10 at 150 to 420 km/h)",
    "interaction": "each run's deflection, low-passed deck acceleration and car-body "
    "acceleration within 0.02 %, 0.17 % and 0.14 % (HSLM-A1, A10 at 235 to 420 km/h)",
}
# the run's warning that its step is coarser than the discrete track's general one (1e-4 s):
# removed from the envelope where assess chose the step for the channels it reports
_COARSE_STEP = re.compile(
    r"AccuracyWarning: dt = \S+ s is coarser than the \S+ s at which the discrete track's "
    r"channels.*?use dt <= \S+ s(; )?"
)


@dataclass(frozen=True, eq=False)
class Assessment:
    """The result of :func:`assess`.

    Attributes
    ----------
    envelope : pandas.DataFrame
        One row per train and speed: ``train``, ``speed_kmh``, ``speed`` (m/s),
        ``peak.bridge.mid`` (m), ``peak.bridge.mid.acc`` (m/s^2), the other peaks (the fast
        path's quarter points, ``peak.car_body.acc`` with car bodies) and their times.
    static : pandas.Series
        Each train's largest static mid-span deflection (m), by train (empty for 3-D cars).
    governing : pandas.DataFrame
        For each peak column: the train, the speed (km/h) and the value of its maximum.
    checks : list of Check
        The code checks (:class:`ttbis_core.eurocode.Check`).
    info : dict
        What was assessed and how: case, model, span, frequencies, modes, frequency range,
        damping and where it comes from, track, material, speeds, wall time, notes.
    """

    envelope: pd.DataFrame
    static: pd.Series
    governing: pd.DataFrame
    checks: list
    info: dict = field(default_factory=dict)

    def checks_table(self) -> pd.DataFrame:
        """The checks as a table.

        Returns
        -------
        pandas.DataFrame
            One row per check: name, value, limit, unit, verdict, clause, status, note.
        """
        rows = [c.row() for c in self.checks]
        cols = ["name", "value", "limit", "unit", "verdict", "clause", "status", "note"]
        return pd.DataFrame(rows, columns=cols)

    def summary(self) -> str:
        """The summary as Markdown: what, governing trains and speeds, factor, checks.

        Returns
        -------
        str
            The text of ``summary.md``.
        """
        return _summary(self)

    def write(self, out: str | Path) -> dict[str, Path]:
        """Write ``envelope.csv``, ``envelope.png`` and ``summary.md`` into a directory.

        Parameters
        ----------
        out : str or Path
            The directory (created if missing).

        Returns
        -------
        dict
            ``{"envelope": path, "figure": path, "summary": path}``.
        """
        folder = Path(out)
        folder.mkdir(parents=True, exist_ok=True)
        paths = {
            "envelope": folder / "envelope.csv",
            "figure": folder / "envelope.png",
            "summary": folder / "summary.md",
        }
        self.envelope.to_csv(paths["envelope"], index=False)
        fig = envelope_plot(self)
        fig.savefig(paths["figure"], dpi=120, bbox_inches="tight")
        import matplotlib.pyplot as plt

        plt.close(fig)
        paths["summary"].write_text(self.summary())
        return paths


#: the fastest speed an assessment accepts (km/h): above any railway line speed x 1.2
MAX_SPEED_KMH = 600.0


def speeds_kmh(spec: str | Sequence[float], line_speed: float | None = None) -> np.ndarray:
    """The speeds of the check (km/h), from a range or list, up to 1.2 x the line speed.

    Parameters
    ----------
    spec : str or sequence of float
        ``start:stop:step`` (stop included when on the grid), a comma list, or the values.
    line_speed : float, optional
        The line's maximum speed (km/h): the speeds then run from the spec's start, with its
        step, up to and including 1.2 x it (EN 1991-2 6.4.6.2, corroborated).

    Returns
    -------
    numpy.ndarray
        km/h, ascending.

    Raises
    ------
    ParameterError
        For a malformed spec, a speed that is not in ``0 < v <=`` :data:`MAX_SPEED_KMH`, or a
        line speed that is not > 0 or whose 1.2 times is above it.
    """
    values = parse_grid_spec(spec) if isinstance(spec, str) else list(spec)
    try:
        v = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"speeds must be numbers (km/h), got {values!r}") from None
    if v.size == 0 or not np.all(np.isfinite(v) & (v > 0)):
        raise ParameterError(f"speeds must be finite numbers > 0 km/h, got {values!r}")
    if np.any(v > MAX_SPEED_KMH):
        raise ParameterError(
            f"speed {v.max():g} km/h is out of range: speeds must be 0 < v <= "
            f"{MAX_SPEED_KMH:g} km/h (1.2 x the fastest line speed in service, with margin)"
        )
    v = np.unique(np.round(v, 9))
    if line_speed is None:
        return v
    if not (isinstance(line_speed, int | float) and math.isfinite(line_speed) and line_speed > 0):
        raise ParameterError(f"line speed must be a finite number > 0 km/h, got {line_speed!r}")
    top = 1.2 * line_speed
    if top > MAX_SPEED_KMH:
        raise ParameterError(
            f"line speed {line_speed:g} km/h is out of range: 1.2 x it must be <= "
            f"{MAX_SPEED_KMH:g} km/h"
        )
    if v[0] > top:
        raise ParameterError(
            f"the speeds start at {v[0]:g} km/h, above 1.2 x the line speed ({top:g} km/h)"
        )
    step = float(np.min(np.diff(v))) if v.size > 1 else 5.0
    grid = np.arange(v[0], top + 1e-9, step)
    return grid if np.isclose(grid[-1], top) else np.append(grid, top)


def train_names(trains: str | Iterable[str]) -> list[str]:
    """The trains of a family name or a comma list.

    Parameters
    ----------
    trains : str or iterable of str
        ``"HSLM-A"`` (a family of :func:`ttbis_core.load_trains.families`), ``"HSLM-A1,
        AVE-S100"`` or a list of names.

    Returns
    -------
    list of str
        The names, in order, each checked.
    """
    if isinstance(trains, str):
        families = {f.lower(): f for f in load_trains.families()}
        if trains.strip().lower() in families:
            return load_trains.names(families[trains.strip().lower()])
        trains = [t for t in (part.strip() for part in trains.split(",")) if t]
    names = list(trains)
    if not names:
        raise ParameterError("no train given (a family such as HSLM-A, or a comma list)")
    known = {n.lower(): n for n in load_trains.names()}
    unknown = [n for n in names if n.lower() not in known]
    if unknown:
        raise ParameterError(
            f"unknown trains {unknown}; available: {', '.join(load_trains.names())}, "
            f"or a family: {', '.join(load_trains.families())}"
        )
    return [known[n.lower()] for n in names]


def _girders(bridge) -> dict[str, tuple[Span, float]]:
    """The bridge's girders as beams, each with its share of every axle load.

    A single span is one beam carrying the whole load (``""``); the two girders of the paper's
    bridge are ``right`` and ``left``, each under one rail, so each carries half of every
    axle (without the track they are not coupled).
    """
    kind = kind_of(bridge)
    if kind == "single-span":
        return {"": (bridge, 1.0)}
    if kind != "two-beams":
        raise ParameterError(f"bridge kind {kind!r}: assess knows single-span and two-beams")
    girders = {}
    for side in ("right", "left"):
        beam = getattr(bridge, side)
        fields = ("EI", "mu", "damping", "damping_model", "rayleigh_f1", "rayleigh_f2")
        values = {k: getattr(beam, k) for k in fields}
        girders[side] = (Span(length=bridge.length, modes=bridge.modes, **values), 0.5)
    return girders


def _modes(girders) -> tuple[int, float, np.ndarray]:
    """The modes counted for the acceleration (the most of any girder), the frequency range
    (its largest) and the frequencies of the girder with the lowest f1."""
    counts, limits, lowest = [], [], None
    for span, _ in girders.values():
        f = moving_loads.frequencies(replace(span, modes=_MAX_MODES))
        counts.append(eurocode.acceleration_modes(f))
        limits.append(eurocode.frequency_limit(f[0], f[2]))
        lowest = f if lowest is None or f[0] < lowest[0] else lowest
    return max(counts), max(limits), lowest


def _damping(scenario, overrides, material, moving_forces):
    """The damping ratio and model to use, and where they come from."""
    given = [k for k in _DAMPING_KEYS if k in overrides]
    if given:
        return None, f"given by the user ({', '.join(given)} = {overrides[given[0]]})"
    zeta, note = eurocode.design_damping(scenario.bridge.length, material, moving_forces)
    return zeta, note + "; the same ratio in every mode"


def _with_damping(scenario, zeta):
    """``scenario`` with the code's damping ratio, constant over the modes, on every girder."""
    if zeta is None:
        return scenario
    return with_overrides(scenario, {"bridge.damping": zeta, "bridge.damping_model": "constant"})


def _share(train, share):
    """``train`` with every axle load times ``share``."""
    if share == 1.0:
        return train
    loads = train.loads * share
    return load_trains.LoadTrain(
        train.name, train.positions, loads, train.source, train.family, train.parameters
    )


def _fast(girders, trains, speeds, acc_modes, tail):
    """The moving-force envelope of every girder at mid-span and the quarter points, exact.

    With two girders the columns are ``peak.bridge.right.mid`` ... and the main columns the
    larger of the two girders.
    """
    tables = []
    for side, (span, share) in girders.items():
        length = span.length
        points = {"mid": length / 2, "quarter": length / 4, "three_quarter": 0.75 * length}
        loaded = [_share(t, share) for t in trains]
        table = moving_loads.envelope(span, loaded, speeds, points, acc_modes, tail)
        if side:
            names = {c: c.replace(".bridge.", f".bridge.{side}.") for c in table.columns}
            table = table.rename(columns=names)
        tables.append(table.set_index(["train", "speed"]))
    table = pd.concat(tables, axis=1).reset_index()
    table = table.loc[:, ~table.columns.duplicated()]
    if len(girders) > 1:
        table[DEFLECTION] = _largest(table, r"^peak\.bridge\.\w+\.mid$")
        table[ACCELERATION] = _largest(table, r"^peak\.bridge\.\w+\.mid\.acc$")
    first = ["train", "speed_kmh", "speed", DEFLECTION, ACCELERATION]
    return table[first + [c for c in table.columns if c not in first]]


def _static(girders, trains, envelope):
    """Each train's static mid-span deflection, on the girder of its largest dynamic one."""
    static = {}
    for train in trains:
        rows = envelope[envelope["train"] == train.name]
        best = None
        for side, (span, share) in girders.items():
            column = f"peak.bridge.{side}.mid" if side else DEFLECTION
            dynamic = rows[column].max() if column in rows else math.nan
            if best is None or dynamic > best[0]:
                best = (dynamic, span, share)
        _, span, share = best
        static[train.name] = moving_loads.static_peak(span, _share(train, share), span.length / 2)
    return pd.Series(static, dtype=float)


def _swept(scenario, names, speeds, model, map, progress):
    """Every train and speed through the sweep machinery; the envelope's columns."""
    if model == "interaction":
        if kind_of(scenario.vehicle) != "load-train":
            raise ParameterError(
                "the interaction model needs a case whose vehicle is a load train "
                '([vehicle] kind = "load-train", e.g. --case hslm)'
            )
        scenario = with_overrides(scenario, {"vehicle.model": "interaction"})
        grid = {"train": names, "speed": list(speeds)}
    else:
        if kind_of(scenario.vehicle) != "train":
            raise ParameterError(
                "the 3d model needs a case whose vehicle is a train of 3-D cars "
                '([vehicle] kind = "train", e.g. --case paper)'
            )
        grid = {"speed": list(speeds)}
    outputs = [*_DECK[kind_of(scenario.bridge)], _BODIES[model]]
    table = run_sweep(scenario, grid, map=map, outputs=outputs, progress=progress)
    _refuse_all_failed(table)
    return _envelope_of(table, model, scenario)


def _on_track(scenario) -> bool:
    """Whether the case runs on the discrete track (``track.model = "discrete"``)."""
    from .coupled import applies

    return applies(scenario)


def _refuse_continuous(scenario, model, on_track):
    """Continuous girders are assessed on the discrete track only: the exact modal solution
    (``moving-force``) is of simply supported spans."""
    bridge = scenario.bridge
    if not (getattr(bridge, "continuous", False) and getattr(bridge, "spans", 1) > 1):
        return
    if model == "moving-force" or not on_track:
        raise ParameterError(
            "bridge.continuous = true: the exact modal solution (model 'moving-force') is "
            "of simply supported spans; use model 'moving-force-track' on a discrete-track "
            "case (e.g. --case viaduct-hslm), which has the continuous girders"
        )


def _deck_step(scenario, overrides, model):
    """The load trains on the discrete track: the step ``1 / (DECK_STEPS f_limit)``, every
    step stored (the filter's samples, as measured), unless the user gives ``dt``; the note."""
    if "dt" in overrides:
        return scenario, f"time step {scenario.dt:.3g} s, the user's", False
    f_limit = max(deck_acceleration.girder_limit(scenario).values())
    dt = 1.0 / (DECK_STEPS * f_limit)
    note = (
        f"time step {dt:.3g} s, 1/{DECK_STEPS} of the period of {f_limit:.1f} Hz (instead of "
        f"the case's {scenario.dt:.3g} s), every step stored: {_MEASURED[model]} of the same "
        "runs at 1e-4 s (measured over 5 x 25 m spans; the track's own channels, not "
        "reported here, need 1e-4 s)"
    )
    if overrides.get("output_every", 1) != 1:
        note += f"; output_every = {overrides['output_every']} replaced by 1 (the filter's samples)"
    return with_overrides(scenario, {"dt": dt, "output_every": 1}), note, True


def _without_coarse_step(text):
    """A run's warnings without the discrete track's step warning ("" for none or NaN)."""
    return _COARSE_STEP.sub("", text).strip("; ") if isinstance(text, str) else ""


def _track_swept(scenario, names, speeds, model, tail, map, progress, own_step=False):
    """Every train and speed on the case's discrete track and finite-element girders.

    Each run lasts until ``tail`` after the last axle has left the last span (the case's own
    ``after_exit`` if it has one); the deck's accelerations are low-passed at the EN 1990 A2
    limit in each run (the sweep's ``deck.*`` outputs). With ``own_step`` (the step of
    :func:`_deck_step`) the runs' warning of a step coarser than the track's is dropped.
    """
    wanted = "train" if model == "3d" else "load-train"
    if kind_of(scenario.vehicle) != wanted:
        raise ParameterError(
            f"the {model} model needs a case whose vehicle is a {wanted.replace('-', ' ')} "
            f'([vehicle] kind = "{wanted}", e.g. --case '
            f"{'discrete' if model == '3d' else 'viaduct-hslm'})"
        )
    changes = {"after_exit": scenario.after_exit if scenario.after_exit > 0 else tail}
    grid = {"speed": list(speeds)}
    if model != "3d":
        changes["vehicle.model"] = "interaction" if model == "interaction" else "moving-force"
        grid = {"train": names, **grid}
    scenario = with_overrides(scenario, changes)
    outputs = _FE_DECK + ([_BODIES[model]] if _BODIES[model] else [])
    with warnings.catch_warnings():  # told once below, of the warnings that are left
        warnings.filterwarnings("ignore", message=r".* runs gave warnings")
        table = run_sweep(scenario, grid, map=map, outputs=outputs, progress=progress)
    _refuse_all_failed(table)
    if own_step and "warnings" in table:
        table["warnings"] = table["warnings"].map(_without_coarse_step)
    if "warnings" in table:
        warn_runs(table)
    out = _runs(table, scenario)
    out[DEFLECTION] = _largest(table, _FE_DEFLECTION)
    out[ACCELERATION] = _largest(table, r"^peak\.deck\.bridge\..+\.acc$")
    out[UNFILTERED] = _largest(table, r"^peak\.bridge\.\w+\.(span\d+\.)?mid\.acc$")
    if model in _BODY_PEAKS:
        out[CAR_BODY] = _largest(table, _BODY_PEAKS[model])
    return _with_status(out, table)


def _track_static(scenario, trains):
    """Each train's largest static deflection of the discrete line's girders at mid-span.

    Over both girders and every span, from the line's influence lines
    (:func:`ttbis_core.line.influence.static_peak`: each axle half on each rail, through the
    rails, pads, sleepers and ballast, as the dynamic runs load them).
    """
    from .line import build_line
    from .line.influence import static_peak
    from .registry import model_part

    line = build_line(model_part(scenario).line_spec(scenario))
    spans = scenario.bridge.spans
    probes = [
        f"bridge.{side}.span{j}.mid" for side in ("right", "left") for j in range(1, spans + 1)
    ]
    peaks = {
        t.name: max(static_peak(line, probe, t.positions, t.loads) for probe in probes)
        for t in trains
    }
    return pd.Series(peaks, dtype=float)


def _track_range(scenario):
    """The finite-element deck's frequency range: f1, f3 and the low-pass of the lowest girder."""
    frequencies = deck_acceleration.bridge_frequencies(scenario)
    limits = deck_acceleration.girder_limit(scenario)
    side = min(frequencies, key=lambda k: frequencies[k][0])
    fs = 1.0 / (scenario.dt * scenario.output_every)
    lowpass = deck_acceleration.design(max(limits.values()), fs)
    return frequencies[side], max(limits.values()), lowpass.describe()


def _largest(table, pattern):
    """Row-wise largest of the peak columns matching ``pattern`` (regex), NaN if none."""
    cols = table.filter(regex=pattern).columns
    return table[cols].max(axis=1) if len(cols) else pd.Series(np.nan, index=table.index)


def _refuse_all_failed(table):
    """Stop when no run of the sweep gave values (one failed run keeps the others')."""
    failed = table[table["status"] != "ok"]
    if len(failed) == len(table):
        raise ParameterError(f"every run failed; first: {failed['status'].iloc[0]}")


def _runs(table, scenario):
    """The envelope's first columns from a sweep's table: train, speed in km/h and m/s."""
    out = pd.DataFrame(index=table.index)
    out["train"] = table["train"] if "train" in table else f"3-D cars ({scenario.case})"
    out["speed_kmh"] = table["speed"].astype(float) * 3.6
    out["speed"] = table["speed"].astype(float)
    return out


def _with_status(out, table):
    """The envelope with each run's status and warnings as its last columns."""
    out["status"] = table["status"].to_numpy()
    out["warnings"] = table["warnings"].to_numpy() if "warnings" in table else ""
    return out.reset_index(drop=True)


def _envelope_of(table, model, scenario):
    out = _runs(table, scenario)
    if model == "interaction":
        out[DEFLECTION] = table["peak.bridge.mid"]
        out[ACCELERATION] = table["peak.bridge.mid.acc"]
        out[CAR_BODY] = _largest(table, _BODY_PEAKS["interaction"])
    else:
        out[DEFLECTION] = _largest(table, r"^peak\.bridge\.(\w+\.)?mid$")  # one or two girders
        out[ACCELERATION] = _largest(table, r"^peak\.bridge\.(\w+\.)?mid\.acc$")
        out[CAR_BODY] = _largest(table, _BODY_PEAKS["3d"])
    return _with_status(out, table)


def _governing(envelope):
    rows = []
    for col in [c for c in envelope.columns if c.startswith("peak.")]:
        values = envelope[col]
        if values.notna().any():
            i = values.idxmax()
            rows.append(
                {
                    "quantity": col,
                    "train": envelope.at[i, "train"],
                    "speed_kmh": envelope.at[i, "speed_kmh"],
                    "value": values[i],
                }
            )
    return pd.DataFrame(rows, columns=["quantity", "train", "speed_kmh", "value"])


def _checks(envelope, static, length, track, acc, trains):
    deck = envelope.filter(regex=r"^peak\.bridge\.\w+\.acc$").max(axis=1).max()
    checks = [
        eurocode.acceleration_check(deck, track, acc["limit"], acc["modes"], acc.get("lowpass"))
    ]
    checks.append(eurocode.deflection_check(envelope[DEFLECTION].max(), length))
    car = envelope[CAR_BODY].max() if CAR_BODY in envelope else math.nan
    checks.append(eurocode.comfort_check(None if math.isnan(car) else car))
    if len(static):
        dynamic = envelope.groupby("train")[DEFLECTION].max()
        worst = (dynamic / static).idxmax()
        for check in eurocode.dynamic_factor_check(dynamic[worst], static[worst], length):
            checks.append(replace(check, note=f"{worst}; {check.note}"))
    for train in trains:
        if train.family not in ("HSLM-A", "HSLM-B"):
            for check in eurocode.hslm_covers(train.positions, train.loads):
                checks.append(replace(check, name=f"{check.name} ({train.name})"))
    checks.append(
        eurocode.Check(
            "deck twist",
            math.nan,
            math.nan,
            "mm / 3 m",
            None,
            "EN 1990 A2.4.4.2.2",
            "unverified",
            "not evaluated: needs both rails' deflections of a 3-D deck",
        )
    )
    return checks


def assess(
    case: str = "hslm",
    trains: str | Iterable[str] = "HSLM-A",
    speeds: str | Sequence[float] = "40:420:5",
    overrides: Mapping[str, object] | None = None,
    model: str = "moving-force",
    line_speed: float | None = None,
    material: str = "prestressed",
    track: str = "ballasted",
    map: None | int | Callable = None,
    progress: bool = True,
) -> Assessment:
    """Run the Eurocode dynamic check of a case's bridge.

    Parameters
    ----------
    case : str
        A case name or TOML file whose bridge is assessed (default ``hslm``).
    trains : str or iterable of str
        A family (``HSLM-A``) or a comma list / list of names.
    speeds : str or sequence of float
        km/h: ``start:stop:step`` or values (see :func:`speeds_kmh`).
    overrides : dict, optional
        ``{name: value}`` for the case (as ``--set``). ``bridge.damping`` there is taken as
        the user's damping instead of the code's.
    model : str
        ``moving-force`` (exact, fast), ``moving-force-track`` (on a discrete-track case),
        ``interaction`` or ``3d`` (see the module).
    line_speed : float, optional
        km/h: the speeds then go up to 1.2 x it.
    material : str
        Deck material for the code's damping: one of :data:`ttbis_core.eurocode.MATERIALS`.
    track : str
        ``ballasted`` or ``direct``, for the acceleration limit.
    map : None, int or callable, optional
        Where the sweep's runs go (``interaction``, ``3d``), as for
        :func:`ttbis_core.sweep.sweep`.
    progress : bool
        Show the sweep's progress bar.

    Returns
    -------
    Assessment
        Envelope, static deflections, governing trains and speeds, checks, info.

    Raises
    ------
    ParameterError
        For a bad case, train, speed, model, material, track or override.
    """
    start = time.perf_counter()
    if model not in MODELS:
        raise ParameterError(f"model must be one of {', '.join(MODELS)}; got {model!r}")
    eurocode.acceleration_limit(track)  # checks the names first
    eurocode.damping(10.0, material)
    overrides = dict(overrides or {})
    v_kmh = speeds_kmh(speeds, line_speed)
    names = train_names(trains) if model != "3d" else []
    scenario = load_case(case, overrides)
    on_track = _on_track(scenario)
    _refuse_continuous(scenario, model, on_track)
    if model == "moving-force-track" and not on_track:
        raise ParameterError(
            "model 'moving-force-track' runs the moving forces on a case's discrete track "
            "(track.model = 'discrete', e.g. --case viaduct-hslm); this case has none: use "
            "'moving-force'"
        )
    moving_forces = model in ("moving-force", "moving-force-track")
    zeta, damping_note = _damping(scenario, overrides, material, moving_forces)
    scenario = _with_damping(scenario, zeta)
    girders = _girders(scenario.bridge)
    acc_modes, f_limit, freqs = _modes(girders)
    length = scenario.bridge.length
    trains_ = [load_trains.get(n, span=length) for n in names]
    notes, lowpass = [], None
    tail = scenario.after_exit if scenario.after_exit > 0 else 2 / freqs[0]
    if on_track and model != "moving-force":
        own_step = False
        if model in _MEASURED:
            scenario, step_note, own_step = _deck_step(scenario, overrides, model)
            notes.append(step_note)
        (f1, f3), f_limit, lowpass = _track_range(scenario)
        freqs, acc_modes = np.array([f1, f3]), 0
        envelope = _track_swept(scenario, names, v_kmh / 3.6, model, tail, map, progress, own_step)
        spans = scenario.bridge.spans
        continuous = scenario.bridge.continuous and spans > 1
        support = "continuous" if continuous else "simply supported"
        notes.append(
            f"the case's discrete track and finite-element girders ({spans} {support} "
            f"span(s) of {length:g} m), time-integrated; each run lasts until {tail:.3g} s after "
            "the last axle has left the last span; deflection and acceleration the largest "
            "of both girders' mid-spans over every span; the girders' Rayleigh damping has "
            "the ratio at f1 and at the line's girder_f2"
        )
        notes.append(
            f"deck acceleration low-passed at {f_limit:.1f} Hz ({lowpass}); "
            f"{UNFILTERED} is before the filter"
        )
        if model != "3d":
            notes.append(
                "static deflection from the line's influence lines, each axle half on each "
                "rail through the track, as in the runs"
            )
        static = _track_static(scenario, trains_) if model != "3d" else pd.Series(dtype=float)
    elif model == "moving-force":
        modes = max(scenario.bridge.modes, acc_modes)
        girders = {k: (replace(g, modes=modes), share) for k, (g, share) in girders.items()}
        envelope = _fast(girders, trains_, v_kmh / 3.6, acc_modes, tail)
        notes.append(
            f"exact modal solution, {modes} modes for the deflection, the first "
            f"{acc_modes} for the acceleration; free vibration kept {tail:g} s after the "
            "last axle; peak deck acceleration taken over x = L/4, L/2, 3L/4"
        )
        if len(girders) > 1:
            notes.append("each girder under half of every axle, the track ignored")
        if on_track:
            notes.append(
                "the case's discrete track is not used: one bare simply supported span (each "
                f"of the {getattr(scenario.bridge, 'spans', 1)} spans alike under moving "
                "forces); model 'moving-force-track' runs them on the track"
            )
    else:
        if kind_of(scenario.bridge) == "single-span":
            scenario = with_overrides(scenario, {"modes": acc_modes})
            notes.append(f"the span in {acc_modes} modes (those up to the frequency range)")
        else:
            notes.append(f"the case's {scenario.bridge.modes} modes per beam (no filter)")
        notes.append("time-integrated by the case's model; deck acceleration at mid-span only")
        envelope = _swept(scenario, names, v_kmh / 3.6, model, map, progress)
    if length < 7.0 and "HSLM-B" not in names:
        notes.append(
            "EN 1991-2 6.4.6.1.1 asks for HSLM-B below 7 m; its curves N(L), d(L) (Fig. 6.12) "
            "are not in the data, so it was not run"
        )
    if not on_track or model == "moving-force":
        static = _static(girders, trains_, envelope)
    acc = {"limit": f_limit, "modes": acc_modes, "lowpass": lowpass}
    checks = _checks(envelope, static, length, track, acc, trains_)
    info = {
        "case": str(case),
        "model": model,
        "trains": names or [envelope["train"].iloc[0]],
        "span": length,
        "girders": {k or "span": {"EI": g.EI, "mu": g.mu} for k, (g, _) in girders.items()},
        "f1": float(freqs[0]),
        "frequencies": [float(f) for f in freqs[:acc_modes]],
        "acc_modes": acc_modes,
        "frequency_limit": f_limit,
        "lowpass": lowpass,
        "damping": zeta if zeta is not None else next(iter(girders.values()))[0].damping,
        "damping_note": damping_note,
        "track": track,
        "material": material,
        "speeds_kmh": (float(v_kmh[0]), float(v_kmh[-1]), int(v_kmh.size)),
        "line_speed": line_speed,
        "notes": notes,
        "wall_time": time.perf_counter() - start,
    }
    return Assessment(envelope, static, _governing(envelope), checks, info)


def _fmt(value, unit=""):
    if isinstance(value, float) and math.isnan(value):
        return "-"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def _range_line(i):
    """The summary's line on the frequency range: modes counted, or the low-pass."""
    head = f"- frequency range: max(30 Hz, 1.5 f1, f3) = {i['frequency_limit']:.1f} Hz"
    if i.get("lowpass"):
        return f"{head}, the deck acceleration low-passed there (the range is unverified)"
    return f"{head}, {i['acc_modes']} modes counted (no low-pass filter; the range is unverified)"


def _summary(a: Assessment) -> str:
    i = a.info
    lines = [
        f"# Eurocode dynamic check: {i['case']}, {i['model']}",
        "",
        f"- span L = {i['span']:g} m; "
        + "; ".join(
            f"{name}: EI = {g['EI']:.4g} N m^2, mu = {g['mu']:.4g} kg/m"
            for name, g in i["girders"].items()
        )
        + f"; f1 = {i['f1']:.3f} Hz (lowest)",
        f"- damping {100 * i['damping']:.3f} %: {i['damping_note']}",
        _range_line(i),
        f"- trains: {', '.join(i['trains'])}",
        f"- speeds: {i['speeds_kmh'][0]:g} to {i['speeds_kmh'][1]:g} km/h, "
        f"{i['speeds_kmh'][2]} speeds"
        + (f" (1.2 x the line speed {i['line_speed']:g} km/h)" if i["line_speed"] else ""),
        f"- track {i['track']}, deck material {i['material']}",
    ]
    lines += [f"- {note}" for note in i["notes"]]
    if "warnings" in a.envelope:
        warned = a.envelope[a.envelope["warnings"].fillna("").astype(str) != ""]
        if len(warned):
            first = str(warned["warnings"].iloc[0])[:300]
            lines.append(f"- {len(warned)} of {len(a.envelope)} runs gave warnings; first: {first}")
    lines += [f"- wall time {i['wall_time']:.2f} s", "", "## Governing train and speed", ""]
    lines += ["| quantity | train | speed (km/h) | value |", "|---|---|---|---|"]
    for row in a.governing.itertuples(index=False):
        lines.append(f"| {row.quantity} | {row.train} | {row.speed_kmh:g} | {row.value:.4g} |")
    if len(a.static):
        lines += ["", "## Dynamic factor (dynamic over static mid-span deflection)", ""]
        lines += ["| train | static (mm) | dynamic (mm) | factor |", "|---|---|---|---|"]
        dyn = a.envelope.groupby("train")[DEFLECTION].max()
        for name, stat in a.static.items():
            lines.append(
                f"| {name} | {1e3 * stat:.3f} | {1e3 * dyn[name]:.3f} | {dyn[name] / stat:.3f} |"
            )
    lines += ["", "## Checks", ""]
    lines += [
        "| check | value | limit | unit | verdict | clause | status | note |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in a.checks:
        lines.append(
            f"| {c.name} | {_fmt(c.value)} | {_fmt(c.limit)} | {c.unit} | {c.verdict} | "
            f"{c.clause} | {c.status} | {c.note} |"
        )
    lines += [
        "",
        "Status: verified (the standard's text seen), corroborated (independent secondary "
        "sources agree), unverified (one source); no EN text was seen for these values.",
        "",
    ]
    return "\n".join(lines)
