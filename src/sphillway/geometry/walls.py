"""Wall polylines to wall particles.

Convention: a polyline's vertices are ordered so that the fluid is on the *left*; the unit
normal ``n = (-t_z, t_x)`` of a segment with unit tangent ``t`` then points into the fluid.
"""

from __future__ import annotations

import numpy as np

from ..boundaries import WallParticles

__all__ = ["sample_polyline", "offset_polyline", "repulsive_wall", "dynamic_wall_rows",
           "mdbc_wall_rows"]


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
