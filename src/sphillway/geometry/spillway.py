"""Stepped spillway below a broad-crested weir (SPEC §2, §3; Meireles & Matos 2009).

Coordinates (m) as for the weir (:mod:`sphillway.geometry.weir`): origin at the foot of the
upstream face on the flume floor ``z = 0``, ``x`` downstream, ``z`` up; tank for ``x < 0``,
crest top ``z = spillway_height`` from ``x = 0`` to the crest edge ``x = crest_length``.

The chute has slope 1V:``slope_H``H: angle ``θ = atan(1/slope_H)``, step height ``h_s`` and
step length ``l_s = slope_H h_s``; ``n = spillway_height/h_s`` steps (a whole number).  The
*pseudo-bottom* is the line through the crest edge with slope ``h_s/l_s``; the outer step
edges lie on it at ``crest edge + k (l_s, -h_s)``, ``k = 1..n``, so the last edge is on the
floor ``z = 0``.  ``L`` is measured along the pseudo-bottom from the crest edge, so edge ``k``
has ``L = k sqrt(h_s² + l_s²)``.

Step ``k`` (1-based) has a vertical *riser* below edge ``k-1`` (the crest edge for ``k = 1``)
and a *tread* from the riser's foot to edge ``k``.  A horizontal tread gives a riser ``h_s``
high.  An inclined tread rises upward toward its edge at ``ϑ = atan(1/incl_H)`` (1V:incl_H H),
by ``l_s tan ϑ``; the edges stay on the pseudo-bottom, so each riser is ``h_s + l_s tan ϑ``
high (and the last tread's foot lies ``l_s tan ϑ`` below the floor).  Past the last edge an
apron ``apron_length`` long continues at floor level (0 = none) and then the flume ends open;
fluid falling off it is deleted and counted as outflow.  ``upstream = "inflow"`` replaces the
tank by a short reach fed by an inflow buffer, as for the weir.
"""

from __future__ import annotations

import math

import numpy as np

from ..case import CaseError, Key
from .layout import Layout, dimension
from .weir import TANK_CREST_SCHEMA, hydraulic_layout, tank_and_crest, upstream_reach

__all__ = ["stepped_spillway", "spillway_steps", "SPILLWAY_SCHEMA", "STEP_SHAPES"]

STEP_SHAPES = ("horizontal", "inclined")
_POS = dict(lo=0.0, lo_open=True)

SPILLWAY_SCHEMA = {
    **TANK_CREST_SCHEMA,
    "spillway_height": Key(None, float, **_POS,
                           doc="crest elevation above the floor = n_steps x step_height (m)"),
    "slope_H": Key(None, float, **_POS,
                   doc="chute slope 1V:slope_H H (> 0: chute angle in (0°, 90°))"),
    "step_height": Key(None, float, **_POS, doc="step height h_s (m); l_s = slope_H h_s"),
    "step_shape": Key("horizontal", str, choices=STEP_SHAPES, doc="tread shape"),
    "incl_H": Key(0.0, float, lo=0.0,
                  doc="upward tread inclination 1V:incl_H H; > 0 for inclined, 0 for horizontal"),
    "apron_length": Key(0.5, float, lo=0.0,
                        doc="floor length past the last step edge (m); 0 = none"),
}


def spillway_steps(crest_edge, n_steps, h_s, l_s, tread_rise=0.0):
    """Wall vertices of ``n_steps`` steps from ``crest_edge = (x, z)`` (m) down to ``z = 0``
    (``h_s = z/n_steps``), and the step edges: for each step the riser foot
    ``edge_{k-1} - (0, h_s + tread_rise)`` and the edge ``edge_k = crest_edge + k (l_s, -h_s)``,
    the last one exactly on ``z = 0``.  Returns ``(vertices, step_edges)``."""
    x0, z0 = crest_edge
    k = np.arange(1, n_steps + 1)
    edges = np.column_stack([x0 + k * l_s, z0 * (n_steps - k) / n_steps])
    previous = np.vstack([[x0, z0], edges[:-1]])
    feet = previous - [0.0, h_s + tread_rise]
    verts = np.empty((2 * n_steps, 2))
    verts[0::2], verts[1::2] = feet, edges
    return [tuple(v) for v in verts], edges


def stepped_spillway(tank_length, initial_head, crest_length, spillway_height, slope_H,
                     step_height, step_shape="horizontal", incl_H=0.0, upstream_corner="sharp",
                     corner_radius=0.0, apron_length=0.5, upstream="tank", reach_length=0.0,
                     inflow_q=0.0, inflow_head=0.0, inflow_level=0.0,
                     inflow_control="discharge", reach_floor=0.0, initial_flow=False, *, dx,
                     lattice="cartesian") -> Layout:
    """A stepped spillway ``spillway_height`` high (m) with slope 1V:``slope_H``H and steps
    ``step_height`` high (horizontal or inclined 1V:``incl_H``H), below a broad-crested weir
    crest ``crest_length`` long, fed by a tank ``tank_length`` long filled at rest to
    ``initial_head`` above the crest, or by an inflow reach (``upstream = "inflow"``, keys as
    for the weir, :mod:`sphillway.geometry.weir`); coordinates in the module docstring."""
    h_s = step_height
    ratio = spillway_height / h_s
    n_steps = int(round(ratio))
    if n_steps < 1 or abs(ratio - n_steps) > 1e-9 * ratio:
        raise CaseError(
            f"geometry.step_height = {h_s:g} does not divide geometry.spillway_height = "
            f"{spillway_height:g} ({ratio:.6g} steps); the number of steps must be a whole "
            f"number >= 1")
    if dx > h_s / 3:
        raise CaseError(f"particles.dx = {dx:g} is too coarse for geometry.step_height = "
                        f"{h_s:g}: dx must be at most step_height/3 = {h_s / 3:g}")
    if step_shape == "inclined" and not incl_H > 0:
        raise CaseError(f"geometry.incl_H = {incl_H:g} must be > 0 for step_shape = "
                        f"'inclined' (upward tread slope 1V:incl_H H)")
    if step_shape == "horizontal" and incl_H != 0:
        raise CaseError(f"geometry.incl_H = {incl_H:g} needs geometry.step_shape = "
                        f"'inclined'; use 0 for horizontal steps")
    h_s = spillway_height / n_steps  # the given step height to within 1e-9, divides exactly
    l_s = slope_H * h_s
    inclination = math.atan(1.0 / incl_H) if step_shape == "inclined" else 0.0
    length, inflow = upstream_reach(upstream, tank_length, reach_length, inflow_q, inflow_head,
                                    initial_head, spillway_height, dx, inflow_level,
                                    inflow_control, reach_floor, initial_flow)
    verts = tank_and_crest(length, initial_head, crest_length, spillway_height,
                           upstream_corner, corner_radius, dx, "spillway_height", inflow)
    steps, step_edges = spillway_steps(verts[-1], n_steps, h_s, l_s,
                                       l_s * math.tan(inclination))
    verts += steps
    if apron_length > 0:
        verts.append((step_edges[-1, 0] + apron_length, step_edges[-1, 1]))
    e0, e1 = np.vstack([[crest_length, spillway_height], step_edges[:1]])
    off = 0.08 * (spillway_height + initial_head)
    dims = [dimension((e1[0] + 0.3 * off, e0[1]), (e1[0] + 0.3 * off, e1[1]),
                      f" h_s = {h_s:.3f} m", (0.2 * off, 0.0), "left"),
            dimension((e0[0], e1[1] - 0.5 * off), (e1[0], e1[1] - 0.5 * off),
                      f"l_s = {l_s:.3f} m ", (-0.5 * l_s, -0.3 * off), "right")]
    if apron_length > 0:
        dims.append(dimension((step_edges[-1, 0], -off), (step_edges[-1, 0] + apron_length, -off),
                              f"apron {apron_length:.3f} m", (0.0, -0.5 * off)))
    return hydraulic_layout(
        "stepped_spillway", verts, tank_length=length, initial_head=initial_head,
        crest_length=crest_length, crest_height=spillway_height, dx=dx, lattice=lattice,
        step_edges=step_edges, chute_angle=math.atan2(h_s, l_s), h_s=h_s, l_s=l_s,
        step_inclination=inclination,
        meta={"n_steps": n_steps, "riser_height": h_s + l_s * math.tan(inclination)},
        inflow=inflow, dimensions=dims, initial_flow=initial_flow)
