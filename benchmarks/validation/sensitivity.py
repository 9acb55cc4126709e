"""The 2013 study's sensitivity analysis redone on the Hager & Schwalt weir (issue 7, item 5).

For each head and each numerical scheme (``sphillway.validation.SCHEMES``: the study's
techniques by the column names of ``data/hager_schwalt_1994_techniques.csv``, plus δ-SPH,
mDBC and the other modern options) one steady level-controlled weir run
(:func:`sphillway.validation.hager_schwalt.run_weir`), and its discharge error at the
simulated head; the table puts ours beside the study's (which is at dx = 0.0075 m).

    python benchmarks/validation/sensitivity.py                      # dx 0.0075, 3 heads
    python benchmarks/validation/sensitivity.py --dx 0.01 --heads 0.1392
    python benchmarks/validation/sensitivity.py --report-only        # table from the JSON

Each run's JSON goes to ``OUT/runs/`` and finished runs are not run again, so the script can
be stopped and restarted.  Writes ``OUT/sensitivity_dx<dx>.csv`` (one row per head, one
column per scheme, our error and the study's in %), ``.md`` (the same as a table) and
``.png`` (one panel per head: our error beside the study's for each scheme; a run the guard
stopped is drawn as a hatched bar at the error of its last window, or marked "stopped").
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: the study's columns first, then the options the study did not have
DEFAULT_SCHEMES = ["staggered", "cartesian_repulsive", "dynamic", "kernel_correction",
                   "kernel_gradient_correction", "shepard", "mls", "riemann",
                   "kernel_correction+riemann", "riemann_limited",
                   "kernel_correction+riemann_limited", "delta", "delta_fourtakas",
                   "mdbc+delta_fourtakas", "artificial+delta_fourtakas"]


def study_errors() -> dict:
    """``{(H_o, scheme): error %}`` of the study's table (dx = 0.0075 m)."""
    from sphillway.validation.common import read_data

    out = {}
    for row in read_data("hager_schwalt_1994_techniques.csv"):
        for k, v in row.items():
            if k != "H_o_m":
                out[(round(row["H_o_m"], 4), k)] = v
    return out


def cell(res) -> str:
    """Our error in % (or why there is none) for the table."""
    if res is None:
        return "not run"
    e = res.get("error")
    ok = e is not None and math.isfinite(e)
    if res.get("failed"):
        # the guard stopped it (no density filter: the density ratio left [0.9, 1.1]); the
        # error of the last window before the stop, where there is one
        t = res.get("run", {}).get("t", float("nan"))
        return (f"({100 * e:+.1f}) stopped at {t:.2f} s" if ok else f"stopped at {t:.2f} s")
    return f"{100 * e:+.1f}" if ok else "n/a"


def plot(path, heads, schemes, results, study) -> None:
    """One panel per head: our discharge error (%) beside the study's, scheme by scheme."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(1, len(heads), figsize=(4.2 * len(heads), 0.42 * len(schemes) + 1.6),
                             sharey=True, squeeze=False)
    y = np.arange(len(schemes))
    for ax, H in zip(axes[0], heads):
        for i, s in enumerate(schemes):
            r = results.get((H, s))
            st = study.get((round(H, 4), s))
            if st is not None:
                ax.barh(i + 0.2, st, height=0.38, color="0.6")
            if r is None:
                ax.text(0, i - 0.2, " not run", va="center", fontsize=7)
                continue
            e = r.get("error")
            ok = e is not None and math.isfinite(e)
            if r.get("failed"):
                t = r.get("run", {}).get("t", float("nan"))
                if ok:
                    ax.barh(i - 0.2, 100 * e, height=0.38, color="none", edgecolor="C0",
                            hatch="///")
                ax.text(0, i - 0.2, f" stopped at {t:.2f} s", va="center", fontsize=7)
            elif ok:
                ax.barh(i - 0.2, 100 * e, height=0.38, color="C0")
        ax.axvline(0, color="k", lw=0.8)
        for b in (-3, 3):
            ax.axvline(b, color="k", lw=0.5, ls=":")
        ax.set_title(f"H_o = {H:.4f} m")
        ax.set_xlabel("discharge error (%)")
        ax.grid(axis="x", alpha=0.3)
    axes[0][0].set_yticks(y)
    axes[0][0].set_yticklabels(schemes, fontsize=8)
    axes[0][0].invert_yaxis()
    # explicit patches: an empty barh() gives a legend entry without its colour
    from matplotlib.patches import Patch
    axes[0][0].legend(handles=[Patch(color="0.6", label="2013 study (dx = 0.0075 m)"),
                               Patch(color="C0", label="sphillway")],
                      fontsize=7, loc="lower left")
    fig.suptitle("Hager & Schwalt weir: discharge error by numerical scheme "
                 "(dotted: the 3 % target)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.0075)
    ap.add_argument("--heads", type=float, nargs="+", default=[0.2047, 0.1392, 0.0607])
    ap.add_argument("--schemes", nargs="+", default=DEFAULT_SCHEMES)
    ap.add_argument("--t-end", type=float, default=None, help="s (default: the steady runs')")
    ap.add_argument("--window", type=float, default=None, help="averaging window (s)")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "validation"))
    ap.add_argument("--report-only", action="store_true", help="only rebuild the table")
    args = ap.parse_args(argv)

    from sphillway.validation import SCHEMES
    from sphillway.validation import hager_schwalt as hs
    from sphillway.validation.common import remove_run_files

    unknown = [s for s in args.schemes if s not in SCHEMES]
    if unknown:
        ap.error(f"unknown scheme(s) {unknown}; allowed: {', '.join(SCHEMES)}")
    out = Path(args.out)
    runs = out / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    results = {}
    for H in args.heads:
        for scheme in args.schemes:
            name = f"sens_{scheme}_H{H:.4f}_dx{args.dx:g}"
            path = runs / f"{name}.json"
            if path.exists():
                results[(H, scheme)] = json.loads(path.read_text())
                continue
            if args.report_only:
                results[(H, scheme)] = None
                continue
            kw = {}
            if args.t_end:
                kw["t_end"] = args.t_end
            res = hs.run_weir(H, args.dx, runs, scheme, window=args.window, name=name,
                              threads=args.threads, **kw)
            remove_run_files(runs / f"{name}.h5")  # keep the JSON only
            results[(H, scheme)] = res
            print(f"H_o = {H:.4f} m  {scheme:28s} {cell(res):>16s}  "
                  f"({res['run']['wall_s']:.0f} s)", flush=True)

    study = study_errors()
    stem = out / f"sensitivity_dx{args.dx:g}"
    with open(f"{stem}.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["# discharge error (%) at the simulated head, Hager & Schwalt weir; "
                    f"sphillway at dx = {args.dx:g} m (level-controlled inflow reach), the "
                    "2013 study at dx = 0.0075 m (draining tank)"])
        w.writerow(["H_o_m"] + [c for s in args.schemes for c in (s, f"{s}_study_2013")])
        for H in args.heads:
            row = [H]
            for s in args.schemes:
                r = results.get((H, s))
                e = r.get("error") if r and not r.get("failed") else None
                row += ["" if e is None else f"{100 * e:.2f}",
                        "" if (round(H, 4), s) not in study else f"{study[(round(H, 4), s)]:.2f}"]
            w.writerow(row)
    lines = ["| scheme | " + " | ".join(f"H_o = {H:.4f} m: ours / study" for H in args.heads)
             + " | wall (s) |", "|---|" + "---:|" * (len(args.heads) + 1)]
    for s in args.schemes:
        cells, walls = [], []
        for H in args.heads:
            r = results.get((H, s))
            st = study.get((round(H, 4), s))
            cells.append(f"{cell(r)} / {'-' if st is None else f'{st:+.1f}'}")
            if r is not None:
                walls.append(f"{r['run']['wall_s']:.0f}")
        lines.append(f"| {s} | " + " | ".join(cells) + f" | {', '.join(walls)} |")
    Path(f"{stem}.md").write_text("\n".join(lines) + "\n")
    plot(f"{stem}.png", args.heads, args.schemes, results, study)
    print("\n".join(lines))
    print(f"wrote {stem}.csv, {stem}.md and {stem}.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
