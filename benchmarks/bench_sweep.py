"""Time the paper's speed sweep serially and on all cores.

The full sweep is 298 passages of the ``paper`` case: speeds 2-150 m/s in steps of 1 m/s, with
and without the track, 10 s each. ``--quick`` thins the speeds to every 10 m/s (30 passages).

Run as ``python benchmarks/bench_sweep.py [--quick]``. The progress bars are drawn only
when they go to a terminal; redirected to a file, the output is the summary table alone.
"""

import argparse
import os
import sys
import time
import warnings

try:
    import resource
except ImportError:  # not on Windows
    resource = None

import pandas as pd

import ttbis_core as tt
from ttbis_core.sweep import sweep


def parse_args(argv=None):
    """Command-line options."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="speeds every 10 m/s only")
    parser.add_argument("--duration", type=float, default=10.0, help="passage length (s)")
    parser.add_argument(
        "--workers", type=int, default=None, help="processes for the parallel run (default all)"
    )
    parser.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bars (the default when they would not go to a terminal)",
    )
    return parser.parse_args(argv)


def speed_grid(quick):
    """The swept parameters: speed x with_track."""
    speeds = list(range(2, 151, 10 if quick else 1))
    return {"speed": [float(v) for v in speeds], "with_track": [True, False]}


def show_progress(refused, stream=None):
    """Whether to draw progress bars: not when refused, nor where they would not be seen.

    tqdm draws on stderr and redraws in place; in a file or a pipe every redraw would stay as
    a line of its own.
    """
    stream = sys.stderr if stream is None else stream
    return not refused and stream.isatty()


def warm_up(base):
    """Load the compiled kernels in this process so the serial timing excludes that."""
    for with_track in (True, False):
        tt.simulate(tt.with_overrides(base, {"with_track": with_track, "duration": 0.01}), False)


def cpu_seconds():
    """CPU time used so far by this process and its finished children (NaN if unknown)."""
    if resource is None:
        return float("nan")
    own, children = (
        resource.getrusage(w) for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
    )
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def timed(base, grid, map_spec, progress):
    """Wall time (s), CPU time (s) and table of one sweep."""
    start, cpu = time.perf_counter(), cpu_seconds()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # runs' warnings are counted from the table instead
        table = sweep(base, grid, map=map_spec, progress=progress)
    return time.perf_counter() - start, cpu_seconds() - cpu, table


def report(runs, rows):
    """Print the timings as a small table."""
    print(f"\n{runs} passages of the paper case")
    print(f"{'mode':<22}{'wall (s)':>10}{'runs/s':>10}{'cpu (s)':>10}")
    for mode, wall, cpu in rows:
        print(f"{mode:<22}{wall:>10.1f}{runs / wall:>10.2f}{cpu:>10.1f}")
    print(f"{'speed-up (wall)':<22}{rows[0][1] / rows[1][1]:>10.2f}")


def main(argv=None):
    """Run the benchmark."""
    args = parse_args(argv)
    base = tt.load_case("paper", {"duration": args.duration})
    grid = speed_grid(args.quick)
    progress = show_progress(args.no_progress)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    warm_up(base)
    *serial, serial_table = timed(base, grid, map, progress)
    cores = args.workers or os.cpu_count() or 1
    *parallel, parallel_table = timed(base, grid, args.workers, progress)
    pd.testing.assert_frame_equal(serial_table, parallel_table)
    failed = int((serial_table["status"] != "ok").sum())
    warned = int((serial_table["warnings"] != "").sum())
    rows = [("serial (map=map)", *serial), (f"{cores} processes", *parallel)]
    report(len(serial_table), rows)
    print(f"tables identical: yes; failed runs: {failed}; runs with warnings: {warned}")
    print(f"load average before the runs: {load:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
