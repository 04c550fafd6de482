"""Minimization (Hopcroft, the default; Brzozowski, the seed's), trimming and the canonical numbering.

Every minimizer returns the *trim* minimal DFA — no dead state, every state reachable and (except the
start of the empty language) co-reachable — numbered canonically: breadth-first from the start, the
transitions of each state visited by ascending symbol. A trim minimal DFA is unique up to renaming, so
the canonical numbering makes automata of equal languages over the same alphabet ``==``.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from dsl.core import LimitExceeded
from dsl.automata.construct import determinize
from dsl.automata.fa import Dfa, Nfa, dfa_to_nfa

MAX_BRZOZOWSKI_STATES = 200_000
"""Most states either determinization of Brzozowski's double reversal may create. Reversal can blow a
DFA of n+2 states up to about 2^n (``(a|b)^n a (a|b)*``); this stops that with a clear error. Raise it with
``minimize(..., method="brzozowski", max_states=N)`` (``mgc learn --max-states N``), or use Hopcroft."""


def reverse(automaton: Dfa | Nfa) -> Nfa:
    """The reversal: every transition turned around, start and accepting states swapped."""
    nfa = dfa_to_nfa(automaton) if isinstance(automaton, Dfa) else automaton
    return Nfa(nfa.n_states, nfa.alphabet, nfa.accepting, nfa.starts,
               tuple((d, s, q) for q, s, d in nfa.transitions))


_THIN = 64
"""While fewer states than this wait in the queue, they are expanded one by one in Python; more, all at
once with numpy. A numpy step costs tens of microseconds whatever its size, so a chain of n states (one
state waiting at a time) would cost n of them."""


def _search(offsets: np.ndarray, targets: np.ndarray, sources: Sequence[int], allowed: np.ndarray | None,
            n: int) -> np.ndarray:
    """The states reachable from `sources` (through states where `allowed`) in breadth-first order: the
    order of a FIFO queue, each state's edges in CSR order, each state where it is first reached.

    While the queue is short, states are expanded one by one in Python (reading rows from the arrays, or,
    once that has been done for long, from lists of them); a long queue is expanded all at once in numpy.
    Either way each state costs O(1) plus its edges."""
    seen_bytes = bytearray(n)
    seen = np.frombuffer(seen_bytes, dtype=np.bool_)  # one buffer, seen from Python and numpy alike
    queue: list[int] = []
    for q in sources:
        if not seen_bytes[q]:
            seen_bytes[q] = 1
            queue.append(q)
    chunks: list[np.ndarray] = []
    frontier: np.ndarray | None = None
    recorded = 0                 # queue[:recorded] are already in chunks
    lists = position = None
    patience = len(targets) // 64 + 64   # Python-mode states before the arrays are worth converting
    while True:
        if frontier is None:     # Python mode on queue[head:]
            head = 0
            while head < len(queue) and len(queue) - head < _THIN:
                q = queue[head]
                head += 1
                if lists is None:
                    patience -= 1
                    if patience < 0:
                        lists = (offsets.tolist(), targets.tolist(), None if allowed is None else allowed.tolist())
                if lists is None:
                    row = targets[offsets[q]:offsets[q + 1]].tolist()
                    ok = None if allowed is None else allowed[row].tolist() if row else []
                    for i, t in enumerate(row):
                        if not seen_bytes[t] and (ok is None or ok[i]):
                            seen_bytes[t] = 1
                            queue.append(t)
                else:
                    off, tg, allowed_list = lists
                    for t in tg[off[q]:off[q + 1]]:
                        if not seen_bytes[t] and (allowed_list is None or allowed_list[t]):
                            seen_bytes[t] = 1
                            queue.append(t)
            chunks.append(np.array(queue[recorded:], dtype=np.int64))
            if head == len(queue):
                break
            frontier = np.array(queue[head:], dtype=np.int64)
            continue
        idx, _ = _segments(offsets, frontier)     # the frontier's edges, state by state, in CSR order
        cand = targets[idx].astype(np.int64)
        if allowed is not None:
            cand = cand[allowed[cand]]
        cand = cand[~seen[cand]]
        if not len(cand):
            break
        # keep the first occurrence of each state: scatter positions in reverse, so the first one wins
        if position is None:
            position = np.empty(n, dtype=np.int64)
        position[cand[::-1]] = np.arange(len(cand) - 1, -1, -1)
        frontier = cand[position[cand] == np.arange(len(cand))]
        seen[frontier] = True
        chunks.append(frontier)
        if len(frontier) < _THIN:
            queue, recorded, frontier = frontier.tolist(), len(frontier), None
    return np.concatenate(chunks) if chunks else np.zeros(0, dtype=np.int64)


def _reachable_order(dfa: Dfa, keep: np.ndarray | None = None) -> np.ndarray:
    """States in canonical BFS order from the start (only through states where `keep` is True)."""
    return _search(dfa.offsets, dfa.targets, [dfa.start], keep, dfa.n_states)


def coreachable(dfa: Dfa) -> np.ndarray:
    """Boolean mask of states from which an accepting state can be reached."""
    n = dfa.n_states
    src = np.repeat(np.arange(n), np.diff(dfa.offsets))
    order = np.argsort(dfa.targets, kind="stable")
    rsrc, rdst = dfa.targets[order], src[order]
    roff = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(rsrc, minlength=n), out=roff[1:])
    alive = np.zeros(n, dtype=bool)
    alive[_search(roff, rdst, np.flatnonzero(dfa.final).tolist(), None, n)] = True
    return alive


def _segments(offsets: np.ndarray, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Edge indices of `states`, state after state (each state's edges in CSR order), and their counts."""
    starts = offsets[states]
    counts = offsets[states + 1] - starts
    total = int(counts.sum())
    idx = np.repeat(starts - np.cumsum(counts) + counts, counts) + np.arange(total)
    return idx, counts


def canonical(dfa: Dfa, trim: bool = True) -> Dfa:
    """Renumber canonically (BFS by ascending symbol), dropping unreachable states, and with `trim`
    also the states that cannot reach acceptance. Does not merge states: see `minimize`.

    No sorting: the new CSR rows are the old rows gathered in BFS order (symbols stay ascending). Trimmed,
    the empty language is one non-accepting state without transitions (whatever loops its start had).
    """
    keep = coreachable(dfa) if trim else None
    if keep is not None:
        if not keep[dfa.start]:
            return Dfa(dfa.alphabet, 0, np.zeros(1, dtype=bool), np.zeros(2, dtype=np.int64),
                       np.zeros(0, dtype=np.int32), np.zeros(0, dtype=np.int32))
    order = _reachable_order(dfa, keep)
    new_id = np.full(dfa.n_states, -1, dtype=np.int64)
    new_id[order] = np.arange(len(order))
    idx, counts = _segments(dfa.offsets, order)
    targets = new_id[dfa.targets[idx]]
    symbols = dfa.symbols[idx]
    if len(targets) and targets.min() < 0:  # edges into dropped states
        src = np.repeat(np.arange(len(order)), counts)
        live = targets >= 0
        targets, symbols = targets[live], symbols[live]
        counts = np.bincount(src[live], minlength=len(order))
    offsets = np.zeros(len(order) + 1, dtype=np.int64)
    np.cumsum(counts, out=offsets[1:])
    return Dfa(dfa.alphabet, 0, dfa.final[order], offsets, symbols, targets)


class _RefinablePartition:
    """A partition of ``0..n-1`` that splits in time proportional to what is marked (Valmari & Lehtinen 2008).

    The elements of set s are ``elements[first[s]:past[s]]``; `mark` moves an element to the front of its set,
    `split` cuts every set with marked elements into its marked and unmarked parts, the smaller part
    becoming a new set (its number is the next one), and unmarks everything.
    """

    def __init__(self, n: int) -> None:
        self.elements = list(range(n))
        self.location = list(range(n))
        self.set_of = [0] * n
        self.first = [0] if n else []
        self.past = [n] if n else []
        self._marked = [0] if n else []
        self._touched: list[int] = []

    @property
    def sets(self) -> int:
        return len(self.first)

    def mark(self, e: int) -> None:
        s = self.set_of[e]
        i, j = self.location[e], self.first[s] + self._marked[s]
        elements, location = self.elements, self.location
        elements[i] = other = elements[j]
        location[other] = i
        elements[j] = e
        location[e] = j
        if not self._marked[s]:
            self._touched.append(s)
        self._marked[s] += 1

    def split(self) -> None:
        first, past, marked, set_of, elements = self.first, self.past, self._marked, self.set_of, self.elements
        while self._touched:
            s = self._touched.pop()
            j = first[s] + marked[s]
            if j == past[s]:
                marked[s] = 0
                continue
            if marked[s] <= past[s] - j:   # the marked part is the smaller: it becomes the new set
                first.append(first[s])
                past.append(j)
                first[s] = j
            else:                           # the unmarked part is
                first.append(j)
                past.append(past[s])
                past[s] = j
            z = len(first) - 1
            for i in range(first[z], past[z]):
                set_of[elements[i]] = z
            marked[s] = 0
            marked.append(0)


def hopcroft(dfa: Dfa) -> Dfa:
    """Hopcroft's partition refinement, in O(m log n) on the partial DFA; returns the canonical trim
    minimal DFA.

    Valmari & Lehtinen's form of it ("Efficient minimization of DFAs with partial transition functions",
    STACS 2008; Valmari, "Fast brief practical DFA minimization", IPL 2012): besides the blocks of states,
    the transitions are partitioned into *cords* (first by label); splitting blocks by the tails of a cord and
    cords by the heads' block, each new (smaller) part once, costs O(m log n) for m transitions and n states,
    with no dead state and no work per missing transition. (Completing the automaton with a dead state, as
    textbook Hopcroft does, costs O(k·n) for k symbols: quadratic on a concatenation of distinct symbols.)
    """
    dfa = canonical(dfa)
    n, m = dfa.n_states, dfa.n_transitions
    if n == 1:
        return dfa
    tails = np.repeat(np.arange(n), np.diff(dfa.offsets))
    labels = dfa.symbols
    heads = dfa.targets
    blocks = _RefinablePartition(n)
    for q in np.flatnonzero(dfa.final).tolist():
        blocks.mark(q)
    blocks.split()
    # cords: the transitions grouped by label, one cord per label
    by_label = np.argsort(labels, kind="stable")
    cords = _RefinablePartition(m)
    cords.elements = by_label.tolist()
    cords.location = np.argsort(by_label).tolist()
    sorted_labels = labels[by_label]
    cut = np.flatnonzero(sorted_labels[1:] != sorted_labels[:-1]) + 1
    bounds = np.concatenate([[0], cut, [m]]).tolist()
    cords.first, cords.past = bounds[:-1], bounds[1:]
    cords._marked = [0] * (len(bounds) - 1)
    cords.set_of = np.repeat(np.arange(len(bounds) - 1), np.diff(bounds)).astype(np.int64)[cords.location].tolist()
    # incoming transitions of each state
    order = np.argsort(heads, kind="stable")
    incoming_off = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(heads, minlength=n), out=incoming_off[1:])
    incoming, incoming_off = order.tolist(), incoming_off.tolist()
    tail_of = tails.tolist()
    b, c = 1, 0
    block_elements, cord_elements = blocks.elements, cords.elements
    while c < cords.sets:
        for i in range(cords.first[c], cords.past[c]):
            blocks.mark(tail_of[cord_elements[i]])
        blocks.split()
        c += 1
        while b < blocks.sets:
            for i in range(blocks.first[b], blocks.past[b]):
                q = block_elements[i]
                for t in incoming[incoming_off[q]:incoming_off[q + 1]]:
                    cords.mark(t)
            cords.split()
            b += 1
    # quotient: one state per block, the transitions of each block's first state
    block_of = np.array(blocks.set_of, dtype=np.int64)
    first_state = np.array([block_elements[f] for f in blocks.first], dtype=np.int64)
    keep = first_state[block_of[tails]] == tails
    final_mask = dfa.final[first_state]
    quotient = Dfa.from_arrays(dfa.alphabet, int(block_of[dfa.start]), final_mask, block_of[tails[keep]],
                               labels[keep], block_of[heads[keep]])
    return canonical(quotient)


def brzozowski(automaton: Dfa | Nfa, max_states: int = MAX_BRZOZOWSKI_STATES) -> Dfa:
    """Brzozowski's double reversal, the seed's algorithm: det(rev(det(rev(A)))) is minimal.

    Accepts an NFA directly (seed 001, Section V.C). Raises `LimitExceeded` when a determinization
    would pass `max_states` states (``MAX_BRZOZOWSKI_STATES``).
    """
    try:
        once = determinize(reverse(automaton), max_states=max_states)
        twice = determinize(reverse(once), max_states=max_states)
    except LimitExceeded:
        raise LimitExceeded(
            f"Brzozowski minimization passed {max_states} states while determinizing a reversal "
            f"(MAX_BRZOZOWSKI_STATES); raise the limit with max_states=… (mgc learn --max-states N) "
            f"or use method='hopcroft'", code="E511") from None
    return canonical(twice)


def minimize(automaton: Dfa | Nfa, method: str = "hopcroft", max_states: int | None = None) -> Dfa:
    """The canonical trim minimal DFA of `automaton` by ``"hopcroft"`` (default) or ``"brzozowski"``.

    An `Nfa` is determinized first (Hopcroft) or reversed directly (Brzozowski). `max_states` bounds
    the determinizations (defaults `MAX_SUBSET_STATES` / `MAX_BRZOZOWSKI_STATES`).
    """
    if method == "brzozowski":
        return brzozowski(automaton, max_states or MAX_BRZOZOWSKI_STATES)
    if method != "hopcroft":
        raise ValueError(f"unknown minimization method {method!r} (hopcroft, brzozowski)")
    if isinstance(automaton, Nfa):
        from dsl.automata.construct import MAX_SUBSET_STATES
        automaton = determinize(automaton, max_states=max_states or MAX_SUBSET_STATES)
    return hopcroft(automaton)
