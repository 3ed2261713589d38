"""The one timing harness of rombench (docs/design.md, section "Timing").

Every method, and the FOM, is timed the same way: process CPU time
(:func:`time.process_time`, summed over all threads of the process) and wall time
(:func:`time.perf_counter`), with the thread count fixed for BLAS/OpenMP (threadpoolctl) and
torch, and, for repeatable online timings, the median over ``repeats`` calls after
``warmup`` untimed calls. With ``threads=1`` CPU time and wall time should agree closely;
a CPU time well above the wall time means some library ignored the limit.

There are no speed assertions anywhere in the test suite: benchmarks write numbers, the
tests only check that the harness measures and restores what it says.
"""

from __future__ import annotations

import contextlib
import gc
import statistics
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from types import TracebackType
from typing import Any, Self, TypeVar

from threadpoolctl import threadpool_info, threadpool_limits

T = TypeVar("T")


def _check_threads(threads: int) -> int:
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(f"threads: expected an integer >= 1, got {threads!r}")
    return threads


def _torch() -> Any | None:
    """The torch module if it can be imported, else None (imported lazily, only here)."""
    try:
        import torch
    except ImportError:
        return None
    return torch


def current_threads() -> int:
    """Largest thread count of the BLAS/OpenMP pools threadpoolctl sees (1 if none)."""
    counts = [int(info.get("num_threads", 1)) for info in threadpool_info()]
    return max(counts, default=1)


@contextlib.contextmanager
def fixed_threads(n: int) -> Iterator[int]:
    """Limit BLAS/OpenMP pools (threadpoolctl) and torch's intra-op pool to ``n`` threads.

    The previous limits are restored on exit, also when the body raises.
    """
    _check_threads(n)
    torch = _torch()
    previous = torch.get_num_threads() if torch is not None else None
    with threadpool_limits(limits=n):
        if torch is not None:
            torch.set_num_threads(n)
        try:
            yield n
        finally:
            if torch is not None:
                torch.set_num_threads(previous)


@dataclass(frozen=True)
class Timing:
    """Median process CPU time and wall time (seconds) over ``repeats`` timed runs."""

    cpu_s: float
    wall_s: float
    repeats: int
    threads: int


def time_call(
    fn: Callable[..., T],
    *args: Any,
    repeats: int = 5,
    warmup: int = 1,
    threads: int = 1,
    **kwargs: Any,
) -> tuple[T, Timing]:
    """Call ``fn(*args, **kwargs)`` ``warmup`` times untimed, then ``repeats`` times timed,
    all under :func:`fixed_threads` (``threads``); return the last result and the medians.

    ``repeats``, ``warmup`` and ``threads`` are consumed here, so ``fn`` cannot take
    keyword arguments of those names (wrap it in a lambda if it does). The garbage
    collector is off during the timed calls (as in ``timeit``): a collection there would be
    charged to ``fn``, and a full collection before each call costs more than a small
    ``fn`` itself once torch is imported (0.25 s measured).
    """
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ValueError(f"repeats: expected an integer >= 1, got {repeats!r}")
    if isinstance(warmup, bool) or not isinstance(warmup, int) or warmup < 0:
        raise ValueError(f"warmup: expected an integer >= 0, got {warmup!r}")
    _check_threads(threads)
    cpu: list[float] = []
    wall: list[float] = []
    with fixed_threads(threads):
        for _ in range(warmup):
            fn(*args, **kwargs)
        gc_was_enabled = gc.isenabled()
        gc.disable()
        try:
            for _ in range(repeats):
                cpu0, wall0 = time.process_time(), time.perf_counter()
                result = fn(*args, **kwargs)
                wall1, cpu1 = time.perf_counter(), time.process_time()
                cpu.append(cpu1 - cpu0)
                wall.append(wall1 - wall0)
        finally:
            if gc_was_enabled:
                gc.enable()
    timing = Timing(
        cpu_s=statistics.median(cpu),
        wall_s=statistics.median(wall),
        repeats=repeats,
        threads=threads,
    )
    return result, timing


class Stopwatch:
    """Context manager for one-off (offline) timings: CPU and wall seconds of its body.

    ``with Stopwatch(threads=1) as sw: train()`` then ``sw.cpu_s``, ``sw.wall_s`` or
    ``sw.timing()``. With ``threads`` given the body runs under :func:`fixed_threads`;
    without, the thread count in effect is recorded. Reading ``cpu_s``/``wall_s`` inside
    the body gives the time so far.
    """

    def __init__(self, threads: int | None = None) -> None:
        self.threads = _check_threads(threads) if threads is not None else None
        self._limits: contextlib.AbstractContextManager | None = None
        self._start: tuple[float, float] | None = None
        self._stop: tuple[float, float] | None = None
        self._threads_used: int | None = None

    def __enter__(self) -> Self:
        if self.threads is not None:
            self._limits = fixed_threads(self.threads)
            self._limits.__enter__()
        self._threads_used = self.threads if self.threads is not None else current_threads()
        self._stop = None
        self._start = (time.process_time(), time.perf_counter())
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._stop = (time.process_time(), time.perf_counter())
        if self._limits is not None:
            limits, self._limits = self._limits, None
            limits.__exit__(exc_type, exc, tb)

    def _elapsed(self, which: int) -> float:
        if self._start is None:
            raise RuntimeError("Stopwatch: not started (use it as a context manager)")
        end = self._stop if self._stop is not None else (time.process_time(), time.perf_counter())
        return end[which] - self._start[which]

    @property
    def cpu_s(self) -> float:
        """Process CPU seconds of the body (so far, while it runs)."""
        return self._elapsed(0)

    @property
    def wall_s(self) -> float:
        """Wall-clock seconds of the body (so far, while it runs)."""
        return self._elapsed(1)

    def timing(self) -> Timing:
        """The measurement as a :class:`Timing` with ``repeats=1``."""
        return Timing(
            cpu_s=self.cpu_s, wall_s=self.wall_s, repeats=1, threads=int(self._threads_used or 1)
        )
