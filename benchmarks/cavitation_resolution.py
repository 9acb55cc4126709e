"""Is the cavitation index converged in the particle spacing?  The same group-2 task run at two
spacings, compared step edge by step edge.

For every finished group-2 task JSON in ``--fine`` this script finds the task of the same case
and ``h_c/h_s`` in ``--coarse`` and sets side by side, at each step edge: the cavitation index
with either reference velocity (``analysis.cavitation.sigma_min_prototype_steps`` with
``V_o = q/d``, ``..._vmax`` with the profile's ``V_max``), the edge's mean velocity ``q/d`` and
the lowest time-averaged Oger gauge pressure of its tread and riser
(``analysis.step_pressures``; model scale, and ×λ at prototype scale, Froude similarity).
``σ = 2 (P_atm + p - P_v) / (ρ V_o²)`` (SPEC §3), so a change of σ between spacings is
either the pressure or the velocity; the table says which.  Reads the JSONs only.

    python benchmarks/cavitation_resolution.py --coarse docs/study_cavitation_sharp \\
        --fine docs/study_cavitation_dx0005 --out benchmarks/results/cavitation_resolution

Writes OUT.csv (one row per pair of tasks), OUT.json (the rows, the per-edge series and the
command) and OUT.png (σ and the lowest face pressure along the chute, one column per pair).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from sphillway.study import record_from_result, results_from_folder


def load_group2(folder: Path) -> dict:
    """Finished group-2 task JSONs of a folder, keyed by (case id, target h_c/h_s)."""
    tasks = {}
    for result in results_from_folder(folder):
        rec = record_from_result(result)
        if rec is None or rec["group"] != 2:
            continue
        key = (rec["case_id"], round(float(result["parameters"]["hc_over_hs_target"]), 4))
        tasks[key] = result
    return tasks


def edge_series(result: dict) -> dict:
    """Per step edge: σ with q/d and with V_max (prototype), q/d (model, m/s) and the lowest
    time-averaged face pressure (model, Pa) over the tread and riser gauges."""
    a = result["analysis"]
    cav = a["cavitation"]
    p_min = []
    for faces in a["step_pressures"]:
        values = [v for face in ("tread", "riser") for v in faces[face]["p"]
                  if v is not None and np.isfinite(v)]
        p_min.append(min(values) if values else float("nan"))
    # np.asarray(..., float) reads JSON null (an edge with no reading) as nan
    return {"L": np.asarray(a["steps"]["L"], dtype=float).tolist(),
            "sigma": np.asarray(cav["sigma_min_prototype_steps"], dtype=float).tolist(),
            "sigma_vmax": np.asarray(cav["sigma_min_prototype_steps_vmax"], dtype=float).tolist(),
            "V_mean": np.asarray(a["steps"]["V_mean"], dtype=float).tolist(),
            "p_min_model": p_min,
            "prototype_scale": float(cav["prototype_scale"])}


def pair_row(key, coarse: dict, fine: dict) -> dict:
    row = {"case_id": key[0], "hc_over_hs_target": key[1]}
    for tag, result in (("coarse", coarse), ("fine", fine)):
        s = edge_series(result)
        sigma = np.asarray(s["sigma"], dtype=float)
        j = int(np.nanargmin(sigma))
        lam = s["prototype_scale"]
        row.update({
            f"dx_{tag}": float(result["parameters"]["dx"]),
            f"q_model_{tag}": float(record_from_result(result)["q"]),
            f"particles_{tag}": int(result["run"]["particles"]),
            f"wall_s_{tag}": float(result["wall_s"]),
            f"threads_{tag}": int(result.get("threads", 1)),
            f"sigma_min_{tag}": float(sigma[j]),
            f"sigma_min_vmax_{tag}": float(np.nanmin(s["sigma_vmax"])),
            f"edge_of_sigma_min_{tag}": j + 1,
            f"V_mean_at_min_{tag}": float(s["V_mean"][j]),
            f"p_at_min_prototype_kPa_{tag}": float(s["p_min_model"][j]) * lam / 1000.0,
            f"p_lowest_prototype_kPa_{tag}": float(np.nanmin(s["p_min_model"])) * lam / 1000.0,
        })
    return row


def plot(pairs, out_png: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(pairs)
    fig, axes = plt.subplots(2, n, figsize=(5.2 * n, 6.4), squeeze=False, sharex="col")
    for k, (key, series) in enumerate(pairs):
        ax_s, ax_p = axes[0, k], axes[1, k]
        for tag, style, colour in (("coarse", "o-", "C0"), ("fine", "s-", "C3")):
            s = series[tag]
            label = f"dx = {s['dx']:g} m"
            edges = np.arange(1, len(s["sigma"]) + 1)
            ax_s.plot(edges, s["sigma"], style, ms=3, color=colour, label=f"{label}, V_o = q/d")
            ax_s.plot(edges, s["sigma_vmax"], style.replace("-", "--"), ms=3, color=colour,
                      alpha=0.5, label=f"{label}, V_o = V_max")
            ax_p.plot(edges, np.asarray(s["p_min_model"]) * s["prototype_scale"] / 1000.0,
                      style, ms=3, color=colour, label=label)
        ax_s.axhline(0.6, color="k", lw=0.8, ls="--")
        ax_s.set_ylim(0.3, 1.6)
        ax_s.set_title(f"{key[0]}, h_c/h_s = {key[1]:g}")
        ax_s.set_ylabel("σ at prototype scale")
        ax_s.legend(fontsize=7)
        ax_p.axhline(0.0, color="k", lw=0.8)
        ax_p.set_xlabel("step edge (from the crest)")
        ax_p.set_ylabel("lowest face pressure, prototype (kPa)")
        ax_p.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--coarse", required=True, type=Path, help="folder of task JSONs, coarser dx")
    ap.add_argument("--fine", required=True, type=Path, help="folder of task JSONs, finer dx")
    ap.add_argument("--out", required=True, type=Path, help="output prefix (no suffix)")
    args = ap.parse_args(argv)
    coarse, fine = load_group2(args.coarse), load_group2(args.fine)
    keys = [k for k in sorted(fine) if k in coarse]
    if not keys:
        print(f"no group-2 task of {args.fine} has a match in {args.coarse}", file=sys.stderr)
        return 1
    rows, pairs = [], []
    for key in keys:
        rows.append(pair_row(key, coarse[key], fine[key]))
        series = {}
        for tag, result in (("coarse", coarse[key]), ("fine", fine[key])):
            series[tag] = {**edge_series(result), "dx": float(result["parameters"]["dx"])}
        pairs.append((key, series))
    for r in rows:
        print(f"{r['case_id']} h_c/h_s = {r['hc_over_hs_target']:g}: "
              f"q {r['q_model_coarse']:.4f} -> {r['q_model_fine']:.4f} m2/s, "
              f"sigma_min (q/d) {r['sigma_min_coarse']:.3f} -> {r['sigma_min_fine']:.3f}, "
              f"(V_max) {r['sigma_min_vmax_coarse']:.3f} -> {r['sigma_min_vmax_fine']:.3f}, "
              f"lowest face pressure {r['p_lowest_prototype_kPa_coarse']:+.1f} -> "
              f"{r['p_lowest_prototype_kPa_fine']:+.1f} kPa (prototype)")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with open(args.out.with_suffix(".csv"), "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    command = "python benchmarks/cavitation_resolution.py " + " ".join(
        argv if argv is not None else sys.argv[1:])
    args.out.with_suffix(".json").write_text(json.dumps(
        {"command": command, "rows": rows,
         "series": [{"case_id": k[0], "hc_over_hs_target": k[1], **s} for k, s in pairs]},
        indent=1))
    plot(pairs, args.out.with_suffix(".png"))
    print(f"wrote {args.out}.csv, .json, .png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
