"""Write ``src/sphillway/data/resolution_evidence.csv``: the validation runs made with the
adopted validation scheme (``VALIDATION_SCHEME``, repulsive walls with the log-law wall
function, sharp corners), reduced to how many particles they put across the flow and what
they read against the laboratory (docs/validation.md).  ``sphillway check`` quotes these
rows (:mod:`sphillway.validation.resolution`).

    python3 tools/make_resolution_evidence.py

Reads the benchmark CSVs named in :data:`SOURCES` under ``benchmarks/results/validation``;
add a file there and rerun when a new realisation is made with the same scheme.
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from sphillway import hydraulics as hy  # noqa: E402
from sphillway.validation.meireles_matos import H_S, THETA  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results" / "validation"
OUT = ROOT / "src" / "sphillway" / "data" / "resolution_evidence.csv"

#: (file, session) of the spillway runs: ``meireles_matos.py`` tables and the
#: ``spillway_numerics.py`` rows of the variant ``wall_function=log_law`` (the adopted scheme
#: before it became the default of the validation runs)
SPILLWAY = [
    ("meireles_matos_dx01_s38.csv", 38),
    ("meireles_matos_dx0075_s41.csv", 41),
    ("spillway_numerics_dx005_wf_127_s37.csv", 37),
    ("spillway_numerics_dx005_wf_144_s37.csv", 37),
    ("spillway_numerics_dx005_wf_159_s37.csv", 37),
    ("spillway_numerics_dx005_wf_s37.csv", 37),
    ("meireles_matos_dx005_s40.csv", 40),
    ("meireles_matos_dx003_s41_127_2threads.csv", 41),
    ("meireles_matos_dx003_s42.csv", 42),
    ("meireles_matos_dx003_s44_174_2threads.csv", 44),
]
#: the weir at four spacings with sharp corners and the wall function
WEIR = [
    ("hager_schwalt_sharp_corners.csv", 16),
    ("hager_schwalt_dx0075_sharp_corners.csv", 16),
    ("hager_schwalt_dx005_sharp_corners.csv", 16),
    ("hager_schwalt_dx003_sharp_corners.csv", "33-35"),
]
SOURCES = [f for f, _ in SPILLWAY + WEIR]

HEADER = """\
# The validation runs of sphillway with its validation scheme (delta-SPH Fourtakas, no XSPH,
# repulsive walls with the log-law wall function, sharp corners), reduced to the particles
# they put across the flow: n_crest = h_c/dx on the crest (h_c = (q^2/g)^(1/3) of the
# simulated discharge, the weir's measured one), n_inception = d_i/dx at the inception point
# (d_i from Meireles & Matos 2009, d_i/K_s = 0.28 F*^0.68, at the simulated discharge).
# Errors (%) against the laboratory: weir = discharge at the simulated head (Hager & Schwalt
# 1994); spillway = critical depth on the crest, L_i and d_i on the colour depth and on the
# equivalent depth d_eq (Meireles & Matos 2009).  Empty = not read (no inception point on
# the chute).  One row a run (6 s, averaged over the last 2 s); the runs are realisations of
# a chaotic flow, so repeated rows of one case show the spread.  Source: docs/validation.md,
# files benchmarks/results/validation/<source>; written by tools/make_resolution_evidence.py.
"""
COLUMNS = ["experiment", "dx_m", "hc_over_hs_or_H_o_m", "q_m2s", "n_crest", "n_inception",
           "crest_error_pct", "L_i_error_pct", "L_i_eq_error_pct", "d_i_error_pct",
           "d_i_eq_error_pct", "session", "source"]

def number(text):
    return float(text) if text not in ("", None) else math.nan


def spillway_rows(name, session):
    with open(RESULTS / name, newline="") as fh:
        for r in csv.DictReader(fh):
            if r.get("variant", "wall_function=log_law") != "wall_function=log_law":
                continue
            dx, q = float(r["dx_m"]), float(r["q_sim_m2s"])
            yield {"experiment": "meireles_matos_2009", "dx_m": dx,
                   "hc_over_hs_or_H_o_m": float(r["hc_over_hs"]), "q_m2s": q,
                   "n_crest": hy.critical_depth(q) / dx,
                   "n_inception": hy.inception_depth_meireles_matos_2009(q, THETA, H_S) / dx,
                   "crest_error_pct": number(r["d_crit_error_pct"]),
                   "L_i_error_pct": number(r["L_i_error_pct"]),
                   "L_i_eq_error_pct": number(r["L_i_eq_error_pct"]),
                   "d_i_error_pct": number(r["d_i_error_pct"]),
                   "d_i_eq_error_pct": number(r["d_i_eq_error_pct"]),
                   "session": session, "source": name}


def weir_rows(name, session):
    with open(RESULTS / name, newline="") as fh:
        for r in csv.DictReader(fh):
            dx, q = float(r["dx_m"]), float(r["q_exp_m2s"])
            yield {"experiment": "hager_schwalt_1994", "dx_m": dx,
                   "hc_over_hs_or_H_o_m": float(r["H_o_exp_m"]), "q_m2s": q,
                   "n_crest": hy.critical_depth(q) / dx, "n_inception": math.nan,
                   "crest_error_pct": number(r["error_pct"]),
                   "L_i_error_pct": math.nan, "L_i_eq_error_pct": math.nan,
                   "d_i_error_pct": math.nan, "d_i_eq_error_pct": math.nan,
                   "session": session, "source": name}


def cell(v):
    if isinstance(v, float):
        return "" if not math.isfinite(v) else f"{v:.4g}"
    return str(v)


def main():
    rows = []
    for name, session in SPILLWAY:
        if not (RESULTS / name).exists():
            print(f"skipped {name}: not there")
            continue
        rows += list(spillway_rows(name, session))
    for name, session in WEIR:
        rows += list(weir_rows(name, session))
    with open(OUT, "w", newline="") as fh:
        fh.write(HEADER)
        wr = csv.writer(fh, lineterminator="\n")
        wr.writerow(COLUMNS)
        for r in rows:
            wr.writerow([cell(r[c]) for c in COLUMNS])
    print(f"wrote {OUT} ({len(rows)} runs)")


if __name__ == "__main__":
    main()
