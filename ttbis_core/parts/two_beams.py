"""The ``two-beams`` bridge: a girder under each rail, with the ballasted track or without.

With track (TTBIS) each side is rail, sleepers, ballast and girder, coupled by the pad,
ballast and subgrade layers (see :mod:`ttbis_core.structure`); without it (TBI) the rail is
fixed to the girder: one beam per side with the summed rigidity and mass.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..params import Bridge
from ..registry import Part, register
from ..structure import Structure, add_beam, add_track_side
from ..vehicles import SIDES

if TYPE_CHECKING:
    from ..assembly import Assembler
    from ..params import Beam, Scenario

#: fields of a girder that ``bridge.<field>`` sets on both girders
BOTH_GIRDERS = ("EI", "mu", "damping", "damping_model", "rayleigh_f1", "rayleigh_f2")


@register
class TwoBeamsPart(Part):
    """Two girders of one span, right and left, each carrying a rail.

    Attributes
    ----------
    role, kind, params, needs, is_3d
        See :class:`~ttbis_core.registry.Part`; it needs the ``track`` table (its
        rail, also without the track layers).
    """

    role = "bridge"
    kind = "two-beams"
    params = Bridge
    needs = ("track",)
    is_3d = True

    def build(self, asm: Assembler, scenario: Scenario, g: float) -> Structure:
        """Add the girders, and the track layers when ``scenario.with_track``.

        Parameters
        ----------
        asm : Assembler
            Receives the beams and the layers between them.
        scenario : Scenario
            Its ``bridge``, ``track`` and ``with_track``.
        g : float
            Not used.

        Returns
        -------
        Structure
            The rails (or girders) the wheels run on, and the beams reported.
        """
        bridge = scenario.bridge
        L, n = bridge.length, bridge.modes
        contact, probes = [], {}
        rail = scenario.track.rail
        for name, _ in SIDES:
            girder = getattr(bridge, name)
            if scenario.with_track:
                beam = add_beam(asm, f"bridge.{name}", girder, L, n)
                top = add_track_side(asm, name, beam, scenario.track, L, n)
                probes[f"rail.{name}.mid"] = top
            else:
                EI, mu = girder.EI + rail.EI, girder.mu + rail.mu
                beam = add_beam(asm, f"bridge.{name}", girder, L, n, EI, mu)
                top = beam
            probes[f"bridge.{name}.mid"] = beam
            contact.append(top)
        return Structure(tuple(contact), probes)

    def girders(self, bridge: Bridge) -> dict[str, Beam]:
        """The two girders.

        Parameters
        ----------
        bridge : Bridge
            The bridge.

        Returns
        -------
        dict
            ``{"right": ..., "left": ...}``.
        """
        return {"right": bridge.right, "left": bridge.left}

    def girder_fields(self, bridge: Bridge) -> tuple[str, ...]:
        """The girder fields that ``bridge.<field>`` sets on both girders.

        Parameters
        ----------
        bridge : Bridge
            The bridge.

        Returns
        -------
        tuple of str
            :data:`BOTH_GIRDERS`.
        """
        return BOTH_GIRDERS

    def size(self, scenario: Scenario) -> tuple[int, int, int, int]:
        """``(DOFs, nnz of K and C, probes, modes under a wheel)`` of girders and track.

        Parameters
        ----------
        scenario : Scenario
            Its ``bridge`` and ``with_track``.

        Returns
        -------
        tuple of int
            Four layers per side with track, one without.
        """
        modes = scenario.bridge.modes
        layers = 4 if scenario.with_track else 1
        per_mode = 2 * (layers + 2 * (layers - 1))  # a chain of layers, in K and in C
        probes = 2 * (2 if scenario.with_track else 1)
        return 2 * layers * modes, 2 * per_mode * modes, probes, modes
