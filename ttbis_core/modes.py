"""Natural frequencies of the bridge beams and the critical speeds of the paper's Table 5."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from .registry import part_of

if TYPE_CHECKING:
    from .params import Scenario


def beam_frequency(EI: float, mu: float, length: float, mode: int) -> float:
    """Natural frequency (Hz) of mode ``j`` of a simply supported beam (paper's Eq. 19).

    Parameters
    ----------
    EI : float
        Flexural rigidity (N m^2).
    mu : float
        Mass per unit length (kg/m).
    length : float
        Span ``L`` (m).
    mode : int
        Mode number ``j`` (1 for the first mode); arrays work element-wise.

    Returns
    -------
    float
        ``f_j = j^2 pi / (2 L^2) sqrt(EI / mu)``.
    """
    return mode**2 * np.pi / (2.0 * length**2) * np.sqrt(EI / mu)


def characteristic_length(scenario: Scenario) -> float:
    """``d`` of Eq. 20: first to last axle of one car (20 m for the paper's car).

    Parameters
    ----------
    scenario : Scenario
        Any scenario.

    Returns
    -------
    float
        ``d`` (m): for a train, one car's first to last axle; for the 2-D vehicles, their
        axle spacing (0 for a single axle).
    """
    v = scenario.vehicle
    return part_of(v).characteristic_length(v)


def bridge_modes(scenario: Scenario, half_cycles: int = 1) -> pd.DataFrame:
    """Frequencies of every bridge beam and critical speeds ``v = d f_j / i`` (Eq. 20).

    The frequencies are those of the bare girders, as in the paper's Table 5.

    Parameters
    ----------
    scenario : Scenario
        Its bridge (each girder, or the single span) and vehicle (for ``d``, see
        :func:`characteristic_length`).
    half_cycles : int
        ``i`` of Eq. 20: the number of the mode's cycles per passage of ``d``.

    Returns
    -------
    pandas.DataFrame
        One row per beam and mode, columns ``beam, mode, frequency_hz,
        critical_speed_m_s`` (NaN speeds when ``d`` is 0).
    """
    b = scenario.bridge
    beams = part_of(b).girders(b)
    d = characteristic_length(scenario)
    rows = []
    for name, beam in beams.items():
        for j in range(1, b.modes + 1):
            f = beam_frequency(beam.EI, beam.mu, b.length, j)
            v_cr = d * f / half_cycles if d > 0 else np.nan
            rows.append({"beam": name, "mode": j, "frequency_hz": f, "critical_speed_m_s": v_cr})
    return pd.DataFrame(rows)
