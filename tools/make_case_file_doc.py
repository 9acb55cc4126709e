"""Regenerate docs/case_file.md from the case schema.

    PYTHONPATH=src python3 tools/make_case_file_doc.py          # rewrite docs/case_file.md
    PYTHONPATH=src python3 tools/make_case_file_doc.py --check  # exit 1 if it is out of date

Every table comes from ``sphillway.case.SCHEMA`` (the fixed sections) and
``sphillway.geometry.GEOMETRY_KINDS`` (one ``[geometry]`` table per case kind; presets take
the weir or stepped-spillway keys with the study's values as defaults, so they are not listed).
"""

from __future__ import annotations

import sys
from pathlib import Path

from sphillway.case import SCHEMA
from sphillway.geometry import GEOMETRY_KINDS
from sphillway.geometry.presets import PRESETS

DOC = Path(__file__).resolve().parents[1] / "docs" / "case_file.md"

HEADER = """# Case file reference

TOML, SI units. Unknown keys are errors; every value is checked before any computation.
Generated from `sphillway.case.SCHEMA` and `sphillway.geometry.GEOMETRY_KINDS` by
`tools/make_case_file_doc.py`.
"""

GEOMETRY_INTRO = """## [geometry]

Keys depend on `case.kind`. Presets (`hager_schwalt_1994`, `meireles_matos_2009`, `thesis:<id>`) take the stepped-spillway or weir keys with the study's values as defaults.
"""


def _default(key) -> str:
    if key.default is None:
        return "required"
    if isinstance(key.default, bool):
        return "true" if key.default else "false"
    return repr(key.default)


def _table(schema) -> str:
    rows = ["| key | default | allowed | meaning |", "|---|---|---|---|"]
    for name, key in schema.items():
        rows.append(f"| `{name}` | {_default(key)} | {key.describe()} | {key.doc} |")
    return "\n".join(rows) + "\n"


def render() -> str:
    parts = [HEADER]
    for section in ("case", "particles", "physics", "run", "output"):
        parts.append(f"## [{section}]\n\n{_table(SCHEMA[section])}")
    parts.append(GEOMETRY_INTRO)
    for kind, gk in GEOMETRY_KINDS.items():
        if kind in PRESETS:
            continue
        parts.append(f'### kind = "{kind}"\n\n{_table(gk.schema)}')
    return "\n".join(parts) + "\n"


def main(argv) -> int:
    text = render()
    if "--check" in argv:
        if DOC.read_text() != text:
            print(f"{DOC} is out of date: run tools/make_case_file_doc.py", file=sys.stderr)
            return 1
        return 0
    DOC.write_text(text)
    print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
