"""The nonlinear POD-Galerkin ROM (rom/galerkin.py, stages/galerkin.py) against the FOM."""

from __future__ import annotations

import numpy as np
import pytest

from rombench.config import load_and_validate
from rombench.fom.scenes import spring_chain as sc
from rombench.fom.scenes import torn_spheroid as ts
from rombench.fom.solid.newton import NewtonSettings
from rombench.rom import ecsw
from rombench.rom.galerkin import HyperReducedSystem, ReducedSystem
from rombench.stages.galerkin import solve_reduced

PRESSURES = [20.0, 40.0, 60.0]


@pytest.fixture(scope="module")
def spheroid():
    """mu1 on the coarse mesh (3039 dofs) and its FOM load path."""
    cfg = load_and_validate("config/config.yaml")["scenes"]["torn_spheroid"]
    problem = ts.build_from_config(cfg, "mu1", h=2.0)
    return problem, ts.solve(problem, PRESSURES, NewtonSettings())


def _spanning(problem, fom):
    """The FOM's solutions on the free dofs and an orthonormal basis of their span."""
    U = np.asarray(fom.displacement)[:, problem.free]
    return U, np.linalg.qr(U.T)[0]


def test_a_basis_spanning_the_fom_solutions_reproduces_them(spheroid):
    """With the FOM's three solutions in the basis the reduced equilibrium holds at them,
    so the ROM, solved from q = 0 along the same path, returns them to the Newton
    tolerance; one mode short of them it cannot."""
    problem, fom = spheroid
    _, basis = _spanning(problem, fom)
    rom = solve_reduced(problem, basis, PRESSURES, NewtonSettings(rtol=1e-10))
    assert rom.status == "converged" and np.all(rom.residual <= 1e-10)
    for u_rom, u_fom in zip(rom.displacement, fom.displacement):
        assert np.linalg.norm(u_rom - u_fom) <= 1e-7 * np.linalg.norm(u_fom)
    short = solve_reduced(problem, basis[:, :1], PRESSURES)
    if short.status == "converged":
        e = np.linalg.norm(short.displacement[-1] - fom.displacement[-1])
        assert e > 1e-3 * np.linalg.norm(fom.displacement[-1])


def test_reduced_tangent_is_the_derivative_of_the_reduced_residual(spheroid):
    """k(q) = Psi^T K Psi against a central finite difference of r(q) = Psi^T R."""
    problem, fom = spheroid
    U, basis = _spanning(problem, fom)
    reduced = ReducedSystem(problem, basis)
    q = basis.T @ U[1]
    _, k, _ = reduced.residual_and_tangent(q, 50.0)
    rng = np.random.default_rng(0)
    d = rng.standard_normal(q.size) * 1e-2 * np.abs(q).max()
    eps = 1e-4
    fd = (
        reduced.residual_and_tangent(q + eps * d, 50.0)[0]
        - reduced.residual_and_tangent(q - eps * d, 50.0)[0]
    ) / (2 * eps)
    assert np.linalg.norm(k @ d - fd) <= 1e-6 * np.linalg.norm(fd)


def test_spring_chain_rom_is_exact_in_a_spanning_basis_and_bad_bases_are_named():
    toy = load_and_validate("config/toy.yaml")["scenes"]["spring_chain"]
    chain = sc.build_from_config(toy, "s3")
    loads = toy["loads"]
    exact = np.array([sc.exact(chain, p) for p in loads])
    basis = np.linalg.qr(exact[:, chain.free].T[:, :1])[0]  # linear in the load: rank 1
    rom = solve_reduced(chain, basis, loads)
    assert rom.status == "converged"
    np.testing.assert_allclose(rom.displacement, exact, rtol=1e-9, atol=1e-12)
    with pytest.raises(ValueError, match="one row per free dof"):
        ReducedSystem(chain, basis[:-1])
    with pytest.raises(ValueError, match="NaN"):
        ReducedSystem(chain, np.full_like(basis, np.nan))


def test_ecsw_with_every_element_at_unit_weight_is_the_unreduced_rom(spheroid):
    problem, fom = spheroid
    U, basis = _spanning(problem, fom)
    every = HyperReducedSystem(
        problem,
        basis,
        np.arange(problem.disc.cells.shape[0]),
        np.ones(problem.disc.cells.shape[0]),
        np.arange(problem.disc.pressure_cells.size),
        np.ones(problem.disc.pressure_cells.size),
    )
    reduced = ReducedSystem(problem, basis)
    q = basis.T @ U[1] * 1.1  # off equilibrium, so r is not ~0
    r, k, _ = reduced.residual_and_tangent(q, 50.0)
    r_hr, k_hr, _ = every.residual_and_tangent(q, 50.0)
    np.testing.assert_allclose(r_hr, r, rtol=1e-10, atol=1e-12 * np.abs(r).max())
    np.testing.assert_allclose(k_hr, k, rtol=1e-10, atol=1e-12 * abs(k).max())


def test_ecsw_trained_on_the_path_samples_few_elements_and_keeps_the_solution(spheroid):
    """Weights trained on the FOM's own states (tau = 1e-4): a fraction of the cells and
    faces (measured: 7 of 128 each), and the hyper-reduced ROM lands within 1e-3 of the
    FOM solutions (measured: 2.4e-4 at most)."""
    problem, fom = spheroid
    _, basis = _spanning(problem, fom)
    n_cells, n_faces = problem.disc.cells.shape[0], problem.disc.pressure_cells.size
    full = np.zeros((problem.n_dofs, basis.shape[1]))
    full[problem.free] = basis
    cell_c, face_c = [], []
    for u, p in zip(fom.displacement, PRESSURES):
        fe, _, fp, _ = problem.element_parts(u, p, np.arange(n_cells), np.arange(n_faces))
        cell_c.append(np.einsum("eal,ea->el", full[problem.cell_dofs], fe))
        face_c.append(np.einsum("fal,fa->fl", full[problem.face_dofs], fp))
    cells = ecsw.nnls_to_tolerance(*ecsw.training_system(np.array(cell_c)), 1e-4)
    faces = ecsw.nnls_to_tolerance(*ecsw.training_system(np.array(face_c)), 1e-4)
    assert cells.elements.size < n_cells and faces.elements.size < n_faces
    hr = HyperReducedSystem(
        problem, basis, cells.elements, cells.weights, faces.elements, faces.weights
    )
    rom = solve_reduced(problem, basis, PRESSURES, system=hr)
    assert rom.status == "converged"
    for u_rom, u_fom in zip(rom.displacement, fom.displacement):
        assert np.linalg.norm(u_rom - u_fom) <= 1e-3 * np.linalg.norm(u_fom)


@pytest.mark.parametrize("kernel", ["compiled", "numpy"])
def test_ecsw_on_quadrature_points_every_point_at_unit_weight_is_the_unreduced_rom(
    spheroid, kernel
):
    """PointHyperReducedSystem with every quadrature point and face at weight 1: the
    unreduced residual and tangent to round-off, with either kernel of the reduced point
    and face terms; its tangent is the finite difference of its residual."""
    from dataclasses import replace

    from rombench.rom.galerkin import PointHyperReducedSystem

    problem, fom = spheroid
    problem = replace(problem, kernel=kernel)
    U, basis = _spanning(problem, fom)
    n_points, n_faces = problem.point_volumes.size, problem.disc.pressure_cells.size
    every = PointHyperReducedSystem(
        problem, basis, np.arange(n_points), np.ones(n_points), np.arange(n_faces), np.ones(n_faces)
    )
    q = basis.T @ U[1] * 1.1
    r, k, _ = ReducedSystem(problem, basis).residual_and_tangent(q, 50.0)
    r_pt, k_pt, _ = every.residual_and_tangent(q, 50.0)
    np.testing.assert_allclose(r_pt, r, rtol=1e-10, atol=1e-12 * np.abs(r).max())
    np.testing.assert_allclose(k_pt, k, rtol=1e-10, atol=1e-12 * abs(k).max())
    d, eps = np.array([1.0, -0.5, 0.25]) * 1e-2 * np.abs(q).max(), 1e-4
    fd = (
        every.residual_and_tangent(q + eps * d, 50.0)[0]
        - every.residual_and_tangent(q - eps * d, 50.0)[0]
    ) / (2 * eps)
    assert np.linalg.norm(k_pt @ d - fd) <= 1e-6 * np.linalg.norm(fd)


def test_ecsw_on_quadrature_points_trained_on_the_path_keeps_the_solution(spheroid):
    """Point weights trained on the FOM's own states (tau = 1e-4) sample a fraction of the
    3456 quadrature points and land within 1e-3 of the FOM solutions."""
    from rombench.stages import galerkin as gal

    problem, fom = spheroid
    _, basis = _spanning(problem, fom)
    runs = np.zeros(len(PRESSURES), int)
    cells, faces = gal.training_contributions(
        [problem], basis, fom.displacement, runs, PRESSURES, points=True
    )
    weights = gal.ecsw_weights(cells, faces, basis.shape[1], 1e-4)
    assert np.all(weights[0].weights > 0) and weights[0].elements.size < 3456 / 10
    rom = solve_reduced(
        problem, basis, PRESSURES, system=gal.hyper_reduced(problem, basis, weights, True)
    )
    assert rom.status == "converged"
    for u_rom, u_fom in zip(rom.displacement, fom.displacement):
        assert np.linalg.norm(u_rom - u_fom) <= 1e-3 * np.linalg.norm(u_fom)


# ----------------------------------------------------------------------------- the stage


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    from rombench.stages.spring_chain import snapshots_stage

    cfg = load_and_validate("config/toy.yaml")["scenes"]["spring_chain"]
    return cfg, snapshots_stage(cfg, tmp_path_factory.mktemp("toy") / "snapshots.h5")


@pytest.mark.parametrize("split", ["leave_one_set_out", "pressure_extrapolation", "kfold"])
def test_stage_scores_the_galerkin_solution_of_every_test_row(toy, split, tmp_path):
    """The chain is linear, so the reduced equilibrium is one linear solve,
    ``(Psi^T K Psi) q = Psi^T f``, with ``Psi`` the POD of the fold's training rows: the
    stage's errors (a Newton path per held-out set) equal those of that solve, row by
    row; ECSW weights every spring it samples (no load faces on the chain)."""
    import pandas as pd

    from rombench import io
    from rombench.rom.pod import pod
    from rombench.stages.galerkin import galerkin_fold_stage
    from rombench.stages.grom import scene_folds

    cfg, path = toy
    galerkin_fold_stage(cfg, path, split, 0, tmp_path / "e.csv", tmp_path / "c.csv")
    e, c = pd.read_csv(tmp_path / "e.csv"), pd.read_csv(tmp_path / "c.csv")
    snaps = io.read_snapshots(path)
    fold = scene_folds(cfg, snaps, split)[0]
    U = snaps.fields["displacement"]
    g = cfg["comparison"]["galerkin"]
    variants = {"unreduced"} | {f"ecsw tau={t:g}" for t in g["taus"]}
    assert set(c.variant) == variants and set(c.basis_size) == set(g["basis_sizes"])
    assert (c.failed_paths == 0).all() and (c.online_cpu_s > 0).all()
    assert len(e) == fold.test.size * len(variants) * len(g["basis_sizes"])
    basis = pod(U[fold.train], "nomean", cfg["pod"]["method"], max_modes=4).modes
    names = list(cfg["parameter_sets"])
    for l in g["basis_sizes"]:
        Psi = basis[1:, :l]
        rows = e[(e.variant == "unreduced") & (e.basis_size == l)].set_index("snapshot")
        for i in fold.test:
            chain = sc.build_from_config(cfg, names[snaps.run[i]])
            K, f = chain.tangent_and_load(U[i], snaps.params[i, -1])
            u = Psi @ np.linalg.solve(Psi.T @ (K @ Psi), Psi.T @ f)
            expected = np.sum((u - U[i, 1:]) ** 2) / np.sum(U[i, 1:] ** 2)
            assert rows.loc[i, "e"] == pytest.approx(expected, rel=1e-6, abs=1e-18)
    ecsw_rows = c[c.variant != "unreduced"]
    assert (ecsw_rows.faces == 0).all() and (ecsw_rows.cells >= 1).all()


def test_stage_refuses_bad_input_naming_it(toy, tmp_path):
    import copy

    from rombench.errors import ConfigError
    from rombench.stages.galerkin import galerkin_fold_stage

    cfg, path = toy
    out = (tmp_path / "e.csv", tmp_path / "c.csv")
    big = copy.deepcopy(cfg)
    big["comparison"]["galerkin"]["basis_sizes"] = [1, 40]
    with pytest.raises(ConfigError, match="galerkin.basis_sizes asks for 40 modes.*30 training"):
        galerkin_fold_stage(big, path, "pressure_extrapolation", 0, *out)
    # 25 training rows, but five sets of a chain whose response is linear in the load
    rank = copy.deepcopy(cfg)
    rank["comparison"]["galerkin"]["basis_sizes"] = [7]
    with pytest.raises(ConfigError, match="asks for 7 modes, the training rows have 5"):
        galerkin_fold_stage(rank, path, "leave_one_set_out", 0, *out)
    with pytest.raises(ConfigError, match="folds 0..5, not 6"):
        galerkin_fold_stage(cfg, path, "leave_one_set_out", 6, *out)
    points = copy.deepcopy(cfg)
    points["comparison"]["galerkin"]["sampling"] = ["cells", "points"]
    with pytest.raises(ValueError, match="sampling: scene spring_chain: .*quadrature-point"):
        galerkin_fold_stage(points, path, "leave_one_set_out", 0, *out)
    assert not out[0].exists() and not out[1].exists()
    from rombench.config import load_config, validate_config

    bad = load_config("config/toy.yaml")
    bad["scenes"]["spring_chain"]["comparison"]["galerkin"]["taus"] = [1.5]
    with pytest.raises(ConfigError, match="galerkin.*taus"):
        validate_config(bad)


def test_a_scene_without_element_residuals_is_named():
    from rombench.rom.galerkin import check_element_interface

    class Assembled:  # residual_and_tangent only, as a FOM with no element access
        free = np.arange(3)
        n_dofs = 3

    with pytest.raises(ValueError, match="Assembled cannot give element residuals.*cell_dofs"):
        check_element_interface(Assembled())
    with pytest.raises(ValueError, match="cannot give element residuals"):
        HyperReducedSystem(Assembled(), np.eye(3)[:, :1], *(np.zeros(0, int),) * 4)


def test_a_path_that_does_not_converge_is_a_failed_row_never_nan():
    """Newton asked for a residual it cannot reach: status failed, the message names the
    load, no displacement; the comparison reports it as failed and never picks it."""
    import pandas as pd

    from rombench.report.comparison import galerkin_table, oracle, summarise

    toy = load_and_validate("config/toy.yaml")["scenes"]["spring_chain"]
    chain = sc.build_from_config(toy, "s3")
    basis = np.linalg.qr(np.random.default_rng(0).standard_normal((chain.free.size, 2)))[0]
    never = NewtonSettings(rtol=1e-300, max_iterations=2, max_bisections=0)
    rom = solve_reduced(chain, basis, toy["loads"], never)
    assert rom.status == "failed" and "Newton failed to reach load" in rom.message
    assert rom.displacement.shape == (0, chain.n_dofs) and rom.iterations.size == 0
    key = {"split": "kfold", "method": "galerkin", "basis_size": 2, "fold": 0}
    errors = pd.DataFrame(
        [key | {"variant": "unreduced", "e": e, "snapshot": i} for i, e in enumerate([0.1, np.nan])]
        + [key | {"variant": "ecsw tau=0.01", "e": 0.5, "snapshot": i} for i in range(2)]
    )
    costs = pd.DataFrame(
        [
            key
            | {"variant": v, "offline_cpu_s": 1.0, "online_cpu_s": 0.1, "paths": 1}
            | {"failed_paths": int(v == "unreduced"), "iterations": 3, "condition": 2.0}
            for v in ("unreduced", "ecsw tau=0.01")
        ]
    )
    table = summarise(errors, costs)
    shown = galerkin_table(table).set_index("variant")
    assert shown.loc["unreduced", "E_cv"] == "failed (1 rows unreached)"
    assert shown.loc["unreduced", "failed paths"] == "1 of 1"
    # each variant is its own unit: the failed one has no E, none is made up for it
    o = oracle(table).set_index("variant")
    assert np.isnan(o.loc["unreduced", "E_cv"]) and np.isfinite(o.loc["ecsw tau=0.01", "E_cv"])
