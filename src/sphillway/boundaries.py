"""Solid walls (SPEC §1 "Boundary conditions").

Two wall models:

``repulsive`` (Monaghan & Kos 1999; Rogers & Dalrymple 2008) -- the study's choice.
    One row of wall particles at spacing ``Δb`` with unit normals into the fluid.  They are not
    SPH particles: each exerts a force per unit mass on fluid particles within ``2h`` in front of
    it (:func:`rogers_dalrymple_force`).  Stored in :class:`WallParticles`.
``dynamic`` (Dalrymple & Knio 2000).
    Two staggered rows of SPH particles that obey continuity and the equation of state but do
    not move.  They live in the main particle arrays with ``kind = 1``; their density is kept
    at or above ``ρ0`` so that they never attract fluid.
``mdbc`` (modified dynamic boundary, English et al. 2021).
    The same particles, but each one's density is extrapolated from the fluid around its
    *ghost node* -- its mirror image across the wall line -- with a first-order (linear)
    least-squares fit, instead of coming from the continuity equation
    (:func:`make_mdbc_density`).  This removes the gap of about one ``h`` that dynamic walls
    keep between fluid and wall, and the pressure noise that comes with it.

Repulsive walls are free-slip.  ``physics.wall_function = "log_law"`` adds the shear stress of
a real wall (smooth, or with a sand roughness ``wall_roughness``) from the log law at the
near-wall velocity (:func:`make_wall_function`): the boundary layer of a weir crest.

Whatever the model, the wall polylines are also sampled into *markers* (the repulsive row) for
the leak count: a fluid particle is behind a wall when the nearest marker within ``2h`` sees it
on the wall's dry side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numba import njit, prange

from .equations import tait_pressure
from .kernels import get_kernel, kernel_id, kernel_w
from .neighbours import CELL_REACH, build_cell_list, neighbour_cell_rows

__all__ = ["WallParticles", "rogers_dalrymple_force", "repulsive_wall_acceleration",
           "count_leaks", "WALL_MODELS", "mdbc_ghost_nodes", "make_mdbc_density",
           "MDBC_SINGULAR_TOL", "log_law_friction_velocity",
           "make_wall_function", "full_wall_support", "drop_wallward_shift",
           "wall_list_cell", "WALL_FUNCTION_MIN_SUPPORT", "WALL_FUNCTION_MIN_DISTANCE"]

#: ``|det A|`` of the mDBC fit (coordinates scaled by ``h``) below which the ghost node uses
#: the Shepard value (zeroth order) instead of the linear fit: a ghost node that sees only a
#: thin film or a few splash particles.
MDBC_SINGULAR_TOL = 1e-3

WALL_MODELS = ("repulsive", "dynamic", "mdbc")


@dataclass
class WallParticles:
    """One row of wall particles: positions, unit normals into the fluid and spacing (m)."""

    x: np.ndarray
    z: np.ndarray
    nx: np.ndarray
    nz: np.ndarray
    spacing: np.ndarray

    def __len__(self):
        return self.x.shape[0]

    def cell_list(self, cell_size, bounds):
        return build_cell_list(self.x, self.z, cell_size, bounds)


@njit(inline="always", cache=True)
def rogers_dalrymple_force(psi, xi, db, h, c_a, z_rel, h0, u_perp, c0, depth_term):
    """Magnitude of the repulsive wall force per unit mass (m/s²), along the wall normal.

    ``f = R(ψ) P(ξ) ε(z, u⊥)`` (Rogers & Dalrymple 2008) with
    ``R(ψ) = A (1/sqrt(q)) (1 - q)``, ``q = ψ/(2h)``, ``A = 0.01 c_a²/h``;
    ``P(ξ) = ½(1 + cos(π ξ/Δb))`` for ``|ξ| < Δb``;
    ``ε = depth_term ε(z) + ε(u⊥)``, ``ε(z) = 0.02`` above the still-water level, ``|z/h0| +
    0.02`` down to one depth ``h0`` below it and ``1`` deeper; ``ε(u⊥) = 0`` for a particle
    moving away from the wall, ``|20 u⊥|/c0`` when approaching, capped at 1.  ``depth_term``
    is 1 for repulsive walls; 0 leaves the approach term alone, the impact guard of dynamic
    and mDBC walls (``physics.impact_guard``), whose particles hold the fluid up by a pressure.

    ``P`` is written with the half-period ``Δb`` so that along a straight wall the two wall
    particles a fluid particle sits between add up to exactly one: with the full period the force
    would vanish midway between wall particles and fluid would leak there.
    """
    q = psi / (2.0 * h)
    if q >= 1.0 or q <= 0.0 or abs(xi) >= db:
        return 0.0
    q = max(q, 1e-3)  # a particle on the wall line: large but finite push
    r_psi = 0.01 * c_a * c_a / h * (1.0 - q) / math.sqrt(q)
    p_xi = 0.5 * (1.0 + math.cos(math.pi * xi / db))
    if z_rel >= 0.0:
        eps_z = 0.02
    elif z_rel > -h0:
        eps_z = abs(z_rel / h0) + 0.02
    else:
        eps_z = 1.0
    if u_perp > 0.0:
        eps_u = 0.0
    else:
        eps_u = min(abs(20.0 * u_perp) / c0, 1.0)
    return r_psi * p_xi * (depth_term * eps_z + eps_u)


@njit(inline="always", cache=True)
def wall_list_cell(xa, za, x0, z0, inv_cell, ncx, ncz):
    """Cell of the static wall-particle cell list (origin ``x0, z0``, ``1/cell size``
    ``inv_cell``, ``ncx`` x ``ncz`` cells) whose neighbour block holds the wall particles near
    the point ``(xa, za)`` (m), or -1 when the point lies more than :data:`CELL_REACH` cells
    outside the grid and so farther than ``2h`` from every wall particle.  A point just outside
    the grid is clamped onto its edge cell, whose block still reaches it."""
    ix = int(math.floor((xa - x0) * inv_cell))
    iz = int(math.floor((za - z0) * inv_cell))
    if (ix < -CELL_REACH or iz < -CELL_REACH or ix >= ncx + CELL_REACH
            or iz >= ncz + CELL_REACH):
        return -1
    ix = min(max(ix, 0), ncx - 1)
    iz = min(max(iz, 0), ncz - 1)
    return iz * ncx + ix


@njit(cache=True, parallel=True, error_model="numpy")
def repulsive_wall_acceleration(x, z, u, w, rho, kind, wx, wz, wnx, wnz, wdb,
                                order, cell_start, ncx, ncz, x0, z0, cell_size, near,
                                h, c0, rho0, z_swl, h0, depth_term, ax, az):
    """Add the repulsive wall force (:func:`rogers_dalrymple_force`, with ``depth_term``) to
    ``ax, az`` of every fluid particle, gathering wall particles from their (static) cell
    list; ``near`` marks the cells with a wall particle in their stencil
    (:func:`sphillway.neighbours.occupied_neighbourhood`), the others are skipped."""
    n = x.shape[0]
    inv = 1.0 / cell_size
    for a in prange(n):
        if kind[a] == 1:
            continue
        c = wall_list_cell(x[a], z[a], x0, z0, inv, ncx, ncz)
        if c < 0 or not near[c]:
            continue  # no wall particle within 2h
        t = rho[a] / rho0
        c_a = c0 * t * t * t
        iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(c, ncx, ncz)
        fx = 0.0
        fz = 0.0
        for jz in range(iz_lo, iz_hi + 1):
            row = jz * ncx
            for kk in range(cell_start[row + ix_lo], cell_start[row + ix_hi + 1]):
                k = order[kk]
                dx = x[a] - wx[k]
                dz = z[a] - wz[k]
                psi = dx * wnx[k] + dz * wnz[k]
                xi = dx * wnz[k] - dz * wnx[k]
                u_perp = u[a] * wnx[k] + w[a] * wnz[k]
                f = rogers_dalrymple_force(psi, xi, wdb[k], h, c_a, z[a] - z_swl, h0,
                                           u_perp, c0, depth_term)
                fx += f * wnx[k]
                fz += f * wnz[k]
        ax[a] += fx
        az[a] += fz


@njit(cache=True, parallel=True)
def drop_wallward_shift(x, z, kind, sx, sz, wx, wz, wnx, wnz, order, cell_start, ncx, ncz,
                        x0, z0, cell_size, near, h):
    """Remove from the particle shift ``(sx, sz)`` (m;
    :func:`sphillway.corrections.make_particle_shifting`) of every fluid particle its
    component towards each repulsive wall particle within ``2h`` in front of which it lies:
    ``s ← s - min(s·n, 0) n`` with ``n`` that wall particle's normal into the fluid.  The
    repulsive row is not part of the concentration ``C``, so next to it ``-∇C`` points into
    the wall; the shift along the wall is kept."""
    n = x.shape[0]
    inv = 1.0 / cell_size
    support2 = 4.0 * h * h
    for a in prange(n):
        if kind[a] != 0 or (sx[a] == 0.0 and sz[a] == 0.0):
            continue
        c = wall_list_cell(x[a], z[a], x0, z0, inv, ncx, ncz)
        if c < 0 or not near[c]:
            continue
        s_x = sx[a]
        s_z = sz[a]
        iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(c, ncx, ncz)
        for jz in range(iz_lo, iz_hi + 1):
            row = jz * ncx
            for kk in range(cell_start[row + ix_lo], cell_start[row + ix_hi + 1]):
                k = order[kk]
                dx = x[a] - wx[k]
                dz = z[a] - wz[k]
                if dx * dx + dz * dz >= support2 or dx * wnx[k] + dz * wnz[k] <= 0.0:
                    continue
                s_n = s_x * wnx[k] + s_z * wnz[k]
                if s_n < 0.0:
                    s_x -= s_n * wnx[k]
                    s_z -= s_n * wnz[k]
        sx[a] = s_x
        sz[a] = s_z


@njit(cache=True, parallel=True)
def _behind_wall(x, z, kind, wx, wz, wnx, wnz, order, cell_start, ncx, ncz, x0, z0,
                 cell_size, radius2):
    n = x.shape[0]
    behind = np.zeros(n, dtype=np.bool_)
    inv = 1.0 / cell_size
    for a in prange(n):
        if kind[a] != 0:
            continue
        c = wall_list_cell(x[a], z[a], x0, z0, inv, ncx, ncz)
        if c < 0:
            continue
        iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(c, ncx, ncz)
        best = radius2
        psi_best = 1.0
        for jz in range(iz_lo, iz_hi + 1):
            row = jz * ncx
            for kk in range(cell_start[row + ix_lo], cell_start[row + ix_hi + 1]):
                k = order[kk]
                dx = x[a] - wx[k]
                dz = z[a] - wz[k]
                d2 = dx * dx + dz * dz
                if d2 < best:
                    best = d2
                    psi_best = dx * wnx[k] + dz * wnz[k]
        behind[a] = psi_best < 0.0
    return behind


def count_leaks(x, z, kind, markers: WallParticles, marker_cells, h) -> int:
    """Number of fluid particles on the dry side of a wall (nearest marker within ``2h``)."""
    if len(markers) == 0:
        return 0
    cl = marker_cells
    behind = _behind_wall(x, z, kind, markers.x, markers.z, markers.nx, markers.nz,
                          cl.order, cl.cell_start, cl.ncx, cl.ncz, cl.x0, cl.z0, cl.size,
                          4.0 * h * h)
    return int(behind.sum())


def mdbc_ghost_nodes(polylines, x, z):
    """Ghost node of each wall particle at ``(x, z)``: its mirror image ``2q - r`` across the
    nearest point ``q`` of the wall polylines (English et al. 2021).  Near a convex corner the
    nearest point is the vertex, so the ghost is mirrored through it.  Returns ``(gx, gz)``
    (m)."""
    x = np.asarray(x, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)
    best = np.full(x.shape, np.inf)
    qx = np.zeros_like(x)
    qz = np.zeros_like(z)
    for poly in polylines:
        v = np.asarray(poly, dtype=np.float64)
        for s in range(len(v) - 1):
            ax_, az_ = v[s]
            bx_, bz_ = v[s + 1]
            tx, tz = bx_ - ax_, bz_ - az_
            t = np.clip(((x - ax_) * tx + (z - az_) * tz) / (tx * tx + tz * tz), 0.0, 1.0)
            px, pz = ax_ + t * tx, az_ + t * tz
            d2 = (x - px) ** 2 + (z - pz) ** 2
            closer = d2 < best
            best = np.where(closer, d2, best)
            qx = np.where(closer, px, qx)
            qz = np.where(closer, pz, qz)
    return 2.0 * qx - x, 2.0 * qz - z


@lru_cache(maxsize=None)
def make_mdbc_density(kernel: str):
    """Build the mDBC wall-density pass for ``kernel``.

    ``mdbc(x, z, rho, p, mass, kind, ghost_x, ghost_z, order, cell_start, ncx, ncz, x0, z0,
    cell_size, h, rho0, b_tait, gamma)`` sets ``ρ`` and ``P`` of every wall particle
    (``kind == 1``): at its ghost node ``g`` the fluid density and its gradient come from the
    kernel-weighted linear least-squares fit
    ``Σ_b V_b W_gb φ φᵀ (ρ_g, ∂ρ/∂x, ∂ρ/∂z)ᵀ = Σ_b m_b W_gb φ``, ``φ = (1, x_bg, z_bg)``, and the
    wall particle takes ``ρ_w = ρ_g + ∇ρ_g·(r_w - r_g)``, kept at or above ``ρ0``.  Where the fit
    is near singular the Shepard value ``Σ m_b W / Σ V_b W`` is used; a ghost node with no fluid
    around it gives ``ρ0``.  Only fluid particles (``kind != 1``) are neighbours.
    """
    kid = kernel_id(kernel)
    tol = MDBC_SINGULAR_TOL

    @njit(cache=True, parallel=True, fastmath=True)
    def mdbc(x, z, rho, p, mass, kind, ghost_x, ghost_z, order, cell_start, ncx, ncz, x0, z0,
             cell_size, h, rho0, b_tait, gamma):
        n = x.shape[0]
        support2 = 4.0 * h * h
        inv_h = 1.0 / h
        inv_cell = 1.0 / cell_size
        for a in prange(n):
            if kind[a] != 1:
                continue
            gx = ghost_x[a]
            gz = ghost_z[a]
            ix = min(max(int(math.floor((gx - x0) * inv_cell)), 0), ncx - 1)
            iz = min(max(int(math.floor((gz - z0) * inv_cell)), 0), ncz - 1)
            iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(iz * ncx + ix, ncx, ncz)
            a00 = 0.0
            a01 = 0.0
            a02 = 0.0
            a11 = 0.0
            a12 = 0.0
            a22 = 0.0
            b0 = 0.0
            b1 = 0.0
            b2 = 0.0
            for jz in range(iz_lo, iz_hi + 1):
                row = jz * ncx
                for kk in range(cell_start[row + ix_lo], cell_start[row + ix_hi + 1]):
                    b = order[kk]
                    if kind[b] == 1:
                        continue
                    dx = x[b] - gx
                    dz = z[b] - gz
                    r2 = dx * dx + dz * dz
                    if r2 >= support2:
                        continue
                    w_gb = kernel_w(kid, math.sqrt(r2), h)
                    mw = mass[b] * w_gb
                    vw = mw / rho[b]
                    sx = dx * inv_h
                    sz = dz * inv_h
                    a00 += vw
                    a01 += vw * sx
                    a02 += vw * sz
                    a11 += vw * sx * sx
                    a12 += vw * sx * sz
                    a22 += vw * sz * sz
                    b0 += mw
                    b1 += mw * sx
                    b2 += mw * sz
            if a00 <= 0.0:
                rho_w = rho0
            else:
                # inverse of the symmetric 3x3 matrix by cofactors
                c00 = a11 * a22 - a12 * a12
                c01 = a02 * a12 - a01 * a22
                c02 = a01 * a12 - a02 * a11
                det = a00 * c00 + a01 * c01 + a02 * c02
                if abs(det) > tol:
                    c11 = a00 * a22 - a02 * a02
                    c12 = a01 * a02 - a00 * a12
                    c22 = a00 * a11 - a01 * a01
                    inv = 1.0 / det
                    rho_g = (c00 * b0 + c01 * b1 + c02 * b2) * inv
                    drdx = (c01 * b0 + c11 * b1 + c12 * b2) * inv * inv_h
                    drdz = (c02 * b0 + c12 * b1 + c22 * b2) * inv * inv_h
                    rho_w = rho_g + drdx * (x[a] - gx) + drdz * (z[a] - gz)
                else:
                    rho_w = b0 / a00
            rho_w = max(rho_w, rho0)
            rho[a] = rho_w
            p[a] = tait_pressure(rho_w, rho0, b_tait, gamma)

    return mdbc


# -- wall function: the shear stress of a real wall on free-slip repulsive walls ------------------

#: von Kármán constant κ and the smooth-wall constant E of the log law ``u⁺ = ln(E y⁺)/κ``
#: (E = 9.793 is B = 5.2 in ``u⁺ = ln(y⁺)/κ + B``)
KARMAN = 0.41
LOG_LAW_E = 9.793


def _sublayer_joint(karman, e, y=11.0):
    for _ in range(60):  # y = ln(E y)/κ: a contraction near 11 (derivative 1/(κ y) ~ 0.2)
        y = math.log(e * y) / karman
    return y


#: y⁺ where the linear sublayer ``u⁺ = y⁺`` meets the log law, so that ``u_τ`` is continuous
#: (11.53 with κ = 0.41, E = 9.793)
SUBLAYER_Y_PLUS = _sublayer_joint(KARMAN, LOG_LAW_E)
#: a wall particle whose fluid Shepard sum ``Σ_b V_b W_bk`` is below this fraction of its value
#: under a full lattice (:func:`full_wall_support`) sees too little water in front of it (a
#: splash, a drying film) to define a near-wall velocity: no shear.  The sum is small anyway
#: (0.125 with the cubic spline, h = 1.3 dx): the row stands 0.75 dx behind the wall line.
WALL_FUNCTION_MIN_SUPPORT = 0.5
#: the wall distance ``y_k`` the law is read at is taken no smaller than this many particle
#: spacings.  Under a lattice ``y_k`` is 0.51 dx (the first row, dx/2 in front of the wall
#: line, carries most of the kernel weight); a much smaller one comes only from water squeezed
#: against the wall line, in a step's corner or at an impact, where the viscous sublayer's
#: ``u_τ² = ν U / y`` grows without bound (a spillway at dx = 0.005 m met y ~ 1e-9 m and
#: 2.4e6 m/s² at one particle and blew up)
WALL_FUNCTION_MIN_DISTANCE = 0.25


@njit(inline="always", cache=True)
def log_law_friction_velocity(U, y, nu, k_s):
    """Friction velocity ``u_τ = sqrt(τ_w/ρ)`` (m/s) of a wall seen by water moving at ``U``
    (m/s, along the wall) at a distance ``y`` (m) from it.

    Hydraulically smooth: the linear sublayer ``U/u_τ = y u_τ/ν`` while ``y⁺ = y u_τ/ν`` is
    below 11.53, else the log law ``U/u_τ = ln(E y u_τ/ν)/κ`` (κ = 0.41, E = 9.793), solved by
    fixed-point iteration.  With a sand roughness ``k_s > 0`` (m) also the fully rough law
    ``U/u_τ = ln(30 y/k_s)/κ`` (Nikuradse), and the larger friction of the two is taken: a wall
    is as rough as its roughness or its viscous sublayer makes it, whichever is the more.
    """
    if U <= 0.0 or y <= 0.0:
        return 0.0
    u_tau = math.sqrt(nu * U / y)  # linear sublayer
    if y * u_tau / nu > SUBLAYER_Y_PLUS:
        for _ in range(12):  # converges to 1e-6 relative in under ten iterations
            u_tau = KARMAN * U / math.log(LOG_LAW_E * y * u_tau / nu)
    if k_s > 0.0:
        # beyond 30 y / k_s = e² the fully rough law is meaningless (y inside the roughness)
        u_rough = KARMAN * U / max(math.log(30.0 * y / k_s), 2.0)
        u_tau = max(u_tau, u_rough)
    return u_tau


def full_wall_support(kernel: str, h: float, dx: float, offset: float) -> float:
    """``S = Σ_b V_b W_bk`` (dimensionless) of a wall particle ``offset`` (m) behind a straight
    wall line under a fluid lattice of spacing ``dx`` whose first row is ``dx/2`` in front of
    the line: the mean over a wall particle in line with a lattice column and one midway."""
    W = get_kernel(kernel).w
    n = int(math.ceil(2.0 * h / dx)) + 1
    sums = []
    for shift in (0.0, 0.5 * dx):
        s = 0.0
        for i in range(-n, n + 1):
            for j in range(n + 1):
                r = math.hypot(i * dx + shift, offset + (j + 0.5) * dx)
                if r < 2.0 * h:
                    s += dx * dx * W(r, h)
        sums.append(s)
    return 0.5 * (sums[0] + sums[1])


@lru_cache(maxsize=None)
def make_wall_function(kernel: str):
    """Build the log-law wall function for repulsive walls with ``kernel``.

    Repulsive walls only push along their normal, so the water slides along them freely and a
    weir crest or a spillway has no boundary layer.  This pass gives each wall particle ``k``
    the shear stress ``τ_k = ρ u_τ²`` of a real wall (:func:`log_law_friction_velocity`) and
    hands it to the water in front as a force against the flow:

    - at the wall particle, the kernel-weighted fluid velocity along the wall ``U_k`` and
      distance from the wall line ``y_k`` (``ψ`` less ``offset``, at least ``y_min``), over
      the fluid particles within ``2h`` in front of it: ``U_k = Σ_b V_b W_bk u_b·t_k / S_k``,
      ``S_k = Σ_b V_b W_bk``;
    - the segment ``Δb_k`` of wall the particle stands for takes the force ``τ_k Δb_k`` (N/m)
      from the fluid, shared out in proportion to ``V_a W_ak``, so that fluid particle ``a``
      gets ``a_a = -Σ_k u_τ,k² Δb_k W_ak / S_k · sign(U_k) t_k`` (m/s²); ``t_k`` is the wall
      tangent (``n_k`` turned clockwise).  The sum over ``a`` of ``m_a a_a`` is exactly
      ``ρ0 u_τ² Δb`` per wall particle (up to ``ρ_a/ρ0``).

    ``wall_shear(x, z, u, w, rho, mass, kind, order, cell_start, ncx, ncz, x0, z0, cell_size,
    wx, wz, wnx, wnz, wdb, w_order, w_cell_start, w_ncx, w_ncz, w_x0, w_z0, w_cell_size, near,
    h, offset, y_min, nu, k_s, min_support, shear, ax, az)`` adds to ``ax, az``; the first cell
    list is the fluid's, the second the wall particles'; ``y_min`` (m) is
    ``WALL_FUNCTION_MIN_DISTANCE`` dx; a wall particle with ``S_k < min_support``
    gives no shear (``WALL_FUNCTION_MIN_SUPPORT`` times :func:`full_wall_support`); ``shear``
    (one entry per wall particle) is scratch and returns ``u_τ² Δb / S`` (signed along ``t``).
    """
    kid = kernel_id(kernel)

    @njit(cache=True, parallel=True, fastmath=True)
    def wall_shear(x, z, u, w, rho, mass, kind, order, cell_start, ncx, ncz, x0, z0, cell_size,
                   wx, wz, wnx, wnz, wdb, w_order, w_cell_start, w_ncx, w_ncz, w_x0, w_z0,
                   w_cell_size, near, h, offset, y_min, nu, k_s, min_support, shear, ax, az):
        support2 = 4.0 * h * h
        inv_cell = 1.0 / cell_size
        # 1. at each wall particle: the near-wall velocity, its distance and u_τ
        for k in prange(wx.shape[0]):
            ix = min(max(int(math.floor((wx[k] - x0) * inv_cell)), 0), ncx - 1)
            iz = min(max(int(math.floor((wz[k] - z0) * inv_cell)), 0), ncz - 1)
            iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(iz * ncx + ix, ncx, ncz)
            s = 0.0
            su = 0.0
            sy = 0.0
            for jz in range(iz_lo, iz_hi + 1):
                row = jz * ncx
                for bb in range(cell_start[row + ix_lo], cell_start[row + ix_hi + 1]):
                    b = order[bb]
                    if kind[b] == 1:
                        continue
                    dx = x[b] - wx[k]
                    dz = z[b] - wz[k]
                    r2 = dx * dx + dz * dz
                    psi = dx * wnx[k] + dz * wnz[k]
                    if r2 >= support2 or psi <= 0.0:
                        continue
                    vw = mass[b] / rho[b] * kernel_w(kid, math.sqrt(r2), h)
                    s += vw
                    su += vw * (u[b] * wnz[k] - w[b] * wnx[k])
                    sy += vw * max(psi - offset, 0.0)
            if s < min_support:
                shear[k] = 0.0
                continue
            U = su / s
            u_tau = log_law_friction_velocity(abs(U), max(sy / s, y_min), nu, k_s)
            shear[k] = math.copysign(u_tau * u_tau * wdb[k] / s, U)
        # 2. at each fluid particle: its share of the stress of the wall particles around it
        inv_w = 1.0 / w_cell_size
        for a in prange(x.shape[0]):
            if kind[a] == 1:
                continue
            c = wall_list_cell(x[a], z[a], w_x0, w_z0, inv_w, w_ncx, w_ncz)
            if c < 0 or not near[c]:
                continue
            iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(c, w_ncx, w_ncz)
            fx = 0.0
            fz = 0.0
            for jz in range(iz_lo, iz_hi + 1):
                row = jz * w_ncx
                for kk in range(w_cell_start[row + ix_lo], w_cell_start[row + ix_hi + 1]):
                    k = w_order[kk]
                    if shear[k] == 0.0:
                        continue
                    dx = x[a] - wx[k]
                    dz = z[a] - wz[k]
                    r2 = dx * dx + dz * dz
                    if r2 >= support2 or dx * wnx[k] + dz * wnz[k] <= 0.0:
                        continue
                    f = shear[k] * kernel_w(kid, math.sqrt(r2), h)
                    fx -= f * wnz[k]
                    fz += f * wnx[k]
            ax[a] += fx
            az[a] += fz

    return wall_shear
