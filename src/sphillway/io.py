"""HDF5 output (SPEC §6) with h5py: writer and reader, plus the XDMF sidecar for ParaView.

Layout: root attributes ``sphillway_version``, ``case`` (TOML text, defaults filled), the
numerical constants of the run (``dx, h, c0, rho0, gamma, b_tait, mass, gravity, xsph, cfl,
nu0, alpha, z_swl, h0, delta, sps_cs`` from :class:`~sphillway.simulation.Constants`, plus
``sps_ci`` and ``threads``, the Numba thread count), ``run_id`` (ties the file to its checkpoint)
and ``geometry`` (JSON, hydraulic cases only); ``/walls`` holds the repulsive wall particles
once (``x, z, nx, nz, spacing`` plus ``u, w, rho, p, kind, id`` for a uniform layout);
``/frames/NNNNNN`` one group per saved frame with attributes ``time`` (s), ``step``, ``leaks``,
the mass balance (``mass_initial, mass_in, mass_out, mass_stored`` in kg per metre of span and
the particle counts ``count_initial, count_in, count_out, count_stored``; see
:meth:`Simulation.mass_balance <sphillway.simulation.Simulation.mass_balance>`) and 1-D
datasets ``x, z, u, w, rho, p, kind, id`` in id order (``kind`` 2: open-boundary buffer
particles).  The file is flushed after every frame, so it can be read while a run goes on (once
the writer has closed it or from a copy: HDF5 locks a file open for writing).

Beside ``OUT.h5`` the writer keeps ``OUT.xdmf`` (:func:`xdmf_text`), rewritten atomically after
every frame, so ParaView opens the run directly as a time series of particle sets.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import h5py
import numpy as np

__all__ = ["OutputWriter", "read_frame", "frame_count", "read_attrs", "FRAME_FIELDS",
           "xdmf_path", "xdmf_text", "grid_xml", "write_xdmf"]

FRAME_FIELDS = ("x", "z", "u", "w", "rho", "p", "kind", "id")


class OutputWriter:
    """Writes frames of a :class:`~sphillway.simulation.Simulation` to an HDF5 file and keeps
    its XDMF sidecar (:func:`xdmf_path`) up to date.

    Refuses to replace an existing file unless ``overwrite=True``.  :meth:`reopen` continues
    an existing file (``sphillway resume``).
    """

    def __init__(self, path, sim, overwrite: bool = False, run_id: str = ""):
        self.path = Path(path)
        if self.path.exists() and not overwrite:
            raise FileExistsError(
                f"output file {self.path} exists; pass overwrite=True (--overwrite) to replace it"
            )
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = h5py.File(self.path, "w")
        self._write_header(sim, run_id)
        self.frames_written = 0
        self._xdmf_frames: list[str] = []  # grid_xml text of each frame
        self._write_xdmf()

    @classmethod
    def reopen(cls, path, sim, frames: int, run_id: str = "") -> "OutputWriter":
        """Continue ``path`` after its first ``frames`` frames: later frames (written after
        the checkpoint being resumed) are deleted, to be written again; the ``case`` attribute
        is replaced by ``sim.case`` (a resumed run may go to a later ``t_end``)."""
        self = cls.__new__(cls)
        self.path = Path(path)
        try:
            self._file = h5py.File(self.path, "r+")
        except FileNotFoundError:
            raise FileNotFoundError(f"output file {self.path} does not exist") from None
        except OSError as exc:
            raise OSError(f"cannot reopen output file {self.path} for appending: {exc}") from None
        try:
            f = self._file
            stored = f.attrs.get("run_id", "")
            stored = stored.decode() if isinstance(stored, bytes) else str(stored)
            if run_id and stored != run_id:
                raise ValueError(f"{self.path} belongs to run {stored or '(none)'}, the "
                                 f"checkpoint to run {run_id}: not the same run")
            names = sorted(f["frames"])
            expected = [f"{i:06d}" for i in range(frames)]
            if names[:frames] != expected:
                raise ValueError(f"{self.path} holds {len(names)} frame(s); the checkpoint needs "
                                 f"frames 000000-{frames - 1:06d}")
            for name in names[frames:]:
                del f["frames"][name]
            f.attrs["case"] = sim.case.to_toml()
            self.frames_written = frames
            self._xdmf_frames = [grid_xml(self.path.name, _frame_meta(f["frames"][n], n))
                                 for n in expected]
            f.flush()
            self._write_xdmf()
        except BaseException:
            self._file.close()
            raise
        return self

    def _write_header(self, sim, run_id):
        import dataclasses

        import numba

        from . import __version__
        from .constants import SPS_CI

        f = self._file
        k = sim.setup_constants  # a followed still-water level goes with each frame
        f.attrs["sphillway_version"] = __version__
        f.attrs["case"] = sim.case.to_toml()
        for fld in dataclasses.fields(k):
            f.attrs[fld.name] = float(getattr(k, fld.name))
        f.attrs["sps_ci"] = SPS_CI
        f.attrs["threads"] = int(numba.get_num_threads())
        f.attrs["run_id"] = run_id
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
        name = f"{self.frames_written:06d}"
        g = self._file["frames"].create_group(name)
        g.attrs["time"] = float(sim.time)
        g.attrs["step"] = int(sim.step_count)
        for key, value in extra_attrs.items():
            g.attrs[key] = value
        for field in FRAME_FIELDS:
            g.create_dataset(field, data=pa[field][order])
        self.frames_written += 1
        self._file.flush()
        self._xdmf_frames.append(grid_xml(self.path.name, _frame_meta(g, name)))
        self._write_xdmf()

    def _write_xdmf(self):
        walls = _walls_meta(self._file)
        write_xdmf(xdmf_path(self.path), xdmf_text(self.path.name, self._xdmf_frames, walls))

    def close(self):
        if self._file:
            self._file.close()
            self._file = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# -- XDMF sidecar ------------------------------------------------------------------------------

def xdmf_path(path) -> Path:
    """The XDMF sidecar of an output file: ``OUT.h5`` → ``OUT.xdmf``."""
    return Path(path).with_suffix(".xdmf")


def _frame_meta(g, name) -> dict:
    """What the XDMF needs of one HDF5 group: its path, time, length and 1-D datasets."""
    n = g["x"].shape[0]
    fields = [(k, g[k].dtype) for k in g if g[k].ndim == 1 and g[k].shape[0] == n]
    return {"path": g.name, "name": name, "time": float(g.attrs.get("time", 0.0)), "n": n,
            "fields": fields}


def _walls_meta(f):
    if "walls" not in f or "x" not in f["walls"] or f["walls"]["x"].shape[0] == 0:
        return None
    return _frame_meta(f["walls"], "walls")


def _number_type(dtype) -> tuple[str, int]:
    dtype = np.dtype(dtype)
    names = {"f": "Float", "i": "Int", "u": "UInt"}
    if dtype.kind not in names:
        raise TypeError(f"no XDMF number type for {dtype}")
    name = names[dtype.kind]
    if dtype.itemsize == 1:
        name = "Char" if dtype.kind == "i" else "UChar"
    return name, dtype.itemsize


def _data_item(h5name, group_path, field, dtype, n, indent):
    number, precision = _number_type(dtype)
    ref = escape(f"{h5name}:{group_path}/{field}")
    return (f'{indent}<DataItem Dimensions="{n}" NumberType="{number}" '
            f'Precision="{precision}" Format="HDF">{ref}</DataItem>\n')


def grid_xml(h5name: str, meta: dict, time: bool = True, indent: str = "   ") -> str:
    """One Polyvertex grid of the XDMF file (see :func:`xdmf_text`)."""
    n = meta["n"]
    name = f"frame_{meta['name']}" if time else meta["name"]
    dtypes = dict(meta["fields"])
    i1, i2 = indent + " ", indent + "  "
    out = [f'{indent}<Grid Name={quoteattr(name)} GridType="Uniform">\n']
    if time:
        out.append(f'{i1}<Time Value="{meta["time"]!r}"/>\n')
    out.append(f'{i1}<Topology TopologyType="Polyvertex" NumberOfElements="{n}" '
               f'NodesPerElement="1"/>\n')
    # X_Y: two separate arrays, the model's x and z (XDMF 3); ParaView shows z on its Y axis
    out.append(f'{i1}<Geometry GeometryType="X_Y">\n')
    for field in ("x", "z"):
        out.append(_data_item(h5name, meta["path"], field, dtypes[field], n, i2))
    out.append(f"{i1}</Geometry>\n")
    for field, dtype in meta["fields"]:
        if field in ("x", "z"):
            continue
        out.append(f'{i1}<Attribute Name={quoteattr(field)} AttributeType="Scalar" '
                   f'Center="Node">\n')
        out.append(_data_item(h5name, meta["path"], field, dtype, n, i2))
        out.append(f"{i1}</Attribute>\n")
    out.append(f"{indent}</Grid>\n")
    return "".join(out)


def xdmf_text(h5name: str, frames: list, walls: dict | None = None) -> str:
    """XDMF 3 text for the frames of the HDF5 file named ``h5name`` (relative to the XDMF
    file): a temporal collection with one Polyvertex grid per frame (geometry ``X_Y`` from
    ``x, z``; every other 1-D dataset of the frame an attribute; the frame's ``time``) and the
    wall particles as a static grid beside it.  ``frames`` holds frame descriptions (see
    ``_frame_meta``) or their :func:`grid_xml` text."""
    out = ['<?xml version="1.0" encoding="utf-8"?>\n', '<Xdmf Version="3.0">\n',
           " <Domain>\n",
           '  <Grid Name="frames" GridType="Collection" CollectionType="Temporal">\n']
    out += [m if isinstance(m, str) else grid_xml(h5name, m) for m in frames]
    out.append("  </Grid>\n")
    if walls is not None:
        out.append(grid_xml(h5name, walls, time=False, indent="  "))
    out += [" </Domain>\n", "</Xdmf>\n"]
    return "".join(out)


def write_xdmf(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (a temporary file, then ``os.replace``): a reader
    or a kill at any moment sees the old or the new file, never half of one."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
    return path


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
