"""One run of a sweep, as executed in a worker: simulate a scenario, summarise it as peaks.

A task is ``(index, scenario, patterns, history_points)``; :func:`run_one` returns
``(index, Outcome)``. It is a module-level function so that it pickles for any executor.
A run that raises, or cannot be run, is an :class:`Outcome` too, with its message in
``status`` and no values.
"""

from __future__ import annotations

import fnmatch
import signal
import warnings
from typing import NamedTuple

import numpy as np
import pandas as pd

from ..deck_acceleration import deck_acceleration_peaks
from ..errors import TTBISError
from ..indices import flat
from ..simulate import simulate

__all__ = ["DECK", "DIED", "Outcome", "died", "error_status", "failed", "quiet_worker", "run_one"]

DIED = "error: worker died"
#: the prefix of the running quality indices among an outcome's columns (see ``ttbis_core.indices``)
INDEX = "index."
#: the prefix of the deck accelerations low-passed at the EN 1990 A2 frequency limit
#: (:func:`ttbis_core.deck_acceleration.deck_acceleration_peaks`), ``deck.<channel>``
DECK = "deck."


class Outcome(NamedTuple):
    """What one run sends back: peaks and peak times of the selected columns, status.

    Attributes
    ----------
    columns : tuple of str
        The selected output columns the run has (empty for a failed run).
    peaks : numpy.ndarray
        Max |value| of each column.
    times : numpy.ndarray
        When each peak occurred (s).
    status : str
        ``"ok"`` or ``"error: <message>"``.
    warnings : str
        The run's distinct warnings, ``"; "``-separated (``""`` if none).
    history : pandas.DataFrame or None
        The decimated history, when asked for.
    """

    columns: tuple
    peaks: np.ndarray
    times: np.ndarray
    status: str
    warnings: str = ""
    history: pd.DataFrame | None = None


def run_one(task: tuple) -> tuple[int, Outcome]:
    """Simulate one scenario and summarise it.

    Parameters
    ----------
    task : tuple
        ``(index, scenario, patterns, history_points)``: ``patterns`` selects the output
        columns (None for all), ``history_points > 0`` keeps a decimated history.

    Returns
    -------
    tuple
        ``(index, Outcome)``. Errors raised by the run are caught and put in the status,
        warnings it emits are collected in the outcome (not printed).
    """
    index, scenario, patterns, history_points = task
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        outcome = _attempt(scenario, patterns, history_points)
    return index, outcome._replace(warnings=_warning_text(caught))


def failed(status: str) -> Outcome:
    """The outcome of a run that gave no values.

    Parameters
    ----------
    status : str
        ``"error: <message>"``.

    Returns
    -------
    Outcome
        No columns, the given status.
    """
    return Outcome((), np.empty(0), np.empty(0), status)


def died() -> Outcome:
    """The outcome recorded for a run whose worker process died (twice, for local processes).

    Returns
    -------
    Outcome
        No columns, status ``"error: worker died"``.
    """
    return failed(DIED)


def error_status(exc: BaseException) -> str:
    """The status of a run that raised: ``"error: <message>"`` on one line.

    Parameters
    ----------
    exc : BaseException
        The error; a :class:`~ttbis_core.TTBISError` gives its message, anything else its
        type name too.

    Returns
    -------
    str
    """
    if isinstance(exc, TTBISError):
        text = str(exc) or type(exc).__name__
    else:
        text = f"{type(exc).__name__}: {exc}"
    return "error: " + " ".join(text.split())


def quiet_worker() -> None:
    """Worker initializer: leave Ctrl-C to the parent, which stops the sweep cleanly."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _attempt(scenario, patterns, history_points):
    """Simulate and summarise; a run that raises gives an error outcome."""
    try:
        wants, deck = _wants(patterns, INDEX), _wants(patterns, DECK)
        result = simulate(scenario, history=history_points > 0 or wants or deck)
        outcome = _summarise(result, patterns, history_points)
        if wants:
            outcome = _with_values(outcome, INDEX, flat(result.indices()), patterns)
        if deck:
            filtered = deck_acceleration_peaks(result)["filtered_peak"]
            outcome = _with_values(outcome, DECK, filtered.to_dict(), patterns)
        return outcome
    except Exception as exc:  # a failed run is a result, the sweep goes on
        return failed(error_status(exc))


def _warning_text(caught):
    """The distinct warnings of one run, on one line."""
    texts = (f"{w.category.__name__}: {' '.join(str(w.message).split())}" for w in caught)
    return "; ".join(dict.fromkeys(texts))


def _summarise(result, patterns, history_points):
    """Peaks, peak times and optional decimated history of the selected columns."""
    peaks = result.peaks()
    columns = tuple(name for name in peaks.index if _selected(name, patterns))
    times = result.peak_times().reindex(list(columns))
    history = _history(result, list(columns), history_points) if history_points > 0 else None
    return Outcome(
        columns,
        peaks.reindex(list(columns)).to_numpy(dtype=float),
        times.to_numpy(dtype=float),
        "ok",
        history=history,
    )


def _wants(patterns, prefix):
    """Whether a pattern asks for the values of ``prefix``: the running quality indices
    (``index.*``) or the filtered deck accelerations (``deck.*``)."""
    return patterns is not None and any(p.startswith(prefix) for p in patterns)


def _with_values(outcome, prefix, values, patterns):
    """The outcome with the selected ``values`` of the run as ``<prefix><name>`` columns (no
    time): the indices (``index.``) or the filtered deck accelerations (``deck.``)."""
    values = {prefix + k: v for k, v in values.items()}
    names = tuple(n for n in values if _selected(n, patterns))
    return outcome._replace(
        columns=outcome.columns + names,
        peaks=np.concatenate([outcome.peaks, [values[n] for n in names]]),
        times=np.concatenate([outcome.times, np.full(len(names), np.nan)]),
    )


def _selected(name, patterns):
    """Whether an output column matches one of the patterns (all columns when None)."""
    return patterns is None or any(fnmatch.fnmatchcase(name, pat) for pat in patterns)


def _history(result, columns, points):
    """A history of about ``points`` rows, from the core's decimation when it has one."""
    decimated = getattr(result, "decimated", None)
    if callable(decimated):
        return decimated(points)[columns]
    frame = result.frame
    rows = np.unique(np.linspace(0, len(frame) - 1, min(points, len(frame))).round().astype(int))
    return frame.iloc[rows][columns]
