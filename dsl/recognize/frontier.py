"""The derivations behind a table of the instance analysis, and where a later leaf can join them (its frontier).

A table of the analysis (`tables.Tables`: a subset S of a group's roots and a category name) merges, per
category, what every *derivation* of it gives — a future node of one entry (or a waiting root as the top)
whose leftward members are each open, a complete root, or a part (a future subtree holding a subset of S,
one entry of that subset's own table). This module keeps those derivations, one `NodeItem` or `WaitItem` per
derivation of the table's last round (Earley's items: a node, what fills each of its members), so that the
table of S ∪ {L}, L a complete leaf observed after everything in S, is built from them instead of searched
for afresh (`InstanceAnalysis._extend`, docs/recognition.md "The exact semantics"):

in every tree of S ∪ {L} (S not empty), L sits at the *frontier* of the tree of S that is left when L's node
is made future. At the lowest node N above L whose subtree holds part of S, L's member lies in N's mixed layer,
or, when N has none, in its first layer to come (L is the latest observation: every layer outside L's starts
after L ends, so it holds nothing observed; a layer outside one with content still to come is all to come),
or in the current layer of a waiting root — and is, in the tree of S, an open member (L the member itself,
directly — not for a waiting root's member — or the member's subtree with L its one observed part: an entry
of the table of {L} for the member's name) or a part that holds L's subtree with some of S (an entry of the
table of that part's subset with L, found the same way, one level down). Conversely each such filling of a
derivation of S is a derivation of S ∪ {L}: L starts after every observed content, so every order the
derivation keeps still holds. So the tables of S ∪ {L} are, per derivation of S's table and per member at its
frontier (`frontier`), the derivation with that member filled, its layers classified again (`reclassified`):
the same derivations the full analysis finds, merged by the same code.

Roots and masks in an item are numbered as in the group whose analysis found it; items are shared, like the
tables, by every group that holds the same roots (their `tables.sub_key`), kept with the group indices of
the subset's roots (`tables.Tables.records`) and `renumbered` for a group that numbers them otherwise.
"""
from __future__ import annotations

from typing import NamedTuple

from dsl.core import Atomic
from dsl.recognize.cands import apart
from dsl.recognize.lexicon import CompiledEntry, Subst, unify
from dsl.recognize.prefixes import merged_before
from dsl.recognize.tables import Tables


class Part(NamedTuple):
    """A member's future subtree holding the roots of `sub` (a mask): one entry (`atom`, `cand`) of that
    subset's table for the member's name, its variables renamed apart by `position` (`instances._apart`)."""

    kind: str                 # "part" (a direct root is ``("root", i)``)
    cand: tuple               # instances._Cand
    lo: int                   # the rank of the subset's first observation (in the numbering it was found in)
    position: int
    atom: Atomic
    sub: int


class NodeItem(NamedTuple):
    """A derivation of a future node of `entry`: per leftward member (outermost layer first) None (to come),
    ``("root", i)`` or a `Part` (a list, as the search found it); the mixed layer and the innermost layer to
    come (None when there is none)."""

    entry: CompiledEntry
    parts: list
    mixed: int | None
    future: int | None


class WaitItem(NamedTuple):
    """A derivation with the waiting root `top` as the top: per member of its current layer None or a `Part`."""

    top: int
    parts: list


_UNSET = object()
"""Not computed yet."""

_new = tuple.__new__
"""A NamedTuple made without its generated `__new__`'s Python frame: ``_new(NodeItem, (entry, parts, mixed, fut))``."""


def layer_starts(e: CompiledEntry) -> tuple[int, ...]:
    """The flat index of each leftward layer's first member (outermost layer first), and one past the last."""
    out = [0]
    for layer in e.left:
        out.append(out[-1] + len(layer))
    return tuple(out)


def frontier(item: NodeItem | WaitItem, starts: tuple[int, ...] | None) -> range:
    """The members (flat indices) where a leaf observed after everything of the item's subset can join it: a
    node's mixed layer, or its first layer to come when it has none (none when all its leftward layers are
    observed: only its own action is to come); a waiting root's whole current layer. `starts` is
    `layer_starts` of a node's entry.

    >>> frontier(WaitItem(0, (None, None)), None)
    range(0, 2)
    """
    if type(item) is WaitItem:
        return range(len(item.parts))
    layer = item.mixed if item.mixed is not None else item.future
    if layer is None:
        return range(0)
    return range(starts[layer], starts[layer + 1])


def reclassified(item: NodeItem, starts: tuple[int, ...], k: int, parts: tuple) -> tuple[int | None, int | None]:
    """(mixed, future) of the item with its frontier member `k` filled (`parts`, the new members): the
    frontier layer stays or becomes the mixed one, unless the fill was the last open member of a layer of
    roots only — then it is observed and the next layer out is the first to come (none for the outermost:
    the node's own action comes next).

    >>> e = CompiledEntry("a", (), ((Atomic("B"),), (Atomic("C"),)), (), Atomic("A"), None)
    >>> reclassified(NodeItem(e, (None, None), None, 1), (0, 1, 2), 1, (None, ("root", 0)))
    (None, 0)
    >>> reclassified(NodeItem(e, (None, None), None, 1), (0, 1, 2), 1, (None, Part("part", None, 0, 1, None, 1)))
    (1, 0)
    """
    layer = item.mixed if item.mixed is not None else item.future
    outer = layer - 1 if layer > 0 else None
    for j in range(starts[layer], starts[layer + 1]):
        p = parts[j]
        if p is None or p[0] != "root":
            return layer, outer
    return None, outer


def renumbered(items: list, theirs: list[int], ours: list[int]) -> list:
    """Derivations of a subset found in a group where its roots are `theirs` (group indices, in order), in a
    group where they are `ours`.

    >>> renumbered([WaitItem(2, (Part("part", None, 0, 1, None, 0b1001), None))], [0, 2, 3], [1, 4, 5])
    [WaitItem(top=4, parts=[Part(kind='part', cand=None, lo=0, position=1, atom=None, sub=34), None])]
    """
    index = {g: o for g, o in zip(theirs, ours)}

    def mask(sub: int) -> int:
        out, g = 0, 0
        while sub:
            if sub & 1:
                out |= 1 << index[g]
            sub >>= 1
            g += 1
        return out

    def parts(ps: list) -> list:
        return [p if p is None else ("root", index[p[1]]) if p[0] == "root" else p._replace(sub=mask(p.sub))
                for p in ps]

    return [NodeItem(i.entry, parts(i.parts), i.mixed, i.future) if type(i) is NodeItem else
            WaitItem(index[i.top], parts(i.parts)) for i in items]


def flat_member(e: CompiledEntry, starts: tuple[int, ...], k: int) -> Atomic:
    """The leftward member of `e` at flat index `k` (outermost layer first)."""
    li = 0
    while starts[li + 1] <= k:
        li += 1
    return e.left[li][k - starts[li]]


def _front_facts(node_facts: tuple, e: CompiledEntry, item: NodeItem) -> tuple:
    """What `Extending._extend` needs of a derivation's entry and frontier layer (a function of the entry and
    the item's (mixed, future) alone): per member at the frontier (flat index, member, its rank in the
    innermost-first `order`, its position from the innermost end), the flat indices of the layer inside the
    frontier one (None when it is the innermost), and `InstanceAnalysis._node_facts` (order, tail, starts)."""
    order, tail, starts = node_facts
    layer = item.mixed if item.mixed is not None else item.future
    if layer is None:
        return (), None, tail, starts, order
    inner = None if layer + 1 == len(e.left) else range(starts[layer + 1], starts[layer + 2])
    members = tuple((k, flat_member(e, starts, k), next(i for i, (j, _, _) in enumerate(order) if j == k),
                     starts[-1] - k) for k in frontier(item, starts))
    return members, inner, tail, starts, order


def _repeated(seen: set[tuple], node: int, parts: tuple, k: int) -> bool:
    """Whether a derivation of the node `node` with these `parts` but for the part at `k`, which is refilled
    as a whole, was met already (and note it): the derivations that differ only in that part's entry give
    the same fillings."""
    key = (node, k, parts[k].sub) + tuple([p if p is None or p[0] == "root" else (id(p.atom), id(p.cand))
                                           for j, p in enumerate(parts) if j != k])
    if key in seen:
        return True
    seen.add(key)
    return False


class Extending:
    """The incremental analysis, a part of `instances.InstanceAnalysis` (whose tables, emitters and caches it
    uses: `_node_facts`, `_emit_node`, `_emit_wait`, `_aparts`, `_prefixes`, `shortcuts`, `constants`)."""

    def _extend(self, roots: list, mask: int, h: int, name: str, built: Tables, out: dict,
                records: list) -> bool | None:
        """`_build` for a subset whose root `h` is complete and ends after everything else in it (a leaf of the
        latest observation, or what it completed), from the derivations of the subset without it: each with
        one member at its frontier filled by `h` itself (directly, at a future node's open member of its name,
        starting after the layer inside ends), by an entry of `h`'s own table for the member's name (an open
        member), or by an entry of the table of a part's roots with `h` (a part) — the part starting after the
        layer inside ends, or after a waiting root's bound. None when the table of the subset without it was
        not built (the search then builds this one: asking for that table too would build tables the search
        never needs — Factories' chain of waiting roots: twice the tables) or its derivations are not kept."""
        prev = mask & ~(1 << h)
        kept = built.records(prev, name)
        if kept is None:
            return None
        items, theirs = kept
        ours = built.bits(prev)
        if theirs != ours:                          # found in another group: in this one's numbering
            items = renumbered(items, theirs, ours)
        latest = roots[h]
        changed = False
        seen: set[tuple] = set()       # a part at the frontier: the derivations that differ in its entry alone
        fills_of: dict[tuple, list] = {}
        """What `_fills` gave per (member name, part's subset, position, direct, start bound) — all it reads
        but the tables — when the table it read is final: the items of one table ask the same few questions
        (Minecraft-Regular: 199,066 of 886 over its first three observations)."""
        facts = self.__dict__.get("_frontier_facts")
        if facts is None:
            facts = self._frontier_facts = {}
        for item in items:
            if type(item) is NodeItem:
                e = item.entry
                fact = facts.get((id(e), item.mixed, item.future))
                if fact is None:
                    fact = facts[(id(e), item.mixed, item.future)] = _front_facts(self._node_facts(e), e, item)
                members, inner, tail, starts, order = fact
                if not members:
                    continue
                after = None if inner is None else max(roots[item.parts[j][1]].hi for j in inner)
                for k, m, pos, position in members:
                    p = item.parts[k]
                    if p is not None and (p[0] == "root" or _repeated(seen, id(e), item.parts, k)):
                        continue
                    ask = (m.name, None if p is None else p.sub, position, True, after)
                    fills = fills_of.get(ask)
                    if fills is None:
                        fills = self._kept_fills(fills_of, ask, m, p, position, True, h, latest, after, built, roots)
                    before = _UNSET     # the members unified before `k`'s: the same for every fill of `k`
                    for fill in fills:
                        parts = list(item.parts)
                        parts[k] = fill
                        mixed, future = reclassified(item, starts, k, parts)
                        noted = merged_before(self._prefixes, e, parts, mixed, future, out, starts, tail) \
                            if self.shortcuts else None
                        if noted and noted[0]:
                            records.append(_new(NodeItem, (e, parts, mixed, future)))     # unifies, adds nothing
                            continue
                        if before is _UNSET:
                            before = self._unified(((m, parts[j]) for j, _, m in order[:pos]), roots)
                        if before is None:
                            continue
                        s = self._unified(((m, parts[j]) for j, _, m in order[pos:]), roots, before)
                        if s is None:
                            continue
                        records.append(_new(NodeItem, (e, parts, mixed, future)))
                        changed |= self._emit_node(e, parts, s, mixed, future, out, noted)
            else:
                top = roots[item.top]
                current = top.layers[0]
                for k in frontier(item, None):
                    p = item.parts[k]
                    if p is not None and _repeated(seen, -item.top - 1, item.parts, k):
                        continue
                    m, position = current[k], len(current) - k
                    ask = (m.name, None if p is None else p.sub, position, False, top.bound)
                    fills = fills_of.get(ask)
                    if fills is None:
                        fills = self._kept_fills(fills_of, ask, m, p, position, False, h, latest, top.bound, built,
                                                 roots)
                    for fill in fills:
                        parts = list(item.parts)
                        parts[k] = fill
                        s = self._unified(zip(current, parts), roots)
                        if s is None:
                            continue
                        records.append(_new(WaitItem, (item.top, parts)))
                        changed |= self._emit_wait(top, parts, s, out)
        return changed

    def _kept_fills(self, kept: dict, ask: tuple, m: Atomic, part, position: int, direct: bool, h: int, latest,
                    after: int | None, built: Tables, roots: list) -> list:
        """`_fills`, kept in `kept` under `ask` when the table it read (if any) is final: a table still being
        built — the subset's own, or one of its cycle — may grow while its items are extended."""
        out = self._fills(m, part, position, direct, h, latest, after, built, roots)
        sub = 1 << h if part is None else part.sub | 1 << h
        if sub & ~built.allowed(m.name) or (sub, m.name) in built.done:
            kept[ask] = out
        return out

    def _fills(self, m: Atomic, part, position: int, direct: bool, h: int, latest, after: int | None,
               built: Tables, roots: list) -> list:
        """What the latest root `h` can put at a frontier member `m` that is `part` (None: open), starting after
        `after` (the layer inside ends then, or the waiting root's bound): itself (when `direct`, the member
        open and of its name), and every entry of the table of the part's roots with it (of it alone, for an
        open member)."""
        out: list = []
        if direct and part is None and latest.category.name == m.name and (after is None or latest.lo > after):
            out.append(("root", h))
        sub = 1 << h if part is None else part.sub | 1 << h
        if not sub & ~built.allowed(m.name):
            lo = roots[(sub & -sub).bit_length() - 1].lo
            if after is None or lo > after:
                out.extend(Part("part", cand, lo, position, atom, sub)
                           for atom, cand in list(built.get(sub, m.name).items()))
        return out

    def _unified(self, fills, roots: list, s: Subst | None = None) -> Subst | None:
        """The substitution of a derivation: each (member, fill) unified in turn — the order `_layered` and
        `_distribute` take them in — a root's category or a part's atom renamed apart, from `s` (the members
        before them unified: none by default); None when one fails."""
        s = {} if s is None else s
        for m, p in fills:
            if p is None:
                continue
            if p[0] == "root":
                s = unify(m, roots[p[1]].category, s, self.constants)
            else:
                renamed = self._aparts.get((p.atom, p.position))
                if renamed is None:
                    renamed = self._aparts[(p.atom, p.position)] = apart(p.atom, p.position)
                s = unify(m, renamed, s, self.constants)
            if s is None:
                return None
        return s
