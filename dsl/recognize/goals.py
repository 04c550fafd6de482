"""What a root can still become: goals reachable through the lexicon, what they lack, which actions come next.

The consumption graph links a category to the result of every entry that takes it as an argument (leftward for
a complete category; leftward or rightward for the result of a category still waiting). A root's goal set G(r)
is every goal instance reachable in that graph (parameters carried by unification, unbound ones shown as
``?name``). The analysis is a value over one `Lexicon`; its caches live on the instance, never at module level.
"""
from __future__ import annotations

from dataclasses import dataclass

from dsl.core import Atomic
from dsl.recognize.lexicon import CompiledEntry, Lexicon, Subst, unify

MAX_GOAL_DEPTH = 16
"""Longest chain of consuming entries followed from a root to a goal. The chain is finite for any lexicon
without cycles; the bound stops recursive lexicons (``Loop \\ Loop``) from unfolding for ever when reporting."""

MAX_FIRST_DEPTH = 16
"""Deepest nesting followed when computing the actions that can begin a category (same reason)."""


@dataclass(frozen=True)
class Hop:
    """One step of a path to a goal: `entry` takes the category as member `member` of layer `layer`."""

    entry: CompiledEntry
    side: str          # "left" or "right"
    layer: int
    member: int
    subst: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class GoalPath:
    goal: Atomic
    hops: tuple[Hop, ...]


def _ground(a: Atomic, subst: Subst, constants: frozenset[str]) -> Atomic:
    return Atomic(a.name, a.features,
                  tuple(p if p in constants else subst.get(p, "?" + p) for p in a.params))


def ground_action(entry: CompiledEntry, subst: Subst, constants: frozenset[str]) -> str:
    args = [p if p in constants else subst.get(p, "?" + p) for p in entry.params]
    return f"{entry.action}({', '.join(args)})"


class GoalAnalysis:
    """Reachability, missing parts and FIRST sets over a compiled lexicon (cached per category instance)."""

    def __init__(self, lexicon: Lexicon):
        self.lexicon = lexicon
        self.constants = lexicon.constants
        self._left: dict[str, list[tuple[CompiledEntry, int, int]]] = {}
        self._right: dict[str, list[tuple[CompiledEntry, int, int]]] = {}
        for e in lexicon.entries:
            for li, layer in enumerate(e.left):
                for mi, m in enumerate(layer):
                    self._left.setdefault(m.name, []).append((e, li, mi))
            for li, layer in enumerate(e.right):
                for mi, m in enumerate(layer):
                    self._right.setdefault(m.name, []).append((e, li, mi))
        self._paths: dict[tuple[Atomic, bool], tuple[GoalPath, ...]] = {}
        self._first: dict[Atomic, tuple[str, ...]] = {}

    def consumable(self, name: str) -> bool:
        """True when some entry takes a complete category of this name as a leftward argument."""
        return name in self._left

    def paths(self, cat: Atomic, complete: bool) -> tuple[GoalPath, ...]:
        """Shortest paths (one per goal instance) from `cat` to every goal it can become part of, excluding
        `cat` itself. A complete category is consumed only leftward; a pending result also rightward."""
        key = (cat, complete)
        if key not in self._paths:
            self._paths[key] = self._search(cat, complete)
        return self._paths[key]

    def _search(self, start: Atomic, complete: bool) -> tuple[GoalPath, ...]:
        found: dict[Atomic, GoalPath] = {}
        frontier: list[tuple[Atomic, tuple[Hop, ...], frozenset[str]]] = [(start, (), frozenset({start.name}))]
        for _ in range(MAX_GOAL_DEPTH):
            nxt = []
            for cat, hops, seen in frontier:
                sides = [("left", self._left)] + ([("right", self._right)] if not complete or hops else [])
                for side, index in sides:
                    for entry, li, mi in index.get(cat.name, ()):
                        layer = (entry.left if side == "left" else entry.right)[li]
                        s = unify(layer[mi], cat, {}, self.constants)
                        if s is None:
                            continue
                        result = _ground(entry.result, s, self.constants)
                        path = hops + (Hop(entry, side, li, mi, tuple(sorted(s.items()))),)
                        if self.lexicon.is_goal(result.name) and result not in found:
                            found[result] = GoalPath(result, path)
                        if result.name not in seen:
                            nxt.append((result, path, seen | {result.name}))
            frontier = nxt
            if not frontier:
                break
        return tuple(found.values())

    def goals(self, cat: Atomic, complete: bool) -> tuple[Atomic, ...]:
        """G(r) minus r itself: the goal instances the root can still become part of."""
        return tuple(p.goal for p in self.paths(cat, complete))

    def first(self, cat: Atomic, depth: int = 0) -> tuple[str, ...]:
        """Ground actions (unbound parameters as ``?name``) that can be the first observation of `cat`."""
        return self._first_of(cat, depth, ())[0]

    def _first_of(self, cat: Atomic, depth: int, stack: tuple[Atomic, ...]) -> tuple[tuple[str, ...], bool]:
        """FIRST(cat) and whether it is final. A category met again on the path (recursion, ``P\\{P, R}``)
        adds nothing the outer call does not find, so the path is cut there; results computed below such a
        cut miss what the cut category brings and are not cached (the outermost call's result is exact)."""
        if cat in self._first:
            return self._first[cat], True
        if cat in stack:
            return (), False
        out: dict[str, None] = {}
        final = True
        if depth < MAX_FIRST_DEPTH:
            for e in self.lexicon.entries:
                s = unify(e.result, cat, {}, self.constants) if e.result.name == cat.name else None
                if s is None:
                    continue
                if not e.left:
                    out[ground_action(e, s, self.constants)] = None
                    continue
                for m in e.left[-1]:
                    sub, ok = self._first_of(_ground(m, s, self.constants), depth + 1, stack + (cat,))
                    final = final and ok
                    for a in sub:
                        out[a] = None
        else:
            final = False
        result = tuple(out)
        if depth == 0 or final:
            self._first[cat] = result
        return result, final

    def remainder(self, path: GoalPath, available: list[Atomic]) -> tuple[list[str], list[str], int]:
        """(missing, next) along `path`: the other arguments each hop still needs (those not among the
        `available` complete categories), its anchor action and its rightward arguments; `next` is what can
        come first — the FIRST actions of the first hop's missing arguments, else its anchor. The third value
        counts the missing *categories* (each stands for one or more actions)."""
        missing: list[str] = []
        categories = 0
        nxt: list[str] = []
        pool = list(available)
        for n, hop in enumerate(path.hops):
            s = dict(hop.subst)
            e = hop.entry
            lacking: list[tuple[int, Atomic]] = []
            layers = e.left if hop.side == "left" else ()
            for li, layer in enumerate(layers):
                for mi, m in enumerate(layer):
                    if (li, mi) == (hop.layer, hop.member):
                        continue
                    hit = next((i for i, a in enumerate(pool) if unify(m, a, s, self.constants) is not None),
                               None)
                    if hit is not None:
                        s = unify(m, pool.pop(hit), s, self.constants) or s
                    else:
                        lacking.append((li, m))
            grounded = [(li, _ground(m, s, self.constants)) for li, m in lacking]
            categories += len(grounded) + (sum(len(layer) for layer in e.right) if hop.side == "left" else 0)
            missing.extend(str(g) for _, g in reversed(grounded))
            anchor = ground_action(e, s, self.constants)
            if hop.side == "left":
                missing.append(anchor)
            for li, layer in enumerate(e.right):
                missing.extend(str(_ground(m, s, self.constants)) for mi, m in enumerate(layer)
                               if hop.side == "left" or (li, mi) != (hop.layer, hop.member))
            if n == 0:
                if grounded:
                    earliest = max(li for li, _ in grounded)
                    for li, g in grounded:
                        if li == earliest:
                            nxt.extend(a for a in self.first(g) if a not in nxt)
                elif hop.side == "left":
                    nxt.append(anchor)
        return missing, nxt, categories
