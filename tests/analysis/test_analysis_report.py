"""analyze_file on small synthetic output files; geometry JSON; frame selection."""

import argparse
import json
import math

import h5py
import numpy as np
import pytest
from synthetic_fields import DX, H, RHO0, lattice

from sphillway.analysis import (HydraulicGeometry, Sampler, add_analyze_arguments, analyze_file,
                                minimum_cavitation_index, read_output, run_analyze,
                                select_frames, step_edge_analysis)

THETA = math.atan(0.5)
SPILLWAY = {
    "kind": "stepped_spillway",
    "crest": {"x_upstream": 0.0, "x_downstream": 0.3, "z": 0.3},
    "step_edges": [[0.3 + 0.1 * k, 0.3 - 0.05 * k] for k in range(1, 5)],
    "chute_angle": THETA, "h_s": 0.05, "l_s": 0.1, "step_inclination": 0.0,
    "bottom_z": 0.0, "upstream_x": -0.15,
}


def spillway_particles():
    """Pool, crest layer and a skimming layer 0.04 m thick over four steps, on a lattice;
    on the crest u = 1 + 0.5 x (m/s), on the chute velocity along the pseudo-bottom with a
    power-law (N = 5) boundary layer thickening from 0.018 m at the first edge to 0.042 m
    at the last."""
    x, z = lattice(-0.3, 0.8, 0.0, 0.4)
    geo = HydraulicGeometry.from_json(SPILLWAY)
    t, n = geo.tangent, geo.normal
    y = (x - 0.3) * n[0] + (z - 0.3) * n[1]  # height above the pseudo-bottom
    step_top = np.where(x <= 0.3, 0.3, 0.3 - 0.05 * np.ceil((x - 0.3) / 0.1 - 1e-9))
    solid = (x > 0.0) & (z < step_top)
    fluid = np.where(x < 0.0, z < 0.36, np.where(x <= 0.3, z < 0.35, y < 0.04)) & ~solid
    x, z, y = x[fluid], z[fluid], y[fluid]
    speed = np.where(x < 0.0, 0.1, 1.0 + 0.5 * np.clip(x, 0, None))
    delta = 0.01 + 0.08 * (x - 0.3)  # grows to the 0.04 m depth near the last edge
    speed = np.where(x > 0.3, speed * np.clip(y / delta, 0.05, 1) ** 0.2, speed)
    direction = np.where(x[:, None] > 0.3, t[None], np.array([[1.0, 0.0]]))
    return x, z, speed * direction[:, 0], speed * direction[:, 1], RHO0 * 9.81 * np.clip(0.36 - z, 0, None)


def write_output(path, particles, geometry=None, n_frames=3, kind="stepped_spillway",
                 physics=""):
    x, z, u, w, p = particles
    with h5py.File(path, "w") as f:
        f.attrs.update({"sphillway_version": "0.1.0", "dx": DX, "h": H, "c0": 20.0, "rho0": RHO0,
                        "case": f'[case]\nkind = "{kind}"\n[physics]\nkernel = "cubic_spline"\n'
                                + physics})
        if geometry is not None:
            f.attrs["geometry"] = json.dumps(geometry)
        for i in range(n_frames):
            g = f.create_group(f"frames/{i:06d}")
            g.attrs["time"], g.attrs["step"] = 0.1 * i, 100 * i
            n = x.size
            for name, v in (("x", x), ("z", z), ("u", u), ("w", w), ("rho", np.full(n, RHO0)),
                            ("p", p), ("kind", np.zeros(n, np.int64)), ("id", np.arange(n))):
                g[name] = v
        wx, wz = lattice(-0.3, 0.0, -0.02, 0.0)
        walls = f.create_group("walls")
        for name, v in (("x", wx), ("z", wz), ("u", 0 * wx), ("w", 0 * wx), ("rho", 0 * wx + RHO0),
                        ("p", 0 * wx), ("kind", np.ones(wx.size, np.int64)), ("id", np.arange(wx.size))):
            walls[name] = v
    return path


def test_analyze_spillway_file(tmp_path):
    path = write_output(tmp_path / "spill.h5", spillway_particles(), SPILLWAY)
    res = analyze_file(path, out_dir=tmp_path / "out")
    assert res["analysis_kind"] == "stepped_spillway" and res["frames"] == [0, 1, 2]
    assert res["out_dir"] == str(tmp_path / "out")
    for key in ("critical_section", "upstream_head", "crest_free_surface", "crest_pressure",
                "steps", "inception_point", "energy_loss", "step_pressures", "cavitation",
                "flow_regime"):
        assert key in res, key
    on_disk = json.loads((tmp_path / "out" / "analysis.json").read_text())
    assert on_disk["steps"]["L"] == pytest.approx([math.hypot(0.1, 0.05) * k for k in range(1, 5)])
    assert set(on_disk["steps"]) >= {"d", "delta", "N", "alpha", "dH_Ho", "V_mean", "q"}
    assert on_disk["steps"]["d"] == pytest.approx([0.04] * 4, abs=DX / 2)
    # crest layer 0.05 m at u = 1 + 0.5 x between x = 0.15 and 0.2 m: q = 0.05 · 1.0875 (1 %)
    assert on_disk["critical_section"]["q"] == pytest.approx(0.05 * 1.0875, rel=0.01)
    assert on_disk["critical_section"]["x"] == pytest.approx(np.linspace(0.15, 0.2, 5))
    assert on_disk["upstream_head"]["h_o"] == pytest.approx(0.06, abs=DX / 2)
    assert len(on_disk["step_pressures"]) == 4
    st = on_disk["steps"]
    reached = np.array(st["delta"]) >= np.array(st["d"]) - DX  # within one spacing of d
    j = int(np.argmax(reached))
    assert 0 < j and st["L"][j - 1] < on_disk["inception_point"]["L_i"] <= st["L"][j]
    # the same reading on the equivalent depth d_eq, by hand from the step table.  In this
    # fixture d_eq (∫ c dy, 0.047 m) stands above the colour depth (0.040 m) and δ grows only
    # to 0.036 m, so δ never comes within one spacing of d_eq: no inception point on d_eq,
    # where the colour reading finds one at the second edge
    gap = np.array(st["delta"]) - np.array(st["d_eq"]) + DX
    assert np.all(gap < 0)
    assert on_disk["inception_point"]["L_i_equivalent_depth"] is None  # NaN in the JSON
    assert on_disk["inception_point"]["L_i"] is not None
    # with a wider tolerance (0.015 m) δ does reach d_eq, between the second and third edges:
    # step_edge_analysis's d_eq reading against the linear interpolation by hand
    out = read_output(path)
    steps, _ = step_edge_analysis(out.frames, out.geometry, Sampler(out.h, out.mass, out.rho0,
                                  out.kernel), out.dx, 0.1, tolerance=0.015)
    gap = np.array(steps["delta"]) - np.array(steps["d_eq"]) + 0.015
    j = int(np.argmax(gap >= 0))
    assert j == 2 and gap[1] < 0
    by_hand = steps["L"][1] - gap[1] * (steps["L"][2] - steps["L"][1]) / (gap[2] - gap[1])
    assert steps["L_i_eq"] == pytest.approx(by_hand, rel=1e-12)
    assert steps["L"][1] < steps["L_i_eq"] < steps["L"][2]
    assert on_disk["energy_loss"]["A"] > 0
    # the cavitation index with either reference velocity, from the gauge pressures by hand
    cav = on_disk["cavitation"]
    for suffix, v_o in (("", st["V_mean"]), ("_vmax", st["V_max"])):
        by_hand = [minimum_cavitation_index(
            [math.nan if v is None else v for v in sp["tread"]["p"] + sp["riser"]["p"]],
            v, cav["prototype_scale"]) for sp, v in zip(on_disk["step_pressures"], v_o)]
        assert cav[f"sigma_min_prototype_steps{suffix}"] == pytest.approx(by_hand, rel=1e-12)
        assert cav[f"sigma_min_prototype{suffix}"] == pytest.approx(min(by_hand), rel=1e-12)
    # N = 5 by construction; the thin first layer (δ ≈ 1.4h) is smoothed most, so the median
    assert np.median(on_disk["steps"]["N"]) == pytest.approx(5.0, rel=0.1)
    for name in ("free_surface.png", "depth_boundary_layer.png", "velocity_profiles.png",
                 "energy_loss.png", "step_pressures.png", "steps.csv", "profiles.csv",
                 "step_pressures.csv", "crest.csv"):
        f = tmp_path / "out" / name
        assert f.exists() and f.stat().st_size > 0, name
    assert (tmp_path / "out" / "free_surface.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_analyze_weir_and_tank_files(tmp_path, capsys):
    weir = dict(SPILLWAY, kind="weir", step_edges=[])
    path = write_output(tmp_path / "weir.h5", spillway_particles(), weir, kind="weir")
    res = analyze_file(path, frames=[-1])
    assert res["frames"] == [2] and "steps" not in res and "critical_section" in res
    # the 0.05 m crest layer is thinner than the 5h box: mean over its rows at z = 0.305..0.345
    assert res["crest_pressure"]["p"][10] == pytest.approx(RHO0 * 9.81 * (0.36 - 0.325), rel=1e-9)
    assert (tmp_path / "weir_analysis" / "crest_pressure.png").exists()
    # the laboratory crest's discharge: q (1 - 0.003 L/H_o)^1.5, by hand from the same run
    bl, H = res["crest_boundary_layer"], res["upstream_head"]["H_o"]
    f = (1.0 - 0.003 * 0.3 / H) ** 1.5  # the 0.3 m crest of SPILLWAY
    assert 0.9 < f < 1.0
    assert bl["factor"] == pytest.approx(f, rel=1e-12)
    assert bl["q"] == pytest.approx(res["critical_section"]["q"] * f, rel=1e-12)
    assert bl["simulated"] is False
    # a run with the wall function has its own crest layer: no correction on top
    wf = write_output(tmp_path / "weir_wf.h5", spillway_particles(), weir, kind="weir",
                      physics='wall_function = "log_law"\n')
    bl_wf = analyze_file(wf, frames=[-1], out_dir=tmp_path / "wf")["crest_boundary_layer"]
    assert bl_wf["simulated"] is True
    # (non-finite numbers are written as null in the report)
    assert all(v is None or math.isnan(v) for v in (bl_wf["factor"], bl_wf["q"]))
    # the CLI helpers: sphillway analyze OUT.h5 --frames=-2: --out DIR
    parser = add_analyze_arguments(argparse.ArgumentParser())
    args = parser.parse_args([str(path), "--frames=-2:", "--out", str(tmp_path / "cli")])
    assert run_analyze(args) == 0
    assert json.loads((tmp_path / "cli" / "analysis.json").read_text())["frames"] == [1, 2]
    assert capsys.readouterr().out.strip() == str(tmp_path / "cli")
    x, z = lattice(0.0, 0.5, 0.0, 0.3)
    tank = (x, z, 0 * x, 0 * x, RHO0 * 9.81 * (0.3 - z))
    res = analyze_file(write_output(tmp_path / "tank.h5", tank, None, kind="still_tank"),
                       out_dir=tmp_path / "t")
    assert res["analysis_kind"] == "tank"
    assert res["free_surface"]["z_colour"] == pytest.approx(0.3, abs=DX / 2)
    assert res["pressure_depth"]["hydrostatic_ratio"] == pytest.approx(1.0, rel=0.01)
    assert (tmp_path / "t" / "pressure_depth.png").exists()


def test_geometry_json_round_trip_and_errors():
    g = HydraulicGeometry.from_json(json.dumps(SPILLWAY))
    assert HydraulicGeometry.from_json(g.to_json()).to_json() == g.to_json()
    assert json.loads(g.to_json()) == SPILLWAY
    weir = HydraulicGeometry.from_json(dict(SPILLWAY, kind="weir", step_edges=[], h_s=None))
    assert math.isnan(HydraulicGeometry.from_json(weir.to_json()).h_s)
    assert g.crest_length == pytest.approx(0.3)
    assert g.roughness_height == pytest.approx(0.05 * math.cos(THETA))
    np.testing.assert_allclose(g.step_edge_distances, np.hypot(0.1, 0.05) * np.arange(1, 5))
    with pytest.raises(ValueError, match="kind"):
        HydraulicGeometry.from_json(dict(SPILLWAY, kind="ogee"))
    with pytest.raises(ValueError, match="upstream_x"):
        HydraulicGeometry.from_json({k: v for k, v in SPILLWAY.items() if k != "upstream_x"})


def test_select_frames():
    assert select_frames(8) == [3, 4, 5, 6, 7]
    assert select_frames(3) == [0, 1, 2]
    assert select_frames(8, slice(-2, None)) == [6, 7]
    assert select_frames(8, [0, -1]) == [0, 7]
    with pytest.raises(ValueError, match="out of range"):
        select_frames(4, [4])
