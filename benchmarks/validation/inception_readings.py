"""The inception point and the clear-water depth d(L) of the stored spillway runs read on
each free surface the analysis offers (issue 7 diagnosis; docs/validation.md, "The
inception point on the study's free surface").

SPEC §3 gives two free surfaces: the highest fluid particle (the 2013 study's) and a
colour-function level (ours, robust to spray); the step tables also hold the equivalent
clear-water depth ``d_eq = ∫ c dy``.  This rereads the step-edge tables already stored in
the benchmark JSON files (``runs[*].steps`` or ``results[*].steps``: ``L, d, d_highest, d_eq, delta``) and finds
where ``δ`` meets each depth (:func:`sphillway.analysis.inception_point`, tolerance one
spacing), and how far each depth strays from Meireles & Matos's ``d/d_i = 0.971 +
0.891 exp(-3.41 L/L_i)`` (reference ``L_i``, ``d_i``) over the edges upstream of the
measured inception point (``L ≤ L_i_ref``), so no run is repeated:

    PYTHONPATH=src python3 benchmarks/validation/inception_readings.py

Writes ``inception_readings.csv`` (one row per stored run) to ``--out`` (default
``benchmarks/results/validation``) and prints the spread by spacing.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from sphillway.analysis import inception_point
from sphillway.validation.common import write_csv

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "benchmarks" / "results" / "validation"
DEPTHS = {"colour": "d", "highest_particle": "d_highest", "equivalent": "d_eq"}


def readings(paths):
    """One row per stored run with a step table (a run stored in several files once): the
    file, ``dx``, ``h_c/h_s`` (from the reference discharge), ``L_i`` (error against the
    relation, %) on each depth, and on each depth the largest and the mean error of d(L)
    against the relation (%) over ``L ≤ L_i_ref`` (empty where the run stored no
    ``d_i_ref``)."""
    from sphillway import hydraulics as hy
    from sphillway.validation import meireles_matos as mm

    rows, seen = [], set()
    for path in paths:
        try:
            data = json.loads(Path(path).read_text())
        except (OSError, ValueError):
            continue
        # the sweep scripts store their runs under "runs", meireles_matos.py under "results"
        runs = (data.get("runs") or data.get("results")) if isinstance(data, dict) else None
        for k, run in enumerate(runs or []):
            steps = run.get("steps") if isinstance(run, dict) else None
            if not steps or not all(c in steps for c in ("L", "delta", *DEPTHS.values())):
                continue
            dx, L_ref = run.get("dx"), run.get("L_i_ref")
            if dx is None or L_ref is None:
                continue

            def col(name):
                return np.array([math.nan if v is None else v for v in steps[name]], float)

            row = {"file": Path(path).name, "run": k, "dx_m": dx,
                   "hc_over_hs": round(hy.critical_depth(run["q_ref"]) / mm.H_S, 3),
                   "variant": run.get("variant", "")}
            L, d_i_ref = col("L"), run.get("d_i_ref")
            for label, name in DEPTHS.items():
                L_i, _ = inception_point(L, col(name), col("delta"), dx)
                row[f"L_i_{label}_error_pct"] = 100 * (L_i / L_ref - 1)
            for label, name in DEPTHS.items():  # after the L_i columns, as in the CSV
                err = (mm.clear_water_depth_errors(L, col(name), L_ref, d_i_ref)
                       if d_i_ref is not None else np.array([]))
                row[f"d_L_{label}_error_max_pct"] = (100 * float(np.max(np.abs(err)))
                                                     if err.size else math.nan)
                row[f"d_L_{label}_error_mean_pct"] = (100 * float(np.mean(err))
                                                      if err.size else math.nan)
            # a run stored in two files (a sweep's JSON and its own) counts once
            key = (dx, row["hc_over_hs"], *(f"{row[f'L_i_{d}_error_pct']:.6g}" for d in DEPTHS))
            if key not in seen:
                seen.add(key)
                rows.append(row)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(RESULTS))
    args = ap.parse_args(argv)
    rows = readings(sorted(RESULTS.glob("*.json")))
    out = Path(args.out)
    write_csv(out / "inception_readings.csv", rows)
    print(f"{len(rows)} stored runs with a step table")
    print(f"{'dx (m)':>7} {'runs':>5}  L_i error (%), median [min, max]; NaN: no crossing")
    for dx in sorted({r["dx_m"] for r in rows}):
        sel = [r for r in rows if r["dx_m"] == dx]
        parts = []
        for label in DEPTHS:
            v = np.array([r[f"L_i_{label}_error_pct"] for r in sel])
            ok = v[np.isfinite(v)]
            txt = (f"{np.median(ok):+.0f} [{ok.min():+.0f}, {ok.max():+.0f}]" if ok.size
                   else "-")
            parts.append(f"{label} {txt} ({v.size - ok.size} NaN)")
        print(f"{dx:7g} {len(sel):5d}  " + "; ".join(parts))
    print("d(L) against the relation over L <= L_i measured, largest |error| (%), median "
          "[min, max]; mean error (%), median")
    for dx in sorted({r["dx_m"] for r in rows}):
        sel = [r for r in rows if r["dx_m"] == dx]
        parts = []
        for label in DEPTHS:
            v = np.array([r[f"d_L_{label}_error_max_pct"] for r in sel])
            m = np.array([r[f"d_L_{label}_error_mean_pct"] for r in sel])
            ok = np.isfinite(v)
            parts.append(f"{label} {np.median(v[ok]):.0f} [{v[ok].min():.0f}, "
                         f"{v[ok].max():.0f}], mean {np.median(m[ok]):+.0f}" if ok.any()
                         else f"{label} -")
        print(f"{dx:7g} {len(sel):5d}  " + "; ".join(parts))
    # the study's surface against ours, run by run
    diff = np.array([r["L_i_highest_particle_error_pct"] - r["L_i_colour_error_pct"]
                     for r in rows])
    ok = diff[np.isfinite(diff)]
    if ok.size:
        print(f"highest particle minus colour, run by run: median {np.median(ok):+.1f} points, "
              f"[{ok.min():+.1f}, {ok.max():+.1f}] over {ok.size} runs")
    print(f"wrote {out / 'inception_readings.csv'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
