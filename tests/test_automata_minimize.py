"""Hopcroft's minimization on partial DFAs (Valmari–Lehtinen) against an exhaustive reference and Brzozowski.

`moore` is the textbook fixpoint, written for clarity: split blocks by (finality, block of the successor on
every symbol, "none" for a missing move) until nothing changes. The trim minimal DFA is unique up to
renaming and every minimizer returns it canonically numbered, so the three must be ``==``.
"""
from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dsl.automata import Dfa, accepts, brzozowski, canonical, coreachable, hopcroft, is_minimal, minimize, words


def moore(dfa: Dfa) -> Dfa:
    """The canonical trim minimal DFA by Moore's refinement on the trimmed automaton (the exhaustive reference)."""
    dfa = canonical(dfa)
    table = dfa.table
    first = {}
    block = [first.setdefault(bool(dfa.final[q]), len(first)) for q in range(dfa.n_states)]
    while True:
        signature = [(block[q], tuple((a, block[t]) for a, t in sorted(table[q].items())))
                     for q in range(dfa.n_states)]
        numbering: dict = {}
        refined = [numbering.setdefault(sig, len(numbering)) for sig in signature]
        if len(numbering) == len(set(block)):
            break
        block = refined
    edges = {(block[q], a, block[t]) for q in range(dfa.n_states) for a, t in table[q].items()}
    accepting = {block[q] for q in dfa.accepting}
    return canonical(Dfa.from_edges(dfa.alphabet, len(set(block)), block[dfa.start], accepting, sorted(edges)))


@st.composite
def partial_dfas(draw, max_states: int = 12, symbols: str = "abcd"):
    """Random partial DFAs: missing moves, unreachable and dead states, any start, finals anywhere."""
    n = draw(st.integers(1, max_states))
    alphabet = symbols[:draw(st.integers(1, len(symbols)))]
    density = draw(st.sampled_from([0.2, 0.5, 0.9, 1.0]))
    edges = []
    for q in range(n):
        for a in alphabet:
            if draw(st.floats(0, 1)) < density:
                edges.append((q, a, draw(st.integers(0, n - 1))))
    accepting = draw(st.sets(st.integers(0, n - 1)))
    return Dfa.from_edges(alphabet, n, draw(st.integers(0, n - 1)), accepting, edges)


@settings(max_examples=250, deadline=None, suppress_health_check=list(HealthCheck))
@given(partial_dfas())
def test_hopcroft_is_the_trim_minimal_dfa(dfa):
    minimal = hopcroft(dfa)
    assert minimal == moore(dfa) == brzozowski(dfa)
    assert is_minimal(minimal) and minimize(minimal) == minimal
    for w in words(dfa, 5, 200):
        assert accepts(minimal, w)
    for w in words(minimal, 5, 200):
        assert accepts(dfa, w)


@settings(max_examples=100, deadline=None, suppress_health_check=list(HealthCheck))
@given(partial_dfas(max_states=40, symbols="ab"))
def test_hopcroft_on_larger_binary_automata(dfa):
    assert hopcroft(dfa) == moore(dfa)


def test_concatenation_of_distinct_symbols_is_its_own_minimal_dfa():
    k = 3000
    symbols = [f"s{i:04d}" for i in range(k)]
    chain = Dfa.from_edges(symbols, k + 1, 0, [k], [(i, symbols[i], i + 1) for i in range(k)])
    assert hopcroft(chain) == canonical(chain) and hopcroft(chain).n_states == k + 1
    # a second chain, on "t" and then the first one's symbols, merges with the first after one step
    twin = [(0, "t", k + 1)] + [(k + i, symbols[i], k + i + 1) for i in range(1, k)]
    both = Dfa.from_edges(symbols + ["t"], 2 * k + 1, 0, [k, 2 * k], [(i, symbols[i], i + 1) for i in range(k)] + twin)
    merged = hopcroft(both)
    assert merged.n_states == k + 1 and merged == moore(both)


def test_canonical_bfs_order_on_wide_and_thin_layers():
    """`canonical` expands thin frontiers in Python and wide ones with numpy; both give the BFS order."""
    rng = np.random.default_rng(7)
    n, k = 3000, 3
    src = np.repeat(np.arange(n), k)
    sym = np.tile(np.arange(k), n).astype(np.int32)
    # a broom: a long handle (thin layers), then a bushy head (wide layers)
    dst = np.where(src < 200, src + 1, rng.integers(200, n, n * k)).astype(np.int32)
    dfa = Dfa.from_arrays(("a", "b", "c"), 0, rng.random(n) < 0.2, src, sym, dst)
    got = canonical(dfa, trim=False)
    # reference: plain BFS in Python
    order, seen = [dfa.start], {dfa.start}
    for q in order:
        for _, t in dfa.table[q].items():
            if t not in seen:
                seen.add(t)
                order.append(t)
    renumber = {q: i for i, q in enumerate(order)}
    expected = Dfa.from_edges(dfa.alphabet, len(order), 0, [renumber[q] for q in order if dfa.final[q]],
                              [(renumber[q], a, renumber[t]) for q in order for a, t in dfa.table[q].items()])
    assert got == expected
    alive, stack = set(np.flatnonzero(dfa.final).tolist()), list(np.flatnonzero(dfa.final).tolist())
    into: dict[int, list[int]] = {}
    for q, _, t in dfa.edges():
        into.setdefault(t, []).append(q)
    while stack:
        for q in into.get(stack.pop(), ()):
            if q not in alive:
                alive.add(q)
                stack.append(q)
    assert coreachable(dfa).tolist() == [q in alive for q in range(n)]
