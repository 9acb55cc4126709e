"""Case files: defaults, TOML round trip and errors that name the key and its range."""

import math

import numpy as np
import pytest

import sphillway
from sphillway import Case, CaseError

BASE = {"case": {"kind": "still_tank"}, "particles": {"dx": 0.05}, "run": {"t_end": 0.1}}


def with_(section, **values):
    raw = {k: dict(v) for k, v in BASE.items()}
    raw.setdefault(section, {}).update(values)
    return raw


def test_defaults_are_the_study_choice():
    case = Case.from_dict(BASE)
    ph = case.physics
    assert (ph["kernel"], ph["viscosity"], ph["boundary"], ph["integrator"]) == (
        "cubic_spline", "laminar_sps", "repulsive", "verlet")
    assert ph["coef_h"] == 0.92 and ph["n_verlet"] == 50 and ph["cfl"] == 0.3
    assert ph["xsph"] == 0.5


@pytest.mark.parametrize("kind", ["still_tank", "dam_break"])
def test_toml_round_trip(kind):
    case = Case.from_dict({**BASE, "case": {"kind": kind}})
    again = Case.from_toml_text(case.to_toml())
    assert again.to_dict() == case.to_dict()


@pytest.mark.parametrize("raw, key", [
    (with_("physics", kernel="spline"), "physics.kernel"),
    (with_("physics", cfl=0.0), "physics.cfl"),
    (with_("physics", cfl=1.5), "physics.cfl"),
    (with_("physics", n_verlet=2.5), "physics.n_verlet"),
    (with_("physics", colour="blue"), "physics.colour"),
    (with_("particles", dx=-0.01), "particles.dx"),
    (with_("particles", dx=math.nan), "particles.dx"),
    (with_("particles", dx=math.inf), "particles.dx"),
    (with_("geometry", depth=0.0), "geometry.depth"),
    (with_("run", output_interval=1.0), "run.output_interval"),
    (with_("physics", riemann_limiter=True), "physics.riemann_limiter"),
    (with_("physics", riemann_limiter=1), "physics.riemann_limiter"),
    ({"case": {"kind": "volcano"}, "particles": {"dx": 0.1}, "run": {"t_end": 1.0}},
     "case.kind"),
    ({"case": {"kind": "still_tank"}, "run": {"t_end": 1.0}}, "particles"),
])
def test_bad_input_names_the_key(raw, key):
    with pytest.raises(CaseError, match=key.replace(".", r"\.")):
        Case.from_dict(raw)


def test_range_is_in_the_message():
    with pytest.raises(CaseError, match=r"\(0, 1\]"):
        Case.from_dict(with_("physics", cfl=2.0))


def test_particle_arrays_grow_and_shrink():
    pa = sphillway.Simulation(Case.from_dict(BASE)).particles
    n = pa.n
    new = pa.append(x=[0.1, 0.2], z=[0.1, 0.1], rho=[1000.0, 1000.0])
    assert pa.n == n + 2 and all(pa[f].shape == (n + 2,) for f in pa.field_names)
    assert list(pa.id[-2:]) == list(new) and len(set(pa.id)) == pa.n
    removed = pa.remove(pa.id == new[0])
    assert removed == 1 and pa.n == n + 1 and new[0] not in pa.id
    order = list(range(pa.n))[::-1]
    x_last = pa.x[-1]
    pa.permute(order)
    assert pa.x[0] == x_last and pa.u_old.shape == (pa.n,)


def test_blow_up_guard_names_time_step_and_particle():
    sim = sphillway.Simulation(Case.from_dict(BASE))
    sim.check()  # a fresh tank is fine
    pa = sim.particles
    pa.rho[7] = 1200.0
    with pytest.raises(sphillway.SimulationError, match=rf"step 0: density ratio.*ids \[{pa.id[7]}"
                       rf".*the worst at \(x, z\) = \({pa.x[7]:.4g}, {pa.z[7]:.4g}\) m"):
        sim.check()
    pa.rho[7] = 1000.0
    # run.density_tolerance widens the guard: 1.15 passes at 0.2 (the default band ends at
    # 1.1), 1.201 stops it
    wide = sphillway.Simulation(Case.from_dict(with_("run", density_tolerance=0.2)))
    wide.particles.rho[7] = 1150.0
    wide.check()
    wide.particles.rho[7] = 1201.0
    with pytest.raises(sphillway.SimulationError, match=r"outside \[0\.8, 1\.2\]"):
        wide.check()
    pa.x[3] = 50.0
    with pytest.raises(sphillway.SimulationError, match=rf"left the domain.*ids \[{pa.id[3]}\]"):
        sim.check()
    pa.x[3] = 0.1
    # a particle whose density went negative makes its sound speed, and so the time step,
    # negative: the guard says so and names it instead of a "collapsing" time step
    sim.step()
    pa = sim.particles
    pa.rho[5] = -3.0
    with pytest.raises(sphillway.SimulationError,
                       match=rf"time step .* is not positive: 1 particle\(s\) with density "
                             rf"<= 0, ids \[{pa.id[5]}\]"):
        sim.time_step()


def test_blow_up_guard_leaves_mdbc_wall_densities_alone():
    """mDBC wall densities are extrapolated from the fluid at every evaluation: one at
    1.2 ρ0 (under a sparse splash) does not stop the run; a fluid particle at 1.2 ρ0 does,
    and the message names it, not the wall particle beside it."""
    sim = sphillway.Simulation(Case.from_dict({**BASE, "physics": {"boundary": "mdbc"}}))
    pa = sim.particles
    wall = np.flatnonzero(pa.kind == 1)
    fluid = np.flatnonzero(pa.kind == 0)
    pa.rho[wall[3]] = 1200.0
    sim.check()
    pa.rho[fluid[7]] = 1150.0
    with pytest.raises(sphillway.SimulationError,
                       match=rf"at 1 particle\(s\), worst ids \[{pa.id[fluid[7]]},"):
        sim.check()


def test_impact_guard_needs_dynamic_or_mdbc_walls():
    with pytest.raises(CaseError, match="impact_guard = true needs physics.boundary"):
        Case.from_dict({**BASE, "physics": {"impact_guard": True}})
    Case.from_dict({**BASE, "physics": {"impact_guard": True, "boundary": "mdbc"}})
