"""Sweeps: many independent runs (cases x discharges) as tasks on dask.distributed (issue 8).

A *sweep file* (TOML) holds one ``[sweep]`` table::

    [sweep]
    name = "thesis_night"
    out_dir = "thesis_night"        # relative to the working directory; "" = the name
    threads_per_task = 1            # Numba threads of each task
    n_workers = 0                   # LocalCluster workers; 0 = cores // threads_per_task
    dx = 0.01                       # particle spacing of the generated tasks (m)
    t_end = 6.0                     # simulated time of each run (s)
    window = 2.0                    # averaging window at the end of each run (s)
    output_interval = 0.05          # time between saved frames (s)
    scheme = "delta_fourtakas_no_xsph"   # numerical scheme (sphillway.validation.SCHEMES)
    prototype_scale = 12.0          # λ of the cavitation index at prototype scale
    cases = ["G1-H06-2.0", ...]     # thesis case ids (data/thesis_cases.csv), or ["all"]
    discharges = "three_in_skimming_range"   # or: hc_over_hs = [2.0, 2.4]
    [sweep.physics]                 # laid over the scheme's [physics] in every task
    [sweep.run]                     # laid over every task's [run]

    [[sweep.task]]                  # explicit tasks, beside or instead of the cases
    name = "tank"
    analysis = "file"               # "file": sphillway analyze of the window; "none"
    case = { case = { kind = "still_tank" }, particles = { dx = 0.02 }, run = { t_end = 0.2 } }

Generated tasks are the steady spillway runs of :func:`sphillway.validation.meireles_matos.
spillway_case` on the preset ``thesis:<id>``: an inflow reach whose buffer holds the level
1.05 times the critical-flow head of the target ``q = sqrt(g h_c³)``, ``h_c = (h_c/h_s) h_s``
(the discharge then follows the flow and is measured on the crest).  With
``discharges = "three_in_skimming_range"`` the three ``h_c/h_s`` are the CSV's
``hc_over_hs_min``, their midpoint and ``hc_over_hs_max``; every value must lie above the onset
of skimming flow of all four relations of :mod:`sphillway.hydraulics` (SPEC §4).

Every task writes ``OUT_DIR/<task>.h5``, the analysis folder ``OUT_DIR/<task>_analysis/`` and,
once it has finished, ``OUT_DIR/<task>.json`` (status, message, wall time, parameters, the run
record and the analysis), written atomically (temporary file + ``os.replace``).  A run is
therefore finished exactly when its JSON exists: a killed task leaves none and is run again by
the next :func:`run_sweep`, from its last checkpoint (``OUT_DIR/<task>.ckpt.h5``, written every
``run.checkpoint_interval`` s of wall time) when there is one; finished tasks are skipped,
failed ones (exception or blow-up guard, status ``"failed"``) too unless ``rerun_failed``
(then from the start).  The sweep ends with
``OUT_DIR/summary.csv`` (one row per task, finished or not).

Errors in a sweep file (unknown keys, bad values, unknown case ids, discharges below the onset
of skimming flow) raise :class:`SweepError` before any cluster starts.
"""

from __future__ import annotations

import copy
import json
import math
import os
import socket
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from .case import Case, CaseError, Key, check_section
from .validation.common import DEFAULT_SCHEME

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib

__all__ = ["SweepError", "Sweep", "SWEEP_SCHEMA", "TASK_SCHEMA", "DISCHARGE_RULES",
           "ANALYSES", "load_sweep", "thesis_tasks", "skimming_onset", "default_workers",
           "task_states", "run_task", "run_sweep", "write_summary", "estimate_tasks",
           "NS_PER_PARTICLE_STEP", "DT_FACTOR", "SUMMARY_COLUMNS", "sweep_from_dict",
           "summary_row", "SweepResult"]


class SweepError(CaseError):
    """An invalid sweep file: the message names the key (``sweep.key``) and what is allowed."""


DISCHARGE_RULES = ("three_in_skimming_range",)
ANALYSES = ("file", "none")
#: measured cost of the default scheme on one thread (ns per particle-step), for estimates
#: (docs/study.md: 450 ns as the issue states; the short thesis run measured here is quoted there)
NS_PER_PARTICLE_STEP = 450.0
#: mean time step over ``cfl h / c0``, measured on a thesis case at dx = 0.01 m
#: (1.00e-4 s against 1.08e-4 s: the viscous part of the Monaghan & Kos limit)
DT_FACTOR = 0.925

_POS = dict(lo=0.0, lo_open=True)

#: scalar keys of ``[sweep]`` (the lists ``cases``, ``hc_over_hs`` and the tables
#: ``physics``, ``run`` and ``task`` are checked separately)
SWEEP_SCHEMA: dict[str, Key] = {
    "name": Key(None, str, doc="sweep name (the default output folder)"),
    "out_dir": Key("", str, doc="output folder (relative: to the working directory, as "
                                "output.path of a case); '' = name"),
    "threads_per_task": Key(1, int, lo=1, hi=256, doc="Numba threads of each task"),
    "n_workers": Key(0, int, lo=0, doc="LocalCluster workers; 0 = cores // threads_per_task"),
    "allowed_failures": Key(1, int, lo=0, hi=10,
                            doc="LocalCluster: times a task may lose its worker (killed, out "
                                "of memory) and be rescheduled before it counts as lost"),
    "dx": Key(0.0, float, lo=0.0, doc="particle spacing of the generated tasks (m); "
                                      "required with cases"),
    "t_end": Key(0.0, float, lo=0.0, doc="simulated time of each generated run (s); "
                                         "required with cases"),
    "window": Key(0.0, float, lo=0.0,
                  doc="averaging window at the end of each run (s); 0 = the last 5 frames"),
    "output_interval": Key(0.05, float, **_POS, doc="time between saved frames (s)"),
    "scheme": Key(DEFAULT_SCHEME, str, doc="numerical scheme name "
                                           "(sphillway.validation.SCHEMES)"),
    "prototype_scale": Key(12.0, float, **_POS,
                           doc="length ratio λ of the prototype for the cavitation index"),
    "discharges": Key("", str, doc="rule for the discharges of every case: "
                                   "'three_in_skimming_range' (or give hc_over_hs)"),
    "level_factor": Key(1.05, float, lo=1.0, hi=2.0,
                        doc="inflow level over the critical-flow head of the target q"),
    "reach_factor": Key(2.0, float, lo=0.5, hi=10.0,
                        doc="inflow reach length = max(0.8 m, reach_factor x level)"),
    "approach_factor": Key(0.0, float, lo=0.0, hi=10.0,
                           doc="raise the inflow reach floor to approach_factor x level below "
                               "the crest (whole dx; 0 = on the flume floor, the full "
                               "spillway height)"),
    "initial_flow": Key(False, bool,
                        doc="start the inflow reach moving at the inflow velocity "
                            "(geometry.initial_flow; else at rest)"),
    "apron_length": Key(0.1, float, **_POS, doc="floor past the last step edge (m)"),
    "coef_c": Key(10.0, float, lo=1.0, hi=200.0, doc="c0 = coef_c sqrt(g H_max)"),
}
_SWEEP_LISTS_TABLES = ("cases", "hc_over_hs", "physics", "run", "task")

#: keys of one ``[[sweep.task]]``
TASK_SCHEMA: dict[str, Key] = {
    "name": Key(None, str, doc="task name: the output files OUT_DIR/<name>.h5/.json"),
    "analysis": Key("file", str, choices=ANALYSES,
                    doc="'file': sphillway analyze of the averaging window; 'none'"),
    "case_file": Key("", str, doc="case file (TOML), relative to the sweep file"),
    "window": Key(-1.0, float, doc="averaging window (s); < 0 = the sweep's"),
}

SUMMARY_COLUMNS = (
    "task", "status", "case_id", "group", "step_shape", "slope_H", "incl_H", "h_s",
    "hc_over_hs_target", "q_target", "dx", "t_end", "t_reached", "wall_s", "steps",
    "particles", "q", "hc_over_hs", "F_star", "L_i", "d_i", "L_i_over_Ks", "A", "N_mean",
    "sigma_min_prototype", "sigma_min_prototype_vmax", "q_prototype", "message",
)


@dataclass
class Sweep:
    """A validated sweep: its settings, the resolved task list and the output folder."""

    name: str
    out_dir: Path
    settings: dict
    tasks: list = field(default_factory=list)
    source: str = ""

    @property
    def threads_per_task(self) -> int:
        return self.settings["threads_per_task"]

    def task_names(self) -> list[str]:
        return [t["name"] for t in self.tasks]


# --- thesis cases and discharges ------------------------------------------------------------

def skimming_onset(row) -> dict:
    """``(h_c/h_s)`` at the onset of skimming flow of a row of ``data/thesis_cases.csv`` by
    the four relations of :mod:`sphillway.hydraulics` (Chinnarasri & Wongwises with the
    row's step inclination; 0 for horizontal steps)."""
    from . import hydraulics as hy

    h_s, l_s = row["h_s_m"], row["l_s_m"]
    inc = math.atan(1.0 / row["incl_H"]) if row["incl_H"] > 0 else 0.0
    return {"chanson_1994": float(hy.skimming_onset_chanson_1994(h_s, l_s)),
            "chanson_2002": float(hy.skimming_onset_chanson_2002(h_s, l_s)),
            "boes_hager_2003": float(hy.skimming_onset_boes_hager_2003(h_s, l_s)),
            "chinnarasri_wongwises_2004":
                float(hy.skimming_onset_chinnarasri_wongwises_2004(h_s, l_s, inc))}


def _task_name(case_id, hc_hs, dx):
    return f"{case_id}_hc{hc_hs:.3f}_dx{dx:g}"


def thesis_tasks(case_ids, dx, t_end, *, discharges="three_in_skimming_range",
                 hc_over_hs=None, window=2.0, output_interval=0.05, scheme=DEFAULT_SCHEME,
                 physics=None, run=None, threads=1, level_factor=1.05, reach_factor=2.0,
                 approach_factor=0.0, initial_flow=False, apron_length=0.1, coef_c=10.0,
                 prototype_scale=12.0) -> list[dict]:
    """The steady spillway tasks of the thesis cases ``case_ids`` (``["all"]``: all 26) at
    particle spacing ``dx`` (m) for ``t_end`` (s): three ``h_c/h_s`` in each case's skimming
    range (``discharges``) or the given ``hc_over_hs`` list.  Each task is a dict with
    ``name``, ``case`` (the complete case as a dict), ``analysis``, ``window`` (s),
    ``threads`` and ``parameters`` (case id, group, step shape, slopes, ``h_s``, target
    ``h_c/h_s`` and ``q`` (m²/s), inflow level (m), the onset relations).

    ``approach_factor > 0`` raises the reach floor (``geometry.reach_floor``, whole ``dx``)
    so that the crest stands about ``approach_factor`` x level above it: a reach of depth
    ``(1 + approach_factor)`` x level instead of the whole spillway height plus the level.
    ``initial_flow`` starts the reach moving at the inflow velocity (``geometry.initial_flow``)."""
    from . import hydraulics as hy
    from .geometry.presets import THESIS_GROUPS, thesis_cases
    from .geometry import build_layout
    from .open_boundaries import head_from_discharge
    from .validation.meireles_matos import spillway_case

    rows = {r["id"]: r for r in thesis_cases()}
    ids = list(rows) if list(case_ids) == ["all"] else list(case_ids)
    for cid in ids:
        if cid not in rows:
            raise SweepError(f"sweep.cases: {cid!r} is not a thesis case; allowed: 'all' or "
                             f"{', '.join(rows)}")
    if len(set(ids)) != len(ids):
        raise SweepError("sweep.cases lists a case twice")
    tasks = []
    for cid in ids:
        row = rows[cid]
        lo, hi = row["hc_over_hs_min"], row["hc_over_hs_max"]
        if hc_over_hs is None:
            if discharges not in DISCHARGE_RULES:
                raise SweepError(f"sweep.discharges = {discharges!r} is not allowed; one of "
                                 f"{', '.join(map(repr, DISCHARGE_RULES))} (or give "
                                 f"sweep.hc_over_hs)")
            ratios = [lo, 0.5 * (lo + hi), hi]
        else:
            ratios = list(hc_over_hs)
        onset = skimming_onset(row)
        for r in ratios:
            if r <= max(onset.values()):
                name, val = max(onset.items(), key=lambda kv: kv[1])
                raise SweepError(
                    f"sweep.hc_over_hs = {r:g} for {cid} is not skimming flow: the onset of "
                    f"skimming is h_c/h_s = {val:.3f} ({name}); allowed: values above it "
                    f"(the study's range is {lo:g} ... {hi:g})")
        crest_height = THESIS_GROUPS[row["group"]][1]
        for r in ratios:
            q = float(hy.critical_discharge(r * row["h_s_m"]))
            name = _task_name(cid, r, dx)
            level = level_factor * head_from_discharge(q, crest_height, hy.G)
            floor = 0.0
            if approach_factor > 0:
                floor = max(0.0, dx * math.floor((crest_height - approach_factor * level)
                                                 / dx + 1e-9))
                level = level_factor * head_from_discharge(q, crest_height - floor, hy.G)
            reach = max(0.8, reach_factor * level)
            try:
                case = spillway_case(
                    q, dx, scheme, kind=f"thesis:{cid}", crest_height=crest_height,
                    t_end=t_end, output_interval=output_interval, reach_length=reach,
                    apron_length=apron_length, level=level, coef_c=coef_c, threads=threads,
                    path=f"{name}.h5", physics=physics, reach_floor=floor,
                    initial_flow=initial_flow,
                    name=f"{cid}, h_c/h_s = {r:.3f}, q = {q:.5g} m2/s")
                raw = case.to_dict()
                if run:
                    raw["run"].update(run)
                case = Case.from_dict(raw)
                build_layout(case)  # the geometry checks (dx against the steps and the head)
            except CaseError as exc:
                raise SweepError(f"{cid} at h_c/h_s = {r:g}, sweep.dx = {dx:g}: {exc}") from None
            inc = math.atan(1.0 / row["incl_H"]) if row["incl_H"] > 0 else 0.0
            tasks.append({
                "name": name, "case": case.to_dict(), "analysis": "file", "window": window,
                "threads": threads, "prototype_scale": prototype_scale,
                "parameters": {
                    "case_id": cid, "group": row["group"], "step_shape": row["step_shape"],
                    "slope_H": row["slope_H"], "incl_H": row["incl_H"], "h_s": row["h_s_m"],
                    "l_s": row["l_s_m"], "theta": math.atan(1.0 / row["slope_H"]),
                    "step_inclination": inc, "crest_height": crest_height,
                    "hc_over_hs_target": r, "q_target": q, "level": level,
                    "reach_floor": floor, "initial_flow": bool(initial_flow),
                    "reach_length": case.geometry["reach_length"], "dx": dx, "t_end": t_end,
                    "window": window, "scheme": scheme,
                    "hc_over_hs_range": [lo, hi], "skimming_onset": onset}})
    return tasks


# --- the sweep file ---------------------------------------------------------------------------

def _number_list(name, value, lo=0.0):
    if not isinstance(value, list) or not value:
        raise SweepError(f"{name} must be a non-empty list of numbers, got {value!r}")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                or not v > lo:
            raise SweepError(f"{name}: {v!r} is not allowed; a number > {lo:g}")
        out.append(float(v))
    return out


def _check_overrides(section, given):
    """A partial ``[physics]`` / ``[run]`` table checked against the case schema."""
    from .case import SCHEMA

    if not isinstance(given, dict):
        raise SweepError(f"[sweep.{section}] must be a table, got {given!r}")
    schema = SCHEMA[section]
    for k, v in given.items():
        if k not in schema:
            raise SweepError(f"sweep.{section}.{k} is not a known key; allowed keys: "
                             f"{', '.join(schema)}")
        try:
            schema[k].check(f"sweep.{section}.{k}", v)
        except CaseError as exc:
            raise SweepError(str(exc)) from None
    return dict(given)


def _merge(base, over):
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _explicit_task(i, raw, settings, base_dir, physics, run):
    from .geometry import build_layout

    if not isinstance(raw, dict):
        raise SweepError(f"sweep.task[{i}] must be a table, got {raw!r}")
    given = {k: v for k, v in raw.items() if k != "case"}
    try:
        t = check_section(f"sweep.task[{i}]", given, TASK_SCHEMA)
    except CaseError as exc:
        msg = str(exc)
        if "is not a known key" in msg:
            msg += ", case"
        raise SweepError(msg) from None
    name = t["name"]
    if not name or any(c in name for c in "/\\") or name.startswith("."):
        raise SweepError(f"sweep.task[{i}].name = {name!r} must be a plain file name "
                         f"(no '/' or leading '.')")
    if ("case" in raw) == bool(t["case_file"]):
        raise SweepError(f"sweep.task[{i}] ({name}) needs exactly one of case (a table of "
                         f"case sections) or case_file")
    if t["case_file"]:
        path = (base_dir / t["case_file"])
        try:
            case_raw = tomllib.loads(path.read_text())
        except OSError as exc:
            raise SweepError(f"sweep.task[{i}].case_file: cannot read {path}: "
                             f"{exc.strerror}") from None
        except tomllib.TOMLDecodeError as exc:
            raise SweepError(f"sweep.task[{i}].case_file {path}: not valid TOML: {exc}") from None
    else:
        case_raw = raw["case"]
        if not isinstance(case_raw, dict):
            raise SweepError(f"sweep.task[{i}].case must be a table of case sections")
    merged = _merge({"physics": physics, "run": run}, case_raw)
    merged.setdefault("run", {})["threads"] = settings["threads_per_task"]
    merged.setdefault("output", {})["path"] = f"{name}.h5"
    try:
        case = Case.from_dict(merged)
        build_layout(case)  # the geometry checks
    except CaseError as exc:
        raise SweepError(f"sweep.task[{i}] ({name}): {exc}") from None
    window = settings["window"] if t["window"] < 0 else t["window"]
    return {"name": name, "case": case.to_dict(), "analysis": t["analysis"], "window": window,
            "threads": settings["threads_per_task"],
            "prototype_scale": settings["prototype_scale"],
            "parameters": {"case_kind": case.kind, "dx": case.particles["dx"],
                           "t_end": case.run["t_end"], "window": window}}


def sweep_from_dict(raw: dict, base_dir=".", source="") -> Sweep:
    """Validate a parsed sweep file (``{"sweep": {...}}``); ``base_dir`` resolves relative
    ``case_file`` paths (``out_dir`` is relative to the working directory, as a case's
    ``output.path``).  Raises :class:`SweepError`."""
    from .validation.common import SCHEMES

    base_dir = Path(base_dir)
    if not isinstance(raw, dict) or set(raw) != {"sweep"}:
        extra = sorted(set(raw) - {"sweep"}) if isinstance(raw, dict) else []
        if extra:
            raise SweepError(f"[{extra[0]}] is not a known section; allowed: sweep")
        raise SweepError("a sweep file needs a [sweep] table")
    sw = raw["sweep"]
    if not isinstance(sw, dict):
        raise SweepError("[sweep] must be a table")
    scalars = {k: v for k, v in sw.items() if k not in _SWEEP_LISTS_TABLES}
    unknown = sorted(set(scalars) - set(SWEEP_SCHEMA))
    if unknown:
        raise SweepError(f"sweep.{unknown[0]} is not a known key; allowed keys: "
                         f"{', '.join(list(SWEEP_SCHEMA) + list(_SWEEP_LISTS_TABLES))}")
    try:
        s = check_section("sweep", scalars, SWEEP_SCHEMA)
    except CaseError as exc:
        raise SweepError(str(exc)) from None
    if s["scheme"] not in SCHEMES:
        raise SweepError(f"sweep.scheme = {s['scheme']!r} is not allowed; one of "
                         f"{', '.join(map(repr, SCHEMES))}")
    physics = _check_overrides("physics", sw.get("physics", {}))
    run = _check_overrides("run", sw.get("run", {}))
    if "threads" in run:
        raise SweepError("sweep.run.threads is set by sweep.threads_per_task; leave it out")
    tasks = []
    cases = sw.get("cases")
    if cases is not None:
        if isinstance(cases, str):
            cases = [cases]
        if not isinstance(cases, list) or not cases or not all(isinstance(c, str) for c in cases):
            raise SweepError(f"sweep.cases must be a list of thesis case ids or ['all'], "
                             f"got {cases!r}")
        for key, lo in (("dx", 0.0), ("t_end", 0.0)):
            if not s[key] > lo:
                raise SweepError(f"sweep.{key} is required with sweep.cases (a number > 0)")
        if s["window"] > s["t_end"]:
            raise SweepError(f"sweep.window = {s['window']:g} must not exceed sweep.t_end = "
                             f"{s['t_end']:g}")
        hc = sw.get("hc_over_hs")
        if hc is not None:
            if s["discharges"]:
                raise SweepError("give sweep.discharges or sweep.hc_over_hs, not both")
            hc = _number_list("sweep.hc_over_hs", hc)
        elif not s["discharges"]:
            raise SweepError("sweep.cases needs sweep.discharges = 'three_in_skimming_range' "
                             "or a list sweep.hc_over_hs")
        tasks += thesis_tasks(
            cases, s["dx"], s["t_end"], discharges=s["discharges"] or None, hc_over_hs=hc,
            window=s["window"], output_interval=s["output_interval"], scheme=s["scheme"],
            physics=physics, run=run, threads=s["threads_per_task"],
            level_factor=s["level_factor"], reach_factor=s["reach_factor"],
            approach_factor=s["approach_factor"], initial_flow=s["initial_flow"],
            apron_length=s["apron_length"], coef_c=s["coef_c"],
            prototype_scale=s["prototype_scale"])
    elif "hc_over_hs" in sw or s["discharges"]:
        raise SweepError("sweep.discharges / sweep.hc_over_hs need sweep.cases")
    explicit = sw.get("task", [])
    if not isinstance(explicit, list):
        raise SweepError("sweep.task must be an array of tables ([[sweep.task]])")
    for i, t in enumerate(explicit):
        tasks.append(_explicit_task(i, t, s, base_dir, physics, run))
    if not tasks:
        raise SweepError("the sweep has no task: give sweep.cases or [[sweep.task]] tables")
    names = [t["name"] for t in tasks]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise SweepError(f"task name {dup[0]!r} appears twice; task names must be unique")
    out_dir = Path(s["out_dir"] or s["name"])  # relative to the working directory
    return Sweep(name=s["name"], out_dir=out_dir, settings={**s, "physics": physics, "run": run},
                 tasks=tasks, source=source)


def load_sweep(path) -> Sweep:
    """Read and validate a sweep file (TOML); relative ``case_file`` paths are relative to
    its folder, ``out_dir`` to the working directory."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise SweepError(f"cannot read sweep file {path}: {exc.strerror}") from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(f"{path}: not valid TOML: {exc}") from None
    return sweep_from_dict(raw, path.parent, source=text)


# --- one task -----------------------------------------------------------------------------------

def _write_json_atomic(path, data):
    from .validation.common import jsonable

    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(jsonable(data), indent=1))
    os.replace(tmp, path)
    return path


def _analyse(task, h5, out_dir):
    """``sphillway analyze`` of the averaging window of ``h5`` (no figures)."""
    from .analysis import analyze_file
    from .validation.common import frame_window

    t_end = task["case"]["run"]["t_end"]
    window = task["window"]
    frames = frame_window(h5, t_end - window) if window > 0 else slice(-5, None)
    if isinstance(frames, list) and not frames:
        raise ValueError(f"no frame in the averaging window {t_end - window:g} ... {t_end:g} s")
    return analyze_file(h5, frames, out_dir / f"{task['name']}_analysis",
                        prototype_scale=task["prototype_scale"], figures=False)


def run_task(task: dict, out_dir) -> dict:
    """Run one sweep task in this process: set the Numba thread count (``task["threads"]``),
    run the case to its ``t_end`` writing ``out_dir/<name>.h5``, analyse it and write
    ``out_dir/<name>.json`` atomically.  Returns the JSON's content.

    The run writes its checkpoint ``out_dir/<name>.ckpt.h5`` every ``run.checkpoint_interval``
    s of wall time (default 600 s).  A task with no JSON yet (a killed one) whose checkpoint
    was taken from the same case continues from it instead of starting again (``run`` then
    records ``resumed_from``, the simulated time it went on from); a failed task rerun, or a
    changed case, starts afresh.  The checkpoint is removed once the task is done.

    A run stopped by the blow-up guard, or any exception, gives status ``"failed"`` with the
    message.  While the task runs, ``out_dir/<name>.running`` holds the worker's host, pid and
    start time (removed at the end)."""
    import numba

    from .checkpoint import checkpoint_matches, checkpoint_path
    from .validation.common import run_case

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    name = task["name"]
    h5 = out_dir / f"{name}.h5"
    marker = out_dir / f"{name}.running"
    t0 = time.time()
    _write_json_atomic(marker, {"host": socket.gethostname(), "pid": os.getpid(),
                                "started": t0})
    threads = min(int(task["threads"]), numba.config.NUMBA_NUM_THREADS)
    numba.set_num_threads(threads)
    res = {"task": name, "status": "failed", "message": "", "parameters": task["parameters"],
           "case": task["case"], "threads": threads, "host": socket.gethostname(),
           "started": t0}
    try:
        raw = copy.deepcopy(task["case"])
        raw["run"]["threads"] = threads
        raw["output"]["path"] = str(h5)
        case = Case.from_dict(raw)
        ckpt = checkpoint_path(h5)
        resume = (not (out_dir / f"{name}.json").exists() and h5.is_file()
                  and checkpoint_matches(ckpt, case))
        run = run_case(case, h5, checkpoint=True, resume=resume)
        res["run"] = run
        t_end = case.run["t_end"]
        if run["error"]:
            res["message"] = run["error"]
        elif run["t"] < t_end - 1e-9:
            res["message"] = f"stopped at t = {run['t']:.6g} s before t_end = {t_end:g} s"
        else:
            if task["analysis"] == "file":
                res["analysis"] = _analyse(task, h5, out_dir)
            res["status"] = "done"
            ckpt.unlink(missing_ok=True)  # a finished task is not continued
    except Exception as exc:  # noqa: BLE001 - recorded in the task's JSON
        tb = traceback.format_exc(limit=-3)
        res["message"] = f"{type(exc).__name__}: {exc}"
        res["traceback"] = tb
    res["wall_s"] = time.time() - t0
    _write_json_atomic(out_dir / f"{name}.json", res)
    try:
        marker.unlink()
    except FileNotFoundError:
        pass
    return res


def reanalyse_sweep(sweep: Sweep, log=None) -> list[str]:
    """Analyse the finished tasks of ``sweep`` again from their HDF5 files with the current
    analysis code, in this process (no simulation): each ``done`` task's JSON gets the new
    ``analysis`` and a ``reanalysed`` time (s since the epoch), written atomically; then
    ``summary.csv``.  For an analysis that has improved since the runs.  Returns the names
    re-analysed; tasks without their HDF5 file are left as they are (``log`` says so)."""
    names = []
    for task in sweep.tasks:
        path = sweep.out_dir / f"{task['name']}.json"
        try:
            res = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        h5 = sweep.out_dir / f"{task['name']}.h5"
        if res.get("status") != "done" or task["analysis"] != "file":
            continue
        if not h5.is_file():
            if log:
                log(f"{task['name']}: {h5} is missing; analysis left as it was")
            continue
        res["analysis"] = _analyse(task, h5, sweep.out_dir)
        res["reanalysed"] = time.time()
        _write_json_atomic(path, res)
        names.append(task["name"])
        if log:
            log(f"{task['name']}: re-analysed")
    write_summary(sweep)
    return names


# --- states, summary -----------------------------------------------------------------------------

def task_states(sweep: Sweep) -> dict[str, str]:
    """``name -> "done" | "failed" | "missing"`` from the task JSONs in ``sweep.out_dir``
    (an unreadable JSON counts as missing)."""
    out = {}
    for name in sweep.task_names():
        p = sweep.out_dir / f"{name}.json"
        try:
            out[name] = json.loads(p.read_text()).get("status", "missing")
        except (OSError, ValueError):
            out[name] = "missing"
    return out


def _get(d, *keys):
    for k in keys:
        if not isinstance(d, dict) or d.get(k) is None:
            return math.nan
        d = d[k]
    return d


def summary_row(task: dict, res: dict | None, status: str = "missing", message: str = "") -> dict:
    """One row of ``summary.csv`` from a task and its JSON content (``None``: not finished)."""
    p = task["parameters"]
    row = {c: math.nan for c in SUMMARY_COLUMNS}
    row.update(task=task["name"], status=status, message=message,
               case_id=p.get("case_id", p.get("case_kind", "")), group=p.get("group", ""),
               step_shape=p.get("step_shape", ""), slope_H=p.get("slope_H", math.nan),
               incl_H=p.get("incl_H", math.nan), h_s=p.get("h_s", math.nan),
               hc_over_hs_target=p.get("hc_over_hs_target", math.nan),
               q_target=p.get("q_target", math.nan), dx=p.get("dx", math.nan),
               t_end=p.get("t_end", math.nan))
    if res is None:
        return row
    row["status"] = res.get("status", status)
    row["message"] = (res.get("message") or "").splitlines()[0][:200] if res.get("message") else ""
    run = res.get("run") or {}
    row.update(t_reached=run.get("t", math.nan), wall_s=res.get("wall_s", math.nan),
               steps=run.get("steps", ""), particles=run.get("particles", ""))
    a = res.get("analysis") or {}
    if a.get("analysis_kind") == "stepped_spillway":
        h_s = p.get("h_s", math.nan)
        q = _get(a, "critical_section", "q")
        L_i = _get(a, "inception_point", "L_i")
        theta = p.get("theta", math.nan)
        ks = h_s * math.cos(theta) if math.isfinite(h_s) and math.isfinite(theta) else math.nan
        n = [v for v in (_get(a, "steps", "N") if isinstance(_get(a, "steps", "N"), list) else [])
             if v is not None]
        row.update(q=q, hc_over_hs=_get(a, "flow_regime", "h_c_over_h_s"),
                   F_star=_get(a, "flow_regime", "roughness_froude"), L_i=L_i,
                   d_i=_get(a, "inception_point", "d_i"),
                   L_i_over_Ks=L_i / ks if ks > 0 else math.nan,
                   A=_get(a, "energy_loss", "A"),
                   N_mean=sum(n) / len(n) if n else math.nan,
                   sigma_min_prototype=_get(a, "cavitation", "sigma_min_prototype"),
                   sigma_min_prototype_vmax=_get(a, "cavitation", "sigma_min_prototype_vmax"),
                   q_prototype=_get(a, "cavitation", "q_prototype"))
    return row


def write_summary(sweep: Sweep, lost: dict | None = None) -> Path:
    """``sweep.out_dir/summary.csv``: one row per task in sweep order (``lost``: name ->
    message of tasks whose worker was lost, written as status ``"lost"``)."""
    import csv

    lost = lost or {}
    sweep.out_dir.mkdir(parents=True, exist_ok=True)
    path = sweep.out_dir / "summary.csv"
    tmp = path.with_name(".summary.csv.tmp")
    with open(tmp, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(SUMMARY_COLUMNS)
        for task in sweep.tasks:
            res = None
            try:
                res = json.loads((sweep.out_dir / f"{task['name']}.json").read_text())
            except (OSError, ValueError):
                pass
            status = "lost" if task["name"] in lost else "missing"
            row = summary_row(task, res, status, lost.get(task["name"], ""))
            wr.writerow(["" if isinstance(v, float) and not math.isfinite(v)
                         else (f"{v:.6g}" if isinstance(v, float) else v)
                         for v in (row[c] for c in SUMMARY_COLUMNS)])
    os.replace(tmp, path)
    return path


# --- the driver ---------------------------------------------------------------------------------

def default_workers(threads_per_task: int, cores: int | None = None) -> int:
    """LocalCluster workers: ``cores // threads_per_task`` (at least 1)."""
    cores = cores or os.cpu_count() or 1
    return max(1, cores // max(1, threads_per_task))


@dataclass
class SweepResult:
    """What :func:`run_sweep` did: task names run, skipped (finished before) and lost (their
    worker died), the final states and the summary path."""

    ran: list
    skipped: list
    lost: dict
    states: dict
    summary: Path

    @property
    def ok(self) -> bool:
        return all(s == "done" for s in self.states.values())


def run_sweep(sweep: Sweep, *, scheduler: str | None = None, n_workers: int | None = None,
              rerun_failed: bool = False, progress: bool | None = None, log=None,
              client=None) -> SweepResult:
    """Run the unfinished tasks of ``sweep`` on dask.distributed and write the summary.

    ``scheduler``: address of a running scheduler (e.g. ``tcp://host:8786``); by default a
    ``LocalCluster`` with ``n_workers`` (default ``sweep.n_workers``, or ``cores //
    threads_per_task``) worker processes of one thread each is started and closed at the end.
    ``client``: an existing :class:`distributed.Client` instead.  Tasks whose JSON says
    ``done`` are skipped, ``failed`` ones too unless ``rerun_failed``.  ``progress``: a tqdm bar
    (default: when stderr is a terminal); ``log(msg)`` gets one line per finished task."""
    import sys

    from tqdm import tqdm

    sweep.out_dir.mkdir(parents=True, exist_ok=True)
    _write_json_atomic(sweep.out_dir / "sweep.json",
                       {"name": sweep.name, "settings": sweep.settings, "source": sweep.source,
                        "tasks": [{k: t[k] for k in ("name", "parameters")} for t in sweep.tasks]})
    states = task_states(sweep)
    skip = {"done"} if rerun_failed else {"done", "failed"}
    todo = [t for t in sweep.tasks if states[t["name"]] not in skip]
    skipped = [t["name"] for t in sweep.tasks if states[t["name"]] in skip]
    lost: dict[str, str] = {}
    ran: list[str] = []
    if log:
        log(f"sweep {sweep.name}: {len(sweep.tasks)} tasks, {len(skipped)} finished before "
            f"(skipped), {len(todo)} to run; output {sweep.out_dir}")
    try:
        if todo:
            import dask
            from distributed import Client, LocalCluster, as_completed

            cluster = own_client = None
            if client is None:
                if scheduler:
                    client = own_client = Client(scheduler)
                else:
                    n = n_workers or sweep.settings["n_workers"] or \
                        default_workers(sweep.threads_per_task)
                    with dask.config.set({"distributed.scheduler.allowed-failures":
                                          sweep.settings["allowed_failures"]}):
                        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                               dashboard_address=None)
                    client = own_client = Client(cluster)
            if progress is None:
                progress = sys.stderr.isatty()
            bar = tqdm(total=len(sweep.tasks), initial=len(skipped), unit="task",
                       desc=sweep.name, disable=not progress)
            futures = {}
            try:
                for t in todo:
                    f = client.submit(run_task, t, str(sweep.out_dir.resolve()), pure=False,
                                      key=f"sphillway-{sweep.name}-{t['name']}-{time.time_ns()}")
                    futures[f] = t["name"]
                for f in as_completed(futures):
                    name = futures[f]
                    try:
                        res = f.result()
                        msg = res["status"] + (f": {res['message']}" if res["message"] else "")
                        ran.append(name)
                    except Exception as exc:  # noqa: BLE001 - the worker died, or was killed
                        lost[name] = f"{type(exc).__name__}: {exc}"
                        msg = f"lost ({lost[name]})"
                    bar.update(1)
                    if log:
                        log(f"{name}: {msg}")
            finally:
                bar.close()
                for f in futures:
                    if not f.done():
                        f.cancel()
                if own_client is not None:
                    own_client.close()
                if cluster is not None:
                    cluster.close()
            for name in lost:  # a killed task leaves its marker behind
                (sweep.out_dir / f"{name}.running").unlink(missing_ok=True)
    finally:  # also after an interrupt: the summary of what is there
        summary = write_summary(sweep, lost)
    return SweepResult(ran=ran, skipped=skipped, lost=lost, states=task_states(sweep),
                       summary=summary)


# --- run-time estimate -----------------------------------------------------------------------

def estimate_tasks(sweep: Sweep, ns_per_particle_step: float = NS_PER_PARTICLE_STEP,
                   n_workers: int | None = None, cores: int | None = None) -> dict:
    """Estimated wall time of every task and of the sweep (s).

    Particles: the initial fluid of the case plus, for spillways, the water flowing at steady
    state (crest ``crest_length x h_c``, chute ``0.6 h_c`` deep along the pseudo-bottom, the
    step cavities ``½ h_s l_s`` each), over ``dx²``.  Steps: ``t_end / dt`` with
    ``dt =`` :data:`DT_FACTOR` ``cfl h / c0`` (the sound-speed limit of Monaghan & Kos,
    which governs these runs, as measured).
    Cost: ``ns_per_particle_step`` on one thread, divided by ``threads_per_task`` (ideal
    scaling, an assumption).  Sweep time: the tasks, longest first, on ``n_workers`` workers
    (default as :func:`run_sweep` with ``cores``)."""
    from . import hydraulics as hy
    from .geometry import build_layout

    rows = []
    for t in sweep.tasks:
        case = Case.from_dict(t["case"])
        lay = build_layout(case)
        ph, dx = case.physics, case.particles["dx"]
        n = lay.n_fluid
        hyd = lay.hydraulic
        if hyd and hyd.get("step_edges"):
            q = t["parameters"].get("q_target", 0.0)
            h_c = float(hy.critical_depth(q)) if q > 0 else 0.0
            edges = hyd["step_edges"]
            crest = hyd["crest"]
            chute = math.hypot(edges[-1][0] - crest["x_downstream"], edges[-1][1] - crest["z"])
            flow = (crest["x_downstream"] - crest["x_upstream"]) * h_c + chute * 0.6 * h_c \
                + len(edges) * 0.5 * hyd["h_s"] * hyd["l_s"]
            n += int(flow / dx ** 2)
        h = ph["coef_h"] * math.sqrt(2.0) * dx
        c0 = ph["c0"] if ph["c0"] > 0 else ph["coef_c"] * math.sqrt(ph["gravity"] * lay.height_scale)
        steps = case.run["t_end"] / (DT_FACTOR * ph["cfl"] * h / c0)
        wall = ns_per_particle_step * 1e-9 * n * steps / t["threads"]
        rows.append({"task": t["name"], "particles": n, "steps": int(steps),
                     "dt": case.run["t_end"] / steps, "wall_s": wall})
    nw = n_workers or sweep.settings["n_workers"] or default_workers(sweep.threads_per_task, cores)
    load = [0.0] * nw
    for w in sorted((r["wall_s"] for r in rows), reverse=True):
        i = min(range(nw), key=load.__getitem__)
        load[i] += w
    return {"tasks": rows, "n_workers": nw, "ns_per_particle_step": ns_per_particle_step,
            "total_task_s": sum(r["wall_s"] for r in rows), "sweep_s": max(load)}
