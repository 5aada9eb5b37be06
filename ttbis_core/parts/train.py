"""The ``train`` vehicle: identical 31-DOF cars in a row (see :mod:`ttbis_core.vehicles`)."""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

from ..params import Train
from ..registry import Part, register
from ..vehicles import add_train, car_centre_spacing

if TYPE_CHECKING:
    from ..assembly import Assembler
    from ..params import Scenario
    from ..vehicles import WheelContact


@register
class TrainPart(Part):
    """The train of the paper: cars of a body, two bogies and four wheelsets on two rails.

    Attributes
    ----------
    role, kind, params, needs, is_3d
        See :class:`~ttbis_core.registry.Part`; it needs the ``contact`` table.
    """

    role = "vehicle"
    kind = "train"
    params = Train
    needs = ("contact",)
    is_3d = True

    def build(self, asm: Assembler, scenario: Scenario, g: float) -> list[WheelContact]:
        """Add every car (see :func:`~ttbis_core.vehicles.add_train`).

        Parameters
        ----------
        asm : Assembler
            Receives the cars.
        scenario : Scenario
            Its ``vehicle`` and ``contact``.
        g : float
            Gravity (m/s^2).

        Returns
        -------
        list of WheelContact
            The wheel contacts of every car, car 0 first.
        """
        return add_train(asm, scenario.vehicle, scenario.contact, g)

    def length(self, vehicle: Train) -> float:
        """First to last axle of the whole train (m).

        Parameters
        ----------
        vehicle : Train
            The train.

        Returns
        -------
        float
            One car's axles plus the spacing of the further cars.
        """
        car = vehicle.car
        one = 2.0 * (car.bogie_semi_spacing + car.axle_semi_spacing)
        return one + (vehicle.cars - 1) * car_centre_spacing(vehicle)

    def characteristic_length(self, vehicle: Train) -> float:
        """First to last axle of one car (m; 20 m for the paper's car).

        Parameters
        ----------
        vehicle : Train
            The train.

        Returns
        -------
        float
            ``2 (l_b + l_w)``.
        """
        car = vehicle.car
        return 2.0 * (car.bogie_semi_spacing + car.axle_semi_spacing)

    def units(self, vehicle: Train) -> int:
        """The number of cars.

        Parameters
        ----------
        vehicle : Train
            The train.

        Returns
        -------
        int
            ``vehicle.cars``.
        """
        return vehicle.cars

    def unit(self, vehicle: Train) -> Train:
        """The train of one car.

        Parameters
        ----------
        vehicle : Train
            The train.

        Returns
        -------
        Train
            ``vehicle`` with ``cars = 1``.
        """
        return replace(vehicle, cars=1)

    def unit_spacing(self, vehicle: Train) -> float:
        """Distance between the centres of successive cars (m).

        Parameters
        ----------
        vehicle : Train
            The train.

        Returns
        -------
        float
            See :func:`~ttbis_core.vehicles.car_centre_spacing`.
        """
        return car_centre_spacing(vehicle)
