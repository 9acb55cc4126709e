"""``physics.still_water_level = "reservoir"``: the repulsive wall force's depth factor ε(z)
follows the reservoir's level, read before every step at the geometry's upstream section.

References: brute force (the highest fluid particle within h of the section, found by a
plain Python loop, plus dx/2), and the forces evaluated with that level set by hand; the
level of a tank draining over the weir must fall."""

import math
from dataclasses import replace

import h5py
import numpy as np
import pytest

from sphillway import Case, CaseError, Simulation
from sphillway.analysis import read_output
from sphillway.particles import FLUID
from sphillway.validation import hager_schwalt as hs

DX = 0.03


def tank_sim(level="reservoir", t_end=0.3):
    return Simulation(hs.weir_tank_case(DX, t_end=t_end, threads=1, path="unused.h5",
                                        physics={"still_water_level": level}))


def brute_force_level(sim):
    pa, k = sim.particles, sim.constants
    x_s = sim.layout.hydraulic["upstream_x"]
    top = -math.inf
    for a in range(pa.n):
        if pa.kind[a] == FLUID and abs(pa.x[a] - x_s) <= k.h:
            top = max(top, float(pa.z[a]))
    return top + 0.5 * k.dx


def test_level_at_rest_is_the_filled_lattice_top():
    sim = tank_sim()
    # 0.776 m of water rounded to whole rows of 0.03 m: 26 rows, top of the column 0.78 m
    assert sim.reservoir_level() == pytest.approx(26 * DX, abs=1e-12)
    assert sim.constants.z_swl == pytest.approx(0.776, abs=1e-12)  # the set-up's, until a step


def test_the_force_level_follows_the_draining_tank():
    sim = tank_sim(t_end=0.6)
    sim.run(output=None, progress=False)
    k = sim.constants
    # the level used by the last step was read from the positions before it
    level = sim.reservoir_level()
    assert abs(k.z_swl - level) < 0.5 * DX  # one step moves the top particle far less
    assert level == pytest.approx(brute_force_level(sim), abs=1e-12)
    assert k.h0 == pytest.approx(k.z_swl - 0.0, abs=1e-12)  # the tank floor is at z = 0
    # 0.6 s after the start the drawdown has reached the section, 1.31 m upstream of the
    # crest: the level falls (measured 0.758 m at 0.6 s, 0.706 m at 1 s; filled to 0.776 m)
    assert k.z_swl < 0.776 - 0.5 * DX
    # the initial-level run keeps the set-up's level
    fixed = tank_sim("initial", t_end=0.05)
    fixed.run(output=None, progress=False)
    assert fixed.constants.z_swl == 0.776 and fixed.constants.h0 == 0.776


def test_the_repulsive_force_uses_the_followed_level():
    sim = tank_sim(t_end=0.3)
    sim.run(output=None, progress=False)
    sim._follow_reservoir_level()
    pa = sim.particles
    # evaluate() stores the (lagged) SPS stress it computed: restore it before each call so
    # that the three evaluations see the same state
    sps = {name: pa[name].copy() for name in ("txx", "txz", "tzz")}

    def evaluate():
        for name, v in sps.items():
            np.copyto(pa[name], v)
        sim.evaluate()

    evaluate()
    followed = (sim.forces["ax"].copy(), sim.forces["az"].copy())
    # the same state with the initial level: the wall force differs on the crest
    level, h0 = sim.constants.z_swl, sim.constants.h0
    sim.constants = replace(sim.constants, z_swl=0.776, h0=0.776)
    evaluate()
    initial = (sim.forces["ax"].copy(), sim.forces["az"].copy())
    assert not np.allclose(followed[1], initial[1], rtol=0, atol=1e-9)
    # and with the followed level put back by hand, the followed forces again, bit for bit
    sim.constants = replace(sim.constants, z_swl=level, h0=h0)
    evaluate()
    assert np.array_equal(sim.forces["az"], followed[1])
    assert np.array_equal(sim.forces["ax"], followed[0])


def test_frames_record_the_followed_level(tmp_path):
    h5 = tmp_path / "tank.h5"
    sim = Simulation(hs.weir_tank_case(DX, t_end=0.2, output_interval=0.1, threads=1, path=h5,
                                       physics={"still_water_level": "reservoir"}))
    sim.run(output=h5, progress=False)
    with h5py.File(h5, "r") as f:
        levels = [f["frames"][k].attrs["still_water_level"] for k in sorted(f["frames"])]
    assert len(levels) == 3 and levels[0] == pytest.approx(0.776)
    assert all(0.5 < v < 0.8 for v in levels)
    assert read_output(h5).frames[-1].time == pytest.approx(0.2, abs=0.01)


def test_bad_combinations_are_case_errors():
    with pytest.raises(CaseError, match="physics.still_water_level"):
        hs.weir_tank_case(DX, physics={"still_water_level": "reservoir", "boundary": "dynamic",
                                       "wall_function": "none"})
    with pytest.raises(CaseError, match="still_water_level"):
        Case.from_dict({"case": {"kind": "still_tank"}, "particles": {"dx": 0.05},
                        "physics": {"still_water_level": "tide"}, "run": {"t_end": 0.1}})
    tank = Case.from_dict({"case": {"kind": "still_tank"}, "particles": {"dx": 0.05},
                           "physics": {"still_water_level": "reservoir"},
                           "run": {"t_end": 0.1}})
    with pytest.raises(CaseError, match="upstream section.*still_tank"):
        Simulation(tank)
