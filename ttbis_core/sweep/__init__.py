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
``outputs`` the same when resuming. An unreadable trailing line (a crash mid-write: cut short,
or not UTF-8) is ignored and dropped. When a sweep completes, the store is rewritten in grid
order (rows of other sweeps are kept after them). Only one sweep at a time may write to a
given store.

With ``history_points > 0`` each run's decimated history is kept in a ``history`` column and,
with a store, saved as one CSV per run in the directory ``<store>.history``.

Parts
-----
:mod:`.grid`
    ``--grid`` specifications and values as text, grids as lists of points, name checks.
:mod:`.plan`
    The scenario, key (scenario hash) and size check of every point.
:mod:`.task`
    One run, as executed in a worker.
:mod:`.executors`
    Serial, local processes, any map-like callable, Dask.
:mod:`.store`
    The crash-safe, append-only store with resume.
:mod:`.table`
    The tidy table.
:mod:`.runner`
    :func:`sweep`, which ties them together.

The command line's ``sweep`` subcommand is in :mod:`ttbis_core.cli`.
"""

from .grid import check_names, grid_points, parse_grid_spec, parse_value
from .runner import sweep

__all__ = ["check_names", "grid_points", "parse_grid_spec", "parse_value", "sweep"]
