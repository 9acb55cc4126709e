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
from .equations import invert_2x2
from .kernels import kernel_id, kernel_w, kernel_wf
from .neighbours import neighbour_cell_rows

__all__ = ["DENSITY_FILTERS", "FILTER_PASSES", "LOOP_DENSITY_TERMS", "MLS_SINGULAR_TOL",
           "make_density_filter", "kernel_correction_factors", "gradient_correction_factors",
           "sph_gradient"]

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
