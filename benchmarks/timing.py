"""Timing shared by the benchmark scripts (imported as a sibling module: the scripts run as
``python benchmarks/<name>.py``, so this folder is on sys.path; no colloidkit import, so jfsd's
own environment can use it too)."""

from __future__ import annotations

import time

import numpy as np


def per_call(fn, seconds: float, min_calls: int = 5) -> float:
    """Median seconds per call of ``fn()`` over at least ``min_calls`` calls and about
    ``seconds`` of calls, after one warm-up call (numba compilation or cache load)."""
    fn()
    times: list[float] = []
    start = time.perf_counter()
    while len(times) < min_calls or time.perf_counter() - start < seconds:
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))
