"""Newton-Raphson with load continuation, bisection of failed increments and a line search.

For a load path ``lambda_1 < lambda_2 < ...`` each level is reached from the previous
converged state; an increment whose Newton iteration fails (no convergence within the
iteration limit, no acceptable line-search step, or a non-physical state such as
det F <= 0) is halved, up to ``max_bisections`` times. Convergence is measured on the
relative residual ``||R_free|| / ||f_ext,free|| <= rtol``.

The tangent returned with a converged state is the one evaluated *at* that state (the
iteration that detects convergence computes it), so ``K(u_n) du = -R(u_n)`` holds for
the recorded pair.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from rombench.errors import ConvergenceError
from rombench.fom.solid.hgo import NonPhysicalStateError
from rombench.util.progress import progress


class NonlinearSystem(Protocol):
    """What the solver needs: the free dofs and R, K (restricted to them) at (u, load)."""

    free: np.ndarray

    def residual_and_tangent(
        self, u: np.ndarray, load: float
    ) -> tuple[np.ndarray, sp.csr_matrix | np.ndarray, float]:
        """Return R_free, K_free (dR/du; sparse, or dense for a small reduced system) and
        the reference norm ||f_ext,free||."""
        ...


@dataclass(frozen=True)
class NewtonSettings:
    rtol: float = 1e-10
    max_iterations: int = 30
    max_bisections: int = 8
    line_search: bool = True
    max_line_search: int = 8

    def __post_init__(self) -> None:
        if not 0 < self.rtol < 1:
            raise ValueError(f"newton.rtol must lie in (0, 1), got {self.rtol}")
        if self.max_iterations < 1 or self.max_bisections < 0:
            raise ValueError("newton.max_iterations must be >= 1 and max_bisections >= 0")


@dataclass
class LevelRecord:
    """Newton history of one requested load level (all its sub-increments)."""

    load: float
    substeps: int = 0
    iterations: int = 0
    residuals: list[float] = field(default_factory=list)  # relative residual, every iterate
    failed_attempts: int = 0


@dataclass
class _State:
    u: np.ndarray
    R: np.ndarray | None = None
    K: sp.csr_matrix | np.ndarray | None = None
    ref: float = np.nan


def _evaluate(system: NonlinearSystem, u: np.ndarray, load: float) -> _State | None:
    try:
        R, K, ref = system.residual_and_tangent(u, load)
    except NonPhysicalStateError:
        return None
    if not np.all(np.isfinite(R)):
        return None
    return _State(u, R, K, ref)


def lu_factor(K: sp.spmatrix):
    """SuperLU's factors of a sparse tangent, with the options :func:`linear_solve` says."""
    return spla.splu(
        K.tocsc(),
        permc_spec="MMD_AT_PLUS_A",
        diag_pivot_thresh=0.1,
        options={"SymmetricMode": True},
    )


def linear_solve(K: sp.spmatrix | np.ndarray, b: np.ndarray) -> np.ndarray:
    """LU solve of K x = b: LAPACK's for a dense K (a reduced system's tangent), SuperLU's
    for a sparse one, a singular K a RuntimeError either way.

    The tangent is structurally symmetric and nearly symmetric (only the follower-pressure
    part is not), so a minimum-degree ordering of K + K^T with preference for diagonal
    pivots (SuperLU's symmetric mode; partial pivoting still acts below a threshold)
    gives several times less fill than the default column ordering: 0.24 s instead of
    1.4 s for the 10908-dof mesh at h = 1 mm on one core.
    """
    if isinstance(K, np.ndarray):
        try:
            return np.linalg.solve(K, b)
        except np.linalg.LinAlgError as err:
            raise RuntimeError(f"singular tangent: {err}") from err
    return lu_factor(K).solve(b)


def _newton(
    system: NonlinearSystem, u0: np.ndarray, load: float, s: NewtonSettings, record: LevelRecord
) -> _State | None:
    """Newton iterations at one load level, logged into ``record``; None if they fail."""
    state = _evaluate(system, u0, load)
    if state is None:
        return None
    for iteration in range(s.max_iterations + 1):
        norm = float(np.linalg.norm(state.R))
        record.residuals.append(norm / state.ref if state.ref > 0 else norm)
        if norm <= s.rtol * state.ref:
            return state
        if iteration == s.max_iterations:
            return None
        record.iterations += 1
        try:
            du = linear_solve(state.K, -state.R)
        except RuntimeError:  # exactly singular factor
            return None
        if not np.all(np.isfinite(du)):
            return None
        state = _line_search(system, state, du, load, s)
        if state is None:
            return None
    return None


def _line_search(
    system: NonlinearSystem, state: _State, du: np.ndarray, load: float, s: NewtonSettings
) -> _State | None:
    """Line search on the directional residual ``g(alpha) = du . R(u + alpha du)``.

    For a potential problem ``g`` is the derivative of the total energy along ``du``, and
    Newton's direction has ``g(0) = -du . K du < 0``; the step is accepted once
    ``|g(alpha)| <= 1/2 |g(0)|`` (Crisfield, "Non-linear Finite Element Analysis of Solids
    and Structures", vol. 1, sec. 9.3), bracketing the root of ``g`` by regula falsi and
    halving where the trial state is non-physical. This matters near the undeformed state,
    where fibres switch on and off (the Macaulay bracket) around a very soft matrix: a
    residual-norm merit function there accepts only tiny steps (over 200 iterations at the
    first load level at h = 1 mm, against 15 with this search). If no trial meets the
    criterion the best one found is taken; if every trial is non-physical, the step fails.
    """

    def trial_at(alpha: float) -> _State | None:
        u = state.u.copy()
        u[system.free] += alpha * du
        return _evaluate(system, u, load)

    if not s.line_search:
        return trial_at(1.0)
    g0 = float(du @ state.R)
    lo, g_lo, hi, g_hi = 0.0, g0, None, None
    alpha, best, best_g = 1.0, None, np.inf
    for _ in range(s.max_line_search):
        trial = trial_at(alpha)
        if trial is None:  # non-physical: shorten
            hi, g_hi = alpha, None
            alpha = 0.5 * (lo + alpha)
            continue
        g = float(du @ trial.R)
        if abs(g) < best_g:
            best, best_g = trial, abs(g)
        if abs(g) <= 0.5 * abs(g0) or (g < 0 and hi is None):
            return trial  # converged search, or the full step still descends
        if g < 0:
            lo, g_lo = alpha, g
        else:
            hi, g_hi = alpha, g
        if g_hi is None:
            alpha = 0.5 * (lo + hi)
            continue
        width = hi - lo
        alpha = lo - g_lo * width / (g_hi - g_lo)
        alpha = min(max(alpha, lo + 0.1 * width), hi - 0.1 * width)
    return best


def solve_load_path(
    system: NonlinearSystem,
    loads: np.ndarray,
    settings: NewtonSettings = NewtonSettings(),
    u0: np.ndarray | None = None,
    start_load: float = 0.0,
    n_dofs: int | None = None,
) -> tuple[list[np.ndarray], list[sp.csr_matrix], list[LevelRecord]]:
    """Solve R(u, lambda) = 0 at each load in ``loads`` (strictly increasing).

    Returns the converged full displacement vectors, the free-dof tangents at them, and
    one ``LevelRecord`` per load. Raises ``ConvergenceError`` naming the load and the
    smallest increment tried if a level cannot be reached.
    """
    loads = np.asarray(loads, dtype=float)
    if loads.ndim != 1 or loads.size == 0 or np.any(np.diff(loads) <= 0) or loads[0] <= start_load:
        raise ValueError(f"loads must be a non-empty strictly increasing list > {start_load}")
    if u0 is None:
        if n_dofs is None:
            raise ValueError("give u0 or n_dofs")
        u0 = np.zeros(n_dofs)
    u, lam = u0.copy(), start_load
    previous: tuple[np.ndarray, float] | None = None  # last converged state before (u, lam)
    us, Ks, records = [], [], []
    with progress(total=loads.size, desc="Newton load steps", unit="level") as bar:
        for target in loads:
            rec = LevelRecord(load=float(target))
            step, depth = target - lam, 0
            while lam < target:
                goal = min(lam + step, target)
                if target - goal < 1e-12 * abs(target):
                    goal = target
                state = None
                # secant predictor from the last two converged states (not from the unloaded
                # state: the response is too nonlinear there for the secant to help)
                if previous is not None and previous[1] > start_load:
                    u_prev, lam_prev = previous
                    guess = u + (goal - lam) / (lam - lam_prev) * (u - u_prev)
                    state = _newton(system, guess, goal, settings, rec)
                if state is None:
                    state = _newton(system, u, goal, settings, rec)
                if state is None:
                    rec.failed_attempts += 1
                    depth += 1
                    if depth > settings.max_bisections:
                        raise ConvergenceError(
                            f"Newton failed to reach load {target:g} from {lam:g} after "
                            f"{settings.max_bisections} bisections (last increment {step:.3e}, "
                            f"relative residuals of the last attempt: "
                            f"{', '.join(f'{r:.2e}' for r in rec.residuals[-5:])})",
                            states=us,
                            records=records,
                        )
                    step *= 0.5
                    continue
                previous = (u, lam)
                u, lam = state.u, goal
                rec.substeps += 1
                last = state
            us.append(u.copy())
            Ks.append(last.K)
            records.append(rec)
            bar.update()
    return us, Ks, records
