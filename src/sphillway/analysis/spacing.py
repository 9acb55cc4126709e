"""Particle spacing: how well the fluid particles keep their lattice (docs/numerics.md,
"The pairing instability").

On the initial Cartesian lattice every fluid particle's nearest fluid neighbour lies exactly
``dx`` away; particles scattered at random with the same number density would have a median
nearest-neighbour distance of ``sqrt(ln 2 / π) dx ≈ 0.47 dx`` (Poisson points in the plane).
The B-spline kernels at large neighbour numbers pull particles into pairs (the pairing
instability, Dehnen & Aly 2012), which shows as a median well below ``dx`` and a tail of
pairs closer than ``dx/2``; the Wendland kernels do not.

Works on anything with particle arrays ``x, z, kind``: a :class:`~sphillway.analysis.Frame`,
the dict of :func:`sphillway.read_frame`, or ``Simulation.particles`` during a run.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from scipy.spatial import cKDTree

from .frames import FLUID

__all__ = ["nearest_neighbour_distance", "lattice_order"]


def nearest_neighbour_distance(x, z):
    """Distance (m) from each point ``(x_i, z_i)`` to its nearest other point, by a k-d tree
    (O(N log N)).  One point: ``[inf]``; none: an empty array."""
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    if x.shape != z.shape or x.ndim != 1:
        raise ValueError(f"x and z must be 1-D arrays of one length, got {x.shape}, {z.shape}")
    if x.size < 2:
        return np.full(x.size, np.inf)
    xy = np.column_stack([x, z])
    return cKDTree(xy).query(xy, k=2)[0][:, 1]


def _fluid_xz(particles):
    def field(name):
        return np.asarray(particles[name] if isinstance(particles, Mapping)
                          else getattr(particles, name))
    fluid = field("kind") == FLUID
    return field("x")[fluid], field("z")[fluid]


def lattice_order(particles, dx, pair_below=0.5):
    """Nearest-fluid-neighbour statistics of the fluid particles of ``particles`` (a frame,
    the dict of ``read_frame`` or ``Simulation.particles``), in units of the particle
    spacing ``dx`` (m).

    Returns a dict: ``distance`` (every fluid particle's nearest fluid neighbour / dx),
    ``median``, ``p10`` (10th percentile), ``min`` and ``paired_fraction`` (the fraction
    closer than ``pair_below`` dx).  1 / 1 / 0 on an intact lattice; about 0.47 median for
    particles at random."""
    if not dx > 0:
        raise ValueError(f"dx must be > 0 m, got {dx}")
    x, z = _fluid_xz(particles)
    if x.size < 2:
        raise ValueError(f"lattice_order needs at least 2 fluid particles, got {x.size}")
    d = nearest_neighbour_distance(x, z) / dx
    return {"distance": d, "median": float(np.median(d)), "p10": float(np.percentile(d, 10)),
            "min": float(d.min()), "paired_fraction": float((d < pair_below).mean())}
