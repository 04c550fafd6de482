"""Regex → NFA (McNaughton–Yamada–Thompson) and NFA → DFA (subset construction with ε-closure).

Seed 001, Section V.B–C; the dragon book, Algorithms 3.23 and 3.20.
"""
from __future__ import annotations

from collections import deque
from typing import Iterable

import numpy as np

from dsl.core import LimitExceeded, cyclic_gc_paused
from dsl.automata.fa import EPS, Dfa, Nfa, epsilon_closure
from dsl.automata.regex import Concat, Empty, Eps, Optional, Plus, Regex, Star, Sym, Union, symbols_of

MAX_SUBSET_STATES = 200_000
"""Most DFA states a subset construction may create. A DFA of an n-state NFA can need 2^n states;
this bound stops a runaway construction with a clear error instead of exhausting memory. Raise it with
``determinize(..., max_states=N)`` (``mgc learn --max-states N``)."""


def thompson(regex: Regex, alphabet: Iterable[str] = ()) -> Nfa:
    """The McNaughton–Yamada–Thompson NFA of `regex`: one start, one accepting state, ε-moves.

    Every state has at most two outgoing transitions and the NFA has at most 2·|regex| states.
    `alphabet` adds symbols beyond those that occur in the expression.
    """
    edges: list[tuple[int, str | None, int]] = []
    counter = [0]

    def new() -> int:
        counter[0] += 1
        return counter[0] - 1

    def build(r: Regex) -> tuple[int, int]:
        # iterative enough for demonstration unions: Concat/Union are n-ary, so depth stays small
        if isinstance(r, Sym):
            s, f = new(), new()
            edges.append((s, r.name, f))
            return s, f
        if isinstance(r, Eps):
            s, f = new(), new()
            edges.append((s, EPS, f))
            return s, f
        if isinstance(r, Empty):
            return new(), new()
        if isinstance(r, Concat):
            first_start, last = build(r.items[0])
            for item in r.items[1:]:
                s, f = build(item)
                edges.append((last, EPS, s))
                last = f
            return first_start, last
        if isinstance(r, Union):
            s = new()
            parts = [build(item) for item in r.items]
            f = new()
            for ps, pf in parts:
                edges.append((s, EPS, ps))
                edges.append((pf, EPS, f))
            return s, f
        if isinstance(r, (Star, Plus, Optional)):
            s = new()
            inner_s, inner_f = build(r.item)
            f = new()
            edges.append((s, EPS, inner_s))
            edges.append((inner_f, EPS, f))
            if not isinstance(r, Plus):
                edges.append((s, EPS, f))
            if not isinstance(r, Optional):
                edges.append((inner_f, EPS, inner_s))
            return s, f
        raise TypeError(f"not a regular expression: {r!r}")

    start, final = build(regex)
    alpha = tuple(sorted(symbols_of(regex) | set(alphabet)))
    return Nfa(counter[0], alpha, frozenset({start}), frozenset({final}), tuple(edges))


def determinize(nfa: Nfa, max_states: int = MAX_SUBSET_STATES) -> Dfa:
    """The subset construction: a partial DFA (no empty-set state) whose states are ε-closed NFA sets.

    States are numbered in breadth-first order by ascending symbol, so the result is reachable and
    deterministic in its numbering. Raises `LimitExceeded` beyond `max_states` states. The subsets are sets
    of integers, never cyclic, so the cyclic collector is paused meanwhile (its passes over a growing heap
    made the time to reach the limit grow faster than the limit).
    """
    with cyclic_gc_paused():
        return _determinize(nfa, max_states)


def _determinize(nfa: Nfa, max_states: int) -> Dfa:
    succ = nfa.successors
    closures: dict[int, frozenset[int]] = {}

    def closure_of(q: int) -> frozenset[int]:
        c = closures.get(q)
        if c is None:
            c = closures[q] = epsilon_closure(nfa, (q,))
        return c

    start = frozenset().union(*(closure_of(q) for q in nfa.starts)) if nfa.starts else frozenset()
    ids: dict[frozenset[int], int] = {start: 0}
    order = [start]
    queue = deque([start])
    src: list[int] = []
    sym: list[int] = []
    dst: list[int] = []
    symbol_index = {s: i for i, s in enumerate(nfa.alphabet)}
    while queue:
        current = queue.popleft()
        cid = ids[current]
        moves: dict[str, set[int]] = {}
        for q in current:
            for label, targets in succ[q].items():
                if label is not EPS:
                    moves.setdefault(label, set()).update(targets)
        for label in sorted(moves):
            target = frozenset().union(*(closure_of(d) for d in moves[label]))
            tid = ids.get(target)
            if tid is None:
                if len(ids) >= max_states:
                    raise LimitExceeded(
                        f"subset construction passed {max_states} DFA states (MAX_SUBSET_STATES); "
                        f"raise the limit with max_states=… (mgc learn --max-states N)", code="E510")
                tid = ids[target] = len(order)
                order.append(target)
                queue.append(target)
            src.append(cid)
            sym.append(symbol_index[label])
            dst.append(tid)
    final = np.fromiter((bool(s & nfa.accepting) for s in order), dtype=bool, count=len(order))
    return Dfa.from_arrays(nfa.alphabet, 0, final, np.array(src, dtype=np.int64),
                           np.array(sym, dtype=np.int32), np.array(dst, dtype=np.int32))
