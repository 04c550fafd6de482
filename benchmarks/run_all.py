"""Run every benchmark in this folder, one after another, each in its own process.

Each `bench_*.py` prints its own table (the project next to the outside library it is compared with, and
the ratio); `make bench` installs the `bench` extra first. Results are copied by hand into docs/benchmarks.md
together with the machine they came from.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def main() -> int:
    here = Path(__file__).resolve().parent
    failed = []
    for script in sorted(here.glob("bench_*.py")):
        print(f"\n=== {script.name} ===", flush=True)
        if subprocess.call([sys.executable, str(script)]) != 0:
            failed.append(script.name)
    if failed:
        print("failed: " + ", ".join(failed), file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
