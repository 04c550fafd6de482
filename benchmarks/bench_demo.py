"""`mgc demo` end to end: wall time per stage and in total, CPU time, peak memory, for several --frames.

The demo must finish in under two minutes on a 2-core machine; the synthetic recordings dominate, so the
table shows how the total grows with the video frames per phase of each demonstrated move.

    python benchmarks/bench_demo.py [FRAMES…]      # default: 1 2 3
"""
from __future__ import annotations

import resource
import sys
import tempfile
import time
from pathlib import Path

from mgc.demo import DemoOptions, run_demo


def main(argv: list[str]) -> int:
    frames = [int(a) for a in argv] or [1, 2, 3]
    names = None
    print("frames | " + "stage seconds … | total s | CPU s | ok")
    for n in frames:
        with tempfile.TemporaryDirectory() as tmp:
            cpu0 = time.process_time()
            result = run_demo(DemoOptions(out=Path(tmp) / "demo", frames=n))
            cpu = time.process_time() - cpu0
        if names is None:
            names = [s.name for s in result.stages]
            print("       | " + " ".join(f"{s[:10]:>10}" for s in names))
        print(f"{n:>6} | " + " ".join(f"{s.seconds:>10.2f}" for s in result.stages)
              + f" | {result.seconds:7.1f} | {cpu:5.1f} | {result.ok}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak RSS of this process: {peak:.0f} MiB (vision workers not counted)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
