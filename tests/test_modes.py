"""Bridge frequencies and critical speeds against the paper's Table 5 and the assembled beams."""

import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import ttbis_core as tt
from ttbis_core.modes import beam_frequency, bridge_modes, characteristic_length

TABLE5 = {
    "right": ((0.91, 3.62, 8.14, 14.46), (18.08, 72.32, 162.72, 289.28)),
    "left": ((0.94, 3.75, 8.43, 14.99), (18.73, 74.93, 168.59, 299.72)),
}
# Table 5 prints f_1 = 0.91 Hz for the right beam, but its own 18.08 m/s (= 20 m x f_1),
# 3.62, 8.14 and 14.46 Hz (= 4, 9, 16 f_1) all need f_1 = 0.904 Hz, which rounds to 0.90.
# No f_1 satisfies all eight printed numbers; we match the seven consistent ones exactly
# and this one to within 0.01 Hz.
INCONSISTENT = {("right", 1): 0.01}


def _assert_frequencies(beam, got):
    for j, (value, printed) in enumerate(zip(got, TABLE5[beam][0], strict=True), start=1):
        tol = INCONSISTENT.get((beam, j))
        if tol is None:
            assert round(value, 2) == printed, (beam, j, value)
        else:
            assert abs(value - printed) <= tol, (beam, j, value)


def _eq19(EI, mu, L, j):
    """Paper's Eq. 19 written out: f_j = (j pi / L)^2 sqrt(EI / mu) / (2 pi)."""
    return (j * math.pi / L) ** 2 * math.sqrt(EI / mu) / (2 * math.pi)


def test_table5_frequencies_and_critical_speeds(paper):
    table = bridge_modes(paper)
    assert list(table.columns) == ["beam", "mode", "frequency_hz", "critical_speed_m_s"]
    for beam, (_, speeds) in TABLE5.items():
        rows = table[table["beam"] == beam].sort_values("mode")
        assert list(rows["mode"]) == [1, 2, 3, 4]
        _assert_frequencies(beam, rows["frequency_hz"].to_numpy())
        np.testing.assert_array_equal(np.round(rows["critical_speed_m_s"].to_numpy(), 2), speeds)


def test_critical_speed_is_axle_distance_times_frequency(paper):
    d = characteristic_length(paper)
    assert d == pytest.approx(20.0, rel=1e-15)  # paper: l_b1 + l_b2 + l_w1 + l_w4 = 20 m
    table = bridge_modes(paper)
    np.testing.assert_allclose(table["critical_speed_m_s"], d * table["frequency_hz"], rtol=1e-15)
    half = bridge_modes(paper, half_cycles=2)
    np.testing.assert_allclose(half["critical_speed_m_s"], table["critical_speed_m_s"] / 2)


def test_eq19_written_out(paper):
    beam, L = paper.bridge.right, paper.bridge.length
    for j in range(1, 5):
        assert beam_frequency(beam.EI, beam.mu, L, j) == pytest.approx(
            _eq19(beam.EI, beam.mu, L, j), rel=1e-14
        )


def _modal_frequencies(system, beam, layer=None):
    """sqrt(K_ii / M_ii) / 2 pi of a beam's modes; ``layer`` adds back its coupling."""
    dofs = [i for i, n in enumerate(system.names) if n.startswith(beam + ".q")]
    K = system.K0
    k = np.array([K[i, i] for i in dofs])
    if layer is not None:
        other = [i for i, n in enumerate(system.names) if n.startswith(layer + ".q")]
        k = k + np.array([K[i, j] for i, j in zip(dofs, other, strict=True)])
    return np.sqrt(k / system.mass[dofs]) / (2 * math.pi)


def test_assembled_girder_frequencies_are_eq19(paper):
    """With track the girder's own modal stiffness is K_ii less its subgrade spring."""
    system = tt.assemble(paper)
    L = paper.bridge.length
    for side in ("right", "left"):
        beam = getattr(paper.bridge, side)
        got = _modal_frequencies(system, f"bridge.{side}", layer=f"ballast.{side}")
        expected = [_eq19(beam.EI, beam.mu, L, j) for j in range(1, 5)]
        np.testing.assert_allclose(got, expected, rtol=1e-12)
        _assert_frequencies(side, got)


def test_assembled_tbi_beam_includes_the_rail(paper):
    sc = tt.with_overrides(paper, {"with_track": False})
    system = tt.assemble(sc)
    rail, L = sc.track.rail, sc.bridge.length
    for side in ("right", "left"):
        beam = getattr(sc.bridge, side)
        got = _modal_frequencies(system, f"bridge.{side}")
        EI, mu = beam.EI + rail.EI, beam.mu + rail.mu
        np.testing.assert_allclose(got, [_eq19(EI, mu, L, j) for j in range(1, 5)], rtol=1e-12)


def test_cli_modes_writes_csv(tmp_path):
    out = tmp_path / "modes.csv"
    proc = subprocess.run(
        [sys.executable, "-m", "ttbis_core", "modes", "--case", "paper", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    table = pd.read_csv(out)
    assert list(table.columns) == ["beam", "mode", "frequency_hz", "critical_speed_m_s"]
    assert len(table) == 8
    right = table[table["beam"] == "right"]
    np.testing.assert_array_equal(np.round(right["critical_speed_m_s"], 2), TABLE5["right"][1])
    assert "289.28" in proc.stdout


# --------------------------------------------------------------------------- model outputs
# The girders' EI is reconstructed from Table 5's frequencies, so the comparisons above check
# that reconstruction. The tests below check the model's own eigenfrequencies against Eq. 19
# for beams that Table 5 knows nothing about: EI, mu and L chosen here.
OTHER_BEAM = {"bridge.EI": 3.1e10, "bridge.mu": 8.0e3, "bridge.length": 37.0}


def _structure_frequencies(system):
    """Natural frequencies (Hz) of the assembled structure alone (no wheel on it)."""
    from scipy import linalg

    s = system.n_structure
    K = system.K0[:s, :s]
    lam = linalg.eigh(K, np.diag(system.mass[:s]), eigvals_only=True)
    return np.sqrt(lam) / (2 * math.pi)


def test_tbi_structure_eigenfrequencies_are_eq19_of_girder_and_rail(paper):
    sc = tt.with_overrides(paper, {**OTHER_BEAM, "with_track": False})
    got = np.sort(_structure_frequencies(tt.assemble(sc)))
    rail, L = sc.track.rail, sc.bridge.length
    EI, mu = 3.1e10 + rail.EI, 8.0e3 + rail.mu
    expected = np.sort([_eq19(EI, mu, L, j) for j in range(1, 5)] * 2)  # two equal girders
    np.testing.assert_allclose(got, expected, rtol=1e-12)


def test_ttbis_girder_modes_carry_the_track_mass(paper):
    """With track, girder mode j moves rail, sleepers and ballast with it (their own modes
    are hundreds of Hz): Eq. 19 with girder plus rail rigidity and the whole mass per length."""
    sc = tt.with_overrides(paper, OTHER_BEAM)
    got = np.sort(_structure_frequencies(tt.assemble(sc)))
    track, L = sc.track, sc.bridge.length
    EI = 3.1e10 + track.rail.EI
    mu = 8.0e3 + track.rail.mu + (track.ms + track.mba) / track.spacing
    expected = np.array([_eq19(EI, mu, L, j) for j in range(1, 5)])
    girder = got[0:8:2]
    np.testing.assert_allclose(got[0:8:2], got[1:8:2], rtol=1e-12)  # equal girders
    # mode 1 (2.1 Hz) is far below the ballast-on-subgrade modes (56 Hz): quasi-rigid track
    assert girder[0] == pytest.approx(expected[0], rel=3e-4)  # measured 1.0e-4
    # a flexible track under a mass adds flexibility: every girder mode lies below the bound
    assert np.all(girder < expected) and np.all(girder > 0.9 * expected)  # mode 4: -3.7 %
    assert got[8] > 50.0  # then the track's own modes
