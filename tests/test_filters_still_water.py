"""Still water with each density filter (issue 3): 1.0 m x 0.5 m at dx = 0.02 m, laminar +
SPS viscosity, Verlet, dynamic walls (one of the engine test's two wall types), 3 s.

Reference: hydrostatics ``p = ρ0 g d`` with ``d`` the depth below the still-water level
(0.5 m; the fluid mass is exactly conserved so the mean level cannot move).  Reported: the
pressure noise ``std((p - ρ0 g d)/(ρ0 g H))`` over all fluid particles at t = 3 s.  Asserted:
every filter is quieter than none, and δ-SPH with the Fourtakas correction keeps the median
pressure error (below 20 % of the depth, as in the engine test) under 2 %.

Dynamic walls, because with repulsive walls the start-up transient of the wall force itself
keeps the water moving (0.6-0.9 m/s at 3 s whatever the filter), which no density filter can
remove; measured on this case (noise, median error): none 0.94, -1.9 %; Shepard 0.071, -2.7 %;
MLS 0.058, -2.0 %; Riemann 0.084, -11 %; δ 0.046, -5.3 %; δ-Fourtakas 0.018, +1.2 %.
"""

import numpy as np
import pytest

import sphillway

DEPTH = 0.5
G = 9.81
FILTERS = ["none", "shepard", "mls", "riemann", "delta", "delta_fourtakas"]


def settle(density_filter):
    case = sphillway.Case.from_dict({
        "case": {"kind": "still_tank"},
        "geometry": {"length": 1.0, "depth": DEPTH, "height": 0.7},
        "particles": {"dx": 0.02},
        "physics": {"density_filter": density_filter, "boundary": "dynamic"},
        "run": {"t_end": 3.0, "output_interval": 3.0},
    })
    sim = sphillway.Simulation(case).run(progress=False)
    pa = sim.particles
    fluid = pa.kind == 0
    d = DEPTH - pa.z[fluid]
    err = (pa.p[fluid] - 1000.0 * G * d) / (1000.0 * G * DEPTH)
    deep = d > 0.2 * DEPTH
    median_rel = np.median((pa.p[fluid][deep] - 1000.0 * G * d[deep]) / (1000.0 * G * d[deep]))
    return {"noise": float(err.std()), "median": float(median_rel),
            "max_speed": float(np.hypot(pa.u[fluid], pa.w[fluid]).max())}


@pytest.fixture(scope="module")
def noise():
    results = {f: settle(f) for f in FILTERS}
    print("\nstill water at 3 s: filter, pressure noise std/(ρ0 g H), median error, max speed")
    for f, r in results.items():
        print(f"  {f:16s} {r['noise']:.4f} {r['median']:+.4f} {r['max_speed']:.3f} m/s")
    return results


@pytest.mark.parametrize("density_filter", FILTERS[1:])
def test_filter_is_quieter_than_none(noise, density_filter):
    assert noise[density_filter]["noise"] < noise["none"]["noise"]


def test_delta_fourtakas_median_pressure_error_below_2_percent(noise):
    assert abs(noise["delta_fourtakas"]["median"]) < 0.02
