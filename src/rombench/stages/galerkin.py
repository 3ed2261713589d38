"""The nonlinear POD-Galerkin ROM (rombench.rom.galerkin) solved along a load path with
the FOM's Newton solver (load continuation, line search, bisection)."""

from __future__ import annotations

import numpy as np

from rombench.errors import ConvergenceError
from rombench.fom.solid.newton import NewtonSettings, solve_load_path
from rombench.rom.galerkin import LoadPath, ReducedSystem


def solve_reduced(
    full, basis: np.ndarray, loads, settings: NewtonSettings | None = None, system=None
) -> LoadPath:
    """Solve ``Psi^T R(Psi q; p) = 0`` at every load of the increasing ``loads`` from
    ``q = 0``. A path that does not converge is returned with ``status = "failed"``, no
    loads (the continuation stops at its first failure) and the message naming the load
    and the last residuals: never NaN. ``system``: the reduced system to solve (e.g. a
    rombench.rom.galerkin.HyperReducedSystem); default the unreduced one."""
    reduced = ReducedSystem(full, np.ascontiguousarray(basis, dtype=float))
    system = reduced if system is None else system
    loads = np.asarray(loads, dtype=float)
    l = reduced.free.size
    try:
        qs, _, records = solve_load_path(system, loads, settings or NewtonSettings(), n_dofs=l)
        status, message = "converged", ""
    except ConvergenceError as err:
        qs, records, status, message = [], [], "failed", str(err)
    q = np.array(qs).reshape(len(qs), l)
    return LoadPath(
        loads=loads[: len(qs)],
        displacement=np.array([reduced.displacement(c) for c in q]).reshape(len(qs), -1),
        coefficients=q,
        iterations=np.array([r.iterations for r in records], dtype=int),
        residual=np.array([r.residuals[-1] for r in records]),
        status=status,
        message=message,
    )
