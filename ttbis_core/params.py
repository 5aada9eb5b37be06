"""Parameter sets as frozen dataclasses.

Every field carries its SI unit, its admissible range and, for numbers, its typical range in
the field's metadata; ``__post_init__`` checks them, so a value set from a TOML file, from an
override or through :func:`dataclasses.replace` is always validated the same way. A value
outside its admissible range, or a pair of fields out of order (``wavelength_min <
wavelength_max``), raises :class:`~ttbis_core.errors.ParameterError`; a valid value outside the
typical range (the range engineers use) gives one :class:`~ttbis_core.errors.UnusualValueWarning`
per parameter and value. NumPy scalars are accepted and stored as Python ``int``, ``float``,
``bool`` and ``str``. The dataclasses are frozen: they hash (for caching behind sliders) and
pickle (for process pools and clusters).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import sys
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import MISSING, dataclass, field, fields, is_dataclass
from pathlib import Path

import numpy as np

from .errors import ParameterError, UnusualValueWarning
from .spectra import SPECTRA

# Admissible ranges: name -> (test, text used in error messages)
_CHECKS = {
    "positive": (lambda v: v > 0, "a finite number > 0"),
    "nonnegative": (lambda v: v >= 0, "a finite number >= 0"),
    "ratio": (lambda v: 0 <= v < 1, "a finite number in [0, 1)"),
    "count": (lambda v: v >= 1, "an integer >= 1"),
    "any": (lambda v: True, "a finite number"),
}
# the same ranges in a few characters, for tables
_SHORT = {
    "positive": "> 0",
    "nonnegative": ">= 0",
    "ratio": "[0, 1)",
    "count": ">= 1",
    "any": "any",
}

#: integer fields stay below this (the compiled kernels count in 64-bit integers)
INT_LIMIT = 2**63 - 1

# (qualified field name, value) pairs already warned about as unusual
_WARNED = set()
_PACKAGE = str(Path(__file__).parent)
_HELPERS = (dataclasses.__file__, "<")  # dataclasses and the __init__ it generates


def _field(metadata, default):
    """A dataclass field, optional (with ``default``) when a default is given."""
    if default is MISSING:
        return field(metadata=metadata)
    return field(default=default, metadata=metadata)


def quantity(
    unit: str,
    check: str = "positive",
    doc: str = "",
    default: object = MISSING,
    typical: tuple[float, float] | None = None,
) -> dataclasses.Field:
    """A dataclass field holding a real number with a unit, a range check and a typical range.

    Parameters
    ----------
    unit : str
        SI unit, ``"-"`` for a dimensionless number.
    check : str
        Admissible range: ``positive``, ``nonnegative``, ``ratio`` or ``any``.
    doc : str
        What the number is.
    default : float, optional
        Makes the field optional (in TOML too).
    typical : tuple of float, optional
        ``(low, high)``, the range engineers use; a valid value outside it warns. Zero is
        always typical where it is admissible (it means none, off or the default).

    Returns
    -------
    dataclasses.Field
        With metadata ``unit``, ``check``, ``doc`` and ``typical``.
    """
    return _field({"unit": unit, "check": check, "doc": doc, "typical": typical}, default)


def integer(
    check: str = "count",
    doc: str = "",
    typical: tuple[float, float] | None = None,
    default: object = MISSING,
) -> dataclasses.Field:
    """A dataclass field holding an integer (required unless a default is given).

    Parameters
    ----------
    check : str
        Admissible range: ``count`` (>= 1) or ``nonnegative``.
    doc : str
        What the number is.
    typical : tuple of float, optional
        ``(low, high)``, as for :func:`quantity`; the high end may be ``math.inf``.
    default : int, optional
        Makes the field optional (in TOML too).

    Returns
    -------
    dataclasses.Field
        With metadata ``unit`` (``"-"``), ``check``, ``doc``, ``type`` (``int``) and
        ``typical``.
    """
    meta = {"unit": "-", "check": check, "doc": doc, "type": int, "typical": typical}
    return _field(meta, default)


def flag(doc: str = "", default: object = MISSING) -> dataclasses.Field:
    """A dataclass field holding a boolean.

    Parameters
    ----------
    doc : str
        What the flag switches on.
    default : bool, optional
        Makes the field optional (in TOML too).

    Returns
    -------
    dataclasses.Field
        With metadata ``unit`` (``"-"``), ``check``, ``doc`` and ``type`` (``bool``).
    """
    return _field({"unit": "-", "check": "any", "doc": doc, "type": bool}, default)


def choice(options: Iterable[str], doc: str = "", default: object = MISSING) -> dataclasses.Field:
    """A dataclass field holding one of a few strings.

    Parameters
    ----------
    options : iterable of str
        The allowed values.
    doc : str
        What the choice selects (and what each option means).
    default : str, optional
        Makes the field optional (in TOML too).

    Returns
    -------
    dataclasses.Field
        With metadata ``unit`` (``"-"``), ``options`` (a tuple), ``doc`` and ``type``
        (``str``).
    """
    return _field({"unit": "-", "options": tuple(options), "doc": doc, "type": str}, default)


def text(doc: str = "", default: object = MISSING, name: bool = False) -> dataclasses.Field:
    """A dataclass field holding text: a file name, or a name its class checks (``name``).

    Parameters
    ----------
    doc : str
        What the text is.
    default : str, optional
        Makes the field optional (in TOML too).
    name : bool
        True for a name (a non-empty string) that the class's ``__post_init__`` checks
        against the names it knows (a load train); its range reads "a name".

    Returns
    -------
    dataclasses.Field
        With metadata ``unit`` (``"-"``), ``check`` (``"any"``), ``doc``, ``type`` (``str``)
        and, for a name, ``text`` (True).
    """
    meta = {"unit": "-", "check": "any", "doc": doc, "type": str}
    if name:
        meta["text"] = True
    return _field(meta, default)


def _unit(meta):
    """`` N/m`` for a dimensional field, nothing for a dimensionless one."""
    return "" if meta["unit"] == "-" else f" {meta['unit']}"


def show(value: object, limit: int = 60) -> str:
    """A short one-line ``repr`` of ``value`` for messages.

    Parameters
    ----------
    value : object
        Anything.
    limit : int
        Longer texts are cut to this many characters, ending with ``...``.

    Returns
    -------
    str
        ``repr(value)`` on one line (runs of white space as one space), at most ``limit``
        characters.
    """
    try:
        text = " ".join(repr(value).split())
    except Exception:  # e.g. an int too long to print
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def number_text(value: float) -> str:
    """``5e6``, ``0.01``, ``150``: a number in a few characters.

    Parameters
    ----------
    value : float
        The number.

    Returns
    -------
    str
        ``format(value, "g")`` without the ``+`` and leading zeros of its exponent.
    """
    text = f"{value:g}"
    return text.replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")


def range_text(meta: Mapping[str, object]) -> str:
    """The admissible values of a field, in a few characters (for tables).

    Parameters
    ----------
    meta : mapping
        The field's metadata (see :func:`field_info`).

    Returns
    -------
    str
        ``> 0``, ``[0, 1)``, ``integer >= 1``, ``true | false``, ``rk4 | newmark``...
    """
    if "options" in meta:
        return " | ".join(meta["options"])
    if meta.get("text"):
        return "a name"
    if meta.get("type") is bool:
        return "true | false"
    if meta.get("type") is str:
        return "text"
    text = _SHORT[meta["check"]]
    return f"integer {text}" if meta.get("type") is int else text


def typical_text(meta: Mapping[str, object]) -> str:
    """``5e6 to 5e9 N/m (or 0)``: the typical range of a numeric field; empty for others.

    Parameters
    ----------
    meta : mapping
        The field's metadata (see :func:`field_info`).

    Returns
    -------
    str
        ``low to high unit``, with ``(or 0)`` when zero is admissible but below the range;
        empty for a field without a typical range.
    """
    typical = meta.get("typical")
    if typical is None:
        return ""
    low, high = (number_text(v) for v in typical)
    zero = " (or 0)" if typical[0] > 0 and _CHECKS[meta["check"]][0](0) else ""
    return f"{low} to {high}{_unit(meta)}{zero}"


def _option(where, value, options):
    """``value`` as a ``str`` if it is one of ``options``."""
    if not isinstance(value, str) or value not in options:
        raise ParameterError(
            f"{where} = {show(value)} is not allowed; choose one of {list(options)}"
        )
    return str(value)


def _boolean(where, value):
    """``value`` as a ``bool`` (Python or NumPy booleans only)."""
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterError(f"{where} = {show(value)} must be true or false")
    return bool(value)


def _text(where, value):
    """``value`` as a ``str`` (text only)."""
    if not isinstance(value, str):
        raise ParameterError(f"{where} = {show(value)} must be text")
    return str(value)


def _as_float(value):
    """``float(value)``, infinite when it is too large for a float."""
    try:
        return float(value)
    except OverflowError:
        return math.inf


def _out_of_range(where, text, meta):
    """The error for a number outside its admissible range."""
    return ParameterError(
        f"{where} = {text}{_unit(meta)} is out of range: must be {_CHECKS[meta['check']][1]}"
    )


def _integer(where, value, meta):
    """``value`` as an ``int`` within the field's range."""
    if not isinstance(value, numbers.Integral):
        real = _as_float(value)
        if not math.isfinite(real):
            raise _out_of_range(where, show(value), meta)
        if real != int(real):
            raise ParameterError(f"{where} = {show(value)} must be an integer")
        value = real
    number = int(value)
    if not _CHECKS[meta["check"]][0](number):
        raise _out_of_range(where, show(number), meta)
    if number > INT_LIMIT:
        raise ParameterError(f"{where} = {show(number)} is too large: must be below 2**63")
    return number


def _number(where, value, meta):
    """``value`` as a ``float`` (or ``int``) within the field's range."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{where} = {show(value)} must be a number ({meta['unit']})")
    if meta.get("type") is int:
        return _integer(where, value, meta)
    number = _as_float(value)
    if not math.isfinite(number) or not _CHECKS[meta["check"]][0](number):
        text = repr(number) if math.isfinite(number) else show(value)
        raise _out_of_range(where, text, meta)
    return number


def _caller_level():
    """The ``stacklevel`` of the first frame outside ttbis_core and dataclasses."""
    level, frame = 1, sys._getframe(1)
    while frame is not None and frame.f_code.co_filename.startswith((_PACKAGE, *_HELPERS)):
        level, frame = level + 1, frame.f_back
    return level


def _derived():
    """True when the object is built by ttbis_core itself from already checked values.

    The first frame outside this module and dataclasses is the code that builds the object:
    :mod:`ttbis_core.cases` (files and overrides) and user code give values to check; any
    other module of the package builds derived objects (cache keys, placeholders).
    """
    frame = sys._getframe(1)
    while frame is not None:
        name = frame.f_code.co_filename
        ours = name.startswith(_PACKAGE)
        if not name.startswith(_HELPERS) and not (ours and Path(name).name == "params.py"):
            return ours and Path(name).name != "cases.py"
        frame = frame.f_back
    return False


def _warn_unusual(where, number, meta):
    """Warn, once per parameter and value, when ``number`` is outside the typical range."""
    typical = meta.get("typical")
    if typical is None or typical[0] <= number <= typical[1] or (where, number) in _WARNED:
        return
    if number == 0 and _CHECKS[meta["check"]][0](0):
        return  # zero means none, off or the default wherever it is admissible
    if _derived():
        return
    _WARNED.add((where, number))
    what = f" ({meta['doc']})" if meta["doc"] else ""
    warnings.warn(
        f"{where} = {number_text(number)}{_unit(meta)} is outside the typical range "
        f"{typical_text(meta)}{what}; it is used as given, check it",
        UnusualValueWarning,
        stacklevel=_caller_level(),
    )


def _checked(obj, f):
    """The validated (and converted) value of field ``f`` of ``obj``."""
    value, meta = getattr(obj, f.name), f.metadata
    where = f"{type(obj).__name__}.{f.name}"
    if "options" in meta:
        return _option(where, value, meta["options"])
    if meta.get("text"):
        if not isinstance(value, str) or not value:
            raise ParameterError(f"{where} = {show(value)} must be a name (a non-empty string)")
        return str(value)
    if meta.get("type") is bool:
        return _boolean(where, value)
    if meta.get("type") is str:
        return _text(where, value)
    return _number(where, value, meta)


def _check_order(obj, small, large, when_set):
    """Refuse ``small >= large`` (only when both are set, i.e. > 0, with ``when_set``)."""
    low, high = getattr(obj, small), getattr(obj, large)
    if low < high or (when_set and (low == 0 or high == 0)):
        return
    unit = _unit(field_info(obj, small))
    condition = " when both are set (> 0)" if when_set else ""
    raise ParameterError(
        f"{type(obj).__name__}: {small} < {large} is required{condition}, "
        f"got {small} = {low!r}{unit} and {large} = {high!r}{unit}"
    )


def _validate(obj):
    """Check every field against its metadata and the field order; then warn of unusual values."""
    numeric = []
    for f in fields(obj):
        if f.metadata:
            value = _checked(obj, f)
            object.__setattr__(obj, f.name, value)
            if "typical" in f.metadata:
                numeric.append((f"{type(obj).__name__}.{f.name}", value, f.metadata))
    for rule in obj._ORDER:
        _check_order(obj, *rule)
    for where, value, meta in numeric:
        _warn_unusual(where, value, meta)


class Params:
    """Base of every parameter dataclass, ours and a plug-in part's: validation on construction.

    Subclass it with ``@dataclass(frozen=True, kw_only=True)`` and declare each field with
    :func:`quantity` (unit, admissible range, typical range, doc) or :func:`choice`; the values
    are then checked whenever an instance is made, by a case file, an override or
    ``dataclasses.replace``. ``_ORDER`` lists ``(smaller, larger, when_set)`` field pairs
    that must be in increasing order (``when_set``: only when both are > 0, for fields where
    0 means a default).
    """

    _ORDER = ()

    def __post_init__(self):
        _validate(self)


#: the former private name of :class:`Params`
_Params = Params


# --------------------------------------------------------------------------- structure
#: how the damping ratio of a beam is spread over its modes (see :mod:`ttbis_core.damping`)
DAMPING_MODELS = ("constant", "mass", "rayleigh")

# Typical ranges below: the range engineers use for the quantity, wide enough for every value
# of data/*.toml, the paper's studies (speeds 2-150 m/s, spans 5-150 m, pad and ballast
# stiffness 0.1-10 times the reference, 1-8 wagons), the validation notebooks and the
# benchmarks (up to 200 cars and 64 modes per beam).
_SPAN = (2.0, 200.0)  # m: simply supported railway spans
_MODES = (1, 200)  # sine modes per beam: 200 resolve the rail between sleepers on 60 m
_DAMPING = (0.0, 0.1)  # damping ratio: bridges and rails, 0 to 10 %
_RAYLEIGH = (0.1, 1000.0)  # Hz


def _damping_fields():
    """``damping``, ``damping_model``, ``rayleigh_f1``, ``rayleigh_f2``: the same in every beam."""
    return {
        "damping": quantity(
            "-",
            "ratio",
            doc="damping ratio (every mode, mode 1, or at both Rayleigh frequencies)",
            typical=_DAMPING,
        ),
        "damping_model": choice(
            DAMPING_MODELS,
            doc="constant: the same ratio in every mode; mass: mass-proportional (the paper's "
            "2 mu omega w', ratio of mode j = ratio / j^2); rayleigh: the ratio at two "
            "frequencies",
            default="constant",
        ),
        "rayleigh_f1": quantity(
            "Hz",
            "nonnegative",
            doc="first Rayleigh frequency; 0: the first mode",
            default=0.0,
            typical=_RAYLEIGH,
        ),
        "rayleigh_f2": quantity(
            "Hz",
            "nonnegative",
            doc="second Rayleigh frequency; 0: the highest mode kept",
            default=0.0,
            typical=_RAYLEIGH,
        ),
    }


_BEAM_DAMPING = _damping_fields()
_SPAN_DAMPING = _damping_fields()


@dataclass(frozen=True, kw_only=True)
class Beam(Params):
    """A uniform simply supported Euler-Bernoulli beam (bridge girder or rail).

    Every field is a number or a choice described by its metadata (unit, admissible and
    typical range, ``doc``; see :func:`field_info`). ``rayleigh_f1 < rayleigh_f2`` is
    required when both are set.
    """

    _ORDER = (("rayleigh_f1", "rayleigh_f2", True),)

    EI: float = quantity("N m^2", doc="flexural rigidity", typical=(1e6, 1e13))
    mu: float = quantity("kg/m", doc="mass per unit length", typical=(10.0, 1e5))
    damping: float = _BEAM_DAMPING["damping"]
    damping_model: str = _BEAM_DAMPING["damping_model"]
    rayleigh_f1: float = _BEAM_DAMPING["rayleigh_f1"]
    rayleigh_f2: float = _BEAM_DAMPING["rayleigh_f2"]


@dataclass(frozen=True, kw_only=True)
class Bridge(Params):
    """Two bridge beams, one under each rail, of one span.

    The numeric fields are described by their metadata (see :func:`field_info`).

    Attributes
    ----------
    right : Beam
        The girder under the right rail.
    left : Beam
        The girder under the left rail.
    """

    length: float = quantity("m", doc="span L", typical=_SPAN)
    modes: int = integer(
        doc="sine modes kept per beam (rails, layers and girders alike)", typical=_MODES
    )
    right: Beam
    left: Beam
    spans: int = integer(
        doc="number of spans, each of length L (discrete track only; the paper's model has 1)",
        typical=(1, 50),
        default=1,
    )
    continuous: bool = flag(
        doc="girders continuous over the intermediate supports (else simply supported spans)",
        default=False,
    )


@dataclass(frozen=True, kw_only=True)
class Span(Params):
    """A single simply supported beam, for the 2-D validation cases.

    Every field is described by its metadata (see :func:`field_info`);
    ``rayleigh_f1 < rayleigh_f2`` is required when both are set.
    """

    _ORDER = (("rayleigh_f1", "rayleigh_f2", True),)

    length: float = quantity("m", doc="span L", typical=_SPAN)
    modes: int = integer(doc="sine modes kept", typical=_MODES)
    EI: float = quantity("N m^2", doc="flexural rigidity", typical=(1e7, 1e13))
    mu: float = quantity("kg/m", doc="mass per unit length", typical=(100.0, 1e5))
    damping: float = _SPAN_DAMPING["damping"]
    damping_model: str = _SPAN_DAMPING["damping_model"]
    rayleigh_f1: float = _SPAN_DAMPING["rayleigh_f1"]
    rayleigh_f2: float = _SPAN_DAMPING["rayleigh_f2"]


#: Newmark's beta of the vehicle's DOFs on the discrete track, by name
VEHICLE_BETA = {"fox-goodwin": 1.0 / 12.0, "average": 0.25}
VEHICLE_SCHEMES = tuple(VEHICLE_BETA)
#: the track models: the paper's (layers in sine modes) and the discrete track (finite elements)
TRACK_MODELS = ("paper", "discrete")
_LAYER_K = (5e6, 5e9)  # N/m per rail seat: soft pads (0.1 x reference) to stiff ones (10 x)
_LAYER_C = (1e3, 1e6)  # N s/m per rail seat


def track_layer_fields() -> dict[str, dataclasses.Field]:
    """The fields of the track's layers under one rail, per rail seat (sleeper).

    Called once per class that declares them (:class:`Track`, and the finite-element line's
    :class:`~ttbis_core.line.LineSpec`), so each class gets its own field objects and every
    class states the same units, ranges and docs.

    Returns
    -------
    dict of str to dataclasses.Field
        ``kp``, ``cp`` (pad), ``ms`` (sleeper), ``kb``, ``cb``, ``mba`` (ballast), ``kf``,
        ``cf`` (subgrade), each made by :func:`quantity`.
    """
    k, c = _LAYER_K, _LAYER_C
    return {
        "kp": quantity("N/m", doc="rail pad stiffness per rail seat", typical=k),
        "cp": quantity("N s/m", "nonnegative", doc="rail pad damping per rail seat", typical=c),
        "ms": quantity("kg", doc="sleeper mass per rail (half sleeper)", typical=(30.0, 500.0)),
        "kb": quantity("N/m", doc="ballast stiffness per rail seat", typical=k),
        "cb": quantity("N s/m", "nonnegative", doc="ballast damping per rail seat", typical=c),
        "mba": quantity("kg", doc="vibrating ballast mass per rail seat", typical=(50.0, 5e3)),
        "kf": quantity(
            "N/m",
            doc="subgrade stiffness per rail seat (ballast to the girder, or to the ground "
            "off the bridge)",
            typical=k,
        ),
        "cf": quantity("N s/m", "nonnegative", doc="subgrade damping per rail seat", typical=c),
    }


_TRACK_LAYERS = track_layer_fields()


@dataclass(frozen=True, kw_only=True)
class Track(Params):
    """Ballasted track under one rail: rail, pad, sleeper, ballast, subgrade.

    Point values act per sleeper (per rail seat); the model smears them into
    continuous layers by dividing by the sleeper spacing. The numeric fields are
    described by their metadata (see :func:`field_info`).

    Attributes
    ----------
    rail : Beam
        The rail: its rigidity, mass per length and damping (its span and modes are the
        bridge's).
    """

    rail: Beam
    kp: float = _TRACK_LAYERS["kp"]
    cp: float = _TRACK_LAYERS["cp"]
    ms: float = _TRACK_LAYERS["ms"]
    kb: float = _TRACK_LAYERS["kb"]
    cb: float = _TRACK_LAYERS["cb"]
    mba: float = _TRACK_LAYERS["mba"]
    kf: float = _TRACK_LAYERS["kf"]
    cf: float = _TRACK_LAYERS["cf"]
    spacing: float = quantity("m", doc="sleeper spacing", typical=(0.3, 1.2))
    model: str = choice(
        TRACK_MODELS,
        doc="paper: the layers in the span's sine modes, rigid approaches; discrete: rails "
        "on discrete pads and sleepers along the whole line, approaches included",
        default="paper",
    )
    approach: float = quantity(
        "m",
        "nonnegative",
        doc="length of track before and after the bridge (discrete track)",
        default=30.0,
        typical=(0.0, 2000.0),
    )
    elements_per_spacing: int = integer(
        doc="rail finite elements per sleeper spacing (discrete track)",
        typical=(1, 16),
        default=2,
    )
    rail_theory: str = choice(
        ("euler-bernoulli", "timoshenko"),
        doc="beam theory of the rail elements (discrete track)",
        default="euler-bernoulli",
    )
    rail_ends: str = choice(
        ("track", "hinged", "clamped"),
        doc="the rails at the line's two ends (discrete track): track (the track goes on "
        "beyond, condensed statically and smooth, and the wheels ride it there), or rigid "
        "ground beyond with the rails hinged (deflection held) or clamped (deflection and "
        "slope held)",
        default="track",
    )
    start: str = choice(
        ("moving", "rest"),
        doc="the state at t = 0 (discrete track): moving (the static solution as it moves "
        "on with the wheels: its velocities, and the accelerations that balance the "
        "equations of motion) or rest (the static solution at rest, as the paper's model "
        "starts)",
        default="moving",
    )
    vehicle_scheme: str = choice(
        VEHICLE_SCHEMES,
        doc="Newmark's beta of the vehicle's DOFs (discrete track; the line's is 1/4): "
        "fox-goodwin (beta = 1/12: the vehicle's own modes and the wheels' resonance on "
        "the track without their period error of second order; conditionally stable, "
        "checked at every run) or average (beta = 1/4, as the line: unconditionally stable)",
        default="fox-goodwin",
    )
    rail_kGA: float = quantity(
        "N",
        "nonnegative",
        doc="shear rigidity kappa G A of the rail (timoshenko; 0 with euler-bernoulli)",
        default=0.0,
        typical=(1e7, 1e10),
    )
    transition_length: float = quantity(
        "m",
        "nonnegative",
        doc="length of the transition zone behind each abutment (discrete track; 0: none)",
        default=0.0,
        typical=(1.0, 100.0),
    )
    transition_kf: float = quantity(
        "N/m",
        "nonnegative",
        doc="subgrade stiffness per rail seat at the abutments, going linearly to kf over "
        "transition_length (discrete track; 0: kf everywhere)",
        default=0.0,
        typical=_LAYER_K,
    )

    def __post_init__(self):
        super().__post_init__()
        if self.rail_theory == "timoshenko" and self.rail_kGA == 0:
            raise ParameterError(
                "Track.rail_kGA = 0 N with rail_theory = 'timoshenko': give the rail's shear "
                "rigidity kappa G A (> 0, about 2e8 N for UIC60)"
            )


# --------------------------------------------------------------------------- vehicle
_INERTIA = (10.0, 1e7)  # kg m^2: wheelset to car body
_HEIGHT = (0.1, 5.0)  # m above rail


@dataclass(frozen=True, kw_only=True)
class Body(Params):
    """A rigid body: mass, principal moments of inertia about its centre of gravity.

    Every field is described by its metadata (see :func:`field_info`).
    """

    mass: float = quantity("kg", doc="mass", typical=(100.0, 1.5e5))
    Ix: float = quantity("kg m^2", doc="roll inertia", typical=_INERTIA)
    Iy: float = quantity(
        "kg m^2", "nonnegative", doc="pitch inertia (0 for a wheelset)", typical=_INERTIA
    )
    Iz: float = quantity("kg m^2", doc="yaw inertia", typical=_INERTIA)
    height: float = quantity(
        "m", "nonnegative", doc="height of the centre of gravity above rail", typical=_HEIGHT
    )


_SUSPENSION_K = (1e4, 1e8)  # N/m per side: air springs to stiff axle-box guides
_SUSPENSION_C = (1e2, 1e6)  # N s/m per side


@dataclass(frozen=True, kw_only=True)
class Suspension(Params):
    """One suspension stage, per side: a spring-damper in each of x, y, z.

    Every field is described by its metadata (see :func:`field_info`).
    """

    kz: float = quantity("N/m", doc="vertical stiffness per side", typical=_SUSPENSION_K)
    cz: float = quantity(
        "N s/m", "nonnegative", doc="vertical damping per side", typical=_SUSPENSION_C
    )
    ky: float = quantity("N/m", doc="lateral stiffness per side", typical=_SUSPENSION_K)
    cy: float = quantity(
        "N s/m", "nonnegative", doc="lateral damping per side", typical=_SUSPENSION_C
    )
    kx: float = quantity("N/m", doc="longitudinal stiffness per side", typical=_SUSPENSION_K)
    cx: float = quantity(
        "N s/m", "nonnegative", doc="longitudinal damping per side", typical=_SUSPENSION_C
    )
    semi_spacing: float = quantity(
        "m", doc="lateral half distance between the two sides", typical=(0.3, 1.5)
    )
    height: float = quantity(
        "m", "nonnegative", doc="height of the stage above rail", typical=_HEIGHT
    )


@dataclass(frozen=True, kw_only=True)
class Car(Params):
    """A car: car body, two bogies, four wheelsets, two suspension stages.

    The spacings are described by their metadata (see :func:`field_info`);
    ``axle_semi_spacing < bogie_semi_spacing`` is required.

    Attributes
    ----------
    body : Body
        The car body.
    bogie : Body
        Each of the two bogies.
    wheelset : Body
        Each of the four wheelsets (no pitch: ``Iy`` may be 0).
    primary : Suspension
        Between each bogie and its two wheelsets.
    secondary : Suspension
        Between the car body and each bogie.
    """

    _ORDER = (("axle_semi_spacing", "bogie_semi_spacing", False),)

    body: Body
    bogie: Body
    wheelset: Body
    primary: Suspension
    secondary: Suspension
    bogie_semi_spacing: float = quantity(
        "m", doc="l_b: car centre to bogie centre", typical=(2.0, 15.0)
    )
    axle_semi_spacing: float = quantity("m", doc="l_w: bogie centre to axle", typical=(0.5, 2.5))
    contact_semi_spacing: float = quantity(
        "m", doc="half distance between wheel-rail contacts", typical=(0.4, 1.0)
    )


@dataclass(frozen=True, kw_only=True)
class Contact(Params):
    """Wheel-rail contact: vertically linearised or non-linear Hertz, laterally a spring or creep.

    Every field is described by its metadata (see :func:`field_info`). ``model = "hertz"``
    is the non-linear law ``P = (delta / G)^(3/2)`` with loss of contact (it needs
    ``stiffness = 0``); ``lateral = "creep"`` replaces the lateral spring per wheel by
    Kalker's linear creep forces and the gravitational stiffness of each wheelset
    (:mod:`ttbis_core.creep`).
    """

    hertz_G: float = quantity(
        "m/N^(2/3)", doc="Hertz constant G of delta = G P^(2/3)", typical=(1e-8, 2e-7)
    )
    wheel_radius: float = quantity("m", doc="rolling radius of the wheels", typical=(0.2, 0.7))
    stiffness: float = quantity(
        "N/m",
        "nonnegative",
        doc="vertical stiffness; 0 means linearised Hertz at the static load",
        typical=(5e7, 1e11),
    )
    lateral_stiffness: float = quantity(
        "N/m", doc="lateral wheel-rail restraint per wheel", typical=(1e5, 1e9)
    )
    model: str = choice(
        ("linear", "hertz"),
        doc="vertical law: linear (the spring linearised at the static load, may pull) or "
        "hertz (P = (delta / G)^(3/2), no tension: the wheel lifts off and lands)",
        default="linear",
    )
    lateral: str = choice(
        ("spring", "creep"),
        doc="lateral law: spring (lateral_stiffness per wheel) or creep (Kalker's linear "
        "creep, equivalent conicity, gravitational stiffness)",
        default="spring",
    )
    hertz_peak: float = quantity(
        "-",
        doc="largest contact force, in static wheel loads, that the hertz model's step "
        "limit covers (a run exceeding it warns)",
        default=3.0,
        typical=(1.2, 10.0),
    )
    conicity: float = quantity(
        "-",
        doc="equivalent conicity lambda_e of the wheel-rail pair",
        default=0.15,
        typical=(0.01, 0.6),
    )
    young_modulus: float = quantity(
        "Pa", doc="Young's modulus of wheel and rail steel", default=2.1e11, typical=(1e11, 3e11)
    )
    poisson: float = quantity(
        "-",
        "ratio",
        doc="Poisson's ratio of wheel and rail steel (0 to 0.5)",
        default=0.3,
        typical=(0.2, 0.35),
    )
    rail_profile_radius: float = quantity(
        "m",
        doc="transverse radius of the rail head at the contact",
        default=0.3,
        typical=(0.08, 1.0),
    )
    wheel_profile_radius: float = quantity(
        "m",
        "nonnegative",
        doc="transverse radius of the wheel tread at the contact (convex); 0: a conical tread",
        default=0.0,
        typical=(0.1, 10.0),
    )

    def __post_init__(self):
        super().__post_init__()
        if self.model == "hertz" and self.stiffness != 0.0:
            raise ParameterError(
                f"contact.stiffness = {self.stiffness:g} N/m applies to the linear model only; "
                "set contact.stiffness = 0 with contact.model = 'hertz' (the Hertz law sets it)"
            )
        if self.poisson > 0.5:
            raise ParameterError(
                f"contact.poisson = {self.poisson:g} is out of range: a finite number in [0, 0.5]"
            )


@dataclass(frozen=True, kw_only=True)
class Train(Params):
    """Identical cars in a row.

    ``cars`` and ``gap`` are described by their metadata (see :func:`field_info`).

    Attributes
    ----------
    car : Car
        The car, repeated ``cars`` times.
    """

    car: Car
    cars: int = integer(doc="number of cars", typical=(1, 200))
    gap: float = quantity(
        "m",
        doc="distance between the last axle of a car and the next car's first",
        typical=(0.5, 20.0),
    )


#: the random profiles ``Irregularity.spectrum`` chooses from
SPECTRUM_CHOICES = ("paper", *SPECTRA, "measured", "none")
#: the rails a local defect can be on
RAIL_CHOICES = ("both", "right", "left")


@dataclass(frozen=True, kw_only=True)
class Irregularity(Params):
    """Track irregularity: the paper's Eq. 14, a standard spectrum or a measured profile.

    Every field is described by its metadata (see :func:`field_info`);
    ``wavelength_min < wavelength_max`` is required. ``sigma``, ``wavelength_min`` and
    ``wavelength_max`` shape the paper's Eq. 14 (vertical, one profile per rail); a standard
    ``spectrum`` (:mod:`ttbis_core.spectra`) gives vertical and lateral profiles of both rails
    over its band (``band_min``, ``band_max``, within the spectrum's), with ``terms`` cosines
    per component; local defects (``joint_*``, ``weld_*``) are added to any profile. See
    :mod:`ttbis_core.irregularity`.
    """

    _ORDER = (("wavelength_min", "wavelength_max", False),)

    enabled: bool = flag(doc="rails have the random irregularity (false: smooth rails)")
    seed: int = integer("nonnegative", doc="seed of the random phases", typical=(0, math.inf))
    sigma: float = quantity(
        "m",
        doc="standard deviation of the profile (sets A_r; spectrum = 'paper')",
        typical=(1e-5, 2e-2),
    )
    terms: int = integer(
        doc="number of cosine terms N (per component for a standard spectrum)", typical=(10, 5000)
    )
    wavelength_min: float = quantity(
        "m", doc="shortest wavelength (spectrum = 'paper')", typical=(0.05, 25.0)
    )
    wavelength_max: float = quantity(
        "m", doc="longest wavelength (spectrum = 'paper')", typical=(5.0, 500.0)
    )
    ramp: float = quantity(
        "m", "nonnegative", doc="length of the fade-in after x = 0", typical=(0.1, 100.0)
    )
    spectrum: str = choice(
        SPECTRUM_CHOICES,
        doc="the random profile: 'paper' (Eq. 14, vertical), a standard spectrum (vertical "
        "and lateral, see ttbis_core.spectra), 'measured' (measured_file) or 'none'",
        default="paper",
    )
    band_min: float = quantity(
        "m",
        "nonnegative",
        doc="shortest wavelength of a standard spectrum (0: where the spectrum starts)",
        default=0.0,
        typical=(0.5, 25.0),
    )
    band_max: float = quantity(
        "m",
        "nonnegative",
        doc="longest wavelength of a standard spectrum (0: where the spectrum ends)",
        default=0.0,
        typical=(5.0, 300.0),
    )
    measured_file: str = text(
        doc="CSV of a measured profile (spectrum = 'measured'): x, vertical.right, "
        "vertical.left, lateral.right, lateral.left in m",
        default="",
    )
    joint_depth: float = quantity(
        "m",
        "nonnegative",
        doc="depth of a dipped joint (0: none)",
        default=0.0,
        typical=(1e-4, 1e-2),
    )
    joint_length: float = quantity(
        "m", doc="length of the dipped joint's V", default=1.0, typical=(0.1, 5.0)
    )
    joint_x: float = quantity(
        "m", "any", doc="position of the dipped joint", default=0.0, typical=(-1e3, 1e5)
    )
    joint_rail: str = choice(RAIL_CHOICES, doc="rail of the dipped joint", default="both")
    joint_spacing: float = quantity(
        "m",
        "nonnegative",
        doc="repeat the dipped joint every this many metres from joint_x on (0: one only)",
        default=0.0,
        typical=(5.0, 200.0),
    )
    weld_depth: float = quantity(
        "m",
        "any",
        doc="depth of a weld's cosine dip (negative: a crown; 0: none)",
        default=0.0,
        typical=(-2e-3, 2e-3),
    )
    weld_wavelength: float = quantity(
        "m", doc="wavelength of the weld's cosine dip", default=0.5, typical=(0.05, 3.0)
    )
    weld_x: float = quantity(
        "m", "any", doc="position of the weld", default=0.0, typical=(-1e3, 1e5)
    )
    weld_rail: str = choice(RAIL_CHOICES, doc="rail of the weld", default="both")
    weld_spacing: float = quantity(
        "m",
        "nonnegative",
        doc="repeat the weld every this many metres from weld_x on (0: one only)",
        default=0.0,
        typical=(5.0, 200.0),
    )

    def __post_init__(self):
        super().__post_init__()
        _check_profile_source(self)


def _check_profile_source(irr):
    """Refuse a band outside a standard spectrum's, or fields the chosen spectrum ignores."""
    name = irr.spectrum
    if name not in SPECTRA:
        for f in ("band_min", "band_max"):
            if getattr(irr, f):
                raise ParameterError(
                    f"Irregularity.{f} = {getattr(irr, f)!r} m applies to a standard spectrum "
                    f"only, not to spectrum = {name!r}; set it to 0"
                )
    else:
        low, high = SPECTRA[name].band
        shortest, longest = irr.band_min or low, irr.band_max or high
        if not low <= shortest < longest <= high:
            raise ParameterError(
                f"Irregularity: the band {shortest:g} to {longest:g} m (band_min, band_max) "
                f"must lie within {low:g} to {high:g} m, where spectrum {name!r} is defined, "
                "and band_min < band_max"
            )
    for kind, length in (("joint", "joint_length"), ("weld", "weld_wavelength")):
        spacing = getattr(irr, f"{kind}_spacing")
        if 0 < spacing < getattr(irr, length):
            raise ParameterError(
                f"Irregularity.{kind}_spacing = {spacing!r} m is shorter than {length} = "
                f"{getattr(irr, length)!r} m: repeated defects may not overlap"
            )
    if (name == "measured") != bool(irr.measured_file):
        raise ParameterError(
            f"Irregularity: spectrum = {name!r} with measured_file = {irr.measured_file!r}; "
            "a measured profile needs spectrum = 'measured' and a measured_file, and only then"
        )


# --------------------------------------------------------------------------- 2-D vehicles
_VEHICLE_K = (1e4, 1e9)  # N/m
_VEHICLE_C = (1e2, 1e7)  # N s/m


@dataclass(frozen=True, kw_only=True)
class MovingForce(Params):
    """A constant vertical force (Fryba's moving load).

    ``force`` is described by its metadata (see :func:`field_info`).
    """

    force: float = quantity("N", doc="the moving force", typical=(1e3, 1e7))


@dataclass(frozen=True, kw_only=True)
class SprungMass(Params):
    """Biggs' one-axle sprung mass: a mass on a spring-damper riding the beam.

    Every field is described by its metadata (see :func:`field_info`).
    """

    mass: float = quantity("kg", doc="sprung mass M_v", typical=(10.0, 1e6))
    k: float = quantity("N/m", doc="suspension stiffness", typical=_VEHICLE_K)
    c: float = quantity("N s/m", "nonnegative", doc="suspension damping", typical=_VEHICLE_C)


@dataclass(frozen=True, kw_only=True)
class RigidBeamVehicle(Params):
    """Yang & Wu's two-axle suspended rigid beam: bounce and pitch on two suspensions.

    Every field is described by its metadata (see :func:`field_info`).
    """

    mass: float = quantity("kg", doc="mass of the rigid beam", typical=(100.0, 2e6))
    pitch_inertia: float = quantity("kg m^2", doc="pitch inertia", typical=(1e2, 1e9))
    k: float = quantity("N/m", doc="suspension stiffness per axle", typical=_VEHICLE_K)
    c: float = quantity(
        "N s/m", "nonnegative", doc="suspension damping per axle", typical=_VEHICLE_C
    )
    axle_spacing: float = quantity("m", doc="distance between the two axles", typical=(1.0, 30.0))


#: how a load train's axles act on the bridge (see :class:`LoadTrainVehicle`)
LOAD_TRAIN_MODELS = ("moving-force", "interaction")


@dataclass(frozen=True, kw_only=True)
class LoadTrainVehicle(Params):
    """A load train (HSLM-A, HSLM-B, a real train) of :mod:`ttbis_core.load_trains`, per axle.

    ``model = "moving-force"``: each axle is its constant load. ``model = "interaction"``:
    each axle is an unsprung mass on the beam (through a contact spring) carrying a sprung
    mass on a spring-damper, as EN 1991-2 (6.4.6.4) allows; the sprung mass of axle ``i``
    is ``P_i / g - unsprung_mass``, so the static axle loads are the train's. On a bridge
    with two rails each axle load is shared half on the right and half on the left rail.
    The numeric fields are described by their metadata (see :func:`field_info`).

    Attributes
    ----------
    train : str
        Its name, one of :func:`ttbis_core.load_trains.names` (``HSLM-A1``...).
    """

    train: str = text(
        name=True, doc="the load train: HSLM-A1..A10, a real train (ICE2, TALGO-350, AVE-S100)..."
    )
    model: str = choice(
        LOAD_TRAIN_MODELS,
        doc="moving-force: constant axle loads; interaction: per axle an unsprung and a "
        "sprung mass",
        default="moving-force",
    )
    unsprung_mass: float = quantity(
        "kg",
        doc="interaction: unsprung mass per axle (wheelset, axle boxes)",
        default=2000.0,
        typical=(100.0, 4000.0),
    )
    suspension_k: float = quantity(
        "N/m",
        doc="interaction: suspension stiffness per axle (sprung over unsprung mass)",
        default=3.06e5,
        typical=_VEHICLE_K,
    )
    suspension_c: float = quantity(
        "N s/m",
        "nonnegative",
        doc="interaction: suspension damping per axle",
        default=2.0e4,
        typical=_VEHICLE_C,
    )
    contact_k: float = quantity(
        "N/m",
        doc="interaction: stiffness between the unsprung mass and the beam per axle (wheels "
        "and track)",
        default=1.85e8,
        typical=(1e7, 1e11),
    )

    def __post_init__(self):
        super().__post_init__()
        from .load_trains import names

        known = names()
        if self.train not in known:
            raise ParameterError(
                f"LoadTrainVehicle.train = {self.train!r} is not a load train; "
                f"choose one of {known}"
            )


# --------------------------------------------------------------------------- scenario
@dataclass(frozen=True, kw_only=True)
class Scenario(Params):
    """Everything one passage needs. Vary it with :func:`ttbis_core.with_overrides`.

    The run settings (``speed``, ``dt``, ``duration``, ``after_exit``, ``method``,
    ``output_every``) and the switches (``gravity``, ``geometric_stiffness``, ``with_track``)
    are described by their metadata (see :func:`field_info`).

    Attributes
    ----------
    case : str
        Name of the case the scenario was loaded from (the file's stem by default); not
        used by the model.
    bridge : Bridge or Span
        Two girders (3-D train) or a single span (2-D validation vehicles): the parameters
        of a registered bridge part (see :mod:`ttbis_core.parts`).
    track : Track or None
        The ballasted track; None for the 2-D cases. Used when ``with_track`` is true, its
        rail also without it (fixed to the girders). A part that needs it (``two-beams``)
        refuses a scenario without it with a :class:`~ttbis_core.errors.ParameterError`.
    vehicle : Train or MovingForce or SprungMass or RigidBeamVehicle or LoadTrainVehicle
        What crosses the bridge: the parameters of a registered vehicle part.
    contact : Contact or None
        Wheel-rail contact of a train (required by the ``train`` part); None for the 2-D
        vehicles.
    irregularity : Irregularity or None
        Track irregularity; None (or ``enabled = false``) for smooth rails.
    """

    case: str = ""
    # speed: crawling runs (static response) to beyond the fastest trains, covering the
    # moving-force validation up to alpha = 1 (239 m/s)
    speed: float = quantity("m/s", doc="train speed", typical=(0.01, 250.0))
    dt: float = quantity("s", doc="time step", typical=(1e-6, 2e-2))
    duration: float = quantity(
        "s", doc="analysis time (computed when after_exit > 0)", typical=(1e-3, 1e4)
    )
    after_exit: float = quantity(
        "s",
        "nonnegative",
        doc="if > 0: the run lasts until after_exit after the last axle has left the bridge "
        "(duration = (spans x span + train length + the discrete track's start on the "
        "approach) / speed + after_exit); 0: it lasts duration",
        default=0.0,
        typical=(0.0, 60.0),
    )
    method: str = choice(("rk4", "newmark"), doc="time integration")
    output_every: int = integer(doc="store every n-th step in the history", typical=(1, 1000))
    gravity: bool = flag(doc="weights of the vehicle act")
    geometric_stiffness: bool = flag(
        doc="add the geometric stiffness of the static preloads (suspension and contact)",
        default=True,
    )
    with_track: bool = flag(doc="TTBIS (ballasted track) or TBI (rail fixed to the girders)")
    bridge: Bridge | Span
    track: Track | None = None
    vehicle: Train | MovingForce | SprungMass | RigidBeamVehicle | LoadTrainVehicle
    contact: Contact | None = None
    irregularity: Irregularity | None = None

    def __post_init__(self):
        super().__post_init__()
        from .registry import check_needs, part_of

        check_needs(self)
        if self.after_exit > 0:
            train = part_of(self.vehicle).length_on(self.vehicle, self.bridge)
            exit_time = _exit_distance(self, train) / self.speed
            object.__setattr__(self, "duration", exit_time + self.after_exit)

    @property
    def is_3d(self) -> bool:
        """True for a vehicle part of the 3-D model (the train on two rails and two girders)."""
        from .registry import part_of

        return part_of(self.vehicle).is_3d


#: the discrete track's train starts with its last axle this far past the start of the line
#: (m; :func:`ttbis_core.coupled.system.start_position`)
START_MARGIN = 5.0


def _exit_distance(scenario: Scenario, train: float) -> float:
    """How far the first axle travels from ``t = 0`` until the last has left the bridge (m).

    Every span counts (``bridge.spans`` of ``bridge.length``). The paper's model starts the
    first axle at the bridge entrance; the discrete track starts it on the approach
    (:func:`ttbis_core.coupled.system.start_position`), that much farther from the exit.
    """
    bridge = scenario.bridge
    end = bridge.length * getattr(bridge, "spans", 1)
    if scenario.track is not None and getattr(scenario.track, "model", "paper") == "discrete":
        start = min(0.0, -scenario.track.approach + START_MARGIN + train)
        return end + train - start
    return end + train


def field_info(obj: object, name: str) -> dict[str, object]:
    """Metadata (unit, check, doc) of field ``name`` of a parameter dataclass.

    Parameters
    ----------
    obj : dataclass instance or class
        A parameter dataclass, e.g. a :class:`Track`.
    name : str
        One of its fields.

    Returns
    -------
    dict
        A copy of the field's metadata: ``unit``, ``doc`` and ``check`` or ``options``,
        and ``type`` and ``typical`` where set; empty for a nested or plain field.

    Raises
    ------
    KeyError
        When ``obj`` has no field ``name``.
    """
    for f in fields(obj):
        if f.name == name:
            return dict(f.metadata)
    raise KeyError(name)


def flatten(obj: object, prefix: str = "") -> dict[str, object]:
    """Flatten a nested parameter dataclass into ``{dotted.name: value}``.

    Parameters
    ----------
    obj : dataclass instance
        A parameter dataclass, e.g. a :class:`Scenario`.
    prefix : str
        Put in front of every name (``"vehicle.car."`` for the fields of a car).

    Returns
    -------
    dict
        ``{dotted field path: value}`` for every field that does not hold a dataclass
        (``None`` for an absent part such as ``track`` of a 2-D case).
    """
    out = {}
    for f in fields(obj):
        value = getattr(obj, f.name)
        key = prefix + f.name
        if is_dataclass(value):
            out.update(flatten(value, key + "."))
        else:
            out[key] = value
    return out
