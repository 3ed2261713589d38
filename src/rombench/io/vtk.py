"""ParaView outputs: VTU meshes with fields and PVD time series, written atomically."""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from rombench.errors import ResultFileError
from rombench.io.files import _as_float_array, _check_finite, atomic_target, atomic_write_text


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
                raise ResultFileError(
                    f"{path}: {what} field {name!r} has {values.shape[0]} "
                    f"rows, the mesh {rows} {what}s"
                )
            _check_finite(name, values)
            out[name] = values
        return out

    mesh = meshio.Mesh(
        points,
        [(cell_type, cells)],
        point_data=checked(point_data, points.shape[0], "point"),
        cell_data={k: [v] for k, v in checked(cell_data, cells.shape[0], "cell").items()},
    )
    with atomic_target(path) as tmp:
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
        raise ResultFileError(f"{path}: {len(files)} files need as many finite times, got {times}")
    rows = "\n".join(
        f'    <DataSet timestep="{t!r}" part="0" file="{Path(f).name}"/>'
        for t, f in zip(times.tolist(), files)
    )
    out = atomic_write_text(
        path,
        '<?xml version="1.0"?>\n<VTKFile type="Collection" '
        f'version="0.1">\n  <Collection>\n{rows}\n  </Collection>\n'
        "</VTKFile>\n",
    )
    named = {Path(f).name for f in files}
    member = re.compile(rf"{re.escape(path.stem)}_[0-9]+\.vtu")
    for stale in path.parent.glob(f"{path.stem}_*.vtu"):
        if member.fullmatch(stale.name) and stale.name not in named:
            stale.unlink()
    return out
