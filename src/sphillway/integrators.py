"""Time integrators (SPEC §1 "Time integration").

Each integrator advances a :class:`~sphillway.simulation.Simulation` by one step through
``sim.evaluate()`` (forces at the current state) and ``@njit`` update kernels over the flat
particle arrays.  Dynamic wall particles (``kind == 1``) only update their density, which is
kept at or above ``ρ0``.  Open-boundary buffer particles (``kind == 2``,
:mod:`sphillway.open_boundaries`) are *kinematic*: they move with their own (imposed) velocity
and keep velocity and density; the forces computed for them are ignored.

Each integrator lists in ``levels`` the extra time-level fields it keeps per particle and the
field each copies at a consistent state (``{"u_old": "u", ...}``), so that code adding
particles between steps (the inflow) can give them a consistent integrator state.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .equations import tait_pressure

__all__ = ["Verlet", "Symplectic", "INTEGRATORS"]

_WALL = 1
_BUFFER = 2


@njit(cache=True, parallel=True, error_model="numpy")
def verlet_update(x, z, u, w, rho, p, u_old, w_old, rho_old, kind,
                  ax, az, drho, xu, xw, eps, dt, forward, rho0, b_tait, gamma):
    """Verlet (Verlet 1967; SPHysics): ``φ^{n+1} = φ^{n-1} + 2Δt F^n`` for ``u`` and ``ρ``,
    ``r^{n+1} = r^n + Δt V^n + ½Δt² F^n`` with ``V`` the XSPH velocity; with ``forward`` the
    step is ``φ^{n+1} = φ^n + Δt F^n`` instead, which decouples the two leapfrog chains."""
    n = x.shape[0]
    for a in prange(n):
        if forward:
            rho_new = rho[a] + dt * drho[a]
        else:
            rho_new = rho_old[a] + 2.0 * dt * drho[a]
        if kind[a] == _WALL:
            rho_new = max(rho_new, rho0)
        elif kind[a] == _BUFFER:  # kinematic: moves with its own velocity, keeps u and rho
            rho_new = rho[a]
            x[a] += dt * u[a]
            z[a] += dt * w[a]
            u_old[a] = u[a]
            w_old[a] = w[a]
        else:
            if forward:
                u_new = u[a] + dt * ax[a]
                w_new = w[a] + dt * az[a]
            else:
                u_new = u_old[a] + 2.0 * dt * ax[a]
                w_new = w_old[a] + 2.0 * dt * az[a]
            x[a] += dt * (u[a] + eps * xu[a]) + 0.5 * dt * dt * ax[a]
            z[a] += dt * (w[a] + eps * xw[a]) + 0.5 * dt * dt * az[a]
            u_old[a] = u[a]
            w_old[a] = w[a]
            u[a] = u_new
            w[a] = w_new
        rho_old[a] = rho[a]
        rho[a] = rho_new
        p[a] = tait_pressure(rho_new, rho0, b_tait, gamma)


@njit(cache=True, parallel=True, error_model="numpy")
def symplectic_predict(x, z, u, w, rho, p, x_n, z_n, u_n, w_n, rho_n, kind,
                       ax, az, drho, xu, xw, eps, dt, rho0, b_tait, gamma):
    """Symplectic position-Verlet predictor (DualSPHysics): half a step from level ``n``,
    which is saved in the ``*_n`` arrays."""
    n = x.shape[0]
    half = 0.5 * dt
    for a in prange(n):
        x_n[a] = x[a]
        z_n[a] = z[a]
        u_n[a] = u[a]
        w_n[a] = w[a]
        rho_n[a] = rho[a]
        r = rho[a] + half * drho[a]
        if kind[a] == _WALL:
            r = max(r, rho0)
        elif kind[a] == _BUFFER:  # kinematic
            r = rho[a]
            x[a] += half * u[a]
            z[a] += half * w[a]
        else:
            x[a] += half * (u[a] + eps * xu[a])
            z[a] += half * (w[a] + eps * xw[a])
            u[a] += half * ax[a]
            w[a] += half * az[a]
        rho[a] = r
        p[a] = tait_pressure(r, rho0, b_tait, gamma)


@njit(cache=True, parallel=True, error_model="numpy")
def symplectic_correct(x, z, u, w, rho, p, x_n, z_n, u_n, w_n, rho_n, kind,
                       ax, az, drho, xu, xw, eps, dt, rho0, b_tait, gamma):
    """Symplectic corrector: ``u^{n+1} = u^n + Δt F^{n+½}``,
    ``r^{n+1} = r^n + Δt (u^{n+1} + u^n)/2``, ``ρ^{n+1} = ρ^n (2 - ε)/(2 + ε)`` with
    ``ε = -(Dρ/ρ)^{n+½} Δt``."""
    n = x.shape[0]
    for a in prange(n):
        e = -drho[a] / rho[a] * dt
        r = rho_n[a] * (2.0 - e) / (2.0 + e)
        if kind[a] == _WALL:
            r = max(r, rho0)
        elif kind[a] == _BUFFER:  # kinematic
            r = rho_n[a]
            x[a] = x_n[a] + dt * u_n[a]
            z[a] = z_n[a] + dt * w_n[a]
            u[a] = u_n[a]
            w[a] = w_n[a]
        else:
            u_new = u_n[a] + dt * ax[a]
            w_new = w_n[a] + dt * az[a]
            x[a] = x_n[a] + dt * (0.5 * (u_new + u_n[a]) + eps * xu[a])
            z[a] = z_n[a] + dt * (0.5 * (w_new + w_n[a]) + eps * xw[a])
            u[a] = u_new
            w[a] = w_new
        rho[a] = r
        p[a] = tait_pressure(r, rho0, b_tait, gamma)


class Verlet:
    """Verlet with a forward (Euler) step every ``n_verlet`` steps; one force evaluation per
    step.  Second time level stored in the particle fields ``u_old, w_old, rho_old``."""

    evaluations_per_step = 1
    levels = {"u_old": "u", "w_old": "w", "rho_old": "rho"}

    def __init__(self, n_verlet: int = 50):
        self.n_verlet = n_verlet

    def prepare(self, pa):
        for name, src in self.levels.items():
            if name not in pa:
                pa.add_field(name)
                pa[name][:] = pa[src]

    def step(self, sim) -> float:
        pa, k = sim.particles, sim.constants
        sim.evaluate()
        f = sim.forces
        dt = sim.time_step()
        forward = sim.step_count % self.n_verlet == 0
        verlet_update(pa.x, pa.z, pa.u, pa.w, pa.rho, pa.p, pa.u_old, pa.w_old, pa.rho_old,
                      pa.kind, f["ax"], f["az"], f["drho"], f["xu"], f["xw"], k.xsph, dt,
                      forward, k.rho0, k.b_tait, k.gamma)
        return dt


class Symplectic:
    """Symplectic position Verlet (second order; two force evaluations per step).  The time
    step comes from the forces at the start of the step."""

    evaluations_per_step = 2
    levels = {"x_n": "x", "z_n": "z", "u_n": "u", "w_n": "w", "rho_n": "rho"}

    def __init__(self, n_verlet: int = 0):
        pass

    def prepare(self, pa):
        for name in ("x_n", "z_n", "u_n", "w_n", "rho_n"):
            pa.add_field(name)

    def step(self, sim) -> float:
        pa, k = sim.particles, sim.constants
        sim.evaluate()
        f = sim.forces
        dt = sim.time_step()
        args = (pa.x, pa.z, pa.u, pa.w, pa.rho, pa.p, pa.x_n, pa.z_n, pa.u_n, pa.w_n,
                pa.rho_n, pa.kind)
        symplectic_predict(*args, f["ax"], f["az"], f["drho"], f["xu"], f["xw"], k.xsph, dt,
                           k.rho0, k.b_tait, k.gamma)
        sim.evaluate()
        symplectic_correct(*args, f["ax"], f["az"], f["drho"], f["xu"], f["xw"], k.xsph, dt,
                           k.rho0, k.b_tait, k.gamma)
        return dt


INTEGRATORS = {"verlet": Verlet, "symplectic": Symplectic}
