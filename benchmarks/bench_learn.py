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

Then **the shape of the sample**: the same total of S symbols (S = 125,000 × 1, 2, 4, 8) as one
demonstration, as S/50 demonstrations of 50, and as one demonstration of S/2 symbols beside S/100 of 50
(a padded N × longest matrix would be S²/200 cells). Timed (CPU): `dsl.learn.read_sample` and
`dsl.learn.learn` (method ``acyclic``); automata-lib's ``from_finite_language`` on the same words in its own
process, stopped after ``OUTSIDE_LIMIT`` seconds; the fitted growth exponent per shape; the `tracemalloc` peak
of reading and learning the largest single demonstration.

Run: ``python benchmarks/bench_learn.py`` (``--quick`` for N ≤ 1,000 and S ≤ 250,000).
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
sys.path.insert(0, str(Path(__file__).resolve().parent))

from dsl.automata import from_strings  # noqa: E402
from dsl.learn import learn, read_sample  # noqa: E402
from growth import DOUBLINGS, cpu, exponent, fitted_exponent, limited, show  # noqa: E402

LENGTH = 50
SYMBOLS = [f"1.{i % 4}-0→0.{i // 4}-{i % 3}" for i in range(20)]
OUTSIDE_LIMIT = 60.0
"""Seconds one automata-lib run of the shape table may take before it is stopped."""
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
        shapes_table(Path(tmp), DOUBLINGS[:2] if "--quick" in argv else DOUBLINGS, have_automata)
    return 0


def shaped(total: int, shape: str, seed: int = 7) -> list[tuple[str, ...]]:
    """`total` random symbols as one demonstration, as demonstrations of 50, or as one half-length
    demonstration beside demonstrations of 50."""
    rng = random.Random(seed)

    def word(n: int) -> tuple[str, ...]:
        return tuple(rng.choice(SYMBOLS) for _ in range(n))

    if shape == "one line":
        return [word(total)]
    if shape == "lines of 50":
        return [word(LENGTH) for _ in range(total // LENGTH)]
    return [word(total // 2)] + [word(LENGTH) for _ in range(total // 2 // LENGTH)]


def _automata_lib_states(words) -> int:
    return len(automata_lib(words).states)


def _read_and_learn(path: Path):
    return learn(read_sample(path))


def shapes_table(tmp: Path, factors, have_automata: bool) -> None:
    print("\nThe shape of the sample: S symbols in all (CPU seconds; read = read_sample, learn = dsl.learn.learn)")
    print(f"{'shape':>12} {'S':>9} {'lines':>6} {'states':>9} | {'read':>7} {'learn':>7} {'total':>7} | "
          f"{'automata-lib':>12}")
    largest = None
    for shape in ("one line", "lines of 50", "one half + 50s"):
        sizes, totals, theirs, stopped = [], [], [], False
        for f in factors:
            total = 125_000 * f
            words = shaped(total, shape)
            path = tmp / f"shape_{shape.replace(' ', '_')}_{total}.txt"
            write_fig8_format(words, path)
            t_read, sample = cpu(lambda: read_sample(path), 1)
            t_learn, learned = cpu(lambda: learn(sample), 1)
            assert learned.dfa == from_strings(words, method="incremental") if total <= 250_000 else True
            t_alib = None
            if have_automata and not stopped:
                status, states, t_alib = limited(_automata_lib_states, (words,), OUTSIDE_LIMIT)
                if status != "ok":
                    stopped = True
                    print(f"    automata-lib: {status}; larger sizes skipped")
                else:
                    assert states == learned.dfa.n_states, (states, learned.dfa.n_states)
            sizes.append(total)
            totals.append(t_read + t_learn)
            theirs.append(t_alib)
            print(f"{shape:>12} {total:>9} {len(words):>6} {learned.dfa.n_states:>9} | {show(t_read, 7)} "
                  f"{show(t_learn, 7)} {show(t_read + t_learn, 7)} | {show(t_alib, 12)}", flush=True)
            if shape == "one line":
                largest = path
        print(f"growth exponent ({shape}): ours {exponent(fitted_exponent(sizes, totals))}, "
              f"automata-lib {exponent(fitted_exponent(sizes, theirs))}")
    if largest is not None:
        print(f"peak memory (tracemalloc) reading and learning {largest.name}: "
              f"{peak_memory(lambda: _read_and_learn(largest)):.0f} MiB")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
