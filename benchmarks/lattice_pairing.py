"""Does the particle lattice stay ordered in water at rest?  The pairing instability.

A still tank (1.0 m x 0.5 m of water, dx = 0.02 m, repulsive walls, 2 s) for each kernel and
smoothing length: the nearest fluid neighbour of every fluid particle, in units of dx, at
0.25 s intervals.  On the initial Cartesian lattice it is exactly 1 dx; a kernel that pairs
particles drives the median towards 0.5 dx (for particles placed at random with the same
density, the median is sqrt(ln 2 / pi) = 0.47 dx).

    PYTHONPATH=src python3 benchmarks/lattice_pairing.py            # about 2 minutes, 1 thread

Writes ``benchmarks/results/lattice_pairing.json`` and ``.png``.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import time
from pathlib import Path

import numpy as np

import sphillway
from sphillway.analysis import lattice_order

ROOT = Path(__file__).resolve().parents[1]

#: (label, physics overrides): coef_h = 0.92 is h = 1.3 dx (the default), 0.85 is 1.2 dx,
#: 0.80 is 1.13 dx; the validation scheme is Fourtakas delta-SPH without XSPH
CONFIGS = [
    ("cubic spline, h = 1.3 dx (default)", {}),
    ("cubic spline, h = 1.2 dx", {"coef_h": 0.85}),
    ("cubic spline, h = 1.13 dx", {"coef_h": 0.80}),
    ("cubic spline, h = 1.3 dx, validation scheme", {"density_filter": "delta_fourtakas", "xsph": 0.0}),
    ("Wendland, h = 1.3 dx", {"kernel": "wendland"}),
    ("Wendland, h = 1.3 dx, validation scheme", {"kernel": "wendland", "density_filter": "delta_fourtakas", "xsph": 0.0}),
    ("quadratic, h = 1.3 dx", {"kernel": "quadratic"}),
    ("Gaussian, h = 1.3 dx", {"kernel": "gaussian"}),
]


def nearest_neighbour(sim, dx):
    """Median, 10th percentile and fraction below 0.5 dx of the nearest-fluid-neighbour
    distance (in dx) of the fluid particles."""
    r = lattice_order(sim.particles, dx)
    return r["median"], r["p10"], r["paired_fraction"]


def run(physics, dx=0.02, t_end=2.0, every=0.25, threads=1):
    case = sphillway.Case.from_dict({
        "case": {"kind": "still_tank"},
        "geometry": {"length": 1.0, "depth": 0.5, "height": 0.7},
        "particles": {"dx": dx},
        "physics": physics,
        "run": {"t_end": t_end, "output_interval": t_end, "threads": threads},
    })
    sim = sphillway.Simulation(case)
    rows = [(0.0, *nearest_neighbour(sim, dx))]
    for t in np.arange(every, t_end + 1e-9, every):
        sim.run(until=float(t), progress=False)
        rows.append((float(t), *nearest_neighbour(sim, dx)))
    return rows


def figure(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for i, r in enumerate(results):
        t = [row[0] for row in r["rows"]]
        med = [row[1] for row in r["rows"]]
        ax.plot(t, med, marker="o", ms=3, color=f"C{i}", label=r["label"])
    ax.axhline(math.sqrt(math.log(2) / math.pi), color="k", ls=":", lw=1,
               label="random placement (0.47 dx)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("median nearest-neighbour distance / dx")
    ax.set_ylim(0.3, 1.05)
    ax.set_title("Still tank, dx = 0.02 m, repulsive walls")
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    args = ap.parse_args(argv)
    results = []
    for label, physics in CONFIGS:
        t0 = time.perf_counter()
        rows = run(physics, t_end=args.t_end, threads=args.threads)
        results.append({"label": label, "physics": physics, "rows": rows,
                        "wall_s": time.perf_counter() - t0})
        print(f"{label:48s} " + "  ".join(f"{r[1]:.2f}" for r in rows[::2]) +
              f"   (median nn / dx at t = 0, 0.5, 1, ... s; {results[-1]['wall_s']:.0f} s)",
              flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    meta = {"machine": platform.processor() or platform.machine(), "python": platform.python_version(),
            "command": "PYTHONPATH=src python3 benchmarks/lattice_pairing.py",
            "columns": ["t_s", "nn_median_dx", "nn_p10_dx", "fraction_below_half_dx"]}
    (out / "lattice_pairing.json").write_text(json.dumps({**meta, "results": results}, indent=1))
    figure(results, out / "lattice_pairing.png")
    print(f"wrote {out / 'lattice_pairing.json'} and .png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
