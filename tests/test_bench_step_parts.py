"""The benchmark of a step's parts finds the parts marked in the step loop (issue 12, speed).

``benchmarks/bench_step_parts.py`` times each part of :func:`ttbis_core.coupled.stepper.run`
inside the step by reading the cycle counter at its ``# part:`` comments; this checks that
the markers are there and that the instrumented copy of the loop is valid code (it is
compiled by numba when first called, which the benchmark does).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path


def test_the_step_parts_benchmark_finds_every_marked_part():
    path = Path(__file__).parents[1] / "benchmarks" / "bench_step_parts.py"
    spec = importlib.util.spec_from_file_location("bench_step_parts", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    run_parts, names = bench.instrumented_run()  # the copy is compiled when first called
    assert callable(run_parts)
    assert names[0] == "wheel geometry and contact laws" and names[-1] == "outputs"
    assert {"inertia and damping products", "line solve", "wheels' matrix"} <= set(names)
