"""Engine benchmark: dam break at about 10k, 40k and 160k fluid particles, 1 and 2 threads.

Reports ns per particle-step (wall time of the stepping loop / (particles x steps), with
Numba compilation excluded and reported apart), steps/s, and memory (peak RSS and the particle
arrays' bytes per particle).  Each size runs in its own process (so peak RSS belongs to that
size); both thread counts run side by side in that process.

    python benchmarks/bench_step.py                      # default scheme, all sizes
    python benchmarks/bench_step.py --sizes 10000 --steps 50 --json out.json
    python benchmarks/bench_step.py --scheme dualsphysics

Writes JSON (default benchmarks/results/bench_step.json) and prints a table.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

SCHEMES = {
    # the study's choice and sphillway's default
    "default": {"kernel": "cubic_spline", "coef_h": 0.92, "viscosity": "laminar_sps",
                "boundary": "repulsive", "integrator": "verlet"},
    # DualSPHysics 2D dam-break defaults: Wendland, h = sqrt(2) dx, artificial viscosity 0.02,
    # Fourtakas delta-SPH 0.1, Verlet every 40, one row of dynamic walls
    "dualsphysics": {"kernel": "wendland", "coef_h": 1.0, "viscosity": "artificial",
                     "alpha": 0.02, "boundary": "dynamic", "wall_rows": 1,
                     "density_filter": "delta_fourtakas", "delta": 0.1,
                     "integrator": "verlet", "n_verlet": 40},
}


def one_size(n_target: int, steps: int, threads: list[int], scheme: str) -> dict:
    import numba

    import sphillway

    L = 0.146
    dx = L / math.sqrt(n_target / 2.0)  # column L x 2L holds 2 (L/dx)² particles
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    case = sphillway.Case.from_dict({
        "case": {"kind": "dam_break"}, "particles": {"dx": dx},
        "physics": SCHEMES[scheme], "run": {"t_end": 10.0, "output_interval": 1.0},
    })
    t0 = time.perf_counter()
    sim = sphillway.Simulation(case)
    sim.step()  # compiles everything this configuration needs
    sim.step()
    compile_s = time.perf_counter() - t0
    out = {"n_target": n_target, "particles": sim.particles.n, "dx": dx,
           "compile_and_first_steps_s": compile_s, "runs": []}
    for nt in threads:
        numba.set_num_threads(nt)
        for _ in range(3):  # settle the thread pool
            sim.step()
        t = time.perf_counter()
        for _ in range(steps):
            sim.step()
        el = time.perf_counter() - t
        n = sim.particles.n
        out["runs"].append({"threads": nt, "steps": steps, "seconds": el,
                            "ns_per_particle_step": el / (steps * n) * 1e9,
                            "steps_per_s": steps / el, "particles_per_s": steps * n / el})
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    out["peak_rss_mib"] = rss / 1024
    out["rss_growth_bytes_per_particle"] = (rss - rss0) * 1024 / sim.particles.n
    out["particle_arrays_bytes_per_particle"] = (
        sim.particles.nbytes() + sum(a.nbytes for a in sim.forces.values())) / sim.particles.n
    return out


def machine() -> dict:
    cpu = platform.processor()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba

    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "numba": numba.__version__, "platform": platform.platform()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10_000, 40_000, 160_000])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--steps", type=int, default=0, help="timed steps (default: by size)")
    ap.add_argument("--scheme", choices=sorted(SCHEMES), default="default")
    ap.add_argument("--json", default=str(Path(__file__).parent / "results" / "bench_step.json"))
    ap.add_argument("--_one", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args._one:
        steps = args.steps or max(20, int(4e6 / args._one))
        print(json.dumps(one_size(args._one, steps, args.threads, args.scheme)))
        return
    results = {"machine": machine(), "scheme": args.scheme, "physics": SCHEMES[args.scheme],
               "command": " ".join([Path(sys.executable).name] + sys.argv), "sizes": []}
    for n in args.sizes:
        cmd = [sys.executable, __file__, "--_one", str(n), "--scheme", args.scheme,
               "--threads", *map(str, args.threads)]
        if args.steps:
            cmd += ["--steps", str(args.steps)]
        res = json.loads(subprocess.run(cmd, check=True, capture_output=True,
                                        text=True).stdout.strip().splitlines()[-1])
        results["sizes"].append(res)
        for r in res["runs"]:
            print(f"{res['particles']:>8d} particles  {r['threads']} thread(s)  "
                  f"{r['ns_per_particle_step']:7.1f} ns/particle-step  "
                  f"{r['steps_per_s']:7.1f} steps/s  {r['particles_per_s'] / 1e6:6.2f} M "
                  f"particle-steps/s  (compile+2 steps {res['compile_and_first_steps_s']:.1f} s, "
                  f"peak RSS {res['peak_rss_mib']:.0f} MiB, "
                  f"{res['particle_arrays_bytes_per_particle']:.0f} B/particle in arrays)",
                  flush=True)
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(results, indent=2))
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
