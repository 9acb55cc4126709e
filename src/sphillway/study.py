"""The design study from our own runs (issue 8): regressions, tables and design charts.

:func:`aggregate` reads the task JSONs of a sweep folder (:mod:`sphillway.sweep`), keeps the
finished stepped-spillway runs and writes, in ``<folder>/study/``:

* ``runs.csv``: one row per run (case, ``q``, ``F*``, ``h_c/h_s``, ``L_i``, ``d_i``, ``A``,
  ``σ_min``);
* ``fits.csv`` and ``study.json``: the power-law fits, each with its coefficients, their
  standard errors, ``n`` and ``R²``, beside the 2013 study's coefficients (SPEC §4):
  ``L_i/K_s = a F*^b (sin θ)^c`` for horizontal steps (study ``4.495 F*^0.867 / sin^0.283 θ``)
  and ``L_i/K_s = a F*^b (sin θ)^c (sin ϑ)^e`` for inclined steps (study
  ``3.79 F*^0.83 / (sin^0.1 θ sin^0.16 ϑ)``); ``δ/L = a (L/K_s)^b (h_c/h_s)^c (sin θ)^d``
  (``× (sin ϑ)^e`` inclined) at the step edges upstream of inception; ``ΔH/H_o = A L/L_i``
  per step shape; the power-law exponent ``N`` by position ``L/L_i``; the mean log deviation
  of our ``L_i`` from each literature relation;
* ``cavitation_table.csv``: for the group-2 cases, the model discharge at which the minimum
  cavitation index at prototype scale reaches ``σ = 0.6`` and its prototype value
  ``q λ^1.5`` (``λ = 12``) beside ``data/thesis_cavitation.csv``, with the mean velocity
  ``q/d`` of each step edge as the index's reference velocity; ``cavitation_table_vmax.csv``
  the same with the step-edge profile's ``V_max`` (the study does not say which it used).
  Both also give the *safe* discharge the runs show without extrapolation: the limit where
  two runs bracket it, else the largest run as a lower bound (``safe_bound``);
* the design charts ``inception.png``, ``boundary_layer.png``, ``energy_loss.png``,
  ``power_law_N.png``, ``cavitation.png``, ``cavitation_design.png`` (the safe prototype
  discharge of every group-2 case beside the study's; matplotlib, Agg) and
  ``cavitation_design_vmax.png`` (the same with ``V_max`` as reference velocity).

Fits are least squares in log space (:func:`sphillway.hydraulics.power_law_regression`); a
regressor that does not vary among the points (e.g. one chute slope only) is left out and the
fit says so.  The functions below work on *records*, plain dicts of one run each
(:func:`records_from_folder`), so that they can be fed synthetic results.  SI units.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from . import hydraulics as hy
from .datasets import read_table

__all__ = ["STUDY_FITS", "records_from_folder", "results_from_folder", "fit_power_law",
           "inception_fits", "boundary_layer_fits", "energy_loss_fits", "power_law_n_by_position",
           "literature_comparison", "cavitation_table", "aggregate", "STUDY_CAVITATION_SCALE",
           "record_from_result", "predict", "study_cavitation", "N_BINS", "REFERENCE_VELOCITIES",
           "design_table_text"]

#: the 2013 study's fits (SPEC §4): coefficient and exponents by regressor name
STUDY_FITS = {
    "inception_horizontal": {"a": 4.495, "F_star": 0.867, "sin_theta": -0.283},
    "inception_inclined": {"a": 3.79, "F_star": 0.83, "sin_theta": -0.1, "sin_inclination": -0.16},
    "boundary_layer_horizontal": {"a": 0.218, "L_over_Ks": -0.332, "hc_over_hs": -0.028,
                                  "sin_theta": 0.557},
    "boundary_layer_inclined": {"a": 0.269, "L_over_Ks": -0.321, "hc_over_hs": -0.032,
                                "sin_theta": 0.464, "sin_inclination": 0.161},
}
#: length ratio of the study's prototype (data/thesis_cavitation.csv)
STUDY_CAVITATION_SCALE = 12.0
SHAPES = ("horizontal", "inclined")


# --- records --------------------------------------------------------------------------------

def _f(v):
    return math.nan if v is None else float(v)


def _arr(v):
    return np.array([_f(x) for x in (v or [])], dtype=float)


def record_from_result(res: dict) -> dict | None:
    """A study record from one task JSON (:func:`sphillway.sweep.run_task`), or ``None`` if it
    is not a finished stepped-spillway run."""
    a = res.get("analysis") or {}
    if res.get("status") != "done" or a.get("analysis_kind") != "stepped_spillway":
        return None
    p = res.get("parameters", {})
    if "h_s" not in p or "theta" not in p:
        return None
    st = a.get("steps", {})
    cav = a.get("cavitation", {})
    return {
        "task": res.get("task", ""), "case_id": p.get("case_id", ""),
        "group": p.get("group", 0), "step_shape": p.get("step_shape", "horizontal"),
        "slope_H": _f(p.get("slope_H")), "incl_H": _f(p.get("incl_H", 0.0)),
        "theta": _f(p["theta"]), "step_inclination": _f(p.get("step_inclination", 0.0)),
        "h_s": _f(p["h_s"]), "dx": _f(p.get("dx")),
        "q": _f((a.get("critical_section") or {}).get("q")),
        "q_target": _f(p.get("q_target")),
        "L_i": _f((a.get("inception_point") or {}).get("L_i")),
        "d_i": _f((a.get("inception_point") or {}).get("d_i")),
        "A": _f((a.get("energy_loss") or {}).get("A")),
        "steps": {k: _arr(st.get(k)) for k in ("L", "d", "delta", "N", "dH_Ho")},
        "sigma_min_prototype": _f(cav.get("sigma_min_prototype")),
        "sigma_min_prototype_vmax": _sigma_vmax(cav, st),
        "prototype_scale": _f(cav.get("prototype_scale", STUDY_CAVITATION_SCALE)),
    }


def _sigma_vmax(cav, steps):
    """``σ_min`` at prototype scale with the profile's ``V_max`` as reference velocity.

    Written by the analysis since the eleventh session; for an older task JSON it is
    recovered exactly from the per-step minima with ``V_mean``: at one step edge every gauge
    shares the reference velocity, so ``σ`` scales by ``(V_mean/V_max)²`` (the same ratio at
    model and prototype scale)."""
    if "sigma_min_prototype_vmax" in cav:
        return _f(cav["sigma_min_prototype_vmax"])
    s = _arr(cav.get("sigma_min_prototype_steps"))
    vm, vx = _arr(steps.get("V_mean")), _arr(steps.get("V_max"))
    if s.size == 0 or s.size != vm.size or s.size != vx.size:
        return math.nan
    with np.errstate(invalid="ignore", divide="ignore"):
        r = s * (vm / vx) ** 2
    return float(np.nanmin(r)) if np.isfinite(r).any() else math.nan


def results_from_folder(folder):
    """The task JSONs in ``folder`` as dicts, sorted by name (``sweep.json``, unreadable files
    and JSONs that are not objects are skipped); finished or not."""
    for p in sorted(Path(folder).glob("*.json")):
        if p.name == "sweep.json":
            continue
        try:
            res = json.loads(p.read_text())
        except (OSError, ValueError):
            continue
        if isinstance(res, dict):
            yield res


def records_from_folder(folder) -> list[dict]:
    """Study records of the finished stepped-spillway task JSONs in ``folder`` (sorted by
    name; ``sweep.json`` and unreadable files are ignored)."""
    records = (record_from_result(res) for res in results_from_folder(folder))
    return [rec for rec in records if rec is not None]


def _derived(r):
    """``K_s``, ``F*``, ``h_c/h_s`` of a record (from its crest discharge ``q``)."""
    ks = r["h_s"] * math.cos(r["theta"])
    q = r["q"]
    if not (q > 0):
        return ks, math.nan, math.nan
    return ks, float(hy.roughness_froude(q, r["theta"], r["h_s"])), \
        float(hy.critical_depth(q)) / r["h_s"]


# --- fits -----------------------------------------------------------------------------------

def fit_power_law(y, regressors: dict, reference: dict | None = None) -> dict:
    """Least-squares fit of ``y = a Π x_k^b_k`` in log space over the finite, positive points.

    ``regressors``: name -> array.  A regressor with no spread among the points (relative
    range below 1e-6), or whose logarithm is a linear combination of the earlier ones' (e.g.
    ``sin ϑ = sin θ`` when every inclined step is tilted at the chute slope, as in group 2),
    is left out and listed under ``dropped``; so are the last ones if the points are too few
    (``n`` must exceed the number of regressors + 1).  Returns ``a``,
    ``a_se`` (``a`` times the standard error of ``ln a``), ``log_a_se``, ``exponents`` and
    ``exponents_se`` (name -> value), ``n``, ``r2``, ``rms_log`` (RMS of the log residuals),
    ``dropped`` and ``reference`` (the given reference coefficients, e.g. the study's);
    ``a`` is NaN with ``reason`` when no fit is possible."""
    y = np.asarray(y, dtype=float)
    names = list(regressors)
    X = {k: np.asarray(v, dtype=float) for k, v in regressors.items()}
    ok = np.isfinite(y) & (y > 0)
    for k in names:
        ok &= np.isfinite(X[k]) & (X[k] > 0)
    out = {"a": math.nan, "a_se": math.nan, "log_a_se": math.nan, "exponents": {},
           "exponents_se": {}, "n": int(ok.sum()), "r2": math.nan, "rms_log": math.nan,
           "dropped": [], "reference": dict(reference or {}), "reason": ""}
    used = []
    for k in names:
        v = X[k][ok]
        if not (v.size and (v.max() - v.min()) > 1e-6 * abs(v.max())):
            out["dropped"].append(k)
            continue
        design = np.column_stack([np.ones(v.size)] + [np.log(X[j][ok]) for j in used + [k]])
        design -= design.mean(axis=0) * (np.arange(design.shape[1]) > 0)  # centred columns
        sv = np.linalg.svd(design, compute_uv=False)
        if sv[-1] > 1e-9 * sv[0]:
            used.append(k)
        else:
            out["dropped"].append(k)
    while used and out["n"] <= len(used) + 1:
        out["dropped"].append(used.pop())
    if out["n"] < 3 or not used:
        out["reason"] = (f"{out['n']} usable points" if out["n"] < 3
                         else "no regressor varies among the points")
        return out
    fit = hy.power_law_regression(y[ok], *(X[k][ok] for k in used))
    pred = np.log(fit.predict(*(X[k][ok] for k in used)))
    resid = np.log(y[ok]) - pred
    out.update(a=fit.a, log_a_se=fit.log_a_se, a_se=fit.a * fit.log_a_se,
               exponents={k: float(b) for k, b in zip(used, fit.exponents)},
               exponents_se={k: float(s) for k, s in zip(used, fit.exponents_se)},
               r2=fit.r ** 2, rms_log=float(np.sqrt(np.mean(resid ** 2))))
    return out


def predict(fit: dict, **x):
    """Evaluate a :func:`fit_power_law` result (or a :data:`STUDY_FITS` entry) at the
    regressors given by name (those not in the fit are ignored)."""
    exps = fit.get("exponents", {k: v for k, v in fit.items() if k != "a"})
    out = fit["a"]
    for k, b in exps.items():
        out = out * np.asarray(x[k], dtype=float) ** b
    return out


def inception_fits(records) -> dict:
    """``L_i/K_s`` against ``F*``, ``sin θ`` (and ``sin ϑ`` for inclined steps) per step shape,
    over the records with an inception point; beside :data:`STUDY_FITS`.  Returns
    ``{"horizontal": fit, "inclined": fit}`` (:func:`fit_power_law`), each with its points
    (``points``: ``F_star``, ``L_i_over_Ks``, ``slope_H``, ``incl_H``, ``case_id``)."""
    out = {}
    for shape in SHAPES:
        pts = {"F_star": [], "L_i_over_Ks": [], "sin_theta": [], "sin_inclination": [],
               "slope_H": [], "incl_H": [], "case_id": []}
        for r in records:
            if r["step_shape"] != shape:
                continue
            ks, fs, _ = _derived(r)
            if not (math.isfinite(r["L_i"]) and r["L_i"] > 0 and math.isfinite(fs)):
                continue
            pts["F_star"].append(fs)
            pts["L_i_over_Ks"].append(r["L_i"] / ks)
            pts["sin_theta"].append(math.sin(r["theta"]))
            pts["sin_inclination"].append(math.sin(r["step_inclination"]))
            pts["slope_H"].append(r["slope_H"])
            pts["incl_H"].append(r["incl_H"])
            pts["case_id"].append(r["case_id"])
        regs = {"F_star": pts["F_star"], "sin_theta": pts["sin_theta"]}
        if shape == "inclined":
            regs["sin_inclination"] = pts["sin_inclination"]
        fit = fit_power_law(pts["L_i_over_Ks"], regs, STUDY_FITS[f"inception_{shape}"])
        fit["points"] = pts
        out[shape] = fit
    return out


def boundary_layer_fits(records) -> dict:
    """``δ/L`` against ``L/K_s``, ``h_c/h_s``, ``sin θ`` (and ``sin ϑ``) per step shape, over
    the step edges of every record with ``L > 0`` and ``0 < δ < d`` (the developing boundary
    layer upstream of inception); beside :data:`STUDY_FITS`."""
    out = {}
    for shape in SHAPES:
        pts = {k: [] for k in ("delta_over_L", "L_over_Ks", "hc_over_hs", "sin_theta",
                               "sin_inclination")}
        for r in records:
            if r["step_shape"] != shape:
                continue
            ks, _, hc_hs = _derived(r)
            st = r["steps"]
            L, d, dl = st["L"], st["d"], st["delta"]
            if not math.isfinite(hc_hs) or L.size == 0:
                continue
            sel = np.isfinite(L) & np.isfinite(d) & np.isfinite(dl) & (L > 0) & (dl > 0) & (dl < d)
            for Lk, dk in zip(L[sel], dl[sel]):
                pts["delta_over_L"].append(dk / Lk)
                pts["L_over_Ks"].append(Lk / ks)
                pts["hc_over_hs"].append(hc_hs)
                pts["sin_theta"].append(math.sin(r["theta"]))
                pts["sin_inclination"].append(math.sin(r["step_inclination"]))
        regs = {k: pts[k] for k in ("L_over_Ks", "hc_over_hs", "sin_theta")}
        if shape == "inclined":
            regs["sin_inclination"] = pts["sin_inclination"]
        fit = fit_power_law(pts["delta_over_L"], regs, STUDY_FITS[f"boundary_layer_{shape}"])
        fit["points"] = pts
        out[shape] = fit
    return out


def energy_loss_fits(records, max_L_over_Li=math.inf) -> dict:
    """``A`` of ``ΔH/H_o = A L/L_i`` per step shape: least squares through the origin over the
    step edges (``L/L_i ≤ max_L_over_Li``) of every record with an inception point.  Returns
    per shape ``A``, ``A_se`` (``sqrt(Σ(y - A x)² / ((n - 1) Σx²))``), ``n``, ``r`` and the
    published values (:data:`sphillway.hydraulics.ENERGY_LOSS_A`)."""
    out = {}
    for shape in SHAPES:
        xs, ys = [], []
        for r in records:
            if r["step_shape"] != shape or not (math.isfinite(r["L_i"]) and r["L_i"] > 0):
                continue
            x = r["steps"]["L"] / r["L_i"]
            y = r["steps"]["dH_Ho"]
            sel = np.isfinite(x) & np.isfinite(y) & (x <= max_L_over_Li)
            xs += x[sel].tolist()
            ys += y[sel].tolist()
        x, y = np.array(xs), np.array(ys)
        res = {"A": math.nan, "A_se": math.nan, "n": int(x.size), "r": math.nan,
               "published": dict(hy.ENERGY_LOSS_A), "points": {"L_over_Li": xs, "dH_Ho": ys}}
        if x.size >= 2 and np.any(x != 0):
            from .analysis import energy_loss_slope

            A, rr = energy_loss_slope(x, y)
            se = math.sqrt(float(((y - A * x) ** 2).sum()) / (x.size - 1) / float(x @ x))
            res.update(A=A, A_se=se, r=rr)
        out[shape] = res
    return out


#: bin edges of ``L/L_i`` for :func:`power_law_n_by_position`
N_BINS = (0.0, 0.25, 0.5, 0.75, 1.0, math.inf)


def power_law_n_by_position(records, bins=N_BINS) -> dict:
    """The power-law exponent ``N`` of the step-edge profiles by position ``L/L_i`` (bins
    ``bins``) per step shape: ``n``, ``mean``, ``std``, ``min``, ``max`` per bin and over all,
    beside the study's range (:data:`sphillway.hydraulics.POWER_LAW_N_STUDY`)."""
    out = {"bins": list(bins), "study": dict(hy.POWER_LAW_N_STUDY)}
    for shape in SHAPES:
        xs, ns = [], []
        for r in records:
            if r["step_shape"] != shape or not (math.isfinite(r["L_i"]) and r["L_i"] > 0):
                continue
            x, N = r["steps"]["L"] / r["L_i"], r["steps"]["N"]
            sel = np.isfinite(x) & np.isfinite(N)
            xs += x[sel].tolist()
            ns += N[sel].tolist()
        x, N = np.array(xs), np.array(ns)

        def stats(v):
            if v.size == 0:
                return {"n": 0, "mean": math.nan, "std": math.nan, "min": math.nan,
                        "max": math.nan}
            return {"n": int(v.size), "mean": float(v.mean()), "std": float(v.std()),
                    "min": float(v.min()), "max": float(v.max())}

        per_bin = [dict(lo=lo, hi=hi, **stats(N[(x >= lo) & (x < hi)]))
                   for lo, hi in zip(bins[:-1], bins[1:])]
        out[shape] = {"all": stats(N), "bins": per_bin, "points": {"L_over_Li": xs, "N": ns}}
    return out


_LITERATURE = {
    "wood_1983": hy.inception_length_wood_1983,
    "chanson_1996": hy.inception_length_chanson_1996,
    "boes_hager_2003": hy.inception_length_boes_hager_2003,
    "andre_2004": hy.inception_length_andre_2004,
    "meireles_matos_2009": hy.inception_length_meireles_matos_2009,
    "study_horizontal": hy.inception_length_study_horizontal,
}


def literature_comparison(records) -> dict:
    """Per literature relation of ``L_i`` (SPEC §4) and step shape: the number of runs, the
    mean and RMS of ``ln(L_i / L_i,relation)`` (0 = agreement; +0.1 ≈ 10 % longer)."""
    out = {}
    for shape in SHAPES:
        rows = {}
        rel = dict(_LITERATURE)
        if shape == "inclined":
            rel["study_inclined"] = None
        for name, fn in rel.items():
            dev = []
            for r in records:
                if r["step_shape"] != shape or not (math.isfinite(r["L_i"]) and r["L_i"] > 0
                                                    and r["q"] > 0):
                    continue
                if fn is None:
                    ref = hy.inception_length_study_inclined(r["q"], r["theta"], r["h_s"],
                                                             r["step_inclination"])
                else:
                    ref = fn(r["q"], r["theta"], r["h_s"])
                dev.append(math.log(r["L_i"] / float(ref)))
            d = np.array(dev)
            rows[name] = {"n": int(d.size),
                          "mean_log_ratio": float(d.mean()) if d.size else math.nan,
                          "rms_log_ratio": float(np.sqrt((d ** 2).mean())) if d.size else math.nan}
        out[shape] = rows
    return out


def study_cavitation() -> list[dict]:
    """The rows of ``data/thesis_cavitation.csv`` (the study's limit discharges)."""
    return read_table("thesis_cavitation.csv", text=("step_shape",))


#: reference velocity ``V_o`` of the cavitation index -> the record key of its ``σ_min``
REFERENCE_VELOCITIES = {"mean": "sigma_min_prototype", "max": "sigma_min_prototype_vmax"}


def cavitation_table(records, scale=STUDY_CAVITATION_SCALE, sigma_limit=hy.SIGMA_ONSET,
                     reference_velocity="mean") -> list:
    """For every group-2 case among the records: the model discharge ``q`` (m²/s, crest
    discharge of the runs) at which the minimum cavitation index at prototype scale
    (``σ_min``, from the runs' analysis at their ``prototype_scale``) reaches
    ``sigma_limit``, and the prototype value ``q λ^1.5``; beside the study's row of
    ``data/thesis_cavitation.csv`` (matched by step shape, inclination, prototype step
    height ``λ h_s`` and slope).

    ``reference_velocity``: ``"mean"`` (``V_o = q/d`` at each step edge, Falvey 1990) or
    ``"max"`` (the step-edge profile's ``V_max``); the study does not say which it used.

    ``method``: ``"interpolated"`` between two runs (:func:`sphillway.analysis.
    cavitation_limit_discharge`), ``"extrapolated"`` (a straight line σ(q) through the runs,
    when σ does not cross the limit among them: less reliable), ``"below_range"`` (σ is at
    or below the limit already at the smallest ``q``: the limit lies below the runs) or
    ``"none"`` (fewer than two runs with σ, or σ not decreasing with q); ``note`` says when
    σ does not fall monotonically with ``q``.

    The design columns say what the runs themselves show, without extrapolation:
    ``q_safe_model_m2s`` / ``q_safe_prototype_m2s`` is the largest discharge with
    ``σ_min >= sigma_limit`` at it and at every smaller run, and ``safe_bound`` how it
    relates to the limit: ``"limit"`` (interpolated: the limit itself), ``"at_least"`` (σ
    stays above the limit at every run: the limit lies beyond the largest run, which is a
    lower bound of it) or ``"below_runs"`` (σ is below the limit at the smallest run: no safe
    discharge among the runs, NaN).  ``safe_ratio_to_study`` is the prototype value over the
    study's; with ``"at_least"`` it is a lower bound too."""
    from .analysis import cavitation_limit_discharge

    if reference_velocity not in REFERENCE_VELOCITIES:
        raise ValueError(f"reference_velocity must be one of {sorted(REFERENCE_VELOCITIES)}, "
                         f"got {reference_velocity!r}")
    key = REFERENCE_VELOCITIES[reference_velocity]
    study = study_cavitation()
    by_case = {}
    for r in records:
        if r["group"] == 2:
            by_case.setdefault(r["case_id"], []).append(r)
    rows = []
    for cid, rs in sorted(by_case.items()):
        rs = [r for r in rs if math.isfinite(r.get(key, math.nan)) and r["q"] > 0]
        r0 = by_case[cid][0]
        scales = {r["prototype_scale"] for r in rs}
        q = np.array([r["q"] for r in rs])
        s = np.array([r[key] for r in rs])
        order = np.argsort(q)
        q, s = q[order], s[order]
        q_lim, method = math.nan, "none"
        note = "σ not monotonic in q" if np.any(np.diff(s) > 0) else ""
        usable = len(rs) >= 2 and len(scales) == 1 and abs(scales.pop() - scale) < 1e-9
        if usable:
            q_lim = cavitation_limit_discharge(q, s, sigma_limit)
            if s[0] <= sigma_limit:
                q_lim, method = math.nan, "below_range"
            elif math.isfinite(q_lim):
                method = "interpolated"
            else:
                slope, icpt = np.polyfit(q, s, 1)
                if slope < 0:
                    q_lim, method = float((sigma_limit - icpt) / slope), "extrapolated"
        hs_p = r0["h_s"] * scale
        match = [st for st in study if st["step_shape"] == r0["step_shape"]
                 and abs(st["incl_H"] - r0["incl_H"]) < 1e-9
                 and abs(st["h_s_prototype_m"] - hs_p) < 1e-6
                 and abs(st["slope_H"] - r0["slope_H"]) < 1e-9]
        st = match[0] if match else {}
        q_proto = float(hy.froude_scale(q_lim, "discharge", scale)) if math.isfinite(q_lim) \
            else math.nan
        q_safe, bound = math.nan, ""
        if method == "interpolated":
            q_safe, bound = q_lim, "limit"
        elif method == "below_range":
            bound = "below_runs"
        elif usable and np.all(s > sigma_limit):
            q_safe, bound = float(q[-1]), "at_least"
        q_safe_proto = float(hy.froude_scale(q_safe, "discharge", scale)) \
            if math.isfinite(q_safe) else math.nan
        rows.append({
            "case_id": cid, "reference_velocity": reference_velocity,
            "step_shape": r0["step_shape"], "incl_H": r0["incl_H"],
            "h_s_prototype_m": hs_p, "slope_H": r0["slope_H"], "prototype_scale": scale,
            "n_runs": len(rs),
            # enough digits that the runs' range printed beside the safe discharge (a run's
            # own q for a lower bound) reads the same number as the safe discharge itself
            "q_model_runs": ";".join(f"{v:.10g}" for v in q),
            "sigma_min_runs": ";".join(f"{v:.4g}" for v in s),
            "q_model_m2s": q_lim, "q_prototype_m2s": q_proto, "method": method,
            "q_model_study_m2s": st.get("q_model_m2s", math.nan),
            "q_prototype_study_m2s": st.get("q_prototype_m2s", math.nan),
            "ratio_to_study": q_proto / st["q_prototype_m2s"] if st and math.isfinite(q_proto)
            else math.nan,
            "q_safe_model_m2s": q_safe, "q_safe_prototype_m2s": q_safe_proto,
            "safe_bound": bound,
            "safe_ratio_to_study": q_safe_proto / st["q_prototype_m2s"]
            if st and math.isfinite(q_safe_proto) else math.nan,
            "note": note})
    return rows


def _prototype_run_discharges(row) -> np.ndarray:
    """The runs' discharges of a :func:`cavitation_table` row at prototype scale (m²/s)."""
    q = np.array([float(v) for v in row["q_model_runs"].split(";") if v])
    return hy.froude_scale(q, "discharge", row["prototype_scale"]) if q.size else q


def design_table_text(table) -> str:
    """The design columns of a :func:`cavitation_table` as aligned text lines: per case the
    safe prototype discharge (``=`` the bracketed limit, ``>=`` a lower bound, ``<`` the
    smallest run when σ is already below the limit there) beside the study's limit."""
    lines = [f"{'case':<16}{'safe q (m²/s)':>16}{'study (m²/s)':>14}{'ratio':>10}"
             "  runs (prototype q, m²/s)"]
    for r in table:
        q_runs = _prototype_run_discharges(r)
        runs = f"{q_runs.size}, {q_runs.min():.1f}-{q_runs.max():.1f}" if q_runs.size else "0"
        if r["safe_bound"] == "below_runs" and q_runs.size:
            safe, ratio = f"< {q_runs.min():.1f}", ""
        elif math.isfinite(r["q_safe_prototype_m2s"]):
            op = "=" if r["safe_bound"] == "limit" else ">="
            safe = f"{op} {r['q_safe_prototype_m2s']:.1f}"
            ratio = (f"{op} {r['safe_ratio_to_study']:.2f}"
                     if math.isfinite(r["safe_ratio_to_study"]) else "")
        else:
            safe, ratio = "-", ""
        study_q = r["q_prototype_study_m2s"]
        lines.append(f"{r['case_id']:<16}{safe:>16}"
                     f"{(f'{study_q:.1f}' if math.isfinite(study_q) else '-'):>14}{ratio:>10}"
                     f"  {runs}")
    return "\n".join(lines)


# --- output ---------------------------------------------------------------------------------

def _write_rows(path, rows, names=None):
    names = names or (list(rows[0]) if rows else [])
    with open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(names)
        for r in rows:
            wr.writerow(["" if isinstance(r.get(n), float) and not math.isfinite(r[n])
                         else (f"{r[n]:.6g}" if isinstance(r.get(n), float) else r.get(n, ""))
                         for n in names])
    return path


def _fit_rows(inc, bl):
    rows = []
    for family, fits in (("inception L_i/K_s", inc), ("boundary layer delta/L", bl)):
        for shape, f in fits.items():
            ref = f["reference"]
            for k in ["a"] + [k for k in ref if k != "a"] + [k for k in f["exponents"]
                                                         if k not in ref]:
                ours = f["a"] if k == "a" else f["exponents"].get(k, math.nan)
                se = f["a_se"] if k == "a" else f["exponents_se"].get(k, math.nan)
                rows.append({"relation": family, "step_shape": shape, "term": k,
                             "ours": ours, "se": se, "study": ref.get(k, math.nan),
                             "n": f["n"], "r2": f["r2"],
                             "note": ("dropped (no spread)" if k in f["dropped"] else
                                      f["reason"])})
    return rows


def _figures(d, records, inc, bl, en, nn, cav, cav_vmax):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    slopes = sorted({r["slope_H"] for r in records}) or [2.0]
    colours = dict(zip(slopes, ("C0", "C1", "C2", "C3", "C4", "C5")))
    # inception point
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, shape in zip(axes, SHAPES):
        f = inc[shape]
        pts = f["points"]
        fs_all = np.array(pts["F_star"])
        lo, hi = (fs_all.min() * 0.8, fs_all.max() * 1.2) if fs_all.size else (1.0, 30.0)
        FF = np.geomspace(lo, hi, 50)
        for sl in slopes:
            sel = np.array(pts["slope_H"]) == sl
            if sel.any():
                ax.plot(fs_all[sel], np.array(pts["L_i_over_Ks"])[sel], "o", color=colours[sl],
                        label=f"runs 1V:{sl:g}H")
            st = math.sin(math.atan(1.0 / sl))
            incs = sorted(set(np.array(pts["incl_H"])[sel])) if sel.any() else []
            si = math.sin(math.atan(1.0 / incs[0])) if incs and incs[0] > 0 else 1.0
            x = {"F_star": FF, "sin_theta": st, "sin_inclination": si}
            if math.isfinite(f["a"]):
                ax.plot(FF, predict(f, **x), "-", color=colours[sl])
            ax.plot(FF, predict(STUDY_FITS[f"inception_{shape}"], **x), "--", color=colours[sl],
                    lw=0.8)
            if shape == "horizontal" and sl == slopes[0]:
                th, hs = math.atan(1.0 / sl), 1.0
                qq = FF * np.sqrt(hy.G * math.sin(th) * (hs * math.cos(th)) ** 3)
                for name, fn in _LITERATURE.items():
                    if name == "study_horizontal":
                        continue
                    ax.plot(FF, fn(qq, th, hs) / (hs * math.cos(th)), ":", lw=0.8,
                            label=f"{name} (1V:{sl:g}H)")
        ttl = (f"ours a = {f['a']:.3g}, " + ", ".join(f"{k} {v:+.3f}±{f['exponents_se'][k]:.3f}"
                                                     for k, v in f["exponents"].items())
               if math.isfinite(f["a"]) else f"no fit ({f['reason']})")
        ax.set_title(f"{shape} steps: {ttl}", fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("F* = q / sqrt(g sin θ K_s³)")
        ax.set_ylabel("L_i / K_s")
        _legend(ax, fontsize=6)
    fig.suptitle("inception point: runs and our fit (solid), the 2013 study (dashed), "
                 "literature (dotted)", fontsize=8)
    files.append(_save(fig, d / "inception.png"))
    # boundary layer: parity plot
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    for ax, shape in zip(axes, SHAPES):
        f, pts = bl[shape], bl[shape]["points"]
        y = np.array(pts["delta_over_L"])
        if y.size:
            x = {k: np.array(v) for k, v in pts.items() if k != "delta_over_L"}
            if math.isfinite(f["a"]):
                ax.plot(predict(f, **x), y, "o", ms=3, label="our fit")
            ax.plot(predict(STUDY_FITS[f"boundary_layer_{shape}"], **x), y, "x", ms=3,
                    label="2013 study's relation")
            lim = [y.min() * 0.7, y.max() * 1.4]
            ax.plot(lim, lim, "k-", lw=0.8)
            ax.set_xscale("log")
            ax.set_yscale("log")
        ax.set_xlabel("δ/L predicted")
        ax.set_ylabel("δ/L from the runs")
        ax.set_title(f"{shape}: n = {f['n']}, R² = {f['r2']:.3f}" if math.isfinite(f["r2"])
                     else f"{shape}: no fit ({f['reason']})", fontsize=8)
        _legend(ax, fontsize=7)
    files.append(_save(fig, d / "boundary_layer.png"))
    # energy loss
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, shape in zip(axes, SHAPES):
        e = en[shape]
        x = np.array(e["points"]["L_over_Li"])
        ax.plot(x, e["points"]["dH_Ho"], "o", ms=3, label="step edges")
        xx = np.linspace(0, max(x.max() if x.size else 1.0, 1.0), 10)
        if math.isfinite(e["A"]):
            ax.plot(xx, e["A"] * xx, "k-", label=f"ours A = {e['A']:.3f} ± {e['A_se']:.3f}")
        for name, a in hy.ENERGY_LOSS_A.items():
            ax.plot(xx, a * xx, ":", lw=0.8, label=f"{name} A = {a}")
        ax.set_xlabel("L / L_i")
        ax.set_ylabel("ΔH / H_o")
        ax.set_title(f"{shape} steps", fontsize=8)
        _legend(ax, fontsize=6)
    files.append(_save(fig, d / "energy_loss.png"))
    # N by position
    fig, ax = plt.subplots(figsize=(6, 4))
    for shape, m in zip(SHAPES, ("o", "s")):
        p = nn[shape]["points"]
        ax.plot(p["L_over_Li"], p["N"], m, ms=3, label=f"{shape}")
    s = hy.POWER_LAW_N_STUDY
    ax.axhspan(s["min"], s["max"], color="0.85", label=f"study {s['min']}-{s['max']}")
    ax.axhline(s["mean"], color="k", lw=0.8, label=f"study mean {s['mean']}")
    ax.set_xlabel("L / L_i")
    ax.set_ylabel("N of V/V_max = (y/δ)^(1/N)")
    _legend(ax, fontsize=7)
    files.append(_save(fig, d / "power_law_N.png"))
    # cavitation, with either reference velocity
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharex=True, sharey=True)
    for ax, table, v_o in zip(axes, (cav, cav_vmax), ("V_o = q/d (mean)", "V_o = V_max")):
        for row in table:
            s_ = [float(v) for v in row["sigma_min_runs"].split(";") if v]
            line, = ax.plot(_prototype_run_discharges(row), s_, "o-", ms=4,
                            label=row["case_id"])
            if math.isfinite(row["q_prototype_study_m2s"]):
                ax.axvline(row["q_prototype_study_m2s"], color=line.get_color(), ls=":", lw=0.8)
        ax.axhline(hy.SIGMA_ONSET, color="r", lw=1.0, label="σ = 0.6")
        ax.set_xlabel(f"prototype q (m²/s), λ = {STUDY_CAVITATION_SCALE:g}")
        ax.set_title(f"group 2, {v_o}; dotted: the study's limit discharge", fontsize=8)
    axes[0].set_ylabel("minimum cavitation index σ (prototype)")
    _legend(axes[0], fontsize=6, ncol=2)
    files.append(_save(fig, d / "cavitation.png"))
    if cav:
        files.append(_cavitation_design_chart(d / "cavitation_design.png", cav))
    if cav_vmax:
        files.append(_cavitation_design_chart(d / "cavitation_design_vmax.png", cav_vmax))
    return files


def _cavitation_design_chart(path, table):
    """One row per group-2 case: the safe prototype discharge our runs show (a bar; an arrow
    where it is only a lower bound of the limit), the range of discharges run, and the
    study's limit (a cross)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 0.45 * len(table) + 1.6))
    seen = set()

    def once(label):  # each legend entry once, whichever row draws it first
        if label in seen:
            return None
        seen.add(label)
        return label

    for k, row in enumerate(table):
        qp = _prototype_run_discharges(row)
        if qp.size:
            ax.plot([qp.min(), qp.max()], [k, k], "-", color="0.7", lw=6, solid_capstyle="butt",
                    label=once("discharges run"))
        safe = row["q_safe_prototype_m2s"]
        if math.isfinite(safe):
            ax.plot([0, safe], [k, k], "-", color="C0", lw=2,
                    label=once("safe (σ_min ≥ 0.6 at every run up to it)"))
            if row["safe_bound"] == "at_least":
                ax.annotate("", xy=(safe * 1.12, k), xytext=(safe, k),
                            arrowprops={"arrowstyle": "->", "color": "C0"})
            else:
                ax.plot(safe, k, "o", color="C0", ms=6)
        elif row["safe_bound"] == "below_runs":
            ax.text(0, k, " σ < 0.6 at the smallest run", va="center", fontsize=7)
        if math.isfinite(row["q_prototype_study_m2s"]):
            ax.plot(row["q_prototype_study_m2s"], k, "x", color="C3", ms=8, mew=2,
                    label=once("the 2013 study's limit"))
    ax.set_yticks(range(len(table)), [r["case_id"] for r in table], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlim(0, ax.get_xlim()[1] * 1.15)  # room for the arrows
    ax.set_xlabel(f"prototype unit discharge q (m²/s), λ = {table[0]['prototype_scale']:g}")
    v_o = "q/d" if table[0]["reference_velocity"] == "mean" else "V_max"
    ax.set_title(f"largest discharge without cavitation (σ = 0.6, V_o = {v_o}); "
                 "arrow: the limit lies beyond the runs", fontsize=8)
    _legend(ax, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.6 / len(table) - 0.12),
            ncol=3, frameon=False)
    return _save(fig, path)


def _legend(ax, **kw):
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kw)


def _save(fig, path):
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def aggregate(folder, out_dir=None, figures=True, records=None) -> dict:
    """Aggregate the finished stepped-spillway runs of the sweep folder ``folder`` (or the
    given ``records``) into fits, tables and design charts in ``out_dir`` (default
    ``folder/study``); see the module docstring.  Returns the content of ``study.json`` with
    ``out_dir``, ``n_results`` and the written ``outputs``."""
    from .validation.common import jsonable

    folder = Path(folder)
    if records is None:
        if not folder.is_dir():
            raise ValueError(f"{folder} is not a folder (a sweep's out_dir)")
        records = records_from_folder(folder)
    d = Path(out_dir) if out_dir else folder / "study"
    d.mkdir(parents=True, exist_ok=True)
    inc = inception_fits(records)
    bl = boundary_layer_fits(records)
    en = energy_loss_fits(records)
    nn = power_law_n_by_position(records)
    lit = literature_comparison(records)
    cav = cavitation_table(records)
    cav_vmax = cavitation_table(records, reference_velocity="max")
    runs = []
    for r in records:
        ks, fs, hc = _derived(r)
        runs.append({"task": r["task"], "case_id": r["case_id"], "group": r["group"],
                     "step_shape": r["step_shape"], "slope_H": r["slope_H"],
                     "incl_H": r["incl_H"], "h_s": r["h_s"], "dx": r["dx"],
                     "q_target": r["q_target"], "q": r["q"], "hc_over_hs": hc, "F_star": fs,
                     "L_i": r["L_i"], "d_i": r["d_i"],
                     "L_i_over_Ks": r["L_i"] / ks if math.isfinite(r["L_i"]) else math.nan,
                     "A": r["A"], "sigma_min_prototype": r["sigma_min_prototype"],
                     "sigma_min_prototype_vmax": r.get("sigma_min_prototype_vmax", math.nan)})
    files = [_write_rows(d / "runs.csv", runs), _write_rows(d / "fits.csv", _fit_rows(inc, bl)),
             _write_rows(d / "cavitation_table.csv", cav),
             _write_rows(d / "cavitation_table_vmax.csv", cav_vmax)]
    if figures and records:
        files += _figures(d, records, inc, bl, en, nn, cav, cav_vmax)

    def strip(fits):
        return {k: {kk: vv for kk, vv in v.items() if kk != "points"} for k, v in fits.items()}

    res = {"folder": str(folder), "out_dir": str(d), "n_results": len(records),
           "n_with_inception": sum(1 for r in records if math.isfinite(r["L_i"])),
           "inception": strip(inc), "boundary_layer": strip(bl), "energy_loss": strip(en),
           "power_law_N": {k: ({kk: vv for kk, vv in v.items() if kk != "points"}
                               if isinstance(v, dict) and "points" in v else v)
                           for k, v in nn.items()},
           "literature": lit, "cavitation": cav, "cavitation_vmax": cav_vmax}
    res["outputs"] = [str(f) for f in files] + [str(d / "study.json")]
    (d / "study.json").write_text(json.dumps(jsonable(res), indent=1))
    return res
