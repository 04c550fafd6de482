"""DFA minimization and the subset construction as the automata grow: `dsl.automata` next to automata-lib and
pyformlang.

1. **Hopcroft on a concatenation of k distinct symbols** (the word s₁ s₂ … s_k: k+1 states, k transitions,
   k symbols), k = 1,250 × 1, 2, 4, 8. Ours: `dsl.automata.hopcroft` (Valmari–Lehtinen's partition
   refinement on the partial DFA, canonical numbering included) and `brzozowski`; automata-lib's
   ``DFA(..., allow_partial=True).minify()`` and pyformlang's ``minimize()`` on the same automaton, each in
   its own process, stopped after ``--outside-limit`` seconds (later sizes are skipped once one stops).
   A textbook Hopcroft completes the automaton with a dead state: O(k·n) = quadratic here.
2. **Random DFAs**, n = 12,500 × 1, 2, 4, 8 states over 2 symbols, complete and partial (each move present
   with probability 0.8), ours next to automata-lib.
3. **The subset construction reaching its limit**: ``determinize`` of Thompson's NFA of
   ``(a|b)* a (a|b)^24`` (2^25 DFA states) with ``max_states`` = 25,000 × 1, 2, 4, 8: the time to raise E510
   should grow like the limit.

Every row prints the number of states (all libraries must agree) and CPU seconds; each table ends with the
fitted growth exponent (the slope of log time on log size). Run: ``python benchmarks/bench_automata.py``
(``--quick`` for the first two sizes).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from growth import DOUBLINGS, cpu, exponent, fitted_exponent, limited, show  # noqa: E402

from dsl.automata import Dfa, brzozowski, determinize, hopcroft, parse_regex, thompson  # noqa: E402
from dsl.core import LimitExceeded  # noqa: E402

OUTSIDE_LIMIT = 60.0
"""Seconds one outside-library run may take before it is stopped."""


def chain(k: int) -> tuple[list[str], list[tuple[int, str, int]]]:
    symbols = [f"s{i:05d}" for i in range(k)]
    return symbols, [(i, symbols[i], i + 1) for i in range(k)]


def random_edges(n: int, density: float, seed: int = 1) -> tuple[list[tuple[int, str, int]], list[int]]:
    rng = np.random.default_rng(seed)
    edges = [(q, a, int(rng.integers(n))) for q in range(n) for a in "ab" if rng.random() < density]
    finals = [q for q in range(n) if rng.random() < 0.3]
    return edges, finals


def ours(symbols, n, edges, finals) -> Dfa:
    return Dfa.from_edges(symbols, n, 0, finals, edges)


def automata_lib_states(symbols, n, edges, finals) -> int:
    from automata.fa.dfa import DFA
    transitions: dict[int, dict[str, int]] = {q: {} for q in range(n)}
    for q, a, t in edges:
        transitions[q][a] = t
    dfa = DFA(states=set(range(n)), input_symbols=set(symbols), transitions=transitions, initial_state=0,
              final_states=set(finals), allow_partial=True)
    return len(dfa.minify().states)


def pyformlang_states(symbols, n, edges, finals) -> int:
    from pyformlang.finite_automaton import DeterministicFiniteAutomaton, State, Symbol
    dfa = DeterministicFiniteAutomaton()
    states = [State(q) for q in range(n)]
    dfa.add_start_state(states[0])
    for q in finals:
        dfa.add_final_state(states[q])
    for q, a, t in edges:
        dfa.add_transition(states[q], Symbol(a), states[t])
    return len(dfa.minimize().states)


def _have(module: str) -> bool:
    try:
        __import__(module)
        return True
    except ImportError:
        print(f"{module} not installed (pip install -e '.[bench]'): its column is skipped")
        return False


def outside(label: str, fn, args, limit: float, stopped: dict, expected: int) -> float | None:
    if stopped.get(label):
        return None
    status, states, seconds = limited(fn, args, limit)
    if status != "ok":
        stopped[label] = True
        print(f"    {label}: {status}; larger sizes skipped")
        return None
    assert states == expected, (label, states, expected)
    return seconds


def concatenation_table(factors, limit: float, libraries: dict[str, bool]) -> None:
    print("\n1. Hopcroft on a concatenation of k distinct symbols (CPU seconds)")
    print(f"{'k':>7} {'states':>7} | {'hopcroft':>9} {'brzozowski':>10} | {'automata-lib':>12} {'pyformlang':>10}")
    sizes, times, stopped = [], {"hopcroft": [], "brzozowski": [], "automata-lib": [], "pyformlang": []}, {}
    for f in factors:
        k = 1250 * f
        symbols, edges = chain(k)
        dfa = ours(symbols, k + 1, edges, [k])
        t_h, minimal = cpu(lambda: hopcroft(dfa), 3)
        t_b, other = cpu(lambda: brzozowski(dfa), 1)
        assert minimal == other and minimal.n_states == k + 1
        args = (symbols, k + 1, edges, [k])
        t_a = outside("automata-lib", automata_lib_states, args, limit, stopped, k + 1) \
            if libraries["automata"] else None
        t_p = outside("pyformlang", pyformlang_states, args, limit, stopped, k + 1) \
            if libraries["pyformlang"] else None
        sizes.append(k)
        for name, t in (("hopcroft", t_h), ("brzozowski", t_b), ("automata-lib", t_a), ("pyformlang", t_p)):
            times[name].append(t)
        print(f"{k:>7} {minimal.n_states:>7} | {show(t_h)} {show(t_b, 10)} | {show(t_a, 12)} {show(t_p, 10)}",
              flush=True)
    print("growth exponent: " + ", ".join(f"{name} {exponent(fitted_exponent(sizes, ts))}"
                                          for name, ts in times.items()))


def random_table(factors, limit: float, libraries: dict[str, bool]) -> None:
    print("\n2. Random DFAs over 2 symbols (CPU seconds)")
    print(f"{'n':>7} {'moves':>8} {'minimal':>8} | {'hopcroft':>9} | {'automata-lib':>12}")
    for density, title in ((1.0, "complete"), (0.8, "partial")):
        sizes, ours_t, theirs_t, stopped = [], [], [], {}
        for f in factors:
            n = 12_500 * f
            edges, finals = random_edges(n, density)
            dfa = ours("ab", n, edges, finals)
            t_h, minimal = cpu(lambda: hopcroft(dfa), 1)
            t_a = outside("automata-lib", automata_lib_states, ("ab", n, edges, finals), limit, stopped,
                          minimal.n_states) if libraries["automata"] else None
            sizes.append(n)
            ours_t.append(t_h)
            theirs_t.append(t_a)
            print(f"{n:>7} {len(edges):>8} {minimal.n_states:>8} | {show(t_h)} | {show(t_a, 12)}  ({title})",
                  flush=True)
        print(f"growth exponent ({title}): hopcroft {exponent(fitted_exponent(sizes, ours_t))}, "
              f"automata-lib {exponent(fitted_exponent(sizes, theirs_t))}")


def subset_limit_table(factors) -> None:
    print("\n3. Subset construction reaching MAX_SUBSET_STATES on (a|b)* a (a|b)^24 (CPU seconds)")
    print(f"{'limit':>8} | {'time to E510':>12} {'µs per state':>12}")
    nfa = thompson(parse_regex("(a | b)* a " + " ".join(["(a | b)"] * 24)))
    sizes, times = [], []

    def run(limit: int) -> str:
        try:
            determinize(nfa, max_states=limit)
        except LimitExceeded as exc:
            return exc.diagnostics[0].code
        return "no limit reached"

    for f in factors:
        limit = 25_000 * f
        t, code = cpu(lambda: run(limit), 1)
        assert code == "E510", code
        sizes.append(limit)
        times.append(t)
        print(f"{limit:>8} | {show(t, 12)} {t / limit * 1e6:>12.1f}", flush=True)
    print(f"growth exponent: {exponent(fitted_exponent(sizes, times))}")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="sizes 1× and 2× only")
    p.add_argument("--outside-limit", type=float, default=OUTSIDE_LIMIT)
    args = p.parse_args(argv)
    factors = DOUBLINGS[:2] if args.quick else DOUBLINGS
    libraries = {"automata": _have("automata"), "pyformlang": _have("pyformlang")}
    concatenation_table(factors, args.outside_limit, libraries)
    random_table(factors, args.outside_limit, libraries)
    subset_limit_table(factors)
    return 0


if __name__ == "__main__":
    sys.exit(main())
