"""Set-up and run time of the paper's case against the number of cars.

For trains of 1, 2, 4, ..., 200 cars (the paper's car, with track, irregularity on)
this measures, each from a fresh start (caches of systems, stability limits and
irregularity grids cleared):

* the set-up by stage: assembly of the sparse matrices, statics, packing of the
  kernel's arrays (the irregularity grid included), the stability check, and the
  first 40 steps (a 0.01 s run, numba's dispatch and the history included);
* the run: microseconds per RK4 step over a longer run, and what that makes for the
  paper's 10 s;
* what :func:`ttbis_core.limits.estimate` predicts for the set-up and per step.

Each figure is the median of several repeats (this machine's speed varies by up to
2x from one second to the next). The last lines fit ``time ~ cars^p`` from 16 cars
up. Run as ``python benchmarks/bench_setup.py [--quick]``; about a minute.
"""

from __future__ import annotations

import argparse
import importlib
import statistics
import time
import warnings

import numpy as np

import ttbis_core as tt
from ttbis_core import irregularity, limits, model

simulate_module = importlib.import_module("ttbis_core.simulate")

CARS = (1, 2, 4, 8, 16, 32, 50, 100, 200)
STAGES = ("assembly", "statics", "packing", "stability", "first steps")


def fresh():
    """Forget every cached system, stability limit and irregularity grid."""
    model.SYSTEMS.clear()
    model._STABILITY.clear()
    irregularity._GRIDS.clear()


def setup_once(scenario):
    """Seconds of each set-up stage of one fresh system, and the system."""
    fresh()
    start = time.perf_counter()
    system = model.System(scenario)
    built = time.perf_counter()
    simulate_module.check_time_step(system)  # the stability limit
    checked = time.perf_counter()
    simulate_module.integrate(system, history=True)
    stepped = time.perf_counter()
    times = dict(system.setup_times)
    times["stability"] = checked - built
    times["first steps"] = stepped - checked
    times["total"] = stepped - start
    return times, system


def per_step(system, steps):
    """Microseconds per RK4 step of ``system`` over ``steps`` steps (peaks only)."""
    sc = tt.with_overrides(system.scenario, {"duration": steps * system.scenario.dt})
    longer = model.assemble(sc)
    simulate_module.integrate(longer, history=False)  # warm
    start = time.perf_counter()
    simulate_module.integrate(longer, history=False)
    return (time.perf_counter() - start) / (steps + 1) * 1e6


def measure(cars, repeats, steps):
    """Median set-up stages, per-step cost and the estimate for one train."""
    scenario = tt.load_case("paper", {"cars": cars, "duration": 0.01})
    runs = [setup_once(scenario) for _ in range(repeats)]
    system = runs[-1][1]
    stages = {key: statistics.median(r[0][key] for r in runs) for key in runs[0][0]}
    step = statistics.median(per_step(system, steps) for _ in range(repeats))
    predicted = limits.estimate(tt.with_overrides(scenario, {"duration": 10.0}))
    return {
        "cars": cars,
        "dofs": system.n,
        "nnz": system.K.nnz + system.C.nnz,
        **stages,
        "us/step": step,
        "10 s run": step * 40000 * 1e-6,
        "est set-up": predicted.part("set-up").seconds,
        "est us/step": predicted.part("steps").seconds / 40000 * 1e6,
    }


def table(rows):
    """The rows as a fixed-width text table."""
    heads = ["cars", "dofs", "nnz", *STAGES, "total", "us/step", "10 s run"]
    heads += ["est set-up", "est us/step"]
    widths = [max(len(h), 9) for h in heads]
    lines = ["  ".join(h.rjust(w) for h, w in zip(heads, widths, strict=True))]
    for row in rows:
        cells = [_cell(row[h]) for h in heads]
        lines.append("  ".join(c.rjust(w) for c, w in zip(cells, widths, strict=True)))
    return "\n".join(lines)


def _cell(value):
    if isinstance(value, (int, np.integer)):
        return str(value)
    return f"{value:.3g}" if value >= 1e-3 else f"{value:.1e}"


def exponent(rows, key, smallest=16):
    """Slope of log(row[key]) against log(cars) over the trains of ``smallest`` cars and up."""
    picked = [r for r in rows if r["cars"] >= smallest]
    if len(picked) < 2:
        return float("nan")
    x = np.log([r["cars"] for r in picked])
    y = np.log([max(r[key], 1e-9) for r in picked])
    return float(np.polyfit(x, y, 1)[0])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one repeat, up to 50 cars")
    args = parser.parse_args()
    repeats, cars = (1, [c for c in CARS if c <= 50]) if args.quick else (3, CARS)
    warnings.simplefilter("ignore")  # contact loss and typical-range notes are not the subject
    tt.simulate(tt.load_case("paper", {"duration": 0.01}))  # load the compiled kernels
    start = time.perf_counter()
    rows = []
    for n in cars:
        rows.append(measure(n, repeats, steps=max(200, 40000 // n)))
        print(f"  {n} cars done ({time.perf_counter() - start:.0f} s)", flush=True)
    print(table(rows))
    for key in ("total", "statics", "stability", "us/step"):
        print(f"{key}: ~ cars^{exponent(rows, key):.2f} from 16 cars")
    print(f"benchmark took {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
