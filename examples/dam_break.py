"""Dam break of Koshizuka & Oka (1996) with the Python API, compared with their measured
surge front.

A water column L = 0.146 m wide and 2L high stands against the left wall of a tank 4L long
and is released at t = 0.  The furthest fluid particle is recorded every millisecond and
plotted as x/L against the dimensionless time T = t sqrt(2g/L) next to the measured points,
with the last frame coloured by speed.

    python3 examples/dam_break.py --quick --out dam_break_out     # about 800 particles, < 1 min
    python3 examples/dam_break.py --out dam_break_out             # dx = L/40 (3200 particles)

Writes ``DIR/dam_break.h5`` (+ ``.xdmf`` for ParaView, ``.ckpt.h5`` checkpoint) and
``DIR/dam_break.png``.  The run can be continued with ``sphillway resume DIR/dam_break.h5
--until T``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import sphillway
from sphillway.plotting import draw_particles

L = 0.146  # column width (m)
G = 9.81
#: (T = t sqrt(2g/L), x_front/L) measured by Koshizuka & Oka (1996), the points with T >= 1
KOSHIZUKA_OKA = [(1.153, 1.505), (1.537, 1.892), (1.935, 2.241), (2.323, 2.615),
                 (2.719, 3.003), (3.096, 3.624)]


def build_case(quick: bool, out: Path, threads: int = 0) -> sphillway.Case:
    t_end = 3.15 / math.sqrt(2 * G / L)  # just past the last measured point (0.27 s)
    return sphillway.Case.from_dict({
        "case": {"kind": "dam_break", "name": "Koshizuka & Oka (1996)"},
        "geometry": {"column_width": L, "column_height": 2 * L, "tank_length": 4 * L,
                     "tank_height": 3 * L},
        "particles": {"dx": L / (20 if quick else 40)},
        "run": {"t_end": t_end, "output_interval": 0.01, "threads": threads},
        "output": {"path": str(out / "dam_break.h5")},
    })


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="coarse particles (dx = L/20)")
    ap.add_argument("--threads", type=int, default=None,
                    help="Numba threads (default: 1 with --quick, where parallel launches cost "
                         "more than they save, else all cores)")
    ap.add_argument("--out", default="dam_break_out", help="output folder")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    threads = args.threads if args.threads is not None else (1 if args.quick else 0)
    case = build_case(args.quick, out, threads)
    sim = sphillway.Simulation(case)
    history = []  # (T, x_front / L)
    scale = math.sqrt(2 * G / L)
    sim.add_callback(lambda s: history.append(
        (s.time * scale, s.particles.x[s.particles.kind == 0].max() / L)), 0.001)
    print(f"dam break: {sim.particles.n} particles, dx = {sim.constants.dx:.4g} m, "
          f"t_end = {case.run['t_end']:.3f} s")
    sim.run(output=case.output["path"], overwrite=True, log=print)

    hist = np.array(history)
    errors = [(np.interp(T, hist[:, 0], hist[:, 1]) - x) / x for T, x in KOSHIZUKA_OKA]
    print("surge front against Koshizuka & Oka (1996):")
    for (T, x), e in zip(KOSHIZUKA_OKA, errors):
        print(f"  T = {T:.3f}: measured x/L = {x:.3f}, computed {x * (1 + e):.3f} "
              f"({100 * e:+.1f} %)")
    print(f"leaks through the walls: {sim.leak_count()}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.5))
    a1.plot(hist[:, 0], hist[:, 1], "-", label=f"sphillway, dx = L/{round(L / sim.constants.dx)}")
    a1.plot(*np.array(KOSHIZUKA_OKA).T, "ko", label="Koshizuka & Oka (1996)")
    a1.set_xlabel("T = t sqrt(2g/L)")
    a1.set_ylabel("surge front x/L")
    a1.legend()
    a1.grid(alpha=0.3)
    pa = sim.particles
    state = {"x": pa.x, "z": pa.z, "u": pa.u, "w": pa.w, "kind": pa.kind}
    draw_particles(a2, state, sim.walls.x, sim.walls.z, "speed")
    a2.set_title(f"t = {sim.time:.3f} s")
    fig.tight_layout()
    png = out / "dam_break.png"
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
