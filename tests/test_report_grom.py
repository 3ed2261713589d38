"""Tests of the [GROM] report helpers that do geometry rather than bookkeeping."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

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


def metric_rows_of(runs: dict) -> pd.DataFrame:
    """metrics.csv rows: (method, l, width, depth) -> error, on two folds for ML/POD-ML."""

    from rombench.io.tables import metric_rows, metrics_frame

    rows = []
    for (method, l, w, d), error in runs.items():
        folds = [-1] if method == "grom" else [0, 1]
        for fold in folds:
            model = {
                "scene": "torn_spheroid",
                "method": method,
                "variant": "consistent" if method == "grom" else "",
                "basis_size": l,
                "width": w,
                "depth": d,
                "fold": fold,
                "offline_s": 1.0,
                "online_s": 0.1,
                "online_kind": "per_snapshot",
                "threads": 1,
                "device": "cpu",
            }
            splits = ["all"] if method == "grom" else ["all", "heldout"]
            for split in splits:
                rows += metric_rows(model, {"E_total": error + max(fold, 0)}, split, 10)
    return metrics_frame(rows)


def test_table2_lists_the_configured_sizes_and_every_trained_network():
    """max_basis 12 and networks 8x2, 32x2: Table 2 has l = 1, 11, 12 and both networks,
    no row without data; the paper's columns beside the rows it reports."""
    from rombench.config import validate_config
    from rombench.report.grom import PAPER, table2, table2_configurations

    cfg = validate_config(
        {
            "study": "t",
            "scenes": {
                "torn_spheroid": {
                    "grom": {"max_basis": 12},
                    "nodal_error": {"ml_architecture": [8, 2]},
                    "ml": {"architectures": [[8, 2], [32, 2]], "podml_max_basis": 12},
                }
            },
        }
    )
    cfg = cfg["scenes"]["torn_spheroid"]
    configurations = table2_configurations(cfg)
    assert configurations == ([1, 11, 12], [(8, 2), (32, 2)], [11])
    runs = {("grom", l, 0, 0): 1.0 / l for l in range(1, 13)}
    runs |= {("ml", 0, 8, 2): 0.5, ("ml", 0, 32, 2): 0.3}
    runs |= {("podml", l, 128, 2): 0.2 for l in range(1, 13)}
    t = table2(
        metric_rows_of(runs),
        100.0,
        50,
        "consistent",
        configurations,
        PAPER["torn_spheroid"]["table2"],
    )
    assert list(zip(t.method, t.configuration)) == [
        ("FEM", ""),
        ("G-ROM", "l=1"),
        ("G-ROM", "l=11"),
        ("G-ROM", "l=12"),
        ("ML", "8x2"),
        ("ML", "32x2"),
        ("POD-ML", "l=11"),
    ]
    assert t.error_all.notna().all()
    assert np.isclose(t.set_index("configuration").loc["l=12", "error_all"], 1 / 12)
    assert np.isclose(t.set_index("configuration").loc["32x2", "error_heldout"], 0.3 + 0.5)
    paper = t.set_index(["method", "configuration"])["paper_error"]
    assert paper[("G-ROM", "l=11")] == 1.189e-1 and np.isnan(paper[("G-ROM", "l=12")])
    assert np.isnan(paper[("ML", "32x2")]) and paper[("ML", "8x2")] == 1.069
    # a configuration the paper has no row for at all: no paper columns
    t = table2(
        metric_rows_of(runs),
        100.0,
        50,
        "consistent",
        ([12], [(32, 2)], [12]),
        PAPER["torn_spheroid"]["table2"],
    )
    assert not [c for c in t if c.startswith("paper_")]


def test_mesh_convergence_gathers_runs_of_this_config_only(tmp_path):
    """Fig. 2's table: differences to the finest mesh, the config hash the runs stored,
    and a run of another config refused by name."""
    import pandas as pd
    import pytest

    from rombench import io
    from rombench.config import config_hash, load_and_validate
    from rombench.errors import ResultFileError
    from rombench.fom.scenes.torn_spheroid import mesh_convergence_config
    from rombench.report.grom import mesh_convergence

    smoke = Path(__file__).resolve().parents[1] / "config" / "smoke.yaml"
    cfg = load_and_validate(smoke)["scenes"]["torn_spheroid"]
    key = config_hash(mesh_convergence_config(cfg))
    files = []
    for h, energy in ((2.4, 1.2), (2.0, 1.0)):
        counts = {
            c: np.array(10)
            for c in ("n_cells", "n_nodes", "n_dofs", "n_free_dofs", "newton_iterations")
        }
        files.append(
            io.write_arrays_h5(
                tmp_path / f"h{h}.h5",
                {"energy": np.array(energy), "h_mm": np.array(h), **counts},
                {"config_hash": key},
            )
        )
    df = mesh_convergence(cfg, files, tmp_path / "mc.csv", None)
    assert np.allclose(df.set_index("h_mm")["rel_diff_pct"].to_numpy(), [20.0, 0.0])
    assert set(pd.read_csv(tmp_path / "mc.csv")["config_hash"]) == {key}
    other = {**cfg, "mesh_convergence": {**cfg["mesh_convergence"], "pressure_kpa": 50.0}}
    with pytest.raises(ResultFileError, match="h2.4.h5: written for another config"):
        mesh_convergence(other, files, tmp_path / "mc2.csv", None)
    assert not (tmp_path / "mc2.csv").exists()
