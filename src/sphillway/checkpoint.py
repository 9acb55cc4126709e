"""Checkpoints: the complete state of a run, so that it can be continued bit for bit.

A checkpoint of ``OUT.h5`` is the sidecar file ``OUT.ckpt.h5`` (:func:`checkpoint_path`).
:meth:`Simulation.run <sphillway.simulation.Simulation.run>` writes it every
``run.checkpoint_interval`` seconds of wall time and once more when the run ends; it is not
written when the state fails :meth:`~sphillway.simulation.Simulation.check` (the last good
checkpoint is kept) nor when the run stops with an error.  :func:`resume` (``sphillway resume
OUT.h5``) continues the run from it and appends to ``OUT.h5``; the resumed frames equal those of
an uninterrupted run with the same thread count (``np.array_equal``).

What is stored (and why it is enough): every particle field in array order (``x, z, u, w, rho,
p, mass, kind, id``, the SPS stress ``txx, txz, tzz`` which the next evaluation reads because
it is lagged, and the integrator's second time level ``u_old, w_old, rho_old`` or ``*_n``), the
id counter, ``time``, ``step_count`` (it drives the forward Verlet step and the cell re-sort),
``dt``, ``dt_initial`` (the time-step guard), the time of the next frame and the number of frames
written, the callback schedule, and the case.  Nothing in ``Simulation.forces`` is stored:
each step starts with a force evaluation that overwrites every entry it later reads.  The walls,
cell lists of the walls and constants are rebuilt from the case and compared with digests kept
in the checkpoint.

Why a sidecar file written to a temporary name and renamed, rather than a ``/checkpoint`` group
inside ``OUT.h5``: HDF5 has no journal.  Creating, deleting and renaming groups in the output
file rewrites its metadata (B-trees, heaps, the superblock's free-space records) in place, so a
SIGKILL in the middle of it can leave a file that no longer opens, which would lose the frames
as well as the checkpoint; space freed by deleting the old group is also not reused after the
file is closed, so the output would grow by one state per checkpoint.  A separate file is
written completely under ``OUT.ckpt.h5.tmp``, closed, ``fsync``-ed, then moved over the old
checkpoint with ``os.replace``, which POSIX makes atomic: at any instant ``OUT.ckpt.h5`` is the
old complete checkpoint or the new complete one, and the output file is only ever touched by
the (flushed) frame writes.  The attribute ``complete`` is written last as a second guard.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import time as _time
from pathlib import Path

import h5py
import numpy as np

__all__ = ["checkpoint_path", "write_checkpoint", "read_checkpoint", "checkpoint_matches",
           "load_simulation", "resume", "Checkpointer", "CHECKPOINT_VERSION"]

#: Layout version of the checkpoint file; bumped whenever what is stored changes.
CHECKPOINT_VERSION = 1


def checkpoint_path(output) -> Path:
    """The checkpoint of an output file: ``OUT.h5`` → ``OUT.ckpt.h5``."""
    return Path(output).with_suffix(".ckpt.h5")


def _digest(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def _layout_digest(sim) -> str:
    """Digest of what a resumed run rebuilds from the case: walls, leak markers, constants
    (as set up: a followed still-water level is read again from the particles)."""
    k = sim.setup_constants
    consts = np.array([float(getattr(k, f.name)) for f in dataclasses.fields(k)])
    w, m = sim.walls, sim.markers
    return _digest(consts, w.x, w.z, w.nx, w.nz, w.spacing, m.x, m.z)


def _fsync(path):
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_checkpoint(sim, path, *, next_frame: float, frames_written: int,
                     run_id: str = "") -> Path:
    """Write the state of ``sim`` to ``path`` atomically (see the module docstring)."""
    import numba

    from . import __version__

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    state = sim.get_state()
    with h5py.File(tmp, "w") as f:
        a = f.attrs
        a["checkpoint_version"] = CHECKPOINT_VERSION
        a["sphillway_version"] = __version__
        a["run_id"] = run_id
        a["case"] = sim.case.to_toml()
        for key in ("time", "dt", "dt_initial", "stepping_seconds"):
            a[key] = float(state[key])
        a["step_count"] = int(state["step_count"])
        a["next_id"] = int(state["next_id"])
        a["next_frame"] = float(next_frame)
        a["frames_written"] = int(frames_written)
        a["threads"] = int(numba.get_num_threads())
        a["layout_digest"] = _layout_digest(sim)
        a["wall_time"] = _time.time()
        cb = np.array(state["callbacks"], dtype=np.float64).reshape(-1, 2)
        f.create_dataset("callbacks", data=cb)  # rows: interval (s), next call time (s)
        g = f.create_group("particles")
        names = list(state["particles"])
        g.attrs["fields"] = ",".join(names)
        for name in names:
            g.create_dataset(name, data=state["particles"][name])
        s = f.create_group("solver")  # corrections flag, open-boundary counts and lanes
        for name, value in state.get("solver", {}).items():
            s.create_dataset(name, data=np.asarray(value))
        a["complete"] = True  # last: a file without it is not a checkpoint
    _fsync(tmp)
    os.replace(tmp, path)
    try:  # make the rename itself durable
        _fsync(path.parent)
    except OSError:  # pragma: no cover - directories cannot be fsync-ed everywhere
        pass
    return path


def read_checkpoint(path) -> dict:
    """The stored state as a dict (``particles``: name → array in array order, ``callbacks``:
    list of ``(interval, next)``, and the scalar attributes)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no checkpoint {path}")
    try:
        with h5py.File(path, "r") as f:
            a = dict(f.attrs)
            if not a.get("complete", False):
                raise ValueError(f"{path} is not a complete checkpoint")
            if int(a.get("checkpoint_version", -1)) != CHECKPOINT_VERSION:
                raise ValueError(f"{path}: checkpoint version {a.get('checkpoint_version')} "
                                 f"(this sphillway reads {CHECKPOINT_VERSION})")
            g = f["particles"]
            fields = str(g.attrs["fields"]).split(",")
            particles = {name: g[name][()] for name in fields}
            callbacks = [tuple(map(float, row)) for row in f["callbacks"][()]]
            solver = ({name: f["solver"][name][()] for name in f["solver"]}
                      if "solver" in f else {})
    except OSError as exc:
        raise OSError(f"cannot read checkpoint {path}: {exc}") from None
    state = {k: (v.decode() if isinstance(v, bytes) else v.item() if isinstance(v, np.generic)
                 else v) for k, v in a.items()}
    for key in ("case", "run_id", "sphillway_version", "layout_digest"):
        state[key] = str(state[key])
    state["particles"] = particles
    state["callbacks"] = callbacks
    state["solver"] = solver
    return state


def checkpoint_matches(path, case) -> bool:
    """Whether ``path`` is a complete checkpoint of this version's layout taken from a run of
    ``case`` (a :class:`~sphillway.case.Case`; the stored case TOML equals ``case.to_toml()``,
    or does once read with this version's defaults for keys added since), read from the
    file's attributes alone.  False for a missing or unreadable file.  What it
    cannot see (walls rebuilt differently by another sphillway version) :func:`load_simulation`
    still refuses."""
    path = Path(path)
    if not path.is_file():
        return False
    try:
        with h5py.File(path, "r") as f:
            a = f.attrs
            if not a.get("complete", False):
                return False
            if int(a.get("checkpoint_version", -1)) != CHECKPOINT_VERSION:
                return False
            stored = a.get("case", "")
    except OSError:
        return False
    stored = stored.decode() if isinstance(stored, bytes) else str(stored)
    if stored == case.to_toml():
        return True
    # a checkpoint written before a case key was added: its case read with today's defaults
    try:
        from .case import Case
        return Case.from_toml_text(stored).to_toml() == case.to_toml()
    except Exception:  # noqa: BLE001 - an unreadable stored case never matches
        return False


def load_simulation(path, layout=None):
    """A :class:`~sphillway.simulation.Simulation` in the state stored at ``path``, ready for
    :meth:`~sphillway.simulation.Simulation.run` to continue it (see
    :meth:`Simulation.from_checkpoint <sphillway.simulation.Simulation.from_checkpoint>`)."""
    from .case import Case
    from .simulation import Simulation

    state = read_checkpoint(path)
    sim = Simulation(Case.from_toml_text(state["case"]), layout=layout)
    if _layout_digest(sim) != state["layout_digest"]:
        raise ValueError(f"{path}: the walls or constants rebuilt from the stored case differ "
                         "from those of the checkpointed run (another sphillway version or "
                         "layout); it cannot be continued")
    sim.set_state(state)
    sim._restored = {"next_frame": float(state["next_frame"]),
                     "frames_written": int(state["frames_written"]),
                     "run_id": state["run_id"], "threads": int(state["threads"]),
                     "checkpoint": Path(path)}
    return sim


def resume(output, until: float | None = None, *, checkpoint=None, progress=None, log=None):
    """Continue the run whose output file is ``output`` from its checkpoint (default
    :func:`checkpoint_path`), appending frames to ``output``; returns the simulation.

    ``until`` (s) defaults to ``run.t_end`` of the stored case; a later time replaces
    ``run.t_end`` in the case (and so in the file's ``case`` attribute).  ``log(msg)`` also
    receives a warning when the thread count differs from the checkpointed run's (the result
    then differs from an uninterrupted run in the last bits)."""
    import numba

    ckpt = Path(checkpoint) if checkpoint is not None else checkpoint_path(output)
    if not ckpt.exists():
        raise FileNotFoundError(f"no checkpoint {ckpt} for {output}: it is written every "
                                "run.checkpoint_interval s of wall time and at the end of a run")
    sim = load_simulation(ckpt)
    t_end = sim.case.run["t_end"]
    if until is None and sim.time >= t_end - 1e-12:
        if log:
            log(f"the run already reached run.t_end = {t_end:g} s (t = {sim.time:.6g} s): "
                "nothing to do; pass --until T to go further")
        return sim
    until = t_end if until is None else float(until)
    if not math.isfinite(until) or until < sim.time - 1e-12:
        raise ValueError(f"--until {until:g} s is before the checkpoint time {sim.time:.6g} s")
    if until > t_end:
        sim.case = sim.case.replace(run={"t_end": until})
    if log and int(numba.get_num_threads()) != sim._restored["threads"]:
        log(f"warning: {numba.get_num_threads()} threads now, {sim._restored['threads']} in the "
            "checkpointed run: the continuation is not bit-identical to an uninterrupted run")
    return sim.run(until=until, output=output, progress=progress, log=log, checkpoint=ckpt)


class Checkpointer:
    """Writes the checkpoints of one :meth:`Simulation.run` (``path`` ``None``: none)."""

    def __init__(self, path, interval: float, run_id: str):
        self.path = Path(path) if path is not None else None
        self.interval = float(interval)
        self.run_id = run_id
        self.last = _time.perf_counter()
        self.written = 0

    def due(self) -> bool:
        return self.path is not None and _time.perf_counter() - self.last >= self.interval

    def write(self, sim, next_frame: float, frames_written: int) -> bool:
        """Write a checkpoint unless the state fails ``sim.check()`` (then the last good one
        stays and the guard stops the run at the next frame as usual); returns whether it
        wrote.  Only wall time is spent: the state is not changed."""
        from .simulation import SimulationError

        if self.path is None:
            return False
        self.last = _time.perf_counter()
        try:
            sim.check()
        except SimulationError:
            return False
        write_checkpoint(sim, self.path, next_frame=next_frame, frames_written=frames_written,
                         run_id=self.run_id)
        self.written += 1
        self.last = _time.perf_counter()
        return True

    def discard_stale(self):
        """Remove a checkpoint left by an earlier run of the same output path (a fresh run
        replaces its output; resuming the old checkpoint into it would mix two runs)."""
        if self.path is not None:
            for p in (self.path, self.path.with_name(self.path.name + ".tmp")):
                p.unlink(missing_ok=True)
