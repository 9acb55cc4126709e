"""Weir, stepped spillway and preset geometries (SPEC §2, §6; issue 4 items 1, 2, 5, 6)."""

import math

import numpy as np
import pytest
from matplotlib.path import Path

from sphillway.case import Case, CaseError
from sphillway.geometry import GEOMETRY_KINDS, build_layout, repulsive_wall
from sphillway.geometry.presets import PRESETS, ROUND_CORNER_RADIUS, thesis_cases

DX = 0.01
# all straight lengths are whole multiples of DX and the quarter-circle corner is 8 DX long,
# so sample_polyline can space the wall particles evenly
RADIUS = 16 * DX / math.pi
WEIR = dict(tank_length=0.6, initial_head=0.1, weir_height=0.2, crest_length=0.3,
            downstream_length=0.3)
SPILLWAY = dict(tank_length=0.6, initial_head=0.1, crest_length=0.3, spillway_height=0.16,
                slope_H=2.0, step_height=0.04, upstream_corner="round", corner_radius=RADIUS)
INCLINED = dict(SPILLWAY, spillway_height=0.32, step_height=0.16, step_shape="inclined",
                incl_H=4.0)  # l_s = 0.32, tread 0.32 sqrt(17)/4 = 32.98 DX
GEOMETRIES = {
    "weir_sharp": ("weir", WEIR),
    "weir_round": ("weir", dict(WEIR, upstream_corner="round", corner_radius=RADIUS)),
    "spillway_horizontal": ("stepped_spillway", SPILLWAY),
    "spillway_inclined": ("stepped_spillway", INCLINED),
}


def make_case(kind, geometry=None, dx=DX, lattice="cartesian"):
    return Case.from_dict({"case": {"kind": kind}, "geometry": geometry or {},
                           "particles": {"dx": dx, "lattice": lattice},
                           "run": {"t_end": 1.0, "output_interval": 0.1}})


def layout_of(kind, geometry=None, dx=DX, lattice="cartesian"):
    return build_layout(make_case(kind, geometry, dx, lattice))


def preset_dx(kind):
    """0.02 m where the steps allow it (dx <= h_s/3), else 0.0125 m."""
    h_s = GEOMETRY_KINDS[kind].schema.get("step_height")
    return 0.02 if h_s is None or h_s.default >= 0.06 else 0.0125


def wet_region(layout):
    """The wall polyline closed high above the geometry: a polygon around the fluid side."""
    w = layout.walls[0]
    top = w[:, 1].max() + 1.0
    return Path(np.vstack([w, [w[-1, 0] + 1.0, w[-1, 1]], [w[-1, 0] + 1.0, top],
                           [w[0, 0], top]]))


def distance_to_polyline(px, pz, poly):
    a, b = poly[:-1], poly[1:]
    d = b - a
    rx = px[:, None] - a[None, :, 0]
    rz = pz[:, None] - a[None, :, 1]
    s = np.clip((rx * d[:, 0] + rz * d[:, 1]) / (d ** 2).sum(axis=1), 0.0, 1.0)
    return np.hypot(rx - s * d[:, 0], rz - s * d[:, 1]).min(axis=1)


def pseudo_bottom_offset(hyd, x, z):
    """Vertical distance of points above the pseudo-bottom through the crest edge."""
    c = hyd["crest"]
    return z - (c["z"] - (x - c["x_downstream"]) * math.tan(hyd["chute_angle"]))


# --- step geometry ----------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["spillway_horizontal", "spillway_inclined"])
def test_step_edges_on_pseudo_bottom_and_on_the_wall(name):
    lay = layout_of(*GEOMETRIES[name])
    hyd = lay.hydraulic
    edges = np.array(hyd["step_edges"])
    assert len(edges) == lay.meta["n_steps"] == round(GEOMETRIES[name][1]["spillway_height"]
                                                       / GEOMETRIES[name][1]["step_height"])
    assert np.abs(pseudo_bottom_offset(hyd, edges[:, 0], edges[:, 1])).max() < 1e-12
    assert math.tan(hyd["chute_angle"]) == pytest.approx(hyd["h_s"] / hyd["l_s"], abs=1e-12)
    assert hyd["l_s"] == pytest.approx(2.0 * hyd["h_s"], abs=1e-12)
    assert edges[-1, 1] == pytest.approx(0.0, abs=1e-12)  # last edge on the floor
    # every edge is a wall vertex, and the wall never rises above the pseudo-bottom
    wall = lay.walls[0]
    for e in edges:
        assert np.hypot(*(wall - e).T).min() < 1e-12
    chute = wall[wall[:, 0] > hyd["crest"]["x_downstream"] - 1e-12]
    chute = chute[chute[:, 0] <= edges[-1, 0] + 1e-12]
    assert pseudo_bottom_offset(hyd, chute[:, 0], chute[:, 1]).max() < 1e-12


def test_inclined_risers_and_treads():
    lay = layout_of(*GEOMETRIES["spillway_inclined"])
    hyd, wall = lay.hydraulic, lay.walls[0]
    rise = hyd["l_s"] * math.tan(hyd["step_inclination"])
    assert hyd["step_inclination"] == pytest.approx(math.atan(1 / 4.0), abs=1e-15)
    edges = np.array(hyd["step_edges"])
    start = np.flatnonzero(np.hypot(*(wall - [hyd["crest"]["x_downstream"], hyd["crest"]["z"]]).T)
                           < 1e-12)[0]
    steps = wall[start:start + 2 * len(edges) + 1]  # crest edge, (foot, edge) per step
    riser = steps[0:-1:2, 1] - steps[1::2, 1]
    tread = steps[2::2, 1] - steps[1::2, 1]
    assert np.abs(steps[0:-1:2, 0] - steps[1::2, 0]).max() < 1e-12  # vertical risers
    assert np.abs(riser - (hyd["h_s"] + rise)).max() < 1e-12
    assert np.abs(tread - rise).max() < 1e-12
    assert np.abs(steps[2::2] - edges).max() < 1e-12
    assert lay.meta["z_low"] == pytest.approx(-rise, abs=1e-12)
    assert lay.height_scale == pytest.approx(lay.still_water_level + rise, abs=1e-12)


# --- walls and fluid ----------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(GEOMETRIES))
def test_wall_particle_spacing(name):
    lay = layout_of(*GEOMETRIES[name])
    w = repulsive_wall(lay.walls, DX)
    gap = np.hypot(np.diff(w.x), np.diff(w.z))
    assert np.abs(gap / DX - 1.0).max() < 0.01
    assert np.abs(w.spacing / DX - 1.0).max() < 0.01


@pytest.mark.parametrize("name", list(GEOMETRIES))
def test_normals_unit_and_into_the_fluid(name):
    lay = layout_of(*GEOMETRIES[name])
    w = repulsive_wall(lay.walls, DX)
    assert np.abs(np.hypot(w.nx, w.nz) - 1.0).max() < 1e-12
    wet = wet_region(lay)
    front = np.column_stack([w.x + 0.5 * DX * w.nx, w.z + 0.5 * DX * w.nz])
    behind = np.column_stack([w.x - 0.5 * DX * w.nx, w.z - 0.5 * DX * w.nz])
    assert wet.contains_points(front).all()
    assert not wet.contains_points(behind).any()
    # the tank floor between its corners pushes straight up
    floor = (np.abs(w.z) < 1e-12) & (w.x > lay.walls[0][0, 0] + 0.5 * DX) & (w.x < -0.5 * DX)
    assert floor.sum() == round(0.6 / DX) - 1
    assert np.abs(w.nz[floor] - 1.0).max() < 1e-15


@pytest.mark.parametrize("lattice", ["cartesian", "staggered"])
@pytest.mark.parametrize("name", list(GEOMETRIES))
def test_fluid_clear_of_walls_and_count(name, lattice):
    # the staggered lattice has no cell-corner points on the boundary rows, a (dx/2)/depth
    # deficit: test it at dx/2
    dx = DX if lattice == "cartesian" else DX / 2
    kind, geo = GEOMETRIES[name]
    lay = layout_of(kind, geo, dx=dx, lattice=lattice)
    d = distance_to_polyline(lay.fluid_x, lay.fluid_z, lay.walls[0])
    assert d.min() >= 0.5 * dx - 1e-9
    assert wet_region(lay).contains_points(np.column_stack([lay.fluid_x, lay.fluid_z])).all()
    area = geo["tank_length"] * lay.still_water_level
    assert lay.n_fluid * lay.particle_volume == pytest.approx(area, rel=0.02)
    assert lay.fluid_z.max() <= lay.still_water_level  # nothing above the initial surface
    assert lay.fluid_x.max() < 0.0  # the crest is dry at t = 0


def test_layout_levels_and_domain():
    lay = layout_of(*GEOMETRIES["spillway_horizontal"])
    hyd = lay.hydraulic
    assert lay.still_water_level == pytest.approx(0.16 + 0.1, abs=1e-12)
    assert lay.depth == pytest.approx(0.26, abs=1e-12)
    assert lay.height_scale == pytest.approx(0.26, abs=1e-12)
    x_end = hyd["step_edges"][-1][0] + 0.5  # default apron_length 0.5 m
    xmin, xmax, zmin, zmax = lay.domain
    assert xmax == pytest.approx(x_end + 0.5, abs=1e-12)
    assert xmin < -0.6 and zmin < 0.0 and zmax > lay.walls[0][:, 1].max()
    assert -0.6 < hyd["upstream_x"] < 0.0
    assert set(hyd) == {"kind", "crest", "step_edges", "chute_angle", "h_s", "l_s",
                        "step_inclination", "bottom_z", "upstream_x"}
    weir = layout_of(*GEOMETRIES["weir_sharp"]).hydraulic
    assert weir["kind"] == "weir" and weir["step_edges"] == []
    assert (weir["chute_angle"], weir["h_s"], weir["l_s"]) == (0.0, 0.0, 0.0)


# --- presets ------------------------------------------------------------------------------------
def test_hager_schwalt_1994():
    lay = layout_of("hager_schwalt_1994", dx=0.02)
    hyd = lay.hydraulic
    assert hyd["kind"] == "weir"
    assert hyd["crest"]["z"] == pytest.approx(0.401, abs=1e-12)
    assert hyd["crest"]["x_downstream"] - hyd["crest"]["x_upstream"] == pytest.approx(0.5, abs=1e-12)
    assert lay.walls[0][0, 0] == pytest.approx(-4.82, abs=1e-12)  # tank end wall
    assert lay.still_water_level == pytest.approx(0.401 + 0.375, abs=1e-12)
    # sharp corner: the upstream face goes straight up to the crest
    assert np.hypot(*(lay.walls[0] - [0.0, 0.401]).T).min() < 1e-12
    assert lay.n_fluid * lay.particle_volume == pytest.approx(4.82 * 0.776, rel=0.02)


def test_meireles_matos_2009():
    lay = layout_of("meireles_matos_2009", dx=0.0125)
    hyd = lay.hydraulic
    assert hyd["kind"] == "stepped_spillway"
    assert hyd["crest"]["z"] == pytest.approx(0.5, abs=1e-12)
    assert hyd["crest"]["x_downstream"] == pytest.approx(0.5, abs=1e-12)
    assert len(hyd["step_edges"]) == 10
    assert (hyd["h_s"], hyd["l_s"]) == pytest.approx((0.05, 0.10), abs=1e-12)
    assert hyd["chute_angle"] == pytest.approx(math.atan(0.5), abs=1e-12)
    assert hyd["step_inclination"] == 0.0
    assert lay.walls[0][0, 0] == pytest.approx(-7.5, abs=1e-12)
    assert lay.still_water_level == pytest.approx(0.675, abs=1e-12)
    # round corner: no vertex at the square corner, the arc ends on the crest at x = r
    wall = lay.walls[0]
    assert np.hypot(*(wall - [0.0, 0.5]).T).min() > 0.2 * ROUND_CORNER_RADIUS
    assert np.hypot(*(wall - [ROUND_CORNER_RADIUS, 0.5]).T).min() < 1e-12


@pytest.mark.parametrize("row", thesis_cases(), ids=lambda r: r["id"])
def test_thesis_presets(row):
    kind = f"thesis:{row['id']}"
    assert kind in GEOMETRY_KINDS
    geo = make_case(kind, dx=preset_dx(kind)).geometry
    crest, height, head = {1: (0.5, 1.08, 0.45), 2: (1.2, 1.2, 1.0)}[row["group"]]
    assert (geo["crest_length"], geo["spillway_height"], geo["initial_head"]) == (crest, height, head)
    lay = build_layout(make_case(kind, dx=preset_dx(kind)))
    hyd = lay.hydraulic
    assert len(hyd["step_edges"]) == row["n_steps"]
    assert hyd["h_s"] == pytest.approx(row["h_s_m"], rel=1e-9)
    assert hyd["l_s"] == pytest.approx(row["l_s_m"], abs=1e-12)
    expected = 0.0 if row["incl_H"] == 0 else math.atan(1.0 / row["incl_H"])
    assert hyd["step_inclination"] == pytest.approx(expected, abs=1e-15)
    assert (row["step_shape"] == "horizontal") == (row["incl_H"] == 0)
    assert lay.still_water_level == pytest.approx(height + head, abs=1e-12)


def test_preset_override():
    lay = layout_of("hager_schwalt_1994", {"tank_length": 1.0}, dx=0.02)
    assert lay.walls[0][0, 0] == pytest.approx(-1.0, abs=1e-12)
    assert lay.hydraulic["crest"]["z"] == pytest.approx(0.401, abs=1e-12)


# --- case files ---------------------------------------------------------------------------------
ROUND_TRIP = [("weir", WEIR), ("stepped_spillway", INCLINED), ("hager_schwalt_1994", {}),
              ("meireles_matos_2009", {})] + [(k, {}) for k in PRESETS if k.startswith("thesis:")]


@pytest.mark.parametrize("kind,geo", ROUND_TRIP, ids=[k for k, _ in ROUND_TRIP])
def test_toml_round_trip(kind, geo):
    case = make_case(kind, geo)
    again = Case.from_toml_text(case.to_toml())
    assert again.to_dict() == case.to_dict()
    assert again.geometry["tank_length"] == case.geometry["tank_length"]


BAD = [
    ("weir", dict(WEIR, tank_length=0.0), DX, "geometry.tank_length"),
    ("weir", dict(WEIR, crest_length=-0.5), DX, "geometry.crest_length"),
    ("weir", dict(WEIR, weir_height=math.nan), DX, "geometry.weir_height"),
    ("weir", dict(WEIR, initial_head=0.0), DX, "geometry.initial_head"),
    ("weir", dict(WEIR, initial_head=0.02), DX, "geometry.initial_head"),  # < 3 dx
    ("weir", dict(WEIR, upstream_corner="chamfer"), DX, "geometry.upstream_corner"),
    ("weir", dict(WEIR, upstream_corner="round"), DX, "geometry.corner_radius"),  # r = 0
    ("weir", dict(WEIR, upstream_corner="round", corner_radius=0.3), DX, "geometry.corner_radius"),
    ("weir", dict(WEIR, step_height=0.05), DX, "geometry.step_height"),  # unknown key
    ("stepped_spillway", dict(SPILLWAY, slope_H=0.0), DX, "geometry.slope_H"),
    ("stepped_spillway", dict(SPILLWAY, slope_H=-1.0), DX, "geometry.slope_H"),
    ("stepped_spillway", dict(SPILLWAY, slope_H=math.inf), DX, "geometry.slope_H"),
    ("stepped_spillway", dict(SPILLWAY, step_height=0.03), DX, "geometry.step_height"),
    ("stepped_spillway", dict(SPILLWAY, step_height=0.2), DX, "geometry.step_height"),  # n < 1
    ("stepped_spillway", dict(SPILLWAY, step_height=0.0), DX, "geometry.step_height"),
    ("stepped_spillway", SPILLWAY, 0.015, r"particles.dx.*geometry.step_height"),
    ("stepped_spillway", dict(SPILLWAY, step_shape="curved"), DX, "geometry.step_shape"),
    ("stepped_spillway", dict(SPILLWAY, step_shape="inclined"), DX, "geometry.incl_H"),
    ("stepped_spillway", dict(SPILLWAY, incl_H=4.0), DX, "geometry.incl_H"),
    ("stepped_spillway", dict(SPILLWAY, incl_H=-4.0, step_shape="inclined"), DX, "geometry.incl_H"),
    ("stepped_spillway", dict(SPILLWAY, apron_length=-0.1), DX, "geometry.apron_length"),
    ("meireles_matos_2009", {}, 0.02, r"particles.dx.*geometry.step_height"),
    ("meireles_matos_2009", {"initial_head": -0.1}, 0.01, "geometry.initial_head"),
]


@pytest.mark.parametrize("kind,geo,dx,match", BAD, ids=[f"{k}-{m}" for k, _, _, m in BAD])
def test_bad_geometry_raises(kind, geo, dx, match):
    with pytest.raises(CaseError, match=match):
        build_layout(make_case(kind, geo, dx))


def test_step_count_tolerance():
    """n = height/h_s is accepted within 1e-9 relative and rejected beyond."""
    ok = dict(SPILLWAY, step_height=0.04 * (1 + 5e-10))
    assert len(layout_of("stepped_spillway", ok).hydraulic["step_edges"]) == 4
    with pytest.raises(CaseError, match="geometry.step_height"):
        layout_of("stepped_spillway", dict(SPILLWAY, step_height=0.04 * (1 + 1e-8)))


@pytest.mark.parametrize("name", ["weir_sharp", "spillway_horizontal", "spillway_inclined"])
def test_repulsive_row_convex_corners(name):
    """The repulsive row lies ``offset`` from its wall line (brute-force distance to the
    polyline, :func:`distance_to_polyline`, 1e-12 m) away from the vertices.  Behind a
    convex corner the ``"mitre"`` row has its particle at offset/cos(θ/2) from the vertex
    (sqrt(2) offset at the weir's right angles) and ``"sharp"`` moves it, and only it, onto
    the bisector at ``offset`` from the vertex; normals unchanged."""
    from sphillway.geometry import offset_polyline, repulsive_row
    from sphillway.geometry.walls import convex_vertices

    lay = layout_of(*GEOMETRIES[name])
    offset = 0.75 * DX
    for poly in lay.walls:
        v = np.asarray(poly, float)
        sharp = repulsive_row([poly], offset, DX)
        mitre = repulsive_row([poly], offset, DX, "mitre")
        moved = (np.abs(sharp.x - mitre.x) + np.abs(sharp.z - mitre.z)) > 0
        corners = convex_vertices(poly)
        assert moved.sum() == len(corners)
        assert np.array_equal(sharp.nx, mitre.nx) and np.array_equal(sharp.nz, mitre.nz)
        line = offset_polyline(poly, -offset)
        at_vertex = np.zeros(len(mitre.x), bool)
        for lx, lz in line[1:-1]:
            at_vertex |= np.hypot(mitre.x - lx, mitre.z - lz) < 1e-12
        d = distance_to_polyline(mitre.x, mitre.z, v)
        assert np.abs(d[~at_vertex] - offset).max() < 1e-12
        for i in corners:
            k_sharp = np.argmin(np.hypot(sharp.x - v[i, 0], sharp.z - v[i, 1]))
            assert moved[k_sharp]
            assert abs(np.hypot(sharp.x[k_sharp] - v[i, 0], sharp.z[k_sharp] - v[i, 1])
                       - offset) < 1e-12
            t0, t1 = v[i] - v[i - 1], v[i + 1] - v[i]
            cos_half = math.cos(0.5 * math.acos(t0 @ t1 / np.hypot(*t0) / np.hypot(*t1)))
            assert abs(np.hypot(mitre.x[k_sharp] - v[i, 0], mitre.z[k_sharp] - v[i, 1])
                       - offset / cos_half) < 1e-12
        if name == "weir_sharp":
            assert len(corners) == 2  # the crest's upstream and downstream corners


def test_repulsive_row_mitre_is_the_offset_polyline_sampled():
    """``"mitre"`` is exactly the row of the first fifteen sessions (sampled mitred offset)."""
    from sphillway.geometry import offset_polyline, repulsive_row

    lay = layout_of(*GEOMETRIES["weir_round"])
    old = repulsive_wall([offset_polyline(w, -0.75 * DX) for w in lay.walls], DX)
    new = repulsive_row(lay.walls, 0.75 * DX, DX, "mitre")
    for f in ("x", "z", "nx", "nz", "spacing"):
        assert np.array_equal(getattr(old, f), getattr(new, f))


def test_convex_corners_key_checked():
    with pytest.raises(CaseError, match="physics.convex_corners"):
        Case.from_dict({"case": {"kind": "hager_schwalt_1994"}, "particles": {"dx": DX},
                        "physics": {"convex_corners": "round"},
                        "run": {"t_end": 1.0, "output_interval": 0.1}})
