"""Entries that share their innermost leftward layers (`Prefixes`): when two derivations of the instance analysis
give a table the same category and next actions, and remainders that differ only in their tails.

A derivation of a future node of entry ``e`` (`frontier.NodeItem`) whose *frontier layer* F is its mixed layer,
or, when it has none, its first layer to come, gives its table (`instances.InstanceAnalysis._emit_node`):

- the category: ``e``'s result under the substitution, which unifies the members of F and of the layers inside
  it with what fills them (every layer outside F is to come: nothing fills it);
- the next actions: the first actions of F's open members and the next actions of its parts (the anchor only
  when every layer is observed, and then there is no F);
- the remainder: what F and the layers inside it lack, then the *tail* — the members of the layers outside
  F (innermost first), the anchor, the rightward members — whose length is the entry's own.

So two entries whose result and layers from the innermost out to F are equal up to the names of their
variables (one *prefix class*), filled alike, give the same category and the same next actions (every step is
the same up to those names, and the table names its variables after the category's), and remainders of the
same head. A table keeps per category the shortest remainder and the union of the next actions
(`cands.merge`): once one derivation of a class and filling is merged, another adds nothing when its
remainder is longer than the one the table keeps for that category, and is not built (what was merged is
kept with the table). Exact: what is merged is unchanged, only the work of finding that it changes nothing
is skipped. Minecraft-Player's 3,096
entries of ``buildhouse`` (the lexicon derived from its methods) are a few classes: 2,730 begin with
``buildwall``, and a table of one root inside a wall had 2,730 derivations to build, each emitted in full.
"""
from __future__ import annotations

from functools import partial

from dsl.core import Atomic
from dsl.recognize.lexicon import CompiledEntry
from dsl.recognize.tables import settled


class Prefixes:
    """The prefix class of an entry at each of its leftward layers, numbered as they are first met, and how many
    of the lexicon's `entries` share it (the work is kept only where some share it); cached per entry and
    layer for the lexicon's life."""

    def __init__(self, constants: frozenset[str], entries=()):
        self.constants = constants
        self._ids: dict[tuple, int] = {}
        self._of: dict[tuple[int, int], tuple[int, int, bool]] = {}
        self._layers: dict[tuple[Atomic, ...], int] = {}
        self._innermost: dict[int, tuple[int, bool]] = {}
        self._members: dict[int, int] = {}
        self._begun: dict[int, int] = {}
        self._classes: dict[tuple[int, int], int] = {}
        """Per (entry by id, layer), its class, as counting the members found it (`of` needs it again)."""
        for e in entries:
            for layer in range(len(e.left)):
                cid = self._classes[(id(e), layer)] = self._class(e, layer)
                self._members[cid] = self._members.get(cid, 0) + 1
            if e.left:
                k = self._layers.setdefault(e.left[-1], len(self._layers))
                self._begun[k] = self._begun.get(k, 0) + 1

    def innermost(self, e: CompiledEntry) -> tuple[int, bool]:
        """A number for `e`'s innermost leftward layer (entries whose innermost layers are equal have equal
        numbers), and whether another of `entries` begins with it too (cached per entry)."""
        hit = self._innermost.get(id(e))
        if hit is None:
            k = self._layers.setdefault(e.left[-1], len(self._layers))
            hit = self._innermost[id(e)] = (k, self._begun.get(k, 0) > 1)
        return hit

    def _class(self, e: CompiledEntry, layer: int) -> int:
        names: dict[str, int] = {}

        def canonical(a: Atomic) -> tuple:
            return a.name, a.features, tuple(p if p in self.constants else names.setdefault(p, len(names))
                                             for p in a.params)

        form = (canonical(e.result),) + tuple(tuple(canonical(m) for m in e.left[li])
                                              for li in range(len(e.left) - 1, layer - 1, -1))
        return self._ids.setdefault(form, len(self._ids))

    def of(self, e: CompiledEntry, layer: int) -> tuple[int, int, bool]:
        """(the class of `e`'s result and leftward layers from the innermost out to `layer` (outermost 0), up to
        the names of their variables; how many members the layers outside `layer` have; whether another of
        `entries` is of that class too).

        >>> from dsl.recognize.lexicon import CompiledEntry
        >>> A, B, C = (lambda *p: Atomic("A", params=p)), (lambda *p: Atomic("B", params=p)), Atomic("C")
        >>> e1 = CompiledEntry("a", ("x",), ((C,), (B("x"),)), (), A("x"), None)
        >>> e2 = CompiledEntry("a", ("y",), ((B("y"), C), (B("y"),)), (), A("y"), None)
        >>> p = Prefixes(frozenset(), (e1, e2))
        >>> p.of(e1, 1)[0] == p.of(e2, 1)[0], p.of(e1, 1)[1:], p.of(e2, 1)[1:]    # one class at the innermost layer
        (True, (1, True), (2, True))
        >>> p.of(e1, 0)[0] == p.of(e2, 0)[0], p.of(e2, 0)[1:]                  # not out to the outermost
        (False, (0, False))
        """
        at = (id(e), layer)
        hit = self._of.get(at)
        if hit is None:
            cid = self._classes.get(at)
            if cid is None:
                cid = self._class(e, layer)
            hit = self._of[at] = (cid, sum(len(e.left[li]) for li in range(layer)), self._members.get(cid, 0) > 1)
        return hit


def merged_before(prefixes: Prefixes, e: CompiledEntry, parts, mixed: int | None, future: int | None,
                  out: dict, starts: tuple[int, ...], tail: int) -> tuple[bool, dict | None, tuple]:
    """Whether a derivation of a future node of `e` (`parts`, its mixed and first future layers) adds nothing
    to the table `out` because one of its prefix class, filled alike, was merged into it before and this
    one's remainder would be longer than the one kept (`instances.InstanceAnalysis._emit_node`); else the
    table's record of merged classes to note it in once merged (None when there is nothing to note: no
    frontier layer, or no other entry of its class) and its key there. The class and the filling fix the
    unification of the layers up to the frontier (every layer outside it is open), so a derivation found to
    add nothing needs no unification either (`frontier.Extending._extend`)."""
    front = mixed if mixed is not None else future
    memo = None if front is None else getattr(out, "emitted", None)
    if memo is None:
        return False, None, ()
    hit = prefixes._of.get((id(e), front))
    cid, outer, many = prefixes.of(e, front) if hit is None else hit
    if not many:                    # no other entry of its class: nothing to skip
        return False, None, ()
    seen = (cid, mixed is None) + filling(parts[starts[front]:])
    hit = memo.get(seen)
    if hit is None:
        return False, memo, seen
    return hit[1] + outer + tail > len(out[hit[0]].missing), None, seen


def filling(parts) -> tuple:
    """What fills a derivation's members, as a key (a part by its subset, position and the identity of its
    table entry, which the caller keeps alive while the key is kept)."""
    return tuple([p if p is None or p[0] == "root" else (p.sub, p.position, id(p.atom), id(p.cand)) for p in parts])


def shared(built, key: tuple, innermost: bool, ways):
    """The ways (`ways`, a generator of `instances.InstanceAnalysis._distribute`) to fill an entry's innermost
    leftward layer with roots of one group, kept on the group's tables (`tables.Tables.shared`) per (mask,
    layer, kind of distribution) for every other entry whose innermost layer is the same: with nothing bound
    yet and nothing before it, they depend on the layer's members and the roots alone — when every table they
    read was final (`tables.Tables.unfinished`: a table still being built may grow, so ways that read one are
    found again), and none was left out by a semi-naive round (`tables.Tables.pruned`). Other layers' ways
    (`innermost` False) are `ways` itself."""
    if not innermost:
        return ways
    hit = built.shared.get(key)
    if hit is not None:
        return hit
    return _recorded(built, key, ways)


def _recorded(built, key: tuple, ways):
    """`ways`, kept on the tables for `key` once spent if they are settled (`tables.settled`)."""
    return settled(built, ways, partial(built.shared.__setitem__, key))
