"""Particle shifting (``physics.shifting = "fickian"``, :mod:`sphillway.corrections`):
``δr_a = -A h |u_a| Δt ∇C_a`` with ``∇C_a = Σ_b V_b [1 + R (W_ab/W(Δx))^n] ∇_a W_ab``, off
where the position divergence ``∇·r_a = -Σ_b V_b r_ab·∇_a W_ab`` is below the surface
threshold, and without its part towards a repulsive wall.

References: the two sums by brute force over every pair (NumPy, all particles, 1e-9); the
regular lattice, on which ``∇C = 0`` in the interior by symmetry and ``∇·r`` is 2 in the bulk
of a 2D block; and a disordered block that repeated shifts must make more regular."""

import numpy as np
import pytest

import sphillway
from sphillway.boundaries import drop_wallward_shift
from sphillway.case import CaseError
from sphillway.corrections import (SHIFTING_ANTI_CLUMPING, SHIFTING_ANTI_CLUMPING_POWER,
                                   SHIFTING_MAX_DENSITY_CHANGE, SHIFTING_MAX_FRACTION,
                                   apply_particle_shift, make_particle_shifting,
                                   make_shift_density_change)
from sphillway.kernels import cubic_spline_w, cubic_spline_wf
from sphillway.neighbours import build_cell_list, cell_size, occupied_neighbourhood

DX, N = 0.01, 16
H = 1.3 * DX
RHO = 1000.0
COEF, SURFACE, DT, SPEED = 2.0, 1.5, 1e-4, 2.0


def block(jitter=0.0, seed=1):
    g = np.arange(N) * DX
    x, z = [a.ravel().copy() for a in np.meshgrid(g, g)]
    if jitter:
        rng = np.random.default_rng(seed)
        x += rng.uniform(-jitter, jitter, x.size) * DX
        z += rng.uniform(-jitter, jitter, z.size) * DX
    return x, z


def shift(x, z, u=None, kind=None, w=None, rho=None, grad_out=None):
    n = x.size
    u = np.full(n, SPEED) if u is None else u
    w = np.zeros(n) if w is None else w
    kind = np.zeros(n, dtype=np.int64) if kind is None else kind
    rho = np.full(n, RHO) if rho is None else rho
    mass = rho * DX * DX
    cl = build_cell_list(x, z, cell_size(H))
    gx, gz, sx, sz, div = (np.zeros(n) for _ in range(5))
    grad = np.zeros((4, n)) if grad_out is None else grad_out
    make_particle_shifting("cubic_spline")(x, z, u, w, rho, mass, kind, cl.order,
                                           cl.cell_start, cl.cell_of, cl.ncx, cl.ncz, H, DX,
                                           COEF, SURFACE, DT, gx, gz, div, sx, sz, grad)
    return sx, sz, div


def brute_force(x, z, u):
    """``∇C``, ``∇·r`` and the shift summed over all pairs with NumPy (no cell list),
    with the surface rule written out: no shift at a surface particle, only the part normal
    to ``-Σ ∇C`` of the surface neighbours next to one."""
    dx = x[:, None] - x[None, :]
    dz = z[:, None] - z[None, :]
    r = np.hypot(dx, dz)
    wf = np.vectorize(lambda rr: cubic_spline_wf(rr, H))
    w, f = wf(r)
    inside = (r < 2 * H) & (r > 0)
    w, f = np.where(inside, w, 0.0), np.where(inside, f, 0.0)
    vol = DX * DX
    div = -(vol * f * r * r).sum(axis=1)
    clump = 1 + SHIFTING_ANTI_CLUMPING * (w / cubic_spline_w(DX, H)) ** SHIFTING_ANTI_CLUMPING_POWER
    gcx = (vol * f * clump * dx).sum(axis=1)
    gcz = (vol * f * clump * dz).sum(axis=1)
    d = COEF * H * np.abs(u) * DT
    sx, sz = -d * gcx, -d * gcz
    surface = div < SURFACE
    for a in range(x.size):
        nb = inside[a] & surface
        if surface[a] or not nb.any():
            continue
        n = -np.array([gcx[nb].sum(), gcz[nb].sum()])
        n /= np.hypot(*n)
        s_n = sx[a] * n[0] + sz[a] * n[1]
        sx[a] -= s_n * n[0]
        sz[a] -= s_n * n[1]
    s = np.hypot(sx, sz)
    cap = np.minimum(1.0, SHIFTING_MAX_FRACTION * DX / np.maximum(s, 1e-300))
    return np.where(surface, 0.0, sx * cap), np.where(surface, 0.0, sz * cap), div


def test_shift_matches_brute_force_sums():
    x, z = block(jitter=0.25)
    u = np.linspace(0.5, 3.0, x.size)
    sx, sz, div = shift(x, z, u=u)
    bx, bz, bdiv = brute_force(x, z, u)
    np.testing.assert_allclose(div, bdiv, rtol=0, atol=1e-9)
    scale = np.abs(bx).max()
    assert scale > 0
    np.testing.assert_allclose(sx, bx, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(sz, bz, rtol=0, atol=1e-9 * scale)


def test_shifted_particles_carry_their_fields_to_first_order():
    """The velocity gradients the shift is carried with are the SPH sums ``Σ_b V_b
    (u_b - u_a) ∇_a W_ab`` (brute force, 1e-9), and :func:`apply_particle_shift` adds
    ``δr·∇u`` to ``u, w`` and the density change to ``ρ``, and the same to the Verlet
    levels."""
    x, z = block(jitter=0.25, seed=3)
    n = x.size
    u = 1.0 + 0.5 * x - 2.0 * z + 3.0 * x * z
    w = -0.3 + 1.5 * x * x
    rho = RHO * (1.0 + 0.01 * (0.2 - z))
    grad = np.zeros((4, n))
    sx, sz, _ = shift(x, z, u=u, w=w, rho=rho, grad_out=grad)
    moved = np.hypot(sx, sz) > 0
    assert moved.sum() > n // 2
    dx = x[:, None] - x[None, :]
    dz = z[:, None] - z[None, :]
    r = np.hypot(dx, dz)
    f = np.vectorize(lambda rr: cubic_spline_wf(rr, H)[1])(r)
    f = np.where((r < 2 * H) & (r > 0), f, 0.0)
    vol = (rho * DX * DX / rho)[None, :]  # V_b = m_b/ρ_b
    for row, phi in enumerate((u, u, w, w)):
        comp = dx if row % 2 == 0 else dz
        ref = (vol * (phi[None, :] - phi[:, None]) * f * comp).sum(axis=1)
        np.testing.assert_allclose(grad[row][moved], ref[moved], rtol=0,
                                   atol=1e-9 * np.abs(ref).max())
    fields = [a.copy() for a in (x, z, u, w, rho)]
    levels = (u.copy() - 1.0, w.copy() + 1.0, rho.copy() - 5.0)
    before = [a.copy() for a in levels]
    drho = np.linspace(-1.0, 1.0, n)
    pressure = np.zeros(n)
    apply_particle_shift(*fields, pressure, sx, sz, grad, drho, levels, RHO, 1e5, 7.0)
    for i, (phi, inc) in enumerate(((u, sx * grad[0] + sz * grad[1]),
                                    (w, sx * grad[2] + sz * grad[3]), (rho, drho))):
        np.testing.assert_allclose(fields[2 + i], phi + inc, rtol=0, atol=1e-12 * np.abs(phi).max())
        np.testing.assert_allclose(levels[i], before[i] + inc, rtol=0,
                                   atol=1e-12 * np.abs(phi).max())
    np.testing.assert_allclose(pressure, 1e5 * ((fields[4] / RHO) ** 7 - 1.0), rtol=1e-12)
    np.testing.assert_allclose(fields[0], x + sx, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(fields[1][~moved], z[~moved])


def density_change(x, z, sx, sz, rho=None):
    n = x.size
    rho = np.full(n, RHO) if rho is None else rho
    cl = build_cell_list(x, z, cell_size(H))
    out = np.zeros(n)
    make_shift_density_change("cubic_spline")(x, z, rho * DX * DX, np.zeros(n, dtype=np.int64),
                                              cl.order, cl.cell_start, cl.cell_of, cl.ncx,
                                              cl.ncz, H, rho, sx, sz, out)
    return out


def test_shift_density_change_is_the_kernel_sum_change():
    """``Δρ_a = Σ_b m_b (δr_a - δr_b)·∇_a W_ab`` against the brute-force sum (1e-9) on a
    disordered block with random shifts, capped at SHIFTING_MAX_DENSITY_CHANGE ρ; and for a
    uniform dilation ``δr = ε (r - r_c)`` it is ``-ρ ∇·δr = -2 ε ρ`` in the interior (within
    the lattice's 2 % normalisation)."""
    x, z = block(jitter=0.25, seed=5)
    rng = np.random.default_rng(2)
    sx, sz = rng.normal(0, 2e-5, x.size), rng.normal(0, 2e-5, x.size)
    out = density_change(x, z, sx, sz)
    dx = x[:, None] - x[None, :]
    dz = z[:, None] - z[None, :]
    r = np.hypot(dx, dz)
    f = np.vectorize(lambda rr: cubic_spline_wf(rr, H)[1])(r)
    f = np.where((r < 2 * H) & (r > 0), f, 0.0)
    ref = (RHO * DX * DX * f * ((sx[:, None] - sx[None, :]) * dx
                                + (sz[:, None] - sz[None, :]) * dz)).sum(axis=1)
    cap = SHIFTING_MAX_DENSITY_CHANGE * RHO
    assert (np.abs(ref) > cap).any() and (np.abs(ref) < cap).any()
    np.testing.assert_allclose(out, np.clip(ref, -cap, cap), rtol=0, atol=1e-9 * cap)

    x, z = block()
    eps = 2e-4
    c = 0.5 * (N - 1) * DX
    out = density_change(x, z, eps * (x - c), eps * (z - c))
    ix, iz = np.rint(x / DX), np.rint(z / DX)
    interior = (ix >= 3) & (ix < N - 3) & (iz >= 3) & (iz < N - 3)
    np.testing.assert_allclose(out[interior], -2 * eps * RHO, rtol=0.02)


def test_regular_lattice_interior_is_not_shifted_and_surface_is_found():
    x, z = block()
    sx, sz, div = shift(x, z)
    ix, iz = np.rint(x / DX).astype(int), np.rint(z / DX).astype(int)
    interior = (ix >= 3) & (ix < N - 3) & (iz >= 3) & (iz < N - 3)
    edge = (ix == 0) | (iz == 0) | (ix == N - 1) | (iz == N - 1)
    # ∇·r of a full support: 2 to within the lattice's discrete normalisation (< 2 %)
    assert np.all(np.abs(div[interior] - 2.0) < 0.04)
    assert np.all(div[edge] < SURFACE)
    np.testing.assert_array_equal(sx[edge], 0.0)
    np.testing.assert_array_equal(sz[edge], 0.0)
    # ∇C vanishes by symmetry: the shift is round-off next to the bulk displacement scale
    assert np.abs(np.hypot(sx, sz)[interior]).max() < 1e-15
    # the row below the surface has ∇C along the surface normal (1.9, a truncated support),
    # which the surface rule removes: no shift out through the surface
    # (away from the block's top corners, whose surface normals lean sideways)
    below_top = (iz == N - 2) & (ix >= 5) & (ix < N - 5)
    assert np.all((div[below_top] > SURFACE) & (div[below_top] < 1.95))
    assert np.abs(sz[below_top]).max() < 1e-15


def test_still_particles_are_not_shifted():
    x, z = block(jitter=0.25)
    sx, sz, _ = shift(x, z, u=np.zeros(x.size))
    assert not sx.any() and not sz.any()


def test_repeated_shifts_regularise_a_disordered_block():
    """A block with ±0.3 dx jitter, shifted 200 times in place (no flow): the spread of the
    interior particles' nearest-neighbour distance must fall by at least half, and the
    concentration gradient with it."""
    x, z = block(jitter=0.3, seed=7)
    ix, iz = np.rint(x / DX), np.rint(z / DX)
    interior = (ix >= 4) & (ix < N - 4) & (iz >= 4) & (iz < N - 4)

    def spread(x, z):
        d = np.hypot(x[:, None] - x[None, :], z[:, None] - z[None, :])
        np.fill_diagonal(d, np.inf)
        return d.min(axis=1)[interior].std()

    def grad_c(x, z):
        bx, bz, _ = brute_force(x, z, np.full(x.size, SPEED))
        return np.hypot(bx, bz)[interior].mean()

    s0, g0 = spread(x, z), grad_c(x, z)
    for _ in range(200):
        sx, sz, _ = shift(x, z)
        x += sx
        z += sz
    assert spread(x, z) < 0.5 * s0
    assert grad_c(x, z) < 0.5 * g0


def test_shift_towards_a_repulsive_wall_is_dropped():
    """A wall along z = 0 with normal +z: a particle at z = dx keeps the tangential part of
    its shift and loses the part towards the wall; shifting away from it is kept, and a
    particle beyond 2h of every wall particle is not touched."""
    wx = np.arange(-5, 6) * DX
    wz = np.zeros(wx.size)
    wnx, wnz = np.zeros(wx.size), np.ones(wx.size)
    wc = build_cell_list(wx, wz, cell_size(H), (wx.min(), wx.max(), -0.1, 0.1))
    near = occupied_neighbourhood(wc)
    x = np.array([0.0, 0.0, 0.0])
    z = np.array([DX, DX, 3 * H])
    sx = np.array([1e-5, 1e-5, 1e-5])
    sz = np.array([-2e-5, 2e-5, -2e-5])
    kind = np.zeros(3, dtype=np.int64)
    drop_wallward_shift(x, z, kind, sx, sz, wx, wz, wnx, wnz, wc.order, wc.cell_start, wc.ncx,
                        wc.ncz, wc.x0, wc.z0, wc.size, near, H)
    np.testing.assert_allclose(sx, [1e-5, 1e-5, 1e-5])
    np.testing.assert_allclose(sz, [0.0, 2e-5, -2e-5], atol=1e-20)


def test_shifting_case_keys_are_checked():
    base = {"case": {"kind": "still_tank"}, "particles": {"dx": 0.01}, "run": {"t_end": 1.0}}
    with pytest.raises(CaseError, match="physics.shifting_coef"):
        sphillway.Case.from_dict({**base, "physics": {"shifting": "fickian",
                                                      "shifting_coef": 20.0}})
    with pytest.raises(CaseError, match="physics.shifting"):
        sphillway.Case.from_dict({**base, "physics": {"shifting": "lind"}})


def test_simulation_shifts_moving_water_only_below_the_surface():
    """A dam-break column, 40 steps with shifting on: some fluid particles got a shift, none
    of the surface particles (∇·r < 1.5) did, and the positions differ from the same run
    without shifting."""
    def run(shifting):
        case = sphillway.Case.from_dict({
            "case": {"kind": "dam_break"}, "particles": {"dx": 0.02},
            "physics": {"shifting": shifting, "density_filter": "delta_fourtakas",
                        "xsph": 0.0},
            "run": {"t_end": 1.0, "threads": 1}})
        sim = sphillway.Simulation(case)
        for _ in range(40):
            sim.step()
        return sim

    on, off = run("fickian"), run("none")
    f = on.forces
    fluid = on.particles.kind == 0
    shifted = np.hypot(f["shift_x"], f["shift_z"]) > 0
    assert shifted[fluid].any()
    assert not (shifted & (f["div_r"] < SURFACE)).any()
    a = np.argsort(on.particles.id)
    b = np.argsort(off.particles.id)
    moved = np.hypot(on.particles.x[a] - off.particles.x[b], on.particles.z[a] - off.particles.z[b])
    assert moved.max() > 0
