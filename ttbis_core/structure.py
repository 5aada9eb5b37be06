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
from .params import Bridge, Span
from .vehicles import SIDES

if TYPE_CHECKING:
    from .assembly import Assembler
    from .params import Scenario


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


def _beam(asm, name, params, length, modes, EI=None, mu=None):
    """A beam with the damping model of ``params`` (EI and mu may be given instead)."""
    EI = params.EI if EI is None else EI
    mu = params.mu if mu is None else mu
    j = np.arange(1, modes + 1)
    omegas = (j * np.pi / length) ** 2 * np.sqrt(EI / mu)
    zeta = modal_ratios(params, omegas)
    return asm.add_beam(name, EI, mu, length, modes, zeta)


def _track_side(asm, name, girder, track, length, modes):
    """Rail, sleeper and ballast layers on one girder; returns the rail."""
    rail = _beam(asm, f"rail.{name}", track.rail, length, modes)
    sleeper = asm.add_beam(f"sleeper.{name}", 0.0, track.ms / track.spacing, length, modes)
    ballast = asm.add_beam(f"ballast.{name}", 0.0, track.mba / track.spacing, length, modes)
    asm.add_layer(rail, sleeper, track.kp / track.spacing, track.cp / track.spacing)
    asm.add_layer(sleeper, ballast, track.kb / track.spacing, track.cb / track.spacing)
    asm.add_layer(ballast, girder, track.kf / track.spacing, track.cf / track.spacing)
    return rail


def add_structure(asm: Assembler, scenario: Scenario) -> Structure:
    """Add the beams of the scenario's bridge (and track) to the assembler.

    Parameters
    ----------
    asm : Assembler
        Receives the beams and the layers between them.
    scenario : Scenario
        Its ``bridge`` (a :class:`~ttbis_core.params.Span` or a
        :class:`~ttbis_core.params.Bridge`), ``track`` and ``with_track``.

    Returns
    -------
    Structure
        The beams the wheels run on and the beams reported.

    Raises
    ------
    TypeError
        For a bridge of another type.
    """
    bridge = scenario.bridge
    L, n = bridge.length, bridge.modes
    if isinstance(bridge, Span):
        beam = _beam(asm, "bridge", bridge, L, n)
        return Structure((beam,), {"bridge.mid": beam})
    if not isinstance(bridge, Bridge):
        raise TypeError(f"unknown bridge type {type(bridge).__name__}")
    contact, probes = [], {}
    rail = scenario.track.rail
    for name, _ in SIDES:
        girder = getattr(bridge, name)
        if scenario.with_track:
            beam = _beam(asm, f"bridge.{name}", girder, L, n)
            top = _track_side(asm, name, beam, scenario.track, L, n)
            probes[f"rail.{name}.mid"] = top
        else:
            EI, mu = girder.EI + rail.EI, girder.mu + rail.mu
            beam = _beam(asm, f"bridge.{name}", girder, L, n, EI, mu)
            top = beam
        probes[f"bridge.{name}.mid"] = beam
        contact.append(top)
    return Structure(tuple(contact), probes)
