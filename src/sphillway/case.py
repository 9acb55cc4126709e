"""Case files (SPEC §6): TOML in, validated and defaults filled, TOML out.

A case is a dict of sections (``case``, ``geometry``, ``particles``, ``physics``, ``run``,
``output``).  :func:`load_case` / :meth:`Case.from_dict` check every key against the schema
below *before* anything is computed: unknown keys, wrong types, non-finite numbers, values out
of range and unknown option names raise :class:`CaseError` naming the key and what is allowed.
The geometry section is checked by the builder registered for ``case.kind``
(:mod:`sphillway.geometry`).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from pathlib import Path

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib
import tomli_w

from .constants import GRADIENT_FALLBACK_SIGMA, SPS_CS

__all__ = ["Case", "CaseError", "Key", "load_case", "SCHEMA", "check_section"]


class CaseError(ValueError):
    """An invalid case: the message names the key (``section.key``) and the allowed values."""


@dataclass(frozen=True)
class Key:
    """One case-file key: default, type and allowed range or choices.

    ``lo``/``hi`` bound numbers; ``lo_open``/``hi_open`` make a bound strict.  A default of
    ``None`` means the key is required.
    """

    default: object
    type: type = float
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple | None = None
    doc: str = ""

    def describe(self) -> str:
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.type is str:
            return "a string"
        if self.type is bool:
            return "true or false"
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        left = "(" if self.lo_open or self.lo is None else "["
        right = ")" if self.hi_open or self.hi is None else "]"
        kind = "an integer" if self.type is int else "a number"
        return f"{kind} in {left}{lo}, {hi}{right}"

    def check(self, name: str, value):
        if self.type is str:
            if not isinstance(value, str):
                raise CaseError(f"{name} must be a string ({self.describe()}), got {value!r}")
        elif self.type is bool:
            if not isinstance(value, bool):
                raise CaseError(f"{name} must be true or false, got {value!r}")
        elif self.type is int:
            if isinstance(value, bool) or not isinstance(value, int):
                raise CaseError(f"{name} must be {self.describe()}, got {value!r}")
        else:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise CaseError(f"{name} must be {self.describe()}, got {value!r}")
            value = float(value)
            if not math.isfinite(value):
                raise CaseError(f"{name} must be finite ({self.describe()}), got {value!r}")
        if self.choices is not None and value not in self.choices:
            raise CaseError(f"{name} = {value!r} is not allowed; {self.describe()}")
        if self.lo is not None and (value < self.lo or (self.lo_open and value == self.lo)):
            raise CaseError(f"{name} = {value!r} is out of range; {self.describe()}")
        if self.hi is not None and (value > self.hi or (self.hi_open and value == self.hi)):
            raise CaseError(f"{name} = {value!r} is out of range; {self.describe()}")
        return value


def check_section(section: str, given: dict, schema: dict[str, Key]) -> dict:
    """Validate ``given`` against ``schema`` and return it with defaults filled in."""
    if not isinstance(given, dict):
        raise CaseError(f"[{section}] must be a table, got {given!r}")
    unknown = sorted(set(given) - set(schema))
    if unknown:
        raise CaseError(
            f"{section}.{unknown[0]} is not a known key; allowed keys: {', '.join(schema)}"
        )
    out = {}
    for key, spec in schema.items():
        name = f"{section}.{key}"
        if key in given:
            out[key] = spec.check(name, given[key])
        elif spec.default is None:
            raise CaseError(f"{name} is required ({spec.describe()})")
        else:
            out[key] = spec.default
    return out


_POS = dict(lo=0.0, lo_open=True)

#: Schema of every section but ``geometry`` (whose keys depend on ``case.kind``).
SCHEMA: dict[str, dict[str, Key]] = {
    "case": {
        "kind": Key(None, str, doc="case kind or preset name"),
        "name": Key("", str, doc="free label"),
    },
    "particles": {
        "dx": Key(None, float, **_POS, doc="initial particle spacing dx (m)"),
        "lattice": Key("cartesian", str, choices=("cartesian", "staggered")),
    },
    "physics": {
        "kernel": Key("cubic_spline", str,
                      choices=("cubic_spline", "wendland", "quadratic", "gaussian")),
        "viscosity": Key("laminar_sps", str, choices=("laminar_sps", "laminar", "artificial")),
        "boundary": Key("repulsive", str, choices=("repulsive", "dynamic", "mdbc"),
                        doc="repulsive (Rogers & Dalrymple), dynamic (Dalrymple & Knio) or "
                            "mDBC (English et al. 2021) walls"),
        "kernel_correction": Key("none", str, choices=("none", "kernel", "gradient"),
                                 doc="zeroth-order kernel correction or kernel gradient "
                                     "correction"),
        "density_filter": Key("none", str,
                              choices=("none", "shepard", "mls", "riemann", "delta",
                                       "delta_fourtakas"),
                              doc="Shepard / MLS filter every filter_interval steps, Riemann "
                                  "solver, or delta-SPH diffusion (Molteni-Colagrossi or "
                                  "Fourtakas)"),
        "riemann_limiter": Key(False, bool,
                               doc="with density_filter = riemann: the low-dissipation limiter "
                                   "of Zhang, Hu & Adams (2017) on the pressure jump"),
        "tensile_correction": Key(False, bool,
                                  doc="Monaghan (2000) artificial stress against particle "
                                      "clumping under negative pressure (as DualSPHysics with "
                                      "the cubic spline)"),
        "gradient_fallback": Key(GRADIENT_FALLBACK_SIGMA, float, lo=0.0, hi=1.0, hi_open=True,
                                 doc="with kernel_correction = gradient: the plain gradient is "
                                     "used where the smallest singular value of M_a is at or "
                                     "below this (1 in the bulk, ~0.5 at a free surface, 0.2-0.3 "
                                     "in a corner)"),
        "filter_interval": Key(30, int, lo=1, doc="steps between Shepard / MLS filter passes"),
        "wall_rows": Key(2, int, lo=1, hi=4,
                         doc="rows of dynamic wall particles (dx/2 apart, staggered)"),
        "delta": Key(0.1, float, lo=0.0, hi=1.0, doc="delta-SPH coefficient δ"),
        "integrator": Key("verlet", str, choices=("verlet", "symplectic")),
        "coef_h": Key(0.92, float, lo=0.5, hi=2.0,
                      doc="h = coef_h sqrt(dx² + dz²) (0.92 gives h = 1.3 dx)"),
        "coef_c": Key(10.0, float, lo=1.0, hi=200.0,
                      doc="c0 = coef_c sqrt(g H_max) (m/s), unless c0 is set"),
        "c0": Key(0.0, float, lo=0.0, doc="speed of sound (m/s); 0 = from coef_c"),
        "cfl": Key(0.3, float, lo=0.0, hi=1.0, lo_open=True),
        "xsph": Key(0.5, float, lo=0.0, hi=1.0, doc="XSPH ε"),
        "n_verlet": Key(50, int, lo=1, doc="Verlet: a forward step every n_verlet steps"),
        "alpha": Key(0.01, float, lo=0.0, hi=10.0, doc="artificial viscosity α"),
        "nu": Key(1.0e-6, float, lo=0.0, hi=1.0, doc="kinematic viscosity ν0 (m²/s)"),
        "sps_cs": Key(SPS_CS, float, lo=0.0, hi=1.0,
                      doc="with viscosity = laminar_sps: Smagorinsky constant C_s of the eddy "
                          "viscosity ν_t = (C_s dx)² |S| (Gotoh et al. 2004: 0.12)"),
        "shifting": Key("none", str, choices=("none", "fickian"),
                        doc="particle shifting after each step: none, or Fickian "
                            "(Lind et al. 2012; Skillen et al. 2013, as DualSPHysics), "
                            "δr = -A h |u| Δt ∇C, off at the free surface; experimental "
                            "(docs/numerics.md)"),
        "shifting_coef": Key(2.0, float, lo=0.0, hi=10.0,
                             doc="with shifting = fickian: the coefficient A of the shift"),
        "shifting_surface": Key(1.5, float, lo=0.0, hi=2.0,
                                doc="with shifting = fickian: particles whose position "
                                    "divergence ∇·r is below this (2 in the bulk, about "
                                    "1.3 on a free-surface row) are not shifted"),
        "gravity": Key(9.81, float, lo=0.0, hi=100.0, doc="g (m/s²), acting in -z"),
        "wall_function": Key("none", str, choices=("none", "log_law"),
                             doc="with boundary = repulsive: the wall shear stress of the log "
                                 "law at the near-wall velocity (free-slip walls otherwise)"),
        "wall_roughness": Key(0.0, float, lo=0.0, hi=0.1,
                              doc="equivalent sand roughness k_s (m) of the wall function; "
                                  "0 = hydraulically smooth"),
        "impact_guard": Key(False, bool,
                            doc="with boundary = dynamic or mdbc: the approach term of the "
                                "Rogers & Dalrymple force on the wall row, which stops fluid "
                                "driven through the wall at an impact and leaves fluid moving "
                                "along the wall alone"),
        "still_water_level": Key("initial", str, choices=("initial", "reservoir"),
                                 doc="reference level z_swl (and depth h0 below it) of the "
                                     "repulsive wall force's depth factor ε(z): the set-up's "
                                     "level at rest (initial), or the reservoir's level now, "
                                     "read before every step at the geometry's upstream section "
                                     "(reservoir: a draining tank's force follows its water; "
                                     "weir and spillway kinds, repulsive walls)"),
        "wall_spacing": Key(0.0, float, lo=0.0,
                            doc="repulsive wall particle spacing Δb (m); 0 = dx"),
        "convex_corners": Key("sharp", str, choices=("sharp", "mitre"),
                              doc="repulsive row at a convex corner (crest corner, step "
                                  "edge): its particle at the row's distance from the vertex "
                                  "(sharp) or at the mitre of the offset lines, 1.4 times as "
                                  "far at a right angle (mitre: the corner acts rounded)"),
    },
    "run": {
        "t_end": Key(None, float, **_POS, doc="simulated end time (s)"),
        "output_interval": Key(0.02, float, **_POS, doc="time between saved frames (s)"),
        "threads": Key(0, int, lo=0, doc="Numba threads; 0 = all cores"),
        "resort_interval": Key(20, int, lo=1, doc="steps between cell re-sorts of the arrays"),
        "neighbour_loop": Key("pairs", str, choices=("pairs", "gather"),
                              doc="force loop visiting each pair once (pairs, faster) or each "
                                  "particle gathering all its neighbours (gather); the same "
                                  "physics to round-off"),
        "max_steps": Key(0, int, lo=0, doc="stop after this many steps; 0 = no limit"),
        "checkpoint_interval": Key(600.0, float, **_POS,
                                   doc="wall-clock seconds between checkpoints (OUT.ckpt.h5)"),
        "density_tolerance": Key(0.1, float, lo=0.0, hi=0.5, lo_open=True,
                                 doc="blow-up guard: the run stops when a fluid (or dynamic "
                                     "wall) particle's density ratio rho/rho0 leaves "
                                     "[1 - tol, 1 + tol]; widen it for a spike of single "
                                     "particles at an impact (docs/study.md)"),
    },
    "output": {
        "path": Key("out.h5", str, doc="HDF5 output file"),
    },
}

_SECTIONS = ("case", "geometry", "particles", "physics", "run", "output")


class Case:
    """A validated case: ``case.physics["kernel"]``, ``case.geometry["length"]``, ...

    Build it with :meth:`from_dict`, :func:`load_case` (TOML file) or :meth:`from_toml_text`.
    """

    def __init__(self, data: dict):
        self._data = data

    @classmethod
    def from_dict(cls, raw: dict) -> "Case":
        from .geometry import geometry_schema  # the registry of case kinds

        if not isinstance(raw, dict):
            raise CaseError("a case must be a table of sections")
        unknown = sorted(set(raw) - set(_SECTIONS))
        if unknown:
            raise CaseError(
                f"[{unknown[0]}] is not a known section; allowed: {', '.join(_SECTIONS)}"
            )
        data = {}
        data["case"] = check_section("case", raw.get("case", {}), SCHEMA["case"])
        kind = data["case"]["kind"]
        data["geometry"] = check_section("geometry", raw.get("geometry", {}),
                                         geometry_schema(kind))
        for sec in ("particles", "physics", "run"):
            if sec not in raw and any(v.default is None for v in SCHEMA[sec].values()):
                raise CaseError(f"[{sec}] is required")
            data[sec] = check_section(sec, raw.get(sec, {}), SCHEMA[sec])
        data["output"] = check_section("output", raw.get("output", {}), SCHEMA["output"])
        ph = data["physics"]
        if ph["riemann_limiter"] and ph["density_filter"] != "riemann":
            raise CaseError(
                f"physics.riemann_limiter = true needs physics.density_filter = 'riemann', "
                f"got {ph['density_filter']!r}")
        if ph["wall_function"] != "none" and ph["boundary"] != "repulsive":
            raise CaseError(
                f"physics.wall_function = {ph['wall_function']!r} needs physics.boundary = "
                f"'repulsive', got {ph['boundary']!r}")
        if ph["still_water_level"] != "initial" and ph["boundary"] != "repulsive":
            raise CaseError(
                f"physics.still_water_level = {ph['still_water_level']!r} needs "
                f"physics.boundary = 'repulsive' (the level scales the repulsive force), got "
                f"{ph['boundary']!r}")
        if ph["impact_guard"] and ph["boundary"] == "repulsive":
            raise CaseError("physics.impact_guard = true needs physics.boundary = 'dynamic' "
                            "or 'mdbc' (repulsive walls have the approach term already)")
        if data["run"]["output_interval"] > data["run"]["t_end"]:
            raise CaseError(
                f"run.output_interval = {data['run']['output_interval']} must not exceed "
                f"run.t_end = {data['run']['t_end']}"
            )
        return cls(data)

    @classmethod
    def from_toml_text(cls, text: str) -> "Case":
        try:
            raw = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise CaseError(f"not valid TOML: {exc}") from None
        return cls.from_dict(raw)

    def to_dict(self) -> dict:
        return copy.deepcopy(self._data)

    def to_toml(self) -> str:
        """The case as TOML text, every default filled in."""
        return tomli_w.dumps(self._data)

    def replace(self, **sections) -> "Case":
        """A copy with some keys changed: ``case.replace(run={"t_end": 0.5})``."""
        raw = self.to_dict()
        for sec, values in sections.items():
            raw.setdefault(sec, {}).update(values)
        return Case.from_dict(raw)

    def __getattr__(self, name):
        if name in _SECTIONS:
            return self._data[name]
        raise AttributeError(name)

    @property
    def kind(self) -> str:
        return self._data["case"]["kind"]

    def __repr__(self):
        return f"Case(kind={self.kind!r}, dx={self._data['particles']['dx']})"


def load_case(path) -> Case:
    """Read and validate a TOML case file."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise CaseError(f"cannot read case file {path}: {exc.strerror}") from None
    return Case.from_toml_text(text)
