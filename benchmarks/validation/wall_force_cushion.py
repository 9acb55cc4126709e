"""The repulsive wall's cushion on a weir crest: a steady Hager & Schwalt run whose wall force
takes its depth factor ε(z) from another still-water level (issue 7 diagnosis;
docs/validation.md, "The study's draining tank").

In the draining tank the force stays scaled by the initial fill (ε(z) from the level at rest
0.375 m above the crest) while the head falls, and the tank under-predicts the discharge.  This
runs the steady weir at one head twice, once as it is and once with the constants' still-water
level and depth ``z_swl = h0`` replaced by the tank's (0.776 m; the sound speed unchanged), and
reports the discharge error and how far the water stands off the crest (the 2nd percentile of
the fluid's height over the middle of the crest, above the crest line).

    PYTHONPATH=src python3 benchmarks/validation/wall_force_cushion.py --H-o 0.0844 --threads 2

Writes ``--out/wall_force_cushion[_TAG].json`` (default ``benchmarks/results/validation``);
the run files go to ``--out/runs/`` and are deleted unless ``--keep``.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

import sphillway
from sphillway.analysis import read_output
from sphillway.validation import hager_schwalt as hs
from sphillway.validation.common import remove_run_files, write_json

ROOT = Path(__file__).resolve().parents[2]


def tank_level(dx):
    """Still-water level (m above the tank floor) of the draining tank at rest
    (``hager_schwalt.weir_tank_case``): the weir's height plus the initial head."""
    g = hs.weir_tank_case(dx).geometry
    return g["weir_height"] + g["initial_head"]


def run(H_o, dx, level, threads, h5):
    case = hs.weir_case(H_o, dx, threads=threads, path=h5)
    sim = sphillway.Simulation(case)
    if level is not None:
        sim.constants = dataclasses.replace(sim.constants, z_swl=level, h0=level)
    k = sim.constants
    sim.run(output=h5, overwrite=True, progress=False)
    res = hs.analyse_weir(h5, case.run["t_end"] - 2.0)
    geo = read_output(h5, frames=[0]).geometry
    f = sphillway.read_frame(h5, -1)
    x0, L = geo.crest_x_upstream, geo.crest_length
    mid = ((f["kind"] == 0) & (f["x"] > x0 + 0.3 * L) & (f["x"] < x0 + 0.7 * L)
           & (f["z"] > geo.crest_z - 0.01))
    return {"z_swl": k.z_swl, "h0": k.h0, "c0": k.c0, "H_o": res["H_o"], "q": res["q"],
            "error": res["q"] / hs.experimental_discharge(res["H_o"]) - 1.0,
            "standoff_mm": 1000.0 * (float(np.percentile(f["z"][mid], 2)) - geo.crest_z)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--H-o", type=float, default=0.0844, help="measured head (m)")
    ap.add_argument("--dx", type=float, default=0.01)
    ap.add_argument("--level", type=float, default=None,
                    help="still-water level (m) for the wall force's depth factor (default: "
                         "the draining tank's at rest, 0.776 m)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--tag", default="")
    ap.add_argument("--keep", action="store_true")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "validation"))
    args = ap.parse_args(argv)
    level = tank_level(args.dx) if args.level is None else args.level
    out = Path(args.out)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    rows = {}
    for name, level in (("as_run", None), ("tank_level", level)):
        h5 = out / "runs" / f"cushion_{name}.h5"
        rows[name] = run(args.H_o, args.dx, level, args.threads, h5)
        r = rows[name]
        print(f"{name:>10}: z_swl {r['z_swl']:.3f} m, error {100 * r['error']:+.1f} %, "
              f"water {r['standoff_mm']:.1f} mm off the crest", flush=True)
        if not args.keep:
            remove_run_files(h5)
            h5.with_suffix(".json").unlink(missing_ok=True)
    stem = "wall_force_cushion" + (f"_{args.tag}" if args.tag else "")
    write_json(out / f"{stem}.json",
               {"H_o_measured": args.H_o, "dx": args.dx, "runs": rows,
                "command": "PYTHONPATH=src python3 benchmarks/validation/wall_force_cushion.py "
                           + " ".join(argv if argv is not None else sys.argv[1:])})
    print(f"wrote {out / stem}.json")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
