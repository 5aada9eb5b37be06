"""Running a passage and collecting its results."""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from . import kernel, limits
from .errors import AccuracyWarning, ContactLossWarning, DivergenceError, UnstableTimeStepError
from .model import assemble


@dataclass
class Result:
    """One passage: its history (a DataFrame indexed by time) and its peaks.

    The peaks are tracked by the integrator at every step, so they do not
    depend on how sparsely the history is stored.
    """

    scenario: object
    frame: pd.DataFrame
    peak: pd.Series
    peak_time: pd.Series
    steps: int
    wall_time: float
    info: dict = field(default_factory=dict)
    minimum: pd.Series = None

    def peaks(self):
        """Maximum absolute value of every output over the run (full time resolution)."""
        return self.peak.copy()

    def minima(self):
        """Smallest (signed) value of every output over the run."""
        return self.minimum.copy()

    def peak_times(self):
        """Time (s) at which each output reached its peak."""
        return self.peak_time.copy()


def _warn_contact_loss(system, minimum, when):
    """Warn when a wheel-rail force went tensile: the wheel would have lifted off."""
    names = [c.name for c in system.contacts if not c.fixed_force and c.k > 0]
    if not names or not system.scenario.gravity:
        return False
    low = minimum[names]
    if not (low < 0).any():
        return False
    worst = low.idxmin()
    contact = next(c for c in system.contacts if c.name == worst)
    sc = system.scenario
    x = contact.x0 + sc.speed * when[worst]
    cause = ""
    if min(abs(x), abs(x - sc.bridge.length)) < 2.0 * sc.speed * sc.dt + 0.5:
        cause = (
            " just after crossing a bridge end, where the simply supported rail meets the rigid"
            " approach with a slope discontinuity (a limitation of the model, as in the paper)"
        )
    warnings.warn(
        f"{worst} went tensile (min {low[worst]:.4g} N at t = {when[worst]:.4g} s, x = {x:.4g} m)"
        f"{cause}: the wheel would lift off, which the linear contact model does not represent",
        ContactLossWarning,
        stacklevel=3,
    )
    return True


def _steps(sc):
    n = int(np.ceil(sc.duration / sc.dt - 1e-9))
    return max(n, 1)


def check_time_step(system):
    """Refuse a ``dt`` beyond RK4's stability limit, saying which ``dt`` would do."""
    sc = system.scenario
    if sc.method != "rk4":
        return
    limit = system.rk4_limit
    if sc.dt > limit:
        f = system.highest_frequency / (2 * np.pi)
        raise UnstableTimeStepError(
            f"dt = {sc.dt:.4g} s is beyond the RK4 stability limit of this system "
            f"({limit:.4g} s, set by its highest eigenfrequency {f:.4g} Hz); "
            f"use dt <= {limit:.3g} s or method = 'newmark'"
        )


def check_accuracy(system):
    """Warn when a stable ``dt`` is too coarse for converged outputs; return the bound.

    The bound is :attr:`System.accuracy_limit` (RK4 only; None when not estimated).
    """
    sc = system.scenario
    if sc.method != "rk4":
        return None
    bound = system.accuracy_limit
    if bound is not None and sc.dt > bound * (1.0 + 1e-9):
        warnings.warn(
            f"dt = {sc.dt:.4g} s is stable but coarser than the {bound:.3g} s this system needs "
            "for converged high-frequency outputs (accelerations, contact forces and rail "
            f"channels may be off by more than 0.5 % of their peaks); use dt <= {bound:.3g} s",
            AccuracyWarning,
            stacklevel=3,
        )
    return bound


def integrate(system, history=True):
    """Run the compiled integrator; returns the raw arrays and the number of steps."""
    sc = system.scenario
    nsteps = _steps(sc)
    every = sc.output_every if history else nsteps + 1
    nchan = len(system.channels)
    args = (system._sys, system._contacts, system._prof)
    if sc.method == "rk4":
        out = kernel.rk4(system.x0, sc.dt, nsteps, every, *args, system._probes, nchan)
    else:
        out = kernel.newmark(
            system.x0,
            sc.dt,
            nsteps,
            every,
            system._sys,
            system._dense,
            system.mass,
            system._contacts,
            system._prof,
            system._probes,
            nchan,
        )
    (Y, peak, tpeak, low, tlow, last), status, step = out
    if status != kernel.STATUS_OK:
        bad = [name for name, y in zip(system.channels, last, strict=True) if not np.isfinite(y)]
        raise DivergenceError(
            f"the run diverged at t = {step * sc.dt:.6g} s: {', '.join(bad[:5])} "
            f"became NaN or infinite; reduce dt (now {sc.dt:.4g} s) or check the parameters"
        )
    return Y, peak, tpeak, (low, tlow), nsteps, every


def simulate(scenario, history=True, max_seconds=None):
    """Simulate one passage.

    Parameters
    ----------
    scenario : Scenario
        From :func:`ttbis_core.load_case`; its ``method`` selects RK4 or Newmark.
    history : bool
        Keep the time history (every ``output_every``-th step). With False only
        the peaks are returned, which keeps sweeps small.
    max_seconds : float, optional
        Budget of estimated seconds (default :func:`ttbis_core.limits.budget`).

    Returns
    -------
    Result

    Raises
    ------
    ttbis_core.limits.TooLargeError
        Before anything is allocated, when the run would not fit in the available
        memory or in the budget (:func:`ttbis_core.limits.check`).
    """
    start = time.perf_counter()
    estimate = limits.check(scenario, history, max_seconds)
    system = assemble(scenario)
    check_time_step(system)
    accuracy_dt = check_accuracy(system)
    Y, peak, tpeak, (low, tlow), nsteps, every = integrate(system, history)
    names = system.channels
    if history:
        t = np.arange(Y.shape[0]) * every * scenario.dt
        frame = pd.DataFrame(Y, index=pd.Index(t, name="time"), columns=names, copy=False)
    else:
        frame = pd.DataFrame(columns=names, index=pd.Index([], name="time"), dtype=float)
    wall = time.perf_counter() - start
    info = {
        "estimate": estimate,
        "dofs": system.n,
        "rk4_limit": system.rk4_limit if scenario.method == "rk4" else None,
        "accuracy_dt": accuracy_dt,
        "converged": None
        if accuracy_dt is None
        else bool(scenario.dt <= accuracy_dt * 1.000000001),
    }
    minimum = pd.Series(low, index=names, name="minimum")
    info["contact_loss"] = _warn_contact_loss(system, minimum, pd.Series(tlow, index=names))
    return Result(
        scenario,
        frame,
        pd.Series(peak, index=names, name="peak"),
        pd.Series(tpeak, index=names, name="time"),
        nsteps,
        wall,
        info,
        minimum,
    )
