"""Run every benchmark in this folder, one after another, each in its own process.

Each `bench_*.py` prints its own table (the project next to the outside library it is compared with, and
the ratio); `make bench` installs the `bench` extra first. Results are copied by hand into docs/benchmarks.md
together with the machine they came from.

The benchmarks on the IPC 2020 HTN problems (`bench_ipc.py`, `bench_recognize_ipc.py`) need that suite's folder,
which the project does not ship: ``run_all.py --ipc DIR`` passes it to them; without it they are skipped, saying so.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path


NEEDS_IPC = ("bench_ipc.py", "bench_recognize_ipc.py")
"""Benchmarks whose first argument is the folder of the IPC 2020 HTN problems."""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ipc", metavar="DIR", help="the IPC 2020 HTN problems' folder (for bench_ipc, bench_recognize_ipc)")
    args = ap.parse_args(argv)
    here = Path(__file__).resolve().parent
    failed = []
    for script in sorted(here.glob("bench_*.py")):
        print(f"\n=== {script.name} ===", flush=True)
        extra = []
        if script.name in NEEDS_IPC:
            if not args.ipc:
                print("skipped: give the IPC 2020 problems' folder with --ipc DIR", flush=True)
                continue
            extra = [args.ipc]
        if subprocess.call([sys.executable, str(script), *extra]) != 0:
            failed.append(script.name)
    if failed:
        print("failed: " + ", ".join(failed), file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
