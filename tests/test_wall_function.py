"""The log-law wall function on repulsive walls (``physics.wall_function = "log_law"``).

References: the law of the wall itself (the returned friction velocity must satisfy the
linear sublayer, the smooth log law or Nikuradse's fully rough law it was solved from), and a
brute-force numpy evaluation of the stress each wall particle hands to the water: the
mass-weighted sum of the accelerations must equal ``ρ0 Σ_k u_τ,k² Δb_k`` to round-off.
"""

import math

import numpy as np
import pytest

from sphillway.boundaries import (KARMAN, LOG_LAW_E, SUBLAYER_Y_PLUS,
                                  WALL_FUNCTION_MIN_DISTANCE, WALL_FUNCTION_MIN_SUPPORT,
                                  full_wall_support,
                                  log_law_friction_velocity, make_wall_function)
from sphillway.case import Case, CaseError
from sphillway.kernels import get_kernel
from sphillway.neighbours import build_cell_list, cell_size, occupied_neighbourhood

NU = 1.0e-6


@pytest.mark.parametrize("U, y", [(0.7, 0.01), (0.7, 0.005), (2.0, 0.003), (0.3, 0.02)])
def test_friction_velocity_satisfies_the_smooth_log_law(U, y):
    u_tau = log_law_friction_velocity(U, y, NU, 0.0)
    y_plus = y * u_tau / NU
    assert y_plus > SUBLAYER_Y_PLUS
    assert U / u_tau == pytest.approx(math.log(LOG_LAW_E * y_plus) / KARMAN, rel=1e-9)


def test_friction_velocity_in_the_viscous_sublayer_and_at_the_joint():
    # y⁺ = 3: u⁺ = y⁺, so u_τ = sqrt(ν U / y)
    U, y = 0.01, 0.001
    assert log_law_friction_velocity(U, y, NU, 0.0) == pytest.approx(math.sqrt(NU * U / y),
                                                                     rel=1e-12)
    # the two laws meet at y⁺ = 11.53 (u⁺ = 11.53 on both sides): continuous within 0.1 %
    assert SUBLAYER_Y_PLUS == pytest.approx(math.log(LOG_LAW_E * SUBLAYER_Y_PLUS) / KARMAN,
                                            rel=1e-12)
    assert SUBLAYER_Y_PLUS == pytest.approx(11.53, abs=0.01)
    y = 0.001
    U_joint = SUBLAYER_Y_PLUS ** 2 * NU / y
    below = log_law_friction_velocity(U_joint * 0.9999, y, NU, 0.0)
    above = log_law_friction_velocity(U_joint * 1.0001, y, NU, 0.0)
    assert above == pytest.approx(below, rel=1e-3)
    assert log_law_friction_velocity(0.0, y, NU, 0.0) == 0.0


def test_rough_wall_takes_the_larger_of_nikuradse_and_the_smooth_law():
    U, y, k_s = 0.7, 0.01, 0.002
    rough = log_law_friction_velocity(U, y, NU, k_s)
    assert U / rough == pytest.approx(math.log(30.0 * y / k_s) / KARMAN, rel=1e-12)
    assert rough > log_law_friction_velocity(U, y, NU, 0.0)
    # a tiny roughness (k_s⁺ ~ 0.04) leaves the smooth law in charge
    assert log_law_friction_velocity(U, y, NU, 1e-6) == log_law_friction_velocity(U, y, NU, 0.0)


def _block_over_a_floor(U, dx=0.01, h_factor=1.3, nx=30, nz=8, rho0=1000.0):
    """A fluid lattice (first row dx/2 above z = 0) moving at U over a floor of wall particles
    0.75 dx below z = 0 with normals +z; returns everything the pass needs."""
    h = h_factor * dx
    gx, gz = np.meshgrid((np.arange(nx) + 0.5) * dx, (np.arange(nz) + 0.5) * dx)
    x, z = gx.ravel(), gz.ravel()
    n = x.size
    u = np.full(n, U)
    w = np.zeros(n)
    rho = np.full(n, rho0)
    mass = np.full(n, rho0 * dx * dx)
    kind = np.zeros(n, dtype=np.int8)
    wx = np.arange(-5, nx + 5) * dx + 0.5 * dx
    wz = np.full(wx.size, -0.75 * dx)
    wnx, wnz, wdb = np.zeros(wx.size), np.ones(wx.size), np.full(wx.size, dx)
    return dict(x=x, z=z, u=u, w=w, rho=rho, mass=mass, kind=kind, wx=wx, wz=wz, wnx=wnx,
                wnz=wnz, wdb=wdb, h=h, dx=dx, rho0=rho0)


def _run_pass(b, k_s=0.0):
    cl = build_cell_list(b["x"], b["z"], cell_size(b["h"]))
    wc = build_cell_list(b["wx"], b["wz"], cell_size(b["h"]))
    near = occupied_neighbourhood(wc)
    ax = np.zeros(b["x"].size)
    az = np.zeros(b["x"].size)
    shear = np.zeros(b["wx"].size)
    make_wall_function("cubic_spline")(
        b["x"], b["z"], b["u"], b["w"], b["rho"], b["mass"], b["kind"],
        cl.order, cl.cell_start, cl.ncx, cl.ncz, cl.x0, cl.z0, cl.size,
        b["wx"], b["wz"], b["wnx"], b["wnz"], b["wdb"],
        wc.order, wc.cell_start, wc.ncx, wc.ncz, wc.x0, wc.z0, wc.size, near,
        b["h"], 0.75 * b["dx"], WALL_FUNCTION_MIN_DISTANCE * b["dx"], NU, k_s,
        WALL_FUNCTION_MIN_SUPPORT * full_wall_support("cubic_spline", b["h"], b["dx"],
                                                      0.75 * b["dx"]),
        shear, ax, az)
    return ax, az, shear


def _brute_force_stress(b, U):
    """ρ0 Σ_k u_τ,k² Δb_k over the wall particles that see enough water (numpy, per pair)."""
    W = get_kernel("cubic_spline").w
    expected = 0.0
    for k in range(b["wx"].size):
        dxk, dzk = b["x"] - b["wx"][k], b["z"] - b["wz"][k]
        r = np.hypot(dxk, dzk)
        front = (r < 2 * b["h"]) & (dzk > 0)
        vw = b["mass"][front] / b["rho"][front] * np.array([W(ri, b["h"]) for ri in r[front]])
        if vw.sum() < WALL_FUNCTION_MIN_SUPPORT * full_wall_support(
                "cubic_spline", b["h"], b["dx"], 0.75 * b["dx"]):
            continue
        y = np.sum(vw * np.maximum(dzk[front] - 0.75 * b["dx"], 0.0)) / vw.sum()
        y = max(y, WALL_FUNCTION_MIN_DISTANCE * b["dx"])
        expected += b["rho0"] * log_law_friction_velocity(abs(U), y, NU, 0.0) ** 2 * b["dx"]
    return expected


@pytest.mark.parametrize("U", [0.7, -0.4])
def test_wall_shear_total_equals_brute_force_log_law_stress(U):
    b = _block_over_a_floor(U)
    ax, az, _ = _run_pass(b)
    expected = _brute_force_stress(b, U)
    total = np.sum(b["mass"] * ax)
    assert expected > 0
    # the force opposes the flow, has no normal part on a floor, and is the walls' stress
    assert total == pytest.approx(-math.copysign(expected, U), rel=1e-10)
    assert np.all(np.sign(ax[ax != 0]) == -np.sign(U))
    assert np.max(np.abs(az)) == 0.0
    # it acts on the water next to the wall only (within 2h of the wall row)
    assert np.all(ax[b["z"] > 2 * b["h"] - 0.75 * b["dx"]] == 0.0)


def test_wall_shear_of_water_squeezed_onto_the_wall_line_stays_bounded():
    """A film of one row lying on the wall line (1e-9 m in front of it, as water pressed into
    a step's corner): the law is read at WALL_FUNCTION_MIN_DISTANCE dx, not at 1e-9 m, where
    the viscous sublayer's u_τ² = ν U / y would be 10⁶ times larger (the blow-up of a
    spillway at dx = 0.005 m).  Reference: the brute-force stress with the same floor."""
    U = 3.0
    b = _block_over_a_floor(U, nz=1)
    b["z"] = np.full(b["x"].size, 1e-9)
    ax, az, _ = _run_pass(b)
    expected = _brute_force_stress(b, U)
    assert expected > 0
    assert np.sum(b["mass"] * ax) == pytest.approx(-expected, rel=1e-10)
    floor = log_law_friction_velocity(U, WALL_FUNCTION_MIN_DISTANCE * b["dx"], NU, 0.0)
    unfloored = log_law_friction_velocity(U, 1e-9, NU, 0.0)
    assert unfloored ** 2 > 1e4 * floor ** 2
    # a few m/s² (the log law at a quarter spacing), not the 10⁶ of the unfloored sublayer
    assert np.max(np.abs(ax)) < 50.0


def test_wall_shear_zero_for_water_at_rest_or_beyond_reach():
    b = _block_over_a_floor(0.0)
    ax, az, shear = _run_pass(b)
    assert not ax.any() and not az.any() and not shear.any()
    b = _block_over_a_floor(0.7)
    b["z"] = b["z"] + 0.1  # lifted 0.1 m off the floor
    ax, az, shear = _run_pass(b)
    assert not ax.any() and not shear.any()


def test_wall_function_needs_repulsive_walls():
    raw = {"case": {"kind": "still_tank"}, "particles": {"dx": 0.02},
           "physics": {"boundary": "dynamic", "wall_function": "log_law"},
           "run": {"t_end": 0.1}}
    with pytest.raises(CaseError, match="physics.wall_function"):
        Case.from_dict(raw)
    raw["physics"]["boundary"] = "repulsive"
    assert Case.from_dict(raw).physics["wall_function"] == "log_law"
    raw["physics"]["wall_roughness"] = 0.5
    with pytest.raises(CaseError, match="physics.wall_roughness"):
        Case.from_dict(raw)


def _tank(wall_function):
    return Case.from_dict({
        "case": {"kind": "still_tank"},
        "geometry": {"length": 0.6, "depth": 0.1, "height": 0.2},
        "particles": {"dx": 0.01},
        "physics": {"wall_function": wall_function},
        "run": {"t_end": 0.1},
    })


def test_simulation_applies_the_floor_stress_to_water_sliding_over_it():
    """Water in a tank, all of it given U = 0.5 m/s along the floor: one force evaluation with
    the wall function differs from one without by the floor's stress alone,
    ``-ρ0 u_τ² L`` (N/m, L the floor's length of wall particles), with ``u_τ`` bracketed by
    the log law at the first row's distance (dx/2) and at 2 dx; the side walls see no
    velocity along them."""
    from sphillway import Simulation

    U = 0.5
    sims = [Simulation(_tank(w)) for w in ("none", "log_law")]
    for s in sims:
        s.particles.u[:] = U
        s.evaluate()
    pa = sims[0].particles
    dax = sims[1].forces["ax"] - sims[0].forces["ax"]
    daz = sims[1].forces["az"] - sims[0].forces["az"]
    total = np.sum(pa.mass * dax)
    dx = 0.01
    # the floor's wall particles, and the two corner ones (normals at 45°) that share it
    w = sims[1].walls
    floor = np.sum(w.spacing[w.nz > 0.99])
    corners = np.sum(w.spacing[(w.nz > 0.5) & (w.nz < 0.99)])
    assert floor == pytest.approx(0.6, abs=2 * dx)
    hi = 1000.0 * log_law_friction_velocity(U, 0.5 * dx, NU, 0.0) ** 2 * (floor + corners)
    lo = 1000.0 * log_law_friction_velocity(U, 2.0 * dx, NU, 0.0) ** 2 * floor
    assert lo < -total < hi
    # it acts along the floor only, and only near it
    assert abs(np.sum(pa.mass * daz)) < 1e-9 * abs(total)
    assert np.all(dax[pa.z > 0.04] == 0.0)
