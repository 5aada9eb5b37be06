"""The ``rigid-beam`` vehicle: Yang & Wu's suspended rigid beam, bounce and pitch."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..params import RigidBeamVehicle
from ..registry import Part, register
from ..vehicles import add_rigid_beam

if TYPE_CHECKING:
    from ..assembly import Assembler
    from ..params import Scenario
    from ..vehicles import WheelContact


@register
class RigidBeamPart(Part):
    """A rigid beam on two axle suspensions crossing a single span.

    Attributes
    ----------
    role, kind, params
        See :class:`~ttbis_core.registry.Part`.
    """

    role = "vehicle"
    kind = "rigid-beam"
    params = RigidBeamVehicle

    def build(self, asm: Assembler, scenario: Scenario, g: float) -> list[WheelContact]:
        """Bounce, pitch and two axle contacts (see :func:`~ttbis_core.vehicles.add_rigid_beam`).

        Parameters
        ----------
        asm : Assembler
            Receives the DOFs ``vehicle.bounce`` and ``vehicle.pitch``.
        scenario : Scenario
            Its ``vehicle``.
        g : float
            Gravity (m/s^2).

        Returns
        -------
        list of WheelContact
            Front axle, then rear axle.
        """
        return add_rigid_beam(asm, scenario.vehicle, g)

    def length(self, vehicle: RigidBeamVehicle) -> float:
        """The axle spacing (m).

        Parameters
        ----------
        vehicle : RigidBeamVehicle
            The vehicle.

        Returns
        -------
        float
            ``vehicle.axle_spacing``.
        """
        return vehicle.axle_spacing

    def draw(self, ax: object, scenario: Scenario) -> None:
        """The beam on its two suspensions, front axle at 85 % of the span.

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            The schematic's axes.
        scenario : Scenario
            The scenario drawn.
        """
        from ..drawing import box as _box
        from ..drawing import kelvin as _kelvin

        v, L = scenario.vehicle, scenario.bridge.length
        h, d = 0.06 * L, v.axle_spacing
        x1 = 0.85 * L
        x2 = x1 - d
        for x in (x1, x2):
            _kelvin(ax, x, 0.0, 1.6 * h, gap=0.012 * L, color="k")
        _box(ax, x2 - 0.03 * L, 1.6 * h, d + 0.06 * L, 0.6 * h, color="0.9", ec="k")
        ax.text(
            0.5 * (x1 + x2),
            1.9 * h,
            f"$M_v$ = {v.mass / 1e3:g} t, $I$ = {v.pitch_inertia:.3g} kg m$^2$",
            ha="center",
            va="center",
            fontsize=7,
        )
        ax.text(
            0.5 * (x1 + x2),
            0.8 * h,
            f"d = {d:g} m\nk = {v.k:.4g} N/m, c = {v.c:.4g} N s/m",
            ha="center",
            fontsize=7,
            va="center",
        )
