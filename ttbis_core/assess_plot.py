"""The envelope figure of an assessment: peak deflection and acceleration against speed.

One line per train, the limits drawn (peak deck acceleration of EN 1990 A2.4.4.2.1(4), the
deflection L / 600 of EN 1990 A2.4.4.2.3, informative), the governing point marked.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt

from .errors import ParameterError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .assess import Assessment

_PANELS = (
    ("peak.bridge.mid", 1e3, "peak mid-span deflection (mm)", "vertical deflection"),
    ("peak.bridge.mid.acc", 1.0, "peak mid-span acceleration (m/s$^2$)", "peak deck acceleration"),
)


def _limit(assessment, prefix):
    """The limit of the first check whose name starts with ``prefix``, or None."""
    for check in assessment.checks:
        if check.name.startswith(prefix):
            return check.limit, check.clause
    return None


def _draw_limit(ax, assessment, check, label):
    """The panel's limit line (if the assessment has the check), its label and grid."""
    limit = _limit(assessment, check)
    if limit is not None:
        value, clause = limit
        # the checks give deflections in mm and accelerations in m/s^2, as the panels
        ax.axhline(value, color="k", ls="--", lw=1.2)
        ax.annotate(
            f"limit {value:.3g} ({clause})",
            (0.01, value),
            xycoords=("axes fraction", "data"),
            va="bottom",
            fontsize=8,
        )
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)


def envelope_plot(assessment: Assessment, width: float = 9.0) -> Figure:
    """Draw the envelopes of an assessment.

    Parameters
    ----------
    assessment : Assessment
        From :func:`ttbis_core.assess.assess`.
    width : float, optional
        Figure width (inches).

    Returns
    -------
    matplotlib.figure.Figure
        Two panels sharing the speed axis: deflection (mm) and acceleration (m/s^2).
    """
    env = assessment.envelope
    fig, axes = plt.subplots(2, 1, figsize=(width, 0.75 * width), sharex=True)
    for ax, (column, scale, label, check) in zip(axes, _PANELS, strict=True):
        for train, rows in env.groupby("train", sort=False):
            ax.plot(rows["speed_kmh"], scale * rows[column], lw=1.0, label=train)
        _draw_limit(ax, assessment, check, label)
        top = env[column].idxmax()
        ax.plot(env.at[top, "speed_kmh"], scale * env.at[top, column], "ko", ms=5)
    axes[-1].set_xlabel("speed (km/h)")
    axes[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    info = assessment.info
    axes[0].set_title(
        f"{info['case']}, {info['model']}: L = {info['span']:g} m, f1 = {info['f1']:.2f} Hz, "
        f"damping {100 * info['damping']:.2f} %"
    )
    return fig


def envelopes_plot(assessments: Mapping[str, Assessment], width: float = 9.0) -> Figure:
    """Draw several assessments' envelopes together (the same trains over other supports).

    Parameters
    ----------
    assessments : mapping of str to Assessment
        Label to assessment (:func:`ttbis_core.assess.assess`); the limits drawn are the
        first one's.
    width : float, optional
        Figure width (inches).

    Returns
    -------
    matplotlib.figure.Figure
        Two panels sharing the speed axis, one line per train and assessment.

    Raises
    ------
    ParameterError
        For no assessment.
    """
    if not assessments:
        raise ParameterError("envelopes_plot needs at least one assessment")
    fig, axes = plt.subplots(2, 1, figsize=(width, 0.75 * width), sharex=True)
    for name, assessment in assessments.items():
        for train, rows in assessment.envelope.groupby("train", sort=False):
            for ax, (column, scale, _, _) in zip(axes, _PANELS, strict=True):
                ax.plot(rows["speed_kmh"], scale * rows[column], lw=1.0, label=f"{train}, {name}")
    first = next(iter(assessments.values()))
    for ax, (_, _, label, check) in zip(axes, _PANELS, strict=True):
        _draw_limit(ax, first, check, label)
    axes[-1].set_xlabel("speed (km/h)")
    axes[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[0].set_title(f"{first.info['case']}, {first.info['model']}: L = {first.info['span']:g} m")
    return fig
