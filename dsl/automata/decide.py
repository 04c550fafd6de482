"""Decision procedures with witnesses: emptiness, finiteness, inclusion and equivalence.

Each answer that can fail comes with the *shortest* counterexample, found by breadth-first search on the
(lazy) product, taking symbols in ascending order — so among the shortest it is also the least in
lexicographic order, and the same question always gets the same answer.
"""
from __future__ import annotations

from collections import deque
from typing import Callable, Iterator

import numpy as np

from dsl.automata.fa import Dfa, Word
from dsl.automata.minimization import canonical
from dsl.automata.ops import Automaton, as_dfa


def _bfs_pairs(a: Dfa, b: Dfa | None, bad: Callable[[int | None, int | None], bool],
               dead_b: bool = True) -> Word | None:
    """Shortest word leading the pair (a, b) to a state where `bad` holds; None when there is none.

    `a`'s dead state is never explored (its words are not in L(a)); `b`'s is explored when `dead_b`.
    """
    ta = a.table
    tb = b.table if b is not None else None
    start = (a.start, b.start if b is not None else None)
    parent: dict[tuple, tuple | None] = {start: None}
    queue = deque([start])
    while queue:
        pair = queue.popleft()
        if bad(*pair):
            word: list[str] = []
            node = pair
            while parent[node] is not None:
                prev, sym = parent[node]
                word.append(sym)
                node = prev
            return tuple(reversed(word))
        p, q = pair
        row_b = tb[q] if (tb is not None and q is not None) else {}
        for sym, pn in ta[p].items():  # ascending symbols
            qn = row_b.get(sym)
            if qn is None and tb is not None and not dead_b:
                continue
            nxt = (pn, qn)
            if nxt not in parent:
                parent[nxt] = (pair, sym)
                queue.append(nxt)
    return None


def shortest_word(a: Automaton) -> Word | None:
    """The shortest (then least) accepted word, or None when the language is empty."""
    dfa = as_dfa(a)
    return _bfs_pairs(dfa, None, lambda p, _q: bool(dfa.final[p]))


def is_empty(a: Automaton) -> bool:
    """True when the automaton accepts nothing."""
    return shortest_word(a) is None


def included(a: Automaton, b: Automaton) -> tuple[bool, Word | None]:
    """Whether L(a) ⊆ L(b); when not, the shortest word of L(a) − L(b).

    >>> from .regex import parse_regex
    >>> included(parse_regex("a b"), parse_regex("a b*"))
    (True, None)
    >>> included(parse_regex("a b*"), parse_regex("a b"))
    (False, ('a',))
    """
    da, db = as_dfa(a), as_dfa(b)
    witness = _bfs_pairs(da, db, lambda p, q: bool(da.final[p]) and not (q is not None and db.final[q]))
    return witness is None, witness


def equivalent(a: Automaton, b: Automaton) -> tuple[bool, Word | None]:
    """Whether L(a) = L(b); when not, the shortest word in exactly one of them (then least)."""
    ok_ab, w_ab = included(a, b)
    ok_ba, w_ba = included(b, a)
    if ok_ab and ok_ba:
        return True, None
    candidates = [w for w in (w_ab, w_ba) if w is not None]
    return False, min(candidates, key=lambda w: (len(w), w))


def is_finite(a: Automaton) -> bool:
    """True when the language is finite: the trim automaton has no cycle (no self-loop, and as many
    strongly connected components as states; scipy's linear-time components, imported here: scipy.sparse
    takes half a second to import, which every command that loads this module would pay)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    dfa = canonical(as_dfa(a))
    n = dfa.n_states
    src = np.repeat(np.arange(n), np.diff(dfa.offsets))
    if np.any(src == dfa.targets):
        return False
    graph = csr_matrix((np.ones(len(src), dtype=np.int8), (src, dfa.targets)), shape=(n, n))
    return connected_components(graph, directed=True, connection="strong")[0] == n


def longest_word_length(a: Automaton) -> int | None:
    """The length of the longest accepted word of a finite language (None when infinite or empty).

    Linear in the automaton: the trim automaton of a finite language is acyclic, so the longest path from
    each state to a final one is found in one post-order walk (a chain of 100,000 demonstrated symbols takes
    milliseconds; computed level by level it was quadratic in time and memory).

    >>> from .regex import parse_regex
    >>> longest_word_length(parse_regex("a b c | a"))
    3
    >>> longest_word_length(parse_regex("a b*")) is None
    True
    """
    dfa = canonical(as_dfa(a))
    if not is_finite(dfa) or not dfa.final.any():
        return None
    off = dfa.offsets.tolist()
    tgts = dfa.targets.tolist()
    final = dfa.final.tolist()
    longest: list[int | None] = [None] * dfa.n_states      # -1: no final state reachable
    stack = [(dfa.start, False)]
    while stack:                                            # iterative post-order walk of the DAG
        q, expanded = stack.pop()
        if expanded:
            best = 0 if final[q] else -1
            for e in range(off[q], off[q + 1]):
                t = longest[tgts[e]]
                if t is not None and t >= 0 and t + 1 > best:
                    best = t + 1
            longest[q] = best
            continue
        if longest[q] is not None:
            continue
        stack.append((q, True))
        stack.extend((tgts[e], False) for e in range(off[q], off[q + 1]) if longest[tgts[e]] is None)
    result = longest[dfa.start]
    return None if result is None or result < 0 else result


class _Levels:
    """The masks of the states that accept a word of length exactly r, r = 0, 1, …, computed on demand:
    `words` needs them only up to the lengths it reaches before its `limit`, and a mask per length over every
    state is quadratic for long demonstrations."""

    def __init__(self, dfa: Dfa):
        self.src = np.repeat(np.arange(dfa.n_states), np.diff(dfa.offsets))
        self.targets = dfa.targets
        self.n = dfa.n_states
        self.masks = [dfa.final.copy()]
        self.exhausted = False

    def extend_to(self, length: int) -> bool:
        """Compute the masks up to `length`; False when there is none that long (every longer one is empty)."""
        while len(self.masks) <= length and not self.exhausted:
            nxt = np.zeros(self.n, dtype=bool)
            nxt[self.src[self.masks[-1][self.targets]]] = True
            if not nxt.any():
                self.exhausted = True
                break
            self.masks.append(nxt)
        return len(self.masks) > length


def words(a: Automaton, max_length: int, limit: int | None = None) -> Iterator[Word]:
    """The accepted words of length ≤ `max_length` in length-then-lexicographic order (at most `limit`).

    Lazy and output-sensitive: a word of length n costs O(n·|Σ|) however many words are skipped, because
    the search only enters states that can still accept in exactly the remaining number of steps.
    """
    dfa = canonical(as_dfa(a))
    lazy = _Levels(dfa)
    levels = lazy.masks
    off = dfa.offsets.tolist()
    syms = [dfa.alphabet[i] for i in dfa.symbols.tolist()]
    tgts = dfa.targets.tolist()
    count = 0
    for length in range(max_length + 1):
        if not lazy.extend_to(length):
            return
        if not levels[length][dfa.start]:
            continue
        stack: list[tuple[int, Word]] = [(dfa.start, ())]
        while stack:
            q, word = stack.pop()
            remaining = length - len(word)
            if remaining == 0:
                yield word
                count += 1
                if limit is not None and count >= limit:
                    return
                continue
            ok = levels[remaining - 1]
            stack.extend((tgts[e], word + (syms[e],)) for e in range(off[q + 1] - 1, off[q] - 1, -1)
                         if ok[tgts[e]])
