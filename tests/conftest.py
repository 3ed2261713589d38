"""Test order and threads for pytest-xdist (``-n 2 --dist worksteal``, pyproject.toml).

The tests marked ``slow`` are split between the two halves of the run, each half starting
with its share, so that each worker begins with the long ones (worksteal hands each worker
a contiguous half and lets an idle one take from the other's end) instead of one worker
ending the run on all of them alone. Each worker, and the jobs it starts, runs its BLAS,
OpenMP, numba and torch on one thread: the two workers share the cores (measured on 2
cores: 499 s against 555 s with the libraries' default threads)."""

import os

if os.environ.get("PYTEST_XDIST_WORKER"):
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
        os.environ.setdefault(name, "1")


def pytest_collection_modifyitems(items):
    slow = [item for item in items if item.get_closest_marker("slow")]
    fast = [item for item in items if not item.get_closest_marker("slow")]
    first, second = slow[::2], slow[1::2]
    cut = max(len(items) // 2 - len(first), 0)
    items[:] = first + fast[:cut] + second + fast[cut:]
