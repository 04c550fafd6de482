"""Two necessary conditions of the instance analysis's distribution (`instances.InstanceAnalysis._distribute`,
`_layered`; docs/recognition.md "The exact semantics"): the names of the roots the members from a position on
can take (`_covers`), and whether roots of given kinds can fit an entry's leftward layers at all
(`_may_layer`) — both prune without changing what is computed (`tests/test_recognize_analysis.py`)."""
from __future__ import annotations

from dsl.core import Atomic
from dsl.recognize.lexicon import CompiledEntry


class Layering:
    """A part of `instances.InstanceAnalysis` (which reads `below` and `productive` for it, and calls
    `_init_layering`). Both conditions are functions of the names of an entry's leftward members alone, layer
    by layer — its *shape* — so they are computed once per shape (Minecraft-Player: 3,020 entries with leftward
    layers, 54 shapes; UM-Translog: 478, 241) and cached per entry on top (`_layered` asks at every call)."""

    def _init_layering(self) -> None:
        self._cover_cache: dict[tuple[Atomic, ...], tuple[frozenset[str], ...]] = {}
        """Per tuple of members, `_covers`."""
        self._layer_cache: dict[int, tuple] = {}
        """Per entry (by id), `_layer_facts`."""
        self._layer_fit: dict[tuple[int, tuple[tuple[str, bool], ...]], bool] = {}
        """Per entry (by id) and kinds of roots, `_may_layer`."""
        self._shapes: dict[int, int] = {}
        """Per entry (by id), the number of its shape (`_shape`)."""
        self._shape_ids: dict[tuple[tuple[str, ...], ...], int] = {}
        self._shape_facts: dict[int, tuple] = {}
        self._shape_fit: dict[tuple[int, tuple[tuple[str, bool], ...]], bool] = {}

    def _shape(self, e: CompiledEntry) -> int:
        """A number for the names of `e`'s leftward members, layer by layer in order (cached per entry)."""
        hit = self._shapes.get(id(e))
        if hit is None:
            names = tuple(tuple(m.name for m in layer) for layer in e.left)
            hit = self._shapes[id(e)] = self._shape_ids.setdefault(names, len(self._shape_ids))
        return hit

    def _covers(self, members: tuple[Atomic, ...]) -> tuple[frozenset[str], ...]:
        """Per position k of `members` (and one past the last: empty), the names of the roots some member
        from k on can take, directly or in its subtree (`below`): `_distribute` cannot use all of a mask whose
        first root's name is not among them — a necessary condition only, which prunes without changing what
        it yields. Cached per members."""
        hit = self._cover_cache.get(members)
        if hit is None:
            out = [frozenset()]
            for m in reversed(members):
                out.append(out[-1] | {m.name} | self.below.get(m.name, frozenset()))
            hit = self._cover_cache[members] = tuple(reversed(out))
        return hit

    def _may_layer(self, e: CompiledEntry, kinds: tuple[tuple[str, bool], ...]) -> bool:
        """False when `_layered` can yield nothing for roots of these kinds (name, complete), in order of their
        start: its layers of complete roots only have every member a root of the member's name, and each
        ends before the next starts, so they take consecutive runs of the roots from the first, as many as
        they have members; the roots after them all go to the one mixed layer that follows, in the trees of
        its members (`_covers`), or there are none. A necessary condition only (objects, indices and the
        layers to come are not looked at), cached per entry and kinds, and per shape and kinds."""
        at = (id(e), kinds)
        hit = self._layer_fit.get(at)
        if hit is None:
            hit = self._layer_fit[at] = self._shape_fits(e, kinds)
        return hit

    def _shape_fits(self, e: CompiledEntry, kinds: tuple[tuple[str, bool], ...]) -> bool:
        at = (self._shape(e), kinds)
        hit = self._shape_fit.get(at)
        if hit is None:
            hit = False
            covers = self._layer_facts(e)[2]
            start = 0
            for li in range(len(e.left) - 1, -1, -1):       # innermost (earliest) layer first
                if all(k in covers[li][0] for k, _ in kinds[start:]):
                    hit = True                              # the rest in this layer, as its mixed layer
                    break
                members = e.left[li]
                run = kinds[start:start + len(members)]
                if len(run) < len(members) or not all(c for _, c in run) or \
                        sorted(k for k, _ in run) != sorted(m.name for m in members):
                    break
                start += len(members)
            # (every layer observed needs no case of its own: the outermost layer's run passed the check above)
            self._shape_fit[at] = hit
        return hit

    def _layer_facts(self, e: CompiledEntry) -> tuple[tuple[frozenset[str], ...], tuple[bool, ...],
                                                       tuple[tuple[frozenset[str], ...], ...]]:
        """Per leftward layer li of `e` (innermost last): the names the members of layers 0…li can take
        (`_covers` of them all), whether all those members are productive, and the layer's own `_covers`
        (cached per entry and per shape: `_layered` asks at every layer of every distribution)."""
        hit = self._layer_cache.get(id(e))
        if hit is None:
            hit = self._layer_cache[id(e)] = self._facts_of(e)
        return hit

    def _facts_of(self, e: CompiledEntry) -> tuple:
        hit = self._shape_facts.get(self._shape(e))
        if hit is None:
            inner, productive, own = [], [], []
            names: frozenset[str] = frozenset()
            usable = True
            for layer in e.left:
                covers = self._covers(tuple(layer))
                names |= covers[0]
                usable = usable and all(m.name in self.productive for m in layer)
                inner.append(names)
                productive.append(usable)
                own.append(covers)
            hit = self._shape_facts[self._shape(e)] = (tuple(inner), tuple(productive), tuple(own))
        return hit


def dominated(entries, constants: frozenset[str] = frozenset()) -> frozenset[int]:
    """The entries (by id) of `entries` (the usable ones) that another of them dominates: the same result and
    leftward layers up to the names of their variables, fewer rightward members. A derivation of a future node
    of either with a frontier layer (a mixed layer or a layer to come: `prefixes`) gives its table the same
    category and next actions — the anchor is not next, and the table names the variables after the category's
    (`instances.InstanceAnalysis._add`) — and a remainder that differs only after the anchor; the dominating
    entry's is shorter (`cands.merge` keeps it) and is derived from the same parts (what finds a derivation reads
    of an entry is its leftward layers, and unification does not look at the names of variables: `tables.kept`).
    So such a derivation of a dominated entry changes nothing once the other's is merged, in whichever order
    (`instances.InstanceAnalysis._emit_node` does not merge it). Minecraft-Regular's ``buildhouse``: 743 of the
    1,147 entries with leftward layers.

    >>> from dsl.core import Atomic
    >>> from dsl.recognize.lexicon import CompiledEntry
    >>> A, B, C = (lambda *p: Atomic("A", params=p)), (lambda *p: Atomic("B", params=p)), Atomic("C")
    >>> short = CompiledEntry("a", ("x",), ((B("x"),),), (), A("x"), None)
    >>> long = CompiledEntry("c", ("y",), ((B("y"),),), ((C,),), A("y"), None)
    >>> other = CompiledEntry("c", ("y",), ((B("y"),),), ((C,),), A("z"), None)
    >>> dominated([short, long, other]) == {id(long)}
    True
    """
    def form(e: CompiledEntry) -> tuple:
        names: dict[str, int] = {}
        return tuple(tuple((m.name, m.features, tuple(p if p in constants else names.setdefault(p, len(names))
                                                      for p in m.params)) for m in layer)
                     for layer in ((e.result,),) + e.left)

    fewest: dict[tuple, int] = {}
    kept = []
    for e in entries:
        if e.left:
            n, k = sum(len(layer) for layer in e.right), form(e)
            fewest[k] = min(n, fewest.get(k, n))
            kept.append((e, n, k))
    return frozenset(id(e) for e, n, k in kept if n > fewest[k])


def lefts(entries, constants: frozenset[str]) -> dict[int, tuple[int, int, tuple[str, ...]]]:
    """Per entry of `entries` (by id) whose leftward layers are another's up to the names of their variables:
    a number for its layers as atoms (variables included), one for them up to the names of their variables,
    and its layers' variables in order of first appearance (outermost layer first) — what
    `instances.InstanceAnalysis._layered` reads of an entry, for `tables.kept`. Minecraft-Regular: 1,147
    entries with leftward layers, 491 of them distinct as atoms, 173 up to the names of their variables.

    >>> from dsl.core import Atomic
    >>> from dsl.recognize.lexicon import CompiledEntry
    >>> B = lambda *p: Atomic("B", params=p)
    >>> e1, e2, e3 = (CompiledEntry("a", p, ((B(*p),),), (), Atomic("A"), None) for p in (("x",), ("y",), ("x", "y")))
    >>> found = lefts([e1, e2, e3], frozenset())
    >>> found[id(e1)], found[id(e2)], id(e3) in found
    ((0, 0, ('x',)), (1, 0, ('y',)), False)
    """
    exact: dict[tuple, int] = {}
    classes: dict[tuple, int] = {}
    out: dict[int, tuple[int, int, tuple[str, ...]]] = {}
    members: dict[int, int] = {}
    for e in entries:
        if not e.left:
            continue
        names: dict[str, int] = {}
        form = tuple(tuple((m.name, m.features, tuple(p if p in constants else names.setdefault(p, len(names))
                                                      for p in m.params)) for m in layer) for layer in e.left)
        cls = classes.setdefault(form, len(classes))
        members[cls] = members.get(cls, 0) + 1
        out[id(e)] = (exact.setdefault(e.left, len(exact)), cls, tuple(names))
    return {k: v for k, v in out.items() if members[v[1]] > 1}
