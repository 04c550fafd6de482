"""Decision procedures with witnesses: emptiness, finiteness, inclusion and equivalence.

Each answer that can fail comes with the *shortest* counterexample, found by breadth-first search on the
(lazy) product, taking symbols in ascending order — so among the shortest it is also the least in
lexicographic order, and the same question always gets the same answer.
"""
from __future__ import annotations

from collections import deque
from typing import Callable, Iterator

from .fa import Dfa, Word
from .minimization import canonical
from .ops import Automaton, as_dfa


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
    """True when the language is finite: the trim automaton has no cycle."""
    dfa = canonical(as_dfa(a))
    table = dfa.table
    indegree = [0] * dfa.n_states
    for row in table:
        for d in row.values():
            indegree[d] += 1
    ready = [q for q, k in enumerate(indegree) if k == 0]
    done = 0
    while ready:
        q = ready.pop()
        done += 1
        for d in table[q].values():
            indegree[d] -= 1
            if indegree[d] == 0:
                ready.append(d)
    return done == dfa.n_states


def words(a: Automaton, max_length: int, limit: int | None = None) -> Iterator[Word]:
    """The accepted words of length ≤ `max_length` in length-then-lexicographic order (at most `limit`).

    Lazy and output-sensitive: a word of length n costs O(n·|Σ|) however many words are skipped, because
    the search only enters states that can still accept in exactly the remaining number of steps.
    """
    dfa = canonical(as_dfa(a))
    table = dfa.table
    rows = [sorted(row.items()) for row in table]
    # exact[r]: states accepting some word of length exactly r
    exact = [set(dfa.accepting)]
    for _ in range(max_length):
        prev = exact[-1]
        exact.append({q for q, row in enumerate(rows) if any(d in prev for _, d in row)})
    count = 0
    for length in range(max_length + 1):
        if dfa.start not in exact[length]:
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
            ok = exact[remaining - 1]
            stack.extend((d, word + (sym,)) for sym, d in reversed(rows[q]) if d in ok)
