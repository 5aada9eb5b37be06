"""The deck acceleration within the frequency range of EN 1990 A2: a zero-phase low-pass.

EN 1990 A2.4.4.2.1 counts the deck acceleration of a dynamic analysis up to the largest of
30 Hz, 1.5 f1 and f3 (:func:`ttbis_core.eurocode.frequency_limit`; the range is unverified,
one source). The moving-force solution (:mod:`ttbis_core.moving_loads`) does it by summing
the modes up to that frequency. A finite-element girder (the discrete track,
:mod:`ttbis_core.coupled`) carries every frequency its mesh has, so its acceleration history
is filtered instead, as the code allows.

The filter is a Butterworth low-pass of order ``order`` (default 8) run forward and backward
(``scipy.signal.sosfiltfilt``): zero phase, so the peaks stay where they are, with the gain
``|H(f)|^2 = 1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^(2 order))`` (the bilinear
Butterworth squared). Butterworth because it has no ripple in the pass band (a mode below the
limit is neither raised nor lowered by more than the stated tolerance) and its gain is a
closed form. Its corner ``fc`` is placed above the limit so that the gain is ``pass_gain``
(default 0.99) at the limit itself: the modes the code counts pass (f3 is itself one of
them: on a simply supported span f3 governs whenever f1 > 3.33 Hz, and a filter with its
half-power point at f3 would halve mode 3). Order 8 then has its half-gain at 1.33 times
the limit and 1 % gain at 1.78 times it (mode 4 of a simply supported span lies at
16 / 9 = 1.78 f3). Content between the limit and 1.78 times it is passed in part: there a
filter and the modal count differ (the report says by how much).

The frequencies f1 and f3 of a two-girder bridge of simply supported spans are the closed
form of a simply supported beam carrying the track's mass, ``f_j = j^2 pi / (2 L^2)
sqrt(EI / mu)`` with ``mu`` the girder's plus the rail's plus, with the track, the sleepers'
and the ballast's per metre, for each girder; a single span (:class:`~ttbis_core.params.Span`)
uses its own ``EI``, ``mu``. A girder continuous over equal spans has its frequencies from an
eigen-analysis of the continuous beam (:func:`continuous_frequencies`: Hermite elements, the
deflection held at every support), with the same mass: its first is the simply supported
span's, its first N (N spans) cluster below the clamped span's 2.267 f1 (2 spans: f1 and
1.5622 f1, then 4 f1), so f3 is the third of that cluster for 3 spans or more. f3 read as the
third frequency of the whole girder is our reading of EN 1990 A2.4.4.2.1 for continuous
decks (the code's text was not seen); the 30 Hz then governs for spans like the viaduct's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from numbers import Integral, Real
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from scipy import linalg, signal

from .errors import ParameterError
from .eurocode import frequency_limit
from .line.elements import uniform_beam

if TYPE_CHECKING:
    from .params import Scenario

__all__ = [
    "LowPass",
    "bridge_frequencies",
    "continuous_frequencies",
    "deck_acceleration_peaks",
    "design",
    "filtered_accelerations",
    "girder_limit",
]

#: the default order of the Butterworth filter (applied twice: forward and backward)
ORDER = 8
#: the default gain at the EN 1990 A2 limit (the pass band's edge)
PASS_GAIN = 0.99
#: the fewest history samples per period of the limit the filter accepts
SAMPLES_PER_PERIOD = 4


@dataclass(frozen=True)
class LowPass:
    """A zero-phase Butterworth low-pass whose pass band ends at a given frequency.

    Attributes
    ----------
    limit : float
        The frequency up to which the content passes with at least ``pass_gain`` (Hz).
    fs : float
        The sampling rate (Hz).
    order : int
        The Butterworth order of one pass (forward and backward: twice it in effect).
    pass_gain : float
        The gain at ``limit``.
    corner : float
        The corner ``fc`` of one pass (Hz); the zero-phase gain there is 0.5.
    """

    limit: float
    fs: float
    order: int
    pass_gain: float
    corner: float

    def gain(self, frequency: np.ndarray | float) -> np.ndarray:
        """The zero-phase gain ``|H(f)|^2`` (closed form of the bilinear Butterworth).

        Parameters
        ----------
        frequency : array_like
            Hz, within [0, fs / 2).

        Returns
        -------
        numpy.ndarray
            ``1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^(2 order))``.
        """
        ratio = np.tan(np.pi * np.asarray(frequency, dtype=float) / self.fs) / math.tan(
            math.pi * self.corner / self.fs
        )
        return 1.0 / (1.0 + ratio ** (2 * self.order))

    def frequency_at(self, gain: float) -> float:
        """The frequency where the zero-phase gain is ``gain`` (Hz).

        Parameters
        ----------
        gain : float
            In (0, 1).

        Returns
        -------
        float
            The inverse of :meth:`gain`.
        """
        if not 0.0 < gain < 1.0:
            raise ParameterError(f"gain must be in (0, 1), got {gain!r}")
        ratio = (1.0 / gain - 1.0) ** (1.0 / (2 * self.order))
        return self.fs / math.pi * math.atan(ratio * math.tan(math.pi * self.corner / self.fs))

    def describe(self) -> str:
        """The filter in one sentence, for the output.

        Returns
        -------
        str
            Type, order, the limit and the frequencies of half and 1 % gain.
        """
        return (
            f"zero-phase Butterworth low-pass (order {self.order}, forward and backward) "
            f"at the EN 1990 A2 limit {self.limit:.2f} Hz: gain {self.pass_gain:g} there, "
            f"0.5 at {self.frequency_at(0.5):.2f} Hz, 0.01 at {self.frequency_at(0.01):.2f} Hz "
            f"(sampled at {self.fs:g} Hz)"
        )

    def apply(self, values: np.ndarray) -> np.ndarray:
        """Filter a uniformly sampled history (forward and backward).

        Parameters
        ----------
        values : array_like
            The samples, 1-D, finite, at least three.

        Returns
        -------
        numpy.ndarray
            The filtered samples. The ends are padded by odd reflection over about six
            periods of the limit (or the whole record, if shorter).
        """
        x = np.asarray(values, dtype=float)
        if x.ndim != 1 or x.size < 3:
            raise ParameterError(f"a history must be 1-D with 3 samples or more, got {x.shape}")
        if not np.all(np.isfinite(x)):
            raise ParameterError("the history holds NaN or infinite values: nothing filtered")
        sos = signal.butter(self.order, self.corner, fs=self.fs, output="sos")
        pad = min(x.size - 1, int(math.ceil(6 * self.fs / self.limit)))
        return signal.sosfiltfilt(sos, x, padtype="odd", padlen=pad)


def design(limit: float, fs: float, order: int = ORDER, pass_gain: float = PASS_GAIN) -> LowPass:
    """The low-pass whose zero-phase gain is ``pass_gain`` at ``limit``.

    Parameters
    ----------
    limit : float
        The pass band's edge (Hz), the EN 1990 A2 limit; > 0.
    fs : float
        The sampling rate (Hz), at least :data:`SAMPLES_PER_PERIOD` times ``limit``.
    order : int, optional
        The Butterworth order of one pass, 1 to 20 (default 8).
    pass_gain : float, optional
        The gain at ``limit``, in [0.5, 1) (default 0.99; 0.5 puts the corner at the limit).

    Returns
    -------
    LowPass
        The filter.

    Raises
    ------
    ParameterError
        For a limit, rate, order or gain out of range, or a rate too low for the limit.
    """
    for name, value in (("limit", limit), ("fs", fs)):
        if not (_real(value) and math.isfinite(value) and value > 0):
            raise ParameterError(f"{name} must be a finite number > 0 Hz, got {value!r}")
    if not (isinstance(order, Integral) and not isinstance(order, bool) and 1 <= order <= 20):
        raise ParameterError(f"order must be an integer in [1, 20], got {order!r}")
    if not (_real(pass_gain) and 0.5 <= pass_gain < 1.0):
        raise ParameterError(f"pass_gain must be in [0.5, 1), got {pass_gain!r}")
    if limit > fs / SAMPLES_PER_PERIOD:
        raise ParameterError(
            f"limit {limit:.4g} Hz needs a history sampled at {SAMPLES_PER_PERIOD} times it "
            f"or more, got {fs:g} Hz: store the history more often (output_every)"
        )
    ratio = (1.0 / pass_gain - 1.0) ** (-1.0 / (2 * order))  # tan(pi fc / fs) / tan(pi f / fs)
    corner = fs / math.pi * math.atan(ratio * math.tan(math.pi * limit / fs))
    return LowPass(float(limit), float(fs), int(order), float(pass_gain), corner)


def _real(value) -> bool:
    """A real number, not a boolean."""
    return isinstance(value, Real) and not isinstance(value, bool)


def _girder_mass(scenario: Scenario, girder) -> float:
    """The girder's mass per metre plus the track's it carries (kg/m)."""
    track = scenario.track
    if track is None:
        return girder.mu
    mu = girder.mu + track.rail.mu
    if scenario.with_track:
        mu += (track.ms + track.mba) / track.spacing
    return mu


#: Hermite elements per span of :func:`continuous_frequencies` (its first 3 frequencies
#: within 2e-5 of the closed forms of 1 and 2 spans: tests/test_deck_acceleration.py)
CONTINUOUS_ELEMENTS = 24


@lru_cache(maxsize=64)
def _continuous_eigenvalues(spans: int, count: int) -> tuple[float, ...]:
    """``omega_j L^2 sqrt(mu / EI)`` of a beam continuous over ``spans`` equal spans."""
    n = CONTINUOUS_ELEMENTS
    K, M = uniform_beam(spans * n, float(spans), 1.0, 1.0)
    free = np.setdiff1d(np.arange(K.shape[0]), 2 * n * np.arange(spans + 1))
    w2 = linalg.eigh(
        K[np.ix_(free, free)],
        M[np.ix_(free, free)],
        eigvals_only=True,
        subset_by_index=[0, count - 1],
    )
    return tuple(np.sqrt(w2))


def continuous_frequencies(
    spans: int, length: float, EI: float, mu: float, count: int = 3
) -> np.ndarray:
    """The lowest natural frequencies of a girder continuous over equal spans (Hz).

    An Euler-Bernoulli beam over ``spans`` spans of ``length``, pinned (deflection held) at
    both ends and every intermediate support, in :data:`CONTINUOUS_ELEMENTS` Hermite elements
    per span with consistent mass. One span is the simply supported beam,
    ``f_j = j^2 pi / (2 L^2) sqrt(EI / mu)``.

    Parameters
    ----------
    spans : int
        Number of equal spans (1 or more).
    length : float
        Each span's length (m).
    EI : float
        Flexural rigidity (N m^2).
    mu : float
        Mass per metre (kg/m).
    count : int
        How many frequencies.

    Returns
    -------
    numpy.ndarray
        The ``count`` lowest frequencies, ascending (Hz).

    Raises
    ------
    ParameterError
        For fewer than one span, or a count outside 1 to a quarter of the elements
        (``spans x CONTINUOUS_ELEMENTS / 4``).
    """
    if isinstance(spans, bool) or int(spans) != spans or spans < 1:
        raise ParameterError(f"spans = {spans!r}: a whole number of at least 1")
    most = int(spans) * CONTINUOUS_ELEMENTS // 4  # a quarter of the elements: resolved modes
    if isinstance(count, bool) or int(count) != count or not 1 <= count <= most:
        raise ParameterError(f"count = {count!r}: a whole number from 1 to {most}")
    lam = np.array(_continuous_eigenvalues(int(spans), int(count)))
    return lam / (2.0 * math.pi * length**2) * math.sqrt(EI / mu)


def bridge_frequencies(scenario: Scenario) -> dict[str, tuple[float, float]]:
    """f1 and f3 of each girder (Hz), carrying the track's mass.

    Simply supported spans: the closed form of a span, ``f3 = 9 f1``. A girder continuous
    over several spans: :func:`continuous_frequencies`, the first and the third of the whole
    girder.

    Parameters
    ----------
    scenario : Scenario
        With a two-girder bridge, or a single span.

    Returns
    -------
    dict of str to (float, float)
        ``{"right": (f1, f3), "left": (f1, f3)}`` for two girders, ``{"": (f1, f3)}`` for a
        single span.
    """
    bridge = scenario.bridge
    spans = getattr(bridge, "spans", 1) if getattr(bridge, "continuous", False) else 1
    girders = (
        {"": bridge}
        if not hasattr(bridge, "right")
        else {side: getattr(bridge, side) for side in ("right", "left")}
    )
    out = {}
    for side, girder in girders.items():
        mu = girder.mu if side == "" else _girder_mass(scenario, girder)
        if spans > 1:
            f = continuous_frequencies(spans, bridge.length, girder.EI, mu)
            out[side] = (float(f[0]), float(f[2]))
        else:
            f1 = math.pi / (2.0 * bridge.length**2) * math.sqrt(girder.EI / mu)
            out[side] = (f1, 9.0 * f1)
    return out


def girder_limit(scenario: Scenario) -> dict[str, float]:
    """The EN 1990 A2 limit max(30 Hz, 1.5 f1, f3) of each girder (Hz).

    Parameters
    ----------
    scenario : Scenario
        As for :func:`bridge_frequencies`.

    Returns
    -------
    dict of str to float
        Keyed as :func:`bridge_frequencies`.
    """
    frequencies = bridge_frequencies(scenario)
    return {side: frequency_limit(f1, f3) for side, (f1, f3) in frequencies.items()}


def _channels(frame: pd.DataFrame) -> list[str]:
    """The deck (girder) acceleration columns of a frame."""
    return [c for c in frame.columns if c.startswith("bridge.") and c.endswith(".acc")]


def _side(channel: str, limits: dict[str, float]) -> float:
    """The limit of the girder a channel belongs to (``bridge.<side>....``)."""
    side = channel.split(".")[1]
    if side in limits:
        return limits[side]
    if "" in limits:
        return limits[""]
    raise ParameterError(f"{channel}: no girder {side!r} on this bridge; give the limit instead")


def _limits(result, limit: float | None) -> dict[str, float]:
    """Each girder's limit, or the given one for every channel."""
    return girder_limit(result.scenario) if limit is None else {"": float(limit)}


def _rate(frame: pd.DataFrame) -> float:
    """The history's sampling rate, refusing a non-uniform one (Hz)."""
    t = frame.index.to_numpy(dtype=float)
    if t.size < 3:
        raise ParameterError(f"the history has {t.size} samples; the filter needs 3 or more")
    step = np.diff(t)
    if np.ptp(step) > 1e-6 * step.mean():
        raise ParameterError("the history is not uniformly sampled: it cannot be filtered")
    return 1.0 / step.mean()


def filtered_accelerations(
    result,
    limit: float | None = None,
    order: int = ORDER,
    pass_gain: float = PASS_GAIN,
) -> pd.DataFrame:
    """The deck acceleration histories of a run, low-passed at the EN 1990 A2 limit.

    Parameters
    ----------
    result : Result
        A run with a history (:func:`ttbis_core.simulate`); its ``bridge.*.acc`` columns.
    limit : float, optional
        The frequency limit (Hz) for every channel; default each girder's
        :func:`girder_limit`.
    order, pass_gain : optional
        Of the filter (:func:`design`).

    Returns
    -------
    pandas.DataFrame
        The filtered histories, the same column names and index as the run's frame; the
        filter of each column in ``attrs["filter"]`` (channel to :meth:`LowPass.describe`).

    Raises
    ------
    ParameterError
        When the run has no deck acceleration, or its history cannot be filtered.
    """
    frame = result.frame
    channels = _channels(frame)
    if not channels:
        raise ParameterError("the run has no deck acceleration (bridge.*.acc) to filter")
    limits = _limits(result, limit)
    fs = _rate(frame)
    out, notes = {}, {}
    for channel in channels:
        lowpass = design(_side(channel, limits), fs, order, pass_gain)
        out[channel] = lowpass.apply(frame[channel].to_numpy())
        notes[channel] = lowpass.describe()
    filtered = pd.DataFrame(out, index=frame.index)
    filtered.attrs["filter"] = notes
    return filtered


def deck_acceleration_peaks(
    result,
    limit: float | None = None,
    order: int = ORDER,
    pass_gain: float = PASS_GAIN,
) -> pd.DataFrame:
    """Each deck acceleration's peak: every step, the stored history, filtered.

    Parameters
    ----------
    result : Result
        A run with a history.
    limit : float, optional
        As for :func:`filtered_accelerations`.
    order, pass_gain : optional
        Of the filter (:func:`design`).

    Returns
    -------
    pandas.DataFrame
        One row per channel: ``peak`` (largest ``|a|`` over every step, m/s^2),
        ``history_peak`` (over the stored history), ``filtered_peak`` (of the filtered
        history), ``limit_hz`` (the pass band's edge) and ``filter`` (the sentence of
        :meth:`LowPass.describe`).
    """
    filtered = filtered_accelerations(result, limit, order, pass_gain)
    frame, peaks, limits = result.frame, result.peaks(), _limits(result, limit)
    rows = [
        {
            "channel": channel,
            "peak": float(peaks[channel]),
            "history_peak": float(frame[channel].abs().max()),
            "filtered_peak": float(filtered[channel].abs().max()),
            "limit_hz": _side(channel, limits),
            "filter": filtered.attrs["filter"][channel],
        }
        for channel in filtered.columns
    ]
    return pd.DataFrame(rows).set_index("channel")
