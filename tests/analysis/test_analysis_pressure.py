"""Oger wall pressure, step faces and cavitation index."""

import math

import numpy as np
import pytest
from synthetic_fields import DX, H, lattice, make_frame

from sphillway.analysis import (HydraulicGeometry, cavitation_limit_discharge,
                                minimum_cavitation_index, oger_pressure, step_face_pressures,
                                step_faces, wall_pressure)

RG = 1000.0 * 9.81
D = 0.5  # water depth (m)


@pytest.fixture(scope="module")
def hydrostatic():
    x, z = lattice(0.0, 0.4, 0.0, D)
    return x, z, RG * (D - z)


def test_oger_box_mean_on_floor(hydrostatic):
    """Floor gauge at (0.2, 0): the box mean is the hydrostatic pressure at the box
    mid-height 2.5h within 1 %; extrapolated to the wall it is ρ g D within 1 %."""
    x, z, p = hydrostatic
    mean = oger_pressure(x, z, p, (0.2, 0.0), (0.0, 1.0), 2 * DX, H)
    assert mean == pytest.approx(RG * (D - 2.5 * H), rel=0.01)
    wall = oger_pressure(x, z, p, (0.2, 0.0), (0.0, 1.0), 2 * DX, H, method="wall")
    assert wall == pytest.approx(RG * D, rel=0.01)
    # the box is exactly [0.19, 0.21] × [0, 5h]: a wild particle just outside changes nothing
    x2, z2, p2 = np.append(x, [0.2105, 0.2]), np.append(z, [0.01, 5.01 * H]), np.append(p, [1e9, 1e9])
    assert oger_pressure(x2, z2, p2, (0.2, 0.0), (0.0, 1.0), 2 * DX, H) == mean


def test_oger_box_height_option(hydrostatic):
    """A box 2h high reads the hydrostatic pressure at its mid-height h within 1 %, and a
    particle between 2h and 5h above the floor is outside it."""
    x, z, p = hydrostatic
    low = oger_pressure(x, z, p, (0.2, 0.0), (0.0, 1.0), 2 * DX, H, box_height=2.0)
    assert low == pytest.approx(RG * (D - H), rel=0.01)
    x2, z2, p2 = np.append(x, 0.2), np.append(z, 3.0 * H), np.append(p, 1e9)
    assert oger_pressure(x2, z2, p2, (0.2, 0.0), (0.0, 1.0), 2 * DX, H, box_height=2.0) == low
    with pytest.raises(ValueError, match="box_height"):
        oger_pressure(x, z, p, (0.2, 0.0), (0.0, 1.0), 2 * DX, H, box_height=0.0)


def test_oger_box_on_vertical_wall(hydrostatic):
    """Side-wall gauge at (0, 0.2) facing +x: p = ρ g (D - 0.2) within 1 %."""
    x, z, p = hydrostatic
    assert oger_pressure(x, z, p, (0.0, 0.2), (1.0, 0.0), 2 * DX, H) == pytest.approx(
        RG * (D - 0.2), rel=0.01)
    assert math.isnan(oger_pressure(x, z, p, (0.0, 0.2), (-1.0, 0.0), 2 * DX, H))


def spillway(inclination=0.0):
    return HydraulicGeometry(kind="stepped_spillway", crest_x_upstream=0.0, crest_x_downstream=0.5,
                             crest_z=0.5, bottom_z=0.0, upstream_x=-0.5,
                             step_edges=[[0.6, 0.45], [0.7, 0.40]], chute_angle=math.atan(0.5),
                             h_s=0.05, l_s=0.1, step_inclination=inclination)


def test_step_faces_horizontal_and_inclined():
    f = step_faces(spillway())
    foot, edge, n = f[1]["tread"]
    np.testing.assert_allclose(foot, [0.6, 0.40])
    np.testing.assert_allclose(edge, [0.7, 0.40])
    np.testing.assert_allclose(n, [0.0, 1.0], atol=1e-15)
    foot, top, n = f[0]["riser"]
    np.testing.assert_allclose([foot, top, n], [[0.5, 0.45], [0.5, 0.5], [1.0, 0.0]])
    inc = math.atan(1 / 4)  # tread rises l_s tan ϑ = 0.025 m towards the edge
    foot, edge, n = step_faces(spillway(inc))[1]["tread"]
    np.testing.assert_allclose(foot, [0.6, 0.375])
    np.testing.assert_allclose(n, [-math.sin(inc), math.cos(inc)])


def test_step_face_pressures_hydrostatic():
    """Still water 0.3 m above the second tread: tread gauges ρ g (0.7 - 2.5h - 0.4),
    riser gauges ρ g (0.7 - z) within 1 %, coordinates normalised by l_s and h_s.  With five
    gauges the riser gauges sit on lattice rows, and a 2.5 dx box (no particle on its edge)
    is symmetric about its gauge."""
    x, z = lattice(0.6, 1.0, 0.40, 0.70)
    frame = make_frame(x, z, p=RG * (0.70 - z))
    sp = step_face_pressures([frame], spillway(), 1, 2.5 * DX, H, n_points=5)
    np.testing.assert_allclose(sp["tread"]["y_s_l_s"], [0.1, 0.3, 0.5, 0.7, 0.9])
    np.testing.assert_allclose(sp["tread"]["p"], RG * (0.3 - 2.5 * H), rtol=0.01)
    zs = np.array(sp["riser"]["z_s"])
    np.testing.assert_allclose(sp["riser"]["z_s_h_s"], zs / 0.05)
    np.testing.assert_allclose(sp["riser"]["p"][1:], RG * (0.3 - zs[1:]), rtol=0.01)
    # the lowest box is cut by the tread: only the rows at 0.405 and 0.415 m are inside
    assert sp["riser"]["p"][0] == pytest.approx(RG * (0.7 - 0.41), rel=1e-9)


def test_wall_pressure_time_average():
    x, z = lattice(0.0, 0.2, 0.0, 0.3)
    f1, f2 = make_frame(x, z, p=1000.0), make_frame(x, z, p=3000.0)
    assert wall_pressure([f1, f2], (0.1, 0.0), (0, 1), 2 * DX, H) == pytest.approx(2000.0)


def test_wall_pressure_of_a_mostly_dry_gauge_is_nan():
    """A box wet in 1 frame of 4 reads NaN (GAUGE_MIN_WET = 0.5); wet in 2 of 4, the mean of
    those two readings."""
    x, z = lattice(0.0, 0.2, 0.0, 0.3)
    wet1, wet2 = make_frame(x, z, p=-7000.0), make_frame(x, z, p=1000.0)
    dry = make_frame(x, z + 1.0, p=0.0)  # the water 1 m above the gauge
    point = (0.1, 0.0)
    assert math.isnan(wall_pressure([wet1, dry, dry, dry], point, (0, 1), 2 * DX, H))
    assert wall_pressure([wet1, wet2, dry, dry], point, (0, 1), 2 * DX, H) == pytest.approx(
        -3000.0)


def test_cavitation_index_with_froude_scaling_by_hand():
    """Model gauge pressures -500, 2000 Pa at V = 3 m/s; prototype λ = 12:
    P = -6000 Pa, V = 3√12 m/s: σ = 2(-6000 + 101325 - 2000)/(1000 · 108) = 1.72824."""
    assert minimum_cavitation_index([-500.0, 2000.0], 3.0, 12.0) == pytest.approx(
        2 * (-6000 + 101325 - 2000) / (1000 * 9 * 12), rel=1e-12)
    assert minimum_cavitation_index([-500.0, 2000.0], 3.0) == pytest.approx(
        2 * (-500 + 101325 - 2000) / 9000, rel=1e-12)
    assert math.isnan(minimum_cavitation_index([np.nan], 3.0))


def test_cavitation_limit_discharge():
    """σ_min 1.0, 0.8, 0.5 at q = 0.5, 0.6, 0.7: 0.6 reached at q = 0.6 + 0.1·0.2/0.3."""
    assert cavitation_limit_discharge([0.7, 0.5, 0.6], [0.5, 1.0, 0.8]) == pytest.approx(
        0.6 + 0.1 * 0.2 / 0.3, rel=1e-12)
    assert math.isnan(cavitation_limit_discharge([0.5, 0.6], [1.0, 0.9]))
    with pytest.raises(ValueError, match="sigma_min"):
        cavitation_limit_discharge([0.5], [1.0])
