"""Koshizuka & Oka (1996) dam break with each correction / density filter: surge-front error.

Same case as ``tests/test_dam_break.py`` (L = 0.146 m column, 2L high, 4L tank, dx = L/40,
repulsive walls unless the variant says otherwise).  For every variant prints and writes the
relative error of the front (the furthest fluid particle) at each measured point with
T = t sqrt(2g/L) >= 1, and whether the run finished.

    python benchmarks/dam_break_options.py                       # every variant
    python benchmarks/dam_break_options.py density_filter=riemann boundary=mdbc,density_filter=delta_fourtakas

Writes benchmarks/results/dam_break_options.json (variants run before and not rerun are kept).
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import sphillway

L = 0.146
G = 9.81
#: (T, x_front/L), Koshizuka & Oka (1996), the points with T >= 1
KOSHIZUKA_OKA = [(1.153, 1.505), (1.537, 1.892), (1.935, 2.241), (2.323, 2.615),
                 (2.719, 3.003), (3.096, 3.624)]
VARIANTS = ["default", "kernel_correction=kernel", "kernel_correction=gradient",
            "density_filter=shepard", "density_filter=mls", "density_filter=riemann",
            "density_filter=delta", "density_filter=delta_fourtakas",
            "kernel_correction=kernel,density_filter=riemann",
            "kernel_correction=gradient,density_filter=riemann",
            "kernel_correction=gradient,density_filter=delta_fourtakas",
            "density_filter=riemann,riemann_limiter=true",
            "kernel_correction=kernel,density_filter=riemann,riemann_limiter=true",
            "boundary=dynamic", "boundary=mdbc,density_filter=delta_fourtakas"]


def _value(text: str):
    """A case-file value from ``key=value`` text: true/false, a number, else the string."""
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text)
    except ValueError:
        return text


def dam_break_case(physics: dict, dx: float = L / 40) -> "sphillway.Case":
    """The engine test's dam break with ``physics`` laid over the defaults, run to the last
    measured point (T = 3.15).  A ``lattice`` key in ``physics`` goes to the particles
    section (the initial lattice is not a physics option)."""
    physics = dict(physics)
    lattice = physics.pop("lattice", "cartesian")
    return sphillway.Case.from_dict({
        "case": {"kind": "dam_break"},
        "geometry": {"column_width": L, "column_height": 2 * L, "tank_length": 4 * L,
                     "tank_height": 3 * L},
        "particles": {"dx": dx, "lattice": lattice}, "physics": physics,
        "run": {"t_end": 3.15 / math.sqrt(2 * G / L), "output_interval": 0.05}})


def run(spec: str) -> dict:
    physics = ({k: _value(v) for k, v in (kv.split("=") for kv in spec.split(","))}
               if spec != "default" else {})
    case = dam_break_case(physics)
    t0 = time.perf_counter()
    sim = sphillway.Simulation(case)
    hist = []
    sim.add_callback(lambda s: hist.append(
        (s.time * math.sqrt(2 * G / L), s.particles.x[s.particles.kind == 0].max() / L)), 0.001)
    error = ""
    try:
        sim.run(progress=False)
    except sphillway.SimulationError as exc:
        error = str(exc)
    h = np.array(hist)
    errs = [float((np.interp(T, h[:, 0], h[:, 1]) - x) / x) if h[-1, 0] >= T else None
            for T, x in KOSHIZUKA_OKA]
    return {"variant": spec, "physics": physics, "front_errors": errs,
            "max_abs_error": max((abs(e) for e in errs if e is not None), default=None),
            "finished": not error, "error": error, "seconds": time.perf_counter() - t0}


def main():
    specs = sys.argv[1:] or VARIANTS
    out = []
    for spec in specs:
        r = run(spec)
        out.append(r)
        errs = " ".join("   --  " if e is None else f"{e:+.3f}" for e in r["front_errors"])
        print(f"{spec:48s} {errs}  {'' if r['finished'] else 'FAILED: ' + r['error'][:80]}",
              flush=True)
    path = Path(__file__).parent / "results" / "dam_break_options.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    # keep the variants not rerun now
    old = json.loads(path.read_text())["runs"] if path.exists() else []
    done = {r["variant"] for r in out}
    out = [r for r in old if r["variant"] not in done] + out
    path.write_text(json.dumps({"reference": KOSHIZUKA_OKA, "runs": out}, indent=2))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
