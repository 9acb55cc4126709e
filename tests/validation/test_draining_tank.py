"""The 2013 study's draining-tank weir set-up (``hager_schwalt.weir_tank_case``) and its
quasi-steady analysis (``analyse_draining_tank``), at a coarse dx = 0.03 m for 2.5 s.

Reference: mass conservation.  The water stored upstream of the discharge section (a
particle count, mass/ρ summed) must fall at the rate the kernel-flux discharge through that
section says, within 5 % in every 0.5 s window (measured: 0.5-1.8 %); the discharge error
against Hager & Schwalt needs dx <= 0.01 m and heads below 0.205 m, so it is only reported
(``benchmarks/validation/draining_tank.py``)."""

import math

import numpy as np
import pytest

from sphillway.validation import hager_schwalt as hs
from sphillway.validation.common import run_case

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def tank(tmp_path_factory):
    h5 = tmp_path_factory.mktemp("tank") / "tank.h5"
    case = hs.weir_tank_case(0.03, t_end=2.5, threads=2, path=h5)
    run = run_case(case, h5)
    return run, hs.analyse_draining_tank(h5, t_from=1.0, window=0.5)


def test_draining_tank_runs_and_drains(tank):
    run, res = tank
    assert run["error"] == "" and run["t"] >= 2.5 - 1e-9
    assert run["n_out"] > 100  # water left over the weir and out of the domain
    w = res["windows"]
    assert len(w) >= 3
    # heads between the initial 0.375 m and the measured range's top, all finite
    assert all(0.2 < x["H_o"] < 0.375 and math.isfinite(x["error"]) for x in w)
    assert not any(x["in_range"] for x in w)
    # so no frame counts towards the error by volume, over the range or any head's band
    vol = res["volume_error"]
    assert vol["all"]["frames"] == 0 and math.isnan(vol["all"]["error"])
    assert [v["H_measured"] for v in vol["by_head"]] == pytest.approx(hs.measured()[0])
    assert all(v["frames"] == 0 for v in vol["by_head"])


def test_crest_discharge_equals_the_fall_of_the_stored_water(tank):
    _, res = tank
    full = [x for x in res["windows"] if math.isfinite(x["q_storage"])]
    assert len(full) >= 2
    rel = np.array([(x["q"] - x["q_storage"]) / x["q_storage"] for x in full])
    assert np.abs(rel).max() < 0.05, rel
