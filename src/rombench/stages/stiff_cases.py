"""Numerical stability on stiff and extreme cases: measured, with a verdict per case.

Each family returns rows ``{family, case, measured..., verdict, note}`` with verdict
``stable``, ``degraded`` (the figure or number that shows it in ``note``) or ``fails``
(the message a user sees):

- :func:`pod_spectrum`: the method of snapshots against the thin SVD on snapshots whose
  singular values span ``10^-decades``: orthonormality and reconstruction errors;
- :func:`rbf_shape_sweep`: the NIROM's shape parameter over decades (ridge off and on),
  with the kernel's condition number and the roll-out error of each;
- :func:`long_rollout`: a NIROM trained on the first half of a run and rolled out over all
  of it (twice its training window): where and how it leaves the training range;
- :func:`pressure_ratios`: the blasting geometry in a closed box at explosive pressure
  ratios from 1e2 up: positivity margin, conservation of mass, and how the step shrinks;
- :func:`ml_variants`: the [GROM] network on one fold, scaled against unscaled data,
  float32 against float64, and the spread over seeds.
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd

from rombench.fom.coupling import budget
from rombench.fom.coupling import fluid_solid as fs
from rombench.fom.gas import euler as eu
from rombench.rom import metrics
from rombench.rom import nirom as nr
from rombench.rom.pod import pod

log = logging.getLogger(__name__)


def pod_spectrum(n_values: int, n_snapshots: int, decades: float, seed: int = 0) -> list[dict]:
    """Snapshots ``Q diag(s) V^T`` with ``s`` log-spaced from 1 to ``10^-decades``."""
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(n_values, n_snapshots)))
    V, _ = np.linalg.qr(rng.normal(size=(n_snapshots, n_snapshots)))
    s = np.logspace(0, -decades, n_snapshots)
    X = (Q * s) @ V.T  # (values, snapshots)
    rows = []
    for method in ("svd", "snapshots"):
        b = pod(X.T, "nomean", method)
        ortho = float(np.abs(b.modes.T @ b.modes - np.eye(b.size)).max())
        recon = float(np.linalg.norm(X - b.modes @ (b.modes.T @ X)) / np.linalg.norm(X))
        smallest = float(b.singular_values[-1])
        rel = np.abs(b.singular_values - s[: b.size]) / s[: b.size]
        accurate = int(np.count_nonzero(rel < 1e-2))
        ok = ortho < 1e-10 and recon < 1e-12
        rows.append(
            {
                "family": "pod",
                "case": f"{method}, spectrum to 1e-{decades:g}",
                "modes_kept": b.size,
                "modes_accurate_1pct": accurate,
                "smallest_sigma": smallest,
                "orthonormality_error": ortho,
                "reconstruction_error": recon,
                "verdict": "stable" if ok else "degraded",
                "note": (
                    f"keeps {b.size} of {n_snapshots} modes, {accurate} with sigma "
                    f"within 1 %; relative reconstruction error {recon:.1e}"
                ),
            }
        )
    return rows


def _rollout_error(model: nr.NIROM, truth: dict) -> tuple[int, float, str]:
    """Levels reached, mean pressure RMSE relative to the pressure's range, message."""
    n = truth["pressure"].shape[0] - 1
    initial = {v: a[0] for v, a in truth.items()}
    message = ""
    try:
        states = model.rollout(initial, n)
    except nr.RolloutError as exc:
        states, message = exc.states, str(exc)
    p = model.reconstruct(states)["pressure"]
    ref = truth["pressure"][: p.shape[0]]
    scale = float(np.ptp(truth["pressure"])) or 1.0
    return p.shape[0] - 1, float(nr.rmse_over_time(p, ref).mean()) / scale, message


def rbf_shape_sweep(
    train: dict, centering: str, modes: int, factors: list[float], ridges: list[float], scaling: str
) -> list[dict]:
    """Shape parameter ``factor x`` the mean distance of the training states."""
    n = train["pressure"].shape[0] - 1
    rows = []
    for ridge in ridges:
        for f in factors:
            row = {
                "family": "nirom_sigma",
                "case": f"sigma {f:g} x mean distance, ridge {ridge:g}",
                "sigma_factor": f,
                "ridge": ridge,
            }
            try:
                model = nr.fit_nirom(
                    train,
                    centering,
                    modes,
                    {"rule": "mean_distance", "factor": f},
                    scaling,
                    ridge,
                    pod_method="snapshots",
                    cap_modes=True,
                )
            except nr.RBFConditioningError as exc:
                rows.append(
                    {
                        **row,
                        "condition_number": exc.condition_number,
                        "levels_reached": 0,
                        "relative_rmse": np.nan,
                        "verdict": "fails",
                        "note": str(exc),
                    }
                )
                continue
            reached, err, message = _rollout_error(model, train)
            verdict = "stable" if reached == n and err < 0.05 else "degraded"
            rows.append(
                {
                    **row,
                    "condition_number": model.condition_number,
                    "levels_reached": reached,
                    "relative_rmse": err,
                    "verdict": verdict,
                    "note": message
                    or f"mean pressure RMSE {err:.2%} of the range (figure rbf_shape_parameter)",
                }
            )
    return rows


def long_rollout(truth: dict, centering: str, modes: int, sigma: dict, scaling: str) -> dict:
    """Train on the first half of the levels, roll out all of them."""
    n = truth["pressure"].shape[0]
    half = {v: a[: n // 2 + 1] for v, a in truth.items()}
    model = nr.fit_nirom(
        half, centering, modes, sigma, scaling, pod_method="snapshots", cap_modes=True
    )
    reached, err, message = _rollout_error(model, truth)
    return {
        "family": "nirom_long",
        "case": f"trained on levels 0..{n // 2}, rolled out to {n - 1}",
        "levels_reached": reached,
        "relative_rmse": err,
        "verdict": "stable" if reached == n - 1 else "degraded",
        "note": message or f"all {n - 1} levels, mean pressure RMSE {err:.2%} of the range",
    }


def pressure_ratios(build, ratios: list[float], t_end: float) -> list[dict]:
    """``build(ratio)`` gives the closed-box problem; each is run to ``t_end`` and its
    smallest pressure and density, and its energy budget (rombench.fom.coupling.budget),
    are taken over 11 equally spaced outputs: a budget off by more than the problem's
    tolerance makes the row ``degraded``, a run stopped by it ``fails``."""
    rows = []
    for r in ratios:
        problem = build(r)
        problem.output_times = np.linspace(0.0, t_end, 11)  # positivity checked at each
        gas = problem.gas
        mass0 = problem.U0[0].sum()
        row = {"family": "fluid", "case": f"pressure ratio {r:.0e}", "pressure_ratio": r}
        try:
            result = fs.simulate(problem)
        except (eu.FlowStateError, FloatingPointError) as exc:  # EnergyBudgetError too
            rows.append({**row, "verdict": "fails", "note": str(exc)})
            continue
        energy, _ = budget.totals(result.budget)
        off = float(np.abs(energy / energy[0] - 1.0).max())
        W = result.W.min(axis=(0, 2, 3))  # smallest density, ..., pressure over the outputs
        dt = np.asarray(result.step_log.dt)
        p0 = float(eu.primitive(problem.U0, gas)[3].min())
        row.update(
            {
                "gas_steps": dt.size,
                "fallback_steps": int(np.count_nonzero(result.step_log.fallback)),
                "dt_first": float(dt[0]),
                "dt_min": float(dt.min()),
                "min_pressure_ratio": float(W[3]) / p0,
                "min_density": float(W[0]),
                "mass_drift": float(abs(result.U[-1][0].sum() - mass0) / mass0),
                "energy_budget_off": off,
                "cpu_s": result.cpu_s,
            }
        )
        ok = (
            row["mass_drift"] < 1e-12
            and row["fallback_steps"] == 0
            and off <= problem.budget_tolerance
        )
        row["verdict"] = "stable" if ok else "degraded"
        row["note"] = (
            f"min p / p_ambient {row['min_pressure_ratio']:.2e}, "
            f"{row['fallback_steps']} fallback steps, mass drift {row['mass_drift']:.1e}, "
            f"energy budget off by at most {off:.1e} (tolerance {problem.budget_tolerance:g})"
        )
        rows.append(row)
    return rows


def ml_variants(
    x: np.ndarray,
    U: np.ndarray,
    heldout: np.ndarray,
    archs: list,
    epochs: int,
    n_seeds: int,
    basis_size: int | None = None,
) -> list[dict]:
    """Train inputs -> displacement on all but ``heldout``; E over all snapshots (eq. 14).

    With ``basis_size`` this is POD-ML ([GROM] eq. 18): the networks learn the
    coefficients ``zeta = Psi^T u`` on the POD basis of the training rows (``nomean``),
    and E is measured on ``Psi zeta``. A network no better than the training mean
    (``E >= 0.95 E_mean``, the error of predicting the mean training displacement
    everywhere) has not left the first plateau of its loss in ``epochs``: degraded,
    whatever its spread."""
    from rombench.rom import ml as mlmod  # torch: imported by the ML families only

    train_idx = np.setdiff1d(np.arange(x.shape[0]), heldout)
    family, label = "ml", ""
    targets, lift = U, (lambda y: y)
    if basis_size is not None:
        modes = pod(U[train_idx], "nomean", max_modes=basis_size).modes
        family, label = "podml", f"POD-ML l = {modes.shape[1]}, "
        targets, lift = U @ modes, (lambda y: y @ modes.T)
    E_mean = metrics.total_error(
        metrics.relative_squared_errors(np.broadcast_to(U[train_idx].mean(axis=0), U.shape), U)
    )

    def plateau(E: float) -> str | None:
        return (
            (
                f"; no better than the training mean (E_mean = {E_mean:.3g}): still on the "
                f"loss plateau after {epochs} epochs"
            )
            if E >= 0.95 * E_mean
            else None
        )

    rows = []
    for width, depth in archs:
        arch = mlmod.Architecture(width, depth)
        variants = []
        for dtype, scaled in (("float32", True), ("float32", False), ("float64", True)):
            row = {
                "family": family,
                "case": f"{label}{width}x{depth} {dtype} {'scaled' if scaled else 'unscaled'}",
                "width": width,
                "depth": depth,
                "dtype": dtype,
                "scaled": scaled,
                "epochs": epochs,
            }
            try:
                model = mlmod.train(
                    x[train_idx],
                    [targets[train_idx]],
                    arch,
                    mlmod.TrainSettings(epochs=epochs, dtype=dtype),
                    scaled=scaled,
                )
                e = metrics.relative_squared_errors(lift(model.predict(x)), U)
            except (FloatingPointError, ValueError) as exc:
                variants.append({**row, "verdict": "fails", "note": str(exc)})
                continue
            variants.append(
                {
                    **row,
                    "E_total": metrics.total_error(e),
                    "E_heldout": metrics.total_error(e[heldout]),
                    "final_loss": float(model.loss_history[-1]),
                }
            )
        base = variants[0].get("E_total")  # scaled float32, what the study trains
        for row in variants:
            if "verdict" not in row:
                ratio = row["E_total"] / base if base else np.inf
                stuck = plateau(row["E_total"])
                row["E_mean"] = E_mean
                row["verdict"] = "stable" if ratio < 2.0 and stuck is None else "degraded"
                row["note"] = (
                    f"E = {row['E_total']:.3g} ({ratio:.2f} x the scaled float32 one){stuck or ''}"
                )
        rows += variants
        seeds = list(range(n_seeds))
        model = mlmod.train(
            x[train_idx],
            [targets[train_idx]] * n_seeds,
            arch,
            mlmod.TrainSettings(epochs=epochs),
            seeds=seeds,
        )
        e_seeds = np.array(
            [
                metrics.total_error(metrics.relative_squared_errors(lift(p), U))
                for p in model.predict_all(x)
            ]
        )
        spread = float(np.ptp(e_seeds) / np.mean(e_seeds))
        stuck = plateau(e_seeds.mean())
        rows.append(
            {
                "family": family,
                "case": f"{label}{width}x{depth} float32 scaled, {n_seeds} seeds",
                "width": width,
                "depth": depth,
                "epochs": epochs,
                "E_total": float(np.mean(e_seeds)),
                "E_seed_min": float(e_seeds.min()),
                "E_seed_max": float(e_seeds.max()),
                "seed_spread": spread,
                "E_mean": E_mean,
                "verdict": "stable" if spread < 1.0 and stuck is None else "degraded",
                "note": f"E from {e_seeds.min():.3g} to {e_seeds.max():.3g} over seeds "
                f"(spread {spread:.0%} of the mean){stuck or ''}",
            }
        )
    return rows


def _condition_1norm(K) -> float:
    """1-norm condition estimate ``||K||_1 ||K^-1||_1`` (Hager-Higham, scipy's onenormest)."""
    import scipy.sparse.linalg as spla

    lu = spla.splu(K.tocsc())
    inv = spla.LinearOperator(
        K.shape, matvec=lu.solve, rmatvec=lambda b: lu.solve(b, "T"), dtype=float
    )
    return float(spla.norm(K, 1) * spla.onenormest(inv))


def torn_spheroid_case(
    cfg: dict,
    name: str,
    parameter_sets: list[str],
    pressures: list[float],
    h: float,
    basis_sizes: list[int],
    galerkin_tau: float | None = None,
) -> list[dict]:
    """One stiff variant of the [GROM] FOM: Newton per load step on ``parameter_sets[0]``
    (iterations, sub-increments, the tangent's condition at the last level, the largest
    displacement), then the G-ROM (consistent load, [GROM] eq. 9) at each basis size on the
    variant's own snapshots: every pressure of every set in ``parameter_sets``. With
    ``galerkin_tau``, a second row: the nonlinear POD-Galerkin ROM on the variant
    (:func:`galerkin_case`)."""
    fom_row, problems, results = _torn_spheroid_fom_case(
        cfg, name, parameter_sets, pressures, h, basis_sizes
    )
    if galerkin_tau is None:
        return [fom_row]
    return [
        fom_row,
        galerkin_case(cfg, name, problems, results, pressures, basis_sizes, galerkin_tau),
    ]


def galerkin_case(cfg, name, problems, results, pressures, basis_sizes, tau) -> dict:
    """The nonlinear POD-Galerkin ROM (rombench.stages.galerkin) on one stiff variant: the
    first parameter set's load path solved from zero, unreduced and with ECSW at ``tau``,
    at each basis size, on the POD basis and ECSW weights of the other sets' snapshots
    (predictive; with one set, its own: reconstructive, said in the note). Per size: Newton
    iterations, sub-increments, failures, the condition number of the reduced tangent at
    the last load and E against the FOM path (eq. 9). ``fails`` if any path fails (or the
    FOM gave no snapshots), ``degraded`` if a path needs a bisection or ECSW's E exceeds
    both twice the unreduced one and ``10 tau`` (the error its tolerance allows), else
    ``stable``."""
    from rombench.stages import galerkin as gal

    row = {"family": "torn_spheroid_galerkin", "case": name, "ecsw_tau": tau}
    if not results:
        return row | {"verdict": "fails", "note": "no snapshots: the FOM fails (row above)"}
    n, task = len(pressures), "predicts" if len(results) > 1 else "reconstructs"
    U = np.concatenate([r.displacement for r in results])
    runs = np.repeat(np.arange(len(results)), n)
    loads = np.tile(np.asarray(pressures, float), len(results))
    train = runs != 0 if len(results) > 1 else np.ones(runs.size, bool)
    modes = pod(U[train], "nomean").modes
    free = problems[0].free
    used = sorted({min(l, modes.shape[1]) for l in basis_sizes})
    basis = np.ascontiguousarray(modes[free, : used[-1]])
    cells, faces = gal.training_contributions(problems, basis, U[train], runs[train], loads[train])
    settings = gal.newton_settings(cfg, "torn_spheroid")
    truth, notes, worst, failed, bisected = U[runs == 0], [], 1.0, False, False
    for l in used:
        Psi = np.ascontiguousarray(basis[:, :l])
        E = {}
        for variant, system in (
            ("unreduced", None),
            ("ecsw", gal.hyper_reduced(problems[0], Psi, gal.ecsw_weights(cells, faces, l, tau))),
        ):
            path = gal.solve_reduced(problems[0], Psi, pressures, settings, system)
            key = f"galerkin_{variant}_l{l}"
            row[f"{key}_status"] = path.status
            row[f"{key}_iterations"] = int(path.iterations.sum())
            row[f"{key}_max_substeps"] = int(path.substeps.max(initial=0))
            if path.status != "converged":
                failed = True
                notes.append(f"{variant} l = {l} fails: {path.message}")
                continue
            bisected |= bool(path.substeps.max() > 1)
            e = metrics.relative_squared_errors(path.displacement, truth)
            E[variant] = row[f"{key}_E"] = metrics.total_error(e)
            reduced = system or gal.ReducedSystem(problems[0], Psi)
            row[f"{key}_condition"] = gal.tangent_condition(reduced, path)
        if len(E) == 2:
            if E["ecsw"] > 10 * tau:  # below 10 tau: the error its tolerance allows
                worst = max(worst, E["ecsw"] / max(E["unreduced"], 1e-300))
            s = row
            notes.append(
                f"l = {l}: E {E['unreduced']:.2e} ({s[f'galerkin_unreduced_l{l}_iterations']} "
                f"iterations, cond {s[f'galerkin_unreduced_l{l}_condition']:.1e}), ECSW "
                f"{E['ecsw']:.2e} ({s[f'galerkin_ecsw_l{l}_iterations']} iterations, cond "
                f"{s[f'galerkin_ecsw_l{l}_condition']:.1e})"
            )
    verdict = "fails" if failed else "degraded" if bisected or worst > 2.0 else "stable"
    row["verdict"] = verdict
    row["note"] = (
        f"nonlinear POD-Galerkin {task} the first set's path ({n} loads), unreduced and ECSW "
        f"tau = {tau:g}: "
        + "; ".join(notes)
        + ("; a path needed a bisection" if bisected else "")
        + (f"; ECSW up to {worst:.1f} times the unreduced E" if worst > 2.0 else "")
    )
    return row


def _torn_spheroid_fom_case(cfg, name, parameter_sets, pressures, h, basis_sizes):
    """The FOM and G-ROM row of :func:`torn_spheroid_case`, its problems and results
    (empty if the FOM fails)."""
    from rombench.fom.scenes import torn_spheroid as ts
    from rombench.fom.solid.newton import ConvergenceError
    from rombench.rom import grom

    row = {
        "family": "torn_spheroid",
        "case": name,
        "h_mm": h,
        "max_pressure_kpa": max(pressures),
        "intorder": cfg["mesh"]["intorder"],
        "rtol": cfg["newton"]["rtol"],
        "D_per_mpa": cfg["material"]["D_per_mpa"],
    }
    problems, results = [], []
    for k, pset in enumerate(parameter_sets):
        problem = ts.build_from_config(cfg, pset, h=h)
        try:
            result = ts.solve(problem, pressures, ts.newton_from_config(cfg))
        except ConvergenceError as exc:
            note = str(exc) if k == 0 else f"parameter set {pset}: {exc}"
            return {**row, "verdict": "fails", "note": note}, [], []
        problems.append(problem)
        results.append(result)
    first = results[0]
    its = np.array([r.iterations for r in first.records])
    subs = np.array([r.substeps for r in first.records])
    row.update(
        {
            "newton_iterations": its.tolist(),
            "substeps": subs.tolist(),
            "tangent_condition": _condition_1norm(first.tangents[-1]),
            "max_displacement_mm": float(np.abs(first.displacement[-1]).max()),
            "n_snapshots": len(parameter_sets) * len(pressures),
        }
    )
    U = np.concatenate([r.displacement for r in results])
    modes = pod(U, "nomean").modes
    used = {l: min(l, modes.shape[1]) for l in basis_sizes}
    n = len(pressures)
    rows, _, _ = grom.snapshot_errors(
        modes[:, : max(used.values())],
        problems[0].free,
        U,
        lambda i: problems[i // n].tangent_and_load(U[i], pressures[i % n]),
        ["consistent"],
        sorted(set(used.values())),
    )
    by_l = pd.DataFrame(rows, columns=["variant", "l", "i", "e", "cond"]).groupby("l")
    for l, l_eff in used.items():
        g = by_l.get_group(l_eff)
        row[f"grom_E_l{l}"] = metrics.total_error(g["e"].to_numpy())
        row[f"grom_cond_l{l}"] = float(g["cond"].max())
        row[f"grom_l{l}_used"] = l_eff
    worst = int(subs.max())
    row["verdict"] = "stable" if worst == 1 else "degraded"
    grom_note = ", ".join(
        f"l = {row[f'grom_l{l}_used']}: E {row[f'grom_E_l{l}']:.2e}, "
        f"cond {row[f'grom_cond_l{l}']:.1e}"
        for l in basis_sizes
    )
    row["note"] = (
        f"Newton {its.min()} to {its.max()} iterations per load step, at most "
        f"{worst} sub-increment(s) per step; cond_1(K) {row['tangent_condition']:.2e} at "
        f"{max(pressures):g} kPa; max |u| {row['max_displacement_mm']:.3f} mm; "
        f"G-ROM on {row['n_snapshots']} snapshots: {grom_note} "
        f"(figure newton_iterations)"
    )
    return row, problems, results
