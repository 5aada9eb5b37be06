"""Where the runs of a sweep go: serially, local processes, any map-like callable, Dask.

:func:`execute` takes the tasks of :mod:`.task` and hands each finished ``(index, outcome)``
to a callback as soon as it arrives, whatever runs them:

- an int n: n local processes (:func:`run_pool`; 1 runs serially in this process);
- an executor's ``map`` (:mod:`concurrent.futures`, or a Dask client's
  ``get_executor().map``): submitted through the executor with a bounded window;
- any other map-like callable ``map(func, iterable)``: fed in chunks, consumed lazily.

A run lost with a dead local worker process is retried once on its own, then recorded as
``"error: worker died"``; Dask's own ``KilledWorker`` is recorded the same way.
:func:`dask_map` opens a Dask cluster (a local one, or a scheduler's address) for the duration
of a ``with`` block.
"""

from __future__ import annotations

import builtins
import contextlib
import multiprocessing
import os
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, BrokenExecutor, Executor, ProcessPoolExecutor, wait

from ..errors import TTBISError
from .task import died, quiet_worker, run_one

__all__ = ["dask_map", "execute", "run_pool"]

_OnDone = Callable[[int, object], None]


def execute(map_spec: object, tasks: Sequence[tuple], on_done: _OnDone) -> None:
    """Run all tasks with the requested kind of parallelism, calling on_done as they finish.

    Parameters
    ----------
    map_spec : None, int or callable
        None: local processes on all cores; an int n: n local processes (1: serially, here);
        a map-like callable, e.g. ``map``, ``multiprocessing.Pool(4).map`` or
        ``dask.distributed.Client.get_executor().map``.
    tasks : sequence of tuple
        Tasks of :func:`ttbis_core.sweep.task.run_one`, each starting with its index.
    on_done : callable
        ``on_done(index, outcome)``, called in this process once per task.

    Raises
    ------
    ttbis_core.TTBISError
        For a ``map_spec`` of another kind, or fewer than one worker.
    RuntimeError
        When someone else's executor stops working before every task is done.
    """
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
        raise TTBISError(f"map must be None, an int or a map-like callable, got {map_spec!r}")


def run_pool(fn: Callable, tasks: Sequence[tuple], workers: int, on_done: _OnDone) -> None:
    """Run tasks on local processes; runs lost with a dead worker are retried once, alone.

    Parameters
    ----------
    fn : callable
        Module-level function of one task returning ``(index, outcome)``.
    tasks : sequence of tuple
        The tasks, each starting with its index.
    workers : int
        Number of processes (started with ``spawn``).
    on_done : callable
        ``on_done(index, outcome)``; a run whose worker died twice gets
        :func:`ttbis_core.sweep.task.died`.
    """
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


@contextlib.contextmanager
def dask_map(address: str) -> Iterator[Callable]:
    """The ``map`` of a Dask cluster, open for the duration of a ``with`` block.

    Parameters
    ----------
    address : str
        A scheduler's address, or ``"local"`` for a cluster on this machine (one worker
        process per core, one thread each).

    Yields
    ------
    callable
        ``client.get_executor().map``, for :func:`execute`.

    Raises
    ------
    ttbis_core.TTBISError
        If the scheduler cannot be reached.
    """
    from dask.distributed import Client, LocalCluster

    if address == "local":
        cluster = LocalCluster(
            n_workers=os.cpu_count() or 1,
            threads_per_worker=1,
            host="127.0.0.1",
            dashboard_address=None,
        )
        with cluster, Client(cluster) as client:
            yield client.get_executor().map
        return
    try:
        client = Client(address)
    except (OSError, ValueError) as exc:
        raise TTBISError(f"cannot reach the Dask scheduler at {address!r}: {exc}") from None
    with client:
        yield client.get_executor().map


def _execute_local(workers, tasks, on_done):
    """n local processes; one means serial, in this process."""
    if workers < 1:
        raise TTBISError(f"the number of workers must be at least 1, got {workers}")
    workers = min(workers, len(tasks))
    if workers == 1:
        _run_mapped(builtins.map, tasks, on_done, len(tasks))
    else:
        run_pool(run_one, tasks, workers, on_done)


def _run_mapped(map_fn, tasks, on_done, chunk):
    """Generic map: feed it chunks and consume each result lazily as it comes."""
    for start in range(0, len(tasks), chunk):
        for index, outcome in map_fn(run_one, tasks[start : start + chunk]):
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
    lost = _drive(executor, run_one, queue, window, on_done)
    if lost or queue:
        raise RuntimeError(
            "the executor stopped working; finished runs are kept (re-run with the same store)"
        )


@contextlib.contextmanager
def _own_pool(workers):
    """A spawn-based process pool, torn down without waiting on an interrupt."""
    pool = ProcessPoolExecutor(
        workers, mp_context=multiprocessing.get_context("spawn"), initializer=quiet_worker
    )
    try:
        yield pool
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()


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
            on_done(task[0], died())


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
            on_done(task[0], died())
        else:
            raise exc
    return lost
