"""Shared parts of the validation cases: numerical schemes, running a case, frame windows.

A *scheme* is a named set of ``[physics]`` (and ``[particles]``) options, so that the same
case can be run with the study's choice, with the recommended modern choice, or with any
variant of the sensitivity analysis (:data:`SCHEMES`).
"""

from __future__ import annotations

import csv
import json
import math
import time
from pathlib import Path

import numpy as np

from ..analysis import critical_section, upstream_head
from ..analysis.report import jsonable
from ..case import Case
from ..datasets import read_table
from ..simulation import Simulation, SimulationError

__all__ = ["SCHEMES", "DEFAULT_SCHEME", "VALIDATION_SCHEME", "scheme_options", "read_data",
           "run_case", "crest_series", "frame_window", "remove_run_files", "write_json", "write_csv",
           "jsonable"]

#: Named numerical schemes: ``particles`` and ``physics`` options laid over the defaults
#: (SPEC §1).  ``study`` is the 2013 study's final choice (kernel correction + Riemann
#: solver, repulsive walls, Verlet, laminar + SPS); the others are the variants of its
#: sensitivity analysis (``data/hager_schwalt_1994_techniques.csv``) and modern options.
SCHEMES: dict[str, dict] = {
    "cartesian_repulsive": {"physics": {}},
    "staggered": {"particles": {"lattice": "staggered"}, "physics": {}},
    "dynamic": {"physics": {"boundary": "dynamic"}},
    "kernel_correction": {"physics": {"kernel_correction": "kernel"}},
    "kernel_gradient_correction": {"physics": {"kernel_correction": "gradient"}},
    "shepard": {"physics": {"density_filter": "shepard"}},
    "mls": {"physics": {"density_filter": "mls"}},
    "riemann": {"physics": {"density_filter": "riemann"}},
    "kernel_correction+riemann": {"physics": {"kernel_correction": "kernel",
                                              "density_filter": "riemann"}},
    # beyond the study: the Riemann solver with the Zhang et al. (2017) limiter
    "riemann_limited": {"physics": {"density_filter": "riemann", "riemann_limiter": True}},
    "kernel_correction+riemann_limited": {"physics": {"kernel_correction": "kernel",
                                                      "density_filter": "riemann",
                                                      "riemann_limiter": True}},
    # gradient correction beside a density term: with the fallback on the smallest singular
    # value of M (eighth session) it runs the dam break with the Riemann solver
    "kernel_gradient_correction+riemann": {"physics": {"kernel_correction": "gradient",
                                                       "density_filter": "riemann"}},
    "kernel_gradient_correction+riemann_limited": {"physics": {"kernel_correction": "gradient",
                                                               "density_filter": "riemann",
                                                               "riemann_limiter": True}},
    "kernel_gradient_correction+delta_fourtakas": {"physics": {"kernel_correction": "gradient",
                                                               "density_filter": "delta_fourtakas"}},
    "delta": {"physics": {"density_filter": "delta"}},
    "delta_fourtakas": {"physics": {"density_filter": "delta_fourtakas"}},
    # the validation scheme without XSPH: the setting that lets the thesis sweep tasks
    # at dx = 0.01 m run to their end (docs/study.md, "Sixth session")
    "delta_fourtakas_no_xsph": {"physics": {"density_filter": "delta_fourtakas", "xsph": 0.0}},
    # the same with the log-law wall function on the repulsive walls (fifteenth session): the
    # weir crest gets a boundary layer (docs/validation.md, "The crest's boundary layer")
    "delta_fourtakas_no_xsph+wall_function": {"physics": {"density_filter": "delta_fourtakas",
                                                          "xsph": 0.0,
                                                          "wall_function": "log_law"}},
    "kernel_correction+delta_fourtakas": {"physics": {"kernel_correction": "kernel",
                                                      "density_filter": "delta_fourtakas"}},
    "mdbc+delta_fourtakas": {"physics": {"boundary": "mdbc",
                                         "density_filter": "delta_fourtakas"}},
    # mDBC walls with the impact guard (twentieth session): as the row above (XSPH 0.5, the
    # sensitivity analysis's setting), and the validation scheme's filter without XSPH
    "mdbc_guarded+delta_fourtakas": {"physics": {"boundary": "mdbc", "impact_guard": True,
                                                 "density_filter": "delta_fourtakas"}},
    "mdbc_guarded+delta_fourtakas_no_xsph": {"physics": {"boundary": "mdbc",
                                                         "impact_guard": True,
                                                         "density_filter": "delta_fourtakas",
                                                         "xsph": 0.0}},
    "artificial+delta_fourtakas": {"physics": {"viscosity": "artificial", "alpha": 0.02,
                                               "density_filter": "delta_fourtakas"}},
    # DualSPHysics 2D defaults (as benchmarks/bench_step.py): Wendland, h = sqrt(2) dx,
    # artificial viscosity 0.02, Fourtakas delta-SPH 0.1, one row of dynamic walls
    "dualsphysics": {"physics": {"kernel": "wendland", "coef_h": 1.0, "viscosity": "artificial",
                                 "alpha": 0.02, "boundary": "dynamic", "wall_rows": 1,
                                 "density_filter": "delta_fourtakas", "delta": 0.1,
                                 "n_verlet": 40}},
}
SCHEMES["study"] = SCHEMES["kernel_correction+riemann"]

#: the base scheme (chosen in docs/validation.md), and the sweeps' scheme unless told
#: otherwise (the design study of docs/study.md was run with it): Fourtakas δ-SPH without
#: XSPH, the defaults otherwise (cubic spline, laminar + SPS, repulsive walls, Verlet,
#: Cartesian lattice).  XSPH off since the seventh session: the validation numbers are the
#: same within their noise, and with XSPH a third of the thesis sweep tasks at dx = 0.01 m
#: stop at the blow-up guard (docs/study.md)
DEFAULT_SCHEME = "delta_fourtakas_no_xsph"

#: the scheme of the validation runs, weir and spillway, unless told otherwise: the base scheme
#: with the log-law wall function on the repulsive walls, so that the crests have a boundary
#: layer (the weir since the fifteenth session, the spillway since the thirty-eighth: it
#: raises the spillway's critical depth by 0.6-1.1 points at every discharge and spacing and
#: leaves the chute as it was; docs/validation.md, "The wall function on the spillway's
#: crest")
VALIDATION_SCHEME = DEFAULT_SCHEME + "+wall_function"


def scheme_options(scheme) -> dict:
    """``{"particles": {...}, "physics": {...}}`` of a scheme name or of a dict of that form
    (returned as a copy)."""
    if isinstance(scheme, str):
        try:
            scheme = SCHEMES[scheme]
        except KeyError:
            raise ValueError(f"scheme {scheme!r} unknown; allowed: {', '.join(SCHEMES)}") from None
    return {"particles": dict(scheme.get("particles", {})),
            "physics": dict(scheme.get("physics", {}))}


def read_data(name) -> list[dict]:
    """Rows of ``data/<name>`` (the package's CSV copies of SPEC's data), numbers as floats
    (:func:`sphillway.datasets.read_table`)."""
    return read_table(name)


def run_case(case: Case, path, log=None, *, checkpoint: bool = False,
             resume: bool = False) -> dict:
    """Run ``case`` to its ``t_end`` writing ``path`` (overwritten); returns the run's
    ``wall_s`` (wall-clock seconds, compilation included), ``steps``, ``t`` reached,
    ``particles`` at the end, the inflow/outflow counts, ``error`` (the
    :class:`SimulationError` message, or ``""``) and ``resumed_from``.  A run stopped by the
    guard keeps the frames saved until then.

    ``checkpoint``: write ``path``'s checkpoint (:func:`sphillway.checkpoint.checkpoint_path`)
    every ``run.checkpoint_interval`` s of wall time and at the end.  ``resume``: continue from
    that checkpoint, appending to ``path``, instead of starting afresh; the caller checks that
    it belongs to ``case`` (:func:`~sphillway.checkpoint.checkpoint_matches`).  A checkpoint
    that cannot be continued (another layout), or an output file it cannot append to, is
    reported to ``log`` and the run starts afresh.  ``resumed_from`` is the simulated time (s)
    the run went on from, ``None`` for a fresh run; ``steps`` counts from the start of the
    simulation, ``wall_s`` and ``particles_initial`` are those of this call (at the resume
    point for a resumed run)."""
    from ..checkpoint import checkpoint_path

    t0 = time.perf_counter()
    ckpt = checkpoint_path(path) if (checkpoint or resume) else False
    sim = None
    if resume:
        try:
            sim = Simulation.from_checkpoint(ckpt)
        except (ValueError, OSError) as exc:
            if log:
                log(f"cannot continue {ckpt} ({exc}); starting afresh")
    resumed_from = sim.time if sim is not None else None
    if sim is None:
        sim = Simulation(case)
    n0 = sim.particles.n
    error = ""
    try:
        if resumed_from is not None:
            try:
                sim.run(until=case.run["t_end"], output=str(path), progress=False, log=log,
                        checkpoint=ckpt)
            except (ValueError, OSError) as exc:
                if sim.time > resumed_from:  # raised on the way, not on reopening the file
                    raise
                if log:
                    log(f"cannot append to {path} ({exc}); starting afresh")
                sim, resumed_from = Simulation(case), None
                n0 = sim.particles.n
        if resumed_from is None:
            sim.run(output=str(path), overwrite=True, progress=False, log=log, checkpoint=ckpt)
    except SimulationError as exc:
        error = str(exc)
    ob = sim.open_boundaries
    return {"wall_s": time.perf_counter() - t0, "steps": sim.step_count, "t": sim.time,
            "particles_initial": n0, "particles": sim.particles.n,
            "n_in": ob.n_in if ob else 0, "n_out": ob.n_out if ob else 0,
            "n_out_inlet": ob.n_out_inlet if ob else 0, "error": error,
            "resumed_from": resumed_from}


def crest_series(frames, geometry, sampler, dx, mass=None) -> dict:
    """Per frame of a draining or unsteady run: ``t`` (s), the crest discharge ``q`` (m²/s,
    kernel flux through the section at ½ of the crest), the upstream head ``H_o`` (m) and
    ``stored``, the water upstream of that section (m² per metre of span: fluid particles'
    ``mass/ρ``; ``mass`` the particle mass per metre, default ``sampler.mass``), whose rate
    of fall is a second, independent measure of ``q``."""
    mass = sampler.mass if mass is None else mass
    x_section = geometry.crest_x_upstream + 0.5 * geometry.crest_length
    out = {"t": [], "q": [], "H_o": [], "stored": []}
    for f in frames:
        out["t"].append(f.time)
        out["q"].append(critical_section([f], geometry, sampler, dx, n_sections=1)["q"])
        out["H_o"].append(upstream_head([f], geometry, sampler, dx)["H_o"])
        out["stored"].append(float(np.sum(mass / f.rho[(f.kind == 0) & (f.x < x_section)])))
    return out


def run_steady(case: Case, path, analyse, meta: dict, window, log=None) -> dict:
    """Run a steady validation case and analyse its last ``window`` seconds (s).

    ``analyse(path, t_from)`` returns the analysis dict; ``meta`` is the start of the result.
    A run the guard stopped is marked ``failed`` and, if it lasted longer than ``window``,
    analysed over the window before the stop (an analysis error is then tolerated, since
    the frames may not be steady).  Writes ``<path>.json`` beside the HDF5 file."""
    path = Path(path)
    run = run_case(case, path, log=log)
    t_end = case.run["t_end"]
    res = {**meta, "physics": case.physics, "geometry": case.geometry, "run": run}
    res["failed"] = bool(run["error"]) or run["t"] < t_end - 1e-9
    t_last = run["t"] if res["failed"] else t_end
    if t_last > window:
        try:
            res.update(analyse(path, t_last - window))
        except (ValueError, KeyError):
            if not res["failed"]:
                raise
    write_json(path.with_suffix(".json"), res)
    return res


def frame_window(path, t_from, t_to=math.inf):
    """Indices of the frames of ``path`` with ``t_from <= time <= t_to`` (s)."""
    import h5py

    with h5py.File(path, "r") as f:
        names = sorted(f["frames"].keys())
        times = [float(f["frames"][n].attrs["time"]) for n in names]
    return [i for i, t in enumerate(times) if t_from - 1e-9 <= t <= t_to + 1e-9]


def remove_run_files(path) -> None:
    """Delete a run's output file ``OUT.h5``, its XDMF sidecar ``OUT.xdmf`` and its checkpoint
    ``OUT.ckpt.h5``, where they exist.  For the benchmarks that keep only a run's JSON and CSV
    (the output of a run at dx = 0.005 m is a few hundred MB)."""
    from ..checkpoint import checkpoint_path
    from ..io import xdmf_path

    path = Path(path)
    for p in (path, xdmf_path(path), checkpoint_path(path)):
        p.unlink(missing_ok=True)


def write_json(path, data) -> Path:
    path = Path(path)
    path.write_text(json.dumps(jsonable(data), indent=1))
    return path


def write_csv(path, rows: list[dict]) -> Path:
    """``rows`` (dicts) as CSV, one column per key in the order the keys first appear; a key
    a row lacks (a run that stopped before it could be read) and non-finite floats are
    empty cells."""
    path = Path(path)
    names = list(dict.fromkeys(n for r in rows for n in r))
    with open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(names)
        for r in rows:
            wr.writerow([_csv_cell(r.get(n, "")) for n in names])
    return path


def _csv_cell(value):
    if isinstance(value, float):
        return f"{value:.6g}" if math.isfinite(value) else ""
    return value
