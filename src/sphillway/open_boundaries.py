"""Open boundaries (SPEC §1 "Boundary conditions", beyond the study): an inflow buffer that
injects particles at a unit discharge ``q``, an outflow that removes them, and exact mass
accounting (issue 4).

Inflow buffer
    ``n_lanes`` horizontal *lanes* of particles (the rows of the fluid lattice: ``z = (r + ½) dx``
    above the floor, plus the interleaved rows of a staggered lattice) upstream of the inlet
    line ``x_in``, ``layers`` particles deep (``layers = ceil(2h/dx) + 2``, so that a fluid
    particle at the inlet always has a full kernel support of buffer behind it, also just
    after the front particle of every lane has turned into fluid).  Buffer particles have
    ``kind = 2`` (:data:`~sphillway.particles.BUFFER`).  They are *kinematic*: the integrators
    move them with their own velocity and keep their velocity and density
    (:mod:`sphillway.integrators`); after every step :meth:`OpenBoundaries.apply` re-imposes
    ``u = U_in``, ``w = 0`` and the hydrostatic density of the inflow depth.  The interaction
    loop treats every ``kind != 1`` particle as fluid, so buffer particles act on fluid
    particles exactly as fluid neighbours (pressure, viscosity, continuity, XSPH); the
    derivatives computed *for* them are ignored.

    When a buffer particle crosses ``x_in`` it becomes fluid (``kind = 0``, counted *in*) and
    keeps its id; its Verlet old level is its (constant) buffer state, so the leapfrog starts
    consistently.  When the upstream-most particle of a lane has moved ``dx`` from the lane's
    initial back position, a new buffer particle is created ``dx`` behind it with a fresh id
    (the lane lattice stays exactly regular).  All lanes start at the same ``x`` (two phases on
    a staggered lattice) and move by identical increments, so they spawn together: one
    ``append`` per ``dx/U_in`` of simulated time.

    The imposed velocity is ``U_in = q dx / (n_lanes V)`` (``V`` the particle area, ``dx²`` on a
    Cartesian lattice), so the particle flux through ``x_in`` is exactly ``ρ0 q`` per unit span
    whatever the rounding of the depth to whole rows; the depth is rounded to
    ``round(d/dx)`` rows.  Alternatively the inflow takes a *head* ``H`` above a crest of height
    ``P``: depth ``P + H`` and ``q`` from broad-crested critical flow,
    ``q = sqrt(g) (2/3 H_o)^1.5`` with ``H_o = H + V²/(2g)``, ``V = q/(P + H)``, solved by
    fixed-point iteration (:func:`discharge_from_head`; for ``P = 0``, a plain channel, the
    approach velocity head is ignored: ``q = sqrt(g) (2/3 H)^1.5``).

Outflow, two modes
    ``"delete"`` (free outfall, used past the open downstream end of the weir, the spillway
    apron and a channel ending in an overfall): fluid particles beyond the outlet line
    ``x_out`` (the end of the floor plus ``2h``), or below the floor level past its end, are
    removed (counted *out*).  Beyond that line the water is falling freely and no longer acts
    on the flow upstream.

    ``"buffer"`` (subcritical channel outlet): a fluid particle crossing ``x_out`` becomes a
    buffer particle (counted *out*) and moves on kinematically, ``w = 0``, as one block with
    the velocity ``u_b`` of the *incoming* shallow-water characteristic of the reference
    (inflow) state, ``u_b - 2 sqrt(g h_out) = U_in - 2 sqrt(g d)``, where ``h_out`` is the
    depth measured just upstream of the outlet (volume per unit length under a 1-D cubic
    B-spline window, smooth as particle columns cross it).  This is the classic
    non-reflecting condition for long waves: a rise ``δ`` leaves at ``(u + c) δ``.  The
    outflow-buffer density is hydrostatic below the measured level, so the fluid at the outlet
    sees neighbours at its own depth and velocity instead of a void.  ``u_b >= 0.1 U_in``, so
    the buffer always drains; its particles are deleted ``layers dx`` past ``x_out``.
    (Tried first on the 1 m channel of the tests: the mean upstream velocity with frozen
    density let the channel fill up, storage +37 % in 4 s; the same velocity with the density
    hydrostatic at the inflow depth left a slow seiche, mid-channel ``q`` from -11 % to +7 %.)
    Dynamic wall particles under a buffer get the buffer's hydrostatic density (continuity
    alone would let it drift where buffer particles appear or vanish above them).

    Fluid crossing the inlet line upstream (``x < x_in``, back-flow into the buffer) is
    deleted and counted *out* as well.

Mass accounting
    Every particle (fluid, buffer) carries the same mass ``m = ρ0 V``, so the balance is kept
    in integer particle counts: ``n_stored = n_initial + n_in - n_out`` must hold exactly at
    every step (:meth:`~sphillway.simulation.Simulation.mass_balance` checks it and writes
    ``mass_initial, mass_in, mass_out, mass_stored`` (kg per metre of span, counts times
    ``m``) and the counts to every output frame).  ``math.fsum`` of the fluid masses equals
    ``n_stored m`` exactly (both are the correctly rounded product), so the stored mass can be
    checked against the particle arrays with ``==``.

Limits: the inflow imposes depth *and* velocity (both characteristics), so a wave reaching
the inlet from downstream is reflected there, and fluid rising above the imposed depth at the
inlet flows back over the buffer and is deleted (counted out).  The ``"buffer"`` outlet is
non-reflecting only for long waves in the mean (depth-averaged, one velocity for the whole
buffer) and assumes the reference state is the far-downstream flow; started from rest, a
1 m channel needs about 5 s to settle (a slow, damped exchange of storage).  Buffers are
vertical, on a horizontal floor, with the flow in ``+x``; all particles have one mass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .case import CaseError
from .equations import tait_pressure
from .particles import BUFFER, FLUID, WALL

__all__ = ["Inflow", "Outflow", "OpenBoundarySpec", "OpenBoundaries", "buffer_layers",
           "discharge_from_head", "head_from_discharge", "MAX_BUFFER_LAYERS",
           "floor_beyond_buffer", "OUTFLOW_MODES", "INFLOW_CONTROLS", "LEVEL_GAIN",
           "LEVEL_FILTER", "LEVEL_INTEGRAL", "LEVEL_PROBE", "LEVEL_PROBE_DEPTH",
           "level_control_storage_mode"]

#: most buffer layers any smoothing length allowed by the case file needs
#: (``physics.coef_h <= 2``: ``2h/dx <= 5.66``)
MAX_BUFFER_LAYERS = 8
OUTFLOW_MODES = ("delete", "buffer")
INFLOW_CONTROLS = ("discharge", "level")
#: ``control = "level"``: the proportional gain as a fraction of the long-wave impedance
#: ``sqrt(g/d_r)``, the time constant of the level filter in units of ``sqrt(d_r/g)``, the
#: integral time (s), and the distance past the inlet line where the level is measured: at
#: least ``LEVEL_PROBE`` dx and ``LEVEL_PROBE_DEPTH`` times the buffer depth.
#: Why the gain and the filter (ninth session): with the full impedance (gain 1) and a
#: 0.05 s filter, the controller's loop gain on the wave its own push sends past the probe
#: is one, and on the deep group-2 reaches (1.7 m at dx = 0.01 m) the buffer velocity
#: oscillated at about 2.5 Hz by 20-30 % of its mean, growing until clapotis jets left the
#: domain top; half the gain and a filter of ``sqrt(d_r/g)`` (0.42 s there, 0.17 s on a
#: 0.3 m weir reach) answer the slow storage of the reach and not its short waves (0.7 %
#: against 17.9 % over 1-1.5 s on that reach, benchmarks/level_control.py).  The
#: integral time then sets the damping of the storage mode (reach storage, crest and
#: controller as one lumped linear system: damping ratio 0.6-0.9 with 1.5 s on the group-2,
#: Hager-Schwalt and Meireles-Matos reaches; 0.13-0.2 on the 1.7 m reach with 0.5 s, which
#: that run showed as a 3 s swing of the level by ±2 %).
#: Why the probe distance: the buffer pushes its whole column like a piston wavemaker,
#: whose local (evanescent) disturbance decays over a fraction of the depth, not of dx; a
#: probe inside it makes the controller answer its own push (measured on a 1.7 m deep
#: group-2 reach at dx = 0.01 m, probe 0.12 m: the inflow stopped for 0.25-0.4 s at a time
#: and q swung by a factor of two).
LEVEL_GAIN = 0.5
LEVEL_FILTER = 1.0
LEVEL_INTEGRAL = 1.5
LEVEL_PROBE = 12.0
LEVEL_PROBE_DEPTH = 0.2


def level_control_storage_mode(depth: float, storage_length: float, q: float, head: float,
                               g: float = 9.81) -> tuple[float, float]:
    """Period (s) and damping ratio of the slow *storage mode* of a level-controlled reach.

    A lumped linear model of the reach storage, the crest and the controller of
    :class:`Inflow` (``control = "level"``): the level deviation ``η`` of a reach
    ``storage_length`` (m) long obeys ``L dη/dt = d δU - (dq/dh) η`` with the crest rating
    ``dq/dh = 1.5 q/H`` (critical flow, ``q`` in m²/s over the head ``head`` in m), the
    filtered level ``dη_f/dt = (η - η_f)/T_f``, and the buffer velocity
    ``δU = δU_I - K sqrt(g/d) η_f``, ``dδU_I/dt = -sqrt(g/d) η_f / T_I`` (the module's
    :data:`LEVEL_GAIN`, :data:`LEVEL_FILTER`, :data:`LEVEL_INTEGRAL`).  Returns
    ``(inf, 1.0)`` when the slowest modes do not oscillate.  The model leaves out the waves
    (the reason for ``K < 1`` and the filter); it says how fast the controller settles the
    mean level: a damping ratio below about 0.3 shows as a slow swing of level and
    discharge with this period."""
    for name, value in (("depth", depth), ("storage_length", storage_length), ("q", q),
                        ("head", head), ("g", g)):
        if not value > 0:
            raise ValueError(f"{name} = {value!r} must be > 0")
    gain = math.sqrt(g / depth)
    filter_time = LEVEL_FILTER * math.sqrt(depth / g)
    rating = 1.5 * q / head
    a = np.array([[-rating / storage_length, -LEVEL_GAIN * gain * depth / storage_length,
                   depth / storage_length],
                  [1.0 / filter_time, -1.0 / filter_time, 0.0],
                  [0.0, -gain / LEVEL_INTEGRAL, 0.0]])
    modes = [e for e in np.linalg.eigvals(a) if abs(e.imag) > 1e-12 * abs(e)]
    if not modes:
        return math.inf, 1.0
    e = max(modes, key=lambda m: m.real)  # the slowest-decaying oscillation
    return float(2.0 * math.pi / abs(e.imag)), float(-e.real / abs(e))


def buffer_layers(h: float, dx: float) -> int:
    """Number of buffer layers: ``ceil(2h/dx) + 2`` (5 for the default ``h = 1.3 dx``).

    One layer more than the kernel support needs, plus one for the front particle that turns
    into fluid half a spacing before the next one is spawned at the back.
    """
    return min(int(math.ceil(2.0 * h / dx - 1e-9)) + 2, MAX_BUFFER_LAYERS)


def floor_beyond_buffer(dx: float) -> float:
    """How far (m) a floor must reach past an inlet or outlet line to lie under any buffer."""
    return (MAX_BUFFER_LAYERS + 1) * dx


def discharge_from_head(head: float, crest_height: float = 0.0, g: float = 9.81,
                        tol: float = 1e-12, max_iter: int = 200) -> float:
    """Unit discharge (m²/s) of broad-crested critical flow under a head ``head`` (m) above a
    crest ``crest_height`` (m) high: ``q = sqrt(g) (2/3 H_o)^1.5``, ``H_o = head + V²/(2g)``
    with the approach velocity ``V = q/(crest_height + head)``, by fixed-point iteration
    (it contracts for ``crest_height > 0``).  For ``crest_height = 0`` the approach velocity
    head is ignored (the iteration would be neutral): ``q = sqrt(g) (2/3 head)^1.5``."""
    if not head > 0 or not g > 0:
        raise ValueError(f"head = {head!r} m and g = {g!r} m/s² must be > 0")
    q = math.sqrt(g) * (2.0 / 3.0 * head) ** 1.5
    if crest_height <= 0.0:
        return q
    for _ in range(max_iter):
        v = q / (crest_height + head)
        q_new = math.sqrt(g) * (2.0 / 3.0 * (head + v * v / (2.0 * g))) ** 1.5
        if abs(q_new - q) <= tol * q_new:
            return q_new
        q = q_new
    return q


def head_from_discharge(q: float, crest_height: float = 0.0, g: float = 9.81) -> float:
    """Inverse of :func:`discharge_from_head`: the head (m) above the crest that passes ``q``
    (m²/s); bisection (``discharge_from_head`` increases with the head)."""
    if not q > 0 or not g > 0:
        raise ValueError(f"q = {q!r} m²/s and g = {g!r} m/s² must be > 0")
    lo, hi = 0.0, (q * q / g) ** (1.0 / 3.0) * 1.5 + 1e-12
    while discharge_from_head(hi, crest_height, g) < q:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if discharge_from_head(mid, crest_height, g) < q:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-13 * hi:
            break
    return 0.5 * (lo + hi)


@dataclass(frozen=True)
class Inflow:
    """An inflow buffer upstream of the vertical inlet line ``x`` (m) over a horizontal floor at
    ``z_bottom`` (m).  Give ``q`` (m²/s) and ``depth`` (m, above the floor), or ``head`` (m,
    above a crest ``crest_height`` high; the depth is then ``crest_height + head``, and ``q``
    from :func:`discharge_from_head`), or ``q`` with ``crest_height`` and no depth (the head is
    then :func:`head_from_discharge`).

    ``control = "discharge"`` (default) injects ``q``.  ``control = "level"`` holds the
    level of the reach near the inlet at the buffer depth ``d_r`` and lets the discharge
    follow the flow, like a reservoir at that level: the depth ``h_m`` of the fluid is
    measured ``max(LEVEL_PROBE dx, LEVEL_PROBE_DEPTH d_r)`` downstream of the inlet line
    (:data:`LEVEL_PROBE`, :data:`LEVEL_PROBE_DEPTH`; fluid volume ``m/ρ``
    per unit length under a smooth window 8 ``dx`` wide, filtered with the time constant
    ``T_f = LEVEL_FILTER sqrt(d_r/g)``, :data:`LEVEL_FILTER`), and the buffer velocity
    follows a proportional-integral law on the level error ``e = d_r - h_m``,
    ``U = U_I + K sqrt(g/d_r) e``, ``dU_I/dt = sqrt(g/d_r) e / T_I`` (``K`` =
    :data:`LEVEL_GAIN`, ``T_I`` = :data:`LEVEL_INTEGRAL`, ``U >= 0``).  ``sqrt(g/d_r)`` is
    the long-wave impedance of a reservoir connection (a rise ``e`` carries ``sqrt(g d_r) e``
    of discharge); ``K < 1`` and the filter keep the controller from answering the waves of
    its own push; the integral removes the offset.
    ``U_I`` starts at the velocity of ``q`` (:meth:`resolve`: the critical-flow estimate of
    ``head``); ``q`` is then only that estimate.  The storage of the reach then no longer has to fill to
    the level the downstream control sets, so a weir or spillway fed this way settles in
    about the time of a few gravity-wave crossings of the reach."""

    x: float
    z_bottom: float = 0.0
    q: float = 0.0
    depth: float = 0.0
    head: float = 0.0
    crest_height: float = 0.0
    key: str = "geometry"  # prefix of the case keys, for error messages
    control: str = "discharge"

    def __post_init__(self):
        if self.control not in INFLOW_CONTROLS:
            raise ValueError(f"inflow control {self.control!r}; allowed: "
                             f"{', '.join(INFLOW_CONTROLS)}")

    def resolve(self, g: float) -> tuple[float, float]:
        """``(q, depth)`` (m²/s, m) with gravity ``g`` (m/s²)."""
        if self.head > 0:
            if not g > 0:
                raise CaseError(f"an inflow given by its head needs physics.gravity > 0, "
                                f"got {g}")
            return (discharge_from_head(self.head, self.crest_height, g),
                    self.crest_height + self.head)
        if not self.q > 0:
            raise CaseError(f"{self.key}: the inflow needs a unit discharge q > 0 (m²/s) or a "
                            f"head > 0 (m)")
        if self.depth > 0:
            return self.q, self.depth
        if not g > 0:
            raise CaseError(f"an inflow given by q without a depth needs physics.gravity > 0, "
                            f"got {g}")
        return self.q, self.crest_height + head_from_discharge(self.q, self.crest_height, g)


@dataclass(frozen=True)
class Outflow:
    """An outlet through the vertical line ``x`` (m), at floor level ``z`` (m).

    ``mode = "delete"``: fluid is removed beyond ``x + 2h`` (``x + reach`` if ``reach > 0``,
    m) or below ``z - 2h`` past ``x`` (``x`` is the end of the floor); a longer ``reach``
    lets a jet leaving the floor at its level (a weir nappe over a short floor) fall freely
    below the floor before it is deleted.  ``mode = "buffer"``: zero-gradient outflow
    buffer downstream of ``x`` (the floor continues under it)."""

    x: float
    z: float = 0.0
    mode: str = "delete"
    reach: float = 0.0

    def __post_init__(self):
        if self.mode not in OUTFLOW_MODES:
            raise ValueError(f"outflow mode {self.mode!r}; allowed: {', '.join(OUTFLOW_MODES)}")
        if self.reach < 0 or (self.reach > 0 and self.mode != "delete"):
            raise ValueError(f"outflow reach = {self.reach!r} m: must be >= 0, and > 0 only "
                             f"with mode 'delete'")


@dataclass(frozen=True)
class OpenBoundarySpec:
    """What a geometry builder asks for: an inflow, an outflow (either may be ``None``) and
    whether the initial fluid starts moving at the inflow velocity (``start_moving``)."""

    inflow: Inflow | None = None
    outflow: Outflow | None = None
    start_moving: bool = False


class OpenBoundaries:
    """The open boundaries of one :class:`~sphillway.simulation.Simulation`.

    Built in the simulation's constructor (it adds the initial buffer particles), then
    :meth:`apply` after every time step: conversions buffer → fluid at the inlet and
    fluid → out at the outlet, spawning, removal, re-imposed buffer state, counts.
    """

    def __init__(self, sim, spec: OpenBoundarySpec):
        k, pa = sim.constants, sim.particles
        self.spec = spec
        self.dx, self.h, self.mass = k.dx, k.h, k.mass
        self._k = k
        self.layers = buffer_layers(k.h, k.dx)
        self.length = self.layers * k.dx  # buffer length along x (m)
        self.n_in = 0  # particles that entered through the inlet
        self.n_out = 0  # fluid particles that left (outlet, back-flow through the inlet)
        self.n_out_inlet = 0  # of which back through the inlet
        self.x_in = -math.inf
        self.x_out = math.inf
        self.u_in = 0.0
        self.q = 0.0
        self.depth = 0.0  # inflow depth (m), whole rows
        self.depth_volume = 0.0  # buffer particle area per unit length (m): rows dx, Cartesian
        self.u_out = 0.0  # outflow buffer velocity (m/s)
        self.h_out = 0.0  # depth (m) and mean velocity (m/s) measured upstream of the outlet
        self.u_mean_out = 0.0
        volume = sim.layout.particle_volume
        lattice = sim.case.particles["lattice"]
        if not np.all(pa.mass == k.mass):
            raise ValueError("open boundaries need equal particle masses")
        if spec.inflow is not None:
            inf = spec.inflow
            q, depth = inf.resolve(k.gravity)
            rows = int(round(depth / k.dx))
            if rows < 2:
                raise CaseError(f"{inf.key}: the inflow depth {depth:.4g} m is less than two "
                                f"particle rows of particles.dx = {k.dx:g} m")
            self.x_in, self.z_bottom = float(inf.x), float(inf.z_bottom)
            self.depth = rows * k.dx
            # lanes: rows of the fluid lattice (cell centres), plus the interleaved rows of a
            # staggered lattice at whole dx, half a spacing out of phase along x
            lane_z = [self.z_bottom + (r + 0.5) * k.dx for r in range(rows)]
            lane_front = [self.x_in - 0.5 * k.dx] * rows
            if lattice == "staggered":
                lane_z += [self.z_bottom + r * k.dx for r in range(1, rows)]
                lane_front += [self.x_in - k.dx] * (rows - 1)
            order = np.argsort(lane_z)
            self.lane_z = np.asarray(lane_z)[order]
            self.lane_front = np.asarray(lane_front)[order]
            self.lane_back0 = self.lane_front - (self.layers - 1) * k.dx
            self.lane_dz = float(np.min(np.diff(self.lane_z)))
            self.n_lanes = len(self.lane_z)
            self.q = q
            # particle volume per unit length of the buffer: the depth the flux sees
            self.depth_volume = self.n_lanes * volume / k.dx
            self.control = inf.control
            self.u_in = q / self.depth_volume  # level control: the critical-flow estimate
            self.u_integral = self.u_in  # level control: integral part and filtered level
            self.level = self.depth_volume
            self.level_probe = max(LEVEL_PROBE * k.dx, LEVEL_PROBE_DEPTH * self.depth)  # m
            self.froude = q / self.depth_volume / math.sqrt(k.gravity * self.depth) if k.gravity > 0 \
                else math.inf
            i = np.arange(self.layers)
            bx = (self.lane_front[:, None] - i[None, :] * k.dx).ravel()
            bz = np.repeat(self.lane_z, self.layers)
            self._add_buffer(sim, bx, bz)
        if spec.outflow is not None:
            out = spec.outflow
            self.mode = out.mode
            self.x_floor_end, self.z_floor_end = float(out.x), float(out.z)
            self.x_out = out.x + ((out.reach or 2.0 * k.h) if out.mode == "delete" else 0.0)
            if out.mode == "buffer" and spec.inflow is None:
                raise ValueError("a 'buffer' outflow needs an inflow (its minimum velocity is "
                                 "a tenth of the inflow velocity)")
            if not self.x_out > self.x_in + 2.0 * k.h:
                raise CaseError(f"the outlet (x = {self.x_out:g} m) must lie more than 2h "
                                f"downstream of the inlet (x = {self.x_in:g} m)")
        if spec.start_moving:
            fluid = pa.kind == FLUID
            pa.u[fluid] = self.u_in
        if spec.outflow is not None and spec.outflow.mode == "buffer":
            # initial outflow buffer: the fluid lattice of the last ``length`` continued past
            # the outlet (same rows, densities and velocities)
            src = np.flatnonzero((pa.kind == FLUID) & (pa.x >= self.x_out - self.length)
                                 & (pa.x < self.x_out))
            n = len(src)
            self.h_out, self.u_mean_out = self._outlet_state(pa)
            self.u_out = self._outlet_velocity(self.h_out)
            pa.append(x=pa.x[src] + self.length, z=pa.z[src].copy(),
                      u=np.full(n, self.u_out), w=np.zeros(n), rho=pa.rho[src].copy(),
                      p=pa.p[src].copy(), mass=np.full(n, k.mass),
                      kind=np.full(n, BUFFER, dtype=np.int8))
        self.x_mid = 0.5 * (self.x_in + self.x_out) if math.isfinite(self.x_in + self.x_out) \
            else (self.x_in + 1.0 if math.isfinite(self.x_in) else self.x_out - 1.0)
        self.n_initial = int(np.count_nonzero(pa.kind == FLUID))
        self._dynamic_walls = bool(np.any(pa.kind == WALL))

    #: what changes during a run (checkpoints store and restore it)
    _STATE = ("n_in", "n_out", "n_out_inlet", "n_initial", "h_out", "u_mean_out", "u_out",
              "u_in", "u_integral", "level",
              "lane_front")

    def get_state(self) -> dict:
        """The run-time state: counts, outlet state and the lane fronts (checkpoints)."""
        return {name: getattr(self, name) for name in self._STATE if hasattr(self, name)}

    def set_state(self, state: dict) -> None:
        for name, value in state.items():
            old = getattr(self, name)
            setattr(self, name, np.array(value, dtype=np.float64) if isinstance(old, np.ndarray)
                    else type(old)(value))

    # -- helpers -----------------------------------------------------------------------------
    def _hydrostatic(self, z, level=None):
        """Hydrostatic density and pressure at ``z`` below the surface elevation ``level``
        (m; default: the inflow surface)."""
        k = self._k
        if level is None:
            level = self.z_bottom + self.depth
        depth = np.maximum(level - z, 0.0)
        rho = k.rho0 * (1.0 + k.rho0 * k.gravity * depth / k.b_tait) ** (1.0 / k.gamma)
        return rho, tait_pressure(rho, k.rho0, k.b_tait, k.gamma)

    def _add_buffer(self, sim, x, z):
        n = len(x)
        rho, p = self._hydrostatic(z)
        values = dict(x=x, z=z, u=np.full(n, self.u_in), w=np.zeros(n), rho=rho, p=p,
                      mass=np.full(n, self.mass), kind=np.full(n, BUFFER, dtype=np.int8))
        pa = sim.particles
        integrator = getattr(sim, "integrator", None)
        for name, base in (integrator.levels.items() if integrator is not None else ()):
            if name in pa:
                values[name] = values[base]
        return pa.append(**values)

    def _outlet_state(self, pa):
        """Depth (m) and mean velocity (m/s) of the fluid just upstream of the outlet: the
        volume and discharge per unit length ``Σ V_b W1(x_b - x_c)``, ``Σ V_b u_b W1`` with
        the 1-D cubic B-spline ``W1`` of width ``dx`` centred ``3 dx`` upstream of ``x_out``
        and ``V_b = m_b/ρ0`` (the particle count per column times ``dx``: the same measure as
        the inflow depth, rows times ``dx``).  On a lattice of spacing ``dx`` the B-spline is
        a partition of unity, so the estimate does not jump as columns cross the window."""
        xc = self.x_out - 3.0 * self.dx
        near = np.flatnonzero((pa.kind == FLUID) & (np.abs(pa.x - xc) < 2.0 * self.dx))
        if len(near) == 0:
            return self.depth_volume, self.u_in
        r = np.abs(pa.x[near] - xc) / self.dx
        w1 = np.where(r < 1.0, 2.0 / 3.0 - r * r + 0.5 * r ** 3, (2.0 - r) ** 3 / 6.0)
        vol = pa.mass[near] / self._k.rho0 * w1 / self.dx
        h = float(vol.sum())
        if not h > 0:
            return self.depth_volume, self.u_in
        return h, float((vol * pa.u[near]).sum()) / h

    def _outlet_level(self):
        """Surface elevation (m) of the outflow buffer: the measured depth, converted from the
        volume measure to the lattice surface as for the inflow (they differ by ``dx/2`` on
        a staggered lattice)."""
        return self.z_floor_end + self.h_out + (self.depth - self.depth_volume)

    def _outlet_velocity(self, h_out):
        """Buffer velocity at the outlet from the incoming shallow-water characteristic of the
        reference (inflow) state: ``u - 2 sqrt(g h) = U_in - 2 sqrt(g d)``, i.e.
        ``u = U_in + 2 (sqrt(g h_out) - sqrt(g d))`` (non-reflecting for long waves); at least
        ``0.1 U_in`` so that the buffer always drains."""
        g = self._k.gravity
        u = self.u_in + 2.0 * (math.sqrt(g * h_out) - math.sqrt(g * self.depth_volume))
        return max(u, 0.1 * self.u_in)

    def _follow_flow(self, sim):
        """``control = "level"``: the proportional-integral level law of :class:`Inflow`."""
        dt = sim.dt
        if not dt > 0:
            return
        h_m = self._column_depth(sim.particles, self.x_in + self.level_probe)
        g = self._k.gravity
        filter_time = LEVEL_FILTER * math.sqrt(self.depth_volume / g)
        self.level += min(1.0, dt / filter_time) * (h_m - self.level)
        gain = math.sqrt(g / self.depth_volume)
        e = self.depth_volume - self.level
        self.u_integral = max(0.0, self.u_integral + dt / LEVEL_INTEGRAL * gain * e)
        self.u_in = max(0.0, self.u_integral + LEVEL_GAIN * gain * e)

    def _column_depth(self, pa, xc, width=4.0):
        """Depth (m) of the fluid at ``xc``: volume ``m/ρ`` per unit length under the 1-D
        cubic B-spline window of half-support ``2 width dx`` (a partition of unity on any
        lattice of spacing ``dx``, so that it does not jump as columns cross it)."""
        s = width * self.dx
        near = np.flatnonzero((pa.kind == FLUID) & (np.abs(pa.x - xc) < 2.0 * s))
        if len(near) == 0:
            return 0.0
        r = np.abs(pa.x[near] - xc) / s
        w1 = np.where(r < 1.0, 2.0 / 3.0 - r * r + 0.5 * r ** 3, (2.0 - r) ** 3 / 6.0)
        return float((pa.mass[near] / pa.rho[near] * w1).sum() / s)

    def _set_levels(self, sim, idx):
        """Copy the state of particles ``idx`` into the integrator's time levels."""
        pa = sim.particles
        for name, base in sim.integrator.levels.items():
            if name in pa:
                pa[name][idx] = pa[base][idx]

    # -- every step -----------------------------------------------------------------------------
    def apply(self, sim) -> None:
        """After a time step: inlet conversions, back-flow, outlet conversions and removal,
        re-imposed buffer state, then the new buffer particles; counts updated."""
        pa = sim.particles
        kind, x = pa.kind, pa.x
        buffer = kind == BUFFER
        fluid = kind == FLUID
        remove = np.zeros(pa.n, dtype=bool)
        new_x = new_z = None
        if self.spec.inflow is not None:
            if self.control == "level":
                self._follow_flow(sim)
            inb = np.flatnonzero(buffer & (x < self.x_mid))
            crossed = inb[x[inb] >= self.x_in]
            kind[crossed] = FLUID
            self.n_in += len(crossed)
            rest = inb[x[inb] < self.x_in]
            # re-impose the buffer state (guards against anything that touched it)
            pa.u[rest] = self.u_in
            pa.w[rest] = 0.0
            pa.rho[rest], pa.p[rest] = self._hydrostatic(pa.z[rest])
            self._set_levels(sim, rest)
            # back-flow: fluid upstream of the inlet line leaves
            back = fluid & (x < self.x_in)
            n_back = int(np.count_nonzero(back))
            self.n_out += n_back
            self.n_out_inlet += n_back
            remove |= back
            new_x, new_z = self._due(pa.x[rest], pa.z[rest])
        if self.spec.outflow is not None:
            fluid = kind == FLUID
            if self.mode == "delete":
                below = (x > self.x_floor_end) & (pa.z < self.z_floor_end - 2.0 * self.h)
                gone = fluid & ((x > self.x_out) | below)
                self.n_out += int(np.count_nonzero(gone))
                remove |= gone
            else:
                crossed = np.flatnonzero(fluid & (x >= self.x_out))
                kind[crossed] = BUFFER
                self.n_out += len(crossed)
                self.h_out, self.u_mean_out = self._outlet_state(pa)
                self.u_out = self._outlet_velocity(self.h_out)
                outb = np.flatnonzero((kind == BUFFER) & (x >= self.x_mid))
                pa.u[outb] = self.u_out
                pa.w[outb] = 0.0
                pa.rho[outb], pa.p[outb] = self._hydrostatic(pa.z[outb], self._outlet_level())
                self._set_levels(sim, outb)
                remove[outb[x[outb] > self.x_out + self.length]] = True
        if self._dynamic_walls:
            self._impose_walls(sim)
        if remove.any():
            pa.remove(remove)
        if new_x is not None and len(new_x):
            self._add_buffer(sim, new_x, new_z)

    def _impose_walls(self, sim):
        """Dynamic wall particles under a buffer get the buffer's hydrostatic density: by the
        continuity equation alone their density would drift where buffer particles appear
        (inflow) or vanish (outflow buffer) above them."""
        pa = sim.particles
        wall = pa.kind == WALL
        if self.spec.inflow is not None:
            w = np.flatnonzero(wall & (pa.x < self.x_in))
            pa.rho[w], pa.p[w] = self._hydrostatic(pa.z[w])
            self._set_levels(sim, w)
        if self.spec.outflow is not None and self.mode == "buffer":
            w = np.flatnonzero(wall & (pa.x > self.x_out))
            pa.rho[w], pa.p[w] = self._hydrostatic(pa.z[w], self._outlet_level())
            self._set_levels(sim, w)

    def _due(self, bx, bz):
        """Positions of the new buffer particles: ``dx`` behind the back particle of every lane
        whose back particle has moved ``dx`` from the lane's initial back position."""
        lane = np.rint((bz - self.lane_z[0]) / self.lane_dz).astype(np.int64)
        back = np.full(self.n_lanes, np.inf)
        np.minimum.at(back, lane, bx)
        empty = ~np.isfinite(back)
        back[empty] = self.lane_back0[empty] + self.dx  # a lane ran empty: start it again
        xs, zs = [], []
        tol = 1e-6 * self.dx
        while True:
            due = back - self.dx >= self.lane_back0 - tol
            if not due.any():
                break
            back = np.where(due, back - self.dx, back)
            xs.append(back[due])
            zs.append(self.lane_z[due])
        if not xs:
            return np.zeros(0), np.zeros(0)
        return np.concatenate(xs), np.concatenate(zs)

    # -- reporting ---------------------------------------------------------------------------
    def describe(self) -> str:
        """One line for logs and ``sphillway check``."""
        parts = []
        if self.spec.inflow is not None:
            if self.control == "level":
                parts.append(f"inflow at x = {self.x_in:g} m holding the level: depth "
                             f"{self.depth:.4g} m ({self.n_lanes} lanes x {self.layers} layers),"
                             f" velocity follows the flow (now U = {self.u_in:.4g} m/s; "
                             f"critical-flow estimate q = {self.q:.4g} m²/s, Fr = "
                             f"{self.froude:.3g})")
            else:
                parts.append(f"inflow at x = {self.x_in:g} m: q = {self.q:.4g} m²/s, depth "
                             f"{self.depth:.4g} m ({self.n_lanes} lanes x {self.layers} layers), "
                             f"U = {self.u_in:.4g} m/s, Fr = {self.froude:.3g}")
        if self.spec.outflow is not None:
            what = ("particles deleted" if self.mode == "delete"
                    else "zero-gradient outflow buffer")
            parts.append(f"outflow at x = {self.x_out:g} m ({what})")
        return "; ".join(parts)
