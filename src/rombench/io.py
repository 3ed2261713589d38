"""File I/O of rombench: the snapshots.h5 contract, per-run HDF5 files, text outputs.

Every writer here is atomic: it writes to a temporary file in the target's folder and
renames it over the target with :func:`os.replace` only once the file is complete, so a
crash (or an exception) never leaves a valid-looking half file behind. Every array is
checked finite and every shape checked consistent *before* anything touches the disk, and
the readers apply the same checks, so a NaN or a truncated file fails loudly with the file,
the dataset and the reason in the message.

``snapshots.h5`` layout (DESIGN.md, section "snapshots.h5")::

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

import contextlib
import datetime
import json
import os
import re
import subprocess
import tempfile
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from rombench import __version__
from rombench.config import canonical_json, config_hash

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


class SnapshotError(ValueError):
    """A snapshot (or intermediate HDF5) file, or the arrays for one, is not valid."""


# --------------------------------------------------------------------------- helpers


@lru_cache(maxsize=1)
def git_commit() -> str | None:
    """The commit of the repository rombench is imported from, or None if not known."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    commit = out.stdout.strip()
    return commit if out.returncode == 0 and commit else None


@lru_cache(maxsize=1)
def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def _atomic_target(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it to ``path`` on success.

    On any exception the temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | Path, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (CSV, Markdown, LaTeX outputs)."""
    if not isinstance(text, str):
        raise TypeError(f"{path}: text must be str, got {type(text).__name__}")
    with _atomic_target(path) as tmp:
        tmp.write_text(text, encoding=encoding)
    return Path(path)


def _check_finite(name: str, array: np.ndarray, nan_ok: bool = False) -> None:
    """Raise SnapshotError naming ``name`` and the first non-finite index, if any
    (``nan_ok``: NaN is a value here, e.g. an undefined correlation; inf never is)."""
    if array.dtype.kind not in "fc":
        return
    bad = ~np.isfinite(array) & ~(np.isnan(array) if nan_ok else False)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        value = array[index]
        raise SnapshotError(f"dataset '{name}': non-finite value {value} at index {index}")


def _as_float_array(name: str, value: Any, ndim: int) -> np.ndarray:
    """``value`` as a C-contiguous float64 array of ``ndim`` dimensions, checked finite."""
    try:
        array = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise SnapshotError(f"dataset '{name}': not a numeric array ({exc})") from None
    if array.ndim != ndim:
        raise SnapshotError(f"dataset '{name}': expected {ndim}-D array, got shape {array.shape}")
    _check_finite(name, array)
    return array


def _as_int_array(name: str, value: Any, ndim: int) -> np.ndarray:
    """``value`` as an int64 array of ``ndim`` dimensions (integral floats accepted)."""
    array = np.asarray(value)
    if array.dtype.kind == "f":
        _check_finite(name, array)
        if not np.array_equal(array, np.round(array)):
            raise SnapshotError(f"dataset '{name}': expected integers, got non-integral values")
    elif array.dtype.kind not in "iub":
        raise SnapshotError(f"dataset '{name}': expected integers, got dtype {array.dtype}")
    if array.ndim != ndim:
        raise SnapshotError(f"dataset '{name}': expected {ndim}-D array, got shape {array.shape}")
    return np.ascontiguousarray(array, dtype=np.int64)


def _check_name(name: str) -> None:
    """An HDF5 dataset name: non-empty segments separated by '/', no leading '/'."""
    if not isinstance(name, str) or not name:
        raise SnapshotError(f"dataset name {name!r}: must be a non-empty string")
    parts = name.split("/")
    if any(p in ("", ".", "..") for p in parts):
        raise SnapshotError(f"dataset name {name!r}: empty, '.' or '..' segment (use 'group/name')")


def _check_no_prefix_clash(names: list[str], where: str) -> None:
    """Refuse names where one is the group of another ('a' and 'a/b')."""
    groups = {"/".join(n.split("/")[:i]) for n in names for i in range(1, n.count("/") + 1)}
    clash = sorted(set(names) & groups)
    if clash:
        raise SnapshotError(f"{where}: {clash[0]!r} is both a dataset and a group")


# --------------------------------------------------------------------------- snapshots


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


def _nan_ok(name: str, may_be_nan: Iterable[str]) -> bool:
    """Whether dataset ``name`` (``'group/name'``) may hold NaN: its last part is listed."""
    return name.rsplit("/", 1)[-1] in may_be_nan


def _check_arrays(arrays: Mapping[str, Any], prefix: str = "/",
                  may_be_nan: Iterable[str] = ()) -> dict[str, np.ndarray]:
    """Check generic named arrays (numeric or bool, finite, or NaN where ``may_be_nan``
    names them); return contiguous copies."""
    out: dict[str, np.ndarray] = {}
    for name, value in arrays.items():
        _check_name(name)
        array = np.asarray(value)
        if array.dtype.kind not in "biufc":
            raise SnapshotError(
                f"dataset '{prefix}{name}': only numeric or bool arrays are stored, "
                f"got dtype {array.dtype}"
            )
        _check_finite(f"{prefix}{name}", array, _nan_ok(name, may_be_nan))
        out[name] = np.ascontiguousarray(array)
    _check_no_prefix_clash(list(out), f"datasets under '{prefix}'")
    return out


def _write_dataset(h5: h5py.File, name: str, data: np.ndarray, **attrs: Any) -> None:
    """Create one dataset (parent groups as needed) with attributes."""
    dset = h5.create_dataset(name, data=data)
    for key, value in attrs.items():
        dset.attrs[key] = value


def write_snapshots(
    path: str | Path,
    fields: dict[str, np.ndarray],
    components: dict[str, int],
    params: np.ndarray,
    param_names: list[str],
    run: np.ndarray,
    mesh_points: np.ndarray,
    mesh_cells: np.ndarray,
    cell_type: str,
    scene: str,
    config: dict,
    units: dict[str, str],
    time: np.ndarray | None = None,
    extra: dict[str, np.ndarray] | None = None,
) -> Path:
    """Check and atomically write a snapshots.h5 file (layout in the module docstring).

    ``config`` is the scene's (validated) config; it is stored as canonical JSON with its
    :func:`rombench.config.config_hash`, which :func:`read_snapshots` can check against.
    Raises SnapshotError (nothing written) on a non-finite value or inconsistent shapes.
    """
    path = Path(path)
    try:
        data = _check_snapshot_content(
            fields,
            components,
            params,
            param_names,
            run,
            mesh_points,
            mesh_cells,
            cell_type,
            scene,
            units,
            time,
            extra,
        )
        config_json = canonical_json(config)
    except SnapshotError as exc:
        raise SnapshotError(f"{path}: {exc}") from None
    except (TypeError, ValueError) as exc:
        raise SnapshotError(f"{path}: config cannot be stored as canonical JSON ({exc})") from None
    str_dtype = h5py.string_dtype()
    with _atomic_target(path) as tmp, h5py.File(tmp, "w") as h5:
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


def _require(h5: h5py.File, name: str) -> h5py.Dataset:
    if name not in h5 or not isinstance(h5[name], h5py.Dataset):
        raise SnapshotError(f"missing dataset '/{name}'")
    return h5[name]


def _require_attr(obj: h5py.HLObject, key: str, where: str) -> Any:
    if key not in obj.attrs:
        raise SnapshotError(f"missing attribute '{key}' on '{where}'")
    return _attr_value(obj.attrs[key])


def _attr_value(value: Any) -> Any:
    """An HDF5 attribute as a plain Python value (str, int, float, list[str], ndarray)."""
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.ndarray) and value.dtype.kind in "OSU":
        return [v.decode("utf-8") if isinstance(v, bytes) else str(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _read_datasets(group: h5py.Group) -> dict[str, np.ndarray]:
    """All datasets below ``group``, keyed by their path relative to it."""
    out: dict[str, np.ndarray] = {}

    def visit(name: str, obj: Any) -> None:
        if isinstance(obj, h5py.Dataset):
            out[name] = obj[()]

    group.visititems(visit)
    return out


def _open_h5(path: Path) -> h5py.File:
    if not path.is_file():
        raise SnapshotError(f"{path}: file does not exist")
    if not h5py.is_hdf5(path):
        raise SnapshotError(f"{path}: not an HDF5 file (truncated or wrong format)")
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        raise SnapshotError(f"{path}: cannot open as HDF5 ({exc})") from None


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
    except SnapshotError as exc:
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


# --------------------------------------------------------------------------- generic arrays


def _check_attr(key: str, value: Any) -> Any:
    """An attribute value h5py stores faithfully: str, bool, int, float, numeric arrays,
    lists of str. Dicts must be JSON-encoded by the caller."""
    where = f"attribute {key!r}"
    if not isinstance(key, str) or not key:
        raise SnapshotError(f"attribute name {key!r}: must be a non-empty string")
    if isinstance(value, (str, bool, int, np.integer, np.bool_)):
        return value
    if isinstance(value, (float, np.floating)):
        if not np.isfinite(value):
            raise SnapshotError(f"{where}: non-finite value {value}")
        return value
    if isinstance(value, (list, tuple)) and value and all(isinstance(v, str) for v in value):
        return np.array(value, dtype=h5py.string_dtype())
    if isinstance(value, (list, tuple, np.ndarray)):
        array = np.asarray(value)
        if array.dtype.kind not in "biuf":
            raise SnapshotError(f"{where}: unsupported array dtype {array.dtype}")
        _check_finite(where, array)
        return array
    raise SnapshotError(
        f"{where}: unsupported type {type(value).__name__} (JSON-encode dicts with json.dumps)"
    )


def write_arrays_h5(
    path: str | Path, arrays: Mapping[str, np.ndarray], attrs: Mapping[str, Any] | None = None,
    may_be_nan: Iterable[str] = (),
) -> Path:
    """Atomically write named arrays (``'group/name'`` nests) and root attributes.

    Arrays must be numeric or bool and finite (NaN allowed in the datasets whose last name
    part is in ``may_be_nan``); raises SnapshotError before writing anything.
    """
    path = Path(path)
    try:
        data = _check_arrays(arrays, may_be_nan=may_be_nan)
        checked_attrs = {key: _check_attr(key, value) for key, value in (attrs or {}).items()}
    except SnapshotError as exc:
        raise SnapshotError(f"{path}: {exc}") from None
    with _atomic_target(path) as tmp, h5py.File(tmp, "w") as h5:
        for name, values in data.items():
            _write_dataset(h5, name, values)
        for key, value in checked_attrs.items():
            h5.attrs[key] = value
    return path


def read_arrays_h5(path: str | Path, may_be_nan: Iterable[str] = ()
                   ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read a file of :func:`write_arrays_h5`: ``(arrays by 'group/name', root attrs)``.

    Refuses a missing or non-HDF5 file and non-finite values (SnapshotError), NaN excepted
    in the datasets ``may_be_nan`` names (as for :func:`write_arrays_h5`).
    """
    path = Path(path)
    try:
        with _open_h5(path) as h5:
            arrays = _read_datasets(h5)
            attrs = {key: _attr_value(value) for key, value in h5.attrs.items()}
        for name, array in arrays.items():
            _check_finite(f"/{name}", np.asarray(array), _nan_ok(name, may_be_nan))
    except SnapshotError as exc:
        message = str(exc)
        raise SnapshotError(
            message if message.startswith(str(path)) else f"{path}: {message}"
        ) from None
    return arrays, attrs


def write_vtu(
    path: str | Path,
    points: np.ndarray,
    cells: np.ndarray,
    cell_type: str,
    point_data: Mapping[str, np.ndarray] | None = None,
    cell_data: Mapping[str, np.ndarray] | None = None,
) -> Path:
    """Atomically write an unstructured mesh with nodal and cell fields as VTU (ParaView,
    meshio).

    ``cells`` are in VTK node order (meshio's ``hexahedron20`` / ``hexahedron27`` etc.);
    every field has one row per point (per cell) and must be finite.
    """
    import meshio  # only the ParaView outputs need it

    path = Path(path)
    points = _as_float_array("points", points, 2)
    _check_finite("points", points)
    cells = np.asarray(cells)
    if points.shape[1] == 2:  # VTU points are 3-D
        points = np.column_stack([points, np.zeros(points.shape[0])])

    def checked(fields, rows: int, what: str) -> dict:
        out = {}
        for name, values in (fields or {}).items():
            values = np.asarray(values, dtype=float)
            if values.shape[0] != rows:
                raise SnapshotError(f"{path}: {what} field {name!r} has {values.shape[0]} "
                                    f"rows, the mesh {rows} {what}s")
            _check_finite(name, values)
            out[name] = values
        return out

    mesh = meshio.Mesh(points, [(cell_type, cells)],
                       point_data=checked(point_data, points.shape[0], "point"),
                       cell_data={k: [v] for k, v in
                                  checked(cell_data, cells.shape[0], "cell").items()})
    with _atomic_target(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu")
    return path


def write_pvd(path: str | Path, times, files) -> Path:
    """A ParaView collection (.pvd): the VTU ``files`` (beside ``path``) as a time series at
    ``times``; ParaView opens it with a time slider. Files ``<stem>_<k>.vtu`` beside it that
    the series does not name (left by an earlier, longer series of the same name) are
    removed, so the folder holds what the collection says."""
    path = Path(path)
    times = np.asarray(times, dtype=float)
    if times.shape != (len(files),) or not np.all(np.isfinite(times)):
        raise SnapshotError(f"{path}: {len(files)} files need as many finite times, got {times}")
    rows = "\n".join(f'    <DataSet timestep="{t!r}" part="0" file="{Path(f).name}"/>'
                     for t, f in zip(times.tolist(), files))
    out = atomic_write_text(path, '<?xml version="1.0"?>\n<VTKFile type="Collection" '
                            f'version="0.1">\n  <Collection>\n{rows}\n  </Collection>\n'
                            '</VTKFile>\n')
    named = {Path(f).name for f in files}
    member = re.compile(rf"{re.escape(path.stem)}_[0-9]+\.vtu")
    for stale in path.parent.glob(f"{path.stem}_*.vtu"):
        if member.fullmatch(stale.name) and stale.name not in named:
            stale.unlink()
    return out
