"""The sweep itself: plan the points, take what the store has, run the rest, tabulate.

:func:`sweep` ties the parts together: :mod:`.grid` gives the points, :mod:`.plan` their
scenarios and keys, :mod:`.store` the runs already done, :mod:`.executors` runs the others
(each one :func:`.task.run_one`) and :mod:`.table` assembles the result.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from ..cases import load_case
from ..errors import TTBISError
from .executors import execute
from .grid import check_names, grid_points
from .plan import plan
from .store import Store
from .table import assemble, warn_runs, warn_unmatched
from .task import failed

__all__ = ["sweep"]


def sweep(
    base_scenario: object,
    grid: Mapping | Iterable[Mapping],
    *,
    map: None | int | Callable = None,  # the name follows SciPy's ``workers`` convention
    outputs: str | Iterable[str] | None = None,
    progress: bool = True,
    store: str | os.PathLike | None = None,
    history_points: int = 0,
) -> pd.DataFrame:
    """Run one passage per grid point and tabulate the peaks.

    Parameters
    ----------
    base_scenario : Scenario or str
        The scenario every point starts from, or the name of a case (e.g. ``"paper"``).
    grid : dict or list of dict
        ``name -> list of values`` (all combinations, see :func:`grid_points`) or an explicit
        list of override dicts, with values already parsed (the command line reads its text
        with :func:`ttbis_core.sweep.parse_grid_spec`). Names are those of
        :func:`ttbis_core.with_overrides`.
    map : None, int or callable, optional
        Where the runs go, following SciPy's ``workers`` convention. None (default): local
        worker processes on all cores. An int n: n local processes (1 runs serially in this
        process). A map-like callable ``map(func, iterable)``: e.g. the built-in ``map``,
        ``multiprocessing.Pool(4).map`` or ``dask.distributed.Client.get_executor().map``.
        The table does not depend on this choice.
    outputs : str or list of str, optional
        Result columns to report, as names or :mod:`fnmatch` patterns (``"car0.*"``).
        Default: every column of the result. Patterns starting with ``index.``
        (``"index.*"``, ``"index.N_MV.*"``) add the running quality indices of
        :meth:`ttbis_core.Result.indices` as ``index.<name>.<position>`` columns; patterns
        starting with ``deck.`` (``"deck.*"``) add each deck acceleration low-passed at the
        EN 1990 A2 frequency limit (:mod:`ttbis_core.deck_acceleration`) as
        ``peak.deck.<channel>`` (such runs keep their history while they run).
    progress : bool, optional
        Show a progress bar (runs done, rate, time left). Default True.
    store : str or path-like, optional
        CSV file to which each finished run is appended; re-running with the same store
        resumes (see :mod:`ttbis_core.sweep`).
    history_points : int, optional
        When positive, keep a decimated history of about this many points per run in a
        ``history`` column. Default 0: peaks only, so memory stays flat.

    Returns
    -------
    pandas.DataFrame
        One row per grid point, in grid order: the parameter columns, ``peak.<column>`` and
        ``time.<column>`` for each output, ``index.<name>`` for each index asked for,
        ``status`` (``"ok"`` or ``"error: <message>"``),
        ``warnings`` (the run's warnings, ``""`` if none), ``hash`` (the scenario hash) and
        ``version`` (of the package), then ``history`` when asked for. A failed run has NaN
        peaks and its message in ``status``; an output a run does not have is NaN too.

    Raises
    ------
    ttbis_core.TTBISError
        For a bad base scenario, grid (including a parameter name the scenario does not have,
        with a "did you mean"), ``map``, ``outputs``, ``history_points`` or store.

    Notes
    -----
    Each run's scenario is built, hashed and sized in the calling process; a value that cannot
    be built (e.g. a negative speed), or a run that would not fit in this machine's memory or in
    the work budget (:func:`ttbis_core.limits.check`), is recorded as that point's error
    without running, and the other points run. Points giving the same scenario are run once.
    A run that raises is recorded with its message and the sweep goes on. With local processes
    (``map=None`` or an int), a run whose worker process dies is retried once on its own, then
    recorded as ``"error: worker died"``. The local processes are started with the ``spawn``
    method, so a script that calls this function needs the usual
    ``if __name__ == "__main__":`` guard. Warnings a run emits are not printed but kept in the
    ``warnings`` column, and one summary warning is issued; with a thread-based ``map`` that
    capture is not reliable (Python's warning filters are global).
    """
    base = _base(base_scenario)
    patterns = _patterns(outputs)
    history_points = _history_points(history_points)
    params = grid_points(grid)
    check_names(base, (name for point in params for name in point))
    points = plan(base, params, history_points > 0)
    results, book = {}, _Book(points, store, history_points)
    try:
        _fill_results(results, book, points, map, patterns, progress)
    finally:
        book.close()
    book.finish(results)
    table = assemble(
        [p.params for p in points],
        [p.key for p in points],
        [results[p.key] for p in points],
        book.version,
        history_points > 0,
    )
    warn_unmatched(patterns, list(results.values()))
    warn_runs(table)
    return table


def package_version() -> str:
    """The version of ``ttbis_core`` written in every row and required to reuse one.

    Returns
    -------
    str
    """
    from .. import __version__  # defined once the package (which imports this one) is loaded

    return __version__


def _base(base_scenario):
    """A Scenario from a Scenario or a case name."""
    if isinstance(base_scenario, str):
        return load_case(base_scenario)
    return base_scenario


def _patterns(outputs):
    """Output patterns as a tuple, or None for every column."""
    if outputs is None:
        return None
    if isinstance(outputs, str):
        outputs = [outputs]
    outputs = tuple(outputs)
    if not all(isinstance(pattern, str) for pattern in outputs):
        raise TTBISError(f"outputs must be column names or patterns, got {outputs!r}")
    return outputs


def _history_points(value):
    """Validate ``history_points``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise TTBISError(f"history_points must be a non-negative integer, got {value!r}")
    return int(value)


class _Book:
    """Book-keeping shared by the runs: the store (if any) and the outcome of each key."""

    def __init__(self, points, store, history_points):
        self.version = package_version()
        self.history_points = history_points
        self.store = None if store is None else Store(store, self.version)
        self.params = {}
        for point in points:
            self.params.setdefault(point.key, point.params)
        self._columns = {}

    def stored(self):
        """Outcomes already in the store."""
        if self.store is None:
            return {}
        return self.store.load(set(self.params), self.history_points)

    def record(self, results, key, outcome):
        """Keep one outcome (column tuples shared between runs) and persist it."""
        columns = self._columns.setdefault(outcome.columns, outcome.columns)
        outcome = outcome._replace(columns=columns)
        if self.store is not None:
            if outcome.history is not None:
                self.store.save_history(key, outcome.history)
            self.store.append(self.params[key], key, outcome)
        results[key] = outcome

    def close(self):
        """Close the store's file."""
        if self.store is not None:
            self.store.close()

    def finish(self, results):
        """Rewrite the store in grid order once every point has its outcome."""
        if self.store is not None and self.params:
            self.store.compact((self.params[key], key, results[key]) for key in self.params)


def _fill_results(results, book, points, map_spec, patterns, progress):
    """Take what the store has, record build errors, run the rest."""
    results.update(book.stored())
    for point in points:
        if point.error is not None and point.key not in results:
            book.record(results, point.key, failed(point.error))
    todo = _todo(points, results)
    keys = [key for _, key in todo]
    tasks = [(i, scenario, patterns, book.history_points) for i, (scenario, _) in enumerate(todo)]
    bar = tqdm(
        total=len(book.params),
        initial=len(book.params) - len(tasks),
        desc="sweep",
        unit="run",
        disable=not progress,
    )

    def on_done(index, outcome):
        book.record(results, keys[index], outcome)
        bar.update(1)

    try:
        execute(map_spec, tasks, on_done)
    finally:
        bar.close()


def _todo(points, results):
    """(scenario, key) of each distinct scenario still to run, in grid order."""
    todo = {}
    for point in points:
        if point.key not in results and point.key not in todo:
            todo[point.key] = point.scenario
    return [(scenario, key) for key, scenario in todo.items()]
