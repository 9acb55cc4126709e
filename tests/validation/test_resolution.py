"""Resolution advice of ``sphillway check``: the expected flow of a case, the particles across
it, and the validation runs quoted beside them (no simulation runs here)."""

import importlib.util
import math
from pathlib import Path

import pytest

import sphillway
from sphillway.cli import main
from sphillway.open_boundaries import discharge_from_head
from sphillway.validation import meireles_matos as mm
from sphillway.validation import resolution as rs
from sphillway.validation.common import read_data

G = 9.81
ROOT = Path(__file__).resolve().parents[2]


def spillway(dx, **geometry):
    raw = {"case": {"kind": "meireles_matos_2009"}, "particles": {"dx": dx},
           "run": {"t_end": 1.0}, "geometry": geometry}
    return sphillway.Case.from_dict(raw)


def test_expected_flow_reproduces_the_published_inception_point():
    """With the inflow's discharge given, q is that discharge, h_c = (q²/g)^(1/3), and d_i,
    L_i are Meireles & Matos's relations: their table (data/meireles_matos_2009.csv, the
    relations at the measured discharges) to its printed digits (1 %: L_i 0.888 against the
    table's 0.884 m at 1.74)."""
    for row in read_data("meireles_matos_2009.csv"):
        flow = rs.expected_flow(spillway(0.01, upstream="inflow", inflow_q=row["q_exp_m2s"]))
        assert flow.kind == "stepped_spillway" and flow.q == row["q_exp_m2s"]
        assert flow.q_from == "geometry.inflow_q"
        assert flow.h_c == pytest.approx((row["q_exp_m2s"] ** 2 / G) ** (1 / 3), rel=1e-12)
        assert flow.d_i == pytest.approx(row["d_i_exp_m"], rel=1e-2)
        assert flow.L_i == pytest.approx(row["L_i_exp_m"], rel=1e-2)
        assert flow.n_inception == pytest.approx(flow.d_i / 0.01, rel=1e-12)
        assert flow.n_crest == pytest.approx(flow.h_c / 0.01, rel=1e-12)


def test_expected_flow_from_a_head_is_ideal_critical_flow():
    """With a head instead of a discharge (an inflow held at a level, or a tank at its initial
    fill) q solves q = sqrt(g) (2/3 H_o)^1.5, H_o = head + V²/2g, V = q/(P - floor + head)."""
    for geometry, head, depth in (
            ({"upstream": "inflow", "inflow_control": "level", "inflow_head": 0.12}, 0.12, 0.62),
            ({"upstream": "inflow", "inflow_control": "level", "initial_head": 0.1,
              "reach_floor": 0.2}, 0.1, 0.4),
            ({}, 0.175, 0.675)):  # the preset's tank, filled 0.175 m above the 0.5 m crest
        flow = rs.expected_flow(spillway(0.01, **geometry))
        H_o = head + (flow.q / depth) ** 2 / (2 * G)
        assert flow.q == pytest.approx(math.sqrt(G) * (2 / 3 * H_o) ** 1.5, rel=1e-9)
        assert flow.q == pytest.approx(discharge_from_head(head, depth - head), rel=1e-12)
        assert "ideal critical flow" in flow.q_from


def test_expected_flow_of_other_kinds_is_none():
    case = sphillway.Case.from_dict({"case": {"kind": "still_tank"}, "particles": {"dx": 0.02},
                                     "run": {"t_end": 0.1}})
    assert rs.expected_flow(case) is None and rs.resolution_advice(case) == []


def evidence(*counts, column="n_inception"):
    return [{"experiment": "meireles_matos_2009", "dx_m": 0.01, "n_crest": math.nan,
             "n_inception": math.nan, column: n, "L_i_error_pct": -1.0 - i,
             "L_i_eq_error_pct": math.nan, "d_i_error_pct": 1.0, "crest_error_pct": -1.0}
            for i, n in enumerate(counts)]


def test_matching_takes_the_band_or_the_neighbours_either_side():
    """Rows within a factor 1.25 of the count; in a gap of the evidence the nearest row below
    and above; outside the evidence none."""
    rows = evidence(2.0, 2.4, 3.0, 8.0, 10.0)
    assert [r["n_inception"] for r in rs._matching(rows, "n_inception", 2.3)] == [2.0, 2.4]
    assert [r["n_inception"] for r in rs._matching(rows, "n_inception", 5.0)] == [3.0, 8.0]
    assert rs._matching(rows, "n_inception", 1.0) == []
    assert rs._matching(rows, "n_inception", 20.0) == []
    line = rs._evidence_line(rows, "n_inception", 2.3, "d_i", [("L_i", "L_i_error_pct")], "X")
    assert line == ("2 validation runs with 2.0-2.4 particles across d_i (dx = 0.01 m) read "
                    "L_i -2.0 ... -1.0 % against X")
    assert rs._evidence_line(rows, "n_inception", 1.0, "d_i", [], "X").startswith(
        "coarser than every validation run (the coarsest had 2.0")
    assert rs._evidence_line(rows, "n_inception", 20.0, "d_i", [], "X").startswith(
        "finer than every validation run (the finest had 10.0")


def test_advice_at_dx_001_quotes_the_coarse_runs_and_warns():
    """At dx = 0.01 m and h_c/h_s = 1.74 the case has 3.3 particles across d_i: the advice
    quotes the span of L_i over the evidence rows within a factor 1.25 of that count (by
    brute force here) and warns, because every run under 4.5 particles read L_i short."""
    case = mm.spillway_case(0.0804, 0.01, control="discharge")
    flow = rs.expected_flow(case)
    rows = [r for r in rs.read_evidence() if r["experiment"] == "meireles_matos_2009"]
    near = [r for r in rows if 1 / 1.25 <= r["n_inception"] / flow.n_inception <= 1.25]
    assert len(near) >= 4 and {r["dx_m"] for r in near} <= {0.01, 0.0075}
    lo = min(r["L_i_error_pct"] for r in near)
    hi = max(r["L_i_error_pct"] for r in near)
    lines = rs.resolution_advice(case)
    text = "\n".join(lines)
    assert f"{flow.n_inception:.1f} particles across d_i" in text
    assert f"read L_i {lo:+.0f} ... {hi:+.0f} %" in text
    assert lines[-1].startswith("  warning: fewer than 4.5 particles across d_i")
    coarse = [r for r in rows if r["n_inception"] < 4.5]
    assert all(r["L_i_error_pct"] < -35 and r["L_i_eq_error_pct"] < -35 for r in coarse)
    # finer: no warning
    assert "warning" not in "\n".join(rs.resolution_advice(
        mm.spillway_case(0.0804, 0.003, control="discharge")))


def test_evidence_is_what_the_tool_writes_from_the_benchmark_results():
    """data/resolution_evidence.csv holds the benchmark CSVs' numbers as the tool reduces them
    (to its four significant digits): rerun the tool after adding a result file."""
    spec = importlib.util.spec_from_file_location(
        "make_resolution_evidence", ROOT / "tools" / "make_resolution_evidence.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    fresh = []
    for name, session in tool.SPILLWAY:
        if (tool.RESULTS / name).exists():
            fresh += list(tool.spillway_rows(name, session))
    for name, session in tool.WEIR:
        fresh += list(tool.weir_rows(name, session))
    stored = rs.read_evidence()
    assert len(stored) == len(fresh)
    for a, b in zip(stored, fresh):
        assert a["source"] == b["source"] and a["experiment"] == b["experiment"]
        for col in ("dx_m", "n_crest", "n_inception", "crest_error_pct", "L_i_error_pct",
                    "L_i_eq_error_pct", "d_i_error_pct"):
            if math.isnan(b[col]):
                assert math.isnan(a[col]), col
            else:
                assert a[col] == pytest.approx(b[col], rel=1e-3, abs=1e-3), col


def test_check_prints_the_advice(tmp_path, capsys):
    toml = tmp_path / "spillway.toml"
    toml.write_text('[case]\nkind = "meireles_matos_2009"\n[geometry]\nupstream = "inflow"\n'
                    'inflow_q = 0.0804\n[particles]\ndx = 0.01\n[run]\nt_end = 1.0\n')
    assert main(["check", str(toml), "--png", str(tmp_path / "c.png")]) == 0
    out = capsys.readouterr().out
    assert "resolution: q ~ 0.0804 m²/s (geometry.inflow_q)" in out
    assert "3.2 particles across d_i" in out and "warning: fewer than 4.5" in out


def test_an_inception_point_past_the_toe_is_said_so():
    """A thesis case at its initial head passes q ~ 0.52 m²/s, whose L_i by Meireles & Matos
    (4.9 m) lies past its 1.08 m high 1V:2H chute (1.08 / sin 26.57° = 2.41 m): no particle
    count across d_i is quoted."""
    case = sphillway.Case.from_dict({"case": {"kind": "thesis:G1-H06-2.0"},
                                     "particles": {"dx": 0.01}, "run": {"t_end": 1.0}})
    flow = rs.expected_flow(case)
    assert flow.chute_length == pytest.approx(1.08 / math.sin(math.atan(0.5)), rel=1e-12)
    assert flow.L_i > flow.chute_length
    lines = rs.resolution_advice(case)
    assert "lies past the chute's 2.41 m" in lines[-1]
    assert not any("particles across d_i" in line for line in lines)
    assert any(line.startswith("  note: the runs quoted are steady") for line in lines)


def test_run_says_the_warning_before_it_runs(tmp_path, capsys, monkeypatch):
    """``sphillway run`` logs the advice's warning (not the rest) to stderr before the run;
    ``-q`` keeps it quiet.  The run itself is replaced by a no-op here."""
    toml = tmp_path / "spillway.toml"
    toml.write_text('[case]\nkind = "meireles_matos_2009"\n[geometry]\nupstream = "inflow"\n'
                    'inflow_q = 0.0804\n[particles]\ndx = 0.01\n[run]\nt_end = 1.0\n')
    monkeypatch.setattr(sphillway.Simulation, "run", lambda self, **kw: None)
    assert main(["run", str(toml), "-o", str(tmp_path / "o.h5")]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("warning: fewer than 4.5 particles across d_i")
    assert not any(line.startswith("resolution:") for line in err)
    assert main(["run", str(toml), "-o", str(tmp_path / "o.h5"), "-q"]) == 0
    assert "warning" not in capsys.readouterr().err
