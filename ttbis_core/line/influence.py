"""Static influence lines of the line: a deflection under an axle load anywhere on the rails.

A probe of the line (``bridge.right.mid``, ``bridge.left.span3.mid``, ``rail.right.mid``...)
is a row ``p`` over the DOFs (:meth:`ttbis_core.line.Line.probe`). Its static value under an
axle load ``P`` at ``x``, half on each rail through the rail's shape functions ``N_s(x)``, is
``p . K^-1 (P/2) (N_right(x) + N_left(x))``. ``K`` is symmetric, so by Maxwell and Betti's
reciprocity this is ``(P/2) (N_right(x) + N_left(x)) . u_p`` with ``u_p = K^-1 p``: one
static solve gives the whole influence line, which is then read at any x from the rails'
shape functions (piecewise cubic between nodes: Euler-Bernoulli rails, exact at the nodes and
within elements; Timoshenko rails, their own shapes). Beyond the line's rails the influence
is taken as 0 (the line's truncation; the track beyond carries no girder).

The largest static deflection of a probe as a train of axle loads crosses the line
(:func:`static_peak`) is the maximum over the train's positions, found on a grid and refined
around its largest local maxima, as :func:`ttbis_core.moving_loads.static_peak` does for a
bare span. The first search reads the influence line from a table (every
1/:data:`TABLE_PER_SPACING` of the sleeper spacing, linear between), the refinements read it
exactly: a train of 50 axles over a line of 500 m costs some 0.01 s per probe instead of 0.2 s,
and the peak is the exact one wherever the table picks the right local maxima.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from ..errors import ParameterError

__all__ = ["influence_line", "static_peak"]

#: grid of the train's positions for the first search (m): a fraction of the sleeper spacing
GRID_PER_SPACING = 8
#: local maxima refined by the finer searches
REFINED = 5
#: points of the influence line's table per sleeper spacing (the first search's reads)
TABLE_PER_SPACING = 128


def _reciprocal(line, probe: str) -> np.ndarray:
    """``K^-1 p``: the line's deflection under a unit load on the probe's row."""
    dofs, weights = line.probe(probe)
    p = np.zeros(line.n)
    np.add.at(p, dofs, weights)
    return line.static(p)


def _read(line, u: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``(N_right(x) + N_left(x)) . u / 2``; 0 where x is beyond the rails."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    lo, hi = line.x_nodes[0], line.x_nodes[-1]
    inside = (x >= lo) & (x <= hi)
    out = np.zeros(x.shape)
    if inside.any():
        for side in ("right", "left"):
            dofs, N, _ = line.rail_shape(side, x[inside])
            out[inside] += 0.5 * np.sum(np.reshape(N, (-1, 4)) * u[np.reshape(dofs, (-1, 4))], 1)
    return out


def influence_line(line, probe: str, x) -> np.ndarray:
    """A probe's static deflection under a unit axle load at x, half on each rail (m/N).

    Parameters
    ----------
    line : ttbis_core.line.Line
        The built line.
    probe : str
        A probe name of :meth:`ttbis_core.line.Line.probe`.
    x : float or array_like
        Axle positions along the line (m from the bridge entrance).

    Returns
    -------
    numpy.ndarray
        The deflection per newton of axle load at each x (downwards positive, as the line's
        DOFs), 0 beyond the rails.
    """
    return _read(line, _reciprocal(line, probe), x)


def _train_response(read, front, positions, loads):
    """The probe's static deflection with the first axle at each ``front`` (m), the influence
    line read by ``read(x)``."""
    axles = front[:, None] - positions[None, :]
    return (read(axles.ravel()).reshape(axles.shape) * loads).sum(axis=1)


def _table(line, u):
    """``read(x)``: the influence line linear between exact values every
    1/:data:`TABLE_PER_SPACING` of the spacing, 0 beyond the rails."""
    lo, hi = line.x_nodes[0], line.x_nodes[-1]
    n = int(np.ceil((hi - lo) / line.spec.spacing * TABLE_PER_SPACING)) + 1
    xs = np.linspace(lo, hi, n)
    values = _read(line, u, xs)
    return partial(np.interp, xp=xs, fp=values, left=0.0, right=0.0)


def static_peak(line, probe: str, positions, loads) -> float:
    """The largest static ``|deflection|`` of a probe as a train of axle loads crosses (m).

    Parameters
    ----------
    line : ttbis_core.line.Line
        The built line.
    probe : str
        A probe name of :meth:`ttbis_core.line.Line.probe`.
    positions : array_like
        Axle positions along the train (m), the first axle at 0, increasing.
    loads : array_like
        Axle loads (N), each half on each rail.

    Returns
    -------
    float
        The maximum over the train's positions from its first axle at the start of the
        rails to its last at their end: on a grid of an eighth of the sleeper spacing (the
        table's reads), then around its five largest local maxima on a grid 100 times finer
        and around the best of them 10 000 times finer (exact reads).

    Raises
    ------
    ParameterError
        When positions and loads differ in length or are empty.
    """
    positions = np.asarray(positions, dtype=float)
    loads = np.asarray(loads, dtype=float)
    if positions.ndim != 1 or positions.shape != loads.shape or positions.size == 0:
        raise ParameterError(
            f"positions ({positions.shape}) and loads ({loads.shape}) must be two 1-D arrays "
            "of one value per axle"
        )
    u = _reciprocal(line, probe)
    step = line.spec.spacing / GRID_PER_SPACING
    lo, hi = line.x_nodes[0], line.x_nodes[-1] + positions[-1]
    front = np.arange(lo, hi + step, step)
    w = np.abs(_train_response(_table(line, u), front, positions, loads))
    inner = np.flatnonzero((w[1:-1] >= w[:-2]) & (w[1:-1] >= w[2:])) + 1
    best = front[inner[np.argsort(-w[inner])[:REFINED]]] if inner.size else front[[w.argmax()]]
    exact = partial(_read, line, u)
    for half in (step, step / 100):
        fine = (best[:, None] + np.linspace(-half, half, 201)).ravel()
        values = np.abs(_train_response(exact, fine, positions, loads))
        best = fine[[values.argmax()]]
    return float(values.max())
