"""Numbers the paper's text quotes, for the notebooks' 'paper vs ours' tables.

Each entry: ``key -> (value, unit, where in the paper)``. These are the
paper's figures as printed; nothing here is used by the model.
"""

from __future__ import annotations

QUOTED = {
    # Fig. 10-12, 300 km/h on the 50 m bridge
    "ref.tbi.car0.bounce": (0.025, "m", "Fig. 10a, TBI"),
    "ref.ttbis.car0.bounce": (0.024, "m", "Fig. 10a, TTBIS"),
    "ref.tbi.car0.bounce.acc": (0.84, "m/s^2", "Fig. 10c, TBI"),
    "ref.ttbis.car0.bounce.acc": (0.79, "m/s^2", "Fig. 10c, TTBIS"),
    "ref.tbi.car0.sway": (4.31e-5, "m", "Fig. 10b, TBI"),
    "ref.ttbis.car0.sway": (2.2e-5, "m", "Fig. 10b, TTBIS: 'almost halved'"),
    # Table 5
    "table5.right.f": ((0.91, 3.62, 8.14, 14.46), "Hz", "Table 5, right bridge"),
    "table5.left.f": ((0.94, 3.75, 8.43, 14.99), "Hz", "Table 5, left bridge"),
    "table5.right.v": ((18.08, 72.32, 162.72, 289.28), "m/s", "Table 5, right bridge"),
    "table5.left.v": ((18.73, 74.93, 168.59, 299.72), "m/s", "Table 5, left bridge"),
    # Fig. 14-16, speed sweep 2-150 m/s
    "speed.tbi.car0.bounce": (6.3e-3, "m", "Fig. 14a, TBI, near 45 m/s"),
    "speed.ttbis.car0.bounce": (5.12e-3, "m", "Fig. 14a, TTBIS, near 45 m/s"),
    "speed.car0.bounce.at": (45.0, "m/s", "Fig. 14a, speed of the peak"),
    "speed.tbi.acc.first": (18.0, "m/s", "Fig. 14c, TBI first acceleration peak"),
    "speed.ttbis.acc.first": (20.0, "m/s", "Fig. 14c, TTBIS first acceleration peak"),
    "speed.tbi.acc.second": (69.0, "m/s", "Fig. 14c, TBI second acceleration peak"),
    "speed.ttbis.acc.second": (66.0, "m/s", "Fig. 14c, TTBIS second acceleration peak"),
    "speed.tbi.bridge.mid": (0.053, "m", "Fig. 16a, TBI maximum"),
    "speed.ttbis.bridge.mid": (0.025, "m", "Fig. 16a, TTBIS maximum"),
    "speed.bridge.first": (20.0, "m/s", "Fig. 16a, first bridge peak"),
    "speed.bridge.second": (75.0, "m/s", "Fig. 16a, second bridge peak"),
    # Fig. 17, spans 20/40/60/80 m at 300 km/h
    "span.car0.bounce": ((0.001, 0.013, 0.037, 0.06), "m", "Fig. 17a, L = 20, 40, 60, 80 m"),
    "span.car0.bounce.at": ((0.5, 0.63, 0.82, 1.03), "s", "Fig. 17a, times of the peaks"),
    # Fig. 22, pad stiffness
    "kp0.1.car0.bounce": (0.035, "m", "Fig. 22a, 0.1 k_p"),
    "kp.car0.bounce": (0.024, "m", "Fig. 22a, other k_p"),
    "kp0.1.car0.bounce.acc": (1.1, "m/s^2", "Fig. 22b, 0.1 k_p"),
    "kp.car0.bounce.acc": (0.8, "m/s^2", "Fig. 22b, other k_p"),
    # Fig. 24-26, motor car and four wagons
    "wagons.bounce": ((0.029, 0.047, 0.035, 0.016, 0.028), "m", "Fig. 24a, cars 0-4"),
    "wagons.bounce.at": ((0.75, 0.97, 1.21, 1.55, 1.9), "s", "Fig. 24a, times of the peaks"),
    "wagons.bridge.min": ((3, 7), "wagons", "Fig. 26, smallest bridge midpoint response"),
}


def quoted(key: str) -> float | tuple:
    """The quoted value of ``key`` (see :data:`QUOTED`).

    Parameters
    ----------
    key : str
        A key of :data:`QUOTED`, e.g. ``"ref.ttbis.car0.bounce"``.

    Returns
    -------
    float or tuple of float
        The value as the paper prints it (one per span, mode or car for some keys), in the
        unit :data:`QUOTED` gives.
    """
    return QUOTED[key][0]
