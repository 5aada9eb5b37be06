"""Loading parameter sets from ``data/*.toml`` and varying them by name.

A TOML leaf is either a plain value (strings, booleans) or a table
``{ value = ..., unit = "...", source = "..." }``; the unit must be the one the
field expects and every number must say where it comes from (``paper``,
``published: ...`` or ``reconstructed: ...``). A table may instead name another
file with ``file = "name.toml"``. Tables whose type is not fixed by their place
say it with ``kind``.
"""

from __future__ import annotations

import hashlib
import os
import tomllib
from dataclasses import MISSING, fields, is_dataclass, replace
from pathlib import Path

from .errors import ParameterError
from .params import (
    Beam,
    Body,
    Bridge,
    Car,
    Contact,
    Irregularity,
    MovingForce,
    RigidBeamVehicle,
    Scenario,
    Span,
    SprungMass,
    Suspension,
    Track,
    Train,
    flatten,
)

DATA_DIR = Path(os.environ.get("TTBIS_DATA", Path(__file__).resolve().parent.parent / "data"))

CASES = {
    "paper": "paper.toml",
    "moving-force": "moving_force.toml",
    "biggs": "biggs.toml",
    "yang-wu": "yang_wu.toml",
}

# the class of a nested table, by (parent class, field name); unions are resolved by `kind`
_NESTED = {
    (Bridge, "right"): Beam,
    (Bridge, "left"): Beam,
    (Track, "rail"): Beam,
    (Car, "body"): Body,
    (Car, "bogie"): Body,
    (Car, "wheelset"): Body,
    (Car, "primary"): Suspension,
    (Car, "secondary"): Suspension,
    (Train, "car"): Car,
    (Scenario, "track"): Track,
    (Scenario, "contact"): Contact,
    (Scenario, "irregularity"): Irregularity,
}
_KINDS = {
    (Scenario, "bridge"): {"two-beams": Bridge, "single-span": Span},
    (Scenario, "vehicle"): {
        "train": Train,
        "moving-force": MovingForce,
        "sprung-mass": SprungMass,
        "rigid-beam": RigidBeamVehicle,
    },
}
_META_KEYS = {"unit", "source", "note", "value"}

# fields of a girder that ``bridge.<field>`` sets on both girders of a two-beam bridge
BOTH_GIRDERS = ("EI", "mu", "damping", "damping_model", "rayleigh_f1", "rayleigh_f2")

# short override names -> dotted field paths
ALIASES = {
    "modes": "bridge.modes",
    "cars": "vehicle.cars",
    "irregularity": "irregularity.enabled",
    "seed": "irregularity.seed",
    "force": "vehicle.force",
}


def _read(path):
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError as exc:
        raise ParameterError(f"parameter file {path} not found") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML: {exc}") from exc


def _leaf(cls, f, raw, where):
    """The value of one field from its TOML entry, with unit and provenance checked."""
    meta = f.metadata
    if not meta:
        return raw
    if not isinstance(raw, dict):
        if meta.get("type") in (bool, str):
            return raw
        raise ParameterError(f"{where}: give {{ value, unit, source }} for a number, got {raw!r}")
    unknown = set(raw) - _META_KEYS
    if unknown:
        raise ParameterError(f"{where}: unknown keys {sorted(unknown)}")
    if "value" not in raw:
        raise ParameterError(f"{where}: missing 'value'")
    if raw.get("unit", meta["unit"]) != meta["unit"]:
        raise ParameterError(f"{where}: unit {raw['unit']!r} given, {meta['unit']!r} expected")
    if meta.get("type") not in (bool, str) and not raw.get("source"):
        raise ParameterError(f"{where}: missing 'source' (paper / published / reconstructed)")
    return raw["value"]


def _build(cls, table, where, folder):
    """Build dataclass ``cls`` from a TOML table (recursively)."""
    if "file" in table:
        path = folder / table["file"]
        return _build(cls, _read(path), str(path), path.parent)
    known = {f.name: f for f in fields(cls)}
    unknown = set(table) - set(known) - {"kind", "title", "note"}
    if unknown:
        raise ParameterError(
            f"{where}: unknown keys {sorted(unknown)} for {cls.__name__}; "
            f"valid keys: {', '.join(known)}"
        )
    values = {}
    for name, f in known.items():
        key = f"{where}: {name}"
        if name not in table:
            if f.metadata and f.default is not MISSING:
                continue  # optional: its default applies
            if (cls, name) in _KINDS or (cls, name) in _NESTED or f.metadata:
                if cls is Scenario and name in ("track", "contact", "irregularity"):
                    values[name] = None
                    continue
                raise ParameterError(f"{key}: missing")
            continue
        raw = table[name]
        if (cls, name) in _KINDS:
            options = _KINDS[(cls, name)]
            kind = raw.get("kind")
            if "file" in raw:
                kind = kind or _read(folder / raw["file"]).get("kind")
            if kind not in options:
                raise ParameterError(f"{key}: kind {kind!r} not one of {sorted(options)}")
            values[name] = _build(options[kind], raw, key, folder)
        elif (cls, name) in _NESTED:
            values[name] = _build(_NESTED[(cls, name)], raw, key, folder)
        else:
            values[name] = _leaf(cls, f, raw, key)
    try:
        return cls(**values)
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}") from None


def load_file(path):
    """Load a scenario from a TOML file."""
    path = Path(path)
    return _build(Scenario, _read(path), str(path), path.parent)


def load_case(name, overrides=None):
    """Load a named case (``paper``, ``moving-force``, ``biggs``, ``yang-wu``) and vary it.

    Parameters
    ----------
    name : str
        Case name, or a path to a TOML file.
    overrides : dict, optional
        ``{name: value}`` with the names of :func:`with_overrides`.

    Returns
    -------
    Scenario
    """
    if name in CASES:
        sc = load_file(DATA_DIR / CASES[name])
    elif str(name).endswith(".toml"):
        sc = load_file(name)
    else:
        raise ParameterError(f"unknown case {name!r}; choose one of {sorted(CASES)}")
    return with_overrides(sc, overrides or {})


def override_names(scenario):
    """Every name :func:`with_overrides` accepts for this scenario."""
    names = set(flatten(scenario))
    names -= {"case"}
    names |= {a for a, target in ALIASES.items() if target in names}
    if isinstance(scenario.bridge, Bridge):
        names |= {f"bridge.{leaf}" for leaf in BOTH_GIRDERS}
    if scenario.is_3d:
        names |= {n.replace("vehicle.car.", "car.") for n in names if n.startswith("vehicle.car.")}
    return sorted(names)


def _set(obj, path, value, full):
    head, _, rest = path.partition(".")
    if not is_dataclass(obj) or head not in {f.name for f in fields(obj)}:
        raise KeyError(full)
    if rest:
        return replace(obj, **{head: _set(getattr(obj, head), rest, value, full)})
    current = getattr(obj, head)
    if is_dataclass(current) or current is None:
        raise KeyError(full)
    return replace(obj, **{head: value})


def _expand(scenario, name):
    """The dotted field paths that an override name sets."""
    if name in ALIASES:
        return [ALIASES[name]]
    if isinstance(scenario.bridge, Bridge) and name.removeprefix("bridge.") in BOTH_GIRDERS:
        leaf = name.split(".")[1]
        return [f"bridge.right.{leaf}", f"bridge.left.{leaf}"]
    if name.startswith("car."):
        return ["vehicle." + name]
    return [name]


def with_overrides(scenario, overrides):
    """A copy of ``scenario`` with parameters changed by name.

    Names are dotted field paths (``bridge.length``, ``track.kp``,
    ``bridge.right.EI``, ``car.body.mass``) or short aliases (``speed``,
    ``modes``, ``cars``, ``irregularity``, ``seed``, ``force``). For the
    two-beam bridge, ``bridge.EI``, ``bridge.mu`` and ``bridge.damping`` set
    both beams. A bad name or value raises :class:`ParameterError` naming it,
    the value and what is allowed.
    """
    sc = scenario
    for name, value in overrides.items():
        for path in _expand(sc, name):
            try:
                sc = _set(sc, path, value, name)
            except KeyError:
                valid = ", ".join(override_names(scenario))
                raise ParameterError(
                    f"unknown parameter {name!r} for case {scenario.case!r}; valid names: {valid}"
                ) from None
            except ParameterError as exc:
                raise ParameterError(f"{name} = {value!r}: {exc}") from None
    return sc


def scenario_hash(scenario):
    """A stable short hash of every value of the scenario (for caches and sweep stores)."""
    text = repr(sorted(flatten(scenario).items()))
    return hashlib.sha256(text.encode()).hexdigest()[:16]
