"""Plan recognition latency: 1,000-action streams of 10 interleaved pick-ups (seed 000, Section V.A).

The seed's domain with ten blocks; each stream holds 200 pick-ups (20 rounds of the ten blocks), each block's
five actions in one of its two valid orders, the ten blocks' actions randomly interleaved. Measured per
observation: `Recognizer.observe` alone, and observe plus the full report (completed, pending with missing
and next, probabilities). The seed's hand-written lexicon; the lexicon derived from the seed's two methods;
and the one derived from all three methods of grammars/pick_up.mg, where `m_pickup_near` (no GO_TO) makes
every GO_TO also explainable as the start of another, unfinished pick-up — genuine ambiguity: unpacked, the
explanations multiply past any beam; packed (docs/recognition.md, "Packing"), about one class per round.
The last column is the most packed explanations of a component, and how many explanations the final state
stands for (a power of ten); `--unpacked` adds the rows of `Recognizer(..., pack=False)`.
Times are CPU times (the machine is shared). Goal: under 1 ms per observation. No outside library does incremental CCG plan recognition, so there is no
comparison column.
"""
from __future__ import annotations

import dataclasses
import random
import statistics
import sys
import time

import dsl
import grammars
from dsl.recognize import BEAM, Recognizer, derive_recognition

BLOCKS = 10
ROUNDS = 20
STREAMS = 3


def domain():
    text = grammars.path("pick_up.mg").read_text(encoding="utf-8")
    names = ", ".join(f"block{i}" for i in range(1, BLOCKS + 1))
    return dsl.loads(text.replace("objects block1: block;", f"objects {names}: block;"), path="bench.mg")


def stream(rng: random.Random) -> list[str]:
    queues = []
    for _ in range(ROUNDS):
        for b in range(1, BLOCKS + 1):
            first = ["GO_TO", "SEARCH"] if rng.random() < 0.5 else ["SEARCH", "GO_TO"]
            queues.append([f"{a}(block{b})" for a in first + ["MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"]])
    out = []
    for r in range(ROUNDS):                      # ten goals in flight at a time
        active = [list(q) for q in queues[r * BLOCKS:(r + 1) * BLOCKS]]
        while any(active):
            q = rng.choice([q for q in active if q])
            out.append(q.pop(0))
    return out


def measure(rec: Recognizer, actions: list[str], report: bool = True) -> tuple[list[float], object]:
    """CPU seconds of each observation (`observe`, and with `report` the full report), and the final state."""
    observations = [rec.parse(a, i) for i, a in enumerate(actions)]
    state = rec.initial()
    times = []
    for obs in observations:
        t0 = time.process_time()
        state = rec.observe(state, obs)
        if report:
            rec.report(state)
        times.append(time.process_time() - t0)
    return times, state


def lexicons(d) -> list[tuple[str, object, object]]:
    """(label, domain, recognition lexicon) of the three lexicons measured on the seed's domain `d`: the
    hand-written one, the one derived from the seed's two methods, the one derived from all three."""
    seed_only = dataclasses.replace(d, methods=tuple(m for m in d.methods if m.name in ("m_pickup", "m_grasp")))
    return [("hand-written", d, None), ("derived, seed methods", seed_only, derive_recognition(seed_only)),
            ("derived, all methods", d, derive_recognition(d))]


def main() -> int:
    d = domain()
    (hand, _, _), (seed, seed_only, seed_lex), (every, _, all_lex) = lexicons(d)
    rows = [  # label, lexicon, goal prefix, beam, streams, packed
        (hand, d, None, "PickUp", BEAM, STREAMS, True),
        (seed, seed_only, seed_lex, "pick_up", BEAM, STREAMS, True),
        (every, d, all_lex, "pick_up", BEAM, STREAMS, True),
        (every, d, all_lex, "pick_up", 8, STREAMS, True),
    ]
    if "--unpacked" in sys.argv[1:]:
        rows += [("unpacked, all methods", d, all_lex, "pick_up", BEAM, 1, False),
                 ("unpacked, all methods", d, all_lex, "pick_up", 8, STREAMS, False)]
    print("CPU ms per observation")
    print(f"{'lexicon':<22} {'beam':>5} {'measured':<15} {'mean ms':>8} {'p50 ms':>8} {'p99 ms':>8} {'max ms':>8}"
          "  goals done  packed/component, explanations")
    worst = 0.0
    for name, dom, lex, goal, beam, streams, pack in rows:
        for report in (False, True):
            times: list[float] = []
            done = []
            beams: list[int] = []
            approximate = False
            for s in range(streams):
                rec = Recognizer(dom, lex, beam=beam, pack=pack)
                t, state = measure(rec, stream(random.Random(s)), report)
                times += t
                best = [c.explanations[0][1] for c in state.components]     # one component per block
                done.append(sum(1 for e in best for r in e.roots if str(getattr(r, "category", "")).startswith(goal)))
                beams.append(max(len(c.explanations) for c in state.components))
                approximate |= state.approximate
                count = state.count
            ms = sorted(x * 1e3 for x in times)
            mean = statistics.fmean(ms)
            if report and pack and beam == BEAM:
                worst = max(worst, mean)
            label = "observe+report" if report else "observe"
            print(f"{name:<22} {beam:>5} {label:<15} {mean:8.3f} {ms[len(ms) // 2]:8.3f} {ms[int(len(ms) * 0.99)]:8.3f} "
                  f"{ms[-1]:8.3f}  {min(done)}/{ROUNDS * BLOCKS}     {max(beams)}, 1e{len(str(count)) - 1}"
                  f"{' (beam cut)' if approximate else ''}")
    print(f"goal < 1 ms per observation with report, every packed beam-256 row: "
          f"{'met' if worst < 1.0 else 'NOT met'} (worst mean {worst:.3f} ms)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
