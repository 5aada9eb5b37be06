"""Where a step of the discrete track's time loop goes, each part timed inside the step.

``benchmarks/bench_discrete.py`` times each kernel alone, on warm caches, which tells how
fast a kernel can be but not what it costs among the others (in the step the products
and the solve share the caches with the wheels' rows and the update). This benchmark
compiles a copy of :func:`ttbis_core.coupled.stepper.run` with the processor's cycle
counter read at every ``# part: <name>`` comment of its loop, runs the case, and reports
the microseconds per step of each part: the cycles between a marker and the next one
reached (the last part, the outputs, runs to the next step's first marker), converted by
the run's own cycles per second, apart while the line is coupled to the vehicle and in
its free phase once every wheel is far beyond it (:func:`ttbis_core.coupled.free_line`),
over the two passages of issue 12 (the case ``discrete``'s 1.6 s, the viaduct's 10 s). The
copy is the loop's source with those reads added, nothing else; the reads cost a few
nanoseconds each.

Each case is run ``--repeats`` times after a warm-up (the columns of the line's inverse
are solved again in every run, as in a real one); the run with the least total is
reported. Run as ``python benchmarks/bench_step_parts.py [--quick]``; about a minute
(``--quick``: half a minute).
"""

from __future__ import annotations

import argparse
import inspect
import re
import time
import warnings

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

import ttbis_core as tt
from ttbis_core import coupled
from ttbis_core.coupled import stepper

CASES = (("discrete", 1.6), ("viaduct", 10.0))  # the two passages of issue 12, whole
MARKER = re.compile(r"^(\s*)# part: (.+)$")


@intrinsic
def _cycles(typingctx):
    """The processor's cycle counter (``llvm.readcyclecounter``), in compiled code."""

    def codegen(context, builder, signature, args):
        fn = builder.module.declare_intrinsic(
            "llvm.readcyclecounter", fnty=ir.FunctionType(ir.IntType(64), [])
        )
        return builder.call(fn, [])

    return types.int64(), codegen


@njit
def _tick():
    """The cycle counter, from compiled code."""
    return _cycles()


def instrumented_run():
    """The step loop with the cycle counter read at each part marker, and the parts' names.

    Returns
    -------
    tuple
        ``(run_parts, names)``: ``run_parts(T, *args)`` takes the arguments of
        :func:`stepper.run` after an int64 array ``T`` of shape ``(2, parts)`` that
        receives each part's cycles, row 0 while the line is coupled to the vehicle, row 1
        in the line's free phase (:func:`ttbis_core.coupled.free_line`).
    """
    source = inspect.getsource(stepper)
    body = source[source.index("@njit(cache=True)\ndef run(") :].splitlines()
    names, lines = [], []
    for line in body:
        marker = MARKER.match(line)
        if marker:
            indent, name = marker.groups()
            # close the part that is open, open this one
            lines.append(f"{indent}T[phase_, part_] += _tick() - tick_")
            lines.append(f"{indent}tick_, part_ = _tick(), {len(names)}")
            names.append(name)
        if line.startswith("    for step in range(nsteps + 1):"):
            lines.append("    tick_, part_, phase_ = _tick(), 0, 0")
        lines.append(line)
        if line.startswith("        t = step * dt"):  # row 1 of T: the line's free phase
            lines.append("        phase_ = 1 if step > free.start else 0")
    if not names:
        raise RuntimeError("no '# part:' markers in ttbis_core.coupled.stepper.run")
    code = "\n".join(lines)
    code = code.replace("@njit(cache=True)\ndef run(", "@njit\ndef run_parts(T, ", 1)
    namespace = dict(vars(stepper), _tick=_tick, njit=njit)
    exec(compile(code, "<stepper.run with part timers>", "exec"), namespace)
    return namespace["run_parts"], names


def step_parts(run_parts, names, case, duration, repeats):
    """Microseconds per step of each part, coupled and free (the repeat of least total).

    Returns
    -------
    tuple
        ``(us, steps, dofs)``: ``us`` ``(2, parts)`` per step of each phase, ``steps`` the
        steps of each phase, ``dofs`` the system's.
    """
    warnings.simplefilter("ignore")
    sc = tt.load_case(case, {"duration": duration})
    system = coupled.coupled_system(sc)
    ops, mesh, wheels = system.operators(sc.dt)
    nsteps = round(duration / sc.dt)
    rail = int(np.count_nonzero(mesh.rail_index >= 0))
    best, best_total = None, 0
    for repeat in range(repeats + 1):  # the first compiles
        T = np.zeros((2, len(names)), dtype=np.int64)
        store = np.zeros((rail, 2 * mesh.window + 1))
        losses, count = np.full((100, 3), np.nan), np.zeros(1, dtype=np.int64)
        args = (
            system.y0,
            system.v0,
            system.a0,
            nsteps,
            nsteps + 1,
            mesh,
            wheels,
            ops,
            system.profile,
        )
        args += (system.probes, system.extras, system.x_start, len(system.outputs), store)
        wall, tick = time.perf_counter(), _tick()
        free = coupled.free_line(system, ops, mesh, wheels, nsteps, nsteps + 1)
        run_parts(T, *args, losses, count, free)
        per_second = (_tick() - tick) / (time.perf_counter() - wall)
        steps = np.array([min(free.start, nsteps), max(0, nsteps - free.start)])
        us = T / per_second / np.maximum(steps, 1)[:, None] * 1e6
        if repeat and (best is None or T.sum() < best_total):
            best, best_total = us, T.sum()
    return best, steps, system.n


def main(argv=None):
    """Print each case's parts."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="timed runs per case")
    parser.add_argument("--quick", action="store_true", help="one timed run per case")
    args = parser.parse_args(argv)
    run_parts, names = instrumented_run()
    for case, duration in CASES:
        repeats = 1 if args.quick else args.repeats
        us, steps, dofs = step_parts(run_parts, names, case, duration, repeats)
        print(f"case {case} ({dofs} DOFs), {duration} s: microseconds per step")
        phases = [(k, label) for k, label in enumerate(("coupled", "free line")) if steps[k]]
        print(f"  {'':45s}" + "".join(f" {label:>10s}" for _, label in phases))
        for j, name in enumerate(names):
            print(f"  {name:45s}" + "".join(f" {us[k, j]:10.2f}" for k, _ in phases))
        print(f"  {'total':45s}" + "".join(f" {us[k].sum():10.2f}" for k, _ in phases))
        print(f"  {'steps':45s}" + "".join(f" {steps[k]:10d}" for k, _ in phases))


if __name__ == "__main__":
    main()
