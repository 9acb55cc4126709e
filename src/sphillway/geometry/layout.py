"""What a geometry builder hands to the solver: fluid points, wall polylines and the levels
the solver needs (still-water level for the repulsive-wall ε(z), depth scale for c0)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Layout", "dimension"]


def dimension(start, end, label, text_offset=(0.0, 0.0), align="center") -> dict:
    """A dimension line for the check picture: from ``start`` to ``end`` (``(x, z)``, m), with
    ``label``; the label sits at the midpoint moved by ``text_offset`` (m), aligned
    ``"center"``, ``"left"`` or ``"right"`` there."""
    return {"start": (float(start[0]), float(start[1])), "end": (float(end[0]), float(end[1])),
            "label": str(label), "offset": (float(text_offset[0]), float(text_offset[1])),
            "align": align}


@dataclass
class Layout:
    """A case turned into geometry (all lengths in m, ``z`` up).

    fluid_x, fluid_z
        initial fluid particle positions.
    walls
        wall polylines, each an ``(n, 2)`` array of vertices ordered so that the fluid lies on
        the *left* when walking along it (the left normal points into the fluid).
    particle_volume
        area per fluid particle (m²), ``dx²`` on a Cartesian lattice.
    still_water_level
        elevation of the initial free surface (m); initial pressure is hydrostatic below it and
        the repulsive wall force uses it as its reference level.
    depth
        water depth ``h0`` below the still-water level (m) for the repulsive wall ε(z).
    height_scale
        ``H_max`` in ``c0 = coef_c sqrt(g H_max)`` (m): the largest fall or depth of the case.
    domain
        ``(xmin, xmax, zmin, zmax)``: fluid leaving this box has left the computation.
    hydraulic
        JSON-ready description of the hydraulic features for the analysis (``None`` for tanks).
    open_boundaries
        :class:`~sphillway.open_boundaries.OpenBoundarySpec` (inflow / outflow) or ``None``.
    meta
        builder extras; ``meta["dimensions"]`` lists the dimensions drawn on the
        ``sphillway check`` picture (see :func:`dimension`).
    """

    fluid_x: np.ndarray
    fluid_z: np.ndarray
    walls: list
    particle_volume: float
    still_water_level: float
    depth: float
    height_scale: float
    domain: tuple
    hydraulic: dict | None = None
    meta: dict = field(default_factory=dict)
    open_boundaries: object = None

    @property
    def n_fluid(self) -> int:
        return int(self.fluid_x.shape[0])
