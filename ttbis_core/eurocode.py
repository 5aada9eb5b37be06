"""The Eurocode values of the dynamic check of a railway bridge, and the checks themselves.

Each value says where it comes from and its status: ``verified`` (the standard's own text was
seen), ``corroborated`` (two or more independent secondary sources agree) or ``unverified``
(one source or memory), as the project's reference notes on the Eurocode record them: the
EN texts themselves were not at hand when this module was written, so every clause cited
below is where the value is published, and its status is the notes' status.

* Damping by span and material, EN 1991-2 6.4.6.3.1 Table 6.6 (corroborated).
* Additional damping for spans below 30 m, EN 1991-2 6.4.6.3.1(3), Eq. (6.13) / Fig. 6.15
  (unverified formula; it gives 0.30 % at 20 m, as a peer code does). It stands for
  vehicle-bridge interaction, so it is added to moving forces only.
* Frequency range of the acceleration check, EN 1990 A2.4.4.2.1: modes up to the largest of
  30 Hz, 1.5 f1 and f3 (unverified, one source). Applied by counting the modes up to it.
* Peak deck acceleration, EN 1990 A2.4.4.2.1(4): 3.5 m/s^2 ballasted, 5 m/s^2 direct-fastened
  track (corroborated).
* Vertical deflection L / 600, EN 1990 A2.4.4.2.3 (unverified; there it is under LM71 times
  its dynamic factor; here it is shown for the dynamic deflection of the load trains).
* Passenger comfort by car-body vertical acceleration, EN 1990 A2.4.4.3: 1.0 / 1.3 / 2.0 m/s^2
  for very good / good / acceptable (unverified); needs vehicles with bodies.
* Dynamic factors Phi_2 and Phi_3, EN 1991-2 6.4.5.2 (unverified: not in the project's
  reference notes), for comparison with the computed dynamic over static deflection.
* HSLM's validity for real trains, EN 1991-2 Annex E.1 (verified).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .errors import ParameterError

#: deck materials of Table 6.6
MATERIALS = ("steel", "composite", "prestressed", "reinforced")
#: the track forms of the acceleration limit
TRACKS = ("ballasted", "direct")

# EN 1991-2 6.4.6.3.1 Table 6.6 (corroborated): lower bound of damping, % of critical,
# (value for L >= 20 m, increase per metre below 20 m)
_TABLE_6_6 = {
    "steel": (0.5, 0.125),
    "composite": (0.5, 0.125),
    "prestressed": (1.0, 0.07),
    "reinforced": (1.5, 0.07),
}
_ACCELERATION_LIMIT = {"ballasted": 3.5, "direct": 5.0}  # m/s^2, EN 1990 A2.4.4.2.1(4)
_COMFORT = {"very good": 1.0, "good": 1.3, "acceptable": 2.0}  # m/s^2, EN 1990 A2.4.4.3
_FREQUENCY_FLOOR = 30.0  # Hz, EN 1990 A2.4.4.2.1
_DEFLECTION_RATIO = 600.0  # L / 600, EN 1990 A2.4.4.2.3
_ANNEX_E1 = {  # EN 1991-2 Annex E.1 (verified): HSLM covers real trains within these
    "axle_load": 170e3,  # N
    "length": 400.0,  # m
    "total_load": 10_000e3,  # N
}


@dataclass(frozen=True)
class Check:
    """One code check.

    Attributes
    ----------
    name : str
        What is checked, e.g. ``"peak deck acceleration"``.
    value : float
        The computed value (NaN when not evaluated).
    limit : float
        The limit (NaN when none).
    unit : str
        Unit of value and limit.
    passed : bool or None
        ``value <= limit``; None when not evaluated or informative only.
    clause : str
        Where the limit is published.
    status : str
        ``verified``, ``corroborated`` or ``unverified``, as for the values.
    note : str
        How the value was obtained or why it was not evaluated.
    """

    name: str
    value: float
    limit: float
    unit: str
    passed: bool | None
    clause: str
    status: str
    note: str = ""

    @property
    def verdict(self) -> str:
        """``"pass"``, ``"FAIL"`` or ``"not evaluated"`` / ``"info"``."""
        if self.passed is None:
            return "not evaluated" if math.isnan(self.value) else "info"
        return "pass" if self.passed else "FAIL"

    def row(self) -> dict:
        """The check as a dict (for tables), with its verdict.

        Returns
        -------
        dict
            The attributes and ``verdict``.
        """
        return {**asdict(self), "verdict": self.verdict}


def _choice(name, value, options):
    if value not in options:
        raise ParameterError(f"{name} must be one of {', '.join(options)}; got {value!r}")


def _positive(name, value, unit):
    if not (isinstance(value, int | float | np.floating) and math.isfinite(value) and value > 0):
        raise ParameterError(f"{name} must be a finite number > 0 {unit}, got {value!r}")


def damping(length: float, material: str) -> float:
    """The lower bound of the damping ratio of EN 1991-2 6.4.6.3.1 Table 6.6 (corroborated).

    Parameters
    ----------
    length : float
        Span L (m).
    material : str
        ``steel``, ``composite``, ``prestressed`` (prestressed concrete) or ``reinforced``
        (reinforced concrete; also filler beams).

    Returns
    -------
    float
        The ratio (not %): at L >= 20 m 0.5 %, 1.0 %, 1.5 % for steel and composite,
        prestressed, reinforced concrete; below, plus 0.125 % (steel, composite) or
        0.07 % (concrete) per metre under 20 m.
    """
    _positive("span length", length, "m")
    _choice("material", material, MATERIALS)
    base, slope = _TABLE_6_6[material]
    return (base + slope * max(20.0 - length, 0.0)) / 100


def additional_damping(length: float) -> float:
    """The additional damping of EN 1991-2 Eq. (6.13) for spans below 30 m (unverified formula).

    ``0.0187 L - 0.00064 L^2`` over ``1 - 0.0441 L - 0.0044 L^2 + 0.000255 L^3`` (in %), which
    stands for vehicle-bridge interaction and is added to moving-force analyses only.

    Parameters
    ----------
    length : float
        Span L (m).

    Returns
    -------
    float
        The ratio (not %); 0 for L >= 30 m. The formula's numerator vanishes at
        L = 0.0187 / 0.00064 = 29.2 m and is negative from there to 30 m (down to -0.005 %);
        an additional damping is not negative, so 0 is returned there (stated, not hidden:
        Fig. 6.15 ends at zero near 30 m).
    """
    _positive("span length", length, "m")
    if length >= 30.0:
        return 0.0
    top = 0.0187 * length - 0.00064 * length**2
    bottom = 1 - 0.0441 * length - 0.0044 * length**2 + 0.000255 * length**3
    return max(top / bottom, 0.0) / 100


def design_damping(length: float, material: str, moving_forces: bool) -> tuple[float, str]:
    """The damping ratio of the check: Table 6.6, plus Eq. (6.13) for moving forces.

    Parameters
    ----------
    length : float
        Span L (m).
    material : str
        One of :data:`MATERIALS`.
    moving_forces : bool
        True for a moving-force analysis, which gets the additional damping below 30 m (it
        stands for the interaction an interaction model computes).

    Returns
    -------
    tuple of (float, str)
        The ratio and a sentence saying where each part comes from.
    """
    zeta = damping(length, material)
    note = f"EN 1991-2 Table 6.6 ({material}, L = {length:g} m): {100 * zeta:.3f} % (corroborated)"
    extra = additional_damping(length) if moving_forces else 0.0
    if extra:
        note += f" + additional damping, Eq. (6.13): {100 * extra:.3f} % (unverified formula)"
    return zeta + extra, note


def frequency_limit(f1: float, f3: float) -> float:
    """The upper frequency of the acceleration check: max(30 Hz, 1.5 f1, f3) (unverified).

    Parameters
    ----------
    f1 : float
        First natural frequency (Hz).
    f3 : float
        Third natural frequency (Hz).

    Returns
    -------
    float
        Hz.
    """
    _positive("f1", f1, "Hz")
    _positive("f3", f3, "Hz")
    return max(_FREQUENCY_FLOOR, 1.5 * f1, f3)


def acceleration_modes(frequencies: np.ndarray) -> int:
    """How many modes the acceleration check counts: those up to :func:`frequency_limit`.

    Parameters
    ----------
    frequencies : numpy.ndarray
        The natural frequencies (Hz), ascending, at least three.

    Returns
    -------
    int
        The number of modes with ``f <= max(30 Hz, 1.5 f1, f3)`` (3 or more).
    """
    f = np.asarray(frequencies, dtype=float)
    if f.size < 3:
        raise ParameterError(f"need the first three frequencies at least, got {f.size}")
    return int(np.count_nonzero(f <= frequency_limit(f[0], f[2]) * (1 + 1e-12)))


def acceleration_limit(track: str) -> float:
    """The peak deck acceleration limit of EN 1990 A2.4.4.2.1(4) (corroborated).

    Parameters
    ----------
    track : str
        ``ballasted`` or ``direct`` (direct-fastened).

    Returns
    -------
    float
        3.5 or 5.0 m/s^2.
    """
    _choice("track", track, TRACKS)
    return _ACCELERATION_LIMIT[track]


def phi_2(length: float) -> float:
    """Phi_2 of EN 1991-2 6.4.5.2 (carefully maintained track; unverified).

    Parameters
    ----------
    length : float
        The determinant length L_phi (m); the span for a simply supported deck.

    Returns
    -------
    float
        ``1.44 / (sqrt(L) - 0.2) + 0.82``, kept within [1.00, 1.67].
    """
    _positive("determinant length", length, "m")
    return min(max(1.44 / (math.sqrt(length) - 0.2) + 0.82, 1.0), 1.67)


def phi_3(length: float) -> float:
    """Phi_3 of EN 1991-2 6.4.5.2 (standard maintenance; unverified).

    Parameters
    ----------
    length : float
        The determinant length L_phi (m).

    Returns
    -------
    float
        ``2.16 / (sqrt(L) - 0.2) + 0.73``, kept within [1.00, 2.00].
    """
    _positive("determinant length", length, "m")
    return min(max(2.16 / (math.sqrt(length) - 0.2) + 0.73, 1.0), 2.0)


def hslm_covers(positions: np.ndarray, loads: np.ndarray) -> list[Check]:
    """The conditions of EN 1991-2 Annex E.1 (verified) a real train can be checked against.

    HSLM covers a real train with axle loads up to 170 kN, length up to 400 m and total
    weight up to 10 000 kN (and coach lengths 18-27 m, bogie axle spacings 2.5-3.5 m,
    unsprung mass up to 2 t per axle, which an axle list does not give).

    Parameters
    ----------
    positions : numpy.ndarray
        Axle positions (m) from the first.
    loads : numpy.ndarray
        Axle loads (N).

    Returns
    -------
    list of Check
        Axle load, length and total weight, each with its limit.
    """
    clause = "EN 1991-2 Annex E.1"
    values = {
        "axle_load": ("largest axle load", float(np.max(loads)) / 1e3, "kN"),
        "length": ("train length", float(positions[-1] - positions[0]), "m"),
        "total_load": ("total weight", float(np.sum(loads)) / 1e3, "kN"),
    }
    checks = []
    for key, (name, value, unit) in values.items():
        limit = _ANNEX_E1[key] / (1e3 if unit == "kN" else 1.0)
        checks.append(
            Check(f"HSLM covers: {name}", value, limit, unit, value <= limit, clause, "verified")
        )
    return checks


def acceleration_check(
    peak: float, track: str, frequency: float, modes: int, lowpass: str | None = None
) -> Check:
    """The peak deck acceleration against its limit.

    Parameters
    ----------
    peak : float
        The largest |acceleration| of the deck over trains and speeds (m/s^2).
    track : str
        ``ballasted`` or ``direct``.
    frequency : float
        The frequency range's upper end (Hz), for the note.
    modes : int
        The modes counted, for the note (a modal solution).
    lowpass : str, optional
        The low-pass filter that set the frequency range instead (a finite-element deck,
        :mod:`ttbis_core.deck_acceleration`), for the note.

    Returns
    -------
    Check
        Clause EN 1990 A2.4.4.2.1(4), corroborated.
    """
    if lowpass is None:
        note = (
            f"modes up to max(30 Hz, 1.5 f1, f3) = {frequency:.1f} Hz counted ({modes} modes; "
            "frequency range unverified); no low-pass filter"
        )
    else:
        note = (
            f"low-passed at max(30 Hz, 1.5 f1, f3) = {frequency:.1f} Hz (frequency range "
            f"unverified): {lowpass}"
        )
    limit = acceleration_limit(track)
    return Check(
        f"peak deck acceleration ({track} track)",
        float(peak),
        limit,
        "m/s^2",
        bool(peak <= limit),
        "EN 1990 A2.4.4.2.1(4)",
        "corroborated",
        note,
    )


def deflection_check(peak: float, length: float) -> Check:
    """The peak dynamic deflection against L / 600 (informative; unverified).

    Parameters
    ----------
    peak : float
        The largest dynamic deflection (m).
    length : float
        Span (m).

    Returns
    -------
    Check
        Clause EN 1990 A2.4.4.2.3; the code applies L / 600 under LM71 times its dynamic
        factor, which this check does not compute: it compares the load trains' deflection.
    """
    limit = length / _DEFLECTION_RATIO
    return Check(
        "vertical deflection (L/600)",
        float(peak) * 1e3,
        limit * 1e3,
        "mm",
        bool(peak <= limit),
        "EN 1990 A2.4.4.2.3",
        "unverified",
        "dynamic deflection of the load trains; the code's check is under LM71 x Phi",
    )


def comfort_check(peak: float | None, level: str = "very good") -> Check:
    """Passenger comfort: the car body's peak vertical acceleration (unverified limits).

    Parameters
    ----------
    peak : float or None
        The largest car-body vertical acceleration (m/s^2); None when the model has no car
        bodies (moving forces), and the check is not evaluated.
    level : str, optional
        ``very good`` (1.0 m/s^2), ``good`` (1.3) or ``acceptable`` (2.0).

    Returns
    -------
    Check
        Clause EN 1990 A2.4.4.3.
    """
    _choice("comfort level", level, tuple(_COMFORT))
    limit = _COMFORT[level]
    name = f"passenger comfort, car-body acceleration ({level})"
    clause = "EN 1990 A2.4.4.3"
    if peak is None:
        note = "needs car bodies: the interaction model or 3-D cars, not moving forces"
        return Check(name, math.nan, limit, "m/s^2", None, clause, "unverified", note)
    return Check(name, float(peak), limit, "m/s^2", bool(peak <= limit), clause, "unverified")


def dynamic_factor_check(dynamic: float, static: float, length: float) -> list[Check]:
    """The dynamic factor, dynamic over static deflection, beside Phi_2 and Phi_3.

    Parameters
    ----------
    dynamic : float
        The largest dynamic deflection of the governing train (m).
    static : float
        That train's largest static deflection (m).
    length : float
        Span, the determinant length of a simply supported deck (m).

    Returns
    -------
    list of Check
        The factor against Phi_2 and against Phi_3 (informative: EN 1991-2 6.4.6.5(3) takes
        the more unfavourable of the HSLM's dynamic effects and LM71 times Phi).
    """
    _positive("static deflection", static, "m")
    factor = float(dynamic) / static
    checks = []
    for name, phi in (("Phi_2", phi_2(length)), ("Phi_3", phi_3(length))):
        checks.append(
            Check(
                f"dynamic factor y_dyn / y_stat vs {name}",
                factor,
                phi,
                "-",
                None,
                "EN 1991-2 6.4.5.2, 6.4.6.5(3)",
                "unverified",
                f"{name} = {phi:.3f} for L_phi = {length:g} m (informative)",
            )
        )
    return checks
