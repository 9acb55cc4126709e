"""The sphillway command on a tiny case: every verb runs, errors are one line, and a run is
reproducible bit for bit at a fixed thread count."""

import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest

import sphillway
from sphillway.cli import main

TINY = """
[case]
kind = "dam_break"
[geometry]
column_width = 0.1
column_height = 0.1
tank_length = 0.3
tank_height = 0.2
[particles]
dx = 0.01
[run]
t_end = 0.04
output_interval = 0.02
threads = 1
"""


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    case = d / "tiny.toml"
    case.write_text(TINY)
    out = d / "tiny.h5"
    assert main(["run", str(case), "-o", str(out), "-q"]) == 0
    return case, out


def test_run_writes_the_spec_layout(tiny):
    _, out = tiny
    with h5py.File(out, "r") as f:
        for key in ("sphillway_version", "case", "dx", "h", "c0", "rho0"):
            assert key in f.attrs
        frames = sorted(f["frames"])
        assert frames == ["000000", "000001", "000002"]
        g = f["frames"]["000002"]
        n = g["x"].shape[0]
        assert n == 100  # 10 x 10 fluid particles
        for name in ("x", "z", "u", "w", "rho", "p", "kind", "id"):
            assert g[name].shape == (n,)
        assert g.attrs["time"] == pytest.approx(0.04, abs=1e-3)
        assert np.array_equal(np.sort(g["id"][()]), np.arange(100))
        assert g.attrs["leaks"] == 0
    assert sphillway.Case.from_toml_text(sphillway.read_attrs(out)["case"]).kind == "dam_break"


def test_same_input_same_result(tiny, tmp_path):
    case, out = tiny
    out2 = tmp_path / "again.h5"
    assert main(["run", str(case), "-o", str(out2), "-q"]) == 0
    a, b = sphillway.read_frame(out, -1), sphillway.read_frame(out2, -1)
    for name in ("x", "z", "u", "w", "rho", "p"):
        assert np.array_equal(a[name], b[name])


def test_refuses_to_overwrite(tiny, capsys):
    case, out = tiny
    ckpt = out.with_suffix(".ckpt.h5").read_bytes()
    assert main(["run", str(case), "-o", str(out), "-q"]) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "exists" in err[0] and "--overwrite" in err[0]
    assert out.with_suffix(".ckpt.h5").read_bytes() == ckpt  # the refusal keeps its checkpoint


def test_run_writes_xdmf_and_checkpoint(tiny):
    _, out = tiny
    assert "tiny.h5:/frames/000002/rho" in out.with_suffix(".xdmf").read_text()
    with h5py.File(out.with_suffix(".ckpt.h5"), "r") as f:
        assert f.attrs["complete"] and f.attrs["frames_written"] == 3
        assert f.attrs["step_count"] == sphillway.read_frame(out, -1)["step"]


def test_resume(tiny, tmp_path, capsys):
    _, out = tiny
    copy = tmp_path / "tiny.h5"
    for suffix in (".h5", ".ckpt.h5"):
        shutil.copy(out.with_suffix(suffix), copy.with_suffix(suffix))
    assert main(["resume", str(copy), "--until", "0.08", "-q"]) == 0
    assert capsys.readouterr().err == ""
    with h5py.File(copy, "r") as f:
        assert sorted(f["frames"]) == [f"{i:06d}" for i in range(5)]
        assert f["frames"]["000004"].attrs["time"] == pytest.approx(0.08, abs=1e-3)
        with h5py.File(out, "r") as g:  # the first three frames are untouched
            assert np.array_equal(f["frames"]["000002"]["x"][()], g["frames"]["000002"]["x"][()])
    # at t_end already: nothing to do, success
    assert main(["resume", str(copy)]) == 0
    assert "nothing to do" in capsys.readouterr().err
    # no checkpoint: one line naming it
    copy.with_suffix(".ckpt.h5").unlink()
    assert main(["resume", str(copy), "--until", "0.1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no checkpoint" in err[0] and "tiny.ckpt.h5" in err[0]


def test_plot_animate(tiny, tmp_path, monkeypatch, capsys):
    _, out = tiny
    from PIL import Image

    monkeypatch.setattr(shutil, "which", lambda name: None)  # no ffmpeg: a GIF
    gif = tmp_path / "anim.gif"
    assert main(["plot", str(out), "--animate", "--field", "p", "--out", str(gif)]) == 0
    assert gif.read_bytes()[:6] == b"GIF89a"
    with Image.open(gif) as im:
        assert im.n_frames == 3  # one per saved frame
    assert main(["plot", str(out), "--animate", "--out", str(tmp_path / "a.mp4")]) == 2
    assert "needs ffmpeg" in capsys.readouterr().err
    from sphillway.plotting import animation_path
    assert animation_path(out).name == "tiny_speed.gif"
    monkeypatch.setattr(shutil, "which", lambda name: "/usr/bin/ffmpeg")
    assert animation_path(out, "p").name == "tiny_p.mp4"


def test_check_plot_analyze(tiny, tmp_path, capsys):
    case, out = tiny
    png = tmp_path / "check.png"
    assert main(["check", str(case), "--png", str(png)]) == 0
    assert "100 fluid particles" in capsys.readouterr().out
    assert png.read_bytes()[:4] == b"\x89PNG"
    frame_png = tmp_path / "frame.png"
    assert main(["plot", str(out), "--field", "p", "--png", str(frame_png)]) == 0
    assert frame_png.read_bytes()[:4] == b"\x89PNG"
    assert main(["analyze", str(out), "--out", str(tmp_path / "an")]) == 0
    assert (tmp_path / "an" / "analysis.json").exists()


def test_bad_case_is_one_line_without_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY.replace("dx = 0.01", "dx = -0.01"))
    proc = subprocess.run([sys.executable, "-m", "sphillway", "run", str(bad)],
                          capture_output=True, text=True)
    assert proc.returncode != 0
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "particles.dx" in lines[0] and "Traceback" not in proc.stderr
