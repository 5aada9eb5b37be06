"""The track beyond the line's ends, condensed statically (:mod:`ttbis_core.line.continuation`).

Checked against what it stands for:

* closed form: on closely spaced supports the condensed end stiffness is the semi-infinite
  beam on an elastic foundation's (its 2 x 2 stiffness from the strain energy of the
  decaying solution ``w = exp(-beta d) (A cos beta d + B sin beta d)``, integrated here by
  SciPy's ``quad``), and far from the end the flexibility under a load is the infinite
  beam's ``beta / (2 k)``;
* a longer line: a line whose rails end on the condensed track deflects under a wheel at
  its last node, and along its last bays, as the same line continued by 48 m of track;
* continuity: at the end the wheel's rail is the line's last node (transfer ``(1, 0)``,
  no flexibility), so it rolls off the line without a step or a kink.

Measured at 0.02 m spacing: the end stiffness's ``w w`` entry 1.4 % below the closed form
(the continuation's first support is a bay from its end, where the foundation starts at
once), ``w phi`` within 1.3e-4, ``phi phi`` within 2e-8; the far flexibility within 1e-6;
the short line against the long one to 1e-12 of the deflection.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.sparse.linalg as splinalg
from scipy.integrate import quad

from ttbis_core.errors import UnusualValueWarning
from ttbis_core.line import LineSpec, build_line
from ttbis_core.line.continuation import continuation

EI, K_FOUNDATION = 6.62e6, 1.0e8  # a UIC60 rail on a foundation of 100 MN/m per metre
BETA = (K_FOUNDATION / (4 * EI)) ** 0.25


def _closed_form_end_stiffness():
    """The semi-infinite Winkler beam's end stiffness on (w, phi), from its strain energy."""

    def energy(w0, phi0):
        a, b = w0, w0 + phi0 / BETA  # w(0) = w0, w'(0) = phi0

        def density(d):
            e, c, s = np.exp(-BETA * d), np.cos(BETA * d), np.sin(BETA * d)
            w = e * (a * c + b * s)
            curvature = 2 * BETA**2 * e * (a * s - b * c)  # w''
            return 0.5 * (EI * curvature**2 + K_FOUNDATION * w**2)

        return quad(density, 0.0, 40.0 / BETA, limit=400)[0]

    k11, k22 = 2 * energy(1.0, 0.0), 2 * energy(0.0, 1.0)
    k12 = energy(1.0, 1.0) - 0.5 * (k11 + k22)
    return np.array([[k11, k12], [k12, k22]])


@pytest.fixture(scope="module")
def fine():
    """The condensed track on supports every 0.02 m, each carrying k * 0.02."""
    bay, k_seat = 0.02, K_FOUNDATION * 0.02
    # the seat as three springs in series of 3 k each (pad, ballast, subgrade)
    return continuation(bay, 1, EI, None, 3 * k_seat, 3 * k_seat, 3 * k_seat)


def test_the_end_stiffness_is_the_semi_infinite_beam_on_an_elastic_foundation(fine):
    exact = _closed_form_end_stiffness()
    assert exact[0, 0] == pytest.approx(4 * EI * BETA**3, rel=1e-6)  # the textbook 4 EI b^3
    ratio = fine.stiffness / exact
    assert 0.98 < ratio[0, 0] < 1.0  # 0.986: no support at d = 0
    assert ratio[0, 1] == pytest.approx(1.0, abs=1e-3)
    assert ratio[1, 0] == pytest.approx(ratio[0, 1], rel=1e-7)  # symmetric
    assert ratio[1, 1] == pytest.approx(1.0, abs=1e-6)


def test_far_from_the_end_the_flexibility_is_the_infinite_beams(fine):
    f_far = np.polynomial.polynomial.polyval(0.5, fine.flexibility[-1])
    assert f_far == pytest.approx(BETA / (2 * K_FOUNDATION), rel=1e-5)
    assert np.abs(fine.transfer[-1]).max() < 1e-11  # the end no longer moves it


def test_at_the_end_the_wheel_rides_the_last_node(fine):
    assert np.allclose(fine.transfer[0][:, 0], [1.0, 0.0], atol=1e-12)  # t(0)
    assert fine.flexibility[0][0] == pytest.approx(0.0, abs=1e-18)  # f(0)


def _line(after):
    values = dict(
        rail_EI=EI, rail_mu=60.64, kp=1.2e8, cp=7.5e4, ms=125.5, kb=2.4e8, cb=5.88e4,
        mba=531.4, kf=7.75e7, cf=3.115e4, spans=0, span_length=25.0, spacing=0.6,
        approach_before=6.0, approach_after=after, rail_ends="track",
    )  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnusualValueWarning)
        return build_line(LineSpec(**values))


def test_a_line_on_the_condensed_track_deflects_as_a_longer_line():
    short, long = _line(6.0), _line(54.0)  # 10 bays after x = 0, or 90
    deflections = []
    for line in (short, long):
        f = np.zeros(line.n)
        node = np.flatnonzero(np.isclose(line.x_nodes, 6.0))[0]
        f[line.rail_dofs["right"][node, 0]] = 1e5
        u = splinalg.spsolve(line.K.tocsc(), f)
        last = np.flatnonzero((line.x_nodes > 3.0) & (line.x_nodes <= 6.0 + 1e-9))
        deflections.append(u[line.rail_dofs["right"][last, 0]])
    assert deflections[0][-1] > 5e-4  # about 0.9 mm under 100 kN
    assert np.max(np.abs(deflections[0] - deflections[1])) < 1e-12 * 1e3 * deflections[1][-1]


def test_timoshenko_rails_are_softer_beyond_the_end():
    args = (0.6, 2, EI)
    layers = (1.2e8, 2.4e8, 7.75e7)
    bernoulli = continuation(*args, None, *layers)
    timoshenko = continuation(*args, 2.4e8, *layers)
    f_eb, f_t = (
        np.polynomial.polynomial.polyval(0.5, c.flexibility[-1]) for c in (bernoulli, timoshenko)
    )
    assert f_t > f_eb
    assert np.all(np.linalg.eigvalsh(timoshenko.stiffness) > 0)
