"""The train on the discrete track: coupled vehicle and line, integrated by Newmark.

:class:`~ttbis_core.coupled.system.CoupledSystem` assembles the line of
:mod:`ttbis_core.line` and the vehicle of the paper's model, with the wheels on the rails for
the whole run; :func:`integrate` runs the compiled Newmark loop of
:mod:`ttbis_core.coupled.stepper` (the line's matrix factored once, the moving wheels as a
low-rank update). :func:`ttbis_core.simulate` calls it when ``track.model = "discrete"``.
The rails' vertical profiles act on the flexible rails; their lateral profiles (standard
spectra, measured profiles) on laterally rigid rails, through each wheel's lateral spring,
or through its creep and gravitational forces with ``contact.lateral = "creep"`` (whose
non-symmetric vehicle the step factors by LU); above the creep model's linear critical
speed a run warns (:class:`~ttbis_core.errors.HuntingWarning`), as on the paper's track.
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING

import numpy as np

from ..cache import ResultCache
from ..errors import DivergenceError, HuntingWarning, ParameterError
from ..limits import MEMORY_SHARE, TooLargeError, available_memory, budget
from ..registry import model_part
from . import band, stepper
from . import hertz as hertz_mod
from .scheme import check_vehicle_step
from .system import START_MARGIN, CoupledSystem, start_position

if TYPE_CHECKING:
    from ..params import Scenario

__all__ = [
    "START_MARGIN",
    "CoupledSystem",
    "applies",
    "coupled_system",
    "free_line",
    "integrate",
    "start_position",
]

#: the line's longest step, over the run's, once every wheel is far beyond its end (it
#: vibrates freely, uncoupled; :func:`free_line`), and its longest step in seconds: the
#: step measured (the case discrete run for 2 s at ratio 5, 5e-4 s: the girder
#: acceleration, whose free vibration is 58 % of its peak, within 0.058 % of its peak of the
#: run at 1e-4 s; the viaduct's 10 s passage within 0.025 %; tests/test_free_line.py)
FREE_LINE_RATIO = 5
FREE_LINE_STEP = 5e-4  # s

#: rows kept of the Hertz contacts' losses (a run with more counts them all)
LOSS_ROWS = 10_000

#: assembled coupled systems by scenario, bounded in bytes
SYSTEMS = ResultCache(256 * 2**20, name="coupled systems")


def applies(scenario: Scenario) -> bool:
    """Whether the scenario runs on the discrete track (``track.model = "discrete"``).

    Parameters
    ----------
    scenario : Scenario
        The scenario.

    Returns
    -------
    bool
        True when its track model is the discrete one.
    """
    part = model_part(scenario) if scenario.track is not None else None
    return part is not None and part.kind == "discrete"


def coupled_system(scenario: Scenario) -> CoupledSystem:
    """The assembled coupled system of a scenario (cached per scenario).

    Parameters
    ----------
    scenario : Scenario
        On the discrete track.

    Returns
    -------
    CoupledSystem
        The same object for an equal scenario while it is cached.
    """
    return SYSTEMS.get(scenario, lambda: CoupledSystem(scenario))


def _check_memory(system, nsteps, every, window):
    """Refuse a run whose history and inverse's window would not fit in memory."""
    rows = nsteps // every + 1
    need = 8 * rows * len(system.outputs) + 8 * window
    usable = MEMORY_SHARE * available_memory()
    if need > usable:
        raise TooLargeError(
            f"the discrete-track run needs about {need / 2**30:.3g} GiB for its history "
            f"({rows} rows x {len(system.outputs)} channels), {usable / 2**30:.3g} GiB are "
            "usable; raise output_every, shorten duration or run with history=False"
        )


#: estimated seconds per unit of work of a step (an operation of a banded solve or a sparse
#: product): 0.18-0.21 ns measured on the case discrete with the generated solve (27-71 us
#: a step at 1-4 elements per spacing), with a margin for a loaded machine
SECONDS_PER_OPERATION = 0.5e-9


def estimated_seconds(ops: stepper.Operators, nsteps: int) -> float:
    """Estimated seconds of the compiled loop: banded solves and sparse products per step.

    Parameters
    ----------
    ops : Operators
        The step's operators.
    nsteps : int
        Steps.

    Returns
    -------
    float
        ``nsteps * (4 n b + 4 nnz(M) + 4 nnz(C)) *`` :data:`SECONDS_PER_OPERATION`.
    """
    n, b1 = ops.line_factor.shape
    work = 4 * n * b1 + 4 * (ops.m_data.size + ops.c_data.size)
    return nsteps * work * SECONDS_PER_OPERATION


def free_line(system, ops, mesh, wheels, nsteps, every, ratio=None) -> stepper.FreeLine:
    """When the line may take its own, longer step: every wheel far beyond its end.

    A wheel is uncoupled from the line once it is past the line's end by the continuation's
    tabulated bays (:func:`ttbis_core.coupled.stepper.beyond`), some 24 m: by then the
    track's ringing at its pads' and ballast's frequencies (200-800 Hz), which a longer
    step would not resolve, has died out, and what is left is mostly the girders' own
    vibration. The free phase starts at the first stored step after the last wheel gets
    there; its ratio is the largest divisor of ``every`` up to ``ratio`` whose step is at
    most :data:`FREE_LINE_STEP`, so that every stored step is one of the line's steps
    (:class:`~ttbis_core.coupled.stepper.FreeLine`). There is none where the rails end on
    rigid ground (``track.rail_ends`` hinged or clamped): a wheel leaves the line there
    at once, with the track still ringing.

    Parameters
    ----------
    system : CoupledSystem
        The system (for the line's factor at the longer step).
    ops, mesh, wheels : Operators, Mesh, Wheels
        From :meth:`CoupledSystem.operators`.
    nsteps : int
        Steps of the run.
    every : int
        The history's stride (``nsteps + 1`` without a history).
    ratio : int, optional
        The longest line step over ``dt`` (default :data:`FREE_LINE_RATIO`; 1: no free
        phase).

    Returns
    -------
    FreeLine
        ``start`` past ``nsteps`` when the line never comes free.

    Raises
    ------
    ParameterError
        For a ``ratio`` that is not a whole number of at least 1.
    """
    if ratio is None:
        ratio = FREE_LINE_RATIO
    elif isinstance(ratio, bool) or int(ratio) != ratio or ratio < 1:
        raise ParameterError(f"free_ratio = {ratio!r}: a whole number of at least 1 (1: none)")
    ratio = int(ratio)
    never = stepper.FreeLine(nsteps + 1, nsteps + 1, 1, ops.line_scaled, ops.line_packed)
    stored = every <= nsteps  # else only the first step is stored
    fits = [d for d in range(1, ratio + 1) if d * ops.dt <= FREE_LINE_STEP * (1 + 1e-9)]
    fits = [d for d in fits if not stored or every % d == 0]
    ratio = max(fits, default=1)
    if ratio <= 1 or ops.speed <= 0.0 or wheels.x0.size == 0 or mesh.beyond_per_bay == 0:
        return never
    reach = mesh.beyond_transfer.shape[1] * mesh.beyond_length[1]  # the tabulated bays
    t_far = (mesh.x[-1] + reach - wheels.x0.min()) / ops.speed
    first = math.ceil(t_far / ops.dt) + 1
    start = math.ceil(first / every) * every if stored else first
    stop = start + (nsteps - start) // ratio * ratio
    if start >= nsteps or stop <= start:
        return never
    scaled = band.scaled_factor(system.line_factor(ratio * ops.dt))
    packed = band.pack(scaled, ops.line_split, ops.line_regions)
    return stepper.FreeLine(start, stop, ratio, scaled, packed)


def _check_time(ops, nsteps, max_seconds):
    """Refuse a run whose estimated time exceeds the budget (:func:`ttbis_core.limits.budget`)."""
    seconds, limit = estimated_seconds(ops, nsteps), budget(max_seconds)
    if seconds > limit:
        raise TooLargeError(
            f"the discrete-track run would take about {seconds:.3g} s ({nsteps} steps of "
            f"{ops.line_factor.shape[0]} line DOFs), more than the budget of {limit:.3g} s; "
            "shorten duration, raise dt or lower track.elements_per_spacing, or raise "
            "max_seconds (or $TTBIS_MAX_SECONDS)"
        )


def integrate(
    scenario: Scenario,
    history: bool = True,
    system: CoupledSystem | None = None,
    max_seconds: float | None = None,
    free_ratio: int | None = None,
):
    """Run the compiled Newmark loop of the coupled system.

    Parameters
    ----------
    scenario : Scenario
        On the discrete track; its ``dt``, ``duration`` and ``output_every``.
    history : bool
        Store the history every ``output_every`` steps (else the peaks only).
    system : CoupledSystem, optional
        An assembled system to run (default :func:`coupled_system` of the scenario).
    max_seconds : float, optional
        Budget of estimated seconds (default :func:`ttbis_core.limits.budget`).
    free_ratio : int, optional
        The line's longest step over ``dt`` once it vibrates freely (:func:`free_line`;
        default :data:`FREE_LINE_RATIO`, 1 for none).

    Returns
    -------
    tuple
        ``(system, (Y, peak, peak_time, (minimum, minimum_time), steps, every), info)``:
        the system, the outputs as :func:`ttbis_core.simulate.integrate` returns them, and
        ``info`` (``growth_rate``: :attr:`CoupledSystem.growth_rate`, ``dofs``,
        ``estimated_seconds``, ``window``, ``columns`` solved, ``x_start``, ``t_leave``,
        ``free_line``: the line's free phase's ``start`` and ``stop`` (s) and ``ratio``, or
        None).

    Warns
    -----
    HuntingWarning
        With the creep forces above the linear critical speed (a lateral mode grows).

    Raises
    ------
    UnstableTimeStepError
        When ``dt`` is beyond the stability of the vehicle's scheme
        (:func:`ttbis_core.coupled.scheme.check_vehicle_step`).
    DivergenceError
        When an output becomes NaN or infinite.
    TooLargeError
        When the history would not fit in memory or the run not in the budget.
    """
    sc = scenario
    system = coupled_system(sc) if system is None else system
    nsteps = max(math.ceil(sc.duration / sc.dt - 1e-9), 1)
    every = sc.output_every if history else nsteps + 1
    check_vehicle_step(system, sc.dt)
    ops, mesh, wheels = system.operators(sc.dt)
    rail = int(np.count_nonzero(mesh.rail_index >= 0))
    _check_memory(system, nsteps, every, rail * (2 * mesh.window + 1))
    _check_time(ops, nsteps, max_seconds)
    store = np.zeros((rail, 2 * mesh.window + 1))
    losses, loss_count = np.full((LOSS_ROWS, 3), np.nan), np.zeros(1, dtype=np.int64)
    free = free_line(system, ops, mesh, wheels, nsteps, every, free_ratio)
    out = stepper.run(
        system.y0,
        system.v0,
        system.a0,
        nsteps,
        every,
        mesh,
        wheels,
        ops,
        system.profile,
        system.probes,
        system.extras,
        system.x_start,
        len(system.outputs),
        store,
        losses,
        loss_count,
        free,
    )
    (Y, peak, tpeak, low, tlow, last), status, step, columns = out
    if status == stepper.STATUS_NEWTON:
        raise DivergenceError(
            f"the Hertz contact forces did not converge at t = {step * sc.dt:.6g} s (Newton, "
            f"{hertz_mod.MAX_ITERATIONS} iterations): the wheels' impact is too violent for "
            f"dt = {sc.dt:.4g} s; reduce dt"
        )
    if status != stepper.STATUS_OK:
        bad = [c.name for c, y in zip(system.outputs, last, strict=True) if not np.isfinite(y)]
        raise DivergenceError(
            f"the run diverged at t = {step * sc.dt:.6g} s: {', '.join(bad[:5])} "
            "became NaN or infinite; check the parameters"
        )
    growth = system.growth_rate
    if growth:
        warnings.warn(
            f"a mode grows (Re lambda = {growth:.3g} 1/s): speed {sc.speed:.4g} m/s is above "
            "the linear critical speed of the creep model (ttbis_core.stability."
            "critical_speed; the rails are laterally rigid, so it is the car's on rigid "
            "rails); its lateral motion grows without bound, as the model has no creep "
            "saturation and no flange contact",
            HuntingWarning,
            stacklevel=3,
        )
    info = {
        "growth_rate": growth,
        "dofs": system.n,
        "window": int(mesh.window),
        "columns": int(columns),
        "estimated_seconds": estimated_seconds(ops, nsteps),
        "x_start": float(system.x_start),
        "t_leave": float(system.t_leave),
        "free_line": None
        if free.start > nsteps
        else {"start": free.start * sc.dt, "stop": free.stop * sc.dt, "ratio": free.ratio},
        "losses": (losses[: min(int(loss_count[0]), LOSS_ROWS)], int(loss_count[0]))
        if system.hertz
        else None,
    }
    return system, (Y, peak, tpeak, (low, tlow), nsteps, every), info
