"""Kernel corrections and density filters (SPEC §1 "Corrections and density filters").

What lives where:

* The corrections applied *inside* the force loop -- zeroth-order kernel correction, kernel
  gradient correction, the Riemann solver and δ-SPH diffusion -- are terms of the fused loop
  (:func:`sphillway.scheme.make_interaction`, equations in :mod:`sphillway.equations`).  This
  module turns the moments that loop accumulates into the per-particle correction factors used
  by the next evaluation (:func:`kernel_correction_factors`,
  :func:`gradient_correction_factors`).
* The density *filters* -- Shepard and MLS, applied every ``physics.filter_interval`` steps
  -- are separate passes built by :func:`make_density_filter`.
* Particle shifting (``physics.shifting``), a displacement of the fluid particles after each
  step down the gradient of their concentration, is a separate pass built by
  :func:`make_particle_shifting`.
* :func:`sph_gradient` is the (corrected) SPH gradient of any particle field, used by the tests
  and available for post-processing.

Option names as in the case file: ``physics.kernel_correction`` is ``"none" | "kernel" |
"gradient"``, ``physics.density_filter`` is ``"none" | "shepard" | "mls" | "riemann" |
"delta" | "delta_fourtakas"``.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import njit, prange

from .constants import GRADIENT_FALLBACK_SIGMA
from .equations import invert_2x2, tait_pressure
from .kernels import kernel_id, kernel_w, kernel_wf
from .neighbours import neighbour_cell_rows

__all__ = ["DENSITY_FILTERS", "FILTER_PASSES", "LOOP_DENSITY_TERMS", "MLS_SINGULAR_TOL",
           "SHIFTING_MODELS", "SHIFTING_ANTI_CLUMPING", "SHIFTING_ANTI_CLUMPING_POWER",
           "SHIFTING_MAX_FRACTION", "SHIFTING_MAX_DENSITY_CHANGE", "make_density_filter",
           "make_particle_shifting", "make_shift_density_change", "apply_particle_shift",
           "kernel_correction_factors", "gradient_correction_factors", "sph_gradient"]

#: every value of ``physics.density_filter``
DENSITY_FILTERS = ("none", "shepard", "mls", "riemann", "delta", "delta_fourtakas")
#: the ones that are a separate pass every ``filter_interval`` steps
FILTER_PASSES = ("shepard", "mls")
#: density_filter → the continuity/momentum variant of the force loop
LOOP_DENSITY_TERMS = {"none": "none", "shepard": "none", "mls": "none", "riemann": "riemann",
                      "delta": "delta", "delta_fourtakas": "delta_fourtakas"}

#: ``|det A|`` (moments scaled by h) below which MLS falls back to Shepard.  In the bulk
#: ``det A`` is about 1e-2 for the cubic spline at h = 1.3 dx; an isolated particle has 0.
MLS_SINGULAR_TOL = 1e-6

#: every value of ``physics.shifting``
SHIFTING_MODELS = ("none", "fickian")
#: ``R`` and ``n`` of the anti-clumping term ``1 + R (W_ab/W(dx))^n`` of Lind et al. (2012)
SHIFTING_ANTI_CLUMPING = 0.2
SHIFTING_ANTI_CLUMPING_POWER = 4
#: largest shift of one step, as a fraction of the particle spacing (a guard against the
#: splash particles whose concentration gradient is that of a lone particle)
SHIFTING_MAX_FRACTION = 0.1
#: largest density change of one shift, as a fraction of the particle's density: in the bulk
#: a shift changes the density by well under 0.1 %; in a clump of splash particles, whose
#: neighbours sit a small fraction of dx away, the first-order change runs to 10-20 % a
#: step and, uncapped, blew the Meireles & Matos spillway up at its front (dx = 0.01 m)
SHIFTING_MAX_DENSITY_CHANGE = 0.002

_FLUID = 0
_WALL = 1


@njit(cache=True, parallel=True)
def kernel_correction_factors(shepard_sum, inv_sum):
    """``1/S_a`` from the Shepard sums ``S_a = Σ_b V_b W_ab`` (self included) of the last
    evaluation; a particle with an empty support keeps ``1``."""
    for a in prange(shepard_sum.shape[0]):
        s = shepard_sum[a]
        inv_sum[a] = 1.0 / s if s > 0.0 else 1.0


@njit(cache=True, parallel=True)
def gradient_correction_factors(m_xx, m_xz, m_zx, m_zz, l_xx, l_xz, l_zx, l_zz, tol):
    """``L_a = M_a⁻¹`` with ``M_a = Σ_b V_b ∇_a W_ab ⊗ (r_b - r_a)``; ``L_a = I`` (plain
    ``∇W``) where the smallest singular value ``σ_min(M_a) <= tol`` (near singular: corners,
    isolated or splash particles; :func:`sphillway.equations.invert_2x2`)."""
    for a in prange(m_xx.shape[0]):
        l_xx[a], l_xz[a], l_zx[a], l_zz[a] = invert_2x2(m_xx[a], m_xz[a], m_zx[a], m_zz[a],
                                                        tol)


@lru_cache(maxsize=None)
def make_density_filter(kernel: str, method: str):
    """Build the Shepard or MLS density filter for ``kernel``.

    The returned function ``filter(x, z, rho, mass, kind, order, cell_start, cell_of, ncx,
    ncz, h, rho_out)`` writes the filtered density of every particle into ``rho_out``
    (kg/m³).  Neighbours are all particles (fluid and dynamic wall); the caller applies the
    result to fluid particles only.

    ``"shepard"``: ``ρ_a = Σ_b m_b W_ab / Σ_b (m_b/ρ_b) W_ab`` (self included); reproduces a
    constant field exactly at every particle, free-surface ones included.

    ``"mls"`` (Dilts 1999; Colagrossi & Landrini 2003): ``ρ_a = Σ_b m_b W^MLS_ab``,
    ``W^MLS_ab = [β0 + β1x x_ab + β1z z_ab] W_ab``, ``β = A_a⁻¹ (1, 0, 0)ᵀ``,
    ``A_a = Σ_b (m_b/ρ_b) W_ab Ã_ab``, ``Ã = [[1, x, z], [x, x², xz], [z, xz, z²]]_ab``;
    reproduces linear fields exactly where the support is full enough.  Where ``|det A|``
    (coordinates scaled by ``h``) is below :data:`MLS_SINGULAR_TOL` it falls back to Shepard.
    """
    if method not in FILTER_PASSES:
        raise ValueError(f"density filter pass {method!r}; allowed: {', '.join(FILTER_PASSES)}")
    kid = kernel_id(kernel)
    use_mls = method == "mls"
    tol = MLS_SINGULAR_TOL

    @njit(cache=True, parallel=True, fastmath=True)
    def density_filter(x, z, rho, mass, kind, order, cell_start, cell_of, ncx, ncz, h,
                       rho_out):
        n = x.shape[0]
        support2 = 4.0 * h * h
        inv_h = 1.0 / h
        w_self = kernel_w(kid, 0.0, h)
        for a in prange(n):
            xa = x[a]
            za = z[a]
            v_a = mass[a] / rho[a]
            # Shepard sums (self included): Σ m W and Σ V W
            sum_mw = mass[a] * w_self
            sum_vw = v_a * w_self
            # MLS moment matrix (symmetric; coordinates scaled by 1/h) and the m W moments
            a01 = 0.0
            a02 = 0.0
            a11 = 0.0
            a12 = 0.0
            a22 = 0.0
            b1 = 0.0
            b2 = 0.0
            iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(cell_of[a], ncx, ncz)
            for iz in range(iz_lo, iz_hi + 1):
                row = iz * ncx
                for kk in range(cell_start[row + ix_lo], cell_start[row + ix_hi + 1]):
                    b = order[kk]
                    dx = xa - x[b]
                    dz = za - z[b]
                    r2 = dx * dx + dz * dz
                    if r2 >= support2 or b == a:
                        continue
                    w_ab = kernel_w(kid, math.sqrt(r2), h)
                    mw = mass[b] * w_ab
                    vw = mw / rho[b]
                    sum_mw += mw
                    sum_vw += vw
                    if use_mls:
                        sx = dx * inv_h
                        sz = dz * inv_h
                        a01 += vw * sx
                        a02 += vw * sz
                        a11 += vw * sx * sx
                        a12 += vw * sx * sz
                        a22 += vw * sz * sz
                        b1 += mw * sx
                        b2 += mw * sz
            shepard = sum_mw / sum_vw
            if use_mls:
                a00 = sum_vw
                b0 = sum_mw
                # β = A⁻¹ e0: the first column of the inverse, by cofactors
                c00 = a11 * a22 - a12 * a12
                c01 = a02 * a12 - a01 * a22
                c02 = a01 * a12 - a02 * a11
                det = a00 * c00 + a01 * c01 + a02 * c02
                if abs(det) > tol:
                    inv = 1.0 / det
                    rho_out[a] = (c00 * b0 + c01 * b1 + c02 * b2) * inv
                else:
                    rho_out[a] = shepard
            else:
                rho_out[a] = shepard

    return density_filter


@lru_cache(maxsize=None)
def _make_gradient(kernel: str):
    kid = kernel_id(kernel)

    @njit(cache=True, parallel=True)
    def gradient(x, z, f, vol, order, cell_start, cell_of, ncx, ncz, h, corrected, tol,
                 gfx, gfz):
        n = x.shape[0]
        support2 = 4.0 * h * h
        for a in prange(n):
            m_xx = 0.0
            m_xz = 0.0
            m_zx = 0.0
            m_zz = 0.0
            sx = 0.0
            sz = 0.0
            iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(cell_of[a], ncx, ncz)
            for iz in range(iz_lo, iz_hi + 1):
                row = iz * ncx
                for kk in range(cell_start[row + ix_lo], cell_start[row + ix_hi + 1]):
                    b = order[kk]
                    dx = x[a] - x[b]
                    dz = z[a] - z[b]
                    r2 = dx * dx + dz * dz
                    if r2 >= support2 or b == a:
                        continue
                    _, f_ab = kernel_wf(kid, math.sqrt(r2), h)
                    gx = f_ab * dx
                    gz = f_ab * dz
                    m_xx -= vol[b] * gx * dx
                    m_xz -= vol[b] * gx * dz
                    m_zx -= vol[b] * gz * dx
                    m_zz -= vol[b] * gz * dz
                    df = f[b] - f[a]
                    sx += vol[b] * df * gx
                    sz += vol[b] * df * gz
            if corrected:
                l_xx, l_xz, l_zx, l_zz = invert_2x2(m_xx, m_xz, m_zx, m_zz, tol)
                gfx[a] = l_xx * sx + l_xz * sz
                gfz[a] = l_zx * sx + l_zz * sz
            else:
                gfx[a] = sx
                gfz[a] = sz

    return gradient


def sph_gradient(x, z, f, vol, h, kernel="cubic_spline", corrected=True, tol=None):
    """SPH gradient ``∇f_a = L_a Σ_b V_b (f_b - f_a) ∇_a W_ab`` of a particle field ``f``.

    With ``corrected`` the kernel gradient correction ``L_a = M_a⁻¹`` (SPEC §1) makes it exact
    for linear fields at every particle whose ``M_a`` is invertible, including those with a
    truncated support (free surface, corners); otherwise ``L_a = I``.  ``vol`` are the particle
    volumes ``m/ρ`` (m² per m of span).  Returns ``(df/dx, df/dz)``.
    """
    from .neighbours import build_cell_list, cell_size

    x, z, f, vol = (np.ascontiguousarray(a, dtype=np.float64) for a in (x, z, f, vol))
    cl = build_cell_list(x, z, cell_size(h))
    gfx = np.empty_like(x)
    gfz = np.empty_like(x)
    _make_gradient(kernel)(x, z, f, vol, cl.order, cl.cell_start, cl.cell_of, cl.ncx, cl.ncz,
                           h, corrected, GRADIENT_FALLBACK_SIGMA if tol is None else tol,
                           gfx, gfz)
    return gfx, gfz


@lru_cache(maxsize=None)
def make_particle_shifting(kernel: str):
    """Build the Fickian particle-shifting pass for ``kernel`` (``physics.shifting =
    "fickian"``).

    Lagrangian particles follow the flow's strain and, in a shear layer, line up along the
    streamlines; the gaps and clumps this leaves are noise in every SPH sum.  Shifting moves
    each fluid particle a little down the gradient of the particle concentration ``C``
    (Lind et al. 2012; Skillen et al. 2013, the form of DualSPHysics):

        ``δr_a = -A h |u_a| Δt ∇C_a``,
        ``∇C_a = Σ_b V_b [1 + R (W_ab/W(Δx))^n] ∇_a W_ab``

    with ``A`` = ``physics.shifting_coef`` (2 in DualSPHysics), the anti-clumping term
    ``R`` = :data:`SHIFTING_ANTI_CLUMPING`, ``n`` = :data:`SHIFTING_ANTI_CLUMPING_POWER`, and
    ``|δr_a|`` at most :data:`SHIFTING_MAX_FRACTION` of ``Δx``.  Neighbours are all particles
    (fluid, dynamic / mDBC wall, open-boundary buffer); only fluid particles move.

    The free surface (Lind et al. 2012; Sun et al. 2017): there ``∇C`` points into the water
    and a shift would spread the surface outward.  A *surface* particle, whose position
    divergence ``∇·r_a = -Σ_b V_b r_ab·∇_a W_ab`` (2 in the bulk of a 2D lattice, about 1.3
    on its surface row) is below ``physics.shifting_surface`` (DualSPHysics's ``ShiftTFS``,
    1.5 in 2D), is not shifted.  A particle with a surface particle within its support (the
    rows below the surface, ``∇·r`` about 1.9 on the second) keeps only the part of its shift
    along the surface, ``δr ← (I - n⊗n) δr``, with ``n`` the direction of
    ``-Σ_b ∇C_b`` over those surface neighbours (the outward normal of the surface there).

    A shifted particle takes the velocity of the place it is moved to, to first order,
    ``u_a ← u_a + δr_a·∇u_a`` with ``∇u_a = Σ_b V_b (u_b - u_a) ∇_a W_ab`` (Lind et al.
    2012), and its density changes as the shift moves it and its neighbours
    (:func:`make_shift_density_change`).
    Repulsive walls are not particles and leave a concentration deficit next to them;
    :func:`sphillway.boundaries.drop_wallward_shift` removes the part of the shift that would
    move a particle towards such a wall.

    The returned function is ``shift(x, z, u, w, rho, mass, kind, order, cell_start, cell_of,
    ncx, ncz, h, dl, coef, surface_div, dt, gcx, gcz, div_r, sx, sz, grad)``: it
    writes ``∇C`` (1/m) into ``gcx, gcz``, ``∇·r`` into ``div_r``, the shift (m) into
    ``sx, sz`` (0 for all but the shifted fluid particles) and ``∇u, ∇w`` into the rows of
    ``grad`` (shape ``(4, n)``: ``∂u/∂x, ∂u/∂z, ∂w/∂x, ∂w/∂z``).  It moves
    nothing itself: :func:`apply_particle_shift` does, once the wall rule has had its say.
    """
    kid = kernel_id(kernel)
    clump = SHIFTING_ANTI_CLUMPING
    power = SHIFTING_ANTI_CLUMPING_POWER
    max_fraction = SHIFTING_MAX_FRACTION

    @njit(cache=True, parallel=True, fastmath=True, error_model="numpy")
    def shift(x, z, u, w, rho, mass, kind, order, cell_start, cell_of, ncx, ncz, h, dl, coef,
              surface_div, dt, gcx, gcz, div_r, sx, sz, grad):
        n = x.shape[0]
        support2 = 4.0 * h * h
        inv_w_dl = 1.0 / kernel_w(kid, dl, h)
        max_shift = max_fraction * dl
        # pass 1: concentration gradient, position divergence and ∇u, ∇w of every particle
        for a in prange(n):
            xa = x[a]
            za = z[a]
            ua = u[a]
            wa = w[a]
            g_x = 0.0
            g_z = 0.0
            div = 0.0
            gu_x = 0.0
            gu_z = 0.0
            gw_x = 0.0
            gw_z = 0.0
            iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(cell_of[a], ncx, ncz)
            for iz in range(iz_lo, iz_hi + 1):
                row = iz * ncx
                for kk in range(cell_start[row + ix_lo], cell_start[row + ix_hi + 1]):
                    b = order[kk]
                    dx = xa - x[b]
                    dz = za - z[b]
                    r2 = dx * dx + dz * dz
                    if r2 >= support2 or b == a:
                        continue
                    w_ab, f_ab = kernel_wf(kid, math.sqrt(r2), h)
                    v_f = mass[b] / rho[b] * f_ab  # V_b ∇_a W_ab = v_f (r_a - r_b)
                    div -= v_f * r2
                    d_u = (u[b] - ua) * v_f
                    d_w = (w[b] - wa) * v_f
                    gu_x += d_u * dx
                    gu_z += d_u * dz
                    gw_x += d_w * dx
                    gw_z += d_w * dz
                    ratio = w_ab * inv_w_dl
                    v_f *= 1.0 + clump * ratio ** power
                    g_x += v_f * dx
                    g_z += v_f * dz
            gcx[a] = g_x
            gcz[a] = g_z
            div_r[a] = div
            grad[0, a] = gu_x
            grad[1, a] = gu_z
            grad[2, a] = gw_x
            grad[3, a] = gw_z
        # pass 2: the shift, along the surface where a surface particle is near
        for a in prange(n):
            sx[a] = 0.0
            sz[a] = 0.0
            if kind[a] != _FLUID or div_r[a] < surface_div:
                continue
            xa = x[a]
            za = z[a]
            n_x = 0.0
            n_z = 0.0
            near_surface = False
            iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(cell_of[a], ncx, ncz)
            for iz in range(iz_lo, iz_hi + 1):
                row = iz * ncx
                for kk in range(cell_start[row + ix_lo], cell_start[row + ix_hi + 1]):
                    b = order[kk]
                    dx = xa - x[b]
                    dz = za - z[b]
                    if dx * dx + dz * dz >= support2 or b == a:
                        continue
                    if div_r[b] < surface_div and kind[b] == _FLUID:
                        near_surface = True
                        n_x -= gcx[b]
                        n_z -= gcz[b]
            d = coef * h * math.sqrt(u[a] * u[a] + w[a] * w[a]) * dt
            s_x = -d * gcx[a]
            s_z = -d * gcz[a]
            if near_surface:
                norm = math.sqrt(n_x * n_x + n_z * n_z)
                if norm > 0.0:
                    n_x /= norm
                    n_z /= norm
                    s_n = s_x * n_x + s_z * n_z
                    s_x -= s_n * n_x
                    s_z -= s_n * n_z
                else:
                    s_x = 0.0
                    s_z = 0.0
            s = math.sqrt(s_x * s_x + s_z * s_z)
            if s > max_shift:
                s_x *= max_shift / s
                s_z *= max_shift / s
            sx[a] = s_x
            sz[a] = s_z

    return shift


@lru_cache(maxsize=None)
def make_shift_density_change(kernel: str):
    """Build the pass that gives each particle the density change of a shift.

    Continuity follows the particles' velocity, not their shift, so it does not see the
    compression a shift makes: the density a shift leaves is that of the kernel sum at the
    moved positions, ``Δρ_a = Σ_b m_b (δr_a - δr_b)·∇_a W_ab`` to first order (the
    arbitrary-Lagrangian-Eulerian continuity of the shifting velocity, Sun et al. 2019;
    for a shift alone it also carries ``ρ`` along its gradient).  Without it shifting and
    the pressure both relieve each compression: on the Meireles & Matos reservoir at
    dx = 0.01 m the reservoir held 30 % more particles per unit area after 5 s while their
    density fell, and the level control let in a fifth of the water.  With it some of that
    drift is left (3-9 % in 6 s at the bottom of the reservoir, docs/validation.md,
    "Particle shifting"): the option is experimental.

    The returned function is ``density_change(x, z, mass, kind, order, cell_start, cell_of,
    ncx, ncz, h, rho, sx, sz, drho)`` (``sx, sz`` the shifts before they are applied;
    ``drho`` kg/m³, 0 for the particles that are not fluid, and at most
    :data:`SHIFTING_MAX_DENSITY_CHANGE` of ``ρ_a`` either way).
    """
    kid = kernel_id(kernel)
    max_change = SHIFTING_MAX_DENSITY_CHANGE

    @njit(cache=True, parallel=True, fastmath=True, error_model="numpy")
    def density_change(x, z, mass, kind, order, cell_start, cell_of, ncx, ncz, h, rho, sx,
                       sz, drho):
        n = x.shape[0]
        support2 = 4.0 * h * h
        for a in prange(n):
            drho[a] = 0.0
            if kind[a] != _FLUID:
                continue
            xa = x[a]
            za = z[a]
            sxa = sx[a]
            sza = sz[a]
            d = 0.0
            iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(cell_of[a], ncx, ncz)
            for iz in range(iz_lo, iz_hi + 1):
                row = iz * ncx
                for kk in range(cell_start[row + ix_lo], cell_start[row + ix_hi + 1]):
                    b = order[kk]
                    dx = xa - x[b]
                    dz = za - z[b]
                    r2 = dx * dx + dz * dz
                    if r2 >= support2 or b == a:
                        continue
                    f_ab = kernel_wf(kid, math.sqrt(r2), h)[1]
                    d += mass[b] * f_ab * ((sxa - sx[b]) * dx + (sza - sz[b]) * dz)
            cap = max_change * rho[a]
            drho[a] = min(max(d, -cap), cap)

    return density_change


@njit(cache=True, parallel=True)
def apply_particle_shift(x, z, u, w, rho, p, sx, sz, grad, drho, levels, rho0, b_tait,
                         gamma):
    """Move each fluid particle by its shift ``(sx, sz)`` (m), carry ``u, w`` to the new
    place to first order, ``u ← u + δr·∇u`` (``grad`` from :func:`make_particle_shifting`),
    add the density change ``drho`` (:func:`make_shift_density_change`) and update the
    pressure ``p`` from it (Tait, ``rho0, b_tait, gamma``).  ``levels`` is
    ``(u_old, w_old, ρ_old)`` of the Verlet integrator (each given the same increment, so
    the leapfrog chains stay consistent), or three empty arrays."""
    has_levels = levels[0].shape[0] == x.shape[0]
    for a in prange(x.shape[0]):
        s_x = sx[a]
        s_z = sz[a]
        d_r = drho[a]
        if s_x == 0.0 and s_z == 0.0 and d_r == 0.0:
            continue  # its pressure is the integrator's Tait pressure already
        x[a] += s_x
        z[a] += s_z
        d_u = s_x * grad[0, a] + s_z * grad[1, a]
        d_w = s_x * grad[2, a] + s_z * grad[3, a]
        u[a] += d_u
        w[a] += d_w
        rho[a] += d_r
        p[a] = tait_pressure(rho[a], rho0, b_tait, gamma)
        if has_levels:
            levels[0][a] += d_u
            levels[1][a] += d_w
            levels[2][a] += d_r
