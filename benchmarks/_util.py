"""Small timing helpers shared by the benchmark scripts (not a test module)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def median_time(fn: Callable[[], object], repeat: int = 7, number: int = 1000) -> float:
    """Median over ``repeat`` batches of the per-call wall time [s] of ``fn``."""
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - t0) / number)
    return statistics.median(samples)


def fmt_us(seconds: float) -> str:
    return f"{seconds * 1e6:8.2f} µs"


def hot_path() -> str:
    """One line saying whether this process runs the compiled hot path or the sources."""
    from pure_courses._speedups import describe

    return f"hot path: {describe()}"
