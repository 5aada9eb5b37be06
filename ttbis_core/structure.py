"""The track-bridge structure in Galerkin sine modes.

With track (TTBIS), each side has four layers that share the sine modes of the
span: the rail (Euler-Bernoulli beam), the sleepers and the ballast (distributed
masses, ``m / spacing``), and the bridge girder; pads, ballast and subgrade are
continuous spring-damper layers (``k / spacing``). Because the layers share the
mode shapes, mode ``i`` of one layer couples only to mode ``i`` of its
neighbours. Without track (TBI) the rail is fixed to the girder: one beam per
side with the summed rigidity and mass. Rail, sleepers and ballast end at the
bridge ends like the girder, and the approaches are rigid: that is the basis the
paper's equations use (the span's sine modes), while its text describes the
track as continuing past the bridge (see README, "What the paper says").
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .damping import modal_ratios

if TYPE_CHECKING:
    from .assembly import Assembler, BeamHandle
    from .params import Scenario, Track


@dataclass(frozen=True)
class Structure:
    """Handles of the beams: ``contact[side]`` carries the wheels, ``probes`` are reported.

    Attributes
    ----------
    contact : tuple of BeamHandle
        The beam each rail's wheels run on, right then left (one entry for a single span):
        the rail with track, the girder (with the rail's rigidity and mass) without it.
    probes : dict
        ``{output name: BeamHandle}`` of the beams reported at mid-span
        (``bridge.right.mid``, ``rail.left.mid``... or ``bridge.mid``).
    """

    contact: tuple  # BeamHandle per side (one entry for a single span)
    probes: dict  # output name -> BeamHandle, reported at mid-span


def add_beam(
    asm: Assembler,
    name: str,
    params: object,
    length: float,
    modes: int,
    EI: float | None = None,
    mu: float | None = None,
) -> BeamHandle:
    """A beam with the damping model of ``params`` (EI and mu may be given instead).

    Parameters
    ----------
    asm : Assembler
        Receives the beam.
    name : str
        Its name (``bridge.right``, ``rail.left``...).
    params : Beam or Span
        Rigidity, mass and damping model.
    length : float
        Span (m).
    modes : int
        Sine modes kept.
    EI : float, optional
        Rigidity used instead of ``params.EI`` (N m^2).
    mu : float, optional
        Mass per length used instead of ``params.mu`` (kg/m).

    Returns
    -------
    BeamHandle
        The beam.
    """
    EI = params.EI if EI is None else EI
    mu = params.mu if mu is None else mu
    j = np.arange(1, modes + 1)
    omegas = (j * np.pi / length) ** 2 * np.sqrt(EI / mu)
    zeta = modal_ratios(params, omegas)
    return asm.add_beam(name, EI, mu, length, modes, zeta)


def add_track_side(
    asm: Assembler, name: str, girder: BeamHandle, track: Track, length: float, modes: int
) -> BeamHandle:
    """Rail, sleeper and ballast layers on one girder.

    Parameters
    ----------
    asm : Assembler
        Receives the beams and layers.
    name : str
        The side (``right`` or ``left``).
    girder : BeamHandle
        The girder the subgrade layer rests on.
    track : Track
        The track parameters.
    length : float
        Span (m).
    modes : int
        Sine modes kept.

    Returns
    -------
    BeamHandle
        The rail.
    """
    rail = add_beam(asm, f"rail.{name}", track.rail, length, modes)
    sleeper = asm.add_beam(f"sleeper.{name}", 0.0, track.ms / track.spacing, length, modes)
    ballast = asm.add_beam(f"ballast.{name}", 0.0, track.mba / track.spacing, length, modes)
    asm.add_layer(rail, sleeper, track.kp / track.spacing, track.cp / track.spacing)
    asm.add_layer(sleeper, ballast, track.kb / track.spacing, track.cb / track.spacing)
    asm.add_layer(ballast, girder, track.kf / track.spacing, track.cf / track.spacing)
    return rail


def add_structure(asm: Assembler, scenario: Scenario) -> Structure:
    """Add the beams of the scenario's bridge (and track) to the assembler.

    The bridge's part (see :mod:`ttbis_core.parts`) builds them.

    Parameters
    ----------
    asm : Assembler
        Receives the beams and the layers between them.
    scenario : Scenario
        Its ``bridge`` (any registered bridge part's parameters), ``track`` and
        ``with_track``.

    Returns
    -------
    Structure
        The beams the wheels run on and the beams reported.
    """
    from .registry import part_of

    return part_of(scenario.bridge).build(asm, scenario, 0.0)
