"""The boundary layer along a stepped chute from a kept run file, two ways (issue 7 diagnosis).

At every step edge, on the section normal to the pseudo-bottom, time-averaged over the frames
with ``t >= --t-from``:

* ``delta_shepard``: the analysis's ``δ`` (0.99 V_max of the Shepard-interpolated profile,
  SPEC §3), with the colour depth ``d`` and the gap ``d - δ`` the inception point closes;
* ``delta_binned``: ``δ`` of the same profile without a kernel: the fluid particles within
  one spacing of the section, binned by their distance from the edge in bins of dx/2, the
  bin's mean velocity along the pseudo-bottom (bins with 5 or more samples, up to ``d``);
* ``delta_chanson``: Chanson's (2002) ``δ/L = 0.06106 (sin θ)^0.133 (L/K_s)^-0.17``;
* ``V_bed``: the Shepard velocity at ``y = dx`` over ``V_max``;
* the power-law exponent ``N`` of ``V/V_max = (y/δ)^(1/N)`` four ways: ``N_shepard``, the
  analysis's fit (Shepard profile, ``dx/2 < y ≤ δ``); ``N_outer``, the same profile fitted
  only beyond the kernel's support radius from the wall (``2h < y ≤ δ``, where no
  sample's kernel reaches the wall); ``N_binned``, the binned particle profile up to its own
  ``δ`` (no kernel at all);
  ``N_one_parameter``, the Shepard profile fitted with the law's own intercept
  (``ln(V/V_max) = ln(y/δ)/N`` through ``(δ, V_max)``, ``dx/2 < y ≤ δ``), the usual
  one-parameter fit of measured profiles; and the profile's shape without a fit,
  ``V_02``, ``V_05`` = ``V/V_max`` at ``y = 0.2 δ`` and ``0.5 δ`` (a power law gives
  ``0.2^(1/N)``, ``0.5^(1/N)``: 0.72 and 0.87 at ``N = 5``, 0.58 and 0.79 at ``N = 3``).

On the crest, vertical sections at six points: the depth, ``δ`` and ``V(0.05 d)/V_max``
(whether the flow reaches the chute with a boundary layer already grown).

    PYTHONPATH=src python3 benchmarks/validation/chute_boundary_layer.py RUN.h5 --t-from 4

``RUN.h5`` from ``meireles_matos.py --keep`` (or ``run_spillway``).  Prints both tables and
writes ``RUN_boundary_layer.csv`` (the step edges).
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np

from sphillway import hydraulics as hy
from sphillway.analysis import Sampler, read_output
from sphillway.analysis.profiles import boundary_layer_thickness, power_law_exponent
from sphillway.analysis.sections import Section, sample_section
from sphillway.kernels import SUPPORT_RADIUS
from sphillway.validation.common import frame_window

MIN_SAMPLES = 5  # per bin, over all frames, for the binned profile


def binned_profile(frames, origin, geometry, dx, y_max):
    """Mean velocity along the pseudo-bottom of the fluid particles within ``dx`` of the
    section normal to it at ``origin``, in bins of ``dx/2`` of the distance ``y`` from it:
    ``(y, V)`` of the bins with at least ``MIN_SAMPLES`` samples and ``y ≤ y_max``."""
    t, n = geometry.tangent, geometry.normal  # down the chute, away from the pseudo-bottom
    edges = np.arange(0.0, y_max + 0.5 * dx, 0.5 * dx)
    sums = np.zeros(edges.size - 1)
    count = np.zeros(edges.size - 1)
    for fr in frames:
        fl = fr.fluid()
        rx, rz = fl.x - origin[0], fl.z - origin[1]
        xi, y = rx * t[0] + rz * t[1], rx * n[0] + rz * n[1]
        sel = (np.abs(xi) < dx) & (y >= 0.0) & (y < edges[-1])
        k = np.digitize(y[sel], edges) - 1
        np.add.at(sums, k, fl.u[sel] * t[0] + fl.w[sel] * t[1])
        np.add.at(count, k, 1.0)
    yc = 0.5 * (edges[1:] + edges[:-1])
    ok = (count >= MIN_SAMPLES) & (yc <= y_max)
    return yc[ok], sums[ok] / count[ok]


def one_parameter_exponent(y, V, delta, y_min):
    """``N`` of ``V/V_max = (y/δ)^(1/N)`` by least squares of ``ln(V/V_max)`` on
    ``ln(y/δ)`` through the origin, over ``y_min < y ≤ δ`` (NaN with fewer than 3 samples)."""
    sel = (y > y_min) & (y <= delta * (1 + 1e-12)) & (V > 0)
    if sel.sum() < 3:
        return math.nan
    a, b = np.log(y[sel] / delta), np.log(V[sel] / np.nanmax(V))
    slope = float(a @ b / (a @ a))
    return 1.0 / slope if slope > 0 else math.nan


def chute_boundary_layer(path, t_from):
    """``(edges, crest)``: rows (dicts) per step edge and per crest section; see the module
    docstring."""
    path = Path(path)
    out = read_output(path, frames=frame_window(path, t_from, math.inf))
    geo, th, dx = out.geometry, out.geometry.chute_angle, out.dx
    sampler = Sampler(out.h, out.mass, out.rho0, out.kernel)
    edges = []
    for (x0, z0), L in zip(geo.step_edges, geo.step_edge_distances):
        prof = sample_section(out.frames, Section.normal_to_pseudo_bottom((x0, z0), th),
                              sampler, dx)
        y, V = prof.wet()
        d = prof.depth_colour
        delta = boundary_layer_thickness(y, V)
        V_max = np.nanmax(V)
        yb, vb = binned_profile(out.frames, (x0, z0), geo, dx, d)
        delta_b = boundary_layer_thickness(yb, vb) if yb.size >= 2 else math.nan
        edges.append({
            "L": L, "d": d, "delta_shepard": delta, "delta_binned": delta_b,
            "delta_chanson": float(hy.boundary_layer_chanson_2002(L, th, geo.h_s)),
            "gap": d - delta, "V_bed": float(np.interp(dx, y, V) / V_max),
            "N_shepard": power_law_exponent(y, V, delta, 0.5 * dx),
            "N_outer": power_law_exponent(y, V, delta, SUPPORT_RADIUS * out.h),
            "N_binned": power_law_exponent(yb, vb, delta_b) if yb.size >= 2 else math.nan,
            "N_one_parameter": one_parameter_exponent(y, V, delta, 0.5 * dx),
            "V_02": float(np.interp(0.2 * delta, y, V) / V_max),
            "V_05": float(np.interp(0.5 * delta, y, V) / V_max)})
    crest = []
    x_edge = geo.crest_edge[0]
    for back in (0.9, 0.7, 0.5, 0.3, 0.1, 0.02):
        x = x_edge - back * geo.crest_length
        prof = sample_section(out.frames, Section.vertical(x, geo.crest_z), sampler, dx)
        y, V = prof.wet()
        d = prof.depth_colour
        crest.append({"x": x, "d": d, "delta": boundary_layer_thickness(y, V),
                      "V_005d": float(np.interp(0.05 * d, y, V) / np.nanmax(V))})
    return edges, crest


def _table(rows):
    names = list(rows[0])
    print(" ".join(f"{n:>13s}" for n in names))
    for r in rows:
        print(" ".join(f"{r[n]:13.4f}" for n in names))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="run file (HDF5)")
    ap.add_argument("--t-from", type=float, required=True, help="start of the window (s)")
    args = ap.parse_args(argv)
    edges, crest = chute_boundary_layer(args.run, args.t_from)
    print("step edges (m)")
    _table(edges)
    print("crest (m)")
    _table(crest)
    dest = Path(args.run).with_name(Path(args.run).stem + "_boundary_layer.csv")
    with open(dest, "w", newline="") as fh:
        w = csv.DictWriter(fh, list(edges[0]))
        w.writeheader()
        w.writerows(edges)
    print(f"wrote {dest}")


if __name__ == "__main__":
    main()
