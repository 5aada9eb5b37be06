"""Is a run converged? The same scenario at finer steps and a finer mesh, channel by channel.

The defaults of the built-in cases were chosen by convergence studies (every reported
channel within 0.5 % of its peak); a user's own scenario (another speed, span, pad, mesh or
step) is only checked against rules of thumb (:func:`ttbis_core.simulate.discrete_accuracy_step`
and the RK4 accuracy step). :func:`check_convergence` measures it instead:

* the step: the scenario at ``dt``, ``dt / 2`` and ``dt / 4`` (the history stored at the
  same times, every ``output_every`` steps of the scenario: a finer ``output_every`` checks
  more of each history). Each channel's difference is ``max_t |y_dt - y_dt/4|`` over the
  finest run's largest stored ``|y|``, and its observed order
  ``log2(|y_dt - y_dt/2| / |y_dt/2 - y_dt/4|)``: about 2 for Newmark (the discrete track),
  4 for RK4 (the paper's model) where the step rules the error;
* the mesh (discrete track only): ``track.elements_per_spacing`` four times finer, the
  difference measured the same way. The paper's model keeps its modes: they are part of its
  definition (its rails end at the abutments and its contact forces do not converge as modes
  are added, see README).

A channel is converged when both differences are within ``tolerance`` of its peak. The
difference against a quarter of the step is 15/16 of the error a second-order method's
expansion predicts, so it is the error to within 7 %. The check costs about 1 + 2 + 4 runs
of the scenario for the step and, on the discrete track, one run with about 3.5 times the
DOFs: shorten ``duration`` to check a long passage's settings on its first part.

Compute, then draw: :func:`check_convergence` returns a :class:`ConvergenceCheck` (its
``table`` a DataFrame, its ``summary`` lines); ``python -m ttbis_core converge`` prints it.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .cases import with_overrides
from .errors import ParameterError
from .simulate import Result, simulate

#: of each channel's peak: the issue's and the built-in cases' criterion
TOLERANCE = 0.005
#: the order of each integrator's global error
ORDER = {"rk4": 4, "newmark": 2}
#: the mesh is refined this many times (discrete track): as the built-in convergence study
MESH_FACTOR = 4
#: the kinematic channel every run shares exactly (the first axle's position)
_EXACT = ("position",)


@dataclass(frozen=True)
class ConvergenceCheck:
    """The differences of a scenario's channels against finer steps and a finer mesh.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per channel: ``quantity``, ``unit``, ``peak`` (the largest stored ``|y|`` of
        the finest-step run),
        ``step`` (the difference against a quarter of the step, of that peak), ``order``
        (the observed order of the step's error; NaN where the differences are at
        rounding), ``mesh`` (the difference against four times the elements, NaN on the
        paper's track), ``worst`` and ``converged``; sorted by ``worst``, largest first.
    tolerance : float
        The criterion, of each channel's peak.
    base : Result
        The scenario's own run.
    method : str
        ``rk4`` or ``newmark``.
    """

    table: pd.DataFrame
    tolerance: float
    base: Result
    method: str

    @property
    def converged(self) -> bool:
        """True when every channel is within the tolerance of its peak."""
        return bool(self.table["converged"].all())

    def by_quantity(self) -> pd.DataFrame:
        """The largest differences per kind of quantity (displacement, force...).

        Returns
        -------
        pandas.DataFrame
            Indexed by quantity: ``step``, ``mesh``, ``worst`` (the largest of each),
            ``channel`` (the worst one) and ``converged``.
        """
        rows = {}
        for quantity, group in self.table.groupby("quantity", sort=False):
            rows[quantity] = {
                "step": group["step"].max(),
                "mesh": group["mesh"].max(),
                "worst": group["worst"].max(),
                "channel": group["worst"].idxmax(),
                "converged": bool(group["converged"].all()),
            }
        return pd.DataFrame.from_dict(rows, orient="index").sort_values("worst", ascending=False)

    def summary(self) -> list[str]:
        """The verdict in a few lines: converged or not, the worst channel, by quantity.

        Returns
        -------
        list of str
        """
        sc = self.base.scenario
        mesh = sc.track.elements_per_spacing if sc.track.model == "discrete" else None
        at = f"dt = {sc.dt:.4g} s" + (f", {mesh} element(s) per spacing" if mesh else "")
        worst = self.table.iloc[0]
        verdict = "converged" if self.converged else "NOT converged"
        lines = [
            f"{verdict} at {at}: worst {worst.name} {worst['worst']:.3%} of its peak "
            f"(tolerance {self.tolerance:.2%})"
        ]
        order = self.table["order"].median()
        expected = ORDER.get(self.method)
        lines.append(
            f"observed order of the step's error (median): {order:.2f}, {self.method} "
            f"is of order {expected}"
        )
        for quantity, row in self.by_quantity().iterrows():
            lines.append(f"  {quantity}: {row['worst']:.3%} ({row['channel']})")
        return lines


def _quiet_run(scenario):
    """The run without its accuracy warnings: this check is the accuracy statement."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return simulate(scenario, history=True)


def _refined(scenario, factor):
    """The scenario at ``dt / factor``, its history stored at the same times."""
    return with_overrides(
        scenario, {"dt": scenario.dt / factor, "output_every": scenario.output_every * factor}
    )


def _history(result: Result) -> pd.DataFrame:
    """The stored channels without the exact kinematic ones."""
    return result.frame.drop(columns=[c for c in _EXACT if c in result.frame.columns])


def _difference(coarse: Result, fine: Result) -> pd.Series:
    """``max_t |coarse - fine|`` over ``max_t |fine|``, per channel (NaN where fine is 0)."""
    a, b = _history(coarse), _history(fine)
    if a.shape != b.shape or not np.allclose(a.index, b.index, rtol=0.0, atol=1e-9):
        raise RuntimeError("the refined runs' histories are not stored at the same times")
    scale = b.abs().max().replace(0.0, np.nan)
    return (a - b).abs().max() / scale


def _order(d1: pd.Series, d2: pd.Series) -> pd.Series:
    """Observed order from two successive differences at halved steps (NaN at rounding)."""
    ratio = (d1 / d2).where((d2 > 1e-9) & (d1 > 1e-9))
    return np.log2(ratio)


def _check_input(scenario, tolerance):
    if not (0.0 < tolerance < 1.0) or not math.isfinite(tolerance):
        raise ParameterError(
            f"tolerance = {tolerance!r}: a fraction of each channel's peak in (0, 1), e.g. 0.005"
        )
    if scenario.method not in ORDER:
        raise ParameterError(f"method = {scenario.method!r}: one of {sorted(ORDER)}")


def check_convergence(scenario, tolerance: float = TOLERANCE) -> ConvergenceCheck:
    """Run a scenario at its settings and finer ones; say which channels are converged.

    Parameters
    ----------
    scenario : Scenario
        Any scenario (:func:`ttbis_core.load_case`); its ``dt``, ``output_every`` and, on
        the discrete track, ``track.elements_per_spacing`` are the settings checked.
    tolerance : float
        Of each channel's peak (default 0.005: 0.5 %).

    Returns
    -------
    ConvergenceCheck
        The table, the verdict and the base run (with its warnings issued).

    Raises
    ------
    ParameterError
        For a tolerance outside (0, 1).
    """
    _check_input(scenario, tolerance)
    base = simulate(scenario, history=True)
    half, quarter = _quiet_run(_refined(scenario, 2)), _quiet_run(_refined(scenario, 4))
    table = pd.DataFrame({"step": _difference(base, quarter)})
    table["order"] = _order(_difference(base, half), _difference(half, quarter))
    table["mesh"] = np.nan
    if scenario.track.model == "discrete":
        finer = scenario.track.elements_per_spacing * MESH_FACTOR
        mesh = _quiet_run(with_overrides(scenario, {"track.elements_per_spacing": finer}))
        table["mesh"] = _difference(base, mesh)
    table["worst"] = table[["step", "mesh"]].max(axis=1)
    table["converged"] = table["worst"] <= tolerance
    channels = {c.name: c for c in base.outputs}
    table.insert(
        0, "quantity", [channels[n].quantity if n in channels else "" for n in table.index]
    )
    table.insert(1, "unit", [channels[n].unit if n in channels else "" for n in table.index])
    table.insert(2, "peak", _history(quarter).abs().max())
    table = table.dropna(subset=["worst"]).sort_values("worst", ascending=False)
    return ConvergenceCheck(table, tolerance, base, scenario.method)
