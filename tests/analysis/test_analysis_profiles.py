"""Boundary layer, power law, inception point, energy coefficient and energy-loss fit."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from sphillway.analysis import (boundary_layer_thickness, energy_coefficient, energy_loss_slope,
                                inception_point, power_law_exponent)

DY = 0.001  # sample spacing (m)


@pytest.mark.parametrize("N", [4.4, 5.1, 6.3])
def test_power_law_profile_gives_N_and_delta(N):
    """V = U (y/δ)^(1/N) below δ = 0.04 m, continuing up to U/0.99 (so V = 0.99 V_max exactly
    at δ) and constant above: N within 2 %, δ within one sample spacing."""
    delta, U = 0.04, 2.0
    y = np.arange(DY, 0.08, DY)
    V = np.minimum(U * (y / delta) ** (1 / N), U / 0.99)
    d = boundary_layer_thickness(y, V)
    assert abs(d - delta) <= DY
    assert power_law_exponent(y, V, d) == pytest.approx(N, rel=0.02)


def test_capped_power_law_delta_is_099_point():
    """V = V_max (y/δ)^(1/N) capped at V_max: the 0.99 V_max height is 0.99^N δ."""
    N, delta = 5.0, 0.04
    y = np.arange(DY, 0.08, DY)
    V = 3.0 * np.minimum(1.0, y / delta) ** (1 / N)
    assert abs(boundary_layer_thickness(y, V) - 0.99 ** N * delta) <= DY


def test_inception_point_of_known_curves():
    """d(L) from Meireles & Matos' d/d_i, δ(L) = 0.08 L^0.8, sampled at the step edges of a
    1V:2H chute (ΔL = 0.1118 m): L_i within 1 % of the exact crossing."""
    d = lambda L: 0.03 * (0.971 + 0.891 * np.exp(-3.41 * L / 0.7))
    delta = lambda L: 0.08 * L ** 0.8
    L_true = brentq(lambda L: delta(L) - d(L), 0.01, 2.0)
    L = np.arange(1, 13) * math.hypot(0.1, 0.05)
    L_i, d_i = inception_point(L, d(L), delta(L))
    assert L_i == pytest.approx(L_true, rel=0.01)
    assert d_i == pytest.approx(d(L_true), rel=0.01)
    assert all(math.isnan(v) for v in inception_point(L, d(L), 0.1 * delta(L)))
    # a tolerance moves the crossing to where δ = d - tolerance
    L_tol = brentq(lambda L: delta(L) - d(L) + 0.002, 0.01, 2.0)
    assert inception_point(L, d(L), delta(L), 0.002)[0] == pytest.approx(L_tol, rel=0.01)


def test_inception_point_linear_exact():
    """δ - d = -0.02 at L = 0.2 and +0.01 at 0.3: crossing 2/3 of the way, d_i = 0.04 - 0.01·2/3."""
    L = np.array([0.1, 0.2, 0.3, 0.4])
    assert inception_point(L, [0.05, 0.04, 0.03, 0.02], [0.01, 0.02, 0.04, 0.05]) == \
        pytest.approx((0.2 + 0.1 * 2 / 3, 0.04 - 0.01 * 2 / 3), rel=1e-12)


def test_inception_point_skips_an_unreadable_edge():
    """An edge with d = 0 and δ = nan (a section that could not be read) between δ - d =
    -0.02 at L = 0.2 and +0.01 at L = 0.4: the crossing is interpolated over the gap, 2/3 of
    the way from 0.2 to 0.4, d_i = 0.04 - 0.02·2/3; without the skip there is no crossing
    (nan).  A leading unreadable edge does not count as the first edge either."""
    L = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    d = [0.05, 0.04, 0.0, 0.02, 0.02]
    delta = [0.01, 0.02, math.nan, 0.03, 0.04]
    expected = (0.2 + 0.2 * 2 / 3, 0.04 - 0.02 * 2 / 3)
    assert inception_point(L, d, delta) == pytest.approx(expected, rel=1e-12)
    assert inception_point(np.r_[0.0, L], [0.0] + d, [math.nan] + delta) == \
        pytest.approx(expected, rel=1e-12)


def test_energy_coefficient_uniform_and_linear():
    """α = ∫v³dy/(V³d): 1 for a uniform profile; for v = k y on [0, d]:
    V = k d/2, ∫v³ = k³d⁴/4, α = (k³d⁴/4)/((kd/2)³ d) = 2."""
    y = np.linspace(0.0, 0.05, 26)
    assert energy_coefficient(y, np.full_like(y, 2.5)) == pytest.approx(1.0, abs=1e-12)
    assert energy_coefficient(y, 40.0 * y) == pytest.approx(2.0, abs=1e-10)
    # power law N = 5 on y ≤ δ = d: α = (1+1/N)³/(1+3/N) = 1.0800
    y = np.linspace(0.0, 0.05, 20001)
    assert energy_coefficient(y, (y / 0.05) ** 0.2, n_samples=20001) == pytest.approx(
        1.2 ** 3 / 1.6, rel=1e-3)


def test_energy_loss_slope():
    x = np.array([0.2, 0.5, 0.9, 1.3])
    A, r = energy_loss_slope(x, 0.23 * x)
    assert A == pytest.approx(0.23, rel=1e-12) and r == pytest.approx(1.0)
    A, _ = energy_loss_slope(x, 0.2 * x + np.array([0.01, -0.01, 0.01, -0.01]))
    assert A == pytest.approx(np.dot(x, 0.2 * x + [0.01, -0.01, 0.01, -0.01]) / np.dot(x, x))


def test_profile_argument_checks():
    with pytest.raises(ValueError, match="fraction"):
        boundary_layer_thickness([0, 1], [0, 1], fraction=1.5)
    with pytest.raises(ValueError, match="increasing"):
        energy_coefficient([0.0, 0.2, 0.1], [1, 1, 1])
