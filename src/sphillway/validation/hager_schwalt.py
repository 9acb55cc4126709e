"""Broad-crested weir of Hager & Schwalt (1994): steady runs and the discharge error.

The weir (preset ``hager_schwalt_1994``: 0.401 m high, 0.5 m crest, sharp upstream edge) is
fed through a short upstream reach by an inflow buffer (``geometry.upstream = "inflow"``,
:mod:`sphillway.open_boundaries`).  Two ways (``control``):

* ``"level"`` (default, "inflow at the head"): the buffer holds the measured upstream level
  ``h_o = H_o - V_o²/(2g)`` of one of Hager & Schwalt's points above the crest, like a
  reservoir, and the discharge follows from the flow;
* ``"discharge"``: the buffer injects the measured discharge ``q_exp`` with its surface at
  ``h_o``; the reach must then fill to the level the weir sets, and the reach storage and
  the weir form a lightly damped oscillator (``H_o`` ±5 % with a period of about 2.5 s at
  ``H_o`` = 0.2 m, dx = 0.01 m), which biases short time averages.

Either way the upstream head and the crest discharge are *measured*, and time-averaged over
the last frames of a run long enough to be steady (:mod:`sphillway.analysis`):

* ``q``: the discharge through the critical section on the crest (kernel flux at five
  sections between ½ and ⅔ of the crest, :func:`~sphillway.analysis.critical_section`);
* ``H_o``: the upstream total head ``h_o + V_o²/(2g)`` above the crest
  (:func:`~sphillway.analysis.upstream_head`) at ``3.5 H_o`` upstream of the weir face
  (:data:`UPSTREAM_SECTION`), beyond the drawdown;
* the discharge error at the simulated head, ``(q - q_exp(H_o,sim)) / q_exp(H_o,sim)``,
  with ``q_exp(H)`` interpolated log-log between Hager & Schwalt's points
  (:func:`experimental_discharge`) — the study's definition (SPEC §5; negative = the
  simulation passes less water than the weir at that head);
* the same error with the crest's boundary layer, which free-slip walls do not have, taken
  from the weir standard (:func:`boundary_layer_error`,
  :func:`sphillway.hydraulics.crest_boundary_layer_factor`): reported beside the
  simulation's own error, never instead of it, and only for free-slip runs (with
  ``physics.wall_function = "log_law"``, the default :data:`WEIR_SCHEME`, the run has its
  own boundary layer);
* the free surface over the crest and the crest bottom pressure (Oger box).

The study's draining-tank set-up (tank 4.82 m filled to 0.375 m above the crest, SPEC §2) is
:func:`weir_tank_case`, for a like-for-like comparison; it is never steady, and
:func:`analyse_draining_tank` reads its discharge errors window by window as the head falls.

Coordinates as in :mod:`sphillway.geometry.weir`: origin at the foot of the upstream face,
crest from ``x = 0`` to ``x = 0.5`` m at ``z = 0.401`` m.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from .. import hydraulics as hy
from ..analysis import (Sampler, critical_section, crest_free_surface, read_output,
                        upstream_head, wall_pressure)
from ..case import Case
from .common import (VALIDATION_SCHEME, crest_series, frame_window, read_data, run_steady,
                     scheme_options)

__all__ = ["WEIR_HEIGHT", "CREST_LENGTH", "measured", "experimental_discharge",
           "boundary_layer_error", "approach_level", "default_reach", "upstream_section",
           "UPSTREAM_SECTION",
           "weir_case", "weir_tank_case", "analyse_weir", "analyse_draining_tank",
           "volume_discharge_error", "run_weir",
           "STEADY_DEFAULTS", "WEIR_SCHEME"]

#: the scheme of the weir runs unless told otherwise: the validation scheme
#: (:data:`~sphillway.validation.common.VALIDATION_SCHEME`, the log-law wall function on the
#: repulsive walls so that the crest has a boundary layer; fifteenth session,
#: docs/validation.md "The crest's boundary layer"); the name the weir's code and docs use
WEIR_SCHEME = VALIDATION_SCHEME

WEIR_HEIGHT = 0.401  # m
CREST_LENGTH = 0.5  # m
G = hy.G

#: default run length and averaging window (s) of a steady run, and the reach length (m,
#: a function of the head); chosen from the runs in docs/validation.md
STEADY_DEFAULTS = {"t_end": 6.0, "window": 2.0, "output_interval": 0.05,
                   "downstream_length": 0.05, "outlet_reach": 0.45, "control": "level"}


def measured():
    """Hager & Schwalt (1994), by rising head: ``H_o`` (m), ``q_exp`` (m²/s) and the 2013
    study's discharge errors (%) ``{dx: array}`` (``data/hager_schwalt_1994.csv``)."""
    rows = sorted(read_data("hager_schwalt_1994.csv"), key=lambda r: r["H_o_m"])
    H = np.array([r["H_o_m"] for r in rows])
    q = np.array([r["q_exp_m2s"] for r in rows])
    study = {float(k[len("err_dx_"):]): np.array([r[k] for r in rows])
             for k in rows[0] if k.startswith("err_dx_")}
    return H, q, study


def experimental_discharge(H_o):
    """Measured unit discharge (m²/s) at the total head ``H_o`` (m above the crest):
    Hager & Schwalt's points interpolated linearly in ``log q - log H``; beyond their range
    (0.0607-0.2047 m) the end segments are extended."""
    H, q, _ = measured()
    lh, lq = np.log(H), np.log(q)
    x = np.log(np.asarray(H_o, dtype=float))
    slope_lo = (lq[1] - lq[0]) / (lh[1] - lh[0])
    slope_hi = (lq[-1] - lq[-2]) / (lh[-1] - lh[-2])
    y = np.interp(x, lh, lq)
    y = np.where(x < lh[0], lq[0] + slope_lo * (x - lh[0]), y)
    y = np.where(x > lh[-1], lq[-1] + slope_hi * (x - lh[-1]), y)
    out = np.exp(y)
    return float(out) if out.ndim == 0 else out


def boundary_layer_error(q, H_o, crest_length=CREST_LENGTH):
    """Discharge error (relative) of a free-slip simulation once the crest's boundary layer
    is accounted for: ``(q f(H_o) - q_exp(H_o)) / q_exp(H_o)`` with
    ``f = (1 - 0.003 L/H_o)^(3/2)`` (:func:`sphillway.hydraulics.crest_boundary_layer_factor`,
    ISO 4374; ``L`` the crest length).  ``q`` in m²/s, ``H_o`` the simulated total head (m);
    NaN where ``H_o`` is no usable head (not finite, or below the layer), like the plain
    error of such a run."""
    try:
        f = hy.crest_boundary_layer_factor(H_o, crest_length)
    except ValueError:
        return math.nan
    q_exp = experimental_discharge(H_o)
    return (q * f - q_exp) / q_exp


def approach_level(q, H_o, crest_height=WEIR_HEIGHT, g=G):
    """Upstream level ``h_o`` (m above the crest) with ``h_o + V_o²/(2g) = H_o``,
    ``V_o = q/(crest_height + h_o)`` (fixed point; converges for these slow approaches)."""
    h = H_o
    for _ in range(100):
        v = q / (crest_height + h)
        h_new = H_o - v * v / (2.0 * g)
        if abs(h_new - h) < 1e-13:
            break
        h = h_new
    return h


#: the upstream head is measured ``UPSTREAM_SECTION`` times ``H_o`` upstream of the weir
#: face, beyond the drawdown (measured at H_o = 0.2047 m, dx = 0.01 m: the level still
#: rises by 1.3 % of H_o from 2 H_o to 3.7 H_o upstream)
UPSTREAM_SECTION = 3.5


def default_reach(H_o):
    """Reach length (m, inlet line to the weir face) for a head ``H_o`` (m):
    ``3.5 H_o + 0.4`` m, at least 0.8 m, so that the upstream section lies 0.4 m or more
    downstream of the inflow buffer."""
    return max(0.8, UPSTREAM_SECTION * H_o + 0.4)


def upstream_section(H_o):
    """``x`` (m) of the upstream-head section for the head ``H_o`` (m)."""
    return -UPSTREAM_SECTION * H_o


def weir_case(H_o, dx, scheme=WEIR_SCHEME, *, control=None, t_end=None,
              output_interval=None, reach_length=None, downstream_length=None,
              outlet_reach=None, coef_c=10.0, threads=0, path="weir.h5",
              physics=None, geometry=None) -> Case:
    """Steady-run case for Hager & Schwalt's head ``H_o`` (m): the buffer held at the level
    ``h_o`` (:func:`approach_level`) above the crest (``control = "level"``), or injecting
    ``q_exp(H_o)`` with its surface there (``"discharge"``); the reach starts at rest at
    ``h_o``.

    ``scheme`` a name of :data:`~sphillway.validation.common.SCHEMES` or an options dict;
    ``physics`` and ``geometry`` extra ``[physics]`` / ``[geometry]`` keys on top (e.g. a
    rounded upstream corner).  ``downstream_length`` (m) of the floor past
    the weir, by default short (0.05 m), and ``outlet_reach`` 0.45 m: the nappe leaves past
    the floor's end, falls freely and is deleted 2h below the floor or 0.45 m past its end,
    instead of hitting the floor (the downstream flow does not act on a free overfall).
    ``coef_c = 10`` gives ``c0 ≈ 24 m/s``, over 7 times the fastest speed before deletion
    (the nappe, ~3 m/s after its fall) and 20 times the crest velocity.  ``reach_length``
    defaults to :func:`default_reach`.
    """
    d = STEADY_DEFAULTS
    q = experimental_discharge(H_o)
    h_o = approach_level(q, H_o)
    control = control or d["control"]
    if control == "level":
        inflow = {"inflow_control": "level", "inflow_head": h_o}
    else:
        inflow = {"inflow_q": q, "inflow_level": h_o}
    opts = scheme_options(scheme)
    phys = {"coef_c": coef_c, **opts["physics"], **(physics or {})}
    return Case.from_dict({
        "case": {"kind": "hager_schwalt_1994",
                 "name": f"Hager & Schwalt weir, H_o = {H_o:g} m, q = {q:.5g} m2/s"},
        "geometry": {"upstream": "inflow",
                     "reach_length": reach_length or default_reach(H_o),
                     **inflow, "initial_head": h_o,
                     "downstream_length": downstream_length or d["downstream_length"],
                     "outlet_reach": d["outlet_reach"] if outlet_reach is None else outlet_reach,
                     **(geometry or {})},
        "particles": {"dx": dx, **opts["particles"]},
        "physics": phys,
        "run": {"t_end": t_end or d["t_end"],
                "output_interval": output_interval or d["output_interval"],
                "threads": threads},
        "output": {"path": str(path)},
    })


def weir_tank_case(dx, scheme=WEIR_SCHEME, *, t_end=10.0, output_interval=0.05,
                   coef_c=15.0, threads=0, path="weir_tank.h5", physics=None) -> Case:
    """The study's set-up: the 4.82 m tank filled at rest to 0.375 m above the crest,
    draining over the weir (SPEC §2).  Heads sweep downwards as it drains; analyse windows
    with :func:`analyse_weir` (quasi-steady at best), or by volume with
    :func:`analyse_draining_tank`.  The repulsive force keeps the initial fill's level
    (the default); ``physics={"still_water_level": "reservoir"}`` makes it follow the
    falling water (at dx = 0.01 m: -11.9 % by volume against -19.2 %, docs/validation.md)."""
    opts = scheme_options(scheme)
    return Case.from_dict({
        "case": {"kind": "hager_schwalt_1994", "name": "Hager & Schwalt weir, draining tank"},
        "geometry": {},
        "particles": {"dx": dx, **opts["particles"]},
        "physics": {"coef_c": coef_c, **opts["physics"], **(physics or {})},
        "run": {"t_end": t_end, "output_interval": output_interval, "threads": threads},
        "output": {"path": str(path)},
    })


def analyse_weir(path, t_from, t_to=math.inf, *, upstream_x=None, series_from=0.0,
                 gauge_diameter=None, n_crest=21):
    """Time-averaged weir hydraulics of the frames of ``path`` with
    ``t_from <= t <= t_to`` (s); the upstream head at ``upstream_x`` (m; default the
    geometry's ``upstream_x``).  Returns a dict (SI units): ``q`` (critical section),
    ``H_o``, ``h_o``, ``V_o`` (upstream), ``q_exp_at_H`` (:func:`experimental_discharge`
    at the simulated ``H_o``), ``error`` (relative, not %), ``critical_section``,
    ``upstream_head``, ``crest_free_surface``, ``crest_pressure`` and ``series`` (per frame
    from ``series_from``: ``t``, ``q``, ``H_o``) with ``q_std``, ``H_std`` (relative std over
    the window) and ``H_drift`` (change of ``H_o`` over the window from a linear fit, m)."""
    idx = frame_window(path, t_from, t_to)
    if not idx:
        raise ValueError(f"{path}: no frame between t = {t_from} and {t_to} s")
    out = read_output(path, frames=idx)
    geo, frames, dx = out.geometry, out.frames, out.dx
    if upstream_x is not None:
        geo = dataclasses.replace(geo, upstream_x=float(upstream_x))
    sampler = Sampler(out.h, out.mass, out.rho0, out.kernel)
    cs = critical_section(frames, geo, sampler, dx)
    uh = upstream_head(frames, geo, sampler, dx)
    fs = crest_free_surface(frames, geo, sampler, dx, n_crest)
    gauge = 2.0 * dx if gauge_diameter is None else gauge_diameter
    xs = np.linspace(geo.crest_x_upstream, geo.crest_x_downstream, n_crest)
    cp = {"x": xs.tolist(),
          "p": [wall_pressure(frames, (x, geo.crest_z), (0.0, 1.0), gauge, out.h) for x in xs]}
    q, H = cs["q"], uh["H_o"]
    q_exp = experimental_discharge(H) if H > 0 else math.nan
    all_idx = frame_window(path, series_from)
    series = crest_series(read_output(path, frames=all_idx).frames, geo, sampler, dx)
    t = np.array(series["t"])
    w = t >= t_from - 1e-9
    qs, Hs = np.array(series["q"])[w], np.array(series["H_o"])[w]
    drift = float(np.polyfit(t[w], Hs, 1)[0] * (t[w][-1] - t[w][0])) if w.sum() > 2 else math.nan
    return {"path": str(path), "dx": dx, "t_from": frames[0].time, "t_to": frames[-1].time,
            "n_frames": len(frames), "q": q, "H_o": H, "h_o": uh["h_o"], "V_o": uh["V_o"],
            "h_c": cs["h_c"], "q_exp_at_H": q_exp, "error": (q - q_exp) / q_exp,
            # with the wall function the crest's boundary layer is in the run already
            "error_boundary_layer": (boundary_layer_error(q, H) if out.wall_function == "none"
                                     else math.nan),
            "wall_function": out.wall_function,
            "q_std": float(np.std(qs) / np.mean(qs)) if qs.size else math.nan,
            "H_std": float(np.std(Hs) / np.mean(Hs)) if Hs.size else math.nan,
            "H_drift": drift, "critical_section": cs, "upstream_head": uh,
            "crest_free_surface": fs, "crest_pressure": cp, "series": series}


def volume_discharge_error(t, q, H_o, H_lo=None, H_hi=None):
    """Discharge error of a draining run over a band of heads, by volume: over the frames
    whose head ``H_o`` (m) lies in ``[H_lo, H_hi]`` (default Hager & Schwalt's measured range,
    0.0607-0.2047 m),

        ε_V = Σ q_i Δt_i / Σ q_exp(H_o,i) Δt_i - 1,

    the water the simulated crest passed (``q``, m²/s, at times ``t``, s) against what the
    experimental law passes at the simulated heads over the same frames; ``Δt_i`` is the
    frame's share of the time axis (half the interval to each neighbour).  A window error
    compares a window's mean discharge with its mean head, and in the tank the two belong to
    different moments of a seiche (docs/validation.md, "The study's draining tank"); summed
    over several seiche periods the phase cancels, so ε_V is the one number of the run to set
    beside the study's errors.  Returns ``{"error", "frames", "t_first", "t_last", "H_lo",
    "H_hi"}`` (``error`` NaN, ``frames`` 0 when no frame's head is in the band)."""
    t, q, H = (np.asarray(v, dtype=float) for v in (t, q, H_o))
    H_meas = measured()[0]
    H_lo = float(H_meas[0]) if H_lo is None else float(H_lo)
    H_hi = float(H_meas[-1]) if H_hi is None else float(H_hi)
    dt = np.gradient(t) if t.size > 1 else np.ones_like(t)
    sel = (H >= H_lo) & (H <= H_hi) & np.isfinite(q)
    if not sel.any():
        return {"error": math.nan, "frames": 0, "t_first": math.nan, "t_last": math.nan,
                "H_lo": H_lo, "H_hi": H_hi}
    passed = float(np.sum(q[sel] * dt[sel]))
    law = float(np.sum(experimental_discharge(H[sel]) * dt[sel]))
    return {"error": passed / law - 1.0, "frames": int(sel.sum()),
            "t_first": float(t[sel][0]), "t_last": float(t[sel][-1]), "H_lo": H_lo,
            "H_hi": H_hi}


def analyse_draining_tank(path, t_from=1.0, window=0.5):
    """Quasi-steady discharge errors of a draining-tank run (:func:`weir_tank_case`, the
    study's set-up): the per-frame crest discharge ``q`` and upstream head ``H_o`` from
    ``t_from`` (s) on, averaged over consecutive windows of ``window`` seconds, each window's
    ``error = (q - q_exp(H_o))/q_exp(H_o)`` as for the steady runs.  Windows whose mean head
    lies outside Hager & Schwalt's measured range (0.0607-0.2047 m) are marked
    ``in_range = False`` (``q_exp`` extrapolated there); windows of fewer than three frames
    are left out.  ``q_storage`` (m²/s) is the rate of fall of the water volume upstream of
    the discharge section (a least-squares slope over the window), an independent check of
    the kernel-flux ``q``.  Returns ``{"path", "dx",
    "t_from", "window", "windows": [{"t", "H_o", "q", "q_exp_at_H", "error", "q_storage",
    "in_range"}, ...], "volume_error"}``, the last :func:`volume_discharge_error` over the
    measured range (``"all"``) and over a band of heads around each measured head, bounded by
    the geometric midpoints to its neighbours (``"by_head"``: a list, each entry with
    ``"H_measured"``); a band the head crosses in less than a seiche period (about 2-3 s)
    keeps part of the phase error."""
    idx = frame_window(path, t_from)
    if not idx:
        raise ValueError(f"{path}: no frame after t = {t_from} s")
    out = read_output(path, frames=idx)
    sampler = Sampler(out.h, out.mass, out.rho0, out.kernel)
    geo = out.geometry
    series = crest_series(out.frames, geo, sampler, out.dx)
    t, q, H = (np.array(series[k]) for k in ("t", "q", "H_o"))
    stored = np.array(series["stored"])
    H_meas = measured()[0]
    windows = []
    for b in np.unique(np.floor((t - t_from) / window + 1e-9)):
        sel = np.floor((t - t_from) / window + 1e-9) == b
        if sel.sum() < 3:  # a last, partial window (the final frame alone) says nothing
            continue
        qm, Hm = float(np.mean(q[sel])), float(np.mean(H[sel]))
        q_exp = experimental_discharge(Hm) if Hm > 0 else math.nan
        q_store = -float(np.polyfit(t[sel], stored[sel], 1)[0])
        windows.append({"t": float(np.mean(t[sel])), "H_o": Hm, "q": qm, "q_exp_at_H": q_exp,
                        "error": (qm - q_exp) / q_exp, "q_storage": q_store,
                        "in_range": bool(H_meas[0] <= Hm <= H_meas[-1])})
    # one band of heads around each measured head, bounded by the geometric midpoints to
    # its neighbours; the lowest and the highest band stop at the measured range's ends
    edges = np.concatenate(([H_meas[0]], np.sqrt(H_meas[1:] * H_meas[:-1]), [H_meas[-1]]))
    volume = {"all": volume_discharge_error(t, q, H),
              "by_head": [{"H_measured": float(Hk),
                           **volume_discharge_error(t, q, H, H_lo=lo, H_hi=hi)}
                          for Hk, lo, hi in zip(H_meas, edges[:-1], edges[1:])]}
    return {"path": str(path), "dx": out.dx, "t_from": t_from, "window": window,
            "windows": windows, "volume_error": volume}


def run_weir(H_o, dx, out_dir, scheme=WEIR_SCHEME, *, window=None, log=None,
             name=None, **case_kw) -> dict:
    """Build (:func:`weir_case`), run and analyse one steady weir case; writes
    ``out_dir/<name>.h5`` and ``out_dir/<name>.json``.  Returns the analysis with the
    inflow ``q_in``, the measured pair ``H_o_exp``, ``q_exp``, the ``scheme`` and ``run``
    (wall time, steps, counts, error message of a run the guard stopped)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    name = name or f"weir_H{H_o:.4f}_dx{dx:g}"
    h5 = out_dir / f"{name}.h5"
    case = weir_case(H_o, dx, scheme, path=h5, **case_kw)
    meta = {"name": name, "H_o_exp": H_o, "q_exp": experimental_discharge(H_o),
            "q_in": case.geometry["inflow_q"], "control": case.geometry["inflow_control"],
            "dx": dx, "scheme": scheme if isinstance(scheme, str) else "custom"}
    upstream_x = upstream_section(H_o)
    return run_steady(case, h5, lambda path, t_from: analyse_weir(path, t_from,
                                                                 upstream_x=upstream_x),
                      meta, STEADY_DEFAULTS["window"] if window is None else window, log)
