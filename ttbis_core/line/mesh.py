"""Sleeper positions, rail and girder nodes, and the numbering of the line's DOFs along x.

The mesh rule: the approach (``-approach_before < x < 0``), every span and the exit track are
each divided into ``n = max(1, round(length / spacing))`` equal sleeper bays, so that both
bridge ends and every intermediate support are sleeper positions; a region whose bay
``length / n`` differs from ``spacing`` by more than
:data:`~ttbis_core.line.spec.SPACING_TOLERANCE` (relative) is refused. Each bay holds
``elements_per_spacing`` equal rail elements; the girder of each span has a node at each of
the span's sleepers (one element per bay).

DOFs are numbered along x: every DOF of one x-station (both rails' deflection and rotation,
both sleepers, both ballast masses, both girders) together, so the matrices are banded. Held
points (the girder bearings, the ground under each sleeper off the bridge, the rail ends when
hinged) are not DOFs: they carry negative numbers ``-1, -2, ...`` (held point ``-d - 1``), so
that the assembly can collect the forces on them (the support reactions).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .spec import SPACING_TOLERANCE, LineSpec

SIDES = ("right", "left")
#: the rail ends whose deflection is held (``clamped`` holds the slope too)
HELD_ENDS = ("hinged", "clamped")

# the order of the DOFs within one x-station (side 0 right, 1 left)
_RAIL_W, _RAIL_T, _SLEEPER, _BALLAST, _GIRDER_W, _GIRDER_T_END, _GIRDER_T_START = (
    0,
    1,
    4,
    6,
    8,
    9,
    10,
)
_RAIL_STEP, _LAYER_STEP, _GIRDER_STEP = 2, 1, 3


@dataclass(frozen=True)
class Mesh:
    """The line's nodes and DOF numbers (negative: a held point).

    Attributes
    ----------
    x_nodes : ndarray
        Rail node x (m), increasing, the same on both sides.
    sleeper_x : ndarray
        Sleeper x (m); the rail node of sleeper ``i`` is ``i * elements_per_spacing``.
    sleeper_span : ndarray
        Span index (0-based) of each sleeper strictly inside a span, else -1.
    n : int
        Number of DOFs.
    fixed_names : tuple of str
        Name of each held point ``-d - 1``: ``rail.{side}.start`` / ``.end`` (hinged rail
        ends), ``bridge.{side}.support{k}`` (bearing k = 0 ... spans), ``ground.{side}.{i}``
        (the ground under sleeper i off the bridge).
    rail_dofs : dict
        ``side -> (n_nodes, 2)`` int: deflection and rotation DOF of each rail node.
    sleeper_dofs, ballast_dofs, support_dofs : dict
        ``side -> (n_sleepers,)`` int: each sleeper's, its ballast's and the subgrade
        support's DOF (a girder node on the bridge, a held ground point off it).
    girder_elements : dict
        ``side -> (n_elements, 4)`` int: ``(w1, theta1, w2, theta2)`` of each girder element.
    girder_x : dict
        ``side -> (n_elements,)``: left end x (m) of each girder element, all spans in order.
    girder_length : dict
        ``side -> (n_elements,)``: girder element lengths (m).
    girder_dofs : dict
        ``side -> list`` over spans of ``(dofs, x)``: deflection DOF (held at the ends) and x
        of each node of the span's girder.
    """

    x_nodes: np.ndarray
    sleeper_x: np.ndarray
    sleeper_span: np.ndarray
    n: int
    fixed_names: tuple
    rail_dofs: dict
    sleeper_dofs: dict
    ballast_dofs: dict
    support_dofs: dict
    girder_elements: dict
    girder_x: dict
    girder_length: dict
    girder_dofs: dict


class _Numbering:
    """Collects DOF requests ``(x, rank)``, then numbers them along x (held points apart)."""

    def __init__(self) -> None:
        self._x: list[np.ndarray] = []
        self._rank: list[np.ndarray] = []
        self._held: list[bool] = []
        self._names: list[list[str]] = []

    def add(self, x: np.ndarray, rank: int, names: list[str] | None = None) -> int:
        """Request one DOF per x (held points when ``names`` is given); returns a handle."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        self._x.append(x)
        self._rank.append(np.full(x.shape, rank))
        self._held.append(names is not None)
        self._names.append(names or [])
        return len(self._x) - 1

    def finish(self) -> tuple[list[np.ndarray], int, tuple]:
        """The numbers of every request, the number of DOFs and the held points' names."""
        numbers = [np.empty(x.shape, dtype=np.int64) for x in self._x]
        names: list[str] = []
        counts = {}
        for held in (False, True):
            group = [i for i, h in enumerate(self._held) if h == held]
            if not group:
                counts[held] = 0
                continue
            x = np.concatenate([self._x[i] for i in group])
            rank = np.concatenate([self._rank[i] for i in group])
            order = np.lexsort((rank, np.round(x, 9)))
            index = np.empty(x.size, dtype=np.int64)
            index[order] = np.arange(x.size)
            if held:
                index = -index - 1
                flat = [name for i in group for name in self._names[i]]
                names = [flat[j] for j in order]
            start = 0
            for i in group:
                numbers[i][:] = index[start : start + self._x[i].size]
                start += self._x[i].size
            counts[held] = x.size
        return numbers, counts[False], tuple(names)


def _bays(length: float, spacing: float, where: str) -> int:
    """The number of equal sleeper bays of a region (mesh rule), or a ParameterError."""
    if length == 0:
        return 0
    n = max(1, round(length / spacing))
    if abs(length / n - spacing) > SPACING_TOLERANCE * spacing:
        raise ParameterError(
            f"LineSpec: the {where} ({length:g} m) cannot be divided into whole sleeper bays "
            f"within {SPACING_TOLERANCE:.0%} of spacing = {spacing:g} m (closest: {n} bays of "
            f"{length / n:g} m); change the length or the spacing"
        )
    return n


def _regions(spec: LineSpec) -> list[tuple[float, float, int]]:
    """``(x_start, x_end, bays)`` of the approach, each span and the exit track."""
    regions = [(-spec.approach_before, 0.0, "approach")]
    regions += [
        (j * spec.span_length, (j + 1) * spec.span_length, f"span {j + 1}")
        for j in range(spec.spans)
    ]
    regions.append((spec.bridge_length, spec.bridge_length + spec.approach_after, "exit track"))
    found = [(a, b, _bays(b - a, spec.spacing, where)) for a, b, where in regions]
    found = [r for r in found if r[2] > 0]
    if not found:
        raise ParameterError(
            "LineSpec: the line has no length (spans = 0 and no approach); give spans >= 1 "
            "or approach_before + approach_after > 0"
        )
    return found


def _sleepers(spec: LineSpec) -> tuple[np.ndarray, np.ndarray]:
    """Sleeper x and the span of each sleeper strictly inside a span (else -1)."""
    pieces = [np.linspace(a, b, n + 1)[:-1] for a, b, n in _regions(spec)]
    x = np.append(np.concatenate(pieces), _regions(spec)[-1][1])
    span = np.full(x.size, -1)
    if spec.spans:
        inside = (x > 0) & (x < spec.bridge_length)
        span[inside] = np.minimum(x[inside] // spec.span_length, spec.spans - 1).astype(int)
        interior_support = np.isclose(x / spec.span_length, np.round(x / spec.span_length))
        span[interior_support] = -1
    return x, span


def _rail_nodes(sleeper_x: np.ndarray, per_bay: int) -> np.ndarray:
    """Rail node x: ``per_bay`` equal elements in every bay."""
    steps = np.arange(per_bay) / per_bay
    inner = sleeper_x[:-1, None] + np.diff(sleeper_x)[:, None] * steps
    return np.append(inner.ravel(), sleeper_x[-1])


def _span_nodes(spec: LineSpec, sleeper_x: np.ndarray, j: int) -> np.ndarray:
    """Indices of the sleepers of span j (both supports included)."""
    a, b = j * spec.span_length, (j + 1) * spec.span_length
    tol = 1e-9 * max(1.0, spec.span_length)
    return np.flatnonzero((sleeper_x >= a - tol) & (sleeper_x <= b + tol))


def build_mesh(spec: LineSpec) -> Mesh:
    """Nodes and DOF numbers of the line described by ``spec``.

    Parameters
    ----------
    spec : LineSpec
        The line.

    Returns
    -------
    Mesh
        Nodes, sleepers and DOF numbers (see :class:`Mesh`).

    Raises
    ------
    ParameterError
        When a region cannot be divided into sleeper bays close to ``spacing``.
    """
    sleeper_x, sleeper_span = _sleepers(spec)
    x_nodes = _rail_nodes(sleeper_x, spec.elements_per_spacing)
    numbering = _Numbering()
    handles: dict = {}
    for s, side in enumerate(SIDES):
        handles[side] = _request_side(spec, numbering, s, side, x_nodes, sleeper_x, sleeper_span)
    numbers, n, names = numbering.finish()
    return _collect(spec, handles, numbers, n, names, x_nodes, sleeper_x, sleeper_span)


def _request_side(spec, numbering, s, side, x_nodes, sleeper_x, sleeper_span) -> dict:
    """Request the DOFs and held points of one side; returns their handles."""
    h: dict = {}
    held = spec.rail_ends in HELD_ENDS
    clamped = spec.rail_ends == "clamped"
    h["rail_w"] = numbering.add(x_nodes[1:-1] if held else x_nodes, _RAIL_W + _RAIL_STEP * s)
    h["rail_t"] = numbering.add(x_nodes[1:-1] if clamped else x_nodes, _RAIL_T + _RAIL_STEP * s)
    if held:
        ends = [f"rail.{side}.start", f"rail.{side}.end"]
        h["rail_ends"] = numbering.add(x_nodes[[0, -1]], _RAIL_W + _RAIL_STEP * s, ends)
    if clamped:
        ends = [f"rail.{side}.start.rotation", f"rail.{side}.end.rotation"]
        h["rail_t_ends"] = numbering.add(x_nodes[[0, -1]], _RAIL_T + _RAIL_STEP * s, ends)
    h["sleeper"] = numbering.add(sleeper_x, _SLEEPER + _LAYER_STEP * s)
    h["ballast"] = numbering.add(sleeper_x, _BALLAST + _LAYER_STEP * s)
    ground = np.flatnonzero((sleeper_x < 0) | (sleeper_x > spec.bridge_length) | (spec.spans == 0))
    h["ground_index"] = ground
    h["ground"] = numbering.add(
        sleeper_x[ground], _BALLAST + _LAYER_STEP * s, [f"ground.{side}.{i}" for i in ground]
    )
    if spec.spans:
        girder_x = sleeper_x[sleeper_span >= 0]
        supports = np.arange(spec.spans + 1) * spec.span_length
        base = _GIRDER_W + _GIRDER_STEP * s
        h["girder_w"] = numbering.add(girder_x, base)
        h["bearing"] = numbering.add(
            supports, base, [f"bridge.{side}.support{k}" for k in range(spec.spans + 1)]
        )
        # rotation at every girder node; at an intermediate support one (continuous) or two
        h["girder_t"] = numbering.add(girder_x, base + 1)
        h["girder_t_end"] = numbering.add(supports[1:], base + 1)
        h["girder_t_start"] = (
            numbering.add(supports[:-1], base + 2)
            if not spec.continuous
            else numbering.add(supports[:1], base + 2)
        )
    return h


def _collect(spec, handles, numbers, n, names, x_nodes, sleeper_x, sleeper_span) -> Mesh:
    """Gather the numbers of every side into the :class:`Mesh`."""
    rail, sleeper, ballast, support = {}, {}, {}, {}
    g_elements, g_x, g_length, g_dofs = {}, {}, {}, {}
    for side in SIDES:
        h = handles[side]
        w, t = numbers[h["rail_w"]], numbers[h["rail_t"]]
        if spec.rail_ends in HELD_ENDS:
            w = np.concatenate([numbers[h["rail_ends"]][:1], w, numbers[h["rail_ends"]][1:]])
        if spec.rail_ends == "clamped":
            t = np.concatenate([numbers[h["rail_t_ends"]][:1], t, numbers[h["rail_t_ends"]][1:]])
        rail[side] = np.column_stack([w, t])
        sleeper[side] = numbers[h["sleeper"]]
        ballast[side] = numbers[h["ballast"]]
        under = np.empty(sleeper_x.size, dtype=np.int64)
        under[h["ground_index"]] = numbers[h["ground"]]
        g_elements[side], g_x[side], g_length[side], g_dofs[side] = [], [], [], []
        if spec.spans:
            _girder(
                spec,
                h,
                numbers,
                sleeper_x,
                sleeper_span,
                under,
                g_elements,
                g_x,
                g_length,
                g_dofs,
                side,
            )
        support[side] = under
        for store in (g_elements, g_x, g_length):
            store[side] = np.concatenate(store[side]) if store[side] else np.empty(0)
        if not len(g_elements[side]):
            g_elements[side] = np.empty((0, 4), dtype=np.int64)
    return Mesh(
        x_nodes=x_nodes,
        sleeper_x=sleeper_x,
        sleeper_span=sleeper_span,
        n=n,
        fixed_names=names,
        rail_dofs=rail,
        sleeper_dofs=sleeper,
        ballast_dofs=ballast,
        support_dofs=support,
        girder_elements=g_elements,
        girder_x=g_x,
        girder_length=g_length,
        girder_dofs=g_dofs,
    )


def _girder(
    spec, h, numbers, sleeper_x, sleeper_span, under, g_elements, g_x, g_length, g_dofs, side
) -> None:
    """The girder elements and nodes of every span of one side; the support under sleepers."""
    w_inner = numbers[h["girder_w"]]
    t_inner = numbers[h["girder_t"]]
    bearing = numbers[h["bearing"]]
    t_end = numbers[h["girder_t_end"]]
    t_start = numbers[h["girder_t_start"]]
    inner_index = np.flatnonzero(sleeper_span >= 0)
    position = np.full(sleeper_x.size, -1)
    position[inner_index] = np.arange(inner_index.size)
    for j in range(spec.spans):
        nodes = _span_nodes(spec, sleeper_x, j)
        inner = position[nodes[1:-1]]
        w = np.concatenate([[bearing[j]], w_inner[inner], [bearing[j + 1]]])
        first = t_start[j] if not spec.continuous or j == 0 else t_end[j - 1]
        t = np.concatenate([[first], t_inner[inner], [t_end[j]]])
        under[nodes] = w
        x = sleeper_x[nodes]
        g_elements[side].append(np.column_stack([w[:-1], t[:-1], w[1:], t[1:]]))
        g_x[side].append(x[:-1])
        g_length[side].append(np.diff(x))
        g_dofs[side].append((w, x))
