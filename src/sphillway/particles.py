"""Particle state as a structure of arrays.

:class:`ParticleArrays` keeps every per-particle quantity in its own flat NumPy array (one
entry per particle, all of the same length), which is what the ``@njit`` loops consume.  Fields
can be added at run time (the integrators add their second time level, the SPS model its stress)
and every operation that changes the particle set -- append (inflow), remove (outflow) and
permute (cell sort) -- is applied to all fields at once, so no field can fall out of step.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ParticleArrays", "FLUID", "WALL", "BUFFER"]

#: ``kind`` codes written to the output file (SPEC §6).
FLUID, WALL, BUFFER = 0, 1, 2

_BASE_FIELDS = {
    "x": np.float64,  # position (m)
    "z": np.float64,
    "u": np.float64,  # velocity (m/s)
    "w": np.float64,
    "rho": np.float64,  # density (kg/m³)
    "p": np.float64,  # pressure (Pa)
    "mass": np.float64,  # kg per metre of span
    "kind": np.int8,  # FLUID, WALL (dynamic boundary particle) or BUFFER
    "id": np.int64,  # identity, kept for life
}


class ParticleArrays:
    """Flat per-particle arrays that grow and shrink together.

    Access a field as an attribute (``pa.x``) or by key (``pa["x"]``).
    """

    def __init__(self, n: int = 0):
        object.__setattr__(self, "_fields", {})
        object.__setattr__(self, "_fill", {})
        for name, dtype in _BASE_FIELDS.items():
            self._fields[name] = np.zeros(n, dtype=dtype)
        object.__setattr__(self, "next_id", n)
        self._fields["id"][:] = np.arange(n)

    # -- field access ------------------------------------------------------------------------
    def __getattr__(self, name):
        try:
            return self._fields[name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        if name in self._fields:
            value = np.asarray(value, dtype=self._fields[name].dtype)
            if value.shape != (self.n,):
                raise ValueError(f"field {name!r} must have shape ({self.n},), got {value.shape}")
            self._fields[name] = value
        else:
            object.__setattr__(self, name, value)

    def __getitem__(self, name):
        return self._fields[name]

    def __contains__(self, name):
        return name in self._fields

    @property
    def n(self) -> int:
        """Number of particles."""
        return self._fields["x"].shape[0]

    def __len__(self):
        return self.n

    @property
    def field_names(self):
        return tuple(self._fields)

    def add_field(self, name: str, dtype=np.float64, fill=0.0) -> np.ndarray:
        """Add a per-particle field (no-op if present) and return it.  ``fill`` is also the
        value particles appended later get when the field is not given."""
        if name not in self._fields:
            self._fields[name] = np.full(self.n, fill, dtype=dtype)
            self._fill[name] = fill
        return self._fields[name]

    # -- changes of the particle set ----------------------------------------------------------
    def append(self, **values) -> np.ndarray:
        """Append particles; ``values`` maps field names to arrays of equal length.

        Fields not given take their ``fill`` value (zero unless :meth:`add_field` said
        otherwise).  New ids are assigned and returned.
        """
        m = len(next(iter(values.values())))
        new_ids = np.arange(self.next_id, self.next_id + m, dtype=np.int64)
        for name, arr in self._fields.items():
            if name == "id":
                extra = new_ids
            elif name in values:
                extra = np.asarray(values[name], dtype=arr.dtype)
                if extra.shape != (m,):
                    raise ValueError(f"appended field {name!r} must have length {m}")
            else:
                extra = np.full(m, self._fill.get(name, 0), dtype=arr.dtype)
            self._fields[name] = np.concatenate([arr, extra])
        unknown = set(values) - set(self._fields)
        if unknown:
            raise KeyError(f"unknown particle fields {sorted(unknown)}")
        object.__setattr__(self, "next_id", self.next_id + m)
        return new_ids

    def remove(self, mask: np.ndarray) -> int:
        """Remove the particles where ``mask`` is true; return how many were removed."""
        keep = ~np.asarray(mask, dtype=bool)
        removed = int(self.n - keep.sum())
        if removed:
            for name in self._fields:
                self._fields[name] = self._fields[name][keep]
        return removed

    def permute(self, order: np.ndarray) -> None:
        """Reorder every field by ``order`` (new[i] = old[order[i]])."""
        for name in self._fields:
            self._fields[name] = self._fields[name][order]

    @classmethod
    def from_arrays(cls, fields: dict, next_id: int) -> "ParticleArrays":
        """Particle arrays holding exactly ``fields`` (name → 1-D array, in that order) and
        the id counter ``next_id``: the inverse of reading every field (checkpoints)."""
        missing = set(_BASE_FIELDS) - set(fields)
        if missing:
            raise KeyError(f"particle fields missing: {sorted(missing)}")
        lengths = {len(a) for a in fields.values()}
        if len(lengths) != 1:
            raise ValueError(f"particle fields of unequal lengths {sorted(lengths)}")
        new = cls(0)
        new._fields.clear()
        for name, arr in fields.items():
            dtype = _BASE_FIELDS.get(name, np.asarray(arr).dtype)
            new._fields[name] = np.array(arr, dtype=dtype)
        object.__setattr__(new, "next_id", int(next_id))
        return new

    def copy(self) -> "ParticleArrays":
        new = ParticleArrays(0)
        for name, arr in self._fields.items():
            new._fields[name] = arr.copy()
        new._fill.update(self._fill)
        object.__setattr__(new, "next_id", self.next_id)
        return new

    def nbytes(self) -> int:
        """Memory held by the particle arrays (bytes)."""
        return sum(a.nbytes for a in self._fields.values())
