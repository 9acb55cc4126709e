"""Velocity profiles at the step edges: boundary layer, power law, inception point, energy.

Profiles are taken along the normal to the pseudo-bottom from each step edge (SPEC §3);
``y`` is the distance from the edge (m) and ``V`` the velocity component along the
pseudo-bottom (m/s).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import simpson

from .. import hydraulics as hy
from .sections import Section, sample_section

__all__ = [
    "boundary_layer_thickness", "power_law_exponent", "energy_coefficient", "inception_point",
    "energy_loss_slope", "step_edge_analysis",
]


def _profile(y, V):
    y, V = np.asarray(y, dtype=float), np.asarray(V, dtype=float)
    if y.shape != V.shape or y.ndim != 1 or y.size < 2:
        raise ValueError(f"y and V must be 1-D of equal length >= 2, got {y.shape}, {V.shape}")
    if np.any(np.diff(y) <= 0):
        raise ValueError("y must be strictly increasing")
    return y, V


def boundary_layer_thickness(y, V, fraction=0.99):
    """Boundary-layer thickness ``δ`` (m): the lowest ``y`` where ``V = fraction · V_max``
    (``fraction`` in (0, 1], SPEC: 0.99), interpolated linearly between samples."""
    if not 0.0 < fraction <= 1.0:
        raise ValueError(f"fraction must lie in (0, 1], got {fraction!r}")
    y, V = _profile(y, V)
    target = fraction * np.nanmax(V)
    j = int(np.argmax(V >= target))
    if j == 0:
        return float(y[0])
    return float(y[j - 1] + (target - V[j - 1]) * (y[j] - y[j - 1]) / (V[j] - V[j - 1]))


def power_law_exponent(y, V, delta, y_min=0.0):
    """Exponent ``N`` of ``V/V_max = (y/δ)^(1/N)``: least squares of ``ln V = c + ln(y)/N``
    over the samples with ``y_min < y ≤ δ`` (the free intercept makes ``N`` independent of
    how ``V_max`` and ``δ`` are defined).  NaN with fewer than 3 usable samples."""
    y, V = _profile(y, V)
    sel = (y > max(y_min, 0.0)) & (y <= delta * (1 + 1e-12)) & (V > 0)
    if sel.sum() < 3:
        return math.nan
    slope = np.polyfit(np.log(y[sel]), np.log(V[sel]), 1)[0]
    return float(1.0 / slope) if slope > 0 else math.nan


def energy_coefficient(y, v, depth=None, n_samples=401):
    """Kinetic-energy (Coriolis) coefficient ``α = Σ v³ΔA / (V³ A) = ∫v³dy / (V³ d)`` with
    ``V = ∫v dy / d`` over ``0 ≤ y ≤ d`` (``d = depth``, default ``y[-1]``).  The profile is
    resampled linearly on ``n_samples`` (odd) points and integrated by Simpson's rule, so
    profiles piecewise linear in ``y`` give the exact value (uniform: 1, ``v = k y``: 2)."""
    y, v = _profile(y, v)
    d = float(y[-1]) if depth is None else float(depth)
    if not d > 0:
        raise ValueError(f"depth must be > 0, got {d!r}")
    n = n_samples + (n_samples + 1) % 2
    yy = np.linspace(0.0, d, n)
    vv = np.interp(yy, y, v)
    V = simpson(vv, x=yy) / d
    return float(simpson(vv ** 3, x=yy) / (V ** 3 * d))


def inception_point(L, depth, delta, tolerance=0.0):
    """Inception point ``(L_i, d_i)`` (m): the first ``L`` where ``δ(L)`` reaches the
    clear-water depth ``d(L)`` (Chanson 2002), ``δ - d + tolerance`` interpolated linearly
    between the step edges.  ``tolerance`` (m, ≥ 0) accounts for the 0.99 V_max point of a
    fully developed profile lying just below the surface (``0.99^N d`` for a power law, plus
    the kernel smoothing there); :func:`step_edge_analysis` uses one particle spacing.
    ``(nan, nan)`` if ``δ`` never reaches ``d`` or already has at the first readable edge.
    An edge whose ``δ`` or ``d`` is not finite, or whose depth is 0 (a section that could not
    be read: no time-averaged colour above 0.5 there), is skipped and the crossing is
    interpolated between the readable edges either side: one unreadable edge is no evidence
    either way, and stopping at it had lost the inception point of a whole run."""
    if tolerance < 0:
        raise ValueError(f"tolerance must be >= 0, got {tolerance!r}")
    L = np.asarray(L, dtype=float)
    d, dl = np.asarray(depth, dtype=float), np.asarray(delta, dtype=float)
    ok = np.isfinite(L) & np.isfinite(d) & np.isfinite(dl) & (d > 0)
    L, d, dl = L[ok], d[ok], dl[ok]
    gap = dl - d + tolerance
    for j in range(1, L.size):
        if gap[j - 1] < 0.0 <= gap[j]:
            t = -gap[j - 1] / (gap[j] - gap[j - 1])
            return float(L[j - 1] + t * (L[j] - L[j - 1])), float(d[j - 1] + t * (d[j] - d[j - 1]))
    return math.nan, math.nan


def energy_loss_slope(L_over_Li, dH_over_Ho):
    """Least-squares ``A`` of ``ΔH/H_o = A L/L_i`` through the origin, and the correlation
    coefficient ``r`` of the points (``nan`` if undefined)."""
    x, y = np.asarray(L_over_Li, dtype=float), np.asarray(dH_over_Ho, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size == 0 or not np.any(x != 0):
        return math.nan, math.nan
    A = float(x @ y / (x @ x))
    r = float(np.corrcoef(x, y)[0, 1]) if x.size > 2 and np.std(x) > 0 and np.std(y) > 0 else math.nan
    return A, r


def step_edge_analysis(frames, geometry, sampler, dx, H_o, g=hy.G, tolerance=None):
    """Profiles at every step edge of a stepped spillway.

    ``H_o`` is the upstream total head above the crest (m); above step edge ``k`` it is
    ``H_o + z_crest - z_k``.  Returns ``(table, profiles)``: ``table`` maps column names
    (``L, x, z, q, d, d_highest, d_eq, V_max, delta, N, alpha, V_mean, H, H_o, dH_Ho``; SI) to
    lists, one entry per edge, plus the inception point ``L_i, d_i`` and the energy-loss
    fit ``A, A_r`` (on ``L/L_i``); ``profiles`` the :class:`SectionProfile` objects.
    ``tolerance`` of :func:`inception_point` defaults to ``dx``.

    ``L_i_eq, d_i_eq``: the inception point read on the equivalent clear-water depth
    ``d_eq = ∫ c dy`` instead of the colour-0.5 depth ``d``.  ``d`` stays the analysis's depth
    (SPEC §3); at a resolved free surface the two differ by about half a spacing, but on a
    coarse or disordered one the colour level stands above the water and ``L_i`` read on it
    can be set by that, not by the boundary layer (docs/validation.md, thirty-first and
    thirty-second sessions).
    """
    theta = geometry.chute_angle
    cols = {k: [] for k in ("L", "x", "z", "q", "d", "d_highest", "d_eq", "V_max", "delta",
                            "N", "alpha", "V_mean", "H", "H_o", "dH_Ho")}
    profiles = []
    for (x, z), L in zip(geometry.step_edges, geometry.step_edge_distances):
        prof = sample_section(frames, Section.normal_to_pseudo_bottom((x, z), theta), sampler, dx)
        profiles.append(prof)
        y, V = prof.wet()
        d = prof.depth_colour
        ok = y.size >= 2 and d > 0
        delta = boundary_layer_thickness(y, V) if ok else math.nan
        v_mean = prof.mean_velocity
        alpha = energy_coefficient(y, V, d) if ok else math.nan
        head = float(hy.total_head(d, v_mean, theta, alpha, g)) if ok else math.nan
        h_o = H_o + geometry.crest_z - z
        for k, v in (("L", L), ("x", x), ("z", z), ("q", prof.discharge), ("d", d),
                     ("d_highest", prof.depth_highest), ("d_eq", prof.depth_equivalent),
                     ("V_max", float(np.nanmax(V)) if ok else math.nan), ("delta", delta),
                     ("N", power_law_exponent(y, V, delta, 0.5 * dx) if ok else math.nan),
                     ("alpha", alpha), ("V_mean", v_mean), ("H", head), ("H_o", h_o),
                     ("dH_Ho", (h_o - head) / h_o)):
            cols[k].append(float(v))
    tolerance = dx if tolerance is None else tolerance
    L_i, d_i = inception_point(cols["L"], cols["d"], cols["delta"], tolerance)
    L_i_eq, d_i_eq = inception_point(cols["L"], cols["d_eq"], cols["delta"], tolerance)
    A, r = energy_loss_slope(np.array(cols["L"]) / L_i, cols["dH_Ho"]) if L_i > 0 else (math.nan,) * 2
    return {**cols, "L_i": L_i, "d_i": d_i, "L_i_eq": L_i_eq, "d_i_eq": d_i_eq,
            "A": A, "A_r": r}, profiles
