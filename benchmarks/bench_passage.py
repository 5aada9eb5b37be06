"""Time one passage of the paper's case and how the cost grows with cars and modes.

Measures, for the ``paper`` case (one car, 10 s, RK4 at the default dt):

* the wall time of a passage (median of repeated runs after a warm-up), its steps and DOFs,
  and its spread over a 30 s window (this machine's speed varies by up to 2x);
* SciPy's ``solve_ivp(System.rhs, method="RK45")`` at matched accuracy: the loosest
  ``rtol`` whose car-body and girder peaks are as close to a fine reference as the
  built-in RK4's are, and the speed-up of the built-in integrator over it; the same
  at the loosest ``rtol`` whose peaks are within 0.1 %;
* the cost of one RK4 step split into its parts (sparse products, contacts,
  contact geometry, output channels);
* the passage with 8 cars, the cost against the number of cars (1-16) and of modes
  (4-64) with fitted power-law exponents;
* the first call in a fresh interpreter (compiled kernels loaded from numba's cache);
* the peak resident memory of a process that runs one passage.

Run as ``python benchmarks/bench_passage.py [--quick]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
import warnings

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

import ttbis_core as tt
from ttbis_core import kernel

PEAK_CHANNELS = ("car0.bounce", "bridge.right.mid")
# the accuracy to which the issue asks the default dt to be converged (0.1 % in the peaks)
ENGINEERING_ACCURACY = 1e-3
RTOLS = (1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 1e-8, 1e-9, 1e-10)

FIRST_CALL = """
import time
t0 = time.perf_counter()
import ttbis_core as tt
t1 = time.perf_counter()
tt.simulate(tt.load_case("paper"))
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""

MEMORY = """
import json, resource, warnings
warnings.simplefilter("ignore")

def peak():
    # VmHWM belongs to this process's own address space; ru_maxrss is kept across exec
    # from the parent, so it is only a fallback
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

import ttbis_core as tt
out = {"import_kib": peak()}
sc = tt.load_case("paper")
tt.simulate(tt.with_overrides(sc, {"duration": 0.01}))
out["before_kib"] = peak()
res = tt.simulate(sc)
out["after_kib"] = peak()
out["maxrss_kib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
out["rows"] = len(res.frame)
print(json.dumps(out))
"""


def parse_args(argv=None):
    """Command-line options."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--quick", action="store_true", help="fewer repeats, shorter scans (about a minute)"
    )
    return parser.parse_args(argv)


def timed(func, repeats):
    """Median wall time (s) of ``repeats`` calls of ``func`` after one warm-up call."""
    func()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def fitted_exponent(sizes, costs):
    """Exponent ``p`` of the least-squares fit ``cost ~ size^p`` in log-log."""
    return float(np.polyfit(np.log(sizes), np.log(costs), 1)[0])


def row(label, value, unit=""):
    """One line of the printed table."""
    print(f"  {label:<62s} {value:>12s} {unit}")


# --------------------------------------------------------------------------- the passage
def bench_passage(sc, repeats, window):
    """Wall time, steps and DOFs of one passage.

    Besides the median of ``repeats`` runs, the passage is repeated for
    ``window`` seconds: the spread (best, median, 90th percentile, share above
    0.1 s) shows how much the machine's own speed varies while it runs.
    """
    res = tt.simulate(sc, history=False)
    wall = timed(lambda: tt.simulate(sc, history=False), repeats)
    with_history = timed(lambda: tt.simulate(sc), max(1, repeats // 2))
    times = []
    start = time.perf_counter()
    while time.perf_counter() - start < window:
        t0 = time.perf_counter()
        tt.simulate(sc, history=False)
        times.append(time.perf_counter() - t0)
    return {
        "wall": wall,
        "wall_history": with_history,
        "steps": res.steps,
        "dofs": res.info["dofs"],
        "window": {
            "runs": len(times),
            "best": min(times),
            "median": statistics.median(times),
            "p90": float(np.percentile(times, 90)),
            "above": float(np.mean(np.array(times) > 0.1)),
        },
    }


def _grid_peaks(system, states):
    """Peaks of the compared channels from a state history on a time grid."""
    out = {}
    for name in PEAK_CHANNELS:
        if name in system.names:
            y = states[system.names.index(name)]
        else:
            beam = name.rsplit(".", 1)[0]
            dofs = [i for i, n in enumerate(system.names) if n.startswith(beam + ".q")]
            y = np.sin(np.arange(1, len(dofs) + 1) * np.pi / 2) @ states[dofs]
        out[name] = float(np.max(np.abs(y)))
    return out


def _peak_errors(peaks, reference):
    return {k: abs(peaks[k] / reference[k] - 1) for k in PEAK_CHANNELS}


def _rk45(system, rtol, grid):
    """One ``solve_ivp(RK45)`` passage on ``System.rhs``: (solution, wall time)."""
    start = time.perf_counter()
    sol = solve_ivp(
        system.rhs,
        (0.0, system.t_end),
        system.x0,
        method="RK45",
        rtol=rtol,
        atol=rtol * 1e-3,
        t_eval=grid,
    )
    return sol, time.perf_counter() - start


def _paired_speedup(sc, system, run, grid, pairs):
    """Median ratio RK45 / RK4 over ``pairs`` back-to-back timings of both.

    This machine's cores change speed by up to 2x from one second to the next,
    so each RK45 run is compared with an RK4 run made right before it.
    """
    ratios, walls, rk4 = [], [run["wall"]], []
    for _ in range(pairs):
        start = time.perf_counter()
        tt.simulate(sc, history=False)
        rk4.append(time.perf_counter() - start)
        walls.append(_rk45(system, run["rtol"], grid)[1])
        ratios.append(walls[-1] / rk4[-1])
    medians = {"wall": statistics.median(walls), "rk4_wall": statistics.median(rk4)}
    return run | medians, statistics.median(ratios)


def bench_solve_ivp(sc, repeats):
    """RK45 through the public rhs at the loosest rtol as accurate as the built-in RK4.

    Also records the loosest rtol whose peaks are within 0.1 % of the reference,
    the accuracy to which the default dt is converged. All peaks are taken on
    the same grid, the built-in RK4's steps, so that the comparison measures
    integration error and not sampling. Speed-ups are medians of paired runs.
    """
    system = tt.assemble(sc)
    rk4_wall = timed(lambda: tt.simulate(sc, history=False), repeats)
    grid = np.arange(tt.simulate(sc, history=False).steps + 1) * sc.dt
    fine = tt.with_overrides(sc, {"dt": sc.dt / 8, "output_every": 8})
    frame = tt.simulate(fine).frame
    reference = {k: float(frame[k].abs().max()) for k in PEAK_CHANNELS}
    ours = tt.simulate(tt.with_overrides(sc, {"output_every": 1})).frame
    target = _peak_errors({k: float(ours[k].abs().max()) for k in PEAK_CHANNELS}, reference)
    found = loose = None
    for rtol in RTOLS:
        sol, wall = _rk45(system, rtol, grid)
        if not sol.success:
            print(f"    RK45 rtol {rtol:.0e}: failed ({sol.message})")
            continue
        errors = _peak_errors(_grid_peaks(system, sol.y), reference)
        print(
            f"    RK45 rtol {rtol:.0e}: {wall:7.2f} s, {sol.nfev:8d} rhs calls, peak errors "
            + ", ".join(f"{k} {v:.1e}" for k, v in errors.items())
        )
        run = {"rtol": rtol, "wall": wall, "nfev": sol.nfev, "errors": errors}
        if loose is None and all(errors[k] <= ENGINEERING_ACCURACY for k in PEAK_CHANNELS):
            loose = run
        if all(errors[k] <= target[k] for k in PEAK_CHANNELS):
            found = run
            break
    pairs = max(2, repeats // 2)
    speedup = loose_speedup = None
    if found:
        found, speedup = _paired_speedup(sc, system, found, grid, pairs)
    if loose:
        loose, loose_speedup = _paired_speedup(sc, system, loose, grid, pairs)
    return {
        "target": target,
        "found": found,
        "speedup": speedup,
        "rk4_wall": rk4_wall,
        "loose": loose,
        "loose_speedup": loose_speedup,
        "pairs": pairs,
    }


# --------------------------------------------------------------------------- parts of a step
@njit
def _loop_residual(calls, acc, sysarr, X):
    f0, data, ind, ptr = sysarr.f0, sysarr.kc_data, sysarr.kc_indices, sysarr.kc_indptr
    for _ in range(calls):
        kernel._residual(acc, f0, data, ind, ptr, X)
        X[0] += 1e-30 * acc[0]  # a dependence between calls, as in the integrator


@njit
def _loop_forces(calls, out, force, sysarr, contacts, geo, X):
    for _ in range(calls):
        kernel.forces(X, out, force, sysarr, contacts, geo)
        X[0] += 1e-30 * out[-1]


@njit
def _loop_geometry(calls, dt, speed, contacts, prof, geo):
    s = 0.0
    for k in range(calls):
        kernel.geometry(k * dt, speed, contacts, prof, geo)
        s += geo.rough[0, 0]
    return s


@njit
def _loop_record(calls, X, dX, force, probes, nchan):
    buf = kernel._buffers(calls, calls + 1, nchan)
    for k in range(calls):
        kernel._record(k, k * 1e-3, X, dX, force, probes, buf, calls + 1)
        X[0] += 1e-30 * buf[5][0]
    return buf


def step_parts(sc, repeats):
    """Microseconds per RK4 step spent in each part of the compiled loop.

    A step makes 4 evaluations (each a sparse product ``[K C] X`` and the
    contact forces), 2 contact-geometry updates and 1 output record. Each part
    is timed alone in a compiled loop, all interleaved, best of ``2 * repeats``.
    In the integrator they overlap, so the parts need not add up to the whole
    step; the difference is roughly the stage vector updates and the loop.
    """
    system = tt.assemble(sc)
    steps = 20000
    X = system.x0 + 1e-6
    out = np.empty_like(X)
    nc = len(system.contacts)
    inputs = system.kernel_inputs()
    sysarr, contacts, prof, probes = inputs.system, inputs.contacts, inputs.profile, inputs.probes
    nchan = len(system.channels)
    geo = kernel.geometry_buffers(contacts)
    speed = float(sc.speed)
    kernel.geometry(1.0, speed, contacts, prof, geo)
    runs = {
        "whole": lambda: kernel.rk4(
            system.x0, sc.dt, steps, steps + 1, sysarr, contacts, prof, probes, nchan
        ),
        "products": lambda: _loop_residual(4 * steps, out[system.n :], sysarr, X.copy()),
        "evaluations": lambda: _loop_forces(
            4 * steps, out, np.empty(nc), sysarr, contacts, geo, X.copy()
        ),
        "geometry": lambda: _loop_geometry(2 * steps, sc.dt / 2, speed, contacts, prof, geo),
        "record": lambda: _loop_record(steps, X.copy(), out, np.ones(nc), probes, nchan),
    }
    best = dict.fromkeys(runs, np.inf)
    for func in runs.values():
        func()
    for _ in range(2 * repeats):  # interleaved, so every part meets the same machine states
        for key, func in runs.items():
            start = time.perf_counter()
            func()
            best[key] = min(best[key], (time.perf_counter() - start) / steps * 1e6)
    parts = {
        "4 sparse products [K C] X": best["products"],
        "4 x contact forces": best["evaluations"] - best["products"],
        "2 x contact geometry (mode shapes, irregularity)": best["geometry"],
        "1 x output channels (peaks, minima, history)": best["record"],
    }
    return best["whole"], parts


# --------------------------------------------------------------------------- scans
def stable_dt(sc):
    """The default dt, or 0.9 of RK4's limit when more modes make that unstable."""
    limit = tt.assemble(sc).rk4_limit
    return sc.dt if sc.dt <= limit else 0.9 * limit


def scan(base, name, values, repeats):
    """Wall time of a passage for each value of override ``name``."""
    rows = []
    for value in values:
        sc = tt.with_overrides(base, {name: value})
        sc = tt.with_overrides(sc, {"dt": stable_dt(sc)})
        wall = timed(lambda sc=sc: tt.simulate(sc, history=False), repeats)
        res = tt.simulate(sc, history=False)
        rows.append(
            {
                "value": value,
                "wall": wall,
                "steps": res.steps,
                "dofs": res.info["dofs"],
                "dt": sc.dt,
            }
        )
    return rows


def print_scan(title, rows):
    print(f"\n{title}")
    print(
        f"  {'n':>4s} {'DOFs':>6s} {'dt (s)':>10s} {'steps':>8s} {'wall (s)':>10s} {'us/step':>9s}"
    )
    for r in rows:
        per_step = r["wall"] / r["steps"] * 1e6
        print(
            f"  {r['value']:>4d} {r['dofs']:>6d} {r['dt']:>10.3g} {r['steps']:>8d} "
            f"{r['wall']:>10.3f} {per_step:>9.2f}"
        )
    sizes = [r["value"] for r in rows]
    total = fitted_exponent(sizes, [r["wall"] for r in rows])
    step = fitted_exponent(sizes, [r["wall"] / r["steps"] for r in rows])
    print(f"  fitted exponent: wall ~ n^{total:.2f}, cost per step ~ n^{step:.2f}")
    return total, step


# --------------------------------------------------------------------------- processes
def first_call(env=None):
    """Whole-process, import and first-simulate times of a fresh interpreter."""
    start = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", FIRST_CALL],
        capture_output=True,
        text=True,
        check=True,
        env=env,
    )
    total = time.perf_counter() - start
    imp, sim = (float(x) for x in out.stdout.split())
    return {"process": total, "import": imp, "first_simulate": sim}


def peak_memory():
    """Peak resident set (MiB) of a process before and after a 10 s passage."""
    out = subprocess.run([sys.executable, "-c", MEMORY], capture_output=True, text=True, check=True)
    data = json.loads(out.stdout)
    keys = ("import_kib", "before_kib", "after_kib", "maxrss_kib")
    return {k: data[k] / 1024 for k in keys} | {"rows": data["rows"]}


# --------------------------------------------------------------------------- main
def main(argv=None):
    args = parse_args(argv)
    warnings.simplefilter("ignore", tt.ContactLossWarning)
    repeats = 3 if args.quick else 5
    paper = tt.load_case("paper")
    scan_base = tt.with_overrides(paper, {"duration": 2.0 if args.quick else 10.0})

    print("ttbis passage benchmark" + (" (quick)" if args.quick else ""))
    mem = peak_memory()  # first, while this process is small (ru_maxrss survives exec)
    print(f"\nPaper case: 1 car, {paper.duration:g} s, RK4, dt = {paper.dt:g} s")
    window = 5.0 if args.quick else 30.0
    one = bench_passage(paper, repeats, window)
    row(f"wall time, peaks only (median of {repeats})", f"{one['wall']:.3f}", "s")
    row("wall time, with history", f"{one['wall_history']:.3f}", "s")
    row("steps", f"{one['steps']}")
    row("DOFs", f"{one['dofs']}")
    row("cost per step", f"{one['wall'] / one['steps'] * 1e6:.2f}", "us")
    win = one["window"]
    row(f"repeated for {window:g} s: runs", f"{win['runs']}")
    row(
        "  best / median / 90th percentile",
        f"{win['best']:.3f} / {win['median']:.3f} / {win['p90']:.3f}",
        "s",
    )
    row("  share of runs above 0.1 s", f"{win['above']:.0%}")

    ivp_case = tt.with_overrides(paper, {"duration": 2.0}) if args.quick else paper
    print(
        f"\nSciPy RK45 on System.rhs at matched peak accuracy ({ivp_case.duration:g} s passage;"
        " reference: RK4 at dt / 8)"
    )
    ivp = bench_solve_ivp(ivp_case, repeats)
    for k, v in ivp["target"].items():
        row(f"built-in RK4 peak error, {k}", f"{v:.2e}")
    if ivp["found"]:
        row("RK45 rtol needed", f"{ivp['found']['rtol']:.0e}")
        row("RK45 wall time", f"{ivp['found']['wall']:.2f}", "s")
        row("built-in RK4 wall time, same passage", f"{ivp['found']['rk4_wall']:.3f}", "s")
        row("RK45 rhs calls", f"{ivp['found']['nfev']}")
        row(
            f"speed-up of the built-in RK4 (median of {ivp['pairs']} pairs)",
            f"{ivp['speedup']:.0f}",
            "x",
        )
    else:
        row("RK45 did not reach the RK4's accuracy down to rtol", f"{RTOLS[-1]:.0e}")
    if ivp["loose"]:
        row("loosest RK45 rtol with peaks within 0.1 %", f"{ivp['loose']['rtol']:.0e}")
        row("  its wall time", f"{ivp['loose']['wall']:.2f}", "s")
        row("  built-in RK4 wall time", f"{ivp['loose']['rk4_wall']:.3f}", "s")
        row("  its rhs calls", f"{ivp['loose']['nfev']}")
        row("  speed-up of the built-in RK4 over it", f"{ivp['loose_speedup']:.0f}", "x")

    whole, parts = step_parts(paper, repeats)
    print(
        f"\nOne RK4 step of the paper case by part (best of {2 * repeats}, each part timed alone)"
    )
    row("whole step (kernel.rk4, peaks only)", f"{whole:.2f}", "us")
    for label, value in parts.items():
        row(f"  {label}", f"{value:.2f}", f"us ({value / whole:.0%})")
    row(
        "  sum of the parts (the rest: stage updates, loop; parts overlap)",
        f"{sum(parts.values()):.2f}",
        "us",
    )

    eight = tt.with_overrides(paper, {"cars": 8})
    wall8 = timed(lambda: tt.simulate(eight, history=False), repeats)
    res8 = tt.simulate(eight, history=False)
    print("\nEight cars")
    row("wall time", f"{wall8:.3f}", "s")
    row("DOFs", f"{res8.info['dofs']}")
    row("steps", f"{res8.steps}")

    scan_repeats = 1 if args.quick else 3
    cars = scan(scan_base, "cars", [1, 2, 4, 8, 16], scan_repeats)
    print_scan(f"Cost against cars ({scan_base.duration:g} s passages)", cars)
    modes = scan(scan_base, "modes", [4, 8, 16, 32, 64], scan_repeats)
    print_scan(f"Cost against modes per beam ({scan_base.duration:g} s passages)", modes)

    print("\nFresh interpreter (numba cache present)")
    single = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    for label, env in (("default BLAS threads", None), ("BLAS on one thread", single)):
        fc = first_call(env)
        row(f"whole process, import + first passage ({label})", f"{fc['process']:.2f}", "s")
        row("  of which import ttbis_core", f"{fc['import']:.2f}", "s")
        row("  of which first tt.simulate(load_case('paper'))", f"{fc['first_simulate']:.2f}", "s")

    print("\nMemory (a fresh process; peak resident set, VmHWM)")
    row("peak resident set after import", f"{mem['import_kib']:.0f}", "MiB")
    row("peak resident set after a 0.01 s warm-up passage", f"{mem['before_kib']:.0f}", "MiB")
    row("peak resident set after a 10 s passage", f"{mem['after_kib']:.0f}", "MiB")
    row("getrusage ru_maxrss of that process", f"{mem['maxrss_kib']:.0f}", "MiB")
    row("history rows stored", f"{mem['rows']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
