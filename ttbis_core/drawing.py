"""Drawing primitives of the model schematics: springs, dampers, boxes, supports, wheels.

Used by :mod:`ttbis_core.plotting` and by each part's ``draw`` hook
(:mod:`ttbis_core.parts`); they depend on matplotlib only. Coordinates are those of
the schematic's axes: ``x`` along the track, ``z`` up.
"""

from __future__ import annotations

import numpy as np


def spring(ax, x, z0, z1, width=0.25, turns=5, **kw):
    """A vertical zigzag spring from height ``z0`` to ``z1`` at ``x``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    x, z0, z1 : float
        Its position and its two ends.
    width : float
        Width of the zigzag.
    turns : int
        Number of zigzag turns.
    **kw
        Line keywords (``color``...).
    """
    n = 2 * turns
    zs = np.linspace(z0, z1, n + 3)
    xs = np.full_like(zs, x)
    xs[1:-1] = x + width * np.resize([1, -1], n + 1) / 2
    xs[1], xs[-2] = x, x
    ax.plot(xs, zs, lw=0.9, **kw)


def dashpot(ax, x, z0, z1, width=0.22, **kw):
    """A vertical dashpot from ``z0`` to ``z1`` at ``x``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    x, z0, z1 : float
        Its position and its two ends.
    width : float
        Width of the pot.
    **kw
        Line keywords.
    """
    zm = 0.5 * (z0 + z1)
    h = 0.25 * abs(z1 - z0)
    ax.plot([x, x], [z0, zm - h / 2], lw=0.9, **kw)
    ax.plot(
        [x - width / 2, x - width / 2, x + width / 2, x + width / 2],
        [zm + h / 2, zm - h / 2, zm - h / 2, zm + h / 2],
        lw=0.9,
        **kw,
    )
    ax.plot([x - width / 3, x + width / 3], [zm, zm], lw=1.6, **kw)
    ax.plot([x, x], [zm, z1], lw=0.9, **kw)


def kelvin(ax, x, z0, z1, gap=0.18, damper=True, width=0.25, turns=5, **kw):
    """A spring, and a dashpot beside it, between ``z0`` and ``z1`` (a Kelvin element).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    x, z0, z1 : float
        Its position and its two ends.
    gap : float
        Half the distance between the spring and the dashpot.
    damper : bool
        Draw the dashpot (else the spring alone, at ``x``).
    width : float
        Width of the spring.
    turns : int
        Number of zigzag turns.
    **kw
        Line keywords.
    """
    if damper:
        spring(ax, x - gap, z0, z1, width=width, turns=turns, **kw)
        dashpot(ax, x + gap, z0, z1, width=0.9 * width, **kw)
    else:
        spring(ax, x, z0, z1, width=width, turns=turns, **kw)


def support(ax, x, z, size=0.6, roller=False):
    """A triangular beam support with its tip at ``(x, z)``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    x, z : float
        Its tip.
    size : float
        Its height and base.
    roller : bool
        Draw a line under it (a roller support).
    """
    ax.fill([x, x - size / 2, x + size / 2], [z, z - size, z - size], color="0.35")
    if roller:
        ax.plot([x - size / 2, x + size / 2], [z - size * 1.25] * 2, color="0.35", lw=1)


def box(ax, x0, z0, w, h, **kw):
    """A rectangle from ``(x0, z0)``, ``w`` wide and ``h`` high.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    x0, z0 : float
        Its lower left corner.
    w, h : float
        Its width and height.
    **kw
        Patch keywords (``color``, ``ec``, ``hatch``...).
    """
    from matplotlib.patches import Rectangle

    ax.add_patch(Rectangle((x0, z0), w, h, **kw))


def wheel(ax, x, r, **kw):
    """A wheel of radius ``r`` standing on ``z = 0`` at ``x``, round on the axes' aspect.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw; ``ax._ttbis_aspect`` is the ratio of x to z units drawn.
    x : float
        Where it stands.
    r : float
        Its radius.
    **kw
        Patch keywords.
    """
    from matplotlib.patches import Ellipse

    ax.add_patch(Ellipse((x, r), 2 * r * ax._ttbis_aspect, 2 * r, fill=False, lw=1.1, **kw))
    ax.plot([x], [r], "k.", ms=3)


def arrow(ax, x0, z0, x1, z1, text=None, **kw):
    """An arrow from ``(x0, z0)`` to ``(x1, z1)``, with ``text`` at its head.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    x0, z0, x1, z1 : float
        Its tail and head.
    text : str, optional
        A label written after the head.
    **kw
        Arrow keywords.
    """
    ax.annotate("", (x1, z1), (x0, z0), arrowprops={"arrowstyle": "->", "lw": 1.0, **kw})
    if text:
        ax.text(x1, z1, " " + text, fontsize=8, va="center")
