"""Open boundaries (issue 4): inflow buffer, outflow, exact mass accounting.

The acceptance test: a straight channel with inflow ``q`` and outflow reaches steady state
with the measured discharge at mid-channel within 3 % of ``q`` and the mass balance exact.
"""

import math

import h5py
import numpy as np
import pytest

import sphillway
from sphillway import Case, CaseError
from sphillway.cli import main
from sphillway.open_boundaries import (LEVEL_GAIN, buffer_layers, discharge_from_head,
                                       head_from_discharge)
from sphillway.particles import BUFFER, FLUID

G = 9.81
Q = 0.03  # m²/s: U = 0.3 m/s at 0.1 m depth, Froude number 0.30 (subcritical)
DEPTH = 0.1
LENGTH = 1.0
SLAB = 0.1  # width (m) of the measuring slab at mid-channel


def channel_case(dx=0.01, t_end=3.0, interval=0.1, **geometry):
    geo = dict(length=LENGTH, depth=DEPTH, q=Q)
    geo.update(geometry)
    return Case.from_dict({"case": {"kind": "channel"}, "geometry": geo,
                           "particles": {"dx": dx},
                           "run": {"t_end": t_end, "output_interval": interval, "threads": 1}})


def slab_discharge(sim, x_mid=0.5 * LENGTH, width=SLAB):
    """Σ m u / (ρ0 b) over the fluid particles of a slab ``width`` wide (m²/s)."""
    pa = sim.particles
    s = (pa.kind == FLUID) & (np.abs(pa.x - x_mid) < 0.5 * width)
    return float((pa.mass[s] * pa.u[s]).sum() / (sim.constants.rho0 * width))


def run_channel(tmp_path, name, **kw):
    sim = sphillway.Simulation(channel_case(**kw))
    samples = []
    sim.add_callback(lambda s: samples.append(
        (s.time, slab_discharge(s), int((s.particles.kind == FLUID).sum()))), 0.01)
    out = tmp_path / f"{name}.h5"
    sim.run(output=out)
    return sim, np.array(samples), out


@pytest.fixture(scope="module")
def channel_run(tmp_path_factory):
    """1 m channel, dx = 0.01 m (1000 fluid particles), started in uniform flow, 3 s."""
    return run_channel(tmp_path_factory.mktemp("channel"), "uniform", dx=0.01, t_end=3.0)


# --- the acceptance test -----------------------------------------------------------------------
def test_channel_discharge_within_3_percent_of_q(channel_run):
    sim, samples, _ = channel_run
    t, q, _ = samples.T
    late = t >= 1.5
    q_mean = q[late].mean()
    print(f"mid-channel discharge {q_mean:.5f} m²/s, error {100 * (q_mean / Q - 1):+.2f} %")
    assert abs(q_mean / Q - 1.0) < 0.03
    # and over each half of the window, so a drifting flow cannot average out
    half = t >= 2.25
    for m in (late & ~half, half):
        assert abs(q[m].mean() / Q - 1.0) < 0.03


def test_channel_is_steady(channel_run):
    sim, samples, _ = channel_run
    t, _, stored = samples.T
    late = stored[t >= 1.5]
    # the stored fluid stays within 2 % (it drifts by about 1 %) while ~1000 particles
    # go through
    assert (late.max() - late.min()) / late.mean() < 0.02
    ob = sim.open_boundaries
    assert ob.n_in > 0.9 * Q * sim.time / sim.constants.dx ** 2
    assert abs(ob.n_out - ob.n_in) < 0.03 * ob.n_in
    assert ob.n_out_inlet == 0  # nothing flowed back through the inlet
    f = sim.particles.kind == FLUID
    assert abs(sim.particles.z[f].max() - DEPTH) < 0.1 * DEPTH


def test_mass_balance_exact_in_every_frame(channel_run):
    sim, _, out = channel_run
    with h5py.File(out, "r") as f:
        m = float(f.attrs["mass"])
        frames = [f["frames"][n] for n in sorted(f["frames"])]
        assert len(frames) == 31
        for g in frames:
            a = g.attrs
            n_fluid = int((g["kind"][()] == FLUID).sum())
            assert a["count_initial"] + a["count_in"] - a["count_out"] == a["count_stored"]
            assert a["count_stored"] == n_fluid
            assert a["mass_stored"] == math.fsum([m] * n_fluid)  # exactly
            assert a["mass_stored"] == a["count_stored"] * m
            assert a["mass_in"] == a["count_in"] * m and a["mass_out"] == a["count_out"] * m
        assert frames[-1].attrs["count_in"] > 800 and frames[-1].attrs["count_out"] > 800
    bal = sim.mass_balance()
    assert bal["count_initial"] + bal["count_in"] - bal["count_out"] == bal["count_stored"]


def test_buffer_velocity_imposed_and_ids_unique_for_life(channel_run):
    sim, _, out = channel_run
    ob = sim.open_boundaries
    with h5py.File(out, "r") as f:
        gone = set()
        previous = None
        first_new = None
        for name in sorted(f["frames"]):
            g = f["frames"][name]
            ids, kind = g["id"][()], g["kind"][()]
            x, u, w = g["x"][()], g["u"][()], g["w"][()]
            assert len(np.unique(ids)) == len(ids)
            current = set(ids.tolist())
            assert not current & gone, "an id came back after its particle was removed"
            if previous is not None:
                gone |= previous - current
            previous = current
            inflow = (kind == BUFFER) & (x < ob.x_in)
            assert inflow.sum() >= ob.n_lanes * (ob.layers - 1)
            assert np.all(u[inflow] == ob.u_in) and np.all(w[inflow] == 0.0)
            outflow = (kind == BUFFER) & (x >= ob.x_out)
            assert outflow.sum() > 0 and np.all(u[outflow] == u[outflow][0])
            if first_new is None:
                first_new = ids.max()
        assert len(gone) > 800
    # spawned particles got fresh ids above every earlier one
    assert sim.particles.id.max() > first_new


def test_channel_from_rest_reaches_steady_discharge(tmp_path):
    """Started at rest, the channel fills to the inflow's flow; dx = 0.02 m to stay cheap."""
    sim, samples, _ = run_channel(tmp_path, "rest", dx=0.02, t_end=8.0, interval=0.5,
                                  initial_flow=False)
    t, q, stored = samples.T
    assert q[t < 0.2].mean() < 0.3 * Q  # it did start at rest
    late = t >= 5.0
    print(f"from rest: mid-channel discharge {q[late].mean():.5f} m²/s")
    assert abs(q[late].mean() / Q - 1.0) < 0.03
    assert (stored[late].max() - stored[late].min()) / stored[late].mean() < 0.05
    bal = sim.mass_balance()
    assert bal["count_initial"] + bal["count_in"] - bal["count_out"] == bal["count_stored"]


# --- cheap unit tests: injection, removal, counting --------------------------------------------
def test_buffer_layout_and_injection_counting():
    sim = sphillway.Simulation(channel_case(dx=0.02))
    ob, pa, k = sim.open_boundaries, sim.particles, sim.constants
    assert ob.layers == buffer_layers(k.h, k.dx) == 5  # ceil(2h/dx) + 2, h = 1.3 dx
    assert ob.layers * k.dx >= 2 * k.h + k.dx
    assert ob.n_lanes == 5 and ob.u_in == pytest.approx(Q / DEPTH, rel=1e-12)
    buf = pa.kind == BUFFER
    inflow = buf & (pa.x < 0.0)
    assert inflow.sum() == ob.n_lanes * ob.layers
    assert np.all(pa.u[inflow] == ob.u_in)
    n_fluid0 = int((pa.kind == FLUID).sum())
    for _ in range(300):
        sim.step()
    # every lane converts one particle per dx travelled: the front one after dx/2
    travelled = ob.u_in * sim.time / k.dx + 0.5
    assert ob.n_in % ob.n_lanes == 0
    assert abs(ob.n_in / ob.n_lanes - travelled) < 1.0
    assert ob.n_in >= ob.n_lanes * 2
    # the lanes stay regular lattices: spacing dx, nothing lost
    inflow = (pa.kind == BUFFER) & (pa.x < ob.x_in)
    for z in ob.lane_z:
        lane = np.sort(pa.x[inflow & (np.abs(pa.z - z) < 1e-9)])
        assert ob.layers - 1 <= len(lane) <= ob.layers
        assert np.allclose(np.diff(lane), k.dx, rtol=0, atol=1e-9)
    bal = sim.mass_balance()
    assert bal["count_initial"] == n_fluid0
    assert bal["count_stored"] == n_fluid0 + ob.n_in - ob.n_out
    assert len(np.unique(pa.id)) == pa.n


def test_outlet_delete_and_backflow_are_counted():
    sim = sphillway.Simulation(channel_case(dx=0.02, outlet="overfall"))
    ob, pa = sim.open_boundaries, sim.particles
    assert ob.mode == "delete" and ob.x_out == pytest.approx(LENGTH + 2 * sim.constants.h)
    fluid = np.flatnonzero(pa.kind == FLUID)
    n0 = len(fluid)
    leaving = pa.id[fluid[:3]].copy()
    pa.x[fluid[:3]] = ob.x_out + 0.01  # past the outlet line
    back = pa.id[fluid[3]]
    pa.x[fluid[3]] = ob.x_in - 0.01  # back upstream through the inlet
    falling = pa.id[fluid[4]]
    pa.x[fluid[4]] = LENGTH + 0.005  # past the end of the floor, below its level
    pa.z[fluid[4]] = -3 * sim.constants.h
    ob.apply(sim)
    assert ob.n_out == 5 and ob.n_out_inlet == 1 and ob.n_in == 0
    assert not np.isin(np.concatenate([leaving, [back, falling]]), pa.id).any()
    bal = sim.mass_balance()
    assert bal["count_stored"] == n0 - 5 == int((pa.kind == FLUID).sum())
    assert bal["mass_out"] == 5 * sim.constants.mass
    # a broken balance is caught
    pa.kind[np.flatnonzero(pa.kind == FLUID)[0]] = BUFFER
    with pytest.raises(sphillway.SimulationError, match="mass balance broken"):
        sim.mass_balance()


def test_outflow_buffer_takes_crossing_fluid():
    sim = sphillway.Simulation(channel_case(dx=0.02))
    ob, pa = sim.open_boundaries, sim.particles
    assert ob.mode == "buffer"
    n_out_buffer = int(((pa.kind == BUFFER) & (pa.x >= ob.x_out)).sum())
    assert n_out_buffer == ob.n_lanes * ob.layers  # the lattice continued past the outlet
    i = np.flatnonzero(pa.kind == FLUID)[0]
    pid = pa.id[i]
    pa.x[i] = ob.x_out + 0.001
    ob.apply(sim)
    j = np.flatnonzero(pa.id == pid)[0]
    assert pa.kind[j] == BUFFER and pa.u[j] == ob.u_out and pa.w[j] == 0.0
    assert ob.n_out == 1 and sim.mass_balance()["count_out"] == 1
    # the uniform initial flow gives back the inflow velocity at the outlet
    assert ob.u_out == pytest.approx(ob.u_in, rel=0.02)


def test_buffer_particles_are_kinematic_in_both_integrators():
    for integrator in ("verlet", "symplectic"):
        case = channel_case(dx=0.02).replace(physics={"integrator": integrator})
        sim = sphillway.Simulation(case)
        pa, ob = sim.particles, sim.open_boundaries
        ids = pa.id[(pa.kind == BUFFER) & (pa.x < 0)][:5].copy()
        x0 = {i: pa.x[pa.id == i][0] for i in ids}
        rho0 = {i: pa.rho[pa.id == i][0] for i in ids}
        dt = sim.step()
        for i in ids:
            j = np.flatnonzero(pa.id == i)[0]
            assert pa.x[j] == pytest.approx(x0[i] + dt * ob.u_in, abs=1e-12)
            assert pa.u[j] == ob.u_in and pa.w[j] == 0.0 and pa.rho[j] == rho0[i]


# --- heads, cases, other kinds ------------------------------------------------------------------
def test_discharge_from_head():
    h = 0.08
    assert discharge_from_head(h, 0.0, G) == pytest.approx(math.sqrt(G) * (2 * h / 3) ** 1.5,
                                                           rel=1e-14)
    P = 0.2
    q = discharge_from_head(h, P, G)
    v = q / (P + h)
    assert q == pytest.approx(math.sqrt(G) * (2 / 3 * (h + v * v / (2 * G))) ** 1.5, rel=1e-10)
    assert q > discharge_from_head(h, 0.0, G)  # the approach velocity head adds
    assert head_from_discharge(q, P, G) == pytest.approx(h, rel=1e-9)
    case = channel_case(dx=0.02, head=0.08, q=Q, depth=DEPTH)  # q, depth at their defaults
    ob = sphillway.Simulation(case).open_boundaries
    assert ob.depth == pytest.approx(0.08) and ob.q == pytest.approx(
        math.sqrt(G) * (2 * 0.08 / 3) ** 1.5, rel=1e-12)


WEIR = dict(initial_head=0.1, weir_height=0.2, crest_length=0.3, downstream_length=0.3)


@pytest.mark.parametrize("geo, key", [
    (dict(WEIR, tank_length=0.6, inflow_q=0.05), "geometry.inflow_q"),
    (dict(WEIR, tank_length=0.6, reach_length=0.5), "geometry.reach_length"),
    (dict(WEIR, upstream="inflow", inflow_q=0.05, inflow_head=0.1), "geometry.inflow_q"),
    (dict(WEIR, upstream="inflow", inflow_q=-0.05), "geometry.inflow_q"),
    (dict(WEIR, upstream="inflow", reach_length=0.05), "geometry.reach_length"),
    (dict(WEIR, upstream="pump"), "geometry.upstream"),
    (dict(WEIR), "geometry.tank_length"),
])
def test_bad_open_boundary_keys_name_the_key(geo, key):
    with pytest.raises(CaseError, match=key.replace(".", r"\.")):
        sphillway.Simulation(Case.from_dict({"case": {"kind": "weir"}, "geometry": geo,
                                             "particles": {"dx": 0.01}, "run": {"t_end": 1.0}}))


@pytest.mark.parametrize("geo, key", [
    (dict(q=0.0), "geometry.q"),
    (dict(q=-0.01), "geometry.q"),
    (dict(depth=0.0), "geometry.depth"),
    (dict(head=0.05, depth=0.2), "geometry.depth"),
    (dict(length=0.05), "geometry.length"),
    (dict(outlet="wall"), "geometry.outlet"),
])
def test_bad_channel_keys_name_the_key(geo, key):
    with pytest.raises(CaseError, match=key.replace(".", r"\.")):
        sphillway.Simulation(channel_case(dx=0.01, **geo))


@pytest.mark.parametrize("kind, geo, dx, q, head", [
    ("weir", dict(WEIR, upstream="inflow", inflow_q=0.05), 0.02, 0.05,
     head_from_discharge(0.05, 0.2, G)),
    ("meireles_matos_2009", dict(upstream="inflow", reach_length=0.5), 0.0125,
     discharge_from_head(0.175, 0.5, G), 0.175),
])
def test_weir_and_spillway_with_an_inflow_reach(kind, geo, dx, q, head):
    case = Case.from_dict({"case": {"kind": kind}, "geometry": geo, "particles": {"dx": dx},
                           "run": {"t_end": 1.0, "threads": 1}})
    sim = sphillway.Simulation(case)
    ob, pa, lay = sim.open_boundaries, sim.particles, sim.layout
    crest = lay.hydraulic["crest"]["z"]
    assert ob.q == pytest.approx(q, rel=1e-9)
    assert abs(ob.depth - (crest + head)) <= 0.5 * dx + 1e-12  # whole rows
    assert ob.x_in < 0 and ob.u_in == pytest.approx(q / ob.depth, rel=1e-12)
    assert (pa.kind == BUFFER).sum() == ob.n_lanes * ob.layers
    assert pa.x[pa.kind == FLUID].min() > ob.x_in  # fluid only downstream of the inlet
    assert lay.walls[0][0, 0] <= ob.x_in - ob.length  # the floor runs under the buffer
    assert ob.mode == "delete" and ob.x_out > lay.meta["x_end"]
    xmin, xmax, _, _ = lay.domain
    assert xmin < ob.x_in - ob.length and xmax > ob.x_out
    for _ in range(20):
        sim.step()
    sim.check()
    bal = sim.mass_balance()
    assert bal["count_initial"] + bal["count_in"] - bal["count_out"] == bal["count_stored"]


def test_tank_weir_has_an_outlet_and_default_is_unchanged():
    geo = dict(WEIR, tank_length=0.6)
    case = Case.from_dict({"case": {"kind": "weir"}, "geometry": geo,
                           "particles": {"dx": 0.02}, "run": {"t_end": 1.0}})
    assert case.geometry["upstream"] == "tank"
    sim = sphillway.Simulation(case)
    ob = sim.open_boundaries
    assert ob.spec.inflow is None and ob.mode == "delete"
    assert not (sim.particles.kind == BUFFER).any()
    assert sim.layout.walls[0][0, 0] == pytest.approx(-0.6)  # the tank's end wall


def test_check_draws_buffers_and_dimensions(tmp_path, capsys):
    case = tmp_path / "channel.toml"
    case.write_text('[case]\nkind = "channel"\n[geometry]\nlength = 0.5\n'
                    '[particles]\ndx = 0.02\n[run]\nt_end = 0.1\n')
    png = tmp_path / "channel.png"
    assert main(["check", str(case), "--png", str(png)]) == 0
    out = capsys.readouterr().out
    assert "open boundaries (50 buffer particles)" in out and "q = 0.03 m²/s" in out
    assert png.read_bytes()[:4] == b"\x89PNG"
    lay = sphillway.Simulation(sphillway.load_case(case)).layout
    labels = [d["label"] for d in lay.meta["dimensions"]]
    assert any("L = 0.500 m" in s for s in labels) and any("d = 0.100 m" in s for s in labels)


def _weir_sim(dx=0.02, **geo):
    case = Case.from_dict({"case": {"kind": "weir"}, "geometry": dict(WEIR, **geo),
                           "particles": {"dx": dx}, "run": {"t_end": 1.0, "threads": 1}})
    return sphillway.Simulation(case)


def test_inflow_level_sets_the_buffer_depth_for_a_given_q():
    """``inflow_level``: buffer surface at crest + level (whole rows), flux still exactly q."""
    sim = _weir_sim(upstream="inflow", inflow_q=0.05, inflow_level=0.14)
    ob = sim.open_boundaries
    assert ob.depth == pytest.approx(0.34) and ob.q == 0.05
    assert ob.u_in == pytest.approx(0.05 / ob.depth, rel=1e-12)
    # the critical-flow head of q = 0.05 over P = 0.2 m lies well below 0.14 m
    assert head_from_discharge(0.05, 0.2, G) < 0.12
    with pytest.raises(CaseError, match=r"geometry\.inflow_level"):
        _weir_sim(upstream="inflow", inflow_head=0.1, inflow_level=0.14)


def test_level_controlled_inflow_follows_the_flow():
    """``inflow_control = "level"``: depth crest + inflow_head, the buffer velocity starts at
    the critical-flow estimate and follows the proportional-integral law on the level measured
    downstream of the inlet; the particle count balance stays exact."""
    sim = _weir_sim(upstream="inflow", inflow_head=0.1, inflow_control="level",
                    reach_length=0.6)
    ob, pa = sim.open_boundaries, sim.particles
    assert ob.control == "level" and ob.depth == pytest.approx(0.3)
    u0 = discharge_from_head(0.1, 0.2, G) / ob.depth
    assert ob.u_in == pytest.approx(u0, rel=1e-12)
    assert "holding the level" in ob.describe()
    for _ in range(200):
        sim.step()
    pa = sim.particles
    h_m = ob._column_depth(pa, ob.x_in + ob.level_probe)
    assert ob.level_probe == pytest.approx(max(12 * ob.dx, 0.2 * ob.depth))
    assert abs(h_m - ob.depth) < 0.1 * ob.depth and abs(ob.level - ob.depth) < 0.1 * ob.depth
    gain = math.sqrt(G / ob.depth_volume)
    assert ob.u_in == pytest.approx(max(0.0, ob.u_integral + LEVEL_GAIN * gain
                                           * (ob.depth_volume - ob.level)),
                                    rel=1e-12)
    assert ob.u_in != u0  # it has reacted to the flow
    buf = pa.kind == BUFFER
    assert np.allclose(pa.u[buf & (pa.x < ob.x_in)], ob.u_in)
    sim.check()
    bal = sim.mass_balance()
    assert bal["count_initial"] + bal["count_in"] - bal["count_out"] == bal["count_stored"]
    for bad in (dict(inflow_q=0.05), dict(inflow_head=0.1, inflow_level=0.12)):
        with pytest.raises(CaseError, match=r"geometry\.inflow_control"):
            _weir_sim(upstream="inflow", inflow_control="level", **bad)
    with pytest.raises(CaseError, match=r"geometry\.inflow_control"):
        _weir_sim(tank_length=0.6, inflow_control="level")


def test_level_law_damps_the_storage_mode(monkeypatch):
    """The lumped storage-mode model of the level control (reach storage, crest rating
    1.5 q/H, filter, PI law).  Reference: the 1.7 m deep G2-H075-3.0 reach (h_c/h_s = 7.5,
    q = 1.32 m²/s, H = 0.85 m) at dx = 0.01 m with the integral time at 0.5 s swung slowly
    with a period of about 3 s (ninth session, docs/open_boundaries.md); the model must give
    that period within 20 % and a light damping, and with the module's 1.5 s a damping ratio
    of at least 0.55 on that reach and on the validation and group-1 reaches."""
    from sphillway import open_boundaries as obm
    reaches = [(1.72, 1.7, 1.32, 0.85), (1.72, 2.9, 1.32, 0.85),  # group 2, crest storage too
               (0.46, 0.8, 0.025, 0.06), (0.58, 0.8, 0.13, 0.18),  # Hager-Schwalt heads
               (0.5, 0.8, 0.1, 0.15), (0.54, 1.1, 0.23, 0.3)]  # Meireles-Matos, group 1
    for reach in reaches:
        period, zeta = obm.level_control_storage_mode(*reach)
        assert zeta >= 0.55 and 4.0 < period < 8.0, (reach, period, zeta)
    monkeypatch.setattr(obm, "LEVEL_INTEGRAL", 0.5)
    period, zeta = obm.level_control_storage_mode(1.72, 1.7, 1.32, 0.85)
    assert period == pytest.approx(3.0, rel=0.2) and zeta < 0.25
    with pytest.raises(ValueError, match="head"):
        obm.level_control_storage_mode(1.0, 1.0, 0.5, 0.0)


def test_reach_floor_raises_the_inflow_reach():
    """``reach_floor``: the reach floor, the buffer and the fluid start that high; the inflow
    sees a weir ``weir_height - reach_floor`` high (its critical-flow q includes the larger
    approach velocity); the upstream-head section measures from the raised floor."""
    sim = _weir_sim(upstream="inflow", inflow_head=0.1, reach_floor=0.12, reach_length=0.6)
    ob, pa, lay = sim.open_boundaries, sim.particles, sim.layout
    assert ob.z_bottom == pytest.approx(0.12)
    assert ob.depth == pytest.approx(0.18)  # 0.2 - 0.12 + 0.1, whole rows of 0.02 m
    assert ob.q == pytest.approx(discharge_from_head(0.1, 0.08, G), rel=1e-12)
    assert ob.q > discharge_from_head(0.1, 0.2, G)
    walls = lay.walls[0]
    assert walls[0, 1] == pytest.approx(0.12) and walls[1].tolist() == pytest.approx([0, 0.12])
    fluid = pa.kind == FLUID
    assert pa.z[fluid].min() == pytest.approx(0.12 + 0.5 * 0.02)  # cell centres above it
    assert pa.z[pa.kind == BUFFER].min() == pytest.approx(0.12 + 0.5 * 0.02)
    assert lay.hydraulic["bottom_z"] == pytest.approx(0.12)
    assert (pa.kind == FLUID).sum() < (_weir_sim(upstream="inflow", inflow_head=0.1,
                                                 reach_length=0.6).particles.kind == FLUID).sum()
    for _ in range(20):
        sim.step()
    sim.check()
    for bad in (dict(upstream="inflow", inflow_head=0.1, reach_floor=0.15),  # < 3 dx below
                dict(tank_length=0.6, reach_floor=0.1)):
        with pytest.raises(CaseError, match=r"geometry\.reach_floor"):
            _weir_sim(**bad)


def test_initial_flow_starts_the_reach_at_the_inflow_velocity():
    """``initial_flow``: every initial fluid particle of the reach moves at the buffer velocity
    ``q/d`` (uniform flow, the depth the flux sees), none without it; a tank cannot."""
    sim = _weir_sim(upstream="inflow", inflow_head=0.1, reach_floor=0.12, reach_length=0.6,
                    inflow_control="level", initial_flow=True)
    ob, pa = sim.open_boundaries, sim.particles
    fluid = pa.kind == FLUID
    assert ob.u_in == pytest.approx(ob.q / ob.depth_volume, rel=1e-12)
    assert np.all(pa.u[fluid] == ob.u_in) and np.all(pa.w[fluid] == 0.0)
    rest = _weir_sim(upstream="inflow", inflow_head=0.1, reach_floor=0.12, reach_length=0.6,
                     inflow_control="level").particles
    assert np.all(rest.u[rest.kind == FLUID] == 0.0)
    with pytest.raises(CaseError, match=r"geometry\.initial_flow"):
        _weir_sim(tank_length=0.6, initial_flow=True)


def test_outlet_reach_moves_the_deletion_line():
    """``outlet_reach``: fluid is deleted that far past the floor end instead of 2h."""
    sim = _weir_sim(tank_length=0.6, outlet_reach=0.3)
    ob = sim.open_boundaries
    assert ob.x_out == pytest.approx(sim.layout.meta["x_end"] + 0.3)
    assert _weir_sim(tank_length=0.6).open_boundaries.x_out == pytest.approx(
        sim.layout.meta["x_end"] + 2 * sim.constants.h)
    with pytest.raises(CaseError, match=r"geometry\.outlet_reach"):
        _weir_sim(tank_length=0.6, outlet_reach=0.6)  # beyond the domain margin
    with pytest.raises(ValueError, match="reach"):
        sphillway.open_boundaries.Outflow(x=1.0, mode="buffer", reach=0.2)
