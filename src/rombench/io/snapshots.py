"""The snapshots.h5 contract between a FOM and the methods: :class:`Snapshots`, its writer and its reader.

The writer is atomic and checks every array and shape before it touches the disk; the
reader applies the same checks and, given one, the expected config hash. Any problem is a
:class:`rombench.errors.SnapshotError` naming the file, the dataset and the reason.

``snapshots.h5`` layout (docs/design.md, section "snapshots.h5")::

    /fields/{name}   float64 (n_snapshots, n_values), attrs["components"]; node-major vectors
    /params          float64 (n_snapshots, n_params), attrs["names"]
    /time            float64 (n_snapshots,), only where it applies
    /run             int64 (n_snapshots,)
    /mesh/points     float64 (n_points, dim)
    /mesh/cells      int64 (n_cells, nodes_per_cell), attrs["cell_type"] (meshio name)
    /extra/...       scene-specific arrays (names may be nested with '/')
    /                attrs: scene, config (canonical JSON), config_hash, rombench_version,
                     git_commit (when known), created (ISO 8601, UTC), units (JSON)
"""

from __future__ import annotations

import datetime
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from rombench import __version__
from rombench.config import canonical_json, config_hash
from rombench.errors import ResultFileError, SnapshotError
from rombench.io.files import (
    _as_float_array,
    _as_int_array,
    _attr_value,
    _check_arrays,
    _check_name,
    _open_h5,
    _read_datasets,
    _require,
    _require_attr,
    _write_dataset,
    atomic_target,
    git_commit,
)

#: Nodes per cell of the meshio cell types we know; other types are not size-checked.
CELL_NODES = {
    "vertex": 1,
    "line": 2,
    "line3": 3,
    "triangle": 3,
    "triangle6": 6,
    "quad": 4,
    "quad8": 8,
    "quad9": 9,
    "tetra": 4,
    "tetra10": 10,
    "hexahedron": 8,
    "hexahedron20": 20,
    "hexahedron27": 27,
    "wedge": 6,
    "wedge15": 15,
    "pyramid": 5,
}


@dataclass(frozen=True)
class Snapshots:
    """Contents of a snapshots.h5 file (see the module docstring for the layout)."""

    fields: dict[str, np.ndarray]
    components: dict[str, int]
    params: np.ndarray
    param_names: list[str]
    run: np.ndarray
    mesh_points: np.ndarray
    mesh_cells: np.ndarray
    cell_type: str
    scene: str
    config: dict
    units: dict[str, str]
    time: np.ndarray | None = None
    extra: dict[str, np.ndarray] = field(default_factory=dict)
    config_hash: str = ""
    rombench_version: str = ""
    git_commit: str | None = None
    created: str = ""

    @property
    def n_snapshots(self) -> int:
        """Number of snapshots (rows of every field)."""
        return int(self.params.shape[0])

    @property
    def n_points(self) -> int:
        """Number of mesh points that carry field values."""
        return int(self.mesh_points.shape[0])

    def nodal(self, name: str) -> np.ndarray:
        """Field ``name`` reshaped to (n_snapshots, n_points, components) (a view)."""
        values = self.fields[name]
        return values.reshape(values.shape[0], self.n_points, self.components[name])


def _check_snapshot_content(
    fields: Mapping[str, Any],
    components: Mapping[str, int],
    params: Any,
    param_names: list[str],
    run: Any,
    mesh_points: Any,
    mesh_cells: Any,
    cell_type: str,
    scene: str,
    units: Mapping[str, str],
    time: Any | None,
    extra: Mapping[str, Any] | None,
) -> dict[str, Any]:
    """Check the snapshot arrays for finiteness and consistent shapes; return them
    normalised (float64 / int64, contiguous). Raises SnapshotError naming the dataset."""
    if not isinstance(scene, str) or not scene:
        raise SnapshotError(f"scene: must be a non-empty string, got {scene!r}")
    if not isinstance(cell_type, str) or not cell_type:
        raise SnapshotError(f"/mesh/cells cell_type: must be a non-empty string, got {cell_type!r}")
    if not isinstance(units, Mapping) or not all(
        isinstance(k, str) and isinstance(v, str) for k, v in units.items()
    ):
        raise SnapshotError(f"units: must map names to unit strings, got {units!r}")
    if not fields:
        raise SnapshotError("/fields: at least one field is required")
    if set(fields) != set(components):
        raise SnapshotError(
            f"components: keys {sorted(components)} do not match fields {sorted(fields)}"
        )

    points = _as_float_array("/mesh/points", mesh_points, 2)
    n_points = points.shape[0]
    if n_points == 0 or not 1 <= points.shape[1] <= 3:
        raise SnapshotError(
            f"dataset '/mesh/points': expected (n_points, 1..3), got {points.shape}"
        )
    cells = _as_int_array("/mesh/cells", mesh_cells, 2)
    expected_nodes = CELL_NODES.get(cell_type)
    if expected_nodes is not None and cells.shape[1] != expected_nodes:
        raise SnapshotError(
            f"dataset '/mesh/cells': {cell_type} cells have {expected_nodes} nodes, "
            f"got shape {cells.shape}"
        )
    if cells.size and (cells.min() < 0 or cells.max() >= n_points):
        raise SnapshotError(
            f"dataset '/mesh/cells': indices must lie in [0, {n_points}), "
            f"got range [{cells.min()}, {cells.max()}]"
        )

    out_fields: dict[str, np.ndarray] = {}
    out_components: dict[str, int] = {}
    n_snapshots: int | None = None
    for name in sorted(fields):
        _check_name(name)
        values = _as_float_array(f"/fields/{name}", fields[name], 2)
        comps = components[name]
        if isinstance(comps, bool) or not isinstance(comps, (int, np.integer)) or comps < 1:
            raise SnapshotError(
                f"/fields/{name} components: expected an integer >= 1, got {comps!r}"
            )
        comps = int(comps)
        if values.shape[1] % comps or values.shape[1] != n_points * comps:
            raise SnapshotError(
                f"dataset '/fields/{name}': {values.shape[1]} values per snapshot, expected "
                f"n_points * components = {n_points} * {comps} = {n_points * comps}"
            )
        if n_snapshots is None:
            n_snapshots = values.shape[0]
        elif values.shape[0] != n_snapshots:
            raise SnapshotError(
                f"dataset '/fields/{name}': {values.shape[0]} snapshots, other fields have "
                f"{n_snapshots}"
            )
        out_fields[name] = values
        out_components[name] = comps
    assert n_snapshots is not None
    if n_snapshots == 0:
        raise SnapshotError("/fields: zero snapshots")

    params_arr = _as_float_array("/params", params, 2)
    if params_arr.shape[0] != n_snapshots:
        raise SnapshotError(
            f"dataset '/params': {params_arr.shape[0]} rows, expected n_snapshots = {n_snapshots}"
        )
    names = [str(n) for n in param_names]
    if len(names) != params_arr.shape[1] or len(set(names)) != len(names):
        raise SnapshotError(
            f"/params names: need {params_arr.shape[1]} distinct names, got {names}"
        )
    run_arr = _as_int_array("/run", run, 1)
    if run_arr.shape[0] != n_snapshots:
        raise SnapshotError(
            f"dataset '/run': {run_arr.shape[0]} entries, expected n_snapshots = {n_snapshots}"
        )
    time_arr = None
    if time is not None:
        time_arr = _as_float_array("/time", time, 1)
        if time_arr.shape[0] != n_snapshots:
            raise SnapshotError(
                f"dataset '/time': {time_arr.shape[0]} entries, expected n_snapshots = "
                f"{n_snapshots}"
            )
    out_extra = _check_arrays(extra or {}, prefix="/extra/")
    return {
        "fields": out_fields,
        "components": out_components,
        "params": params_arr,
        "param_names": names,
        "run": run_arr,
        "mesh_points": points,
        "mesh_cells": cells,
        "cell_type": cell_type,
        "scene": scene,
        "units": dict(units),
        "time": time_arr,
        "extra": out_extra,
    }


def write_snapshots(path: str | Path, snapshots: Snapshots) -> Path:
    """Check and atomically write ``snapshots`` as a snapshots.h5 file (layout in the module
    docstring).

    ``snapshots.config`` is the scene's (validated) config; it is stored as canonical JSON
    with its :func:`rombench.config.config_hash`, which :func:`read_snapshots` can check
    against. The provenance fields (``config_hash``, ``rombench_version``, ``git_commit``,
    ``created``) are the writer's, whatever ``snapshots`` holds. Raises SnapshotError
    (nothing written) on a non-finite value or inconsistent shapes.
    """
    path = Path(path)
    s = snapshots
    config = s.config
    try:
        data = _check_snapshot_content(
            s.fields,
            s.components,
            s.params,
            s.param_names,
            s.run,
            s.mesh_points,
            s.mesh_cells,
            s.cell_type,
            s.scene,
            s.units,
            s.time,
            s.extra,
        )
        config_json = canonical_json(config)
    except ResultFileError as exc:
        raise SnapshotError(f"{path}: {exc}") from None
    except (TypeError, ValueError) as exc:
        raise SnapshotError(f"{path}: config cannot be stored as canonical JSON ({exc})") from None
    str_dtype = h5py.string_dtype()
    with atomic_target(path) as tmp, h5py.File(tmp, "w") as h5:
        for name, values in data["fields"].items():
            _write_dataset(h5, f"fields/{name}", values, components=data["components"][name])
        _write_dataset(
            h5,
            "params",
            data["params"],
            names=np.array(data["param_names"], dtype=str_dtype),
        )
        if data["time"] is not None:
            _write_dataset(h5, "time", data["time"])
        _write_dataset(h5, "run", data["run"])
        _write_dataset(h5, "mesh/points", data["mesh_points"])
        _write_dataset(h5, "mesh/cells", data["mesh_cells"], cell_type=data["cell_type"])
        for name, values in data["extra"].items():
            _write_dataset(h5, f"extra/{name}", values)
        h5.attrs["scene"] = data["scene"]
        h5.attrs["config"] = config_json
        h5.attrs["config_hash"] = config_hash(config)
        h5.attrs["rombench_version"] = __version__
        commit = git_commit()
        if commit is not None:
            h5.attrs["git_commit"] = commit
        h5.attrs["created"] = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
        h5.attrs["units"] = json.dumps(data["units"], sort_keys=True)
    return path


def read_snapshots(path: str | Path, expect_config_hash: str | None = None) -> Snapshots:
    """Read and check a snapshots.h5 file.

    Refuses (SnapshotError naming the file and the reason) a missing file, a missing
    dataset or attribute, a non-finite value, inconsistent shapes, a stored config that
    does not match its stored hash, and, if ``expect_config_hash`` is given, a file written
    for another config.
    """
    path = Path(path)
    try:
        with _open_h5(path) as h5:
            if (
                "fields" not in h5
                or not isinstance(h5["fields"], h5py.Group)
                or not len(h5["fields"])
            ):
                raise SnapshotError("missing group '/fields' (or it holds no field)")
            fields = {}
            components = {}
            for name in h5["fields"]:
                dset = _require(h5, f"fields/{name}")
                fields[name] = dset[()]
                components[name] = _require_attr(dset, "components", f"/fields/{name}")
            params_ds = _require(h5, "params")
            param_names = _require_attr(params_ds, "names", "/params")
            cells_ds = _require(h5, "mesh/cells")
            raw = {
                "params": params_ds[()],
                "param_names": param_names if isinstance(param_names, list) else [param_names],
                "run": _require(h5, "run")[()],
                "mesh_points": _require(h5, "mesh/points")[()],
                "mesh_cells": cells_ds[()],
                "cell_type": _require_attr(cells_ds, "cell_type", "/mesh/cells"),
                "time": h5["time"][()] if "time" in h5 else None,
                "extra": _read_datasets(h5["extra"]) if "extra" in h5 else {},
            }
            meta = {
                key: _require_attr(h5, key, "/")
                for key in (
                    "scene",
                    "config",
                    "config_hash",
                    "units",
                    "rombench_version",
                    "created",
                )
            }
            commit = _attr_value(h5.attrs["git_commit"]) if "git_commit" in h5.attrs else None
        data = _check_snapshot_content(
            fields,
            components,
            raw["params"],
            raw["param_names"],
            raw["run"],
            raw["mesh_points"],
            raw["mesh_cells"],
            raw["cell_type"],
            meta["scene"],
            json.loads(meta["units"]),
            raw["time"],
            raw["extra"],
        )
        config = json.loads(meta["config"])
        stored_hash = meta["config_hash"]
        if config_hash(config) != stored_hash:
            raise SnapshotError(
                "stored config does not match the stored config_hash (file edited?)"
            )
        if expect_config_hash is not None and stored_hash != expect_config_hash:
            raise SnapshotError(
                f"config_hash {stored_hash[:12]}... does not match the expected "
                f"{expect_config_hash[:12]}...: the file was written for another config; "
                "rerun the stage that writes it"
            )
    except ResultFileError as exc:
        message = str(exc)
        raise SnapshotError(
            message if message.startswith(str(path)) else f"{path}: {message}"
        ) from None
    except (json.JSONDecodeError, KeyError, OSError) as exc:
        raise SnapshotError(f"{path}: unreadable content ({exc})") from None
    return Snapshots(
        **data,
        config=config,
        config_hash=stored_hash,
        rombench_version=str(meta["rombench_version"]),
        git_commit=commit,
        created=str(meta["created"]),
    )
