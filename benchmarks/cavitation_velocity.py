"""What sets the minimum cavitation index of the group-2 runs: the velocity and the pressure at
the step edge where σ is lowest, and the velocity σ = 0.6 would need there.

At prototype scale the cavitation index of a step edge (SPEC §3, ``sphillway.hydraulics.
cavitation_index``) is ``σ = 2 (P_atm + p - P_v) / (ρ V_o²)`` with ``p`` the gauge pressure
of the face's lowest Oger gauge and ``V_o`` the edge's mean velocity ``q/d`` (or, with
``--reference max``, the edge profile's peak velocity ``V_max``). For every finished group-2
task JSON in the folders given this script takes the step with the lowest σ
(``analysis.cavitation.sigma_min_prototype_steps``, ``..._steps_vmax`` with ``V_max``),
recovers ``p`` from σ and ``V_o`` (``p = σ ρ V_o²/2 - (P_atm - P_v)``), and gives the
velocity at which σ would be 0.6 with that pressure, ``V_0.6 = sqrt(2 (P_atm + p - P_v) /
(0.6 ρ))``. It also gives the velocity of a frictionless flow there, ``sqrt(2 g (z_crest +
H_o - z_edge))`` at prototype scale (the crest's specific energy ``H_o = 1.5 h_c`` above the
crest), to show how far the chute is from its energy bound. Reads the JSONs only (no HDF5).

    python benchmarks/cavitation_velocity.py docs/study_cavitation_sharp \\
        --out benchmarks/results/cavitation_velocity_sharp
    python benchmarks/cavitation_velocity.py docs/study_cavitation_sharp --reference max \\
        --out benchmarks/results/cavitation_velocity_sharp_vmax

Writes OUT.csv (one row per task) and OUT.json (the rows and the command).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from sphillway import hydraulics as hy
from sphillway.study import record_from_result, results_from_folder

ROOT = Path(__file__).resolve().parents[1]


#: reference velocity -> (per-step σ key of ``analysis.cavitation``, velocity key of ``steps``)
REFERENCES = {"mean": ("sigma_min_prototype_steps", "V_mean"),
              "max": ("sigma_min_prototype_steps_vmax", "V_max")}


def edge_row(result: dict, reference: str = "mean") -> dict | None:
    """The row of one finished group-2 task JSON, or None for any other task; ``reference``
    is the index's reference velocity, ``"mean"`` (``q/d``) or ``"max"`` (``V_max``)."""
    sigma_key, velocity_key = REFERENCES[reference]
    rec = record_from_result(result)
    if rec is None or rec["group"] != 2:
        return None
    a = result["analysis"]
    cav, steps = a["cavitation"], a["steps"]
    lam = float(cav["prototype_scale"])
    if sigma_key not in cav:
        return None
    sigma = np.asarray(cav[sigma_key], dtype=float)
    if not np.isfinite(sigma).any():
        return None
    j = int(np.nanargmin(sigma))
    v_model = float(steps[velocity_key][j])
    v_p = float(hy.froude_scale(v_model, "velocity", lam))
    rho = hy.RHO_WATER
    p_gauge = sigma[j] * rho * v_p ** 2 / 2.0 - (hy.P_ATM - hy.P_VAPOUR)
    v_06 = math.sqrt(2.0 * (hy.P_ATM + p_gauge - hy.P_VAPOUR) / (hy.SIGMA_ONSET * rho))
    q = rec["q"]
    h_c = float(hy.critical_depth(q))
    crest_z = float(result.get("parameters", {}).get("crest_height", math.nan))  # flume floor z = 0
    drop = (crest_z - float(steps["z"][j])) if math.isfinite(crest_z) else math.nan
    v_ideal = math.sqrt(2.0 * hy.G * lam * (drop + 1.5 * h_c)) if math.isfinite(drop) else math.nan
    return {"task": rec["task"], "case_id": rec["case_id"], "reference_velocity": reference,
            "q_model_m2s": q,
            "q_prototype_m2s": float(hy.froude_scale(q, "discharge", lam)),
            "hc_over_hs": h_c / rec["h_s"],
            "step": j + 1, "n_steps": int(sigma.size), "sigma_min": float(sigma[j]),
            "V_o_prototype_ms": v_p, "p_gauge_prototype_kPa": p_gauge / 1e3,
            "V_for_sigma_0_6_ms": v_06, "V_frictionless_ms": v_ideal,
            "V_o_over_frictionless": v_p / v_ideal if math.isfinite(v_ideal) else math.nan}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", help="folders of task JSONs")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "cavitation_velocity"))
    ap.add_argument("--reference", choices=sorted(REFERENCES), default="mean",
                    help="the index's reference velocity: mean (q/d, default) or max (V_max)")
    args = ap.parse_args(argv)
    rows = []
    for folder in args.folders:
        for res in results_from_folder(folder):
            if res.get("status") != "done":
                continue
            row = edge_row(res, args.reference)
            if row is not None:
                rows.append(row)
    if not rows:
        print("no finished group-2 task JSONs found", file=sys.stderr)
        return 1
    rows.sort(key=lambda r: (r["case_id"], r["q_model_m2s"]))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out.with_suffix(".csv"), "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=list(rows[0]))
        wr.writeheader()
        for r in rows:
            wr.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    cmd = "python benchmarks/cavitation_velocity.py " + " ".join(argv or sys.argv[1:])
    out.with_suffix(".json").write_text(json.dumps({"command": cmd, "rows": rows}, indent=1))
    print(f"{'task':<34}{'q_p':>6}{'step':>7}{'σ_min':>7}{'V_o':>7}{'p (kPa)':>9}{'V_0.6':>7}"
          f"{'V_ideal':>8}")
    for r in rows:
        print(f"{r['task']:<34}{r['q_prototype_m2s']:6.1f}{r['step']:4d}/{r['n_steps']:<2d}"
              f"{r['sigma_min']:7.3f}{r['V_o_prototype_ms']:7.2f}{r['p_gauge_prototype_kPa']:9.1f}"
              f"{r['V_for_sigma_0_6_ms']:7.2f}{r['V_frictionless_ms']:8.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
