"""Exact packing of explanations (docs/recognition.md, "Packing"): the class signature of an explanation.

Two explanations of the same observations are *equivalent* when some bijection between their active roots
keeps every root's kind, category (with its parameters) and awaited layers, and maps their observation indices
(`lo`, `hi`, and a waiting root's `bound` and `layer_hi`) by a strictly increasing map — per *comparison
group* — while their finished (`done`) roots have the same multiset of categories. Everything the recognizer
does with indices is a comparison (``<``, ``<=``) between two of them, a `min` or `max`, or a comparison with
a later observation's index, and all of those commute with an increasing map; lexical choice and root weights
depend only on categories. So equivalent explanations have, for every future observation, extensions that
correspond one to one, with equal weight changes, into equivalent explanations, and equal reports: the
recognizer keeps one *packed* explanation per class with the summed weight (as a packed CKY chart does).

The comparison groups (`grouping`):

- ``"object"``: every entry has one parameter, not a declared object, and every category of it has exactly
  that parameter (the seed's lexicon and the derived ones). An entry then only ever relates roots of one
  object (unification), so indices are compared only within one object's roots, and each object's indices
  may be renamed on their own. This also keeps packing exact across independent components: the roots of
  different components are on different objects.
- ``"all"``: a lexicon that cannot be split into components (some category without parameters, or with a
  parameter the action does not bind): there is a single component, indices are renamed together.
- ``"exact"``: any other lexicon (several parameters per entry). Its components may later be joined by an
  observation whose categories relate roots of both, and an index of one component would then be compared
  with one of the other, so indices are kept as they are: only explanations with the same roots, intervals
  and all, and different trees merge.
"""
from __future__ import annotations

from typing import Hashable

from dsl.recognize.explain import Explanation, Node
from dsl.recognize.lexicon import Lexicon

OBJECT, ALL, EXACT = "object", "all", "exact"


def grouping(lexicon: Lexicon, factored: bool) -> str:
    """The comparison groups the lexicon allows (see the module docstring)."""
    if not factored:
        return ALL
    for e in lexicon.entries:
        if len(e.params) != 1 or e.params[0] in lexicon.constants:
            return EXACT
        for a in (e.result,) + tuple(m for layer in e.left + e.right for m in layer):
            if a.params != e.params:
                return EXACT
    return OBJECT


def signature(e: Explanation, mode: str) -> Hashable:
    """The class of `e` under the equivalence of `mode`: equal signatures ⇔ equivalent explanations.

    Active roots are listed by (group, `lo`) — distinct roots cover distinct observations, so no two share a
    `lo` — each with its kind, category, awaited layers and its indices replaced by their ranks among the
    group's indices (kept as they are for ``"exact"``); then the finished roots' categories, sorted."""
    if mode == OBJECT:
        keyed = sorted(((r.category if type(r) is Node else r.result).params[0], r.lo, i)
                       for i, r in enumerate(e.active))
    else:
        keyed = sorted((None, r.lo, i) for i, r in enumerate(e.active))
    active = e.active
    described = []
    group, rank = (), None
    for g, _, i in keyed:
        r = active[i]
        if mode != EXACT and (rank is None or g != group):
            group, values = g, set()
            for h, _, j in keyed:
                if h == g:
                    x = active[j]
                    values.update((x.lo, x.hi) if type(x) is Node else (x.lo, x.hi, x.bound, x.layer_hi))
            rank = {v: n for n, v in enumerate(sorted(values))}
        if type(r) is Node:
            c = r.category
            pos = (r.lo, r.hi) if mode == EXACT else (rank[r.lo], rank[r.hi])
            described.append((c.name, c.features, c.params, pos))
        else:
            c = r.result
            pos = (r.lo, r.hi, r.bound, r.layer_hi) if mode == EXACT else \
                (rank[r.lo], rank[r.hi], rank[r.bound], rank[r.layer_hi])
            described.append((c.name, c.features, c.params, pos, r.layers))
    return tuple(described), e.done_key


def twins(e: Explanation, mode: str) -> dict[int, int]:
    """Runs of *twins*: complete roots of one category covering one observation each (``lo == hi``) whose
    indices are consecutive among all the indices of their comparison group. Maps the `id` of the first twin
    of each run (in `e.active` order) to the run's length and the others to 0.

    Consuming one twin or another, as the only argument of its category name in an entry, gives equivalent
    explanations whenever the consumed twin's index cannot survive as the placed root's `lo` (see
    `Recognizer._eligible`): every comparison the step makes puts all twins on the same side, and what remains
    is the same run less one. So the packed recognizer tries the first twin only, counted as the whole run."""
    if mode == EXACT:
        return {}
    groups: dict = {}
    for i, r in enumerate(e.active):
        cat = r.category if isinstance(r, Node) else r.result
        points = groups.setdefault(cat.params[0] if mode == OBJECT else None, [])
        if isinstance(r, Node) and r.lo == r.hi:
            points.append((r.lo, i, r.category, r))
        else:   # a breaker: any other root's indices
            for v in {r.lo, r.hi} if isinstance(r, Node) else {r.lo, r.hi, r.bound, r.layer_hi}:
                points.append((v, i, None, r))
    out: dict[int, int] = {}
    for points in groups.values():
        points.sort(key=lambda p: p[0])
        run: list = []
        for p in points + [(None, -1, None, None)]:
            if run and p[2] is not None and p[2] == run[0][2]:
                run.append(p)
                continue
            if len(run) > 1:
                first = min(run, key=lambda q: q[1])
                for q in run:
                    out[id(q[3])] = len(run) if q is first else 0
            run = [p] if p[2] is not None else []
    return out
