"""Tank cases: water at rest in a rectangular tank, and the Koshizuka & Oka dam break.

Coordinates: origin at the inner bottom-left corner of the tank, ``x`` to the right, ``z`` up;
walls are the tank's inner faces.
"""

from __future__ import annotations

import numpy as np

from .fill import lattice_points
from .layout import Layout, dimension

__all__ = ["still_tank", "dam_break"]


def _tank_walls(length, height):
    # left wall downwards, floor, right wall upwards: the fluid is on the left of each
    return [np.array([[0.0, height], [0.0, 0.0], [length, 0.0], [length, height]])]


def still_tank(length, depth, height, dx, lattice="cartesian") -> Layout:
    """Water ``depth`` (m) deep at rest in a tank ``length`` x ``height`` (m)."""
    x, z, area = lattice_points(0.0, length, 0.0, depth, dx, lattice)
    margin = 0.5 * height
    off = 0.06 * max(length, height)
    dims = [dimension((0.0, -off), (length, -off), f"length {length:.3f} m", (0.0, -0.6 * off)),
            dimension((length + off, 0.0), (length + off, depth), f" depth {depth:.3f} m",
                      (0.1 * off, 0.0), "left"),
            dimension((-off, 0.0), (-off, height), f"height {height:.3f} m ", (-0.1 * off, 0.0),
                      "right")]
    return Layout(x, z, _tank_walls(length, height), area, still_water_level=depth,
                  depth=depth, height_scale=depth,
                  domain=(-margin, length + margin, -margin, height + margin),
                  meta={"dimensions": dims})


def dam_break(column_width, column_height, tank_length, tank_height, dx,
              lattice="cartesian") -> Layout:
    """A water column ``column_width`` x ``column_height`` (m) against the left wall of a tank
    ``tank_length`` x ``tank_height`` (m), released at t = 0 (Koshizuka & Oka 1996:
    width L = 0.146 m, height 2L, tank 4L)."""
    x, z, area = lattice_points(0.0, column_width, 0.0, column_height, dx, lattice)
    margin = 0.5 * tank_height
    off = 0.06 * max(tank_length, tank_height)
    dims = [dimension((0.0, column_height + off), (column_width, column_height + off),
                      f"column {column_width:.3f} m", (0.0, 0.6 * off)),
            dimension((column_width + off, 0.0), (column_width + off, column_height),
                      f" {column_height:.3f} m", (0.1 * off, 0.0), "left"),
            dimension((0.0, -off), (tank_length, -off), f"tank {tank_length:.3f} m",
                      (0.0, -0.6 * off)),
            dimension((tank_length + off, 0.0), (tank_length + off, tank_height),
                      f" {tank_height:.3f} m", (0.1 * off, 0.0), "left")]
    return Layout(x, z, _tank_walls(tank_length, tank_height), area,
                  still_water_level=column_height, depth=column_height,
                  height_scale=column_height,
                  domain=(-margin, tank_length + margin, -margin, tank_height + margin),
                  meta={"dimensions": dims})
