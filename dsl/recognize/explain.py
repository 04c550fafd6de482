"""Explanations and the incremental ELEXIR step (seed 000, Section V.A; DESIGN.md "Plan recognition").

An explanation is a multiset of root categories: complete ones (`Node`, with the interval of observations it
covers and the tree of categories it consumed) and ones still waiting for rightward arguments (`Waiting`).
Observing an action chooses one of its categories; the category consumes its leftward arguments from complete
roots anywhere in the explanation (so interleaved goals work), subject to the order its layers encode on the
intervals; then it waits for its rightward arguments, or, if it is complete, it fills an awaited argument of a
waiting root or stands as a new root. Everything here is a value; `extend` returns new explanations.
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import Callable, Iterator, Mapping, Union

from dsl.core import Atomic
from dsl.recognize.lexicon import CompiledEntry, Observation, Subst, substitute, unify


@dataclass(frozen=True, eq=False)
class Node:
    """A complete category covering observations ``lo..hi`` (others' observations may interleave inside)."""

    category: Atomic
    lo: int
    hi: int
    anchor: int
    action: str
    children: tuple["Node", ...] = ()

    def observations(self) -> frozenset[int]:
        """The indices of every observation this node covers."""
        out = {self.anchor}
        for c in self.children:
            out |= c.observations()
        return frozenset(out)


@dataclass(frozen=True, eq=False)
class Waiting:
    """A category still waiting for rightward arguments; `layers[0]` holds the members of the current layer.

    Members of the current layer must start after `bound` (the anchor, or the end of the previous layer);
    `layer_hi` is the last observation of the members filled so far in the current layer.
    """

    result: Atomic
    layers: tuple[tuple[Atomic, ...], ...]
    bound: int
    layer_hi: int
    lo: int
    hi: int
    anchor: int
    action: str
    children: tuple[Node, ...] = ()

    def awaited(self) -> tuple[Atomic, ...]:
        return tuple(m for layer in self.layers for m in layer)


Root = Union[Node, Waiting]


@dataclass(frozen=True, eq=False)
class Explanation:
    """Active roots (which something may still consume or fill), finished goal roots nothing can consume,
    and the log of the product of the lexical choice probabilities 1/|C(a_i)|."""

    active: tuple[Root, ...] = ()
    done: tuple[Node, ...] = ()
    log_choice: float = 0.0
    log_done: float = 0.0
    done_key: tuple = ()
    """The finished roots' categories as sorted (name, features, params) tuples: all packing compares of them."""
    done_names: tuple[tuple[str, bool], ...] = ()
    """The finished roots' distinct categories (text, whether a goal) in order: what reports read of them."""

    def finish(self, node: Node, active: tuple[Root, ...], log_p: float, gained: float, goal: bool) -> "Explanation":
        """This explanation with `node` finished (moved to `done`), the other roots `active`."""
        key = (node.category.name, node.category.features, node.category.params)
        keys = list(self.done_key)
        bisect.insort(keys, key)
        name = str(node.category)
        names = self.done_names if any(n == name for n, _ in self.done_names) else self.done_names + ((name, goal),)
        return Explanation(active, self.done + (node,), self.log_choice + log_p, self.log_done + gained,
                           tuple(keys), names)

    @property
    def roots(self) -> tuple[Root, ...]:
        return self.active + self.done


def bind(entry: CompiledEntry, obs: Observation, constants: frozenset[str]) -> Subst | None:
    """Bind the entry's parameters to the observed arguments (a repeated or constant parameter must agree)."""
    if len(entry.params) != len(obs.args):
        return None
    subst: Subst = {}
    for p, a in zip(entry.params, obs.args):
        if p in constants:
            if p != a:
                return None
        elif subst.setdefault(p, a) != a:
            return None
    return subst


def _assign(members: tuple[Atomic, ...], candidates: list[Node], subst: Subst, constants: frozenset[str],
            used: tuple[Node, ...] = (), twins: Mapping[int, int] | None = None, eligible: frozenset[int] = frozenset(),
            index: int = 0, mult: int = 1) -> Iterator[tuple[tuple[Node, ...], Subst, int]]:
    if not members:
        yield used, subst, mult
        return
    first, rest = members[0], members[1:]
    skip = twins is not None and index in eligible
    for c in candidates:
        if c in used:       # identity: nodes compare by identity
            continue
        m = twins.get(id(c), 1) if skip else 1
        if not m:
            continue
        s = unify(first, c.category, subst, constants)
        if s is not None:
            yield from _assign(rest, candidates, s, constants, used + (c,), twins, eligible, index + 1, mult * m)


def consume(roots: tuple[Root, ...], layers: tuple[tuple[Atomic, ...], ...], subst: Subst, upper: int,
            constants: frozenset[str], twins: Mapping[int, int] | None = None,
            eligible: tuple[frozenset[int], ...] = ()) -> Iterator[tuple[tuple[Node, ...], Subst, int]]:
    """Every way to take the leftward `layers` (outermost first) from complete `roots`, with its multiplicity.

    Layer j's nodes must all end before every node of layer j-1 starts (`upper`); members of one layer are
    unordered and may interleave. Different assignments of interchangeable members are yielded once.
    With `twins` (packing, `pack.twins`): for the members listed in `eligible` (per layer), only the first node
    of each run of twins is tried, counted as many times as the run has nodes (0: a twin that is not first).
    """
    if not layers:
        yield (), subst, 1
        return
    names = {m.name for m in layers[0]}
    candidates = [r for r in roots if type(r) is Node and r.hi < upper and r.category.name in names]
    # members with distinct names take distinct sets of nodes: only a repeated name can repeat a set
    seen: set | None = set() if len(names) < len(layers[0]) else None
    for chosen, s, mult in _assign(layers[0], candidates, subst, constants, (), twins,
                                   eligible[0] if eligible else frozenset()):
        if seen is not None:
            key = (frozenset(id(c) for c in chosen), tuple(sorted(s.items())))
            if key in seen:
                continue
            seen.add(key)
        if len(layers) == 1:
            yield chosen, s, mult
            continue
        rest = tuple(r for r in roots if r not in chosen)
        for more, s2, m2 in consume(rest, layers[1:], s, min(c.lo for c in chosen), constants, twins, eligible[1:]):
            yield chosen + more, s2, mult * m2


def make_item(entry: CompiledEntry, subst: Subst, consumed: tuple[Node, ...], obs: Observation) -> Root:
    """The category the observation introduces, after its leftward arguments were consumed."""
    children = tuple(sorted(consumed, key=lambda n: n.lo))
    lo = min((c.lo for c in consumed), default=obs.index)
    result = substitute(entry.result, subst)
    if not entry.right:
        return Node(result, lo, obs.index, obs.index, str(obs), children)
    layers = tuple(tuple(substitute(m, subst) for m in layer) for layer in entry.right)
    return Waiting(result, layers, obs.index, obs.index, lo, obs.index, obs.index, str(obs), children)


def fill(w: Waiting, k: int, node: Node, subst: Subst) -> Root:
    """Fill member `k` of the current layer of `w` with the complete `node` (unified by `subst`)."""
    layer = tuple(substitute(m, subst) for i, m in enumerate(w.layers[0]) if i != k)
    later = tuple(tuple(substitute(m, subst) for m in lay) for lay in w.layers[1:])
    result = substitute(w.result, subst)
    layer_hi = max(w.layer_hi, node.hi)
    children = w.children + (node,)
    hi = max(w.hi, node.hi)
    if layer:
        return Waiting(result, (layer,) + later, w.bound, layer_hi, w.lo, hi, w.anchor, w.action, children)
    if later:
        return Waiting(result, later, layer_hi, layer_hi, w.lo, hi, w.anchor, w.action, children)
    return Node(result, w.lo, hi, w.anchor, w.action, children)


def integrate(roots: tuple[Root, ...], item: Root, constants: frozenset[str], filled: tuple[Root, ...] = ()
              ) -> Iterator[tuple[tuple[Root, ...], Root, tuple[Root, ...]]]:
    """Every way to place `item`: as a new root, or (if complete) filling an awaited argument of a waiting
    root that started before it — which may complete that root in turn. Yields (other roots, placed root,
    the waiting roots it filled and so removed)."""
    yield roots, item, filled
    if not isinstance(item, Node):
        return
    for w in roots:
        if not isinstance(w, Waiting) or item.lo <= w.bound:
            continue
        tried: set[Atomic] = set()
        for k, member in enumerate(w.layers[0]):
            if member in tried or member.name != item.category.name:
                continue
            tried.add(member)
            s = unify(member, item.category, {}, constants)
            if s is None:
                continue
            others = tuple(r for r in roots if r is not w)
            yield from integrate(others, fill(w, k, item, s), constants, filled + (w,))


def extend(explanation: Explanation, choices: list[tuple[CompiledEntry, Subst]], obs: Observation,
           constants: frozenset[str], inert: Callable[[Node], bool], log_weight: Callable[[Root], float],
           log_p: float, is_goal: Callable[[str], bool], twins: Mapping[int, int] | None = None,
           eligible: Callable[[CompiledEntry], tuple[frozenset[int], ...]] | None = None
           ) -> Iterator[tuple[Explanation, float, int]]:
    """Every explanation of the observations so far plus `obs`, from one explanation of the earlier ones,
    with the change of its log weight: log 1/|C(a)| (`log_p`) plus the placed root's `log_weight`, minus
    those of the roots it consumed or filled. `inert(node)`: nothing can ever consume the node, which then
    moves to `done` (its weight counted in `log_done`). The third value is the multiplicity: 1, except with
    `twins` and `eligible` (packing: see `consume`), where it counts the twins the one yielded stands for."""
    for entry, subst in choices:
        layers = eligible(entry) if twins is not None and eligible is not None else ()
        for consumed, s, mult in consume(explanation.active, entry.left, subst, obs.index, constants, twins,
                                         layers):
            item = make_item(entry, s, consumed, obs)
            rest = tuple(r for r in explanation.active if r not in consumed)
            lost = sum(log_weight(c) for c in consumed)
            for others, placed, filled in integrate(rest, item, constants):
                gained = log_weight(placed)
                delta = log_p + gained - lost - sum(log_weight(w) for w in filled)
                if isinstance(placed, Node) and inert(placed):
                    yield explanation.finish(placed, others, log_p, gained, is_goal(placed.category.name)), \
                        delta, mult
                else:
                    yield Explanation(others + (placed,), explanation.done, explanation.log_choice + log_p,
                                      explanation.log_done, explanation.done_key, explanation.done_names), \
                        delta, mult
