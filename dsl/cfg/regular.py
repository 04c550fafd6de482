"""Context-free languages against regular ones: L(G) ⊆ L(D) via the product (Bar-Hillel) construction.

L(G) ⊆ L(D) iff L(G) ∩ complement(L(D)) is empty. The product has items ``(X, p, q)``: "X derives a word
that takes the automaton from p to q". Rather than writing the product grammar out and then testing it for
emptiness, the items are derived on an agenda ordered by word length (Knuth's generalization of Dijkstra's
algorithm, with productions binarized into prefix items), so the first item ``(S, start, f)`` with `f`
rejecting in D is reached through a *shortest* counterexample, and the search stops there.

The complement is taken relative to D's alphabet together with the grammar's terminals; D is partial, and
its implicit dead state is made explicit for the complement.

>>> from dsl.cfg import Cfg
>>> from dsl.automata.fa import Dfa
>>> g = Cfg.build("S", [("S", ("a", "S", "b")), ("S", ())])
>>> astar_bstar = Dfa.from_edges("ab", 2, 0, [0, 1], [(0, "a", 0), (0, "b", 1), (1, "b", 1)])
>>> cfg_counterexample(g, astar_bstar) is None
True
"""
from __future__ import annotations

import heapq
from typing import Iterable

from dsl.automata import Dfa
from dsl.cfg.grammar import Cfg
from dsl.core import LimitExceeded

MAX_PRODUCT_ITEMS = 2_000_000
"""How many product items ``(symbol or production prefix, p, q)`` the inclusion check may derive. Their
number grows with productions × length × states²; a learned automaton with thousands of states would
otherwise exhaust memory. Raise it with ``limit=`` (``mgc verify --product-limit``)."""

Word = tuple[str, ...]


def cfg_counterexample(cfg: Cfg, dfa: Dfa, limit: int = MAX_PRODUCT_ITEMS) -> Word | None:
    """A shortest word of L(cfg) that `dfa` rejects, or None when L(cfg) ⊆ L(dfa)."""
    dead = dfa.n_states
    rejecting = [q for q in range(dfa.n_states) if q not in dfa.accepting] + [dead]
    return shortest_product_word(cfg, dfa, rejecting, limit)


def cfg_within(cfg: Cfg, dfa: Dfa, limit: int = MAX_PRODUCT_ITEMS) -> bool:
    """L(cfg) ⊆ L(dfa)."""
    return cfg_counterexample(cfg, dfa, limit) is None


def cfg_intersection_word(cfg: Cfg, dfa: Dfa, limit: int = MAX_PRODUCT_ITEMS) -> Word | None:
    """A shortest word in L(cfg) ∩ L(dfa), or None when the intersection is empty."""
    return shortest_product_word(cfg, dfa, sorted(dfa.accepting), limit)


def shortest_product_word(cfg: Cfg, dfa: Dfa, targets: Iterable[int], limit: int = MAX_PRODUCT_ITEMS) -> Word | None:
    """A shortest word w ∈ L(cfg) whose run in `dfa` (completed with the dead state ``dfa.n_states``) ends in
    one of `targets`; None if there is none."""
    dead = dfa.n_states
    goal = set(targets)
    table = dfa.table

    def step(q: int, a: str) -> int:
        return dead if q == dead else table[q].get(a, dead)

    states = range(dfa.n_states + 1)
    prods = cfg.productions
    # keys: ("s", symbol, p, q) and ("p", position of the production, i, p, q)
    dist: dict[tuple, int] = {}
    back: dict[tuple, tuple] = {}
    done: set[tuple] = set()
    heap: list[tuple[int, int, tuple]] = []
    counter = 0

    def push(key: tuple, length: int, via: tuple) -> None:
        nonlocal counter
        if key in done or dist.get(key, length + 1) <= length:
            return
        dist[key] = length
        back[key] = via
        counter += 1
        if len(dist) > limit:
            raise LimitExceeded(f"the CFG × automaton product passed {limit} items; raise it with "
                                f"--product-limit")
        heapq.heappush(heap, (length, counter, key))

    for a in cfg.terminals:
        for p in states:
            push(("s", a, p, step(p, a)), 1, ())
    for k in range(len(prods)):
        for p in states:
            push(("p", k, 0, p, p), 0, ())
    triples_from: dict[tuple[str, int], list[int]] = {}
    waiting: dict[tuple[str, int], list[tuple[int, int, int]]] = {}
    while heap:
        length, _, key = heapq.heappop(heap)
        if key in done:
            continue
        done.add(key)
        if key[0] == "s":
            _, x, p, q = key
            if x == cfg.start and p == dfa.start and q in goal:
                return _word(key, back)
            triples_from.setdefault((x, p), []).append(q)
            for index, i, p0 in waiting.get((x, p), ()):
                pre = ("p", index, i, p0, p)
                push(("p", index, i + 1, p0, q), dist[pre] + length, (pre, key))
        else:
            _, index, i, p, q = key
            rhs = prods[index].rhs
            if i == len(rhs):
                push(("s", prods[index].lhs, p, q), length, (key,))
                continue
            x = rhs[i]
            waiting.setdefault((x, q), []).append((index, i, p))
            for r in triples_from.get((x, q), ()):
                tri = ("s", x, q, r)
                push(("p", index, i + 1, p, r), length + dist[tri], (key, tri))
    return None


def _word(key: tuple, back: dict[tuple, tuple]) -> Word:
    """Expand the back-pointers of `key` into its word (iteratively: derivations may be deep)."""
    out: list[str] = []
    stack = [key]
    while stack:
        k = stack.pop()
        via = back[k]
        if k[0] == "s" and not via:
            out.append(k[1])
        else:
            stack.extend(reversed(via))
    return tuple(out)
