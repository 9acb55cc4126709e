"""Laboratory geometries as case kinds (SPEC §2): the builders of :mod:`.weir` and
:mod:`.spillway` with the dimensions of a study as the ``[geometry]`` defaults.  Every key can
still be overridden in the case file (e.g. a shorter ``tank_length``).

* ``hager_schwalt_1994``: broad-crested weir 0.401 m high, 0.5 m long, sharp upstream edge,
  tank 4.82 m filled to 0.375 m above the crest.
* ``meireles_matos_2009``: weir 0.5 m high and long with a round upstream corner, ten steps
  0.05 m x 0.10 m (1V:2H), tank 7.5 m filled to 0.175 m above the crest.
* ``thesis:<id>``: the 26 cases of ``data/thesis_cases.csv`` (group 1: crest 0.5 m, height
  1.08 m, initial head 0.45 m; group 2: crest 1.2 m, height 1.2 m, initial head 1.0 m).

Not given by the sources, chosen here: the radius of the round corner
(:data:`ROUND_CORNER_RADIUS`), the thesis tank length (:data:`THESIS_TANK_LENGTH`) and the
corner of the thesis crests (round, as in Meireles & Matos), the downstream floor / apron.
"""

from __future__ import annotations

import dataclasses

from ..datasets import read_table
from .spillway import SPILLWAY_SCHEMA, stepped_spillway
from .weir import WEIR_SCHEMA, broad_crested_weir

__all__ = ["PRESETS", "thesis_cases", "preset_schema", "ROUND_CORNER_RADIUS",
           "THESIS_TANK_LENGTH", "THESIS_GROUPS"]

#: radius (m) of the "semicircular" upstream crest corner (not stated in SPEC: assumed).  It
#: sets where the crest flow turns critical (about 0.15 m past the nose's end at
#: h_c/h_s = 1.27), so the crest's critical-depth reading depends on it: -5.1, -4.8 and -1.6 %
#: at 0.02, 0.05 and 0.1 m (dx = 0.01 m; docs/validation.md, "The radius of the crest corner")
ROUND_CORNER_RADIUS = 0.05
#: upstream tank length (m) of the thesis cases (not in the CSV: assumed, as Meireles & Matos)
THESIS_TANK_LENGTH = 7.5
#: group -> (crest_length, spillway_height, initial_head) (m)
THESIS_GROUPS = {1: (0.5, 1.08, 0.45), 2: (1.2, 1.2, 1.0)}


def preset_schema(schema: dict, **defaults) -> dict:
    """``schema`` with the given keys' defaults replaced by preset values."""
    unknown = set(defaults) - set(schema)
    if unknown:
        raise KeyError(f"preset keys not in the schema: {sorted(unknown)}")
    return {k: dataclasses.replace(key, default=defaults[k]) if k in defaults else key
            for k, key in schema.items()}


def thesis_cases() -> list[dict]:
    """The rows of ``data/thesis_cases.csv`` as dicts (numbers converted)."""
    return read_table("thesis_cases.csv", text=("id", "step_shape"), ints=("group", "n_steps"))


def _thesis_geometry(row) -> dict:
    crest, height, head = THESIS_GROUPS[row["group"]]
    assert (crest, height) == (row["crest_length_m"], row["spillway_height_m"]), row["id"]
    return dict(tank_length=THESIS_TANK_LENGTH, initial_head=head, crest_length=crest,
                spillway_height=height, slope_H=row["slope_H"], step_height=row["h_s_m"],
                step_shape=row["step_shape"], incl_H=row["incl_H"], upstream_corner="round",
                corner_radius=ROUND_CORNER_RADIUS)


#: preset name -> (builder, schema with the preset's defaults)
PRESETS = {
    "hager_schwalt_1994": (broad_crested_weir, preset_schema(
        WEIR_SCHEMA, tank_length=4.82, initial_head=0.375, weir_height=0.401,
        crest_length=0.5, upstream_corner="sharp")),
    "meireles_matos_2009": (stepped_spillway, preset_schema(
        SPILLWAY_SCHEMA, tank_length=7.5, initial_head=0.175, crest_length=0.5,
        spillway_height=0.5, slope_H=2.0, step_height=0.05, upstream_corner="round",
        corner_radius=ROUND_CORNER_RADIUS)),
    **{f"thesis:{row['id']}": (stepped_spillway,
                               preset_schema(SPILLWAY_SCHEMA, **_thesis_geometry(row)))
       for row in thesis_cases()},
}
