"""The validation helpers without running a simulation: data, interpolation, case building."""

import math

import numpy as np
import pytest

import sphillway
from sphillway.geometry import build_layout
from sphillway.validation import SCHEMES, hager_schwalt as hs, meireles_matos as mm

G = 9.81


def test_hager_schwalt_data_and_log_log_interpolation():
    """q_exp(H_o) passes through Hager & Schwalt's six points and is a power law between
    neighbours (straight in log-log); the study's errors are all negative (SPEC §5)."""
    H, q, study = hs.measured()
    assert len(H) == 6 and np.all(np.diff(H) > 0)
    assert np.allclose(hs.experimental_discharge(H), q, rtol=1e-12)
    Hm = math.sqrt(H[2] * H[3])  # geometric midpoint: log-log midpoint of q
    assert hs.experimental_discharge(Hm) == pytest.approx(math.sqrt(q[2] * q[3]), rel=1e-12)
    # beyond the range: the end segments extended
    b = math.log(q[1] / q[0]) / math.log(H[1] / H[0])
    assert hs.experimental_discharge(H[0] / 2) == pytest.approx(q[0] * 0.5 ** b, rel=1e-12)
    assert set(study) == {0.003, 0.005, 0.0075, 0.01}
    assert np.all(study[0.01] < 0) and study[0.01].min() == pytest.approx(-12.81)


def test_boundary_layer_error_takes_the_crest_layer_off_the_simulated_discharge():
    """By hand at the lowest head, f = (1 - 0.003 x 0.5/0.0607)^1.5 = 0.96316: a free-slip q
    equal to the measured one reads f - 1 = -3.68 % with the layer, and one that exceeds it
    by exactly 1/f (+3.82 %, the dx = 0.003 m run's size) reads 0."""
    H = 0.0607
    f = (1.0 - 0.003 * 0.5 / H) ** 1.5
    q_exp = hs.experimental_discharge(H)
    assert hs.boundary_layer_error(q_exp, H) == pytest.approx(-0.036838, abs=1e-6)
    assert hs.boundary_layer_error(q_exp, H) == pytest.approx(f - 1.0, rel=1e-12)
    assert hs.boundary_layer_error(q_exp / f, H) == pytest.approx(0.0, abs=1e-14)
    # no usable head (a failed run's NaN, or a head below the layer): NaN, not an exception
    assert math.isnan(hs.boundary_layer_error(q_exp, math.nan))
    assert math.isnan(hs.boundary_layer_error(q_exp, 0.001))


def test_volume_discharge_error_of_a_draining_run():
    """ε_V = Σ q Δt / Σ q_exp(H) Δt - 1 over the frames with the head in the measured range.
    References: a discharge (1 + e) q_exp(H) gives e to round-off whatever H does; frames
    outside the band do not count; a discharge that lags a seiche of the head by a quarter
    period, over whole periods, reads 0 by volume (it is the law's own series, shifted),
    where the mean of the frames' errors reads +0.5 % and 0.5 s window means are off by up
    to 14 % (computed here by brute force)."""
    t = np.arange(0.0, 20.0, 0.05)
    period, lag = 2.5, 0.625
    H = 0.15 + 0.01 * np.sin(2 * np.pi * t / period)
    q = 1.07 * hs.experimental_discharge(H)
    H_start = np.where(t < 1.0, 0.30, H)  # the first frames above the measured range
    q_start = np.where(t < 1.0, 10.0, q)
    res = hs.volume_discharge_error(t, q_start, H_start)
    assert res["error"] == pytest.approx(0.07, abs=1e-12)
    assert res["frames"] == int(np.sum(t >= 1.0 - 1e-9)) and res["t_first"] == pytest.approx(1.0)
    assert (res["H_lo"], res["H_hi"]) == (pytest.approx(0.0607), pytest.approx(0.2047))
    # a band no frame reaches
    none = hs.volume_discharge_error(t, q, H, H_lo=0.17)
    assert none["frames"] == 0 and math.isnan(none["error"])
    # a lagging discharge: window errors swing, the volume error does not
    q_lag = hs.experimental_discharge(0.15 + 0.01 * np.sin(2 * np.pi * (t - lag) / period))
    ev = hs.volume_discharge_error(t, q_lag, H)["error"]
    assert abs(ev) < 1e-3
    assert np.mean(q_lag / hs.experimental_discharge(H)) - 1 > 0.004
    win = np.floor(t / 0.5)
    errs = [np.mean(q_lag[win == b]) / hs.experimental_discharge(np.mean(H[win == b])) - 1
            for b in np.unique(win)]
    assert max(abs(e) for e in errs) > 0.1


def test_approach_level_solves_the_total_head():
    for H, q in zip(*hs.measured()[:2]):
        h = hs.approach_level(q, H)
        v = q / (hs.WEIR_HEIGHT + h)
        assert h + v * v / (2 * G) == pytest.approx(H, rel=1e-12) and h < H


@pytest.mark.parametrize("control", ["level", "discharge"])
def test_weir_case_holds_the_measured_level(control, tmp_path):
    H = 0.1392
    case = hs.weir_case(H, 0.01, control=control, path=tmp_path / "w.h5")
    g = case.geometry
    h_o = hs.approach_level(hs.experimental_discharge(H), H)
    assert g["upstream"] == "inflow" and g["inflow_control"] == control
    assert g["initial_head"] == pytest.approx(h_o)
    if control == "level":
        assert g["inflow_head"] == pytest.approx(h_o) and g["inflow_q"] == 0
    else:
        assert g["inflow_q"] == pytest.approx(0.07518) and g["inflow_level"] == pytest.approx(h_o)
    assert g["reach_length"] >= hs.UPSTREAM_SECTION * H + 0.4 - 1e-12
    assert case.physics["density_filter"] == "delta_fourtakas"  # the default scheme
    sim = sphillway.Simulation(case)
    # the upstream section lies in the reach, 0.4 m (less the rounding of the reach to whole
    # dx) or more past the inflow buffer
    assert sim.open_boundaries.x_in + 0.4 - 0.01 <= hs.upstream_section(H) < 0


@pytest.mark.parametrize("name", sorted(SCHEMES))
def test_every_scheme_makes_a_valid_case(name, tmp_path):
    hs.weir_case(0.0607, 0.02, name, path=tmp_path / "w.h5")


def test_meireles_matos_data_and_case(tmp_path):
    rows = mm.measured()
    assert [r["hc_over_hs"] for r in rows] == [1.27, 1.44, 1.59, 1.74]
    theta = math.atan(0.5)
    for r in rows:  # the CSV's d_i, L_i are the relations of Meireles & Matos at q_exp
        q = r["q_exp_m2s"]
        assert sphillway.hydraulics.inception_length_meireles_matos_2009(q, theta, 0.05) == \
            pytest.approx(r["L_i_exp_m"], rel=0.02)
        assert sphillway.hydraulics.inception_depth_meireles_matos_2009(q, theta, 0.05) == \
            pytest.approx(r["d_i_exp_m"], rel=0.02)
    case = mm.spillway_case(0.05, 0.01, path=tmp_path / "s.h5")
    assert case.geometry["inflow_control"] == "level" and case.geometry["apron_length"] == 0.1
    # the spillway runs the weir's validation scheme: the log-law wall function on the
    # repulsive walls (thirty-eighth session), δ-SPH Fourtakas, no XSPH
    assert case.physics == hs.weir_case(0.0607, 0.02).physics
    assert (case.physics["wall_function"], case.physics["density_filter"],
            case.physics["xsph"]) == ("log_law", "delta_fourtakas", 0.0)
    sim = sphillway.Simulation(case)
    assert sim.layout.hydraulic["kind"] == "stepped_spillway"


def test_spillway_case_geometry_overrides(tmp_path):
    """``geometry`` keys replace the preset's (the crest-corner radius, which the sources do
    not give) and are checked when the layout is built, before any run; the round nose ends
    at x = r: the wall's vertices on the crest line start there."""
    default = mm.spillway_case(0.05, 0.01, path=tmp_path / "a.h5")
    case = mm.spillway_case(0.05, 0.01, path=tmp_path / "b.h5", geometry={"corner_radius": 0.1})
    assert default.geometry["corner_radius"] == 0.05 and case.geometry["corner_radius"] == 0.1
    for c, r in ((default, 0.05), (case, 0.1)):
        verts = np.array(build_layout(c).walls[0])
        on_crest = verts[np.isclose(verts[:, 1], 0.5) & (verts[:, 0] > -1e-9)
                         & (verts[:, 0] < 0.5 - 1e-9)]
        assert on_crest[:, 0].min() == pytest.approx(r, abs=1e-12)
    with pytest.raises(sphillway.CaseError, match="corner_radius"):
        build_layout(mm.spillway_case(0.05, 0.01, geometry={"corner_radius": 0.6}))


def test_write_csv_keeps_every_column_of_ragged_rows(tmp_path):
    """A sweep whose first run stopped early has a shorter row than the runs after it: the
    CSV gets the union of the columns in first-seen order, the missing cells and non-finite
    numbers empty, floats with six significant digits."""
    import csv

    from sphillway.validation.common import write_csv
    rows = [{"variant": "a", "failed": True, "steps": 10},
            {"variant": "b", "failed": False, "steps": 20, "q": 0.0836123456, "L_i": math.nan}]
    path = write_csv(tmp_path / "t.csv", rows)
    with open(path, newline="") as fh:
        got = list(csv.reader(fh))
    assert got == [["variant", "failed", "steps", "q", "L_i"],
                   ["a", "True", "10", "", ""],
                   ["b", "False", "20", "0.0836123", ""]]


def test_remove_run_files_deletes_the_output_its_sidecar_and_checkpoint_only(tmp_path):
    """The benchmarks keep a run's JSON and CSV and drop its HDF5 output, XDMF sidecar and
    checkpoint; another run's files and the JSON beside it stay, and a missing file is no
    error (a run that never checkpointed)."""
    from sphillway.validation.common import remove_run_files
    names = ["weir.h5", "weir.xdmf", "weir.ckpt.h5", "weir.json", "weir2.h5", "weir2.ckpt.h5"]
    for n in names:
        (tmp_path / n).write_text("x")
    remove_run_files(tmp_path / "weir.h5")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["weir.json", "weir2.ckpt.h5", "weir2.h5"]
    remove_run_files(tmp_path / "weir.h5")  # nothing left to remove
    remove_run_files(tmp_path / "weir2.h5")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["weir.json"]
