"""Dam break of Koshizuka & Oka (1996): a column L = 0.146 m wide and 2L high in a 4L tank,
dx = L/40.  Reference: their measured surge-front positions x/L at T = t sqrt(2g/L)."""

import math

import numpy as np
import pytest

import sphillway

L = 0.146
G = 9.81
#: (T = t sqrt(2g/L), x_front/L), Koshizuka & Oka (1996), the points with T >= 1
KOSHIZUKA_OKA = [(1.153, 1.505), (1.537, 1.892), (1.935, 2.241), (2.323, 2.615),
                 (2.719, 3.003), (3.096, 3.624)]


#: An engine-only scheme (no correction or density filter) whose front is within the 10 %
#: band when the time integration has converged: artificial viscosity α = 1.5 instead of
#: laminar + SPS (measured, twenty-sixth session: +1.9 ... +9.2 %; α = 0.5 +7.7 ... +15.5 %,
#: α = 1.0 +4.4 ... +12.0 %, in both integrators alike).  A strongly dissipative scheme that
#: meets the band, not a recommendation.
ENGINE_IN_BAND = {"viscosity": "artificial", "alpha": 1.5}

#: Every option of issue 3, each laid over ENGINE_IN_BAND, with its measured front errors
#: (%, Verlet at CFL 0.3, one thread).  Gradient correction + Riemann, which on this base
#: over-dissipates and stops at 0.2 s, is tested on the default scheme below.
OPTIONS = {
    "kernel_correction=kernel": ({"kernel_correction": "kernel"}, "+0.9 ... +8.3"),
    "kernel_correction=gradient": ({"kernel_correction": "gradient"}, "-0.1 ... +7.8"),
    "density_filter=shepard": ({"density_filter": "shepard"}, "+1.9 ... +9.4"),
    "density_filter=mls": ({"density_filter": "mls"}, "+2.0 ... +9.4"),
    "density_filter=riemann": ({"density_filter": "riemann"}, "-7.2 ... -1.6"),
    "riemann_limiter": ({"density_filter": "riemann", "riemann_limiter": True},
                        "+1.9 ... +9.4"),
    "density_filter=delta": ({"density_filter": "delta"}, "+2.0 ... +9.4"),
    "density_filter=delta_fourtakas": ({"density_filter": "delta_fourtakas"},
                                       "+2.1 ... +9.5"),
    "kernel + riemann": ({"kernel_correction": "kernel", "density_filter": "riemann"},
                         "-8.9 ... -3.5"),
    "boundary=dynamic": ({"boundary": "dynamic"}, "-7.5 ... +1.1"),
    "boundary=mdbc": ({"boundary": "mdbc"}, "-9.2 ... -3.8"),
    "lattice=staggered": ({"lattice": "staggered"}, "-0.9 ... +7.4"),
}


def front(physics=None):
    physics = dict(physics or {})
    lattice = physics.pop("lattice", "cartesian")  # a particles key, not a physics one
    case = sphillway.Case.from_dict({
        "case": {"kind": "dam_break"},
        "geometry": {"column_width": L, "column_height": 2 * L, "tank_length": 4 * L,
                     "tank_height": 3 * L},
        "particles": {"dx": L / 40, "lattice": lattice},
        "physics": physics,
        "run": {"t_end": 3.15 / math.sqrt(2 * G / L), "output_interval": 0.05},
    })
    sim = sphillway.Simulation(case)
    hist = []
    sim.add_callback(lambda s: hist.append(
        (s.time * math.sqrt(2 * G / L), s.particles.x[s.particles.kind == 0].max() / L)), 0.001)
    sim.run()
    return np.array(hist), sim


@pytest.fixture(scope="module")
def front_history():
    return front()


@pytest.fixture(scope="module")
def study_scheme_front():
    """The study's scheme: kernel correction + Riemann solver (SPEC §1)."""
    return front({"kernel_correction": "kernel", "density_filter": "riemann"})


def _errors(hist):
    return [(np.interp(T, hist[:, 0], hist[:, 1]) - x) / x for T, x in KOSHIZUKA_OKA]


def test_dam_break_front_within_25_percent(front_history):
    """Regression guard (looser than the acceptance band below)."""
    hist, sim = front_history
    assert sim.leak_count() == 0
    assert max(abs(e) for e in _errors(hist)) < 0.25


@pytest.mark.xfail(strict=True, reason="the surge front runs 10-20 % ahead of Koshizuka & Oka "
                   "with free-slip repulsive walls (issue 2 stays open; see docs/status.md)")
def test_dam_break_front_within_10_percent(front_history):
    hist, _ = front_history
    assert max(abs(e) for e in _errors(hist)) < 0.10


@pytest.fixture(scope="module")
def engine_in_band_front():
    return front(ENGINE_IN_BAND)


def test_dam_break_front_within_10_percent_with_strong_artificial_viscosity(
        engine_in_band_front):
    """An engine-only scheme, ENGINE_IN_BAND (measured: +1.9 ... +9.2 %).  Until the
    twenty-sixth session this test used α = 0.5, which read +2.1 ... +8.6 % only because the
    Verlet integrator then advanced the artificial viscosity on level n, a time-step error
    (converged: +7.7 ... +15.5 %); see the next test."""
    hist, sim = engine_in_band_front
    assert sim.leak_count() == 0
    assert max(abs(e) for e in _errors(hist)) < 0.10


def test_verlet_with_strong_artificial_viscosity_is_converged_in_time(engine_in_band_front):
    """Reference: the symplectic integrator (second order, every term on its own level).
    Verlet at CFL 0.3 must give the same front within 1 % of x/L at every point.  With the
    artificial viscosity on level n (before the twenty-sixth session) Verlet with α = 1.5
    stopped at the density guard within 0.05 s, and with α = 0.5 it read the front 4-7 %
    behind the converged one; on the lagged level n-1 it agrees to 0.1 %."""
    hist_verlet, _ = engine_in_band_front
    hist_symplectic, _ = front({**ENGINE_IN_BAND, "integrator": "symplectic"})
    for T, _x in KOSHIZUKA_OKA:
        xv = np.interp(T, hist_verlet[:, 0], hist_verlet[:, 1])
        xs = np.interp(T, hist_symplectic[:, 0], hist_symplectic[:, 1])
        assert abs(xv - xs) / xs < 0.01, (T, xv, xs)


@pytest.mark.parametrize("option", sorted(OPTIONS))
def test_dam_break_front_stays_within_10_percent_with_every_option(option):
    """Issue 3: each option laid over an engine scheme that is within the band keeps it
    within the band (the measured errors are in OPTIONS).  Over the default scheme, which
    is itself 10-20 % ahead, only the Riemann solver brings the front into the band
    (docs/numerics.md)."""
    physics, _measured = OPTIONS[option]
    hist, sim = front({**ENGINE_IN_BAND, **physics})
    assert sim.leak_count() == 0
    assert max(abs(e) for e in _errors(hist)) < 0.10


def test_dam_break_front_within_10_percent_with_gradient_correction_and_riemann():
    """Kernel gradient correction + Riemann solver (measured: -3.8 ... +3.9 %).  It needs the
    fallback on the smallest singular value of M (physics.gradient_fallback, default 0.3):
    with 0.2 the front tip, a corner of the water, blows up at 0.15 s (docs/numerics.md)."""
    hist, sim = front({"kernel_correction": "gradient", "density_filter": "riemann"})
    assert sim.leak_count() == 0
    assert max(abs(e) for e in _errors(hist)) < 0.10


def test_dam_break_front_within_10_percent_with_the_study_scheme(study_scheme_front):
    """Kernel correction + Riemann solver (measured: -2 ... +5 %)."""
    hist, sim = study_scheme_front
    assert sim.leak_count() == 0
    assert max(abs(e) for e in _errors(hist)) < 0.10
