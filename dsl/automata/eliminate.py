"""State elimination: a DFA back to a regular expression (Brzozowski & McCluskey's method).

A generalized automaton with a fresh start and a fresh accepting state carries regular expressions on its
edges; states are removed one by one (the one with the fewest in·out edges first, ties by number), each
removal rerouting ``p -> q -> r`` as ``p -(A B* C)-> r``. Equal inputs give equal expressions.
"""
from __future__ import annotations

from .fa import Dfa
from .minimization import canonical
from .regex import Concat, Empty, Eps, Regex, Star, Sym, Union, concat, union


def _union(a: Regex | None, b: Regex) -> Regex:
    if a is None or a == b:
        return b
    items = list(a.items) if isinstance(a, Union) else [a]
    for item in (b.items if isinstance(b, Union) else (b,)):
        if item not in items:
            items.append(item)
    return union(*items)


def _star(r: Regex) -> Regex:
    if isinstance(r, (Eps, Empty)):
        return Eps()
    if isinstance(r, Star):
        return r
    return Star(r)


def _concat(*items: Regex) -> Regex:
    kept = [x for x in items if not isinstance(x, Eps)]
    return concat(*kept) if kept else Eps()


def to_regex(dfa: Dfa) -> Regex:
    """A regular expression for the language of `dfa` (∅ for the empty language)."""
    dfa = canonical(dfa)
    n = dfa.n_states
    start, end = n, n + 1
    edges: dict[int, dict[int, Regex]] = {q: {} for q in range(n + 2)}
    incoming: dict[int, set[int]] = {q: set() for q in range(n + 2)}

    def add(p: int, q: int, r: Regex) -> None:
        edges[p][q] = _union(edges[p].get(q), r)
        incoming[q].add(p)

    add(start, dfa.start, Eps())
    for q in dfa.accepting:
        add(q, end, Eps())
    for q, s, d in dfa.edges():
        add(q, d, Sym(s))
    remaining = set(range(n))
    while remaining:
        victim = min(remaining, key=lambda q: (len(incoming[q] - {q}) * len(set(edges[q]) - {q}), q))
        remaining.discard(victim)
        loop = edges[victim].pop(victim, None)
        incoming[victim].discard(victim)
        middle = _star(loop) if loop is not None else Eps()
        outs = edges.pop(victim)
        for p in sorted(incoming.pop(victim)):
            into = edges[p].pop(victim)
            for r, out in sorted(outs.items()):
                add(p, r, _concat(into, middle, out))
        for r in outs:
            incoming[r].discard(victim)
    result = edges[start].get(end)
    return result if result is not None else Empty()
