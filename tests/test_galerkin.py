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
    np.testing.assert_allclose(k_hr.toarray(), k.toarray(), rtol=1e-10, atol=1e-12 * abs(k).max())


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
