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

from sphillway.case import Case
from sphillway.validation import hager_schwalt as hs
from sphillway.validation.common import jsonable, run_steady, write_csv, write_json

ROOT = Path(__file__).resolve().parents[2]


def corner_case(H_o, dx, variant, path, threads):
    """The weir case of ``hager_schwalt.weir_case`` with the corner ``variant``."""
    d = hs.weir_case(H_o, dx, path=path, threads=threads).to_dict()
    if variant in ("sharp", "mitre"):
        d["physics"]["convex_corners"] = variant
    elif variant.startswith("round:"):
        d["physics"]["convex_corners"] = "sharp"
        d["geometry"]["upstream_corner"] = "round"
        d["geometry"]["corner_radius"] = float(variant.split(":", 1)[1])
    else:
        raise SystemExit(f"--variants: {variant!r} is not sharp, mitre or round:R")
    return Case.from_dict(d)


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
        h5 = out / "runs" / f"{name}.h5"
        case = corner_case(args.head, args.dx, variant, h5, args.threads)
        t0 = time.perf_counter()
        res = run_steady(case, h5, lambda p, t: hs.analyse_weir(
            p, t, upstream_x=hs.upstream_section(args.head)),
            {"name": name, "H_o_exp": args.head, "dx": args.dx, "variant": variant},
            hs.STEADY_DEFAULTS["window"])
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
        for suffix in (".h5", ".xdmf", ".ckpt.h5"):
            (out / "runs" / f"{name}{suffix}").unlink(missing_ok=True)
        write_json(jpath, {"runs": jsonable(rows)})
        write_csv(out / "weir_corner.csv", rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
