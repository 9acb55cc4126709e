"""How much the cavitation limits depend on the Oger gauge box: the group-2 runs of a sweep
re-gauged with other box heights, and the limit discharges recomputed from them.

The analysis's σ_min (SPEC §3) is the minimum over the box-averaged pressures of every step
face, the box ``2 dx`` wide and ``5h`` high.  At dx = 0.01 m that box is 6.5 cm high, taller
than a 5 cm riser, so near a step edge it averages the separation zone with the main stream.
For every finished group-2 task in RUN_DIR (task JSONs beside their HDF5 files) this script
recomputes the step-face pressures over the same frames with each box height, takes σ_min at
prototype scale with the analysis's step velocities, and for each height recomputes the
cavitation table (`sphillway.study.cavitation_table`).  Per task it also reports a standard
error for the gauge that sets σ_min (the scatter of its per-frame box means over
sqrt(frames): a lower bound, frames 0.05 s apart are correlated), to tell a minimum that is
a flow feature from one that is noise picked out of several hundred gauges.

    python benchmarks/cavitation_gauges.py RUN_DIR --heights 5 3 2 \\
        --out benchmarks/results/cavitation_gauges
    python benchmarks/cavitation_gauges.py RUN_DIR --heights 5 --last-frames 5 \\
        --out benchmarks/results/cavitation_gauges_5frames

With ``--last-frames N`` only the last N frames of each analysis window are averaged (the
study averaged 3-5 saved frames): fewer frames leave more noise in each gauge, and the
minimum over several hundred gauges picks it out.

Writes OUT_tasks.csv (one row per task and height), OUT_table.csv (the cavitation table per
height) and OUT.json (both, with the command).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from sphillway import study
from sphillway.analysis import frames as fr
from sphillway.analysis import pressure as pr


def regauge(res: dict, heights, last_frames=None) -> list[dict]:
    """σ_min (prototype) of one task JSON for each box height in ``heights`` (in h), over the
    analysis's frames or only the last ``last_frames`` of them."""
    a = res["analysis"]
    frames = a["frames"] if last_frames is None else a["frames"][-last_frames:]
    out = fr.read_output(a["file"], frames)
    geo, h = out.geometry, out.h
    diameter = float(a["gauge_diameter"])
    scale = float(a["cavitation"]["prototype_scale"])
    v_mean = a["steps"]["V_mean"]
    faces = pr.step_faces(geo)
    rows = []
    for height in heights:
        best = (math.inf, None)
        for k in range(len(geo.step_edges)):
            sp = pr.step_face_pressures(out.frames, geo, k, diameter, h, box_height=height)
            for face, key in (("tread", "y_s_l_s"), ("riser", "z_s_h_s")):
                p = np.asarray(sp[face]["p"], float)
                s = pr.minimum_cavitation_index(p, v_mean[k], scale, out.rho0)
                if math.isfinite(s) and s < best[0]:
                    i = int(np.nanargmin(p))
                    best = (s, (k, face, sp[face][key][i], float(p[i])))
        s, (k, face, frac, p_min) = best
        # the gauge that sets σ_min, once more frame by frame, for its scatter
        start, end, normal = faces[k][face]
        point = start + frac * (end - start)
        series = pr.gauge_series(out.frames, point, normal, diameter, h, box_height=height)
        series = series[np.isfinite(series)]
        se = float(series.std(ddof=1) / math.sqrt(series.size)) if series.size > 1 else math.nan
        v = float(v_mean[k])
        rows.append({"task": res["task"], "case_id": res["parameters"]["case_id"],
                     "q": float(a["critical_section"]["q"]), "gauge_height_h": height,
                     "frames": len(frames),
                     "sigma_min_prototype": s, "step": k, "face": face, "position": frac,
                     "p_min_Pa": p_min, "p_min_se_Pa": se, "V_mean": v,
                     # σ moves by 2 Δp / (ρ V²) per Δp of model gauge pressure
                     "sigma_se": 2.0 * se / (out.rho0 * v * v) if v > 0 else math.nan})
    return rows


def _write(path, rows):
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir", help="sweep output folder (task JSONs and HDF5 files)")
    ap.add_argument("--heights", type=float, nargs="+", default=[5.0, 3.0, 2.0],
                    help="box heights in smoothing lengths h (default 5 3 2)")
    ap.add_argument("--last-frames", type=int, default=None,
                    help="average only the last N frames of each analysis window (the study "
                         "averaged 3-5 frames; default: the whole window)")
    ap.add_argument("--out", default="benchmarks/results/cavitation_gauges")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    records = {r["task"]: r for r in study.records_from_folder(args.run_dir) if r["group"] == 2}
    task_rows = []
    for name in sorted(records):
        res = json.loads((Path(args.run_dir) / f"{name}.json").read_text())
        rows = regauge(res, args.heights, args.last_frames)
        for r in rows:
            print(f"{name}  box {r['gauge_height_h']:g}h  sigma_min {r['sigma_min_prototype']:.3f}"
                  f" +- {r['sigma_se']:.3f}  step {r['step']} {r['face']} at {r['position']:.2f}"
                  f"  p {r['p_min_Pa']:.0f} +- {r['p_min_se_Pa']:.0f} Pa", flush=True)
        task_rows += rows
    table_rows = []
    for height in args.heights:
        recs = []
        for r in task_rows:
            if r["gauge_height_h"] == height:
                rec = dict(records[r["task"]])
                rec["sigma_min_prototype"] = r["sigma_min_prototype"]
                recs.append(rec)
        for row in study.cavitation_table(recs):
            table_rows.append({"gauge_height_h": height, **row})
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    _write(out.with_name(out.name + "_tasks.csv"), task_rows)
    _write(out.with_name(out.name + "_table.csv"), table_rows)
    out.with_suffix(".json").write_text(json.dumps(
        {"command": "python benchmarks/cavitation_gauges.py " + " ".join(sys.argv[1:] if argv is None else argv),
         "run_dir": str(args.run_dir), "wall_s": time.perf_counter() - t0,
         "tasks": task_rows, "table": table_rows}, indent=1, default=float))
    for r in table_rows:
        print(f"box {r['gauge_height_h']:g}h  {r['case_id']}: q_model {r['q_model_m2s']:.3f} "
              f"({r['method']}), ratio to study {r['ratio_to_study']:.2f}")


if __name__ == "__main__":
    main()
