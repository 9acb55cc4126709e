"""The design-study aggregation (issue 8) on synthetic per-run results with known answers:
the power-law fits recover the exponents they were generated with, the energy-loss slope and
the cavitation-limit discharge come out as constructed, and a sweep folder of task JSONs
becomes the tables and charts (``sphillway study``)."""

import csv
import json
import math

import numpy as np
import pytest

from sphillway import hydraulics as hy
from sphillway import study
from sphillway.cli import main

NOISE = 0.02  # standard deviation of the log noise on L_i and δ (2 %)


def _records(seed=1, shapes=("horizontal", "inclined")):
    """Runs of a synthetic study: 3 slopes x 2 step heights x 3 discharges (x 3 inclinations),
    L_i from the 2013 study's fits and δ from its horizontal δ/L relation, each times
    exp(N(0, NOISE)); ΔH/H_o = 0.23 L/L_i (horizontal) or 0.244 L/L_i (inclined) + N(0, 0.005);
    N = 4.5 upstream of L/L_i = 0.5 and 5.5 beyond."""
    rng = np.random.default_rng(seed)
    recs = []
    for shape in shapes:
        incls = [0.0] if shape == "horizontal" else [6.0, 4.0, 3.0]
        for sl in (2.0, 2.5, 3.0):
            for inc in incls:
                for h_s in (0.06, 0.09):
                    for hc in (1.5, 2.0, 2.5):
                        th = math.atan(1 / sl)
                        vt = math.atan(1 / inc) if inc else 0.0
                        q = float(hy.critical_discharge(hc * h_s))
                        ks = h_s * math.cos(th)
                        if shape == "horizontal":
                            L_i = float(hy.inception_length_study_horizontal(q, th, h_s))
                            A = 0.23
                        else:
                            L_i = float(hy.inception_length_study_inclined(q, th, h_s, vt))
                            A = 0.244
                        L_i *= math.exp(rng.normal(0.0, NOISE))
                        L = np.arange(1, 13) * math.hypot(h_s, sl * h_s)
                        delta = (L * 0.218 * (L / ks) ** -0.332 * hc ** -0.028
                                 * math.sin(th) ** 0.557 * np.exp(rng.normal(0, NOISE, L.size)))
                        recs.append({
                            "task": f"{shape}-{sl}-{inc}-{h_s}-{hc}", "case_id": f"C{sl}-{inc}",
                            "group": 1, "step_shape": shape, "slope_H": sl, "incl_H": inc,
                            "theta": th, "step_inclination": vt, "h_s": h_s, "dx": 0.01,
                            "q": q, "q_target": q, "L_i": L_i, "d_i": math.nan, "A": A,
                            "steps": {"L": L, "d": 2.0 * delta, "delta": delta,
                                      "N": np.where(L / L_i < 0.5, 4.5, 5.5),
                                      "dH_Ho": A * L / L_i + rng.normal(0, 0.005, L.size)},
                            "sigma_min_prototype": math.nan, "prototype_scale": 12.0})
    return recs


def _within(fit, name, true, tol):
    """``|fitted - true| <= tol`` and within 4 standard errors."""
    got = fit["exponents"][name]
    se = fit["exponents_se"][name]
    assert abs(got - true) <= tol, (name, got, true, tol)
    assert abs(got - true) <= 4 * se + 1e-12, (name, got, true, se)


def test_inception_fits_recover_the_generating_exponents():
    fits = study.inception_fits(_records())
    h, i = fits["horizontal"], fits["inclined"]
    assert h["n"] == 18 and i["n"] == 54
    # reference: 4.495 F*^0.867 (sin θ)^-0.283 (horizontal); 3.79 F*^0.83 (sin θ)^-0.1
    # (sin ϑ)^-0.16 (inclined), 2 % noise; tolerances 0.03 on F*, 0.12 on sin θ (three slopes
    # only, sin θ from 0.32 to 0.45), 0.05 on sin ϑ, 10 % on the coefficient
    _within(h, "F_star", 0.867, 0.03)
    _within(h, "sin_theta", -0.283, 0.12)
    assert h["a"] == pytest.approx(4.495, rel=0.10)
    _within(i, "F_star", 0.83, 0.03)
    _within(i, "sin_theta", -0.1, 0.12)
    _within(i, "sin_inclination", -0.16, 0.05)
    assert i["a"] == pytest.approx(3.79, rel=0.10)
    assert h["reference"] == study.STUDY_FITS["inception_horizontal"]
    assert h["r2"] > 0.99


def test_boundary_layer_fit_recovers_the_generating_exponents():
    fit = study.boundary_layer_fits(_records(shapes=("horizontal",)))["horizontal"]
    assert fit["n"] == 18 * 12  # every edge: δ < d by construction
    # reference 0.218 (L/K_s)^-0.332 (h_c/h_s)^-0.028 (sin θ)^0.557, 2 % noise
    _within(fit, "L_over_Ks", -0.332, 0.01)
    _within(fit, "hc_over_hs", -0.028, 0.03)
    _within(fit, "sin_theta", 0.557, 0.05)
    assert fit["a"] == pytest.approx(0.218, rel=0.05)


def test_energy_loss_slope_per_shape():
    en = study.energy_loss_fits(_records())
    # reference A = 0.23 / 0.244 with N(0, 0.005) noise on ΔH/H_o: within 0.005 and 4 SE
    for shape, A in (("horizontal", 0.23), ("inclined", 0.244)):
        assert en[shape]["A"] == pytest.approx(A, abs=0.005)
        assert abs(en[shape]["A"] - A) <= 4 * en[shape]["A_se"]


def test_power_law_n_by_position():
    nn = study.power_law_n_by_position(_records(shapes=("horizontal",)))["horizontal"]
    bins = {(b["lo"], b["hi"]): b for b in nn["bins"]}
    # N = 4.5 below L/L_i = 0.5 and 5.5 above, exactly
    assert bins[(0.0, 0.25)]["mean"] == pytest.approx(4.5, abs=1e-12)
    assert bins[(0.5, 0.75)]["mean"] == pytest.approx(5.5, abs=1e-12)
    assert nn["all"]["min"] == 4.5 and nn["all"]["max"] == 5.5


def test_fit_leaves_out_a_regressor_that_does_not_vary():
    f = study.fit_power_law([1.0, 2.0, 4.0, 8.0], {"x": [1.0, 2.0, 4.0, 8.0],
                                                   "s": [0.5, 0.5, 0.5, 0.5]})
    assert f["dropped"] == ["s"] and f["exponents"]["x"] == pytest.approx(1.0, abs=1e-12)
    assert f["a"] == pytest.approx(1.0, abs=1e-12)
    f = study.fit_power_law([1.0, 2.0], {"x": [1.0, 2.0]})
    assert math.isnan(f["a"]) and "2 usable points" in f["reason"]


def test_fit_leaves_out_a_regressor_collinear_with_an_earlier_one():
    """Group 2's inclined steps are tilted at the chute slope, so sin ϑ = sin θ on every run:
    the second is dropped, and y = 2 F^0.5 s^-1 is recovered exactly from F and s."""
    F = np.array([1.0, 2.0, 4.0, 8.0, 3.0, 5.0])
    s_ = np.array([0.45, 0.45, 0.32, 0.32, 0.45, 0.32])
    y = 2.0 * F ** 0.5 / s_
    f = study.fit_power_law(y, {"F": F, "s": s_, "s_incl": s_.copy()})
    assert f["dropped"] == ["s_incl"]
    assert f["a"] == pytest.approx(2.0, rel=1e-10)
    assert f["exponents"]["F"] == pytest.approx(0.5, abs=1e-10)
    assert f["exponents"]["s"] == pytest.approx(-1.0, abs=1e-10)


def _group2(case, shape, incl, h_s, slope, q, sigma):
    th = math.atan(1 / slope)
    return [{"task": f"{case}-{k}", "case_id": case, "group": 2, "step_shape": shape,
             "slope_H": slope, "incl_H": incl, "theta": th,
             "step_inclination": math.atan(1 / incl) if incl else 0.0, "h_s": h_s, "dx": 0.01,
             "q": qq, "q_target": qq, "L_i": math.nan, "d_i": math.nan, "A": math.nan,
             "steps": {k2: np.zeros(0) for k2 in ("L", "d", "delta", "N", "dH_Ho")},
             "sigma_min_prototype": s, "prototype_scale": 12.0}
            for k, (qq, s) in enumerate(zip(q, sigma))]


def test_cavitation_limit_discharge_table():
    # σ = 1.2 - q: crosses 0.6 at q = 0.6 m²/s between the runs at 0.5 and 0.7 (interpolated);
    # σ = 1.5 - q: the runs at 0.5 ... 0.7 stay above, the line reaches 0.6 at q = 0.9
    # (extrapolated); prototype q = q λ^1.5, λ = 12
    recs = (_group2("G2-H05-2.0", "horizontal", 0.0, 0.05, 2.0, [0.5, 0.6, 0.7],
                    [0.7, 0.6 + 1e-12, 0.5])
            + _group2("G2-I075-3.0-3", "inclined", 3.0, 0.075, 3.0, [0.5, 0.6, 0.7],
                      [1.0, 0.9, 0.8]))
    # σ already below 0.6 at the smallest q, above it in between: the limit lies below the runs
    recs += _group2("G2-H05-3.0", "horizontal", 0.0, 0.05, 3.0, [0.5, 0.6, 0.7],
                    [0.59, 0.67, 0.59])
    rows = {r["case_id"]: r for r in study.cavitation_table(recs)}
    h, i = rows["G2-H05-2.0"], rows["G2-I075-3.0-3"]
    below = rows["G2-H05-3.0"]
    assert below["method"] == "below_range" and math.isnan(below["q_model_m2s"])
    assert below["note"] == "σ not monotonic in q" and h["note"] == ""
    assert h["method"] == "interpolated"
    assert h["q_model_m2s"] == pytest.approx(0.6, abs=1e-9)
    assert h["q_prototype_m2s"] == pytest.approx(0.6 * 12 ** 1.5, rel=1e-9)
    assert h["q_prototype_study_m2s"] == 25.0 and h["q_model_study_m2s"] == 0.607
    assert i["method"] == "extrapolated"
    assert i["q_model_m2s"] == pytest.approx(0.9, abs=1e-9)
    assert i["q_prototype_study_m2s"] == 39.0  # inclined 1V:3H, h_s = 0.9 m prototype
    # the design columns take no extrapolation: the bracketed limit itself, the largest run
    # as a lower bound where σ stays above 0.6, nothing where it is below at the smallest run
    assert h["safe_bound"] == "limit" and h["q_safe_model_m2s"] == h["q_model_m2s"]
    assert h["safe_ratio_to_study"] == pytest.approx(0.6 * 12 ** 1.5 / 25.0, rel=1e-9)
    assert i["safe_bound"] == "at_least" and i["q_safe_model_m2s"] == 0.7
    assert i["q_safe_prototype_m2s"] == pytest.approx(0.7 * 12 ** 1.5, rel=1e-9)
    assert i["safe_ratio_to_study"] == pytest.approx(0.7 * 12 ** 1.5 / 39.0, rel=1e-9)
    assert below["safe_bound"] == "below_runs" and math.isnan(below["q_safe_model_m2s"])
    # the printed design table: 0.6, 0.7 and 0.5 m²/s x 12^1.5 = 24.9, 29.1 and 20.8 m²/s
    lines = study.design_table_text([h, i, below]).splitlines()
    assert lines[1].split() == ["G2-H05-2.0", "=", "24.9", "25.0", "=", "1.00", "3,",
                                "20.8-29.1"]
    assert lines[2].split()[:6] == ["G2-I075-3.0-3", ">=", "29.1", "39.0", ">=", "0.75"]
    assert lines[3].split()[:4] == ["G2-H05-3.0", "<", "20.8", "29.5"]


def test_cavitation_table_lower_bound_where_sigma_levels_off(tmp_path):
    # σ above 0.6 at every run and rising at the top (no falling straight line, method
    # "none"): the limit still lies beyond the largest run, 0.8 m²/s
    recs = _group2("G2-H075-2.0", "horizontal", 0.0, 0.075, 2.0, [0.6, 0.7, 0.8],
                   [0.70, 0.66, 0.75])
    row = study.cavitation_table(recs)[0]
    assert row["method"] == "none" and math.isnan(row["q_model_m2s"])
    assert row["safe_bound"] == "at_least" and row["q_safe_model_m2s"] == 0.8
    assert row["safe_ratio_to_study"] == pytest.approx(0.8 * 12 ** 1.5 / 31.0, rel=1e-9)
    # the printed runs' range ends on the bound itself: q = 1.5646 m²/s is 65.04 m²/s at
    # prototype scale, which a run list rounded to 4 digits (1.565) would print as 65.1
    fine = study.cavitation_table(_group2("G2-H075-2.0", "horizontal", 0.0, 0.075, 2.0,
                                          [1.2818, 1.5646], [0.70, 0.67]))
    line = study.design_table_text(fine).splitlines()[1].split()
    assert line[1:3] == [">=", "65.0"] and line[-1] == "53.3-65.0"
    # a single run is no basis for a bound
    one = study.cavitation_table(recs[:1])[0]
    assert one["safe_bound"] == "" and math.isnan(one["q_safe_model_m2s"])
    # the design chart is drawn from the table, and the CSV carries the design columns
    study.aggregate(tmp_path, tmp_path / "study", records=recs)
    assert (tmp_path / "study" / "cavitation_design.png").is_file()
    assert (tmp_path / "study" / "cavitation_design_vmax.png").is_file()
    with open(tmp_path / "study" / "cavitation_table.csv") as fh:
        row = next(csv.DictReader(fh))
    assert (row["safe_bound"], float(row["q_safe_model_m2s"])) == ("at_least", 0.8)


def test_cavitation_table_with_the_maximum_velocity_as_reference():
    # the same runs with σ_min taken at V_o = V_max: the table reads the other key
    recs = _group2("G2-H05-2.0", "horizontal", 0.0, 0.05, 2.0, [0.5, 0.6, 0.7],
                   [1.0, 0.9, 0.8])
    for r, s in zip(recs, [0.7, 0.6 + 1e-12, 0.5]):
        r["sigma_min_prototype_vmax"] = s
    mean = study.cavitation_table(recs)[0]
    vmax = study.cavitation_table(recs, reference_velocity="max")[0]
    assert mean["method"] == "extrapolated" and mean["q_model_m2s"] == pytest.approx(0.9)
    assert vmax["method"] == "interpolated" and vmax["q_model_m2s"] == pytest.approx(0.6)
    assert (mean["reference_velocity"], vmax["reference_velocity"]) == ("mean", "max")
    with pytest.raises(ValueError, match="reference_velocity"):
        study.cavitation_table(recs, reference_velocity="median")


def test_sigma_with_maximum_velocity_recovered_from_an_older_task_json():
    # per step edge every gauge shares V_o, so σ(V_max) = σ(V_mean) (V_mean/V_max)²; by hand:
    # step 1: 1.2 (2/2.5)² = 0.768, step 2: 0.9 (3/3.2)² = 0.791, step 3 dry (NaN)
    res = {"status": "done", "parameters": {"h_s": 0.05, "theta": 0.4636},
           "analysis": {"analysis_kind": "stepped_spillway",
                        "steps": {"V_mean": [2.0, 3.0, None], "V_max": [2.5, 3.2, None]},
                        "cavitation": {"sigma_min_prototype": 0.9,
                                       "sigma_min_prototype_steps": [1.2, 0.9, None]}}}
    rec = study.record_from_result(res)
    assert rec["sigma_min_prototype_vmax"] == pytest.approx(0.768, rel=1e-12)
    # written by the analysis: taken as it is
    res["analysis"]["cavitation"]["sigma_min_prototype_vmax"] = 0.5
    assert study.record_from_result(res)["sigma_min_prototype_vmax"] == 0.5


def _task_json(rec):
    """A task JSON as sphillway.sweep.run_task writes it, from a synthetic record."""
    st = {k: v.tolist() for k, v in rec["steps"].items()}
    return {"task": rec["task"], "status": "done", "message": "",
            "parameters": {"case_id": rec["case_id"], "group": rec["group"],
                           "step_shape": rec["step_shape"], "slope_H": rec["slope_H"],
                           "incl_H": rec["incl_H"], "h_s": rec["h_s"], "theta": rec["theta"],
                           "step_inclination": rec["step_inclination"], "dx": rec["dx"],
                           "q_target": rec["q"]},
            "analysis": {"analysis_kind": "stepped_spillway",
                         "critical_section": {"q": rec["q"]},
                         "inception_point": {"L_i": rec["L_i"], "d_i": None},
                         "energy_loss": {"A": rec["A"]}, "steps": st,
                         "cavitation": {"sigma_min_prototype": 1.0, "prototype_scale": 12.0}}}


def test_study_command_on_a_folder_of_task_jsons(tmp_path):
    recs = _records(shapes=("horizontal",))
    for r in recs:
        (tmp_path / f"{r['task']}.json").write_text(json.dumps(_task_json(r)))
    (tmp_path / "failed.json").write_text(json.dumps({"task": "failed", "status": "failed"}))
    assert main(["study", str(tmp_path), "-q"]) == 0
    d = tmp_path / "study"
    res = json.loads((d / "study.json").read_text())
    assert res["n_results"] == 18  # the failed task is left out
    # the same fit as from the records directly (JSON round trip)
    direct = study.inception_fits(recs)["horizontal"]
    assert res["inception"]["horizontal"]["exponents"]["F_star"] == pytest.approx(
        direct["exponents"]["F_star"], rel=1e-12)
    for name in ("runs.csv", "fits.csv", "cavitation_table.csv", "cavitation_table_vmax.csv",
                 "inception.png",
                 "boundary_layer.png", "energy_loss.png", "power_law_N.png", "cavitation.png"):
        assert (d / name).is_file(), name
    with open(d / "fits.csv") as fh:
        rows = list(csv.DictReader(fh))
    f_star = [r for r in rows if r["relation"].startswith("inception") and r["term"] == "F_star"
              and r["step_shape"] == "horizontal"][0]
    assert float(f_star["study"]) == 0.867 and abs(float(f_star["ours"]) - 0.867) < 0.03
    # the literature comparison: generated from the study's own fit, so it deviates ~0 from it
    lit = res["literature"]["horizontal"]["study_horizontal"]
    assert abs(lit["mean_log_ratio"]) < 0.02 and lit["n"] == 18
    assert main(["sweep", "--aggregate", str(tmp_path), "--out", str(tmp_path / "again"),
                 "-q"]) == 0
    assert (tmp_path / "again" / "study.json").is_file()
