"""Stepped spillway of Meireles & Matos (2009) with the Python API: steady skimming flow at
one of their discharges, analysed at every step edge.

The preset ``meireles_matos_2009`` is a broad-crested weir 0.5 m high and long with a round
upstream corner and ten steps of 0.05 m x 0.10 m (1V:2H).  Instead of the study's 7.5 m
draining tank, a short inflow reach holds the level of the chosen discharge
(``geometry.upstream = "inflow"``, ``inflow_control = "level"``, ``docs/open_boundaries.md``)
and water past the apron leaves through the open end, so the flow becomes steady in a few
seconds.  The scheme is the validation scheme (``sphillway.validation.VALIDATION_SCHEME``:
δ-SPH Fourtakas, no XSPH, repulsive walls with the log-law wall function).  The last 2 s (1 s
with ``--quick``) are time-averaged by
:func:`sphillway.validation.meireles_matos.analyse_spillway`: discharge and depth at the
critical section, and at each step edge the clear-water depth, the boundary layer, the
energy loss, with the inception point against Meireles & Matos's relations
(``docs/validation.md`` has what to expect: at dx = 0.01 m the inception point comes far
too early; the run starts by printing the resolution advice of ``sphillway check``).

    python3 examples/stepped_meireles_matos.py --quick --out spillway_out  # dx h_s/3, 3 s: ~1 min
    python3 examples/stepped_meireles_matos.py --out spillway_out          # dx 0.01 m, 6 s: ~3 min
    python3 examples/stepped_meireles_matos.py --dx 0.005 --out spillway_out  # ~40 min

Writes ``DIR/spillway_q<q>_dx<dx>.h5`` (+ ``.xdmf``), its ``.json`` (the analysis) and
``DIR/spillway.png``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import sphillway
from sphillway.plotting import draw_particles
from sphillway.validation import meireles_matos as mm, resolution_advice

H_S = mm.H_S  # step height (m)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="dx = h_s/3, 3 s, averaged 2-3 s")
    ap.add_argument("--q", type=float, default=0.0804,
                    help="unit discharge (m²/s): Meireles & Matos ran 0.05, 0.06, 0.07, 0.0804")
    ap.add_argument("--dx", type=float, default=None, help="particle spacing (m), default 0.01")
    ap.add_argument("--threads", type=int, default=0, help="Numba threads (0: all cores)")
    ap.add_argument("--out", default="spillway_out", help="output folder")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    dx = args.dx or (H_S / 3 if args.quick else 0.01)
    kw = {"t_end": 3.0, "window": 1.0} if args.quick else {}

    print(f"Meireles & Matos spillway, q = {args.q:g} m²/s, dx = {dx:.4g} m")
    # what the validation runs read with as many particles across the flow (sphillway check)
    print("\n".join(resolution_advice(mm.spillway_case(args.q, dx))))
    res = mm.run_spillway(args.q, dx, out, threads=args.threads, **kw)
    if res["failed"]:
        print(f"run stopped: {res['run']['error']}")
        if "q" not in res:
            return 1
    steps = res["steps"]
    print(f"t = {res['t_from']:.2f}-{res['t_to']:.2f} s: crest q = {res['q']:.4g} m²/s, "
          f"critical depth {res['depth_critical']:.4g} m against (q²/g)^(1/3) = "
          f"{res['h_c_ref']:.4g} m ({100 * res['depth_error']:+.1f} %)")
    print("  edge   L (m)   d (m)   delta (m)  V_mean (m/s)  dH/H_o")
    for k, row in enumerate(zip(steps["L"], steps["d"], steps["delta"], steps["V_mean"],
                                steps["dH_Ho"]), 1):
        # None: not defined there (e.g. a dry edge)
        L, d, dl, v, dh = (math.nan if x is None else x for x in row)
        print(f"  {k:4d}  {L:6.3f}  {d:6.4f}  {dl:9.4f}  {v:12.3f}  {dh:6.3f}")
    L_i = res.get("L_i")
    L_eq = res.get("L_i_eq")
    print(f"inception point: L_i = {L_i if L_i is None else round(L_i, 3)} m "
          f"(read on d_eq = ∫ c dy: {L_eq if L_eq is None else round(L_eq, 3)} m), "
          f"Meireles & Matos 5.25 F*^0.95 K_s = {res['L_i_ref']:.3f} m")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h5 = Path(res["path"])
    f = sphillway.read_frame(h5, -1)
    walls = sphillway.analysis.read_output(h5, frames=-1).walls
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 4.5), gridspec_kw={"width_ratios": [2.2, 1]})
    draw_particles(a1, f, walls.x, walls.z, "speed")
    a1.plot(steps["x"], steps["z"], "r+", ms=6, label="step edges")
    a1.set_title(f"t = {f['time']:.2f} s, q = {res['q']:.3g} m²/s")
    a1.legend(loc="upper right", fontsize=8)
    col = {k: np.array([math.nan if v is None else v for v in steps[k]], dtype=float)
           for k in ("L", "d", "delta")}
    a2.plot(col["L"], col["d"], "o-", label="clear-water depth d")
    a2.plot(col["L"], col["delta"], "s-", label="boundary layer δ (0.99 V_max)")
    a2.axvline(res["L_i_ref"], color="k", ls="--", lw=0.8, label="L_i, Meireles & Matos")
    if L_i is not None:
        a2.axvline(L_i, color="r", ls=":", lw=1.0, label="L_i, this run")
    a2.set_xlabel("L along the pseudo-bottom (m)")
    a2.set_ylabel("m")
    a2.legend(fontsize=8)
    a2.grid(alpha=0.3)
    a2.set_title("at the step edges (time mean)")
    fig.tight_layout()
    png = out / "spillway.png"
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
