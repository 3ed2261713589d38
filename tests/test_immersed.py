"""Tests of the immersed-body coupling: geometry on the grid, exchange, conservation."""

from __future__ import annotations

import numpy as np
import pytest

from rombench.fom import fdem
from rombench.fom.coupling import immersed as im
from rombench.fom.gas import euler as eu

PERIODIC = {"left": "periodic", "right": "periodic", "bottom": "periodic", "top": "periodic"}
MAT = fdem.SolidMaterial(density=20.0, youngs_modulus=2e3, poisson_ratio=0.3)
LAW = fdem.JointLaw(2e4, 1e3, 1e3, 30.0, 1.0)


def block(x0, x1, y0, y1, nx, ny, breakable=False):
    return fdem.build_solid(fdem.rectangle_mesh(x0, x1, y0, y1, nx, ny), MAT, LAW, breakable)


def test_coverage_of_grid_aligned_and_half_cells():
    grid = eu.Grid(10, 5, 0, 1, 0, 0.5)
    solid = block(0.2, 0.5, 0.1, 0.3, 3, 2)  # exactly cells i = 2..4, j = 1..2
    cov = im.coverage(solid.x, grid, samples=4)
    expect = np.zeros((5, 10))
    expect[1:3, 2:5] = 1.0
    np.testing.assert_array_equal(cov.fraction, expect)
    solid = block(0.2, 0.55, 0.1, 0.3, 3, 2)  # half of column i = 5 too
    cov = im.coverage(solid.x, grid, samples=4)
    np.testing.assert_array_equal(cov.fraction[1:3, 5], [0.5, 0.5])


def test_covered_area_converges_to_solid_area():
    grid = eu.Grid(40, 40, 0, 1, 0, 1)
    mesh = fdem.square_with_hole_mesh(0.3, 0.1, 40, 8, centre=(0.5, 0.5))
    solid = fdem.build_solid(mesh, MAT, LAW)
    area = fdem.triangle_areas(mesh.points, mesh.triangles).sum()
    for S, tol in ((4, 0.01), (8, 0.003)):
        cov = im.coverage(solid.x, grid, samples=S)
        assert cov.fraction.sum() * grid.cell_area == pytest.approx(area, rel=tol)
        assert cov.fraction.max() <= 1.0


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_margin_closes_a_gap_narrower_than_twice_it(backend):
    grid = eu.Grid(10, 10, 0, 1, 0, 1)  # S = 4: sample columns at x = 0.4875, 0.5125, ...
    left = fdem.rectangle_mesh(0.2, 0.48, 0.2, 0.8, 3, 6)
    right = fdem.rectangle_mesh(0.495, 0.8, 0.2, 0.8, 3, 6)
    x = np.concatenate([block_x(left), block_x(right)])
    ds = grid.dx / 4
    open_ = im.coverage(x, grid, 4, backend)
    np.testing.assert_array_equal(open_.fraction[2:8, 4], 0.75)  # the gap holds a sample column
    closed = im.coverage(x, grid, 4, backend, margin=0.35 * ds)  # 0.0075 from the left block
    np.testing.assert_array_equal(closed.fraction[2:8, 4], 1.0)
    assert closed.fraction[:, 1].sum() == open_.fraction[:, 1].sum()  # 0.2 - 0.35 ds: no sample
    np.testing.assert_allclose(closed.weights.sum(axis=1), 1.0)
    assert closed.weights.min() >= 0.0


def block_x(mesh):
    return mesh.points[mesh.triangles].reshape(-1, 2)


def test_solid_velocity_and_distribution():
    grid = eu.Grid(10, 10, 0, 1, 0, 1)
    solid = block(0.23, 0.61, 0.3, 0.72, 4, 4)
    solid.v[:] = [0.3, -0.2]
    cov = im.coverage(solid.x, grid)
    us = im.solid_velocity(cov, solid.v, grid)
    covered = cov.fraction > 0
    np.testing.assert_allclose(us[:, covered], np.array([[0.3], [-0.2]]) * np.ones(covered.sum()))
    assert np.all(us[:, ~covered] == 0)
    rng = np.random.default_rng(0)
    J = rng.normal(size=(2, 10, 10)) * covered
    nodal = im.distribute(cov, J, solid.x.shape[0])
    np.testing.assert_allclose(nodal.sum(axis=0), J.sum(axis=(1, 2)), rtol=1e-13)


def test_brinkman_relaxation_is_exact_and_heats():
    rho = np.array([[1.0, 2.0]])
    W = np.stack([rho, np.array([[1.0, -0.5]]), np.array([[0.0, 0.3]]), np.array([[1.0, 0.1]])])
    gas = eu.Gas()
    U = eu.conservative(W, gas)
    us = np.array([[[0.2, 0.0]], [[0.1, 0.0]]])
    b = np.array([[1.0, 0.5]])
    U1, dM = im.brinkman(U, b, us, dt=0.01, eta=0.005)
    a = np.exp(-b * 0.01 / 0.005)
    u1 = eu.primitive(U1, gas)
    np.testing.assert_allclose(u1[1:3], us + (W[1:3] - us) * a)
    heat = rho * (1 - a**2) / 2 * np.sum((us - W[1:3]) ** 2, axis=0)
    internal = lambda V: V[3] - 0.5 * np.sum(V[1:3] ** 2, axis=0) / V[0]
    np.testing.assert_allclose(internal(U1) - internal(U), heat, rtol=1e-12)
    np.testing.assert_allclose(U1[1:3] - U[1:3], dM)


def test_two_way_relaxation_conserves_the_pairs_momentum_and_heats():
    gas = eu.Gas()
    W = np.stack(
        [
            np.array([[1.0, 3.0]]),
            np.array([[1.0, -0.5]]),
            np.array([[0.0, 0.3]]),
            np.array([[1.0, 0.1]]),
        ]
    )
    U = eu.conservative(W, gas)
    us = np.array([[[0.2, 0.0]], [[0.1, 0.0]]])
    b, rho_s = np.array([[1.0, 0.25]]), 2.0
    U1, dM = im.brinkman(U, b, us, dt=0.01, eta=0.005, solid_density=rho_s)
    us1 = us - dM / (rho_s * b)  # the solid's velocity after taking -dM
    np.testing.assert_allclose(U1[1:3] + rho_s * b * us1, U[1:3] + rho_s * b * us)
    r = W[0] / (rho_s * b)
    a = np.exp(-b * (1 + r) * 0.01 / 0.005)
    u1 = eu.primitive(U1, gas)[1:3]
    np.testing.assert_allclose(u1 - us1, a * (W[1:3] - us))
    kinetic = lambda rho, v: 0.5 * rho * np.sum(v**2, axis=0)
    loss = (
        kinetic(W[0], W[1:3]) + kinetic(rho_s * b, us) - kinetic(W[0], u1) - kinetic(rho_s * b, us1)
    )
    internal = lambda V: V[3] - 0.5 * np.sum(V[1:3] ** 2, axis=0) / V[0]
    assert np.all(loss > 0)
    np.testing.assert_allclose(internal(U1) - internal(U), loss, rtol=1e-12)
    heavy, _ = im.brinkman(U, b, us, 0.01, 0.005, solid_density=1e12)
    np.testing.assert_allclose(heavy, im.brinkman(U, b, us, 0.01, 0.005)[0], rtol=1e-10)


def test_a_light_body_is_carried_by_the_flow_without_overshoot():
    light = fdem.SolidMaterial(density=0.02, youngs_modulus=2e3, poisson_ratio=0.3)
    solid = fdem.build_solid(fdem.rectangle_mesh(0.4, 0.5, 0.45, 0.55, 2, 2), light, LAW)

    def W(grid):
        X, _ = grid.centres()
        return np.stack([1.0 + 0 * X, 0.5 + 0 * X, 0 * X, 1.0 + 0 * X])

    run_box(solid, W, 0.05, eta=1e-4)  # gas 50 times heavier than the body in its cells
    assert np.all(np.abs(solid.v[:, 0] - 0.5) < 0.05) and np.abs(solid.v[:, 1]).max() < 0.05


def run_box(solid, W, t_end, eta=1e-3, **coupling_options):
    gas = eu.Gas(1.4, 1.0)
    grid = eu.Grid(24, 24, 0, 1, 0, 1)
    coupling = im.Coupling(solid, grid, relaxation_time=eta, **coupling_options)
    U0 = eu.conservative(W(grid), gas)
    out, _ = eu.run(U0, [t_end], gas, grid, PERIODIC, eu.Scheme("minmod", 2, 0.4), source=coupling)
    return grid, U0, out[-1], coupling


@pytest.mark.parametrize("options", [{}, {"seal": True, "margin": 0.25}])
def test_gas_plus_solid_momentum_conserved_to_round_off(options):
    solid = block(0.35, 0.65, 0.4, 0.6, 6, 4)
    p0 = (solid.mass[:, None] * solid.v).sum(axis=0)

    def W(grid):
        X, Y = grid.centres()
        r = np.hypot(X - 0.2, Y - 0.5)
        return np.stack([1 + 0 * X, 0.2 + 0 * X, 0 * X, 1 + 4 * (r < 0.1)])

    grid, U0, U, coupling = run_box(solid, W, 0.15, **options)
    p_gas0 = U0[1:3].sum(axis=(1, 2)) * grid.cell_area
    p_gas = U[1:3].sum(axis=(1, 2)) * grid.cell_area
    p_solid = (solid.mass[:, None] * solid.v).sum(axis=0) + coupling.in_transit
    scale = np.abs(U0[1:3]).sum() * grid.cell_area
    np.testing.assert_allclose(p_gas + p_solid, p_gas0 + p0, atol=1e-13 * scale)
    assert np.linalg.norm(p_solid) > 1e-3 * scale  # the blast and the wind did push the block
    assert U[0].sum() == pytest.approx(U0[0].sum(), rel=1e-14)
    e0 = U0[3].sum() * grid.cell_area
    e = (
        U[3].sum() * grid.cell_area
        + 0.5 * np.sum(solid.mass[:, None] * solid.v**2)
        + (fdem.strain_energy(solid, solid.x) + fdem.joint_energy(solid, solid.x))
    )
    assert e == pytest.approx(e0, rel=2e-4)


def test_sealed_body_keeps_its_gas_out_of_the_flow():
    solid = block(0.25, 0.75, 0.25, 0.75, 5, 5)

    def W(grid):
        X, Y = grid.centres()
        return np.stack([1 + 0 * X, 0 * X, 0 * X, 1 + 9 * (np.hypot(X - 0.1, Y - 0.5) < 0.08)])

    grid = eu.Grid(24, 24, 0, 1, 0, 1)
    inner = im.coverage(solid.x, grid).fraction >= 1.0
    inner[1:-1, 1:-1] = (
        inner[1:-1, 1:-1] & inner[:-2, 1:-1] & inner[2:, 1:-1] & inner[1:-1, :-2] & inner[1:-1, 2:]
    )  # closed cells whose four faces are closed
    _, U0, sealed, _ = run_box(solid, W, 0.2, seal=True)
    np.testing.assert_array_equal(sealed[0][inner], U0[0][inner])  # no mass in or out
    _, _, leaky, _ = run_box(block(0.25, 0.75, 0.25, 0.75, 5, 5), W, 0.2)
    assert np.abs(leaky[0][inner] - U0[0][inner]).max() > 1e-3  # the wave goes through


def test_body_moving_with_uniform_flow_changes_nothing():
    solid = block(0.3, 0.6, 0.3, 0.6, 3, 3)
    solid.v[:] = [0.4, 0.1]

    def W(grid):
        X, _ = grid.centres()
        return np.stack([1.2 + 0 * X, 0.4 + 0 * X, 0.1 + 0 * X, 1.0 + 0 * X])

    _, U0, U, coupling = run_box(solid, W, 0.1)
    np.testing.assert_allclose(U, U0, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(solid.v, np.broadcast_to([0.4, 0.1], solid.v.shape), atol=1e-12)
    # on its own clock, within half a solid step of the gas's
    assert abs(coupling.solid_time - 0.1) <= 0.5 * coupling.dt_solid
    shift = coupling.solid_time * np.array([0.4, 0.1])
    np.testing.assert_allclose(solid.x - solid.X, np.broadcast_to(shift, solid.x.shape), atol=1e-12)


def test_compiled_coverage_velocity_and_distribution_equal_numpy():
    grid = eu.Grid(30, 30, 0, 1, 0, 1)
    mesh = fdem.square_with_hole_mesh(0.3, 0.1, 24, 6, centre=(0.5, 0.5))
    solid = fdem.build_solid(mesh, MAT, LAW)
    rng = np.random.default_rng(5)
    solid.x = solid.X + 0.004 * rng.normal(size=solid.X.shape)  # overlaps and gaps
    solid.v = rng.normal(size=solid.X.shape)
    a = im.coverage(solid.x, grid, 4, "numpy")
    b = im.coverage(solid.x, grid, 4, "numba")
    np.testing.assert_array_equal(a.fraction, b.fraction)
    np.testing.assert_array_equal(a.triangle, b.triangle)
    np.testing.assert_allclose(b.weights, a.weights, atol=1e-14)
    np.testing.assert_allclose(
        im.solid_velocity(b, solid.v, grid, "numba"),
        im.solid_velocity(a, solid.v, grid, "numpy"),
        atol=1e-13,
    )
    J = rng.normal(size=(2, 30, 30))
    np.testing.assert_allclose(
        im.distribute(b, J, solid.x.shape[0], "numba"),
        im.distribute(a, J, solid.x.shape[0], "numpy"),
        atol=1e-13,
    )


def cracked_block(gap: float):
    """A 0.4 x 0.4 breakable block cut at x = 0.51 (its joints there broken) and its right
    half moved by ``gap``: a straight crack of height 0.4, open by ``gap``, inside one
    column of cells of a 24 x 24 or a 40 x 40 grid on the unit square (0.5 < x < 0.525)."""
    solid = block(0.31, 0.71, 0.31, 0.71, 4, 4, breakable=True)
    X = solid.X[solid.joints]  # (nj, 4, 2)
    cut = np.all(np.isclose(X[:, :, 0], 0.51), axis=1)
    solid.damage[cut] = 1.0
    right = np.repeat(solid.X.reshape(-1, 3, 2).mean(axis=1)[:, 0] > 0.51, 3)
    solid.x[right, 0] += gap
    return solid, cut, right


def test_gas_in_an_open_crack_pushes_its_faces_apart_with_p_times_their_length():
    grid = eu.Grid(40, 40, 0, 1, 0, 1)  # S = 4: samples 1/160 apart
    pressure = np.full((40, 40), 3.0)
    for gap, loaded in ((0.0, False), (0.002, False), (0.01, True), (0.03, False)):
        solid, cut, right = cracked_block(gap)
        cov = im.coverage(solid.x, grid, 4, margin=0.25 / 160)
        load = im.crack_load(solid, cov, grid, pressure)
        if not loaded:  # closed, open by less than a sample spacing (no gas reaches it),
            # or wider than a cell (the grid resolves it: the relaxation pushes each face)
            assert load.cell.size == 0
            continue
        assert load.cell.size == cut.sum() == 4
        assert np.all(load.cell % 40 == 20)  # the column that holds the crack
        f = np.zeros_like(solid.x)
        np.add.at(f, load.nodes.ravel(), load.force.reshape(-1, 2))
        np.testing.assert_allclose(f[right].sum(axis=0), [3.0 * 0.4, 0.0], atol=1e-12)
        np.testing.assert_allclose(f[~right].sum(axis=0), [-3.0 * 0.4, 0.0], atol=1e-12)
        np.testing.assert_allclose(np.abs(f[:, 1]).max(), 0.0, atol=1e-12)  # normal to the faces
    intact = block(0.31, 0.71, 0.31, 0.71, 4, 4, breakable=True)
    intact.x[np.repeat(intact.X.reshape(-1, 3, 2).mean(axis=1)[:, 0] > 0.51, 3), 0] += 0.01
    cov = im.coverage(intact.x, grid, 4)
    assert im.crack_load(intact, cov, grid, pressure).cell.size == 0  # unbroken joints: none


def test_gas_in_an_open_crack_conserves_momentum_and_energy_and_opens_it():
    gas = eu.Gas(1.4, 1.0)

    def W(grid):
        X, _ = grid.centres()
        return np.stack([1 + 0 * X, 0 * X, 0 * X, 2 + 0 * X])

    moved = {}
    for crack_gas in (None, gas):
        solid, _, right = cracked_block(0.01)
        e0 = 0.5 * np.sum(solid.mass[:, None] * solid.v**2) + fdem.strain_energy(solid, solid.x)
        grid, U0, U, coupling = run_box(solid, W, 0.01, gas=crack_gas, reference_pressure=1.0)
        p_solid = (solid.mass[:, None] * solid.v).sum(axis=0) + coupling.in_transit
        p_gas = U[1:3].sum(axis=(1, 2)) * grid.cell_area
        np.testing.assert_allclose(p_gas + p_solid, 0.0, atol=1e-13)
        e = (
            U[3].sum() * grid.cell_area
            + 0.5 * np.sum(solid.mass[:, None] * solid.v**2)
            + fdem.strain_energy(solid, solid.x)
            + fdem.joint_energy(solid, solid.x)
            + solid.fracture_dissipated
        )
        assert e == pytest.approx(U0[3].sum() * grid.cell_area + e0, rel=1e-6)
        moved[crack_gas is None] = (solid.x - solid.X)[right, 0].mean() - 0.01
    # uniform gas at rest: without the crack pressure nothing happens; with it the gauge
    # pressure of 1 on the 0.4 high faces accelerates each half (mass 20 x 0.08) by 0.25,
    # so the halves move apart by t^2 / 8 each (within 10 %: the gas in the cells they
    # enter and leave follows them, and the crack's gas cools as it opens)
    assert abs(moved[True]) < 1e-12
    assert moved[False] == pytest.approx(0.5 * 0.25 * 0.01**2, rel=0.1)


def test_solid_keeps_its_own_clock_under_irregular_gas_steps():
    """Gas steps from a tenth of a solid step to 2.7 of them: the solid takes whole steps
    of ``dt_solid`` only, stays within half a step of the gas's time, and the impulses of
    the steps too short to move it wait (``in_transit``) without breaking gas + solid
    momentum (to round-off) or energy (the exchange pays the work exactly)."""
    grid = eu.Grid(12, 12, 0, 1, 0, 1)
    solid = block(0.3, 0.6, 0.3, 0.6, 3, 3)
    coupling = im.Coupling(solid, grid, relaxation_time=1e-2, samples=4)
    X, _ = grid.centres()
    U = eu.conservative(np.stack([1 + 0 * X, 0.5 + 0 * X, 0 * X, 1 + 0 * X]), eu.Gas(1.4, 1.0))
    A = grid.cell_area

    def momentum(U):
        return U[1:3].sum(axis=(1, 2)) * A + (solid.mass[:, None] * solid.v).sum(0)

    def energy(U):
        kinetic = 0.5 * np.sum(solid.mass[:, None] * solid.v**2)
        elastic = fdem.strain_energy(solid, solid.x) + fdem.joint_energy(solid, solid.x)
        return U[3].sum() * A + kinetic + elastic

    p0, e0 = momentum(U), energy(U)
    t, waited = 0.0, 0
    for dt in coupling.dt_solid * np.tile([0.1, 0.3, 2.7, 0.2, 1.0, 0.45], 5):
        U = coupling(U, t, dt)
        t += dt
        waited += bool(np.any(coupling.in_transit))
        assert abs(coupling.solid_time - t) <= 0.5 * coupling.dt_solid * (1 + 1e-12)
        np.testing.assert_allclose(momentum(U) + coupling.in_transit, p0, rtol=1e-13, atol=1e-15)
    assert waited > 0 and np.abs(solid.v).max() > 1e-3  # some waited; the wind moved it
    assert coupling.substeps * coupling.dt_solid == pytest.approx(coupling.solid_time)
    # the exchange pays the work exactly; what is left is the solid's own time error
    solid_energy = energy(U) - U[3].sum() * A
    assert abs(energy(U) - e0) < 1e-3 * solid_energy
