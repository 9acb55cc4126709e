"""Hager & Schwalt (1994) weir: steady runs at each head and particle spacing, discharge error
at the simulated head beside the 2013 study's (SPEC §5; issue 7).

Each run: inflow at the measured discharge q_exp(H_o) through a short reach, the buffer
surface at the measured upstream level, run to ``--t-end`` and time-averaged over the last
``--window`` seconds (``sphillway.validation.hager_schwalt``).  One simulation at a time.

    PYTHONPATH=src python3 benchmarks/validation/hager_schwalt.py --dx 0.01
    PYTHONPATH=src python3 benchmarks/validation/hager_schwalt.py --dx 0.01 0.0075 0.005
    PYTHONPATH=src python3 benchmarks/validation/hager_schwalt.py --dx 0.01 --heads 0.0607 0.2047 \\
        --scheme delta_fourtakas --tag delta

Writes to ``--out`` (default ``benchmarks/results/validation``):
``hager_schwalt[_TAG].csv`` (one row per run), ``hager_schwalt[_TAG].json`` (everything,
with the time series, free surfaces and crest pressures), ``hager_schwalt[_TAG].png``
(errors beside the study's, q(H_o), crest free surface and bottom pressure) and the run
files under ``runs/`` (deleted unless ``--keep``).  A run that exists in the JSON already
(same dx, head, scheme, t_end) is not repeated unless ``--rerun``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from sphillway.validation import SCHEMES, hager_schwalt as hs
from sphillway.validation.common import jsonable, remove_run_files, write_csv, write_json

ROOT = Path(__file__).resolve().parents[2]


def _boundary_layer_error(res):
    if res.get("wall_function", "none") != "none":
        return math.nan  # the run has its own boundary layer
    return hs.boundary_layer_error(res.get("q", math.nan), res.get("H_o", math.nan))


def row_of(res, study):
    r = res["run"]
    err_study = study.get(res["dx"])
    k = int(np.argmin(np.abs(hs.measured()[0] - res["H_o_exp"])))
    return {
        "dx_m": res["dx"], "scheme": res["scheme"], "H_o_exp_m": res["H_o_exp"],
        "q_exp_m2s": res["q_exp"], "q_in_m2s": res["q_in"],
        "H_o_sim_m": res.get("H_o", math.nan), "q_sim_m2s": res.get("q", math.nan),
        "q_exp_at_H_sim_m2s": res.get("q_exp_at_H", math.nan),
        "error_pct": 100 * res.get("error", math.nan),
        # the crest's boundary layer (ISO 4374), absent from free-slip walls; from q and H_o,
        # so older result files get it too; none for a run with the wall function
        "error_boundary_layer_pct": 100 * _boundary_layer_error(res),
        "wall_function": res.get("wall_function", "none"),
        "study_error_pct": float(err_study[k]) if err_study is not None else math.nan,
        "q_std_pct": 100 * res.get("q_std", math.nan),
        "H_drift_mm": 1000 * res.get("H_drift", math.nan),
        "control": res.get("control", ""), "t_end_s": r["t"],
        "window_s": res.get("t_to", math.nan) - res.get("t_from", math.nan),
        "particles": r["particles"], "steps": r["steps"], "wall_s": r["wall_s"],
        "inlet_backflow": r["n_out_inlet"], "failed": res["failed"],
    }


def figure(results, study, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    H, q, _ = hs.measured()
    fig, ax = plt.subplots(2, 2, figsize=(12, 8))
    a = ax[0, 0]
    dxs = sorted({r["dx"] for r in results}, reverse=True)
    groups = sorted({(r["dx"], r["scheme"]) for r in results}, key=lambda k: (-k[0], k[1]))
    many = len({k[1] for k in groups}) > 1
    for i, (dx, scheme) in enumerate(groups):
        rs = sorted([r for r in results if (r["dx"], r["scheme"]) == (dx, scheme) and "error" in r],
                    key=lambda r: r["H_o_exp"])
        c = f"C{i % 10}"
        a.plot([r["H_o"] for r in rs], [100 * r["error"] for r in rs], "o-", color=c,
               label=f"sphillway dx = {dx:g} m" + (f", {scheme}" if many else ""))
        corrected = [100 * _boundary_layer_error(r) for r in rs]
        # with the crest's boundary layer (ISO 4374): free-slip runs of one scheme only
        if not many and np.isfinite(corrected).any():
            a.plot([r["H_o"] for r in rs], corrected, "^:", color=c, mfc="none",
                   label="  same, with the crest boundary layer")
    for i, dx in enumerate(dxs):
        if dx in study:
            a.plot(H, study[dx], "x--", color="0.4" if many else f"C{i}",
                   label=f"2013 study dx = {dx:g} m")
    a.axhline(0, color="k", lw=0.6)
    for b in (-8, 8, -3, 3):
        a.axhline(b, color="0.7", lw=0.6, ls=":")
    a.set_xlabel("upstream total head H_o (m)")
    a.set_ylabel("discharge error at the simulated head (%)")
    a.legend(fontsize=7)
    a = ax[0, 1]
    a.plot(H, q, "ks", label="Hager & Schwalt (1994)")
    for i, dx in enumerate(dxs):
        rs = [r for r in results if r["dx"] == dx and "q" in r]
        a.plot([r["H_o"] for r in rs], [r["q"] for r in rs], "o", color=f"C{i}",
               label=f"sphillway dx = {dx:g} m")
    a.set_xlabel("H_o (m)")
    a.set_ylabel("q (m²/s)")
    a.set_xscale("log")
    a.set_yscale("log")
    a.legend(fontsize=7)
    finest = min(dxs)
    for r in sorted([r for r in results if r["dx"] == finest and "crest_free_surface" in r],
                    key=lambda r: r["H_o_exp"]):
        fs, cp = r["crest_free_surface"], r["crest_pressure"]
        ax[1, 0].plot(fs["x"], np.array(fs["z_colour"]) - hs.WEIR_HEIGHT, "-",
                      label=f"H_o = {r['H_o_exp']:g} m")
        ax[1, 1].plot(cp["x"], np.array(cp["p"], dtype=float) / (1000 * 9.81) / r["H_o"], "-",
                      label=f"H_o = {r['H_o_exp']:g} m")
    ax[1, 0].set_xlabel("x from the upstream corner (m)")
    ax[1, 0].set_ylabel("free surface above the crest (m)")
    ax[1, 0].set_title(f"dx = {finest:g} m, colour function 0.5", fontsize=9)
    ax[1, 0].legend(fontsize=7)
    ax[1, 1].set_xlabel("x from the upstream corner (m)")
    ax[1, 1].set_ylabel("crest bottom pressure p/(ρ g H_o) (–)")
    ax[1, 1].set_title(f"dx = {finest:g} m, Oger box 2dx x 5h", fontsize=9)
    ax[1, 1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.01, 0.0075, 0.005])
    ap.add_argument("--heads", type=float, nargs="+", default=list(hs.measured()[0]))
    ap.add_argument("--scheme", default=hs.WEIR_SCHEME, choices=sorted(SCHEMES))
    ap.add_argument("--t-end", type=float, default=hs.STEADY_DEFAULTS["t_end"])
    ap.add_argument("--window", type=float, default=hs.STEADY_DEFAULTS["window"])
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--tag", default="", help="suffix of the output names")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "validation"))
    ap.add_argument("--keep", action="store_true", help="keep the run files (.h5)")
    ap.add_argument("--rerun", action="store_true")
    ap.add_argument("--report-only", action="store_true",
                    help="run nothing: rewrite the CSV and figure from the JSON")
    ap.add_argument("--import", dest="imports", nargs="*", default=[],
                    help="add results written by sphillway.validation.hager_schwalt.run_weir "
                         "(its JSON files) instead of running them again")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = "hager_schwalt" + (f"_{args.tag}" if args.tag else "")
    jpath = out / f"{stem}.json"
    results = json.loads(jpath.read_text())["results"] if jpath.exists() else []
    _, _, study = hs.measured()
    for path in args.imports:
        res = json.loads(Path(path).read_text())
        res.setdefault("geometry_t_end", round(res["run"]["t"], 3))
        results = [r for r in results if (r["dx"], r["H_o_exp"], r["scheme"]) !=
                   (res["dx"], res["H_o_exp"], res["scheme"])] + [res]
        print(f"imported {path}")
    for dx in ([] if args.report_only else args.dx):
        for H in args.heads:
            old = [r for r in results if (r["dx"], r["H_o_exp"], r["scheme"]) ==
                   (dx, H, args.scheme) and abs(r["geometry_t_end"] - args.t_end) < 1e-3]
            if old and not args.rerun:
                print(f"dx = {dx:g}, H_o = {H:g}: done before, skipped")
                continue
            results = [r for r in results if r not in old]
            t0 = time.perf_counter()
            res = hs.run_weir(H, dx, out / "runs", args.scheme, t_end=args.t_end,
                              window=args.window, threads=args.threads)
            res["geometry_t_end"] = args.t_end
            res["sphillway_command"] = " ".join(sys.argv)
            results.append(jsonable(res))
            msg = (f"dx = {dx:g} m, H_o = {H:g} m: " +
                   (f"H_sim = {res['H_o']:.4f} m, q = {res['q']:.5f} m²/s, error "
                    f"{100 * res['error']:+.1f} %" if "error" in res else "no result") +
                   f" ({time.perf_counter() - t0:.0f} s{', FAILED: ' + res['run']['error'] if res['failed'] else ''})")
            print(msg, flush=True)
            if not args.keep:
                remove_run_files(out / "runs" / f"{res['name']}.h5")
            write_json(jpath, {"results": results})
    results.sort(key=lambda r: (-r["dx"], r["H_o_exp"]))
    write_json(jpath, {"results": results})
    write_csv(out / f"{stem}.csv", [row_of(r, study) for r in results])
    figure(results, study, out / f"{stem}.png")
    print(f"wrote {out / stem}.csv/.json/.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
