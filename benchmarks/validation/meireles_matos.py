"""Meireles & Matos (2009) stepped spillway: steady runs at the four measured discharges and
particle spacings; critical depth, clear-water depth, boundary layer, inception point,
velocity-profile exponent N and energy loss against their relations (issue 7).

Each run: the level-controlled inflow reach at 1.05 times the critical-flow head of the
target q, run to ``--t-end`` and time-averaged over the last ``--window`` seconds
(``sphillway.validation.meireles_matos``); the reference values are Meireles & Matos's
relations at the simulated crest discharge.  One simulation at a time.

    PYTHONPATH=src python3 benchmarks/validation/meireles_matos.py --dx 0.01
    PYTHONPATH=src python3 benchmarks/validation/meireles_matos.py --dx 0.005 --hc-hs 1.74

Writes to ``--out`` (default ``benchmarks/results/validation``): ``meireles_matos[_TAG].csv``
(one row per run), ``.json`` (everything, with the step-edge tables) and ``.png``
(d(L), δ(L) and the inception point; N; ΔH/H_o against L/L_i).  The CSV gives the
inception point read on the colour depth (``L_i_*``, ``d_i_*``) and on the equivalent depth
``d_eq`` (``L_i_eq_*``, ``d_i_eq_*``).  ``--import`` adds runs made
with ``run_spillway`` (its JSON) or kept under another tag (``meireles_matos_TAG.json``)
instead of repeating them; a run of the same dx, discharge and scheme is replaced.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from sphillway import hydraulics as hy
from sphillway.analysis.profiles import inception_point
from sphillway.validation import SCHEMES, meireles_matos as mm
from sphillway.validation.common import (VALIDATION_SCHEME, jsonable, remove_run_files, write_csv,
                                        write_json)

ROOT = Path(__file__).resolve().parents[2]


def _row_exp(q_target):
    return min(mm.measured(), key=lambda r: abs(r["q_exp_m2s"] - q_target))


def row_of(res):
    e, r = _row_exp(res["q_target"]), res["run"]

    def g(key, default):  # JSON stores NaN as null
        v = res.get(key, default)
        return default if v is None else v

    if "L_i_eq_error" not in res and "d_eq" in res.get("steps", {}):
        # a result from before the thirty-second session: read the d_eq inception point
        # from its step table, as analyse_spillway now does (no thirds: those need the frames)
        st = res["steps"]
        L_eq, d_eq = inception_point(*(np.array(st[k], float) for k in ("L", "d_eq", "delta")),
                                     res["dx"])
        res = {**res, "L_i_eq_error": L_eq / res["L_i_ref"] - 1 if math.isfinite(L_eq) else None,
               "d_i_eq_error": d_eq / res["d_i_ref"] - 1 if math.isfinite(d_eq) else None}
    return {
        "dx_m": res["dx"], "scheme": res["scheme"], "hc_over_hs": e["hc_over_hs"],
        "q_exp_m2s": e["q_exp_m2s"], "q_sim_m2s": g("q", math.nan),
        "q_dev_pct": 100 * (g("q", math.nan) / e["q_exp_m2s"] - 1),
        "d_crit_m": g("depth_critical", math.nan), "h_c_ref_m": g("h_c_ref", math.nan),
        "d_crit_error_pct": 100 * g("depth_error", math.nan),
        "d_band_error_pct": 100 * g("depth_band_error", math.nan),
        "L_i_m": g("L_i", math.nan), "L_i_ref_m": g("L_i_ref", math.nan),
        "L_i_error_pct": 100 * g("L_i_error", math.nan),
        "L_i_error_thirds_pct": ";".join(f"{100 * v:+.1f}" for v in g("L_i_error_windows", [])
                                         if v is not None),
        "L_i_study_m": e["L_i_sph_2013"], "L_i_study_error_pct": 100 * (e["L_i_sph_2013"] / e["L_i_exp_m"] - 1),
        "d_i_m": g("d_i", math.nan), "d_i_ref_m": g("d_i_ref", math.nan),
        "d_i_error_pct": 100 * g("d_i_error", math.nan),
        "L_i_eq_error_pct": 100 * g("L_i_eq_error", math.nan),
        "L_i_eq_error_thirds_pct": ";".join(
            f"{100 * v:+.1f}" for v in g("L_i_eq_error_windows", []) if v is not None),
        "d_i_eq_error_pct": 100 * g("d_i_eq_error", math.nan),
        "d_i_study_m": e["d_i_sph_2013"], "d_i_study_error_pct": 100 * (e["d_i_sph_2013"] / e["d_i_exp_m"] - 1),
        "d_L_error_max_pct": 100 * g("d_error_max", math.nan),
        "d_eq_L_error_max_pct": 100 * g("d_eq_error_max", math.nan), "N_mean": g("N_mean", math.nan),
        "A": g("A", math.nan), "A_r": g("A_r", math.nan),
        "particles": r["particles"], "steps": r["steps"], "wall_s": r["wall_s"],
        "inlet_backflow": r["n_out_inlet"], "failed": res["failed"],
    }


def figure(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in results if "steps" in r]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    for i, r in enumerate(sorted(ok, key=lambda r: (-r["dx"], r["q_target"]))):
        c, st = f"C{i % 10}", r["steps"]
        lab = f"q = {r['q']:.4f}, dx = {r['dx']:g}"
        L = np.array(st["L"])
        ax[0].plot(L, st["d"], "o-", color=c, ms=3, label=f"d, {lab}")
        ax[0].plot(L, np.array(st["delta"], dtype=float), "s:", color=c, ms=3)
        LL = np.linspace(0, L[-1], 100)
        ax[0].plot(LL, r["d_i_ref"] * hy.depth_ratio_meireles_matos_2009(LL, r["L_i_ref"]), "-",
                   color=c, lw=0.6)
        if "d_eq" in st:
            ax[0].plot(L, np.array(st["d_eq"], dtype=float), "v--", color=c, ms=3, lw=0.7)
        has_li = r["L_i"] is not None and math.isfinite(r["L_i"])
        L_eq = st.get("L_i_eq")  # None: not found, or a result from before the d_eq reading
        if has_li:
            ax[0].plot(r["L_i"], r["d_i"], "*", color=c, ms=12, mec="k")
        if L_eq is not None and math.isfinite(L_eq):
            ax[0].plot(L_eq, st["d_i_eq"], "X", color=c, ms=9, mec="k")
        ax[0].plot(r["L_i_ref"], r["d_i_ref"], "P", color=c, ms=9, mec="k")
        ax[1].plot(L, np.array(st["N"], dtype=float), "o-", color=c, ms=3, label=lab)
        if has_li:
            ax[2].plot(L / r["L_i"], st["dH_Ho"], "o", color=c, ms=3, label=f"{lab}, A = {r['A']:.3f}")
        elif L_eq is not None and math.isfinite(L_eq):  # no colour-depth inception point
            ax[2].plot(L / L_eq, st["dH_Ho"], "o", color=c, ms=3, mfc="none",
                       label=f"{lab}, L_i read on d_eq")
    ax[0].set_xlabel("L (m)")
    ax[0].set_ylabel("d (o), d_eq (v), δ (s) (m)")
    ax[0].set_title("lines: Meireles & Matos d(L); +: their (L_i, d_i); simulated *: on d, "
                    "X: on d_eq", fontsize=8)
    ax[0].legend(fontsize=6)
    ax[1].axhspan(4.4, 6.3, color="0.9", label="study: N 4.4-6.3")
    ax[1].set_xlabel("L (m)")
    ax[1].set_ylabel("power-law exponent N (–)")
    ax[1].legend(fontsize=6)
    xx = np.linspace(0, 1.5, 10)
    for name, a in hy.ENERGY_LOSS_A.items():
        ax[2].plot(xx, a * xx, ":", lw=0.8, label=f"{name}: A = {a}")
    ax[2].set_xlabel("L / L_i (–)")
    ax[2].set_ylabel("ΔH / H_o (–)")
    ax[2].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.01, 0.0075, 0.005])
    ap.add_argument("--hc-hs", type=float, nargs="+", default=[r["hc_over_hs"] for r in mm.measured()],
                    help="which of the four discharges (by h_c/h_s)")
    ap.add_argument("--scheme", default=VALIDATION_SCHEME, choices=sorted(SCHEMES))
    ap.add_argument("--t-end", type=float, default=mm.STEADY_DEFAULTS["t_end"])
    ap.add_argument("--window", type=float, default=mm.STEADY_DEFAULTS["window"])
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--tag", default="")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "validation"))
    ap.add_argument("--keep", action="store_true")
    ap.add_argument("--rerun", action="store_true")
    ap.add_argument("--report-only", action="store_true",
                    help="run nothing: rewrite the CSV and figure from the JSON")
    ap.add_argument("--import", dest="imports", nargs="*", default=[])
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = "meireles_matos" + (f"_{args.tag}" if args.tag else "")
    jpath = out / f"{stem}.json"
    results = json.loads(jpath.read_text())["results"] if jpath.exists() else []
    same = lambda a, b: (a["dx"], a["q_target"], a["scheme"]) == (b["dx"], b["q_target"], b["scheme"])
    for p in args.imports:
        # one run's JSON (run_spillway) or another tag's results file (its runs, each)
        data = json.loads(Path(p).read_text())
        for res in data.get("results", [data]):
            results = [r for r in results if not same(r, res)] + [res]
        print(f"imported {p}")
    rows = {r["hc_over_hs"]: r for r in mm.measured()}
    for dx in ([] if args.report_only else args.dx):
        for k in args.hc_hs:
            q = rows[k]["q_exp_m2s"]
            probe = {"dx": dx, "q_target": q, "scheme": args.scheme}
            if any(same(r, probe) for r in results) and not args.rerun:
                print(f"dx = {dx:g}, h_c/h_s = {k:g}: done before, skipped")
                continue
            results = [r for r in results if not same(r, probe)]
            t0 = time.perf_counter()
            res = mm.run_spillway(q, dx, out / "runs", args.scheme, t_end=args.t_end,
                                  window=args.window, threads=args.threads)
            res["command"] = " ".join(sys.argv)
            results.append(jsonable(res))
            print(f"dx = {dx:g} m, h_c/h_s = {k:g}: " +
                  (f"q = {res['q']:.4f}, d_c error {100 * res['depth_error']:+.1f} %, L_i = "
                   f"{res['L_i']:.3f} m ({100 * res['L_i_error']:+.1f} %), d_i = {res['d_i']:.4f} m "
                   f"({100 * res['d_i_error']:+.1f} %)" if "q" in res else "no result") +
                  f" ({time.perf_counter() - t0:.0f} s)", flush=True)
            if not args.keep:
                remove_run_files(out / "runs" / f"{res['name']}.h5")
            write_json(jpath, {"results": results})
    results.sort(key=lambda r: (-r["dx"], r["q_target"]))
    write_json(jpath, {"results": results})
    write_csv(out / f"{stem}.csv", [row_of(r) for r in results])
    figure(results, out / f"{stem}.png")
    print(f"wrote {out / stem}.csv/.json/.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
