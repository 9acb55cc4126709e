"""``analyze_file``: the complete hydraulic analysis of one output file (``sphillway analyze``).

What is computed depends on ``geometry.kind`` in the file (SPEC §3):

* ``weir``: crest free surface, critical-section discharge ``q`` and ``h_c``, upstream head
  ``H_o``, crest bottom pressure, and ``q`` times the crest boundary layer's factor
  (``crest_boundary_layer``: free-slip walls have none; ISO 4374's ``δ*/L = 0.003``);
* ``stepped_spillway``: all of the above plus, at every step edge, depth, velocity profile,
  ``δ``, ``N``, ``α``, ``H`` and ``ΔH/H_o``; the inception point with the empirical relations
  of SPEC §4 for comparison (and read on the equivalent depth ``d_eq``,
  ``L_i_equivalent_depth``); the energy-loss constant ``A``; step-face pressures and the
  cavitation index at model and prototype scale, with the mean velocity ``q/d`` of each step
  edge as reference velocity ``V_o`` (``sigma_*``) and with the profile's ``V_max``
  (``sigma_*_vmax``);
* no geometry (tanks, dam breaks): free surface and pressure against depth.

Outputs in ``out_dir``: ``analysis.json``, CSV tables and PNG figures.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from .. import hydraulics as hy
from .frames import read_output
from .interpolation import Sampler
from .pressure import (GAUGE_BOX_HEIGHT, minimum_cavitation_index, step_face_pressures, step_faces,
                       wall_pressure)
from .profiles import step_edge_analysis
from .sections import (Section, crest_free_surface, critical_section, sample_section,
                       upstream_head)

__all__ = ["analyze_file", "add_analyze_arguments", "run_analyze"]


# --- helpers --------------------------------------------------------------------------------

def jsonable(v):
    """``v`` with NumPy scalars/arrays as plain Python and non-finite floats as ``None``
    (what ``json.dumps`` accepts; also used by the validation, sweep and study outputs)."""
    if isinstance(v, dict):
        return {str(k): jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple, np.ndarray)):
        return [jsonable(x) for x in v]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return None if not math.isfinite(v) else float(v)
    return v


def _write_csv(path, columns):
    names = list(columns)
    with open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(names)
        for row in zip(*(columns[n] for n in names)):
            wr.writerow(["" if isinstance(x, float) and not math.isfinite(x) else x for x in row])
    return path


def _figure(nrows=1, ncols=1, **kw):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt.subplots(nrows, ncols, **kw)


def _save(fig, path):
    import matplotlib.pyplot as plt
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _particles_axes(ax, out, last):
    fl = last.fluid()
    speed = np.hypot(fl.u, fl.w)
    sc = ax.scatter(fl.x, fl.z, c=speed, s=2.0, cmap="turbo", linewidths=0)
    walls = out.walls if out.walls is not None else last.select(last.kind == 1)
    if walls is not None and walls.x.size:
        ax.scatter(walls.x, walls.z, s=1.0, c="0.4", linewidths=0)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.figure.colorbar(sc, ax=ax, label="|u| (m/s)", shrink=0.8)


# --- the three analyses ---------------------------------------------------------------------

def _weir(out, sampler, gauge, gauge_height, n_crest=21):
    geo, frames, dx = out.geometry, out.frames, out.dx
    res = {"critical_section": critical_section(frames, geo, sampler, dx),
           "upstream_head": upstream_head(frames, geo, sampler, dx),
           "crest_free_surface": crest_free_surface(frames, geo, sampler, dx, n_crest)}
    xs = np.linspace(geo.crest_x_upstream, geo.crest_x_downstream, n_crest)
    res["crest_pressure"] = {
        "x": xs.tolist(),
        "p": [wall_pressure(frames, (x, geo.crest_z), (0.0, 1.0), gauge, out.h,
                           box_height=gauge_height) for x in xs]}
    # what a laboratory crest would pass at this head: free-slip walls have no boundary
    # layer, the weir standard's is 0.003 L thick (hydraulics.crest_boundary_layer_factor).
    # A run with the wall function simulates its own, so the correction would count it twice.
    q, H = res["critical_section"]["q"], res["upstream_head"]["H_o"]
    simulated = out.wall_function != "none"
    try:
        f = math.nan if simulated else hy.crest_boundary_layer_factor(H, geo.crest_length)
    except ValueError:  # no usable head (dry or not finite): no factor either
        f = math.nan
    res["crest_boundary_layer"] = {"displacement_ratio": hy.CREST_DISPLACEMENT_RATIO,
                                   "factor": f, "q": q * f,
                                   "simulated": simulated}
    return res


def _spillway(out, sampler, gauge, gauge_height, scale):
    geo, g = out.geometry, hy.G
    res = _weir(out, sampler, gauge, gauge_height)
    q, h_c = res["critical_section"]["q"], res["critical_section"]["h_c"]
    steps, profiles = step_edge_analysis(out.frames, geo, sampler, out.dx,
                                         res["upstream_head"]["H_o"])
    # the per-edge columns; the scalars (inception points, A) go to their own sections below
    res["steps"] = {k: v for k, v in steps.items() if isinstance(v, list)}
    theta, h_s, l_s, inc = geo.chute_angle, geo.h_s, geo.l_s, geo.step_inclination
    emp_L, emp_d, onset = {}, {}, {}
    if q > 0 and h_s > 0:
        for name, fn in (("wood_1983", hy.inception_length_wood_1983),
                         ("chanson_1996", hy.inception_length_chanson_1996),
                         ("boes_hager_2003", hy.inception_length_boes_hager_2003),
                         ("andre_2004", hy.inception_length_andre_2004),
                         ("meireles_matos_2009", hy.inception_length_meireles_matos_2009),
                         ("study_horizontal", hy.inception_length_study_horizontal)):
            emp_L[name] = float(fn(q, theta, h_s))
        if inc > 0:
            emp_L["study_inclined"] = float(hy.inception_length_study_inclined(q, theta, h_s, inc))
        for name, fn in (("chanson_1996", hy.inception_depth_chanson_1996),
                         ("boes_hager_2003", hy.inception_depth_boes_hager_2003),
                         ("meireles_matos_2009", hy.inception_depth_meireles_matos_2009)):
            emp_d[name] = float(fn(q, theta, h_s))
        onset = {"chanson_1994": hy.skimming_onset_chanson_1994(h_s, l_s),
                 "chanson_2002": hy.skimming_onset_chanson_2002(h_s, l_s),
                 "boes_hager_2003": hy.skimming_onset_boes_hager_2003(h_s, l_s),
                 "chinnarasri_wongwises_2004":
                     hy.skimming_onset_chinnarasri_wongwises_2004(h_s, l_s, inc)}
    res["flow_regime"] = {"h_c_over_h_s": h_c / h_s, "skimming_onset_h_c_over_h_s": onset,
                          "roughness_froude": float(hy.roughness_froude(q, theta, h_s)) if q > 0 else math.nan}
    res["inception_point"] = {"L_i": steps["L_i"], "d_i": steps["d_i"],
                              "L_i_equivalent_depth": steps["L_i_eq"],
                              "d_i_equivalent_depth": steps["d_i_eq"],
                              "L_i_empirical": emp_L, "d_i_empirical": emp_d}
    res["energy_loss"] = {"A": steps["A"], "r": steps["A_r"], "A_published": hy.ENERGY_LOSS_A}
    gauge_p = [step_face_pressures(out.frames, geo, k, gauge, out.h, box_height=gauge_height)
               for k in range(len(geo.step_edges))]
    for sp in gauge_p:
        for face in ("tread", "riser"):
            sp[face]["P_rho_g_hc"] = [p / (out.rho0 * g * h_c) if h_c > 0 else math.nan
                                      for p in sp[face]["p"]]
    res["step_pressures"] = gauge_p
    res["cavitation"] = {
        "prototype_scale": scale, "q_prototype": float(hy.froude_scale(q, "discharge", scale)),
        "sigma_onset": hy.SIGMA_ONSET,
        "reference_velocity": "sigma_*: V_o = V_mean = q/d at each step edge (Falvey 1990); "
                              "sigma_*_vmax: V_o = V_max of the step-edge velocity profile"}
    # SPEC §3 leaves V_o open; the mean velocity is Falvey's reference, the profile maximum
    # (the free-stream velocity over the pseudo-bottom) is the other reading in use, and it
    # moves σ by (V_mean/V_max)², more than any other choice of the analysis (docs/study.md)
    for suffix, v_ref in (("", steps["V_mean"]), ("_vmax", steps["V_max"])):
        sig_model, sig_proto = [], []
        for sp, v in zip(gauge_p, v_ref):
            p = sp["tread"]["p"] + sp["riser"]["p"]
            sig_model.append(minimum_cavitation_index(p, v, 1.0, out.rho0))
            sig_proto.append(minimum_cavitation_index(p, v, scale, out.rho0))
        res["cavitation"].update({
            f"sigma_min_model_steps{suffix}": sig_model,
            f"sigma_min_prototype_steps{suffix}": sig_proto,
            f"sigma_min_model{suffix}": _nanmin(sig_model),
            f"sigma_min_prototype{suffix}": _nanmin(sig_proto)})
    return res, profiles


def _nanmin(values):
    v = np.asarray(values, dtype=float)
    return float(np.nanmin(v)) if np.isfinite(v).any() else math.nan


def _tank(out, sampler, n_bins=20):
    frames, dx = out.frames, out.dx
    fl = frames[-1].fluid()
    if fl.x.size == 0:
        raise ValueError(f"{out.path}: the last chosen frame holds no fluid particle")
    x_mid, bottom = 0.5 * (fl.x.min() + fl.x.max()), float(fl.z.min()) - 0.5 * dx
    prof = sample_section(frames, Section.vertical(x_mid, bottom), sampler, dx)
    surface = bottom + prof.depth_colour
    depth, p = [], []
    for f in frames:
        ff = f.fluid()
        depth.append(surface - ff.z)
        p.append(ff.p)
    depth, p = np.concatenate(depth), np.concatenate(p)
    edges = np.linspace(0.0, max(prof.depth_colour, dx), n_bins + 1)
    idx = np.digitize(depth, edges) - 1
    ok = (idx >= 0) & (idx < n_bins)
    cnt = np.bincount(idx[ok], minlength=n_bins)
    with np.errstate(all="ignore"):
        mean_p = np.bincount(idx[ok], p[ok], minlength=n_bins) / cnt
        mean_d = np.bincount(idx[ok], depth[ok], minlength=n_bins) / cnt
    good = cnt > 0
    slope = np.polyfit(mean_d[good], mean_p[good], 1)[0] if good.sum() >= 2 else math.nan
    return {"free_surface": {"x": x_mid, "bottom_z": bottom, "z_colour": surface,
                             "z_highest": bottom + prof.depth_highest, "depth": prof.depth_colour},
            "pressure_depth": {"depth": mean_d.tolist(), "p": mean_p.tolist(),
                               "p_hydrostatic": (out.rho0 * hy.G * mean_d).tolist(),
                               "hydrostatic_ratio": slope / (out.rho0 * hy.G)}}


# --- figures ------------------------------------------------------------------------------

def _plot_weir(out, res, d):
    files = []
    fig, ax = _figure(figsize=(9, 4))
    _particles_axes(ax, out, out.frames[-1])
    geo = out.geometry
    outline = [(geo.crest_x_upstream, geo.bottom_z), (geo.crest_x_upstream, geo.crest_z),
               tuple(geo.crest_edge)]
    for face in step_faces(geo):
        outline += [tuple(face["riser"][0]), tuple(face["tread"][1])]
    ax.plot(*np.array(outline).T, "k-", lw=1.0)
    cf = res["crest_free_surface"]
    ax.plot(cf["x"], cf["z_colour"], "r-", label="free surface (colour 0.5)")
    ax.plot(cf["x"], cf["z_highest"], "k--", lw=0.8, label="free surface (highest particle)")
    if "steps" in res:
        st = res["steps"]
        n = geo.normal
        e = geo.step_edges
        ax.plot(e[:, 0] + np.array(st["d"]) * n[0], e[:, 1] + np.array(st["d"]) * n[1], "r.-")
        dl = np.nan_to_num(np.array(st["delta"]))
        ax.plot(e[:, 0] + dl * n[0], e[:, 1] + dl * n[1], "m.-", label="boundary layer δ")
        ip = res["inception_point"]
        if ip["L_i"] is not None and math.isfinite(ip["L_i"]):
            r = geo.crest_edge + ip["L_i"] * geo.tangent + ip["d_i"] * n
            ax.plot(*r, "y*", ms=14, mec="k", label="inception point")
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title(f"{Path(out.path).name}: t = {out.frames[-1].time:.3f} s")
    files.append(_save(fig, d / "free_surface.png"))
    fig, ax = _figure(figsize=(6, 3.5))
    cp = res["crest_pressure"]
    ax.plot(np.array(cp["x"]) - out.geometry.crest_x_upstream, np.array(cp["p"]) / 1e3, "o-")
    ax.set_xlabel("distance from the crest's upstream corner (m)")
    ax.set_ylabel("crest bottom pressure (kPa)")
    files.append(_save(fig, d / "crest_pressure.png"))
    return files


def _plot_spillway(out, res, profiles, d):
    files = []
    st, ip = res["steps"], res["inception_point"]
    L = np.array(st["L"])
    fig, ax = _figure(figsize=(6, 4))
    ax.plot(L, st["d"], "bo-", label="clear-water depth d (colour)")
    ax.plot(L, st["d_highest"], "c^--", label="d (highest particle)")
    ax.plot(L, st["d_eq"], "gv:", label="equivalent depth d_eq = ∫ c dy")
    ax.plot(L, st["delta"], "ms-", label="boundary layer δ")
    if math.isfinite(ip["L_i"]):
        ax.plot(ip["L_i"], ip["d_i"], "y*", ms=15, mec="k", label=f"inception L_i = {ip['L_i']:.3f} m")
    if math.isfinite(ip["L_i_equivalent_depth"]):
        ax.plot(ip["L_i_equivalent_depth"], ip["d_i_equivalent_depth"], "g*", ms=11, mec="k",
                label=f"on d_eq: L_i = {ip['L_i_equivalent_depth']:.3f} m")
    ax.set_xlabel("L (m)")
    ax.set_ylabel("depth (m)")
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8)
    files.append(_save(fig, d / "depth_boundary_layer.png"))

    fig, ax = _figure(figsize=(5, 5))
    for k, (prof, dl) in enumerate(zip(profiles, st["delta"])):
        y, V = prof.wet()
        if y.size and math.isfinite(dl) and dl > 0 and np.nanmax(V) > 0:
            ax.plot(V / np.nanmax(V), y / dl, ".", ms=3, label=f"edge {k + 1}, L = {L[k]:.2f} m")
    n_mean = np.nanmean(st["N"]) if np.isfinite(st["N"]).any() else hy.POWER_LAW_N_STUDY["mean"]
    yy = np.linspace(0, 1, 400)
    ax.plot(yy ** (1 / n_mean), yy, "k-", label=f"(y/δ)^(1/N), N = {n_mean:.2f}")
    ax.set_xlabel("V / V_max (–)")
    ax.set_ylabel("y / δ (–)")
    ax.set_ylim(0, 1.5)
    ax.legend(fontsize=6, ncol=2)
    files.append(_save(fig, d / "velocity_profiles.png"))

    fig, ax = _figure(figsize=(5, 4))
    if math.isfinite(ip["L_i"]):
        x = L / ip["L_i"]
        ax.plot(x, st["dH_Ho"], "o", label="simulation")
        xx = np.linspace(0, max(np.nanmax(x), 1e-9), 20)
        if res["energy_loss"]["A"] is not None and math.isfinite(res["energy_loss"]["A"]):
            ax.plot(xx, res["energy_loss"]["A"] * xx, "k-", label=f"fit A = {res['energy_loss']['A']:.3f}")
        for name, a in hy.ENERGY_LOSS_A.items():
            ax.plot(xx, a * xx, ":", lw=0.8, label=f"{name} A = {a}")
        ax.set_xlabel("L / L_i (–)")
    else:
        ax.plot(L, st["dH_Ho"], "o", label="simulation (no inception point found)")
        ax.set_xlabel("L (m)")
    ax.set_ylabel("ΔH / H_o (–)")
    ax.legend(fontsize=7)
    files.append(_save(fig, d / "energy_loss.png"))

    fig, (a1, a2) = _figure(1, 2, figsize=(9, 4))
    for k, sp in enumerate(res["step_pressures"]):
        a1.plot(sp["tread"]["y_s_l_s"], sp["tread"]["P_rho_g_hc"], ".-", label=f"step {k + 1}")
        a2.plot(sp["riser"]["P_rho_g_hc"], sp["riser"]["z_s_h_s"], ".-", label=f"step {k + 1}")
    a1.set_xlabel("y_s / l_s (–)")
    a1.set_ylabel("P / (ρ g h_c) (–), tread")
    a2.set_xlabel("P / (ρ g h_c) (–), riser")
    a2.set_ylabel("z_s / h_s (–)")
    a1.legend(fontsize=6, ncol=2)
    files.append(_save(fig, d / "step_pressures.png"))
    return files


def _plot_tank(out, res, d):
    fig, (a1, a2) = _figure(1, 2, figsize=(10, 4))
    _particles_axes(a1, out, out.frames[-1])
    fs = res["free_surface"]
    a1.axhline(fs["z_colour"], color="r", lw=1, label="free surface (colour 0.5)")
    a1.legend(fontsize=7)
    pdp = res["pressure_depth"]
    a2.plot(np.array(pdp["p"]) / 1e3, pdp["depth"], "o", label="SPH (bin means)")
    a2.plot(np.array(pdp["p_hydrostatic"]) / 1e3, pdp["depth"], "k-", label="ρ g depth")
    a2.invert_yaxis()
    a2.set_xlabel("p (kPa)")
    a2.set_ylabel("depth below the free surface (m)")
    a2.legend(fontsize=7)
    return [_save(fig, d / "pressure_depth.png")]


# --- entry points -------------------------------------------------------------------------

def analyze_file(path, frames=None, out_dir=None, *, prototype_scale=12.0,
                 gauge_diameter=None, gauge_height=None, method="shepard", figures=True):
    """Analyse the output file ``path`` and write ``analysis.json``, CSVs and figures.

    ``frames``: frame indices to time-average (list, int, ``slice``; default: the last 5);
    ``out_dir``: output folder (default ``<path stem>_analysis`` next to the file);
    ``prototype_scale``: Froude length ratio ``λ`` for the cavitation index;
    ``gauge_diameter``: width (m) of the Oger pressure box (default ``2 dx``);
    ``gauge_height``: its height in smoothing lengths ``h`` (default 5, SPEC §3);
    ``method``: interpolation, ``"shepard"`` or ``"mls"``.  Returns the ``analysis.json``
    content as a dict (NaN as ``None``), with the folder under ``"out_dir"`` and the written
    files under ``"outputs"``.
    """
    path = Path(path)
    out = read_output(path, frames)
    d = Path(out_dir) if out_dir is not None else path.with_name(path.stem + "_analysis")
    d.mkdir(parents=True, exist_ok=True)
    sampler = Sampler(out.h, out.mass, out.rho0, out.kernel, method)
    gauge = 2.0 * out.dx if gauge_diameter is None else float(gauge_diameter)
    gauge_height = GAUGE_BOX_HEIGHT if gauge_height is None else float(gauge_height)
    if not (gauge > 0 and gauge_height > 0):
        raise ValueError(f"gauge_diameter (m) and gauge_height (in h) must be > 0, got "
                         f"{gauge!r}, {gauge_height!r}")
    kind = out.geometry.kind if out.geometry is not None else "tank"
    res = {"file": str(path), "sphillway_version": out.version, "case_kind": out.case_kind,
           "analysis_kind": kind, "frames": out.frame_indices,
           "times": [f.time for f in out.frames], "dx": out.dx, "h": out.h, "rho0": out.rho0,
           "kernel": out.kernel, "interpolation": method, "gauge_diameter": gauge,
           "gauge_height_h": gauge_height}
    files = []
    if kind == "tank":
        res.update(_tank(out, sampler))
        pdp = res["pressure_depth"]
        files.append(_write_csv(d / "pressure_depth.csv", {k: pdp[k] for k in ("depth", "p", "p_hydrostatic")}))
        if figures:
            files += _plot_tank(out, res, d)
    else:
        if kind == "weir":
            res.update(_weir(out, sampler, gauge, gauge_height))
            profiles = []
        else:
            part, profiles = _spillway(out, sampler, gauge, gauge_height, prototype_scale)
            res.update(part)
        cf, cp = res["crest_free_surface"], res["crest_pressure"]
        files.append(_write_csv(d / "crest.csv", {"x": cf["x"], "z_colour": cf["z_colour"],
                                                  "z_highest": cf["z_highest"], "p": cp["p"]}))
        if kind == "stepped_spillway":
            files.append(_write_csv(d / "steps.csv", res["steps"]))
            rows = {"edge": [], "L": [], "y": [], "V": []}
            for k, (prof, L) in enumerate(zip(profiles, res["steps"]["L"])):
                y, V = prof.wet()
                rows["edge"] += [k + 1] * y.size
                rows["L"] += [L] * y.size
                rows["y"] += y.tolist()
                rows["V"] += V.tolist()
            files.append(_write_csv(d / "profiles.csv", rows))
            rows = {"step": [], "face": [], "s": [], "s_norm": [], "p": [], "P_rho_g_hc": []}
            for k, sp in enumerate(res["step_pressures"]):
                for face, key, nk in (("tread", "y_s", "y_s_l_s"), ("riser", "z_s", "z_s_h_s")):
                    m = len(sp[face]["p"])
                    rows["step"] += [k + 1] * m
                    rows["face"] += [face] * m
                    rows["s"] += sp[face][key]
                    rows["s_norm"] += sp[face][nk]
                    rows["p"] += sp[face]["p"]
                    rows["P_rho_g_hc"] += sp[face]["P_rho_g_hc"]
            files.append(_write_csv(d / "step_pressures.csv", rows))
        if figures:
            files += _plot_weir(out, res, d)
            if kind == "stepped_spillway":
                files += _plot_spillway(out, res, profiles, d)
    res["out_dir"] = str(d)
    res["outputs"] = [str(f) for f in files] + [str(d / "analysis.json")]
    res = jsonable(res)
    with open(d / "analysis.json", "w") as fh:
        json.dump(res, fh, indent=2)
    return res


def _frames_arg(text):
    """Parse ``--frames``: ``"-5:"``, ``"0:10:2"`` (slices) or ``"1,3,5"`` (indices)."""
    if ":" in text:
        parts = [int(p) if p.strip() else None for p in text.split(":")]
        if len(parts) > 3:
            raise ValueError(f"--frames {text!r}: a slice has at most start:stop:step")
        return slice(*parts)
    return [int(p) for p in text.split(",") if p.strip()]


def add_analyze_arguments(parser):
    """Add the ``sphillway analyze`` arguments to an ``argparse`` parser."""
    parser.add_argument("output", help="solver output file (HDF5)")
    parser.add_argument("--frames", type=_frames_arg, default=None,
                        help="frames to time-average: 'start:stop[:step]' or 'i,j,k', negative "
                             "counts from the end (write --frames=-5: for a leading minus); "
                             "default: the last 5")
    parser.add_argument("--out", default=None, help="output folder (default: <OUT>_analysis)")
    parser.add_argument("--scale", type=float, default=12.0,
                        help="prototype length ratio λ for the cavitation index (default 12)")
    parser.add_argument("--gauge-diameter", type=float, default=None,
                        help="Oger pressure box width in m (default 2 dx)")
    parser.add_argument("--gauge-height", type=float, default=None,
                        help="Oger pressure box height in smoothing lengths h (default 5)")
    parser.add_argument("--interpolation", choices=("shepard", "mls"), default="shepard")
    return parser


def run_analyze(args):
    """Run :func:`analyze_file` from parsed arguments; print the output folder; return 0."""
    res = analyze_file(args.output, args.frames, args.out, prototype_scale=args.scale,
                       gauge_diameter=args.gauge_diameter, gauge_height=args.gauge_height,
                       method=args.interpolation)
    print(res["out_dir"])
    return 0
