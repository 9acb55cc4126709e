"""The package's copies of the published data (``sphillway/data/*.csv``), read in one place.

Each file starts with ``#`` lines naming its source; the rest is a CSV table with a header
row.  Hager & Schwalt (1994), Meireles & Matos (2009), the 2013 study's 26 cases and
cavitation table (SPEC §5), and the resolution evidence of the validation runs
(:mod:`sphillway.validation.resolution`).
"""

from __future__ import annotations

import csv
import math
from importlib import resources

__all__ = ["read_table"]


def read_table(name, text=(), ints=()) -> list[dict]:
    """The rows of ``data/<name>`` as dicts: the columns named in ``text`` as strings, those
    in ``ints`` as ints, every other as a float (an empty cell as NaN).  The ``#`` lines
    (the source note) are skipped."""
    raw = resources.files("sphillway").joinpath(f"data/{name}").read_text()
    rows = csv.DictReader(line for line in raw.splitlines() if not line.startswith("#"))

    def value(key, v):
        if key in text:
            return v
        if key in ints:
            return int(v)
        return float(v) if v != "" else math.nan

    return [{k: value(k, v) for k, v in row.items()} for row in rows]
