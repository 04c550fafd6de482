"""Shared by the scaling benchmarks: sizes 1×, 2×, 4×, 8× and the fitted growth exponent.

The exponent is the least-squares slope of log(time) against log(size): 1 for linear growth, 2 for quadratic.
Times are CPU seconds (the reference machine is shared, so wall clock includes waiting for a core).
"""
from __future__ import annotations

import math
import time
from typing import Callable, Sequence

DOUBLINGS = (1, 2, 4, 8)


def fitted_exponent(sizes: Sequence[float], seconds: Sequence[float | None]) -> float | None:
    """The slope of log(seconds) on log(sizes) over the measured points (None when fewer than two)."""
    points = [(math.log(n), math.log(t)) for n, t in zip(sizes, seconds) if t is not None and t > 0]
    if len(points) < 2:
        return None
    mx = sum(x for x, _ in points) / len(points)
    my = sum(y for _, y in points) / len(points)
    return sum((x - mx) * (y - my) for x, y in points) / sum((x - mx) ** 2 for x, _ in points)


def cpu(fn: Callable[[], object], repeat: int = 1) -> tuple[float, object]:
    """The least CPU time of `repeat` calls of `fn`, and its result."""
    best, out = math.inf, None
    for _ in range(repeat):
        start = time.process_time()
        out = fn()
        best = min(best, time.process_time() - start)
    return best, out


def show(seconds: float | None, width: int = 9) -> str:
    return f"{'—':>{width}}" if seconds is None else f"{seconds:>{width - 1}.3f}s"


def exponent(value: float | None) -> str:
    return "—" if value is None else f"{value:.2f}"


def limited(fn: Callable, args: tuple, limit: float) -> tuple[str, object, float | None]:
    """Run ``fn(*args)`` in its own process, stopped after `limit` seconds: ("ok", result, CPU seconds of
    the call) or ("stopped at N s", None, None). For outside libraries whose time grows too fast to wait for."""
    import multiprocessing as mp

    queue: mp.Queue = mp.Queue()
    proc = mp.Process(target=_timed_child, args=(fn, args, queue), daemon=True)
    proc.start()
    proc.join(limit)
    if proc.is_alive():
        proc.terminate()
        proc.join()
        return f"stopped at {limit:.0f} s", None, None
    if queue.empty():
        return "crashed", None, None
    seconds, result = queue.get()
    return "ok", result, seconds


def _timed_child(fn: Callable, args: tuple, queue) -> None:
    start = time.process_time()
    result = fn(*args)
    queue.put((time.process_time() - start, result))
