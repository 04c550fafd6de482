"""`mgc plan --batch` scaling: the batch runner (`mgc.batch.plan_batch`) on 1 and 2 workers, against a bare
thread pool running the same child per problem (`concurrent.futures`, no Dask, no results file) — what the
runner's cluster, resumable file and plan files cost on top of the work itself.

Usage: ``nice -n 10 .venv/bin/python benchmarks/bench_batch.py [--base 2] [--timeout 30]``.

The problems are generated typed-transport problems (`hddl_gen.transport`, 2 packages, 5 locations, one seed
each), sizes `--base` × 1, 2, 4, 8. Times are wall-clock seconds of the whole batch (the work is in child
processes, so the parent's CPU time says nothing); the fitted exponent of wall time against problems should be
1 (a batch grows with its problems), and 2 workers should approach twice 1 worker's throughput on a machine
with 2 idle cores. The machine and its load are printed first and last: on a shared machine wall times depend
on it.
"""
from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from growth import DOUBLINGS, exponent, fitted_exponent  # noqa: E402
from hddl_gen import transport  # noqa: E402
from mgc.batch import PlanLimits, find_problems, plan_batch, plan_problem  # noqa: E402


def write_problems(folder: Path, count: int) -> None:
    """`count` transport problems, one folder each (``pNN/domain.hddl``, ``pNN/problem.hddl``)."""
    for i in range(count):
        problem = transport(2, 5, 1, seed=i)
        (folder / f"p{i:03d}").mkdir(parents=True)
        (folder / f"p{i:03d}" / "domain.hddl").write_text(problem.domain_text, encoding="utf-8")
        (folder / f"p{i:03d}" / "problem.hddl").write_text(problem.problem_text, encoding="utf-8")


def timed(fn) -> tuple[float, object]:
    start = time.perf_counter()
    out = fn()
    return time.perf_counter() - start, out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--base", type=int, default=2, help="problems at size 1× (default 2)")
    parser.add_argument("--timeout", type=float, default=30.0)
    args = parser.parse_args()
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; load: {load}")
    limits = PlanLimits(timeout=args.timeout)
    rows, sizes, two = [], [], []
    for factor in DOUBLINGS:
        count = args.base * factor
        with tempfile.TemporaryDirectory() as tmp:
            problems_dir = Path(tmp) / "problems"
            write_problems(problems_dir, count)
            one, first = timed(lambda: plan_batch(problems_dir, Path(tmp) / "out1", limits, workers=1))
            both, second = timed(lambda: plan_batch(problems_dir, Path(tmp) / "out2", limits, workers=2))
            problems = find_problems(problems_dir)
            with ThreadPoolExecutor(max_workers=2) as pool:
                bare, _ = timed(lambda: list(pool.map(lambda p: plan_problem(p, limits), problems)))
        solved = sum(r["outcome"] == "solved" for r in second.results)
        assert solved == sum(r["outcome"] == "solved" for r in first.results) == count, "every problem is solvable"
        sizes.append(count)
        two.append(both)
        rows.append(f"| {count} | {one:.1f} | {both:.1f} | {one / both:.2f} | {bare:.1f} | {both / bare:.2f} |")
        print(rows[-1], flush=True)
    print()
    print("| problems | 1 worker (s) | 2 workers (s) | speed-up | thread pool, 2 (s) | runner / pool |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: |")
    print("\n".join(rows))
    print(f"\nfitted exponent of wall time (2 workers) against problems: {exponent(fitted_exponent(sizes, two))}")
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"load at the end: {load}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
