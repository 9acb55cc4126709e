"""Wall pressure (Oger et al. 2006), step-face pressure profiles and cavitation (SPEC §3).

Wall particles carry no pressure; the pressure at a wall point ``r_w`` with unit normal ``n``
(into the fluid) is the mean pressure of the fluid particles in the box
``|(r - r_w)·t| ≤ D/2``, ``0 ≤ (r - r_w)·n ≤ 5h`` (``D`` gauge diameter, ``t ⊥ n``; the
height ``5h`` is SPEC's, ``box_height`` changes it).
The box mean is the pressure about ``2.5h`` from the wall; ``method="wall"`` instead fits
``p = p_w + (∂p/∂n) (r - r_w)·n`` to the same particles and returns ``p_w`` (exact for
hydrostatic pressure on a wall of any orientation).  Averaged over frames, a gauge whose box
holds fluid in fewer than :data:`GAUGE_MIN_WET` of them reads NaN (dry): the face lies under
an air cavity, and a particle passing through the box once is not a pressure reading.
"""

from __future__ import annotations

import math

import numpy as np

from .. import hydraulics as hy
from .interpolation import nanmean

__all__ = [
    "oger_pressure", "gauge_series", "wall_pressure", "step_faces", "step_face_pressures",
    "minimum_cavitation_index", "cavitation_limit_discharge", "WALL_PRESSURE_METHODS",
    "GAUGE_MIN_WET", "GAUGE_BOX_HEIGHT",
]

WALL_PRESSURE_METHODS = ("mean", "wall")
#: height of the Oger gauge box, in smoothing lengths h (SPEC §3).  At dx = 0.01 m (h = 1.3 cm)
#: that is 6.5 cm, taller than a 5 cm riser: near a step edge the box mixes the separation
#: zone with the main stream (docs/study.md, "Eighth session").
GAUGE_BOX_HEIGHT = 5.0
#: least fraction of the frames in which a gauge box must hold fluid for a reading.  Why: on
#: the first riser of a group-2 spillway (dx = 0.01 m) one particle in one frame of 41 gave
#: -7.2 kPa, and with it a prototype cavitation index of 0.30 where the wetted faces read > 0.8
GAUGE_MIN_WET = 0.5


def _unit(v, name):
    v = np.asarray(v, dtype=float)
    n = float(np.hypot(*v))
    if not n > 0:
        raise ValueError(f"{name} must be a non-zero 2-vector, got {v!r}")
    return v / n


def oger_pressure(x, z, p, point, normal, gauge_diameter, h, method="mean",
                  box_height=GAUGE_BOX_HEIGHT):
    """Pressure (Pa) at wall ``point`` (m) with ``normal`` into the fluid from fluid
    particles at ``x, z`` (m) with pressures ``p`` (Pa); ``gauge_diameter`` box width (m),
    ``h`` smoothing length (m), ``box_height`` box height in ``h`` (default 5).  NaN if the
    box holds no particle."""
    if method not in WALL_PRESSURE_METHODS:
        raise ValueError(f"method = {method!r}; allowed: {', '.join(WALL_PRESSURE_METHODS)}")
    if not (gauge_diameter > 0 and h > 0):
        raise ValueError(f"gauge_diameter and h must be > 0, got {gauge_diameter!r}, {h!r}")
    if not box_height > 0:
        raise ValueError(f"box_height must be > 0 (in h), got {box_height!r}")
    n = _unit(normal, "normal")
    dx, dz = np.asarray(x) - point[0], np.asarray(z) - point[1]
    along = dx * n[1] - dz * n[0]
    off = dx * n[0] + dz * n[1]
    sel = (np.abs(along) <= 0.5 * gauge_diameter) & (off >= 0.0) & (off <= box_height * h)
    if not sel.any():
        return math.nan
    ps = np.asarray(p)[sel]
    if method == "mean" or np.ptp(off[sel]) <= 0:
        return float(ps.mean())
    return float(np.polyfit(off[sel], ps, 1)[1])


def gauge_series(frames, point, normal, gauge_diameter, h, method="mean",
                 box_height=GAUGE_BOX_HEIGHT):
    """:func:`oger_pressure` of the fluid particles of each frame (Pa; NaN where the box is
    dry), as an array over ``frames``."""
    vals = []
    for f in frames:
        fl = f.fluid()
        vals.append(oger_pressure(fl.x, fl.z, fl.p, point, normal, gauge_diameter, h, method,
                                  box_height))
    return np.asarray(vals, dtype=float)


def wall_pressure(frames, point, normal, gauge_diameter, h, method="mean",
                  box_height=GAUGE_BOX_HEIGHT):
    """:func:`gauge_series` averaged over the frames whose box holds fluid; NaN (a dry
    gauge) if those are fewer than :data:`GAUGE_MIN_WET` of ``frames``."""
    vals = gauge_series(frames, point, normal, gauge_diameter, h, method, box_height)
    if not np.isfinite(vals).sum() >= GAUGE_MIN_WET * max(len(vals), 1):
        return math.nan
    return float(nanmean(vals))


def step_faces(geometry):
    """Faces of every step, as dicts with ``tread`` and ``riser`` entries
    ``(start, end, normal)`` (m, unit normal into the fluid).

    Step ``k`` lies below the edge ``k-1`` (crest edge for ``k = 0``): its riser is the
    vertical face from the riser foot up to that edge, its tread runs from the foot to edge
    ``k`` and rises by ``l_s tan ϑ`` towards it (inclined steps).
    """
    faces = []
    tan_inc = math.tan(geometry.step_inclination)
    upper = geometry.crest_edge
    for edge in geometry.step_edges:
        foot = np.array([upper[0], edge[1] - (edge[0] - upper[0]) * tan_inc])
        tread_n = _unit((-(edge[1] - foot[1]), edge[0] - foot[0]), "tread")
        faces.append({"tread": (foot, edge.copy(), tread_n),
                      "riser": (foot, upper.copy(), np.array([1.0, 0.0]))})
        upper = edge
    return faces


def step_face_pressures(frames, geometry, step, gauge_diameter, h, n_points=9, method="mean",
                        box_height=GAUGE_BOX_HEIGHT):
    """Pressure profiles on the tread and riser of step ``step`` (0-based).

    Gauges at fractions ``(i + ½)/n_points`` of each face.  Returns a dict with
    ``tread``: ``y_s`` (m, horizontal distance from the riser foot), ``y_s_l_s``
    (``y_s/l_s``), ``p`` (Pa); ``riser``: ``z_s`` (m, height above the riser foot),
    ``z_s_h_s`` (``z_s`` over the riser height — ``h_s`` for horizontal steps), ``p`` (Pa).
    """
    faces = step_faces(geometry)
    if not 0 <= step < len(faces):
        raise ValueError(f"step must lie in [0, {len(faces) - 1}], got {step}")
    frac = (np.arange(n_points) + 0.5) / n_points
    out = {}
    for face, coord, norm_name in (("tread", 0, "y_s_l_s"), ("riser", 1, "z_s_h_s")):
        start, end, normal = faces[step][face]
        pts = start + frac[:, None] * (end - start)
        p = [wall_pressure(frames, pt, normal, gauge_diameter, h, method, box_height)
             for pt in pts]
        dist = pts[:, coord] - start[coord]
        key = "y_s" if face == "tread" else "z_s"
        out[face] = {key: dist.tolist(), norm_name: (dist / (end[coord] - start[coord])).tolist(),
                     "p": p}
    return out


def minimum_cavitation_index(p_gauge, velocity, scale=1.0, rho=hy.RHO_WATER,
                             p_atm=hy.P_ATM, p_v=hy.P_VAPOUR):
    """Minimum cavitation index ``σ = 2(P_o - P_v)/(ρ V_o²)`` over model gauge pressures
    ``p_gauge`` (Pa) with reference velocities ``velocity`` (m/s, broadcast), after Froude
    scaling to a prototype of length ratio ``scale`` (gauge pressures ×λ, velocities ×√λ;
    ``P_o`` = scaled gauge + ``p_atm``).  NaN entries are ignored."""
    p = hy.froude_scale(p_gauge, "pressure", scale)
    v = hy.froude_scale(velocity, "velocity", scale)
    p, v = np.broadcast_arrays(p, v)
    ok = np.isfinite(p) & np.isfinite(v) & (v > 0)
    if not ok.any():
        return math.nan
    return float(np.min(hy.cavitation_index(p[ok], v[ok], rho, p_atm, p_v)))


def cavitation_limit_discharge(q, sigma_min, sigma_limit=hy.SIGMA_ONSET):
    """Discharge (units of ``q``) at which the minimum cavitation index of runs at several
    discharges ``q`` first falls to ``sigma_limit`` (default 0.6), interpolated linearly
    between the runs sorted by ``q``.  NaN if it is never crossed."""
    q, s = np.asarray(q, dtype=float), np.asarray(sigma_min, dtype=float)
    if q.shape != s.shape or q.size < 2:
        raise ValueError(f"q and sigma_min need equal length >= 2, got {q.shape}, {s.shape}")
    order = np.argsort(q)
    q, s = q[order], s[order] - sigma_limit
    for j in range(1, q.size):
        if s[j - 1] > 0.0 >= s[j]:
            return float(q[j - 1] + s[j - 1] * (q[j] - q[j - 1]) / (s[j - 1] - s[j]))
    return math.nan
