"""The nonlinear POD-Galerkin ROM (rombench.rom.galerkin), unreduced and with ECSW
(rombench.rom.ecsw), on the fair comparison's splits (rombench.stages.comparison).

:func:`solve_reduced` solves the reduced equilibrium along a load path with the FOM's
Newton solver (load continuation, line search, bisection). :func:`galerkin_fold_stage`
puts the ROM on one fold of a split: the POD basis of the fold's training rows (uncentred,
as [GROM] and the comparison's baselines), the ECSW weights trained on the same rows
(each row's element contributions under its own parameter set), and, for every parameter
set with test rows, the load path from zero up to its largest test load solved by the ROM
with that set's material (a set held out is solved from scratch: the ROM is **predictive**
on every split). Its rows follow the comparison's file contracts, so the comparison table
and Pareto carry them beside the baselines and the networks.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.errors import ConfigError, ConvergenceError
from rombench.fom import fom_module
from rombench.fom.solid.newton import NewtonSettings, solve_load_path
from rombench.rom import ecsw, metrics
from rombench.rom.galerkin import (
    HyperReducedSystem,
    LoadPath,
    PointHyperReducedSystem,
    ReducedSystem,
    check_element_interface,
    check_point_interface,
    element_contributions,
    on_all_dofs,
    point_contributions,
)
from rombench.stages.comparison import training_basis
from rombench.stages.grom import problems_per_set, read_fom, scene_folds
from rombench.util.timing import Stopwatch, fixed_threads

log = logging.getLogger(__name__)


def solve_reduced(
    full, basis: np.ndarray, loads, settings: NewtonSettings | None = None, system=None
) -> LoadPath:
    """Solve ``Psi^T R(Psi q; p) = 0`` at every load of the increasing ``loads`` from
    ``q = 0``. A path that does not converge is returned with ``status = "failed"``, the
    loads reached before it (the continuation stops at its first failure) and the message
    naming the load and the last residuals: never NaN. ``system``: the reduced system to
    solve (e.g. a rombench.rom.galerkin.HyperReducedSystem); default the unreduced one."""
    reduced = ReducedSystem(full, np.ascontiguousarray(basis, dtype=float))
    system = reduced if system is None else system
    loads = np.asarray(loads, dtype=float)
    l = reduced.free.size
    qs, records, status, message = [], [], "converged", ""
    try:
        qs, _, records = solve_load_path(system, loads, settings or NewtonSettings(), n_dofs=l)
    except ConvergenceError as err:
        status, message = "failed", str(err)
        qs, records = err.states, err.records
    q = np.array(qs).reshape(len(qs), l)
    return LoadPath(
        loads=loads[: len(qs)],
        displacement=np.array([reduced.displacement(c) for c in q]).reshape(len(qs), full.n_dofs),
        coefficients=q,
        iterations=np.array([r.iterations for r in records], dtype=int),
        substeps=np.array([r.substeps for r in records], dtype=int),
        residual=np.array([r.residuals[-1] for r in records]),
        status=status,
        message=message,
    )


def newton_settings(scene_cfg: dict, scene: str) -> NewtonSettings:
    """The scene's FOM Newton settings (its ``newton`` section), the defaults without one."""
    make = getattr(fom_module(scene), "newton_from_config", None)
    return make(scene_cfg) if make is not None and "newton" in scene_cfg else NewtonSettings()


def check_galerkin_sizes(g: dict, fold, where: str) -> list[int]:
    """``comparison.galerkin.basis_sizes``, refused if the fold has fewer training rows."""
    sizes = sorted(g["basis_sizes"])
    if sizes[-1] > fold.train.size:
        raise ConfigError(
            f"{where}comparison.galerkin.basis_sizes asks for {sizes[-1]} modes, the fold "
            f"has {fold.train.size} training rows"
        )
    return sizes


def _variants(g: dict, l: int) -> list[tuple[str, float | None, bool]]:
    """(variant name, ECSW tolerance or None for the unreduced ROM, sampling points) at
    basis size ``l``."""
    out = [("unreduced", None, False)] if g["unreduced"] else []
    taus = sorted(g["taus"], reverse=True)
    for sampling in g["sampling"]:
        if sampling == "points" and l > g["points_max_basis"]:
            continue
        name = "ecsw" if sampling == "cells" else "ecsw-points"
        out += [(f"{name} tau={tau:g}", float(tau), sampling == "points") for tau in taus]
    return out


def training_contributions(problems, basis_free, U, runs, loads, points: bool = False):
    """ECSW's contributions (s, n_cells, l), (s, n_faces, l) of the training rows, each
    under its own parameter set's problem (``problems[run]``); with ``points``, per
    quadrature point instead of per cell (rombench.rom.galerkin.point_contributions). A
    POD basis is nested, so the contributions for the first ``l`` modes are ``[..., :l]``
    of these."""
    gradients = {}  # per problem: dF/dq at every point, the same for all its snapshots
    cells, faces = [], []
    for u, run, p in zip(U, runs, loads):
        problem = problems[int(run)]
        if not points:
            c, f = element_contributions(problem, basis_free, u, float(p))
        else:
            if int(run) not in gradients:
                gradients[int(run)] = problem.point_gradients(on_all_dofs(problem, basis_free))
            c, f = point_contributions(problem, basis_free, u, float(p), gradients[int(run)])
        cells.append(c)
        faces.append(f)
    return np.array(cells), np.array(faces)


def ecsw_weights(cells: np.ndarray, faces: np.ndarray, l: int, tau: float):
    """ECSW's cell and face weights (rombench.rom.ecsw.Weights) for the first ``l`` modes,
    fitted to ``tau`` on the training contributions ``cells``, ``faces``
    (:func:`training_contributions`)."""
    cw = ecsw.nnls_to_tolerance(*ecsw.training_system(cells[..., :l]), tau)
    fw = ecsw.nnls_to_tolerance(*ecsw.training_system(faces[..., :l]), tau)
    return cw, fw


def hyper_reduced(problem, basis_free: np.ndarray, weights, points: bool = False):
    """The ECSW system of ``problem`` with the (cell or point, face) ``weights`` of
    :func:`ecsw_weights`."""
    cw, fw = weights
    system = PointHyperReducedSystem if points else HyperReducedSystem
    return system(problem, basis_free, cw.elements, cw.weights, fw.elements, fw.weights)


def _held_out_paths(fold, runs: np.ndarray, x: np.ndarray) -> dict[int, np.ndarray]:
    """Per parameter set with test rows in ``fold``: its loads from zero up to its
    largest test load (the path the ROM must walk to reach them)."""
    paths = {}
    for run in np.unique(runs[fold.test]):
        rows = np.flatnonzero(runs == run)
        top = x[fold.test[runs[fold.test] == run], -1].max()
        paths[int(run)] = np.unique(x[rows[x[rows, -1] <= top], -1])
    return paths


def _scores(path: LoadPath, test: np.ndarray, x: np.ndarray, U: np.ndarray) -> dict:
    """The test rows ``test`` of one path's set: their relative squared errors, empty (and
    status failed) where the path stopped before the row's load."""
    reached = np.searchsorted(path.loads, x[test, -1])
    ok = reached < len(path.loads)
    e = np.full(test.size, np.nan)
    if ok.any():
        e[ok] = metrics.relative_squared_errors(path.displacement[reached[ok]], U[test[ok]])
    status = np.where(ok, "converged", "failed")
    return {"snapshot": test, "load": x[test, -1], "e": e, "status": status}


def tangent_condition(system, path: LoadPath) -> float:
    """2-norm condition number of the reduced tangent at the last load reached."""
    _, k, _ = system.residual_and_tangent(path.coefficients[-1], float(path.loads[-1]))
    return float(np.linalg.cond(k))


def galerkin_fold_stage(
    scene_cfg: dict, snapshots_path, split: str, fold_index: int, errors_csv, costs_csv
) -> tuple[Path, Path]:
    """The ROM on fold ``fold_index`` of ``split`` (module docstring), one thread.

    Writes, as the comparison's baselines do (rombench.stages.comparison), the relative
    squared error ``e`` of every test row per (variant, basis size) (``e`` empty where the
    path failed before the row's load, ``status`` says so), and per (variant, basis size)
    the costs: offline CPU (POD, ECSW contributions and NNLS), online CPU per test row (the
    CPU of every load path the fold needs, from zero, over its test rows), Newton
    iterations, failed paths, the sampled cells and faces of ECSW, the condition number of
    the reduced tangent at the last load (largest over the paths). ECSW samples cells
    (variants ``ecsw tau=...``) and, where ``comparison.galerkin.sampling`` has
    ``points``, quadrature points (``ecsw-points tau=...``; ``cells`` then counts the
    sampled points)."""
    snaps = read_fom(snapshots_path, scene_cfg)
    folds = scene_folds(scene_cfg, snaps, split)
    if not 0 <= fold_index < len(folds):
        raise ConfigError(f"split {split} has folds 0..{len(folds) - 1}, not {fold_index}")
    f = folds[fold_index]
    where = f"split {split} fold {f.index} ({f.label}): "
    g = scene_cfg["comparison"]["galerkin"]
    sizes = check_galerkin_sizes(g, f, where)
    problems = problems_per_set(scene_cfg, snaps)
    for p in problems.values():
        if hasattr(p, "compile_kernels"):  # numba's compilation is no model's cost
            p.compile_kernels()
        check_element_interface(p, f"scene {snaps.scene}: ")
        if "points" in g["sampling"]:
            check_point_interface(p, f"comparison.galerkin.sampling: scene {snaps.scene}: ")
    settings = newton_settings(scene_cfg, snaps.scene)
    U, x, runs = snaps.fields["displacement"], snaps.params, snaps.run
    free = problems[0].free
    errors, costs = [], []
    with fixed_threads(1):
        with Stopwatch(threads=1) as sw:
            key = f"{where}comparison.galerkin.basis_sizes"
            basis = training_basis(scene_cfg, U[f.train], sizes[-1], key)
        pod_cpu = sw.cpu_s
        modes = np.ascontiguousarray(basis.modes[free])
        contributions = {}  # sampling points -> (cells or points, faces, CPU s)
        for points in sorted({v[2] for l in sizes for v in _variants(g, l) if v[1] is not None}):
            n = max(l for l in sizes if not points or l <= g["points_max_basis"])
            with Stopwatch(threads=1) as sw:
                c, fc = training_contributions(
                    problems, modes[:, :n], U[f.train], runs[f.train], x[f.train, -1], points
                )
            contributions[points] = (c, fc, sw.cpu_s)
            log.info("%sECSW contributions (points %s) in %.1f s", where, points, sw.cpu_s)
        paths = _held_out_paths(f, runs, x)
        for l in sizes:
            Psi = np.ascontiguousarray(modes[:, :l])
            for variant, tau, points in _variants(g, l):
                key = {"split": split, "method": "galerkin", "variant": variant, "basis_size": l}
                key |= {"fold": f.index, "held_out": f.label}
                offline, sample = pod_cpu, {}
                systems = {r: None for r in paths}
                if tau is not None:
                    cc, fc, contributions_cpu = contributions[points]
                    with Stopwatch(threads=1) as sw:  # weights and the sampled operators
                        cw, fw = weights = ecsw_weights(cc, fc, l, tau)
                        # the same weights on every path, each set with its own material
                        systems = {
                            r: hyper_reduced(problems[r], Psi, weights, points) for r in paths
                        }
                    offline += contributions_cpu + sw.cpu_s
                    sample = {"cells": cw.elements.size, "n_cells": cw.n_elements}
                    sample |= {"faces": fw.elements.size, "n_faces": fw.n_elements}
                online, iterations, failed, condition = 0.0, 0, 0, []
                for run, loads in paths.items():
                    start = time.process_time()
                    path = solve_reduced(problems[run], Psi, loads, settings, systems[run])
                    online += time.process_time() - start
                    iterations += int(path.iterations.sum())
                    if path.status != "converged":
                        failed += 1
                        log.warning("%s%s l=%d set %d: %s", where, variant, l, run, path.message)
                    if len(path.loads):
                        system = systems[run] or ReducedSystem(problems[run], Psi)
                        condition.append(tangent_condition(system, path))
                    test = f.test[runs[f.test] == run]
                    errors.append(pd.DataFrame(key | _scores(path, test, x, U) | {"run": run}))
                costs.append(
                    key
                    | {"offline_cpu_s": offline, "online_cpu_s": online / f.test.size}
                    | {"paths": len(paths), "failed_paths": failed, "iterations": iterations}
                    | {"condition": max(condition) if condition else np.nan}
                    | sample
                )
                log.info(
                    "%s%s l=%d: %d paths in %.1f s CPU, %d failed",
                    *(where, variant, l, len(paths), online, failed),
                )
    errors_frame = pd.concat(errors, ignore_index=True)
    costs_frame = pd.DataFrame(costs)
    values = costs_frame[["offline_cpu_s", "online_cpu_s"]].to_numpy()
    if not np.all(np.isfinite(values)):
        raise FloatingPointError(f"{where}non-finite CPU times")
    io.atomic_write_text(errors_csv, errors_frame.to_csv(index=False))
    io.atomic_write_text(costs_csv, costs_frame.to_csv(index=False))
    return Path(errors_csv), Path(costs_csv)
