"""The 2013 study's draining-tank spillway set-up (``meireles_matos.spillway_tank_case``) and
its window-by-window analysis (``analyse_spillway_tank``), on a quick, coarse version: dx =
0.0165 m (the coarsest the 0.05 m steps allow, h_s/3) and a 2 m tank instead of 7.5 m, 2.5 s.

References: mass conservation (the water stored upstream of the crest section falls by what
the kernel-flux discharge through it passes, within 3 % over 1-2.5 s) and the
analysis's own definitions recomputed (each window's reference inception point from Meireles
& Matos's relation at its discharge; the window picked for each measured discharge is the
nearest by brute force).  The readings themselves against the laboratory need dx <= 0.005 m
and the whole tank (``benchmarks/validation/spillway_tank.py``, docs/validation.md)."""

import math

import numpy as np
import pytest

from sphillway import hydraulics as hy
from sphillway.validation import meireles_matos as mm
from sphillway.validation.common import run_case

pytestmark = pytest.mark.slow

#: the nearest-window tolerance the analysis is given (relative discharge), and that the
#: brute-force check below applies
Q_TOLERANCE = 0.10


@pytest.fixture(scope="module")
def tank(tmp_path_factory):
    h5 = tmp_path_factory.mktemp("spillway_tank") / "tank.h5"
    case = mm.spillway_tank_case(0.0165, t_end=2.5, threads=2, path=h5,
                                 geometry={"tank_length": 2.0})
    run = run_case(case, h5)
    return run, mm.analyse_spillway_tank(h5, t_from=1.0, window=0.5,
                                          q_tolerance=Q_TOLERANCE)


def test_spillway_tank_runs_and_drains(tank):
    run, res = tank
    assert run["error"] == "" and run["t"] >= 2.5 - 1e-9
    assert run["n_out"] > 100  # water went down the chute and out of the domain
    w = res["windows"]
    assert len(w) == 3  # 1.0-1.5, 1.5-2.0, 2.0-2.5 s (the last frame alone is left out)
    assert all(0.0 < x["q"] < 0.2 and 0.0 < x["H_o"] < 0.175 + 0.05 for x in w)
    # the tank drains: the discharge falls from window to window
    assert all(a["q"] > b["q"] for a, b in zip(w, w[1:]))


def test_crest_discharge_equals_the_fall_of_the_stored_water(tank):
    """Over 1-2.5 s the water the crest flux passed (trapezoid rule over the frames) equals
    the fall of the water stored upstream of the section within 3 %, and in every 0.5 s
    window the two rates agree within 8 %.  Measured, two realisations: the flux 1.4-5.0 %
    above the fall of the store window by window, growing as the crest flow thins to 3-5
    particles (6.3 % in a fourth window, 2.5-3 s, 2.7 particles deep, left out here); 1.2 %
    over 1-3 s."""
    _, res = tank
    s = res["series"]
    t, q, stored = (np.array(s[k]) for k in ("t", "q", "stored"))
    passed = float(np.sum(0.5 * (q[1:] + q[:-1]) * np.diff(t)))
    assert passed / (stored[0] - stored[-1]) == pytest.approx(1.0, abs=0.03)
    rel = np.array([(x["q"] - x["q_storage"]) / x["q_storage"] for x in res["windows"]])
    assert np.abs(rel).max() < 0.08, rel


def test_window_references_and_nearest_discharge(tank):
    _, res = tank
    for x in res["windows"]:
        ref = float(hy.inception_length_meireles_matos_2009(x["q"], mm.THETA, mm.H_S))
        assert x["L_i_ref"] == pytest.approx(ref, rel=1e-12)
        if math.isfinite(x["L_i"]):
            assert x["L_i_error"] == pytest.approx(x["L_i"] / ref - 1.0, rel=1e-12)
    for row, pick in zip(mm.measured(), res["by_discharge"]):
        best = min(res["windows"], key=lambda x: abs(x["q"] / row["q_exp_m2s"] - 1.0))
        if abs(best["q"] / row["q_exp_m2s"] - 1.0) > Q_TOLERANCE:
            assert pick is None
        else:
            assert pick["t"] == best["t"] and pick["hc_over_hs"] == row["hc_over_hs"]
