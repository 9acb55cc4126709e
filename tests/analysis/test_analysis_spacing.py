"""Nearest-neighbour spacing (sphillway.analysis.spacing) against a brute-force O(N²)
search and two analytic references: a Cartesian lattice (every distance exactly dx) and
Poisson points in the plane (median sqrt(ln 2 / (π n)) for number density n)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sphillway.analysis import Frame, lattice_order, nearest_neighbour_distance


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 60), st.integers(0, 2**32 - 1))
def test_nearest_neighbour_distance_equals_brute_force(n, seed):
    rng = np.random.default_rng(seed)
    x, z = rng.uniform(0, 1, n), rng.uniform(0, 0.5, n)
    d2 = (x[:, None] - x[None, :]) ** 2 + (z[:, None] - z[None, :]) ** 2
    np.fill_diagonal(d2, np.inf)
    np.testing.assert_allclose(nearest_neighbour_distance(x, z), np.sqrt(d2.min(axis=1)),
                               rtol=1e-12)


def _frame(x, z, kind):
    n = x.size
    zeros = np.zeros(n)
    return Frame(0.0, 0, x, z, zeros, zeros, zeros + 1000.0, zeros, kind, np.arange(n))


def test_lattice_order_of_a_lattice_ignores_the_walls():
    dx = 0.02
    gx, gz = np.meshgrid(np.arange(30) * dx, np.arange(20) * dx)
    x, z = gx.ravel(), gz.ravel()
    # wall particles half a spacing from the fluid must not count
    wx, wz = np.arange(30) * dx, np.full(30, -0.5 * dx)
    frame = _frame(np.r_[x, wx], np.r_[z, wz], np.r_[np.zeros(x.size, int), np.ones(30, int)])
    r = lattice_order(frame, dx)
    as_dict = lattice_order({"x": frame.x, "z": frame.z, "kind": frame.kind}, dx)  # read_frame
    np.testing.assert_array_equal(as_dict["distance"], r["distance"])
    assert r["distance"].size == x.size
    assert r["median"] == pytest.approx(1.0, abs=1e-12)
    assert r["min"] == pytest.approx(1.0, abs=1e-12)
    assert r["paired_fraction"] == 0.0


def test_lattice_order_of_poisson_points():
    """Median nearest-neighbour distance of Poisson points at density 1/dx²: sqrt(ln 2/π) dx
    = 0.470 dx; 20 000 points in a periodic-free square, edge effects under 1 %: within 2 %."""
    rng = np.random.default_rng(7)
    n, dx = 20_000, 0.01
    side = math.sqrt(n) * dx
    frame = _frame(rng.uniform(0, side, n), rng.uniform(0, side, n), np.zeros(n, int))
    r = lattice_order(frame, dx)
    assert r["median"] == pytest.approx(math.sqrt(math.log(2) / math.pi), rel=0.02)
    # P(d < 0.5 dx) = 1 - exp(-π/4) = 0.544 for Poisson points
    assert r["paired_fraction"] == pytest.approx(1 - math.exp(-math.pi / 4), abs=0.015)


def test_lattice_order_rejects_bad_input():
    frame = _frame(np.zeros(1), np.zeros(1), np.zeros(1, int))
    with pytest.raises(ValueError, match="at least 2 fluid"):
        lattice_order(frame, 0.01)
    with pytest.raises(ValueError, match="dx"):
        lattice_order(frame, 0.0)
