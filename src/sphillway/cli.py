"""The ``sphillway`` command (SPEC §6): ``run``, ``resume``, ``check``, ``analyze``, ``plot``;
``sweep`` (many runs on dask.distributed) and ``study`` (their aggregation), issue 8.

Errors in the input or a diverging run end with a one-line reason on stderr and a non-zero
exit code, never a traceback.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

__all__ = ["main"]


def _cmd_run(args) -> int:
    from .case import load_case
    from .simulation import Simulation
    from .validation.resolution import resolution_warnings

    case = load_case(args.case)
    out = args.output or case.output["path"]
    sim = Simulation(case)
    log = None if args.quiet else (lambda msg: print(msg, file=sys.stderr))
    if log is not None:  # a spacing the validation found too coarse, said before the run
        for line in resolution_warnings(case):
            log(line)
    try:
        # progress bar: never with --quiet, otherwise when stderr is a terminal
        sim.run(output=out, overwrite=args.overwrite, progress=False if args.quiet else None,
                log=log)
    finally:
        steps = max(sim.step_count, 1)
        if not args.quiet:
            print(f"{sim.step_count} steps, {sim.particles.n} particles, "
                  f"{sim.stepping_seconds:.1f} s stepping "
                  f"({sim.stepping_seconds / steps / max(sim.particles.n, 1) * 1e9:.0f} "
                  f"ns/particle-step, compile included); output {out}", file=sys.stderr)
    return 0


def _cmd_resume(args) -> int:
    from .checkpoint import checkpoint_path, resume

    log = None if args.quiet else (lambda msg: print(msg, file=sys.stderr))
    ckpt = Path(args.checkpoint) if args.checkpoint else checkpoint_path(args.output_file)
    sim = resume(args.output_file, until=args.until, checkpoint=ckpt,
                 progress=False if args.quiet else None, log=log)
    if not args.quiet:
        print(f"t = {sim.time:.6g} s, step {sim.step_count}, {sim.particles.n} particles; "
              f"output {args.output_file}, checkpoint {ckpt}", file=sys.stderr)
    return 0


def _cmd_check(args) -> int:
    from .case import load_case
    from .plotting import plot_layout
    from .simulation import Simulation
    from .validation.resolution import resolution_advice

    case = load_case(args.case)
    sim = Simulation(case)
    k, pa = sim.constants, sim.particles
    n_fluid = int((pa.kind == 0).sum())
    n_wall = len(sim.walls) + int((pa.kind == 1).sum())
    dt_cv = k.cfl * k.h / k.c0
    dt_f = k.cfl * math.sqrt(k.h / k.gravity) if k.gravity > 0 else math.inf
    print(f"case {case.kind}: {n_fluid} fluid particles, {n_wall} wall particles "
          f"({case.physics['boundary']})")
    print(f"dx = {k.dx:g} m, h = {k.h:.4g} m, c0 = {k.c0:.4g} m/s, "
          f"dt ~ {min(dt_cv, dt_f):.3g} s, particle mass {k.mass:.4g} kg/m")
    if sim.open_boundaries is not None:
        n_buffer = int((pa.kind == 2).sum())
        print(f"open boundaries ({n_buffer} buffer particles): "
              f"{sim.open_boundaries.describe()}")
    for line in resolution_advice(case):  # weir and spillway kinds only
        print(line)
    png = Path(args.png or Path(args.case).with_suffix(".png"))
    plot_layout(sim, png)
    print(f"wrote {png}")
    return 0


def _cmd_analyze(args) -> int:
    from .analysis import run_analyze

    return run_analyze(args)


def _cmd_plot(args) -> int:
    from .plotting import animate, plot_frame

    if args.png and args.out:
        raise ValueError("give --out or --png, not both")
    if args.animate:
        if args.frame is not None or args.time is not None:
            raise ValueError("--animate shows every frame: drop --frame/--time")
        if args.png:
            raise ValueError("--animate writes a movie: use --out FILE.mp4|FILE.gif")
        path = animate(args.output_file, field=args.field, path=args.out, fps=args.fps)
    else:
        path = plot_frame(args.output_file, frame=args.frame, time=args.time, field=args.field,
                          path=args.out or args.png)
    print(f"wrote {path}")
    return 0


def _cmd_sweep(args) -> int:
    if args.aggregate:
        if args.sweep_file:
            raise ValueError("give a sweep file to run or --aggregate DIR, not both")
        return _aggregate(args.aggregate, args.out, args.quiet)
    if not args.sweep_file:
        raise ValueError("give a sweep file (SWEEP.toml) or --aggregate DIR")
    from .sweep import estimate_tasks, load_sweep, run_sweep

    sweep = load_sweep(args.sweep_file)  # every check before a cluster starts
    if args.estimate:
        est = estimate_tasks(sweep, args.ns_per_particle_step, args.workers)
        print("task,particles,steps,wall_h")
        for r in est["tasks"]:
            print(f"{r['task']},{r['particles']},{r['steps']},{r['wall_s'] / 3600:.3f}")
        print(f"{len(est['tasks'])} tasks, {est['total_task_s'] / 3600:.2f} h of task time at "
              f"{est['ns_per_particle_step']:g} ns/particle-step and "
              f"{sweep.threads_per_task} thread(s) per task; {est['sweep_s'] / 3600:.2f} h "
              f"on {est['n_workers']} worker(s)")
        return 0
    log = None if args.quiet else (lambda msg: print(msg, file=sys.stderr))
    if args.reanalyse:
        from .sweep import reanalyse_sweep

        names = reanalyse_sweep(sweep, log=log)
        if not args.quiet:
            print(f"{len(names)} task(s) re-analysed; summary {sweep.out_dir / 'summary.csv'}",
                  file=sys.stderr)
        return 0
    res = run_sweep(sweep, scheduler=args.scheduler, n_workers=args.workers,
                    rerun_failed=args.rerun_failed, progress=False if args.quiet else None,
                    log=log)
    bad = {n: s for n, s in res.states.items() if s != "done"}
    if not args.quiet:
        print(f"{len(res.ran)} ran, {len(res.skipped)} skipped, {len(bad)} not done; "
              f"summary {res.summary}", file=sys.stderr)
    if bad:
        counts = {s: list(bad.values()).count(s) for s in sorted(set(bad.values()))}
        print(f"sphillway sweep: {len(bad)} task(s) not done ("
              + ", ".join(f"{v} {k}" for k, v in counts.items())
              + f"); see {res.summary}; rerun the sweep to run missing tasks"
              + (", with --rerun-failed for failed ones" if "failed" in counts else ""),
              file=sys.stderr)
        return 1
    return 0


def _aggregate(folder, out, quiet) -> int:
    from .study import aggregate, design_table_text

    res = aggregate(folder, out)
    if not quiet:
        print(f"{res['n_results']} spillway results; wrote {res['out_dir']}", file=sys.stderr)
        for key, v_o in (("cavitation", "q/d"), ("cavitation_vmax", "V_max")):
            if res[key]:
                print(f"largest discharge without cavitation (σ = 0.6, V_o = {v_o}, "
                      f"prototype):\n" + design_table_text(res[key]), file=sys.stderr)
    print(res["out_dir"])
    return 0


def _cmd_study(args) -> int:
    return _aggregate(args.folder, args.out, args.quiet)


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    p = argparse.ArgumentParser(prog="sphillway", description=__doc__.splitlines()[0])
    p.add_argument("--version", action="version", version=f"sphillway {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run a case file and write the HDF5 output")
    r.add_argument("case", help="case file (TOML)")
    r.add_argument("-o", "--output", help="output file (default: output.path of the case)")
    r.add_argument("--overwrite", action="store_true", help="replace an existing output file")
    r.add_argument("-q", "--quiet", action="store_true", help="no progress bar or log lines")
    r.set_defaults(func=_cmd_run)

    rs = sub.add_parser("resume", help="continue a run from its checkpoint, appending frames")
    rs.add_argument("output_file", help="output file of the run (its checkpoint is OUT.ckpt.h5)")
    rs.add_argument("--until", type=float, help="simulated end time (s; default: run.t_end)")
    rs.add_argument("--checkpoint", help="checkpoint file (default: OUT.ckpt.h5)")
    rs.add_argument("-q", "--quiet", action="store_true", help="no progress bar or log lines")
    rs.set_defaults(func=_cmd_resume)

    c = sub.add_parser("check", help="validate a case, print its numbers, draw its particles")
    c.add_argument("case")
    c.add_argument("--png", help="picture of the particles (default: CASE.png)")
    c.set_defaults(func=_cmd_check)

    from .analysis import add_analyze_arguments

    a = sub.add_parser("analyze", help="hydraulic analysis of an output file")
    add_analyze_arguments(a)
    a.set_defaults(func=_cmd_analyze)

    pl = sub.add_parser("plot", help="picture of one frame, or an animation of all frames")
    pl.add_argument("output_file")
    g = pl.add_mutually_exclusive_group()
    g.add_argument("--frame", type=int, help="frame index (default: last)")
    g.add_argument("--time", type=float, help="frame nearest this time (s)")
    pl.add_argument("--field", default="speed", choices=("p", "speed", "rho", "u", "w"))
    pl.add_argument("--animate", action="store_true",
                    help="animate every frame: MP4 if ffmpeg is on PATH, else GIF")
    pl.add_argument("--fps", type=float, default=10.0, help="animation frames per second")
    pl.add_argument("--out", help="output file (default: OUT_frameNNNNNN_FIELD.png, "
                                  "with --animate OUT_FIELD.mp4 or .gif)")
    pl.add_argument("--png", help="output picture (same as --out without --animate)")
    pl.set_defaults(func=_cmd_plot)

    sw = sub.add_parser("sweep", help="run a sweep file's tasks on dask.distributed "
                                      "(resumable), or aggregate a sweep folder")
    sw.add_argument("sweep_file", nargs="?", help="sweep file (TOML)")
    sw.add_argument("--scheduler", help="address of a running dask scheduler "
                                        "(default: a LocalCluster on this machine)")
    sw.add_argument("--workers", type=int, default=None,
                    help="LocalCluster workers (default: sweep.n_workers, else cores // "
                         "threads_per_task)")
    sw.add_argument("--rerun-failed", action="store_true",
                    help="run the failed tasks again (finished ones are always skipped)")
    sw.add_argument("--estimate", action="store_true",
                    help="print the estimated run time of every task and of the sweep; "
                         "run nothing")
    sw.add_argument("--reanalyse", action="store_true",
                    help="analyse the finished tasks again from their HDF5 files with the "
                         "current analysis (no simulation); run nothing else")
    sw.add_argument("--ns-per-particle-step", type=float, default=450.0,
                    help="one-thread cost for --estimate (default 450)")
    sw.add_argument("--aggregate", metavar="DIR",
                    help="aggregate the task results in DIR (as sphillway study DIR)")
    sw.add_argument("--out", help="with --aggregate: output folder (default DIR/study)")
    sw.add_argument("-q", "--quiet", action="store_true", help="no progress bar or log lines")
    sw.set_defaults(func=_cmd_sweep)

    st = sub.add_parser("study", help="fits, tables and design charts from a sweep folder")
    st.add_argument("folder", help="sweep output folder (task JSONs)")
    st.add_argument("--out", help="output folder (default FOLDER/study)")
    st.add_argument("-q", "--quiet", action="store_true", help="no log lines")
    st.set_defaults(func=_cmd_study)
    return p


def main(argv=None) -> int:
    from .case import CaseError
    from .simulation import SimulationError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (CaseError, SimulationError, ValueError, KeyError, OSError) as exc:
        msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"sphillway {args.command}: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sphillway {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
