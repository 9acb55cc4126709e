"""Sweeps on dask.distributed (issue 8): a two-task sweep of tiny still tanks completes and
writes its summary; a task whose worker is killed is the only one a second sweep runs; sweep
files are checked before any cluster starts.

The tiny tasks run one at a time (one worker): the development machines have 2 cores shared
with long runs.  Each test starts its own LocalCluster (a few seconds)."""

import csv
import json
import os
import signal
import threading
import time

import h5py
import numpy as np
import pytest

from sphillway.cli import main
from sphillway.open_boundaries import head_from_discharge
from sphillway.sweep import (SweepError, default_workers, load_sweep, run_sweep,
                             sweep_from_dict, thesis_tasks)

TANK = """
[[sweep.task]]
name = "{name}"
[sweep.task.case]
case = {{ kind = "still_tank" }}
geometry = {{ length = 0.3, depth = 0.15, height = 0.25 }}
particles = {{ dx = 0.015 }}
physics = {{ viscosity = "artificial", alpha = 0.3 }}
run = {{ t_end = {t_end}, output_interval = {interval}{run_extra} }}
"""


def _sweep_file(d, tasks, **extra):
    head = (f"[sweep]\nname = \"tiny\"\nout_dir = \"{d / 'tiny'}\"\nn_workers = 1\n"
            "allowed_failures = 0\n")
    head += "".join(f"{k} = {v!r}\n".replace("'", '"') for k, v in extra.items())
    path = d / "tiny.toml"
    path.write_text(head + "".join(TANK.format(**{"run_extra": "", **t}) for t in tasks))
    return path


def _summary(path):
    with open(path) as fh:
        return {r["task"]: r for r in csv.DictReader(fh)}


def test_two_task_sweep_writes_outputs_and_summary(tmp_path):
    path = _sweep_file(tmp_path, [dict(name="a", t_end=0.1, interval=0.05),
                                  dict(name="b", t_end=0.15, interval=0.05)])
    assert main(["sweep", str(path), "-q"]) == 0
    out = tmp_path / "tiny"
    rows = _summary(out / "summary.csv")
    assert sorted(rows) == ["a", "b"]
    for name, t_end in (("a", 0.1), ("b", 0.15)):
        assert rows[name]["status"] == "done"
        assert float(rows[name]["t_reached"]) == pytest.approx(t_end, abs=2e-3)
        res = json.loads((out / f"{name}.json").read_text())
        assert res["status"] == "done" and res["threads"] == 1
        assert res["analysis"]["analysis_kind"] == "tank"
        assert (out / f"{name}.h5").is_file()
        assert not (out / f"{name}.running").exists()
    # everything finished: a second call skips both and starts no cluster
    t0 = time.perf_counter()
    assert main(["sweep", str(path), "-q"]) == 0
    assert time.perf_counter() - t0 < 5.0
    # --reanalyse: the analysis again from the HDF5 files, the same numbers with the same code
    before = json.loads((out / "a.json").read_text())
    (out / "b.h5").rename(out / "b.h5.away")  # a task without its file is left alone
    assert main(["sweep", str(path), "-q", "--reanalyse"]) == 0
    after = json.loads((out / "a.json").read_text())
    assert after["reanalysed"] > before["started"] and "reanalysed" not in json.loads(
        (out / "b.json").read_text())
    assert after["analysis"]["frames"] == before["analysis"]["frames"]
    assert after["analysis"]["times"] == before["analysis"]["times"]


def test_killed_worker_only_the_missing_task_reruns(tmp_path):
    # "slow" runs about 4 s on a 2-core machine; its worker is killed 0.2 s after it started
    path = _sweep_file(tmp_path, [dict(name="fast", t_end=0.05, interval=0.05),
                                  dict(name="slow", t_end=3.0, interval=0.5)])
    sweep = load_sweep(path)
    out = sweep.out_dir
    killed = {}

    def killer():
        deadline = time.time() + 120
        while time.time() < deadline:
            marker = out / "slow.running"
            if (out / "fast.json").exists() and marker.exists():
                try:
                    pid = json.loads(marker.read_text())["pid"]
                except (OSError, ValueError):
                    time.sleep(0.05)
                    continue
                time.sleep(0.2)  # well inside the run
                os.kill(pid, signal.SIGKILL)
                killed["pid"] = pid
                return
            time.sleep(0.05)

    th = threading.Thread(target=killer)
    th.start()
    first = run_sweep(sweep, progress=False)
    th.join()
    assert "pid" in killed
    assert first.ran == ["fast"] and list(first.lost) == ["slow"]
    assert first.states == {"fast": "done", "slow": "missing"}
    assert not (out / "slow.json").exists()
    assert _summary(out / "summary.csv")["slow"]["status"] == "lost"
    fast_mtime = (out / "fast.json").stat().st_mtime_ns
    fast_h5 = (out / "fast.h5").stat().st_mtime_ns

    second = run_sweep(load_sweep(path), progress=False)
    assert second.skipped == ["fast"] and second.ran == ["slow"] and not second.lost
    assert second.states == {"fast": "done", "slow": "done"}
    assert (out / "fast.json").stat().st_mtime_ns == fast_mtime  # not rerun
    assert (out / "fast.h5").stat().st_mtime_ns == fast_h5
    assert {r["status"] for r in _summary(out / "summary.csv").values()} == {"done"}


def _kill_after_checkpoint(path, marker, killed, deadline_s=120):
    """SIGKILL the worker named in ``marker`` as soon as the checkpoint ``path`` holds a
    state past t = 0 (the first one can be taken before the first step)."""
    deadline = time.time() + deadline_s
    while time.time() < deadline:
        if path.exists() and marker.exists():
            try:
                with h5py.File(path, "r") as f:
                    t = float(f.attrs["time"])
                pid = json.loads(marker.read_text())["pid"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.01)
                continue
            if t <= 0.0:
                time.sleep(0.01)
                continue
            os.kill(pid, signal.SIGKILL)
            killed["pid"] = pid
            return
        time.sleep(0.01)


def test_killed_task_continues_from_its_checkpoint(tmp_path):
    # "slow" (about 4 s) writes a checkpoint every 0.3 s of wall time; its worker is killed as
    # soon as one past t = 0 exists, and the next sweep goes on from it.  Reference: the same
    # task run without interruption, in another folder.
    task = dict(name="slow", t_end=3.0, interval=0.5, run_extra=", checkpoint_interval = 0.3")
    path = _sweep_file(tmp_path, [task])
    sweep = load_sweep(path)
    out = sweep.out_dir
    ckpt = out / "slow.ckpt.h5"
    killed = {}
    th = threading.Thread(target=_kill_after_checkpoint, args=(ckpt, out / "slow.running", killed))
    th.start()
    first = run_sweep(sweep, progress=False)
    th.join()
    assert "pid" in killed and first.states == {"slow": "missing"}
    with h5py.File(ckpt, "r") as f:
        t_ckpt = float(f.attrs["time"])
    assert 0.0 < t_ckpt < 3.0

    second = run_sweep(load_sweep(path), progress=False)
    assert second.ran == ["slow"] and second.states == {"slow": "done"}
    res = json.loads((out / "slow.json").read_text())
    assert res["run"]["resumed_from"] == pytest.approx(t_ckpt, abs=1e-12)
    assert res["run"]["t"] == pytest.approx(3.0, abs=2e-3)
    assert not ckpt.exists()  # removed once the task is done

    ref_dir = tmp_path / "ref"
    ref_dir.mkdir()
    ref = run_sweep(load_sweep(_sweep_file(ref_dir, [task])), progress=False)
    assert ref.states == {"slow": "done"}
    assert json.loads((ref_dir / "tiny" / "slow.json").read_text())["run"]["resumed_from"] is None
    with h5py.File(out / "slow.h5", "r") as a, h5py.File(ref_dir / "tiny" / "slow.h5", "r") as b:
        names = sorted(a["frames"])
        assert names == sorted(b["frames"]) and len(names) == 7  # t = 0, 0.5, ..., 3.0 once each
        for n in names:
            fa, fb = a["frames"][n], b["frames"][n]
            assert fa.attrs["time"] == pytest.approx(fb.attrs["time"], abs=1e-12)
            for field in ("x", "z", "u", "w", "p"):
                np.testing.assert_allclose(fa[field][()], fb[field][()], rtol=0, atol=1e-9)


def test_failed_task_is_skipped_unless_rerun_failed(tmp_path):
    path = _sweep_file(tmp_path, [dict(name="a", t_end=0.05, interval=0.05)])
    sweep = load_sweep(path)
    sweep.out_dir.mkdir()
    # a task that failed before (as run_task records a guard stop or an exception)
    (sweep.out_dir / "a.json").write_text(json.dumps({"task": "a", "status": "failed",
                                                      "message": "blow-up"}))
    res = run_sweep(sweep, progress=False)
    assert res.skipped == ["a"] and res.ran == [] and res.states == {"a": "failed"}
    assert main(["sweep", str(path), "-q"]) == 1  # not all done: non-zero exit
    res = run_sweep(sweep, progress=False, rerun_failed=True)
    assert res.ran == ["a"] and res.states == {"a": "done"}


def test_default_workers():
    assert default_workers(1, cores=2) == 2
    assert default_workers(2, cores=16) == 8
    assert default_workers(4, cores=2) == 1


@pytest.mark.parametrize("sweep, message", [
    ({"name": "x", "bogus": 1, "task": []}, "sweep.bogus is not a known key; allowed keys: name"),
    ({"name": "x", "threads_per_task": 0}, "sweep.threads_per_task = 0 is out of range"),
    ({"name": "x", "cases": ["G9-X"], "dx": 0.01, "t_end": 1.0,
      "discharges": "three_in_skimming_range"}, "'G9-X' is not a thesis case"),
    ({"name": "x", "cases": ["all"], "dx": 0.01, "t_end": 1.0, "discharges": "many"},
     "sweep.discharges = 'many' is not allowed"),
    ({"name": "x", "cases": ["G1-H09-2.0"], "dx": 0.01, "t_end": 1.0, "hc_over_hs": [0.9]},
     "is not skimming flow: the onset of skimming is h_c/h_s = 1.037 (chanson_2002)"),
    ({"name": "x", "cases": ["G1-H09-2.0"], "t_end": 1.0,
      "discharges": "three_in_skimming_range"}, "sweep.dx is required"),
    ({"name": "x", "cases": ["G1-H09-2.0"], "dx": 0.05, "t_end": 1.0,
      "discharges": "three_in_skimming_range"}, "particles.dx = 0.05 is too coarse"),
    ({"name": "x", "physics": {"kernel": "box"}, "task": [{"name": "a", "case_file": "c"}]},
     "sweep.physics.kernel = 'box' is not allowed"),
    ({"name": "x", "task": [{"name": "a", "case": {"case": {"kind": "still_tank"},
                                                   "particles": {"dx": 0.02},
                                                   "run": {"t_end": 0.1, "speed": 1}}}]},
     "run.speed is not a known key"),
    ({"name": "x", "task": [{"name": "a", "colour": 1}]},
     "sweep.task[0].colour is not a known key"),
    ({"name": "x"}, "the sweep has no task"),
])
def test_bad_sweep_files_name_the_key(sweep, message):
    with pytest.raises(SweepError) as exc:
        sweep_from_dict({"sweep": sweep})
    assert message in str(exc.value)


def test_thesis_tasks_three_discharges_in_the_skimming_range():
    tasks = thesis_tasks(["G1-H06-2.0", "G2-I075-3.0-3"], 0.01, 5.0)
    assert len(tasks) == 6
    ratios = [t["parameters"]["hc_over_hs_target"] for t in tasks]
    assert ratios == pytest.approx([2.0, 2.4, 2.8, 7.0, 8.0, 9.0])  # CSV min, mid, max
    for t in tasks:
        p = t["parameters"]
        assert p["hc_over_hs_target"] > max(p["skimming_onset"].values())
        assert t["case"]["geometry"]["inflow_control"] == "level"
        assert t["case"]["case"]["kind"] == f"thesis:{p['case_id']}"
        # q = sqrt(g h_c^3), h_c = (h_c/h_s) h_s
        assert p["q_target"] == pytest.approx((9.81 * (p["hc_over_hs_target"] * p["h_s"]) ** 3)
                                              ** 0.5, rel=1e-3)


def test_approach_factor_raises_the_reach_floor():
    """``approach_factor``: the reach floor at a whole dx about factor x level below the crest,
    the level from the critical-flow head over that lower weir; 0 keeps the flume floor."""
    dx = 0.01
    (flat,) = thesis_tasks(["G2-H05-2.0"], dx, 5.0, hc_over_hs=[6.5])
    (raised,) = thesis_tasks(["G2-H05-2.0"], dx, 5.0, hc_over_hs=[6.5], approach_factor=1.0)
    assert flat["parameters"]["reach_floor"] == flat["case"]["geometry"]["reach_floor"] == 0
    p = raised["parameters"]
    floor = raised["case"]["geometry"]["reach_floor"]
    assert floor == p["reach_floor"] and abs(floor / dx - round(floor / dx)) < 1e-9
    assert 0 <= (p["crest_height"] - floor) - flat["parameters"]["level"] < dx
    assert p["level"] == pytest.approx(1.05 * head_from_discharge(
        p["q_target"], p["crest_height"] - floor, 9.81), rel=1e-9)
    assert p["level"] < flat["parameters"]["level"]  # the approach velocity head counts
    # initial_flow reaches the case (and the record) only when asked for
    (moving,) = thesis_tasks(["G2-H05-2.0"], dx, 5.0, hc_over_hs=[6.5], initial_flow=True)
    assert moving["case"]["geometry"]["initial_flow"] is True
    assert moving["parameters"]["initial_flow"] and not flat["parameters"]["initial_flow"]
    assert flat["case"]["geometry"]["initial_flow"] is False


def test_example_sweeps_are_valid():
    from pathlib import Path

    d = Path(__file__).resolve().parents[1] / "examples" / "sweeps"
    night, fine = load_sweep(d / "thesis_night.toml"), load_sweep(d / "thesis_dx0005.toml")
    assert len(night.tasks) == len(fine.tasks) == 78
    assert night.settings["dx"] == 0.01 and fine.settings["dx"] == 0.005
    # XSPH off in every thesis task: with it a third of the tasks stop at dx = 0.01 m
    # (docs/study.md); δ-SPH Fourtakas as in the validation, free-slip walls (the base scheme
    # the design study was run with; the validation scheme adds the wall function)
    for t in night.tasks + fine.tasks:
        assert t["case"]["physics"]["xsph"] == 0.0
        assert t["case"]["physics"]["density_filter"] == "delta_fourtakas"
        assert t["case"]["physics"]["wall_function"] == "none"
    # the cavitation sweep: exactly the group-2 tasks of the night sweep, same cases
    cav = load_sweep(d / "thesis_cavitation.toml")
    group2 = {t["name"]: t["case"] for t in night.tasks if t["parameters"]["group"] == 2}
    assert len(cav.tasks) == len(group2) == 24
    assert {t["name"]: t["case"] for t in cav.tasks} == group2
    # the aeration sweep: exactly the group-1 tasks
    aer = load_sweep(d / "thesis_aeration.toml")
    group1 = {t["name"]: t["case"] for t in night.tasks if t["parameters"]["group"] == 1}
    assert len(aer.tasks) == len(group1) == 54
    assert {t["name"]: t["case"] for t in aer.tasks} == group1
