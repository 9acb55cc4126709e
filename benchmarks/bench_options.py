"""Cost of each correction and density filter relative to the default scheme (issue 3).

Every variant runs the same Koshizuka & Oka dam break (about ``--size`` fluid particles) in this
one process, side by side, at the same thread count, so the ratios compare like with like.
Compilation is excluded (two untimed steps first).  ns per particle-step = wall time of the
stepping loop / (particles x steps).

    python benchmarks/bench_options.py                  # 40k particles, 2 threads
    python benchmarks/bench_options.py --size 20000 --steps 100 --threads 1
    python benchmarks/bench_options.py --threads 1 --only density_filter=riemann \
        "density_filter=riemann, riemann_limiter" --json /tmp/riemann.json

With ``--rounds R`` (R > 1) every variant's simulation is built and compiled first, then timed
``--steps`` steps at a time in R rounds, the variants in a rotated order each round; a
variant's cost is the median over the rounds of its time divided by the default's time in
the same round, so a machine whose speed drifts between runs (a shared VM) still gives
ratios of like with like; the ratio of the fastest rounds is reported beside it (load only
adds time, so the fastest round is the closest to the code's own cost).

    python benchmarks/bench_options.py --threads 1 --rounds 7 --only kernel_correction=gradient \
        density_filter=riemann

``--loop-only`` (with ``--rounds``) times ``--steps`` calls of each variant's neighbour loop
on one fixed state instead of whole steps: the part the options change, with less scatter.

``--against FILE`` (with ``--rounds``) times every variant twice in the same rounds: with this
checkout's pair loop and with the pair loop of ``FILE``, another version of
``src/sphillway/scheme.py``.  Before and after a change to the loop, side by side in one
process, on the same machine state:

    git show HEAD~1:src/sphillway/scheme.py > /tmp/scheme_before.py
    python benchmarks/bench_options.py --threads 1 --rounds 15 \
        --only kernel_correction=gradient --against /tmp/scheme_before.py

Its rows are named ``NAME [against]`` and their ratios are to ``none [against]``.

Writes JSON (default benchmarks/results/bench_options.json) and prints a table.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from bench_step import SCHEMES, machine  # noqa: E402

VARIANTS = {
    "none": {},
    "run.neighbour_loop=gather": {"neighbour_loop": "gather"},
    "kernel_correction=kernel": {"kernel_correction": "kernel"},
    "kernel_correction=gradient": {"kernel_correction": "gradient"},
    "density_filter=shepard": {"density_filter": "shepard"},
    "density_filter=mls": {"density_filter": "mls"},
    "density_filter=riemann": {"density_filter": "riemann"},
    "density_filter=delta": {"density_filter": "delta"},
    "density_filter=delta_fourtakas": {"density_filter": "delta_fourtakas"},
    "boundary=dynamic": {"boundary": "dynamic"},
    "boundary=mdbc": {"boundary": "mdbc"},
    "boundary=mdbc, impact_guard": {"boundary": "mdbc", "impact_guard": True},
    "lattice=staggered": {"lattice": "staggered"},
    "wall_function=log_law": {"wall_function": "log_law"},
    "kernel=wendland": {"kernel": "wendland"},
    "kernel+riemann (the study's choice)": {"kernel_correction": "kernel",
                                            "density_filter": "riemann"},
    "density_filter=riemann, riemann_limiter": {"density_filter": "riemann",
                                                "riemann_limiter": True},
    "shifting=fickian": {"shifting": "fickian"},
    "density_filter=delta_fourtakas, shifting=fickian": {"density_filter": "delta_fourtakas",
                                                         "shifting": "fickian"},
}


def split_options(variant):
    """``(physics, lattice, neighbour_loop)`` of a variant: the two non-physics options are
    taken out of a copy of its physics table."""
    physics = dict(variant)
    return physics, physics.pop("lattice", "cartesian"), physics.pop("neighbour_loop", "pairs")


def prepared(physics, dx, lattice="cartesian", loop="pairs"):
    """A dam-break simulation of the variant, compiled and past its first steps, and the
    compile time (s)."""
    import sphillway

    case = sphillway.Case.from_dict({
        "case": {"kind": "dam_break"}, "particles": {"dx": dx, "lattice": lattice},
        "physics": physics,
        "run": {"t_end": 10.0, "output_interval": 1.0, "neighbour_loop": loop}})
    sim = sphillway.Simulation(case)
    t0 = time.perf_counter()
    sim.step()
    sim.step()
    sim.apply_density_filter()  # compiles the Shepard / MLS pass (no-op for the others)
    compile_s = time.perf_counter() - t0
    for _ in range(3):
        sim.step()
    return sim, compile_s


def timed_steps(sim, steps):
    """Wall time (s) of ``steps`` steps of ``sim``."""
    t = time.perf_counter()
    for _ in range(steps):
        sim.step()
    return time.perf_counter() - t


AGAINST = " [against]"


def load_scheme(path):
    """Another version of ``sphillway/scheme.py``, loaded as a module of this ``sphillway``
    package (its relative imports resolve here), for :func:`using_pair_loop`."""
    spec = importlib.util.spec_from_file_location("sphillway._scheme_against", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # Numba's disk cache finds its functions' module by name
    spec.loader.exec_module(module)
    return module


@contextlib.contextmanager
def using_pair_loop(scheme):
    """Simulations built inside take their pair loop from ``scheme`` (a module; None: this
    checkout's)."""
    import sphillway.simulation as simulation

    own = simulation.make_pair_interaction
    if scheme is not None:
        simulation.make_pair_interaction = scheme.make_pair_interaction
    try:
        yield
    finally:
        simulation.make_pair_interaction = own


def captured_loop(sim):
    """``sim``'s compiled neighbour loop and the arguments of its call in one more step, to
    be called again on that fixed state (its outputs are scratch arrays)."""
    loop, got = sim._interact, {}

    def record(*args):
        got["args"] = args
        return loop(*args)

    record.accumulator_rows = getattr(loop, "accumulator_rows", None)
    sim._interact = record
    sim.step()
    sim._interact = loop
    return loop, got["args"]


def timed_loop(loop_and_args, calls):
    """Wall time (s) of ``calls`` calls of a :func:`captured_loop`."""
    loop, args = loop_and_args
    t = time.perf_counter()
    for _ in range(calls):
        loop(*args)
    return time.perf_counter() - t


def time_variant(physics, dx, steps, lattice="cartesian", loop="pairs"):
    sim, compile_s = prepared(physics, dx, lattice, loop)
    el = timed_steps(sim, steps)
    n = sim.particles.n
    return {"particles": n, "steps": steps, "seconds": el, "compile_s": compile_s,
            "ns_per_particle_step": el / (steps * n) * 1e9}


def time_rounds(rows, dx, steps, rounds, loop_only=False, against=None):
    """Interleaved timing: every variant built first, then ``rounds`` rounds of ``steps``
    steps each, in a rotated order; returns ``{name: result}`` with the per-round ns per
    particle-step and the median of the per-round ratios to the first row (the default).
    ``loop_only``: time ``steps`` calls of the neighbour loop alone on a fixed state
    (:func:`captured_loop`) instead of whole steps: the part the options change, without
    the cell list, integrator and time step around it.  ``against``: a scheme module
    (:func:`load_scheme`); every row is timed with its pair loop too, as ``NAME [against]``,
    with ratios to ``none [against]``."""
    import statistics

    sims, loops = {}, {}
    variants = [(name, physics, None) for name, physics in rows]
    if against is not None:
        variants += [(name + AGAINST, physics, against) for name, physics in rows]
    for name, physics, scheme in variants:
        physics, lattice, loop = split_options(physics)
        with using_pair_loop(scheme):
            sims[name] = (physics, *prepared(physics, dx, lattice, loop))
        if loop_only:
            loops[name] = captured_loop(sims[name][1])
    names = [name for name, _, _ in variants]
    ns = {name: [] for name in names}
    for k in range(rounds):
        for name in names[k % len(names):] + names[:k % len(names)]:
            sim = sims[name][1]
            n = sim.particles.n  # before the steps: the dam break keeps its count
            el = timed_loop(loops[name], steps) if loop_only else timed_steps(sim, steps)
            ns[name].append(el / (steps * n) * 1e9)
    out = {}
    for name in names:
        physics, sim, compile_s = sims[name]
        base = rows[0][0] + (AGAINST if name.endswith(AGAINST) else "")
        ratios = [a / b for a, b in zip(ns[name], ns[base])]
        out[name] = {"physics": physics, "particles": sim.particles.n, "steps": steps,
                     "rounds": rounds, "compile_s": compile_s, "ns_per_particle_step_rounds": ns[name],
                     "ns_per_particle_step": statistics.median(ns[name]),
                     "relative_to_default": statistics.median(ratios),
                     "relative_to_default_range": [min(ratios), max(ratios)],
                     # the fastest round of each: on a shared machine load only adds time
                     "relative_to_default_fastest": min(ns[name]) / min(ns[base])}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=40_000)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", default=str(Path(__file__).parent / "results" /
                                          "bench_options.json"))
    ap.add_argument("--rounds", type=int, default=1,
                    help="interleaved rounds (> 1: build every variant first, then time "
                         "them in turn; ratios are per-round medians)")
    ap.add_argument("--loop-only", action="store_true",
                    help="with --rounds: time the neighbour loop alone on a fixed state "
                         "(--steps calls) instead of whole steps")
    ap.add_argument("--against", default=None, metavar="SCHEME_PY",
                    help="with --rounds: also time every variant with the pair loop of this "
                         "other version of src/sphillway/scheme.py, in the same rounds")
    ap.add_argument("--only", nargs="+", default=None, metavar="VARIANT",
                    help="time only these variants (the base 'none' always runs first)")
    args = ap.parse_args()
    import numba

    numba.set_num_threads(args.threads)
    dx = 0.146 / math.sqrt(args.size / 2.0)
    out = {"machine": machine(), "threads": args.threads, "dx": dx,
           "command": " ".join([Path(sys.executable).name] + sys.argv), "variants": {}}
    base = None
    rows = [(name, {**SCHEMES["default"], **v}) for name, v in VARIANTS.items()]
    rows.append(("dualsphysics-like scheme", SCHEMES["dualsphysics"]))
    if args.only:
        unknown = sorted(set(args.only) - {name for name, _ in rows})
        if unknown:
            ap.error(f"unknown variant(s) {unknown}; allowed: {[n for n, _ in rows]}")
        rows = [r for r in rows if r[0] == "none" or r[0] in args.only]
    if args.loop_only and args.rounds <= 1:
        ap.error("--loop-only needs --rounds R with R > 1")
    if args.against and args.rounds <= 1:
        ap.error("--against needs --rounds R with R > 1")
    if args.against and not Path(args.against).is_file():
        ap.error(f"--against {args.against}: no such file")
    if args.rounds > 1:
        out["rounds"] = args.rounds
        out["timed"] = "neighbour loop" if args.loop_only else "steps"
        if args.against:
            out["against"] = str(Path(args.against).resolve())
        out["variants"] = time_rounds(rows, dx, args.steps, args.rounds, args.loop_only,
                                      load_scheme(args.against) if args.against else None)
        unit = "ns/particle-loop" if args.loop_only else "ns/particle-step"
        for name, r in out["variants"].items():
            lo, hi = r["relative_to_default_range"]
            print(f"{name:48s} {r['particles']:>7d} particles  {r['ns_per_particle_step']:7.1f} "
                  f"{unit} (median)  x{r['relative_to_default']:.3f} "
                  f"(rounds x{lo:.3f} ... x{hi:.3f}; fastest rounds x"
                  f"{r['relative_to_default_fastest']:.3f})", flush=True)
    else:
        for name, variant in rows:
            physics, lattice, loop = split_options(variant)
            r = time_variant(physics, dx, args.steps, lattice, loop)
            if base is None:
                base = r["ns_per_particle_step"]
            r["relative_to_default"] = r["ns_per_particle_step"] / base
            out["variants"][name] = {"physics": physics, **r}
            print(f"{name:38s} {r['particles']:>7d} particles  {r['ns_per_particle_step']:7.1f} "
                  f"ns/particle-step  x{r['relative_to_default']:.2f}", flush=True)
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(out, indent=2))
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
