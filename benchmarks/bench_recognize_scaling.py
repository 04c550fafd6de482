"""Plan recognition cost against the length of the stream (issue 22): one object's repeated goals.

One block picked up again and again (seed 000's pick-up, each round's GO_TO/SEARCH in a random order), at
1×, 2×, 4× and 8× a base length; per observation, `Recognizer.observe` plus the full report. The cost of one
observation should not grow with the history: the fitted exponent of the mean time per observation against
the stream length should be about 0 (total time linear). Lexicons: the seed's hand-written one, the one
derived from the seed's two methods, and the one derived from all three methods of grammars/pick_up.mg, whose
dangling GO_TOs (each a pending pick-up of its own, `m_pickup_near`) are genuine ambiguity that grows with the
rounds until the beam cuts — reported as such. No outside library does incremental CCG plan recognition,
so there is no comparison column.

    python benchmarks/bench_recognize_scaling.py [--base ACTIONS] [--repeat N]
"""
from __future__ import annotations

import argparse
import random
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import dsl  # noqa: E402
import grammars  # noqa: E402
from bench_recognize import lexicons, measure  # noqa: E402
from dsl.recognize import Recognizer  # noqa: E402
from growth import DOUBLINGS, fitted_exponent  # noqa: E402

STEPS = ("MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP")


def stream(actions: int, seed: int) -> list[str]:
    rng = random.Random(seed)
    out: list[str] = []
    while len(out) < actions:
        first = ["GO_TO", "SEARCH"] if rng.random() < 0.5 else ["SEARCH", "GO_TO"]
        out.extend(f"{a}(block1)" for a in first + list(STEPS))
    return out[:actions]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", type=int, default=250, help="actions at 1× (default 250: 50 pick-ups)")
    ap.add_argument("--repeat", type=int, default=2, help="streams per size (default 2)")
    args = ap.parse_args(argv)
    rows = lexicons(dsl.load(grammars.path("pick_up.mg")))
    sizes = [args.base * k for k in DOUBLINGS]
    print("CPU ms per observation")
    print(f"{'lexicon':<22} {'actions':>7} {'mean ms':>8} {'p99 ms':>8} {'total s':>8}  packed, beam cut")
    for name, dom, lex in rows:
        means = []
        for n in sizes:
            times: list[float] = []
            packed, cut = 0, False
            for s in range(args.repeat):
                rec = Recognizer(dom, lex)
                t, state = measure(rec, stream(n, s))
                times += t
                packed = max(packed, max(len(c.explanations) for c in state.components))
                cut |= state.approximate
            ms = sorted(x * 1e3 for x in times)
            mean = statistics.fmean(ms)
            means.append(mean)
            print(f"{name:<22} {n:>7} {mean:8.3f} {ms[int(len(ms) * 0.99)]:8.3f} {sum(ms) / 1e3 / args.repeat:8.2f}"
                  f"  {packed}, {'yes' if cut else 'no'}")
        print(f"{name:<22} fitted exponent of time per observation in the stream length: {fitted_exponent(sizes, means):+.2f}"
              f" (0 = flat; 8× the actions: {means[-1] / means[0]:.2f}× per observation)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
