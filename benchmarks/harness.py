"""Timing helpers shared by the ``benchmarks/bench_*.py`` modules.

A benchmark module defines ``run() -> list[Row]``; ``benchmarks/run.py`` collects the rows of all
modules, prints one table and writes it to ``benchmarks/results.md``.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass
from typing import Callable


@dataclass
class Row:
    case: str  #: what was timed
    median_s: float  #: median wall time of one call [s]
    min_s: float  #: fastest call [s]
    max_s: float  #: slowest call [s]
    budget: str = ""  #: the budget or reference it is judged against (docs/architecture.md §4), text
    ratio: float | None = None  #: speed-up or ratio to the reference, if any
    note: str = ""  #: extra figures (throughput, sizes, accuracy)


def measure(fn: Callable[[], object], *, repeat: int = 20, warmup: int = 2, number: int = 1):
    """Time ``fn``: returns (median, min, max) of the time per call [s] over ``repeat`` samples,
    each the mean of ``number`` calls, after ``warmup`` untimed calls (numba compilation)."""
    for _ in range(warmup):
        fn()
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - t0) / number)
    return statistics.median(samples), min(samples), max(samples)


def timed_row(case: str, fn: Callable[[], object], **kwargs) -> Row:
    """``measure`` then wrap in a Row; kwargs other than measure's go to Row."""
    mk = {k: kwargs.pop(k) for k in ("repeat", "warmup", "number") if k in kwargs}
    med, lo, hi = measure(fn, **mk)
    return Row(case, med, lo, hi, **kwargs)
