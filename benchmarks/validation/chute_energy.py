"""Energy and depth along a stepped chute from a kept run file, three ways (issue 7 diagnosis).

At every step edge, on the section normal to the pseudo-bottom, time-averaged over the frames
with ``t >= --t-from``:

* ``d_colour``: the analysis's clear-water depth (time-averaged colour function 0.5);
* ``d_eq = ∫ c dy``: the equivalent clear-water depth (water volume across the section);
* ``dH_Ho_depth``: the analysis's head loss, ``H = d cos θ + α (q/d)²/2g`` (hydrostatic
  pressure, the Shepard velocity profile);
* ``dH_Ho_eq``: the same with ``d_eq``;
* ``dH_Ho_flux``: from the energy flux itself, ``H = ∫ Σ_b V_b W u_n,b H_b dy / ∫ Σ_b V_b W
  u_n,b dy`` with each particle's ``H_b = z_b + p_b/(ρ0 g) + |v_b|²/(2g)``: no depth, no
  hydrostatic assumption; it counts the particles' velocity noise as kinetic energy and
  carries the SPH pressure noise.

    PYTHONPATH=src python3 benchmarks/validation/chute_energy.py RUN.h5 --t-from 4

``RUN.h5`` from ``meireles_matos.py --keep`` (or ``run_spillway``), with its ``RUN.json``
beside it (for ``H_o``).  Prints a table and writes ``RUN_chute_energy.csv``.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np

from sphillway import hydraulics as hy
from sphillway.analysis.frames import read_output
from sphillway.analysis.interpolation import interpolate
from sphillway.analysis.sections import Section
from sphillway.validation.common import frame_window


def chute_energy(path, t_from, g=hy.G):
    """Rows (dicts) per step edge; see the module docstring."""
    path = Path(path)
    out = read_output(path, frames=frame_window(path, t_from, math.inf))
    res = json.loads(path.with_suffix(".json").read_text())
    geo, th = out.geometry, out.geometry.chute_angle
    h_up = geo.crest_z + res["H_o"]  # total head upstream, as an elevation (m)
    st = res["steps"]
    reach = 2.0 * out.h
    rows = []
    for k, ((x0, z0), L) in enumerate(zip(geo.step_edges, geo.step_edge_distances)):
        sec = Section.normal_to_pseudo_bottom((x0, z0), th)
        y = np.arange(-reach, 4.0 * st["d"][k] + reach, out.dx / 8)
        pts = sec.points(y)
        c = np.zeros_like(y)
        f_q = np.zeros_like(y)
        f_e = np.zeros_like(y)
        for fr in out.frames:
            fl = fr.fluid()
            vol = out.mass / np.where(fl.rho > 0, fl.rho, out.rho0)
            un = fl.u * sec.flow[0] + fl.w * sec.flow[1]
            head = fl.z + fl.p / (out.rho0 * g) + (fl.u ** 2 + fl.w ** 2) / (2 * g)
            r = interpolate(pts, fl.x, fl.z, vol, {"q": un, "e": un * head}, out.h,
                            out.kernel, "shepard")
            c += r.colour
            f_q += r.sums["q"]
            f_e += r.sums["e"]
        n = len(out.frames)
        c, f_q, f_e = c / n, f_q / n, f_e / n
        q = float(np.trapezoid(f_q, y))
        d_eq = float(np.trapezoid(c, y))
        h_o = h_up - z0
        alpha = st["alpha"][k] if st["alpha"][k] is not None else 1.0
        h_eq = float(hy.total_head(d_eq, q / d_eq, th, alpha, g))
        h_flux = float(np.trapezoid(f_e, y)) / q - z0
        rows.append({"L": L, "q": q, "d_colour": st["d"][k], "d_eq": d_eq,
                     "V_max": st["V_max"][k], "dH_Ho_depth": st["dH_Ho"][k],
                     "dH_Ho_eq": (h_o - h_eq) / h_o, "dH_Ho_flux": (h_o - h_flux) / h_o})
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="run file (HDF5) with its analysis JSON beside it")
    ap.add_argument("--t-from", type=float, required=True, help="start of the window (s)")
    args = ap.parse_args(argv)
    rows = chute_energy(args.run, args.t_from)
    names = list(rows[0])
    print(" ".join(f"{n:>11s}" for n in names))
    for r in rows:
        print(" ".join(f"{r[n]:11.4f}" for n in names))
    dest = Path(args.run).with_name(Path(args.run).stem + "_chute_energy.csv")
    with open(dest, "w", newline="") as fh:
        w = csv.DictWriter(fh, names)
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {dest}")


if __name__ == "__main__":
    main()
