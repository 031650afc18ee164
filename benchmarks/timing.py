"""The one timing helper of the benchmarks (scripts run from this folder import it)."""
from __future__ import annotations

import time

import numpy as np


def best_time(f, repeat: int = 5, number: int = 1000) -> float:
    """Best of `repeat` rounds of `number` calls of f(), seconds per call (the least disturbed round
    on a shared machine)."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            f()
        best = min(best, (time.perf_counter() - t0) / number)
    return best
