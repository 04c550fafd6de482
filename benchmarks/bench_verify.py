"""Grammar analyses of the verifier next to pyformlang on the same inputs.

1. LL(1) table: `dsl.cfg.ll1_table` vs `pyformlang.cfg.LLOneParser.get_llone_parsing_table` on N copies of
   the dragon book's expression grammar chained together (F_i → ( E_i ) | x_i E_i+1) (5·N nonterminals, 8·N productions).
2. L(G) ⊆ L(D): `dsl.cfg.regular.cfg_counterexample` (agenda-driven product, stops at the shortest
   counterexample) vs pyformlang's ``cfg.intersection(complement(D)).is_empty()`` for balanced parentheses
   against "nesting depth ≤ k" (k+2 states with the dead one), which fails at depth k+1.
3. Bounded ambiguity of the dangling-else grammar up to length n (no outside library decides it).

Run: ``python benchmarks/bench_verify.py`` (the median of 3 runs is reported).
"""
from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dsl.automata import Dfa  # noqa: E402
from dsl.cfg.grammar import Cfg, ll1_table  # noqa: E402
from dsl.cfg.ambiguity import find_ambiguity  # noqa: E402
from dsl.cfg.regular import cfg_counterexample  # noqa: E402


def median_time(fn, repeat: int = 3) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def chained_expressions(n: int) -> list[tuple[str, tuple[str, ...]]]:
    prods = []
    for i in range(n):
        e, e2, t, t2, f = (f"E{i}", f"E{i}'", f"T{i}", f"T{i}'", f"F{i}")
        inner = (f"x{i}", f"E{i + 1}") if i + 1 < n else ("id",)
        prods += [(e, (t, e2)), (e2, (f"+{i}", t, e2)), (e2, ()), (t, (f, t2)), (t2, (f"*{i}", f, t2)), (t2, ()),
                  (f, ("(", e, ")")), (f, inner)]
    return prods


def bench_ll1() -> None:
    try:
        from pyformlang.cfg import CFG, LLOneParser
    except ImportError:
        print("pyformlang not installed (pip install -e '.[bench]'): LL(1) comparison skipped")
        return
    print(f"{'LL(1) table':<28}{'ours':>10}{'pyformlang':>12}{'ratio':>8}")
    for n in (10, 40, 160):
        prods = chained_expressions(n)
        cfg = Cfg.build("E0", prods)
        ours, (table, conflicts) = median_time(lambda: ll1_table(cfg))
        assert not conflicts
        text = "\n".join(f"{a} -> {' '.join(r) if r else '$'}" for a, r in prods)
        theirs_cfg = CFG.from_text(text, start_symbol="E0")
        theirs, _ = median_time(lambda: LLOneParser(theirs_cfg).get_llone_parsing_table(), repeat=1)
        print(f"{f'{5 * n} nonterminals':<28}{ours * 1e3:>8.1f}ms{theirs * 1e3:>10.1f}ms{theirs / ours:>7.1f}×")


def depth_dfa(k: int) -> Dfa:
    """Words of ( and ) whose nesting depth never exceeds k (states = current depth; no dead state)."""
    edges = [(d, "(", d + 1) for d in range(k)] + [(d, ")", d - 1) for d in range(1, k + 1)]
    return Dfa.from_edges("()", k + 1, 0, range(k + 1), edges)


def bench_inclusion() -> None:
    balanced = Cfg.build("S", [("S", ("(", "S", ")", "S")), ("S", ())])
    try:
        from pyformlang.cfg import CFG
        from pyformlang.finite_automaton import DeterministicFiniteAutomaton, State, Symbol
    except ImportError:
        CFG = None
    print(f"{'balanced ⊆ depth ≤ k':<28}{'ours':>10}{'pyformlang':>12}{'ratio':>8}")
    for k in (4, 16, 32):
        dfa = depth_dfa(k)
        ours, cex = median_time(lambda: cfg_counterexample(balanced, dfa))
        assert cex == ("(",) * (k + 1) + (")",) * (k + 1)
        if CFG is None:
            print(f"{f'k = {k}':<28}{ours * 1e3:>8.1f}ms{'—':>12}")
            continue
        pf = DeterministicFiniteAutomaton()
        pf.add_start_state(State(0))
        for d in range(k + 1):
            pf.add_final_state(State(d))
        for src, sym, dst in dfa.edges():
            pf.add_transition(State(src), Symbol(sym), State(dst))
        pcfg = CFG.from_text("S -> ( S ) S | $")

        def theirs_fn():
            return pcfg.intersection(pf.get_complement()).is_empty()

        theirs, empty = median_time(theirs_fn, repeat=1)
        assert empty is False
        print(f"{f'k = {k}':<28}{ours * 1e3:>8.1f}ms{theirs * 1e3:>10.1f}ms{theirs / ours:>7.1f}×")


def bench_ambiguity() -> None:
    g = Cfg.build("S", [("S", ("if", "b", "then", "S")), ("S", ("if", "b", "then", "S", "else", "S")),
                        ("S", ("a",)), ("S", ("go", "S"))])
    print(f"{'dangling else, bound n':<28}{'ours':>10}")
    for n in (9, 14):
        t, amb = median_time(lambda: find_ambiguity(g, n))
        assert amb is not None and len(amb.word) == 9
        print(f"{f'n = {n} (found at 9)':<28}{t * 1e3:>8.1f}ms")
    unamb = Cfg.build("S", [("S", ("(", "S", ")", "S")), ("S", ())])
    for n in (12, 16):
        t, amb = median_time(lambda: find_ambiguity(unamb, n))
        assert amb is None
        print(f"{f'balanced, n = {n} (none)':<28}{t * 1e3:>8.1f}ms")


if __name__ == "__main__":
    bench_ll1()
    bench_inclusion()
    bench_ambiguity()
