"""Demonstrations → minimum DFA: `mgc learn`'s construction next to automata-lib and pyformlang.

N random demonstrations (N = 100, 1,000, 10,000), each 50 symbols over a 20-symbol alphabet of
connection symbols (``"1.i-0→0.k-l"``), written in Fig. 8's quoted format. Timed:

- **ours**: read the file (`dsl.learn.read_sample`) and build the canonical trim minimal DFA
  (`dsl.automata.from_strings`, the numpy level-by-level construction); also the pure-Python Daciuk et al.
  incremental construction on the same words, without reading;
- **automata-lib** ``DFA.from_finite_language`` on the same language, each symbol as one character (its
  input format; the words are given in memory, so it does not pay for reading);
- **pyformlang**: the prefix-tree DFA built with ``add_transition`` and ``minimize()`` (skipped past
  `PYFORMLANG_MAX` demonstrations: 20 s already at 100).

All three must agree on the number of states. Peak memory by `tracemalloc` in a separate run. Reported:
the median of 3 runs (1 for the slow outside libraries at the largest N), wall clock and, for ours, CPU
time too (the reference machine is shared, so wall clock includes waiting for a core).

Run: ``python benchmarks/bench_learn.py`` (``--quick`` for N ≤ 1,000).
"""
from __future__ import annotations

import random
import statistics
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dsl.automata import from_strings  # noqa: E402
from dsl.learn import read_sample  # noqa: E402

LENGTH = 50
SYMBOLS = [f"1.{i % 4}-0→0.{i // 4}-{i % 3}" for i in range(20)]
PYFORMLANG_MAX = 100
"""pyformlang is run up to this many demonstrations (its minimize() takes 20 s at 100 and is far beyond a benchmark run at 1,000)."""


def demonstrations(n: int, seed: int = 2026) -> list[tuple[str, ...]]:
    rng = random.Random(seed)
    return [tuple(rng.choice(SYMBOLS) for _ in range(LENGTH)) for _ in range(n)]


def write_fig8_format(words, path: Path) -> None:
    path.write_text("\n".join(" ".join(f'"{s}"' for s in w) for w in words) + "\n", encoding="utf-8")


def timed(fn, repeat: int, clock=time.perf_counter):
    times, out = [], None
    for _ in range(repeat):
        t = clock()
        out = fn()
        times.append(clock() - t)
    return statistics.median(times), out


def peak_memory(fn) -> float:
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()


def ours(path: Path):
    return from_strings(read_sample(path).positive)


def automata_lib(words):
    from automata.fa.dfa import DFA
    chars = {s: chr(0x4E00 + i) for i, s in enumerate(SYMBOLS)}
    language = {"".join(chars[s] for s in w) for w in words}
    return DFA.from_finite_language(set(chars.values()), language)


def pyformlang(words):
    from pyformlang.finite_automaton import DeterministicFiniteAutomaton, State, Symbol
    dfa = DeterministicFiniteAutomaton()
    symbols = {s: Symbol(s) for s in SYMBOLS}
    ids = {(): 0}
    states = [State(0)]
    dfa.add_start_state(states[0])
    for w in words:
        prefix: tuple[str, ...] = ()
        for s in w:
            nxt = prefix + (s,)
            if nxt not in ids:
                ids[nxt] = len(states)
                states.append(State(len(states)))
                dfa.add_transition(states[ids[prefix]], symbols[s], states[ids[nxt]])
            prefix = nxt
        dfa.add_final_state(states[ids[prefix]])
    return dfa.minimize()


def main(argv: list[str]) -> int:
    sizes = [100, 1_000] if "--quick" in argv else [100, 1_000, 10_000]
    try:
        import automata  # noqa: F401
        have_automata = True
    except ImportError:
        have_automata = False
        print("automata-lib not installed (pip install -e '.[bench]'): comparison skipped")
    try:
        import pyformlang as _pf  # noqa: F401
        have_pyformlang = True
    except ImportError:
        have_pyformlang = False
        print("pyformlang not installed (pip install -e '.[bench]'): comparison skipped")
    print(f"{'N':>7} {'states':>8} | {'ours (read+build)':>17} {'ours CPU':>8} {'incremental':>11} {'automata-lib':>12} "
          f"{'pyformlang':>10} | {'speed-up':>8} | {'ours MiB':>8} {'a-lib MiB':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            words = demonstrations(n)
            path = Path(tmp) / f"demos_{n}.txt"
            write_fig8_format(words, path)
            t_ours, dfa = timed(lambda: ours(path), 3)
            cpu_ours, _ = timed(lambda: ours(path), 3, time.process_time)
            t_inc, inc = timed(lambda: from_strings(words, method="incremental"), 1 if n >= 10_000 else 3)
            assert inc == dfa, "the two constructions disagree"
            m_ours = peak_memory(lambda: ours(path))
            t_alib = m_alib = float("nan")
            if have_automata:
                t_alib, other = timed(lambda: automata_lib(words), 1 if n >= 10_000 else 3)
                assert len(other.states) == dfa.n_states, (len(other.states), dfa.n_states)
                m_alib = peak_memory(lambda: automata_lib(words)) if n < 10_000 else float("nan")
            t_pf = float("nan")
            if have_pyformlang and n <= PYFORMLANG_MAX:
                t_pf, other = timed(lambda: pyformlang(words), 1)
                assert len(other.states) == dfa.n_states, (len(other.states), dfa.n_states)
            speedup = t_alib / t_ours
            print(f"{n:>7} {dfa.n_states:>8} | {t_ours:>16.3f}s {cpu_ours:>7.3f}s {t_inc:>10.3f}s {t_alib:>11.3f}s "
                  f"{t_pf:>9.3f}s | {speedup:>7.1f}× | {m_ours:>8.1f} {m_alib:>9.1f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
