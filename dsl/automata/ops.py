"""Boolean and rational operations on automata: product constructions and Thompson-style gluing.

Every operation takes `Dfa`, `Nfa` or `Regex` values (see `as_dfa`) and returns the canonical trim
minimal `Dfa` of the result. A missing transition is the implicit dead state, so the products below
pair states with ``None`` (dead) where one side has no move.
"""
from __future__ import annotations

from collections import deque
from typing import Callable, Iterable, Union as _U

import numpy as np

from dsl.automata.construct import MAX_SUBSET_STATES, determinize, thompson
from dsl.automata.fa import EPS, Dfa, Nfa, dfa_to_nfa
from dsl.automata.minimization import canonical, hopcroft, reverse
from dsl.automata.regex import Regex

Automaton = _U[Dfa, Nfa, Regex]


def as_dfa(value: Automaton, max_states: int = MAX_SUBSET_STATES) -> Dfa:
    """A `Dfa` for a `Dfa` (itself), an `Nfa` (subset construction) or a `Regex` (Thompson, then subset)."""
    if isinstance(value, Dfa):
        return value
    if isinstance(value, Nfa):
        return determinize(value, max_states=max_states)
    return determinize(thompson(value), max_states=max_states)


def product(a: Automaton, b: Automaton, accept: Callable[[bool, bool], bool],
            complete: bool = False, minimal: bool = True) -> Dfa:
    """The reachable product of `a` and `b` over the union of their alphabets, accepting a pair when
    ``accept(in_a, in_b)``. With `complete`, pairs where one side is dead (None) are explored too (for
    ∪, −, △); ``accept(False, False)`` must be False, since the pair of dead states is never stored.
    With ``minimal=False`` the result is only trimmed and canonically numbered (no Hopcroft), which is
    enough for enumerating and counting its words."""
    a, b = as_dfa(a), as_dfa(b)
    alpha = tuple(sorted(set(a.alphabet) | set(b.alphabet)))
    ta, tb = a.table, b.table
    fa, fb = a.final, b.final
    start = (a.start, b.start)
    ids = {start: 0}
    order = [start]
    queue = deque([start])
    edges: list[tuple[int, str, int]] = []
    while queue:
        pair = queue.popleft()
        p, q = pair
        row_a = ta[p] if p is not None else {}
        row_b = tb[q] if q is not None else {}
        symbols = row_a.keys() | row_b.keys() if complete else row_a.keys() & row_b.keys()
        for sym in sorted(symbols):
            nxt = (row_a.get(sym), row_b.get(sym))
            nid = ids.get(nxt)
            if nid is None:
                nid = ids[nxt] = len(order)
                order.append(nxt)
                queue.append(nxt)
            edges.append((ids[pair], sym, nid))
    accepting = [i for i, (p, q) in enumerate(order)
                 if accept(bool(p is not None and fa[p]), bool(q is not None and fb[q]))]
    dfa = Dfa.from_edges(alpha, len(order), 0, accepting, edges)
    return hopcroft(dfa) if minimal else canonical(dfa)


def intersection(a: Automaton, b: Automaton) -> Dfa:
    """L(a) ∩ L(b)."""
    return product(a, b, lambda x, y: x and y)


def union(a: Automaton, b: Automaton) -> Dfa:
    """L(a) ∪ L(b)."""
    return product(a, b, lambda x, y: x or y, complete=True)


def difference(a: Automaton, b: Automaton, minimal: bool = True) -> Dfa:
    """L(a) − L(b) (``minimal=False``: trim but not minimized, see `product`)."""
    return product(a, b, lambda x, y: x and not y, complete=True, minimal=minimal)


def symmetric_difference(a: Automaton, b: Automaton) -> Dfa:
    """L(a) △ L(b): empty exactly when the languages are equal."""
    return product(a, b, lambda x, y: x != y, complete=True)


def complement(a: Automaton, alphabet: Iterable[str] = ()) -> Dfa:
    """Σ* − L(a), where Σ is `alphabet` together with the automaton's own alphabet."""
    dfa = as_dfa(a)
    alpha = tuple(sorted(set(dfa.alphabet) | set(alphabet)))
    n = dfa.n_states
    dead = n
    edges = [(q, s, d) for q, s, d in dfa.edges()]
    table = dfa.table
    for q in range(n):
        edges.extend((q, s, dead) for s in alpha if s not in table[q])
    edges.extend((dead, s, dead) for s in alpha)
    accepting = [q for q in range(n) if not dfa.final[q]] + [dead]
    return hopcroft(Dfa.from_edges(alpha, n + 1, dfa.start, accepting, edges))


def _glue(parts: list[Nfa]) -> tuple[list[tuple[int, str | None, int]], list[int], set[str]]:
    """Disjoint union of NFAs: renumbered transitions, each part's offset, all symbols."""
    edges: list[tuple[int, str | None, int]] = []
    offsets: list[int] = []
    symbols: set[str] = set()
    base = 0
    for part in parts:
        offsets.append(base)
        edges.extend((q + base, s, d + base) for q, s, d in part.transitions)
        symbols.update(part.alphabet)
        base += part.n_states
    offsets.append(base)
    return edges, offsets, symbols


def _as_nfa(value: Automaton) -> Nfa:
    if isinstance(value, Nfa):
        return value
    if isinstance(value, Dfa):
        return dfa_to_nfa(value)
    return thompson(value)


def concatenate(a: Automaton, b: Automaton) -> Dfa:
    """L(a)·L(b)."""
    na, nb = _as_nfa(a), _as_nfa(b)
    edges, off, symbols = _glue([na, nb])
    edges.extend((f, EPS, s + off[1]) for f in na.accepting for s in nb.starts)
    nfa = Nfa(off[2], tuple(sorted(symbols)), na.starts, frozenset(f + off[1] for f in nb.accepting),
              tuple(edges))
    return hopcroft(determinize(nfa))


def star(a: Automaton) -> Dfa:
    """L(a)*."""
    na = _as_nfa(a)
    hub = na.n_states
    edges = list(na.transitions)
    edges.extend((hub, EPS, s) for s in na.starts)
    edges.extend((f, EPS, hub) for f in na.accepting)
    nfa = Nfa(hub + 1, na.alphabet, frozenset({hub}), frozenset({hub}), tuple(edges))
    return hopcroft(determinize(nfa))


def reversal(a: Automaton) -> Dfa:
    """The reversed language {w reversed | w ∈ L(a)}."""
    return hopcroft(determinize(reverse(_as_nfa(a))))


def with_alphabet(dfa: Dfa, alphabet: Iterable[str]) -> Dfa:
    """The same automaton over a larger alphabet (symbol indices renumbered)."""
    alpha = tuple(sorted(set(dfa.alphabet) | set(alphabet)))
    if alpha == dfa.alphabet:
        return dfa
    remap = np.array([alpha.index(s) for s in dfa.alphabet], dtype=np.int32)
    src = np.repeat(np.arange(dfa.n_states), np.diff(dfa.offsets))
    return canonical(Dfa.from_arrays(alpha, dfa.start, dfa.final, src, remap[dfa.symbols], dfa.targets),
                     trim=False)
