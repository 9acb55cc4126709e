"""Geometry builders: a case description becomes a :class:`~sphillway.geometry.Layout`.

Each case kind registers a builder and the schema of its ``[geometry]`` keys in
:data:`GEOMETRY_KINDS`; :func:`build_layout` validates and calls it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..case import CaseError, Key
from .channel import CHANNEL_SCHEMA, channel
from .fill import fill_polygon, lattice_points
from .layout import Layout, dimension
from .presets import PRESETS
from .spillway import SPILLWAY_SCHEMA, stepped_spillway
from .tanks import dam_break, still_tank
from .walls import (dynamic_wall_rows, mdbc_wall_rows, offset_polyline, repulsive_row,
                    repulsive_wall, sample_polyline)
from .weir import WEIR_SCHEMA, broad_crested_weir

__all__ = ["Layout", "GEOMETRY_KINDS", "GeometryKind", "geometry_schema", "build_layout",
           "still_tank", "dam_break", "sample_polyline", "offset_polyline", "repulsive_wall",
           "repulsive_row", "dynamic_wall_rows", "mdbc_wall_rows", "fill_polygon",
           "lattice_points", "broad_crested_weir", "stepped_spillway", "channel", "dimension",
           "PRESETS"]

_POS = dict(lo=0.0, lo_open=True)


@dataclass(frozen=True)
class GeometryKind:
    """A case kind: its builder ``builder(dx=, lattice=, **geometry) -> Layout`` and the
    schema of its ``[geometry]`` section."""

    builder: Callable[..., Layout]
    schema: dict


GEOMETRY_KINDS: dict[str, GeometryKind] = {
    "still_tank": GeometryKind(still_tank, {
        "length": Key(1.0, float, **_POS, doc="tank length (m)"),
        "depth": Key(0.5, float, **_POS, doc="water depth (m)"),
        "height": Key(0.7, float, **_POS, doc="tank wall height (m)"),
    }),
    "dam_break": GeometryKind(dam_break, {
        "column_width": Key(0.146, float, **_POS, doc="water column width L (m)"),
        "column_height": Key(0.292, float, **_POS, doc="water column height (m)"),
        "tank_length": Key(0.584, float, **_POS, doc="tank length (m)"),
        "tank_height": Key(0.438, float, **_POS, doc="tank wall height (m)"),
    }),
    "channel": GeometryKind(channel, CHANNEL_SCHEMA),
    "weir": GeometryKind(broad_crested_weir, WEIR_SCHEMA),
    "stepped_spillway": GeometryKind(stepped_spillway, SPILLWAY_SCHEMA),
    **{name: GeometryKind(builder, schema) for name, (builder, schema) in PRESETS.items()},
}


def geometry_schema(kind: str) -> dict:
    try:
        return GEOMETRY_KINDS[kind].schema
    except KeyError:
        raise CaseError(
            f"case.kind = {kind!r} is not a known case kind; allowed: "
            f"{', '.join(GEOMETRY_KINDS)}"
        ) from None


def build_layout(case) -> Layout:
    """Build the layout of a validated :class:`~sphillway.case.Case`."""
    gk = GEOMETRY_KINDS[case.kind]
    layout = gk.builder(dx=case.particles["dx"], lattice=case.particles["lattice"],
                        **case.geometry)
    if layout.n_fluid == 0:
        raise CaseError(f"particles.dx = {case.particles['dx']} leaves no fluid particle in "
                        f"the {case.kind} geometry; use a smaller dx")
    return layout
