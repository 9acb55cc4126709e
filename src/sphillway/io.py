"""HDF5 output (SPEC §6) with h5py: writer and reader.

Layout: root attributes ``sphillway_version``, ``case`` (TOML text, defaults filled), ``dx``,
``h``, ``c0``, ``rho0``, ``mass``, ``gravity`` and ``geometry`` (JSON, hydraulic cases only);
``/walls`` holds the repulsive wall particles once (``x, z, nx, nz, spacing`` plus ``u, w,
rho, p, kind, id`` for a uniform layout); ``/frames/NNNNNN`` one group per saved frame with
attributes ``time`` (s), ``step``, ``leaks``, the mass balance (``mass_initial, mass_in,
mass_out, mass_stored`` in kg per metre of span and the particle counts ``count_initial,
count_in, count_out, count_stored``; see :meth:`Simulation.mass_balance
<sphillway.simulation.Simulation.mass_balance>`) and 1-D datasets ``x, z, u, w, rho, p, kind,
id`` in id order (``kind`` 2: open-boundary buffer particles).  The file is flushed after every frame, so it can be read while a run goes on.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

__all__ = ["OutputWriter", "read_frame", "frame_count", "read_attrs", "FRAME_FIELDS"]

FRAME_FIELDS = ("x", "z", "u", "w", "rho", "p", "kind", "id")


class OutputWriter:
    """Writes frames of a :class:`~sphillway.simulation.Simulation` to an HDF5 file.

    Refuses to replace an existing file unless ``overwrite=True``.
    """

    def __init__(self, path, sim, overwrite: bool = False):
        self.path = Path(path)
        if self.path.exists() and not overwrite:
            raise FileExistsError(
                f"output file {self.path} exists; pass overwrite=True (--overwrite) to replace it"
            )
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = h5py.File(self.path, "w")
        self._write_header(sim)
        self.frames_written = 0

    def _write_header(self, sim):
        from . import __version__

        f = self._file
        k = sim.constants
        f.attrs["sphillway_version"] = __version__
        f.attrs["case"] = sim.case.to_toml()
        for name in ("dx", "h", "c0", "rho0", "mass", "gravity"):
            f.attrs[name] = float(getattr(k, name))
        if sim.layout.hydraulic is not None:
            f.attrs["geometry"] = json.dumps(sim.layout.hydraulic)
        walls = f.create_group("walls")
        wp = sim.walls
        n = len(wp)
        for name, arr in (("x", wp.x), ("z", wp.z), ("nx", wp.nx), ("nz", wp.nz),
                          ("spacing", wp.spacing), ("u", np.zeros(n)), ("w", np.zeros(n)),
                          ("rho", np.full(n, k.rho0)), ("p", np.zeros(n)),
                          ("kind", np.ones(n, dtype=np.int8)),
                          ("id", -1 - np.arange(n, dtype=np.int64))):
            walls.create_dataset(name, data=arr)
        f.create_group("frames")
        f.flush()

    def write_frame(self, sim, **extra_attrs):
        pa = sim.particles
        order = np.argsort(pa.id, kind="stable")
        g = self._file["frames"].create_group(f"{self.frames_written:06d}")
        g.attrs["time"] = float(sim.time)
        g.attrs["step"] = int(sim.step_count)
        for key, value in extra_attrs.items():
            g.attrs[key] = value
        for name in FRAME_FIELDS:
            g.create_dataset(name, data=pa[name][order])
        self.frames_written += 1
        self._file.flush()

    def close(self):
        if self._file:
            self._file.close()
            self._file = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def frame_count(path) -> int:
    """Number of frames in an output file."""
    with h5py.File(path, "r") as f:
        return len(f["frames"])


def read_attrs(path) -> dict:
    """Root attributes of an output file as a dict (``geometry`` decoded from JSON)."""
    with h5py.File(path, "r") as f:
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
    if "geometry" in attrs:
        attrs["geometry"] = json.loads(attrs["geometry"])
    return attrs


def read_frame(path, index: int = -1) -> dict:
    """One frame as a dict of arrays plus ``time`` and ``step`` (negative index from the end)."""
    with h5py.File(path, "r") as f:
        names = sorted(f["frames"])
        g = f["frames"][names[index]]
        out = {name: g[name][()] for name in g}
        out.update({k: v for k, v in g.attrs.items()})
    return out
