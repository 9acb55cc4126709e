"""Wall polylines to wall particles.

Convention: a polyline's vertices are ordered so that the fluid is on the *left*; the unit
normal ``n = (-t_z, t_x)`` of a segment with unit tangent ``t`` then points into the fluid.
"""

from __future__ import annotations

import numpy as np

from ..boundaries import WallParticles

__all__ = ["sample_polyline", "offset_polyline", "repulsive_wall", "repulsive_row",
           "convex_vertices", "dynamic_wall_rows", "mdbc_wall_rows"]

#: how the repulsive row turns a convex corner (see :func:`repulsive_row`)
CONVEX_CORNERS = ("sharp", "mitre")


def _segment_frames(vertices):
    v = np.asarray(vertices, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 2:
        raise ValueError("a wall polyline needs at least two (x, z) vertices")
    seg = np.diff(v, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    if np.any(length <= 0.0):
        raise ValueError("a wall polyline has two identical consecutive vertices")
    t = seg / length[:, None]
    n = np.stack([-t[:, 1], t[:, 0]], axis=1)
    return v, length, t, n


def sample_polyline(vertices, spacing: float, *, include_last=True) -> WallParticles:
    """Points along a polyline at (about) ``spacing`` (m), with unit normals into the fluid.

    Each segment is split into ``round(length/spacing)`` equal parts, so the vertices
    themselves are wall particles and the actual spacing stays within a few percent of the
    requested one.  At an interior vertex the normal is the normalised mean of the two segment
    normals.
    """
    v, length, _, n = _segment_frames(vertices)
    xs, zs, nxs, nzs, dbs = [], [], [], [], []
    nseg = len(length)
    for s in range(nseg):
        parts = max(int(round(length[s] / spacing)), 1)
        ds = length[s] / parts
        frac = np.arange(parts) / parts
        px = v[s, 0] + frac * (v[s + 1, 0] - v[s, 0])
        pz = v[s, 1] + frac * (v[s + 1, 1] - v[s, 1])
        nx = np.full(parts, n[s, 0])
        nz = np.full(parts, n[s, 1])
        if s > 0:  # the vertex shared with the previous segment
            m = n[s] + n[s - 1]
            norm = np.hypot(*m)
            if norm > 1e-12:
                nx[0], nz[0] = m / norm
        xs.append(px); zs.append(pz); nxs.append(nx); nzs.append(nz)
        dbs.append(np.full(parts, ds))
    if include_last:
        xs.append(v[-1:, 0]); zs.append(v[-1:, 1])
        nxs.append(n[-1:, 0]); nzs.append(n[-1:, 1]); dbs.append(dbs[-1][-1:])
    return WallParticles(*(np.concatenate(a) for a in (xs, zs, nxs, nzs, dbs)))


def offset_polyline(vertices, distance: float) -> np.ndarray:
    """The polyline moved by ``distance`` (m) along its normal (negative: into the wall), with
    mitred joins so that the offset segments meet."""
    v, _, t, n = _segment_frames(vertices)
    out = np.empty_like(v)
    out[0] = v[0] + distance * n[0]
    out[-1] = v[-1] + distance * n[-1]
    for i in range(1, len(v) - 1):
        m = n[i - 1] + n[i]
        cos_half = np.dot(m / np.linalg.norm(m), n[i])
        out[i] = v[i] + distance * m / np.linalg.norm(m) / cos_half
    return out


def repulsive_wall(polylines, spacing: float) -> WallParticles:
    """One row of repulsive wall particles along every polyline."""
    rows = [sample_polyline(p, spacing) for p in polylines]
    return _concat(rows)


def convex_vertices(vertices) -> np.ndarray:
    """Indices of the interior vertices of a polyline where the wall is convex, seen from the
    fluid (a right turn when walking with the fluid on the left: a weir's crest corners, a
    step edge)."""
    _, _, t, _ = _segment_frames(vertices)
    cross = t[:-1, 0] * t[1:, 1] - t[:-1, 1] * t[1:, 0]
    return np.flatnonzero(cross < -1e-9) + 1


def repulsive_row(polylines, offset: float, spacing: float,
                  convex_corners: str = "sharp") -> WallParticles:
    """The repulsive wall row: one row of particles ``offset`` (m, > 0) behind every wall
    polyline, spaced about ``spacing`` (m), normals into the fluid.

    The row is the mitred offset polyline (:func:`offset_polyline`), sampled.  Behind a
    convex corner (crest corner, step edge) of angle θ between the two segments' directions
    the mitre lies ``offset`` from both wall lines but ``offset/cos(θ/2)`` from the vertex
    (1.41 ``offset`` at a right angle).  The fluid keeps about ``dx/2 + offset`` from every
    row particle, so with the mitre it sees the corner rounded, with a radius of about
    ``offset`` (3.75 mm at dx = 0.005 m).  ``convex_corners = "sharp"`` (default) moves the
    particle at each convex vertex onto the bisector at ``offset`` from the vertex, so that
    the fluid comes as near the corner point as it comes to a flat wall; the price is a lip
    of ``(1 - cos(θ/2)) offset`` (0.22 dx at a right angle) by which the corner then stands
    out, instead of a rounding inside it.  ``"mitre"`` keeps the row of the first fifteen
    sessions.

    Why it matters: the weir's discharge is set by the flow's separation at its sharp
    upstream corner.  At dx = 0.005 m, moving the two crest-corner particles by 1.1 mm took
    the Hager & Schwalt discharge error from +4.4 % to -2.7 % at H_o = 0.0607 m and from
    +4.7 % to +0.8 % at 0.1392 m; a real 5 mm rounding put it at +8.6 % (docs/validation.md,
    "Sharp corners").
    """
    if convex_corners not in CONVEX_CORNERS:
        raise ValueError(f"convex_corners must be one of {CONVEX_CORNERS}, "
                         f"got {convex_corners!r}")
    if offset <= 0.0:
        raise ValueError(f"offset must be > 0 (m), got {offset}")
    rows = []
    for poly in polylines:
        line = offset_polyline(poly, -offset)
        row = sample_polyline(line, spacing)
        if convex_corners == "sharp":
            v, _, _, n = _segment_frames(poly)
            x, z = row.x.copy(), row.z.copy()
            for i in convex_vertices(v):
                # the vertex of the offset line is a row particle (sample_polyline keeps
                # every vertex)
                k = int(np.argmin((x - line[i, 0]) ** 2 + (z - line[i, 1]) ** 2))
                m = n[i - 1] + n[i]
                x[k], z[k] = v[i] - offset * m / np.linalg.norm(m)
            row = WallParticles(x, z, row.nx, row.nz, row.spacing)
        rows.append(row)
    return _concat(rows)


def dynamic_wall_rows(polylines, dx: float, rows: int = 2):
    """Dynamic boundary particles: ``rows`` rows behind each wall line, spaced ``dx`` along the
    wall and ``dx/2`` apart across it, each row shifted by ``dx/2`` along the wall (staggered).

    The first row lies ``dx/2`` behind the wall line, so a fluid lattice whose first row is
    ``dx/2`` in front of it starts one ``dx`` from the boundary particles.  Returns ``(x, z)``.
    """
    xs, zs = [], []
    for poly in polylines:
        for r in range(rows):
            line = offset_polyline(poly, -0.5 * dx * (r + 1))
            pts = sample_polyline(line, dx)
            if r % 2 == 1:  # stagger: shift half a spacing along each segment
                pts = _shift_along(line, dx)
            xs.append(pts.x); zs.append(pts.z)
    return np.concatenate(xs), np.concatenate(zs)


def mdbc_wall_rows(polylines, dx: float, thickness: float):
    """Boundary particles for mDBC: rows ``dx`` apart at ``(i + ½) dx`` behind each wall line
    until ``thickness`` (m, normally the kernel support ``2h``) is covered, each spaced ``dx``
    along the wall -- the fluid lattice continued through the wall.  Unlike the staggered
    dynamic rows, each particle then stands for the volume ``dx²`` its mass implies, which the
    mDBC density extrapolation needs; and a fluid particle next to the wall has a full kernel
    support.  Returns ``(x, z)``."""
    rows = max(int(np.floor(thickness / dx - 0.5 + 1e-9)) + 1, 1)
    xs, zs = [], []
    for poly in polylines:
        for r in range(rows):
            pts = sample_polyline(offset_polyline(poly, -(r + 0.5) * dx), dx)
            xs.append(pts.x); zs.append(pts.z)
    return np.concatenate(xs), np.concatenate(zs)


def _shift_along(line, dx):
    v, length, t, _ = _segment_frames(line)
    xs, zs = [], []
    for s in range(len(length)):
        parts = max(int(round(length[s] / dx)), 1)
        ds = length[s] / parts
        d = (np.arange(parts) + 0.5) * ds
        xs.append(v[s, 0] + d * t[s, 0]); zs.append(v[s, 1] + d * t[s, 1])
    return WallParticles(np.concatenate(xs), np.concatenate(zs),
                         np.zeros(0), np.zeros(0), np.zeros(0))


def _concat(rows):
    if not rows:
        e = np.zeros(0)
        return WallParticles(e, e, e, e, e)
    return WallParticles(*(np.concatenate([getattr(r, f) for r in rows])
                           for f in ("x", "z", "nx", "nz", "spacing")))
