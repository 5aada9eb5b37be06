"""The ``discrete`` track model: rails on discrete pads and sleepers along the whole line.

Each rail is a beam of finite elements from the start of the approach to the end of the exit
track, on a pad at every sleeper; sleepers and ballast are masses on springs; off the bridge
the ballast rests on the subgrade, on the bridge on the girders, which may be several spans
(see :mod:`ttbis_core.line`). The rails are laterally rigid: their lateral profiles move
the anchors of the wheels' lateral springs, or, with the creep contact, the rails the
creep and gravitational forces act from. The wheels ride the rails for the whole run, and
the coupled vehicle and line are integrated by :mod:`ttbis_core.coupled`. This part checks
that the scenario fits, turns the parameters into the line's specification and draws the
line.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..drawing import ground_side, rails_front, rails_side, track_levels
from ..errors import ParameterError
from ..params import Track
from ..registry import Part, kind_of, part_of, register
from ..vehicles import SIDES
from .paper_track import layers_front, layers_side

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from ..line import LineSpec
    from ..params import Scenario

#: the bridge kinds the discrete track can be laid on
BRIDGES = ("two-beams",)
#: the vehicle kinds besides the 3-D cars that can ride it: their axles on both rails
AXLE_VEHICLES = ("load-train",)


#: width (m) of the step from the transition's stiffness back to ``kf`` at an abutment
_STEP = 1e-6


def transition_table(track: Track, bridge_length: float) -> tuple:
    """The subgrade stiffness along the line as ``((x, k), ...)`` stations (m, N/m).

    ``transition_kf`` at each abutment going linearly to ``kf`` over ``transition_length``
    away from the bridge; ``kf`` on the bridge (the ballast on the girders) and beyond.

    Parameters
    ----------
    track : Track
        Its ``kf``, ``transition_kf`` and ``transition_length``.
    bridge_length : float
        Total length of the bridge (m).

    Returns
    -------
    tuple
        Empty without a transition (``kf`` everywhere).
    """
    length, k = track.transition_length, track.transition_kf
    if length == 0 or k == 0:
        return ()
    B, kf = bridge_length, track.kf
    return (
        (-length, kf),
        (-_STEP, k),
        (0.0, kf),
        (B, kf),
        (B + _STEP, k),
        (B + length, kf),
    )


@register
class DiscreteTrackPart(Part):
    """The discrete track (``track.model = "discrete"``).

    Attributes
    ----------
    role, kind, params
        See :class:`~ttbis_core.registry.Part`: role ``track``, kind ``discrete``.
    """

    role = "track"
    kind = "discrete"
    params = Track

    def check(self, scenario: Scenario) -> None:
        """Refuse a vehicle, bridge or run setting the discrete track cannot be used with.

        Parameters
        ----------
        scenario : Scenario
            The scenario.

        Raises
        ------
        ParameterError
            For a vehicle that is not a 3-D train or a load train, a bridge
            that is not ``two-beams``,
            ``with_track = false`` or a method other than ``newmark``. The non-linear
            Hertz contact with lift-off runs here (:mod:`ttbis_core.coupled.hertz`), and so
            do the standard spectra and measured profiles with lateral rail profiles: the
            rails are laterally rigid, each wheel's lateral spring anchored at its rail's
            lateral profile (:mod:`ttbis_core.coupled.system`). So does the creep contact
            (``contact.lateral = "creep"``), whose creep forces act between the wheelsets
            and the laterally rigid, profiled rails: their yaw coupling makes the vehicle's
            matrices non-symmetric, and the step then factors the vehicle by a banded LU and
            solves the wheels' system by LU (:mod:`ttbis_core.coupled.stepper`).
        """
        vehicle, bridge = kind_of(scenario.vehicle), kind_of(scenario.bridge)
        if not part_of(scenario.vehicle).is_3d and vehicle not in AXLE_VEHICLES:
            raise ParameterError(
                f"track.model = 'discrete' needs a 3-D vehicle on two rails (kind 'train') or "
                f"a load train (kind 'load-train'); vehicle kind {vehicle!r} cannot ride it"
            )
        if bridge not in BRIDGES:
            raise ParameterError(
                f"track.model = 'discrete' needs a bridge of kind {' or '.join(BRIDGES)}; "
                f"got bridge kind {bridge!r}"
            )
        if not scenario.with_track:
            raise ParameterError(
                "track.model = 'discrete' with with_track = false: the discrete track is the "
                "ballasted track; set with_track = true (or track.model = 'paper' for TBI)"
            )
        if scenario.method != "newmark":
            raise ParameterError(
                f"method = {scenario.method!r} with track.model = 'discrete': the discrete "
                "track is integrated by implicit Newmark; set method = 'newmark'"
            )

    def line_spec(self, scenario: Scenario, **changes: object) -> LineSpec:
        """The line's specification (:class:`ttbis_core.line.LineSpec`) of a scenario.

        Parameters
        ----------
        scenario : Scenario
            Its ``track`` and ``bridge``.
        **changes
            Fields of the specification set otherwise (``rail_ends="hinged"``,
            ``approach_before=0.0``...), for studies of the model's limits.

        Returns
        -------
        LineSpec
            The rails' ends as ``track.rail_ends``, the girders right then left.
        """
        from dataclasses import replace

        from ..line import LineSpec

        track, bridge = scenario.track, scenario.bridge
        rail = track.rail
        girders = tuple(
            (getattr(bridge, side).EI, getattr(bridge, side).mu, getattr(bridge, side).damping)
            for side, _ in SIDES
        )
        spec = LineSpec(
            spacing=track.spacing,
            approach_before=track.approach,
            approach_after=track.approach,
            spans=bridge.spans,
            span_length=bridge.length,
            continuous=bridge.continuous,
            elements_per_spacing=track.elements_per_spacing,
            rail_theory=track.rail_theory,
            rail_EI=rail.EI,
            rail_mu=rail.mu,
            rail_kGA=track.rail_kGA if track.rail_theory == "timoshenko" else None,
            rail_damping=rail.damping,
            rail_ends=track.rail_ends,
            kp=track.kp,
            cp=track.cp,
            ms=track.ms,
            kb=track.kb,
            cb=track.cb,
            mba=track.mba,
            kf=track.kf,
            cf=track.cf,
            subgrade=transition_table(track, bridge.spans * bridge.length),
            girders=girders,
        )
        return replace(spec, **changes) if changes else spec

    def draw(self, ax: object, scenario: Scenario) -> None:
        """The line in elevation: approach, spans on their supports, exit track, sleepers.

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            The schematic's axes (x along the line, m; the bridge entrance at 0).
        scenario : Scenario
            The scenario drawn.
        """
        from ..drawing import support

        track, bridge = scenario.track, scenario.bridge
        L, spans, a = bridge.length, bridge.spans, track.approach
        end = spans * L
        depth = 0.02 * max(end, 1.0)
        ax.plot([-a, end + a], [0.0, 0.0], color="0.15", lw=1.5)
        ax.fill_between([-a, 0.0], -depth, 0.0, color="0.85")
        ax.fill_between([end, end + a], -depth, 0.0, color="0.85")
        for j in range(spans):
            ax.fill_between([j * L, (j + 1) * L], -2 * depth, -depth, color="0.7")
        for j in range(spans + 1):
            support(ax, j * L, -2 * depth, depth, roller=0 < j < spans or j == spans)
        label = "continuous" if bridge.continuous else "simply supported"
        ax.text(end / 2, depth, f"{spans} x {L:g} m, {label}", ha="center", fontsize=8)
        ax.text(-a / 2, depth, f"approach {a:g} m", ha="center", fontsize=8)

    def draw_side(self, ax: Axes, scenario: Scenario, scale: float) -> None:
        """The rails and the ballasted layers over the whole line, on embankments beyond it.

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            The side view's axes (see :meth:`~ttbis_core.registry.Part.draw_side`).
        scenario : Scenario
            Its ``track`` (approach length, sleeper spacing) and ``bridge`` (spans).
        scale : float
            Stretch of the heights.
        """
        a, end = scenario.track.approach, scenario.bridge.spans * scenario.bridge.length
        g_top, g_bot = track_levels(True, scale)[-2:]
        if a > 0:
            for x0, x1 in ((-a, 0.0), (end, end + a)):
                ground_side(ax, x0, x1, g_bot, g_top, f"embankment, {a:g} m")
        rails = f"rails in finite elements on a pad at every sleeper, {end + 2 * a:g} m"
        rails_side(ax, -a, end + a, rails)
        layers_side(ax, scenario, -a, end + a, scale)

    def draw_front(self, ax: Axes, scenario: Scenario) -> None:
        """The rails, each on its pads, half sleepers, ballast and subgrade.

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            The front view's axes (see :meth:`~ttbis_core.registry.Part.draw_front`).
        scenario : Scenario
            The scenario drawn.
        """
        layers_front(ax, scenario)
        rails_front(ax, scenario)
