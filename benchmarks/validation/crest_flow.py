"""Where the crest flow of the Meireles & Matos spillway turns critical, and how steady the
critical-section reading is (docs/validation.md, "Nineteenth session").

Runs (or, with ``--import``, reads) a long steady run at dx = 0.01 m and writes:
the depth over ``h_c`` of each section's own discharge and the Froude number ``q/(d√(g d))``
at 21 vertical sections along the crest (colour depth, one window), and the critical-section
reading of ``sphillway.analysis.critical_section`` (SPEC §3: the section of the ½ ... ⅔ band
closest to Froude 1) over successive windows of ``--windows``.

Twentieth session, what the wall does to it: at each section also the pressure force over
its hydrostatic value, ``κ = ∫ c p dy / (ρ g d²/2)``, the specific force
``M/(ρ g h_c²)`` (``SectionProfile.specific_force``; 1.5 is the least value hydrostatic
flow can have at that discharge, reached at critical flow) and the total head
``p/(ρg) + y + |u|²/(2g)`` of the flow one and two ``dx`` above the crest and one ``dx``
below the surface, beside the upstream total head ``H_o``, and the height above the crest
where the water starts (``bed_edge``, the colour function's rise through 0.5).

    PYTHONPATH=src python3 benchmarks/validation/crest_flow.py --hc-hs 1.27 --threads 1
    PYTHONPATH=src python3 benchmarks/validation/crest_flow.py --import RUN.h5 [RUN2.h5 ...]
    PYTHONPATH=src python3 benchmarks/validation/crest_flow.py --scheme delta --t-end 6 \
        --windows 4-6 --tag s20_delta

Writes ``--out/crest_flow[_TAG].json`` (default ``benchmarks/results/validation``).
"""

from __future__ import annotations

import argparse
import json
import platform
from pathlib import Path

import numpy as np

from sphillway import hydraulics as hy
from sphillway.analysis import Sampler, read_output
from sphillway.analysis.sections import Section, critical_section, sample_section, upstream_head
from sphillway.validation import meireles_matos as mm
from sphillway.validation.common import frame_window, write_json

ROOT = Path(__file__).resolve().parents[2]
WINDOWS = "4-6,5-7,6-8,7-9,8-10,4-8,4-10"


def _window(path, t0, t1):
    out = read_output(path, frames=frame_window(path, t0, t1))
    return out, Sampler(out.h, out.mass, out.rho0, out.kernel)


def _head_at(prof, heads, y):
    return float(np.interp(y, prof.y, heads))


def _bed_edge(prof):
    """Height (m) above the crest where the colour function first rises through 0.5: where
    the water starts.  A wall force that holds the fluid off the wall raises it, and the
    depth measured from the crest then counts the gap."""
    y, c = prof.y, prof.colour
    k = int(np.nonzero(c >= 0.5)[0][0])
    return float(y[k - 1] + (0.5 - c[k - 1]) * (y[k] - y[k - 1]) / (c[k] - c[k - 1]))


def crest_profile(path, t0, t1, n=21):
    """Depth / h_c (colour and highest particle), Froude number, pressure-force ratio ``κ``,
    specific force ``M/(ρ g h_c²)`` and the total head near the crest and near the surface
    (m above the crest) at ``n`` sections along the crest, averaged over ``t0 <= t <= t1``
    (s); returns ``(rows, H_o)``."""
    out, sampler = _window(path, t0, t1)
    geo, dx, rho = out.geometry, out.dx, out.rho0
    rows = []
    for f in np.linspace(0.0, 1.0, n):
        x = geo.crest_x_upstream + geo.crest_length * f
        p = sample_section(out.frames, Section.vertical(x, geo.crest_z), sampler, dx)
        q, d = p.discharge, p.depth_colour
        h_c = hy.critical_depth(q)
        heads = np.nan_to_num(p.head_profile(rho))
        rows.append({"x_over_crest": float(f), "q": q, "d_over_hc": d / h_c,
                     "d_highest_over_hc": p.depth_highest / h_c,
                     "froude": q / (d * np.sqrt(hy.G * d)) if d > 0 else float("nan"),
                     "pressure_ratio": p.pressure_force / (0.5 * rho * hy.G * d * d),
                     "specific_force_over_hc2": p.specific_force(rho) / (rho * hy.G * h_c ** 2),
                     "head_1dx": _head_at(p, heads, dx), "head_2dx": _head_at(p, heads, 2 * dx),
                     "head_surface": _head_at(p, heads, d - dx),
                     "bed_edge": _bed_edge(p)})
    return rows, upstream_head(out.frames, geo, sampler, dx)["H_o"]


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
    ap.add_argument("--scheme", default=mm.VALIDATION_SCHEME,
                    help="scheme name (sphillway.validation.SCHEMES) or a JSON dict "
                         '\'{"physics": {...}}\' (default: the validation scheme)')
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
        scheme = json.loads(a.scheme) if a.scheme.lstrip().startswith("{") else a.scheme
        r = mm.run_spillway(row["q_exp_m2s"], a.dx, out / "crest_flow_runs", scheme,
                            threads=a.threads, t_end=a.t_end)
        paths = [r["path"]]
    result = {"machine": platform.processor() or platform.machine(), "runs": []}
    for path in paths:
        prof, H_o = crest_profile(path, *pw)
        wins = window_readings(path, windows)
        result["runs"].append({"path": str(path), "profile_window": pw, "H_o": H_o,
                               "profile": prof, "windows": wins})
        print(f"{path}: H_o = {H_o:.4f} m above the crest")
        for p in prof[::2]:
            print(f"  x/L {p['x_over_crest']:.2f}  d/h_c {p['d_over_hc']:.3f}  "
                  f"Fr {p['froude']:.3f}  kappa {p['pressure_ratio']:.3f}  "
                  f"M/(rho g h_c^2) {p['specific_force_over_hc2']:.3f}  H at dx, 2dx, surface "
                  f"{p['head_1dx']:.4f} {p['head_2dx']:.4f} {p['head_surface']:.4f} m")
        for w in wins:
            print(f"  {w['t_from']:g}-{w['t_to']:g} s: critical depth "
                  f"{100 * w['depth_error']:+.2f} %")
    name = f"crest_flow{'_' + a.tag if a.tag else ''}.json"
    write_json(out / name, result)
    print("wrote", out / name)


if __name__ == "__main__":
    main()
