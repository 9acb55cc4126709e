"""Broad-crested weir in a horizontal flume (SPEC §2; Hager & Schwalt 1994).

Coordinates (m): origin at the foot of the weir's upstream face on the flume floor, ``x``
downstream, ``z`` up.  The flume floor is ``z = 0``.  Upstream of the weir (``x < 0``) lies a
tank of length ``tank_length`` closed by a vertical wall at ``x = -tank_length``, filled at rest
to ``initial_head`` above the crest; the rest of the flume is dry at ``t = 0``.

With ``upstream = "inflow"`` the tank is replaced by a short upstream *reach*
``reach_length`` long (0: twice the initial upstream depth ``weir_height + initial_head``),
open at its upstream end ``x = -reach_length``, where an inflow buffer
(:mod:`sphillway.open_boundaries`) injects the unit discharge ``inflow_q`` at the depth
``weir_height + H`` that passes it (broad-crested critical flow, approach velocity included),
or the discharge of a given head ``inflow_head`` above the crest; with neither, the head is
``initial_head``.  ``inflow_level`` sets the buffer surface above the crest for a given
``inflow_q`` (e.g. the measured upstream level, where the critical-flow head of ``q`` would
lie below it).  The reach is filled at rest to ``initial_head`` above the crest and the
floor continues under the buffer.  The weir then reaches steady flow without a multi-metre
draining tank.  The crest top
is ``z = weir_height`` from ``x = 0`` (its upstream corner, also when rounded) to
``x = crest_length`` (its downstream edge).  A ``round`` upstream corner is a quarter circle of
radius ``corner_radius`` tangent to the upstream face and to the crest top.  Below the
downstream edge a vertical face drops to the floor, which continues ``downstream_length`` and
then ends: no right wall (the open end).  Fluid that has fallen off it (``2h`` past its end,
or ``outlet_reach`` if set, or below its level) is deleted and counted as outflow (open
boundaries), with either ``upstream``.

The wall is one polyline, walked from the top of the tank's end wall down, along the floor, up
the weir and over it, so that the fluid is on its left (:mod:`sphillway.geometry.walls`).
:func:`tank_and_crest` and :func:`hydraulic_layout` are shared with the stepped spillway.
"""

from __future__ import annotations

import math

import numpy as np

from ..case import CaseError, Key
from ..constants import GRAVITY
from ..open_boundaries import (INFLOW_CONTROLS, Inflow, OpenBoundarySpec, Outflow,
                               floor_beyond_buffer, head_from_discharge)
from .fill import lattice_points
from .layout import Layout, dimension

__all__ = ["broad_crested_weir", "tank_and_crest", "hydraulic_layout", "WEIR_SCHEMA",
           "TANK_CREST_SCHEMA", "UPSTREAM_CORNERS", "UPSTREAM_KINDS", "DOMAIN_MARGIN",
           "upstream_reach"]

UPSTREAM_CORNERS = ("sharp", "round")
UPSTREAM_KINDS = ("tank", "inflow")
#: margin (m) of the domain box around the geometry; also how far it reaches past the open end
DOMAIN_MARGIN = 0.5
_POS = dict(lo=0.0, lo_open=True)

#: ``[geometry]`` keys shared by the weir and the stepped spillway (tank and crest).
TANK_CREST_SCHEMA = {
    "tank_length": Key(0.0, float, lo=0.0,
                       doc="upstream tank length, end wall to the weir's upstream face (m); "
                           "required (> 0) with upstream = 'tank', not used with 'inflow'"),
    "initial_head": Key(None, float, **_POS,
                        doc="initial water level above the crest, fluid at rest (m)"),
    "crest_length": Key(None, float, **_POS, doc="crest length, upstream face to edge (m)"),
    "upstream_corner": Key("sharp", str, choices=UPSTREAM_CORNERS,
                           doc="upstream corner of the crest: square or quarter circle"),
    "corner_radius": Key(0.0, float, lo=0.0,
                         doc="radius of a round upstream corner (m); > 0 when round"),
    "upstream": Key("tank", str, choices=UPSTREAM_KINDS,
                    doc="closed draining tank, or a short reach fed by an inflow buffer"),
    "reach_length": Key(0.0, float, lo=0.0,
                        doc="upstream = 'inflow': inlet line to the weir's upstream face (m); "
                            "0 = 2 (crest height + initial_head)"),
    "inflow_q": Key(0.0, float, lo=0.0,
                    doc="upstream = 'inflow': unit discharge q (m²/s); 0 = from inflow_head"),
    "inflow_head": Key(0.0, float, lo=0.0,
                       doc="upstream = 'inflow': head above the crest at the inlet (m), q from "
                           "critical flow; 0 = initial_head (when inflow_q = 0)"),
    "inflow_level": Key(0.0, float, lo=0.0,
                        doc="upstream = 'inflow' with inflow_q: surface of the inflow buffer "
                            "above the crest (m), e.g. a measured upstream level; 0 = the "
                            "critical-flow head of inflow_q"),
    "reach_floor": Key(0.0, float, lo=0.0,
                       doc="upstream = 'inflow': height of the reach floor above the flume "
                           "floor (m), an approach channel the weir rises (crest height - "
                           "reach_floor) above; 0 = the flume floor"),
    "inflow_control": Key("discharge", str, choices=INFLOW_CONTROLS,
                          doc="upstream = 'inflow': 'discharge' injects q; 'level' holds the "
                              "buffer surface at inflow_head (or initial_head) above the crest "
                              "and lets q follow the flow (a reservoir at that level)"),
    "initial_flow": Key(False, bool,
                        doc="upstream = 'inflow': start the reach fluid moving at the inflow "
                            "velocity q/d (else at rest); spares the start-up surge the buffer "
                            "drives into still water"),
}

WEIR_SCHEMA = {
    **TANK_CREST_SCHEMA,
    "weir_height": Key(None, float, **_POS, doc="weir height above the flume floor (m)"),
    "downstream_length": Key(1.0, float, **_POS,
                             doc="floor length downstream of the weir's downstream face (m)"),
    "outlet_reach": Key(0.0, float, lo=0.0, hi=DOMAIN_MARGIN, hi_open=True,
                        doc="fluid is deleted this far past the end of the floor (m), or "
                            "below its level past its end; 0 = 2h (a longer reach lets the "
                            "nappe over a short floor fall freely)"),
}


def upstream_reach(upstream, tank_length, reach_length, inflow_q, inflow_head, initial_head,
                   crest_height, dx, inflow_level=0.0, inflow_control="discharge",
                   reach_floor=0.0, initial_flow=False):
    """Check the upstream keys; return ``(length, inflow)``: the length (m) of the tank, or of
    the reach (whole multiple of ``dx``) with its :class:`~sphillway.open_boundaries.Inflow`
    (``None`` for a tank).  ``inflow_level`` (m above the crest, with ``inflow_q``) sets the
    buffer depth ``crest_height + inflow_level`` instead of the critical-flow head of
    ``inflow_q`` (which lies below the level of a real weir with a discharge coefficient
    under the ideal one, so that water would stand above the buffer and flow back over it).
    ``inflow_control = "level"`` holds the buffer surface at ``inflow_head`` (or
    ``initial_head``) above the crest and lets the discharge follow the flow
    (:class:`~sphillway.open_boundaries.Inflow`).  ``reach_floor`` (m) raises the reach's
    floor above the flume floor: the inflow then sees a weir ``crest_height - reach_floor``
    high (a shallower reach, fewer particles and no deep-water sloshing where the crest
    stands high above the flume floor, as on the group-2 spillways).  ``initial_flow`` is only
    checked here (it needs the inflow); :func:`hydraulic_layout` applies it."""
    if upstream == "tank":
        if not tank_length > 0:
            raise CaseError(f"geometry.tank_length = {tank_length:g} is out of range; "
                            f"with geometry.upstream = 'tank' it is required and must be > 0 (m)")
        for key, value in (("reach_length", reach_length), ("inflow_q", inflow_q),
                           ("inflow_head", inflow_head), ("inflow_level", inflow_level),
                           ("reach_floor", reach_floor)):
            if value != 0:
                raise CaseError(f"geometry.{key} = {value:g} needs geometry.upstream = "
                                f"'inflow' (it is 'tank'); leave it 0 for a tank")
        if inflow_control != "discharge":
            raise CaseError(f"geometry.inflow_control = {inflow_control!r} needs "
                            f"geometry.upstream = 'inflow' (it is 'tank')")
        if initial_flow:
            raise CaseError("geometry.initial_flow = true needs geometry.upstream = 'inflow' "
                            "(it is 'tank': the tank starts at rest)")
        return tank_length, None
    if inflow_q > 0 and inflow_head > 0:
        raise CaseError(f"give geometry.inflow_q or geometry.inflow_head, not both "
                        f"(got {inflow_q:g} m²/s and {inflow_head:g} m)")
    if inflow_control == "level" and (inflow_q > 0 or inflow_level > 0):
        raise CaseError("geometry.inflow_control = 'level' holds the level at inflow_head (or "
                        "initial_head) above the crest; leave geometry.inflow_q and "
                        "geometry.inflow_level 0")
    if inflow_level > 0 and not inflow_q > 0:
        raise CaseError(f"geometry.inflow_level = {inflow_level:g} needs geometry.inflow_q > 0 "
                        f"(with inflow_head the buffer depth is crest height + inflow_head)")
    if not 0.0 <= reach_floor <= crest_height - 3 * dx:
        raise CaseError(f"geometry.reach_floor = {reach_floor:g} is out of range; it must lie "
                        f"in [0, {crest_height - 3 * dx:g}] m (at least 3 particles.dx below "
                        f"the crest)")
    z_floor = reach_floor
    crest_height = crest_height - z_floor  # the weir height seen from the reach
    length = reach_length if reach_length > 0 else 2.0 * (crest_height + initial_head)
    n_col = int(math.floor(length / dx + 1e-9))
    if n_col < 10:
        raise CaseError(f"geometry.reach_length = {length:g} m must be at least 10 "
                        f"particles.dx = {10 * dx:g} m")
    head = 0.0 if inflow_q > 0 else (inflow_head or initial_head)
    if dx > (head or inflow_level or head_from_discharge(inflow_q, crest_height, GRAVITY)) / 3:
        raise CaseError(f"particles.dx = {dx:g} is too coarse for the inflow head above the "
                        f"crest (geometry.inflow_q / inflow_head): dx must be at most head/3")
    depth = crest_height + inflow_level if inflow_level > 0 else 0.0
    inflow = Inflow(x=-n_col * dx, z_bottom=z_floor, q=inflow_q, head=head, depth=depth,
                    crest_height=crest_height, key="geometry.inflow_q/inflow_head",
                    control=inflow_control)
    return n_col * dx, inflow


def tank_and_crest(tank_length, initial_head, crest_length, crest_height, upstream_corner,
                   corner_radius, dx, height_key, inflow=None):
    """Check the tank and crest sizes and return the wall vertices from the top of the tank's
    end wall (with an ``inflow``: from the upstream end of the floor, under the inflow
    buffer) to the downstream crest edge ``(crest_length, crest_height)`` (m).

    ``height_key`` names the crest height key in error messages.
    """
    if dx > initial_head / 3:
        raise CaseError(f"particles.dx = {dx:g} is too coarse for geometry.initial_head = "
                        f"{initial_head:g}: dx must be at most initial_head/3")
    wall_top = crest_height + 1.5 * initial_head
    if inflow is None:
        verts = [(-tank_length, wall_top), (-tank_length, 0.0), (0.0, 0.0)]
        face = crest_height
    else:
        verts = [(inflow.x - floor_beyond_buffer(dx), inflow.z_bottom), (0.0, inflow.z_bottom)]
        face = crest_height - inflow.z_bottom  # geometry.reach_floor raises the reach floor
    if upstream_corner == "round":
        r = corner_radius
        if not 0.0 < r < min(crest_length, face):
            raise CaseError(
                f"geometry.corner_radius = {r:g} must lie in (0, {min(crest_length, face):g})"
                f" m for upstream_corner = 'round' (below geometry.crest_length and the "
                f"upstream face, geometry.{height_key} less geometry.reach_floor)")
        n_arc = max(int(round(0.5 * math.pi * r / dx)), 2)  # chords of about dx
        phi = np.linspace(0.0, 0.5 * math.pi, n_arc + 1)
        verts += list(zip(r - r * np.cos(phi), crest_height - r + r * np.sin(phi)))
    else:
        verts.append((0.0, crest_height))
    verts.append((crest_length, crest_height))
    return verts


def hydraulic_layout(kind, verts, *, tank_length, initial_head, crest_length, crest_height,
                     dx, lattice, step_edges=(), chute_angle=0.0, h_s=0.0, l_s=0.0,
                     step_inclination=0.0, meta=None, inflow=None, dimensions=(),
                     outlet_reach=0.0, initial_flow=False) -> Layout:
    """The :class:`Layout` of a weir or spillway whose wall polyline is ``verts``: the tank
    (or, with an ``inflow``, the reach) ``-tank_length < x < 0`` filled to
    ``crest_height + initial_head`` (rows rounded to the nearest ``dx``, columns aligned on the
    weir's upstream face), at rest or, with an inflow and ``initial_flow``, moving at the
    inflow velocity, the hydraulic dict, a delete outflow past the open end and the
    dimensions of the check picture (``dimensions`` adds builder-specific ones)."""
    surface = crest_height + initial_head
    z_floor = 0.0 if inflow is None else inflow.z_bottom  # raised by geometry.reach_floor
    walls = np.array(verts, dtype=np.float64)
    n_col = int(np.floor(tank_length / dx + 1e-9))
    n_row = int(round((surface - z_floor) / dx))
    x, z, area = lattice_points(-n_col * dx, 0.0, z_floor, z_floor + n_row * dx, dx, lattice)
    z_low = float(walls[:, 1].min())
    x_end, z_end = float(walls[-1, 0]), float(walls[-1, 1])
    x_start = float(walls[0, 0])
    m = DOMAIN_MARGIN
    hydraulic = {
        "kind": kind,
        "crest": {"x_upstream": 0.0, "x_downstream": float(crest_length),
                  "z": float(crest_height)},
        "step_edges": [[float(a), float(b)] for a, b in step_edges],
        "chute_angle": float(chute_angle), "h_s": float(h_s), "l_s": float(l_s),
        "step_inclination": float(step_inclination),
        "bottom_z": float(z_floor),
        "upstream_x": -min(3.5 * initial_head, 0.5 * tank_length),
    }
    top = surface
    if inflow is not None:  # the inflow level may lie above the initial one
        head = inflow.head or ((inflow.depth - inflow.crest_height) if inflow.depth > 0 else
                               head_from_discharge(inflow.q, inflow.crest_height, GRAVITY))
        top = max(surface, crest_height + head)
    spec = OpenBoundarySpec(inflow=inflow, outflow=Outflow(x=x_end, z=z_end, mode="delete",
                                                              reach=outlet_reach),
                            start_moving=bool(initial_flow) and inflow is not None)
    off = 0.08 * (top - z_low)
    up = "reach" if inflow is not None else "tank"
    dims = [dimension((-n_col * dx if inflow is not None else -tank_length, z_low - off),
                      (0.0, z_low - off), f"{up} {tank_length:.3f} m", (0.0, -0.5 * off)),
            dimension((0.5 * crest_length, 0.0), (0.5 * crest_length, crest_height),
                      f"P = {crest_height:.3f} m", (0.0, 0.0)),
            *([dimension((-0.5 * tank_length, 0.0), (-0.5 * tank_length, z_floor),
                         f"reach floor {z_floor:.3f} m", (0.0, 0.0))] if z_floor > 0 else []),
            dimension((0.0, crest_height + off), (crest_length, crest_height + off),
                      f"crest {crest_length:.3f} m", (0.0, 0.5 * off)),
            dimension((-0.5 * off, crest_height), (-0.5 * off, surface),
                      f"H0 = {initial_head:.3f} m ", (-0.2 * off, 0.0), "right"),
            *dimensions]
    return Layout(x, z, [walls], area, still_water_level=surface, depth=surface,
                  height_scale=top - z_low,
                  domain=(x_start - m, x_end + m, z_low - m, max(float(walls[:, 1].max()), top) + m),
                  hydraulic=hydraulic,
                  meta=dict(meta or {}, x_end=x_end, z_low=z_low, dimensions=dims),
                  open_boundaries=spec)


def broad_crested_weir(tank_length, initial_head, weir_height, crest_length,
                       upstream_corner="sharp", corner_radius=0.0, downstream_length=1.0,
                       upstream="tank", reach_length=0.0, inflow_q=0.0, inflow_head=0.0,
                       inflow_level=0.0, inflow_control="discharge", outlet_reach=0.0,
                       reach_floor=0.0, initial_flow=False, *,
                       dx, lattice="cartesian") -> Layout:
    """A broad-crested weir ``weir_height`` high and ``crest_length`` long (m) with a sharp or
    round upstream corner, an upstream tank ``tank_length`` long filled at rest to
    ``initial_head`` above the crest (or an inflow reach, ``upstream = "inflow"``), and a
    floor ``downstream_length`` long past the weir (coordinates in the module docstring)."""
    length, inflow = upstream_reach(upstream, tank_length, reach_length, inflow_q, inflow_head,
                                    initial_head, weir_height, dx, inflow_level, inflow_control,
                                    reach_floor, initial_flow)
    verts = tank_and_crest(length, initial_head, crest_length, weir_height,
                           upstream_corner, corner_radius, dx, "weir_height", inflow)
    x_end = crest_length + downstream_length
    verts += [(crest_length, 0.0), (x_end, 0.0)]
    off = 0.08 * (weir_height + initial_head)
    dims = [dimension((crest_length, -off), (x_end, -off), f"downstream {downstream_length:.3f} m",
                      (0.0, -0.5 * off))]
    return hydraulic_layout("weir", verts, tank_length=length, initial_head=initial_head,
                            crest_length=crest_length, crest_height=weir_height, dx=dx,
                            lattice=lattice, inflow=inflow, dimensions=dims,
                            outlet_reach=outlet_reach, initial_flow=initial_flow)
