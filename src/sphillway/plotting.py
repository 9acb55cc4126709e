"""Pictures of a case's particles and of saved frames, and animations of a run (matplotlib,
Agg backend)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_layout", "plot_frame", "draw_particles", "animate", "FIELD_LABELS",
           "animation_path"]

FIELD_LABELS = {
    "p": "pressure p (Pa)",
    "speed": "speed |u| (m/s)",
    "rho": "density ρ (kg/m³)",
    "u": "horizontal velocity u (m/s)",
    "w": "vertical velocity w (m/s)",
}


def _figure(xs, zs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    width = max(float(np.ptp(xs)), 1e-9)
    height = max(float(np.ptp(zs)), 1e-9)
    fw = 10.0
    fh = min(max(fw * height / width + 1.2, 3.0), 10.0)
    fig, ax = plt.subplots(figsize=(fw, fh), dpi=120)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    return fig, ax


def _marker_size(ax, fig, dx, xs):
    # points² so that a marker is about one particle spacing wide
    width_in = fig.get_size_inches()[0] * 0.8
    pts = dx / max(float(np.ptp(xs)), dx) * width_in * 72
    return max(pts * pts, 0.2)


def plot_layout(sim, path) -> Path:
    """Fluid particles, wall particles with their normals, open-boundary buffers with the
    inlet and outlet lines, and the main dimensions (arrows with labels, from the builder's
    ``layout.meta["dimensions"]``)."""
    pa, w, k = sim.particles, sim.walls, sim.constants
    fluid = pa.kind == 0
    dyn = pa.kind == 1
    buf = pa.kind == 2
    ob = sim.open_boundaries
    dims = sim.layout.meta.get("dimensions", [])
    ends = [d[key] for d in dims for key in ("start", "end")]
    xs = np.concatenate([pa.x, w.x, [e[0] for e in ends]])
    zs = np.concatenate([pa.z, w.z, [e[1] for e in ends]])
    fig, ax = _figure(xs, zs)
    s = _marker_size(ax, fig, k.dx, xs)
    ax.scatter(pa.x[fluid], pa.z[fluid], s=s, c="tab:blue", lw=0, label="fluid")
    if dyn.any():
        ax.scatter(pa.x[dyn], pa.z[dyn], s=s, c="0.4", lw=0, label="dynamic wall")
    if buf.any():
        ax.scatter(pa.x[buf], pa.z[buf], s=s, c="tab:orange", lw=0,
                   label="inflow / outflow buffer")
    if len(w):
        ax.scatter(w.x, w.z, s=s, c="0.3", lw=0, label="repulsive wall")
        step = max(len(w) // 60, 1)
        ax.quiver(w.x[::step], w.z[::step], w.nx[::step], w.nz[::step], color="tab:red",
                  width=0.002, scale=40, label="wall normals")
    for poly in sim.layout.walls:
        ax.plot(poly[:, 0], poly[:, 1], "k-", lw=0.6)
    x0, x1 = float(pa.x[fluid].min()), float(pa.x[fluid].max())
    ax.set_title(f"{sim.case.kind}: {int(fluid.sum())} fluid particles, dx = {k.dx:g} m, "
                 f"h = {k.h:.3g} m, c0 = {k.c0:.3g} m/s\nfluid from x = {x0:.3f} to "
                 f"{x1:.3f} m, still-water level z = {k.z_swl:.3f} m", fontsize=9)
    ax.axhline(k.z_swl, color="tab:blue", lw=0.5, ls="--")
    # the view: everything, dimension lines included, with room above for the labels
    pad = 0.04 * max(float(np.ptp(xs)), float(np.ptp(zs)), k.dx)
    z_top = float(np.max(zs)) + pad
    ax.set_xlim(float(np.min(xs)) - pad, float(np.max(xs)) + pad)
    ax.set_ylim(float(np.min(zs)) - 2.0 * pad, z_top + 3.0 * pad)
    if ob is not None:
        if ob.spec.inflow is not None:
            ax.axvline(ob.x_in, color="tab:orange", lw=0.8, ls="--")
            ax.text(ob.x_in, z_top, f"inlet x = {ob.x_in:.3g} m: q = {ob.q:.4g} m²/s, "
                    f"d = {ob.depth:.3g} m, U = {ob.u_in:.3g} m/s", fontsize=7, va="bottom",
                    ha="left", color="tab:orange")
        if ob.spec.outflow is not None:
            ax.axvline(ob.x_out, color="tab:orange", lw=0.8, ls=":")
            what = "particles deleted" if ob.mode == "delete" else "outflow buffer"
            ax.text(ob.x_out, z_top + 1.5 * pad, f"outlet x = {ob.x_out:.3g} m ({what})",
                    fontsize=7, va="bottom", ha="right", color="tab:orange")
    for d in dims:
        (xa, za), (xb, zb) = d["start"], d["end"]
        ax.annotate("", xy=(xb, zb), xytext=(xa, za),
                    arrowprops=dict(arrowstyle="<->", lw=0.7, color="k", shrinkA=0, shrinkB=0))
        ax.text(0.5 * (xa + xb) + d["offset"][0], 0.5 * (za + zb) + d["offset"][1], d["label"],
                fontsize=7, ha=d.get("align", "center"), va="center",
                bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def _frame_names(f, output_file):
    names = sorted(f["frames"])
    if not names:
        raise ValueError(f"{output_file} holds no frame")
    return names


def _frame_data(g) -> dict:
    d = {n: g[n][()] for n in ("x", "z", "u", "w", "rho", "p", "kind")}
    d["speed"] = np.hypot(d["u"], d["w"])
    return d


def _check_field(field):
    if field not in FIELD_LABELS:
        raise ValueError(f"--field {field!r}; allowed: {', '.join(FIELD_LABELS)}")


def draw_particles(ax, frame, walls_x, walls_z, field="speed", s=3.0, colorbar=True):
    """Draw one state on the matplotlib axes ``ax``: wall particles (``walls_x, walls_z``, m)
    and dynamic wall particles in grey, inflow/outflow buffer particles in orange, fluid
    coloured by ``field`` (a key of :data:`FIELD_LABELS`), equal axes in metres.  ``frame``
    is a dict of arrays with ``x, z, u, w, kind`` (and ``rho``, ``p`` for those fields), as
    :func:`sphillway.read_frame` returns; ``s`` the marker size (points²).  Returns the
    fluid's scatter (its colour bar is added unless ``colorbar`` is false)."""
    _check_field(field)
    kind = np.asarray(frame["kind"])
    values = (np.hypot(frame["u"], frame["w"]) if field == "speed"
              else np.asarray(frame[field]))
    fluid, buf = kind == 0, kind == 2
    x, z = np.asarray(frame["x"]), np.asarray(frame["z"])
    ax.scatter(walls_x, walls_z, s=s, c="0.6", lw=0)
    ax.scatter(x[~fluid & ~buf], z[~fluid & ~buf], s=s, c="0.6", lw=0)
    ax.scatter(x[buf], z[buf], s=s, c="tab:orange", lw=0)
    sc = ax.scatter(x[fluid], z[fluid], s=s, c=values[fluid], cmap="viridis", lw=0)
    if colorbar:
        ax.figure.colorbar(sc, ax=ax, label=FIELD_LABELS[field], shrink=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    return sc


def plot_frame(output_file, frame=None, time=None, field="speed", path=None) -> Path:
    """One saved frame coloured by ``field`` with walls in grey; returns the PNG path."""
    import h5py

    _check_field(field)
    with h5py.File(output_file, "r") as f:
        names = _frame_names(f, output_file)
        if time is not None:
            times = np.array([f["frames"][n].attrs["time"] for n in names])
            idx = int(np.argmin(np.abs(times - time)))
        else:
            idx = -1 if frame is None else frame
            if not -len(names) <= idx < len(names):
                raise ValueError(f"--frame {frame} out of range [0, {len(names) - 1}]")
        g = f["frames"][names[idx]]
        d = _frame_data(g)
        t = float(g.attrs["time"])
        wx, wz = f["walls"]["x"][()], f["walls"]["z"][()]
        dx = float(f.attrs["dx"])
    fig, ax = _figure(np.concatenate([d["x"], wx]), np.concatenate([d["z"], wz]))
    draw_particles(ax, d, wx, wz, field, s=_marker_size(ax, fig, dx, np.concatenate([d["x"], wx])))
    ax.set_title(f"{Path(output_file).name}: frame {names[idx]}, t = {t:.3f} s")
    fig.tight_layout()
    path = Path(path) if path else Path(output_file).with_name(
        f"{Path(output_file).stem}_frame{names[idx]}_{field}.png")
    fig.savefig(path)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def animation_path(output_file, field="speed", path=None) -> Path:
    """Where :func:`animate` writes: ``path``, else ``OUT_FIELD.mp4`` when ffmpeg is on PATH,
    else ``OUT_FIELD.gif``."""
    import shutil

    if path:
        return Path(path)
    suffix = ".mp4" if shutil.which("ffmpeg") else ".gif"
    return Path(output_file).with_name(f"{Path(output_file).stem}_{field}{suffix}")


def _movie_writer(path: Path, fps: float):
    import shutil

    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not shutil.which("ffmpeg"):
            raise ValueError(f"writing {path.name} needs ffmpeg on PATH; ask for a .gif instead")
        # H.264 in yuv420p plays everywhere but needs even frame sizes
        return animation.FFMpegWriter(fps=fps, extra_args=[
            "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p"])
    raise ValueError(f"animation file {path.name}: use .mp4 (needs ffmpeg) or .gif")


def animate(output_file, field="speed", path=None, fps=10.0, dpi=100) -> Path:
    """Every saved frame of ``output_file`` as an animation coloured by ``field`` (fixed
    colour scale over the run, equal axes, walls and dynamic wall particles in grey); MP4 when
    ffmpeg is on PATH, else GIF (Pillow).  Returns the file written.  Frames are read one at a
    time, so long runs need no more memory than one frame."""
    import h5py
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    _check_field(field)
    path = animation_path(output_file, field, path)
    writer = _movie_writer(path, fps)
    with h5py.File(output_file, "r") as f:
        names = _frame_names(f, output_file)
        frames = f["frames"]
        wx, wz = f["walls"]["x"][()], f["walls"]["z"][()]
        dx = float(f.attrs["dx"])
        # one pass for the extent and the colour scale of the whole run
        lo, hi = [np.inf, np.inf, np.inf], [-np.inf, -np.inf, -np.inf]
        for n in names:
            d = _frame_data(frames[n])
            fl = d["kind"] == 0
            for i, v in enumerate((d["x"], d["z"], d[field][fl])):
                if v.size:
                    lo[i], hi[i] = min(lo[i], float(v.min())), max(hi[i], float(v.max()))
        xs = np.concatenate([wx, [lo[0], hi[0]]]) if np.isfinite(lo[0]) else wx
        zs = np.concatenate([wz, [lo[1], hi[1]]]) if np.isfinite(lo[1]) else wz
        vmin, vmax = (lo[2], hi[2]) if np.isfinite(lo[2]) else (0.0, 1.0)
        if vmax <= vmin:
            vmin, vmax = vmin - 0.5, vmax + 0.5
        fig, ax = _figure(xs, zs)
        fig.set_dpi(dpi)
        pad = 2.0 * dx
        ax.set_xlim(float(xs.min()) - pad, float(xs.max()) + pad)
        ax.set_ylim(float(zs.min()) - pad, float(zs.max()) + pad)
        s = _marker_size(ax, fig, dx, xs)
        ax.scatter(wx, wz, s=s, c="0.6", lw=0)
        empty = np.zeros((0, 2))
        solid = ax.scatter(empty[:, 0], empty[:, 1], s=s, c="0.6", lw=0)
        sc = ax.scatter(empty[:, 0], empty[:, 1], s=s, c=np.zeros(0), cmap="viridis",
                        vmin=vmin, vmax=vmax, lw=0)
        fig.colorbar(sc, ax=ax, label=FIELD_LABELS[field], shrink=0.8)
        title = ax.set_title("")
        fig.tight_layout()

        def update(i):
            g = frames[names[i]]
            d = _frame_data(g)
            fl = d["kind"] == 0
            sc.set_offsets(np.column_stack([d["x"][fl], d["z"][fl]]))
            sc.set_array(d[field][fl])
            solid.set_offsets(np.column_stack([d["x"][~fl], d["z"][~fl]]))
            title.set_text(f"{Path(output_file).name}: frame {names[i]}, "
                           f"t = {float(g.attrs['time']):.3f} s")
            return sc, solid, title

        anim = FuncAnimation(fig, update, frames=len(names), blit=False, repeat=False)
        try:
            anim.save(str(path), writer=writer, dpi=dpi)
        finally:
            plt.close(fig)
    return path
