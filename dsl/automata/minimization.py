"""Minimization (Hopcroft, the default; Brzozowski, the seed's), trimming and the canonical numbering.

Every minimizer returns the *trim* minimal DFA — no dead state, every state reachable and (except the
start of the empty language) co-reachable — numbered canonically: breadth-first from the start, the
transitions of each state visited by ascending symbol. A trim minimal DFA is unique up to renaming, so
the canonical numbering makes automata of equal languages over the same alphabet ``==``.
"""
from __future__ import annotations

from collections import deque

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


def _reachable_order(dfa: Dfa, keep: np.ndarray | None = None) -> np.ndarray:
    """States in canonical BFS order from the start (only through states where `keep` is True)."""
    off, tg = dfa.offsets, dfa.targets
    seen = np.zeros(dfa.n_states, dtype=bool)
    position = np.zeros(dfa.n_states, dtype=np.int64)
    seen[dfa.start] = True
    frontier = np.array([dfa.start], dtype=np.int64)
    layers = [frontier]
    while len(frontier):
        idx, _ = _segments(off, frontier)     # the frontier's edges, state by state, by ascending symbol
        if not len(idx):
            break
        cand = tg[idx].astype(np.int64)
        if keep is not None:
            cand = cand[keep[cand]]
        cand = cand[~seen[cand]]
        if not len(cand):
            break
        # keep the first occurrence of each state: scatter positions in reverse, so the first one wins
        position[cand[::-1]] = np.arange(len(cand) - 1, -1, -1)
        frontier = cand[position[cand] == np.arange(len(cand))]
        seen[frontier] = True
        layers.append(frontier)
    return np.concatenate(layers)


def coreachable(dfa: Dfa) -> np.ndarray:
    """Boolean mask of states from which an accepting state can be reached."""
    n = dfa.n_states
    src = np.repeat(np.arange(n), np.diff(dfa.offsets))
    order = np.argsort(dfa.targets, kind="stable")
    rsrc, rdst = dfa.targets[order], src[order]
    roff = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(rsrc, minlength=n), out=roff[1:])
    alive = dfa.final.copy()
    frontier = np.flatnonzero(alive)
    while len(frontier):
        idx, _ = _segments(roff, frontier)
        if not len(idx):
            break
        cand = rdst[idx]
        cand = np.unique(cand[~alive[cand]])
        alive[cand] = True
        frontier = cand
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

    No sorting: the new CSR rows are the old rows gathered in BFS order (symbols stay ascending).
    """
    keep = coreachable(dfa) if trim else None
    if keep is not None:
        keep[dfa.start] = True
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


def hopcroft(dfa: Dfa) -> Dfa:
    """Hopcroft's O(k·n·log n) partition refinement; returns the canonical trim minimal DFA."""
    dfa = canonical(dfa)
    n, k = dfa.n_states, len(dfa.alphabet)
    if n == 1:
        return dfa
    dead = n  # the implicit dead state completes the automaton
    # inverse transitions: inv[a][t] = sources going to t on symbol a (dead state included)
    src = np.repeat(np.arange(n), np.diff(dfa.offsets)).tolist()
    sym = dfa.symbols.tolist()
    tgt = dfa.targets.tolist()
    inv: list[dict[int, list[int]]] = [{} for _ in range(k)]
    has = [set() for _ in range(k)]
    for s, a, t in zip(src, sym, tgt):
        inv[a].setdefault(t, []).append(s)
        has[a].add(s)
    for a in range(k):
        missing = [q for q in range(n + 1) if q not in has[a]]
        inv[a][dead] = missing
    final = set(dfa.accepting)
    nonfinal = set(range(n + 1)) - final
    blocks: list[set[int]] = [set(b) for b in (final, nonfinal) if b]
    block_of = [0] * (n + 1)
    for i, b in enumerate(blocks):
        for q in b:
            block_of[q] = i
    smaller = min(range(len(blocks)), key=lambda i: len(blocks[i]))
    work = {(smaller, a) for a in range(k)} if len(blocks) == 2 else set()
    queue = deque(sorted(work))
    while queue:
        splitter, a = queue.popleft()
        work.discard((splitter, a))
        pre: set[int] = set()
        inva = inv[a]
        for t in blocks[splitter]:
            pre.update(inva.get(t, ()))
        touched: dict[int, list[int]] = {}
        for q in pre:
            touched.setdefault(block_of[q], []).append(q)
        for b, members in touched.items():
            if len(members) == len(blocks[b]):
                continue
            new = len(blocks)
            part = set(members)
            blocks[b] -= part
            blocks.append(part)
            for q in part:
                block_of[q] = new
            for c in range(k):
                if (b, c) in work:
                    item = (new, c)
                else:
                    item = (new, c) if len(part) <= len(blocks[b]) else (b, c)
                work.add(item)
                queue.append(item)
    # quotient: one state per block, without the dead state's block
    dead_block = block_of[dead]
    rep = {}
    for q in range(n):
        rep.setdefault(block_of[q], q)
    qsrc, qsym, qdst = [], [], []
    for b, q in rep.items():
        if b == dead_block:
            continue
        lo, hi = dfa.offsets[q], dfa.offsets[q + 1]
        for a, t in zip(sym[lo:hi], tgt[lo:hi]):
            if block_of[t] != dead_block:
                qsrc.append(b)
                qsym.append(a)
                qdst.append(block_of[t])
    final_mask = np.zeros(len(blocks), dtype=bool)
    for b, q in rep.items():
        final_mask[b] = q in final
    quotient = Dfa.from_arrays(dfa.alphabet, block_of[dfa.start], final_mask, np.array(qsrc, dtype=np.int64),
                               np.array(qsym, dtype=np.int32), np.array(qdst, dtype=np.int32))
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
