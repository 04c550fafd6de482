"""State elimination: a DFA back to a regular expression (Brzozowski & McCluskey's method).

A generalized automaton with a fresh start and a fresh accepting state carries regular expressions on its
edges; states are removed one by one, each removal rerouting ``p -> q -> r`` as ``p -(A B* C)-> r``. The
next state removed is the one whose removal adds the least text (Delgado & Morais' weight; ties by
number), so equal inputs give equal expressions. The result can still grow exponentially with the number
of states, hence `MAX_REGEX_SIZE`.
"""
from __future__ import annotations

from dsl.core import LimitExceeded
from dsl.automata.fa import Dfa
from dsl.automata.minimization import canonical
from dsl.automata.regex import Empty, Eps, Regex, Star, Sym, Union, concat, union

MAX_REGEX_SIZE = 100_000
"""Most symbols and operators the expressions on the edges may hold together while states are eliminated.
State elimination can produce expressions exponential in the number of states; this stops it with a
clear error. Raise it with ``to_regex(dfa, max_size=N)`` (``mgc learn --max-regex-size N``)."""

Label = tuple[Regex, int]  # an expression and its size


def _union(a: Label | None, b: Label) -> Label:
    if a is None:
        return b
    if a[1] == b[1] and a[0] == b[0]:
        return a
    items = list(a[0].items) if isinstance(a[0], Union) else [a[0]]
    if len(items) <= 8:  # union is idempotent: drop equal alternatives (cheap while the union is small)
        extra = [x for x in (b[0].items if isinstance(b[0], Union) else (b[0],)) if x not in items]
    else:  # large unions: only the very same objects, so that merging stays linear
        seen = {id(x) for x in items}
        extra = [x for x in (b[0].items if isinstance(b[0], Union) else (b[0],)) if id(x) not in seen]
    if not extra:
        return a
    return union(*items, *extra), a[1] + b[1] + 1


def _star(r: Label) -> Label:
    if isinstance(r[0], (Eps, Empty)):
        return Eps(), 1
    if isinstance(r[0], Star):
        return r
    return Star(r[0]), r[1] + 1


def _concat(*labels: Label) -> Label:
    kept = [x for x in labels if not isinstance(x[0], Eps)]
    if not kept:
        return Eps(), 1
    return concat(*(x[0] for x in kept)), sum(x[1] for x in kept)


def to_regex(dfa: Dfa, max_size: int = MAX_REGEX_SIZE) -> Regex:
    """A regular expression for the language of `dfa` (∅ for the empty language).

    Raises `LimitExceeded` (E512) when the expressions pass `max_size` symbols and operators.
    """
    dfa = canonical(dfa)
    n = dfa.n_states
    start, end = n, n + 1
    out: dict[int, dict[int, Label]] = {q: {} for q in range(n + 2)}
    into: dict[int, set[int]] = {q: set() for q in range(n + 2)}
    total = 0

    def add(p: int, q: int, label: Label) -> None:
        nonlocal total
        old = out[p].get(q)
        new = _union(old, label)
        total += new[1] - (old[1] if old else 0)
        out[p][q] = new
        into[q].add(p)

    add(start, dfa.start, (Eps(), 1))
    for q in sorted(dfa.accepting):
        add(q, end, (Eps(), 1))
    for q, s, d in dfa.edges():
        add(q, d, (Sym(s), 1))

    def weight(q: int) -> tuple[int, int]:
        loop = out[q].get(q)
        ins = [out[p][q][1] for p in into[q] if p != q]
        outs = [lab[1] for r, lab in out[q].items() if r != q]
        w = sum(ins) * (len(outs) - 1) + sum(outs) * (len(ins) - 1)
        if loop is not None:
            w += loop[1] * (len(ins) * len(outs) - 1)
        return w, q

    remaining = set(range(n))
    while remaining:
        victim = min(remaining, key=weight)
        remaining.discard(victim)
        loop = out[victim].pop(victim, None)
        into[victim].discard(victim)
        middle = _star(loop) if loop is not None else (Eps(), 1)
        outs = out.pop(victim)
        total -= sum(lab[1] for lab in outs.values()) + (loop[1] if loop else 0)
        for r in outs:
            into[r].discard(victim)
        for p in sorted(into.pop(victim)):
            entering = out[p].pop(victim)
            total -= entering[1]
            for r, leaving in sorted(outs.items()):
                add(p, r, _concat(entering, middle, leaving))
            if total > max_size:
                raise LimitExceeded(
                    f"state elimination passed {max_size} regex symbols and operators (MAX_REGEX_SIZE) with "
                    f"{len(remaining)} of {n} states left; raise the limit with max_size=… "
                    f"(mgc learn --max-regex-size N), or generalize less", code="E512")
    result = out[start].get(end)
    return result[0] if result is not None else Empty()
