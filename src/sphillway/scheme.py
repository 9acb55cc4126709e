"""Composition of the physics terms into one fused neighbour loop per configuration.

:func:`make_interaction` takes the options of a run (kernel, viscosity model, density term,
kernel correction) and returns one ``@njit(parallel=True)`` function that, in a single gather
over each particle's neighbours, evaluates continuity (standard, Riemann or with δ-SPH
diffusion), the momentum terms, XSPH, the viscous time-step factor, the velocity gradient needed
by the SPS stress and the moments needed by the kernel corrections.  The options are Python
constants captured by the closure, so Numba compiles away the branches of terms that are off:
there is no per-pair option test at run time.  Compiled loops are cached per configuration (in
memory and on disk).

:func:`make_pair_interaction` builds the same physics as a loop that meets each pair once
and adds the contributions to both particles (the solver's default, about 30 % faster);
:func:`make_interaction`, where each particle gathers all its neighbours, is the reference
it is tested against.

Two per-particle quantities are lagged by one force evaluation to keep a single neighbour pass:
the SPS stress (as in DualSPHysics) and the kernel-correction factors (the Shepard sum
``S_a = Σ_b V_b W_ab`` or the gradient-correction matrix ``L_a = M_a⁻¹``).  In one step a
particle moves about ``CFL·h·|u|/c ≈ 0.03 h``, so the lag changes them by far less than the
corrections themselves; before the first step the simulation runs the loop once to measure
them at the initial state.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import njit, prange

from .equations import (
    artificial_viscosity,
    continuity,
    delta_sph_diffusion,
    hydrostatic_density_difference,
    laminar_viscosity,
    pressure_gradient,
    riemann_continuity,
    riemann_continuity_along,
    riemann_pair_jumps,
    riemann_pair_state,
    riemann_pressure_gradient,
    sound_speed,
    sps_stress,
    tensile_correction,
    tensile_stress,
    viscous_time_step_factor,
    xsph_velocity,
)
from .kernels import kernel_id, kernel_w, kernel_wf
from .neighbours import CELL_REACH, neighbour_cell_rows

__all__ = ["VISCOSITY_MODELS", "DENSITY_TERMS", "KERNEL_CORRECTIONS",
           "make_interaction", "make_pair_interaction", "time_step"]

#: viscosity option → (laminar term, SPS term, artificial viscosity)
VISCOSITY_MODELS = {
    "laminar_sps": (True, True, False),
    "laminar": (True, False, False),
    "artificial": (False, False, True),
}

#: Continuity/momentum variants evaluated inside the loop (Shepard and MLS are separate
#: filter passes, :mod:`sphillway.corrections`).
DENSITY_TERMS = ("none", "riemann", "riemann_limited", "delta", "delta_fourtakas")

#: ``η`` of the Zhang et al. (2017) limiter of the Riemann pressure jump
#: (:func:`sphillway.equations.riemann_dissipation_limiter`; their value).
RIEMANN_LIMITER_ETA = 3.0

KERNEL_CORRECTIONS = ("none", "kernel", "gradient")


_FLUID = 0
_WALL = 1


def _term_switches(kernel, viscosity, density_term, kernel_correction, tensile=False):
    """The options of a run, checked, as the constants the loop factories compile in:
    the kernel code and one switch per term."""
    if viscosity not in VISCOSITY_MODELS:
        raise ValueError(
            f"physics.viscosity = {viscosity!r}; allowed: {', '.join(VISCOSITY_MODELS)}"
        )
    if density_term not in DENSITY_TERMS:
        raise ValueError(
            f"density term {density_term!r}; allowed: {', '.join(DENSITY_TERMS)}")
    if kernel_correction not in KERNEL_CORRECTIONS:
        raise ValueError(f"physics.kernel_correction = {kernel_correction!r}; "
                         f"allowed: {', '.join(KERNEL_CORRECTIONS)}")
    use_laminar, use_sps, use_artificial = VISCOSITY_MODELS[viscosity]
    return (kernel_id(kernel), use_laminar, use_sps, use_artificial,
            density_term in ("riemann", "riemann_limited"),
            density_term in ("delta", "delta_fourtakas"),
            density_term == "delta_fourtakas", kernel_correction == "kernel",
            kernel_correction == "gradient", density_term == "riemann_limited", bool(tensile))


@lru_cache(maxsize=None)
def make_interaction(kernel: str, viscosity: str, density_term: str = "none",
                     kernel_correction: str = "none", tensile: bool = False):
    """Build the fused interaction loop for one configuration.

    The returned function has the signature::

        interact(x, z, u, w, rho, p, mass, kind, txx, txz, tzz,            # state
                 c_xx, c_xz, c_zx, c_zz,                                     # lagged corrections
                 order, cell_start, cell_of, ncx, ncz,                       # cell list
                 h, c0, rho0, nu0, alpha, dl, cs, ci, gx_body, gz_body,     # constants
                 delta, gravity, u_lag, w_lag, rho_lag, p_lag,               # dissipation
                 drho, ax, az, xu, xw, cv, txx_new, txz_new, tzz_new,       # outputs
                 m_xx, m_xz, m_zx, m_zz,
                 p_rho2, vol, imp)                                          # scratch

    ``u_lag, w_lag, rho_lag, p_lag`` is the state the *dissipative* parts of the δ-SPH and
    Riemann terms and the artificial viscosity act on: the current one, except with the
    Verlet integrator, which passes the older level ``n-1``.  A dissipative term advanced by
    the leapfrog ``φ^{n+1} = φ^{n-1} + 2Δt D(φ^n)`` is unconditionally unstable (still water
    blows up in 0.4 s with δ-SPH and in 20 steps with the Riemann solver); with
    ``D(φ^{n-1})`` each leapfrog chain takes a forward-Euler step of ``2Δt``, stable for
    ``2Δt c/h`` well below 1.  The artificial viscosity on level ``n`` is not converged in
    time at CFL 0.3 either: the Koshizuka & Oka dam break with ``α = 0.5`` read its front
    4-7 % behind the symplectic integrator's and with ``α ≥ 0.7`` stopped at the density
    guard; on level ``n-1`` Verlet and symplectic agree within 0.1 %
    (``tests/test_dam_break.py``).  The laminar term (``ν = 10⁻⁶`` m²/s, far too weak to
    matter) stays on level ``n``; the SPS stress, lagged by one evaluation, is on ``n-1``.
    The Riemann star state is split accordingly into its impedance-weighted means (current
    state) and its jumps ``Z_a Z_b (U_a - U_b)`` and ``P_a - P_b`` (lagged state),
    :func:`~sphillway.equations.riemann_star_state_split`; with the current state passed as
    lagged it is :func:`~sphillway.equations.riemann_star_state` (to round-off).
    ``density_term = "riemann_limited"`` scales the lagged pressure jump by
    :func:`~sphillway.equations.riemann_dissipation_limiter` (Zhang et al. 2017, ``η`` =
    :data:`RIEMANN_LIMITER_ETA`) of the lagged velocity jump.

    ``tensile`` adds Monaghan's artificial stress to the pressure term of every pair
    (:func:`~sphillway.equations.tensile_correction`, ``f_ab = W_ab/W(dl)``, ``dl`` the
    particle spacing).

    ``txx, txz, tzz`` are ``τ/ρ²`` (see :func:`sphillway.equations.sps_stress`).  Fluid
    particles get every term; dynamic wall particles (``kind == 1``) only the continuity term;
    ``xu, xw`` is the XSPH correction (without ``ε``), ``cv`` the viscous time-step factor.

    Kernel correction, ``c_*`` in / ``m_*`` out (both ignored for ``"none"``):

    ``"kernel"`` (zeroth order, Bonet & Lok 1999): ``c_xx = 1/S`` with ``S_a = Σ_b V_b W_ab``
        (self included); every gradient of the pair is scaled by ``(1/S_a + 1/S_b)/2``, the
        symmetric form, so momentum stays exactly conserved.  ``m_xx`` receives the new ``S``.
    ``"gradient"``: ``∇̃_a W_ab = L_a ∇_a W_ab`` with ``L_a = M_a⁻¹``,
        ``M_a = Σ_b V_b ∇_a W_ab ⊗ (r_b - r_a)`` (``c`` holds ``L``, ``m`` receives the new
        ``M``; see :func:`sphillway.corrections.gradient_correction_factors`).  Continuity
        and the velocity gradient use ``L_a ∇W_ab``, which makes them exact for linear
        velocity fields; the momentum terms use ``½(L_a + L_b) ∇W_ab``, which keeps them
        antisymmetric (momentum conserved) -- with ``L_a`` alone the dam break blew up at
        t = 0.05 s where the free surface leaves the wall.  The velocity gradient is the
        mass-weighted one, ``∇̃u_a = -(1/ρ_a) Σ_b m_b u_ab ⊗ L_a ∇_a W_ab``, so that the
        continuity ``Σ_b m_b u_ab·L_a ∇_a W_ab`` is exactly ``-ρ_a tr(∇̃u_a)``: the pair
        loop sums the gradient only and takes the density rate from its trace once per
        particle (without the Riemann solver, whose continuity uses the star velocity).

    Compiled with ``fastmath``: results are identical run to run at a fixed thread count
    among runs that load the loop from Numba's cache (each particle sums its own neighbours
    in a fixed order), but a loop compiled in the running process can differ from the
    cached one in the last bit, which chaotic flows grow into another realisation
    (docs/output.md, "Resume").  This gather loop is the
    reference; the solver uses :func:`make_pair_interaction` unless ``run.neighbour_loop =
    "gather"``.
    """
    (kid, use_laminar, use_sps, use_artificial, use_riemann, use_delta, use_fourtakas,
     use_shepard_kc, use_gradient_kc, use_limiter, use_tensile) = _term_switches(
        kernel, viscosity, density_term, kernel_correction, tensile)
    eta = RIEMANN_LIMITER_ETA

    @njit(parallel=True, cache=True, fastmath=True, error_model="numpy")
    def interact(x, z, u, w, rho, p, mass, kind, txx, txz, tzz,
                 c_xx, c_xz, c_zx, c_zz,
                 order, cell_start, cell_of, ncx, ncz,
                 h, c0, rho0, nu0, alpha, dl, cs, ci, gx_body, gz_body,
                 delta, gravity, u_lag, w_lag, rho_lag, p_lag,
                 drho, ax, az, xu, xw, cv, txx_new, txz_new, tzz_new,
                 m_xx, m_xz, m_zx, m_zz,
                 p_rho2, vol, imp):
        n = x.shape[0]
        support2 = 4.0 * h * h
        eta2 = 0.01 * h * h
        delta_h_c0 = delta * h * c0
        w_self = kernel_w(kid, 0.0, h)
        inv_w_dx = 1.0 / kernel_w(kid, dl, h)  # tensile correction: f_ab = W_ab/W(dx)
        # per-particle factors, computed once instead of once per pair
        for a in prange(n):
            p_rho2[a] = p[a] / (rho[a] * rho[a])
            vol[a] = mass[a] / rho[a]
            if use_riemann:
                imp[a] = rho[a] * sound_speed(rho[a], rho0, c0)  # acoustic impedance ρc
        for a in prange(n):
            xa = x[a]
            za = z[a]
            ua = u[a]
            wa = w[a]
            rho_a = rho[a]
            p_a = p[a]
            fluid_a = kind[a] != _WALL
            p_rho2_a = p_rho2[a]
            tens_a = tensile_stress(p_rho2_a) if use_tensile else 0.0
            c_a = sound_speed(rho_a, rho0, c0)
            z_imp_a = imp[a] if use_riemann else 0.0
            ul_a = u_lag[a]
            wl_a = w_lag[a]
            pl_a = p_lag[a]
            rl_a = rho_lag[a]
            txx_a = txx[a]
            txz_a = txz[a]
            tzz_a = tzz[a]
            l_xx = c_xx[a]
            l_xz = c_xz[a]
            l_zx = c_zx[a]
            l_zz = c_zz[a]
            d_rho = 0.0
            acc_x = 0.0
            acc_z = 0.0
            xs_u = 0.0
            xs_w = 0.0
            cv_a = 0.0
            dudx = 0.0
            dudz = 0.0
            dwdx = 0.0
            dwdz = 0.0
            s_xx = 0.0
            s_xz = 0.0
            s_zx = 0.0
            s_zz = 0.0
            if use_shepard_kc:
                s_xx = vol[a] * w_self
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
                    fluid_b = kind[b] != _WALL
                    if not (fluid_a or fluid_b):
                        continue  # two fixed wall particles: nothing to exchange
                    r = math.sqrt(r2)
                    w_ab, f_ab = kernel_wf(kid, r, h)
                    gx = f_ab * dx
                    gz = f_ab * dz
                    v_b = vol[b]
                    # moments for the next evaluation's correction (uncorrected kernel)
                    if use_shepard_kc:
                        s_xx += v_b * w_ab
                        scale = 0.5 * (l_xx + c_xx[b])
                        gx *= scale
                        gz *= scale
                    # (mx, mz): the gradient of the momentum terms, symmetric in a and b
                    mx = gx
                    mz = gz
                    if use_gradient_kc:
                        s_xx -= v_b * gx * dx
                        s_xz -= v_b * gx * dz
                        s_zx -= v_b * gz * dx
                        s_zz -= v_b * gz * dz
                        cx = l_xx * gx + l_xz * gz
                        cz = l_zx * gx + l_zz * gz
                        mx = 0.5 * (cx + c_xx[b] * gx + c_xz[b] * gz)
                        mz = 0.5 * (cz + c_zx[b] * gx + c_zz[b] * gz)
                        gx = cx
                        gz = cz
                    du = ua - u[b]
                    dw = wa - w[b]
                    m_b = mass[b]
                    udotr = du * dx + dw * dz
                    inv_r2eta = 1.0 / (r2 + eta2)
                    if use_riemann:
                        # means from the current state, jumps from the lagged one
                        ex, ez, un_a, un_b, u_star, p_star = riemann_pair_state(
                            dx, dz, 1.0 / r, ua, wa, u[b], w[b], ul_a - u_lag[b],
                            wl_a - w_lag[b], p_a, p[b], pl_a - p_lag[b], z_imp_a, imp[b],
                            rho_a + rho[b], use_limiter, eta)
                        # u_a - u*: only the part along e meets ∇W (which is along e)
                        dn = un_a - u_star
                        d_rho += riemann_continuity(v_b, rho_a, dn * ex, dn * ez, gx, gz)
                    else:
                        d_rho += continuity(m_b, du, dw, gx, gz)
                    if use_delta:
                        drho_ab = rl_a - rho_lag[b]
                        if use_fourtakas:
                            if fluid_a and fluid_b:
                                drho_ab -= hydrostatic_density_difference(rho0, gravity, c0,
                                                                          dz)
                                d_rho += delta_sph_diffusion(delta_h_c0, v_b, drho_ab, f_ab,
                                                             r2, inv_r2eta)
                        else:
                            d_rho += delta_sph_diffusion(delta_h_c0, v_b, drho_ab, f_ab, r2,
                                                         inv_r2eta)
                    cv_a = max(cv_a, viscous_time_step_factor(h, udotr, inv_r2eta))
                    if not fluid_a:
                        continue
                    inv_rho_sum = 1.0 / (rho_a + rho[b])
                    if use_riemann:
                        fp = riemann_pressure_gradient(m_b, p_star, rho_a, rho[b])
                    else:
                        fp = pressure_gradient(m_b, p_rho2_a, p_rho2[b])
                    if use_tensile:
                        fp += tensile_correction(m_b, w_ab * inv_w_dx, tens_a,
                                                 tensile_stress(p_rho2[b]))
                    if use_artificial:
                        # dissipative: on the lagged velocities (level n-1 with Verlet)
                        udotr_lag = (ul_a - u_lag[b]) * dx + (wl_a - w_lag[b]) * dz
                        fp += artificial_viscosity(m_b, alpha, h, c_a,
                                                   sound_speed(rho[b], rho0, c0),
                                                   inv_rho_sum, udotr_lag, inv_r2eta)
                    acc_x += fp * mx
                    acc_z += fp * mz
                    if use_laminar:
                        fl = laminar_viscosity(m_b, nu0, inv_rho_sum, f_ab, r2, inv_r2eta)
                        acc_x += fl * du
                        acc_z += fl * dw
                    if use_sps:
                        sxx = txx_a + txx[b]
                        sxz = txz_a + txz[b]
                        szz = tzz_a + tzz[b]
                        acc_x += m_b * (sxx * mx + sxz * mz)
                        acc_z += m_b * (sxz * mx + szz * mz)
                        # V_b-weighted; m_b-weighted with gradient correction (divided by
                        # ρ_a below), the form whose trace is the continuity
                        w_b = m_b if use_gradient_kc else v_b
                        dudx -= w_b * du * gx
                        dudz -= w_b * du * gz
                        dwdx -= w_b * dw * gx
                        dwdz -= w_b * dw * gz
                    if fluid_b:
                        xu_b, xw_b = xsph_velocity(m_b, inv_rho_sum, du, dw, w_ab)
                        xs_u += xu_b
                        xs_w += xw_b
            drho[a] = d_rho
            cv[a] = cv_a
            if use_shepard_kc:
                m_xx[a] = s_xx
            if use_gradient_kc:
                m_xx[a] = s_xx
                m_xz[a] = s_xz
                m_zx[a] = s_zx
                m_zz[a] = s_zz
            if fluid_a:
                ax[a] = acc_x + gx_body
                az[a] = acc_z + gz_body
                xu[a] = xs_u
                xw[a] = xs_w
                if use_sps:
                    if use_gradient_kc:
                        inv_rho_a = 1.0 / rho_a
                        dudx *= inv_rho_a
                        dudz *= inv_rho_a
                        dwdx *= inv_rho_a
                        dwdz *= inv_rho_a
                    t1, t2, t3 = sps_stress(dudx, dudz, dwdx, dwdz, rho_a, dl, cs, ci)
                    txx_new[a] = t1
                    txz_new[a] = t2
                    tzz_new[a] = t3
            else:
                ax[a] = 0.0
                az[a] = 0.0
                xu[a] = 0.0
                xw[a] = 0.0
                txx_new[a] = 0.0
                txz_new[a] = 0.0
                tzz_new[a] = 0.0

    return interact


@njit(cache=True, parallel=True, error_model="numpy")
def time_step(ax, az, rho, cv, kind, h, c0, rho0, cfl, threads):
    """Monaghan & Kos (1999) variable time step (s):
    ``Δt = CFL · min(min_a sqrt(h/|f_a|), min_a h/(c_a + max_b |h u_ab·r_ab/r_ab²|))``,
    reduced in one chunk per thread (``threads``)."""
    n = ax.shape[0]
    nchunks = max(1, min(threads, n // 4096))
    chunk_min = np.full(nchunks, np.inf)
    for c in prange(nchunks):  # one minimum per chunk, then the minimum of those
        m = np.inf
        non_finite = 0
        for a in range((c * n) // nchunks, ((c + 1) * n) // nchunks):
            if kind[a] != _WALL:
                f2 = ax[a] * ax[a] + az[a] * az[a]
                if f2 > 0.0:
                    m = min(m, math.sqrt(h / math.sqrt(f2)))
                dt_cv = h / (sound_speed(rho[a], rho0, c0) + cv[a])
                m = min(m, dt_cv)
                # min() skips NaN: count it, so that a blown-up state stops the run
                if math.isnan(f2) or math.isnan(dt_cv):
                    non_finite += 1
        chunk_min[c] = m if non_finite == 0 else np.nan
    # a plain loop: ``chunk_min.min()`` would become a parallel reduction, which skips NaN
    dt = np.inf
    for c in range(nchunks):
        if math.isnan(chunk_min[c]):
            return np.nan
        dt = min(dt, chunk_min[c])
    return cfl * dt


@lru_cache(maxsize=None)
def make_pair_interaction(kernel: str, viscosity: str, density_term: str = "none",
                          kernel_correction: str = "none", tensile: bool = False):
    """The loop of :func:`make_interaction`, visiting each pair once.

    Same physics and the same signature, plus two trailing arguments ``acc, nchunks``: ``acc``
    is a scratch array of shape ``(nchunks, n, rows)`` with ``rows`` the returned function's
    ``accumulator_rows`` attribute (6 to 13 with the options; 10 for the default scheme).
    The cell-ordered particles are cut into ``nchunks`` contiguous chunks (one per thread); a
    particle visits only the half of its stencil that follows it (the rest of its own cell, the
    next cells of its row, the rows above), so each pair is met once, its shared factors
    (distance, kernel, the symmetric pressure, viscosity and XSPH factors) are computed once,
    and the contributions to both particles go to the accumulators of the chunk that met the
    pair. The accumulators are indexed by sorted position (``acc[c, k]`` belongs to particle
    ``order[k]``): a chunk writes only its own positions and the rows of cells just above them,
    so only that range is zeroed and summed. A final pass sums the chunks in a fixed order, so
    the results are identical run to run for a given ``nchunks``; they equal the gather loop's
    to round-off (tested).
    """
    (kid, use_laminar, use_sps, use_artificial, use_riemann, use_delta, use_fourtakas,
     use_shepard_kc, use_gradient_kc, use_limiter, use_tensile) = _term_switches(
        kernel, viscosity, density_term, kernel_correction, tensile)
    eta = RIEMANN_LIMITER_ETA
    reach = CELL_REACH
    # accumulator rows: 0-5 always (drho, ax, az, xu, xw, cv), then the velocity gradient
    # (SPS) and the correction moments only when used, so memory stays small per thread
    # with gradient correction (and no Riemann solver) the continuity is the trace of the
    # corrected velocity gradient (see make_interaction), so the gradient is summed then too
    trace_continuity = use_gradient_kc and not use_riemann
    use_vgrad = use_sps or trace_continuity
    i_g = 6
    i_m = i_g + (4 if use_vgrad else 0)
    rows = i_m + (3 if use_gradient_kc else 1 if use_shepard_kc else 0)

    @njit(parallel=True, cache=True, fastmath=True, error_model="numpy")
    def interact_pairs(x, z, u, w, rho, p, mass, kind, txx, txz, tzz,
                       c_xx, c_xz, c_zx, c_zz,
                       order, cell_start, cell_of, ncx, ncz,
                       h, c0, rho0, nu0, alpha, dl, cs, ci, gx_body, gz_body,
                       delta, gravity, u_lag, w_lag, rho_lag, p_lag,
                       drho, ax, az, xu, xw, cv, txx_new, txz_new, tzz_new,
                       m_xx, m_xz, m_zx, m_zz,
                       p_rho2, vol, imp, acc, nchunks):
        n = x.shape[0]
        support2 = 4.0 * h * h
        eta2 = 0.01 * h * h
        delta_h_c0 = delta * h * c0
        w_self = kernel_w(kid, 0.0, h)
        inv_w_dx = 1.0 / kernel_w(kid, dl, h)  # tensile correction: f_ab = W_ab/W(dx)
        for a in prange(n):
            p_rho2[a] = p[a] / (rho[a] * rho[a])
            vol[a] = mass[a] / rho[a]
            if use_riemann:
                imp[a] = rho[a] * sound_speed(rho[a], rho0, c0)
        reach_lo = np.empty(nchunks, dtype=np.int64)
        reach_hi = np.empty(nchunks, dtype=np.int64)
        for c in prange(nchunks):
            k_lo = (c * n) // nchunks
            k_hi = ((c + 1) * n) // nchunks
            # the sorted positions this chunk can write: its own particles and the rows
            # of cells above its last one (the half stencil reaches no further)
            if k_hi > k_lo:
                iz_last = cell_of[order[k_hi - 1]] // ncx
                k_end = max(k_hi, cell_start[min(iz_last + reach, ncz - 1) * ncx + ncx])
            else:
                k_end = k_hi
            reach_lo[c] = k_lo
            reach_hi[c] = k_end
            for kk in range(k_lo, k_end):
                for f in range(acc.shape[2]):
                    acc[c, kk, f] = 0.0
            for k in range(k_lo, k_hi):
                a = order[k]
                ca = cell_of[a]
                iza = ca // ncx
                ixa = ca - iza * ncx
                fluid_a = kind[a] != _WALL
                xa = x[a]
                za = z[a]
                ua = u[a]
                wa = w[a]
                rho_a = rho[a]
                m_a = mass[a]
                v_a = vol[a]
                # a's values in locals: the stores into acc could alias any array for the
                # compiler, which would otherwise reload them for every pair
                p_a = p[a]
                p_rho2_a = p_rho2[a]
                tens_a = tensile_stress(p_rho2_a) if use_tensile else 0.0
                z_a = imp[a] if use_riemann else 0.0
                ul_a = u_lag[a]
                wl_a = w_lag[a]
                pl_a = p_lag[a]
                rl_a = rho_lag[a]
                txx_a = txx[a]
                txz_a = txz[a]
                tzz_a = tzz[a]
                l_xx = c_xx[a]
                l_xz = c_xz[a]
                l_zz = c_zz[a]  # (c_zx = c_xz: L is symmetric, see the pair term)
                c_a = sound_speed(rho_a, rho0, c0)
                # a's sums stay in registers; b's go to this chunk's accumulators
                a_drho = 0.0
                a_ax = 0.0
                a_az = 0.0
                a_xu = 0.0
                a_xw = 0.0
                a_cv = 0.0
                a_dudx = 0.0
                a_dudz = 0.0
                a_dwdx = 0.0
                a_dwdz = 0.0
                a_sxx = 0.0
                a_sxz = 0.0
                a_szz = 0.0
                # the half stencil: rest of own cell, next cells of the row, rows above
                for iz in range(iza, min(iza + reach, ncz - 1) + 1):
                    row = iz * ncx
                    if iz == iza:
                        kk_lo = k + 1
                        kk_hi = cell_start[row + min(ixa + reach, ncx - 1) + 1]
                    else:
                        kk_lo = cell_start[row + max(ixa - reach, 0)]
                        kk_hi = cell_start[row + min(ixa + reach, ncx - 1) + 1]
                    for kk in range(kk_lo, kk_hi):
                        b = order[kk]
                        dx = xa - x[b]
                        dz = za - z[b]
                        r2 = dx * dx + dz * dz
                        if r2 >= support2:
                            continue
                        fluid_b = kind[b] != _WALL
                        if not (fluid_a or fluid_b):
                            continue
                        r = math.sqrt(r2)
                        w_ab, f_ab = kernel_wf(kid, r, h)
                        gx = f_ab * dx  # ∇_a W_ab; ∇_b W_ba = -(gx, gz)
                        gz = f_ab * dz
                        m_b = mass[b]
                        v_b = vol[b]
                        rho_b = rho[b]
                        if use_shepard_kc:
                            a_sxx += v_b * w_ab
                            acc[c, kk, i_m] += v_a * w_ab
                            scale = 0.5 * (l_xx + c_xx[b])
                            gx *= scale
                            gz *= scale
                        # ga: a's gradient, gb: b's gradient with a's orientation (+∇_a W),
                        # mg: the symmetric gradient of the momentum terms
                        gax = gx
                        gaz = gz
                        gbx = gx
                        gbz = gz
                        mgx = gx
                        mgz = gz
                        if use_gradient_kc:
                            # M = -Σ V_b r_ab ⊗ ∇W = -Σ V_b F r_ab ⊗ r_ab is symmetric, and
                            # so is L = M⁻¹: three moments to sum and three factors of b to load
                            t_xx = gx * dx
                            t_xz = gx * dz
                            t_zz = gz * dz
                            a_sxx -= v_b * t_xx
                            a_sxz -= v_b * t_xz
                            a_szz -= v_b * t_zz
                            acc[c, kk, i_m] -= v_a * t_xx
                            acc[c, kk, i_m + 1] -= v_a * t_xz
                            acc[c, kk, i_m + 2] -= v_a * t_zz
                            lb_xz = c_xz[b]
                            if use_riemann:
                                gax = l_xx * gx + l_xz * gz
                                gaz = l_xz * gx + l_zz * gz
                                gbx = c_xx[b] * gx + lb_xz * gz
                                gbz = lb_xz * gx + c_zz[b] * gz
                                mgx = 0.5 * (gax + gbx)
                                mgz = 0.5 * (gaz + gbz)
                            else:
                                # only the momentum's ½(L_a + L_b)∇W per pair: the
                                # continuity comes from the velocity gradient's trace
                                h_xx = l_xx + c_xx[b]
                                h_xz = l_xz + lb_xz
                                h_zz = l_zz + c_zz[b]
                                mgx = 0.5 * (h_xx * gx + h_xz * gz)
                                mgz = 0.5 * (h_xz * gx + h_zz * gz)
                        du = ua - u[b]
                        dw = wa - w[b]
                        udotr = du * dx + dw * dz
                        inv_r2eta = 1.0 / (r2 + eta2)
                        if use_riemann:
                            # the star state in jumps along e = -(dx, dz)/r: U_a - U_b is
                            # -u_ab·r_ab/r, at hand, and the continuity needs only U_a - U*,
                            # U* - U_b (x1.18 instead of x1.32 of the default loop's time)
                            inv_r = 1.0 / r
                            z_b = imp[b]
                            s_a, s_b, p_star = riemann_pair_jumps(
                                -udotr * inv_r,
                                -((ul_a - u_lag[b]) * dx + (wl_a - w_lag[b]) * dz) * inv_r,
                                pl_a - p_lag[b], p_a, p[b], z_a, z_b, 1.0 / (z_a + z_b),
                                rho_a + rho_b, use_limiter, eta)
                            if use_gradient_kc:
                                eg_a = -(dx * gax + dz * gaz) * inv_r
                                eg_b = -(dx * gbx + dz * gbz) * inv_r
                            else:
                                # e·∇W = -F r (times the kernel correction's scale): fewer
                                # operations on the path to the density rate
                                eg_a = -f_ab * r
                                if use_shepard_kc:
                                    eg_a *= scale
                                eg_b = eg_a
                            a_drho += riemann_continuity_along(v_b, rho_a, s_a, eg_a)
                            acc[c, kk, 0] += riemann_continuity_along(v_a, rho_b, s_b, eg_b)
                        elif not trace_continuity:
                            a_drho += continuity(m_b, du, dw, gax, gaz)
                            acc[c, kk, 0] += continuity(m_a, du, dw, gbx, gbz)
                        if use_delta:
                            drho_ab = rl_a - rho_lag[b]
                            if use_fourtakas:
                                if fluid_a and fluid_b:
                                    drho_ab -= hydrostatic_density_difference(rho0, gravity,
                                                                              c0, dz)
                                    d = delta_sph_diffusion(delta_h_c0, 1.0, drho_ab, f_ab, r2,
                                                            inv_r2eta)
                                    a_drho += v_b * d
                                    acc[c, kk, 0] -= v_a * d
                            else:
                                d = delta_sph_diffusion(delta_h_c0, 1.0, drho_ab, f_ab, r2,
                                                        inv_r2eta)
                                a_drho += v_b * d
                                acc[c, kk, 0] -= v_a * d
                        cvf = viscous_time_step_factor(h, udotr, inv_r2eta)
                        a_cv = max(a_cv, cvf)
                        acc[c, kk, 5] = max(acc[c, kk, 5], cvf)
                        inv_rho_sum = 1.0 / (rho_a + rho_b)
                        # shared momentum factors (per unit neighbour mass)
                        if use_riemann:
                            fp = riemann_pressure_gradient(1.0, p_star, rho_a, rho_b)
                        else:
                            fp = pressure_gradient(1.0, p_rho2_a, p_rho2[b])
                        if use_tensile:
                            fp += tensile_correction(1.0, w_ab * inv_w_dx, tens_a,
                                                     tensile_stress(p_rho2[b]))
                        if use_artificial:
                            # dissipative: on the lagged velocities (level n-1 with Verlet)
                            udotr_lag = (ul_a - u_lag[b]) * dx + (wl_a - w_lag[b]) * dz
                            fp += artificial_viscosity(1.0, alpha, h,
                                                       c_a, sound_speed(rho_b, rho0, c0),
                                                       inv_rho_sum, udotr_lag, inv_r2eta)
                        fx = fp * mgx
                        fz = fp * mgz
                        if use_laminar:
                            fl = laminar_viscosity(1.0, nu0, inv_rho_sum, f_ab, r2, inv_r2eta)
                            fx += fl * du
                            fz += fl * dw
                        if use_sps:
                            sxx = txx_a + txx[b]
                            sxz = txz_a + txz[b]
                            szz = tzz_a + tzz[b]
                            fx += sxx * mgx + sxz * mgz
                            fz += sxz * mgx + szz * mgz
                        if use_vgrad:
                            # the velocity gradient with the kernel gradient uncorrected: L is
                            # one matrix per particle, so Σ V u_ab ⊗ L∇W = (Σ V u_ab ⊗ ∇W) Lᵀ
                            # is applied once in the final pass instead of once per pair
                            # (mass-weighted with gradient correction, see make_interaction)
                            wt_b = m_b if use_gradient_kc else v_b
                            wt_a = m_a if use_gradient_kc else v_a
                            a_dudx -= wt_b * du * gx
                            a_dudz -= wt_b * du * gz
                            a_dwdx -= wt_b * dw * gx
                            a_dwdz -= wt_b * dw * gz
                            acc[c, kk, i_g] -= wt_a * du * gx
                            acc[c, kk, i_g + 1] -= wt_a * du * gz
                            acc[c, kk, i_g + 2] -= wt_a * dw * gx
                            acc[c, kk, i_g + 3] -= wt_a * dw * gz
                        if fluid_a:
                            a_ax += m_b * fx
                            a_az += m_b * fz
                        if fluid_b:
                            acc[c, kk, 1] -= m_a * fx
                            acc[c, kk, 2] -= m_a * fz
                        if fluid_a and fluid_b:
                            xf_u, xf_w = xsph_velocity(1.0, inv_rho_sum, du, dw, w_ab)
                            a_xu += m_b * xf_u
                            a_xw += m_b * xf_w
                            acc[c, kk, 3] -= m_a * xf_u
                            acc[c, kk, 4] -= m_a * xf_w
                acc[c, k, 0] += a_drho
                acc[c, k, 1] += a_ax
                acc[c, k, 2] += a_az
                acc[c, k, 3] += a_xu
                acc[c, k, 4] += a_xw
                if use_vgrad:
                    acc[c, k, i_g] += a_dudx
                    acc[c, k, i_g + 1] += a_dudz
                    acc[c, k, i_g + 2] += a_dwdx
                    acc[c, k, i_g + 3] += a_dwdz
                if use_shepard_kc or use_gradient_kc:
                    acc[c, k, i_m] += a_sxx
                if use_gradient_kc:
                    acc[c, k, i_m + 1] += a_sxz
                    acc[c, k, i_m + 2] += a_szz
                acc[c, k, 5] = max(acc[c, k, 5], a_cv)
        # sum the chunks in a fixed order and finish each particle
        for k in prange(n):
            a = order[k]
            d_rho = 0.0
            acc_x = 0.0
            acc_z = 0.0
            xs_u = 0.0
            xs_w = 0.0
            cv_a = 0.0
            dudx = 0.0
            dudz = 0.0
            dwdx = 0.0
            dwdz = 0.0
            s_xx = vol[a] * w_self if use_shepard_kc else 0.0
            s_xz = 0.0
            s_zz = 0.0
            for c in range(nchunks):
                if k < reach_lo[c] or k >= reach_hi[c]:
                    continue
                d_rho += acc[c, k, 0]
                acc_x += acc[c, k, 1]
                acc_z += acc[c, k, 2]
                xs_u += acc[c, k, 3]
                xs_w += acc[c, k, 4]
                cv_a = max(cv_a, acc[c, k, 5])
                if use_vgrad:
                    dudx += acc[c, k, i_g]
                    dudz += acc[c, k, i_g + 1]
                    dwdx += acc[c, k, i_g + 2]
                    dwdz += acc[c, k, i_g + 3]
                if use_shepard_kc or use_gradient_kc:
                    s_xx += acc[c, k, i_m]
                if use_gradient_kc:
                    s_xz += acc[c, k, i_m + 1]
                    s_zz += acc[c, k, i_m + 2]
            if use_vgrad and use_gradient_kc:  # (see the pair term; L symmetric)
                g_xx = c_xx[a]
                g_xz = c_xz[a]
                g_zz = c_zz[a]
                dudx, dudz = g_xx * dudx + g_xz * dudz, g_xz * dudx + g_zz * dudz
                dwdx, dwdz = g_xx * dwdx + g_xz * dwdz, g_xz * dwdx + g_zz * dwdz
                if trace_continuity:
                    # Σ m_b u_ab·L_a∇W = -tr(-Σ m_b u_ab ⊗ L_a∇W) (the sums hold the minus)
                    d_rho -= dudx + dwdz
                inv_rho_a = 1.0 / rho[a]
                dudx *= inv_rho_a
                dudz *= inv_rho_a
                dwdx *= inv_rho_a
                dwdz *= inv_rho_a
            drho[a] = d_rho
            cv[a] = cv_a
            if use_shepard_kc:
                m_xx[a] = s_xx
            if use_gradient_kc:
                m_xx[a] = s_xx
                m_xz[a] = s_xz
                m_zx[a] = s_xz  # symmetric (see the pair term)
                m_zz[a] = s_zz
            if kind[a] != _WALL:
                ax[a] = acc_x + gx_body
                az[a] = acc_z + gz_body
                xu[a] = xs_u
                xw[a] = xs_w
                if use_sps:
                    t1, t2, t3 = sps_stress(dudx, dudz, dwdx, dwdz, rho[a], dl, cs, ci)
                    txx_new[a] = t1
                    txz_new[a] = t2
                    tzz_new[a] = t3
            else:
                ax[a] = 0.0
                az[a] = 0.0
                xu[a] = 0.0
                xw[a] = 0.0
                txx_new[a] = 0.0
                txz_new[a] = 0.0
                tzz_new[a] = 0.0

    interact_pairs.accumulator_rows = rows
    return interact_pairs
