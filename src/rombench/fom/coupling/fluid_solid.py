"""What the fluid-solid scenes share: config readers, the coupled run and its record.

A scene module (``immersed_wall``, ``blasting``) builds a :class:`FluidSolidProblem` from
its config; :func:`simulate` marches gas and solid together (:mod:`rombench.fom.gas.euler`
with :class:`rombench.fom.coupling.immersed.Coupling` as its source) and records every output.
"""

from __future__ import annotations

import copy
import hashlib
import logging
import os
import pickle
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rombench.config import config_hash
from rombench.errors import EnergyBudgetError
from rombench.fom import fdem
from rombench.fom.coupling import budget as bu
from rombench.fom.coupling import immersed as im
from rombench.fom.gas import euler as eu
from rombench.util.progress import progress
from rombench.util.timing import Stopwatch

log = logging.getLogger(__name__)


@dataclass
class FluidSolidProblem:
    """Everything a coupled run needs, built from a scene config."""

    gas: eu.Gas
    grid: eu.Grid
    boundaries: dict[str, str]
    scheme: eu.Scheme
    U0: np.ndarray
    solid: fdem.FDEMSolid
    coupling: im.Coupling
    output_times: np.ndarray
    budget_tolerance: float = 0.02  # |energy / initial - 1| beyond this: a warning
    budget_stop: float = 1.5  # energy / initial beyond this: the run stops


def output_times(time_cfg: dict) -> np.ndarray:
    """``0, dt_out, 2 dt_out, ..., t_end`` (t_end rounded to a whole number of intervals)."""
    n = round(time_cfg["t_end"] / time_cfg["output_interval"])
    return time_cfg["output_interval"] * np.arange(n + 1)


def gas_from_config(cfg: dict) -> eu.Gas:
    g = cfg["gas"]
    return eu.Gas(g["gamma"], g["gas_constant"], g["viscosity"], g["prandtl"])


def scheme_from_config(cfg: dict) -> eu.Scheme:
    s = cfg["scheme"]
    return eu.Scheme(s["limiter"], s["rk_order"], s["cfl"], s["backend"], s["flux"])


def joint_law_from_config(j: dict) -> fdem.JointLaw:
    return fdem.JointLaw(
        j["penalty"],
        j["tensile_strength"],
        j["cohesion"],
        j["friction_angle_deg"],
        j["fracture_energy"],
        j["softening"],
    )


def far_field_from_config(cfg: dict) -> eu.FarField | None:
    """The ambient gas at rest that ``far_field`` sides see (scenes with ``ambient``)."""
    if "ambient" not in cfg:
        return None
    a = cfg["ambient"]
    return eu.FarField(
        a["pressure"] / (cfg["gas"]["gas_constant"] * a["temperature"]), a["pressure"]
    )


def grid_from_config(cfg: dict) -> eu.Grid:
    d, g = cfg["domain"], cfg["grid"]
    return eu.Grid(g["nx"], g["ny"], 0.0, d["width"], 0.0, d["height"])


def solid_from_config(
    cfg: dict, solid_cfg: dict, mesh: fdem.TriMesh, fixed: np.ndarray | None
) -> fdem.FDEMSolid:
    """The FEMDEM solid of ``solid_cfg`` (material, joints, fracture) on ``mesh``."""
    s = solid_cfg
    return fdem.build_solid(
        mesh,
        fdem.SolidMaterial(
            s["density"],
            s["youngs_modulus"],
            s["poisson_ratio"],
            s["damping_ratio"],
            s["damping_length"],
        ),
        joint_law_from_config(s["joints"]),
        breakable=s["fracture"],
        fixed=fixed,
        backend=cfg["scheme"]["backend"],
        contact=s["contact"],
    )


def assemble(cfg: dict, grid: eu.Grid, W0: np.ndarray, solid: fdem.FDEMSolid) -> FluidSolidProblem:
    """The problem of a scene from its grid, initial primitive state and solid."""
    gas = gas_from_config(cfg)
    c = cfg["coupling"]
    return FluidSolidProblem(
        gas,
        grid,
        eu.check_boundaries(cfg["boundaries"], far_field_from_config(cfg)),
        scheme_from_config(cfg),
        eu.conservative(W0, gas),
        solid,
        im.Coupling(
            solid,
            grid,
            c["relaxation_time"],
            c["samples"],
            c["seal"],
            c["margin"],
            c["solid_safety"],
            gas=gas if c["crack_pressure"] else None,
            reference_pressure=cfg["ambient"]["pressure"] if "ambient" in cfg else 0.0,
        ),
        output_times(cfg["time"]),
        cfg["budget"]["tolerance"],
        cfg["budget"]["stop_ratio"],
    )


@dataclass
class FluidSolidResult:
    """Snapshots of a coupled run: gas states, solid fraction and solid nodes per output."""

    times: np.ndarray
    U: np.ndarray  # (n_out, 4, ny, nx) conservative
    W: np.ndarray  # (n_out, 4, ny, nx) primitive (rho, u, v, p)
    solid_fraction: np.ndarray  # (n_out, ny, nx)
    solid_x: np.ndarray  # (n_out, 3 nt, 2) exploded node positions
    broken: np.ndarray  # (n_out, nj) bool
    budget: dict[str, np.ndarray]  # (n_out,) per term of rombench.fom.coupling.budget
    step_log: eu.StepLog
    solid_substeps: int
    cpu_s: float
    wall_s: float


@dataclass
class Checkpoint:
    """Where a run saves its state while it runs, and under which key: a file with another
    key is not resumed (:func:`checkpoint_key`: the run's config and the FOM code). Saved
    after an output once ``every_s`` of wall time have passed since the last save."""

    path: Path
    key: str
    every_s: float = 600.0

    @property
    def tmp(self) -> Path:
        return self.path.with_name(self.path.name + ".tmp")

    def remove(self) -> None:
        self.path.unlink(missing_ok=True)
        self.tmp.unlink(missing_ok=True)


def checkpoint_key(config: dict) -> str:
    """Hash of the run's config and of the source of :mod:`rombench.fom`: a checkpoint
    written by other code (a fix between a crash and its rerun) is not resumed."""
    sources = sorted(Path(__file__).parents[1].rglob("*.py"))
    code = hashlib.sha256(b"".join(p.read_bytes() for p in sources)).hexdigest()
    return config_hash({"config": config, "fom_code": code})


@dataclass
class _RunState:
    """A run between two outputs: the problem (gas scheme, coupling and solid, whose
    state moves on), the outputs recorded so far and the time spent on them."""

    problem: FluidSolidProblem
    done: int  # outputs recorded
    U: np.ndarray  # state at t
    t: float
    log: eu.StepLog
    states: list  # (4, ny, nx) per recorded output
    fraction: list
    solid_x: list
    broken: list
    budget: list  # rows of rombench.fom.coupling.budget.budget_row
    outflow: np.ndarray  # (4 sides, 4 conserved) left through the sides so far
    budget_warned: float | None = None  # the budget's distance from 1 that warns next
    cpu_s: float = 0.0  # spent before this process took over
    wall_s: float = 0.0


def _save(checkpoint: Checkpoint, state: _RunState) -> None:
    """Pickle the run atomically (a killed save leaves the previous checkpoint)."""
    checkpoint.path.parent.mkdir(parents=True, exist_ok=True)
    with open(checkpoint.tmp, "wb") as f:
        pickle.dump({"key": checkpoint.key, "state": state}, f, protocol=pickle.HIGHEST_PROTOCOL)
        f.flush()
        os.fsync(f.fileno())
    os.replace(checkpoint.tmp, checkpoint.path)


def _resume(checkpoint: Checkpoint) -> _RunState | None:
    """The saved run, if the file holds one of this key (else None: start afresh, also
    from a file that cannot be read back). The file is this project's own, written by
    :func:`_save`."""
    if not checkpoint.path.exists():
        return None
    try:
        with open(checkpoint.path, "rb") as f:
            saved = pickle.load(f)  # our own checkpoint (see the docstring)
    except (
        OSError,
        EOFError,
        pickle.UnpicklingError,
        AttributeError,
        ImportError,
        TypeError,
        ValueError,
    ) as exc:  # truncated, or classes that changed
        log.warning(
            "%s: unreadable checkpoint (%s: %s); starting afresh",
            checkpoint.path,
            type(exc).__name__,
            exc,
        )
        return None
    key = saved.get("key") if isinstance(saved, dict) else None
    if key != checkpoint.key:
        log.warning(
            "%s: checkpoint of another config or code (key %s, this run %s); starting afresh",
            checkpoint.path,
            key,
            checkpoint.key,
        )
        return None
    return saved["state"]


def _compile_kernels(problem: FluidSolidProblem, U: np.ndarray, t: float) -> None:
    """One gas + solid step of a copy of ``problem`` from ``(U, t)``, outside any timed
    region: the first call of each compiled (numba) kernel compiles it or loads it from
    the cache, and would otherwise be charged to whichever run calls it first (measured:
    2.99 s against 0.38 s CPU for the same smoke-size immersed_wall run)."""
    twin = copy.deepcopy(problem)
    dt = eu.stable_dt(U, twin.gas, twin.grid, twin.scheme.cfl)
    eu.advance(
        U.copy(), t, t + dt, twin.gas, twin.grid, twin.boundaries, twin.scheme, twin.coupling
    )


def _check_budget(problem: FluidSolidProblem, state: _RunState) -> None:
    """Warn once when the energy budget of the last output leaves its tolerance (and when
    it gets twice as far from 1 again); stop the run when the energy exceeds
    ``budget_stop`` times the initial."""
    initial = bu.totals(state.budget[0])[0]
    ratio = float(bu.totals(state.budget[-1])[0] / initial)
    if ratio > problem.budget_stop:
        raise EnergyBudgetError(
            f"energy budget at t = {state.t:.6g}: {ratio:.4g} times the initial energy "
            f"(stop above {problem.budget_stop:g}); terms: "
            + bu.describe(state.budget[-1], initial)
        )
    off = abs(ratio - 1.0)
    if off > (state.budget_warned or problem.budget_tolerance):
        log.warning(
            "energy budget at t = %.6g: %.4f of the initial energy (tolerance %g); terms: %s",
            state.t,
            ratio,
            problem.budget_tolerance,
            bu.describe(state.budget[-1], initial),
        )
        state.budget_warned = 2.0 * off


def simulate(problem: FluidSolidProblem, checkpoint: Checkpoint | None = None) -> FluidSolidResult:
    """March the coupled problem through its output times, recording every output.

    With ``checkpoint`` the run is saved while it runs and a run that finds its checkpoint
    continues from it, giving bitwise the result of an uninterrupted run (tested). Its CPU
    and wall times are those of the work kept (each earlier piece up to its last save,
    then this one), without the time the saves take. The caller removes the file once the
    result is written."""
    times = eu.check_run(
        problem.U0, problem.output_times, problem.gas, problem.grid, problem.boundaries
    )
    state = _resume(checkpoint) if checkpoint is not None else None
    if state is None:
        state = _RunState(
            problem,
            0,
            problem.U0.copy(),
            0.0,
            eu.StepLog.empty(),
            [],
            [],
            [],
            [],
            [],
            np.zeros((4, 4)),
        )
    else:
        log.info(
            "resuming from %s at t = %g (%d of %d outputs done)",
            checkpoint.path,
            state.t,
            state.done,
            times.size,
        )
    p = state.problem
    spent_cpu, spent_wall = state.cpu_s, state.wall_s  # by the processes before this one
    bar = progress(total=times.size, desc="gas + solid", unit="output", initial=state.done)
    last_save = time.monotonic()
    saving = np.zeros(2)  # CPU and wall seconds spent on saves, not on the run
    if state.done < times.size:
        _compile_kernels(p, state.U, state.t)
    with Stopwatch(threads=1) as sw:
        for k in range(state.done, times.size):
            state.U = eu.advance(
                state.U,
                state.t,
                float(times[k]),
                p.gas,
                p.grid,
                p.boundaries,
                p.scheme,
                p.coupling,
                state.log,
                outflow=state.outflow,
            )
            state.t = float(times[k])
            state.budget.append(bu.budget_row(p.coupling, state.U, state.outflow))
            _check_budget(p, state)
            state.states.append(state.U.copy())
            state.fraction.append(p.coupling.fraction.copy())
            state.solid_x.append(p.solid.x.copy())
            state.broken.append(p.solid.broken)
            state.done = k + 1
            bar.update(1)
            if (
                checkpoint is not None
                and state.done < times.size
                and time.monotonic() - last_save >= checkpoint.every_s
            ):
                start = np.array([time.process_time(), time.perf_counter()])
                state.cpu_s = spent_cpu + sw.cpu_s - saving[0]
                state.wall_s = spent_wall + sw.wall_s - saving[1]
                _save(checkpoint, state)
                saving += np.array([time.process_time(), time.perf_counter()]) - start
                last_save = time.monotonic()
    bar.close()
    cpu_s, wall_s = spent_cpu + sw.cpu_s - saving[0], spent_wall + sw.wall_s - saving[1]
    U = np.stack(state.states)
    W = np.stack([eu.primitive(u, p.gas) for u in U])
    builds = (
        f", {p.solid.contact_builds} contact list builds"
        if p.solid.contact_list is not None
        else ""
    )
    log.info(
        "%d gas steps (%d fallbacks), %d solid substeps%s, %.1f s CPU",
        len(state.log.t),
        int(np.count_nonzero(state.log.fallback)),
        p.coupling.substeps,
        builds,
        cpu_s,
    )
    return FluidSolidResult(
        times,
        U,
        W,
        np.stack(state.fraction),
        np.stack(state.solid_x),
        np.stack(state.broken),
        {key: np.array([row[key] for row in state.budget]) for key in state.budget[0]},
        state.log,
        p.coupling.substeps,
        cpu_s,
        wall_s,
    )
