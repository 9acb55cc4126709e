"""Rerun one thesis sweep task exactly and record what happens where it stopped.

A task stopped by the blow-up guard is reproducible only with the same output schedule (the
particle order, hence the round-off, follows it), so this runs the task's case unchanged,
writing its frames to OUT.h5, and reads the particles within 0.15 m of (x, z) every 0.5 ms
after --t-from through a callback (pure reads).  Every 0.1 s it also records the clumping
indicator: the smallest fluid pair distance / dx and the number of fluid particles with a
neighbour closer than 0.3 dx.  Physics options (--set key=value) change the run, so that a
cure can be tried on the same task.  Writes OUT.h5 and OUT.pkl (the records).

  PYTHONPATH=src python3 tools/reproduce_stop.py G1-I09-3.0-3 1.75 --t-from 3.4 \
      --x 0.795 --z 0.869 --out /tmp/stop            # the sixth session's record
  PYTHONPATH=src python3 tools/reproduce_stop.py G1-H12-2.5 1.45 --set kernel=wendland
"""

from __future__ import annotations

import argparse
import pickle
import time

import numpy as np
from scipy.spatial import cKDTree

from sphillway import Case, Simulation
from sphillway.simulation import SimulationError
from sphillway.sweep import thesis_tasks


def _value(text):
    if text in ("true", "false", "True", "False"):
        return text.lower() == "true"
    try:
        return float(text)
    except ValueError:
        return text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case_id")
    ap.add_argument("hc_over_hs", type=float)
    ap.add_argument("--dx", type=float, default=0.01)
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--t-from", type=float, default=None, help="record near (x, z) from here")
    ap.add_argument("--x", type=float, default=0.0)
    ap.add_argument("--z", type=float, default=0.0)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="physics option (repeatable)")
    ap.add_argument("--out", default="stop")
    args = ap.parse_args(argv)
    physics = {k: _value(v) for k, v in (s.split("=", 1) for s in args.set)} or None
    # the thesis sweep files' settings (examples/sweeps/thesis_*.toml)
    task = thesis_tasks([args.case_id], args.dx, args.t_end, hc_over_hs=[args.hc_over_hs],
                        approach_factor=1.0, initial_flow=True, physics=physics)[0]
    sim = Simulation(Case.from_dict(task["case"]))
    near, clumps = [], []

    def record_near(s):
        if args.t_from is None or s.time < args.t_from:
            return
        pa, n = s.particles, s.particles.n
        m = (np.abs(pa.x[:n] - args.x) < 0.15) & (np.abs(pa.z[:n] - args.z) < 0.15)
        near.append({"t": s.time, "step": s.step_count, "dt": s.dt,
                     **{k: np.array(pa[k][:n][m])
                        for k in ("id", "x", "z", "u", "w", "rho", "p", "kind")}})

    def record_clumps(s):
        pa, n = s.particles, s.particles.n
        fl = pa.kind[:n] == 0
        pts = np.column_stack([pa.x[:n][fl], pa.z[:n][fl]])
        d = cKDTree(pts).query(pts, k=2)[0][:, 1]
        clumps.append((s.time, float(d.min()) / args.dx, int((d < 0.3 * args.dx).sum()),
                       int(fl.sum())))

    sim.add_callback(record_near, 0.0005)
    sim.add_callback(record_clumps, 0.1)
    t0, error = time.perf_counter(), ""
    try:
        sim.run(output=f"{args.out}.h5", overwrite=True, progress=False, checkpoint=False)
    except SimulationError as exc:
        error = str(exc)
    with open(f"{args.out}.pkl", "wb") as f:
        pickle.dump({"near": near, "clumps": clumps, "error": error}, f)
    print(f"{args.case_id} h_c/h_s = {args.hc_over_hs:g}: t = {sim.time:.4f} s, step "
          f"{sim.step_count}, {time.perf_counter() - t0:.0f} s wall; {error or 'no stop'}")
    for t, dmin, n_close, n in clumps[::10]:
        print(f"  t = {t:5.2f} s: closest pair {dmin:.3f} dx, {n_close} of {n} closer than 0.3 dx")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
