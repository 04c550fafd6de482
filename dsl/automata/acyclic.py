"""The minimal acyclic DFA of a finite set of strings, in linear time.

Two constructions of the same automaton (both return the canonical trim minimal DFA):

- ``"incremental"``: Daciuk, Mihov, Watson & Watson (2000), sorted input. Words are added in
  lexicographic order; when a word leaves the path of its predecessor, the abandoned suffix of that path is
  minimized bottom-up against a register of right-language signatures. One pass, O(total length).
- ``"levels"`` (default): the same register idea done in bulk with numpy. The words are sorted, the
  prefix tree is read off the longest common prefixes of neighbours, and states are merged level by level
  of *height* (longest path to the end): two states are equivalent iff they agree on finality and on
  their (symbol, class of successor) lists, and successors are always lower. Each level is a few
  ``np.unique`` calls, so 10,000 demonstrations of 50 symbols take milliseconds, not seconds.
"""
from __future__ import annotations

from itertools import chain
from typing import Iterable, Sequence

import numpy as np

from dsl.automata.fa import Dfa
from dsl.automata.minimization import canonical


def _encode(words: Sequence[Sequence[str]], alphabet: Iterable[str] = ()) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """Sorted alphabet, flat symbol indices and word lengths."""
    symbols: set[str] = set(alphabet)
    for w in words:
        symbols.update(w)
    alpha = tuple(sorted(symbols))
    index = {s: i for i, s in enumerate(alpha)}
    lengths = np.fromiter(map(len, words), dtype=np.int64, count=len(words))
    flat = np.array(list(map(index.__getitem__, chain.from_iterable(words))), dtype=np.int32)
    return alpha, flat, lengths


def from_strings(strings: Iterable[Sequence[str]], alphabet: Iterable[str] = (),
                 method: str = "levels") -> Dfa:
    """The canonical trim minimal DFA accepting exactly `strings` (each a sequence of symbols).

    `method` is ``"levels"`` (numpy, the default) or ``"incremental"`` (Daciuk et al.); `alphabet` adds
    symbols that occur in no string.

    >>> dfa = from_strings([("a", "b"), ("a", "c", "b")])
    >>> dfa.n_states, dfa.n_transitions
    (4, 4)
    """
    words = [tuple(w) for w in strings]
    if method == "incremental":
        return incremental(words, alphabet)
    if method != "levels":
        raise ValueError(f"unknown construction {method!r} (levels, incremental)")
    alpha, flat, lengths = _encode(words, alphabet)
    return from_encoded(alpha, flat, lengths)


def incremental(words: Iterable[Sequence[str]], alphabet: Iterable[str] = ()) -> Dfa:
    """Daciuk et al.'s incremental construction for sorted data (the words are sorted here)."""
    ordered = sorted(set(tuple(w) for w in words))
    alpha = sorted(set(alphabet).union(*map(set, ordered)) if ordered else set(alphabet))
    trans: list[dict[str, int]] = [{}]
    final: list[bool] = [False]
    register: dict[tuple, int] = {}

    def minimize_path(path: list[int], word: tuple[str, ...], down_to: int) -> None:
        for depth in range(len(path) - 1, down_to, -1):
            child, parent = path[depth], path[depth - 1]
            key = (final[child], tuple(sorted(trans[child].items())))
            twin = register.setdefault(key, child)
            if twin != child:
                trans[parent][word[depth - 1]] = twin

    path = [0]
    previous: tuple[str, ...] = ()
    for word in ordered:
        common = 0
        limit = min(len(word), len(previous))
        while common < limit and word[common] == previous[common]:
            common += 1
        minimize_path(path, previous, common)
        del path[common + 1:]
        for sym in word[common:]:
            trans.append({})
            final.append(False)
            trans[path[-1]][sym] = len(trans) - 1
            path.append(len(trans) - 1)
        final[path[-1]] = True
        previous = word
    minimize_path(path, previous, 0)
    edges = [(q, s, d) for q, row in enumerate(trans) for s, d in row.items()]
    accepting = [q for q, f in enumerate(final) if f]
    return canonical(Dfa.from_edges(alpha, len(trans), 0, accepting, edges))


def _intern(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dense ids (0, 1, …) for the pairs ``(a[i], b[i])`` of non-negative integers."""
    if not len(a):
        return np.zeros(0, dtype=np.int64)
    a = a.astype(np.int64)
    b = b.astype(np.int64)
    bmax = int(b.max()) + 1
    if int(a.max()) < (1 << 62) // bmax:
        return np.unique(a * bmax + b, return_inverse=True)[1].reshape(-1)
    return np.unique(np.stack([a, b], axis=1), axis=0, return_inverse=True)[1].reshape(-1)


def from_encoded(alphabet: Sequence[str], flat: np.ndarray, lengths: np.ndarray) -> Dfa:
    """The ``"levels"`` construction on encoded input: word i is ``flat[sum(lengths[:i]):][:lengths[i]]``,
    its symbols indices into the sorted `alphabet`."""
    if len(lengths) == 0:
        return Dfa.from_arrays(tuple(alphabet), 0, np.zeros(1, bool), np.zeros(0, np.int64),
                               np.zeros(0, np.int32), np.zeros(0, np.int32))
    tree = _prefix_tree(flat, lengths)
    cls = _classes(tree, max(len(alphabet), 1))
    return _quotient(tree, cls, alphabet)


def _prefix_tree(flat: np.ndarray, lengths: np.ndarray) -> dict[str, np.ndarray]:
    """The prefix tree of the distinct words: per node `final` and `height`; per edge `parent`, `sym`,
    `child`, sorted by (parent, sym). Nodes are numbered depth-major, in sorted-word order inside a depth."""
    n = len(lengths)
    width = int(lengths.max())
    rows = np.full((n, width), -1, dtype=np.int32)
    rows[np.arange(width)[None, :] < lengths[:, None]] = flat
    # sort lexicographically (padding -1 sorts a prefix before its extensions) and drop duplicates
    if width:
        order = np.lexsort(rows.T[::-1])
        rows, lengths = rows[order], lengths[order]
        same = rows[1:] == rows[:-1]
        keep = np.concatenate([[True], ~same.all(axis=1)])
        rows, lengths, same = rows[keep], lengths[keep], same[keep[1:]]
        n = len(rows)
        lcp = np.concatenate([[-1], np.argmin(same, axis=1) if same.shape[0] else np.zeros(0, np.int64)])
    else:
        rows, lengths, n = rows[:1], lengths[:1], 1
        lcp = np.array([-1])
    depth = np.arange(width + 1)[None, :]
    # new[i, d]: word i starts a new prefix-tree node at depth d
    new = (depth <= lengths[:, None]) & (depth > lcp[:, None])
    # node ids, depth-major so that ids grow with i inside a column; forward-fill along the words
    ids_t = np.cumsum(new.T.ravel(), dtype=np.int32).reshape(width + 1, n) - 1
    node_t = np.maximum.accumulate(np.where(new.T, ids_t, -1), axis=1)
    del ids_t
    n_nodes = int(new.sum())
    # height of a node: longest remaining word below it (max length over its contiguous rows, minus depth)
    height = np.empty(n_nodes, dtype=np.int32)
    for d in range(width + 1):
        starts = np.flatnonzero(new[:, d])
        if len(starts):
            height[node_t[d, starts]] = np.maximum.reduceat(lengths, starts) - d
    final = np.zeros(n_nodes, dtype=bool)
    final[node_t[lengths, np.arange(n)]] = True
    # edges parent -sym-> child, one per non-root node, in (depth, word) order: that is (parent, sym) order,
    # since parents are numbered depth-major in word order and the words are sorted
    ci, cd = np.nonzero(new[:, 1:].T)
    return {"final": final, "height": height, "width": np.array(width),
            "child": node_t[ci + 1, cd], "parent": node_t[ci, cd], "sym": rows[cd, ci]}


def _classes(tree: dict[str, np.ndarray], k: int) -> np.ndarray:
    """Right-language class of every node, level by level of height (successors are always lower)."""
    final, height, width = tree["final"], tree["height"], int(tree["width"])
    n_nodes = len(final)
    # group the edges by the parent's height with a stable radix sort on a small integer key
    small = np.uint8 if width < 255 else np.int32
    order = np.argsort(height[tree["parent"]].astype(small), kind="stable")
    parent, sym, child = tree["parent"][order], tree["sym"][order], tree["child"][order]
    del order
    first = np.concatenate([[True], parent[1:] != parent[:-1]]) if len(parent) else np.zeros(0, bool)
    starts = np.flatnonzero(first)
    del first
    rank = (np.arange(len(parent), dtype=np.int32)
            - np.repeat(starts, np.diff(np.append(starts, len(parent)))).astype(np.int32))
    del starts
    degree = np.bincount(parent, minlength=n_nodes)
    node_order = np.argsort(height.astype(small), kind="stable")
    node_bounds = np.searchsorted(height[node_order], np.arange(width + 2))
    edge_bounds = np.searchsorted(height[parent], np.arange(width + 2))
    cls = np.full(n_nodes, -1, dtype=np.int64)
    local = np.zeros(n_nodes, dtype=np.int32)
    base = 0
    for h in range(width + 1):
        nodes = node_order[node_bounds[h]:node_bounds[h + 1]]
        if not len(nodes):
            continue
        local[nodes] = np.arange(len(nodes))
        sig = final[nodes].astype(np.int64)
        lo, hi = edge_bounds[h], edge_bounds[h + 1]
        e_parent, e_sym, e_child, e_rank = parent[lo:hi], sym[lo:hi], child[lo:hi], rank[lo:hi]
        for j in range(int(e_rank.max()) + 1 if hi > lo else 0):
            sel = e_rank == j
            li = local[e_parent[sel]]
            sig[li] = _intern(sig[li], e_sym[sel] + k * cls[e_child[sel]])
        classes = _intern(degree[nodes], sig)
        cls[nodes] = base + classes
        base += int(classes.max()) + 1
    return cls


def _quotient(tree: dict[str, np.ndarray], cls: np.ndarray, alphabet: Sequence[str]) -> Dfa:
    """One state per class with the edges of its first node. Classes are renumbered in the order of those
    nodes, so the quotient's edges (taken in node order) are already sorted for the CSR arrays."""
    parent, sym, child, final = tree["parent"], tree["sym"], tree["child"], tree["final"]
    n_nodes = len(final)
    base = int(cls.max()) + 1
    first_node = np.empty(base, dtype=np.int64)
    first_node[cls[::-1]] = np.arange(n_nodes - 1, -1, -1)  # reversed scatter: the first node wins
    is_rep = np.zeros(n_nodes, dtype=bool)
    is_rep[first_node] = True
    state = (np.cumsum(is_rep, dtype=np.int32) - 1)[first_node][cls]  # per node: its class's state
    mask = is_rep[parent]
    counts = np.bincount(state[parent[mask]], minlength=base)
    offsets = np.zeros(base + 1, dtype=np.int64)
    np.cumsum(counts, out=offsets[1:])
    quotient = Dfa(tuple(alphabet), int(state[0]), final[np.flatnonzero(is_rep)], offsets,
                   sym[mask].astype(np.int32), state[child[mask]].astype(np.int32))
    return canonical(quotient, trim=False)  # every class is reachable and reaches a final state
