"""Hager & Schwalt weir: the discharge error against the shape of the crest's upstream corner
(docs/validation.md, "Sharp corners"; issue 7).

The weir's discharge is set by the separation at its sharp upstream corner, so it depends on
how the repulsive wall row draws that corner (``physics.convex_corners``) and on a real
rounding of it (``geometry.upstream_corner = "round"``, ``corner_radius``).  Each variant is
one steady run of ``sphillway.validation.hager_schwalt`` (the weir scheme, level-controlled
reach, 6 s, last 2 s averaged):

    PYTHONPATH=src python3 benchmarks/validation/weir_corner.py --dx 0.005 --head 0.0607 \\
        --variants sharp mitre round:0.005 round:0.01 --threads 1

``sharp`` / ``mitre``: the sharp corner with that row; ``round:R``: a quarter-circle corner
of radius R (m), drawn with the ``sharp`` row.  Writes ``weir_corner.csv`` and ``.json`` to
``--out`` (default ``benchmarks/results/validation``), adding to the runs already there.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

from sphillway.validation import hager_schwalt as hs
from sphillway.validation.common import jsonable, remove_run_files, write_csv, write_json

ROOT = Path(__file__).resolve().parents[2]


def corner_keys(variant):
    """``(physics, geometry)`` keys of the corner ``variant``, laid over
    ``hager_schwalt.weir_case``."""
    if variant in ("sharp", "mitre"):
        return {"convex_corners": variant}, {}
    if variant.startswith("round:"):
        return ({"convex_corners": "sharp"},
                {"upstream_corner": "round", "corner_radius": float(variant.split(":", 1)[1])})
    raise SystemExit(f"--variants: {variant!r} is not sharp, mitre or round:R")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.005)
    ap.add_argument("--head", type=float, default=0.0607, help="measured H_o (m)")
    ap.add_argument("--variants", nargs="+", default=["sharp", "mitre", "round:0.005"])
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "validation"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    jpath = out / "weir_corner.json"
    rows = json.loads(jpath.read_text())["runs"] if jpath.exists() else []
    for variant in args.variants:
        name = f"weir_corner_H{args.head:.4f}_dx{args.dx:g}_{variant.replace(':', '')}"
        physics, geometry = corner_keys(variant)
        t0 = time.perf_counter()
        res = hs.run_weir(args.head, args.dx, out / "runs", name=name, threads=args.threads,
                          physics=physics, geometry=geometry)
        row = {"dx_m": args.dx, "H_o_exp_m": args.head, "variant": variant,
               "H_o_sim_m": res.get("H_o", math.nan), "q_sim_m2s": res.get("q", math.nan),
               "error_pct": 100 * res.get("error", math.nan),
               "q_std_pct": 100 * res.get("q_std", math.nan),
               "failed": res["failed"], "particles": res["run"]["particles_initial"],
               "wall_s": round(time.perf_counter() - t0, 1)}
        print(", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                        for k, v in row.items()), flush=True)
        rows = [r for r in rows if (r["dx_m"], r["H_o_exp_m"], r["variant"]) !=
                (args.dx, args.head, variant)] + [row]
        remove_run_files(out / "runs" / f"{name}.h5")
        write_json(jpath, {"runs": jsonable(rows)})
        write_csv(out / "weir_corner.csv", rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
