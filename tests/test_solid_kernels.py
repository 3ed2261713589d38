"""The compiled HGO point kernel and element integrals (rombench.fom.solid.kernels) against
the numpy reference (rombench.fom.solid.hgo and assembly) to round-off: random deformation
gradients and fibre pairs, the fibre switch, a near-incompressible state, the element,
face and sampled integrals of the torn_spheroid FOM, and the refused states."""

from dataclasses import replace

import numpy as np
import pytest

from rombench.config import load_and_validate
from rombench.errors import NonPhysicalStateError
from rombench.fom.scenes import torn_spheroid as ts
from rombench.fom.solid import hgo, kernels

MAT = hgo.HGOParameters()
M = kernels.material_vector(MAT)
TOL = 1e-12


def _relative(a, b) -> float:
    """Largest difference per point over the point's largest entry of the reference."""
    axes = tuple(range(1, a.ndim))
    return float((np.abs(a - b).max(axis=axes) / np.abs(b).max(axis=axes)).max())


def _random_states(n: int, spread: float, seed: int):
    rng = np.random.default_rng(seed)
    F = np.eye(3) + spread * rng.standard_normal((n, 3, 3))
    F = F[np.linalg.det(F) > 0.3]
    a = rng.standard_normal((F.shape[0], 2, 3))
    return F, a / np.linalg.norm(a, axis=-1, keepdims=True)


@pytest.mark.parametrize("spread", [0.02, 0.2])
def test_the_point_kernel_equals_the_reference_on_random_states(spread):
    F, a = _random_states(400, spread, seed=int(spread * 100))
    P0, A0 = hgo.first_elasticity(F, a, MAT)
    P1, A1, status, J, _ = kernels.first_elasticity(F, a, M, True)
    assert np.all(status == kernels.OK)
    assert np.allclose(J, np.linalg.det(F), rtol=1e-14, atol=0)
    assert _relative(P1, P0) < TOL and _relative(A1, A0) < TOL
    P2, A2, *_ = kernels.first_elasticity(F, a, M, False)
    assert np.array_equal(P2, P1) and A2.shape[0] == 0


def test_the_fibre_switch_and_a_near_incompressible_state():
    """At F = I every fibre strain is exactly 0 (the tangent takes the loaded branch, as
    the reference); a stretch across one family and along the other puts the two on
    either side of the switch; J = 1 + 1e-9 is the near-incompressible limit."""
    fibres = np.array([[[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]] * 3)
    s = 1.05
    F = np.stack(
        [
            np.eye(3),
            np.diag([s, 1.0, 1.0 / s**0.6]),  # family 1 stretched, family 2 compressed
            np.diag([1 + 1e-9, 1.0, 1.0]),
        ]
    )
    E = hgo._fibre_strain(hgo._kinematics(F, fibres), MAT)
    assert np.all(E[0] == 0.0) and E[1, 0] > 0 > E[1, 1]
    P0, A0 = hgo.first_elasticity(F, fibres, MAT)
    P1, A1, status, *_ = kernels.first_elasticity(F, fibres, M, True)
    assert np.all(status == kernels.OK)
    assert np.abs(P1[0]).max() < 1e-15 and np.abs(P0[0]).max() < 1e-15  # stress free
    assert _relative(A1, A0) < TOL
    # at J = 1 + 1e-9 the stress (4e-8) is what is left of terms of order 1, so both
    # carry round-off of order 1e-16 in absolute terms: measured against the stretched state's
    assert np.abs(P1 - P0).max() < TOL * np.abs(P0).max()


def test_refused_states_raise_as_the_reference():
    fibres = np.array([[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]])
    inverted = np.diag([-1.0, 1.0, 1.0])[None]
    overflowing = np.diag([5.0, 5**-0.5, 5**-0.5])[None]  # E = 11.6: k2 E^2 = 2000
    for F, match in ((inverted, "det F <= 0"), (overflowing, "overflow")):
        with pytest.raises(NonPhysicalStateError, match=match) as ref:
            hgo.first_elasticity(F, fibres, MAT)
        *_, status, J, E = kernels.first_elasticity(F, fibres, M, True)
        with pytest.raises(NonPhysicalStateError) as ours:
            kernels.raise_on_status(status, J, E, MAT.k2)
        assert str(ours.value) == str(ref.value)


@pytest.fixture(scope="module")
def spheroid():
    cfg = load_and_validate("config/config.yaml")["scenes"]["torn_spheroid"]
    problem = ts.build_from_config(cfg, "mu1", h=2.0)
    u = ts.solve(problem, [40.0], ts.newton_from_config(cfg)).displacement[-1]
    return problem, replace(problem, kernel="numpy"), u


def test_the_fom_assembles_the_same_residual_and_tangent_with_either_kernel(spheroid):
    compiled, reference, u = spheroid
    for p in (40.0, 60.0):  # the converged state and one out of equilibrium
        f1, g1 = compiled.forces(u, p)
        f0, g0 = reference.forces(u, p)
        assert np.abs(f1 - f0).max() < TOL * np.abs(f0).max()
        assert np.abs(g1 - g0).max() < TOL * np.abs(g0).max()
        _, K1, _ = compiled.residual_and_tangent(u, p)
        _, K0, _ = reference.residual_and_tangent(u, p)
        assert abs(K1 - K0).max() < TOL * abs(K0).max()
    with pytest.raises(ValueError, match="kernel must be one of"):
        replace(compiled, kernel="fortran")


def test_sampled_cells_faces_and_points_are_the_same_with_either_kernel(spheroid):
    """The ECSW samples (cell-sampled and point-sampled) see the same integrals."""
    compiled, reference, u = spheroid
    cells, faces = np.array([0, 7, 31, 100]), np.array([2, 5])
    for a, b in zip(
        compiled.element_parts(u, 40.0, cells, faces),
        reference.element_parts(u, 40.0, cells, faces),
    ):
        assert np.abs(a - b).max() < TOL * np.abs(b).max()
    points = np.array([3, 40, 500, 2000])
    F = np.eye(3) + compiled.point_gradients(u[:, None], points)[:, 0]
    for a, b in zip(compiled.point_stress(F, points), reference.point_stress(F, points)):
        assert _relative(a, b) < TOL
    P, AA = compiled.point_stress(F, points, with_tangent=False)
    assert AA is None and _relative(P, reference.point_stress(F, points, False)[0]) < TOL


def test_the_reduced_point_terms_are_the_same_with_either_kernel(spheroid):
    """The point-sampled ROM's r = sum wG^T P and k = sum wG^T AA G, at a random basis
    scaled so that Psi q is the loaded state's displacement plus a perturbation."""
    compiled, reference, u = spheroid
    rng = np.random.default_rng(3)
    points = rng.choice(compiled.point_volumes.size, 60, replace=False)
    basis = np.column_stack([u, 0.05 * np.abs(u).max() * rng.standard_normal((u.size, 7))])
    G = compiled.point_gradients(basis, points).reshape(points.size, 8, 9).transpose(0, 2, 1)
    G = np.ascontiguousarray(G)
    wG = G * rng.uniform(0.5, 2.0, points.size)[:, None, None]
    q = np.r_[1.0, 0.3 * rng.standard_normal(7)]
    (r1, k1), (r0, k0) = (
        s.reduced_point_terms(q, G, wG, s.point_fibres(points)) for s in (compiled, reference)
    )
    assert np.abs(r1 - r0).max() < TOL * np.abs(r0).max()
    assert np.abs(k1 - k0).max() < TOL * np.abs(k0).max()


def test_the_reduced_face_tensors_equal_the_follower_pressure_at_the_points(spheroid):
    """The follower pressure's quadratic form in q (three tensors summed once) against
    the force and its derivative formed at the faces' quadrature points from the current
    tangents x_xi = X_xi + B_xi q, x_eta = X_eta + B_eta q (a second method), and its
    tangent against a central difference of its residual."""
    problem, _, u = spheroid
    rng = np.random.default_rng(5)
    faces = rng.choice(problem.disc.pressure_cells.size, 12, replace=False)
    weights = rng.uniform(0.5, 2.0, faces.size)
    basis = np.column_stack([u, 0.05 * np.abs(u).max() * rng.standard_normal((u.size, 5))])
    q, p = np.r_[1.0, 0.3 * rng.standard_normal(5)], 40.0
    r, k = problem.reduced_face_terms(q, problem.reduced_face_tensors(basis, faces, weights), p)
    X_xi, X_eta, B_xi, B_eta, B, w = problem.face_point_basis(basis, faces, weights)
    w = w * p * ts.KPA_TO_MPA
    t1, t2 = X_xi + B_xi @ q, X_eta + B_eta @ q
    r0 = np.einsum("gil,gi->l", B, np.cross(t1, t2) * w[:, None])
    A = np.cross(t1[:, :, None], B_eta, axis=1) - np.cross(t2[:, :, None], B_xi, axis=1)
    k0 = np.einsum("gil,gim,g->lm", B, A, w)
    assert np.abs(r - r0).max() < TOL * np.abs(r0).max()
    assert np.abs(k - k0).max() < TOL * np.abs(k0).max()
    tensors, h = problem.reduced_face_tensors(basis, faces, weights), 1e-4
    fd = np.column_stack(
        [
            (
                problem.reduced_face_terms(q + h * e, tensors, p)[0]
                - problem.reduced_face_terms(q - h * e, tensors, p)[0]
            )
            / (2 * h)
            for e in np.eye(q.size)
        ]
    )
    assert np.abs(fd - k).max() < 1e-8 * np.abs(k).max()  # exact for a quadratic
