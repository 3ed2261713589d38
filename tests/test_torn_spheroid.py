"""The torn_spheroid FOM on a coarse mesh: tangent, Newton, equilibrium, rebuilding K and f."""

from dataclasses import replace

import numpy as np
import pytest

from rombench.config import load_and_validate
from rombench.fom.scenes import torn_spheroid as ts
from rombench.fom.solid.newton import ConvergenceError, NewtonSettings, linear_solve

CFG = load_and_validate("config/config.yaml")["scenes"]["torn_spheroid"]
H = 2.0  # coarse mesh: 128 cells, 3039 dofs


@pytest.fixture(scope="module")
def problem():
    return ts.build_from_config(CFG, "mu1", h=H)


@pytest.fixture(scope="module")
def solution(problem):
    return ts.solve(problem, [20.0, 40.0, 60.0], NewtonSettings())


def test_global_tangent_matches_finite_difference_of_residual(problem, solution):
    rng = np.random.default_rng(0)
    u = solution.displacement[1]
    for p in (40.0, 75.0):
        _, K, _ = problem.residual_and_tangent(u, p)
        for _ in range(2):
            d = np.zeros(problem.n_dofs)
            d[problem.free] = rng.standard_normal(problem.free.size) * np.abs(u).max() * 1e-2
            eps = 1e-4
            Rp, _, _ = problem.residual_and_tangent(u + eps * d, p)
            Rm, _, _ = problem.residual_and_tangent(u - eps * d, p)
            fd = (Rp - Rm) / (2 * eps)
            assert np.linalg.norm(K @ d[problem.free] - fd) <= 1e-6 * np.linalg.norm(fd)


def test_follower_pressure_stiffness_is_in_the_tangent(problem, solution):
    """Dropping the load stiffness visibly breaks the FD agreement (the check has teeth)."""
    u = solution.displacement[1]
    _, K, _ = problem.residual_and_tangent(u, 60.0)
    _, K0, _ = problem.residual_and_tangent(u, 1e-12)  # same material part, ~no pressure part
    rng = np.random.default_rng(1)
    d = np.zeros(problem.n_dofs)
    d[problem.free] = rng.standard_normal(problem.free.size) * 1e-3
    eps = 1e-4
    fd = (
        problem.residual_and_tangent(u + eps * d, 60.0)[0]
        - problem.residual_and_tangent(u - eps * d, 60.0)[0]
    ) / (2 * eps)
    assert np.linalg.norm(K0 @ d[problem.free] - fd) > 1e-4 * np.linalg.norm(fd)
    assert abs(K - K.T).max() > 1e-8 * abs(K).max()  # follower load: not symmetric


def test_newton_converges_quadratically_near_the_solution(problem, solution):
    """From a smooth perturbation of a converged state, the error squares each iteration."""
    u_star, p = solution.displacement[-1], solution.pressures_kpa[-1]
    X = problem.mesh.points
    wave = np.column_stack([np.sin(X[:, 2]), np.cos(X[:, 2]), np.sin(X[:, 0])]).ravel()
    u = u_star + 1e-4 * np.abs(u_star).max() * wave
    u[problem.fixed] = 0.0
    errors, residuals = [], []
    for _ in range(3):
        R, K, ref = problem.residual_and_tangent(u, p)
        errors.append(np.linalg.norm(u - u_star))
        residuals.append(np.linalg.norm(R) / ref)
        u[problem.free] += linear_solve(K, -R)
    assert errors[1] <= errors[0] ** 2 and errors[2] <= max(errors[1] ** 2, 1e-10), errors
    assert residuals[2] < 1e-10
    for rec in solution.records:  # every level of the load path converged to rtol
        assert rec.residuals[-1] <= 1e-10


def test_zero_pressure_gives_zero_displacement(problem):
    u = np.zeros(problem.n_dofs)
    R, K, ref = problem.residual_and_tangent(u, 0.0)
    assert ref == 0.0 and np.abs(R).max() < 1e-14  # rounding only: u = 0 is in equilibrium
    # u = 0 is the only equilibrium nearby: the tangent there is non-singular
    x = linear_solve(K, np.ones(K.shape[0]))
    assert np.all(np.isfinite(x)) and np.linalg.norm(K @ x - 1) < 1e-8 * np.sqrt(K.shape[0])


def test_reactions_balance_the_applied_loads(problem, solution):
    for u, p in zip(solution.displacement, solution.pressures_kpa):
        f_int, f_ext = problem.forces(u, p)
        reactions = np.zeros(problem.n_dofs)
        reactions[problem.fixed] = (f_int - f_ext)[problem.fixed]
        total_load = f_ext.reshape(-1, 3).sum(axis=0)
        scale = np.abs(f_ext).sum()
        assert np.allclose(reactions.reshape(-1, 3).sum(axis=0), -total_load, atol=1e-9 * scale)
        # the free dofs are in equilibrium
        assert np.linalg.norm((f_int - f_ext)[problem.free]) <= 1e-9 * np.linalg.norm(
            f_ext[problem.free]
        )


def test_untorn_tube_reaction_equals_end_cap_force():
    """Without the tear the pressure on the open tube has zero resultant (its end circles
    cannot move radially and are equal), so the supports carry exactly the end-cap force
    p pi r_i^2, axially, whatever the deformation."""
    geometry = replace(ts.geometry_from_config(CFG), tear_width=0.0)
    problem = ts.build(geometry, ts.material_from_config(CFG), (35, 35, 55), h=H)
    sol = ts.solve(problem, [30.0], NewtonSettings())
    u, p = sol.displacement[-1], 30.0
    f_int, f_ext = problem.forces(u, p)
    r = np.zeros(problem.n_dofs)
    r[problem.fixed] = (f_int - f_ext)[problem.fixed]
    zt = geometry.truncation * geometry.axial_semi_axis
    r_i = (
        geometry.equatorial_semi_axis * np.sqrt(1 - (zt / geometry.axial_semi_axis) ** 2)
        - geometry.wall_thickness / 2
    )
    cap = p * 1e-3 * np.pi * r_i**2
    prox = r.reshape(-1, 3)[problem.mesh.proximal_nodes].sum(axis=0)
    assert np.allclose(prox, [0.0, 0.0, -cap], atol=1e-4 * cap)


def test_tangent_and_load_rebuild_the_final_newton_state(problem, solution):
    u, p = solution.displacement[-1], solution.pressures_kpa[-1]
    K, f = problem.tangent_and_load(u, p)
    assert abs(K - solution.tangents[-1]).max() <= 1e-12 * abs(K).max()
    f_int, _ = problem.forces(u, p)
    assert np.linalg.norm(f_int[problem.free] - f) <= 1e-9 * np.linalg.norm(f)


def test_newton_failure_names_the_load():
    problem = ts.build_from_config(CFG, "mu1", h=H)
    with pytest.raises(ConvergenceError, match="load 75"):
        ts.solve(problem, [75.0], NewtonSettings(max_iterations=1, max_bisections=1))


@pytest.mark.slow
def test_27_node_elements_agree_with_20_node_elements():
    """The hexahedron27 option solves the same problem. On the coarse mesh it is softer
    than the 20-node element (measured: max |u| 0.634 vs 0.591 mm at 20 kPa, h = 2): the
    triquadratic space locks less in this nearly incompressible matrix (K/mu ~ 3300)."""
    u = {}
    for cell_type in ("hexahedron20", "hexahedron27"):
        problem = ts.build(
            ts.geometry_from_config(CFG),
            ts.material_from_config(CFG),
            (35, 35, 55),
            h=H,
            cell_type=cell_type,
        )
        sol = ts.solve(problem, [20.0], NewtonSettings())
        u[cell_type] = np.abs(sol.displacement[-1].reshape(-1, 3)).max()
    assert u["hexahedron20"] < u["hexahedron27"] < 1.1 * u["hexahedron20"]
