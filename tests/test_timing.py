"""Tests of rombench.util.timing: the harness measures, returns and restores what it says.

No assertions about speed (docs/design.md: performance is measured by benchmarks).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from threadpoolctl import threadpool_info, threadpool_limits

from rombench.util.timing import Stopwatch, Timing, current_threads, fixed_threads, time_call

torch = pytest.importorskip("torch")


def work(n: int = 120, seed: int = 0) -> float:
    """A small but non-trivial computation with a known-by-construction answer."""
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, n)) + n * np.eye(n)
    x = rng.normal(size=n)
    for _ in range(20):
        y = np.linalg.solve(a, a @ x)
    return float(np.abs(y - x).max())


def pool_threads() -> dict[str, int]:
    """Thread count of each BLAS/OpenMP pool threadpoolctl sees, by library path."""
    return {info["filepath"]: info["num_threads"] for info in threadpool_info()}


def test_time_call_returns_result_and_positive_finite_medians():
    result, timing = time_call(work, 100, seed=1, repeats=3, warmup=1)
    assert result == work(100, seed=1)
    assert result < 1e-10
    assert isinstance(timing, Timing)
    assert timing.repeats == 3 and timing.threads == 1
    for value in (timing.cpu_s, timing.wall_s):
        assert math.isfinite(value) and value > 0


def test_time_call_calls_warmup_plus_repeats_times():
    calls = []

    def fn(tag, *, scale):
        calls.append(tag)
        return scale * len(calls)

    result, timing = time_call(fn, "x", scale=2, repeats=4, warmup=2)
    assert calls == ["x"] * 6
    assert result == 12, "result of the last timed call"
    assert timing.repeats == 4


def test_time_call_runs_under_fixed_threads():
    seen = []

    def fn():
        seen.append((current_threads(), torch.get_num_threads()))

    time_call(fn, repeats=2, warmup=0, threads=2)
    assert seen == [(2, 2), (2, 2)]


@pytest.mark.parametrize("bad", [{"repeats": 0}, {"warmup": -1}, {"threads": 0}, {"threads": 1.5}])
def test_time_call_rejects_bad_arguments(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        time_call(work, **bad)


def test_fixed_threads_sets_and_restores():
    with threadpool_limits(limits=3):
        torch.set_num_threads(3)
        before_pools = pool_threads()
        before_torch = torch.get_num_threads()
        with fixed_threads(1) as n:
            assert n == 1
            assert all(v == 1 for v in pool_threads().values())
            assert torch.get_num_threads() == 1
        assert pool_threads() == before_pools
        assert torch.get_num_threads() == before_torch == 3


def test_fixed_threads_restores_after_exception():
    before_pools, before_torch = pool_threads(), torch.get_num_threads()
    with pytest.raises(RuntimeError), fixed_threads(1):
        raise RuntimeError("inside")
    assert pool_threads() == before_pools
    assert torch.get_num_threads() == before_torch


def test_stopwatch_measures_body_and_fixes_threads():
    before = torch.get_num_threads()
    with Stopwatch(threads=1) as sw:
        assert torch.get_num_threads() == 1
        work()
        running = sw.wall_s
        assert running > 0
    assert torch.get_num_threads() == before
    wall, cpu = sw.wall_s, sw.cpu_s
    assert math.isfinite(wall) and wall >= running > 0
    assert math.isfinite(cpu) and cpu > 0
    assert sw.wall_s == wall, "frozen after the block"
    timing = sw.timing()
    assert timing == Timing(cpu_s=cpu, wall_s=wall, repeats=1, threads=1)


def test_stopwatch_without_threads_records_current_count():
    with threadpool_limits(limits=2), Stopwatch() as sw:
        pass
    assert sw.timing().threads == 2


def test_stopwatch_not_started():
    with pytest.raises(RuntimeError, match="not started"):
        _ = Stopwatch().cpu_s


def test_time_call_restores_garbage_collector_state():
    import gc

    seen = []
    time_call(lambda: seen.append(gc.isenabled()), repeats=2, warmup=0)
    assert seen == [False, False] and gc.isenabled()
    with pytest.raises(ZeroDivisionError):
        time_call(lambda: 1 / 0, repeats=1, warmup=0)
    assert gc.isenabled()
