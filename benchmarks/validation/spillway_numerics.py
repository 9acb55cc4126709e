"""The Meireles & Matos spillway under changes of the numerical parameters (the δ-SPH
coefficient, the sound speed, the time step, the integrator) and of the geometry the sources
leave open (the radius of the round crest corner) (issue 7 diagnosis; docs/validation.md,
"Numerical parameters of the validation scheme" and "The radius of the crest corner").

Each variant is the validation scheme (``VALIDATION_SCHEME``; with the log-law wall function since
the thirty-eighth session, so ``wall_function=none`` is the free-slip scheme of the earlier
tables) with some ``physics`` or ``geometry`` keys changed, run as
``sphillway.validation.meireles_matos.run_spillway`` (6 s, averaged over the last 2 s) and
read three ways: the analysis (critical depth, inception point on the colour depth and on
``d_eq``, A on the colour depth), the particles' energy flux along the chute
(``chute_energy.py``: A fitted on ``L`` over the relation's ``L_i``), and the crest at ½ of
its length (``crest_flow.py``: depth over the section's own ``h_c``, the height where the
water starts above the crest, the water depth without that gap, the Froude number and the
pressure force over hydrostatic), and where along the crest the Froude number rises through
1 (``crest_x_froude_1``, a fraction of the crest length, read on 21 sections).

    PYTHONPATH=src python3 benchmarks/validation/spillway_numerics.py --dx 0.01 \\
        --hc-hs 1.27 1.74 --variants base delta=0.05 coef_c=14 cfl=0.214 --threads 1

A variant is ``base`` or comma-separated ``key=value`` pairs of the case's ``[physics]``
section (``coef_c=14,delta=0.05``) or, written ``geometry.key``, of its ``[geometry]`` section
(``geometry.corner_radius=0.1``); numbers are read as numbers.  Runs go to
``--out/runs/dx<dx>_<h_c/h_s>/<variant>.h5`` (``=`` written ``-``, ``,`` ``_``); one whose
``.h5`` and ``.json`` are there already is read, not rerun (``--rerun`` to repeat).  Writes ``--out/spillway_numerics[_TAG]``
``.csv`` and ``.json`` (default ``--out`` ``benchmarks/results/validation``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from sphillway import hydraulics as hy
from sphillway.analysis.profiles import energy_loss_slope
from sphillway.validation import meireles_matos as mm
from sphillway.validation.common import jsonable, write_csv, write_json

sys.path.insert(0, str(Path(__file__).resolve().parent))
from chute_energy import chute_energy  # noqa: E402
from crest_flow import crest_profile  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def parse_variant(text):
    """``{"physics": {...}, "geometry": {...}}`` of a variant label (``base``: none changed);
    a key ``geometry.<name>`` is a ``[geometry]`` key, any other a ``[physics]`` one."""
    if text == "base":
        return {}
    sections = {"physics": {}, "geometry": {}}
    for item in text.split(","):
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SystemExit(f"variant {text!r}: expected key=value[,key=value], got {item!r}")
        section, _, name = key.rpartition(".")
        section = section or "physics"
        if section not in sections or not name:
            raise SystemExit(f"variant {text!r}: key {key!r} is not <physics key> or "
                             f"geometry.<key>")
        if value in ("true", "false"):
            sections[section][name] = value == "true"
            continue
        try:
            sections[section][name] = int(value) if value.isdigit() else float(value)
        except ValueError:
            sections[section][name] = value  # a choice, e.g. integrator=symplectic
    return {k: v for k, v in sections.items() if v}


def run_name(text):
    return text.replace("=", "-").replace(",", "_")


def read_variant(q, dx, hc_hs, variant, out, threads, rerun):
    """Run (or read) one variant and return its row."""
    run_dir = out / "runs" / f"dx{dx:g}_{hc_hs:g}"
    name = run_name(variant)
    h5, js = run_dir / f"{name}.h5", run_dir / f"{name}.json"
    if h5.exists() and js.exists() and not rerun:
        r = json.loads(js.read_text())
        print(f"dx = {dx:g}, h_c/h_s = {hc_hs:g}, {variant}: read {js}")
    else:
        r = mm.run_spillway(q, dx, run_dir, threads=threads, name=name, **parse_variant(variant))
    row = {"dx_m": dx, "hc_over_hs": hc_hs, "variant": variant, "failed": r["failed"],
           "error": r["run"]["error"], "steps": r["run"]["steps"], "wall_s": r["run"]["wall_s"]}
    if "q" not in r:
        return row, r
    energy = chute_energy(h5, r["t_from"])
    L = np.array([e["L"] for e in energy])
    flux = np.array([e["dH_Ho_flux"] for e in energy])
    A_flux, _ = energy_loss_slope(L[:-1] / r["L_i_ref"], flux[:-1])  # the last edge: the toe
    crest, H_o = crest_profile(h5, r["t_from"], r["t_to"], n=21)
    mid = crest[10]  # x = ½ of the crest
    h_c_mid = hy.critical_depth(mid["q"])
    row.update({
        "q_sim_m2s": r["q"], "H_o_sim_m": H_o, "d_crit_error_pct": 100 * r["depth_error"],
        "crest_half_d_over_hc": mid["d_over_hc"], "crest_half_gap_mm": 1000 * mid["bed_edge"],
        "crest_half_water_over_hc": mid["d_over_hc"] - mid["bed_edge"] / h_c_mid,
        "crest_half_froude": mid["froude"], "crest_half_pressure_ratio": mid["pressure_ratio"],
        "crest_x_froude_1": froude_one(crest),
        "L_i_error_pct": 100 * r["L_i_error"], "d_i_error_pct": 100 * r["d_i_error"],
        "L_i_eq_error_pct": 100 * r.get("L_i_eq_error", math.nan),
        "d_i_eq_error_pct": 100 * r.get("d_i_eq_error", math.nan),
        "A_colour_depth": r["A"], "A_energy_flux": A_flux, "N_mean": r["N_mean"],
    })
    return row, {**r, "chute_energy": energy, "crest": crest}


def froude_one(crest):
    """Where the crest flow turns critical: the first section, going downstream, at which
    the Froude number rises through 1, as a fraction of the crest length (linear between
    the sections; NaN if it does not)."""
    for a, b in zip(crest, crest[1:]):
        if a["froude"] < 1.0 <= b["froude"]:
            s = (1.0 - a["froude"]) / (b["froude"] - a["froude"])
            return a["x_over_crest"] + s * (b["x_over_crest"] - a["x_over_crest"])
    return math.nan


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dx", type=float, default=0.01)
    ap.add_argument("--hc-hs", type=float, nargs="+", default=[1.27, 1.74])
    ap.add_argument("--variants", nargs="+", default=["base"])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--tag", default="")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "validation"))
    ap.add_argument("--rerun", action="store_true")
    args = ap.parse_args(argv)
    for v in args.variants:
        parse_variant(v)  # bad labels fail before any run
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    qs = {r["hc_over_hs"]: r["q_exp_m2s"] for r in mm.measured()}
    rows, details = [], []
    for k in args.hc_hs:
        if k not in qs:
            raise SystemExit(f"--hc-hs {k}: not one of {sorted(qs)}")
        for v in args.variants:
            row, detail = read_variant(qs[k], args.dx, k, v, out, args.threads, args.rerun)
            rows.append(row)
            details.append(jsonable(detail))
            print(", ".join(f"{key} {val:.4g}" if isinstance(val, float) else f"{key} {val}"
                            for key, val in row.items()), flush=True)
    stem = "spillway_numerics" + (f"_{args.tag}" if args.tag else "")
    write_csv(out / f"{stem}.csv", rows)
    write_json(out / f"{stem}.json", {"command": " ".join(sys.argv), "rows": rows,
                                      "runs": details})
    print(f"wrote {out / stem}.csv/.json")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
