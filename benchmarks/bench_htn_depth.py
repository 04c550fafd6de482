"""Memory of `mgc plan` against the depth of a recursive decomposition (issue 22, row 5): sizes 1×, 2×, 4×, 8×.

The domain is a tail-recursive walk along a chain of N objects (``walk(x) → move(x, next), walk(next)``, ended
by a method whose precondition is ``last(x)``): the plan has N actions and its decomposition is N levels deep,
so the search's branch is 2N steps long, while the state keeps one ``at`` fact (the memory measured is the
search's, not a growing state's: the depth-first search keeps the state of every open choice point, so a
state that itself grows with the depth costs the square of it there). Each size runs in a fresh ``mgc plan … --format json`` subprocess, for
each search of the portfolio alone (``--search depth-first`` / ``progression``) and the default portfolio;
the child's peak resident memory (``ru_maxrss``) less that of a 10-object run (the interpreter and the
imports) is the memory the depth costs. The fitted exponent is the slope of log(memory above the baseline)
against log(N): 1 is linear, 2 quadratic. CPU seconds are printed next to it.

Run: ``.venv/bin/python benchmarks/bench_htn_depth.py [--base 1000]``.
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def chain_domain(n: int) -> str:
    objects = ", ".join(f"a{i}" for i in range(n + 1))
    links = ", ".join(f"next(a{i}, a{i + 1})" for i in range(n))
    return f"""domain chain
types thing
objects {objects}: thing
predicates next(x: thing, y: thing), last(x: thing), at(x: thing)
init {links}, last(a{n}), at(a0)
operator move(x: thing, y: thing)
  pre at(x), next(x, y)
  del at(x)
  add at(y)
task walk(x: thing)
method step = walk(x) vars x: thing, y: thing pre next(x, y):
  s: move(x, y), r: walk(y)
  order s < r
method stop = walk(x) vars x: thing pre last(x):
init tasks t: walk(a0)
"""


def run(n: int, search: str, folder: Path) -> tuple[float, float]:
    """(peak resident MiB, CPU seconds) of one `mgc plan` on the chain of `n` objects."""
    path = folder / f"chain{n}.mg"
    path.write_text(chain_domain(n), encoding="utf-8")
    command = [sys.executable, "-m", "mgc", "plan", str(path), "--format", "json", "--search", search,
               "--max-depth", str(4 * n + 100), "--max-nodes", str(20 * n + 1000)]
    child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, cwd=ROOT)
    _, status, usage = os.wait4(child.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"mgc plan failed on {n} objects with --search {search}: {child.stderr.read().decode()[:400]}")
    return usage.ru_maxrss / 1024, usage.ru_utime + usage.ru_stime


def exponent(sizes: list[int], values: list[float]) -> float:
    """Least-squares slope of log(value) against log(size)."""
    xs = [math.log(s) for s in sizes]
    ys = [math.log(max(v, 1e-9)) for v in values]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--base", type=int, default=1000, help="N at 1× (default 1000)")
    args = parser.parse_args()
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; load: {load}")
    sizes = [args.base * k for k in (1, 2, 4, 8)]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        print("| search | N (depth) | peak MiB | above baseline MiB | CPU s |")
        print("| --- | ---: | ---: | ---: | ---: |")
        for search in ("depth-first", "progression", "portfolio"):
            base, _ = run(10, search, folder)
            above, cpu = [], []
            for n in sizes:
                mem, seconds = run(n, search, folder)
                above.append(max(mem - base, 0.1))
                cpu.append(seconds)
                print(f"| {search} | {n} | {mem:.1f} | {mem - base:.1f} | {seconds:.2f} |", flush=True)
            print(f"| {search} | fitted exponent | | memory {exponent(sizes, above):.2f} | time "
                  f"{exponent(sizes, cpu):.2f} |", flush=True)
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"load at the end: {load}")
    return 0


if __name__ == "__main__":
    started = time.time()
    code = main()
    print(f"({time.time() - started:.0f} s)")
    sys.exit(code)
