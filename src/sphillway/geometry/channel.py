"""Straight horizontal channel (flume) with an inflow at the left and an open outlet at the
right (issue 4, open boundaries; :mod:`sphillway.open_boundaries`).

Coordinates (m): origin at the inlet line on the floor, ``x`` downstream, ``z`` up; floor
``z = 0``.  The inflow buffer lies upstream of the inlet line ``x = 0``; the fluid fills
``0 < x < length`` to the inflow depth (rounded to whole rows of ``dx``), moving at the inflow
velocity (``initial_flow = true``) or at rest.  The outlet line is ``x = length``:

* ``outlet = "buffer"``: a zero-gradient outflow buffer downstream of it, the floor continuing
  under it (a subcritical channel keeps its depth);
* ``outlet = "overfall"``: the floor ends at ``x = length`` and the water falls off it
  (free overfall: the flow turns critical at the brink), particles deleted ``2h`` past it.

The walls are the floor only (one polyline, walked downstream so that the fluid is on its
left); the channel is free-slip as far as the wall model is.
"""

from __future__ import annotations

import math

import numpy as np

from ..case import CaseError, Key
from ..constants import GRAVITY
from ..open_boundaries import (Inflow, OpenBoundarySpec, Outflow, discharge_from_head,
                               floor_beyond_buffer)
from .fill import lattice_points
from .layout import Layout, dimension

__all__ = ["channel", "CHANNEL_SCHEMA", "CHANNEL_OUTLETS"]

CHANNEL_OUTLETS = ("buffer", "overfall")
_POS = dict(lo=0.0, lo_open=True)
#: margin (m) of the domain box around the channel
_MARGIN = 0.5

CHANNEL_SCHEMA = {
    "length": Key(1.0, float, **_POS, doc="channel length, inlet line to outlet line (m)"),
    "depth": Key(0.1, float, **_POS,
                 doc="inflow and initial depth (m), rounded to whole rows of dx"),
    "q": Key(0.03, float, lo=0.0,
             doc="inflow unit discharge q (m²/s); replaced by head when head > 0"),
    "head": Key(0.0, float, lo=0.0,
                doc="alternative to q and depth: depth = head, q = sqrt(g) (2/3 head)^1.5 "
                    "(m); 0 = use q and depth"),
    "outlet": Key("buffer", str, choices=CHANNEL_OUTLETS,
                  doc="zero-gradient outflow buffer, or free overfall at the end of the floor"),
    "initial_flow": Key(True, bool,
                        doc="start with the fluid moving at the inflow velocity (else at rest)"),
}


def channel(length=1.0, depth=0.1, q=0.03, head=0.0, outlet="buffer", initial_flow=True, *,
            dx, lattice="cartesian") -> Layout:
    """A horizontal channel ``length`` (m) long fed by an inflow of unit discharge ``q``
    (m²/s) at ``depth`` (m), or by a ``head`` (m); coordinates in the module docstring."""
    defaults = CHANNEL_SCHEMA
    if head > 0:
        for key, value in (("q", q), ("depth", depth)):
            if value != defaults[key].default:
                raise CaseError(f"geometry.{key} = {value:g} cannot be combined with "
                                f"geometry.head = {head:g}: the head sets both q and depth")
        depth, q = head, 0.0
    elif not q > 0:
        raise CaseError(f"geometry.q = {q:g} is out of range; the unit discharge must be > 0 "
                        f"(m²/s), or give geometry.head > 0")
    rows = int(round(depth / dx))
    if rows < 3:
        raise CaseError(f"particles.dx = {dx:g} is too coarse for the channel depth "
                        f"{depth:g} m (geometry.{'head' if head > 0 else 'depth'}): dx must be "
                        f"at most depth/3")
    n_col = int(math.floor(length / dx + 1e-9))
    if n_col < 10:
        raise CaseError(f"geometry.length = {length:g} must be at least 10 particles.dx "
                        f"= {10 * dx:g} m")
    surface = rows * dx
    x, z, area = lattice_points(0.0, n_col * dx, 0.0, surface, dx, lattice)
    x_out = n_col * dx
    reach = floor_beyond_buffer(dx)
    x_end = x_out + reach if outlet == "buffer" else x_out
    floor = np.array([[-reach, 0.0], [x_end, 0.0]])
    inflow = Inflow(x=0.0, z_bottom=0.0, q=q, depth=surface if head == 0 else 0.0, head=head,
                    key="geometry")
    spec = OpenBoundarySpec(inflow=inflow,
                            outflow=Outflow(x=x_out, z=0.0,
                                            mode="buffer" if outlet == "buffer" else "delete"),
                            start_moving=bool(initial_flow))
    q_est = q if q > 0 else discharge_from_head(head, 0.0, GRAVITY)
    off = 0.25 * surface
    dims = [dimension((0.0, -off), (x_out, -off), f"L = {x_out:.3f} m", (0.0, -0.4 * off)),
            dimension((x_out + 0.5 * off, 0.0), (x_out + 0.5 * off, surface),
                      f" d = {surface:.3f} m", (0.1 * off, 0.0), "left")]
    return Layout(x, z, [floor], area, still_water_level=surface, depth=surface,
                  height_scale=surface,
                  domain=(-reach - _MARGIN, x_end + reach + _MARGIN, -_MARGIN,
                          surface + _MARGIN),
                  meta={"x_end": float(x_end), "z_low": 0.0, "dimensions": dims,
                        "q_nominal": float(q_est)},
                  open_boundaries=spec)
