"""Stepped spillway of Meireles & Matos (2009): steady skimming flow and its analysis.

The spillway (preset ``meireles_matos_2009``: broad-crested weir 0.5 m high and long with a
round upstream corner, ten steps 0.05 m x 0.10 m, 1V:2H) is fed through a short upstream
reach by an inflow buffer (``geometry.upstream = "inflow"``) at one of the four measured
discharges (``data/meireles_matos_2009.csv``).  Time-averaged over the last frames of a
steady run (:mod:`sphillway.analysis`):

* the depth at the critical section on the crest (colour function, the section between ½
  and ⅔ of the crest whose Froude number is closest to 1) against ``h_c = (q²/g)^(1/3)``
  of the measured ``q``, and the crest discharge;
* at every step edge: the clear-water depth ``d(L)``, the boundary layer ``δ(L)``
  (``0.99 V_max``), the power-law exponent ``N``, ``α`` and the relative energy loss
  ``ΔH/H_o`` (:func:`~sphillway.analysis.step_edge_analysis`);
* the inception point ``L_i``, ``d_i`` where ``δ`` meets ``d``, against Meireles & Matos's
  ``L_i/K_s = 5.25 F*^0.95`` and ``d_i/K_s = 0.28 F*^0.68`` (the CSV's ``L_i_exp_m``,
  ``d_i_exp_m``); ``d(L)`` upstream of inception against
  ``d/d_i = 0.971 + 0.891 exp(-3.41 L/L_i)``; the slope ``A`` of ``ΔH/H_o = A L/L_i``.

Coordinates as in :mod:`sphillway.geometry.spillway`: crest from ``x = 0`` to ``0.5`` m at
``z = 0.5`` m, step edges at ``(0.5 + 0.1 k, 0.5 - 0.05 k)``, ``L`` along the pseudo-bottom
from the crest edge.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import hydraulics as hy
from ..analysis import (Sampler, critical_section, read_output, step_edge_analysis,
                        upstream_head)
from ..case import Case
from ..open_boundaries import head_from_discharge
from .common import (VALIDATION_SCHEME, crest_series, frame_window, read_data, run_steady,
                     scheme_options)

__all__ = ["SPILLWAY_HEIGHT", "H_S", "L_S", "THETA", "measured", "spillway_case",
           "analyse_spillway", "clear_water_depth_errors", "run_spillway", "STEADY_DEFAULTS", "TANK_DEFAULTS",
           "spillway_tank_case", "analyse_spillway_tank"]

SPILLWAY_HEIGHT = 0.5  # m (crest elevation above the floor)
H_S, L_S = 0.05, 0.10  # step height and length (m)
THETA = math.atan2(H_S, L_S)  # chute angle (rad)
G = hy.G

#: run length, averaging window (s), reach and apron lengths (m) of a steady run
STEADY_DEFAULTS = {"t_end": 6.0, "window": 2.0, "output_interval": 0.05,
                   "reach_length": 0.8, "apron_length": 0.1, "level_factor": 1.05,
                   "control": "level"}


def measured():
    """The four discharges of Meireles & Matos (2009) as a list of dicts (SI units):
    ``h_c_m, hc_over_hs, q_exp_m2s, d_i_exp_m, L_i_exp_m`` and the 2013 study's values
    (``q_sph_2013``, ``d_i_sph_2013``, ``L_i_sph_2013``, ``err_q_dx_*`` in %)."""
    return read_data("meireles_matos_2009.csv")


def _numerics(dx, opts, coef_c, physics, t_end, output_interval, threads, path) -> dict:
    """The ``particles``, ``physics``, ``run`` and ``output`` sections of a spillway case:
    the scheme's options (``opts``, :func:`~sphillway.validation.common.scheme_options`)
    with ``coef_c`` and the ``physics`` keys laid over them."""
    return {"particles": {"dx": dx, **opts["particles"]},
            "physics": {"coef_c": coef_c, **opts["physics"], **(physics or {})},
            "run": {"t_end": t_end, "output_interval": output_interval, "threads": threads},
            "output": {"path": str(path)}}


def spillway_case(q, dx, scheme=VALIDATION_SCHEME, *, control=None, t_end=None,
                  output_interval=None, reach_length=None, apron_length=None, level=None,
                  coef_c=10.0, threads=0, path="spillway.h5", physics=None,
                  kind="meireles_matos_2009", crest_height=SPILLWAY_HEIGHT,
                  name=None, reach_floor=0.0, initial_flow=False, geometry=None) -> Case:
    """Steady-run case for the unit discharge ``q`` (m²/s): the buffer holds the level
    ``level`` m above the crest (``control = "level"``, the discharge follows; default level
    1.05 times the critical-flow head of ``q``,
    :func:`~sphillway.open_boundaries.head_from_discharge`, for a round-nosed broad crest
    passing about 7 % less than ideal critical flow), or injects ``q`` with its surface
    there (``"discharge"``); the reach starts at that level, at rest (or, with
    ``initial_flow``, moving at the inflow velocity, ``geometry.initial_flow``).  A
    short apron (0.1 m): the flow past the last step edge does not act on the chute.
    ``coef_c = 10`` gives ``c0 ≈ 25 m/s``, 8 times the fastest chute velocity (~3 m/s).
    ``kind`` and ``crest_height`` (m) build the same steady run on another spillway preset
    (e.g. ``"thesis:G1-H06-2.0"`` with its spillway height, :mod:`sphillway.sweep`);
    ``name`` the ``case.name`` label; ``reach_floor`` (m) raises the inflow reach's floor
    (``geometry.reach_floor``); ``geometry``, more ``[geometry]`` keys of the preset (e.g.
    ``{"corner_radius": 0.1}``), applied last."""
    d = STEADY_DEFAULTS
    level = level or d["level_factor"] * head_from_discharge(q, crest_height - reach_floor, G)
    control = control or d["control"]
    inflow = ({"inflow_control": "level", "inflow_head": level} if control == "level"
              else {"inflow_q": q, "inflow_level": level})
    opts = scheme_options(scheme)
    return Case.from_dict({
        "case": {"kind": kind,
                 "name": name or f"Meireles & Matos spillway, q = {q:.5g} m2/s"},
        "geometry": {"upstream": "inflow", "reach_length": reach_length or d["reach_length"],
                     **inflow, "initial_head": level,
                     **({"reach_floor": reach_floor} if reach_floor > 0 else {}),
                     **({"initial_flow": True} if initial_flow else {}),
                     "apron_length": apron_length or d["apron_length"],
                     **(geometry or {})},
        **_numerics(dx, opts, coef_c, physics, t_end or d["t_end"],
                    output_interval or d["output_interval"], threads, path),
    })


#: the study's set-up (SPEC §2): a 7.5 m tank filled at rest to 0.175 m above the crest, 15 s
TANK_DEFAULTS = {"t_end": 15.0, "output_interval": 0.05, "apron_length": 0.1}


def spillway_tank_case(dx, scheme=VALIDATION_SCHEME, *, t_end=None, output_interval=None,
                       coef_c=10.0, threads=0, path="spillway_tank.h5",
                       physics=None, geometry=None) -> Case:
    """The 2013 study's set-up: the preset's 7.5 m tank filled at rest to 0.175 m above the
    crest, draining over the spillway for ``t_end`` s (default 15 s, the study's).  The
    discharge falls in steps, with the tank's seiche (about 6 s to the far wall and back):
    at dx = 0.01 m near 0.085 m²/s over 2-5 s, a fall to 0.04 m²/s by 7.5 s, near that to
    11.5 s, 0.02 m²/s by 15 s (docs/validation.md); read it in windows with
    :func:`analyse_spillway_tank`.  The apron is the steady runs' (0.1 m); ``coef_c`` and
    the scheme as :func:`spillway_case`; ``geometry``, more ``[geometry]`` keys of the preset
    (e.g. a shorter ``tank_length`` for a quick run)."""
    opts = scheme_options(scheme)
    d = TANK_DEFAULTS
    return Case.from_dict({
        "case": {"kind": "meireles_matos_2009",
                 "name": "Meireles & Matos spillway, draining tank"},
        "geometry": {"apron_length": d["apron_length"], **(geometry or {})},
        **_numerics(dx, opts, coef_c, physics, t_end or d["t_end"],
                    output_interval or d["output_interval"], threads, path),
    })


#: sub-windows of the averaging window over which ``analyse_spillway`` repeats the inception
#: point, to show how well one window determines it
INCEPTION_SUB_WINDOWS = 3


def clear_water_depth_errors(L, depth, L_i_ref, d_i_ref):
    """``depth/d_ref - 1`` at the step edges upstream of the measured inception point
    (``L ≤ L_i_ref``, the reach Meireles & Matos fitted ``d/d_i = 0.971 + 0.891 exp(-3.41
    L/L_i)`` on), ``d_ref`` from that relation with the reference ``L_i_ref``, ``d_i_ref``
    (m); ``L`` (m) and ``depth`` (m) one entry per edge.  Edges whose depth is not finite
    are left out."""
    L, depth = np.asarray(L, dtype=float), np.asarray(depth, dtype=float)
    d_ref = d_i_ref * hy.depth_ratio_meireles_matos_2009(L, L_i_ref)
    err = (depth / d_ref - 1.0)[L <= L_i_ref + 1e-12]
    return err[np.isfinite(err)]


def analyse_spillway(path, t_from, t_to=math.inf, q_ref=None, *, tolerance=None,
                     sub_windows=INCEPTION_SUB_WINDOWS):
    """Time-averaged spillway hydraulics of the frames with ``t_from <= t <= t_to`` (s).

    ``q_ref`` the measured discharge (m²/s) for the reference values (default: the
    simulated crest discharge).  Returns a dict (SI units, errors relative, not %):
    ``q`` (critical section), ``depth_critical`` (at the section of Froude number closest
    to 1) and ``h_c_ref = (q_ref²/g)^(1/3)`` with ``depth_error``, ``depth_band`` (mean
    depth of the five sections between ½ and ⅔ of the crest) with ``depth_band_error``;
    ``H_o``; ``steps`` (the step-edge table); ``L_i``, ``d_i`` against
    ``L_i_ref``, ``d_i_ref`` (Meireles & Matos's relations at ``q_ref``) with ``L_i_error``,
    ``d_i_error``; ``d_ratio``, ``d_ratio_ref`` (``d/d_i`` at the edges upstream of the
    inception point, simulated and from the relation with the simulated ``L_i``) and
    ``d_error_max`` (the largest ``|d/d_ref - 1|`` there, ``d_ref`` from the relation with
    the reference ``L_i``, ``d_i``); ``d_eq_error_max``, the same on the equivalent
    clear-water depth ``d_eq = ∫ c dy`` (the air-water literature's ``∫ (1 - C) dy``) over the
    edges upstream of the measured inception point (``L ≤ L_i_ref``, the reach the relation
    was fitted on), so that it does not shrink with a short simulated ``L_i``;
    ``N`` (per edge up to inception) and ``N_mean``;
    ``A``, ``A_r``; ``L_i_error_windows``, ``d_i_error_windows``: the same errors from each of
    ``sub_windows`` consecutive, equal parts of the frames (none if 0).  ``L_i_eq``, ``d_i_eq``
    with ``L_i_eq_error``, ``d_i_eq_error`` and ``L_i_eq_error_windows``: the inception point
    read on the equivalent depth ``d_eq`` (:func:`~sphillway.analysis.step_edge_analysis`).
    δ(L) and d(L) run nearly parallel near the inception point, so a few per cent in either
    moves ``L_i`` by a step length: at dx = 0.005 m the thirds of one 2 s window gave L_i
    -37 ... -25 % (docs/validation.md)."""
    idx = frame_window(path, t_from, t_to)
    if not idx:
        raise ValueError(f"{path}: no frame between t = {t_from} and {t_to} s")
    out = read_output(path, frames=idx)
    geo, frames, dx = out.geometry, out.frames, out.dx
    sampler = Sampler(out.h, out.mass, out.rho0, out.kernel)
    cs = critical_section(frames, geo, sampler, dx)
    uh = upstream_head(frames, geo, sampler, dx)
    steps, _ = step_edge_analysis(frames, geo, sampler, dx, uh["H_o"], tolerance=tolerance)
    q = cs["q"]
    q_ref = q if q_ref is None else q_ref
    h_c_ref = hy.critical_depth(q_ref)
    L_i_ref = float(hy.inception_length_meireles_matos_2009(q_ref, THETA, H_S))
    d_i_ref = float(hy.inception_depth_meireles_matos_2009(q_ref, THETA, H_S))
    L, d = np.array(steps["L"]), np.array(steps["d"])
    L_i, d_i = steps["L_i"], steps["d_i"]
    up = L <= (L_i if math.isfinite(L_i) else L[-1]) + 1e-12
    d_ref = d_i_ref * hy.depth_ratio_meireles_matos_2009(L, L_i_ref)
    d_err = np.abs(d / d_ref - 1.0)
    d_eq_err = np.abs(clear_water_depth_errors(L, steps["d_eq"], L_i_ref, d_i_ref))
    N = np.array(steps["N"])

    def rel(v, ref):
        return v / ref - 1.0 if math.isfinite(v) else math.nan

    li_win, di_win, li_eq_win = [], [], []
    for part in (np.array_split(np.arange(len(frames)), sub_windows) if sub_windows else []):
        if part.size == 0:
            continue
        st, _ = step_edge_analysis([frames[k] for k in part], geo, sampler, dx, uh["H_o"],
                                   tolerance=tolerance)
        li_win.append(rel(st["L_i"], L_i_ref))
        di_win.append(rel(st["d_i"], d_i_ref))
        li_eq_win.append(rel(st["L_i_eq"], L_i_ref))
    res = {
        "path": str(path), "dx": dx, "t_from": frames[0].time, "t_to": frames[-1].time,
        "n_frames": len(frames), "q": q, "q_ref": q_ref, "q_error": q / q_ref - 1.0,
        "depth_critical": cs["depth_critical"], "h_c_ref": h_c_ref,
        "depth_error": cs["depth_critical"] / h_c_ref - 1.0,
        "depth_band": float(np.mean(cs["depth_sections"])),
        "depth_band_error": float(np.mean(cs["depth_sections"])) / h_c_ref - 1.0,
        "depth_sections": cs["depth_sections"], "froude_sections": cs["froude_sections"],
        "x_critical": cs["x_critical"], "H_o": uh["H_o"], "h_o": uh["h_o"],
        "L_i": L_i, "d_i": d_i, "L_i_ref": L_i_ref, "d_i_ref": d_i_ref,
        "L_i_error": rel(L_i, L_i_ref), "d_i_error": rel(d_i, d_i_ref),
        "L_i_eq": steps["L_i_eq"], "d_i_eq": steps["d_i_eq"],
        "L_i_eq_error": rel(steps["L_i_eq"], L_i_ref),
        "d_i_eq_error": rel(steps["d_i_eq"], d_i_ref),
        "L_i_eq_error_windows": li_eq_win,
        "d_ref": d_ref.tolist(), "d_error_max": float(np.max(d_err[up])) if up.any() else math.nan,
        "d_eq_error_max": float(np.max(d_eq_err)) if d_eq_err.size else math.nan,
        "d_ratio": (d / d_i).tolist() if math.isfinite(d_i) else [math.nan] * d.size,
        "N": N.tolist(),
        "N_mean": float(np.nanmean(N[up])) if np.isfinite(N[up]).any() else math.nan,
        "L_i_error_windows": li_win, "d_i_error_windows": di_win,
        "A": steps["A"], "A_r": steps["A_r"], "steps": steps,
        "critical_section": cs, "upstream_head": uh,
    }
    return res


def analyse_spillway_tank(path, t_from=2.0, window=1.0, q_tolerance=0.10):
    """Quasi-steady readings of a draining-tank run (:func:`spillway_tank_case`, the study's
    set-up): consecutive windows of ``window`` s from ``t_from`` (s), each analysed as a
    steady run (:func:`analyse_spillway` with the window's own crest discharge as ``q_ref``,
    no sub-windows), so each window reads its critical depth against ``(q²/g)^(1/3)`` and
    its inception point against Meireles & Matos's relations at its discharge.

    Returns ``{"path", "dx", "t_from", "window", "series", "windows", "by_discharge"}``:
    ``series`` per frame from ``t_from`` (:func:`~sphillway.validation.common.crest_series`:
    ``t, q, H_o, stored``); ``windows`` one dict a window (``t`` mid time, ``t_from``,
    ``t_to``, ``q``, ``q_change`` (the crest discharge's relative change over the window, a
    least-squares slope), ``q_storage`` (the fall of the stored water, m²/s), ``q_chute``
    (mean discharge through the step-edge profiles: the chute still carries the water of a
    moment earlier), ``H_o``, ``depth_error``, ``L_i``, ``L_i_ref``, ``L_i_error``,
    ``L_i_eq_error``, ``d_i``, ``d_i_ref``, ``d_i_error``, ``d_i_eq_error``, ``N_mean``,
    ``A``); ``by_discharge`` for each measured discharge the window whose ``q`` lies nearest
    to it (``hc_over_hs``, ``q_exp``, ``q_offset`` = q/q_exp - 1, and that window's
    readings), ``None`` where no window's discharge comes within ``q_tolerance`` (relative)
    of it.  Windows of fewer than three frames are left out.  The tank's discharge falls in
    steps (:func:`spillway_tank_case`), by 15-40 % within a 1 s window on a fall and by a
    few per cent on a step's level, so read ``q_change`` beside each window."""
    idx = frame_window(path, t_from)
    if not idx:
        raise ValueError(f"{path}: no frame after t = {t_from} s")
    out = read_output(path, frames=idx)
    geo, dx = out.geometry, out.dx
    sampler = Sampler(out.h, out.mass, out.rho0, out.kernel)
    series = crest_series(out.frames, geo, sampler, dx)
    t, q, stored = (np.array(series[k]) for k in ("t", "q", "stored"))
    windows = []
    bins = np.floor((t - t_from) / window + 1e-9)
    for b in np.unique(bins):
        sel = bins == b
        if sel.sum() < 3:
            continue
        t0, t1 = float(t[sel][0]), float(t[sel][-1])
        res = analyse_spillway(path, t0, t1, sub_windows=0)
        slope_q = float(np.polyfit(t[sel], q[sel], 1)[0])
        keys = ("q", "H_o", "depth_error", "L_i", "L_i_ref", "L_i_error", "L_i_eq_error",
                "d_i", "d_i_ref", "d_i_error", "d_i_eq_error", "N_mean", "A")
        windows.append({"t": float(np.mean(t[sel])), "t_from": t0, "t_to": t1,
                        **{k: res[k] for k in keys},
                        "q_change": slope_q * (t1 - t0) / res["q"],
                        "q_storage": -float(np.polyfit(t[sel], stored[sel], 1)[0]),
                        "q_chute": float(np.nanmean(res["steps"]["q"]))})
    by_q = []
    for row in measured():
        q_exp = row["q_exp_m2s"]
        near = min(windows, key=lambda w: abs(w["q"] / q_exp - 1.0), default=None)
        if near is None or abs(near["q"] / q_exp - 1.0) > q_tolerance:
            by_q.append(None)
            continue
        by_q.append({"hc_over_hs": row["hc_over_hs"], "q_exp": q_exp,
                     "q_offset": near["q"] / q_exp - 1.0, **near})
    return {"path": str(path), "dx": dx, "t_from": t_from, "window": window,
            "series": series, "windows": windows, "by_discharge": by_q}


def run_spillway(q, dx, out_dir, scheme=VALIDATION_SCHEME, *, window=None, log=None, name=None,
                 q_ref=None, **case_kw) -> dict:
    """Build (:func:`spillway_case`), run and analyse one steady spillway case for ``q``;
    writes ``out_dir/<name>.h5`` and ``.json``.  ``q_ref``, the discharge of the reference
    values: by default ``q`` with the discharge-controlled inflow and the simulated crest
    discharge with the level-controlled one (the relations are functions of ``q``)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    name = name or f"spillway_q{q:.4f}_dx{dx:g}"
    h5 = out_dir / f"{name}.h5"
    case = spillway_case(q, dx, scheme, path=h5, **case_kw)
    control = case.geometry["inflow_control"]
    meta = {"name": name, "q_target": q, "control": control, "dx": dx,
            "scheme": scheme if isinstance(scheme, str) else "custom"}
    if q_ref is None and control == "discharge":
        q_ref = q
    return run_steady(case, h5, lambda path, t_from: analyse_spillway(path, t_from,
                                                                     q_ref=q_ref),
                      meta, STEADY_DEFAULTS["window"] if window is None else window, log)
