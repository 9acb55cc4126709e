"""Broad-crested weir of Hager & Schwalt (1994) with the Python API: flow over the crest from
a tank at rest, crest discharge and head, compared with the measured discharge relation.

The preset ``hager_schwalt_1994`` is a weir 0.401 m high with a 0.5 m crest and a sharp
upstream edge, fed by a tank filled to 0.375 m above the crest.  The run starts from rest, so
the crest flow first accelerates and then the tank drains: the discharge and head measured on
the last frames (``sphillway.analysis``) are a transient, compared with Hager & Schwalt's
steady q(H_o) only as a check of order of magnitude.

Open boundaries (inflow/outflow buffers) do not exist yet: water that passes the open end of
the flume stops the run with a SimulationError (on the quick case at about t = 0.8 s).
``--quick`` (dx = 0.025 m, a 1.0 m tank, 0.7 s, one thread) ends before that; the full run
(dx = 0.005 m, the 4.82 m tank) goes as far as it can, the guard is caught and the frames
saved up to then are analysed.  Once the buffers exist the full run will impose a steady
discharge with them instead of draining a tank.

    python3 examples/weir_hager_schwalt.py --quick --out weir_out      # < 2 min on 2 cores
    python3 examples/weir_hager_schwalt.py --out weir_out              # hours

Writes ``DIR/weir.h5`` (+ ``.xdmf``, ``.ckpt.h5``), ``DIR/weir_analysis/`` (analysis.json,
CSVs, figures of ``sphillway analyze``) and ``DIR/weir.png``.
"""

from __future__ import annotations

import argparse
import csv
from importlib import resources
from pathlib import Path

import numpy as np

import sphillway
from sphillway.analysis import analyze_file

G = 9.81


def build_case(quick: bool, out: Path, threads: int = 0) -> sphillway.Case:
    geometry = {"tank_length": 1.0} if quick else {}
    return sphillway.Case.from_dict({
        "case": {"kind": "hager_schwalt_1994"},
        "geometry": geometry,
        "particles": {"dx": 0.025 if quick else 0.005},
        # SPEC §1: c0 >= 10 V_max; the nappe reaches V ~ sqrt(2 g 0.776 m) = 3.9 m/s, and
        # c0 = 15 sqrt(g H) = 41 m/s (the default 10 gives 28 m/s and the density guard stops
        # the run when the nappe hits the floor)
        "physics": {"coef_c": 15.0},
        "run": {"t_end": 0.7 if quick else 10.0, "output_interval": 0.05, "threads": threads},
        "output": {"path": str(out / "weir.h5")},
    })


def measured():
    """Hager & Schwalt (1994): total head H_o (m) and unit discharge q (m²/s), by rising
    head, and the coefficient C of ``q = C sqrt(g H_o³)`` fitted to them (least squares)."""
    text = resources.files("sphillway").joinpath("data/hager_schwalt_1994.csv").read_text()
    rows = list(csv.DictReader(line for line in text.splitlines() if not line.startswith("#")))
    H = np.array([float(r["H_o_m"]) for r in rows])
    q = np.array([float(r["q_exp_m2s"]) for r in rows])
    order = np.argsort(H)
    H, q = H[order], q[order]
    s = np.sqrt(G * H ** 3)
    return H, q, float(s @ q / (s @ s))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="dx = 0.025 m, 1.0 m tank, 0.7 s")
    ap.add_argument("--threads", type=int, default=None,
                    help="Numba threads (default: 1 with --quick, where parallel launches cost "
                         "more than they save, else all cores)")
    ap.add_argument("--out", default="weir_out", help="output folder")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    threads = args.threads if args.threads is not None else (1 if args.quick else 0)
    case = build_case(args.quick, out, threads)
    sim = sphillway.Simulation(case)
    print(f"Hager & Schwalt weir: {sim.particles.n} particles, dx = {sim.constants.dx:g} m, "
          f"c0 = {sim.constants.c0:.3g} m/s, t_end = {case.run['t_end']:g} s")
    try:
        sim.run(output=case.output["path"], overwrite=True, log=print)
    except sphillway.SimulationError as exc:  # water past the open end (no outflow yet)
        print(f"run stopped: {exc}")
    h5 = Path(case.output["path"])
    n = sphillway.frame_count(h5)
    res = analyze_file(h5, frames=slice(max(n - 3, 0), n), out_dir=out / "weir_analysis")
    q = res["critical_section"]["q"]
    H_o = res["upstream_head"]["H_o"]
    H_m, q_m, C = measured()
    q_ref = C * np.sqrt(G * H_o ** 3)
    where = "inside" if H_m[0] <= H_o <= H_m[-1] else "outside"
    print(f"frames {res['frames']} (t = {res['times'][0]:.2f}-{res['times'][-1]:.2f} s): "
          f"crest discharge q = {q:.4g} m²/s at upstream head H_o = {H_o:.4g} m")
    print(f"Hager & Schwalt, q = {C:.3f} sqrt(g H_o³) fitted to their points ({where} their "
          f"range {H_m[0]:g}-{H_m[-1]:g} m): q = {q_ref:.4g} m²/s; sphillway "
          f"{100 * (q - q_ref) / q_ref:+.0f} % (a transient from rest: indicative only)")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = sphillway.read_frame(h5, -1)
    walls = sphillway.analysis.read_output(h5, frames=-1).walls
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 4.5), gridspec_kw={"width_ratios": [2.2, 1]})
    fl = f["kind"] == 0
    a1.scatter(walls.x, walls.z, s=2, c="0.6", lw=0)
    sc = a1.scatter(f["x"][fl], f["z"][fl], s=3, c=np.hypot(f["u"], f["w"])[fl],
                    cmap="viridis", lw=0)
    cf = res["crest_free_surface"]
    a1.plot(cf["x"], cf["z_colour"], "r-", lw=1, label="crest free surface")
    fig.colorbar(sc, ax=a1, label="speed |u| (m/s)", shrink=0.8)
    a1.set_aspect("equal")
    a1.set_xlabel("x (m)")
    a1.set_ylabel("z (m)")
    a1.set_title(f"t = {f['time']:.2f} s")
    a1.legend(loc="upper right", fontsize=8)
    a2.plot(H_m, q_m, "ko", label="Hager & Schwalt (1994)")
    H_line = np.linspace(0.0, max(H_m[-1], H_o) * 1.1, 50)
    a2.plot(H_line, C * np.sqrt(G * H_line ** 3), "k--", lw=0.8,
            label=f"q = {C:.3f} sqrt(g H_o³)")
    a2.plot([H_o], [q], "rs", label=f"sphillway (frames {res['frames'][0]}-{res['frames'][-1]})")
    a2.set_xlabel("upstream total head H_o (m)")
    a2.set_ylabel("unit discharge q (m²/s)")
    a2.legend(fontsize=8)
    a2.grid(alpha=0.3)
    fig.tight_layout()
    png = out / "weir.png"
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
