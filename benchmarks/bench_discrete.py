"""Time the train on the discrete track, its memory, and how the cost grows (issue 12, part B).

Measures, each as the best of repeated runs after a warm-up (peaks only, no history), in
wall and in process CPU seconds (the machine is shared: the load average is printed, and
the CPU time is the steadier of the two):

* the reference passage of issue 12: one car, the paper's 50 m bridge, 30 m of track on each
  side, 1.6 s at 83.3 m/s (the first axle leaves the line after 1.02 s and rolls on over the
  condensed track beyond its end, :mod:`ttbis_core.line.continuation`), at the default step
  and mesh (1e-4 s, 2 elements per sleeper spacing: every channel within 0.18 % of its peak
  of a run at a quarter of the step and of one with four times the elements) and at a
  coarse one (2e-4 s, 1 element: not converged, the girder acceleration 0.70 % off);
* the viaduct: 8 cars over 5 spans of 25 m with 100 m of track on each side, a 10 s passage,
  at the coarse step and mesh and at the default (``--quick``: 1 s of each); after 5.34 s
  every wheel is far beyond the line, which then vibrates freely at five times the step
  (:func:`ttbis_core.coupled.free_line`), so the cost per simulated second falls there;
* the cost of one step split into its parts (the line's banded solve, the inertia and
  damping products, the vehicle's solve, the wheels' small system, the rest: loads, wheel
  geometry, vector updates, output channels), each kernel timed alone on the case's data;
* the cost per step against the number of cars (1-8), of spans (1-5) and of elements per
  spacing (1-8), with fitted power-law exponents;
* the peak resident memory of a process that runs each of the two passages.

Run as ``python benchmarks/bench_discrete.py [--quick]``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
import warnings

import numpy as np
from numba import njit

import ttbis_core as tt
from ttbis_core import coupled
from ttbis_core.coupled import band, stepper

COARSE = {"dt": 2e-4, "track.elements_per_spacing": 1}
REFERENCE = {"duration": 1.6}
VIADUCT = {"duration": 10.0}

MEMORY = """
import json, sys, warnings
warnings.simplefilter("ignore")
import ttbis_core as tt
case, overrides = sys.argv[1], json.loads(sys.argv[2])
tt.simulate(tt.load_case(case, overrides), history=False)
with open("/proc/self/status") as status:
    for line in status:
        if line.startswith("VmHWM:"):
            print(int(line.split()[1]) * 1024)
"""


def parse_args(argv=None):
    """The command line: ``--quick`` for fewer repeats and shorter sweeps."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one repeat, short sweeps")
    return parser.parse_args(argv)


def timed(case, overrides, repeats):
    """Best wall and CPU time (s) of ``simulate`` after a warm-up, and the last result."""
    sc = tt.load_case(case, overrides)
    tt.simulate(sc, history=False)  # compiled kernels and the assembled system, cached
    walls, cpus = [], []
    for _ in range(repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        result = tt.simulate(sc, history=False)
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return min(walls), min(cpus), result


@njit
def _repeat_line_solve(ops, x0, x, times):
    """The line's solve (the step's, generated for its bandwidth) ``times`` times."""
    for _ in range(times):
        x[:] = x0  # a solution solved again shrinks into subnormal numbers: slow
        ops.line_solver(
            band.address(ops.line_scaled),
            band.address(x),
            x.size,
            ops.line_split,
            band.address(ops.line_packed),
            band.address(ops.line_regions),
            ops.line_regions.shape[0],
            ops.line_packed.size,
        )


@njit
def _repeat_plain_line_solve(ops, x0, x, times):
    """The line's solve by the plain loops of :func:`band.solve_split` ``times`` times."""
    for _ in range(times):
        x[:] = x0
        band.solve_split(ops.line_factor, ops.line_inverse_diagonal, ops.line_split, x)


@njit
def _repeat_vehicle_solve(ops, x0, x, times):
    """The vehicle's solve ``times`` times, by its inverse's rows as the step does."""
    scratch = np.empty(x.size)
    for _ in range(times):
        x[:] = x0
        stepper._inverse_product(ops.vehicle_inverse, ops.vehicle_reach, x, scratch)


@njit
def _repeat_products(ops, f, x, y, out, times):
    """The inertia and damping products ``times`` times (their arguments paired up too)."""
    xy = np.empty((ops.products.pairs, 4))
    for _ in range(times):
        stepper._pair_up(x, y, xy)
        stepper._inertia_damping_add(out, f, ops.products, xy, x, y, 0)


@njit
def _repeat_wheels(A0, A, x0, x, vehicle_wheels, reach, out, times):
    """The wheels' Cholesky solve and the vehicle's correction ``times`` times.

    As the step does them: the Cholesky on the envelope of ``A0``, the correction over each
    vehicle row's non-zero wheels (``reach``).
    """
    for _ in range(times):
        A[:] = A0
        x[:] = x0
        band.spd_solve(A, x)
        for i in range(out.size):
            s = 0.0
            for c in range(reach[i, 0], reach[i, 1]):
                s += vehicle_wheels[i, c] * x[c]
            out[i] = s


def _kernel_seconds(kernel, args, times, repeats=3):
    """CPU seconds of one call of a repeating kernel (compiled first), best of ``repeats``."""
    kernel(*args, 2)
    best = np.inf
    for _ in range(repeats):
        start = time.process_time()
        kernel(*args, times)
        best = min(best, (time.process_time() - start) / times)
    return best


def breakdown(case, overrides, times=2000):
    """CPU seconds per step of the step's parts, each kernel alone on the case's data.

    The total is :func:`per_step`'s (a run's set-up left out); the rest is the total less
    the kernels timed alone (which run on warm caches, so the rest holds the cache misses
    they meet inside the step too).
    """
    sc = tt.load_case(case, {**overrides, "duration": 0.2})
    system = coupled.coupled_system(sc)
    ops, _, wheels = system.operators(sc.dt)
    rng = np.random.default_rng(0)
    nl, n, nc = ops.n_line, system.n, wheels.x0.size
    # the wheels' system with the envelope of its vehicle coupling (the line couples only
    # neighbouring wheels on a rail, within its window): a dense matrix would time the
    # full Cholesky, which the step does not do
    spd = ops.wheel_coupling + np.diag(1.0 / wheels.k)
    reach = stepper._nonzero_reach(ops.vehicle_wheels)
    ones = np.ones(nc)
    x_line, x_vehicle = rng.standard_normal(nl), rng.standard_normal(n - nl)
    parts = {
        "line's banded solve": (_repeat_line_solve, (ops, x_line, x_line.copy())),
        "inertia and damping products": (
            _repeat_products,
            (ops, np.zeros(n), rng.standard_normal(n), rng.standard_normal(n), np.empty(n)),
        ),
        "vehicle's solve": (_repeat_vehicle_solve, (ops, x_vehicle, x_vehicle.copy())),
        "wheels' system (Cholesky, vehicle correction)": (
            _repeat_wheels,
            (spd, spd.copy(), ones, ones.copy(), ops.vehicle_wheels, reach, np.empty(n - nl)),
        ),
    }
    seconds = {name: _kernel_seconds(k, args, times) for name, (k, args) in parts.items()}
    total = per_step(case, overrides)[0]  # the step alone, without the run's set-up
    seconds["rest (loads, geometry, Woodbury columns, updates, outputs)"] = total - sum(
        seconds.values()
    )
    plain = (_repeat_plain_line_solve, (ops, x_line, x_line.copy()), times)
    seconds["(line's solve by the plain loops, not in the step)"] = _kernel_seconds(*plain)
    return total, seconds


def per_step(case, overrides, repeats=3):
    """CPU seconds per step of the compiled loop: the difference of a 0.3 s and a 0.1 s run.

    The difference leaves out what a run costs besides its steps (the assembly, the
    factors, the window); each run is the best of ``repeats``.
    """
    cpu, steps = [], []
    for duration in (0.1, 0.3):
        sc = tt.load_case(case, {**overrides, "duration": duration})
        system = coupled.coupled_system(sc)
        coupled.integrate(sc, history=False, system=system)
        best = math.inf
        for _ in range(repeats):
            start = time.process_time()
            _, out, _ = coupled.integrate(sc, history=False, system=system)
            best = min(best, time.process_time() - start)
        cpu.append(best)
        steps.append(out[4])
    return (cpu[1] - cpu[0]) / (steps[1] - steps[0]), system.n


def fitted_exponent(sizes, costs):
    """Exponent ``p`` of the least-squares fit ``cost ~ size^p`` (log-log)."""
    return float(np.polyfit(np.log(sizes), np.log(costs), 1)[0])


def peak_memory(case, overrides):
    """Peak resident memory (bytes) of a fresh process that runs the passage."""
    out = subprocess.run(
        [sys.executable, "-c", MEMORY, case, json.dumps(overrides)],
        check=True,
        capture_output=True,
        text=True,
    )
    return int(out.stdout.split()[-1])


def row(label, value, unit=""):
    """One line of the report."""
    print(f"{label:60s} {value:>12.4g} {unit}")


def growth(name, case, base, key, values):
    """Cost per step against one parameter, and its fitted exponent."""
    costs, sizes = [], []
    for value in values:
        cost, n = per_step(case, {**base, key: value})
        costs.append(cost)
        sizes.append(value)
        row(f"{name} = {value}: DOFs {n}, per step", cost * 1e6, "us")
    row(f"  exponent of the cost per step in {name}", fitted_exponent(sizes, costs))


def main(argv=None):
    """Run every measurement and print the report."""
    args = parse_args(argv)
    repeats = 1 if args.quick else 5
    warnings.simplefilter("ignore")
    print(f"load average (1, 5, 15 min) at the start: {os.getloadavg()}, {os.cpu_count()} CPUs")
    print("reference passage: 1 car, 50 m bridge, 30 m approaches, 1.6 s at 83.3 m/s")
    for label, extra in (("default (1e-4 s, 2 el.)", {}), ("coarse (2e-4 s, 1 el.)", COARSE)):
        wall, cpu, result = timed("discrete", {**REFERENCE, **extra}, repeats)
        row(f"  {label}: wall time ({result.info['dofs']} DOFs, {result.steps} steps)", wall, "s")
        row("    CPU time", cpu, "s")
        row("    per step (CPU)", cpu / result.steps * 1e6, "us")
    print("viaduct: 8 cars, 5 x 25 m, 100 m approaches, 10 s at 83.3 m/s")
    seconds = {"duration": 1.0} if args.quick else VIADUCT
    wall, cpu, result = timed("viaduct", {**seconds, **COARSE}, 1)
    row(f"  coarse, {seconds['duration']:g} s simulated ({result.info['dofs']} DOFs)", wall, "s")
    row("    CPU time", cpu, "s")
    wall, cpu, result = timed("viaduct", seconds, 1 if args.quick else 2)
    row(f"  default, {seconds['duration']:g} s simulated", wall, "s")
    row("    CPU time", cpu, "s")
    free = result.info["free_line"]
    if free:  # the line vibrates freely, uncoupled, at a longer step (coupled.free_line)
        print(f"    the line free from {free['start']:.4g} s, at {free['ratio']} x dt")
    for name, case, extra in (("reference", "discrete", {}), ("viaduct", "viaduct", {})):
        total, parts = breakdown(case, extra)
        print(f"one step of the {name} passage at the defaults (CPU)")
        for part, value in parts.items():
            row(f"  {part}", value * 1e6, "us")
        row("  total", total * 1e6, "us")
    print("cost per step (compiled loop: a 0.3 s run less a 0.1 s one, best of 3 each)")
    short = {"track.approach": 30.0}
    growth("cars", "viaduct", short, "vehicle.cars", [1, 2, 4] if args.quick else [1, 2, 4, 8])
    growth("spans", "viaduct", {**short, "vehicle.cars": 1}, "bridge.spans", [1, 3, 5])
    elements = [1, 2, 4] if args.quick else [1, 2, 4, 8]
    growth("elements per spacing", "discrete", {}, "track.elements_per_spacing", elements)
    print("peak resident memory of a process")
    row("  reference passage (default)", peak_memory("discrete", REFERENCE) / 2**20, "MiB")
    row("  viaduct, 1 s (default)", peak_memory("viaduct", {"duration": 1.0}) / 2**20, "MiB")


if __name__ == "__main__":
    main()
