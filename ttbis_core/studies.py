"""The paper's parametric studies: speed, span, track stiffness and multiple wagons.

Each study is a function that runs the passages at the paper's resolution and returns
either a tidy sweep table (one row per passage, from :func:`ttbis_core.sweep.sweep`) or a
``{label: Result}`` dict of time histories. The plotting helpers draw those tables and
dicts; the ``*_versus_paper`` functions put our numbers next to the ones the paper's text
quotes (:data:`ttbis_core.paper.QUOTED`).

Every passage runs with ``dt = min(dt of the case, SAFETY x RK4 stability limit, RK4
accuracy limit)`` (see :func:`stable_dt`): the case's step where it is stable and
converged, a smaller one for stiff settings (short spans, stiff pads).

Sweeps are run for both structure models, TBI (``with_track = False``) and TTBIS
(``with_track = True``), so every table has a ``with_track`` column.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from . import paper, plotting, report
from .cases import load_case
from .errors import ContactLossWarning
from .model import assemble
from .modes import beam_frequency, bridge_modes, characteristic_length
from .params import flatten
from .sweep import grid_points
from .sweep import sweep as run_sweep
from .vehicles import car_centre_spacing
from .widgets import cached_simulate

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

MODELS = {False: plotting.TBI, True: plotting.TTBIS}
_SHORT = {False: "TBI", True: "TTBIS"}
_STYLES = ("-", "--", "-.", ":")


# --------------------------------------------------------------------------- parameters
def reference_value(name, case=CASE):
    """The value of parameter ``name`` (a dotted field path) in the case as shipped."""
    return flatten(load_case(case))[name]


def parameters(overrides=None, case=CASE, names=None):
    """The parameters a study uses, read from ``data/`` (value and unit).

    Parameters
    ----------
    overrides : dict, optional
        Applied to the case first (e.g. the study's fixed settings).
    names : list of str, optional
        Names or prefixes to show (default: run settings, bridge, track stiffnesses, train).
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


# --------------------------------------------------------------------------- time step
def stable_dt(scenario, safety=SAFETY):
    """``min(scenario.dt, safety x RK4 stability limit, RK4 accuracy limit)``.

    The accuracy limit (:attr:`ttbis_core.System.accuracy_limit`) keeps every reported
    channel converged where a setting raises the system's frequencies (stiff pads,
    short spans).
    """
    if scenario.method != "rk4":
        return scenario.dt
    system = assemble(scenario)
    accuracy = system.accuracy_limit or np.inf
    return float(min(scenario.dt, safety * system.rk4_limit, accuracy))


def with_stable_dt(points, case=CASE, base=None):
    """The grid points with a ``dt`` entry each: the case's dt, or less where it is unstable.

    The stability limit depends on the configuration, not on the speed, and is cached per
    configuration, so this is cheap for a speed sweep and a few seconds for a span sweep.
    """
    points = [dict(p) for p in points]
    for p in points:
        p["dt"] = stable_dt(load_case(case, {**(base or {}), **p}))
    return points


# --------------------------------------------------------------------------- running
def both_models(grid, *, base=None, case=CASE, outputs=SWEPT, progress=True, map=None):
    """Sweep ``grid`` for TBI and TTBIS, with a stable ``dt`` at every point.

    Parameters
    ----------
    grid : dict
        ``name -> list of values`` (all combinations).
    base : dict, optional
        Fixed overrides of every run.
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
        ``status``, ``warnings`` (see :func:`warning_counts`). Failed runs raise (a study
        is not complete without them).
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
    return table


def warning_counts(table, by="with_track"):
    """How many runs of a sweep warned of a tensile wheel-rail force, per ``by`` value."""
    lost = table["warnings"].fillna("").str.contains("tensile")
    out = pd.DataFrame(
        {"runs": table.groupby(by).size(), "tensile contact": lost.groupby(table[by]).sum()}
    )
    if by == "with_track":
        out.index = [MODELS[bool(v)] for v in out.index]
    return out


def speed_sweep(speeds=SPEEDS, **kwargs):
    """Peaks for each speed (m/s), both models (Fig. 14-16): 2 x len(speeds) passages."""
    return both_models({"speed": [float(v) for v in speeds]}, **kwargs)


def span_sweep(lengths=LENGTHS, speed=REFERENCE_SPEED, **kwargs):
    """Peaks for each span (m) at ``speed``, both models (Fig. 20-21).

    The bridge beams keep the reference beams' EI and mu, so their frequencies fall as
    ``1 / L^2`` (the paper does not say how the bridge changes with its span).
    """
    base = {**kwargs.pop("base", {}), "speed": float(speed)}
    return both_models({"bridge.length": [float(L) for L in lengths]}, base=base, **kwargs)


def simulate(case=CASE, overrides=None):
    """One passage with a stable ``dt``, cached (shared with the panels).

    Contact-loss warnings are not printed but kept in ``result.info["contact_loss"]``;
    :func:`contact_loss` tabulates where and when the contacts went tensile.
    """
    sc = load_case(case, overrides)
    dt = stable_dt(sc)
    if dt != sc.dt:
        sc = load_case(case, {**(overrides or {}), "dt": dt})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ContactLossWarning)
        result = cached_simulate(sc)
    lost = [str(w.message) for w in caught if issubclass(w.category, ContactLossWarning)]
    if lost:
        result.info["contact_loss"] = lost[0]
    return result


LATERAL = ["car0.sway", "car0.roll", "car0.yaw", "car0.sway.acc", "car0.roll.acc"]


def geometric_stiffness_effect(columns=LATERAL, case=CASE, base=None):
    """Peaks with and without the geometric stiffness of the preloads, both models.

    The paper's printed equations leave out the linearised moment of the static
    preloads; ours include it (``geometric_stiffness = True``). Returns a table indexed
    by model (TBI, TTBIS) with the peaks of ``columns`` with (``on``) and without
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


def runs(settings, case=CASE, base=None):
    """``{label: Result}`` for ``settings = {label: overrides}`` (see :func:`simulate`)."""
    return {label: simulate(case, {**(base or {}), **ov}) for label, ov in settings.items()}


def span_runs(lengths=(20.0, 40.0, 60.0, 80.0), speed=REFERENCE_SPEED):
    """Histories for a few spans, both models: ``{model: {"L = .. m": Result}}`` (Fig. 17-19)."""
    return {
        MODELS[wt]: runs(
            {f"L = {L:g} m": {"bridge.length": float(L)} for L in lengths},
            base={"speed": float(speed), "with_track": wt},
        )
        for wt in (False, True)
    }


def factor_label(name, factor):
    """``"0.1 x k_p"`` for ``track.kp`` and 0.1."""
    return f"{factor:g} x k_{name.split('.')[-1][1:]}"


def stiffness_runs(name, factors=FACTORS, speed=REFERENCE_SPEED, base=None):
    """Histories with parameter ``name`` at ``factors`` times its reference, with track."""
    ref = reference_value(name)
    return runs(
        {factor_label(name, f): {name: f * ref} for f in factors},
        base={**(base or {}), "speed": float(speed), "with_track": True},
    )


def time_steps(results):
    """The time step each run used and the RK4 stability limit of its system."""
    rows = {
        str(label): {"dt (s)": r.scenario.dt, "RK4 limit (s)": assemble(r.scenario).rk4_limit}
        for label, r in results.items()
    }
    return pd.DataFrame.from_dict(rows, orient="index")


def local_track_deflection(factors=FACTORS, name="track.kp", case=CASE):
    """Static deflection of a rail on its track under one static wheel load (no bridge).

    A back-of-the-envelope check, independent of the model: the rail as an infinite
    Euler-Bernoulli beam on a Winkler foundation whose modulus is the pad, ballast and
    subgrade springs in series, smeared over the sleeper spacing: ``y = P beta / (2 k)``,
    ``beta = (k / 4 EI)^(1/4)``. ``P`` is the model's static wheel load.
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


def wagon_runs(counts=range(1, 9), speed=REFERENCE_SPEED):
    """Histories of trains of ``counts`` cars (motor car plus ``n - 1`` wagons): ``{n: Result}``."""
    return {n: simulate(CASE, {"cars": int(n), "speed": float(speed)}) for n in counts}


def contact_loss(results):
    """The most tensile wheel-rail force of each run that had one, where and when.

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
        t = float(r.frame[name].idxmin())
        rows[str(label)] = {
            "contact": name,
            "min force (N)": float(low[name]),
            "static (N)": float(r.frame[name].iloc[0]),
            "t (s)": t,
            "x (m)": contacts[name] + r.scenario.speed * t,
            "L (m)": r.scenario.bridge.length,
        }
    columns = ["contact", "min force (N)", "static (N)", "t (s)", "x (m)", "L (m)"]
    return pd.DataFrame.from_dict(rows, orient="index", columns=columns)


# --------------------------------------------------------------------------- resonance
def critical_speeds(scenario=None, vmax=np.inf):
    """Critical speeds ``v = d f_j`` (Eq. 20, i = 1) up to ``vmax``, as plot marks ``{text: v}``."""
    modes = bridge_modes(scenario or load_case(CASE))
    modes = modes[modes["critical_speed_m_s"] <= vmax]
    return {
        f"{r.beam[0].upper()}{r.mode}: {r.critical_speed_m_s:.1f} m/s": r.critical_speed_m_s
        for r in modes.itertuples()
    }


def resonant_lengths(scenario=None, speed=REFERENCE_SPEED, lmax=np.inf, modes=(1, 2)):
    """Spans at which ``d f_j(L) = v`` (Eq. 20, i = 1) with EI and mu fixed: ``{text: L}``.

    ``f_j(L) = f_j(1 m) / L^2``, so ``L = sqrt(d f_j(1 m) / v)``.
    """
    sc = scenario or load_case(CASE)
    d = characteristic_length(sc)
    out = {}
    for side in ("right", "left"):
        beam = getattr(sc.bridge, side)
        for j in modes:
            L = float(np.sqrt(d * beam_frequency(beam.EI, beam.mu, 1.0, j) / speed))
            if L <= lmax:
                out[f"{side[0].upper()}{j}: {L:.1f} m"] = L
    return out


def band_edges(values, lo, hi):
    """Band limits halfway between successive values (e.g. critical speeds) within [lo, hi]."""
    v = sorted(x for x in values if lo < x < hi)
    return [lo] + [0.5 * (a + b) for a, b in zip(v[:-1], v[1:], strict=True)] + [hi]


def band_peaks(table, x, column, edges, by="with_track"):
    """The most prominent local maximum of ``peak.<column>`` in each band of ``x``.

    A local maximum's prominence is its height above the higher of the two lowest points
    between it and a higher curve value (:func:`scipy.signal.find_peaks`); a band's
    peak is its most prominent one, so a curve still rising at a band's edge does not
    count as a peak there.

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


def speed_bands(scenario=None, vmin=2.0, vmax=150.0):
    """Speed bands around the right beam's critical speeds ``v_cr,j`` up to ``vmax``."""
    modes = bridge_modes(scenario or load_case(CASE))
    right = modes[modes["beam"] == "right"]["critical_speed_m_s"]
    return band_edges(right, vmin, vmax)


def residual(result, column="bridge.right.mid"):
    """Largest ``|column|`` after the last axle has left the bridge (free vibration)."""
    f = result.frame[column]
    return float(f[f.index > plotting.crossing_time(result.scenario)].abs().max())


def wagon_table(results, column="bridge.right.mid"):
    """Peak during the run and residual amplitude after the train left, per number of cars."""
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
    return pd.DataFrame(rows).set_index("wagons")


def loading_frequencies(scenario=None):
    """The train as a periodic load: car spacing, loading frequency, bridge f1 and their ratio.

    With cars ``s`` apart at speed ``v`` the loads repeat every ``T = s / v`` (loading
    frequency ``f_v = v / s``). After the train has left, mode 1 rings with the sum of one
    contribution per car, each delayed by ``T``: ``N`` equal contributions cancel when
    ``N f_1 T`` is a whole number, i.e. for ``N = k f_v / f_1`` cars.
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


def per_car(result, motions=("bounce", "sway", "bounce.acc", "sway.acc", "pitch", "roll")):
    """``{car label: DataFrame}`` with columns ``car0.<motion>`` for every car of the train.

    Each car's columns are renamed to car 0's, so :func:`ttbis_core.plotting.histories`
    draws one curve per car.
    """
    out = {}
    for k in range(result.scenario.vehicle.cars):
        cols = {f"car{k}.{m}": f"car0.{m}" for m in motions}
        out[car_label(k)] = result.frame[list(cols)].rename(columns=cols)
    return out


def car_peaks(result, motion="bounce"):
    """Peak and time of the peak of ``car<k>.<motion>`` for every car of a train."""
    rows = {
        car_label(k): {
            "peak": float(result.peaks()[f"car{k}.{motion}"]),
            "time (s)": float(result.peak_times()[f"car{k}.{motion}"]),
        }
        for k in range(result.scenario.vehicle.cars)
    }
    return pd.DataFrame.from_dict(rows, orient="index")


def wagons_label(cars):
    """``N_w = 3`` for a train of 4 cars (the paper's number of wagons behind the motor car)."""
    return f"N_w = {cars - 1}"


def car_label(k):
    """``motor car`` for car 0, ``wagon k`` after it."""
    return "motor car" if k == 0 else f"wagon {k}"


# --------------------------------------------------------------------------- plotting
_XLABELS = {"speed": "speed v (m/s)", "bridge.length": "span L (m)"}


def _peak_label(column):
    return "peak " + plotting.label(column)


def _by_labels(by, values):
    if by == "with_track":
        return {v: MODELS[bool(v)] for v in values}
    return {v: f"{by} = {v}" for v in values}


def plot_sweep(
    table,
    x,
    columns,
    by="with_track",
    marks=None,
    ncols=2,
    xlabel=None,
    title=None,
    axes=None,
    highlight=None,
):
    """Peaks against a swept parameter, one panel per output, one curve per ``by`` value.

    Parameters
    ----------
    table : pandas.DataFrame
        A sweep table (``peak.<column>`` columns).
    x : str
        The swept parameter's column (``speed``, ``bridge.length``).
    columns : list of str
        Outputs (without the ``peak.`` prefix).
    by : str
        Column whose values get one curve each (default the structure model).
    marks : dict, optional
        ``{text: x}``: dotted vertical lines (critical speeds, resonant spans).
    highlight : dict, optional
        ``{by value: {column: (x, y)}}``: a marker per curve (the panel's setting).
    axes : array of Axes, optional
        Draw into these (one per column) instead of a new figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    columns = list(columns)
    if axes is None:
        nrows = int(np.ceil(len(columns) / ncols))
        fig, axs = plt.subplots(
            nrows, ncols, figsize=(5.2 * ncols, 2.6 * nrows + 0.6), sharex=True, squeeze=False
        )
        axs = axs.ravel()
        for ax in axs[len(columns) :]:
            ax.set_visible(False)
    else:
        axs = np.atleast_1d(axes).ravel()
        fig = axs[0].figure
    values = sorted(table[by].unique())
    names = _by_labels(by, values)
    for k, (ax, col) in enumerate(zip(axs, columns, strict=False)):
        for j, value in enumerate(values):
            g = table[table[by] == value].sort_values(x)
            line = ax.plot(g[x], g[f"peak.{col}"], _STYLES[j % 4], lw=1.3, label=names[value])
            if highlight and value in highlight:
                hx, hy = highlight[value][col]
                ax.plot([hx], [hy], "o", color=line[0].get_color(), ms=6, mfc="none", mew=1.5)
        for i, (text, xv) in enumerate(sorted((marks or {}).items(), key=lambda m: m[1])):
            # labels of neighbouring marks at alternating heights, on the first panel only
            label = text if k == 0 else None
            plotting.mark(ax, xv, label, height=0.98 - 0.3 * (i % 2), fontsize=6, lw=0.7)
        ax.set_ylabel(_peak_label(col), fontsize=8)
        ax.set_title(
            f"({chr(97 + k)}) {_peak_label(col).rsplit(' (', 1)[0]}", fontsize=9, loc="left"
        )
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    shown = list(axs[: len(columns)])
    for ax in shown[-(ncols if axes is None else 1) :]:
        ax.set_xlabel(xlabel or _XLABELS.get(x, x))
    if len(values) > 1:
        shown[0].legend(fontsize=8, loc="best")
    if title and axes is None:
        fig.suptitle(title, fontsize=10)
    if axes is None:
        fig.tight_layout()
    return fig


def sweep_panel(table, x, columns=PANEL, case=CASE, marks=None, after=1.0):
    """A :class:`~ttbis_core.widgets.Panel` plot function for a swept parameter ``x``.

    Left: the histories of both models at the panel's setting (up to ``after`` s past the
    passage). Right: the precomputed peak curves of ``table`` with a marker at the setting.
    """

    def plot(result, overrides):
        import matplotlib.pyplot as plt

        pair = plotting.track_pair(result, overrides, case)
        sc = result.scenario
        fig, axs = plt.subplots(
            len(columns), 2, figsize=(12.0, 2.3 * len(columns) + 0.8), squeeze=False
        )
        tmin, tmax = plotting.passage_window(sc, after)
        plotting.histories(
            pair,
            columns,
            tmin=tmin,
            tmax=tmax,
            axes=axs[:, 0],
            marks={"last axle leaves": plotting.crossing_time(sc)},
            panel_letters=False,
        )
        here = float(flatten(sc)[x])
        highlight = {
            wt: {c: (here, float(run.peaks()[c])) for c in columns}
            for wt, run in zip((False, True), pair.values(), strict=True)
        }
        plot_sweep(table, x, columns, marks=marks, axes=axs[:, 1], highlight=highlight)
        fig.suptitle(f"{x} = {here:g}: histories (left), peaks over the sweep (right)", fontsize=10)
        fig.tight_layout()
        return fig

    return plot


def versus_reference(columns, reference, label="reference", ncols=2, after=2.0):
    """A Panel plot function: the panel's run against the same setting with ``reference``.

    ``reference`` is a dict of overrides applied on top of the panel's (e.g. the
    reference pad and ballast stiffnesses).
    """

    def plot(result, overrides):
        ref = cached_simulate(load_case(CASE, {**overrides, **reference}))
        tmin, tmax = plotting.passage_window(result.scenario, after)
        return plotting.histories(
            {label: ref, "this setting": result},
            columns,
            tmin=tmin,
            tmax=tmax,
            ncols=ncols,
            styles={label: {"color": "0.4"}},
        )

    return plot


def train_panel(columns=("car0.bounce", "bridge.right.mid"), after=2.0):
    """A Panel plot function for a train: every car's body bounce, and the bridge midpoint."""

    def plot(result, overrides):
        sc = result.scenario
        cars = per_car(
            result, motions=[c.split(".", 1)[1] for c in columns if c.startswith("car0")]
        )
        tmin, tmax = plotting.passage_window(sc, after)
        import matplotlib.pyplot as plt

        fig, axs = plt.subplots(
            len(columns), 1, figsize=(9.0, 2.4 * len(columns) + 0.8), squeeze=False
        )
        for ax, col in zip(axs[:, 0], columns, strict=True):
            runs_ = cars if col.startswith("car0") else {f"{sc.vehicle.cars} cars": result}
            plotting.histories(
                runs_,
                [col],
                tmin=tmin,
                tmax=tmax,
                axes=[ax],
                marks={"last axle leaves": plotting.crossing_time(sc)},
                panel_letters=False,
            )
            ax.legend(fontsize=7, ncol=4, loc="best")
        fig.suptitle(f"motor car + {sc.vehicle.cars - 1} wagons at {sc.speed:.4g} m/s", fontsize=10)
        fig.tight_layout()
        return fig

    return plot


def factor_transforms(names, case=CASE):
    """Panel transforms for sliders that show a factor of the reference value."""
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
    """

    def __init__(self, name, case=CASE, base=None):
        self.name, self.case, self.base = name, case, dict(base or {})

    def __call__(self, value):
        ov = {**self.base, self.name: value}
        dt = min(stable_dt(load_case(self.case, {**ov, "with_track": wt})) for wt in (False, True))
        return {self.name: value, "dt": dt}


def panel_dt(corners, case=CASE):
    """One ``dt`` stable for every slider setting: the smallest over ``corners`` (overrides)."""
    return min(stable_dt(load_case(case, ov)) for ov in corners)


def snapshot(panel):
    """The panel's figure at its current setting, without a kernel-side widget (for saving)."""
    ov = panel.overrides()
    return panel.plot(cached_simulate(load_case(panel.case, ov)), ov)


def wagon_bars(table):
    """Bridge midpoint peak during the run and residual amplitude against the wagon count."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    w = table.index.to_numpy()
    ax.bar(w - 0.2, table["peak"], 0.4, label="peak during the passage")
    ax.bar(w + 0.2, table["residual"], 0.4, label="largest after the train has left")
    ax.set_xlabel("wagons behind the motor car")
    ax.set_ylabel("right bridge midpoint (m)")
    ax.set_xticks(w)
    ax.set_ylim(0.0, 1.25 * float(table[["peak", "residual"]].to_numpy().max()))
    ax.legend(fontsize=8, ncol=2, loc="upper center")
    fig.tight_layout()
    return fig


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


def speed_versus_paper(table, scenario=None):
    """Paper vs ours for the speed sweep (Fig. 14-16)."""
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


def span_versus_paper(histories, lengths=(20.0, 40.0, 60.0, 80.0)):
    """Paper vs ours for the four spans of Fig. 17 (``histories`` from :func:`span_runs`)."""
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


def stiffness_versus_paper(kp_runs, factors=FACTORS):
    """Paper vs ours for the pad-stiffness study (Fig. 22)."""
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


def wagons_versus_paper(train, table):
    """Paper vs ours for the motor car and four wagons (Fig. 24) and the bridge (Fig. 26).

    ``train`` is the five-car run; ``table`` from :func:`wagon_table`.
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
                f"max car-body bounce, {car_label(k)}",
                k,
            )
        )
    for k in range(n):
        rows.append(
            _row(
                "wagons.bounce.at",
                train.peak_times()[f"car{k}.bounce"],
                "",
                f"time of that max, {car_label(k)}",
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
