"""Rerun one sweep task exactly and record what happens where it stopped.

The task is taken by case id and h_c/h_s (or by its full name) from a sweep file (default
examples/sweeps/thesis_aeration.toml), so that its case is the sweep's own, settings and all.
A task stopped by the blow-up guard is reproducible only with the same output schedule (the
particle order, hence the round-off, follows it), so this runs the task's case unchanged,
writing its frames to OUT.h5, and reads the particles within 0.15 m of (x, z) every 0.5 ms
after --t-from through a callback (pure reads).  Every 0.1 s it also records the clumping
indicator: the smallest fluid pair distance / dx and the number of fluid particles with a
neighbour closer than 0.3 dx.  Physics options (--set key=value) change the run, so that a
cure can be tried on the same task.  Writes OUT.h5 and OUT.pkl (the records).

  PYTHONPATH=src python3 tools/reproduce_stop.py G1-I09-3.0-3 1.75 --t-from 3.4 \
      --x 0.795 --z 0.869 --set xsph=0.5 --out /tmp/stop   # the sixth session's record
                                                      # (the sweeps had XSPH on then)
  PYTHONPATH=src python3 tools/reproduce_stop.py G1-H12-2.5 1.45 --set kernel=wendland
  PYTHONPATH=src python3 tools/reproduce_stop.py G2-I05-3.0-3 8.5 \
      --sweep examples/sweeps/thesis_cavitation.toml
"""

from __future__ import annotations

import argparse
import pickle
import time
from pathlib import Path

import numpy as np

from sphillway import Case, Simulation
from sphillway.analysis import lattice_order
from sphillway.simulation import SimulationError
from sphillway.sweep import load_sweep

ROOT = Path(__file__).resolve().parents[1]


def _value(text):
    if text in ("true", "false", "True", "False"):
        return text.lower() == "true"
    try:
        return float(text)
    except ValueError:
        return text


def find_task(sweep_file, case_id, hc_over_hs=None) -> dict:
    """The task of ``sweep_file`` named ``case_id`` or with that case id and ``h_c/h_s``
    (matched to 1e-6); a ``ValueError`` listing the sweep's tasks when there is none."""
    sweep = load_sweep(sweep_file)
    for task in sweep.tasks:
        par = task["parameters"]
        if task["name"] == case_id or (
                par.get("case_id") == case_id and hc_over_hs is not None
                and abs(par.get("hc_over_hs_target", -1.0) - hc_over_hs) < 1e-6):
            return task
    raise ValueError(f"no task {case_id} h_c/h_s = {hc_over_hs} in {sweep_file}; its tasks: "
                     + ", ".join(sweep.task_names()))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case_id", help="case id (e.g. G1-H12-2.5) or a task's full name")
    ap.add_argument("hc_over_hs", type=float, nargs="?", default=None)
    ap.add_argument("--sweep", default=str(ROOT / "examples" / "sweeps" / "thesis_aeration.toml"),
                    help="the sweep file holding the task")
    ap.add_argument("--t-end", type=float, default=None, help="stop here (s; default the task's)")
    ap.add_argument("--t-from", type=float, default=None, help="record near (x, z) from here")
    ap.add_argument("--x", type=float, default=0.0)
    ap.add_argument("--z", type=float, default=0.0)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="physics option (repeatable)")
    ap.add_argument("--out", default="stop")
    args = ap.parse_args(argv)
    task = find_task(args.sweep, args.case_id, args.hc_over_hs)
    raw = task["case"]
    raw["physics"].update({k: _value(v) for k, v in (s.split("=", 1) for s in args.set)})
    if args.t_end is not None:
        raw["run"]["t_end"] = args.t_end
    dx = raw["particles"]["dx"]
    sim = Simulation(Case.from_dict(raw))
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
        r = lattice_order(s.particles, dx)
        clumps.append((s.time, r["min"], int((r["distance"] < 0.3).sum()),
                       int(r["distance"].size)))

    sim.add_callback(record_near, 0.0005)
    sim.add_callback(record_clumps, 0.1)
    t0, error = time.perf_counter(), ""
    try:
        sim.run(output=f"{args.out}.h5", overwrite=True, progress=False, checkpoint=False)
    except SimulationError as exc:
        error = str(exc)
    with open(f"{args.out}.pkl", "wb") as f:
        pickle.dump({"near": near, "clumps": clumps, "error": error}, f)
    print(f"{task['name']}: t = {sim.time:.4f} s, step "
          f"{sim.step_count}, {time.perf_counter() - t0:.0f} s wall; {error or 'no stop'}")
    for t, dmin, n_close, n in clumps[::10]:
        print(f"  t = {t:5.2f} s: closest pair {dmin:.3f} dx, {n_close} of {n} closer than 0.3 dx")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
