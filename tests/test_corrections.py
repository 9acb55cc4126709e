"""Kernel corrections and density filters (issue 3).

References: exact reproduction properties of the operators (Shepard: constant fields; MLS and
gradient correction: linear fields), the algebra of the linearised Riemann problem, and the
unfiltered scheme for equal states.
"""

import numpy as np
import pytest

import sphillway
from sphillway.corrections import make_density_filter, sph_gradient
from sphillway.equations import (
    continuity,
    pressure_gradient,
    riemann_continuity,
    riemann_continuity_along,
    riemann_pair_jumps,
    riemann_dissipation_limiter,
    riemann_pressure_gradient,
    riemann_star_state,
    riemann_star_state_split,
    riemann_pair_state,
)
from sphillway.geometry import Layout
from sphillway.neighbours import build_cell_list, cell_size
from sphillway.constants import GRADIENT_FALLBACK_SIGMA

DX = 0.01
H = 1.3 * DX


def block(nx=24, nz=16, jitter=0.0, seed=0):
    """A rectangular block of particles: its top row is a free surface, its edges and corners
    have truncated kernel supports."""
    g = np.meshgrid(np.arange(nx) * DX, np.arange(nz) * DX)
    x, z = (a.ravel().copy() for a in g)
    if jitter:
        rng = np.random.default_rng(seed)
        x += jitter * DX * rng.uniform(-1, 1, x.size)
        z += jitter * DX * rng.uniform(-1, 1, z.size)
    return x, z


def run_filter(method, x, z, rho, mass):
    cl = build_cell_list(x, z, cell_size(H))
    out = np.empty_like(x)
    make_density_filter("cubic_spline", method)(
        x, z, rho, mass, np.zeros(x.size, np.int8), cl.order, cl.cell_start, cl.cell_of,
        cl.ncx, cl.ncz, H, out)
    return out


def interior(x, z, margin=2 * H):
    return ((x > x.min() + margin) & (x < x.max() - margin)
            & (z > z.min() + margin) & (z < z.max() - margin))


def test_shepard_reproduces_a_constant_field_at_every_particle():
    x, z = block(jitter=0.2)
    rng = np.random.default_rng(1)
    mass = DX * DX * 1000.0 * rng.uniform(0.9, 1.1, x.size)  # unequal masses
    rho = np.full(x.size, 1003.7)
    out = run_filter("shepard", x, z, rho, mass)
    assert np.abs(out / rho - 1.0).max() < 1e-12
    # and it does change a non-constant field (the filter is not the identity)
    rho2 = 1000.0 + 5.0 * np.sin(40 * x)
    assert np.abs(run_filter("shepard", x, z, rho2, mass) - rho2).max() > 1e-2


def test_mls_reproduces_a_linear_density_field_at_interior_particles():
    x, z = block(jitter=0.2, seed=2)
    rho = 1000.0 + 80.0 * x - 35.0 * z
    mass = rho * DX * DX
    out = run_filter("mls", x, z, rho, mass)
    inner = interior(x, z)
    assert inner.sum() > 100
    assert np.abs(out - rho)[inner].max() < 1e-10 * 1000.0
    # Shepard does not (its error is first order in the gradient at the edges)
    shep = run_filter("shepard", x, z, rho, mass)
    assert np.abs(shep - rho).max() > 1e-3


@pytest.mark.parametrize("where", ["free_surface", "corner"])
def test_gradient_correction_exact_for_linear_fields_on_truncated_supports(where):
    """Exact wherever the fallback leaves L_a = M_a⁻¹ in place: at the free surface
    (σ_min(M) ≈ 0.45-0.54 here) with the default fallback 0.3, at this corner (σ_min 0.21)
    with the fallback at 0.1; the default gives the corner up (tested below)."""
    x, z = block(jitter=0.15, seed=3)
    f = 2.5 * x - 1.25 * z + 0.3
    vol = np.full(x.size, DX * DX)
    tol = 0.1 if where == "corner" else None
    gx, gz = sph_gradient(x, z, f, vol, H, corrected=True, tol=tol)
    top = z > z.max() - 0.5 * DX - 0.15 * DX
    if where == "free_surface":
        sel = top & (x > x.min() + 3 * H) & (x < x.max() - 3 * H)
    else:
        sel = (x < x.min() + 1.2 * DX) & (z < z.min() + 1.2 * DX)
    assert sel.sum() >= 1
    assert np.abs(gx[sel] - 2.5).max() < 1e-10
    assert np.abs(gz[sel] + 1.25).max() < 1e-10
    # the plain SPH gradient is far off there (the truncated support)
    ux, uz = sph_gradient(x, z, f, vol, H, corrected=False)
    assert np.abs(uz[sel] + 1.25).max() > 0.1


def test_gradient_correction_default_fallback_gives_up_a_corner_not_the_surface():
    """With the default fallback (σ_min(M) <= 0.3, chosen for the dam-break front tip, a
    corner of the water) the corner of a jittered block, σ_min 0.21, uses the plain gradient
    exactly, while the free surface stays corrected."""
    assert GRADIENT_FALLBACK_SIGMA == 0.3
    x, z = block(jitter=0.15, seed=3)
    f = 2.5 * x - 1.25 * z + 0.3
    vol = np.full(x.size, DX * DX)
    gx, gz = sph_gradient(x, z, f, vol, H, corrected=True)
    ux, uz = sph_gradient(x, z, f, vol, H, corrected=False)
    corner = np.argmin((x - x.min()) ** 2 + (z - z.min()) ** 2)  # the corner particle itself
    assert (gx[corner], gz[corner]) == (ux[corner], uz[corner])
    assert abs(uz[corner] + 1.25) > 0.1  # and the plain gradient is far off there
    surface = (z > z.max() - 0.65 * DX) & (x > x.min() + 3 * H) & (x < x.max() - 3 * H)
    assert np.abs(gz[surface] + 1.25).max() < 1e-10


def test_force_loop_gradient_correction_matrix_makes_linear_gradients_exact():
    """The matrix the fused loop accumulates (and the simulation inverts) is the one that
    makes the corrected gradient exact: L_a M_a = I at every particle."""
    sim = _blob_sim({"kernel_correction": "gradient"})
    sim.evaluate()
    pa, f = sim.particles, sim.forces
    m = np.stack([[f["m_xx"], f["m_xz"]], [f["m_zx"], f["m_zz"]]])
    l_ = np.stack([[pa.c_xx, pa.c_xz], [pa.c_zx, pa.c_zz]])
    prod = np.einsum("ijn,jkn->ikn", l_, m)
    det = f["m_xx"] * f["m_zz"] - f["m_xz"] * f["m_zx"]
    sigma_min = np.linalg.svd(np.moveaxis(m, -1, 0), compute_uv=False).min(axis=1)
    ok = sigma_min > GRADIENT_FALLBACK_SIGMA
    assert ok.mean() > 0.95
    assert np.abs(prod - np.eye(2)[:, :, None])[:, :, ok].max() < 1e-10
    # near-singular moments fall back to the plain gradient
    assert np.array_equal(l_[:, :, ~ok], np.broadcast_to(np.eye(2)[:, :, None],
                                                         (2, 2, int((~ok).sum()))))
    # the free surface really is truncated: det M well below the bulk value 1 there
    assert det.min() < 0.4 and det.max() > 0.9


def test_riemann_star_pressure_above_mean_when_approaching_below_when_receding():
    z_a, z_b = 1000.0 * 20.0, 1010.0 * 21.0
    p_a, p_b = 500.0, 800.0
    mean = (z_b * p_a + z_a * p_b) / (z_a + z_b)
    _, p_approach = riemann_star_state(0.3, -0.2, p_a, p_b, z_a, z_b)  # U_a > U_b
    _, p_recede = riemann_star_state(-0.3, 0.2, p_a, p_b, z_a, z_b)
    assert p_approach > mean + 1.0
    assert p_recede < mean - 1.0
    # equal states: P* = P and U* = U
    u_star, p_star = riemann_star_state(0.25, 0.25, 700.0, 700.0, z_a, z_a)
    assert u_star == pytest.approx(0.25, rel=1e-15) and p_star == pytest.approx(700.0, rel=1e-15)


def test_split_star_state_is_the_star_state_with_its_own_jumps():
    """Means of one state, jumps of another: with the jumps of the same state it is the
    acoustic star state (to round-off); a zero velocity jump leaves the weighted mean
    pressure, a zero pressure jump the weighted mean velocity."""
    z_a, z_b = 1000.0 * 20.0, 1010.0 * 21.0
    inv = 1.0 / (z_a + z_b)
    args = (0.3, -0.2, 500.0, 800.0, z_a, z_b)
    want = riemann_star_state(*args)
    got = riemann_star_state_split(*args, inv, 500.0 - 800.0, 0.3 - (-0.2))
    assert got == pytest.approx(want, rel=1e-14)
    u_star, p_star = riemann_star_state_split(*args, inv, 0.0, 0.0)
    assert p_star == pytest.approx((z_b * 500.0 + z_a * 800.0) * inv, rel=1e-15)
    assert u_star == pytest.approx((z_a * 0.3 - z_b * 0.2) * inv, rel=1e-15)


def test_riemann_pair_state_projects_on_the_pair_line():
    """The pair state by hand: e = (r_b - r_a)/|r_ab|, U = u·e, jumps of the lagged state
    projected on e (and limited when asked), then the split star state."""
    z_a, z_b, rho_sum, eta = 1000.0 * 20.0, 1010.0 * 21.0, 2010.0, 3.0
    dx, dz = -0.006, 0.008  # r_a - r_b, |r_ab| = 0.01
    ua, wa, ub, wb = 0.3, -0.1, -0.2, 0.4
    du_l, dw_l, dp_l = 0.45, -0.55, -250.0
    ex, ez = 0.6, -0.8
    un_a, un_b = ua * ex + wa * ez, ub * ex + wb * ez
    jump = du_l * ex + dw_l * ez
    inv = 1.0 / (z_a + z_b)
    for limited in (False, True):
        got = riemann_pair_state(dx, dz, 100.0, ua, wa, ub, wb, du_l, dw_l, 500.0, 800.0, dp_l,
                                 z_a, z_b, rho_sum, limited, eta)
        j = jump * (riemann_dissipation_limiter(jump, rho_sum, inv, eta) if limited else 1.0)
        want = (ex, ez, un_a, un_b,
                *riemann_star_state_split(un_a, un_b, 500.0, 800.0, z_a, z_b, inv, dp_l, j))
        assert got == pytest.approx(want, rel=1e-13, abs=1e-15)
    assert 0.0 < riemann_dissipation_limiter(jump, rho_sum, inv, eta) < 1.0  # the limiter acts


def test_riemann_pair_jumps_equal_the_pair_state():
    """The pair loop's form, ``(U_a - U*, U* - U_b, P*)`` from ``U_a - U_b = -u_ab·r_ab/r`` and
    the projected lagged jumps, equals :func:`riemann_pair_state` to round-off, with and
    without the limiter, for approaching and receding pairs; and the continuity along the
    pair line equals the vector form."""
    rng = np.random.default_rng(3)
    eta = 3.0
    for _ in range(50):
        dx, dz = rng.uniform(-0.01, 0.01, 2)
        r = np.hypot(dx, dz)
        ua, wa, ub, wb, du_l, dw_l = rng.uniform(-2.0, 2.0, 6)
        p_a, p_b, dp_l = rng.uniform(-500.0, 3000.0, 3)
        rho_a, rho_b = rng.uniform(980.0, 1030.0, 2)
        z_a, z_b = rho_a * 20.0 * (rho_a / 1000.0) ** 3, rho_b * 20.0 * (rho_b / 1000.0) ** 3
        for limited in (False, True):
            ex, ez, un_a, un_b, u_star, p_star = riemann_pair_state(
                dx, dz, 1.0 / r, ua, wa, ub, wb, du_l, dw_l, p_a, p_b, dp_l, z_a, z_b,
                rho_a + rho_b, limited, eta)
            udotr = (ua - ub) * dx + (wa - wb) * dz
            got = riemann_pair_jumps(-udotr / r, -(du_l * dx + dw_l * dz) / r, dp_l, p_a, p_b,
                                     z_a, z_b, 1.0 / (z_a + z_b), rho_a + rho_b, limited, eta)
            scale = 1.0 + abs(un_a) + abs(un_b) + abs(dp_l) / (z_a + z_b)
            assert got[0] == pytest.approx(un_a - u_star, abs=1e-13 * scale)
            assert got[1] == pytest.approx(u_star - un_b, abs=1e-13 * scale)
            assert got[2] == pytest.approx(p_star, rel=1e-12, abs=1e-9)
            f = -3.0e5
            gx, gz = f * dx, f * dz
            vec = riemann_continuity(1e-4, rho_a, got[0] * ex, got[0] * ez, gx, gz)
            along = riemann_continuity_along(1e-4, rho_a, got[0], -(dx * gx + dz * gz) / r)
            assert along == pytest.approx(vec, rel=1e-12, abs=1e-12)


def test_riemann_dissipation_limiter_zhang_2017():
    """β/c̄ = min(η max(ΔU, 0), c̄)/c̄ with c̄ = (Z_a + Z_b)/(ρ_a + ρ_b): by hand."""
    rho_a, rho_b, c_a, c_b = 1000.0, 1010.0, 20.0, 21.0
    z_a, z_b = rho_a * c_a, rho_b * c_b
    c_mean = (z_a + z_b) / (rho_a + rho_b)
    args = (rho_a + rho_b, 1.0 / (z_a + z_b), 3.0)
    assert riemann_dissipation_limiter(-0.5, *args) == 0.0  # receding
    assert riemann_dissipation_limiter(0.0, *args) == 0.0
    assert riemann_dissipation_limiter(0.4, *args) == pytest.approx(3.0 * 0.4 / c_mean,
                                                                    rel=1e-14)
    assert riemann_dissipation_limiter(50.0, *args) == 1.0  # capped


def test_riemann_pair_terms_reduce_to_standard_for_equal_states():
    rho, p, m = 1002.0, 640.0, 0.1
    gx, gz = -3.0e3, 1.5e3
    assert riemann_pressure_gradient(m, p, rho, rho) == pytest.approx(
        pressure_gradient(m, p / rho**2, p / rho**2), rel=1e-14)
    # u_a - u* for equal normal velocities is tangential: it cannot meet ∇W (along e)
    e = np.array([gx, gz]) / np.hypot(gx, gz)
    t = np.array([-e[1], e[0]])
    du_tangential = 0.4 * t
    std = continuity(m, *(2 * du_tangential), gx, gz)  # u_ab = 2 x (u_a - u*) tangentially
    rie = riemann_continuity(m / rho, rho, *du_tangential, gx, gz)
    assert abs(std) < 1e-9 and abs(rie) < 1e-9


def _blob_sim(physics, n=16):
    case = sphillway.Case.from_dict({
        "case": {"kind": "still_tank"}, "particles": {"dx": DX},
        "physics": {"gravity": 0.0, "c0": 10.0, **physics}, "run": {"t_end": 1.0}})
    x, z = block(n, n, jitter=0.2, seed=5)
    layout = Layout(x, z, walls=[], particle_volume=DX * DX, still_water_level=0.0,
                    depth=0.2, height_scale=0.2, domain=(-10, 10, -10, 10))
    return sphillway.Simulation(case, layout=layout)


def test_riemann_loop_equals_standard_loop_for_equal_states():
    """Uniform velocity, density and pressure on an irregular particle set: the Riemann
    scheme's forces equal the standard ones (the pressure term is not zero there)."""
    sims = [_blob_sim({"density_filter": df, "viscosity": "laminar", **extra})
            for df, extra in (("none", {}), ("riemann", {}),
                              ("riemann", {"riemann_limiter": True}))]
    for s in sims:
        pa = s.particles
        pa.u[:] = 0.3
        pa.w[:] = -0.1
        pa.u_old[:] = 0.3
        pa.w_old[:] = -0.1
        pa.rho[:] = pa.rho_old[:] = 1001.0
        pa.p[:] = s.constants.b_tait * ((1001.0 / 1000.0) ** 7 - 1.0)
        s.evaluate()
    a = sims[0].forces
    assert np.abs(a["ax"]).max() > 1.0  # a real, non-zero pressure force
    for b in (sims[1].forces, sims[2].forces):  # with and without the limiter
        for key in ("ax", "az"):
            assert np.abs(a[key] - b[key]).max() <= 1e-10 * np.abs(a[key]).max()
        assert np.abs(b["drho"]).max() < 1e-8


def test_riemann_limiter_removes_the_jump_between_receding_particles():
    """A uniformly expanding blob (u = k (r - r0), equal densities and pressures): every pair
    recedes, so the limited Riemann solver's momentum equals the standard scheme's, while
    the acoustic one's does not (its jump ``Z_a Z_b (U_a - U_b)/(Z_a + Z_b)`` is negative
    for every pair)."""
    sims = [_blob_sim({"density_filter": df, "viscosity": "laminar", **extra})
            for df, extra in (("none", {}), ("riemann", {}),
                              ("riemann", {"riemann_limiter": True}))]
    for s in sims:
        pa = s.particles
        pa.u[:] = pa.u_old[:] = 0.5 * (pa.x - pa.x.mean())
        pa.w[:] = pa.w_old[:] = 0.5 * (pa.z - pa.z.mean())
        pa.rho[:] = pa.rho_old[:] = 1001.0
        pa.p[:] = s.constants.b_tait * ((1001.0 / 1000.0) ** 7 - 1.0)
        s.evaluate()
    std, acoustic, limited = (s.forces for s in sims)
    # laminar viscosity is linear in u and the same in all three; compare the whole force
    scale = np.abs(std["ax"]).max()
    assert scale > 1.0
    assert np.abs(acoustic["ax"] - std["ax"]).max() > 1e-3 * scale
    for key in ("ax", "az"):
        assert np.abs(limited[key] - std[key]).max() <= 1e-10 * scale


@pytest.mark.parametrize("filt", ["shepard", "mls"])
def test_filters_applied_every_filter_interval_to_fluid_only(filt):
    sim = _blob_sim({"density_filter": filt, "filter_interval": 5})
    pa = sim.particles
    calls = []
    original = sim.apply_density_filter
    sim.apply_density_filter = lambda: (calls.append(sim.step_count), original())
    for _ in range(12):
        sim.step()
    assert calls == [5, 10]
