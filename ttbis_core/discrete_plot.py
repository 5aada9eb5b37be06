"""Drawing the discrete track's studies (data from :mod:`ttbis_core.discrete_study`)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

    from .simulate import Result


def _label(result, name):
    """``label (unit)`` of a channel from its declaration."""
    channel = result.output(name)
    return f"{channel.label} ({channel.unit})"


def histories_plot(runs: Mapping[str, Result], channels: Iterable[str]) -> Figure:
    """Each channel against the first axle's position, one line per track model.

    Parameters
    ----------
    runs : mapping
        ``{model: Result}``; the discrete run's ``position`` column gives the x axis of both.
    channels : iterable of str
        Channels, one panel each (a model without a channel is left out of its panel).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    channels = list(channels)
    fig, axes = plt.subplots(len(channels), 1, figsize=(9.0, 2.2 * len(channels)), sharex=True)
    axes = [axes] if len(channels) == 1 else list(axes)
    x0 = None
    for result in runs.values():
        if "position" in result.frame:
            frame = result.frame
            x0 = frame["position"].iloc[0] - result.scenario.speed * frame.index[0]
    for ax, name in zip(axes, channels, strict=True):
        for model, result in runs.items():
            frame = result.frame
            if name not in frame:
                continue
            x = (
                frame["position"]
                if "position" in frame
                else x0 + result.scenario.speed * frame.index
            )
            ax.plot(x, frame[name], lw=0.9, label=model)
            ylabel = _label(result, name)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.legend(fontsize=8, loc="upper right")
    length = next(iter(runs.values())).scenario.bridge.length
    for ax in axes:
        ax.axvspan(0.0, length, color="0.92", zorder=0)
    axes[-1].set_xlabel("first axle past the bridge entrance (m); the bridge shaded")
    fig.tight_layout()
    return fig


def scheme_error_plot(errors: pd.DataFrame) -> Figure:
    """Each vehicle scheme's step error through the run.

    Parameters
    ----------
    errors : pandas.DataFrame
        Indexed by time (s), a column per scheme (% of the channel's peak), as
        :func:`ttbis_core.discrete_study.scheme_errors` returns.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9.0, 3.0))
    for scheme in errors:
        ax.plot(errors.index, errors[scheme], lw=0.8, label=scheme)
    ax.axhline(0.5, color="k", lw=0.8, ls="--", label="0.5 % (converged)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("step error (% of peak)")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    return fig


def sweep_plot(table: pd.DataFrame, channels: Iterable[str]) -> Figure:
    """Peaks against speed, paper's model and discrete track, one panel per channel.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`ttbis_core.discrete_study.speed_sweep`.
    channels : iterable of str
        Channels (second level of the table's columns).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    channels = list(channels)
    fig, axes = plt.subplots(1, len(channels), figsize=(3.2 * len(channels), 3.0))
    axes = [axes] if len(channels) == 1 else list(axes)
    v = table.index.to_numpy() * 3.6
    for ax, name in zip(axes, channels, strict=True):
        for model in table.columns.get_level_values(0).unique():
            if (model, name) in table:
                ax.plot(v, table[(model, name)], "o-", ms=3, label=model)
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("speed (km/h)")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def viaduct_plot(table: pd.DataFrame, resonances: pd.Series | None = None) -> Figure:
    """Peak girder acceleration at each span's mid-span against speed, resonances marked.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`ttbis_core.discrete_study.viaduct_sweep`.
    resonances : pandas.Series, optional
        Speeds (m/s) by order, drawn as vertical lines.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8.0, 3.4))
    v = table.index.to_numpy()
    for name in [c for c in table.columns if c.endswith(".acc")]:
        ax.plot(v, table[name], "o-", ms=3, label=name.split(".")[2])
    for i, speed in (resonances if resonances is not None else {}).items():
        ax.axvline(speed, color="0.5", ls="--", lw=0.8)
        ax.text(speed, ax.get_ylim()[1], f" i = {i}", fontsize=8, va="top")
    ax.set_xlabel("speed (m/s)")
    ax.set_ylabel("peak girder acceleration (m/s$^2$)")
    ax.legend(fontsize=8, title="mid-span of", title_fontsize=8)
    fig.tight_layout()
    return fig


def span_histories_plot(result: Result) -> Figure:
    """The girder's deflection at every span's mid-span against the first axle's position.

    Parameters
    ----------
    result : Result
        A passage over a viaduct on the discrete track.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8.0, 3.2))
    frame = result.frame
    for name in [
        c for c in frame.columns if c.startswith("bridge.right.span") and c.endswith(".mid")
    ]:
        ax.plot(frame["position"], 1e3 * frame[name], lw=0.9, label=name.split(".")[2])
    ax.set_xlabel("first axle past the bridge entrance (m)")
    ax.set_ylabel("girder deflection (mm)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def line_schematic(scenario: object) -> Figure:
    """The line of a scenario in elevation, drawn by its track part (``Part.draw``).

    Parameters
    ----------
    scenario : Scenario
        A scenario with a track (either model).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    from .registry import model_part

    fig, ax = plt.subplots(figsize=(9.0, 2.0))
    model_part(scenario).draw(ax, scenario)
    x0, x1 = ax.get_xlim()
    h = 0.03 * (x1 - x0)  # the parts draw in metres; a band around the rail's level
    ax.set_ylim(-2.0 * h, 1.5 * h)
    ax.set_xlabel("x (m), the bridge entrance at 0")
    ax.set_yticks([])
    ax.set_title(scenario.case or "line", fontsize=9)
    fig.tight_layout()
    return fig
