"""The ``sprung-mass`` vehicle: Biggs' mass on a spring-damper, one bounce DOF."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..params import SprungMass
from ..registry import Part, register
from ..vehicles import add_sprung_mass

if TYPE_CHECKING:
    from ..assembly import Assembler
    from ..params import Scenario
    from ..vehicles import WheelContact


@register
class SprungMassPart(Part):
    """Biggs' one-axle sprung mass (massless wheel) crossing a single span.

    Attributes
    ----------
    role, kind, params
        See :class:`~ttbis_core.registry.Part`.
    """

    role = "vehicle"
    kind = "sprung-mass"
    params = SprungMass

    def build(self, asm: Assembler, scenario: Scenario, g: float) -> list[WheelContact]:
        """The bounce DOF and its contact (see :func:`~ttbis_core.vehicles.add_sprung_mass`).

        Parameters
        ----------
        asm : Assembler
            Receives the DOF ``vehicle.bounce``.
        scenario : Scenario
            Its ``vehicle``.
        g : float
            Gravity (m/s^2).

        Returns
        -------
        list of WheelContact
            The one contact.
        """
        return add_sprung_mass(asm, scenario.vehicle, g)

    def draw(self, ax: object, scenario: Scenario) -> None:
        """The mass on its spring, at 35 % of the span.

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
        h, x = 0.06 * L, 0.35 * L
        _kelvin(ax, x, 0.0, 1.6 * h, gap=0.0, damper=False, color="k")
        _box(ax, x - 0.06 * L, 1.6 * h, 0.12 * L, 0.8 * h, color="0.9", ec="k")
        ax.text(x, 2.0 * h, "$M_v$", ha="center", va="center", fontsize=9)
        ax.text(
            x + 0.04 * L,
            0.8 * h,
            f"$k_v$ = {v.k:.4g} N/m\n$c_v$ = {v.c:.4g} N s/m",
            fontsize=7,
            va="center",
        )
        ax.text(x, 2.6 * h, f"$M_v$ = {v.mass:g} kg, $M_w$ = 0", ha="center", fontsize=8)
