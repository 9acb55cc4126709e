"""The pairing instability in water at rest (docs/numerics.md, "The pairing instability").

Reference: the initial Cartesian lattice, on which every fluid particle's nearest fluid
neighbour is exactly 1 dx away; particles placed at random with the same density would have a
median nearest-neighbour distance of sqrt(ln 2 / pi) dx = 0.47 dx.  The B-spline kernels pair
particles off when their neighbour number is large, the Wendland kernels do not (Dehnen & Aly
2012, MNRAS 425).  Measured over 2 s for every kernel by ``benchmarks/lattice_pairing.py``.

Asserted after 1 s in a still tank (1.0 m x 0.5 m, dx = 0.02 m, repulsive walls):
- the Wendland kernel at h = 1.3 dx keeps the lattice: median above 0.9 dx, under 2 % of
  the particles closer than 0.5 dx to a neighbour (measured: 0.94 dx, 1 %);
- the cubic spline at h = 1.3 dx (the default of SPEC) pairs: median below 0.75 dx
  (measured: 0.58 dx), which is why the documentation recommends the Wendland kernel for
  long runs.
"""

import pytest

import sphillway
from sphillway.analysis import lattice_order

DX = 0.02


def nearest_neighbour_after(physics, t_end=1.0):
    case = sphillway.Case.from_dict({
        "case": {"kind": "still_tank"},
        "geometry": {"length": 1.0, "depth": 0.5, "height": 0.7},
        "particles": {"dx": DX},
        "physics": physics,
        "run": {"t_end": t_end, "output_interval": t_end},
    })
    sim = sphillway.Simulation(case)
    sim.run(progress=False)
    return lattice_order(sim.particles, DX)


@pytest.mark.parametrize("physics", [{"kernel": "wendland"},
                                     {"kernel": "wendland", "density_filter": "delta_fourtakas",
                                      "xsph": 0.0}],
                         ids=["wendland", "wendland+delta_fourtakas"])
def test_wendland_keeps_the_lattice(physics):
    r = nearest_neighbour_after(physics)
    assert r["median"] > 0.9
    assert r["paired_fraction"] < 0.02  # closer than 0.5 dx


def test_cubic_spline_pairs_at_h_1_3_dx():
    assert nearest_neighbour_after({})["median"] < 0.75
