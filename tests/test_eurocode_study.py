"""The tables of notebook 10 (:mod:`ttbis_core.eurocode_study`) against closed forms."""

import math

import matplotlib.pyplot as plt
import pytest

import ttbis_core as tt
from ttbis_core import assess_plot, modes
from ttbis_core import eurocode_study as study


def test_span_overrides_give_the_frequency_asked():
    sc = tt.load_case("hslm", study.span_overrides(23.0, 6.5, mu=18000.0))
    f1 = modes.beam_frequency(sc.bridge.EI, sc.bridge.mu, sc.bridge.length, 1)
    assert (sc.bridge.length, sc.bridge.mu, f1) == pytest.approx((23.0, 18000.0, 6.5), rel=1e-12)


def test_resonances_of_the_envelope_are_the_closed_form_ones():
    check = study.check_span(20.0, 5.0, line_speed=300.0, trains="HSLM-A1,HSLM-A2")
    table = study.resonance_table(check).set_index("train")
    assert table.loc["HSLM-A1", "v_1 (km/h)"] == pytest.approx(3.6 * 5.0 * 18.0, rel=1e-6)
    for train in ("HSLM-A1", "HSLM-A2"):  # v_1 = 324 and 342 km/h, inside 40-360 km/h
        row = table.loc[train]
        assert row["nearest order"] == 1
        assert abs(row["peak at (km/h)"] - row["v_1 (km/h)"]) <= 5.0  # the speed grid


def test_dashpot_damping_is_the_closed_form():
    sc = tt.load_case("hslm", {"vehicle.model": "interaction"})
    omega = 2 * math.pi * 5.0  # the hslm span's n0 (Hz)
    axles = 50 / 397.525 * 20.0  # HSLM-A1's axles on the 20 m span, on average
    expected = 2.0e4 * axles / (4 * omega * 15000.0 * 10.0)
    assert study.dashpot_damping(sc) == pytest.approx(expected, rel=1e-5)
    assert study.dashpot_damping(sc) == pytest.approx(0.00267, abs=1e-5)


def test_axle_loads_of_the_3d_cars_are_their_weight_at_their_axles():
    sc = tt.load_case("hslm-3d", {"cars": 2})
    train = study.axle_loads(sc)
    car = sc.vehicle.car
    mass = car.body.mass + 2 * car.bogie.mass + 4 * car.wheelset.mass
    assert train.total_load == pytest.approx(2 * mass * 9.81, rel=1e-9)
    pitch = 20.0 + sc.vehicle.gap  # the car's axles span 20 m, then the gap
    expected = [0.0, 2.5, 17.5, 20.0, pitch, pitch + 2.5, pitch + 17.5, pitch + 20.0]
    assert train.positions.tolist() == pytest.approx(expected, abs=1e-12)
    assert train.loads == pytest.approx(train.loads[0])  # a symmetric car: equal axles


def test_assessments_side_by_side_are_their_envelopes_peaks():
    stiff, soft = (
        study.check_span(20.0, n0, line_speed=300.0, trains="HSLM-A1,HSLM-A2") for n0 in (5.0, 4.0)
    )
    table = study.assessments_table({"5 Hz": stiff, "4 Hz": soft})
    for name, a in (("5 Hz", stiff), ("4 Hz", soft)):
        env, row = a.envelope, table.loc[name]
        top = env.loc[env["peak.bridge.mid"].idxmax()]
        assert row["f1 (Hz)"] == pytest.approx(a.info["f1"], rel=1e-12)
        assert row["deflection (mm)"] == pytest.approx(1e3 * top["peak.bridge.mid"], rel=1e-12)
        static = a.static[top["train"]]
        assert row["dynamic factor"] == pytest.approx(top["peak.bridge.mid"] / static, rel=1e-12)
        assert row["deck acceleration (m/s^2)"] == env["peak.bridge.mid.acc"].max()
        assert row["at (train, km/h)"] == f"{top['train']}, {top['speed_kmh']:.0f}"
    assert table.loc["4 Hz", "f1 (Hz)"] == pytest.approx(4.0, rel=1e-6)
    fig = assess_plot.envelopes_plot({"5 Hz": stiff, "4 Hz": soft})
    assert [len(ax.get_lines()) for ax in fig.axes] == [4 + 1, 4 + 1]  # 2 trains x 2, a limit
    plt.close(fig)
