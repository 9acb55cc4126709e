"""Meireles & Matos (2009) spillway in the 2013 study's own set-up: the 7.5 m tank filled at
rest to 0.175 m above the crest, draining over the crest and down the chute for 15 s (SPEC §2;
issue 7, "also offer the study's draining-tank set-up for a like-for-like comparison").

The discharge falls as the tank drains (about 0.12 → 0.05 m²/s), sweeping the four measured
ones; consecutive windows are each read as a steady run at their own crest discharge
(``sphillway.validation.meireles_matos.analyse_spillway_tank``): the critical depth against
``(q²/g)^(1/3)``, the inception point against Meireles & Matos's relations at the window's
``q``.  For each measured discharge the window nearest to it is set beside our steady run
at the same spacing (``data/resolution_evidence.csv``) and the study's dx = 0.005 m values.

    PYTHONPATH=src python3 benchmarks/validation/spillway_tank.py --dx 0.01 --threads 2 --keep
    PYTHONPATH=src python3 benchmarks/validation/spillway_tank.py --dx 0.01 --threads 2 \
        --still-water-level reservoir --tag reservoir

Writes ``spillway_tank_dx<DX>[_TAG].csv`` (one row per window), ``.json`` and ``.png`` to
``--out`` (default ``benchmarks/results/validation``); the run file goes to ``runs/`` and is
deleted unless ``--keep`` (``--analyse-only`` reads a kept one again).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from sphillway import hydraulics as hy
from sphillway.validation import SCHEMES
from sphillway.validation import meireles_matos as mm
from sphillway.validation.common import remove_run_files, run_case, write_csv, write_json
from sphillway.validation.resolution import read_evidence

ROOT = Path(__file__).resolve().parents[2]


def steady_rows(dx) -> dict:
    """``{h_c/h_s: [evidence row, ...]}``: our steady runs of the spillway at ``dx``."""
    out = {}
    for r in read_evidence():
        if r["experiment"] == "meireles_matos_2009" and math.isclose(r["dx_m"], dx):
            out.setdefault(r["hc_over_hs_or_H_o_m"], []).append(r)
    return out


def _pct(v):
    return f"{100 * v:+6.1f}%" if v is not None and math.isfinite(v) else "     -"


def figure(res, steady, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    an = res["analysis"]
    win = an["windows"]
    ser = an["series"]
    fig, (ax_t, ax) = plt.subplots(1, 2, figsize=(15, 4.5), width_ratios=(1, 1.25))
    ax_t.plot(ser["t"], ser["q"], "-", lw=0.8, color="0.6", label="q, crest flux, per frame")
    t = [w["t"] for w in win]
    ax_t.plot(t, [w["q"] for w in win], "o-", ms=3, label="q, crest flux, window mean")
    ax_t.plot(t, [w["q_storage"] for w in win], "x", ms=5, label="q, fall of the stored water")
    ax_t.plot(t, [w["q_chute"] for w in win], "v", ms=4, label="q through the step edges")
    for row in mm.measured():
        ax_t.axhline(row["q_exp_m2s"], color="k", lw=0.5, ls=":")
        ax_t.text(ser["t"][-1], row["q_exp_m2s"], f" {row['hc_over_hs']:g}", fontsize=7,
                  va="center")
    ax_t.set_xlabel("t (s)")
    ax_t.set_ylabel("q (m²/s)")
    ax_t.set_title("the discharge as the tank drains (dotted: the four measured, by h_c/h_s)",
                   fontsize=9)
    ax_t.legend(fontsize=7)
    ax_t.grid(alpha=0.3)

    # the discharge does not fall monotonically (the tank's seiche), so windows are points
    hc_hs = [hy.critical_depth(w["q"]) / mm.H_S for w in win]
    for key, mark, label in (("depth_error", "o", "critical depth"),
                             ("L_i_error", "s", "L_i"), ("d_i_error", "^", "d_i")):
        ax.plot(hc_hs, [100 * w[key] for w in win], mark, ms=5,
                label=f"{label}, draining tank, each window")
    for k, (key, mark) in enumerate((("crest_error_pct", "o"), ("L_i_error_pct", "s"),
                                     ("d_i_error_pct", "^"))):
        pts = [(h, r[key]) for h, rows in steady.items() for r in rows if math.isfinite(r[key])]
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], mark, ms=7, mfc="none",
                    color=f"C{k}", label=f"steady inflow reach, dx = {res['dx']:g} m "
                    "(open, same colours)" if k == 0 else None)
    rows = mm.measured()
    ax.plot([r["hc_over_hs"] for r in rows],
            [100 * (r["L_i_sph_2013"] / r["L_i_exp_m"] - 1) for r in rows], "s--", color="k",
            ms=4, mfc="none", label="2013 study L_i, dx = 0.005 m")
    ax.plot([r["hc_over_hs"] for r in rows],
            [100 * (r["d_i_sph_2013"] / r["d_i_exp_m"] - 1) for r in rows], "^--", color="k",
            ms=4, mfc="none", label="2013 study d_i, dx = 0.005 m")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("$h_c/h_s$ of the window's crest discharge")
    ax.set_ylabel("error against the relation at that discharge (%)")
    level = ("\nthe wall force's ε(z) follows the tank's level"
             if res.get("physics", {}).get("still_water_level") == "reservoir" else "")
    ax.set_title(f"Meireles & Matos spillway: draining tank (the study's set-up), "
                 f"dx = {res['dx']:g} m" + level, fontsize=9)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # off the points
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.01, help="particle spacing (m)")
    ap.add_argument("--t-end", type=float, default=mm.TANK_DEFAULTS["t_end"],
                    help="simulated time (s); the study's 15 s")
    ap.add_argument("--t-from", type=float, default=2.0,
                    help="start of the analysis (s): after the start-up surge down the chute")
    ap.add_argument("--window", type=float, default=1.0, help="averaging window (s)")
    ap.add_argument("--scheme", default=mm.VALIDATION_SCHEME, choices=sorted(SCHEMES))
    ap.add_argument("--still-water-level", default="initial", choices=("initial", "reservoir"),
                    help="physics.still_water_level: the repulsive force's ε(z) scaled by the "
                         "initial fill (the default) or by the tank's level as it falls "
                         "(reservoir; on the weir's tank it took 7 points off the deficit)")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--tag", default="")
    ap.add_argument("--keep", action="store_true", help="keep the HDF5 run file")
    ap.add_argument("--analyse-only", action="store_true",
                    help="analyse the kept run file of an earlier run (with --keep) again")
    ap.add_argument("--run-file", default="",
                    help="with --analyse-only: this HDF5 run file instead of the kept one")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "validation"))
    args = ap.parse_args(argv)

    out = Path(args.out)
    runs = out / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    stem = f"spillway_tank_dx{args.dx:g}" + (f"_{args.tag}" if args.tag else "")
    h5 = Path(args.run_file) if args.run_file else runs / f"{stem}.h5"
    command = ("PYTHONPATH=src python3 benchmarks/validation/spillway_tank.py "
               + " ".join(argv if argv is not None else sys.argv[1:]))
    if args.analyse_only:
        if not h5.exists():
            ap.error(f"--analyse-only needs {h5} (a run kept with --keep, or --run-file)")
        old = out / f"{stem}.json"
        res = json.loads(old.read_text()) if old.exists() else {"dx": args.dx, "run": {}}
        res["analysis_command"] = command
    else:
        case = mm.spillway_tank_case(args.dx, args.scheme, t_end=args.t_end,
                                     threads=args.threads, path=h5,
                                     physics={"still_water_level": args.still_water_level})
        run = run_case(case, h5, log=lambda msg: print(msg, file=sys.stderr, flush=True))
        if run["error"]:
            print(f"run stopped: {run['error']}", file=sys.stderr)
        res = {"dx": args.dx, "scheme": args.scheme, "t_end": args.t_end, "run": run,
               "physics": case.physics, "geometry": case.geometry, "command": command}
    analysis = mm.analyse_spillway_tank(h5, args.t_from, args.window)
    res["analysis"] = analysis
    write_json(out / f"{stem}.json", res)
    write_csv(out / f"{stem}.csv",
              [{"t_s": w["t"], "q_m2s": w["q"], "q_change_pct": 100 * w["q_change"],
                "q_storage_m2s": w["q_storage"], "q_chute_m2s": w["q_chute"],
                "hc_over_hs": hy.critical_depth(w["q"]) / mm.H_S, "H_o_m": w["H_o"],
                "critical_depth_error_pct": 100 * w["depth_error"],
                "L_i_m": w["L_i"], "L_i_ref_m": w["L_i_ref"], "L_i_error_pct": 100 * w["L_i_error"],
                "L_i_eq_error_pct": 100 * w["L_i_eq_error"],
                "d_i_error_pct": 100 * w["d_i_error"], "d_i_eq_error_pct": 100 * w["d_i_eq_error"],
                "N_mean": w["N_mean"], "A": w["A"]} for w in analysis["windows"]])
    steady = steady_rows(args.dx)
    figure(res, steady, out / f"{stem}.png")
    if not args.keep and not args.analyse_only:
        remove_run_files(h5)

    print(f"{'t (s)':>6} {'q (m2/s)':>9} {'q stored':>9} {'q chute':>8} {'h_c/h_s':>7} "
          f"{'crit depth':>10} {'L_i':>7} {'L_i d_eq':>8} {'d_i':>7}")
    for w in analysis["windows"]:
        print(f"{w['t']:6.2f} {w['q']:9.5f} {w['q_storage']:9.5f} {w['q_chute']:8.5f} "
              f"{hy.critical_depth(w['q']) / mm.H_S:7.2f} {_pct(w['depth_error']):>10} "
              f"{_pct(w['L_i_error']):>7} {_pct(w['L_i_eq_error']):>8} {_pct(w['d_i_error']):>7}")
    print("nearest window to each measured discharge, beside the steady run(s) at this dx:")
    for row, pick in zip(mm.measured(), analysis["by_discharge"]):
        st = steady.get(row["hc_over_hs"], [])
        st_txt = "; ".join(f"steady s{r['session']}: crit {r['crest_error_pct']:+.1f} %, "
                           f"L_i {r['L_i_error_pct']:+.1f} %" for r in st) or "no steady run"
        if pick is None:
            print(f"  {row['hc_over_hs']:g}: no window within 10 % of q = {row['q_exp_m2s']}")
            continue
        print(f"  {row['hc_over_hs']:g}: t = {pick['t']:.2f} s, q {_pct(pick['q_offset'])} of "
              f"the measured; crit {_pct(pick['depth_error'])}, L_i {_pct(pick['L_i_error'])}, "
              f"d_i {_pct(pick['d_i_error'])}  ({st_txt})")
    run = res.get("run") or {}
    if run:
        print(f"wall {run.get('wall_s', math.nan):.0f} s, {run.get('steps')} steps, "
              f"{run.get('particles_initial')} particles")
    print(f"wrote {out / stem}.csv, .json, .png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
