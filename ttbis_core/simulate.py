"""Running a passage and collecting its results; the caches of results.

:func:`simulate` runs one passage and returns an immutable :class:`Result`. A
:class:`ResultCache` keeps computed results up to a bound in bytes (the panels of
:mod:`ttbis_core.widgets` and the studies of :mod:`ttbis_core.studies` each own one);
:func:`clear_caches` empties every cache of the package.
"""

from __future__ import annotations

import functools
import math
import sys
import time
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from scipy import sparse
from scipy.sparse import csgraph

from . import coupled, kernel, limits
from .cache import _CACHES, ResultCache, cache_sizes, nbytes  # noqa: F401 (public here too)
from .coupled.scheme import frequency_error
from .errors import (
    AccuracyWarning,
    ContactLossWarning,
    DivergenceError,
    HuntingWarning,
    UnstableTimeStepError,
)
from .model import Channel, assemble
from .params import VEHICLE_BETA

if TYPE_CHECKING:
    from .indices import RunningQuality
    from .model import System
    from .params import Scenario


def _snapshot(data):
    """A copy of a DataFrame or Series that later changes of ``data`` cannot reach.

    With pandas' copy-on-write (pandas 3) a shallow copy is such a copy and costs
    nothing; without it the data are copied.
    """
    if data is None:
        return None
    return data.copy(deep=not _COPY_ON_WRITE)


_COPY_ON_WRITE = int(pd.__version__.split(".")[0]) >= 3 or bool(
    getattr(pd.options.mode, "copy_on_write", False) is True
)


@dataclass(frozen=True, eq=False, init=False, repr=False)
class Result:
    """One passage: its history (a DataFrame indexed by time), its peaks and its outputs.

    A result is immutable: its attributes cannot be set, :attr:`frame` and the peak
    series are handed out as copies (changing them leaves the result as it was) and
    :attr:`info` is a read-only mapping. The peaks are tracked by the integrator at
    every step, so they do not depend on how sparsely the history is stored.

    Parameters
    ----------
    scenario : Scenario
        The scenario that was run.
    frame : pandas.DataFrame
        The history, one column per output channel, indexed by time (s).
    peak : pandas.Series
        Largest ``|value|`` of every channel over every step.
    peak_time : pandas.Series
        Time (s) of each peak.
    steps : int
        Number of time steps taken.
    wall_time : float
        Seconds the run took.
    info : mapping, optional
        What else the run found out (``estimate``, ``dofs``, ``rk4_limit``,
        ``accuracy_dt``, ``converged``, ``contact_loss``); stored as a read-only copy.
    minimum : pandas.Series, optional
        Smallest (signed) value of every channel over every step.
    outputs : sequence of Channel, optional
        The declaration (name, unit, label, quantity) of every column of ``frame``, in
        the same order (:attr:`ttbis_core.System.outputs`).

    Attributes
    ----------
    scenario : Scenario
        The scenario that was run.
    steps : int
        Number of time steps taken.
    wall_time : float
        Seconds the run took.
    outputs : tuple of Channel
        The declarations of the output channels, in the order of the frame's columns.
    """

    scenario: object
    steps: int
    wall_time: float
    outputs: tuple[Channel, ...]
    _frame: pd.DataFrame = field(repr=False)
    _peak: pd.Series = field(repr=False)
    _peak_time: pd.Series = field(repr=False)
    _minimum: pd.Series | None = field(repr=False)
    _info: Mapping = field(repr=False)

    def __init__(
        self,
        scenario: object,
        frame: pd.DataFrame,
        peak: pd.Series,
        peak_time: pd.Series,
        steps: int,
        wall_time: float,
        info: Mapping | None = None,
        minimum: pd.Series | None = None,
        outputs: Iterable[Channel] = (),
    ) -> None:
        put = functools.partial(object.__setattr__, self)
        put("scenario", scenario)
        put("steps", int(steps))
        put("wall_time", float(wall_time))
        put("outputs", tuple(outputs))
        put("_frame", _snapshot(frame))
        put("_peak", _snapshot(peak))
        put("_peak_time", _snapshot(peak_time))
        put("_minimum", _snapshot(minimum))
        put("_info", MappingProxyType(dict(info or {})))

    def __reduce__(self):
        """Pickle through the constructor (the read-only mapping does not pickle)."""
        args = (self.scenario, self._frame, self._peak, self._peak_time, self.steps)
        rest = (self.wall_time, dict(self._info), self._minimum, self.outputs)
        return (type(self), args + rest)

    def __repr__(self) -> str:
        """A one-line summary: case, steps, history rows and channels."""
        case = getattr(self.scenario, "case", "")
        rows, columns = self._frame.shape
        return f"Result(case={case!r}, steps={self.steps}, rows={rows}, channels={columns})"

    @property
    def frame(self) -> pd.DataFrame:
        """The history, a DataFrame indexed by time (s): a copy, changing it changes nothing."""
        return _snapshot(self._frame)

    @property
    def peak(self) -> pd.Series:
        """Largest ``|value|`` of every output over the run (a copy)."""
        return _snapshot(self._peak)

    @property
    def peak_time(self) -> pd.Series:
        """Time (s) of the peak of every output (a copy)."""
        return _snapshot(self._peak_time)

    @property
    def minimum(self) -> pd.Series | None:
        """Smallest (signed) value of every output over the run (a copy), or None."""
        return _snapshot(self._minimum)

    @property
    def info(self) -> Mapping:
        """What else the run found out, read-only (``result.info["converged"]``...)."""
        return self._info

    @property
    def nbytes(self) -> int:
        """Estimated memory of the result (bytes): its frame's and its series' ``memory_usage``."""
        size = int(self._frame.memory_usage(index=True, deep=False).sum())
        for series in (self._peak, self._peak_time, self._minimum):
            if series is not None:
                size += int(series.memory_usage(index=True, deep=False))
        return size

    def peaks(self) -> pd.Series:
        """Maximum absolute value of every output over the run (full time resolution).

        Returns
        -------
        pandas.Series
            A copy, indexed by output name.
        """
        return self._peak.copy()

    def minima(self) -> pd.Series:
        """Smallest (signed) value of every output over the run.

        Returns
        -------
        pandas.Series
            A copy, indexed by output name.
        """
        return self._minimum.copy()

    def peak_times(self) -> pd.Series:
        """Time (s) at which each output reached its peak.

        Returns
        -------
        pandas.Series
            A copy, indexed by output name.
        """
        return self._peak_time.copy()

    def indices(self, quality: RunningQuality | None = None) -> pd.DataFrame:
        """The ride comfort and running safety indices of the passage.

        Parameters
        ----------
        quality : RunningQuality, optional
            Where and how to evaluate them (floor height, windows, limits); the built-in
            ``data/quality.toml`` by default.

        Returns
        -------
        pandas.DataFrame
            Indexed by ``(index, position)``, columns ``value``, ``unit``, ``limit``,
            ``verdict``, ``source`` (see :mod:`ttbis_core.indices`); an index that cannot
            be computed is ``not available`` with the reason in ``source``.
        """
        from .indices import indices

        return indices(self, quality)

    def output(self, name: str) -> Channel:
        """The declaration of the output channel ``name``.

        Parameters
        ----------
        name : str
            A column of :attr:`frame` (``car0.bounce``, ``bridge.right.mid.acc``...).

        Returns
        -------
        Channel
            Its name, unit, label and quantity.

        Raises
        ------
        KeyError
            When the run has no such channel.
        """
        for channel in self.outputs:
            if channel.name == name:
                return channel
        raise KeyError(f"no output channel {name!r} in this result")


def _package_lru_caches():
    """Every ``functools.lru_cache`` defined at module level in a loaded module of the package."""
    package = __name__.rsplit(".", 1)[0]
    found = []
    for name, module in list(sys.modules.items()):
        if module is None or not (name == package or name.startswith(package + ".")):
            continue
        for obj in list(vars(module).values()):
            if callable(getattr(obj, "cache_clear", None)) and hasattr(obj, "cache_info"):
                if getattr(obj, "__module__", None) == name and obj not in found:
                    found.append(obj)
    return found


def clear_caches() -> None:
    """Empty every cache of the package.

    The caches:

    * every :class:`ResultCache`: each interactive panel's
      (:class:`ttbis_core.widgets.Panel`) and the studies' passages
      (:data:`ttbis_core.studies.RUNS`);
    * :data:`ttbis_core.model.SYSTEMS`, the assembled systems (a :class:`ResultCache`);
    * ``ttbis_core.model._STABILITY``, the stability and accuracy limits per configuration
      (a :class:`ResultCache`);
    * ``ttbis_core.model._blas_pools``'s ``lru_cache`` of the BLAS thread pools;
    * ``ttbis_core.limits._unit``'s ``lru_cache`` of the sizes of one vehicle unit;
    * ``ttbis_core.irregularity._GRIDS``, the sampled irregularity profiles (a
      :class:`ResultCache`);
    * any other module-level ``functools.lru_cache`` of a loaded module of the package.

    Numba's compiled kernels (on disk, in ``__pycache__``) are not caches of results and
    stay.
    """
    from . import irregularity, model

    for cache in list(_CACHES):
        cache.clear()
    for lru in [model._blas_pools, limits._unit, *_package_lru_caches()]:
        clear = getattr(lru, "cache_clear", None)
        if clear is not None:
            clear()
    for store in (getattr(model, "_STABILITY", None), getattr(irregularity, "_GRIDS", None)):
        if store is not None:
            store.clear()


def _warn_contact_loss(system, minimum, when):
    """Warn when a wheel-rail force went tensile: the wheel would have lifted off.

    Returns the warning's message, or None when no contact went tensile.
    """
    names = [c.name for c in system.contacts if not c.fixed_force and c.k > 0]
    if not names or not system.scenario.gravity:
        return None
    low = minimum[names]
    if not (low < 0).any():
        return None
    worst = low.idxmin()
    contact = next(c for c in system.contacts if c.name == worst)
    sc = system.scenario
    x = contact.x0 + sc.speed * when[worst]
    cause = ""
    near_end = min(abs(x), abs(x - sc.bridge.length)) < 2.0 * sc.speed * sc.dt + 0.5
    if near_end and getattr(system, "rigid_approaches", True):
        cause = (
            " just after crossing a bridge end, where the simply supported rail meets the rigid"
            " approach with a slope discontinuity (a limitation of the model, as in the paper)"
        )
    message = (
        f"{worst} went tensile (min {low[worst]:.4g} N at t = {when[worst]:.4g} s, x = {x:.4g} m)"
        f"{cause}: the wheel would lift off, which the linear contact model does not represent"
    )
    warnings.warn(message, ContactLossWarning, stacklevel=3)
    return message


def _steps(sc):
    n = int(np.ceil(sc.duration / sc.dt - 1e-9))
    return max(n, 1)


def check_time_step(system: System) -> None:
    """Refuse a ``dt`` beyond RK4's stability limit, saying which ``dt`` would do.

    Parameters
    ----------
    system : System
        The assembled scenario (Newmark runs are not checked).

    Raises
    ------
    UnstableTimeStepError
        When the scenario's ``dt`` exceeds :attr:`System.rk4_limit`.
    """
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


def check_accuracy(system: System) -> float | None:
    """Warn when a stable ``dt`` is too coarse for converged outputs; return the bound.

    Parameters
    ----------
    system : System
        The assembled scenario.

    Returns
    -------
    float or None
        :attr:`System.accuracy_limit` (RK4 only; None when not estimated). An
        :class:`~ttbis_core.errors.AccuracyWarning` is issued when ``dt`` exceeds it.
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


#: the discrete track's convergence study (tests/test_discrete_physics.py, README): at
#: 300 km/h and dt = 1e-4 s, 72 steps per sleeper passing, every reported channel within
#: 0.26 % of its peak of a run at dt / 4 (0.61 % at 2e-4 s)
DISCRETE_STEP = 1e-4  # s
DISCRETE_STEPS_PER_SLEEPER = 72
#: the step at which a wheel's landing after a lift-off converges on the discrete track
#: (tests/test_discrete_hertz.py: a 1.5 mm weld at 300 km/h, peak contact force within
#: 0.011 % of dt / 2; 1.9 % off at 1e-4 s)
DISCRETE_IMPACT_STEP = 5e-5  # s


#: Timoshenko rails: the element's own shear flexibility under a wheel, up to
#: ``l / (4 kGA)`` at mid-element and 0 at its nodes, varies as the wheel crosses each
#: element; over the wheel's contact flexibility ``1 / k`` it makes a mesh-made
#: excitation at ``v / l`` that converges only about as ``l^0.7`` (measured on the case
#: discrete, every channel against four times the elements, `converge`: the wheelset bounce
#: accelerations 5.4, 3.4 and 2.0 % of their peak off at 2, 4 and 8 elements per spacing
#: with kGA = 2.5e8 N, ratios 0.35, 0.18 and 0.089; 1.3 % at 2 elements with kGA = 1e9 N,
#: ratio 0.089). Below this ratio they would be within 0.5 % (extrapolated as ratio^0.7
#: from the finest mesh measured, not measured itself)
TIMOSHENKO_SHEAR_RATIO = 0.0125


#: the vehicle's lateral modes on the laterally rigid rails may be undamped (the case
#: discrete's wheelset yaw at 42.6 Hz: no primary longitudinal damping, spring contacts)
#: and ring through the whole run, while Newmark's period error, ``(omega dt)^2 / 12``,
#: drifts their phase by ``omega T (omega dt)^2 / 12`` over a ringing time ``T``. Measured
#: against dt / 4 (``converge``), the wheelsets' yaw accelerations were off by about 15 %
#: of their peak per radian of drift on the case discrete (0.20 % at 0.015 rad: 0.95 s at
#: 1e-4 s; 0.38 % at 0.026 rad: 1.6 s; 0.85 % at 0.057 rad: 1.6 s at 1.5e-4 s; 0.81 % at
#: 0.060 rad: 0.95 s at 2e-4 s) and 5 % per radian over the 8-car viaduct's 10 s (0.80 %
#: at 0.16 rad), all with the vehicle at the average acceleration. Above this drift the
#: run says it is not converged (0.5 % / 15 % per rad). Fox and Goodwin's scheme on the
#: vehicle, the default (:mod:`ttbis_core.coupled.scheme`), drifts by ``(omega dt)^4 / 480``
#: per radian instead: 1e-6 rad over 3 s at 1e-4 s
PHASE_DRIFT_LIMIT = 0.033  # rad
#: a vehicle mode is lateral when its sway and yaw DOFs hold this share of its shape
LATERAL_SHARE = 0.5


def lateral_phase_drift(system, dt: float, duration: float) -> tuple[float, float, float]:
    """Newmark's largest phase drift over a run of the vehicle's lateral modes.

    The rails are laterally rigid, so the lateral modes are those of the vehicle on rigid
    rails (the eigenvalues of :meth:`ttbis_core.model.System.state_matrix` at ``t = 0``,
    as :attr:`ttbis_core.coupled.CoupledSystem.growth_rate`, for each group of DOFs coupled
    to one another: a car, on rigid rails); a mode is lateral when its sway and yaw DOFs hold
    :data:`LATERAL_SHARE` of its shape. Each rings for ``T =
    min(duration, 1 / (zeta omega))`` and drifts by ``omega T`` times the relative error of
    its discrete frequency at the vehicle's Newmark ``beta``
    (:func:`ttbis_core.coupled.scheme.frequency_error`: ``(omega dt)^2 / 12`` for the
    average acceleration, ``(omega dt)^4 / 480`` for Fox and Goodwin's;
    :data:`PHASE_DRIFT_LIMIT`).

    Parameters
    ----------
    system : ttbis_core.coupled.CoupledSystem
        The assembled discrete-track system.
    dt : float
        Time step (s).
    duration : float
        Run time (s).

    Returns
    -------
    tuple of float
        ``(drift, frequency, zeta)``: the largest drift (rad), its mode's frequency (Hz)
        and damping ratio; ``(0, 0, 0)`` without lateral modes.
    """
    vehicle = system.vehicle
    A = vehicle.state_matrix(0.0)
    n = A.shape[0] // 2
    names = vehicle.names
    # the groups of DOFs coupled to one another (each car on rigid rails, each mode of the
    # structure): their modes are the whole system's, at a fraction of its eigenproblem
    coupled = sparse.csr_matrix((A[n:, :n] != 0) | (A[n:, n:] != 0))
    _, group = csgraph.connected_components(coupled, connection="weak")
    lateral_dof = np.array([name.endswith((".sway", ".yaw")) for name in names])
    omega, zeta = [], []
    for g in np.unique(group[lateral_dof]):
        dofs = np.flatnonzero(group == g)
        rows = np.r_[dofs, n + dofs]
        lam, shapes = np.linalg.eig(A[np.ix_(rows, rows)])
        lateral = lateral_dof[dofs]
        energy = np.abs(shapes[: len(dofs)]) ** 2
        share = energy[lateral].sum(axis=0) / np.maximum(energy.sum(axis=0), 1e-300)
        keep = (lam.imag > 0) & (share >= LATERAL_SHARE)
        omega.append(np.abs(lam[keep]))
        zeta.append(np.clip(-lam[keep].real / np.abs(lam[keep]), 0.0, None))
    omega, zeta = np.concatenate(omega or [np.zeros(0)]), np.concatenate(zeta or [np.zeros(0)])
    if omega.size == 0:
        return 0.0, 0.0, 0.0
    ring = np.minimum(duration, 1.0 / np.maximum(zeta * omega, 1e-300))
    beta = VEHICLE_BETA[system.scenario.track.vehicle_scheme]
    drift = omega * ring * frequency_error(omega * dt, beta)
    k = int(np.argmax(drift))
    return float(drift[k]), float(omega[k] / (2 * np.pi)), float(zeta[k])


def _check_lateral_drift(system, scenario, info):
    """Warn when an undamped lateral mode drifts in phase beyond the converged measure."""
    drift, frequency, zeta = lateral_phase_drift(system, scenario.dt, scenario.duration)
    info["lateral_phase_drift"] = drift
    if drift <= PHASE_DRIFT_LIMIT:
        return
    info["converged"] = False
    order = 2 if VEHICLE_BETA[scenario.track.vehicle_scheme] == 0.25 else 4  # of the error
    needed = scenario.dt * (PHASE_DRIFT_LIMIT / drift) ** (1.0 / order)
    warnings.warn(
        f"the vehicle's lateral mode at {frequency:.3g} Hz (damping ratio {zeta:.2g}) rings "
        f"through the run, and Newmark's period error drifts its phase by {drift:.2g} rad "
        f"(at most {PHASE_DRIFT_LIMIT:g} rad for converged channels; measured, about 5-15 % "
        "of the lateral accelerations' peaks per radian): the wheelsets' lateral "
        f"accelerations and forces may be off by more than 0.5 %; use dt <= {needed:.2g} s "
        "or a shorter run (info['lateral_phase_drift'])",
        AccuracyWarning,
        stacklevel=3,
    )


def timoshenko_shear_ratio(system) -> float:
    """The largest shear flexibility of a rail element under a wheel over its contact's.

    ``k l / (4 kGA)``: the shear part of the clamped element's flexibility at mid-element
    (:mod:`ttbis_core.coupled.bubble`) over the wheel's contact flexibility ``1 / k``, for
    the longest rail element and the stiffest contact; 0 for Euler-Bernoulli rails.

    Parameters
    ----------
    system : ttbis_core.coupled.CoupledSystem
        The assembled discrete-track system.

    Returns
    -------
    float
        The ratio (see :data:`TIMOSHENKO_SHEAR_RATIO`).
    """
    kGA = system.line.rail_shear_rigidity
    k = max((c.k for c in system.contacts), default=0.0)
    if not kGA or not k:
        return 0.0
    return float(k * np.max(np.diff(system.mesh_x)) / (4.0 * kGA))


def _check_rail_theory(system, info):
    """Warn when Timoshenko rails' elements are too long for converged wheel channels."""
    ratio = timoshenko_shear_ratio(system)
    info["timoshenko_shear_ratio"] = ratio
    if ratio <= TIMOSHENKO_SHEAR_RATIO:
        return
    info["converged"] = False
    spacing = system.scenario.track.spacing
    needed = math.ceil(ratio / TIMOSHENKO_SHEAR_RATIO * (spacing / np.max(np.diff(system.mesh_x))))
    warnings.warn(
        f"Timoshenko rails: the rail element's own shear flexibility under a wheel is "
        f"{ratio:.2g} of the contact's (at most {TIMOSHENKO_SHEAR_RATIO:g} for converged "
        "channels): it varies as the wheel crosses each element (0 at its nodes), a "
        "mesh-made excitation at v / element length, so the wheelset accelerations and "
        "contact forces converge only slowly with the mesh (measured: 5.4, 3.4 and 2.0 % "
        "of their peaks off at 2, 4 and 8 elements per "
        f"spacing with kGA = 2.5e8 N); about {needed} elements per spacing would be needed, "
        "or use track.rail_theory = 'euler-bernoulli'",
        AccuracyWarning,
        stacklevel=3,
    )


def _check_landing(scenario, losses, info):
    """Warn when Hertz wheels lifted off and landed at a step too coarse for the impact."""
    if losses is None or losses.empty or scenario.dt <= DISCRETE_IMPACT_STEP * 1.000000001:
        return
    info["converged"] = False
    warnings.warn(
        f"{len(losses)} loss(es) of contact: the wheels landed again at dt = {scenario.dt:.4g} "
        f"s, coarser than the {DISCRETE_IMPACT_STEP:g} s at which landing impacts were "
        "measured converged (the peak force 1.9 % off at 1e-4 s); rerun with "
        f"dt <= {DISCRETE_IMPACT_STEP:g} s for the impact forces",
        AccuracyWarning,
        stacklevel=3,
    )


def discrete_accuracy_step(scenario: Scenario) -> float:
    """The coarsest step the discrete track's convergence study supports for a scenario.

    Newmark is stable at any step, so nothing stops a coarse one; this bound is the
    measured one: ``min(1e-4 s, spacing / (72 v))`` (no more than the study's step, and at
    least its 72 steps per sleeper passing at higher speeds). It does not see the track's
    stiffness: measured on the case ``discrete`` (README), it holds for pads from 3e7 to
    1e10 N/m, ballast and subgrade 5 times stiffer, 55.6 to 100 m/s, with the train
    starting moving on with its static deflection (``track.start = "moving"``); started at
    rest, the start's kick broke it near pads of 1.2e9 N/m (0.60 %).

    Parameters
    ----------
    scenario : Scenario
        A scenario on the discrete track.

    Returns
    -------
    float
        The step (s).
    """
    passing = scenario.track.spacing / (DISCRETE_STEPS_PER_SLEEPER * scenario.speed)
    return min(DISCRETE_STEP, passing)


def _check_discrete_accuracy(scenario):
    """Warn when a discrete-track run's step is coarser than the measured convergence allows."""
    bound = discrete_accuracy_step(scenario)
    if scenario.dt > bound * (1.0 + 1e-9):
        warnings.warn(
            f"dt = {scenario.dt:.4g} s is coarser than the {bound:.3g} s at which the discrete "
            "track's channels were measured converged (within 0.5 % of their peaks; at most "
            "1e-4 s and 72 steps per sleeper passing): contact forces and accelerations may be "
            f"off, and a contact may go tensile from the step alone; use dt <= {bound:.3g} s",
            AccuracyWarning,
            stacklevel=3,
        )
    return bound


def line_end_crossings(system, duration: float) -> list[tuple[str, float, str]]:
    """The wheels that roll onto or off the discrete track's line during a run.

    Beyond the line's two ends the wheels ride rigid ground. A wheel that crosses an end
    meets the truncated line's stiffness step, a boundary of the model rather than of the
    track: its contact force and its wheelset's acceleration there are set by that step,
    and they converge with neither step nor mesh. Measured on the case ``discrete`` run for
    1.6 s (every wheel rolls off the hinged rails' end): contact forces up to 280 kN
    (128 kN on the line), a tensile -147 kN, and 3.1 % of their peak off at a quarter of the
    step; with ``track.rail_ends = "clamped"`` 227 kN and -78 kN, still 2.6 % off. With the
    default ``track.rail_ends = "track"`` the track goes on beyond the line
    (:mod:`ttbis_core.line.continuation`) and the same passage is converged (0.18 %): its
    crossings are listed and not warned of. Prescribed moving forces (load trains) have no
    contact stiffness and are not counted.

    Parameters
    ----------
    system : ttbis_core.coupled.CoupledSystem
        The assembled discrete-track scenario.
    duration : float
        Run time (s).

    Returns
    -------
    list of (str, float, str)
        ``(contact name, time (s), "onto" or "off")`` per crossing, in time order.
    """
    start, end = float(system.mesh_x[0]), float(system.mesh_x[-1])
    speed = system.scenario.speed
    crossings = []
    for contact in system.contacts:
        if not contact.e:  # a prescribed force: nothing to impact
            continue
        x0, x1 = contact.x0, contact.x0 + speed * duration
        for x, how in ((start, "onto"), (end, "off")):
            if x0 < x < x1:
                crossings.append((contact.name, float((x - x0) / speed), how))
    return sorted(crossings, key=lambda c: c[1])


def _check_line_ends(system, scenario, info):
    """Warn when wheels cross the line's ends; their forces there are the boundary's."""
    crossings = line_end_crossings(system, scenario.duration)
    info["line_end_crossings"] = crossings
    if not crossings or scenario.track.rail_ends == "track":  # the track goes on there
        return
    info["converged"] = False
    name, t, how = crossings[0]
    kinds = {c[2] for c in crossings}
    crossing = {"off": "rolls off the line onto", "onto": "rolls onto the line from"}
    what = crossing[how] if len(kinds) == 1 else "rolls onto or off the line, with"
    warnings.warn(
        f"{len(crossings)} time(s) a wheel {what} the rigid ground beyond its ends "
        f"(first {name}, {how} at t = {t:.3g} s): the contact forces and wheelset "
        "accelerations of those crossings are set by the truncated "
        "line, not by the track, and do not converge (info['line_end_crossings']); lengthen "
        "track.approach or shorten duration to keep every wheel on the line",
        AccuracyWarning,
        stacklevel=3,
    )


def check_growth(system: System) -> float | None:
    """Warn when the creep model's system has a growing mode (above its critical speed).

    The linear creep forces have no saturation and no flange contact: above the linear
    critical speed the lateral motion grows without bound, which no real wheelset does.

    Parameters
    ----------
    system : System
        The assembled scenario.

    Returns
    -------
    float or None
        The largest real part of the eigenvalues of the stability check (1/s) with
        ``contact.lateral = "creep"``, else None. A
        :class:`~ttbis_core.errors.HuntingWarning` is issued when it is positive.
    """
    lam = system._stability()[2]
    if not system.asymmetric or lam is None:
        return None
    worst = lam[np.argmax(lam.real)]
    if worst.real > 1e-9 * np.abs(lam).max():
        warnings.warn(
            f"a mode grows (Re lambda = {worst.real:.3g} 1/s at {abs(worst.imag) / 2 / np.pi:.3g}"
            f" Hz): speed {system.scenario.speed:.4g} m/s is above the linear critical speed of "
            "the creep model (ttbis_core.stability.critical_speed); its lateral motion grows "
            "without bound, as the model has no creep saturation and no flange contact",
            HuntingWarning,
            stacklevel=3,
        )
    return float(worst.real)


def integrate(system: System, history: bool = True) -> tuple:
    """Run the compiled integrator on an assembled system.

    Parameters
    ----------
    system : System
        The assembled scenario; its ``method`` selects RK4 or Newmark.
    history : bool
        Store the history every ``output_every`` steps (else the peaks only).

    Returns
    -------
    tuple
        ``(Y, peak, peak_time, (minimum, minimum_time), steps, every, losses)``: the stored
        history (rows by channel), the peaks and their times, the minima and their times
        (one value per channel of :attr:`System.channels`), the number of steps, the
        steps between stored rows and ``(losses, count)``, the contact losses of an RK4
        run (see :func:`contact_losses`; none for Newmark).

    Raises
    ------
    DivergenceError
        When a channel becomes NaN or infinite, naming the time and the channels.
    """
    sc = system.scenario
    nsteps = _steps(sc)
    every = sc.output_every if history else nsteps + 1
    nchan = len(system.channels)
    inputs = system.kernel_inputs(dense=sc.method != "rk4")
    args = (inputs.system, inputs.contacts, inputs.profile)
    losses, count = np.zeros((0, 3)), 0
    if sc.method == "rk4":
        *out, losses, count = kernel.rk4(
            system.x0, sc.dt, nsteps, every, *args, inputs.probes, nchan
        )
    else:
        out = kernel.newmark(
            system.x0,
            sc.dt,
            nsteps,
            every,
            inputs.system,
            inputs.dense,
            system.mass,
            inputs.contacts,
            inputs.profile,
            inputs.probes,
            nchan,
        )
    (Y, peak, tpeak, low, tlow, last), status, step = out
    if status != kernel.STATUS_OK:
        bad = [name for name, y in zip(system.channels, last, strict=True) if not np.isfinite(y)]
        raise DivergenceError(
            f"the run diverged at t = {step * sc.dt:.6g} s: {', '.join(bad[:5])} "
            f"became NaN or infinite; reduce dt (now {sc.dt:.4g} s) or check the parameters"
        )
    return Y, peak, tpeak, (low, tlow), nsteps, every, (losses, count)


def contact_losses(system: System, events: np.ndarray, count: int) -> pd.DataFrame:
    """The contact losses of a run as a table, one row per loss.

    Parameters
    ----------
    system : System
        The assembled scenario.
    events : numpy.ndarray
        Rows ``(contact, start, end)`` from :func:`ttbis_core.kernel.rk4`.
    count : int
        How many losses there were (more than the rows when the kernel's buffer overflowed:
        the table's ``attrs["dropped"]`` says how many are missing).

    Returns
    -------
    pandas.DataFrame
        Columns ``wheel`` (the contact's channel name), ``start`` (s), ``duration`` (s;
        up to the end of the run for a loss still open then, flagged by ``open``), ``x``
        (m, the wheel's position along the line at the start), ``open`` (bool). A loss is
        a time when the contact law's force is not compressive: the wheel flies (Hertz)
        or the linear spring pulls.
    """
    sc = system.scenario
    end_time = _steps(sc) * sc.dt
    rows = []
    for c, start, end in np.asarray(events).reshape(-1, 3):
        contact = system.contacts[int(c)]
        still = bool(np.isnan(end))
        stop = end_time if still else end
        rows.append((contact.name, start, stop - start, contact.x0 + sc.speed * start, still))
    frame = pd.DataFrame(rows, columns=["wheel", "start", "duration", "x", "open"])
    frame = frame.sort_values(["start", "wheel"], kind="stable", ignore_index=True)
    frame.attrs["dropped"] = int(count) - len(rows)
    return frame


def tension_intervals(system: object, frame: pd.DataFrame) -> pd.DataFrame | None:
    """The times a linear contact pulled, from the stored history (the discrete track).

    Parameters
    ----------
    system : object
        The run's system: its ``contacts`` (``name``, ``x0``) and ``scenario``.
    frame : pandas.DataFrame
        The history; the intervals are resolved to its sampling (``output_every`` steps).

    Returns
    -------
    pandas.DataFrame or None
        The columns of :func:`contact_losses`, one row per interval in which a contact
        force was negative; None for a run without its history.
    """
    if frame.empty:
        return None
    sc = system.scenario
    t = frame.index.to_numpy()
    rows = []
    for contact in system.contacts:
        if contact.name not in frame:
            continue
        pulled = np.concatenate([[False], frame[contact.name].to_numpy() < 0.0, [False]])
        edges = np.flatnonzero(np.diff(pulled.astype(np.int8)))
        for first, stop in edges.reshape(-1, 2):
            still = stop == len(t)
            end = t[-1] if still else t[stop]
            start = t[first]
            rows.append((contact.name, start, end - start, contact.x0 + sc.speed * start, still))
    table = pd.DataFrame(rows, columns=["wheel", "start", "duration", "x", "open"])
    table = table.sort_values(["start", "wheel"], kind="stable", ignore_index=True)
    table.attrs["dropped"] = 0
    return table


def _check_hertz_peak(system, peak):
    """The Hertz stiffness at the largest force reached, against the step.

    The step limit checked before the run takes every Hertz contact at
    ``contact.hertz_peak`` static loads. When a force went beyond, the limit at the
    largest ratio reached is computed, and a warning is issued if ``dt`` exceeds it.
    Returns ``(largest force over static load, RK4 limit at it)``, or ``(None, None)``
    for linear contacts.
    """
    wheels = [c for c in system.contacts if c.preload > 0 and not c.fixed_force]
    if not system.hertz or not wheels:
        return None, None
    ratio = max(float(peak[c.name]) / c.preload for c in wheels)
    if ratio <= system.scenario.contact.hertz_peak:
        return ratio, system.rk4_limit
    limit = system.stiffened(ratio)._limits()[1]
    if system.scenario.dt > limit:
        warnings.warn(
            f"a Hertz contact force reached {ratio:.3g} static wheel loads, beyond the "
            f"contact.hertz_peak = {system.scenario.contact.hertz_peak:g} the step check "
            f"assumed; at that force the RK4 limit is {limit:.4g} s < dt = "
            f"{system.scenario.dt:.4g} s: reduce dt or raise contact.hertz_peak",
            AccuracyWarning,
            stacklevel=3,
        )
    return ratio, limit


def simulate(scenario: Scenario, history: bool = True, max_seconds: float | None = None) -> Result:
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
        Immutable; ``result.outputs`` declares every column of ``result.frame``,
        ``result.info["contact_loss"]`` holds the message of the
        :class:`~ttbis_core.errors.ContactLossWarning` of the run (None without one, and
        with the Hertz contact, which lifts off instead of pulling),
        ``result.info["contact_losses"]`` every loss of contact (:func:`contact_losses`,
        empty for Newmark, which does not track them) and
        ``result.info["hertz_peak_ratio"]`` the largest Hertz contact force over its static
        load and ``result.info["rk4_limit_at_peak"]`` the RK4 step limit with the Hertz
        stiffness at that force (both None for linear contacts), and
        ``result.info["growth_rate"]`` the largest real part of the system's eigenvalues
        with the creep model (:func:`check_growth`; None otherwise). On the discrete track
        ``result.info["line_end_crossings"]`` lists the wheels that roll onto or off the
        line (:func:`line_end_crossings`); onto rigid ground beyond it (``track.rail_ends``
        hinged or clamped) the run warns and ``result.info["converged"]`` is False, and so
        with Timoshenko rails whose elements are too long for converged wheel channels
        (``result.info["timoshenko_shear_ratio"]``, :func:`timoshenko_shear_ratio`) and
        with a run long enough for an undamped lateral mode of the vehicle to drift too
        far in phase (``result.info["lateral_phase_drift"]``, :func:`lateral_phase_drift`).

    Raises
    ------
    ttbis_core.limits.TooLargeError
        Before anything is allocated, when the run would not fit in the available
        memory or in the budget (:func:`ttbis_core.limits.check`).
    """
    start = time.perf_counter()
    if coupled.applies(scenario):  # the discrete track: its own integrator
        accuracy_dt = _check_discrete_accuracy(scenario)
        system, out, info = coupled.integrate(scenario, history, max_seconds=max_seconds)
        converged = bool(scenario.dt <= accuracy_dt * 1.000000001)
        info = {"estimate": None, "rk4_limit": None, **info}
        info.update(accuracy_dt=accuracy_dt, converged=converged)
        _check_line_ends(system, scenario, info)
        _check_rail_theory(system, info)
        _check_lateral_drift(system, scenario, info)
        Y, peak, tpeak, (low, tlow), nsteps, every = out
        growth, losses = info.pop("growth_rate", None), info.pop("losses")
    else:
        estimate = limits.check(scenario, history, max_seconds)
        system = assemble(scenario)
        check_time_step(system)
        accuracy_dt = check_accuracy(system)
        growth = check_growth(system)
        Y, peak, tpeak, (low, tlow), nsteps, every, losses = integrate(system, history)
        info = {
            "estimate": estimate,
            "dofs": system.n,
            "rk4_limit": system.rk4_limit if scenario.method == "rk4" else None,
            "accuracy_dt": accuracy_dt,
            "converged": None
            if accuracy_dt is None
            else bool(scenario.dt <= accuracy_dt * 1.000000001),
        }
    names = system.channels
    if history:
        t = np.arange(Y.shape[0]) * every * scenario.dt
        frame = pd.DataFrame(Y, index=pd.Index(t, name="time"), columns=names, copy=False)
    else:
        frame = pd.DataFrame(columns=names, index=pd.Index([], name="time"), dtype=float)
    wall = time.perf_counter() - start
    minimum = pd.Series(low, index=names, name="minimum")
    hertz = getattr(system, "hertz", False)
    if not hertz:
        info["contact_loss"] = _warn_contact_loss(system, minimum, pd.Series(tlow, index=names))
    else:
        info["contact_loss"] = None
    if losses is not None:
        info["contact_losses"] = contact_losses(system, *losses)
        ratio, limit = None, None  # no step limit: Newmark on the discrete track
        if not coupled.applies(scenario):
            ratio, limit = _check_hertz_peak(system, pd.Series(peak, index=names))
        else:
            _check_landing(scenario, info["contact_losses"], info)
    else:
        info["contact_losses"] = tension_intervals(system, frame)
        ratio, limit = None, None
    info["growth_rate"] = growth
    info["hertz_peak_ratio"], info["rk4_limit_at_peak"] = ratio, limit
    return Result(
        scenario,
        frame,
        pd.Series(peak, index=names, name="peak"),
        pd.Series(tpeak, index=names, name="time"),
        nsteps,
        wall,
        info,
        minimum,
        system.outputs,
    )
