"""Wall-clock timing shared by the benchmark scripts (``from timing import ...`` when run as
``python benchmarks/NAME.py``)."""

from __future__ import annotations

import time
from collections.abc import Callable

__all__ = ["best_time", "calls_per_second", "seconds_per_call"]


def best_time(run: Callable[[], object], repeat: int = 3) -> float:
    """The shortest of ``repeat`` runs of ``run()``, seconds."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return best


def seconds_per_call(run: Callable[[], object], calls: int = 2000) -> float:
    """Mean seconds of one call of ``run()`` over ``calls`` calls in a row (a latency)."""
    start = time.perf_counter()
    for _ in range(calls):
        run()
    return (time.perf_counter() - start) / calls


def calls_per_second(step: Callable[[int], object], seconds: float) -> float:
    """Calls of ``step(k)``, k = 0, 1, 2, ..., per second, calling it for ``seconds``."""
    calls = 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        step(calls)
        calls += 1
    return calls / (time.perf_counter() - start)
