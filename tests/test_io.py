"""Tests of rombench.io: snapshots.h5 round trip and refusals, atomic writes."""

from __future__ import annotations

import json
import os

import h5py
import numpy as np
import pytest

import rombench
from rombench import io as rio
from rombench.config import config_hash
from rombench.errors import ResultFileError
from rombench.io import (
    SnapshotError,
    Snapshots,
    atomic_write_text,
    read_arrays_h5,
    read_snapshots,
    write_arrays_h5,
    write_snapshots,
)
from rombench.io import files as files_module
from rombench.io import snapshots as snapshots_module

N_POINTS = 7
N_SNAP = 5
CONFIG = {"mesh": {"h_mm": 2.0}, "pressures_kpa": [25.0, 50.0], "methods": ["pod", "grom"]}


def snapshot_kwargs(seed: int = 0) -> dict:
    """Small random snapshot data: a 3-vector field and a scalar field on 7 points."""
    rng = np.random.default_rng(seed)
    return {
        "fields": {
            "displacement": rng.normal(size=(N_SNAP, 3 * N_POINTS)),
            "pressure": rng.normal(size=(N_SNAP, N_POINTS)),
        },
        "components": {"displacement": 3, "pressure": 1},
        "params": rng.uniform(0, 90, size=(N_SNAP, 4)),
        "param_names": ["beta_d", "beta_m", "beta_p", "pressure_kpa"],
        "run": np.array([0, 0, 1, 1, 2]),
        "mesh_points": rng.uniform(size=(N_POINTS, 3)),
        "mesh_cells": np.array([[0, 1, 2, 3], [3, 4, 5, 6]]),
        "cell_type": "tetra",
        "scene": "torn_spheroid",
        "config": CONFIG,
        "units": {"displacement": "mm", "pressure_kpa": "kPa"},
        "time": np.linspace(0.0, 1.0, N_SNAP),
        "extra": {
            "newton/iterations": np.array([3, 4, 4, 5, 6]),
            "newton/residuals": rng.uniform(size=(N_SNAP, 6)),
            "converged": np.ones(N_SNAP, dtype=bool),
        },
    }


@pytest.fixture
def snap_file(tmp_path):
    path = tmp_path / "fom" / "snapshots.h5"
    write_snapshots(path, Snapshots(**snapshot_kwargs()))
    return path


def test_round_trip(snap_file):
    data = snapshot_kwargs()
    snaps = read_snapshots(snap_file, expect_config_hash=config_hash(CONFIG))
    for name, values in data["fields"].items():
        np.testing.assert_array_equal(snaps.fields[name], values)
        assert snaps.fields[name].dtype == np.float64
    assert snaps.components == {"displacement": 3, "pressure": 1}
    np.testing.assert_array_equal(snaps.params, data["params"])
    assert snaps.param_names == data["param_names"]
    np.testing.assert_array_equal(snaps.run, data["run"])
    np.testing.assert_array_equal(snaps.mesh_points, data["mesh_points"])
    np.testing.assert_array_equal(snaps.mesh_cells, data["mesh_cells"])
    np.testing.assert_array_equal(snaps.time, data["time"])
    assert snaps.cell_type == "tetra"
    assert snaps.scene == "torn_spheroid"
    assert snaps.config == CONFIG
    assert snaps.units == data["units"]
    assert snaps.config_hash == config_hash(CONFIG)
    assert snaps.rombench_version == rombench.__version__
    assert snaps.created.endswith("+00:00")
    assert set(snaps.extra) == {"newton/iterations", "newton/residuals", "converged"}
    np.testing.assert_array_equal(
        snaps.extra["newton/residuals"], data["extra"]["newton/residuals"]
    )
    assert snaps.extra["converged"].dtype == bool
    assert snaps.n_snapshots == N_SNAP and snaps.n_points == N_POINTS


def test_vector_field_is_node_major(snap_file):
    """Values (x0, y0, z0, x1, ...) reshape to (n_snapshots, n_points, 3) point by point."""
    data = snapshot_kwargs()
    nodal = read_snapshots(snap_file).nodal("displacement")
    assert nodal.shape == (N_SNAP, N_POINTS, 3)
    flat = data["fields"]["displacement"]
    assert nodal[2, 4, 1] == flat[2, 3 * 4 + 1]


def test_file_layout_matches_design(snap_file):
    with h5py.File(snap_file) as h5:
        assert h5["fields/displacement"].attrs["components"] == 3
        assert list(h5["params"].attrs["names"].astype(str)) == [
            "beta_d",
            "beta_m",
            "beta_p",
            "pressure_kpa",
        ]
        assert h5["mesh/cells"].attrs["cell_type"] == "tetra"
        assert h5["run"].dtype.kind == "i"
        assert json.loads(h5.attrs["config"]) == CONFIG
        assert json.loads(h5.attrs["units"])["displacement"] == "mm"
        for key in ("scene", "config_hash", "rombench_version", "created"):
            assert key in h5.attrs


def test_time_is_optional(tmp_path):
    kwargs = snapshot_kwargs()
    kwargs["time"] = None
    kwargs["extra"] = None
    path = write_snapshots(tmp_path / "s.h5", Snapshots(**kwargs))
    snaps = read_snapshots(path)
    assert snaps.time is None and snaps.extra == {}


def test_nan_refused_on_write(tmp_path):
    kwargs = snapshot_kwargs()
    kwargs["fields"]["displacement"][3, 10] = np.nan
    path = tmp_path / "s.h5"
    with pytest.raises(SnapshotError) as info:
        write_snapshots(path, Snapshots(**kwargs))
    message = str(info.value)
    assert "/fields/displacement" in message and "(3, 10)" in message and str(path) in message
    assert not path.exists()
    assert list(tmp_path.iterdir()) == [], "no temporary file left behind"


@pytest.mark.parametrize("target", ["params", "time", "mesh_points", "extra"])
def test_inf_refused_on_write_in_any_array(tmp_path, target):
    kwargs = snapshot_kwargs()
    if target == "extra":
        kwargs["extra"]["newton/residuals"][1, 2] = np.inf
        expected = "/extra/newton/residuals"
    else:
        kwargs[target].flat[1] = np.inf
        expected = {"params": "/params", "time": "/time", "mesh_points": "/mesh/points"}[target]
    with pytest.raises(SnapshotError, match=expected):
        write_snapshots(tmp_path / "s.h5", Snapshots(**kwargs))


def test_nan_refused_on_read_after_tampering(snap_file):
    with h5py.File(snap_file, "r+") as h5:
        h5["fields/pressure"][2, 5] = np.nan
    with pytest.raises(SnapshotError) as info:
        read_snapshots(snap_file)
    message = str(info.value)
    assert str(snap_file) in message and "/fields/pressure" in message and "(2, 5)" in message


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        (
            lambda k: k["fields"].update(pressure=np.zeros((N_SNAP, N_POINTS + 1))),
            "/fields/pressure",
        ),
        (
            lambda k: k["fields"].update(displacement=np.zeros((N_SNAP, 3 * N_POINTS - 1))),
            "n_points * components",
        ),
        (lambda k: k["fields"].update(pressure=np.zeros((N_SNAP - 1, N_POINTS))), "snapshots"),
        (lambda k: k.update(params=np.zeros((N_SNAP + 1, 4))), "/params"),
        (lambda k: k.update(param_names=["a", "b", "c"]), "/params names"),
        (lambda k: k.update(run=np.zeros(N_SNAP - 1, dtype=int)), "/run"),
        (lambda k: k.update(run=np.full(N_SNAP, 0.5)), "/run"),
        (lambda k: k.update(time=np.zeros(N_SNAP + 2)), "/time"),
        (lambda k: k.update(mesh_cells=np.array([[0, 1, 2, 7]])), "/mesh/cells"),
        (lambda k: k.update(cell_type="hexahedron20"), "hexahedron20 cells have 20 nodes"),
        (lambda k: k.update(components={"displacement": 3}), "components"),
        (lambda k: k["fields"].update(pressure=np.zeros(N_SNAP)), "expected 2-D"),
    ],
)
def test_wrong_shape_refused_on_write(tmp_path, change, fragment):
    kwargs = snapshot_kwargs()
    change(kwargs)
    path = tmp_path / "s.h5"
    with pytest.raises(SnapshotError, match=fragment.replace("*", r"\*")):
        write_snapshots(path, Snapshots(**kwargs))
    assert not path.exists()


def test_wrong_shape_refused_on_read(snap_file):
    with h5py.File(snap_file, "r+") as h5:
        del h5["run"]
        h5["run"] = np.arange(N_SNAP + 1)
    with pytest.raises(SnapshotError, match="'/run': 6 entries, expected n_snapshots = 5"):
        read_snapshots(snap_file)


def test_missing_dataset_and_attribute_refused(snap_file, tmp_path):
    with h5py.File(snap_file, "r+") as h5:
        del h5["mesh/points"]
    with pytest.raises(SnapshotError, match="missing dataset '/mesh/points'"):
        read_snapshots(snap_file)
    other = write_snapshots(tmp_path / "other.h5", Snapshots(**snapshot_kwargs()))
    with h5py.File(other, "r+") as h5:
        del h5["fields/displacement"].attrs["components"]
    with pytest.raises(SnapshotError, match="missing attribute 'components'"):
        read_snapshots(other)


def test_missing_and_non_hdf5_file_refused(tmp_path):
    with pytest.raises(SnapshotError, match="does not exist"):
        read_snapshots(tmp_path / "nothing.h5")
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"not hdf5 at all")
    with pytest.raises(SnapshotError, match="not an HDF5 file"):
        read_snapshots(junk)


def test_config_hash_mismatch_refused(snap_file):
    other = dict(CONFIG, pressures_kpa=[25.0, 50.0, 75.0])
    with pytest.raises(SnapshotError, match="written for another config"):
        read_snapshots(snap_file, expect_config_hash=config_hash(other))


def test_edited_config_attribute_refused(snap_file):
    with h5py.File(snap_file, "r+") as h5:
        h5.attrs["config"] = json.dumps(dict(CONFIG, mesh={"h_mm": 1.0}))
    with pytest.raises(SnapshotError, match="does not match the stored config_hash"):
        read_snapshots(snap_file)


def test_crash_mid_write_leaves_no_file(tmp_path, monkeypatch):
    """An exception after some datasets are written leaves nothing at the final path."""
    calls = []
    original = snapshots_module._write_dataset

    def failing(h5, name, data, **attrs):
        calls.append(name)
        if len(calls) == 3:
            raise RuntimeError("simulated crash")
        original(h5, name, data, **attrs)

    monkeypatch.setattr(snapshots_module, "_write_dataset", failing)
    path = tmp_path / "out" / "snapshots.h5"
    with pytest.raises(RuntimeError, match="simulated crash"):
        write_snapshots(path, Snapshots(**snapshot_kwargs()))
    assert len(calls) == 3
    assert not path.exists()
    assert list(path.parent.iterdir()) == [], "temporary file removed"


def test_crash_mid_overwrite_keeps_old_file(snap_file, monkeypatch):
    def failing(*args, **kwargs):
        raise RuntimeError("simulated crash")

    monkeypatch.setattr(snapshots_module, "_write_dataset", failing)
    with pytest.raises(RuntimeError):
        write_snapshots(snap_file, Snapshots(**snapshot_kwargs(seed=1)))
    monkeypatch.undo()
    snaps = read_snapshots(snap_file)
    np.testing.assert_array_equal(snaps.params, snapshot_kwargs(seed=0)["params"])
    assert sorted(p.name for p in snap_file.parent.iterdir()) == ["snapshots.h5"]


def test_written_file_mode_follows_umask(tmp_path):
    """mkstemp creates 0600 files; the final file gets the usual 0666 & ~umask."""
    old = os.umask(0o022)
    try:
        files_module._umask.cache_clear()
        path = write_arrays_h5(tmp_path / "m.h5", {"a": np.zeros(1)})
    finally:
        os.umask(old)
        files_module._umask.cache_clear()
    assert path.stat().st_mode & 0o777 == 0o644


def test_arrays_round_trip_nested_names(tmp_path):
    rng = np.random.default_rng(3)
    arrays = {
        "basis": rng.normal(size=(12, 4)),
        "singular_values": np.array([4.0, 2.0, 1.0, 0.5]),
        "fold/0/train": np.arange(10),
        "fold/1/train": np.arange(5, 15),
        "mask": np.array([True, False]),
        "scalar": np.float64(3.5),
    }
    attrs = {
        "centering": "mean",
        "n_modes": 4,
        "energy": 0.9999,
        "names": ["u", "v"],
        "flag": True,
        "weights": np.array([1.0, 2.0]),
    }
    path = write_arrays_h5(tmp_path / "pod" / "displacement_mean.h5", arrays, attrs)
    got, got_attrs = read_arrays_h5(path)
    assert set(got) == set(arrays)
    for name, value in arrays.items():
        np.testing.assert_array_equal(got[name], value)
    assert got_attrs["centering"] == "mean" and got_attrs["n_modes"] == 4
    assert got_attrs["energy"] == 0.9999 and got_attrs["names"] == ["u", "v"]
    assert got_attrs["flag"] is True
    np.testing.assert_array_equal(got_attrs["weights"], [1.0, 2.0])


def test_arrays_refuse_nan_bad_names_and_types(tmp_path):
    path = tmp_path / "x.h5"
    with pytest.raises(ResultFileError, match=r"'/a/b'.*index \(1,\)"):
        write_arrays_h5(path, {"a/b": np.array([0.0, np.nan])})
    with pytest.raises(ResultFileError, match="both a dataset and a group"):
        write_arrays_h5(path, {"a": np.zeros(2), "a/b": np.zeros(2)})
    with pytest.raises(ResultFileError, match="segment"):
        write_arrays_h5(path, {"a//b": np.zeros(2)})
    with pytest.raises(ResultFileError, match="dtype"):
        write_arrays_h5(path, {"s": np.array(["x", "y"])})
    with pytest.raises(ResultFileError, match="attribute 'meta'.*json.dumps"):
        write_arrays_h5(path, {"a": np.zeros(2)}, {"meta": {"k": 1}})
    with pytest.raises(ResultFileError, match="attribute 'tol'.*non-finite"):
        write_arrays_h5(path, {"a": np.zeros(2)}, {"tol": float("nan")})
    assert not path.exists()


def test_arrays_nan_refused_on_read(tmp_path):
    path = write_arrays_h5(tmp_path / "x.h5", {"g/a": np.zeros((2, 3))})
    with h5py.File(path, "r+") as h5:
        h5["g/a"][1, 2] = np.inf
    with pytest.raises(ResultFileError, match=r"x\.h5.*'/g/a'.*\(1, 2\)"):
        read_arrays_h5(path)


def test_arrays_nan_only_where_declared(tmp_path):
    corr = np.array([0.9, np.nan, 0.5])
    path = write_arrays_h5(
        tmp_path / "x.h5", {"m/corr": corr, "t": np.ones(3)}, may_be_nan=("corr",)
    )
    arrays, _ = read_arrays_h5(path, may_be_nan=("corr",))
    np.testing.assert_array_equal(arrays["m/corr"], corr)
    with pytest.raises(ResultFileError, match="'/m/corr'"):
        read_arrays_h5(path)  # undeclared on read: refused
    with pytest.raises(ResultFileError, match="'/t'"):
        write_arrays_h5(tmp_path / "y.h5", {"t": corr}, may_be_nan=("corr",))
    with pytest.raises(ResultFileError, match="'/m/corr'.*inf"):
        write_arrays_h5(tmp_path / "z.h5", {"m/corr": np.array([np.inf])}, may_be_nan=("corr",))


def test_atomic_write_text(tmp_path, monkeypatch):
    path = tmp_path / "tables" / "t.csv"
    atomic_write_text(path, "a,b\n1,2\n")
    assert path.read_text() == "a,b\n1,2\n"

    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(files_module.os, "replace", boom)
    with pytest.raises(OSError, match="disk full"):
        atomic_write_text(path, "half")
    assert path.read_text() == "a,b\n1,2\n"
    assert [p.name for p in path.parent.iterdir()] == ["t.csv"]


def test_vtu_round_trip_and_refusals(tmp_path):
    import meshio

    points = np.array(
        [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],
        dtype=float,
    )
    cells = np.arange(8)[None]
    u = np.arange(24, dtype=float).reshape(8, 3)
    path = rio.write_vtu(tmp_path / "a.vtu", points, cells, "hexahedron", {"u": u, "e": u[:, 0]})
    mesh = meshio.read(path)
    np.testing.assert_array_equal(mesh.points, points)
    np.testing.assert_array_equal(mesh.cells_dict["hexahedron"], cells)
    np.testing.assert_array_equal(mesh.point_data["u"], u)
    bad = u.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ResultFileError, match="u"):
        rio.write_vtu(tmp_path / "b.vtu", points, cells, "hexahedron", {"u": bad})
    with pytest.raises(ResultFileError, match="has 7 rows"):
        rio.write_vtu(tmp_path / "c.vtu", points, cells, "hexahedron", {"u": u[:7]})
    assert not (tmp_path / "b.vtu").exists() and not (tmp_path / "c.vtu").exists()


def test_paraview_series_keeps_each_cell_field_on_its_own_cell(tmp_path):
    """The quads rebuilt from cell centres sit on those centres (in any order) and the
    VTU series reads back as written, with its times in the .pvd."""
    import xml.etree.ElementTree as ET

    import meshio

    from rombench.report.fluid import grid_quads, write_paraview_series

    x, y = np.meshgrid(np.linspace(0.05, 0.95, 10), np.linspace(0.1, 0.5, 3))
    centres = np.column_stack([x.ravel(), y.ravel()])[np.random.default_rng(0).permutation(30)]
    corners, quads = grid_quads(centres)
    assert np.allclose(corners[quads].mean(axis=1), centres, atol=1e-15)
    pressure = [centres[:, 0] + 10 * centres[:, 1], -centres[:, 0]]
    pvd = write_paraview_series(
        tmp_path / "p.pvd", centres, [0.1, 0.2], [{"pressure": p} for p in pressure]
    )
    entries = ET.parse(pvd).getroot().findall("./Collection/DataSet")
    assert [float(e.get("timestep")) for e in entries] == [0.1, 0.2]
    for e, p in zip(entries, pressure):
        mesh = meshio.read(tmp_path / e.get("file"))
        assert np.array_equal(mesh.cell_data["pressure"][0], p)
    with pytest.raises(ResultFileError, match="'pressure'"):
        write_paraview_series(
            tmp_path / "q.pvd", centres, [0.1], [{"pressure": np.full(30, np.nan)}]
        )


def test_shorter_series_leaves_no_files_of_the_longer_one(tmp_path):
    """Rewriting a series with fewer times removes the VTUs only the old one named; a
    series whose name extends this one's (``p_solid``) is left alone."""
    from rombench.report.fluid import write_paraview_series

    x, y = np.meshgrid(np.linspace(0.05, 0.95, 4), np.linspace(0.1, 0.5, 2))
    centres = np.column_stack([x.ravel(), y.ravel()])
    fields = [{"pressure": np.full(8, float(k))} for k in range(3)]
    write_paraview_series(tmp_path / "p_solid.pvd", centres, [0.1, 0.2, 0.3], fields)
    write_paraview_series(tmp_path / "p.pvd", centres, [0.1, 0.2, 0.3], fields)
    write_paraview_series(tmp_path / "p.pvd", centres, [0.1], fields[:1])
    assert sorted(f.name for f in tmp_path.glob("p_[0-9]*.vtu")) == ["p_0.vtu"]
    assert len(list(tmp_path.glob("p_solid_*.vtu"))) == 3
