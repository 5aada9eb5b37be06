"""Parameter sets as frozen dataclasses.

Every field carries its SI unit and its admissible range in the field's
metadata; ``__post_init__`` checks them, so a value set from a TOML file, from
an override or through :func:`dataclasses.replace` is always validated the same
way. The dataclasses are frozen: they hash (for caching behind sliders) and
pickle (for process pools and clusters).
"""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, field, fields, is_dataclass

from .errors import ParameterError

# Admissible ranges: name -> (test, text used in error messages)
_CHECKS = {
    "positive": (lambda v: v > 0, "a finite number > 0"),
    "nonnegative": (lambda v: v >= 0, "a finite number >= 0"),
    "ratio": (lambda v: 0 <= v < 1, "a finite number in [0, 1)"),
    "count": (lambda v: v >= 1, "an integer >= 1"),
    "any": (lambda v: True, "a finite number"),
}


def _field(metadata, default):
    """A dataclass field, optional (with ``default``) when a default is given."""
    if default is MISSING:
        return field(metadata=metadata)
    return field(default=default, metadata=metadata)


def quantity(unit, check="positive", doc="", default=MISSING):
    """A dataclass field holding a real number with a unit and a range check."""
    return _field({"unit": unit, "check": check, "doc": doc}, default)


def integer(check="count", doc=""):
    """A dataclass field holding an integer."""
    return field(metadata={"unit": "-", "check": check, "doc": doc, "type": int})


def flag(doc="", default=MISSING):
    """A dataclass field holding a boolean."""
    return _field({"unit": "-", "check": "any", "doc": doc, "type": bool}, default)


def choice(options, doc="", default=MISSING):
    """A dataclass field holding one of a few strings."""
    return _field({"unit": "-", "options": tuple(options), "doc": doc, "type": str}, default)


def _unit(meta):
    """`` N/m`` for a dimensional field, nothing for a dimensionless one."""
    return "" if meta["unit"] == "-" else f" {meta['unit']}"


def _validate(obj):
    """Check every field of a parameter dataclass against its metadata."""
    for f in fields(obj):
        value = getattr(obj, f.name)
        meta = f.metadata
        if not meta:
            continue
        where = f"{type(obj).__name__}.{f.name}"
        kind = meta.get("type", float)
        if "options" in meta:
            if value not in meta["options"]:
                raise ParameterError(
                    f"{where} = {value!r} is not allowed; choose one of {list(meta['options'])}"
                )
            continue
        if kind is bool:
            if not isinstance(value, bool):
                raise ParameterError(f"{where} = {value!r} must be true or false")
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(f"{where} = {value!r} must be a number ({meta['unit']})")
        if kind is int and int(value) != value:
            raise ParameterError(f"{where} = {value!r} must be an integer")
        test, text = _CHECKS[meta["check"]]
        if not math.isfinite(value) or not test(value):
            raise ParameterError(
                f"{where} = {value!r}{_unit(meta)} is out of range: must be {text}"
            )
        if kind is int:
            object.__setattr__(obj, f.name, int(value))
        else:
            object.__setattr__(obj, f.name, float(value))


class _Params:
    """Mixin: validation on construction."""

    def __post_init__(self):
        _validate(self)


# --------------------------------------------------------------------------- structure
#: how the damping ratio of a beam is spread over its modes (see :mod:`ttbis_core.damping`)
DAMPING_MODELS = ("constant", "mass", "rayleigh")


@dataclass(frozen=True, kw_only=True)
class Beam(_Params):
    """A uniform simply supported Euler-Bernoulli beam (bridge girder or rail)."""

    EI: float = quantity("N m^2", doc="flexural rigidity")
    mu: float = quantity("kg/m", doc="mass per unit length")
    damping: float = quantity(
        "-", "ratio", doc="damping ratio (every mode, mode 1, or at both Rayleigh frequencies)"
    )
    damping_model: str = choice(
        DAMPING_MODELS,
        doc="constant: the same ratio in every mode; mass: mass-proportional (the paper's "
        "2 mu omega w', ratio of mode j = ratio / j^2); rayleigh: the ratio at two frequencies",
        default="constant",
    )
    rayleigh_f1: float = quantity(
        "Hz", "nonnegative", doc="first Rayleigh frequency; 0: the first mode", default=0.0
    )
    rayleigh_f2: float = quantity(
        "Hz", "nonnegative", doc="second Rayleigh frequency; 0: the highest mode kept", default=0.0
    )


@dataclass(frozen=True, kw_only=True)
class Bridge(_Params):
    """Two bridge beams, one under each rail, of one span."""

    length: float = quantity("m", doc="span L")
    modes: int = integer(doc="sine modes kept per beam (rails, layers and girders alike)")
    right: Beam = None
    left: Beam = None


@dataclass(frozen=True, kw_only=True)
class Span(_Params):
    """A single simply supported beam, for the 2-D validation cases."""

    length: float = quantity("m", doc="span L")
    modes: int = integer(doc="sine modes kept")
    EI: float = quantity("N m^2", doc="flexural rigidity")
    mu: float = quantity("kg/m", doc="mass per unit length")
    damping: float = quantity(
        "-", "ratio", doc="damping ratio (every mode, mode 1, or at both Rayleigh frequencies)"
    )
    damping_model: str = choice(
        DAMPING_MODELS,
        doc="constant: the same ratio in every mode; mass: mass-proportional (the paper's "
        "2 mu omega w', ratio of mode j = ratio / j^2); rayleigh: the ratio at two frequencies",
        default="constant",
    )
    rayleigh_f1: float = quantity(
        "Hz", "nonnegative", doc="first Rayleigh frequency; 0: the first mode", default=0.0
    )
    rayleigh_f2: float = quantity(
        "Hz", "nonnegative", doc="second Rayleigh frequency; 0: the highest mode kept", default=0.0
    )


@dataclass(frozen=True, kw_only=True)
class Track(_Params):
    """Ballasted track under one rail: rail, pad, sleeper, ballast, subgrade.

    Point values act per sleeper (per rail seat); the model smears them into
    continuous layers by dividing by the sleeper spacing.
    """

    rail: Beam = None
    kp: float = quantity("N/m", doc="rail pad stiffness per rail seat")
    cp: float = quantity("N s/m", "nonnegative", doc="rail pad damping per rail seat")
    ms: float = quantity("kg", doc="sleeper mass per rail (half sleeper)")
    kb: float = quantity("N/m", doc="ballast stiffness per rail seat")
    cb: float = quantity("N s/m", "nonnegative", doc="ballast damping per rail seat")
    mba: float = quantity("kg", doc="vibrating ballast mass per rail seat")
    kf: float = quantity("N/m", doc="subgrade (ballast to bridge) stiffness per rail seat")
    cf: float = quantity("N s/m", "nonnegative", doc="subgrade damping per rail seat")
    spacing: float = quantity("m", doc="sleeper spacing")


# --------------------------------------------------------------------------- vehicle
@dataclass(frozen=True, kw_only=True)
class Body(_Params):
    """A rigid body: mass, principal moments of inertia about its centre of gravity."""

    mass: float = quantity("kg")
    Ix: float = quantity("kg m^2", doc="roll inertia")
    Iy: float = quantity("kg m^2", "nonnegative", doc="pitch inertia (0 for a wheelset)")
    Iz: float = quantity("kg m^2", doc="yaw inertia")
    height: float = quantity("m", "nonnegative", doc="height of the centre of gravity above rail")


@dataclass(frozen=True, kw_only=True)
class Suspension(_Params):
    """One suspension stage, per side: a spring-damper in each of x, y, z."""

    kz: float = quantity("N/m", doc="vertical stiffness per side")
    cz: float = quantity("N s/m", "nonnegative", doc="vertical damping per side")
    ky: float = quantity("N/m", doc="lateral stiffness per side")
    cy: float = quantity("N s/m", "nonnegative", doc="lateral damping per side")
    kx: float = quantity("N/m", doc="longitudinal stiffness per side")
    cx: float = quantity("N s/m", "nonnegative", doc="longitudinal damping per side")
    semi_spacing: float = quantity("m", doc="lateral half distance between the two sides")
    height: float = quantity("m", "nonnegative", doc="height of the stage above rail")


@dataclass(frozen=True, kw_only=True)
class Car(_Params):
    """A car: car body, two bogies, four wheelsets, two suspension stages."""

    body: Body = None
    bogie: Body = None
    wheelset: Body = None
    primary: Suspension = None
    secondary: Suspension = None
    bogie_semi_spacing: float = quantity("m", doc="l_b: car centre to bogie centre")
    axle_semi_spacing: float = quantity("m", doc="l_w: bogie centre to axle")
    contact_semi_spacing: float = quantity("m", doc="half distance between wheel-rail contacts")


@dataclass(frozen=True, kw_only=True)
class Contact(_Params):
    """Wheel-rail contact: linearised Hertz spring vertically, a spring laterally."""

    hertz_G: float = quantity("m/N^(2/3)", doc="Hertz constant G of delta = G P^(2/3)")
    wheel_radius: float = quantity("m")
    stiffness: float = quantity(
        "N/m", "nonnegative", doc="vertical stiffness; 0 means linearised Hertz at the static load"
    )
    lateral_stiffness: float = quantity("N/m", doc="lateral wheel-rail restraint per wheel")


@dataclass(frozen=True, kw_only=True)
class Train(_Params):
    """Identical cars in a row."""

    car: Car = None
    cars: int = integer(doc="number of cars")
    gap: float = quantity(
        "m", doc="distance between the last axle of a car and the next car's first"
    )


@dataclass(frozen=True, kw_only=True)
class Irregularity(_Params):
    """Random vertical track irregularity after the paper's Eq. 14 (one profile per rail)."""

    enabled: bool = flag()
    seed: int = integer("nonnegative")
    sigma: float = quantity("m", doc="standard deviation of the profile (sets A_r)")
    terms: int = integer(doc="number of cosine terms N")
    wavelength_min: float = quantity("m")
    wavelength_max: float = quantity("m")
    ramp: float = quantity("m", "nonnegative", doc="length of the fade-in after x = 0")


# --------------------------------------------------------------------------- 2-D vehicles
@dataclass(frozen=True, kw_only=True)
class MovingForce(_Params):
    """A constant vertical force (Fryba's moving load)."""

    force: float = quantity("N")


@dataclass(frozen=True, kw_only=True)
class SprungMass(_Params):
    """Biggs' one-axle sprung mass: a mass on a spring-damper riding the beam."""

    mass: float = quantity("kg")
    k: float = quantity("N/m")
    c: float = quantity("N s/m", "nonnegative")


@dataclass(frozen=True, kw_only=True)
class RigidBeamVehicle(_Params):
    """Yang & Wu's two-axle suspended rigid beam: bounce and pitch on two suspensions."""

    mass: float = quantity("kg")
    pitch_inertia: float = quantity("kg m^2")
    k: float = quantity("N/m", doc="suspension stiffness per axle")
    c: float = quantity("N s/m", "nonnegative", doc="suspension damping per axle")
    axle_spacing: float = quantity("m")


# --------------------------------------------------------------------------- scenario
@dataclass(frozen=True, kw_only=True)
class Scenario(_Params):
    """Everything one passage needs. Vary it with :func:`ttbis_core.with_overrides`."""

    case: str = ""
    speed: float = quantity("m/s")
    dt: float = quantity("s")
    duration: float = quantity("s")
    method: str = choice(("rk4", "newmark"))
    output_every: int = integer(doc="store every n-th step in the history")
    gravity: bool = flag()
    geometric_stiffness: bool = flag(
        doc="add the geometric stiffness of the static preloads (suspension and contact)",
        default=True,
    )
    with_track: bool = flag()
    bridge: Bridge | Span = None
    track: Track | None = None
    vehicle: Train | MovingForce | SprungMass | RigidBeamVehicle = None
    contact: Contact | None = None
    irregularity: Irregularity | None = None

    @property
    def is_3d(self):
        """True for the full train on two rails and two bridge beams."""
        return isinstance(self.vehicle, Train)


def field_info(obj, name):
    """Metadata (unit, check, doc) of field ``name`` of a parameter dataclass."""
    for f in fields(obj):
        if f.name == name:
            return dict(f.metadata)
    raise KeyError(name)


def flatten(obj, prefix=""):
    """Flatten a nested parameter dataclass into ``{dotted.name: value}``."""
    out = {}
    for f in fields(obj):
        value = getattr(obj, f.name)
        key = prefix + f.name
        if is_dataclass(value):
            out.update(flatten(value, key + "."))
        else:
            out[key] = value
    return out
