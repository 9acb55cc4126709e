"""Hager & Schwalt (1994) weir in the 2013 study's own set-up: the 4.82 m tank filled at rest
to 0.375 m above the crest, draining over the weir (SPEC §2; issue 7, "also offer the study's
draining-tank set-up for a like-for-like comparison").

The head falls as the tank drains, so one run sweeps the heads; the crest discharge and the
upstream head are read frame by frame and averaged over consecutive windows
(``sphillway.validation.hager_schwalt.analyse_draining_tank``), and each window's discharge
error at its head is set beside the study's errors and our steady runs
(``benchmarks/results/validation/hager_schwalt*_sharp_corners.json``, if present).  The
window errors swing with the tank's seiche; the like-for-like numbers are the errors by
volume (``hager_schwalt.volume_discharge_error``: the water passed against what the
experimental law passes at the simulated heads, frame by frame) over the measured heads and
over a band around each measured head, printed, in the JSON and on the figure.

    PYTHONPATH=src python3 benchmarks/validation/draining_tank.py --dx 0.01
    PYTHONPATH=src python3 benchmarks/validation/draining_tank.py --dx 0.02 --t-end 4 --tag quick
    PYTHONPATH=src python3 benchmarks/validation/draining_tank.py --dx 0.01 --still-water-level reservoir

``--still-water-level reservoir`` lets the repulsive wall force's depth factor follow the
falling water (``physics.still_water_level``); by default it keeps the initial fill's.

Writes ``draining_tank_dx<DX>[_TAG].csv`` (one row per window), ``.json`` and ``.png`` to
``--out`` (default ``benchmarks/results/validation``); the run file goes to ``runs/`` and is
deleted unless ``--keep``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from sphillway.validation import SCHEMES
from sphillway.validation import hager_schwalt as hs
from sphillway.validation.common import remove_run_files, run_case, write_csv, write_json

ROOT = Path(__file__).resolve().parents[2]


def figure(res, steady, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    H, _, study = hs.measured()
    win = res["analysis"]["windows"]
    fig, (ax, ax_t) = plt.subplots(1, 2, figsize=(13, 4.5))
    t = [w["t"] for w in win]
    ax_t.plot(t, [w["q"] for w in win], "o-", ms=3, label="q, crest flux (m²/s)")
    ax_t.plot(t, [w["q_storage"] for w in win], "x", ms=5,
              label="q, fall of the stored water (m²/s)")
    ax_t.plot(t, [w["q_exp_at_H"] for w in win], "--", label="q_exp(H_o) (m²/s)")
    ax_t.plot(t, [w["H_o"] for w in win], "s-", ms=3, label="H_o (m)")
    ax_t.set_xlabel("t (s)")
    ax_t.set_title("window means: the head and the discharge as the tank drains", fontsize=9)
    ax_t.legend(fontsize=7)
    ax_t.grid(alpha=0.3)
    ok = [w for w in win if w["in_range"]]
    out = [w for w in win if not w["in_range"]]
    ax.plot([w["H_o"] for w in ok], [100 * w["error"] for w in ok], "o-", ms=4,
            label=f"sphillway, draining tank, dx = {res['dx']:g} m")
    if out:
        ax.plot([w["H_o"] for w in out], [100 * w["error"] for w in out], "o", ms=3,
                mfc="none", color="C0", label="(head outside the measured range)")
    bands = [v for v in res["analysis"].get("volume_error", {}).get("by_head", [])
             if v["frames"]]
    if bands:
        ax.plot([v["H_measured"] for v in bands], [100 * v["error"] for v in bands], "D",
                ms=6, color="C0", label="sphillway, draining tank, by volume over each "
                                        "head's band")
    for dx_s, err in sorted(study.items()):
        ax.plot(H, err, "s--", ms=4, label=f"2013 study, dx = {dx_s:g} m")
    for dx_s, rows in sorted(steady.items()):
        ax.plot([r[0] for r in rows], [r[1] for r in rows], "^:", ms=5,
                label=f"sphillway, steady inflow reach, dx = {dx_s:g} m")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("upstream head $H_o$ (m)")
    ax.set_ylabel("discharge error at the simulated head (%)")
    vol = res["analysis"].get("volume_error", {}).get("all", {})
    by_volume = (f"\nby volume over the measured heads {100 * vol['error']:+.1f} %"
                 if vol.get("frames") else "")
    ph = res.get("physics", {})
    level = ("; the wall force's ε(z) follows the tank's level"
             if ph.get("still_water_level") == "reservoir" else "")
    coef_c = f", coef_c = {ph['coef_c']:g}" if "coef_c" in ph else ""
    ax.set_title("Hager & Schwalt weir: draining tank (the study's set-up" + coef_c + ")"
                 + by_volume + level, fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


#: the steady weir runs with today's default corners (sixteenth session on), by spacing
STEADY_RESULTS = ("hager_schwalt_sharp_corners.json", "hager_schwalt_dx0075_sharp_corners.json",
                  "hager_schwalt_dx005_sharp_corners.json")


def steady_errors(out: Path) -> dict:
    """``{dx: [(H_o sim, error %), ...]}`` of the steady weir runs (``STEADY_RESULTS``), where
    recorded."""
    res = {}
    for name in STEADY_RESULTS:
        f = out / name
        if not f.exists():
            continue
        for r in json.loads(f.read_text()).get("results", []):
            if not r.get("failed") and r.get("H_o") is not None:
                res.setdefault(r["dx"], []).append((r["H_o"], 100 * r["error"]))
    return {k: sorted(v) for k, v in res.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.01, help="particle spacing (m)")
    ap.add_argument("--t-end", type=float, default=16.0,
                    help="simulated time (s); the head falls to about 0.06 m by 16 s")
    ap.add_argument("--t-from", type=float, default=1.5,
                    help="start of the analysis (s): after the start-up surge over the crest")
    ap.add_argument("--window", type=float, default=0.5, help="averaging window (s)")
    ap.add_argument("--scheme", default=hs.WEIR_SCHEME, choices=sorted(SCHEMES))
    ap.add_argument("--coef-c", type=float, default=15.0,
                    help="sound speed c0 = coef_c sqrt(g h0), h0 the tank's initial depth "
                         "(weir_tank_case's default 15); the repulsive walls' force grows as "
                         "c0², so this also sets how far the water stands off the crest")
    ap.add_argument("--still-water-level", default="initial", choices=("initial", "reservoir"),
                    help="physics.still_water_level: the repulsive force's ε(z) scaled by the "
                         "initial fill (the default) or by the tank's level as it "
                         "falls (reservoir)")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--tag", default="")
    ap.add_argument("--keep", action="store_true", help="keep the HDF5 run file")
    ap.add_argument("--analyse-only", action="store_true",
                    help="analyse the kept run file of an earlier run (with --keep) again")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "validation"))
    args = ap.parse_args(argv)

    out = Path(args.out)
    runs = out / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    stem = f"draining_tank_dx{args.dx:g}" + (f"_{args.tag}" if args.tag else "")
    h5 = runs / f"{stem}.h5"
    if args.analyse_only:
        if not (h5.exists() and (out / f"{stem}.json").exists()):
            ap.error(f"--analyse-only needs {h5} and {out / stem}.json from a run with --keep")
        res = json.loads((out / f"{stem}.json").read_text())
        run = res["run"]
    else:
        case = hs.weir_tank_case(args.dx, args.scheme, t_end=args.t_end, threads=args.threads,
                                 path=h5, coef_c=args.coef_c,
                                 physics={"still_water_level": args.still_water_level})
        run = run_case(case, h5, log=lambda msg: print(msg, file=sys.stderr, flush=True))
        if run["error"]:
            print(f"run stopped: {run['error']}", file=sys.stderr)
        res = {"dx": args.dx, "scheme": args.scheme, "t_end": args.t_end, "run": run,
               "physics": case.physics,
               "command": "PYTHONPATH=src python3 benchmarks/validation/draining_tank.py "
                          + " ".join(argv if argv is not None else sys.argv[1:])}
    analysis = hs.analyse_draining_tank(h5, args.t_from, args.window)
    res["analysis"] = analysis
    write_json(out / f"{stem}.json", res)
    write_csv(out / f"{stem}.csv",
              [{"t_s": w["t"], "H_o_m": w["H_o"], "q_m2s": w["q"],
                "q_exp_at_H_m2s": w["q_exp_at_H"], "error_pct": 100 * w["error"],
                "q_storage_m2s": w["q_storage"],
                "in_measured_range": w["in_range"]} for w in analysis["windows"]])
    figure(res, steady_errors(out), out / f"{stem}.png")
    if not args.keep:
        remove_run_files(h5)
    print(f"{'t (s)':>6} {'H_o (m)':>8} {'q (m2/s)':>9} {'q stored':>9} {'error':>7}")
    for w in analysis["windows"]:
        flag = "" if w["in_range"] else "  (outside measured heads)"
        print(f"{w['t']:6.2f} {w['H_o']:8.4f} {w['q']:9.5f} {w['q_storage']:9.5f} "
              f"{100 * w['error']:+6.1f}%{flag}")
    ok = [w["error"] for w in analysis["windows"] if w["in_range"]]
    if ok:
        print(f"in the measured range: {100 * np.min(ok):+.1f} ... {100 * np.max(ok):+.1f} %  "
              f"(wall {run['wall_s']:.0f} s, {run['steps']} steps, "
              f"{run['particles_initial']} particles)")
    vol = analysis["volume_error"]
    _, _, study = hs.measured()
    print("error by volume (the water passed against the law's at the simulated heads):")
    print(f"{'heads (m)':>15} {'frames':>6} {'t (s)':>11} {'error':>7}  study dx = {args.dx:g} m")
    for k, v in enumerate([vol["all"]] + vol["by_head"]):
        ref = (f"{study[args.dx][k - 1]:+.1f} %" if k and args.dx in study
               else "" if k else "(all heads)")
        err = f"{100 * v['error']:+6.1f}%" if v["frames"] else "    -"
        span = (f"{v['t_first']:5.2f}-{v['t_last']:5.2f}" if v["frames"] else "-")
        print(f"{v['H_lo']:.4f}-{v['H_hi']:.4f} {v['frames']:6d} {span:>11} {err:>7}  {ref}")
    print(f"wrote {out / stem}.csv, .json, .png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
