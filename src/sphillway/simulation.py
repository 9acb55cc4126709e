"""The simulation: particles + scheme + integrator + output, advanced in time.

Data flow: :class:`~sphillway.case.Case` → :class:`~sphillway.geometry.Layout` →
:class:`~sphillway.particles.ParticleArrays` → :class:`Simulation` → HDF5 file
(:mod:`sphillway.io`) → :mod:`sphillway.analysis`.

    >>> import sphillway
    >>> case = sphillway.Case.from_dict({"case": {"kind": "dam_break"},
    ...     "particles": {"dx": 0.0073}, "run": {"t_end": 0.1}})
    >>> sim = sphillway.Simulation(case)
    >>> sim.run(output="dam.h5")                                    # doctest: +SKIP

All arithmetic happens in ``@njit`` kernels; this class only holds configuration and
orchestrates.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, replace

import numba
import numpy as np

from .boundaries import (WALL_FUNCTION_MIN_DISTANCE, WALL_FUNCTION_MIN_SUPPORT, WallParticles,
                         count_leaks, drop_wallward_shift, full_wall_support,
                         make_mdbc_density, make_wall_function, mdbc_ghost_nodes,
                         repulsive_wall_acceleration)
from .case import Case, CaseError
from .constants import RHO0, SPS_CI, TAIT_GAMMA
from .corrections import (FILTER_PASSES, LOOP_DENSITY_TERMS, gradient_correction_factors,
                          apply_particle_shift, kernel_correction_factors,
                          make_density_filter, make_particle_shifting,
                          make_shift_density_change)
from .equations import tait_pressure
from .geometry import Layout, build_layout, dynamic_wall_rows, mdbc_wall_rows, repulsive_row
from .integrators import INTEGRATORS
from .io import OutputWriter
from .neighbours import build_cell_list, cell_size, occupied_neighbourhood
from .open_boundaries import OpenBoundaries
from .particles import FLUID, WALL, ParticleArrays
from .scheme import make_interaction, make_pair_interaction, time_step

__all__ = ["Simulation", "SimulationError", "Constants"]


#: Distance (in dx) of the repulsive wall row behind the wall line.  The first fluid row is
#: dx/2 in front of the line, so it starts 1.25 dx from the wall particles.  With the row on
#: the line the bottom row of a resting tank is pushed up at 150 m/s² at t = 0; measured on the
#: 1.0 m x 0.5 m still tank (dx = 0.02 m, α = 0.3) the start-up transient decays best at 0.75
#: (max speed 0.035 m/s at 3 s against 0.117 at 0.5 and 0.058 at 1.0; median pressure error
#: -1 %, +3 % and -5 %).
REPULSIVE_ROW_OFFSET = 0.75


class SimulationError(RuntimeError):
    """The run became unphysical (non-finite values, particles outside the domain, ...)."""


@dataclass(frozen=True)
class Constants:
    """Numerical constants of a run, resolved once from the case (SI units)."""

    dx: float  # initial particle spacing (m)
    h: float  # smoothing length (m)
    c0: float  # reference speed of sound (m/s)
    rho0: float  # reference density (kg/m³)
    gamma: float  # Tait exponent
    b_tait: float  # Tait B = c0² ρ0/γ (Pa)
    mass: float  # particle mass (kg per m of span)
    gravity: float  # g (m/s²), acting in -z
    xsph: float  # XSPH ε
    cfl: float
    nu0: float
    alpha: float
    z_swl: float  # still-water level for the repulsive wall force (m)
    h0: float  # depth below it (m)
    delta: float  # δ-SPH coefficient
    sps_cs: float  # Smagorinsky constant C_s of the SPS eddy viscosity


class Simulation:
    """A WCSPH run of one case.

    Parameters
    ----------
    case : Case
        validated case (see :func:`sphillway.load_case`).
    layout : Layout, optional
        pre-built geometry; by default built from the case.
    """

    def __init__(self, case: Case, layout: Layout | None = None):
        self.case = case
        self.layout = layout if layout is not None else build_layout(case)
        ph, lay = case.physics, self.layout
        dx = case.particles["dx"]
        h = ph["coef_h"] * math.sqrt(2.0) * dx
        g = ph["gravity"]
        c0 = ph["c0"] if ph["c0"] > 0 else ph["coef_c"] * math.sqrt(g * lay.height_scale)
        self.constants = Constants(
            dx=dx, h=h, c0=c0, rho0=RHO0, gamma=TAIT_GAMMA, b_tait=c0 * c0 * RHO0 / TAIT_GAMMA,
            mass=RHO0 * lay.particle_volume, gravity=g, xsph=ph["xsph"], cfl=ph["cfl"],
            nu0=ph["nu"], alpha=ph["alpha"], z_swl=lay.still_water_level, h0=lay.depth,
            delta=ph["delta"], sps_cs=ph["sps_cs"])
        #: the constants as resolved from the case; ``constants`` itself changes during a run
        #: where ``physics.still_water_level = "reservoir"`` (``z_swl``, ``h0``)
        self.setup_constants = self.constants
        self._threads = case.run["threads"]
        if self._threads:
            numba.set_num_threads(min(self._threads, numba.config.NUMBA_NUM_THREADS))

        # particles: fluid, then dynamic wall particles if that wall model is chosen
        self.particles = pa = ParticleArrays(0)
        self._append(lay.fluid_x, lay.fluid_z, FLUID)
        db = ph["wall_spacing"] or dx
        # The repulsive row sits REPULSIVE_ROW_OFFSET·dx behind the wall line; the same row
        # serves as leak markers for every wall model.
        self.markers = repulsive_row(lay.walls, REPULSIVE_ROW_OFFSET * dx, db,
                                     ph["convex_corners"])
        if ph["boundary"] == "repulsive":
            self.walls = self.markers
        else:
            if ph["boundary"] == "mdbc":
                bx, bz = mdbc_wall_rows(lay.walls, dx, 2.0 * h)
            else:
                bx, bz = dynamic_wall_rows(lay.walls, dx, ph["wall_rows"])
            self._append(bx, bz, WALL)
            e = np.zeros(0)
            self.walls = WallParticles(e, e, e, e, e)
        self._mdbc = None
        if ph["boundary"] == "mdbc":
            # ghost nodes travel with their wall particle through every re-sort
            pa.add_field("ghost_x")
            pa.add_field("ghost_z")
            wall = pa.kind == WALL
            pa.ghost_x[wall], pa.ghost_z[wall] = mdbc_ghost_nodes(lay.walls, pa.x[wall],
                                                                  pa.z[wall])
            self._mdbc = make_mdbc_density(ph["kernel"])
        self._marker_cells = build_cell_list(self.markers.x, self.markers.z, cell_size(h),
                                             _bounds(self.markers))
        self._wall_cells = build_cell_list(self.walls.x, self.walls.z, cell_size(h),
                                           _bounds(self.walls))
        self._wall_near = occupied_neighbourhood(self._wall_cells)
        # the wall row that pushes the fluid: the repulsive walls themselves (full force), or
        # with dynamic / mDBC walls and physics.impact_guard the marker row, with only the
        # force's approach term (depth term 0)
        self._push = None
        if len(self.walls):
            self._push = (self.walls, self._wall_cells, self._wall_near, 1.0)
        elif ph["impact_guard"]:
            self._push = (self.markers, self._marker_cells,
                          occupied_neighbourhood(self._marker_cells), 0.0)
        self._wall_function = None
        if ph["wall_function"] != "none" and len(self.walls):
            self._wall_function = make_wall_function(ph["kernel"])
            self._wall_shear = np.zeros(len(self.walls))
            # distance of the wall line in front of the repulsive row (m)
            self._wall_offset = REPULSIVE_ROW_OFFSET * dx
            self._wall_min_distance = WALL_FUNCTION_MIN_DISTANCE * dx
            self._wall_min_support = WALL_FUNCTION_MIN_SUPPORT * full_wall_support(
                ph["kernel"], h, dx, self._wall_offset)
            self._wall_roughness = ph["wall_roughness"]
        # inflow / outflow buffers (sphillway.open_boundaries): adds the buffer particles
        self.open_boundaries = (OpenBoundaries(self, lay.open_boundaries)
                                if lay.open_boundaries is not None else None)
        self._n_fluid_initial = int(np.count_nonzero(pa.kind == FLUID))
        # physics.still_water_level = "reservoir": the repulsive force's ε(z) follows the
        # reservoir's level, read at the upstream section before every step (a draining tank
        # would otherwise keep the wall force of its initial fill, docs/validation.md)
        self._level_section = None
        if ph["still_water_level"] == "reservoir":
            hyd = lay.hydraulic or {}
            if "upstream_x" not in hyd:
                raise CaseError(
                    f"physics.still_water_level = 'reservoir' needs a weir or spillway kind "
                    f"(a geometry with an upstream section), got case.kind = "
                    f"{case.case['kind']!r}")
            self._level_section = (float(hyd["upstream_x"]),
                                   lay.still_water_level - lay.depth)
        for name in ("txx", "txz", "tzz"):
            pa.add_field(name)
        # lagged kernel-correction factors (1/S or L = M⁻¹, see sphillway.scheme); identity
        # until the first evaluation has measured them
        self._kernel_correction = ph["kernel_correction"]
        for name, fill in (("c_xx", 1.0), ("c_xz", 0.0), ("c_zx", 0.0), ("c_zz", 1.0)):
            pa.add_field(name, fill=fill)
        self._corrections_primed = self._kernel_correction == "none"
        self._needs_lagged_pressure = ph["density_filter"] == "riemann"
        self._filter = None
        if ph["density_filter"] in FILTER_PASSES:
            self._filter = make_density_filter(ph["kernel"], ph["density_filter"])
        self._shifting = None
        if ph["shifting"] == "fickian":
            self._shifting = make_particle_shifting(ph["kernel"])
            self._shift_density = make_shift_density_change(ph["kernel"])
        self.integrator = INTEGRATORS[ph["integrator"]](ph["n_verlet"])
        self.integrator.prepare(pa)
        self._pairwise = case.run["neighbour_loop"] == "pairs"
        factory = make_pair_interaction if self._pairwise else make_interaction
        density_term = LOOP_DENSITY_TERMS[ph["density_filter"]]
        if ph["riemann_limiter"]:
            density_term = "riemann_limited"
        self._interact = factory(ph["kernel"], ph["viscosity"], density_term,
                                 self._kernel_correction, ph["tensile_correction"])
        self.forces: dict[str, np.ndarray] = {}
        self.time = 0.0
        self.step_count = 0
        self.dt = math.nan
        self.dt_initial = math.nan
        self.callbacks: list = []
        self.stepping_seconds = 0.0  # wall time spent in step(), compile time included

    # -- set-up helpers ------------------------------------------------------------------------
    def _append(self, x, z, kind):
        k = self.constants
        depth = np.maximum(k.z_swl - np.asarray(z), 0.0)
        rho = k.rho0 * (1.0 + k.rho0 * k.gravity * depth / k.b_tait) ** (1.0 / k.gamma)
        n = len(x)
        self.particles.append(x=x, z=z, rho=rho, p=tait_pressure(rho, k.rho0, k.b_tait, k.gamma),
                              mass=np.full(n, k.mass), kind=np.full(n, kind, dtype=np.int8))

    def _scratch(self):
        n = self.particles.n
        if not self.forces or self.forces["ax"].shape[0] != n:
            self.forces = {name: np.zeros(n) for name in
                           ("drho", "ax", "az", "xu", "xw", "cv", "txx", "txz", "tzz",
                            "m_xx", "m_xz", "m_zx", "m_zz", "p_rho2", "vol", "imp",
                            "p_old")}
        return self.forces

    # -- one force evaluation --------------------------------------------------------------------
    def evaluate(self):
        """Forces at the current state: fills ``self.forces`` (``drho, ax, az, xu, xw, cv``)."""
        pa, k = self.particles, self.constants
        cl = build_cell_list(pa.x, pa.z, cell_size(k.h))
        if self._mdbc is not None:
            self._mdbc(pa.x, pa.z, pa.rho, pa.p, pa.mass, pa.kind, pa.ghost_x, pa.ghost_z,
                       cl.order, cl.cell_start, cl.ncx, cl.ncz, cl.x0, cl.z0, cl.size,
                       k.h, k.rho0, k.b_tait, k.gamma)
        if not self._corrections_primed:
            # first evaluation: measure the correction factors at this very state
            self._corrections_primed = True
            self._interact_once(cl)
            self._update_corrections()
        self._interact_once(cl)
        self._update_corrections()
        # the SPS stress is lagged: the new one is used by the next evaluation
        f = self.forces
        np.copyto(pa.txx, f["txx"])
        np.copyto(pa.txz, f["txz"])
        np.copyto(pa.tzz, f["tzz"])
        if self._push is not None:
            w, wc, near, depth_term = self._push
            repulsive_wall_acceleration(pa.x, pa.z, pa.u, pa.w, pa.rho, pa.kind,
                                        w.x, w.z, w.nx, w.nz, w.spacing,
                                        wc.order, wc.cell_start, wc.ncx, wc.ncz, wc.x0, wc.z0,
                                        wc.size, near, k.h, k.c0, k.rho0, k.z_swl,
                                        k.h0, depth_term, f["ax"], f["az"])
        if len(self.walls):
            wc, w = self._wall_cells, self.walls
            if self._wall_function is not None:
                self._wall_function(pa.x, pa.z, pa.u, pa.w, pa.rho, pa.mass, pa.kind,
                                    cl.order, cl.cell_start, cl.ncx, cl.ncz, cl.x0, cl.z0,
                                    cl.size, w.x, w.z, w.nx, w.nz, w.spacing,
                                    wc.order, wc.cell_start, wc.ncx, wc.ncz, wc.x0, wc.z0,
                                    wc.size, self._wall_near, k.h, self._wall_offset,
                                    self._wall_min_distance, k.nu0,
                                    self._wall_roughness, self._wall_min_support,
                                    self._wall_shear, f["ax"], f["az"])

    def _interact_once(self, cl):
        pa, k, f = self.particles, self.constants, self._scratch()
        extra = ()
        if self._pairwise:
            nchunks = numba.get_num_threads()
            acc = f.get("acc")
            shape = (nchunks, pa.n, self._interact.accumulator_rows)
            if acc is None or acc.shape != shape:
                acc = f["acc"] = np.zeros(shape)
            extra = (acc, nchunks)
        self._interact(pa.x, pa.z, pa.u, pa.w, pa.rho, pa.p, pa.mass, pa.kind,
                       pa.txx, pa.txz, pa.tzz, pa.c_xx, pa.c_xz, pa.c_zx, pa.c_zz,
                       cl.order, cl.cell_start, cl.cell_of, cl.ncx, cl.ncz,
                       k.h, k.c0, k.rho0, k.nu0, k.alpha, k.dx, k.sps_cs, SPS_CI, 0.0, -k.gravity,
                       k.delta, k.gravity, *self._lagged_state(),
                       f["drho"], f["ax"], f["az"], f["xu"], f["xw"], f["cv"],
                       f["txx"], f["txz"], f["tzz"], f["m_xx"], f["m_xz"], f["m_zx"],
                       f["m_zz"], f["p_rho2"], f["vol"], f["imp"], *extra)

    def _lagged_state(self):
        """``(u, w, ρ, P)`` the dissipative terms act on: level ``n-1`` for Verlet (see
        :func:`sphillway.scheme.make_interaction`), else the current state."""
        pa, k = self.particles, self.constants
        if "rho_old" not in pa:
            return pa.u, pa.w, pa.rho, pa.p
        p_old = self.forces["p_old"]
        if self._needs_lagged_pressure:
            np.copyto(p_old, tait_pressure(pa.rho_old, k.rho0, k.b_tait, k.gamma))
        return pa.u_old, pa.w_old, pa.rho_old, p_old

    def _update_corrections(self):
        """Turn the moments of the last loop into the factors the next one uses."""
        pa, f = self.particles, self.forces
        if self._kernel_correction == "kernel":
            kernel_correction_factors(f["m_xx"], pa.c_xx)
        elif self._kernel_correction == "gradient":
            gradient_correction_factors(f["m_xx"], f["m_xz"], f["m_zx"], f["m_zz"],
                                        pa.c_xx, pa.c_xz, pa.c_zx, pa.c_zz,
                                        self.case.physics["gradient_fallback"])

    def apply_density_filter(self):
        """Shepard or MLS filter (``physics.density_filter``): replace the density of every
        fluid particle by its filtered value and update its pressure.  With Verlet the old
        time level is reset too, so the filtered density is not undone by the leapfrog."""
        if self._filter is None:
            return
        pa, k = self.particles, self.constants
        cl = build_cell_list(pa.x, pa.z, cell_size(k.h))
        out = np.empty(pa.n)
        self._filter(pa.x, pa.z, pa.rho, pa.mass, pa.kind, cl.order, cl.cell_start,
                     cl.cell_of, cl.ncx, cl.ncz, k.h, out)
        fluid = pa.kind == FLUID  # buffer particles keep their imposed density
        pa.rho[fluid] = out[fluid]
        pa.p[fluid] = tait_pressure(pa.rho[fluid], k.rho0, k.b_tait, k.gamma)
        if "rho_old" in pa:
            pa.rho_old[fluid] = out[fluid]

    def apply_shifting(self, dt: float):
        """Particle shifting (``physics.shifting``,
        :func:`sphillway.corrections.make_particle_shifting`): move the fluid particles by
        ``δr = -A h |u| Δt ∇C`` after a step of ``dt`` (s), with repulsive walls without the
        part towards a wall (:func:`sphillway.boundaries.drop_wallward_shift`), and carry
        their velocity to the new place (``u += δr·∇u``) and the density change of the shift
        (:func:`sphillway.corrections.make_shift_density_change`), pressure included."""
        if self._shifting is None:
            return
        pa, k, ph = self.particles, self.constants, self.case.physics
        cl = build_cell_list(pa.x, pa.z, cell_size(k.h))
        f = self.forces
        if "shift_x" not in f or f["shift_x"].shape[0] != pa.n:
            for name in ("shift_x", "shift_z", "div_r", "grad_c_x", "grad_c_z"):
                f[name] = np.zeros(pa.n)
            f["shift_grad"] = np.zeros((4, pa.n))
            f["shift_drho"] = np.zeros(pa.n)
        sx, sz = f["shift_x"], f["shift_z"]
        self._shifting(pa.x, pa.z, pa.u, pa.w, pa.rho, pa.mass, pa.kind, cl.order,
                       cl.cell_start, cl.cell_of, cl.ncx, cl.ncz, k.h, k.dx,
                       ph["shifting_coef"], ph["shifting_surface"], dt, f["grad_c_x"],
                       f["grad_c_z"], f["div_r"], sx, sz, f["shift_grad"])
        if len(self.walls):
            wc, w = self._wall_cells, self.walls
            drop_wallward_shift(pa.x, pa.z, pa.kind, sx, sz, w.x, w.z, w.nx, w.nz, wc.order,
                                wc.cell_start, wc.ncx, wc.ncz, wc.x0, wc.z0, wc.size,
                                self._wall_near, k.h)
        empty = np.zeros(0)
        levels = ((pa.u_old, pa.w_old, pa.rho_old) if "rho_old" in pa
                  else (empty, empty, empty))
        self._shift_density(pa.x, pa.z, pa.mass, pa.kind, cl.order, cl.cell_start, cl.cell_of,
                            cl.ncx, cl.ncz, k.h, pa.rho, sx, sz, f["shift_drho"])
        apply_particle_shift(pa.x, pa.z, pa.u, pa.w, pa.rho, pa.p, sx, sz, f["shift_grad"],
                             f["shift_drho"], levels, k.rho0, k.b_tait, k.gamma)

    def time_step(self) -> float:
        """Variable time step (Monaghan & Kos 1999) from the last evaluation (s)."""
        k, f, pa = self.constants, self.forces, self.particles
        dt = time_step(f["ax"], f["az"], pa.rho, f["cv"], pa.kind, k.h, k.c0, k.rho0, k.cfl,
                       numba.get_num_threads())
        if not math.isfinite(dt):
            self._raise_non_finite()
        if not dt > 0:  # the sound speed c0 (ρ/ρ0)^3 of a particle with ρ <= 0
            bad = (pa.kind != WALL) & ~(pa.rho > 0)
            where = "".join(f" ({x:.3f}, {z:.3f})" for x, z in zip(pa.x[bad][:3], pa.z[bad][:3]))
            raise SimulationError(
                f"t = {self.time:.6g} s, step {self.step_count}: time step {dt:.3g} s is not "
                f"positive: {int(bad.sum())} particle(s) with density <= 0, ids "
                f"{pa.id[bad][:5].tolist()} at x, z (m){where}; the run has diverged")
        if math.isnan(self.dt_initial):
            self.dt_initial = dt
        elif dt < 1e-4 * self.dt_initial:
            raise SimulationError(
                f"t = {self.time:.6g} s, step {self.step_count}: time step {dt:.3g} s fell "
                f"below 1e-4 of its initial value {self.dt_initial:.3g} s; the run has diverged"
            )
        self.dt = dt
        return dt

    # -- stepping ---------------------------------------------------------------------------------
    def reservoir_level(self) -> float:
        """Free-surface elevation (m) at the geometry's upstream section: the highest fluid
        particle within ``h`` of it plus ``dx/2`` (a particle's share of the column); at rest
        the top of the filled lattice, the set-up's level rounded to whole rows of ``dx``."""
        if self._level_section is None:
            raise ValueError("reservoir_level needs physics.still_water_level = 'reservoir'")
        pa, k = self.particles, self.constants
        x_s = self._level_section[0]
        band = (pa.kind == FLUID) & (np.abs(pa.x - x_s) <= k.h)
        if not band.any():
            raise SimulationError(
                f"t = {self.time:.6g} s, step {self.step_count}: no fluid within h = "
                f"{k.h:.4g} m of the upstream section x = {x_s:.4g} m, where "
                "physics.still_water_level = 'reservoir' reads the level; the reservoir "
                "has emptied")
        return float(pa.z[band].max()) + 0.5 * k.dx

    def _follow_reservoir_level(self):
        """Set ``z_swl`` to the reservoir's level and ``h0`` to the depth below it."""
        level = self.reservoir_level()
        self.constants = replace(self.constants, z_swl=level,
                                 h0=max(level - self._level_section[1], self.constants.dx))

    def step(self) -> float:
        """Advance one time step; returns it (s)."""
        t0 = _time.perf_counter()
        if self.step_count % self.case.run["resort_interval"] == 0:
            pa = self.particles
            pa.permute(build_cell_list(pa.x, pa.z, cell_size(self.constants.h)).order)
        if self._level_section is not None:
            self._follow_reservoir_level()
        dt = self.integrator.step(self)
        self.apply_shifting(dt)
        if self.open_boundaries is not None:
            self.open_boundaries.apply(self)
        self.time += dt
        self.step_count += 1
        if self._filter is not None and self.step_count % self.case.physics["filter_interval"] == 0:
            self.apply_density_filter()
        self.stepping_seconds += _time.perf_counter() - t0
        return dt

    def check(self):
        """Raise :class:`SimulationError` on non-finite values, a density ratio ``ρ/ρ0``
        outside ``[1 - tol, 1 + tol]`` (``run.density_tolerance``, default 0.1; fluid and
        dynamic wall particles) or particles outside the domain."""
        pa = self.particles
        for name in ("x", "z", "u", "w", "rho"):
            if not np.isfinite(pa[name]).all():
                self._raise_non_finite()
        ratio = pa.rho / self.constants.rho0
        tol = self.case.run["density_tolerance"]
        bad = (ratio < 1.0 - tol) | (ratio > 1.0 + tol)
        watched = np.ones(pa.n, dtype=bool)
        if self._mdbc is not None:
            # mDBC wall densities are extrapolated afresh from the fluid at every evaluation;
            # a spike under a sparse splash is not a blow-up (the fluid's density is)
            watched = pa.kind != WALL
        bad &= watched
        if bad.any():
            worst = np.argsort(-np.where(watched, np.abs(ratio - 1.0), -1.0))[:5]
            raise SimulationError(
                f"t = {self.time:.6g} s, step {self.step_count}: density ratio rho/rho0 outside "
                f"[{1.0 - tol:g}, {1.0 + tol:g}] at {int(bad.sum())} particle(s), worst ids "
                f"{pa.id[worst].tolist()} "
                f"(rho/rho0 = {', '.join(f'{r:.3f}' for r in ratio[worst])}), the worst at "
                f"(x, z) = ({pa.x[worst[0]]:.4g}, {pa.z[worst[0]]:.4g}) m"
                + ("; if this is a passing spike at an impact, run.density_tolerance widens "
                   "the band" if bad.sum() <= 3 else "")
            )
        xmin, xmax, zmin, zmax = self.layout.domain
        out = (pa.x < xmin) | (pa.x > xmax) | (pa.z < zmin) | (pa.z > zmax)
        if out.any():
            ids = pa.id[out][:5].tolist()
            raise SimulationError(
                f"t = {self.time:.6g} s, step {self.step_count}: {int(out.sum())} particle(s) "
                f"left the domain [{xmin:g}, {xmax:g}] x [{zmin:g}, {zmax:g}] m, ids {ids}"
            )

    def mass_balance(self) -> dict:
        """Mass accounting (kg per metre of span) and particle counts: ``mass_initial``,
        ``mass_in``, ``mass_out``, ``mass_stored`` and ``count_*`` likewise.

        Every particle has the same mass, so the balance is kept in integer counts and
        ``count_initial + count_in - count_out == count_stored`` holds exactly; raises
        :class:`SimulationError` if it does not (fluid created or lost outside the open
        boundaries).  ``mass_stored`` is ``math.fsum`` of the fluid masses, which equals
        ``count_stored`` times the particle mass exactly.
        """
        pa, ob = self.particles, self.open_boundaries
        fluid = pa.kind == FLUID
        n0 = ob.n_initial if ob is not None else self._n_fluid_initial
        n_in = ob.n_in if ob is not None else 0
        n_out = ob.n_out if ob is not None else 0
        n_stored = int(np.count_nonzero(fluid))
        if n0 + n_in - n_out != n_stored:
            raise SimulationError(
                f"t = {self.time:.6g} s, step {self.step_count}: mass balance broken: "
                f"{n0} initial + {n_in} in - {n_out} out != {n_stored} fluid particles")
        m = self.constants.mass
        return {"mass_initial": n0 * m, "mass_in": n_in * m, "mass_out": n_out * m,
                "mass_stored": math.fsum(pa.mass[fluid]), "count_initial": n0,
                "count_in": n_in, "count_out": n_out, "count_stored": n_stored}

    def _raise_non_finite(self):
        pa = self.particles
        bad = np.zeros(pa.n, dtype=bool)
        for name in ("x", "z", "u", "w", "rho"):
            bad |= ~np.isfinite(pa[name])
        if self.forces:
            bad |= ~np.isfinite(self.forces["ax"]) | ~np.isfinite(self.forces["az"])
        raise SimulationError(
            f"t = {self.time:.6g} s, step {self.step_count}: non-finite values at "
            f"{int(bad.sum())} particle(s), ids {pa.id[bad][:5].tolist()}"
        )

    def leak_count(self) -> int:
        """Fluid particles behind a wall (see :func:`sphillway.boundaries.count_leaks`)."""
        pa = self.particles
        return count_leaks(pa.x, pa.z, pa.kind, self.markers, self._marker_cells,
                           self.constants.h)

    def add_callback(self, func, interval: float):
        """Call ``func(sim)`` every ``interval`` seconds of simulated time (and at t = 0).

        After :meth:`from_checkpoint`, callbacks added in the original order with the
        original intervals continue the stored schedule (functions cannot be stored)."""
        start = self.time
        saved = getattr(self, "_saved_callbacks", ())
        i = len(self.callbacks)
        if i < len(saved) and saved[i][0] == float(interval):
            start = saved[i][1]
        self.callbacks.append([func, float(interval), start])

    # -- checkpoints (sphillway.checkpoint) -----------------------------------------------------
    def get_state(self) -> dict:
        """What the next step depends on beyond the case: every particle field (in array
        order, not copied), the id counter, time, step count, time steps and the callback
        schedule ``(interval, next time)``."""
        pa = self.particles
        return {"particles": {name: pa[name] for name in pa.field_names},
                "next_id": pa.next_id, "time": self.time, "step_count": self.step_count,
                "dt": self.dt, "dt_initial": self.dt_initial,
                "stepping_seconds": self.stepping_seconds,
                "callbacks": [(cb[1], cb[2]) for cb in self.callbacks],
                "solver": self._solver_state()}

    def _solver_state(self) -> dict:
        """Scalars and arrays of the solver beyond the particle fields: whether the lagged
        kernel-correction factors are live, and the open boundaries' counts and lanes."""
        out = {"corrections_primed": int(self._corrections_primed)}
        if self.open_boundaries is not None:
            out.update({f"open_boundaries.{k}": v
                        for k, v in self.open_boundaries.get_state().items()})
        return out

    def set_state(self, state: dict):
        """Restore what :meth:`get_state` returned (the stored particle fields must include
        every field this simulation's options create; fields added during a run are kept)."""
        fields = state["particles"]
        missing = set(self.particles.field_names) - set(fields)
        if missing:
            raise ValueError(f"stored particle fields lack {sorted(missing)}, which this run's "
                             "options need")
        fill = dict(self.particles._fill)
        self.particles = ParticleArrays.from_arrays(fields, state["next_id"])
        self.particles._fill.update(fill)
        solver = state.get("solver", {})
        if "corrections_primed" in solver:
            self._corrections_primed = bool(solver["corrections_primed"])
        if self.open_boundaries is not None:
            prefix = "open_boundaries."
            self.open_boundaries.set_state({k[len(prefix):]: v for k, v in solver.items()
                                            if k.startswith(prefix)})
        self.time = float(state["time"])
        self.step_count = int(state["step_count"])
        self.dt = float(state["dt"])
        self.dt_initial = float(state["dt_initial"])
        self.stepping_seconds = float(state.get("stepping_seconds", 0.0))
        self._saved_callbacks = [tuple(c) for c in state.get("callbacks", ())]
        self.forces = {}  # every step re-evaluates them before reading them

    @classmethod
    def from_checkpoint(cls, path, layout: Layout | None = None) -> "Simulation":
        """The simulation stored in a checkpoint file (``OUT.ckpt.h5``); its next
        :meth:`run` continues the interrupted one (same output file, frame numbering and
        schedule).  Pass ``layout`` if the run was built from a custom layout."""
        from .checkpoint import load_simulation

        return load_simulation(path, layout=layout)

    def run(self, until: float | None = None, output=None, *, overwrite: bool = False,
            progress: bool | None = None, log=None, checkpoint=None):
        """Advance to ``until`` (s, default ``run.t_end``), saving a frame every
        ``run.output_interval`` to ``output`` (an HDF5 path; ``None``: no file).

        Returns ``self``.  ``progress`` shows a progress bar (default: when stderr is a
        terminal); ``log(msg)`` receives one line per saved frame.  ``checkpoint`` is the
        checkpoint file, written every ``run.checkpoint_interval`` s of wall time and at the
        end (default: ``OUT.ckpt.h5`` beside ``output``, none without an output; ``False``:
        none); see :mod:`sphillway.checkpoint`.  After :meth:`from_checkpoint` the run
        continues the stored one and appends to ``output``.
        """
        import sys
        import uuid

        from tqdm import tqdm

        from .checkpoint import Checkpointer, checkpoint_path

        restored = getattr(self, "_restored", None)  # set by from_checkpoint
        until = self.case.run["t_end"] if until is None else float(until)
        interval = self.case.run["output_interval"]
        max_steps = self.case.run["max_steps"]
        if checkpoint is None:
            checkpoint = checkpoint_path(output) if output else None
        elif checkpoint is False:
            checkpoint = None
        if restored:
            run_id, next_frame = restored["run_id"], restored["next_frame"]
            frames = restored["frames_written"]
            writer = OutputWriter.reopen(output, self, frames, run_id) if output else None
            del self._restored  # consumed: a later run() continues in memory as usual
        else:
            run_id, next_frame, frames = uuid.uuid4().hex, self.time, 0
            writer = (OutputWriter(output, self, overwrite=overwrite, run_id=run_id)
                      if output else None)
        ckpt = Checkpointer(checkpoint, self.case.run["checkpoint_interval"], run_id)
        if not restored:
            ckpt.discard_stale()
        if progress is None:
            progress = sys.stderr.isatty()
        bar = tqdm(total=until, initial=self.time, unit="s", disable=not progress,
                   bar_format="{l_bar}{bar}| {n:.3f}/{total:.3f} s [{elapsed}<{remaining}{postfix}]")
        steps_at_start, wall0 = self.step_count, _time.perf_counter()
        # A checkpoint is taken after the callbacks and the frame of an iteration, so a
        # resumed run skips them in its first iteration.
        skip_outputs = bool(restored)
        try:
            while True:
                if skip_outputs:
                    skip_outputs = False
                else:
                    for cb in self.callbacks:
                        if self.time >= cb[2] - 1e-12:
                            cb[0](self)
                            cb[2] += cb[1]
                    if self.time >= next_frame - 1e-12:
                        self.check()
                        leaks = self.leak_count()
                        balance = self.mass_balance()
                        if writer:
                            level = ({"still_water_level": self.constants.z_swl}
                                     if self._level_section is not None else {})
                            writer.write_frame(self, leaks=leaks, **balance, **level)
                        if log:
                            flow = (f"  in {balance['count_in']} out {balance['count_out']}"
                                    if self.open_boundaries is not None else "")
                            log(f"t = {self.time:.4f} s  step {self.step_count}  "
                                f"particles {self.particles.n}  dt {self.dt:.3g} s  "
                                f"leaks {leaks}{flow}")
                        next_frame += interval
                        frames += 1
                    if ckpt.due():
                        ckpt.write(self, next_frame, frames)
                if self.time >= until - 1e-12 or (max_steps and self.step_count >= max_steps):
                    break
                dt = self.step()
                bar.update(dt)
                if self.step_count % 100 == 0:
                    if not np.isfinite(self.particles.rho).all():
                        self._raise_non_finite()
                    el = _time.perf_counter() - wall0
                    steps = self.step_count - steps_at_start
                    bar.set_postfix_str(
                        f"{steps / el:.0f} steps/s, {self.particles.n} particles, "
                        f"{el / max(steps, 1) / self.particles.n * 1e9:.0f} ns/particle-step",
                        refresh=False)
            ckpt.write(self, next_frame, frames)  # the end of the run (not after an error)
        finally:
            bar.close()
            if writer:
                writer.close()
        return self


def _bounds(w: WallParticles):
    if len(w) == 0:
        return (0.0, 0.0, 0.0, 0.0)
    return (float(w.x.min()), float(w.x.max()), float(w.z.min()), float(w.z.max()))
