"""Time the HSLM-A envelope of a 20 m span: exact moving forces, interaction model, 3-D cars.

The envelope is the code's: the ten HSLM-A trains at 40-420 km/h in steps of 5 km/h (770
passages) over the ``hslm`` case's span (20 m, f1 = 5 Hz, modes up to max(30 Hz, 1.5 f1, f3) =
45 Hz, i.e. three). Three timings:

* moving forces, exact (:mod:`ttbis_core.moving_loads`): the whole envelope, mid-span, first
  call in this process (compiled code loaded from numba's cache) and the best of ``--repeat``
  calls; and the whole :func:`ttbis_core.assess.assess` (three points, static deflections,
  checks);
* the interaction model (``hslm`` case, ``vehicle.model = interaction``) and the 3-D cars
  (``hslm-3d`` case, if present): a sample of passages through the sweep, serially, the time
  per passage, and the envelope's time estimated as 770 passages on all cores (``--full`` runs
  the whole envelope instead);
* moving forces on the discrete track of the ``viaduct-hslm`` case (5 x 25 m, 100 m of
  approach each side; ``assess --model moving-force-track``): HSLM-A1 and A10 at a sample of
  speeds, serially, at assess's own step (``assess.DECK_STEPS`` per period of the frequency
  limit) and at the track's 1e-4 s, and the 770-passage envelope estimated on all cores.

Run as ``python benchmarks/bench_eurocode.py [--repeat 5] [--sample 6] [--cars 8] [--full]``.
"""

import argparse
import os
import time
import warnings

import numpy as np

from ttbis_core import load_case, load_trains, moving_loads
from ttbis_core.assess import assess
from ttbis_core.cases import CASES
from ttbis_core.sweep import sweep

SPEEDS_KMH = np.arange(40.0, 421.0, 5.0)


def parse_args(argv=None):
    """Command-line options."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="calls of the fast envelope")
    parser.add_argument("--sample", type=int, default=6, help="passages timed per slow model")
    parser.add_argument("--cars", type=int, default=8, help="3-D cars in the train")
    parser.add_argument("--full", action="store_true", help="run the slow envelopes whole")
    return parser.parse_args(argv)


def fast_envelope(repeat):
    """Seconds of the exact moving-force envelope: first call, best of ``repeat``."""
    scenario = load_case("hslm")
    span = scenario.bridge
    trains = [load_trains.get(n) for n in load_trains.names("HSLM-A")]
    times = []
    for _ in range(repeat + 1):
        start = time.perf_counter()
        table = moving_loads.envelope(span, trains, SPEEDS_KMH / 3.6, tail=scenario.after_exit)
        times.append(time.perf_counter() - start)
    return times[0], min(times[1:]), table


def whole_assessment(repeat):
    """Seconds of :func:`assess` on the same envelope, best of ``repeat``."""
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        result = assess(progress=False)
        best = min(best, time.perf_counter() - start)
    return best, result


def sampled(case, overrides, grid_name, sample, full):
    """Seconds per passage of a slow model (a sample run serially) and of its envelope."""
    base = load_case(case, overrides)
    speeds = list(SPEEDS_KMH / 3.6)
    if full:
        grid = {"speed": speeds}
        if grid_name:
            grid["train"] = load_trains.names("HSLM-A")
        start = time.perf_counter()
        sweep(base, grid, progress=True)
        return None, time.perf_counter() - start
    picks = [speeds[i] for i in np.linspace(0, len(speeds) - 1, sample).astype(int)]
    sweep(base, {"speed": picks[:1]}, map=1, progress=False)  # compile / load the kernels
    start = time.perf_counter()
    sweep(base, {"speed": picks}, map=1, progress=False)
    per_run = (time.perf_counter() - start) / len(picks)
    runs = len(speeds) * (10 if grid_name else 1)
    return per_run, per_run * runs / (os.cpu_count() or 1)


def on_the_track(sample):
    """Seconds per passage of moving forces on the viaduct's track: own step, then 1e-4 s."""
    speeds = ",".join(
        f"{v:g}" for v in SPEEDS_KMH[np.linspace(0, len(SPEEDS_KMH) - 1, sample).astype(int)]
    )
    out = []
    for overrides in ({}, {"dt": 1e-4, "output_every": 10}):
        assess(
            "viaduct-hslm",
            "HSLM-A1",
            "300",
            overrides,
            model="moving-force-track",
            map=1,
            progress=False,
        )
        start = time.perf_counter()
        a = assess(
            "viaduct-hslm",
            "HSLM-A1,HSLM-A10",
            speeds,
            overrides,
            model="moving-force-track",
            map=1,
            progress=False,
        )
        out.append(((time.perf_counter() - start) / len(a.envelope), a.info["notes"][0]))
    return out


def main(argv=None):
    """Run the timings and print them."""
    args = parse_args(argv)
    warnings.simplefilter("ignore")
    first, best, table = fast_envelope(args.repeat)
    print(f"moving forces, exact: 770 passages, first call {first:.3f} s, best {best:.3f} s")
    top = table.loc[table["peak.bridge.mid.acc"].idxmax()]
    print(
        f"  governing: {top['train']} at {top['speed_kmh']:.0f} km/h, "
        f"{top['peak.bridge.mid.acc']:.3f} m/s^2, {1e3 * top['peak.bridge.mid']:.3f} mm"
    )
    for (per_run, note), label in zip(
        on_the_track(args.sample), ("own step", "1e-4 s"), strict=True
    ):
        envelope = per_run * len(SPEEDS_KMH) * 10 / (os.cpu_count() or 1)
        print(
            f"moving forces on the viaduct's track, {label}: {per_run:.2f} s per passage "
            f"(serial, {2 * args.sample} sampled); 770 passages on {os.cpu_count()} cores: "
            f"about {envelope:.0f} s (estimated); {note.split(':')[0]}"
        )
    seconds, result = whole_assessment(args.repeat)
    print(f"assess (3 points, static, checks): best {seconds:.3f} s")
    cores = os.cpu_count() or 1
    slow = [("interaction model", "hslm", {"vehicle.model": "interaction"}, True)]
    if "hslm-3d" in CASES:
        slow.append((f"3-D cars ({args.cars})", "hslm-3d", {"cars": args.cars}, False))
    else:
        print("3-D cars: no hslm-3d case in this checkout, not timed")
    for label, case, overrides, trains in slow:
        per_run, envelope = sampled(case, overrides, trains, args.sample, args.full)
        if per_run is None:
            print(f"{label}: whole envelope on {cores} cores {envelope:.1f} s")
        else:
            runs = len(SPEEDS_KMH) * (10 if trains else 1)
            print(
                f"{label}: {per_run:.3f} s per passage (serial, {args.sample} sampled); "
                f"{runs} passages on {cores} cores: about {envelope:.0f} s (estimated)"
            )


if __name__ == "__main__":
    main()
