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
from typing import Iterable, NamedTuple, Sequence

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
    flat = np.fromiter(map(index.__getitem__, chain.from_iterable(words)), dtype=np.int32, count=int(lengths.sum()))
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
    tree = _prefix_tree(flat, np.asarray(lengths, dtype=np.int64), len(alphabet))
    return _minimize_tree(tree, alphabet)


class _Tree(NamedTuple):
    """A prefix tree: node 0 is the root; node v > 0 hangs from ``parent[v] < v`` by symbol ``symbol[v]``.
    Nodes are numbered word after word (sorted words, each word's new nodes consecutively), so a node with
    one child that is not the end of a word has the next number as its child."""

    parent: np.ndarray
    symbol: np.ndarray
    final: np.ndarray


def _stable_order(keys: np.ndarray) -> np.ndarray:
    """``np.argsort(keys, kind="stable")`` for non-negative integer keys, by radix passes of 16 bits (numpy
    sorts 16-bit keys by radix, wider ones by comparison)."""
    top = int(keys.max()) if len(keys) else 0
    if top < 1 << 16:
        return np.argsort(keys.astype(np.uint16), kind="stable")
    if top < 1 << 32:
        keys = keys.astype(np.int64)
        order = np.argsort((keys & 0xFFFF).astype(np.uint16), kind="stable")
        return order[np.argsort((keys[order] >> 16).astype(np.uint16), kind="stable")]
    return np.argsort(keys, kind="stable")


def _sorted_strings(flat: np.ndarray, starts: np.ndarray, lengths: np.ndarray, k: int) -> np.ndarray:
    """The order of the strings ``flat[starts[i]:][:lengths[i]]`` (lexicographic, a prefix first): Python's
    sort of their bytes (big-endian symbols, so bytes order is symbol order), which compares in C."""
    wide = ">u2" if k <= 1 << 16 else ">u4"
    size = np.dtype(wide).itemsize
    buffer = flat.astype(wide).tobytes()
    keys = [buffer[size * a:size * (a + n)] for a, n in zip(starts.tolist(), lengths.tolist())]
    return np.array(sorted(range(len(keys)), key=keys.__getitem__), dtype=np.int64)


def _common_prefixes(flat: np.ndarray, starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """``lcp[i]``: the length of the common prefix of strings i-1 and i (0 for the first), comparing at most
    min(lengths) symbols per pair: O(total length) in all."""
    n = len(lengths)
    lcp = np.zeros(n, dtype=np.int64)
    if n < 2:
        return lcp
    span = np.minimum(lengths[1:], lengths[:-1])
    total = int(span.sum())
    if not total:
        return lcp
    pair = np.repeat(np.arange(1, n), span)
    offset = np.arange(total) - np.repeat(np.cumsum(span) - span, span)
    differ = flat[starts[pair - 1] + offset] != flat[starts[pair] + offset]
    lcp[1:] = span
    first = np.flatnonzero(differ)
    if len(first):
        pairs, at = np.unique(pair[first], return_index=True)   # each pair's first difference
        lcp[pairs] = offset[first[at]]
    return lcp


def _prefix_nodes(lengths: np.ndarray, lcp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For sorted strings with these lengths and common prefixes: the prefix-tree node of every position
    (string i, depth d in 1..lengths[i]; string after string) and whether the position creates its node.

    Position (i, d) creates a node when d > lcp[i]; otherwise its node is that of (i-1, d). Nodes are
    numbered 1, 2, … in the order they are created (0 is the root). The creator of (i, d) is the last
    string j ≤ i that created depth d, found for all positions at once by a running maximum over the
    positions grouped by depth."""
    n = len(lengths)
    total = int(lengths.sum())
    owner = np.repeat(np.arange(n, dtype=np.int64), lengths)
    begin = np.cumsum(lengths) - lengths
    depth = np.arange(total, dtype=np.int64) - np.repeat(begin, lengths) + 1
    creates = depth > lcp[owner]
    created_id = np.cumsum(creates)                      # at a creating position: its node
    by_depth = _stable_order(depth)                      # grouped by depth, strings in order within
    mark = np.where(creates, depth * (n + 1) + owner, -1)[by_depth]
    del owner
    creator = np.maximum.accumulate(mark) % (n + 1)      # a depth's first position always creates
    del mark
    node = np.empty(total, dtype=np.int64)
    node[by_depth] = created_id[begin[creator] + depth[by_depth] - 1]
    return node, creates


def _prefix_tree(flat: np.ndarray, lengths: np.ndarray, k: int) -> _Tree:
    """The prefix tree of the words, in time and memory linear in their total length whatever their shape
    (sorting aside: Python's sort of the words' bytes)."""
    starts = np.cumsum(lengths) - lengths
    order = _sorted_strings(flat, starts, lengths, k)
    lengths, starts = lengths[order], starts[order]
    symbols = flat[np.repeat(starts - np.cumsum(lengths) + lengths, lengths) + np.arange(int(lengths.sum()))]
    begin = np.cumsum(lengths) - lengths
    lcp = _common_prefixes(symbols, begin, lengths)
    node, creates = _prefix_nodes(lengths, lcp)
    n_nodes = int(creates.sum()) + 1
    parent = np.zeros(n_nodes, dtype=np.int64)
    symbol = np.zeros(n_nodes, dtype=np.int64)
    at = np.flatnonzero(creates)
    first_of_word = np.zeros(len(node), dtype=bool)
    first_of_word[begin[lengths > 0]] = True
    parent[node[at]] = np.where(first_of_word[at], 0, node[np.maximum(at - 1, 0)])
    symbol[node[at]] = symbols[at]
    final = np.zeros(n_nodes, dtype=bool)
    ends = lengths > 0
    final[node[(begin + lengths - 1)[ends]]] = True
    final[0] = bool((~ends).any())
    return _Tree(parent, symbol, final)


def _chain_strings(symbol: np.ndarray, parent: np.ndarray, kept: np.ndarray, bottom: np.ndarray,
                   k: int) -> tuple[np.ndarray, int]:
    """For each chain node, the number of its string (the symbols from it down to the next kept node;
    -1 for kept nodes), equal numbers for equal strings; and how many numbers there are.

    A chain runs from a node whose parent is kept down to the kept node after it; a node's string is a
    suffix of its chain's, so the strings are the prefixes of the chains' reversed strings: the nodes of
    their prefix tree."""
    n = len(symbol)
    strid = np.full(n, -1, dtype=np.int64)
    chain = ~kept
    tops = np.flatnonzero(chain & kept[parent])
    if not len(tops):
        return strid, 0
    ends = bottom[tops]
    lengths = ends - tops                                # symbols of nodes top+1 … end
    reversed_symbols = symbol[::-1]
    starts = (n - 1) - ends                              # the reversed string begins at the end node
    order = _sorted_strings(reversed_symbols, starts, lengths, k)
    lengths, starts = lengths[order], starts[order]
    rev = reversed_symbols[np.repeat(starts - np.cumsum(lengths) + lengths, lengths)
                           + np.arange(int(lengths.sum()))]
    begin = np.cumsum(lengths) - lengths
    node, _ = _prefix_nodes(lengths, _common_prefixes(rev, begin, lengths))
    del rev
    # chain node u of chain c reads the reversed string's prefix of length bottom[u] - u
    members = np.flatnonzero(chain)
    rank = np.empty(len(tops), dtype=np.int64)
    rank[order] = np.arange(len(tops))
    chain_of = np.searchsorted(tops, members, side="right") - 1
    strid[members] = node[begin[rank[chain_of]] + (bottom[members] - members) - 1]
    return strid, int(node.max()) + 1


def _minimize_tree(tree: _Tree, alphabet: Sequence[str]) -> Dfa:
    """The canonical trim minimal DFA of the finite language of a prefix tree.

    Two nodes are equivalent when they agree on finality and, symbol by symbol, on the class of their
    children (Revuz's bottom-up merging). Done level by level of height it costs one numpy pass per level —
    a million levels for one demonstration of a million symbols — so unary chains are taken out first. A
    *chain node* is neither final nor branching; its only child is the next node, and its right language is
    its string down to the first other node X, followed by X's. Two chain nodes are therefore equivalent
    exactly when these strings and the classes of their X are: the strings are numbered at once as the
    nodes of the prefix tree of the chains' reversed strings. What remains, the other nodes joined by
    edges labelled (symbol, chain string), is at most √(2·symbols) levels high (each level costs a word as
    long as its depth), and is merged level by level as before.
    """
    parent, symbol, final = tree
    n = len(final)
    k = max(len(alphabet), 1)
    degree = np.bincount(parent[1:], minlength=n)
    kept = final | (degree != 1)
    kept[0] = True
    kept_ids = np.flatnonzero(kept)
    bottom = kept_ids[np.searchsorted(kept_ids, np.arange(n))]   # the first kept node at or after each node
    strid, n_strings = _chain_strings(symbol, parent, kept, bottom, k)
    index = np.cumsum(kept) - 1
    kept_cls = _kept_classes(parent, symbol, final, kept, index, bottom, strid, n_strings, k)
    n_kept_classes = int(kept_cls.max()) + 1
    cls = np.empty(n, dtype=np.int64)
    cls[kept_ids] = kept_cls
    members = np.flatnonzero(~kept)
    if len(members):
        cls[members] = n_kept_classes + _intern(strid[members], kept_cls[index[bottom[members]]])
    return _quotient(parent, symbol, final, cls, alphabet)


def _kept_classes(parent: np.ndarray, symbol: np.ndarray, final: np.ndarray, kept: np.ndarray,
                  index: np.ndarray, bottom: np.ndarray, strid: np.ndarray, n_strings: int, k: int) -> np.ndarray:
    """The classes of the kept nodes (by their number `index`), merged level by level of height in the tree
    whose edges lead from a kept node through its chain, if any, to the next kept node, labelled by the
    first symbol and the chain's string."""
    child = np.arange(1, len(parent))
    child = child[kept[parent[1:]]]
    child = child[_stable_order(parent[child])]              # children in symbol order within a parent
    label = symbol[child] * (n_strings + 1) + np.where(kept[child], 0, strid[child] + 1)
    e_parent, e_child = index[parent[child]], index[bottom[child]]
    height = [0] * (int(index[-1]) + 1)
    for p, c in zip(e_parent[::-1].tolist(), e_child[::-1].tolist()):   # children are numbered after parents
        if height[c] + 1 > height[p]:
            height[p] = height[c] + 1
    heights = np.array(height, dtype=np.int64)
    compressed = {"final": final[kept], "height": heights, "width": np.array(int(heights.max())),
                  "parent": e_parent, "sym": label, "child": e_child}
    return _classes(compressed, k * (n_strings + 1))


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


def _quotient(parent: np.ndarray, symbol: np.ndarray, final: np.ndarray, cls: np.ndarray,
              alphabet: Sequence[str]) -> Dfa:
    """One state per class with the edges of its first node, canonically numbered. States are numbered in
    the order of their first nodes, and a node's children come in symbol order, so the edges taken parent
    by parent are already in the order of the CSR arrays."""
    n = len(final)
    base = int(cls.max()) + 1
    first_node = np.empty(base, dtype=np.int64)
    first_node[cls[::-1]] = np.arange(n - 1, -1, -1)  # reversed scatter: the first node wins
    is_rep = np.zeros(n, dtype=bool)
    is_rep[first_node] = True
    state = (np.cumsum(is_rep) - 1)[first_node][cls]  # per node: its class's state
    child = np.flatnonzero(is_rep[parent[1:]]) + 1
    child = child[_stable_order(parent[child])]
    quotient = Dfa.from_arrays(tuple(alphabet), int(state[0]), final[np.flatnonzero(is_rep)], state[parent[child]],
                               symbol[child].astype(np.int32), state[child].astype(np.int32))
    return canonical(quotient, trim=False)  # every class is reachable and reaches a final state
