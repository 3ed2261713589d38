"""Tests of the FEMDEM solid: triangles against scikit-fem, joints against the law's formulas."""

from __future__ import annotations

import numpy as np
import pytest
import skfem
from skfem.models.elasticity import lame_parameters, linear_elasticity

from rombench.fom import fdem
from rombench.fom.fdem import kernels as fdem_kernels

MAT = fdem.SolidMaterial(density=2340.0, youngs_modulus=2.65e10, poisson_ratio=0.25)
LAW = fdem.JointLaw(
    penalty=2e10,
    tensile_strength=4e6,
    cohesion=1.4e7,
    friction_angle_deg=30.0,
    fracture_energy=20.0,
)


def per_point(mesh: fdem.TriMesh, f_nodes: np.ndarray) -> np.ndarray:
    """Sum the forces of the exploded copies of each original point."""
    out = np.zeros_like(mesh.points)
    np.add.at(out, mesh.triangles.reshape(-1), f_nodes)
    return out


def test_small_strain_forces_equal_scikit_fem_stiffness():
    mesh = fdem.rectangle_mesh(0, 1.0, 0, 0.5, 6, 3)
    solid = fdem.build_solid(mesh, MAT, LAW, breakable=False)
    rng = np.random.default_rng(0)
    u = 1e-9 * rng.normal(size=mesh.points.shape)
    x = solid.X + u[mesh.triangles.reshape(-1)]  # copies move together: joints carry nothing
    f = per_point(mesh, fdem.element_forces(solid, x) + fdem.joint_forces(solid, x))
    m = skfem.MeshTri(mesh.points.T.copy(), mesh.triangles.T.copy())
    basis = skfem.Basis(m, skfem.ElementVector(skfem.ElementTriP1()))
    K = skfem.asm(linear_elasticity(*lame_parameters(MAT.youngs_modulus, MAT.poisson_ratio)), basis)
    f_skfem = -(K @ u.reshape(-1)).reshape(-1, 2)  # skfem's vector dofs are node-major too
    np.testing.assert_allclose(f, f_skfem, rtol=1e-5, atol=1e-7 * np.abs(f_skfem).max())


def test_patch_test_uniform_deformation():
    mesh = fdem.rectangle_mesh(0, 2.0, 0, 1.0, 8, 4)
    solid = fdem.build_solid(mesh, MAT, LAW, breakable=False)
    F = np.array([[1.002, 0.001], [-0.0005, 0.9985]])
    x = solid.X @ F.T
    f = per_point(mesh, fdem.element_forces(solid, x) + fdem.joint_forces(solid, x))
    p = mesh.points
    on_boundary = (
        np.isclose(p[:, 0], 0)
        | np.isclose(p[:, 0], 2)
        | np.isclose(p[:, 1], 0)
        | np.isclose(p[:, 1], 1)
    )
    assert np.abs(f[~on_boundary]).max() < 1e-9 * np.abs(f).max()
    lam, mu = MAT.lame
    FiT = np.linalg.inv(F).T
    P = mu * (F - FiT) + lam * np.log(np.linalg.det(F)) * FiT  # neo-Hookean, plane strain
    right = np.isclose(p[:, 0], 2.0)
    # internal forces on the right edge balance the traction P N times its length 1
    np.testing.assert_allclose(f[right].sum(axis=0), -P @ np.array([1.0, 0.0]) * 1.0, rtol=1e-10)


def test_rigid_rotation_carries_no_stress():
    mesh = fdem.rectangle_mesh(0, 1.0, 0, 1.0, 3, 3)
    solid = fdem.build_solid(mesh, MAT, LAW)
    c, s = np.cos(0.7), np.sin(0.7)
    x = solid.X @ np.array([[c, -s], [s, c]]).T + 3.0
    f = fdem.element_forces(solid, x) + fdem.joint_forces(solid, x)
    assert np.abs(f).max() < 1e-12 * MAT.youngs_modulus * 1.0  # E times the body size


def test_undamped_vibration_conserves_energy():
    """A clamped beam released with a bending velocity: kinetic + strain + joint energy."""
    mesh = fdem.rectangle_mesh(0, 0.2, 0, 0.6, 3, 9)
    mat = fdem.SolidMaterial(100.0, 1e4, 0.3)
    law = fdem.JointLaw(1e5, 50.0, 100.0, 30.0, 1.0)
    solid = fdem.build_solid(mesh, mat, law, breakable=False, fixed=mesh.points[:, 1] < 1e-12)
    solid.v[:, 0] = np.where(solid.fixed, 0.0, 0.05 * solid.X[:, 1])
    dt = fdem.stable_time_step(solid)
    energies = []
    for k in range(4000):
        fdem.step(solid, dt)
        if k % 100 == 99:  # velocity Verlet: v at x
            energies.append(
                fdem.strain_energy(solid, solid.x)
                + fdem.joint_energy(solid, solid.x)
                + 0.5 * float(np.sum(solid.mass[:, None] * solid.v**2))
            )
    e = np.array(energies)
    assert e.min() > 0 and (e.max() - e.min()) / e.mean() < 2e-3


def test_joint_normal_law_peak_and_cut_off():
    h = np.full(400, 0.02)
    op = 2 * 0.02 * LAW.tensile_strength / LAW.penalty
    o = np.linspace(-op, 3 * op, 400)
    sigma, tau, D = fdem.joint_stresses(o, np.zeros_like(o), h, LAW, np.zeros_like(o))
    assert sigma.max() <= LAW.tensile_strength * (1 + 1e-12)  # tension cut-off
    k = np.argmin(np.abs(o - op))
    s_peak, _, _ = fdem.joint_stresses(np.array([op]), np.zeros(1), h[:1], LAW, np.zeros(1))
    assert s_peak[0] == pytest.approx(LAW.tensile_strength, rel=1e-12)  # peak at f_t
    assert np.all(tau == 0) and D[k] == pytest.approx(0.0, abs=1e-2)
    # initial stiffness equals the penalty over the element size, on both sides of o = 0
    small = np.array([-1e-12, 1e-12]) * op
    s_small, _, _ = fdem.joint_stresses(small, np.zeros(2), h[:2], LAW, np.zeros(2))
    np.testing.assert_allclose(s_small / small, LAW.penalty / 0.02, rtol=1e-9)


@pytest.mark.parametrize("softening, ratio", [("calibrated", 1.0), ("published", 3 * 0.386307)])
def test_energy_of_softening_branch_is_fracture_energy_times_length(softening, ratio):
    """Open a two-triangle joint quasi-statically until it breaks; the work beyond the peak
    is G_f times the crack length (calibrated), or 1.159 G_f with the published o_t."""
    # G_f large enough that neither softening length is floored at 2 o_p
    law = fdem.JointLaw(2e10, 4e6, 1.4e7, 30.0, 100.0, softening=softening)
    L = 0.05
    mesh = fdem.TriMesh(
        np.array([[0, 0], [L, 0], [L, 0.04], [0, 0.04]], float), np.array([[0, 1, 2], [0, 2, 3]])
    )
    solid = fdem.build_solid(mesh, MAT, law)
    _, _, n, _, _ = fdem.joint_kinematics(solid, solid.X)
    side2 = np.arange(3, 6)  # nodes of the second triangle: rigidly translated along n
    h = solid.joint_h[0]
    op = 2 * h * law.tensile_strength / law.penalty
    ot = law.softening_length(np.array(op), np.array(law.tensile_strength))
    openings = np.linspace(0, op + 1.02 * ot, 4001)
    work_total, work_peak = 0.0, 0.0
    f_prev = 0.0
    for k, o in enumerate(openings):
        x = solid.X.copy()
        x[side2] += o * n[0]
        f = fdem.joint_forces(solid, x)
        pull = -float(np.sum(f[side2] @ n[0]))  # force we apply to hold the opening
        if k:
            dw = 0.5 * (pull + f_prev) * (o - openings[k - 1])
            work_total += dw
            if o > op:
                work_peak += dw
        f_prev = pull
    assert solid.broken[0]
    crack_length = np.hypot(L, 0.04)
    assert work_peak == pytest.approx(ratio * law.fracture_energy * crack_length, rel=2e-3)
    assert abs(f_prev) == 0.0  # broken in tension: no force


def test_mohr_coulomb_shear_strength():
    h = np.full(3, 0.02)
    op = 2 * 0.02 * LAW.tensile_strength / LAW.penalty
    o = np.array([-0.5 * op, -2.0 * op, 0.2 * op])  # compression, more compression, tension
    sigma0, _, _ = fdem.joint_stresses(o, np.zeros(3), h, LAW, np.zeros(3))
    fs = np.where(sigma0 < 0, LAW.cohesion - sigma0 * np.tan(np.radians(30.0)), LAW.cohesion)
    sp = 2 * h * fs / LAW.penalty
    _, tau, D = fdem.joint_stresses(o, sp, h, LAW, np.zeros(3))  # at the elastic shear limit
    np.testing.assert_allclose(tau, fs, rtol=1e-12)
    assert tau[1] > tau[0] > tau[2] == pytest.approx(LAW.cohesion)
    assert np.all(D == 0)


def test_damage_is_irreversible():
    h = np.full(1, 0.02)
    op = 2 * 0.02 * LAW.tensile_strength / LAW.penalty
    _, _, D1 = fdem.joint_stresses(np.array([3 * op]), np.zeros(1), h, LAW, np.zeros(1))
    s2, _, D2 = fdem.joint_stresses(np.array([0.5 * op]), np.zeros(1), h, LAW, D1)
    assert D2[0] == D1[0] > 0
    assert s2[0] < (2 * 0.5 - 0.25) * LAW.tensile_strength


def test_mesh_with_hole_is_valid_and_joints_pair_copies():
    mesh = fdem.square_with_hole_mesh(1.0, 0.2, 40, 10)
    area = fdem.triangle_areas(mesh.points, mesh.triangles).sum()
    assert area == pytest.approx(4.0 - np.pi * 0.2**2, rel=5e-3)  # polygonal hole
    solid = fdem.build_solid(mesh, MAT, LAW)
    n_edges = 3 * mesh.triangles.shape[0]
    n_boundary = 2 * 40
    assert solid.joints.shape[0] == (n_edges - n_boundary) // 2


@pytest.mark.parametrize("breakable, contact", [(False, False), (True, False), (True, True)])
def test_compiled_forces_equal_numpy_reference(breakable, contact):
    hole = fdem.square_with_hole_mesh(1.0, 0.2, 24, 6)
    # with contact: a second, overlapping copy of the block, not joined to the first
    mesh = (
        hole
        if not contact
        else fdem.TriMesh(
            np.vstack([hole.points, hole.points + [0.013, 0.007]]),
            np.vstack([hole.triangles, hole.triangles + hole.points.shape[0]]),
        )
    )
    a = fdem.build_solid(mesh, MAT, LAW, breakable=breakable, contact=contact)
    b = fdem.build_solid(mesh, MAT, LAW, breakable=breakable, backend="numba", contact=contact)
    rng = np.random.default_rng(4)
    h = a.joint_h.min()
    op = 2 * h * LAW.tensile_strength / LAW.penalty
    x = a.X + 3 * op * rng.normal(size=a.X.shape)  # openings around and past the peak
    if contact:
        assert np.count_nonzero(fdem.contact_forces(a, x).any(axis=1)) > 100
    v = rng.normal(size=x.shape)
    fa, da, _ = fdem.internal_forces(a, x, v)
    fb, db, _ = fdem.internal_forces(b, x, v)
    np.testing.assert_allclose(fb, fa, rtol=0, atol=1e-12 * np.abs(fa).max())
    np.testing.assert_array_equal(b.damage, a.damage)
    np.testing.assert_allclose(db, da, rtol=0, atol=1e-12 * np.abs(fa).max())
    np.testing.assert_allclose(b.fracture_dissipated, a.fracture_dissipated, rtol=1e-10)
    assert np.isclose(fdem.contact_energy(b, x), fdem.contact_energy(a, x), rtol=1e-12)
    if breakable:
        assert a.broken.any() and (a.damage > 0).any()


def two_blocks(gap, speed, backend="numba"):
    """Two separate 2 x 2 blocks on a line, closing at ``2 speed``."""
    left = fdem.rectangle_mesh(0.0, 0.1, 0.0, 0.1, 2, 2)
    right = fdem.rectangle_mesh(0.1 + gap, 0.2 + gap, 0.01, 0.11, 2, 2)
    mesh = fdem.TriMesh(
        np.vstack([left.points, right.points]),
        np.vstack([left.triangles, right.triangles + left.points.shape[0]]),
    )
    solid = fdem.build_solid(mesh, MAT, LAW, breakable=False, contact=True, backend=backend)
    solid.v[: 3 * left.triangles.shape[0], 0] = speed
    solid.v[3 * left.triangles.shape[0] :, 0] = -speed
    return solid


def test_fragments_bounce_off_each_other_conserving_momentum():
    solid = two_blocks(gap=1e-3, speed=5.0)
    kinetic = lambda: 0.5 * np.sum(solid.mass[:, None] * solid.v**2)
    e0, p0 = kinetic(), (solid.mass[:, None] * solid.v).sum(axis=0)
    scale = np.sum(solid.mass * np.abs(solid.v[:, 0]))
    dt = fdem.stable_time_step(solid, safety=0.1)
    n_left = solid.n_triangles // 2 * 3
    deepest = 0.0
    for _ in range(int(2e-3 / 5.0 / dt) + 6000):
        fdem.step(solid, dt)
        overlap = solid.x[:n_left, 0].max() - solid.x[n_left:, 0].min()
        deepest = max(deepest, overlap)
    np.testing.assert_allclose((solid.mass[:, None] * solid.v).sum(axis=0), p0, atol=1e-12 * scale)
    # the dashpot takes energy, never gives: the blocks come back slower, not faster
    xi = fdem.CONTACT_DAMPING
    single = 5.0 * np.exp(-np.pi * xi / np.sqrt(1 - xi**2))  # one damped spring's rebound
    vx_left = np.average(solid.v[:n_left, 0], weights=solid.mass[:n_left])
    assert -5.0 < vx_left < -single
    energy = kinetic() + fdem.strain_energy(solid, solid.x) + fdem.joint_energy(solid, solid.x)
    assert energy < e0
    # what the blocks lost is what the dashpots dissipated (the contact is a potential)
    stored = energy + fdem.contact_energy(solid, solid.x)
    assert solid.contact_dissipated > 0.1 * e0
    np.testing.assert_allclose(stored + solid.contact_dissipated, e0, rtol=2e-2)  # measured 0.988
    # the three facing nodes store the kinetic energy as penalty energy 3 p d^2 / 2
    assert 0 < deepest < 2 * np.sqrt(2 * e0 / (3 * LAW.penalty))


def test_contact_verlet_list_follows_the_reference_through_a_collision(monkeypatch):
    """The compiled contact reuses its candidate list until a node has moved half the skin:
    through a whole impact the trajectory equals the numpy reference (which searches
    every step) to round-off, with far fewer list builds than steps."""
    monkeypatch.setattr(fdem_kernels, "CONTACT_SKIN", 0.1)  # 5 mm: rebuilds mid-impact
    a, b = two_blocks(gap=1e-3, speed=50.0, backend="numpy"), two_blocks(gap=1e-3, speed=50.0)
    dt = fdem.stable_time_step(a, safety=0.1)
    steps = int(2e-4 / dt)  # 1 cm of travel: several rebuilds
    touched = rebuilt_in_contact = 0
    for _ in range(steps):
        fdem.step(a, dt)
        builds = b.contact_builds
        fdem.step(b, dt)
        in_contact = bool(fdem.contact_forces(a, a.x).any())
        touched += in_contact
        rebuilt_in_contact += in_contact and b.contact_builds > builds
    np.testing.assert_allclose(b.x, a.x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.v, a.v, rtol=0, atol=1e-9 * 50.0)
    assert touched > 50 and rebuilt_in_contact >= 1  # a list built mid-impact, too
    assert 3 <= b.contact_builds < steps / 10


def test_contact_force_is_penalty_depth_minus_dashpot_along_the_nearest_edge():
    square = fdem.rectangle_mesh(0.0, 1.0, 0.0, 1.0, 1, 1)
    probe = fdem.TriMesh(
        np.array([[0.3, -0.05], [0.4, -0.05], [0.35, -0.5]]) + [0, 0.07], np.array([[0, 2, 1]])
    )
    mesh = fdem.TriMesh(
        np.vstack([square.points, probe.points]), np.vstack([square.triangles, probe.triangles + 4])
    )
    solid = fdem.build_solid(mesh, MAT, LAW, breakable=False, contact=True)
    v = np.zeros_like(solid.x)
    v[6:9] = [0.0, 2.0]  # the probe moves up, deeper into the square: the dashpot adds
    f = fdem.contact_forces(solid, solid.x, v)
    c = 2 * fdem.CONTACT_DAMPING * np.sqrt(LAW.penalty * solid.mass[6])
    inside = np.flatnonzero(np.abs(f[6:9, 1]) > 0) + 6  # probe nodes at y = 0.02
    assert inside.size == 2
    np.testing.assert_allclose(f[inside], [[0.0, -(LAW.penalty * 0.02 + c * 2.0)]] * 2, rtol=1e-12)
    np.testing.assert_allclose(f.sum(axis=0), 0.0, atol=1e-6)
    b = fdem.build_solid(mesh, MAT, LAW, breakable=False, contact=True, backend="numba")
    np.testing.assert_allclose(
        fdem.internal_forces(b, solid.x, v)[0],
        fdem.internal_forces(solid, solid.x, v)[0],
        atol=1e-6,
    )


def test_joint_stresses_are_the_derivatives_of_its_potential():
    """Intact points below the peak (no damage change): sigma = d phi / d o and
    tau = d phi / d s by central differences; broken points carry nothing (the fragment
    contact takes over)."""
    h, L = 0.02, 0.05
    op = 2 * h * LAW.tensile_strength / LAW.penalty
    rng = np.random.default_rng(3)
    o = np.r_[rng.uniform(-2, 0.9, 20) * op, rng.uniform(-3, 0, 20) * op]
    s = np.r_[rng.uniform(-0.9, 0.9, 20) * op, rng.uniform(-1.2, 1.2, 20) * L]
    hh = np.full(40, h)
    D = fdem.joint_state(o, s, hh, LAW, np.r_[np.zeros(20), np.ones(20)]).damage

    def phi(o_, s_):
        return fdem.joint_state(o_, s_, hh, LAW, D).energy

    st = fdem.joint_state(o, s, hh, LAW, D)
    eps = 1e-7 * op
    # intact points in compression have a Mohr-Coulomb shear strength that depends on
    # sigma: no potential of (o, s) there (friction); checked where o >= 0 and when broken
    ok = (o >= 0) | (D >= 1)
    assert ok.sum() >= 25
    dphi_do = (phi(o + eps, s) - phi(o - eps, s)) / (2 * eps)
    np.testing.assert_allclose(st.sigma[ok], dphi_do[ok], rtol=1e-5, atol=4.0)
    dphi_ds = (phi(o, s + eps) - phi(o, s - eps)) / (2 * eps)
    np.testing.assert_allclose(st.tau[ok], dphi_ds[ok], rtol=1e-5, atol=4.0)
    assert np.all(st.dissipated == 0.0)
    assert np.all(st.sigma[D >= 1] == 0) and np.all(st.energy[D >= 1] == 0)


def test_a_joint_opened_to_failure_dissipates_its_fracture_energy():
    """Monotonic mode-I opening in small steps: the dissipation summed over the steps
    plus the energy still stored equals the work of the normal stress, and at failure
    both are the area under the law: ``2/3 f_t o_p`` to the peak, then ``f_t o_t int z``
    (``= G_f`` for the calibrated softening length ``o_t``)."""
    h = 0.02
    op = 2 * h * LAW.tensile_strength / LAW.penalty
    o = np.linspace(0.0, 1.5 * LAW.softening_length(op, LAW.tensile_strength), 20001)
    st = fdem.joint_state(o[:1], np.zeros(1), np.full(1, h), LAW, np.zeros(1))
    dissipated, work, stored = 0.0, 0.0, []
    for k in range(1, o.size):
        sigma_prev = st.sigma[0]
        st = fdem.joint_state(o[k : k + 1], np.zeros(1), np.full(1, h), LAW, st.damage)
        dissipated += st.dissipated[0]
        work += 0.5 * (sigma_prev + st.sigma[0]) * (o[k] - o[k - 1])
        stored.append(st.energy[0] + dissipated - work)
    assert st.damage[0] == 1.0 and st.energy[0] == 0.0
    assert np.max(np.abs(stored)) < 1e-3 * LAW.fracture_energy
    ft, ot = LAW.tensile_strength, LAW.softening_length(op, LAW.tensile_strength)
    area = ft * op * 2 / 3 + ft * ot * fdem.z_integral()
    np.testing.assert_allclose(dissipated, area, rtol=1e-3)
    if ot > 2 * op:  # not floored
        np.testing.assert_allclose(ft * ot * fdem.z_integral(), LAW.fracture_energy)


def test_element_damping_is_viscous_objective_and_dissipates_what_the_block_loses():
    """Rigid motion: no damping force; the compiled forces equal the numpy ones; a block
    set vibrating (free, no contact) loses its kinetic + strain energy to the damping,
    and what the damping dissipated closes the balance to 1 %."""
    mat = fdem.SolidMaterial(2340.0, 2.65e10, 0.25, damping_ratio=0.05)
    mesh = fdem.rectangle_mesh(0.0, 0.1, 0.0, 0.1, 4, 4)
    a = fdem.build_solid(mesh, mat, LAW, breakable=False)
    b = fdem.build_solid(mesh, mat, LAW, breakable=False, backend="numba")
    th = 0.3
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    spin = 2.0 * np.stack([-a.X[:, 1], a.X[:, 0]], 1) @ R.T + [1.0, -3.0]
    assert np.abs(fdem.damping_forces(a, a.X @ R.T, spin)).max() < 1e-9
    rng = np.random.default_rng(2)
    x, v = a.X + 1e-5 * rng.normal(size=a.X.shape), rng.normal(size=a.X.shape)
    for fa, fb in zip(fdem.internal_forces(a, x, v), fdem.internal_forces(b, x, v)):
        np.testing.assert_allclose(fb, fa, rtol=0, atol=1e-12 * np.abs(fa).max() + 1e-300)
    b.v[:] = 0.5 * np.stack([b.X[:, 0] - 0.05, 0.05 - b.X[:, 1]], 1)  # a squeezing mode
    energy = lambda: (
        0.5 * np.sum(b.mass[:, None] * b.v**2)
        + fdem.strain_energy(b, b.x)
        + fdem.joint_energy(b, b.x)
    )
    e0 = energy()
    dt = fdem.stable_time_step(b, 0.1)
    for _ in range(4000):
        fdem.step(b, dt)
    assert energy() < 0.5 * e0 and b.damping_dissipated > 0.4 * e0
    np.testing.assert_allclose(energy() + b.damping_dissipated, e0, rtol=1e-2)


@pytest.mark.parametrize("n", [8, 16])
def test_damping_length_is_one_viscosity_whose_dissipation_rate_is_the_analytic_one(n):
    """A shear velocity field ``v = (0, A sin(k x))`` on the unit square: the viscous
    stress of :func:`fdem.damping_forces` dissipates ``-f . v = eta A^2 k^2 / 4`` (the
    integral of ``2 eta |D|^2``, ``D_xy = A k cos(k x) / 2``), with one viscosity
    ``eta = 2 xi L sqrt(E rho)`` on every mesh when ``damping_length = L`` is set; with
    each element's own size instead, the viscosity falls with the mesh."""
    L, xi, A, k = 0.2, 0.1, 2.0, np.pi
    mat = fdem.SolidMaterial(2340.0, 2.65e10, 0.25, damping_ratio=xi, damping_length=L)
    mesh = fdem.rectangle_mesh(0.0, 1.0, 0.0, 1.0, n, n)
    solid = fdem.build_solid(mesh, mat, LAW, breakable=False)
    eta = 2 * xi * L * np.sqrt(mat.youngs_modulus * mat.density)
    np.testing.assert_allclose(solid.element_viscosity, eta, rtol=1e-14)
    v = np.stack([np.zeros(solid.X.shape[0]), A * np.sin(k * solid.X[:, 0])], 1)
    rate = -np.sum(fdem.damping_forces(solid, solid.X, v) * v)
    np.testing.assert_allclose(rate, eta * A**2 * k**2 / 4, rtol=3.0 / n**2)
    own = fdem.build_solid(mesh, fdem.SolidMaterial(2340.0, 2.65e10, 0.25, xi), LAW, False)
    h = np.sqrt(2 * own.area0)
    np.testing.assert_allclose(own.element_viscosity, eta * h / L, rtol=1e-14)


def linearised_step(solid: fdem.FDEMSolid, dt: float) -> np.ndarray:
    """Amplification matrix of :func:`fdem.step` linearised about the rest state, on the
    free unknowns in mass-scaled coordinates: ``w' = w - dt (K x + C w)``, ``x' = x + dt w'``
    (``w`` the half-step velocity), ``K`` and ``C`` assembled column by column from
    central differences of the forces."""
    free = np.flatnonzero(np.repeat(~solid.fixed, 2))
    s = 1.0 / np.sqrt(np.repeat(solid.mass, 2)[free])
    n, eps = free.size, 1e-9
    K, C = np.zeros((n, n)), np.zeros((n, n))
    for j in range(n):
        u = np.zeros(solid.X.size)
        u[free[j]] = s[j]
        u = u.reshape(solid.X.shape)
        elastic = [
            fdem.element_forces(solid, solid.X + d * u) + fdem.joint_forces(solid, solid.X + d * u)
            for d in (eps, -eps)
        ]
        K[:, j] = -s * (elastic[0] - elastic[1]).ravel()[free] / (2 * eps)
        C[:, j] = -s * fdem.damping_forces(solid, solid.X, u).ravel()[free]
    eye = np.eye(n)
    return np.block([[eye - dt * dt * K, dt * (eye - dt * C)], [-dt * K, eye - dt * C]])


def spectral_radius(A: np.ndarray) -> float:
    return float(np.abs(np.linalg.eigvals(A)).max())


@pytest.mark.parametrize("damping", ["none", "shared_modes", "mesh"])
def test_stable_time_step_is_the_limit_of_the_linearised_step(damping):
    """The linearised step's spectral radius (eigenvalues of the whole amplification
    matrix, not the Lanczos estimate the function uses) at the computed limit: undamped,
    and for one triangle of Poisson ratio 0 (whose damping matrix is a multiple of its
    stiffness: the modes are shared), 1 just inside it and above 1 just beyond it; a
    damped, jointed mesh (modes not shared) stays within 1 at the limit."""
    mat = {
        "none": MAT,
        "shared_modes": fdem.SolidMaterial(2340.0, 2.65e10, 0.0, damping_ratio=0.4),
        "mesh": fdem.SolidMaterial(2340.0, 2.65e10, 0.25, damping_ratio=0.3, damping_length=0.2),
    }[damping]
    if damping == "shared_modes":
        mesh = fdem.TriMesh(np.array([[0.0, 0.0], [1.0, 0.1], [0.3, 0.8]]), np.array([[0, 1, 2]]))
    else:
        mesh = fdem.rectangle_mesh(0.0, 1.0, 0.0, 0.5, 4, 2)
    solid = fdem.build_solid(mesh, mat, LAW, breakable=False, fixed=mesh.points[:, 0] < 1e-12)
    limit = fdem.stable_time_step(solid, 1.0)
    assert spectral_radius(linearised_step(solid, 0.999 * limit)) <= 1 + 1e-9
    if damping == "mesh":
        assert spectral_radius(linearised_step(solid, limit)) <= 1 + 1e-9
    else:
        assert spectral_radius(linearised_step(solid, 1.01 * limit)) > 1 + 1e-3
    assert fdem.stable_time_step(solid, 0.5) == pytest.approx(0.5 * limit, rel=1e-12)


def test_the_step_beyond_its_limit_grows_and_within_it_does_not():
    """:func:`fdem.step` itself from a small random displacement of a jointed beam: 40
    steps at 0.98 of the computed limit keep it within a few times its size, at 1.02
    they multiply it a thousandfold (the highest mode's amplification is about 1.5 per
    step there)."""
    mesh = fdem.rectangle_mesh(0, 0.2, 0, 0.6, 3, 9)
    grown = []
    for factor in (0.98, 1.02):
        solid = fdem.build_solid(mesh, MAT, LAW, breakable=False, fixed=mesh.points[:, 1] < 1e-12)
        u0 = 1e-12 * np.random.default_rng(1).standard_normal(solid.X.shape)
        u0[solid.fixed] = 0.0
        solid.x = solid.X + u0
        dt = fdem.stable_time_step(solid, factor)
        for _ in range(40):
            fdem.step(solid, dt)
        grown.append(np.abs(solid.x - solid.X).max() / np.abs(u0).max())
    assert grown[0] < 10 and grown[1] > 1e3
