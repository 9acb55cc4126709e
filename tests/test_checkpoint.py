"""Checkpoints and resume: a resumed run equals the uninterrupted one bit for bit, a diverging
run keeps its last good checkpoint, and a run killed with SIGKILL leaves a readable output file
and a checkpoint that ``sphillway resume`` continues."""

import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest
import tomli_w

import sphillway
from sphillway.checkpoint import checkpoint_matches, checkpoint_path, read_checkpoint
from sphillway.io import xdmf_path

TINY = {
    "case": {"kind": "dam_break"},
    "geometry": {"column_width": 0.1, "column_height": 0.1, "tank_length": 0.3,
                 "tank_height": 0.2},
    "particles": {"dx": 0.01},
    "run": {"t_end": 0.06, "output_interval": 0.02, "threads": 1},
}
VARIANTS = {
    "verlet-repulsive": {},
    # symplectic (x_n, ... fields), dynamic walls (kind 1 particles), re-sort and forward
    # Verlet steps at counts that the split point does not line up with
    "symplectic-dynamic": {"physics": {"integrator": "symplectic", "boundary": "dynamic"},
                           "run": {"resort_interval": 7}},
    # lagged kernel-correction factors, a filter pass, mDBC ghost nodes
    "corrections-mdbc": {"physics": {"kernel_correction": "kernel", "boundary": "mdbc",
                                     "density_filter": "shepard", "filter_interval": 5}},
    # open boundaries: inflow/outflow counts, spawned particles with fresh ids
    "channel-inflow": {"case": {"kind": "channel"},
                       "geometry": {"length": 0.3, "depth": 0.05, "q": 0.01},
                       "physics": {"density_filter": "delta_fourtakas"}},
    # the repulsive force's level read from the particles before every step
    "weir-tank-reservoir-level": {"case": {"kind": "hager_schwalt_1994"}, "geometry": {},
                                  "particles": {"dx": 0.04},
                                  "physics": {"still_water_level": "reservoir"}},
}


def make_case(variant="verlet-repulsive", **run):
    raw = {k: dict(v) for k, v in TINY.items()}
    for sec, values in VARIANTS[variant].items():
        if sec in ("case", "geometry"):  # another kind: its own geometry keys
            raw[sec] = dict(values)
        else:
            raw.setdefault(sec, {}).update(values)
    raw["run"].update(run)
    return sphillway.Case.from_dict(raw)


def assert_same_frames(a, b):
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        names = sorted(fa["frames"])
        assert names == sorted(fb["frames"]) and len(names) >= 4
        for n in names:
            ga, gb = fa["frames"][n], fb["frames"][n]
            assert set(ga) == set(gb)
            for k in ga:
                assert np.array_equal(ga[k][()], gb[k][()]), (n, k)
            assert dict(ga.attrs) == dict(gb.attrs), n


def assert_same_state(s1, s2):
    assert (s1.time, s1.step_count, s1.dt) == (s2.time, s2.step_count, s2.dt)
    assert s1.particles.field_names == s2.particles.field_names
    for k in s1.particles.field_names:  # array order too: the next sums depend on it
        assert np.array_equal(s1.particles[k], s2.particles[k]), k


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """Uninterrupted runs to t = 0.06 s, with a callback log, per variant."""
    d = tmp_path_factory.mktemp("ref")
    refs = {}
    for variant in VARIANTS:
        sim = sphillway.Simulation(make_case(variant))
        calls = []
        sim.add_callback(lambda s: calls.append((s.time, s.step_count)), 0.005)
        sim.add_callback(lambda s: calls.append(s.step_count), 0.0)  # every step
        sim.run(output=d / f"{variant}.h5")
        refs[variant] = (sim, d / f"{variant}.h5", calls)
    return refs


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_resume_is_bit_identical(reference, tmp_path, variant):
    ref_sim, ref_out, ref_calls = reference[variant]
    out = tmp_path / "split.h5"
    first = sphillway.Simulation(make_case(variant))
    calls = []
    first.add_callback(lambda s: calls.append((s.time, s.step_count)), 0.005)
    first.add_callback(lambda s: calls.append(s.step_count), 0.0)
    first.run(until=0.03, output=out)  # between frames: the checkpoint at the end of the run
    ck = read_checkpoint(checkpoint_path(out))
    assert ck["time"] == first.time and ck["frames_written"] == 2
    assert ck["step_count"] == first.step_count and 0.03 <= first.time < 0.031
    del first
    sim = sphillway.Simulation.from_checkpoint(checkpoint_path(out))
    sim.add_callback(lambda s: calls.append((s.time, s.step_count)), 0.005)  # same schedule
    sim.add_callback(lambda s: calls.append(s.step_count), 0.0)
    sim.run(output=out)
    assert_same_frames(ref_out, out)
    assert_same_state(ref_sim, sim)
    assert calls == ref_calls
    assert read_checkpoint(checkpoint_path(out))["frames_written"] == 4
    assert len(ET.parse(xdmf_path(out)).getroot().findall("./Domain/Grid/Grid")) == 4


class Crash(Exception):
    pass


def test_resume_after_a_crash_from_a_periodic_checkpoint(reference, tmp_path):
    """A checkpoint every iteration (checkpoint_interval tiny); the run dies mid-way between
    frames; frames written after the checkpoint are rewritten on resume."""
    _, ref_out, _ = reference["verlet-repulsive"]
    out = tmp_path / "crash.h5"
    sim = sphillway.Simulation(make_case(checkpoint_interval=1e-9))

    def crash(s):
        if s.time >= 0.045:
            raise Crash

    sim.add_callback(crash, 0.0)
    with pytest.raises(Crash):
        sim.run(output=out)
    ck = read_checkpoint(checkpoint_path(out))
    assert 0.044 < ck["time"] < 0.045 and ck["frames_written"] == 3
    with h5py.File(out, "r") as f:
        assert len(f["frames"]) == 3
    resumed = sphillway.resume(out)
    assert resumed.time >= 0.06 - 1e-12
    assert_same_frames(ref_out, out)  # checkpoint cadence does not change the numbers


def test_resume_to_a_later_time_updates_the_case(reference, tmp_path):
    _, ref_out, _ = reference["verlet-repulsive"]
    out = tmp_path / "short.h5"
    sphillway.Simulation(make_case(t_end=0.04)).run(output=out)
    sim = sphillway.resume(out, until=0.06)
    assert sim.case.run["t_end"] == 0.06
    assert sphillway.Case.from_toml_text(sphillway.read_attrs(out)["case"]).run["t_end"] == 0.06
    assert_same_frames(ref_out, out)  # t_end only decides where to stop
    with pytest.raises(ValueError, match="before the checkpoint time"):
        sphillway.resume(out, until=0.01)


def test_checkpoint_of_another_run_is_refused(tmp_path):
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    case = make_case(t_end=0.02)
    sphillway.Simulation(case).run(output=a)
    sphillway.Simulation(case).run(output=b)
    with pytest.raises(ValueError, match="not the same run"):
        sphillway.resume(b, until=0.04, checkpoint=checkpoint_path(a))
    # a fresh run over an output file replaces its stale checkpoint
    sphillway.Simulation(case).run(output=a, overwrite=True)
    assert read_checkpoint(checkpoint_path(a))["run_id"] == sphillway.read_attrs(a)["run_id"]


def test_checkpoint_matches_only_its_own_case(tmp_path):
    out = tmp_path / "a.h5"
    case = make_case(t_end=0.02)
    ckpt = checkpoint_path(out)
    assert not checkpoint_matches(ckpt, case)  # no file
    sphillway.Simulation(case).run(output=out)
    assert checkpoint_matches(ckpt, case)
    assert checkpoint_matches(ckpt, sphillway.Case.from_toml_text(case.to_toml()))
    assert not checkpoint_matches(ckpt, make_case(t_end=0.04))
    assert not checkpoint_matches(ckpt, case.replace(physics={"cfl": 0.2}))
    # written before run.density_tolerance existed: its case, read with the default, matches
    with h5py.File(ckpt, "r+") as f:
        text = f.attrs["case"]
        text = text.decode() if isinstance(text, bytes) else str(text)
        assert "density_tolerance = 0.1\n" in text
        f.attrs["case"] = text.replace("density_tolerance = 0.1\n", "")
    assert checkpoint_matches(ckpt, case)
    assert not checkpoint_matches(ckpt, case.replace(run={"density_tolerance": 0.2}))
    with h5py.File(ckpt, "r+") as f:  # as a write cut off before its last attribute
        f.attrs["complete"] = False
    assert not checkpoint_matches(ckpt, case)


def test_blow_up_keeps_the_last_good_checkpoint(tmp_path):
    out = tmp_path / "diverge.h5"
    case = make_case(t_end=0.5, output_interval=0.01, checkpoint_interval=1e-9).replace(
        physics={"cfl": 1.0})  # too large a time step: the density ratio leaves [0.9, 1.1]
    sim = sphillway.Simulation(case)
    with pytest.raises(sphillway.SimulationError,
                       match=r"t = 0\.07\d* s, step \d+: density ratio rho/rho0 outside "
                             r"\[0\.9, 1\.1\] at \d+ particle\(s\), worst ids \["):
        sim.run(output=out)
    ck = read_checkpoint(checkpoint_path(out))
    assert 0.06 <= ck["time"] < sim.time
    good = sphillway.Simulation.from_checkpoint(checkpoint_path(out))
    good.check()  # the stored state passes the guard
    ratio = good.particles.rho / 1000.0
    assert ratio.min() >= 0.9 and ratio.max() <= 1.1
    with h5py.File(out, "r") as f:
        assert len(f["frames"]) == 7  # t = 0 ... 0.06
    # the CLI: exit code 2 and the guard's message on one line
    toml = tmp_path / "diverge.toml"
    toml.write_text(tomli_w.dumps(case.to_dict()))
    from sphillway.cli import main
    assert main(["run", str(toml), "-o", str(tmp_path / "cli.h5"), "-q"]) == 2


def test_checkpoint_interval_is_validated():
    assert make_case().run["checkpoint_interval"] == 600.0
    with pytest.raises(sphillway.CaseError, match=r"run\.checkpoint_interval.*\(0, inf\)"):
        make_case(checkpoint_interval=0.0)


# --- SIGKILL ---------------------------------------------------------------------------------

def _env():
    env = dict(os.environ)
    src = str(Path(sphillway.__file__).resolve().parents[1])  # this copy of the package
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _poll_checkpoint(path, proc, frames, timeout=90.0):
    """Wait until the checkpoint at ``path`` records at least ``frames`` frames (reading the
    checkpoint, not the output file: HDF5 locks a file open for writing)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.stderr.read()
        if path.exists():
            try:
                ck = read_checkpoint(path)
            except (OSError, ValueError, KeyError):
                ck = None  # replaced while being read: try again
            if ck and ck["frames_written"] >= frames:
                return ck
        time.sleep(0.05)
    raise AssertionError(f"no checkpoint with {frames} frames after {timeout} s")


def _sphillway(*args):
    subprocess.run([sys.executable, "-m", "sphillway", *map(str, args)], env=_env(),
                   check=True, capture_output=True, text=True)


def test_sigkill_leaves_a_readable_file_and_a_usable_checkpoint(tmp_path):
    """Every run here is its own interpreter, after one that fills Numba's disk cache: a loop
    compiled in the process can differ in the last bits from the same loop loaded from the
    cache (measured: 4e-11 m in x after 0.02 s), so bit-identity is between processes that
    both load it."""
    case = make_case(t_end=100.0, checkpoint_interval=0.3)
    toml = tmp_path / "long.toml"
    toml.write_text(tomli_w.dumps(case.to_dict()))
    warm = tmp_path / "warm.toml"
    warm.write_text(tomli_w.dumps(make_case(t_end=0.002, output_interval=0.001).to_dict()))
    _sphillway("run", warm, "-o", tmp_path / "warm.h5", "-q")
    out = tmp_path / "out.h5"
    proc = subprocess.Popen([sys.executable, "-m", "sphillway", "run", str(toml), "-o", str(out),
                             "-q"], env=_env(), stderr=subprocess.PIPE, text=True)
    try:
        _poll_checkpoint(checkpoint_path(out), proc, frames=2)
        time.sleep(0.2)  # let it get somewhere past the checkpoint
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    ck = read_checkpoint(checkpoint_path(out))
    with h5py.File(out, "r") as f:  # every flushed frame is there and readable
        names = sorted(f["frames"])
        assert names == [f"{i:06d}" for i in range(len(names))]
        assert len(names) >= ck["frames_written"] >= 2
        for n in names:
            g = f["frames"][n]
            assert {g[k][()].shape for k in g} == {(100,)}
            assert np.isfinite(g["rho"][()]).all()
    xgrids = ET.parse(xdmf_path(out)).getroot().findall("./Domain/Grid/Grid")
    assert len(names) - 1 <= len(xgrids) <= len(names)  # sidecar at most one frame behind
    until = round(ck["time"] + 0.03, 6)
    _sphillway("resume", out, "--until", until, "-q")
    last = sphillway.read_frame(out, -1)["time"]
    assert until - 0.02 < last < until + 1e-3
    ref_toml = tmp_path / "ref.toml"
    ref_toml.write_text(tomli_w.dumps(make_case(t_end=until).to_dict()))
    ref = tmp_path / "ref.h5"
    _sphillway("run", ref_toml, "-o", ref, "-q")
    assert_same_frames(ref, out)
