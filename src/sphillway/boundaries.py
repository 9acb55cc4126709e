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
from .kernels import kernel_id, kernel_w
from .neighbours import CELL_REACH, build_cell_list, neighbour_cell_rows

__all__ = ["WallParticles", "rogers_dalrymple_force", "repulsive_wall_acceleration",
           "count_leaks", "WALL_MODELS", "mdbc_ghost_nodes", "make_mdbc_density",
           "MDBC_SINGULAR_TOL"]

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
def rogers_dalrymple_force(psi, xi, db, h, c_a, z_rel, h0, u_perp, c0):
    """Magnitude of the repulsive wall force per unit mass (m/s²), along the wall normal.

    ``f = R(ψ) P(ξ) ε(z, u⊥)`` (Rogers & Dalrymple 2008) with
    ``R(ψ) = A (1/sqrt(q)) (1 - q)``, ``q = ψ/(2h)``, ``A = 0.01 c_a²/h``;
    ``P(ξ) = ½(1 + cos(π ξ/Δb))`` for ``|ξ| < Δb``;
    ``ε = ε(z) + ε(u⊥)``, ``ε(z) = 0.02`` above the still-water level, ``|z/h0| + 0.02`` down
    to one depth ``h0`` below it and ``1`` deeper; ``ε(u⊥) = 0`` for a particle moving away from
    the wall, ``|20 u⊥|/c0`` when approaching, capped at 1.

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
    return r_psi * p_xi * (eps_z + eps_u)


@njit(cache=True, parallel=True, error_model="numpy")
def repulsive_wall_acceleration(x, z, u, w, rho, kind, wx, wz, wnx, wnz, wdb,
                                order, cell_start, ncx, ncz, x0, z0, cell_size, near,
                                h, c0, rho0, z_swl, h0, ax, az):
    """Add the repulsive wall force (:func:`rogers_dalrymple_force`) to ``ax, az`` of every
    fluid particle, gathering wall particles from their (static) cell list; ``near`` marks
    the cells with a wall particle in their stencil
    (:func:`sphillway.neighbours.occupied_neighbourhood`), the others are skipped."""
    n = x.shape[0]
    inv = 1.0 / cell_size
    for a in prange(n):
        if kind[a] == 1:
            continue
        ix = int(math.floor((x[a] - x0) * inv))
        iz = int(math.floor((z[a] - z0) * inv))
        if (ix < -CELL_REACH or iz < -CELL_REACH or ix >= ncx + CELL_REACH
                or iz >= ncz + CELL_REACH):
            continue  # farther than the cell reach from every wall particle
        ix = min(max(ix, 0), ncx - 1)
        iz = min(max(iz, 0), ncz - 1)
        if not near[iz * ncx + ix]:
            continue
        t = rho[a] / rho0
        c_a = c0 * t * t * t
        iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(iz * ncx + ix, ncx, ncz)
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
                                           u_perp, c0)
                fx += f * wnx[k]
                fz += f * wnz[k]
        ax[a] += fx
        az[a] += fz


@njit(cache=True, parallel=True)
def _behind_wall(x, z, kind, wx, wz, wnx, wnz, order, cell_start, ncx, ncz, x0, z0,
                 cell_size, radius2):
    n = x.shape[0]
    behind = np.zeros(n, dtype=np.bool_)
    inv = 1.0 / cell_size
    for a in prange(n):
        if kind[a] != 0:
            continue
        ix = int(math.floor((x[a] - x0) * inv))
        iz = int(math.floor((z[a] - z0) * inv))
        if (ix < -CELL_REACH or iz < -CELL_REACH or ix >= ncx + CELL_REACH
                or iz >= ncz + CELL_REACH):
            continue
        ix = min(max(ix, 0), ncx - 1)
        iz = min(max(iz, 0), ncz - 1)
        iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(iz * ncx + ix, ncx, ncz)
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
