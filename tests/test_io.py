"""Output file (SPEC §6) and its XDMF sidecar: what is written is what the simulation held,
and the XDMF names existing datasets of the right length, type and time."""

import dataclasses
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

import sphillway
from sphillway.io import FRAME_FIELDS, xdmf_path

TINY = {
    "case": {"kind": "dam_break"},
    "geometry": {"column_width": 0.1, "column_height": 0.1, "tank_length": 0.3,
                 "tank_height": 0.2},
    "particles": {"dx": 0.01},
    "run": {"t_end": 0.04, "output_interval": 0.02, "threads": 1},
}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("io") / "tiny.h5"
    sim = sphillway.Simulation(sphillway.Case.from_dict(TINY))
    seen = []  # at each frame time, before the frame is written: the XDMF's grid count

    def before_frame(s):
        seen.append(len(ET.parse(xdmf_path(out)).getroot().findall("./Domain/Grid/Grid")))

    sim.add_callback(before_frame, TINY["run"]["output_interval"])
    sim.run(output=out)
    return sim, out, seen


def test_root_attributes_record_case_version_and_constants(run):
    sim, out, _ = run
    attrs = sphillway.read_attrs(out)
    assert attrs["sphillway_version"] == sphillway.__version__
    assert sphillway.Case.from_toml_text(attrs["case"]).to_dict() == sim.case.to_dict()
    assert "checkpoint_interval = 600.0" in attrs["case"]  # defaults filled in
    for f in dataclasses.fields(sim.constants):
        assert attrs[f.name] == getattr(sim.constants, f.name), f.name
    assert attrs["threads"] == 1 and len(attrs["run_id"]) == 32
    assert (attrs["sps_cs"], attrs["sps_ci"]) == (0.12, 0.0066)


def test_frames_round_trip(run):
    sim, out, _ = run
    with h5py.File(out, "r") as f:
        names = sorted(f["frames"])
        assert names == ["000000", "000001", "000002"]
        for i, name in enumerate(names):
            g = f["frames"][name]
            assert set(g) == set(FRAME_FIELDS)
            assert {g[k].shape for k in g} == {(100,)}
            assert 0.02 * i - 1e-12 <= g.attrs["time"] < 0.02 * i + 1e-3
            assert np.all(np.diff(g["id"][()]) > 0)  # id order
        last = f["frames"][names[-1]]
        assert last.attrs["step"] == sim.step_count and last.attrs["time"] == sim.time
        order = np.argsort(sim.particles.id)
        for k in FRAME_FIELDS:  # exactly the state the run ended with
            assert np.array_equal(last[k][()], sim.particles[k][order]), k
            assert last[k].dtype == sim.particles[k].dtype, k
        walls = f["walls"]
        assert np.array_equal(walls["x"][()], sim.walls.x)
        assert np.array_equal(walls["nz"][()], sim.walls.nz)
        assert {walls[k].shape for k in walls} == {(len(sim.walls),)}
    frame = sphillway.read_frame(out, -1)
    assert np.array_equal(frame["p"], sim.particles.p[order]) and frame["time"] == sim.time


_XDMF_TYPES = {("Float", "8"): np.float64, ("Int", "8"): np.int64, ("Char", "1"): np.int8}


def _check_items(elem, f, n):
    """Every DataItem under elem: an HDF reference to an existing 1-D dataset of length n and
    of the declared type; returns the dataset paths."""
    paths = []
    for item in elem.iter("DataItem"):
        assert item.get("Format") == "HDF" and item.get("Dimensions") == str(n)
        fname, path = item.text.strip().split(":", 1)
        assert fname == "tiny.h5"
        ds = f[path]
        assert ds.shape == (n,), path
        assert ds.dtype == _XDMF_TYPES[item.get("NumberType"), item.get("Precision")], path
        paths.append(path)
    return paths


def test_xdmf_names_existing_datasets(run):
    _, out, _ = run
    root = ET.parse(xdmf_path(out)).getroot()  # well-formed XML
    assert root.tag == "Xdmf" and root.get("Version") == "3.0"
    coll = root.find("./Domain/Grid[@CollectionType='Temporal']")
    grids = coll.findall("Grid")
    with h5py.File(out, "r") as f:
        names = sorted(f["frames"])
        assert len(grids) == len(names)
        for grid, name in zip(grids, names):
            g = f["frames"][name]
            n = g["x"].shape[0]
            assert float(grid.find("Time").get("Value")) == g.attrs["time"]
            topo = grid.find("Topology")
            assert topo.get("TopologyType") == "Polyvertex"
            assert topo.get("NumberOfElements") == str(n)
            geo = grid.find("Geometry")
            assert geo.get("GeometryType") == "X_Y"
            assert _check_items(geo, f, n) == [f"/frames/{name}/x", f"/frames/{name}/z"]
            attrs = {a.get("Name"): _check_items(a, f, n) for a in grid.findall("Attribute")}
            assert set(attrs) == set(g) - {"x", "z"}  # every other dataset of the frame
            assert all(p == [f"/frames/{name}/{a}"] for a, p in attrs.items())
        walls = root.find("./Domain/Grid[@Name='walls']")
        _check_items(walls, f, f["walls"]["x"].shape[0])


def test_xdmf_rewritten_after_every_frame(run):
    _, out, seen = run
    assert seen == [0, 1, 2]  # before frame k the sidecar listed the k frames so far
    assert not list(out.parent.glob("*.tmp"))  # atomic writes leave no temporary file
