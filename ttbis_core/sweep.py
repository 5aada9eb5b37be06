"""Parameter sweeps: one passage per grid point, tabulated as peaks.

:func:`sweep` runs one simulation per point of a parameter grid and returns a tidy table with
one row per run. Runs can be spread over local processes, a :mod:`multiprocessing` pool, a
:mod:`concurrent.futures` executor or a Dask cluster; the table does not depend on which.

Store and resume
----------------
With ``store=`` a CSV path, every finished run is appended to that file as soon as it finishes,
flushed and synced to disk, so an interrupted sweep (Ctrl-C, a killed worker, a crash) loses
nothing that had finished. Running the same sweep again with the same store only runs what is
missing. A stored row is reused when its scenario hash and package version both match; rows of
failed runs are results too and are reused, not retried (delete them from the file to retry).
The outputs recorded in a store are the ones requested when the row was written, so keep
``outputs`` the same when resuming. An unreadable trailing line (a crash mid-write) is ignored
and dropped. When a sweep completes, the store is rewritten in grid order (rows of other sweeps
are kept after them). Only one sweep at a time may write to a given store.

With ``history_points > 0`` each run's decimated history is kept in a ``history`` column and,
with a store, saved as one CSV per run in the directory ``<store>.history``.
"""

from __future__ import annotations

import builtins
import contextlib
import csv
import decimal
import fnmatch
import hashlib
import io
import itertools
import multiprocessing
import os
import re
import signal
import sys
import warnings
from collections import deque
from collections.abc import Iterable, Mapping
from concurrent.futures import FIRST_COMPLETED, BrokenExecutor, Executor, ProcessPoolExecutor, wait
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

import ttbis_core as tt
from ttbis_core import limits

__all__ = ["add_parser", "grid_points", "parse_grid_spec", "parse_value", "run_cli", "sweep"]

_META = ("status", "warnings", "hash", "version")
_REQUIRED = ("status", "hash", "version")
_INT_TEXT = re.compile(r"[+-]?\d+")
_MAX_RANGE = 10_000_000
_DIED = "error: worker died"
# pandas 3 parses floats exactly by default (and deprecates the option that did it before)
_EXACT_FLOATS = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}


class _Outcome(NamedTuple):
    """What one run sends back: peaks and peak times of the selected columns, status."""

    columns: tuple
    peaks: np.ndarray
    times: np.ndarray
    status: str
    warnings: str = ""
    history: pd.DataFrame | None = None


class _Point(NamedTuple):
    """One grid point: its overrides, its key (scenario hash), its scenario or build error."""

    params: dict
    key: str
    scenario: object
    error: str | None


# ---------------------------------------------------------------------------------------------
# Value and grid parsing
# ---------------------------------------------------------------------------------------------


def parse_value(text):
    """Convert command-line text to a Python value.

    Parameters
    ----------
    text : str
        The text, e.g. ``"true"``, ``"3"``, ``"0.5"`` or ``"newmark"``.

    Returns
    -------
    bool or int or float or str
        ``True``/``False`` for true/false (any case), an int if the text looks like an integer,
        a float if it parses as one, else the stripped text itself.
    """
    stripped = text.strip()
    lowered = stripped.lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    if _INT_TEXT.fullmatch(stripped):
        return int(stripped)
    try:
        return float(stripped)
    except ValueError:
        return stripped


def parse_grid_spec(spec):
    """Expand a grid specification into a list of values.

    Parameters
    ----------
    spec : str
        Either ``start:stop:step`` (stop included when it lands on the grid, e.g. ``2:150:1``
        gives 149 values; ints when all three are integers, floats otherwise) or a comma list
        such as ``true,false`` or ``0.1,0.5,1`` (each item read with :func:`parse_value`).

    Returns
    -------
    list
        The values, in order.

    Raises
    ------
    ttbis_core.TTBISError
        If the specification is malformed or gives no value.
    """
    if ":" in spec:
        return _parse_range(spec)
    items = spec.split(",")
    if any(not item.strip() for item in items):
        raise tt.TTBISError(f"empty value in list {spec!r}")
    return [parse_value(item) for item in items]


def _parse_range(spec):
    """Expand ``start:stop:step`` exactly (decimal arithmetic, no float drift)."""
    parts = spec.split(":")
    if len(parts) != 3:
        raise tt.TTBISError(f"expected start:stop:step, got {spec!r}")
    start, stop, step = (_decimal(part, spec) for part in parts)
    if step == 0:
        raise tt.TTBISError(f"step is zero in {spec!r}")
    count = int((stop - start) / step) + 1
    if (stop - start) / step < 0:
        raise tt.TTBISError(f"range {spec!r} is empty")
    if count > _MAX_RANGE:
        raise tt.TTBISError(f"range {spec!r} has {count} values, more than {_MAX_RANGE}")
    cast = int if all(_INT_TEXT.fullmatch(part.strip()) for part in parts) else float
    return [cast(start + i * step) for i in range(count)]


def _decimal(text, spec):
    """Parse one bound of a range as a finite decimal."""
    try:
        value = decimal.Decimal(text.strip())
    except decimal.InvalidOperation:
        raise tt.TTBISError(f"{text!r} is not a number in {spec!r}") from None
    if not value.is_finite():
        raise tt.TTBISError(f"{text!r} is not a finite number in {spec!r}")
    return value


def grid_points(grid):
    """List the points of a parameter grid.

    Parameters
    ----------
    grid : dict or list of dict
        Either a mapping ``name -> list of values`` (all combinations, the first name varying
        slowest; a scalar counts as a one-value list) or an explicit list of override dicts.

    Returns
    -------
    list of dict
        One override dict per point, in order. NumPy scalars are turned into Python scalars.

    Raises
    ------
    ttbis_core.TTBISError
        If ``grid`` is neither form.
    """
    if isinstance(grid, Mapping):
        names = [_check_name(name) for name in grid]
        columns = [_as_values(grid[name]) for name in names]
        return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*columns)]
    if isinstance(grid, Iterable) and not isinstance(grid, str):
        return [_as_point(point) for point in grid]
    raise tt.TTBISError("grid must be a dict of name -> values or a list of override dicts")


def _check_name(name):
    """Accept a parameter name only if it is a non-empty string."""
    if not isinstance(name, str) or not name:
        raise tt.TTBISError(f"parameter names must be non-empty strings, got {name!r}")
    return name


def _as_values(values):
    """Turn one grid entry into a list of plain Python values."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        values = [values]
    return [_plain(value) for value in values]


def _as_point(point):
    """Validate one explicit override dict."""
    if not isinstance(point, Mapping):
        raise tt.TTBISError(f"grid points must be dicts of overrides, got {point!r}")
    return {_check_name(name): _plain(value) for name, value in point.items()}


def _plain(value):
    """Turn a NumPy scalar into the matching Python scalar."""
    return value.item() if isinstance(value, np.generic) else value


# ---------------------------------------------------------------------------------------------
# One run (executed in the workers)
# ---------------------------------------------------------------------------------------------


def _run_one(task):
    """Simulate one scenario and summarise it; module-level so that it pickles.

    Parameters
    ----------
    task : tuple
        ``(index, scenario, patterns, history_points)``.

    Returns
    -------
    tuple
        ``(index, _Outcome)``. Errors raised by the run are caught and put in the status,
        warnings it emits are collected in the outcome (not printed).
    """
    index, scenario, patterns, history_points = task
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        outcome = _attempt(scenario, patterns, history_points)
    return index, outcome._replace(warnings=_warning_text(caught))


def _attempt(scenario, patterns, history_points):
    """Simulate and summarise; a run that raises gives an error outcome."""
    try:
        result = tt.simulate(scenario, history=history_points > 0)
        return _summarise(result, patterns, history_points)
    except Exception as exc:  # a failed run is a result, the sweep goes on
        return _failure(exc)


def _warning_text(caught):
    """The distinct warnings of one run, on one line."""
    texts = (f"{w.category.__name__}: {' '.join(str(w.message).split())}" for w in caught)
    return "; ".join(dict.fromkeys(texts))


def _summarise(result, patterns, history_points):
    """Peaks, peak times and optional decimated history of the selected columns."""
    peaks = result.peaks()
    columns = tuple(name for name in peaks.index if _selected(name, patterns))
    times = result.peak_times().reindex(list(columns))
    history = _history(result, list(columns), history_points) if history_points > 0 else None
    return _Outcome(
        columns,
        peaks.reindex(list(columns)).to_numpy(dtype=float),
        times.to_numpy(dtype=float),
        "ok",
        history=history,
    )


def _selected(name, patterns):
    """Whether an output column matches one of the patterns (all columns when None)."""
    return patterns is None or any(fnmatch.fnmatchcase(name, pat) for pat in patterns)


def _history(result, columns, points):
    """A history of about ``points`` rows, from the core's decimation when it has one."""
    decimated = getattr(result, "decimated", None)
    if callable(decimated):
        return decimated(points)[columns]
    frame = result.frame
    rows = np.unique(np.linspace(0, len(frame) - 1, min(points, len(frame))).round().astype(int))
    return frame.iloc[rows][columns]


def _failure(exc):
    """The outcome of a run that raised."""
    return _Outcome((), np.empty(0), np.empty(0), _error_status(exc))


def _error_status(exc):
    """``"error: <message>"`` on one line."""
    if isinstance(exc, tt.TTBISError):
        text = str(exc) or type(exc).__name__
    else:
        text = f"{type(exc).__name__}: {exc}"
    return "error: " + " ".join(text.split())


def _died():
    """The outcome recorded for a run whose worker process died twice."""
    return _Outcome((), np.empty(0), np.empty(0), _DIED)


def _quiet_worker():
    """Worker initializer: leave Ctrl-C to the parent, which stops the sweep cleanly."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


# ---------------------------------------------------------------------------------------------
# Running many runs
# ---------------------------------------------------------------------------------------------


def _execute(map_spec, tasks, on_done):
    """Run all tasks with the requested kind of parallelism, calling on_done as they finish."""
    if not tasks:
        return
    if map_spec is None:
        map_spec = os.cpu_count() or 1
    if isinstance(map_spec, int) and not isinstance(map_spec, bool):
        _execute_local(map_spec, tasks, on_done)
    elif _executor_of(map_spec) is not None:
        _run_executor(_executor_of(map_spec), tasks, 2 * _map_width(map_spec), on_done)
    elif callable(map_spec):
        _run_mapped(map_spec, tasks, on_done, 2 * _map_width(map_spec))
    else:
        raise tt.TTBISError(f"map must be None, an int or a map-like callable, got {map_spec!r}")


def _execute_local(workers, tasks, on_done):
    """n local processes; one means serial, in this process."""
    if workers < 1:
        raise tt.TTBISError(f"the number of workers must be at least 1, got {workers}")
    workers = min(workers, len(tasks))
    if workers == 1:
        _run_mapped(builtins.map, tasks, on_done, len(tasks))
    else:
        _run_own_pool(_run_one, tasks, workers, on_done)


def _run_mapped(map_fn, tasks, on_done, chunk):
    """Generic map: feed it chunks and consume each result lazily as it comes."""
    for start in range(0, len(tasks), chunk):
        for index, outcome in map_fn(_run_one, tasks[start : start + chunk]):
            on_done(index, outcome)


def _executor_of(map_fn):
    """The executor whose ``map`` method this is, or None."""
    owner = getattr(map_fn, "__self__", None)
    if isinstance(owner, Executor) and getattr(map_fn, "__name__", "") == "map":
        return owner
    return None


def _map_width(map_fn):
    """Best guess of how many runs a map-like callable runs at once."""
    owner = getattr(map_fn, "__self__", None)
    for attr in ("_max_workers", "_processes"):
        width = getattr(owner, attr, None)
        if isinstance(width, int) and width > 0:
            return width
    client = getattr(owner, "_client", None)
    with contextlib.suppress(Exception):
        return max(1, sum(client.nthreads().values()))
    return os.cpu_count() or 1


def _run_executor(executor, tasks, window, on_done):
    """Someone else's executor: submit with a bounded window, collect as completed."""
    queue = deque(tasks)
    lost = _drive(executor, _run_one, queue, window, on_done)
    if lost or queue:
        raise RuntimeError(
            "the executor stopped working; finished runs are kept (re-run with the same store)"
        )


@contextlib.contextmanager
def _own_pool(workers):
    """A spawn-based process pool, torn down without waiting on an interrupt."""
    pool = ProcessPoolExecutor(
        workers, mp_context=multiprocessing.get_context("spawn"), initializer=_quiet_worker
    )
    try:
        yield pool
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()


def _run_own_pool(fn, tasks, workers, on_done):
    """Local processes; runs lost with a dead worker are retried once, each on its own."""
    queue = deque(tasks)
    suspects = []
    while queue:
        before = len(queue)
        with _own_pool(workers) as pool:
            lost = _drive(pool, fn, queue, 2 * workers, on_done)
        if not lost and len(queue) == before:  # a pool that broke before taking any run
            lost = [queue.popleft()]
        suspects += lost
    _run_isolated(fn, suspects, on_done)


def _run_isolated(fn, tasks, on_done):
    """Retry runs one at a time; a run whose worker dies again is recorded as such."""
    queue = deque(tasks)
    while queue:
        before = len(queue)
        with _own_pool(1) as pool:
            lost = _drive(pool, fn, queue, 1, on_done)
        if not lost and len(queue) == before:
            lost = [queue.popleft()]
        for task in lost:
            on_done(task[0], _died())


def _drive(executor, fn, queue, window, on_done):
    """Run queued tasks, at most ``window`` in flight, handing results to on_done.

    Returns
    -------
    list
        Tasks lost because the executor broke (a worker process died). Tasks not yet submitted
        stay in ``queue``.
    """
    running = {}
    try:
        while queue or running:
            if not _fill(executor, fn, queue, running, window) and not running:
                return []
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            lost = _harvest(done, running, on_done)
            if lost:
                return lost + list(running.values())
        return []
    except BaseException:
        for future in running:
            future.cancel()
        raise


def _fill(executor, fn, queue, running, window):
    """Submit queued tasks up to the window; False if the executor is broken."""
    while queue and len(running) < window:
        try:
            future = executor.submit(fn, queue[0])
        except BrokenExecutor:
            return False
        running[future] = queue.popleft()
    return True


def _harvest(done, running, on_done):
    """Hand finished results to on_done; return the tasks lost to a broken executor."""
    lost = []
    for future in done:
        task = running.pop(future)
        exc = future.exception()
        if exc is None:
            on_done(*future.result())
        elif isinstance(exc, BrokenExecutor):
            lost.append(task)
        elif type(exc).__name__ == "KilledWorker":  # Dask gave up after its own retries
            on_done(task[0], _died())
        else:
            raise exc
    return lost


# ---------------------------------------------------------------------------------------------
# The store
# ---------------------------------------------------------------------------------------------


def _natural_key(name):
    """Sort key that puts car2 before car10."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name)]


def _outputs_of(header):
    """The output columns named by a header's ``peak.*`` columns."""
    return [name[5:] for name in header if name.startswith("peak.")]


def _header(params, outputs):
    """Canonical column order: parameters, peaks, times, status, hash, version."""
    outputs = sorted(outputs, key=_natural_key)
    return [
        *params,
        *(f"peak.{name}" for name in outputs),
        *(f"time.{name}" for name in outputs),
        *_META,
    ]


def _param_names(header):
    """The parameter columns of a header."""
    return [n for n in header if n not in _META and not n.startswith(("peak.", "time."))]


def _complete_lines(path):
    """Yield the complete lines of a file as bytes; a trailing partial line is left out."""
    with open(path, "rb") as handle:
        for raw in handle:
            if not raw.endswith(b"\n"):
                return
            yield raw


def _fields(raw):
    """Split one CSV line into its fields."""
    return next(csv.reader([raw.decode("utf-8")]), [])


def _line(values):
    """One CSV line from a list of values."""
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(values)
    return buffer.getvalue()


def _fsync_dir(path):
    """Make a rename durable (where the platform allows syncing a directory)."""
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


class _Store:
    """Append-only CSV of finished runs keyed by scenario hash and package version."""

    def __init__(self, path, version):
        self.path = Path(path)
        self.version = version
        self.header = []
        self.good_size = 0
        self._handle = None

    def load(self, keys, history_points):
        """Outcomes already stored for the given keys (matching hash and version)."""
        found = {}
        for fields in self._rows():
            row = dict(zip(self.header, fields, strict=True))
            if row["hash"] in keys and row["version"] == self.version:
                outcome = self._outcome(row, history_points)
                if outcome is not None:
                    found[row["hash"]] = outcome
        return found

    def _rows(self):
        """Parse the file: read the header, yield the fields of each well-formed row."""
        self.header, self.good_size = [], 0
        if not self.path.exists():
            return
        for raw in _complete_lines(self.path):
            self.good_size += len(raw)
            fields = _fields(raw)
            if not self.header:
                self.header = self._checked(fields)
            elif len(fields) == len(self.header):
                yield fields

    def _checked(self, header):
        """Refuse to append to a CSV that is not a sweep store."""
        if not set(_REQUIRED) <= set(header):
            raise tt.TTBISError(f"{self.path} is not a sweep store (no status/hash/version)")
        return header

    def _outcome(self, row, history_points):
        """Rebuild an outcome from a stored row; None if unusable."""
        columns = tuple(n for n in _outputs_of(self.header) if row[f"peak.{n}"] != "")
        history = None
        if history_points > 0 and row["status"] == "ok":
            history = self.load_history(row["hash"])
            if history is None:
                return None
        try:
            peaks = np.array([float(row[f"peak.{n}"]) for n in columns])
            times = np.array([float(row.get(f"time.{n}") or "nan") for n in columns])
        except ValueError:
            return None
        return _Outcome(
            columns, peaks, times, row["status"], row.get("warnings", ""), history=history
        )

    def append(self, params, key, outcome):
        """Append one finished run, synced to disk before returning."""
        header = self._merged_header(params, outcome.columns)
        if header != self.header:
            self._rewrite(header)
        handle = self._open()
        handle.write(self._format(self.header, params, key, outcome))
        handle.flush()
        os.fsync(handle.fileno())

    def _merged_header(self, params, columns, header=None):
        """The header (by default the file's) extended by new parameter or output columns."""
        header = self.header if header is None else header
        names = _param_names(header)
        names += [name for name in params if name not in names]
        return _header(names, set(_outputs_of(header)) | set(columns))

    def _format(self, header, params, key, outcome):
        """The CSV line of one run under a header."""
        values = dict(params)
        values.update(
            zip((f"peak.{n}" for n in outcome.columns), outcome.peaks.tolist(), strict=True)
        )
        values.update(
            zip((f"time.{n}" for n in outcome.columns), outcome.times.tolist(), strict=True)
        )
        values.update(
            status=outcome.status, warnings=outcome.warnings, hash=key, version=self.version
        )
        return _line(["" if values.get(n) is None else values[n] for n in header])

    def _open(self):
        """Open for appending, first dropping a partial trailing line left by a crash."""
        if self._handle is None:
            if self.path.exists() and self.path.stat().st_size != self.good_size:
                os.truncate(self.path, self.good_size)
            self._handle = open(self.path, "a", encoding="utf-8", newline="")
        return self._handle

    def _rewrite(self, header, first_lines=(), skip=frozenset()):
        """Atomically rewrite the file under a new header.

        ``first_lines`` come first; the rows already in the file follow, except those whose
        (hash, version) is in ``skip``.
        """
        self.close()
        old = self.header
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", encoding="utf-8", newline="") as out:
            out.write(_line(header))
            out.writelines(first_lines)
            for row in self._old_rows(old, skip):
                out.write(_line([row.get(name, "") for name in header]))
            out.flush()
            os.fsync(out.fileno())
        os.replace(tmp, self.path)
        _fsync_dir(self.path.parent)
        self.header = header
        self.good_size = self.path.stat().st_size

    def _old_rows(self, old, skip):
        """Rows of the file (as dicts) under its header ``old``, except keys in ``skip``."""
        if not old:
            return
        for raw in itertools.islice(_complete_lines(self.path), 1, None):
            fields = _fields(raw)
            if len(fields) == len(old):
                row = dict(zip(old, fields, strict=True))
                if (row["hash"], row["version"]) not in skip:
                    yield row

    def compact(self, rows):
        """Rewrite in grid order: ``rows`` (params, key, outcome) first, then other sweeps'."""
        self.close()
        for _ in self._rows():  # re-read the header and the size of the complete part
            pass
        header = self.header
        for params, _, outcome in rows:
            header = self._merged_header(params, outcome.columns, header)
        lines = [self._format(header, params, key, outcome) for params, key, outcome in rows]
        self._rewrite(header, lines, frozenset((key, self.version) for _, key, _ in rows))

    def history_path(self, key):
        """Where the decimated history of one run is kept."""
        safe = re.sub(r"[^A-Za-z0-9._+-]", "_", f"{key}-{self.version}")
        return self.path.with_name(self.path.name + ".history") / f"{safe}.csv"

    def save_history(self, key, history):
        """Write one run's history atomically."""
        target = self.history_path(key)
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_name(target.name + ".tmp")
        history.to_csv(tmp)
        os.replace(tmp, target)

    def load_history(self, key):
        """One run's stored history, or None."""
        target = self.history_path(key)
        if not target.exists():
            return None
        return pd.read_csv(target, index_col=0, **_EXACT_FLOATS)

    def close(self):
        """Close the append handle."""
        if self._handle is not None:
            self._handle.close()
            self._handle = None


# ---------------------------------------------------------------------------------------------
# The sweep
# ---------------------------------------------------------------------------------------------


def sweep(
    base_scenario,
    grid,
    *,
    map=None,  # the name follows SciPy's ``workers`` convention
    outputs=None,
    progress=True,
    store=None,
    history_points=0,
):
    """Run one passage per grid point and tabulate the peaks.

    Parameters
    ----------
    base_scenario : Scenario or str
        The scenario every point starts from, or the name of a case (e.g. ``"paper"``).
    grid : dict or list of dict
        ``name -> list of values`` (all combinations, see :func:`grid_points`) or an explicit
        list of override dicts. Names are those of :func:`ttbis_core.with_overrides`.
    map : None, int or callable, optional
        Where the runs go, following SciPy's ``workers`` convention. None (default): local
        worker processes on all cores. An int n: n local processes (1 runs serially in this
        process). A map-like callable ``map(func, iterable)``: e.g. the built-in ``map``,
        ``multiprocessing.Pool(4).map`` or ``dask.distributed.Client.get_executor().map``.
        The table does not depend on this choice.
    outputs : str or list of str, optional
        Result columns to report, as names or :mod:`fnmatch` patterns (``"car0.*"``).
        Default: every column of the result.
    progress : bool, optional
        Show a progress bar (runs done, rate, time left). Default True.
    store : str or path-like, optional
        CSV file to which each finished run is appended; re-running with the same store
        resumes (see the module documentation).
    history_points : int, optional
        When positive, keep a decimated history of about this many points per run in a
        ``history`` column. Default 0: peaks only, so memory stays flat.

    Returns
    -------
    pandas.DataFrame
        One row per grid point, in grid order: the parameter columns, ``peak.<column>`` and
        ``time.<column>`` for each output, ``status`` (``"ok"`` or ``"error: <message>"``),
        ``warnings`` (the run's warnings, ``""`` if none), ``hash`` (the scenario hash) and
        ``version`` (of the package), then ``history`` when asked for. A failed run has NaN
        peaks and its message in ``status``; an output a run does not have is NaN too.

    Raises
    ------
    ttbis_core.TTBISError
        For a bad base scenario, grid (including a parameter name the scenario does not have),
        ``map``, ``outputs``, ``history_points`` or store.

    Notes
    -----
    Each run's scenario is built, hashed and sized in the calling process; a value that cannot
    be built (e.g. a negative speed), or a run that would not fit in this machine's memory or in
    the work budget (:func:`ttbis_core.limits.check`), is recorded as that point's error
    without running, and the other points run. Points
    giving the same scenario are run once. A run that raises is recorded with its message and
    the sweep goes on. With local processes (``map=None`` or an int), a run whose worker
    process dies is retried once on its own, then recorded as ``"error: worker died"``. The
    local processes are started with the ``spawn`` method, so a script that calls this
    function needs the usual ``if __name__ == "__main__":`` guard. Warnings a run emits are
    not printed but kept in the ``warnings`` column, and one summary warning is issued; with a
    thread-based ``map`` that capture is not reliable (Python's warning filters are global).
    """
    base = _base(base_scenario)
    patterns = _patterns(outputs)
    history_points = _history_points(history_points)
    points = _plan(base, _known_names(base, grid_points(grid)), history_points > 0)
    results, book = {}, _Book(points, store, history_points)
    try:
        _fill_results(results, book, points, map, patterns, progress)
    finally:
        book.close()
    book.finish(points, results)
    table = _table(points, results, history_points)
    _warn_unmatched(patterns, results)
    _warn_runs(table)
    return table


def _base(base_scenario):
    """A Scenario from a Scenario or a case name."""
    if isinstance(base_scenario, str):
        return tt.load_case(base_scenario)
    return base_scenario


def _patterns(outputs):
    """Output patterns as a tuple, or None for every column."""
    if outputs is None:
        return None
    if isinstance(outputs, str):
        outputs = [outputs]
    outputs = tuple(outputs)
    if not all(isinstance(pattern, str) for pattern in outputs):
        raise tt.TTBISError(f"outputs must be column names or patterns, got {outputs!r}")
    return outputs


def _history_points(value):
    """Validate ``history_points``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise tt.TTBISError(f"history_points must be a non-negative integer, got {value!r}")
    return int(value)


def _known_names(base, points):
    """Refuse override names the scenario does not have (a typo would fail every run)."""
    valid = set(tt.override_names(base))
    unknown = list(dict.fromkeys(n for point in points for n in point if n not in valid))
    if unknown:
        raise tt.TTBISError(
            f"unknown parameter {', '.join(map(repr, unknown))}; "
            f"valid names: {', '.join(sorted(valid))}"
        )
    return points


def _plan(base, points, history):
    """Build and size the scenario of every point (in this process: cheap, gives the hashes)."""
    base_hash = tt.scenario_hash(base)
    limits.budget()  # a malformed budget is the sweep's error, not every point's
    return [_sized(_plan_point(base, base_hash, params), history) for params in points]


def _plan_point(base, base_hash, params):
    """One point's scenario and key, or the error raised while building it."""
    try:
        scenario = tt.with_overrides(base, params) if params else base
        return _Point(params, tt.scenario_hash(scenario), scenario, None)
    except Exception as exc:  # a bad value for one point is that point's result
        text = repr(sorted(params.items(), key=lambda item: item[0]))
        key = "invalid-" + hashlib.sha256((base_hash + text).encode()).hexdigest()[:16]
        return _Point(params, key, None, _error_status(exc))


def _sized(point, history):
    """The point, or its refusal when its run cannot fit (:func:`ttbis_core.limits.check`).

    The check runs before any run starts, against this process's machine; a
    refused point is that point's result, like a run that fails.
    """
    if point.error is not None:
        return point
    try:
        limits.check(point.scenario, history)
    except tt.TTBISError as exc:
        return point._replace(error=_error_status(exc))
    return point


class _Book:
    """Book-keeping shared by the runs: the store (if any) and the outcome of each key."""

    def __init__(self, points, store, history_points):
        self.version = tt.__version__
        self.history_points = history_points
        self.store = None if store is None else _Store(store, self.version)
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

    def finish(self, points, results):
        """Rewrite the store in grid order once every point has its outcome."""
        if self.store is not None and points:
            rows = [(self.params[key], key, results[key]) for key in self.params]
            self.store.compact(rows)


def _fill_results(results, book, points, map_spec, patterns, progress):
    """Take what the store has, record build errors, run the rest."""
    results.update(book.stored())
    for point in points:
        if point.error is not None and point.key not in results:
            book.record(results, point.key, _Outcome((), np.empty(0), np.empty(0), point.error))
    tasks = _tasks(points, results)
    keys = [task[1] for task in tasks]
    tasks = [(i, task[0], patterns, book.history_points) for i, task in enumerate(tasks)]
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
        _execute(map_spec, tasks, on_done)
    finally:
        bar.close()


def _tasks(points, results):
    """(scenario, key) of each distinct scenario still to run, in grid order."""
    todo = {}
    for point in points:
        if point.key not in results and point.key not in todo:
            todo[point.key] = point.scenario
    return [(scenario, key) for key, scenario in todo.items()]


def _table(points, results, history_points):
    """Assemble the tidy table, one row per point, in grid order."""
    outcomes = [results[point.key] for point in points]
    names = sorted({n for o in outcomes for n in o.columns}, key=_natural_key)
    peaks, times = _value_blocks(outcomes, names)
    parts = [
        pd.DataFrame([point.params for point in points], index=range(len(points))),
        pd.DataFrame(peaks, columns=[f"peak.{n}" for n in names]),
        pd.DataFrame(times, columns=[f"time.{n}" for n in names]),
        pd.DataFrame(
            {
                "status": [o.status for o in outcomes],
                "warnings": [o.warnings for o in outcomes],
                "hash": [point.key for point in points],
                "version": tt.__version__,
            },
            index=range(len(points)),
        ),
    ]
    if history_points > 0:
        parts.append(pd.DataFrame({"history": [o.history for o in outcomes]}))
    return pd.concat(parts, axis=1)


def _value_blocks(outcomes, names):
    """Peaks and times as two (runs x columns) float arrays, NaN where a run has no value."""
    position = {name: j for j, name in enumerate(names)}
    peaks = np.full((len(outcomes), len(names)), np.nan)
    times = np.full((len(outcomes), len(names)), np.nan)
    cache = {}
    for i, outcome in enumerate(outcomes):
        if outcome.columns:
            where = cache.get(outcome.columns)
            if where is None:
                where = cache[outcome.columns] = [position[n] for n in outcome.columns]
            peaks[i, where] = outcome.peaks
            times[i, where] = outcome.times
    return peaks, times


def _warn_runs(table):
    """One warning for all the runs that emitted warnings."""
    count = int((table["warnings"] != "").sum())
    if count:
        warnings.warn(
            f"{count} of {len(table)} runs gave warnings (see the warnings column)",
            stacklevel=3,
        )


def _warn_unmatched(patterns, results):
    """Warn about output patterns that matched no column of any successful run."""
    if patterns is None or not any(o.status == "ok" for o in results.values()):
        return
    seen = {name for outcome in results.values() for name in outcome.columns}
    for pattern in patterns:
        if not any(fnmatch.fnmatchcase(name, pattern) for name in seen):
            warnings.warn(f"output {pattern!r} matched no result column", stacklevel=3)


# ---------------------------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------------------------

_CLI_NAME = "ttbis sweep"


def add_parser(subparsers):
    """Add the ``sweep`` subcommand to an argparse subparsers object.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers()``.

    Returns
    -------
    argparse.ArgumentParser
        The new subparser; its default ``func`` is :func:`run_cli`.
    """
    parser = subparsers.add_parser(
        "sweep",
        help="run one passage per grid point and tabulate the peaks",
        description="Run one passage per grid point and write the peaks as a CSV table. "
        "With --out the table is also a store: re-running the same command resumes.",
    )
    parser.add_argument("--case", default="paper", help="case name or TOML file (default paper)")
    parser.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="NAME=SPEC",
        help="swept parameter; SPEC is start:stop:step (stop included) or a comma list "
        "(e.g. speed=2:150:1, with_track=true,false); repeat for a product grid",
    )
    parser.add_argument(
        "--set",
        dest="fixed",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="fixed override applied to every run (repeatable)",
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", help="local processes (default all)")
    where.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="Dask scheduler address, or 'local' for a local cluster on this machine",
    )
    parser.add_argument("--out", metavar="PATH", help="CSV table and store (default: stdout)")
    parser.add_argument(
        "--outputs",
        action="append",
        metavar="PATTERN",
        help="output column or glob pattern, e.g. 'car0.*' (repeatable; default all)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=run_cli)
    return parser


def run_cli(args):
    """Run the ``sweep`` subcommand.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed by the parser from :func:`add_parser`.

    Returns
    -------
    int
        Exit code: 0 when at least one run succeeded, 1 when every run failed, 2 for a usage
        error (printed as one line on stderr), 130 when interrupted.
    """
    try:
        return _cli(args)
    except BrokenPipeError:  # e.g. piped into head: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (tt.TTBISError, OSError) as exc:
        _say(f"error: {exc}")
        return 2
    except KeyboardInterrupt:
        _say("interrupted; finished runs are kept in the store" if args.out else "interrupted")
        return 130


def _say(text):
    """One line on stderr."""
    print(f"{_CLI_NAME}: {' '.join(str(text).split())}", file=sys.stderr)


def _cli(args):
    """The work of :func:`run_cli`, letting user errors propagate."""
    grid = _assignments(args.grid, parse_grid_spec, "--grid")
    fixed = _assignments(args.fixed, parse_value, "--set")
    both = sorted(set(grid) & set(fixed))
    if both:
        raise tt.TTBISError(f"{', '.join(both)} given both in --set and --grid")
    base = tt.load_case(args.case, fixed)
    with _cli_map(args) as map_spec, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        table = sweep(
            base,
            grid,
            map=map_spec,
            outputs=args.outputs,
            progress=not args.no_progress,
            store=args.out,
        )
    for warning in caught:
        _say(f"warning: {warning.message}")
    if args.out is None:
        table.to_csv(sys.stdout, index=False)
    return _report(table)


def _assignments(items, parse, option):
    """``NAME=TEXT`` items as a dict name -> parse(TEXT)."""
    result = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise tt.TTBISError(f"{option} expects NAME=VALUE, got {item!r}")
        if name in result:
            raise tt.TTBISError(f"{option} {name} given twice")
        try:
            result[name] = parse(text)
        except tt.TTBISError as exc:
            raise tt.TTBISError(f"{option} {name}: {exc}") from None
    return result


@contextlib.contextmanager
def _cli_map(args):
    """The ``map`` argument for the chosen way of running."""
    if args.dask is None:
        if args.workers is not None and args.workers < 1:
            raise tt.TTBISError(f"--workers must be at least 1, got {args.workers}")
        yield args.workers
        return
    from dask.distributed import Client, LocalCluster

    if args.dask == "local":
        cluster = LocalCluster(
            n_workers=os.cpu_count() or 1,
            threads_per_worker=1,
            host="127.0.0.1",
            dashboard_address=None,
        )
        with cluster, Client(cluster) as client:
            yield client.get_executor().map
    else:
        with Client(args.dask) as client:
            yield client.get_executor().map


def _report(table):
    """Exit code, with one line on stderr when runs failed."""
    failed = table[table["status"] != "ok"]
    if len(table) and len(failed) == len(table):
        _say(f"every run failed; first: {failed['status'].iloc[0]}")
        return 1
    if len(failed):
        _say(f"{len(failed)} of {len(table)} runs failed (see the status column)")
    return 0
