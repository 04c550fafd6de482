"""The canonical key of a group of roots: what the analysis caches its results on and packing compares.

A group's key (`group_key`) keeps everything the recognizer does with the group — it compares observation
indices within the group (or with a later observation's) and unifies its categories — and nothing else: the
indices are replaced by their ranks, open parameters renamed in order. Equal keys behave alike forever.
"""
from __future__ import annotations

from dsl.core import Atomic
from dsl.recognize.explain import Node, Root


def group_key(roots: tuple[Root, ...]) -> tuple:
    """The canonical description of a group: its roots by start, with kind, category, awaited layers and their
    observation indices replaced by ranks among the group's own indices, open parameters renamed ``?_k`` in
    order. Everything the recognizer does with a group compares indices within it (or with a later
    observation's) and unifies its categories, so equal keys behave alike forever."""
    if len(roots) == 1:
        r = roots[0]
        if type(r) is Node:
            return ((0, _rename(r.category, {}), 0, 0 if r.hi == r.lo else 1),)
    values: set[int] = set()
    for r in roots:
        if type(r) is Node:
            values.add(r.lo)
            values.add(r.hi)
        else:
            values.update((r.lo, r.hi, r.bound, r.layer_hi))
    rank = {v: n for n, v in enumerate(sorted(values))}
    out = []
    names: dict[str, str] = {}
    for r in sorted(roots, key=_start):
        if type(r) is Node:
            out.append((0, _rename(r.category, names), rank[r.lo], rank[r.hi]))
        else:
            out.append((1, _rename(r.result, names), rank[r.lo], rank[r.hi], rank[r.bound], rank[r.layer_hi],
                        tuple(tuple(_rename(m, names) for m in layer) for layer in r.layers)))
    return tuple(out)


def key_with_leaf(key: tuple, leaf: Atomic) -> tuple | None:
    """The `group_key` of the group `key` with a leaf of a later observation after its roots (its index above
    every index of the group: the next rank, last by start), without the roots; None when the leaf has open
    parameters (their names depend on the group's, so only `group_key` can tell).

    >>> a, b = Node(Atomic("A", params=("p",)), 1, 3, 3, "A"), Node(Atomic("B", params=("p",)), 7, 7, 7, "B")
    >>> key_with_leaf(group_key((a,)), b.category) == group_key((a, b))
    True
    """
    if any(p[0] == "?" for p in leaf.params):
        return None
    top = 1 + max(max(d[2:4]) if d[0] == 0 else max(d[2:6]) for d in key)
    return key + ((0, leaf, top, top),)


def _rename(a: Atomic, names: dict[str, str]) -> Atomic:
    """A root's open parameters (``?y.3``) renamed ``?_k`` in order of appearance across the group."""
    if not a.params or not any(p[0] == "?" for p in a.params):
        return a
    return Atomic(a.name, a.features, tuple(names.setdefault(p, f"?_{len(names)}") if p[0] == "?" else p
                                            for p in a.params))


def _start(r: Root) -> int:
    return r.lo
