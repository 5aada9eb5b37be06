"""The specification of a finite-element line: track over the whole line, bridge girders.

:class:`LineSpec` is a frozen parameter dataclass (a :class:`~ttbis_core.params.Params`): every
number carries its unit, admissible and typical range, and is checked on construction; the two
tables (the subgrade stiffness along x and the girders) are checked too and stored as tuples, so
the specification hashes (the coupled system's caches key on it).

The mesh rule (see :mod:`ttbis_core.line.mesh`): the approach, every span and the exit track are
each divided into the whole number of equal sleeper bays closest to their length over
``spacing`` (at least one), so that every span end is a sleeper position; a region whose bays
would differ from ``spacing`` by more than ``SPACING_TOLERANCE`` (relative) is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError
from ..params import Params, choice, flag, integer, quantity, track_layer_fields

#: largest relative difference between a region's sleeper bay and ``spacing`` (see mesh rule)
SPACING_TOLERANCE = 0.1

_LAYERS = track_layer_fields()  # the same declarations as params.Track's


def _finite(where: str, value: object, low: float = 0.0, strict: bool = True) -> float:
    """``value`` as a float above ``low`` (or at least ``low``), else a ParameterError."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{where} = {value!r} must be a number") from None
    ok = number > low if strict else number >= low
    if not math.isfinite(number) or not ok:
        bound = f"> {low:g}" if strict else f">= {low:g}"
        raise ParameterError(
            f"{where} = {value!r} is out of range: must be a finite number {bound}"
        )
    return number


@dataclass(frozen=True, kw_only=True)
class LineSpec(Params):
    """A straight two-rail line along x with an optional multi-span bridge.

    The line runs from ``x = -approach_before`` to ``x = spans * span_length +
    approach_after``; the bridge entrance is at ``x = 0``. The numeric and choice fields are
    described by their metadata (see :func:`ttbis_core.params.field_info`); point values of
    the layers act per rail seat (per sleeper and rail side), as in
    :class:`ttbis_core.params.Track`.

    Attributes
    ----------
    rail_kGA : float or None
        Shear rigidity kappa G A of the rail (N), needed by ``rail_theory = "timoshenko"``
        (about 2.4e8 N for a UIC60 rail: G = 79 GPa, A = 7.67e-3 m^2, kappa about 0.4); None for
        Euler-Bernoulli.
    subgrade : tuple of (float, float)
        ``((x0, k0), (x1, k1), ...)``: the subgrade stiffness (N/m per rail seat) at stations
        x (m), strictly increasing, linearly interpolated in between and constant beyond the
        first and last station (a transition zone behind an abutment); ``()``: ``kf``
        everywhere. The subgrade damping is ``cf`` everywhere.
    girders : tuple of (float, float, float)
        ``((EI, mu, zeta) right, (EI, mu, zeta) left)``: flexural rigidity (N m^2), mass per
        length (kg/m) and damping ratio of the girder under each rail, the same in every span;
        may be ``()`` when ``spans = 0``. The damping is Rayleigh, ``zeta`` at the first bending
        frequency of one span and at ``girder_f2`` (see :mod:`ttbis_core.line.assemble`).
    """

    spacing: float = quantity("m", doc="sleeper spacing", default=0.6, typical=(0.1, 1.2))
    approach_before: float = quantity(
        "m",
        "nonnegative",
        doc="length of track before the bridge entrance (x < 0)",
        default=30.0,
        typical=(0.0, 1000.0),
    )
    approach_after: float = quantity(
        "m",
        "nonnegative",
        doc="length of track after the bridge exit",
        default=30.0,
        typical=(0.0, 1000.0),
    )
    spans: int = integer(
        "nonnegative", "number of bridge spans (0: track alone)", (0, 50), default=1
    )
    span_length: float = quantity(
        "m", doc="length of each span", default=50.0, typical=(2.0, 200.0)
    )
    continuous: bool = flag(
        doc="girders continuous over the intermediate supports (false: a hinge at each)",
        default=False,
    )
    elements_per_spacing: int = integer(
        "count", "rail finite elements per sleeper bay", (1, 16), default=2
    )
    rail_theory: str = choice(
        ("euler-bernoulli", "timoshenko"),
        doc="rail beam theory (timoshenko needs rail_kGA)",
        default="euler-bernoulli",
    )
    rail_EI: float = quantity("N m^2", doc="rail flexural rigidity", typical=(1e5, 1e8))
    rail_mu: float = quantity("kg/m", doc="rail mass per length", typical=(10.0, 200.0))
    rail_kGA: float | None = None
    rail_damping: float = quantity(
        "-",
        "ratio",
        doc="rail damping ratio at the rail's pinned-pinned frequency between sleepers "
        "(stiffness-proportional)",
        default=0.01,
        typical=(0.0, 0.1),
    )
    rail_ends: str = choice(
        ("free", "hinged", "clamped", "track"),
        doc="rail ends at the ends of the line: free, hinged (deflection held), clamped "
        "(deflection and slope held) or track (joined to the track that goes on beyond, "
        "condensed statically: :mod:`ttbis_core.line.continuation`)",
        default="free",
    )
    kp: float = _LAYERS["kp"]
    cp: float = _LAYERS["cp"]
    ms: float = _LAYERS["ms"]
    kb: float = _LAYERS["kb"]
    cb: float = _LAYERS["cb"]
    mba: float = _LAYERS["mba"]
    kf: float = _LAYERS["kf"]
    cf: float = _LAYERS["cf"]
    subgrade: tuple = ()
    girders: tuple = ()
    girder_f2: float = quantity(
        "Hz",
        "nonnegative",
        doc="second Rayleigh frequency of the girders; 0: max(30 Hz, 1.5 f1, f3) of one span "
        "(the frequency range of EN 1991-2's dynamic analysis)",
        default=0.0,
        typical=(1.0, 1000.0),
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "subgrade", self._checked_subgrade())
        object.__setattr__(self, "girders", self._checked_girders())
        if self.rail_kGA is not None:
            object.__setattr__(self, "rail_kGA", _finite("LineSpec.rail_kGA", self.rail_kGA))
        if self.rail_theory == "timoshenko" and self.rail_kGA is None:
            raise ParameterError(
                "LineSpec.rail_kGA = None: rail_theory = 'timoshenko' needs the rail's shear "
                "rigidity kappa G A (N), a finite number > 0"
            )

    def _checked_subgrade(self) -> tuple:
        """The subgrade table as a tuple of float pairs, x strictly increasing, k > 0."""
        rows = []
        for i, row in enumerate(self.subgrade):
            if len(row) != 2:
                raise ParameterError(
                    f"LineSpec.subgrade[{i}] = {row!r} must be a pair (x in m, k in N/m)"
                )
            x = _finite(f"LineSpec.subgrade[{i}][0]", row[0], -math.inf)
            rows.append((x, _finite(f"LineSpec.subgrade[{i}][1]", row[1])))
        xs = [x for x, _ in rows]
        if any(b <= a for a, b in zip(xs, xs[1:], strict=False)):
            raise ParameterError(f"LineSpec.subgrade: x = {xs} must be strictly increasing (m)")
        return tuple(rows)

    def _checked_girders(self) -> tuple:
        """The girders as two (EI, mu, zeta) float triples (none without spans)."""
        if self.spans == 0 and not self.girders:
            return ()
        if len(self.girders) != 2:
            raise ParameterError(
                f"LineSpec.girders = {self.girders!r} must be two (EI N m^2, mu kg/m, zeta) "
                "triples, right then left (required when spans >= 1, else () or two triples)"
            )
        checked = []
        for side, girder in zip(("right", "left"), self.girders, strict=True):
            if len(girder) != 3:
                raise ParameterError(
                    f"LineSpec.girders ({side}) = {girder!r} must be (EI N m^2, mu kg/m, zeta)"
                )
            EI = _finite(f"LineSpec.girders ({side}) EI", girder[0])
            mu = _finite(f"LineSpec.girders ({side}) mu", girder[1])
            zeta = _finite(f"LineSpec.girders ({side}) zeta", girder[2], 0.0, strict=False)
            if zeta >= 1:
                raise ParameterError(
                    f"LineSpec.girders ({side}) zeta = {zeta!r} is out of range: must be in [0, 1)"
                )
            checked.append((EI, mu, zeta))
        return tuple(checked)

    @property
    def bridge_length(self) -> float:
        """Total length of the bridge, ``spans * span_length`` (m)."""
        return self.spans * self.span_length
