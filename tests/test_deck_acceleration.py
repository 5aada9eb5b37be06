"""Deck acceleration within EN 1990 A2's frequency range: the filter, and why the FE girders differ.

The references share no code with the discrete track's integrator: the filter's closed-form
gain on a sum of sines; the exact moving-force solution (:mod:`ttbis_core.moving_loads`,
Fryba's closed form summed over the modes) on a simply supported span carrying the track's
mass, its damping per mode the finite-element girder's Rayleigh damping written out here
again; and the paper's two-girder model (its own assembly and integrator) with its four modes.
Measured numbers are in the docstrings; the bounds are a few times them.
"""

import argparse
import dataclasses
import math
import warnings

import numpy as np
import pandas as pd
import pytest
import scipy.sparse.linalg as sla

import ttbis_core as tt
from ttbis_core import coupled, deck_acceleration, load_trains, moving_loads
from ttbis_core.damping import modal_ratios
from ttbis_core.errors import ParameterError
from ttbis_core.params import LoadTrainVehicle, Span
from ttbis_core.vehicles import SIDES

#: no approach and the rails hinged at the abutments, rigid ground beyond: the girder as the
#: modal references and the paper's model carry it
HINGED_AT_ABUTMENTS = {"track.approach": 0.0, "track.rail_ends": "hinged", "track.start": "rest"}
#: the finite-element runs here: converged for the girders' acceleration (4 elements per
#: spacing and dt = 1e-4 s, output every step, change the peaks by < 0.03 %)
COARSE = {"track.elements_per_spacing": 2, "dt": 2e-4, "output_every": 5}
#: a track 100 times stiffer than the reference one (as tests/test_discrete_load_train.py)
STIFF = {"track.kp": 1.2e10, "track.kb": 2.4e10, "track.kf": 7.75e9}
P = 1.7e5  # N, one HSLM axle
D_A1 = 18.0  # m, HSLM-A1's coach length (EN 1991-2 Table E.4)


def _quiet(function, *args):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return function(*args)


def _peak(x):
    return float(np.max(np.abs(x)))


def _off(a, b):
    """Largest difference of two histories, over the peak of the second."""
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b)))) / _peak(b)


# -- the filter against its closed form ------------------------------------------------------


def test_two_sines_one_below_one_above_the_limit():
    """10 Hz and 90 Hz through the 30 Hz filter: each sine times the closed-form gain.

    ``|H|^2 = 1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^16)``; away from the record's ends
    (0.3 s) the filtered signal is ``g(10) sin + g(90) sin`` to 1e-6 of the amplitude.
    """
    fs, limit = 1000.0, 30.0
    t = np.arange(0.0, 3.0, 1.0 / fs)
    low, high = np.sin(2 * np.pi * 10.0 * t), 0.5 * np.sin(2 * np.pi * 90.0 * t + 0.3)
    lowpass = deck_acceleration.design(limit, fs)
    out = lowpass.apply(low + high)
    fc = lowpass.corner
    gain = [1 / (1 + (np.tan(np.pi * f / fs) / np.tan(np.pi * fc / fs)) ** 16) for f in (10, 90)]
    expected = gain[0] * low + gain[1] * high
    inner = (t > 0.3) & (t < 2.7)
    assert np.max(np.abs(out - expected)[inner]) < 1e-5
    assert gain[0] > 0.9999 and gain[1] < 1e-4  # the one passes, the other is gone
    assert lowpass.gain(limit) == pytest.approx(0.99, rel=1e-12)


def test_a_sine_at_the_limit_passes_with_the_stated_gain():
    """A 30 Hz sine keeps 0.99 of its amplitude (the modes the code counts pass)."""
    fs = 1000.0
    t = np.arange(0.0, 3.0, 1.0 / fs)
    x = np.sin(2 * np.pi * 30.0 * t)
    lowpass = deck_acceleration.design(30.0, fs)
    inner = (t > 0.5) & (t < 2.5)
    assert _peak(lowpass.apply(x)[inner]) == pytest.approx(0.99, abs=2e-4)
    half = lowpass.frequency_at(0.5)
    assert lowpass.gain(half) == pytest.approx(0.5, rel=1e-12)
    exact = fs / np.pi * np.arctan(99 ** (1 / 16) * np.tan(np.pi * 30.0 / fs))  # 39.89 Hz
    assert half == pytest.approx(exact, rel=1e-12)
    assert "Butterworth" in lowpass.describe() and "30.00 Hz" in lowpass.describe()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"limit": 0.0, "fs": 1000.0}, "limit"),
        ({"limit": 30.0, "fs": -1.0}, "fs"),
        ({"limit": 300.0, "fs": 1000.0}, "output_every"),
        ({"limit": 30.0, "fs": 1000.0, "order": 0}, "order"),
        ({"limit": 30.0, "fs": 1000.0, "order": 2.5}, "order"),
        ({"limit": float("nan"), "fs": 1000.0}, "limit"),
        ({"limit": True, "fs": 1000.0}, "limit"),
        ({"limit": 30.0, "fs": 1000.0, "pass_gain": 1.0}, "pass_gain"),
    ],
)
def test_bad_filter_input_is_refused(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        deck_acceleration.design(**kwargs)


def test_a_history_with_nan_is_refused():
    lowpass = deck_acceleration.design(30.0, 1000.0)
    with pytest.raises(ParameterError, match="NaN"):
        lowpass.apply(np.array([0.0, 1.0, np.nan, 0.0]))


# -- the bridge's frequency limit -------------------------------------------------------------


def _girder_mass(sc, side):
    track = sc.track
    return getattr(sc.bridge, side).mu + track.rail.mu + (track.ms + track.mba) / track.spacing


def _first_frequency(sc, side):
    """Closed form of a simply supported girder carrying the track's mass (Hz)."""
    return (
        np.pi
        / (2 * sc.bridge.length**2)
        * np.sqrt(getattr(sc.bridge, side).EI / _girder_mass(sc, side))
    )


def test_the_limit_of_each_girder_of_the_viaduct():
    """25 m spans: f1 = 3.42 / 3.55 Hz, so f3 = 9 f1 governs (30.81 / 31.92 Hz)."""
    sc = tt.load_case("viaduct-hslm")
    limits = deck_acceleration.girder_limit(sc)
    for side, _ in SIDES:
        f1 = _first_frequency(sc, side)
        assert limits[side] == pytest.approx(max(30.0, 1.5 * f1, 9 * f1), rel=1e-12)
    assert limits["right"] == pytest.approx(30.81, abs=0.01)
    paper = deck_acceleration.girder_limit(tt.load_case("discrete"))
    assert paper == {"right": 30.0, "left": 30.0}  # 50 m: f1 = 0.86 Hz, 30 Hz governs
    # continuous over the 5 spans: f1 is the span's, f3 within the first cluster of 5 modes
    # (below the clamped span's 2.267 f1), so 30 Hz governs
    sc = tt.load_case("viaduct-hslm", {"bridge.continuous": True})
    for side, (f1, f3) in deck_acceleration.bridge_frequencies(sc).items():
        assert f1 == pytest.approx(_first_frequency(sc, side), rel=1e-6)
        assert f1 < f3 < (4.730041 / np.pi) ** 2 * f1
    assert deck_acceleration.girder_limit(sc) == {"right": 30.0, "left": 30.0}


def test_continuous_girders_frequencies_against_the_closed_forms():
    """One span: j^2 f1. Two equal spans: the span's f1 (antisymmetric), the propped
    cantilever's (beta L = 3.9266023, symmetric), then the span's 4 f1. Five: the span's f1,
    five modes below the clamped span's (beta L = 4.7300408), then 4 f1 again."""
    span = np.pi / 2  # f1 of one span of unit length, EI and mu
    one = deck_acceleration.continuous_frequencies(1, 1.0, 1.0, 1.0)
    assert one / span == pytest.approx([1.0, 4.0, 9.0], rel=2e-5)
    two = deck_acceleration.continuous_frequencies(2, 1.0, 1.0, 1.0, count=3)
    assert two / span == pytest.approx([1.0, (3.9266023 / np.pi) ** 2, 4.0], rel=5e-6)
    five = deck_acceleration.continuous_frequencies(5, 1.0, 1.0, 1.0, count=6) / span
    assert five[0] == pytest.approx(1.0, rel=1e-6)
    assert np.all(np.diff(five) > 0) and five[4] < (4.7300408 / np.pi) ** 2
    assert five[5] == pytest.approx(4.0, rel=1e-5)
    # scaling: f ~ sqrt(EI / mu) / L^2
    scaled = deck_acceleration.continuous_frequencies(2, 25.0, 4e10, 1e4, count=3)
    assert scaled == pytest.approx(two * np.sqrt(4e10 / 1e4) / 25.0**2, rel=1e-12)
    for kwargs, match in (({"spans": 0}, "spans"), ({"count": 0}, "count")):
        with pytest.raises(ParameterError, match=match):
            deck_acceleration.continuous_frequencies(
                **{"spans": 2, "length": 1.0, "EI": 1.0, "mu": 1.0, **kwargs}
            )


def test_a_single_span_run_is_filtered_at_its_own_limit():
    """The case hslm (n0 = 5 Hz): f3 = 45 Hz governs; its three modes pass unchanged.

    The run's acceleration is the sum of modes 1-3 (5, 20, 45 Hz): the filter's gain is at
    least 0.99 up to 45 Hz, and the filtered peak is within 1 % of the raw one.
    """
    result = _quiet(tt.simulate, tt.load_case("hslm", {"duration": 0.6}))
    assert deck_acceleration.girder_limit(result.scenario) == {
        "": pytest.approx(45.0, rel=1e-4)
    }  # 5 Hz to 1e-5
    table = deck_acceleration.deck_acceleration_peaks(result)
    row = table.loc["bridge.mid.acc"]
    assert row["limit_hz"] == pytest.approx(45.0, rel=1e-4)
    assert row["filtered_peak"] == pytest.approx(row["history_peak"], rel=0.01)


class _Run:
    """A stand-in for a Result: a frame and a scenario."""

    def __init__(self, frame, scenario):
        self.frame, self.scenario = frame, scenario


def test_a_run_without_deck_acceleration_or_uniform_sampling_is_refused():
    sc = tt.load_case("viaduct-hslm")
    t = np.array([0.0, 0.001, 0.002, 0.004])
    acc = pd.DataFrame({"bridge.right.mid.acc": np.zeros(4)}, index=pd.Index(t, name="time"))
    with pytest.raises(ParameterError, match="uniformly"):
        deck_acceleration.filtered_accelerations(_Run(acc, sc))
    other = pd.DataFrame({"car1.bounce": np.zeros(4)}, index=pd.Index(t, name="time"))
    with pytest.raises(ParameterError, match="no deck acceleration"):
        deck_acceleration.filtered_accelerations(_Run(other, sc))


# -- why the FE girders' accelerations differ --------------------------------------------------


def _fe_span(sc, side, modes):
    """The FE girder as a modal span: the track's mass on it, its Rayleigh damping per mode.

    The line damps each girder with ``C = a0 M_g + a1 K_g`` fitted so that the girder
    carrying the track's mass has ``zeta`` at its f1 and at max(30 Hz, 1.5 f1, 9 f1)
    (README, the discrete track; ``line.assemble.girder_rayleigh``): a Rayleigh law at
    those two frequencies of the loaded girder.
    """
    girder, length = getattr(sc.bridge, side), sc.bridge.length
    f1 = _first_frequency(sc, side)
    return Span(
        length=length,
        modes=modes,
        EI=girder.EI,
        mu=_girder_mass(sc, side),
        damping=girder.damping,
        damping_model="rayleigh",
        rayleigh_f1=f1,
        rayleigh_f2=max(30.0, 1.5 * f1, 9.0 * f1),
    )


def _half(train):
    """The train's axle loads halved: one girder's share."""
    return load_trains.LoadTrain(
        name=train.name,
        positions=train.positions,
        loads=0.5 * train.loads,
        source=train.source,
        family=train.family,
    )


def _modal(span, train, speed, t, acc_modes=None):
    return moving_loads.history(span, train, speed, t, acc_modes=acc_modes)["bridge.mid.acc"]


@pytest.fixture(scope="module")
def one_axle():
    """One 170 kN axle at 30 m/s over the paper's 50 m girders, the track 100 times stiffer.

    The discrete track without approach (rails hinged at the abutments), and the paper's
    two-girder model with its track in four sine modes (as the README's comparison).
    """
    mp = pytest.MonkeyPatch()
    mp.setattr(load_trains, "get", lambda name, span=None: load_trains.regular(1, 1.0, P))
    common = {**STIFF, "irregularity": False, "speed": 30.0, "duration": 1.7}
    one = LoadTrainVehicle(train="HSLM-A1", model="moving-force")
    fe = dataclasses.replace(
        tt.load_case("discrete", {**common, **COARSE, **HINGED_AT_ABUTMENTS}),
        vehicle=one,
        contact=None,
    )
    paper = dataclasses.replace(
        tt.load_case("paper", {**common, "method": "newmark", "dt": 2.5e-4}),
        vehicle=one,
        contact=None,
    )
    try:
        return _quiet(tt.simulate, fe), _quiet(tt.simulate, paper).frame
    finally:
        mp.undo()  # the other tests run the real HSLM-A1


@pytest.mark.parametrize("side", ["right", "left"])
def test_one_axle_the_difference_is_the_modes_the_paper_model_leaves_out(one_axle, side):
    """The README's 25 %: the FE girder against the paper's four-mode girder, explained.

    Largest difference of the mid-span acceleration histories over the second one's peak,
    right / left girder (%). "modal n" is the exact moving-force solution summed over modes
    1..n of the span carrying the track's mass (f = 0.86, 3.42, 7.70, 13.69, 21.40, 30.81,
    41.94 Hz, right girder; even modes have a node at mid-span), with the FE girder's
    Rayleigh damping per mode unless said:

    ==============================================  ===============
    FE raw vs paper (4 modes)                       24.2 / 27.9
    paper vs modal 4, the paper's damping           0.41 / 0.40
    paper vs modal 4                                3.3 / 3.5
    paper vs modal 5 (modes up to 30 Hz)            11.1 / 15.2
    FE raw vs modal 40                              2.4 / 3.1
    FE raw vs modal 5                               15.5 / 16.2
    FE filtered vs modal 40 filtered (same filter)  0.78 / 0.56
    FE filtered vs modal 5                          3.5 / 2.5
    ==============================================  ===============

    Peaks (m/s^2): FE raw 0.1959 / 0.1838, paper 0.1914 / 0.1815, FE filtered 0.1958 /
    0.1840, modal 5 0.1933 / 0.1829, modal 40 0.1955 / 0.1839: the peaks are within 2.4 %,
    the histories are not. The difference is largest as the axle enters (right, 16 ms) or
    leaves (left): the sudden entry and exit excite every mode, and a mode's acceleration
    falls only as 1/j^2. So the 25 % is (a) content above the EN 1990 A2 limit (modes 7,
    9, ...: FE raw against modal 5, 15-16 %), which the filter removes; (c) mode 5 (21.4 Hz,
    inside the limit), which the paper's four modes leave out, and the girders' damping (the
    paper's mass-proportional 0.01 / j^2 against the line's Rayleigh law: 3.3-3.5 %). The
    FE girder is the modal solution with every mode within 2.4 / 3.1 %. That rest has two
    causes, measured in :func:`test_one_axle_the_rest_is_the_track_band_and_the_composite_girder`:
    content at 200-800 Hz as the axle enters and leaves, where the track's mass bounces on its
    pads and ballast (the reference carries it rigidly), and, over the passage (0.6 %), FE
    girders 0.036 % higher in frequency (the rails' EI and 83 sleepers on 50 m, not 83.3).
    It is not sleeper passing (0.3 m sleepers: 3.0 / 2.7 %), nor the pads', sleepers' and
    ballast's dashpots (all 0: 2.5 / 3.1 %), nor step or mesh. The filter and the modal count differ
    by 2.5-3.5 %: the filter passes part of mode 7 (41.9 / 43.5 Hz, gain 0.31 / 0.20) and
    nearly all of mode 6 (30.8 Hz, gain 0.98; zero at mid-span). Step and mesh (d): against 2
    elements per spacing and dt = 2e-4 s (here), 4 and 8 elements, dt down to 2.5e-5 s and
    every step stored change the raw peaks by 0.12 / 0.07 % at most, the filtered ones by
    0.02 % (storing every 10th step of 1e-4 s instead of every one: 0.01 %, no aliasing);
    the reference track (not stiffened) changes them by -1.0 / +2.0 % (raw) and -0.5 /
    +1.5 % (filtered).
    """
    result, paper = one_axle
    frame = result.frame
    t = frame.index.to_numpy()
    ours = frame[f"bridge.{side}.mid.acc"].to_numpy()
    theirs = np.interp(t, paper.index.to_numpy(), paper[f"bridge.{side}.mid.acc"].to_numpy())
    sc, train = result.scenario, _half(load_trains.regular(1, 1.0, P))
    girder = getattr(sc.bridge, side)
    paper_damped = Span(
        length=sc.bridge.length,
        modes=4,
        EI=girder.EI,
        mu=_girder_mass(sc, side),
        damping=girder.damping,
        damping_model="mass",
    )
    fe_damped = _fe_span(sc, side, 40)
    full = _modal(fe_damped, train, 30.0, t)
    counted = _modal(fe_damped, train, 30.0, t, acc_modes=5)  # modes up to 30 Hz
    lowpass = deck_acceleration.design(30.0, 1.0 / (t[1] - t[0]))
    filtered = deck_acceleration.filtered_accelerations(result)[f"bridge.{side}.mid.acc"]
    measured = {
        "FE raw vs paper": _off(ours, theirs),
        "paper vs modal 4, paper's damping": _off(theirs, _modal(paper_damped, train, 30.0, t)),
        "paper vs modal 4, FE's damping": _off(theirs, _modal(fe_damped, train, 30.0, t, 4)),
        "paper vs modal 5, FE's damping": _off(theirs, counted),
        "FE raw vs modal 40": _off(ours, full),
        "FE raw vs modal 5": _off(ours, counted),
        "FE filtered vs modal 40 filtered": _off(filtered, lowpass.apply(full)),
        "FE filtered vs modal 5": _off(filtered, counted),
    }
    assert measured["FE raw vs paper"] > 0.15  # the README's "about 25 %"
    assert measured["paper vs modal 4, paper's damping"] < 0.015  # the paper's is 4 modes
    assert measured["paper vs modal 5, FE's damping"] > 0.08  # it leaves out mode 5
    assert measured["FE raw vs modal 40"] < 0.06  # the FE girder has every mode
    assert measured["FE filtered vs modal 40 filtered"] < 0.025  # the filter does the same
    assert measured["FE filtered vs modal 5"] < 0.08  # mode 7 (42 Hz) passes in part
    worst = t[np.argmax(np.abs(ours - theirs))]
    exit_time = sc.bridge.length / 30.0
    assert worst < 0.05 or abs(worst - exit_time) < 0.05  # as the axle enters or leaves


def _composite_span(sc, side, modes):
    """The FE girder as the line builds it: the rail's EI with the girder's, its whole sleepers.

    The line's rail is bonded to the girder through stiff pads and ballast, so below the
    track's own band the two bend as one section (``EI_g + EI_rail``); and the line lays
    ``floor(L / spacing)`` whole sleepers on the span (83 on 50 m), not ``L / spacing``.
    """
    track, length = sc.track, sc.bridge.length
    sleepers = math.floor(length / track.spacing)
    girder = getattr(sc.bridge, side)
    return dataclasses.replace(
        _fe_span(sc, side, modes),
        EI=girder.EI + track.rail.EI,
        mu=girder.mu + track.rail.mu + sleepers * (track.ms + track.mba) / length,
    )


#: a track 100 times stiffer again than STIFF: its own band moves from ~0.5 to ~1.45 kHz
STIFFER = {key: 100.0 * value for key, value in STIFF.items()}


@pytest.fixture(scope="module")
def one_axle_stiffer():
    """The one-axle run of :func:`one_axle` on the STIFFER track, every step of 2.5e-5 s kept."""
    mp = pytest.MonkeyPatch()
    mp.setattr(load_trains, "get", lambda name, span=None: load_trains.regular(1, 1.0, P))
    over = {**STIFFER, "irregularity": False, "speed": 30.0, "duration": 1.7, "dt": 2.5e-5}
    over.update({"track.elements_per_spacing": 2, "output_every": 1, **HINGED_AT_ABUTMENTS})
    sc = dataclasses.replace(
        tt.load_case("discrete", over),
        vehicle=LoadTrainVehicle(train="HSLM-A1", model="moving-force"),
        contact=None,
    )
    try:
        return _quiet(tt.simulate, sc)
    finally:
        mp.undo()


@pytest.mark.parametrize("side", ["right", "left"])
def test_one_axle_the_rest_is_the_track_band_and_the_composite_girder(
    one_axle, one_axle_stiffer, side
):
    """Why the FE girder is off the every-mode modal solution by 2.4 / 3.1 % (right / left).

    1. The FE line's girder modes (its own ``K`` and ``M``, eigenvalues by SciPy) are
       0.0356 / 0.0345 % (right, modes 1 / 3; left 0.0345 / 0.0334 %) above the modal
       reference's, and where a composite section puts them: the rail's EI adds 0.016 %
       (``EI_rail / EI_g`` = 3.2e-4), the 83 whole sleepers on the 50 m span instead of 83.33
       another 0.020 %. Mode 1 is there to 1.3e-7 / 1.4e-7, mode 3 1.1e-5 / 1.2e-5 below: the
       track's mass starts to lag its girder, ``(f3 / 500 Hz)^2 m_track / 2 m`` = 1.2e-5. Over 1.7 s
       mode 3 (7.7 Hz, 13 cycles) drifts by 1.6 degrees: the 0.6-0.7 % of the passage.
    2. The rest sits in the track's own band, where the track's mass bounces on its pads and
       ballast (the FE line's modes pile up at 460-540 Hz on the stiff track), while the
       reference carries that mass rigidly: stored at every step of 5e-5 s, FE against modal,
       both low-passed at 100 / 200 / 400 / 800 Hz: 0.21 / 0.71 / 1.85 / 2.35 % of the peak in
       the first 0.1 s (right; left 0.21 / 0.73 / 1.94 / 2.54 %). On a track 100 times stiffer
       again the band moves to about 1.45 kHz and the FE matches the composite modal solution
       below 800 Hz (the 8th-order filter of :mod:`ttbis_core.deck_acceleration`) to 0.28 /
       0.31 % (0.14 / 0.13 % as the axle enters), while the raw histories, which keep that
       band, still differ by 3.6 / 3.7 %.
    None of it is inside EN 1990 A2's range (30 Hz here), which is why the filtered histories
    agree to 0.8 / 0.6 %
    (:func:`test_one_axle_the_difference_is_the_modes_the_paper_model_leaves_out`).
    """
    result, _ = one_axle
    sc = result.scenario
    system = coupled.coupled_system(sc)
    nl = system.n_line
    w2 = sla.eigsh(
        system.K[:nl, :nl].tocsc(), M=system.M[:nl, :nl].tocsc(), k=6, sigma=0, which="LM"
    )[0]
    fe = np.sort(np.sqrt(w2)) / (2 * np.pi)
    first = {"right": fe[[0, 4]], "left": fe[[1, 5]]}[side]  # modes 1 and 3 of each girder
    for j, f in zip((1, 3), first, strict=True):
        reference = _fe_span(sc, side, 3)
        composite = _composite_span(sc, side, 3)
        lag = {1: 1e-6, 3: 2e-5}[j]  # the track's mass starts to lag its girder at mode 3
        assert f / _beam_frequency(composite, j) - 1 == pytest.approx(0.0, abs=lag)
        assert 3.0e-4 < f / _beam_frequency(reference, j) - 1 < 4.0e-4  # measured 3.56e-4

    frame = one_axle_stiffer.frame
    t = frame.index.to_numpy()
    ours = frame[f"bridge.{side}.mid.acc"].to_numpy()
    exact = _modal(_composite_span(sc, side, 40), _half(load_trains.regular(1, 1.0, P)), 30.0, t)
    exact = np.asarray(exact)
    lowpass = deck_acceleration.design(800.0, 1.0 / (t[1] - t[0]))
    below = lowpass.apply(ours) - lowpass.apply(exact)
    assert np.max(np.abs(below)) / _peak(exact) < 0.006  # measured 0.28 / 0.31 %
    assert np.max(np.abs(below[t < 0.1])) / _peak(exact) < 0.003  # entry: 0.14 / 0.13 %
    assert _off(ours, exact) > 0.02  # the raw histories keep the track's band: 3.6 / 3.7 %


def _beam_frequency(span, j):
    """Mode ``j`` of a simply supported Euler-Bernoulli span (Hz)."""
    return (j * np.pi / span.length) ** 2 * math.sqrt(span.EI / span.mu) / (2 * np.pi)


#: the resonance runs, by track: the reference track and one 100 times stiffer
_RESONANCE_RUNS = {}


def _resonance(track):
    """HSLM-A1 at v = n0 D (right girder) over one 25 m span of the viaduct, 7.5 s."""
    if track not in _RESONANCE_RUNS:
        overrides = {**COARSE, "bridge.spans": 1, **HINGED_AT_ABUTMENTS, "duration": 7.5}
        if track == "stiff":
            overrides.update(STIFF)
        sc = tt.load_case("viaduct-hslm", overrides)
        speed = _first_frequency(sc, "right") * D_A1
        scenario = tt.load_case("viaduct-hslm", {**overrides, "speed": speed})
        _RESONANCE_RUNS[track] = _quiet(tt.simulate, scenario)
    return _RESONANCE_RUNS[track]


#: bounds on filtered FE against the modal solution: a few times the measured differences
_BOUNDS = {("reference", "right"): 0.006, ("reference", "left"): 0.06}


@pytest.mark.parametrize("track", ["reference", "stiff"])
@pytest.mark.parametrize("side", ["right", "left"])
def test_hslm_a1_at_resonance_raw_filtered_and_the_modal_solution(track, side):
    """The peak mid-span acceleration of the FE girder, raw and filtered, against moving loads.

    The right girder resonates (n0 = 3.42 Hz, v = n0 D = 61.6 m/s); the left one (3.55 Hz)
    is near it. The modal solution sums the modes up to the limit (3 modes: f3 = 30.8 / 31.9
    Hz governs), on the span carrying the track's mass, with the FE girder's damping per
    mode (:func:`_fe_span`). Measured peaks (m/s^2), right / left girder:

    ============================  ==================  ==================
    track                         reference           100 x stiffer
    ============================  ==================  ==================
    FE raw (every step)           4.205 / 1.897       4.182 / 1.845
    FE filtered                   4.175 / 1.891       4.175 / 1.846
    modal, modes up to the limit  4.182 / 1.842       4.182 / 1.842
    modal, 12 modes               4.184 / 1.835       4.184 / 1.835
    ============================  ==================  ==================

    At resonance mode 1 carries the response: the content above the limit adds 0.7 / 0.3 %
    to the raw peak, and filtered FE and moving loads agree within 0.17 % on the resonating
    girder. The 2.7 % of the left girder, off its resonance, is the flexible track (load
    spread over pads, sleepers and ballast; hypothesis b): with a stiff track 0.2 %.
    Deflections: 12.98 mm FE (reference track), 12.94 mm (stiff). (Measured with the line's
    girder damping fitted at the loaded girder's frequencies; fitted at the girder's own, as
    before, every peak here was 2.8 % higher: see the next test.)
    """
    result = _resonance(track)
    sc = result.scenario
    t = result.frame.index.to_numpy()
    speed = sc.speed
    train = _half(load_trains.get("HSLM-A1"))
    span = _fe_span(sc, side, 12)
    limit = deck_acceleration.girder_limit(sc)[side]
    counted = int(np.count_nonzero(moving_loads.frequencies(span) <= limit * (1 + 1e-12)))
    x0 = float(result.frame["position"].iloc[0])
    times = np.clip(t + x0 / speed, 0.0, None)
    table = deck_acceleration.deck_acceleration_peaks(result)
    row = table.loc[f"bridge.{side}.mid.acc"]
    measured = {
        "raw": row["peak"],
        "filtered": row["filtered_peak"],
        "modal counted": _peak(_modal(span, train, speed, times, counted)),
        "modal 12": _peak(_modal(span, train, speed, times)),
    }
    assert counted == 3 and row["limit_hz"] == pytest.approx(limit)
    assert "Butterworth" in row["filter"]
    bound = _BOUNDS.get((track, side), 0.01)
    assert measured["filtered"] == pytest.approx(measured["modal counted"], rel=bound)
    assert measured["raw"] == pytest.approx(measured["filtered"], rel=0.02)


def test_the_fe_girders_damping_is_fitted_at_the_loaded_girders_frequencies():
    """Hypothesis c, found here and fixed in the line: the girders' Rayleigh damping.

    ``girder_rayleigh`` used to put the ratio at the girder's own f1 and f2, without the
    track's mass: on the girder carrying the track (25 m: mu 10 000 + 1155 kg/m) that law
    gave mode 1 (3.42 Hz) and mode 3 (30.8 Hz) 0.947 % and mode 2 0.59 %, and at HSLM-A1's
    resonance a modal peak 2.8 % above that of 1 % at the loaded girder's f1 and f3 (4.297
    against 4.182 m/s^2). The line now fits the loaded girder: the FE run (filtered 4.175
    m/s^2) follows the intended law within 0.17 % and is 2.8 % below the old one.
    """
    result = _resonance("stiff")
    sc = result.scenario
    fe = _fe_span(sc, "right", 3)
    f = moving_loads.frequencies(fe)
    assert modal_ratios(fe, 2 * np.pi * f)[[0, 2]] == pytest.approx(0.01, rel=1e-9)
    girder = sc.bridge.right
    own = math.pi / (2 * sc.bridge.length**2) * math.sqrt(girder.EI / girder.mu)
    alone = 2 * np.pi * np.array([own, max(30.0, 9 * own)])  # the old fit, without the track
    a0, a1 = 2 * girder.damping * np.prod(alone) / alone.sum(), 2 * girder.damping / alone.sum()
    w = 2 * np.pi * f
    ratios = 0.5 * (a0 * girder.mu / fe.mu / w + a1 * w)
    assert ratios[0] == pytest.approx(0.00947, abs=1e-5)  # the old law on the loaded girder
    # the old law as a Rayleigh law of the loaded span: its two frequencies
    s_, p_ = 2 * girder.damping / a1, a0 * girder.mu / fe.mu / a1
    root = math.sqrt(s_ * s_ - 4 * p_)
    old = dataclasses.replace(
        fe, rayleigh_f1=(s_ - root) / (4 * np.pi), rayleigh_f2=(s_ + root) / (4 * np.pi)
    )
    t = result.frame.index.to_numpy()
    times = np.clip(t + float(result.frame["position"].iloc[0]) / sc.speed, 0.0, None)
    train = _half(load_trains.get("HSLM-A1"))
    filtered = deck_acceleration.deck_acceleration_peaks(result).loc["bridge.right.mid.acc"]
    new_peak = _peak(_modal(fe, train, sc.speed, times, 3))
    old_peak = _peak(_modal(old, train, sc.speed, times, 3))
    assert old_peak / new_peak == pytest.approx(1.028, abs=0.003)
    assert filtered["filtered_peak"] == pytest.approx(new_peak, rel=0.005)
    assert abs(filtered["filtered_peak"] / old_peak - 1) > 0.02


# -- the subcommand ---------------------------------------------------------------------------


def _cli(*argv):
    """The exit status of ``deck-acceleration ARGV`` on a throwaway parser, under the policy."""
    from ttbis_core import cli, deck_acceleration_cli

    parser = argparse.ArgumentParser(prog="ttbis")
    deck_acceleration_cli.add_parser(parser.add_subparsers(dest="command"))
    return cli.execute(parser.parse_args(["deck-acceleration", *argv]))


_SHORT = ["--set", "bridge.spans=1", "--set", "track.approach=0", "--set", "duration=0.5"]
_SHORT += [f"--set={k}={v}" for k, v in COARSE.items()]


def test_the_subcommand_prints_and_writes_the_peaks(tmp_path, capsys):
    out, history = tmp_path / "peaks.csv", tmp_path / "filtered.csv"
    status = _cli(*_SHORT, "--out", str(out), "--history", str(history))
    printed = capsys.readouterr().out
    assert status == 0
    assert "bridge.right.mid.acc" in printed and "filter: zero-phase Butterworth" in printed
    table = pd.read_csv(out, index_col="channel")
    assert set(table.columns) >= {"peak", "history_peak", "filtered_peak", "limit_hz", "filter"}
    assert table.loc["bridge.right.mid.acc", "limit_hz"] == pytest.approx(30.81, abs=0.01)
    assert "bridge.left.span1.mid.acc" in pd.read_csv(history, index_col="time").columns


def test_the_subcommand_refuses_bad_input_with_status_2(tmp_path, capsys):
    assert _cli(*_SHORT, "--order", "0") == 2
    assert "order" in capsys.readouterr().err
    assert _cli(*_SHORT, "--out", str(tmp_path / "missing" / "peaks.csv")) == 2
    assert "does not exist" in capsys.readouterr().err
    assert _cli(*_SHORT, "--set", "speed=50", "--set", "speed=60") == 2
    assert "speed=50" in capsys.readouterr().err
