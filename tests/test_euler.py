"""Verification of the finite-volume gas solver against exact solutions and conservation."""

from __future__ import annotations

import numpy as np
import pytest

from rombench.fom.gas import euler as eu
from rombench.fom.gas.riemann import State, sample, star_state

WALLS = {"left": "wall", "right": "wall", "bottom": "wall", "top": "wall"}
PERIODIC = {"left": "periodic", "right": "periodic", "bottom": "periodic", "top": "periodic"}
R_AIR = 287.05
AMBIENT = eu.FarField(density=1.2, pressure=1.0)


def riemann_1d(grid: eu.Grid, gas: eu.Gas, left: State, right: State, axis: str):
    """Initial state of a planar Riemann problem with the interface at the grid's middle."""
    X, Y = grid.centres()
    s = X - 0.5 * (grid.x0 + grid.x1) if axis == "x" else Y - 0.5 * (grid.y0 + grid.y1)
    lo = s < 0
    u = np.where(lo, left.u, right.u)
    W = np.stack(
        [
            np.where(lo, left.rho, right.rho),
            u if axis == "x" else 0 * u,
            u if axis == "y" else 0 * u,
            np.where(lo, left.p, right.p),
        ]
    )
    return eu.conservative(W, gas), s


def test_exact_riemann_solver_matches_published_star_states():
    # Sod (Toro Table 4.2: p* = 0.30313, u* = 0.92745) and the blast of docs/study.md
    p, u = star_state(State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1))
    assert p == pytest.approx(0.30313, abs=1e-5) and u == pytest.approx(0.92745, abs=1e-5)
    hot = State(1e9 / (R_AIR * 1000.0), 0.0, 1e9)
    cold = State(101325.0 / (R_AIR * 273.15), 0.0, 101325.0)
    p, u = star_state(hot, cold)
    assert p == pytest.approx(4.68e6, rel=2e-3) and u == pytest.approx(1697.0, rel=1e-3)


@pytest.mark.parametrize("axis", ["x", "y"])
def test_sod_converges_to_exact_solution(axis):
    gas = eu.Gas(1.4, 1.0)
    left, right = State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1)
    errors = []
    for n in (100, 200):
        grid = eu.Grid(n, 2, 0, 1, 0, 2 / n) if axis == "x" else eu.Grid(2, n, 0, 2 / n, 0, 1)
        U0, s = riemann_1d(grid, gas, left, right, axis)
        out, log = eu.run(U0, [0.2], gas, grid, WALLS, eu.Scheme("mc", 2, 0.5))
        exact = sample(left, right, s.ravel() / 0.2)
        rho = eu.primitive(out[-1], gas)[0].ravel()
        errors.append(np.mean(np.abs(rho - exact[0])))
        assert log.t[-1] == 0.2 and max(log.fallback) == 0
    assert errors[0] < 6e-3 and errors[1] < 0.65 * errors[0]


def test_x_and_y_sweeps_are_the_same_operator():
    gas = eu.Gas(1.4, 1.0)
    rng = np.random.default_rng(1)
    grid = eu.Grid(12, 12, 0, 1, 0, 1)
    W = np.stack(
        [
            1 + 0.3 * rng.random((12, 12)),
            rng.normal(size=(12, 12)),
            rng.normal(size=(12, 12)),
            1 + 0.3 * rng.random((12, 12)),
        ]
    )
    bc = {"left": "wall", "right": "open", "bottom": "wall", "top": "open"}
    for g in (gas, eu.Gas(1.4, 1.0, viscosity=0.05)):
        L = eu.rhs(eu.conservative(W, g), g, grid, bc, "mc")
        Wt = W[[0, 2, 1, 3]].transpose(0, 2, 1)
        Lt = eu.rhs(eu.conservative(Wt, g), g, grid, bc, "mc")
        np.testing.assert_allclose(Lt[[0, 2, 1, 3]].transpose(0, 2, 1), L, rtol=1e-12, atol=1e-12)


def test_planar_blast_reaches_exact_star_state():
    gas = eu.Gas(1.4, R_AIR)
    hot = State(1e9 / (R_AIR * 1000.0), 0.0, 1e9)
    cold = State(101325.0 / (R_AIR * 273.15), 0.0, 101325.0)
    grid = eu.Grid(1600, 2, 0, 1, 0, 2 / 1600)
    U0, s = riemann_1d(grid, gas, hot, cold, "x")
    t = 1e-4
    out, _ = eu.run(
        U0, [t], gas, grid, dict(WALLS, left="open", right="open"), eu.Scheme("mc", 2, 0.5)
    )
    W = eu.primitive(out[-1], gas)[:, 0]
    p_star, u_star = star_state(hot, cold)
    exact = sample(hot, cold, s[0] / t)
    assert np.mean(np.abs(W[3] - exact[2])) / hot.p < 1e-3
    # the star region (from the fan's tail to the shock), three cells in from either end
    star = np.flatnonzero(np.isclose(exact[2], p_star, rtol=1e-12))
    plateau = star[3:-3]
    assert plateau.size > 10
    # density ratio 2700 across the contact: a start-up dip next to it, the rest converged
    assert np.median(W[3][plateau]) == pytest.approx(p_star, rel=0.01)
    assert np.median(W[1][plateau]) == pytest.approx(u_star, rel=0.01)
    assert np.mean(np.abs(W[3][plateau] / p_star - 1) < 0.03) > 0.7


@pytest.mark.parametrize("flux", eu.FLUXES)
@pytest.mark.parametrize("viscosity", [0.0, 0.02])
def test_closed_box_conserves_mass_and_energy_to_round_off(viscosity, flux):
    gas = eu.Gas(1.4, 1.0, viscosity=viscosity)
    grid = eu.Grid(24, 16, 0, 1.5, 0, 1)
    X, Y = grid.centres()
    r = np.hypot(X - 0.5, Y - 0.4)
    W = np.stack([1 + 0.5 * (r < 0.2), 0.3 * np.sin(3 * Y), 0 * X, 1 + 9 * (r < 0.2)])
    U0 = eu.conservative(W, gas)
    if flux == "hllc_hlle":  # the blob's pressure jump puts HLLE faces beside it
        assert all(m.any() for m in eu.hlle_faces(eu.pad(W, WALLS)))
    out, _ = eu.run(U0, [0.05, 0.1], gas, grid, WALLS, eu.Scheme("mc", 3, 0.5, flux=flux))
    for U in out:
        assert abs(U[0].sum() - U0[0].sum()) <= 1e-13 * U0[0].sum()
        assert abs(U[3].sum() - U0[3].sum()) <= 1e-13 * U0[3].sum()


def test_periodic_box_conserves_momentum_to_round_off():
    gas = eu.Gas(1.4, 1.0, viscosity=0.01)
    rng = np.random.default_rng(0)
    grid = eu.Grid(16, 16, 0, 1, 0, 1)
    W = np.stack(
        [
            1 + 0.2 * rng.random((16, 16)),
            0.5 + 0.1 * rng.normal(size=(16, 16)),
            0.1 * rng.normal(size=(16, 16)),
            1 + 0.2 * rng.random((16, 16)),
        ]
    )
    U0 = eu.conservative(W, gas)
    out, _ = eu.run(U0, [0.1], gas, grid, PERIODIC, eu.Scheme("minmod", 2, 0.5))
    scale = np.abs(U0).sum(axis=(1, 2))
    np.testing.assert_allclose(
        out[-1].sum(axis=(1, 2)), U0.sum(axis=(1, 2)), rtol=0, atol=1e-13 * scale.max()
    )


@pytest.mark.parametrize(
    "bc", [PERIODIC, {"left": "open", "right": "open", "bottom": "wall", "top": "open"}]
)
def test_uniform_flow_stays_uniform(bc):
    gas = eu.Gas(1.4, 1.0, viscosity=0.01)
    grid = eu.Grid(10, 8, 0, 1, 0, 1)
    W = np.stack(
        [np.full((8, 10), 1.3), np.full((8, 10), 0.7), np.zeros((8, 10)), np.full((8, 10), 2.0)]
    )
    U0 = eu.conservative(W, gas)
    out, _ = eu.run(U0, [0.2], gas, grid, bc, eu.Scheme("mc", 2, 0.5))
    np.testing.assert_allclose(out[-1], U0, rtol=1e-13, atol=1e-13)


def test_cylindrical_blast_at_extreme_pressure_ratio_stays_positive():
    """1e5 pressure ratio (beyond the blasting scene's 1e4): no invalid cell, no NaN."""
    gas = eu.Gas(1.4, R_AIR)
    grid = eu.Grid(40, 40, 0, 1, 0, 1)
    X, Y = grid.centres()
    inside = np.hypot(X - 0.5, Y - 0.5) < 0.15
    p = np.where(inside, 1e10, 1e5)
    W = np.stack([p / (R_AIR * np.where(inside, 1000.0, 273.15)), 0 * X, 0 * X, p])
    U0 = eu.conservative(W, gas)
    times = np.linspace(0, 2e-4, 5)[1:]
    out, log = eu.run(U0, times, gas, grid, dict(WALLS, right="open"), eu.Scheme("mc", 2, 0.5))
    assert np.isclose(log.t[-1], times[-1]) and np.all(np.isfinite(out))
    assert not any(eu.invalid_cells(U, gas).any() for U in out)
    W_end = eu.primitive(out[-1], gas)
    assert W_end[3].max() < 1e10 and W_end[3].min() > 0


def test_outputs_land_exactly_on_requested_times():
    gas = eu.Gas(1.4, 1.0)
    grid = eu.Grid(20, 4, 0, 1, 0, 0.2)
    U0, _ = riemann_1d(grid, gas, State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), "x")
    times = [0.0, 0.013, 0.05, 0.0500001]
    out, log = eu.run(U0, times, gas, grid, WALLS, eu.Scheme())
    assert out.shape[0] == len(times)
    # every output time is the end of a step, exactly (not within round-off)
    assert [t for t in times if t > 0] == [t for t in log.t if t in set(times)]
    assert log.t[-1] == times[-1]


def test_invalid_state_stops_with_time_and_cell():
    gas = eu.Gas(1.4, 1.0)
    grid = eu.Grid(8, 8, 0, 1, 0, 1)
    W = np.stack([np.ones((8, 8)), np.zeros((8, 8)), np.zeros((8, 8)), np.ones((8, 8))])
    U0 = eu.conservative(W, gas)

    def drain(U, t, dt):  # a source that removes all energy from cell (i=5, j=2) at t > 0.02
        if t > 0.02:
            U = U.copy()
            U[3, 2, 5] = -1.0
        return U

    with pytest.raises(eu.FlowStateError, match=r"cell \(i=5, j=2\).*p = "):
        eu.run(U0, [0.1], gas, grid, WALLS, eu.Scheme(), source=drain)
    bad = U0.copy()
    bad[0, 3, 1] = np.nan
    with pytest.raises(eu.FlowStateError, match=r"t = 0 in cell \(i=1, j=3\)"):
        eu.run(bad, [0.1], gas, grid, WALLS, eu.Scheme())


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="periodic must be set on both"):
        eu.check_boundaries({"left": "periodic", "right": "open", "bottom": "wall", "top": "wall"})
    with pytest.raises(ValueError, match="kind must be one of"):
        eu.check_boundaries({"left": "slip", "right": "open", "bottom": "wall", "top": "wall"})
    with pytest.raises(ValueError, match="limiter"):
        eu.Scheme(limiter="superbee")
    with pytest.raises(ValueError, match="cfl"):
        eu.Scheme(cfl=1.5)
    with pytest.raises(ValueError, match="flux must be one of"):
        eu.Scheme(flux="roe")


@pytest.mark.parametrize("viscosity", [0.0, 0.05])
@pytest.mark.parametrize("limiter", ["none", "minmod", "vanleer", "mc"])
@pytest.mark.parametrize(
    "bc",
    [
        {"left": "wall", "right": "open", "bottom": "wall", "top": "open"},
        {"left": "periodic", "right": "periodic", "bottom": "open", "top": "wall"},
        {"left": AMBIENT, "right": AMBIENT, "bottom": "wall", "top": AMBIENT},
    ],
    ids=["wall-open", "periodic-open-wall", "far_field"],
)
@pytest.mark.parametrize("flux", eu.FLUXES)
def test_compiled_rhs_equals_numpy_reference(limiter, viscosity, bc, flux):
    gas = eu.Gas(1.4, 1.0, viscosity=viscosity)
    rng = np.random.default_rng(3)
    grid = eu.Grid(13, 9, 0, 1.3, 0, 0.9)
    W = np.stack(
        [
            1 + 0.5 * rng.random((9, 13)),
            rng.normal(size=(9, 13)),
            rng.normal(size=(9, 13)),
            1 + 0.5 * rng.random((9, 13)),
        ]
    )
    W[0, 3, 4], W[3, 5, 5] = 1e-3, 1e-4  # faces next to these fall back to first order
    U = eu.conservative(W, gas)
    if flux == "hllc_hlle":  # the low-pressure cells make their neighbours' faces HLLE
        from rombench.fom.gas import kernels

        faces = eu.hlle_faces(eu.pad(W, bc))
        assert all(m.any() for m in faces)
        for ref_faces, fast_faces in zip(
            faces, kernels.hlle_faces(eu.pad(W, bc), eu.SHOCK_PRESSURE_RATIO)
        ):
            np.testing.assert_array_equal(fast_faces, ref_faces)
    edges = np.zeros((2, 4, 4))
    ref = eu.rhs(U, gas, grid, bc, limiter, "numpy", None, flux, edges[0])
    fast = eu.rhs(U, gas, grid, bc, limiter, "numba", None, flux, edges[1])
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-14 * np.abs(ref).max())
    np.testing.assert_allclose(edges[1], edges[0], rtol=0, atol=1e-13 * np.abs(edges).max())
    # what leaves through the sides is what the cells lose
    np.testing.assert_allclose(
        edges[0].sum(axis=0), -ref.sum(axis=(1, 2)) * grid.cell_area, atol=1e-12 * np.abs(ref).max()
    )


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_sealed_faces_are_slip_walls_on_both_sides(backend):
    """A sealed face passes no mass or energy; each of its cells sees a slip wall (its own
    wall pressure as momentum), reported in ``wall_rate``: without those rates the update
    is the open one minus exactly the sealed faces' fluxes; gas at rest stays at rest;
    the compiled backend equals numpy."""
    gas = eu.Gas(1.4, 1.0, viscosity=0.01)
    rng = np.random.default_rng(4)
    grid = eu.Grid(12, 10, 0, 1.2, 0, 1.0)
    W = np.stack(
        [
            1 + 0.5 * rng.random((10, 12)),
            rng.normal(size=(10, 12)),
            rng.normal(size=(10, 12)),
            1 + 0.5 * rng.random((10, 12)),
        ]
    )
    U = eu.conservative(W, gas)
    closed = np.zeros((10, 12), bool)
    closed[3:7, 4:9] = True
    sealed = eu.sealed_faces(closed)
    bc = {"left": "periodic", "right": "periodic", "bottom": "open", "top": "wall"}
    walls = np.zeros((2, 2, 10, 12))
    ref = eu.rhs(U, gas, grid, bc, "mc", "numpy", sealed, wall_rate=walls[0])
    out = eu.rhs(U, gas, grid, bc, "mc", backend, sealed, wall_rate=walls[1])
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-13 * np.abs(ref).max())
    np.testing.assert_allclose(walls[1], walls[0], rtol=0, atol=1e-13 * np.abs(ref).max())
    inner = (slice(4, 6), slice(5, 8))  # cells with four sealed faces
    np.testing.assert_array_equal(ref[0][inner], 0.0)
    np.testing.assert_array_equal(ref[3][inner], 0.0)
    np.testing.assert_allclose(ref[1:3][(slice(None), *inner)], walls[0][(slice(None), *inner)])
    assert np.abs(walls[0][(slice(None), *inner)]).min() > 0
    Fx, Fy = eu.fluxes(U, gas, grid, bc, "mc")
    open_ = eu.rhs(U, gas, grid, bc, "mc", "numpy")
    extra = np.zeros_like(open_)  # closing a face removes its flux from its two cells
    sx, sy = sealed
    for jj, ff in zip(*np.nonzero(sx)):
        extra[:, jj, ff - 1] += Fx[:, jj, ff] / grid.dx
        extra[:, jj, ff] -= Fx[:, jj, ff] / grid.dx
    for jj, ii in zip(*np.nonzero(sy)):
        extra[:, jj - 1, ii] += Fy[:, jj, ii] / grid.dy
        extra[:, jj, ii] -= Fy[:, jj, ii] / grid.dy
    without_walls = ref.copy()
    without_walls[1:3] -= walls[0]
    np.testing.assert_allclose(without_walls, open_ + extra, atol=1e-13 * np.abs(ref).max())
    rest = eu.conservative(
        np.stack([np.full((10, 12), 1.3), 0 * W[1], 0 * W[2], 0 * W[0] + 2.0]), gas
    )
    still = eu.rhs(rest, gas, grid, bc, "mc", backend, sealed)
    np.testing.assert_allclose(still, 0.0, atol=1e-13)


def test_compiled_backend_runs_sod_like_the_reference():
    gas = eu.Gas(1.4, 1.0)
    grid = eu.Grid(60, 2, 0, 1, 0, 2 / 60)
    U0, _ = riemann_1d(grid, gas, State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), "x")
    a, _ = eu.run(U0, [0.2], gas, grid, WALLS, eu.Scheme("mc", 2, 0.5, "numpy"))
    b, _ = eu.run(U0, [0.2], gas, grid, WALLS, eu.Scheme("mc", 2, 0.5, "numba"))
    np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12)


# ----------------------------------------------------------------------------- carbuncle


def row_spread(U: np.ndarray, gas: eu.Gas) -> float:
    """Largest density difference between the rows of a planar flow, relative to the largest
    density: round-off for a scheme that keeps a planar flow planar."""
    rho = eu.primitive(U, gas)[0]
    return float(np.max(np.abs(rho - rho.mean(axis=0))) / rho.max())


def test_hllc_hlle_keeps_a_strong_planar_riemann_problem_planar():
    """Toro's test 3 (pressure ratio 1e5) across a 400 x 8 channel: HLLC's row-to-row
    round-off grows by eight orders by t = 0.02 (odd-even decoupling at the strong shock);
    with HLLE on the faces beside the shock the rows stay equal to round-off."""
    gas = eu.Gas(1.4, 1.0)
    grid = eu.Grid(400, 8, 0, 1, 0, 8 / 400)
    U0, _ = riemann_1d(grid, gas, State(1.0, 0.0, 1000.0), State(1.0, 0.0, 0.01), "x")
    spread = {}
    for flux in eu.FLUXES:
        out, log = eu.run(U0, [0.02], gas, grid, WALLS, eu.Scheme("minmod", 2, 0.4, "numba", flux))
        assert log.t[-1] == 0.02
        spread[flux] = row_spread(out[-1], gas)
    assert spread["hllc"] > 1e-7  # the instability the switch cures is there
    assert spread["hllc_hlle"] < 1e-10
    # the library without a config: its default flux is the stable one, the config's
    from rombench.config import validate_config

    out, _ = eu.run(U0, [0.02], gas, grid, WALLS, eu.Scheme(backend="numba"))
    assert row_spread(out[-1], gas) < 1e-10
    scene = validate_config({"study": "t", "scenes": {"immersed_wall": {}}})["scenes"]
    assert eu.Scheme().flux == scene["immersed_wall"]["scheme"]["flux"]


def test_hllc_hlle_passes_quirks_odd_even_decoupling_test():
    """Quirk (1994): a Mach 6 shock down a channel whose centreline density ahead of the
    shock is perturbed by 1e-6. HLLC lets the perturbation grow to a carbuncle (10 % of the
    density, |v| of 0.1 or more, by t = 0.08); the hybrid keeps it at its initial size."""
    gas, g, M = eu.Gas(1.4, 1.0), 1.4, 6.0
    pr = 1 + 2 * g / (g + 1) * (M**2 - 1)  # Rankine-Hugoniot, into rho 1.4, p 1 (c = 1)
    rr = (g + 1) * M**2 / ((g - 1) * M**2 + 2)
    grid = eu.Grid(400, 20, 0, 1, 0, 20 / 400)
    X, _ = grid.centres()
    behind = X < 0.1
    W = np.stack(
        [
            np.where(behind, 1.4 * rr, 1.4),
            np.where(behind, M * (1 - 1 / rr), 0.0),
            0 * X,
            np.where(behind, pr, 1.0),
        ]
    )
    W[0, 10] *= 1 + 1e-6 * ~behind[10]
    bc = {"left": "open", "right": "open", "bottom": "wall", "top": "wall"}
    result = {}
    for flux in eu.FLUXES:
        out, _ = eu.run(
            eu.conservative(W, gas),
            [0.08],
            gas,
            grid,
            bc,
            eu.Scheme("minmod", 2, 0.4, "numba", flux),
        )
        result[flux] = (row_spread(out[-1], gas), np.abs(eu.primitive(out[-1], gas)[2]).max())
    assert result["hllc"][0] > 1e-2 and result["hllc"][1] > 0.1
    assert result["hllc_hlle"][0] < 2e-6 and result["hllc_hlle"][1] < 1e-5


@pytest.mark.parametrize("axis", ["x", "y"])
def test_hllc_hlle_is_hllc_on_a_planar_sod_problem(axis):
    """In a planar flow the faces beside the shock that take HLLE carry the same flux as
    HLLC (equal states on both sides), so Sod's solution, its contact included, and its
    convergence (test_sod_converges_to_exact_solution) are HLLC's to round-off."""
    gas = eu.Gas(1.4, 1.0)
    n = 200
    grid = eu.Grid(n, 4, 0, 1, 0, 4 / n) if axis == "x" else eu.Grid(4, n, 0, 4 / n, 0, 1)
    U0, _ = riemann_1d(grid, gas, State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), axis)
    out = {
        flux: eu.run(U0, [0.2], gas, grid, WALLS, eu.Scheme("mc", 2, 0.5, "numpy", flux))[0][-1]
        for flux in eu.FLUXES
    }
    assert any(m.any() for m in eu.hlle_faces(eu.pad(eu.primitive(U0, gas), WALLS)))
    np.testing.assert_allclose(out["hllc_hlle"], out["hllc"], rtol=0, atol=1e-13)


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_outflow_per_side_closes_the_box_totals(backend):
    """A blast in a box open on two sides, a wall and a far field: totals plus what
    :func:`advance` says left through the sides stay constant to round-off; a uniform
    stream through a channel leaves by its downstream side at exactly rho u H per time."""
    gas = eu.Gas(1.4, R_AIR)
    grid = eu.Grid(30, 20, 0, 1.5, 0, 1)
    X, Y = grid.centres()
    inside = np.hypot(X - 0.5, Y - 0.4) < 0.2
    p = np.where(inside, 1e6, 1e5)
    U0 = eu.conservative(np.stack([p / (R_AIR * 300.0), 0 * X, 0 * X, p]), gas)
    far = eu.FarField(1e5 / (R_AIR * 300.0), 1e5)
    bc = {"left": "open", "right": far, "bottom": "wall", "top": "open"}
    out = np.zeros((4, 4))
    U = eu.advance(U0, 0.0, 2e-3, gas, grid, bc, eu.Scheme("minmod", 3, 0.4, backend), outflow=out)
    total = lambda V: V.sum(axis=(1, 2)) * grid.cell_area
    scale = np.abs(total(U0)).max(axis=0)
    np.testing.assert_allclose(total(U) + out.sum(axis=0), total(U0), atol=1e-13 * scale)
    assert np.all(out[[0, 1, 3], 0] > 0) and out[2, 0] == 0.0  # the wall passes no mass
    channel = {"left": "open", "right": "open", "bottom": "periodic", "top": "periodic"}
    W = np.stack([np.full((20, 30), 1.3), np.full((20, 30), 0.7), 0 * X, np.full((20, 30), 2e5)])
    out = np.zeros((4, 4))
    eu.advance(
        eu.conservative(W, gas),
        0.0,
        0.01,
        gas,
        grid,
        channel,
        eu.Scheme(backend=backend),
        outflow=out,
    )
    np.testing.assert_allclose(out[1, 0], 1.3 * 0.7 * 1.0 * 0.01, rtol=1e-12)
    np.testing.assert_allclose(out[0, 0], -1.3 * 0.7 * 1.0 * 0.01, rtol=1e-12)


def test_far_field_keeps_the_ambient_gas_and_passes_a_supersonic_stream():
    far = eu.FarField(1.29, 101325.0)
    W = np.stack(
        [np.full((3, 4), 1.29), np.zeros((3, 4)), np.zeros((3, 4)), np.full((3, 4), 101325.0)]
    )
    for normal, outward in ((1, 1.0), (1, -1.0), (2, 1.0)):
        np.testing.assert_allclose(eu.far_field_state(W, normal, outward, far, 1.4), W, rtol=1e-14)
    fast = W.copy()
    fast[1] = 800.0  # supersonic out through the right, in through the left
    np.testing.assert_array_equal(eu.far_field_state(fast, 1, 1.0, far, 1.4), fast)
    ambient = eu.far_field_state(fast, 1, -1.0, far, 1.4)
    np.testing.assert_allclose(ambient[[0, 3]], W[[0, 3]])
    np.testing.assert_array_equal(ambient[1], 0.0)


def blast_in_box(width: float, n: int, boundary, t_end: list[float]) -> list[np.ndarray]:
    """The borehole gas of the blasting scene (1 GPa, 1000 K, r = 0.2 m) alone in a
    ``width`` square box of ``n`` x ``n`` cells: the primitive states at ``t_end``."""
    gas = eu.Gas(1.4, R_AIR, 0.1, 0.72)
    grid = eu.Grid(n, n, -width / 2, width / 2, -width / 2, width / 2)
    X, Y = grid.centres()
    inside = np.hypot(X, Y) < 0.2
    p = np.where(inside, 1e9, 101325.0)
    W = np.stack([p / (R_AIR * np.where(inside, 1000.0, 273.15)), 0 * X, 0 * X, p])
    far = eu.FarField(101325.0 / (R_AIR * 273.15), 101325.0)
    bc = eu.check_boundaries({side: boundary for side in eu.SIDES}, far)
    out, _ = eu.run(
        eu.conservative(W, gas),
        t_end,
        gas,
        grid,
        bc,
        eu.Scheme("minmod", 2, 0.4, "numba", "hllc_hlle"),
    )
    return [eu.primitive(U, gas) for U in out]


@pytest.mark.slow
def test_blast_box_boundaries_against_a_three_times_larger_box():
    """The 3 m box of the blasting scene against a 9 m box at the same spacing, inside
    the 3 m region (docs/study.md, boundaries): the transmissive (``open``) box follows
    the larger one (mean pressure difference under 5 % of its mean at 20 ms; measured
    0.4 %), and the larger box's centre is still far below ambient (1.4 %: the blast
    over-expands; measured 0.1 % at 50 ms in a 15 m box). The characteristic far field
    pulls the box back to ambient (within 10 % at 50 ms; measured 0.97), which the larger
    box shows is too early: it reflects the over-expansion as a compression."""
    big = blast_in_box(9.0, 132, "open", [0.02])[0][:, 44:88, 44:88]
    small = blast_in_box(3.0, 44, "open", [0.02])[0]
    for k in (0, 3):
        assert np.abs(small[k] - big[k]).mean() < 0.05 * np.abs(big[k]).mean()
    assert big[3].mean() < 0.05 * 101325.0
    far = blast_in_box(3.0, 44, "far_field", [0.02, 0.05])
    assert np.all(np.abs(far[1][3] / 101325.0 - 1.0) < 0.1)
    assert np.abs(far[0][3] - big[3]).mean() > np.abs(big[3]).mean()
