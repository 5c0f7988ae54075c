"""Helpers for ratio benchmarks: medians of repeated timings, peak memory of a child process."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from typing import Any


def median_time(func: Callable[[], Any], *, repeat: int = 5, warmup: int = 1) -> float:
    """Median wall time of ``func()`` over ``repeat`` runs after ``warmup`` runs."""
    for _ in range(warmup):
        func()
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        func()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def median_cpu_time(func: Callable[[], Any], *, repeat: int = 5, warmup: int = 1) -> float:
    """Median CPU time (``time.process_time``) of ``func()`` over ``repeat`` runs after ``warmup``.

    For single-threaded work on the shared machine: wall time also counts whatever else ran in
    the time slices (a factor 3 on a loaded day, unequal between two measurements).
    """
    for _ in range(warmup):
        func()
    times = []
    for _ in range(repeat):
        t = time.process_time()
        func()
        times.append(time.process_time() - t)
    return statistics.median(times)


def interleaved(funcs: dict[str, Callable[[], Any]], *, repeat: int = 5, warmup: int = 1) -> dict[str, float]:
    """Median times of several functions, run interleaved so machine noise hits all alike."""
    for f in funcs.values():
        for _ in range(warmup):
            f()
    samples: dict[str, list[float]] = {k: [] for k in funcs}
    for _ in range(repeat):
        for k, f in funcs.items():
            t = time.perf_counter()
            f()
            samples[k].append(time.perf_counter() - t)
    return {k: statistics.median(v) for k, v in samples.items()}


def report(name: str, ratio: float, goal: str, detail: str = "") -> None:
    """Print one ratio line in the common format."""
    extra = f"  [{detail}]" if detail else ""
    print(f"RATIO {name} = {ratio:.3f} (goal {goal}){extra}", flush=True)
