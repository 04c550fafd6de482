"""Goal instances: which goals a group of roots can still become *given the observed order* (docs/recognition.md).

An explanation assigns its roots to goal instances (`explain.Group`); this module answers, for one group, the
question the probability model needs: for which goal instances g is there a derivation tree of g whose
observed maximal subtrees are exactly the group's roots, every other node still to come (observed later, in
an order the lexicon allows)? Such a tree has *future* nodes above and between the roots; its observed part
must respect every order the categories encode, with the future placed after everything observed:

- a future node ``e : Result / R… \\ L1 … \\ Lm`` has only future content in its rightward layers (they start
  after its anchor); reading its leftward layers from the innermost (earliest) out, some layers hold only
  complete roots (*observed*: each ends before every member of the next layer starts), then at most one
  *mixed* layer (roots, future members, and members whose subtree is partly observed), then only future
  layers — a layer with anything still to come ends after now, so every later layer starts after now;
- a waiting root's remaining members of its current layer are future subtrees (a complete root that could
  have filled one directly did so in another explanation: here it stays apart), starting after its `bound`;
  its later layers are future.

The analysis is demand-driven, from the goals down, as a chart parser's prediction step (`tables.Tables.get`):
for a subset of the group's roots and a category name, the categories of that name the subset can be the
observed part of, each with what it still lacks (`missing`) and what may come next (`next`: the first
actions of the members that can start now, or the anchor of a node whose leftward arguments are all
observed) — built when a member of that name asks for that subset, starting from the whole group and each
goal. It depends only on the roots' categories and the order of their observation indices, so a group's
result is cached on its canonical key (`keys.group_key`), which is also what packing compares — and each
(subset, name) table on the subset's own key (`tables.sub_key`) and the name: a group that grew by one root
recomputes only the subsets that hold it. A unary chain at one subset (``S\\S``, or ``T\\S`` with
``S\\T``) asks for a table still being built; `tables.Tables.get` iterates to the least fixpoint, and keeps a
table that read an unfinished one only once that one is finished.

Goal-directed: a subset's table is built only when some member's subtree could hold it — every root's
category among the names a tree of the member can hold (`below`) — and the rest of the roots can still go to
the other members; a future node is tried only for entries whose leftward members' trees can hold every
root; a layer of complete roots only is distributed without asking for any subset's table, and a mixed or
future layer only with every root left used (the layers after it are all to come). So a method with many
subtasks observed one by one (Hiking's nine) asks for a handful of subsets, not 2^n; a root that no later
member can take goes to the current one (`_covers`), and a future node is tried only when the kinds of the
roots can fit its layers (`_may_layer`). These are necessary conditions only: what is computed is unchanged
(the property tests compare it with the exhaustive reference, and with the analysis without the last two).

Incremental: every table keeps its derivations, and a table of a subset whose last-ending root is complete is
built from the derivations of the subset without it, filling one member at their frontier (`frontier`,
`_build`); the rest is searched (`_search`). The same tables either way (`tests/test_recognize_incremental.py`).
Work that cannot change a table is skipped (`prefixes`: entries that begin alike; `tables.Tables.get`: an
unfinished table asked for again while nothing changed; `tests/test_recognize_shortcuts.py`).

The tables of one group's subsets and their fixpoint are `tables.Tables`, what a table keeps per category
`cands`, a group's key `keys.group_key`, the actions that can begin a category `first.FirstActions`.

A long module: what is left is one analysis — the layered distribution of roots over a future node's members
and the goal instances made of it — all reading and filling the same per-analysis state.
"""
from __future__ import annotations

import re
from collections import Counter
from typing import NamedTuple

from dsl.core import Atomic, LimitExceeded, cyclic_gc_paused
from dsl.recognize.cands import Cand, apart, loose, merge, most_general, used
from dsl.recognize.lexicon import CompiledEntry, Lexicon, Subst, lemma, show, substitute, unify
from dsl.recognize.first import FirstActions, action_atom
from dsl.recognize.frontier import Extending, NodeItem, Part, WaitItem, layer_starts
from dsl.recognize.layering import Layering, dominated, lefts
from dsl.recognize.prefixes import Prefixes, merged_before, shared
from dsl.recognize.tables import Tables, kept, recorded

MAX_INSTANCE_ROOTS = 12
"""Most roots one goal instance may hold while its future is analysed. The analysis looks at the subsets of
the roots (exponential in their number); an instance whose parts stay apart this long is rare (each part
waits for a later observation to join it). Past the bound `analyze` raises `LimitExceeded`; the recognizer
then drops that explanation and marks the report approximate."""

_PLACEHOLDERS = 256
"""Placeholder objects ``#0`` … available to the analysis (an instance names far fewer objects)."""

_PLACEHOLDER = re.compile(r"#\d+")

_new = tuple.__new__
"""Builds a `frontier.NodeItem` or `WaitItem` from its fields without the NamedTuple's own `__new__` (the search
keeps one per derivation: Minecraft's analyses make hundreds of thousands)."""

class Label(NamedTuple):
    """One goal instance a group can still become: its text, prior, what it lacks, what may come next."""

    goal: str
    prior: float
    missing: tuple[str, ...]
    next: tuple[str, ...]


class InstanceInfo(NamedTuple):
    """A group's weight w = Σ π over the goal instances it can be (its own completion included), the pending
    ones (every label but the group's own completion), and `follow`: every action that can be the group's
    next observation, as (action name, parameters with variables ``?…``, the name of the category its entry
    makes — None for an action without parameters: any), the union of the pending labels' `next` as atoms,
    which carry that name (`first.action_atom`)."""

    weight: float
    pending: tuple[Label, ...]
    complete_goal: bool
    follow: frozenset[tuple[str, tuple[str, ...], str | None]] = frozenset()


class _Root(NamedTuple):
    """A root as the analysis sees it: kind, category or result, index ranks, awaited layers."""

    complete: bool
    category: Atomic
    lo: int
    hi: int
    bound: int
    layers: tuple[tuple[Atomic, ...], ...]


def _roots_of(key: tuple) -> list[_Root]:
    out = []
    for d in key:
        if d[0] == 0:
            out.append(_Root(True, d[1], d[2], d[3], -1, ()))
        else:
            out.append(_Root(False, d[1], d[2], d[3], d[4], d[6]))
    return out


class InstanceAnalysis(Layering, Extending):
    """Goal instances of groups of roots over one lexicon; results cached per group key on the instance."""

    def __init__(self, lexicon: Lexicon, incremental: bool = True, shortcuts: bool = True):
        self.lexicon = lexicon
        self.incremental = incremental
        """Build the tables of a subset whose latest root is a leaf from the derivations of the subset without it
        (`_extend`); False searches every table afresh (the two give the same tables)."""
        self.shortcuts = shortcuts
        """Skip the work that cannot change a table (`prefixes`: a derivation of a prefix class merged before,
        an innermost layer distributed before; `tables.Tables.get`: an unfinished table asked for again while
        nothing changed); False does it all (the same tables, with the same derivations)."""
        self.counts: Counter[str] = Counter()
        """How many tables were derived (`_extend`) and how many searched, by why (`_build`)."""
        self.constants = lexicon.constants
        self._prior = dict(lexicon.priors)
        self._hosts: dict[str, list[CompiledEntry]] = {}     # member name → entries taking it leftward
        for e in lexicon.entries:
            for name in {m.name for layer in e.left for m in layer}:
                self._hosts.setdefault(name, []).append(e)
        self.productive = self._productive()
        self._named = frozenset(p for e in lexicon.entries for a in (e.result,) + tuple(
            m for layer in e.left + e.right for m in layer) for p in a.params + e.params if p in lexicon.constants)
        self.constants = lexicon.constants | frozenset(f"#{i}" for i in range(_PLACEHOLDERS))
        self._cache: dict[tuple, InstanceInfo] = {}
        self._names = dict(lexicon.param_names)
        self._texts: dict[Atomic, str] = {}
        self._tables: dict[tuple, dict[Atomic, Cand]] = {}
        """Per subset of a group (its `tables.sub_key`), the categories its tree can be the observed part of: a
        function of those roots alone, so a group that grew by one root reuses every subset without it."""
        self._items: dict[tuple, list] = {}
        """Per (subset, name) of a final table, its derivations (`tables.Tables.items`)."""
        self._aparts: dict[tuple[Atomic, int], Atomic] = {}
        self._overs: dict[tuple[Atomic, tuple], Atomic] = {}
        self._inner_first: dict[int, tuple[tuple[int, int, Atomic], ...]] = {}
        """Per entry (by id), its leftward members (position, layer, member), innermost layer first."""
        self.below = self._below()
        """Per category name, the names that can occur in a tree of it (itself included): a root can be in
        a member's subtree only if its name is among the member's (`tables.Tables.allowed`, `_covers`)."""
        self._left_below = {id(e): frozenset().union(*(self.below.get(m.name, {m.name}) for layer in e.left
                                                      for m in layer))
                            for e in lexicon.entries if e.left and self._usable(e)}
        self._host_cache: dict[tuple[str, tuple], tuple[CompiledEntry, ...]] = {}
        self._init_layering()
        self._goal_names = tuple(g for g in lexicon.goals if self._prior.get(g, 0.0) > 0)
        self._makers: dict[str, list[CompiledEntry]] = {}
        """Per category name, the usable entries with that result (what `first` unfolds)."""
        for e in lexicon.entries:
            if self._usable(e):
                self._makers.setdefault(e.result.name, []).append(e)
        self._first = FirstActions(self._makers, self.constants)
        self._prefixes = Prefixes(self.constants, [e for es in self._makers.values() for e in es])
        self._lefts = lefts([e for es in self._makers.values() for e in es], self.constants)
        """Per usable entry (by id) that shares its leftward layers with another, what `tables.kept` needs."""
        self._dominated = dominated([e for es in self._makers.values() for e in es], self.constants)
        """The usable entries (by id) whose derivations with a frontier layer change no table (`layering.dominated`)."""

    def _shown(self, a: Atomic | str) -> str:
        """`show(a)`, cached: the analysis prints the same few categories over and over (an action without
        parameters is its text already)."""
        if type(a) is str:
            return a
        text = self._texts.get(a)
        if text is None:
            text = self._texts[a] = show(a, self.constants, self._names)
        return text

    def _action(self, a: Atomic | str) -> str:
        """A next action as reports print it: without the name of the category its entry makes (`first.action_atom`)."""
        if type(a) is str or not a.features:
            return self._shown(a)
        return self._shown(Atomic(a.name, (), a.params))

    def _lemma(self, result: Atomic, s: Subst) -> tuple[Atomic, dict[str, str], frozenset[str]]:
        """A node's table key: the lemma of its result under `s`, the lemma's renaming, its own variables."""
        names: dict[str, str] = {}
        atom = lemma(substitute(result, s), self.constants, names)
        return atom, names, frozenset(names.values())

    def _over(self, a: Atomic, names: dict[str, str], tag: tuple, own: frozenset[str]) -> Atomic:
        """`a` over a table key's variables (`_add`): its variables that the key's lemma renamed (`names`,
        whose items are `tag`) as it renamed them, every other one named within the atom (`loose`) — a
        function of `a` and `tag` alone (the names `lemma` gives the others are renamed again by `loose`),
        so cached on them."""
        hit = self._overs.get((a, tag))
        if hit is None:
            hit = self._overs[(a, tag)] = loose(lemma(a, self.constants, dict(names)), own)
        return hit

    def _add(self, out: dict[Atomic, Cand], key: tuple[Atomic, dict[str, str], frozenset[str]],
             missing: list[Atomic | str] | None, nxt: set[Atomic | str]) -> bool:
        """Merge the table entry of a node into `out` (`merge`) under its key (`_lemma`): what it lacks and may
        do next over the lemma's variables; any other variable is one nothing binds, so it is named within
        its own atom (`loose`): ``move(?f:0, ?f:1)`` once, not once per variable of every part that says it.
        True when `out` changed. `missing` is None when the caller found it longer than the remainder kept
        (`merge` keeps the shorter, so it is not built)."""
        atom, names, own = key
        over = self._over
        tag = tuple(names.items())
        follow = frozenset(a if type(a) is str else over(a, names, tag, own) for a in nxt)
        old = out.get(atom)
        if old is not None and (missing is None or len(old.missing) < len(missing)):
            if follow <= old.next:
                return False
            out[atom] = Cand(old.missing, old.next | follow)
            return True
        return merge(out, atom, Cand(tuple(a if type(a) is str else over(a, names, tag, own)
                                             for a in missing), follow))

    def consumable(self, name: str) -> bool:
        """True when some entry takes a complete category of this name as a leftward argument."""
        return name in self._hosts

    def _productive(self) -> frozenset[str]:
        """Category names some finite tree of entries derives (a member nothing derives blocks its entry)."""
        out: set[str] = set()
        changed = True
        while changed:
            changed = False
            for e in self.lexicon.entries:
                if e.result.name not in out and all(m.name in out for layer in e.left + e.right for m in layer):
                    out.add(e.result.name)
                    changed = True
        return frozenset(out)

    def _below(self) -> dict[str, frozenset[str]]:
        """Per category name, itself and every name a tree of it can hold (the members of its usable entries,
        transitively)."""
        direct: dict[str, set[str]] = {}
        for e in self.lexicon.entries:
            if self._usable(e):
                direct.setdefault(e.result.name, set()).update(m.name for layer in e.left + e.right for m in layer)
        names = set(direct) | {m for v in direct.values() for m in v}
        graph = {n: direct.get(n, set()) for n in names}
        out: dict[str, frozenset[str]] = {}
        for n in names:
            seen, todo = {n}, [n]
            while todo:
                for m in graph[todo.pop()]:
                    if m not in seen:
                        seen.add(m)
                        todo.append(m)
            out[n] = frozenset(seen)
        return out

    def _usable(self, e: CompiledEntry) -> bool:
        return all(m.name in self.productive for layer in e.left + e.right for m in layer)

    def first(self, cat: Atomic) -> frozenset[Atomic | str]:
        """Actions that can be the first observation of `cat`, over `cat`'s own variables (any other variable,
        ``?f:name``, is one nothing binds): `first.FirstActions`."""
        return self._first.of(cat)

    # ----------------------------------------------------------------------------------------- groups

    def analyze(self, key: tuple) -> InstanceInfo:
        """The goal instances the group with this `keys.group_key` can still become (cached). Objects the lexicon
        does not name are only compared for equality, so the analysis is done once per pattern of objects
        (each renamed ``#k`` in order of appearance, the results renamed back)."""
        canonical, names = self._canonical(key)
        info = self._cache.get(canonical)
        if info is None:
            with cyclic_gc_paused():        # many objects kept (tables, derivations), no cycles: dsl.core.gcpause
                info = self._analyze(canonical)
            self._cache[canonical] = info
        if not names:
            return info
        back = dict(names)
        rename = lambda text: _PLACEHOLDER.sub(lambda m: back[m.group(0)], text)   # noqa: E731
        return InstanceInfo(info.weight, tuple(Label(rename(l.goal), l.prior, tuple(map(rename, l.missing)),
                                                     tuple(sorted(map(rename, l.next)))) for l in info.pending),
                            info.complete_goal,
                            frozenset((a, tuple(back.get(p, p) for p in ps), made) for a, ps, made in info.follow))

    def _canonical(self, key: tuple) -> tuple[tuple, tuple[tuple[str, str], ...]]:
        names: dict[str, str] = {}

        def atom(a: Atomic) -> Atomic:
            if not a.params:
                return a
            out = []
            for p in a.params:
                if p in self.constants and p not in self._named:
                    p = names.setdefault(p, f"#{len(names)}")
                out.append(p)
            return Atomic(a.name, a.features, tuple(out))

        canonical = []
        for d in key:
            if d[0] == 0:
                canonical.append((0, atom(d[1])) + d[2:])
            else:
                canonical.append((1, atom(d[1])) + d[2:6] + (tuple(tuple(atom(m) for m in layer) for layer in d[6]),))
        if len(names) > _PLACEHOLDERS:
            return key, ()
        return tuple(canonical), tuple((v, k) for k, v in names.items())

    def _analyze(self, key: tuple) -> InstanceInfo:
        roots = _roots_of(key)
        if len(roots) > MAX_INSTANCE_ROOTS:
            raise LimitExceeded(f"a goal instance with {len(roots)} separate parts: more than MAX_INSTANCE_ROOTS = "
                                f"{MAX_INSTANCE_ROOTS}")
        full = (1 << len(roots)) - 1
        built = Tables(self._build, self._tables, self.below, roots, key, self._items, self.shortcuts)
        weight = 0.0
        own = len(roots) == 1 and roots[0].complete and self.lexicon.is_goal(roots[0].category.name)
        if own:
            weight += self._prior.get(roots[0].category.name, 0.0)
        goals: dict[Atomic, Cand] = {}
        for name in self._goal_names:
            if built.allowed(name) == full:
                goals.update(built.get(full, name))
        follow = frozenset((a[:-2], (), None) if type(a) is str else       # "NAME()": no parameters
                           (a.name, a.params, a.features[0] if a.features else None)
                           for cand in goals.values() for a in cand.next)
        labels = sorted(Label(show(atom, self.constants, self._names), self._prior[atom.name],
                              tuple(self._shown(a) for a in cand.missing),
                              tuple(sorted({self._action(a) for a in cand.next})))
                        for atom, cand in most_general(goals, self.constants).items())
        for label in labels:                # by goal: a function of the tables' contents, not of their order
            weight += label.prior
        return InstanceInfo(weight, tuple(labels), own, follow)

    def _build(self, roots: list[_Root], mask: int, name: str, built: "Tables", out: dict[Atomic, Cand],
               records: list) -> bool:
        """One round of the categories named `name` whose tree has exactly the roots of `mask` as its observed
        part and something to come, merged into `out`; True when `out` changed. Each derivation is kept in
        `records` (`frontier`).

        When one of the subset's roots is complete and ends after everything else in it ends (a leaf of
        the latest observation, or what the latest observation completed: `tables.Tables.latest`; and the
        analysis is `incremental`), the table is built from the derivations of the subset without it
        (`_extend`); otherwise, or when those are not kept, it is searched for (`_search`)."""
        if not self.incremental or not mask & (mask - 1):
            self.counts["searched: one root" if mask & (mask - 1) == 0 else "searched: switched off"] += 1
        else:
            h = built.latest(mask)
            if h < 0:
                self.counts["searched: no latest complete root"] += 1
            else:
                done = self._extend(roots, mask, h, name, built, out, records)
                if done is not None:
                    self.counts["derived: a leaf" if roots[h].lo == roots[h].hi else "derived: a larger root"] += 1
                    return done
                self.counts["searched: the subset without it not analysed"] += 1
        return self._search(roots, mask, name, built, out, records)

    def _search(self, roots: list[_Root], mask: int, name: str, built: "Tables", out: dict[Atomic, Cand],
                records: list) -> bool:
        """`_build` by search. Demand-driven (top-down, as a chart parser's prediction step): only the entries
        with result `name` are tried, and the tables of the subsets their members ask for — each for the one
        category name the member needs — are built on demand (`tables.Tables.get`). A unary chain (a future
        node whose one observed member is the whole mask) asks for another name at the same mask;
        `tables.Tables.get` iterates such cycles to their least fixpoint. A table searched before is searched
        semi-naively: only the derivations that read an entry written since that round began
        (`tables.Tables.fresh`; the others are that round's)."""
        changed = False
        last = getattr(out, "last", None) if self.shortcuts else None
        built.delta = None if last is None else last[0]
        start = built._writes.count
        for i in range(len(roots)):
            if mask >> i & 1 and not roots[i].complete and roots[i].category.name == name:
                changed |= self._as_waiting_top(roots, i, mask & ~(1 << i), built, out, records)
        shared_ways = built.shared
        for inner, hosts in self._hosts_named(name, built.names(mask), built.kinds(mask)):
            for e in hosts:
                if shared_ways.get((mask, inner, True)) == [] and shared_ways.get((mask, inner, False)) == []:
                    break                   # no way to fill their common innermost layer: none of them fits
                changed |= self._as_future_node(roots, e, mask, built, out, records)
        if last is not None:
            built.delta = last[0]
            records[:0] = [item for item in last[1] if not built.fresh(item.parts)]
        if hasattr(out, "last"):
            out.last = ((start, built.finals), records)
        return changed

    def _hosts_named(self, name: str, names: frozenset[str], kinds: tuple[tuple[str, bool], ...]
                     ) -> tuple[tuple[int, tuple[CompiledEntry, ...]], ...]:
        """Usable entries with result `name` and leftward members whose trees can hold roots of every one of
        `names` (a future node of any other entry cannot have those roots as its observed part), and whose
        layers roots of these `kinds` can fit (`_may_layer`), by their innermost layer (`prefixes.shared`:
        (its number, the entries)); cached per name and kinds."""
        hit = self._host_cache.get((name, kinds))
        if hit is None:
            by_inner: dict[int, list[CompiledEntry]] = {}
            for e in self._makers.get(name, ()):
                if id(e) in self._left_below and names <= self._left_below[id(e)] and self._may_layer(e, kinds):
                    by_inner.setdefault(self._prefixes.innermost(e)[0], []).append(e)
            hit = self._host_cache[(name, kinds)] = tuple((k, tuple(v)) for k, v in by_inner.items())
        return hit

    def _as_waiting_top(self, roots: list[_Root], w: int, rest: int, built: "Tables",
                        out: dict[Atomic, Cand], records: list) -> bool:
        """The waiting root `w` as the top: its current layer's members take the other roots as future
        subtrees that start after its bound; its later layers are all to come. Each derivation is kept in
        `records` (a `frontier.WaitItem`)."""
        top = roots[w]
        current = top.layers[0]
        if not all(m.name in self.productive for layer in top.layers for m in layer):
            return False
        changed = False
        stale = built.delta is not None
        for parts, s, _ in self._distribute(roots, current, rest, {}, built, False, top.bound,
                                            self._covers(current), stale=2 * stale):
            if stale and not built.fresh(parts):
                continue
            records.append(_new(WaitItem, (w, parts)))
            changed |= self._emit_wait(top, parts, s, out)
        return changed

    def _emit_wait(self, top: _Root, parts, s: Subst, out: dict[Atomic, Cand]) -> bool:
        """Merge one derivation with the waiting root `top` as the top into `out` (`_add`)."""
        missing: list[Atomic] = []
        nxt: set[Atomic] = set()
        for m, part in zip(top.layers[0], parts):
            if part is None:
                g = substitute(m, s)
                missing.append(g)
                nxt |= self.first(g)
            else:
                missing.extend(used(part[1].missing, part[3], s, self._aparts))
                nxt.update(used(part[1].next, part[3], s, self._aparts))
        missing.extend(substitute(m, s) for layer in top.layers[1:] for m in layer)
        return self._add(out, self._lemma(top.category, s), missing, nxt)

    def _as_future_node(self, roots: list[_Root], e: CompiledEntry, mask: int,
                        built: "Tables", out: dict[Atomic, Cand], records: list) -> bool:
        """A future node of entry `e` whose leftward members take the roots of `mask` (see the module
        docstring for the layers); returns True when `out` changed. Each derivation is kept in `records` (a
        `frontier.NodeItem`)."""
        changed = False
        stale = built.delta is not None
        left = self._lefts.get(id(e)) if self.shortcuts else None
        ways = None if left is None else kept(built, mask, left)     # another entry's with the same layers
        if ways is None:
            ways = self._layered(roots, e, mask, built, stale)
            if left is not None:
                ways = recorded(built, mask, left, ways)
        for parts, s, mixed, future in ways:
            if stale and not built.fresh(parts):
                continue
            records.append(_new(NodeItem, (e, parts, mixed, future)))
            changed |= self._emit_node(e, parts, s, mixed, future, out)
        return changed

    def _node_facts(self, e: CompiledEntry) -> tuple[tuple[tuple[int, int, Atomic], ...], int, tuple[int, ...]]:
        """Per entry (cached): its leftward members (flat index, layer, member), innermost layer first; the
        anchor and the rightward members' count; `frontier.layer_starts`."""
        hit = self._inner_first.get(id(e))
        if hit is None:
            flat = [(li, m) for li, layer in enumerate(e.left) for m in layer]
            order = tuple((k, li, m) for li in range(len(e.left) - 1, -1, -1) for k, (lj, m) in enumerate(flat)
                          if lj == li)
            hit = self._inner_first[id(e)] = (order, 1 + sum(len(layer) for layer in e.right), layer_starts(e))
        return hit

    def _emit_node(self, e: CompiledEntry, parts, s: Subst, mixed: int | None, future: int | None,
                   out: dict[Atomic, Cand], noted: tuple | None = None) -> bool:
        """Merge one derivation of a future node of `e` into `out` (`_add`): its remainder is built only when it
        is no longer than the one `out` keeps for the same category (its length is known from the parts).
        A derivation of the same prefix class, filled alike, merged into `out` before gives the category and
        the next actions, and the remainder's head (`prefixes`): then nothing is computed unless the tail makes
        the remainder no longer than the one kept (`noted`: what `prefixes.merged_before` said, when the caller
        asked it)."""
        order, tail, starts = self._node_facts(e)
        memo = None
        if self.shortcuts:
            if (mixed is not None or future is not None) and id(e) in self._dominated:
                return False
            skip, memo, seen = noted or merged_before(self._prefixes, e, parts, mixed, future, out, starts, tail)
            if skip:
                return False
        key = self._lemma(e.result, s)
        old = out.get(key[0])
        if old is not None:
            size = tail + sum(1 if p is None else len(p[1].missing) if p[0] == "part" else 0 for p in parts)
            build = size <= len(old.missing)
        else:
            build = True
        missing: list[Atomic] | None = [] if build else None
        nxt: set[Atomic] = set()
        for k, li, m in order:                                 # innermost (earliest) layer first
            part = parts[k]
            if part is None:
                if li == mixed or (mixed is None and li == future):
                    g = substitute(m, s)
                    nxt |= self.first(g)
                    if build:
                        missing.append(g)
                elif build:
                    missing.append(substitute(m, s))
            elif part[0] == "part":
                if build:
                    missing.extend(used(part[1].missing, part[3], s, self._aparts))
                nxt.update(used(part[1].next, part[3], s, self._aparts))
        if mixed is None and future is None:
            nxt.add(action_atom(e, s))
        if build:
            missing.append(action_atom(e, s, False))
            missing.extend(substitute(m, s) for layer in e.right for m in layer)
        changed = self._add(out, key, missing, nxt)
        if memo is not None:
            front = mixed if mixed is not None else future
            head = sum(1 if p is None else len(p[1].missing) if p[0] == "part" else 0 for p in parts[starts[front]:])
            memo[seen] = (key[0], head, parts)
        return changed

    def _distribute(self, roots: list[_Root], members: tuple[Atomic, ...], mask: int, subst: Subst,
                    built: "Tables", direct: bool, after: int | None, covers: tuple[frozenset[str], ...],
                    partial: bool = False, tag: int = 0, only_roots: bool = False, k: int = 0, stale: int = 0):
        """Every way to give the roots of `mask` to `members[k:]`: each member open (None), a complete root
        (``("root", i)``, when `direct`) or a subset's future subtree (a `frontier.Part`, its variables renamed
        apart by `position`) — all of `mask`
        used, or with `partial` any part of it; with `only_roots`, every member a complete root. With
        `after`, observed content must start after it. Yields
        (parts, substitution, the roots left). A subset's table is asked for only when the subset can be in
        the member's subtree and (unless `partial`) the rest of `mask` can still go to the other members
        (`covers`, the members' `_covers`). `tag` numbers the members apart from those of other calls for the
        same node (`apart`). `stale`: the round is semi-naive (`tables.Tables.fresh`) and no part so far reads
        a fresh entry (1; 0 otherwise) — and no table is read after these members (2: then at the last member
        only the fresh entries are tried, any other derivation is the round before's)."""
        if k == len(members):
            if mask == 0 or partial:
                yield [], subst, mask
            return
        if mask and not partial and mask & ~built.holding(covers[k]):
            return
        m, after_k = members[k], k + 1
        # a root of `mask` that no later member can take must go to this one (unless `partial`)
        later = 0 if partial else mask & ~built.holding(covers[after_k])
        only_fresh = stale == 2 and after_k == len(members)
        if only_fresh:              # only a fresh table entry here makes a derivation that is not that round's
            built.pruned += 1
        if m.name in self.productive and not only_roots and not later and not only_fresh:
            for parts, s, left in self._distribute(roots, members, mask, subst, built, direct, after, covers,
                                                   partial, tag, False, after_k, stale):
                yield [None] + parts, s, left
        if direct and not only_fresh:
            for i in range(len(roots)):
                if mask >> i & 1 and roots[i].complete and roots[i].category.name == m.name and \
                        not later & ~(1 << i) and (after is None or roots[i].lo > after):
                    s = unify(m, roots[i].category, subst, self.constants)
                    if s is not None:
                        for parts, s2, left in self._distribute(roots, members, mask & ~(1 << i), s, built, direct,
                                                                after, covers, partial, tag, only_roots, after_k,
                                                                stale):
                            yield [("root", i)] + parts, s2, left
        if only_roots:
            return
        # the subsets this member's subtree may take, in decreasing order of their masks: within the roots its
        # trees can hold (`allowed`), starting after `after` (roots are in order of their start, so a subset
        # starts after it when all its roots do), and — unless `partial` — holding every root of `mask` that no
        # later member can take (`forced`: left to them, it would be used by none)
        free = mask & built.allowed(m.name)
        forced = later
        if after is not None:
            free &= built.starting_after(after)
        if forced & ~free:
            return
        free &= ~forced
        position = tag + len(members) - k
        t = free
        while True:
            sub = forced | t
            if not sub:
                break
            left = mask & ~sub
            lo = roots[(sub & -sub).bit_length() - 1].lo          # roots are in order of their start
            table = built.get(sub, m.name)
            for atom, cand in list(table.items()):
                still = stale and (0 if built.entry_fresh(table, atom) else stale)
                if still and only_fresh:
                    continue
                renamed = self._aparts.get((atom, position))
                if renamed is None:
                    renamed = self._aparts[(atom, position)] = apart(atom, position)
                s = unify(m, renamed, subst, self.constants)
                if s is not None:
                    for parts, s2, rest_left in self._distribute(roots, members, left, s, built, direct, after,
                                                                 covers, partial, tag, False, after_k, still):
                        yield [Part("part", cand, lo, position, atom, sub)] + parts, s2, rest_left
            if not t:
                break
            t = (t - 1) & free

    def _layered(self, roots: list[_Root], e: CompiledEntry, mask: int, built: "Tables", stale: bool = False):
        """Every way to give the roots of `mask` to the leftward members of a future node of `e`, layer by
        layer from the innermost (earliest): some layers of complete roots only, each starting after the one
        before ends, then at most one mixed layer, then layers all to come (see the module docstring) —
        pruned as it goes. Yields (parts in the members' order, outermost layer first, substitution, the
        mixed layer, the innermost layer to come), each layer index None when there is none. `stale`: the
        round is semi-naive (`_distribute`)."""
        if not self._may_layer(e, built.kinds(mask)):
            return
        layers = e.left
        starts = []
        count = 0
        for layer in layers:
            starts.append(count)
            count += len(layer)
        inner_covers, inner_productive, layer_covers = self._layer_facts(e)

        def go(li: int, mask: int, subst: Subst, phase: str, previous_hi: int | None, acc: tuple,
               mixed: int | None, future: int | None):
            if li < 0:
                if mask == 0:
                    yield [p for layer_parts in reversed(acc) for p in layer_parts], subst, mixed, future
                return
            if phase != "observed":                 # after a mixed or a future layer: only layers to come
                if mask or not inner_productive[li]:
                    return
                rest = tuple([None] * len(layers[j]) for j in range(li, -1, -1))
                yield ([p for layer_parts in reversed(acc + rest) for p in layer_parts], subst, mixed,
                       li if future is None else future)
                return
            if mask & ~built.holding(inner_covers[li]):
                return
            members = layers[li]
            covers = layer_covers[li]
            tag = count - starts[li] - len(members)
            # a layer of complete roots only may leave roots to the layers inside it; a mixed or a future
            # layer may not (every layer after it is to come): so only the former is distributed partially
            # (without asking for any subset's table), the others with all of `mask` used
            inner = li == innermost and many and self.shortcuts
            for parts, s, left in shared(built, (mask, inner_id, True), inner, self._distribute(
                    roots, members, mask, subst, built, True, previous_hi, covers, True, tag, True)):
                yield from go(li - 1, left, s, "observed", max(roots[p[1]].hi for p in parts), acc + (parts,),
                              mixed, future)
            if mask & ~built.holding(covers[0]):    # a mixed or future layer uses all of `mask`
                return
            for parts, s, left in shared(built, (mask, inner_id, False), inner, self._distribute(
                    roots, members, mask, subst, built, True, previous_hi, covers, False, tag, stale=2 * stale)):
                if all(p is None for p in parts):
                    yield from go(li - 1, left, s, "future", previous_hi, acc + (parts,), mixed, li)
                elif any(p is None or p[0] != "root" for p in parts):
                    yield from go(li - 1, left, s, "mixed", previous_hi, acc + (parts,), li, future)

        innermost = len(layers) - 1
        inner_id, many = self._prefixes.innermost(e)
        try:
            yield from go(innermost, mask, {}, "observed", None, (), None, None)
        finally:        # `go` holds itself through its closure cell: a cycle (with the tables and roots its
            go = None   # cells hold) only the cyclic collector would free; emptying the cell frees it now
