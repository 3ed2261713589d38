"""Atomic files and checked HDF5 arrays: the generic layer under every stored result.

Every writer here is atomic: it writes to a temporary file in the target's folder and
renames it over the target with :func:`os.replace` only once the file is complete, so a
crash (or an exception) never leaves a valid-looking half file behind. Every array is
checked finite and every name checked *before* anything touches the disk, and the readers
apply the same checks, so a NaN or a truncated file fails loudly with the file, the
dataset and the reason in the message (:class:`rombench.errors.ResultFileError`).
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import tempfile
from collections.abc import Iterable, Iterator, Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from rombench.errors import ResultFileError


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


def read_benchmark(path: str | Path) -> dict[str, float]:
    """The last measurement of a Snakemake ``benchmark:`` file (a TSV): wall and CPU
    seconds and peak resident memory in MB (NaN where Snakemake wrote ``-``)."""
    lines = Path(path).read_text().splitlines()
    if len(lines) < 2:
        raise ResultFileError(f"{path}: a benchmark file without a measurement")
    row = dict(zip(lines[0].split("\t"), lines[-1].split("\t"), strict=True))
    rss = row["max_rss"]
    return {
        "wall_s": float(row["s"]),
        "cpu_s": float(row["cpu_time"]),
        "max_rss_mb": float(rss) if rss != "-" else float("nan"),
    }


@lru_cache(maxsize=1)
def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_target(path: str | Path) -> Iterator[Path]:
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
    with atomic_target(path) as tmp:
        tmp.write_text(text, encoding=encoding)
    return Path(path)


def _check_finite(name: str, array: np.ndarray, nan_ok: bool = False) -> None:
    """Raise ResultFileError naming ``name`` and the first non-finite index, if any
    (``nan_ok``: NaN is a value here, e.g. an undefined correlation; inf never is)."""
    if array.dtype.kind not in "fc":
        return
    bad = ~np.isfinite(array) & ~(np.isnan(array) if nan_ok else False)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        value = array[index]
        raise ResultFileError(f"dataset '{name}': non-finite value {value} at index {index}")


def _as_float_array(name: str, value: Any, ndim: int) -> np.ndarray:
    """``value`` as a C-contiguous float64 array of ``ndim`` dimensions, checked finite."""
    try:
        array = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ResultFileError(f"dataset '{name}': not a numeric array ({exc})") from None
    if array.ndim != ndim:
        raise ResultFileError(f"dataset '{name}': expected {ndim}-D array, got shape {array.shape}")
    _check_finite(name, array)
    return array


def _as_int_array(name: str, value: Any, ndim: int) -> np.ndarray:
    """``value`` as an int64 array of ``ndim`` dimensions (integral floats accepted)."""
    array = np.asarray(value)
    if array.dtype.kind == "f":
        _check_finite(name, array)
        if not np.array_equal(array, np.round(array)):
            raise ResultFileError(f"dataset '{name}': expected integers, got non-integral values")
    elif array.dtype.kind not in "iub":
        raise ResultFileError(f"dataset '{name}': expected integers, got dtype {array.dtype}")
    if array.ndim != ndim:
        raise ResultFileError(f"dataset '{name}': expected {ndim}-D array, got shape {array.shape}")
    return np.ascontiguousarray(array, dtype=np.int64)


def _check_name(name: str) -> None:
    """An HDF5 dataset name: non-empty segments separated by '/', no leading '/'."""
    if not isinstance(name, str) or not name:
        raise ResultFileError(f"dataset name {name!r}: must be a non-empty string")
    parts = name.split("/")
    if any(p in ("", ".", "..") for p in parts):
        raise ResultFileError(
            f"dataset name {name!r}: empty, '.' or '..' segment (use 'group/name')"
        )


def _check_no_prefix_clash(names: list[str], where: str) -> None:
    """Refuse names where one is the group of another ('a' and 'a/b')."""
    groups = {"/".join(n.split("/")[:i]) for n in names for i in range(1, n.count("/") + 1)}
    clash = sorted(set(names) & groups)
    if clash:
        raise ResultFileError(f"{where}: {clash[0]!r} is both a dataset and a group")


def _nan_ok(name: str, may_be_nan: Iterable[str]) -> bool:
    """Whether dataset ``name`` (``'group/name'``) may hold NaN: its last part is listed."""
    return name.rsplit("/", 1)[-1] in may_be_nan


def _check_arrays(
    arrays: Mapping[str, Any], prefix: str = "/", may_be_nan: Iterable[str] = ()
) -> dict[str, np.ndarray]:
    """Check generic named arrays (numeric or bool, finite, or NaN where ``may_be_nan``
    names them); return contiguous copies."""
    out: dict[str, np.ndarray] = {}
    for name, value in arrays.items():
        _check_name(name)
        array = np.asarray(value)
        if array.dtype.kind not in "biufc":
            raise ResultFileError(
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


def _require(h5: h5py.File, name: str) -> h5py.Dataset:
    if name not in h5 or not isinstance(h5[name], h5py.Dataset):
        raise ResultFileError(f"missing dataset '/{name}'")
    return h5[name]


def _require_attr(obj: h5py.HLObject, key: str, where: str) -> Any:
    if key not in obj.attrs:
        raise ResultFileError(f"missing attribute '{key}' on '{where}'")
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
        raise ResultFileError(f"{path}: file does not exist")
    if not h5py.is_hdf5(path):
        raise ResultFileError(f"{path}: not an HDF5 file (truncated or wrong format)")
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        raise ResultFileError(f"{path}: cannot open as HDF5 ({exc})") from None


# --------------------------------------------------------------------------- generic arrays


def _check_attr(key: str, value: Any) -> Any:
    """An attribute value h5py stores faithfully: str, bool, int, float, numeric arrays,
    lists of str. Dicts must be JSON-encoded by the caller."""
    where = f"attribute {key!r}"
    if not isinstance(key, str) or not key:
        raise ResultFileError(f"attribute name {key!r}: must be a non-empty string")
    if isinstance(value, (str, bool, int, np.integer, np.bool_)):
        return value
    if isinstance(value, (float, np.floating)):
        if not np.isfinite(value):
            raise ResultFileError(f"{where}: non-finite value {value}")
        return value
    if isinstance(value, (list, tuple)) and value and all(isinstance(v, str) for v in value):
        return np.array(value, dtype=h5py.string_dtype())
    if isinstance(value, (list, tuple, np.ndarray)):
        array = np.asarray(value)
        if array.dtype.kind not in "biuf":
            raise ResultFileError(f"{where}: unsupported array dtype {array.dtype}")
        _check_finite(where, array)
        return array
    raise ResultFileError(
        f"{where}: unsupported type {type(value).__name__} (JSON-encode dicts with json.dumps)"
    )


def write_arrays_h5(
    path: str | Path,
    arrays: Mapping[str, np.ndarray],
    attrs: Mapping[str, Any] | None = None,
    may_be_nan: Iterable[str] = (),
) -> Path:
    """Atomically write named arrays (``'group/name'`` nests) and root attributes.

    Arrays must be numeric or bool and finite (NaN allowed in the datasets whose last name
    part is in ``may_be_nan``); raises ResultFileError before writing anything.
    """
    path = Path(path)
    try:
        data = _check_arrays(arrays, may_be_nan=may_be_nan)
        checked_attrs = {key: _check_attr(key, value) for key, value in (attrs or {}).items()}
    except ResultFileError as exc:
        raise ResultFileError(f"{path}: {exc}") from None
    with atomic_target(path) as tmp, h5py.File(tmp, "w") as h5:
        for name, values in data.items():
            _write_dataset(h5, name, values)
        for key, value in checked_attrs.items():
            h5.attrs[key] = value
    return path


def read_arrays_h5(
    path: str | Path, may_be_nan: Iterable[str] = ()
) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read a file of :func:`write_arrays_h5`: ``(arrays by 'group/name', root attrs)``.

    Refuses a missing or non-HDF5 file and non-finite values (ResultFileError), NaN excepted
    in the datasets ``may_be_nan`` names (as for :func:`write_arrays_h5`).
    """
    path = Path(path)
    try:
        with _open_h5(path) as h5:
            arrays = _read_datasets(h5)
            attrs = {key: _attr_value(value) for key, value in h5.attrs.items()}
        for name, array in arrays.items():
            _check_finite(f"/{name}", np.asarray(array), _nan_ok(name, may_be_nan))
    except ResultFileError as exc:
        message = str(exc)
        raise ResultFileError(
            message if message.startswith(str(path)) else f"{path}: {message}"
        ) from None
    return arrays, attrs
