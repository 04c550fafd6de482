"""A label-free key of a task network, for cutting loops of identical (state, network) pairs.

Task symbols are fresh names (``g.rest.rest``), so the same network reached twice has different labels.
`network_key` forgets them. When every task instance occurs once (the common case) the instances themselves
name the tasks: the key is the set of instances and the order as pairs of instances. Otherwise tasks are
ranked by colour refinement (1-dimensional Weisfeiler–Leman) on their task instances and their
predecessors/successors in ≺. When the refinement separates every task the
ranks are a canonical numbering and the key is exact (equal keys ⇔ isomorphic labelled networks). When it
leaves ties (identical tasks in symmetric positions) the key falls back to the labelled network itself, which
is always sound (equal keys ⇒ identical networks) but sees fewer repeats. The refinement is stopped after
`REFINEMENT_ROUNDS` rounds so that a large network costs O(rounds · n log n), not O(n² log n).
"""
from __future__ import annotations

from typing import Hashable, Mapping

from dsl.core import TaskInstance, TaskNetwork


REFINEMENT_ROUNDS = 4
"""Colour-refinement rounds before falling back to the labelled key. Networks met in planning are mostly
chains and small partial orders that a few rounds separate; deep symmetric ones would need O(n) rounds."""


CANON_MAX_TASKS = 256
"""Networks larger than this get the labelled key at once (refinement would cost more than it saves)."""


def network_key(network: TaskNetwork) -> Hashable:
    return parts_key(network.labels, network.alpha, network.order)


def parts_key(labels: tuple[str, ...], alpha: Mapping[str, TaskInstance], order: frozenset) -> Hashable:
    """`network_key` of the network with these parts ``(T, α, ≺)``."""
    n = len(labels)
    if n == 0:
        return ()
    if n > CANON_MAX_TASKS:
        return ("labelled", labels, frozenset(alpha.items()), order)
    plain = {l: (t.name, t.args) for l, t in alpha.items()}
    distinct = frozenset(plain.values())
    if len(distinct) == n:
        # Every task instance occurs once: instances name the tasks, so this key is exact and needs no refinement.
        return ("distinct", distinct, frozenset([(plain[a], plain[b]) for a, b in order]))
    insts = [plain[l] for l in labels]
    index = {l: i for i, l in enumerate(labels)}
    preds: list[list[int]] = [[] for _ in range(n)]
    succs: list[list[int]] = [[] for _ in range(n)]
    for a, b in order:
        succs[index[a]].append(index[b])
        preds[index[b]].append(index[a])
    colour = _compress(insts)
    for _ in range(REFINEMENT_ROUNDS):
        sig = [(colour[i], tuple(sorted(colour[p] for p in preds[i])), tuple(sorted(colour[s] for s in succs[i])))
               for i in range(n)]
        refined = _compress(sig)
        if len(set(refined)) == len(set(colour)):
            colour = refined
            break
        colour = refined
    if len(set(colour)) < n:
        return ("labelled", labels, frozenset(alpha.items()), order)
    return ("canonical",
            tuple(insts[i] for i in sorted(range(n), key=colour.__getitem__)),
            frozenset((colour[index[a]], colour[index[b]]) for a, b in order))


def _compress(values: list) -> list[int]:
    """Replace each value by its rank among the distinct values (a canonical colour)."""
    ranks = {v: r for r, v in enumerate(sorted(set(values)))}
    return [ranks[v] for v in values]
