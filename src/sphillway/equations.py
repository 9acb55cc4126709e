"""The physics terms of SPEC §1 as small inlined ``@njit`` functions.

Each function computes one term of one equation for one particle pair (or one particle) and is
named after it; :mod:`sphillway.scheme` composes the terms a case selects into one fused
neighbour loop.  Notation: particle ``a`` gathers from neighbour ``b``; ``dx, dz`` are
``r_ab = r_a - r_b``; ``du, dw`` are ``u_ab``; ``gx, gz`` are ``∇_a W_ab = F(r) r_ab``
(see :mod:`sphillway.kernels`); ``eta2 = 0.01 h²`` guards ``|r_ab|²``.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = [
    "tait_pressure",
    "tait_density",
    "sound_speed",
    "continuity",
    "pressure_gradient",
    "laminar_viscosity",
    "artificial_viscosity",
    "sps_stress",
    "xsph_velocity",
    "viscous_time_step_factor",
    "riemann_star_state",
    "riemann_continuity",
    "riemann_pair_jumps",
    "riemann_continuity_along",
    "riemann_pressure_gradient",
    "tensile_stress",
    "tensile_correction",
    "delta_sph_diffusion",
    "hydrostatic_density_difference",
    "invert_2x2",
]


@njit(inline="always", cache=True)
def tait_pressure(rho, rho0, b_tait, gamma):
    """Tait equation of state ``P = B[(ρ/ρ0)^γ - 1]`` (Pa), ``B = c0² ρ0/γ``."""
    t = rho / rho0
    if gamma == 7.0:
        # γ = 7 (water, the default) by multiplication: a general power costs as much as
        # the rest of the integrator update together
        t2 = t * t
        return b_tait * (t2 * t2 * t2 * t - 1.0)
    return b_tait * (t ** gamma - 1.0)


@njit(inline="always", cache=True)
def tait_density(p, rho0, b_tait, gamma):
    """Inverse of the Tait equation: density (kg/m³) giving pressure ``p`` (Pa)."""
    return rho0 * (1.0 + p / b_tait) ** (1.0 / gamma)


@njit(inline="always", cache=True)
def sound_speed(rho, rho0, c0):
    """Local speed of sound ``c = c0 (ρ/ρ0)^((γ-1)/2)`` for γ = 7 (m/s)."""
    t = rho / rho0
    return c0 * t * t * t


@njit(inline="always", cache=True)
def continuity(m_b, du, dw, gx, gz):
    """Continuity ``dρ_a/dt += m_b u_ab · ∇_a W_ab`` (kg/m³/s)."""
    return m_b * (du * gx + dw * gz)


@njit(inline="always", cache=True)
def pressure_gradient(m_b, p_over_rho2_a, p_over_rho2_b):
    """Scalar factor of the symmetric pressure term,
    ``du_a/dt += -m_b (P_a/ρ_a² + P_b/ρ_b²) ∇_a W_ab``; multiply by ``(gx, gz)``."""
    return -m_b * (p_over_rho2_a + p_over_rho2_b)


@njit(inline="always", cache=True)
def tensile_stress(p_over_rho2):
    """``R_a = ε P_a/ρ_a²`` of :func:`tensile_correction` (m⁵/(kg s²), as ``P/ρ²``):
    ``ε = -0.2`` under tension (``P < 0``, so ``R > 0`` pushes the pair apart) and ``0.01``
    under compression (Monaghan 2000; the values DualSPHysics uses with the cubic spline)."""
    return p_over_rho2 * (0.01 if p_over_rho2 > 0.0 else -0.2)


@njit(inline="always", cache=True)
def tensile_correction(m_b, w_ratio, r_a, r_b):
    """Monaghan (2000) artificial stress against the tensile (clumping) instability,
    ``du_a/dt += -m_b (R_a + R_b) f_ab^4 ∇_a W_ab`` with ``f_ab = W_ab/W(Δx)``
    (``w_ratio``) and ``R`` from :func:`tensile_stress`; multiply by ``(gx, gz)``.  It acts
    only between particles closer than the lattice spacing (``f`` grows above 1 there) and
    repels pairs whose pressure is negative, where the pressure term itself attracts them."""
    f2 = w_ratio * w_ratio
    return -m_b * (r_a + r_b) * f2 * f2


@njit(inline="always", cache=True)
def laminar_viscosity(m_b, nu0, inv_rho_sum, f_ab, r2, inv_r2eta):
    """Lo & Shao (2002) laminar viscosity factor,
    ``du_a/dt += m_b [4 ν0 r_ab·∇_a W_ab / ((ρ_a+ρ_b)(|r_ab|² + 0.01h²))] u_ab``;
    multiply by ``(du, dw)``.  ``r_ab·∇_a W_ab = F r²``; ``inv_rho_sum = 1/(ρ_a+ρ_b)``,
    ``inv_r2eta = 1/(|r_ab|² + 0.01h²)`` are shared with other terms."""
    return m_b * 4.0 * nu0 * f_ab * r2 * inv_rho_sum * inv_r2eta


@njit(inline="always", cache=True)
def artificial_viscosity(m_b, alpha, h, c_a, c_b, inv_rho_sum, udotr, inv_r2eta):
    """Monaghan artificial viscosity factor ``-m_b Π_ab`` with
    ``Π_ab = -α c̄ μ_ab / ρ̄``, ``μ_ab = h u_ab·r_ab/(r_ab² + 0.01h²)`` for approaching pairs
    (``u_ab·r_ab < 0``), else 0; multiply by ``(gx, gz)``.  With ``c̄ = (c_a+c_b)/2`` and
    ``ρ̄ = (ρ_a+ρ_b)/2``: ``-m_b Π_ab = m_b α (c_a+c_b) μ_ab / (ρ_a+ρ_b)``."""
    if udotr >= 0.0:
        return 0.0
    return m_b * alpha * (c_a + c_b) * h * udotr * inv_r2eta * inv_rho_sum


@njit(inline="always", cache=True)
def sps_stress(dudx, dudz, dwdx, dwdz, rho, dl, cs, ci):
    """Sub-particle-scale (Smagorinsky) stress of Gotoh et al. (2004), divided by ``ρ²``.

    ``τ_ij/ρ = ν_t (2 S_ij - (2/3) S_kk δ_ij) - (2/3) C_I Δl² δ_ij |S|²``,
    ``ν_t = (C_s Δl)² |S|``, ``|S| = sqrt(2 S_ij S_ij)``.  Returns ``τ/ρ²`` components
    ``(xx, xz, zz)`` in m²/s²/(kg/m³), the form the symmetric momentum term needs:
    ``du_a/dt += Σ_b m_b (τ_a/ρ_a² + τ_b/ρ_b²)·∇_a W_ab``.
    """
    sxx = dudx
    szz = dwdz
    sxz = 0.5 * (dudz + dwdx)
    s2 = 2.0 * (sxx * sxx + szz * szz + 2.0 * sxz * sxz)
    s_mod = math.sqrt(s2)
    nu_t = (cs * dl) ** 2 * s_mod
    skk3 = (sxx + szz) * (2.0 / 3.0)
    iso = (2.0 / 3.0) * ci * dl * dl * s2
    inv_rho = 1.0 / rho
    txx = (nu_t * (2.0 * sxx - skk3) - iso) * inv_rho
    tzz = (nu_t * (2.0 * szz - skk3) - iso) * inv_rho
    txz = nu_t * 2.0 * sxz * inv_rho
    return txx, txz, tzz


@njit(inline="always", cache=True)
def xsph_velocity(m_b, inv_rho_sum, du, dw, w_ab):
    """XSPH velocity correction (Monaghan 1989), ``Σ_b (m_b/ρ̄_ab) u_ba W_ab`` with
    ``ρ̄_ab = (ρ_a+ρ_b)/2``; multiply by ``ε`` (0.5) and add to ``u_a`` to move the particle."""
    fac = -2.0 * m_b * w_ab * inv_rho_sum
    return fac * du, fac * dw


@njit(inline="always", cache=True)
def viscous_time_step_factor(h, udotr, inv_r2eta):
    """``|h u_ab·r_ab / (r_ab² + 0.01h²)|`` of the Monaghan & Kos (1999) viscous time-step
    condition."""
    return abs(h * udotr * inv_r2eta)


@njit(inline="always", cache=True)
def riemann_star_state(u_a, u_b, p_a, p_b, z_a, z_b):
    """Linearised (acoustic) Riemann problem between ``a`` (left) and ``b`` (right) along
    ``e = (r_b - r_a)/|r_ab|`` (Parshikov 1999; Vila 1999).

    ``u_a, u_b`` are the velocities along ``e`` (``U = u·e``, m/s), ``p`` pressures (Pa),
    ``z = ρc`` acoustic impedances (kg/m²/s).  Returns ``(U*, P*)``::

        U* = (Z_a U_a + Z_b U_b + P_a - P_b) / (Z_a + Z_b)
        P* = (Z_b P_a + Z_a P_b + Z_a Z_b (U_a - U_b)) / (Z_a + Z_b)

    Approaching particles (``U_a > U_b``) get ``P*`` above the impedance-weighted mean.
    """
    inv = 1.0 / (z_a + z_b)
    u_star = (z_a * u_a + z_b * u_b + p_a - p_b) * inv
    p_star = (z_b * p_a + z_a * p_b + z_a * z_b * (u_a - u_b)) * inv
    return u_star, p_star


@njit(inline="always", cache=True)
def riemann_star_state_split(u_a, u_b, p_a, p_b, z_a, z_b, inv_z, dp_jump, du_jump):
    """:func:`riemann_star_state` with its impedance-weighted means from one state and its
    jumps from another (the pair loop's lagged level, :func:`sphillway.scheme.make_interaction`)::

        U* = (Z_a U_a + Z_b U_b + ΔP) / (Z_a + Z_b)
        P* = (Z_b P_a + Z_a P_b + Z_a Z_b ΔU) / (Z_a + Z_b)

    ``u, p, z`` as there, ``inv_z = 1/(Z_a + Z_b)``, ``dp_jump = ΔP`` (Pa) and
    ``du_jump = ΔU`` (m/s; already scaled by :func:`riemann_dissipation_limiter` where that
    is used).  With ``ΔP = P_a - P_b`` and ``ΔU = U_a - U_b`` it is
    :func:`riemann_star_state`; written as one expression so that the pair loop forms the
    star state once instead of correcting the acoustic one."""
    u_star = (z_a * u_a + z_b * u_b + dp_jump) * inv_z
    p_star = (z_b * p_a + z_a * p_b + z_a * z_b * du_jump) * inv_z
    return u_star, p_star


@njit(inline="always", cache=True)
def riemann_dissipation_limiter(du_n, rho_sum, inv_z_sum, eta):
    """Low-dissipation limiter of Zhang, Hu & Adams (2017) for the pressure jump of
    :func:`riemann_star_state`, as the factor ``β/c̄`` that multiplies
    ``Z_a Z_b (U_a - U_b)/(Z_a + Z_b)``::

        β = min(η max(U_a - U_b, 0), c̄),   c̄ = (Z_a + Z_b)/(ρ_a + ρ_b)

    ``du_n = U_a - U_b`` (m/s, positive for approaching particles), ``rho_sum = ρ_a + ρ_b``
    (kg/m³), ``inv_z_sum = 1/(Z_a + Z_b)`` (m²s/kg, already at hand in the pair loop), ``η``
    dimensionless (3).  The acoustic jump acts like an artificial viscosity with coefficient
    about 1 (its velocity scale is the sound speed); with the limiter its scale is ``η``
    times the velocity jump itself, and receding pairs (``U_a < U_b``) get none.  Returns a
    number in ``[0, 1]``; written without a branch so that the pair loop stays straight."""
    # the factor η ρ̄/Z̄ does not wait for du_n: a shorter chain to P* in the pair loop
    return min(max(du_n, 0.0) * (eta * rho_sum * inv_z_sum), 1.0)


@njit(inline="always", cache=True)
def riemann_pair_state(dx, dz, inv_r, u_a, w_a, u_b, w_b, du_lag, dw_lag, p_a, p_b, dp_lag,
                       z_a, z_b, rho_sum, limited, eta):
    """The star state of the pair ``ab`` along ``e = (r_b - r_a)/|r_ab|``, as the gather loop
    (the reference) uses it: ``(e_x, e_z, U_a, U_b, U*, P*)`` with ``U = u·e`` (m/s),
    :func:`riemann_star_state_split` of the current normal velocities and pressures ``p``
    (Pa) and the lagged jumps ``ΔU = (Δu_lag, Δw_lag)·e`` and ``ΔP = dp_lag``.
    ``(dx, dz) = r_a - r_b`` (m), ``inv_r = 1/|r_ab|``; ``z`` the impedances ``ρc``,
    ``rho_sum = ρ_a + ρ_b``; ``limited`` scales ``ΔU`` by :func:`riemann_dissipation_limiter`
    with ``eta``."""
    ex = -dx * inv_r
    ez = -dz * inv_r
    un_a = u_a * ex + w_a * ez
    un_b = u_b * ex + w_b * ez
    inv_z = 1.0 / (z_a + z_b)
    jump = du_lag * ex + dw_lag * ez
    if limited:
        jump *= riemann_dissipation_limiter(jump, rho_sum, inv_z, eta)
    u_star, p_star = riemann_star_state_split(un_a, un_b, p_a, p_b, z_a, z_b, inv_z, dp_lag,
                                              jump)
    return ex, ez, un_a, un_b, u_star, p_star


@njit(inline="always", cache=True)
def riemann_pair_jumps(du_n, du_jump, dp_jump, p_a, p_b, z_a, z_b, inv_z, rho_sum, limited,
                       eta):
    """:func:`riemann_star_state_split` written in the differences the pair loop needs:
    ``(U_a - U*, U* - U_b, P*)``::

        U_a - U* = (Z_b (U_a - U_b) - ΔP) / (Z_a + Z_b)
        U* - U_b = (Z_a (U_a - U_b) + ΔP) / (Z_a + Z_b)
        P*       = (Z_b P_a + Z_a P_b + Z_a Z_b ΔU) / (Z_a + Z_b)

    ``du_n = U_a - U_b`` of the current state and ``du_jump = ΔU`` of the lagged one, both
    along ``e = (r_b - r_a)/|r_ab|`` (m/s); ``dp_jump = ΔP`` (Pa, lagged); ``p`` pressures
    (Pa), ``z`` impedances ``ρc`` and ``inv_z = 1/(Z_a + Z_b)``; ``limited`` scales ``ΔU`` by
    :func:`riemann_dissipation_limiter` with ``rho_sum = ρ_a + ρ_b`` and ``eta``.  Equal to
    :func:`riemann_pair_state` (to round-off, tested) without forming ``U_a``, ``U_b`` and
    ``U*`` themselves: ``U_a - U_b = -u_ab·r_ab/|r_ab|`` is already at hand in the loop."""
    if limited:
        du_jump *= riemann_dissipation_limiter(du_jump, rho_sum, inv_z, eta)
    ds_a = (z_b * du_n - dp_jump) * inv_z
    ds_b = (z_a * du_n + dp_jump) * inv_z
    p_star = (z_b * p_a + z_a * p_b + z_a * z_b * du_jump) * inv_z
    return ds_a, ds_b, p_star


@njit(inline="always", cache=True)
def riemann_continuity_along(vol_b, rho_a, ds_a, e_dot_grad):
    """:func:`riemann_continuity` for ``u_a - u*`` along the pair line: ``dρ_a/dt +=
    2 ρ_a (m_b/ρ_b) (U_a - U*) e·∇_a W_ab`` with ``ds_a = U_a - U*`` (m/s) and ``e_dot_grad =
    e·∇_a W_ab`` (1/m³); ``-F |r_ab|`` for the plain kernel."""
    return 2.0 * rho_a * vol_b * ds_a * e_dot_grad


@njit(inline="always", cache=True)
def riemann_pressure_gradient(m_b, p_star, rho_a, rho_b):
    """Vila-form momentum factor ``du_a/dt += -m_b 2P*/(ρ_a ρ_b) ∇_a W_ab``; multiply by
    ``(gx, gz)``.  For ``P* = P_a = P_b`` and ``ρ_a = ρ_b`` it equals
    :func:`pressure_gradient`."""
    return -2.0 * m_b * p_star / (rho_a * rho_b)


@njit(inline="always", cache=True)
def riemann_continuity(vol_b, rho_a, du_star, dw_star, gx, gz):
    """Vila-form continuity ``dρ_a/dt += 2 ρ_a (m_b/ρ_b) (u_a - u*)·∇_a W_ab``; ``du_star,
    dw_star`` is ``u_a - u*``.  For equal states ``u* = (u_a + u_b)/2`` along ``e`` and it equals
    :func:`continuity`."""
    return 2.0 * rho_a * vol_b * (du_star * gx + dw_star * gz)


@njit(inline="always", cache=True)
def delta_sph_diffusion(delta_h_c0, vol_b, drho_ab, f_ab, r2, inv_r2eta):
    """δ-SPH density diffusion (Molteni & Colagrossi 2009),
    ``dρ_a/dt += 2 δ h c0 (m_b/ρ_b) (ρ_a - ρ_b) r_ab·∇_a W_ab / (|r_ab|² + 0.01h²)``
    (the SPEC form ``m_b (ρ_a/ρ_b - 1)`` written with ``V_b = m_b/ρ_b``).  ``r_ab·∇_a W_ab =
    F r² < 0``, so the term lowers ``ρ_a`` where ``ρ_a > ρ_b``.  ``drho_ab`` is ``ρ_a - ρ_b``,
    less its hydrostatic part for the Fourtakas et al. (2019) variant."""
    return 2.0 * delta_h_c0 * vol_b * drho_ab * f_ab * r2 * inv_r2eta


@njit(inline="always", cache=True)
def hydrostatic_density_difference(rho0, gravity, c0, dz):
    """Hydrostatic part of ``ρ_a - ρ_b`` for ``dz = z_a - z_b`` (m): ``-ρ0 g dz / c0²``
    (kg/m³), the Tait relation ``ρ = ρ0 (1 + ρ0 g d/B)^{1/γ}`` linearised; the neglected
    term is of relative order ``g·2h/c0² ≈ 1e-4``.  Subtracting it (Fourtakas et al. 2019)
    keeps δ-SPH from diffusing the hydrostatic density gradient, which otherwise pushes still
    water near walls and the free surface."""
    return -rho0 * gravity * dz / (c0 * c0)


@njit(inline="always", cache=True)
def invert_2x2(m_xx, m_xz, m_zx, m_zz, sigma_tol):
    """Inverse of ``M = [[m_xx, m_xz], [m_zx, m_zz]]``; the identity when the smallest
    singular value ``σ_min(M) <= sigma_tol`` (the near-singular fallback of kernel gradient
    correction).  Returns ``(l_xx, l_xz, l_zx, l_zz)``.

    ``σ_min² = det² / σ_max²`` with ``σ_max² = (F + sqrt(F² - 4 det²))/2``, ``F = Σ m_ij²``
    (the two singular values satisfy ``σ_1² + σ_2² = F``, ``σ_1 σ_2 = |det|``).  Why not
    ``|det M|``: a small singular value beside a large one passes a determinant test while
    ``M⁻¹`` amplifies one direction by ``1/σ_min``."""
    det = m_xx * m_zz - m_xz * m_zx
    frob = m_xx * m_xx + m_xz * m_xz + m_zx * m_zx + m_zz * m_zz
    smax2 = 0.5 * (frob + math.sqrt(max(frob * frob - 4.0 * det * det, 0.0)))
    if smax2 <= 0.0 or det * det <= sigma_tol * sigma_tol * smax2:
        return 1.0, 0.0, 0.0, 1.0
    inv = 1.0 / det
    return m_zz * inv, -m_xz * inv, -m_zx * inv, m_xx * inv
