"""Vehicles, assembled from rigid bodies and spring-dampers.

Each builder adds its bodies and suspension elements to an
:class:`~ttbis_core.assembly.Assembler` and returns its wheel-rail contacts. A
contact is a moving point: its elongation is the vehicle's displacement at the
wheel (the vector ``e``) minus the rail's displacement under it and the
irregularity. Positions are along the track at ``t = 0``; the first axle of the
train is at ``x = 0``, the bridge entrance, and the train moves towards +x.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .assembly import RIGID_DOFS, WHEELSET_DOFS
from .params import MovingForce, RigidBeamVehicle, SprungMass, Train

SIDES = (("right", +1.0), ("left", -1.0))


@dataclass
class WheelContact:
    """A wheel-rail (or load-beam) contact point moving with the vehicle."""

    name: str
    e: list  # (dof, coefficient): vehicle displacement at the contact, downward
    x0: float  # position along the track at t = 0 (m)
    k: float  # contact stiffness (N/m); 0 for a prescribed force
    c: float = 0.0  # contact damping (N s/m)
    side: int = 0  # 0 right rail / single beam, 1 left rail
    preload: float = 0.0  # static contact force P0 (N), filled in by the statics
    fixed_force: bool = False  # True: preload is a prescribed force, not from statics
    extra: dict = field(default_factory=dict)
    body: object = None  # the rigid body whose point is in contact (BodyHandle), if any
    point: tuple = (0.0, 0.0, 0.0)  # that point, from the body's centre of gravity


def car_centre_spacing(train):
    """Distance between the centres of successive cars (m)."""
    car = train.car
    return 2.0 * (car.bogie_semi_spacing + car.axle_semi_spacing) + train.gap


def _suspension(asm, upper, upper_height, lower, lower_height, x_upper, stage):
    """Both sides of one suspension stage between two bodies, in x, y and z.

    The vertical and lateral spring-dampers act at the stage height. The
    longitudinal ones act at each body's centre-of-gravity height: no body has a
    surge DOF, so at the stage height they would act as pitch springs (doubling
    a bogie's pitch stiffness) instead of relieving through surge as a real
    bogie does; the paper uses them in yaw, through their lateral arms
    (Eqs. 3e and 3j), and so do we.
    """
    z = -stage.height  # z of the stage, downward from rail top
    for _, side in SIDES:
        y = side * stage.semi_spacing
        pa, pb = (x_upper, y, z + upper_height), (0.0, y, z + lower_height)
        asm.add_spring(upper, pa, lower, pb, "z", stage.kz, stage.cz)
        asm.add_spring(upper, pa, lower, pb, "y", stage.ky, stage.cy)
        asm.add_spring(upper, (x_upper, y, 0.0), lower, (0.0, y, 0.0), "x", stage.kx, stage.cx)


def add_car(asm, car, k, x_centre, contact, g):
    """One 31-DOF car; returns its eight wheel contacts."""
    lb, lw = car.bogie_semi_spacing, car.axle_semi_spacing
    body = asm.add_body(f"car{k}", car.body, RIGID_DOFS, g)
    contacts = []
    for j, xb in enumerate((lb, -lb)):
        bogie = asm.add_body(f"bogie{k}.{j + 1}", car.bogie, RIGID_DOFS, g)
        _suspension(asm, body, car.body.height, bogie, car.bogie.height, xb, car.secondary)
        for i, xw in enumerate((lw, -lw)):
            n = 2 * j + i + 1
            wheelset = asm.add_body(f"wheelset{k}.{n}", car.wheelset, WHEELSET_DOFS, g)
            _suspension(
                asm, bogie, car.bogie.height, wheelset, car.wheelset.height, xw, car.primary
            )
            for s, (name, side) in enumerate(SIDES):
                point = (0.0, side * car.contact_semi_spacing, car.wheelset.height)
                asm.add_ground_spring(wheelset, point, "y", contact.lateral_stiffness)
                contacts.append(
                    WheelContact(
                        name=f"contact{k}.{n}.{name}",
                        e=wheelset.point(point)[2],
                        x0=x_centre + xb + xw,
                        k=contact.stiffness,
                        side=s,
                        body=wheelset,
                        point=point,
                    )
                )
    return contacts


def add_train(asm, train, contact, g):
    """Identical cars in a row, the first axle of car 0 at x = 0."""
    car = train.car
    lead = car.bogie_semi_spacing + car.axle_semi_spacing
    pitch = car_centre_spacing(train)
    contacts = []
    for k in range(train.cars):
        contacts += add_car(asm, car, k, -lead - k * pitch, contact, g)
    return contacts


def train_length(vehicle):
    """Distance from the first to the last axle (m)."""
    if isinstance(vehicle, Train):
        car = vehicle.car
        one = 2.0 * (car.bogie_semi_spacing + car.axle_semi_spacing)
        return one + (vehicle.cars - 1) * car_centre_spacing(vehicle)
    if isinstance(vehicle, RigidBeamVehicle):
        return vehicle.axle_spacing
    return 0.0


def add_moving_force(asm, vehicle, g):
    """Fryba's constant moving force: a contact with no vehicle DOFs."""
    return [WheelContact("contact.1", [], 0.0, 0.0, preload=vehicle.force, fixed_force=True)]


def add_sprung_mass(asm, vehicle, g):
    """Biggs' sprung mass: the suspension is the contact element itself (massless wheel)."""
    dof = asm.add_dof("vehicle.bounce", vehicle.mass, vehicle.mass * g)
    return [WheelContact("contact.1", [(dof, 1.0)], 0.0, vehicle.k, vehicle.c)]


def add_rigid_beam(asm, vehicle, g):
    """Yang & Wu's suspended rigid beam: bounce and pitch on two axle suspensions."""
    bounce = asm.add_dof("vehicle.bounce", vehicle.mass, vehicle.mass * g)
    pitch = asm.add_dof("vehicle.pitch", vehicle.pitch_inertia)
    half = vehicle.axle_spacing / 2.0
    contacts = []
    for n, px in enumerate((half, -half)):
        e = [(bounce, 1.0), (pitch, -px)]  # u_z = z - pitch * px (nose up positive)
        contacts.append(WheelContact(f"contact.{n + 1}", e, px - half, vehicle.k, vehicle.c))
    return contacts


def add_vehicle(asm, scenario, g):
    """Dispatch on the vehicle type of the scenario."""
    v = scenario.vehicle
    if isinstance(v, Train):
        return add_train(asm, v, scenario.contact, g)
    if isinstance(v, MovingForce):
        return add_moving_force(asm, v, g)
    if isinstance(v, SprungMass):
        return add_sprung_mass(asm, v, g)
    if isinstance(v, RigidBeamVehicle):
        return add_rigid_beam(asm, v, g)
    raise TypeError(f"unknown vehicle type {type(v).__name__}")
