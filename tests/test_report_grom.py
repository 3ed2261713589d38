"""Tests of the [GROM] report helpers that do geometry rather than bookkeeping."""

from __future__ import annotations

import numpy as np

from rombench.report.grom import boundary_quads


def box_hexahedra(nx: int, ny: int, nz: int) -> tuple[np.ndarray, np.ndarray]:
    """Points and VTK-ordered 8-node cells of a structured nx x ny x nz grid of unit cubes."""
    idx = np.arange((nx + 1) * (ny + 1) * (nz + 1)).reshape(nx + 1, ny + 1, nz + 1)
    g = (
        np.stack(
            np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), np.arange(nz + 1), indexing="ij"), -1
        )
        .reshape(-1, 3)
        .astype(float)
    )
    i, j, k = (
        a.ravel() for a in np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    )
    bottom = [idx[i, j, k], idx[i + 1, j, k], idx[i + 1, j + 1, k], idx[i, j + 1, k]]
    top = [idx[i, j, k + 1], idx[i + 1, j, k + 1], idx[i + 1, j + 1, k + 1], idx[i, j + 1, k + 1]]
    return g, np.stack(bottom + top, axis=1)


def test_boundary_quads_of_a_box_are_its_surface():
    nx, ny, nz = 3, 2, 4
    points, cells = box_hexahedra(nx, ny, nz)
    quads = boundary_quads(cells)
    assert quads.shape == (2 * (nx * ny + ny * nz + nx * nz), 4)
    # every surface quad lies in one face plane of the box: one coordinate is 0 or n
    x = points[quads]
    extent = np.array([nx, ny, nz])
    on_plane = [
        (np.all(x[:, :, d] == 0, axis=1) | np.all(x[:, :, d] == extent[d], axis=1))
        for d in range(3)
    ]
    assert np.all(np.sum(on_plane, axis=0) == 1)
    # and each appears once
    assert np.unique(np.sort(quads, axis=1), axis=0).shape[0] == quads.shape[0]
