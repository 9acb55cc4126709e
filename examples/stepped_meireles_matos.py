"""Stepped spillway of Meireles & Matos (2009) with the Python API: the first skimming flow
down ten steps from a tank at rest, analysed at every step edge.

The preset ``meireles_matos_2009`` is a broad-crested weir 0.5 m high and long with a round
upstream corner and ten steps of 0.05 m x 0.10 m (1V:2H), fed by a tank filled to 0.175 m
above the crest.  The last frames are analysed by ``sphillway.analysis`` (discharge at the
critical section, and depth, mean velocity and relative energy loss at each step edge) and
the computed discharge is set beside the Meireles & Matos relation for the inception point.
The run starts from rest and the tank drains, so these are transient values.

Open boundaries (inflow/outflow buffers) do not exist yet: water that passes the open end
past the apron stops the run with a SimulationError.  ``--quick`` (dx = h_s/3 = 0.0167 m, a
0.75 m tank, 0.95 s, one thread) ends just before that happens (at t = 1.0 s, measured); at
this spacing the flow still jumps from step to step, so several edges are dry.  The full run
(dx = 0.005 m, the 7.5 m tank, 15 s as in the study) goes as far as it can, the guard is
caught and the frames saved up to then are analysed.  Once the buffers exist the full run
will impose a steady discharge with them.

    python3 examples/stepped_meireles_matos.py --quick --out spillway_out   # < 2 min, 2 cores
    python3 examples/stepped_meireles_matos.py --out spillway_out           # many hours

Writes ``DIR/spillway.h5`` (+ ``.xdmf``, ``.ckpt.h5``), ``DIR/spillway_analysis/``
(analysis.json, CSVs, figures of ``sphillway analyze``) and ``DIR/spillway.png``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import sphillway
from sphillway import hydraulics as hy
from sphillway.analysis import analyze_file

H_S = 0.05  # step height (m)


def build_case(quick: bool, out: Path, threads: int = 0) -> sphillway.Case:
    return sphillway.Case.from_dict({
        "case": {"kind": "meireles_matos_2009"},
        "geometry": {"tank_length": 0.75} if quick else {},
        "particles": {"dx": H_S / 3 if quick else 0.005},
        # SPEC §1: c0 >= 10 V_max; water falling 0.675 m reaches about 3.6 m/s, and
        # c0 = 15 sqrt(g H) = 39 m/s (the default coef_c = 10 gives 26 m/s)
        "physics": {"coef_c": 15.0},
        "run": {"t_end": 0.95 if quick else 15.0, "output_interval": 0.05, "threads": threads},
        "output": {"path": str(out / "spillway.h5")},
    })


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="dx = h_s/3, 0.75 m tank, 0.95 s")
    ap.add_argument("--threads", type=int, default=None,
                    help="Numba threads (default: 1 with --quick, where parallel launches cost "
                         "more than they save, else all cores)")
    ap.add_argument("--out", default="spillway_out", help="output folder")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    threads = args.threads if args.threads is not None else (1 if args.quick else 0)
    case = build_case(args.quick, out, threads)
    sim = sphillway.Simulation(case)
    print(f"Meireles & Matos spillway: {sim.particles.n} particles, dx = {sim.constants.dx:.4g} "
          f"m, c0 = {sim.constants.c0:.3g} m/s, t_end = {case.run['t_end']:g} s")
    try:
        sim.run(output=case.output["path"], overwrite=True, log=print)
    except sphillway.SimulationError as exc:  # water past the open end (no outflow yet)
        print(f"run stopped: {exc}")
    h5 = Path(case.output["path"])
    n = sphillway.frame_count(h5)
    res = analyze_file(h5, frames=slice(max(n - 3, 0), n), out_dir=out / "spillway_analysis")
    q, h_c = res["critical_section"]["q"], res["critical_section"]["h_c"]
    steps = res["steps"]
    theta = math.atan(0.5)
    print(f"frames {res['frames']} (t = {res['times'][0]:.2f}-{res['times'][-1]:.2f} s): "
          f"q = {q:.4g} m²/s, h_c = {h_c:.4g} m, h_c/h_s = {h_c / H_S:.2f}")
    print("  edge   L (m)   d (m)  V_mean (m/s)  dH/H_o")
    for k, row in enumerate(zip(steps["L"], steps["d"], steps["V_mean"], steps["dH_Ho"]), 1):
        # None: not defined there (a dry edge, the flow has not reached it yet)
        L, d, v, dh = (math.nan if x is None else x for x in row)
        print(f"  {k:4d}  {L:6.3f}  {d:6.4f}  {v:12.3f}  {dh:6.3f}")
    if q and q > 0:
        L_i = hy.inception_length_meireles_matos_2009(q, theta, H_S)
        print(f"Meireles & Matos (2009) inception point for this q: L_i = {L_i:.3f} m "
              f"(the chute is {steps['L'][-1]:.3f} m long); from this run: "
              f"{res['inception_point']['L_i'] or 'none (no inception yet)'}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = sphillway.read_frame(h5, -1)
    walls = sphillway.analysis.read_output(h5, frames=-1).walls
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 4.5), gridspec_kw={"width_ratios": [2.2, 1]})
    fl = f["kind"] == 0
    a1.scatter(walls.x, walls.z, s=2, c="0.6", lw=0)
    sc = a1.scatter(f["x"][fl], f["z"][fl], s=3, c=np.hypot(f["u"], f["w"])[fl],
                    cmap="viridis", lw=0)
    a1.plot(steps["x"], steps["z"], "r+", ms=6, label="step edges")  # always defined
    fig.colorbar(sc, ax=a1, label="speed |u| (m/s)", shrink=0.8)
    a1.set_aspect("equal")
    a1.set_xlabel("x (m)")
    a1.set_ylabel("z (m)")
    a1.set_title(f"t = {f['time']:.2f} s, q = {q:.3g} m²/s")
    a1.legend(loc="upper right", fontsize=8)
    col = {k: np.array([math.nan if v is None else v for v in steps[k]]) for k in steps}
    a2.plot(col["L"], col["d"], "o-", label="depth d (m)")
    a2.plot(col["L"], col["V_mean"] / 10, "s-", label="mean velocity / 10 (m/s)")
    a2.set_xlabel("L along the pseudo-bottom (m)")
    a2.legend(fontsize=8)
    a2.grid(alpha=0.3)
    a2.set_title("at the step edges (mean of the last frames)")
    fig.tight_layout()
    png = out / "spillway.png"
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
