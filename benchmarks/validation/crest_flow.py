"""Where the crest flow of the Meireles & Matos spillway turns critical, and how steady the
critical-section reading is (docs/validation.md, "Nineteenth session").

Runs (or, with ``--import``, reads) a long steady run at dx = 0.01 m and writes:
the depth over ``h_c`` of each section's own discharge and the Froude number ``q/(d√(g d))``
at 21 vertical sections along the crest (colour depth, one window), and the critical-section
reading of ``sphillway.analysis.critical_section`` (SPEC §3: the section of the ½ ... ⅔ band
closest to Froude 1) over successive windows of ``--windows``.

    PYTHONPATH=src python3 benchmarks/validation/crest_flow.py --hc-hs 1.27 --threads 1
    PYTHONPATH=src python3 benchmarks/validation/crest_flow.py --import RUN.h5 [RUN2.h5 ...]

Writes ``--out/crest_flow[_TAG].json`` (default ``benchmarks/results/validation``).
"""

from __future__ import annotations

import argparse
import platform
from pathlib import Path

import numpy as np

from sphillway import hydraulics as hy
from sphillway.analysis import Sampler, read_output
from sphillway.analysis.sections import Section, critical_section, sample_section
from sphillway.validation import meireles_matos as mm
from sphillway.validation.common import frame_window, write_json

ROOT = Path(__file__).resolve().parents[2]
WINDOWS = "4-6,5-7,6-8,7-9,8-10,4-8,4-10"


def _window(path, t0, t1):
    out = read_output(path, frames=frame_window(path, t0, t1))
    return out, Sampler(out.h, out.mass, out.rho0, out.kernel)


def crest_profile(path, t0, t1, n=21):
    """Depth / h_c (colour and highest particle) and Froude number at ``n`` sections along
    the crest, averaged over ``t0 <= t <= t1`` (s)."""
    out, sampler = _window(path, t0, t1)
    geo = out.geometry
    rows = []
    for f in np.linspace(0.0, 1.0, n):
        x = geo.crest_x_upstream + geo.crest_length * f
        p = sample_section(out.frames, Section.vertical(x, geo.crest_z), sampler, out.dx)
        q, d = p.discharge, p.depth_colour
        h_c = hy.critical_depth(q)
        rows.append({"x_over_crest": float(f), "q": q, "d_over_hc": d / h_c,
                     "d_highest_over_hc": p.depth_highest / h_c,
                     "froude": q / (d * np.sqrt(hy.G * d)) if d > 0 else float("nan")})
    return rows


def window_readings(path, windows):
    """The critical-section depth error over each window ``(t0, t1)``."""
    res = []
    for t0, t1 in windows:
        out, sampler = _window(path, t0, t1)
        cs = critical_section(out.frames, out.geometry, sampler, out.dx)
        res.append({"t_from": t0, "t_to": t1, "q": cs["q"], "x_critical": cs["x_critical"],
                    "depth_error": cs["depth_critical"] / hy.critical_depth(cs["q"]) - 1.0,
                    "froude_sections": cs["froude_sections"]})
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hc-hs", type=float, default=1.27, help="discharge (h_c/h_s of MM)")
    ap.add_argument("--dx", type=float, default=0.01, help="particle spacing (m)")
    ap.add_argument("--t-end", type=float, default=10.0, help="run length (s)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--windows", default=WINDOWS, help="averaging windows, 't0-t1,...' (s)")
    ap.add_argument("--profile-window", default="4-6", help="window of the crest profile (s)")
    ap.add_argument("--import", dest="imports", nargs="*", default=[], metavar="H5",
                    help="analyse these output files instead of running")
    ap.add_argument("--out", default=str(ROOT / "benchmarks/results/validation"))
    ap.add_argument("--tag", default="")
    a = ap.parse_args(argv)
    windows = [tuple(float(v) for v in w.split("-")) for w in a.windows.split(",")]
    pw = tuple(float(v) for v in a.profile_window.split("-"))
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    paths = list(a.imports)
    if not paths:
        row = next(r for r in mm.measured() if abs(r["hc_over_hs"] - a.hc_hs) < 1e-6)
        r = mm.run_spillway(row["q_exp_m2s"], a.dx, out / "crest_flow_runs", threads=a.threads,
                            t_end=a.t_end)
        paths = [r["path"]]
    result = {"machine": platform.processor() or platform.machine(), "runs": []}
    for path in paths:
        prof = crest_profile(path, *pw)
        wins = window_readings(path, windows)
        result["runs"].append({"path": str(path), "profile_window": pw, "profile": prof,
                               "windows": wins})
        print(path)
        for p in prof[::2]:
            print(f"  x/L {p['x_over_crest']:.2f}  d/h_c {p['d_over_hc']:.3f}  "
                  f"Fr {p['froude']:.3f}")
        for w in wins:
            print(f"  {w['t_from']:g}-{w['t_to']:g} s: critical depth "
                  f"{100 * w['depth_error']:+.2f} %")
    name = f"crest_flow{'_' + a.tag if a.tag else ''}.json"
    write_json(out / name, result)
    print("wrote", out / name)


if __name__ == "__main__":
    main()
