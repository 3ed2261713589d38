"""Pipeline stages of the [NIROM] study on the fluid scenes (immersed_wall, blasting).

- :func:`pod_stage`: singular values of every variable under the three centerings (paper
  Figs. 3, 8, 15, 18) and the offline POD cost against modes and snapshots (Tables 3, 4).
- :func:`case_stage`: one case (a centering, its basis sizes, training and predicted runs):
  fit the POD-RBF NIROM ([NIROM] Algorithms 2-3, :mod:`rombench.rom.nirom`), roll it out from
  the predicted run's initial condition (Algorithm 4), and record errors over time, the
  fields at the figure times, eq. (17) and the online cost per time level split as in
  paper Table 2. A kernel that is numerically singular or a roll-out that leaves the
  training range is a result, recorded with its message, not a crash.

Every time level of the NIROM is every ``nirom.stride``-th FOM snapshot.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.errors import ConfigError
from rombench.fom.gas.euler import speed
from rombench.io.tables import metric_rows, write_metrics
from rombench.rom import nirom as nr
from rombench.rom.metrics import relative_squared_errors
from rombench.rom.nirom import MAY_BE_NAN, VARIABLES
from rombench.rom.pod import CENTERINGS, pod
from rombench.stages.fluid import read_fluid_snapshots, run_names
from rombench.util.progress import progress
from rombench.util.timing import Stopwatch, time_call

log = logging.getLogger(__name__)


def scene_runs(scene_cfg: dict) -> list[str]:
    """Run names in the order of the snapshot file's ``/run`` numbers."""
    return run_names(scene_cfg) if "runs" in scene_cfg else ["base"]


def level_rows(snaps: io.Snapshots, k: int, stride: int) -> np.ndarray:
    """Snapshot rows of run number ``k`` that are NIROM time levels (every ``stride``-th)."""
    return np.flatnonzero(snaps.run == k)[::stride]


def fom_cpu_per_level(snaps: io.Snapshots, k: int, stride: int) -> float:
    """FOM CPU seconds per NIROM time level of run number ``k`` (the FOM job's timing)."""
    n_out = int(np.count_nonzero(snaps.run == k)) - 1
    return float(snaps.extra["cpu_s"][k]) / n_out * stride


def _level_rows(snaps: io.Snapshots, scene_cfg: dict, run: str) -> np.ndarray:
    names = scene_runs(scene_cfg)
    if run not in names:
        raise ConfigError(f"no run {run!r}; runs are {names}")
    return level_rows(snaps, names.index(run), scene_cfg["nirom"]["stride"])


def trajectory(snaps: io.Snapshots, scene_cfg: dict, run: str) -> dict[str, np.ndarray]:
    """``{variable: (levels, values)}`` of one run, every ``stride``-th snapshot."""
    rows = _level_rows(snaps, scene_cfg, run)
    return {v: snaps.fields[v][rows] for v in VARIABLES}


def level_times(snaps: io.Snapshots, scene_cfg: dict, run: str) -> np.ndarray:
    return snaps.time[_level_rows(snaps, scene_cfg, run)]


def fom_cost_per_level(snaps: io.Snapshots, scene_cfg: dict, run: str) -> float:
    """FOM CPU seconds per NIROM time level of ``run`` (from the FOM job's own timing)."""
    return fom_cpu_per_level(snaps, scene_runs(scene_cfg).index(run), scene_cfg["nirom"]["stride"])


# ----------------------------------------------------------------------------- POD stage


def pod_all_variables(traj: dict[str, np.ndarray], method: str, modes: int, k: int) -> None:
    """The offline POD of [NIROM] Tables 3-4: every variable's first ``k`` levels, centred
    by the mean, ``modes`` kept."""
    for v in VARIABLES:
        pod(traj[v][:k], "mean", method, max_modes=modes)


def pod_stage(scene_cfg: dict, snapshots_path: str | Path, out: str | Path) -> Path:
    """Energies of every variable and centering on the figure run; POD cost tables."""
    snaps = read_fluid_snapshots(snapshots_path, scene_cfg)
    run = scene_cfg.get("figure_run", "base")
    traj = trajectory(snaps, scene_cfg, run)
    n = next(iter(traj.values())).shape[0]
    data: dict[str, np.ndarray] = {}
    for v in VARIABLES:
        for c in CENTERINGS:
            data[f"energies/{v}/{c}"] = pod(traj[v], c).energies
    cost = scene_cfg["nirom"]["pod_cost"]
    reps = scene_cfg["nirom"]["timing_repeats"]
    method = scene_cfg["nirom"]["pod_method"]

    rows = []
    base_k = min(cost["base_snapshots"], n)
    for m in cost["modes"]:
        _, t = time_call(pod_all_variables, traj, method, m, base_k, repeats=reps, threads=1)
        rows.append(
            {
                "table": "modes",
                "modes": m,
                "snapshots": base_k,
                "cpu_s": t.cpu_s,
                "wall_s": t.wall_s,
            }
        )
    for k in cost["snapshots"]:
        if k > n:
            log.warning("pod_cost: %d snapshots asked, the run has %d levels; skipped", k, n)
            continue
        _, t = time_call(
            pod_all_variables, traj, method, cost["base_modes"], k, repeats=reps, threads=1
        )
        rows.append(
            {
                "table": "snapshots",
                "modes": cost["base_modes"],
                "snapshots": k,
                "cpu_s": t.cpu_s,
                "wall_s": t.wall_s,
            }
        )
    table = pd.DataFrame(rows)
    table["values_per_variable"] = snaps.fields["pressure"].shape[1]
    table["threads"] = 1
    out = Path(out)
    io.write_arrays_h5(out, data)
    io.atomic_write_text(out.with_suffix(".csv"), table.to_csv(index=False))
    return out


# ----------------------------------------------------------------------------- case stage


def probe_cell(snaps: io.Snapshots, point) -> int:
    """The cell whose centre is nearest ``point``."""
    return int(np.argmin(np.sum((snaps.mesh_points - np.asarray(point)) ** 2, axis=1)))


def fit_case(
    scene_cfg: dict, trajectories: list[dict], centering: str, modes: int
) -> tuple[nr.NIROM, float]:
    """The NIROM of one case and basis size, and its offline CPU time (POD + RBF fit)."""
    s = scene_cfg["nirom"]
    with Stopwatch(threads=1) as sw:
        model = nr.fit_nirom(
            trajectories,
            centering,
            modes,
            s["sigma"],
            s["scaling"],
            s["ridge"],
            s["solver"],
            s["range_tol"],
            pod_method=s["pod_method"],
            cap_modes=True,
        )
    return model, sw.cpu_s


def _evaluate(
    model: nr.NIROM,
    initial: dict,
    truth: dict,
    fig_levels: list[int],
    cell: int | None,
    repeats: int,
) -> tuple[dict, dict, list, dict]:
    """Roll out one model from ``initial`` against ``truth``: its datasets, its errors
    (metrics.csv kinds), its online timing (projection, one step, reconstruction) and
    how the roll-out ended."""
    n_levels = truth["pressure"].shape[0] - 1
    outcome = {"status": "ok", "level": -1, "message": ""}
    try:
        states = model.rollout(initial, n_levels)
    except nr.RolloutError as exc:
        log.warning("%s", exc)
        states = exc.states
        outcome = {"status": "leaves range", "level": exc.level, "message": str(exc)}
    rom = model.reconstruct(states)
    reached = states.shape[0]
    p_rom, p_fom = rom["pressure"], truth["pressure"][:reached]
    rmse = nr.rmse_over_time(p_rom, p_fom)
    corr = nr.correlation_over_time(p_rom, p_fom)  # NaN where a field is constant
    entries = {
        "rmse_pressure": rmse,
        "corr_pressure": corr,
        "condition_number": np.array([model.condition_number]),
        "modes_per_variable": np.array([model.bases[v].size for v in VARIABLES]),
        "sigma": np.array([model.hypersurfaces.sigma]),
    }
    for k, lev in enumerate(fig_levels):
        if lev < reached:
            entries[f"pressure/{k}"] = p_rom[lev]
            entries[f"speed/{k}"] = speed(rom["velocity"][lev])
    if cell is not None:
        entries["probe_speed"] = speed(rom["velocity"])[:, cell]
    re0 = nr.initial_errors(model, initial)
    errors = {
        "E_total_pressure": float(np.sqrt(relative_squared_errors(p_rom, p_fom).sum())),
        "rmse_pressure_mean": float(rmse.mean()),
        "corr_pressure_min": float(np.nanmin(corr)) if np.isfinite(corr).any() else np.nan,
        **{f"re_initial_{v}": re0[v] for v in VARIABLES},
    }
    x0 = model.project(initial)
    timing = [
        time_call(fn, arg, repeats=repeats, threads=1)[1].cpu_s
        for fn, arg in (
            (model.project, initial),
            (model.interpolate_step, x0),
            (model.reconstruct, x0),
        )
    ]
    return entries, errors, timing, outcome


def case_stage(scene_cfg: dict, snapshots_path: str | Path, case: str, out: str | Path) -> Path:
    """Run case ``case`` of ``scene_cfg['nirom']['cases']`` for all its basis sizes.

    Writes ``out`` (HDF5: per basis size the pressure RMSE and correlation per level, the
    FOM and NIROM pressure and speed at the figure times, the probe's speed series) and the
    metrics rows beside it (``.csv``, docs/design.md's long format).
    """
    s = scene_cfg["nirom"]
    spec = s["cases"][case]
    snaps = read_fluid_snapshots(snapshots_path, scene_cfg)
    train = [trajectory(snaps, scene_cfg, r) for r in spec["train"]]
    truth = trajectory(snaps, scene_cfg, spec["predict"])
    times = level_times(snaps, scene_cfg, spec["predict"])
    initial = {v: truth[v][0] for v in VARIABLES}
    fig_times = spec.get("figure_times") or scene_cfg["figure_times"]
    fig_levels = [int(np.argmin(np.abs(times - t))) for t in fig_times]
    probe = s["probe"]
    cell = probe_cell(snaps, probe) if probe is not None else None
    split = "all" if spec["predict"] in spec["train"] else "heldout"
    fom_level_s = fom_cost_per_level(snaps, scene_cfg, spec["predict"])
    data: dict[str, np.ndarray] = {"time": times, "figure_levels": np.array(fig_levels)}
    for k, lev in enumerate(fig_levels):
        data[f"fom/pressure/{k}"] = truth["pressure"][lev]
        data[f"fom/speed/{k}"] = speed(truth["velocity"][lev])
    if cell is not None:
        data["fom/probe_speed"] = speed(truth["velocity"])[:, cell]
    rows, status = [], []
    bar = progress(total=len(spec["modes"]), desc=f"NIROM case {case}", unit="basis")
    for m in spec["modes"]:
        bar.update(1)
        try:
            model, offline_s = fit_case(scene_cfg, train, spec["centering"], m)
        except nr.RBFConditioningError as exc:
            log.warning("case %s, %d modes: %s", case, m, exc)
            status.append({"modes": m, "status": "fails", "level": -1, "message": str(exc)})
            continue
        entries, errors, timing, outcome = _evaluate(
            model, initial, truth, fig_levels, cell, s["timing_repeats"]
        )
        data.update({f"modes_{m}/{k}": v for k, v in entries.items()})
        data[f"modes_{m}/timing"] = np.array([offline_s, *timing])
        status.append({"modes": m, **outcome})
        model_row = {
            "scene": snaps.scene,
            "method": "nirom",
            "variant": f"{case}-{spec['centering']}",
            "basis_size": m,
            "width": 0,
            "depth": 0,
            "fold": -1,
            "offline_s": offline_s,
            "online_s": timing[1] + timing[2],
            "online_kind": "per_step",
            "threads": 1,
            "device": "cpu",
        }
        rows += metric_rows(model_row, errors, split, entries["rmse_pressure"].size)
        log.info(
            "case %s, %d modes: cond %.3g, RMSE %.4g, %s; online %.3g s per level (FOM %.3g s)",
            case,
            m,
            model.condition_number,
            errors["rmse_pressure_mean"],
            outcome["status"],
            model_row["online_s"],
            fom_level_s,
        )
    bar.close()
    out = Path(out)
    io.write_arrays_h5(
        out,
        data,
        {
            "fom_cpu_s_per_level": fom_level_s,
            "case": case,
            "grid_shape": snaps.extra["grid_shape"],
            "centering": spec["centering"],
        },
        may_be_nan=MAY_BE_NAN,
    )
    write_metrics(out.with_suffix(".csv"), rows)
    io.atomic_write_text(
        out.with_name(f"{out.stem}_status.csv"), pd.DataFrame(status).to_csv(index=False)
    )
    return out
