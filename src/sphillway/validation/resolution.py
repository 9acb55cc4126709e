"""How many particles a case puts across its flow, and what the validation runs read at that
resolution (``sphillway check``; docs/validation.md, "Resolution advice").

A weir or stepped-spillway case's discharge is known before it runs: the inflow's ``q``, or
broad-crested critical flow under its head (:func:`sphillway.open_boundaries.discharge_from_head`;
a draining tank's at its initial head, the largest it will pass).  From it follow the
critical depth on the crest, ``h_c = (q²/g)^(1/3)``, and on a stepped chute the depth at the
inception point of air entrainment, ``d_i/K_s = 0.28 F*^0.68`` (Meireles & Matos 2009).
Divided by the particle spacing they say how many particles carry the flow where the
designer's numbers are read.  :func:`resolution_advice` puts those counts beside the
validation runs that had about as many particles across (``data/resolution_evidence.csv``,
written by ``tools/make_resolution_evidence.py`` from the benchmark results): with fewer than
4.5 particles across ``d_i`` (dx = 0.01 and 0.0075 m on Meireles & Matos's spillway) every
run found the inception point 40-73 % too close to the crest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .. import hydraulics as hy
from ..datasets import read_table

__all__ = ["ExpectedFlow", "expected_flow", "read_evidence", "resolution_advice",
           "resolution_warnings", "EVIDENCE_BAND", "FEW_ACROSS_INCEPTION"]

#: a validation run counts as "about as many particles across" when its count lies within
#: this factor of the case's (either way)
EVIDENCE_BAND = 1.25

#: below this many particles across d_i ``resolution_advice`` warns: every validation run that
#: coarse (dx = 0.01 and 0.0075 m) found the inception point 40-73 % short on both depths
FEW_ACROSS_INCEPTION = 4.5


@dataclass(frozen=True)
class ExpectedFlow:
    """The flow a weir or spillway case is set up to pass, before it runs (SI units).

    ``q`` unit discharge (m²/s) and ``q_from`` where it came from; ``h_c`` critical depth
    (m) and ``n_crest = h_c/dx``; on a stepped chute ``d_i``, ``L_i`` (m) of Meireles &
    Matos (2009), ``n_inception = d_i/dx`` and the chute's length along the pseudo-bottom
    from the crest's edge to the toe, ``spillway_height / sin θ`` (m) (NaN on a weir)."""

    kind: str
    dx: float
    q: float
    q_from: str
    h_c: float
    n_crest: float
    d_i: float = math.nan
    L_i: float = math.nan
    n_inception: float = math.nan
    chute_length: float = math.nan


def expected_flow(case) -> ExpectedFlow | None:
    """:class:`ExpectedFlow` of a validated weir or stepped-spillway
    :class:`~sphillway.case.Case` (kinds ``weir``, ``stepped_spillway`` and their presets);
    ``None`` for the other kinds."""
    from ..open_boundaries import discharge_from_head

    g, dx = case.geometry, case.particles["dx"]
    # presets (hager_schwalt_1994, meireles_matos_2009, thesis:<id>) are kinds of their own
    # with the weir's or the spillway's keys
    if "spillway_height" in g:
        kind, height = "stepped_spillway", g["spillway_height"]
    elif "weir_height" in g:
        kind, height = "weir", g["weir_height"]
    else:
        return None
    gravity = case.physics["gravity"]
    if not gravity > 0:
        return None
    if g["upstream"] == "inflow" and g["inflow_q"] > 0:
        q, q_from = g["inflow_q"], "geometry.inflow_q"
    else:
        if g["upstream"] == "inflow":
            key = "inflow_head" if g["inflow_head"] > 0 else "initial_head"
            floor, how = g["reach_floor"], "critical flow"
        else:
            key, floor = "initial_head", 0.0
            how = "critical flow, the most the draining tank passes,"
        q = discharge_from_head(g[key], height - floor, gravity)
        q_from = f"ideal {how} under geometry.{key} = {g[key]:.4g} m"
    h_c = hy.critical_depth(q, gravity)
    flow = dict(kind=kind, dx=dx, q=q, q_from=q_from, h_c=h_c, n_crest=h_c / dx)
    if kind == "stepped_spillway":
        theta = math.atan(1.0 / g["slope_H"])
        d_i = float(hy.inception_depth_meireles_matos_2009(q, theta, g["step_height"], gravity))
        L_i = float(hy.inception_length_meireles_matos_2009(q, theta, g["step_height"], gravity))
        flow.update(d_i=d_i, L_i=L_i, n_inception=d_i / dx,
                    chute_length=g["spillway_height"] / math.sin(theta))
    return ExpectedFlow(**flow)


def read_evidence() -> list[dict]:
    """The validation runs of ``data/resolution_evidence.csv``: ``experiment``, ``session``
    and ``source`` as text, the other columns as floats (NaN where empty)."""
    return read_table("resolution_evidence.csv", text=("experiment", "source", "session"))


def _matching(rows, column, n):
    """The rows whose ``column`` lies within :data:`EVIDENCE_BAND` of ``n``; where none does
    but ``n`` lies inside the rows' range, the nearest row on either side."""
    rows = [r for r in rows if math.isfinite(r[column])]
    near = [r for r in rows if abs(math.log(r[column] / n)) <= math.log(EVIDENCE_BAND)]
    if near or not rows:
        return near
    below = [r for r in rows if r[column] < n]
    above = [r for r in rows if r[column] > n]
    if below and above:
        return [max(below, key=lambda r: r[column]), min(above, key=lambda r: r[column])]
    return []


def _percent(v):
    return f"{v:+.0f}" if abs(v) >= 9.95 else f"{v:+.1f}"


def _span(rows, column):
    """``lo ... hi %`` of a column over ``rows`` (one value if they agree to the digits
    shown; ``not read`` if none is finite)."""
    v = [r[column] for r in rows if math.isfinite(r[column])]
    if not v:
        return "not read"
    lo, hi = _percent(min(v)), _percent(max(v))
    return f"{lo} %" if lo == hi else f"{lo} ... {hi} %"


def _evidence_line(rows, column, n, what, readings, against):
    """One sentence: the runs with about ``n`` particles across ``what`` and their readings
    (``[(label, column), ...]``, errors against the data of ``against``), or where ``n``
    lies outside the runs."""
    counts = [r[column] for r in rows if math.isfinite(r[column])]
    if not counts:
        return "no validation run to compare with"
    match = _matching(rows, column, n)
    if not match:
        if n < min(counts):
            return (f"coarser than every validation run (the coarsest had {min(counts):.1f} "
                    f"particles across {what}): expect errors larger than theirs")
        return (f"finer than every validation run (the finest had {max(counts):.1f} "
                f"particles across {what})")
    c = [r[column] for r in match]
    spacings = sorted({r["dx_m"] for r in match}, reverse=True)
    count_text = (f"{min(c):.1f}" if f"{min(c):.1f}" == f"{max(c):.1f}"
                  else f"{min(c):.1f}-{max(c):.1f}")
    spans = [(label, _span(match, col)) for label, col in readings]
    body = ", ".join(f"{label} {span}" for label, span in spans if span != "not read")
    unread = [label for label, span in spans if span == "not read"]
    if unread:  # e.g. no inception point on the colour depth
        body += f" ({', '.join(unread)}: not read)" if body else f"no {', '.join(unread)}"
    return (f"{len(match)} validation run{'s' if len(match) > 1 else ''} with {count_text} "
            f"particles across {what} (dx = {', '.join(f'{s:g}' for s in spacings)} m) read "
            f"{body} against {against}")


def resolution_advice(case, evidence=None) -> list[str]:
    """Lines for ``sphillway check``: the particles a weir or spillway case puts across the
    crest's critical depth and the chute's inception depth (:func:`expected_flow`), each
    beside what the validation runs with about as many particles across read against the
    laboratory (``evidence``, default :func:`read_evidence`).  Empty for other kinds."""
    flow = expected_flow(case)
    if flow is None:
        return []
    rows = read_evidence() if evidence is None else evidence
    weir = [r for r in rows if r["experiment"] == "hager_schwalt_1994"]
    chute = [r for r in rows if r["experiment"] == "meireles_matos_2009"]
    lines = [f"resolution: q ~ {flow.q:.4g} m²/s ({flow.q_from}), h_c = {flow.h_c:.4g} m "
             f"on the crest: {flow.n_crest:.1f} particles across h_c"]
    if case.geometry["upstream"] == "tank":
        lines.append("  note: the runs quoted are steady ones fed through an inflow reach; the "
                     "study's draining tank at dx = 0.01 m passed 2-19 % less than the weir by "
                     "volume, depending on physics.still_water_level and coef_c "
                     "(docs/validation.md)")
    if flow.kind == "weir":
        lines.append("  crest: " + _evidence_line(
            weir, "n_crest", flow.n_crest, "h_c", [("the discharge", "crest_error_pct")],
            "Hager & Schwalt (1994)"))
        return lines
    lines.append("  crest: " + _evidence_line(
        chute, "n_crest", flow.n_crest, "h_c", [("the critical depth", "crest_error_pct")],
        "Meireles & Matos (2009)"))
    if flow.L_i > flow.chute_length:
        lines.append(f"  inception point (Meireles & Matos 2009 relation): L_i = {flow.L_i:.3g} m "
                     f"lies past the chute's {flow.chute_length:.3g} m: no inception point on "
                     f"it at this discharge")
        return lines
    lines.append(f"  inception point (Meireles & Matos 2009 relations): d_i = {flow.d_i:.4g} m "
                 f"at L_i = {flow.L_i:.3g} m: {flow.n_inception:.1f} particles across d_i")
    lines.append("  inception point: " + _evidence_line(
        chute, "n_inception", flow.n_inception, "d_i",
        [("L_i", "L_i_error_pct"), ("L_i on d_eq", "L_i_eq_error_pct"),
         ("d_i", "d_i_error_pct")], "Meireles & Matos (2009)"))
    warning = _inception_warning(flow, chute)
    if warning:
        lines.append("  " + warning)
    return lines


def _inception_warning(flow, chute) -> str:
    """The warning of a chute with fewer than :data:`FEW_ACROSS_INCEPTION` particles across
    ``d_i`` (quoting the validation runs ``chute`` that coarse), or ``""``."""
    coarse = [r for r in chute if r["n_inception"] < FEW_ACROSS_INCEPTION]
    if not (flow.n_inception < FEW_ACROSS_INCEPTION and flow.L_i <= flow.chute_length
            and coarse):
        return ""
    v = [r[c] for r in coarse for c in ("L_i_error_pct", "L_i_eq_error_pct")
         if math.isfinite(r[c])]
    return (f"warning: fewer than {FEW_ACROSS_INCEPTION:g} particles across d_i; "
            f"the {len(coarse)} validation runs that coarse read L_i {min(v):+.0f} "
            f"... {max(v):+.0f} % on either depth: the inception point comes far "
            f"too close to the crest (docs/validation.md)")


def resolution_warnings(case, evidence=None) -> list[str]:
    """The warnings of :func:`resolution_advice` alone (without its indent), for
    ``sphillway run`` to say before a run: empty unless a spillway's spacing puts fewer than
    :data:`FEW_ACROSS_INCEPTION` particles across its inception depth on the chute."""
    flow = expected_flow(case)
    if flow is None or flow.kind != "stepped_spillway":
        return []
    rows = read_evidence() if evidence is None else evidence
    warning = _inception_warning(flow, [r for r in rows
                                        if r["experiment"] == "meireles_matos_2009"])
    return [warning] if warning else []
