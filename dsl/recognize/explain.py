"""Explanations and the incremental ELEXIR step (seed 000, Section V.A; DESIGN.md "Plan recognition").

An explanation holds root categories — complete ones (`Node`, with the interval of observations it covers and
the tree of categories it consumed) and ones still waiting for rightward arguments (`Waiting`) — grouped into
goal instances (`Group`), and the finished goal roots nothing can consume. Observing an action chooses one of
its categories; the category consumes its leftward arguments from complete roots of one instance (anywhere in
the history, so interleaved goals work), subject to the order its layers encode on the intervals; then it
waits for its rightward arguments, or, if it is complete, it fills an awaited argument of a waiting root of
that instance or stands as a new root — of that instance, of another one, or of a new one. Whether an
instance can still hold its roots in their order is `instances`' question, asked through `weigh`. Everything
here is a value; `extend` returns new explanations.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Callable, Iterator, NamedTuple, Union

from dsl.core import Atomic, LimitExceeded
from dsl.recognize.lexicon import CompiledEntry, Observation, Subst, freshen, substitute, unify
from dsl.recognize.memo import Recipes, StepMemo, within  # noqa: F401  (the step's memos, named here too)


@dataclass(frozen=True, eq=False, slots=True)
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


@dataclass(frozen=True, eq=False, slots=True)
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


class Done(NamedTuple):
    """The finished roots, newest first, as a chain (appending is O(1), whatever the length of the stream)."""

    node: Node
    rest: "Done | None"


class Group(NamedTuple):
    """The active roots assigned to one goal instance, its canonical key (`keys.group_key`), the log of
    its weight w = Σ π(g) over the goal instances it can still become, and the key's number (compared by
    identity, as the step's memos know it; a NamedTuple is made in C: `_new`)."""

    roots: tuple[Root, ...]
    key: tuple
    log_weight: float
    kid: int = 0
    """The key's number in the recognizer (equal keys, equal numbers)."""
    __eq__, __ne__, __hash__ = object.__eq__, object.__ne__, object.__hash__


class Explanation(NamedTuple):
    """Active roots grouped into goal instances, the finished goal roots nothing can consume, and the log of
    the product of the lexical choice probabilities 1/|C(a_i)| (compared by identity; made in C by `build`)."""

    groups: tuple[Group, ...] = ()
    done: Done | None = None
    log_choice: float = 0.0
    log_done: float = 0.0
    done_key: tuple = ()
    """The finished roots' categories as a sorted multiset ((name, features, params), count): all packing
    compares of them (its size is the number of distinct categories, not of finished roots)."""
    done_names: tuple[tuple[Atomic, bool], ...] = ()
    """The finished roots' distinct categories (open parameters renamed as by `lexicon.lemma`, whether a
    goal) in order: what reports read of them."""
    done_examples: tuple[Node, ...] = ()
    """One finished root of each of `done_names`, in the same order (what the sentences describe)."""
    kinds: tuple[int, ...] = ()
    """The groups' key numbers, sorted: the multiset packing compares and reports count over."""
    __eq__, __ne__, __hash__ = object.__eq__, object.__ne__, object.__hash__

    def finish(self, node: Node, groups: tuple[Group, ...], log_p: float, gained: float,
               goal: bool, kinds: tuple[int, ...] | None = None, done_key: tuple | None = None) -> "Explanation":
        """This explanation with `node` finished (moved to `done`), the other groups `groups` (whose sorted key
        numbers are `kinds`, and the finished roots' `done_key`, when known)."""
        name = _closed(node.category)
        known = any(n == name for n, _ in self.done_names)
        names = self.done_names if known else self.done_names + ((name, goal),)
        examples = self.done_examples if known else self.done_examples + (node,)
        return _new(Explanation, (groups, Done(node, self.done), self.log_choice + log_p, self.log_done + gained,
                                  done_key_after(self, node) if done_key is None else done_key, names, examples,
                                  _kinds(groups) if kinds is None else kinds))

    @property
    def active(self) -> tuple[Root, ...]:
        return tuple(r for g in self.groups for r in g.roots)

    @property
    def finished(self) -> tuple[Node, ...]:
        out = []
        d = self.done
        while d is not None:
            out.append(d.node)
            d = d.rest
        return tuple(reversed(out))

    @property
    def roots(self) -> tuple[Root, ...]:
        return self.active + self.finished

    @property
    def log_weight(self) -> float:
        """log W(E): the lexical choices, the finished goals' priors and every group's weight."""
        return self.log_choice + self.log_done + sum(g.log_weight for g in self.groups)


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
            used: tuple[Node, ...] = ()) -> Iterator[tuple[tuple[Node, ...], Subst]]:
    if not members:
        yield used, subst
        return
    first, rest = members[0], members[1:]
    for c in candidates:
        if c in used:       # identity: nodes compare by identity
            continue
        s = unify(first, c.category, subst, constants)
        if s is not None:
            yield from _assign(rest, candidates, s, constants, used + (c,))


def consume(roots: tuple[Root, ...], layers: tuple[tuple[Atomic, ...], ...], subst: Subst, upper: int,
            constants: frozenset[str]) -> Iterator[tuple[tuple[Node, ...], Subst]]:
    """Every way to take the leftward `layers` (outermost first) from complete `roots`.

    Layer j's nodes must all end before every node of layer j-1 starts (`upper`); members of one layer are
    unordered and may interleave. Each member is a slot of its own: two equal members taking two nodes give
    two assignments (docs/recognition.md, "Explanations").
    """
    if not layers:
        yield (), subst
        return
    names = {m.name for m in layers[0]}
    candidates = [r for r in roots if type(r) is Node and r.hi < upper and r.category.name in names]
    for chosen, s in _assign(layers[0], candidates, subst, constants):
        if len(layers) == 1:
            yield chosen, s
            continue
        rest = tuple(r for r in roots if r not in chosen)
        for more, s2 in consume(rest, layers[1:], s, min(c.lo for c in chosen), constants):
            yield chosen + more, s2


def _closed(a: Atomic) -> Atomic:
    """A root's category with its open parameters (``?y.3``) renamed in order (`lexicon.lemma`)."""
    if not any(p[0] == "?" for p in a.params):
        return a
    names: dict[str, str] = {}
    return Atomic(a.name, a.features, tuple(names.setdefault(p, f"?_{len(names)}") if p[0] == "?" else p
                                            for p in a.params))


def make_item(entry: CompiledEntry, subst: Subst, consumed: tuple[Node, ...], obs: Observation,
              constants: frozenset[str]) -> Root:
    """The category the observation introduces, after its leftward arguments were consumed. A parameter
    neither the observation nor the consumed roots bind stays open: a variable of this root (``?y.i``),
    bound later by the category that consumes or fills it."""
    children = tuple(sorted(consumed, key=lambda n: n.lo))
    lo = min((c.lo for c in consumed), default=obs.index)
    i = obs.index
    result = freshen(substitute(entry.result, subst), constants, i)
    if not entry.right:
        return Node(result, lo, i, i, str(obs), children)
    layers = tuple(tuple(freshen(substitute(m, subst), constants, i) for m in layer) for layer in entry.right)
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


def integrate(roots: tuple[Root, ...], item: Root, constants: frozenset[str], filled: tuple[tuple[int, int], ...] = ()
              ) -> Iterator[tuple[tuple[Root, ...], Root, tuple[tuple[int, int], ...]]]:
    """Every way to place `item`: as a new root, or (if complete) filling an awaited argument of a waiting
    root that started before it — which may complete that root in turn. Yields (other roots, placed root,
    the fills: for each, the position of the waiting root among the roots left before it and the member
    filled — what `_replay` repeats)."""
    yield roots, item, filled
    if not isinstance(item, Node):
        return
    for i, w in enumerate(roots):
        if not isinstance(w, Waiting) or item.lo <= w.bound:
            continue
        for k, member in enumerate(w.layers[0]):
            if member.name != item.category.name:
                continue
            s = unify(member, item.category, {}, constants)
            if s is None:
                continue
            others = roots[:i] + roots[i + 1:]
            yield from integrate(others, fill(w, k, item, s), constants, filled + ((i, k),))


class Move(NamedTuple):
    """One extension of an explanation, not yet built: group `gi` (None: a new one) changed as `placing` says,
    standing for `multiplicity` explanations (several when interchangeable groups would give equivalent ones).
    `build` makes the explanation; `pack.signature_after` tells its class without making it."""

    gi: int | None
    placing: "Placing"
    multiplicity: int

    def delta(self, explanation: Explanation, log_p: float) -> float:
        """The change of log weight: log 1/|C(a)| plus the new group's log weight minus the old one's."""
        old = explanation.groups[self.gi].log_weight if self.gi is not None else 0.0
        return log_p + self.placing.log_weight - old


def finishes(others: tuple[Root, ...], placed: Root, inert: Callable[[Node], bool]) -> bool:
    """The placed root is complete, nothing can consume it (`inert`) and it is its instance's only root (no
    `others`): it is finished (moved to `done`)."""
    return not others and type(placed) is Node and inert(placed)


def kinds_after(explanation: Explanation, gi: int | None, kid: int | None) -> tuple[int, ...]:
    """`explanation.kinds` with group `gi`'s key number (none when `gi` is None) replaced by `kid` (None: the
    group is gone), still sorted.

    >>> kinds_after(Explanation(kinds=(1, 3, 3, 5)), None, 4)
    (1, 3, 3, 4, 5)
    """
    kinds = list(explanation.kinds)
    if gi is not None:
        kinds.remove(explanation.groups[gi].kid)
    if kid is not None:
        bisect.insort(kinds, kid)
    return tuple(kinds)


def done_item(node: Node) -> tuple:
    """What `Explanation.done_key` counts of a finished root: its category, open parameters renamed."""
    name = _closed(node.category)
    return name.name, name.features, name.params


def done_key_after(explanation: Explanation, node: Node) -> tuple:
    """`explanation.done_key` with `node` finished too."""
    return done_key_with(explanation.done_key, done_item(node))


def done_key_with(done_key: tuple, item: tuple) -> tuple:
    """`done_key` with one more finished root counted as `item` (`done_item`)."""
    counts = dict(done_key)
    counts[item] = counts.get(item, 0) + 1
    return tuple(sorted(counts.items()))


def extend(explanation: Explanation, choices: list[tuple[CompiledEntry, Subst]], obs: Observation,
           constants: frozenset[str], weigh: Callable[[tuple[Root, ...], int | None], tuple[tuple, float, int]],
           inert: Callable[[Node], bool], interchangeable: bool = True,
           admits: Callable[[int], frozenset[str | None]] | None = None,
           memo: "StepMemo | None" = None) -> Iterator[Move]:
    """Every explanation of the observations so far plus `obs`, from one explanation of the earlier ones, as
    `Move`s (`build` makes each; the recognizer builds only the first of each class).

    The observation's category (one of `choices`) consumes its leftward arguments from the roots of *one*
    goal instance (a group) and may fill waiting roots of that same instance; a category that consumes and
    fills nothing joins any instance or starts a new one. `weigh(roots, joined)` gives a group's key, log weight
    (−inf: no goal instance can hold those roots in that order, and the extension is dropped) and the key's
    number; `joined` is the key number of the group when `roots` are its roots as they were and a new leaf
    (the latest observation) after them, else None. The change of
    log weight is log 1/|C(a)| plus the new group's log weight minus the old one's (`Move.delta`). A complete
    root nothing can consume (`finishes`) is finished: it must be its instance's only root, and moves to `done`.
    With `interchangeable`, of several groups with the same key only the first is extended, counted as many
    times as there are (the explanations differ only by which of them was chosen: packing merges them).
    `admits(kid)` (by the group's key number) gives the names of the categories `obs` can make as the group's
    next observation (`instances.InstanceInfo.follow`; None among them: any); a group it rules out is not
    tried, nor a choice whose category has another name: every consistent extension of a group has the
    observation among the group's next actions, made by the entry of the choice (the next actions carry the
    name of their entry's category), so this drops only extensions `weigh` would find inconsistent. `memo`
    (one per observation) keeps each group's changes (`_placings`) for the other explanations that hold the
    same group or a group with the same key.
    """
    out, memo = [], StepMemo() if memo is None else memo
    try:
        blocks(explanation, choices, obs, constants, weigh, inert, interchangeable, admits, memo, out)
    except LimitExceeded:                           # the moves found before it, then the limit
        yield from _moves(out)
        raise
    yield from _moves(out)
    if memo.limited:            # every move, then: the step dropped some (`within`), maybe in groups it shares
        raise LimitExceeded(f"a goal instance past MAX_INSTANCE_ROOTS: {memo.limited} extensions dropped")


def _moves(found: list) -> Iterator[Move]:
    for gi, mult, placings, _ in found:
        for placing in placings:
            yield _new(Move, (gi, placing, mult))


def blocks(explanation: Explanation, choices: list[tuple[CompiledEntry, Subst]], obs: Observation,
           constants: frozenset[str], weigh: Callable[[tuple[Root, ...], int | None], tuple[tuple, float, int]],
           inert: Callable[[Node], bool], interchangeable: bool = True,
           admits: Callable[[int], frozenset[str | None]] | None = None, memo: "StepMemo | None" = None,
           out: list | None = None) -> list[tuple[int | None, int, list["Placing"], int]]:
    """`extend`'s moves by group and choice, in the same order: (group position or None, multiplicity, the
    placings, the choice), appended to `out` as found (a `LimitExceeded` leaves those before it there)."""
    if out is None:
        out = []
    groups = explanation.groups
    if interchangeable:
        counts: dict[int, list[int]] = {}
        for i, g in enumerate(groups):
            c = counts.get(g.kid)
            if c is None:
                counts[g.kid] = [i, 1]
            else:
                c[1] += 1
        firsts = list(counts.values())              # [position, how many groups share its key], by position
    else:
        firsts = [[i, 1] for i in range(len(groups))]
    made: dict[int, frozenset[str | None]] = {}
    if admits is not None:
        for f in firsts:
            made[f[0]] = admits(groups[f[0]].kid)
        firsts = [f for f in firsts if made[f[0]]]
    chosen: dict[str, list[list[int]]] = {}         # per name of a choice's category, the groups it may enter
    if memo is None:
        memo = StepMemo()
    dead, act, args = memo.dead, obs.action, obs.args
    found, at = memo.placings.get, id(choices)      # `_placings`' own lookup, inlined for a group it has
    for k, (entry, subst) in enumerate(choices):
        if not entry.left:
            hit = found((_NONE, at, k))
            placings = hit[1] if hit is not None and hit[0] is None else \
                _placings(None, entry, subst, k, choices, obs, constants, weigh, inert, memo)
            if placings:
                out.append((None, 1, placings, k))
        name = entry.result.name
        admitted = chosen.get(name)
        if admitted is None:                        # not a category the others' next observation can take
            admitted = chosen[name] = [f for f in firsts if name in made[f[0]] or None in made[f[0]]] if made \
                else firsts
        for gi, mult in admitted:
            group = groups[gi]
            if (group.kid, act, args, k) in dead:   # no group with this key can take this choice
                continue
            hit = found((id(group), at, k))
            placings = hit[1] if hit is not None and hit[0] is group else \
                _placings(group, entry, subst, k, choices, obs, constants, weigh, inert, memo)
            if placings:
                out.append((gi, mult, placings, k))
    return out


_NONE = id(None)
"""What `_placings` keys a new group's placings by (the id of None)."""

_new = tuple.__new__
"""A NamedTuple made without its generated `__new__`'s Python frame: ``_new(Move, (gi, placing, multiplicity))``."""


class Placing(NamedTuple):
    """One consistent way the observation's category changes one group: the group's roots after it (`others`
    and the `placed` root, `roots` both), their key, log weight and key number, whether the placed root is
    finished (`finishes`) and then its category as `done_key` counts it (`closed`).

    A placing replayed from a recipe (`_replay`) makes its roots only when they are first asked for: most
    placings stand for an explanation whose class another one already stands for, or that the beam cuts, and
    are never built; the roots made later are the ones made at once (a replay is a function of the group's
    roots, the recipe, the choice and the observation). `made` is [others, placed, roots], or [what to replay]
    until then; `build` appends the `Group` it makes of the placing, and every explanation built from the
    placing holds that one group object (so the next step finds the group's changes once for all of them)."""

    key: tuple
    log_weight: float
    kid: int
    finished: bool
    closed: tuple | None
    made: list

    @property
    def others(self) -> tuple[Root, ...]:
        made = self.made
        return (made if len(made) != 1 else _make(made))[0]

    @property
    def placed(self) -> Root:
        made = self.made
        return (made if len(made) != 1 else _make(made))[1]

    @property
    def roots(self) -> tuple[Root, ...]:
        made = self.made
        return (made if len(made) != 1 else _make(made))[2]


def _make(made: list) -> list:
    """A replayed placing's [others, placed, roots], made in place of what to replay."""
    others, placed = _replayed(*made[0])
    made[:] = [others, placed, others + (placed,)]
    return made


class _Recipe(NamedTuple):
    """How one placing was made, by positions in the group's roots (`_replay` repeats it on a group with the same
    key and the same order of roots): the roots consumed (None: the leaf joined), the fills (`integrate`), and
    the result's key, log weight, key number, whether it is finished and its `closed` category."""

    consumed: tuple[int, ...] | None
    fills: tuple[tuple[int, int], ...]
    key: tuple
    log_weight: float
    kid: int
    finished: bool
    closed: tuple | None


def _order(roots: tuple[Root, ...]) -> tuple[int, ...]:
    """The positions of `roots` by start (their starts are distinct: a root's start is an observation of its
    own): with the group's key number, what makes two groups' changes the same change by positions."""
    if len(roots) == 1:
        return (0,)
    return tuple(sorted(range(len(roots)), key=[r.lo for r in roots].__getitem__))


def _placings(group: Group | None, entry: CompiledEntry, subst: Subst, k: int, choices: list, obs: Observation,
              constants: frozenset[str], weigh: Callable[[tuple[Root, ...], int | None], tuple[tuple, float, int]],
              inert: Callable[[Node], bool], memo: StepMemo) -> list[Placing]:
    """Every consistent way the category of choice `k` changes `group` (None: starts a new one) — consuming
    from it and filling its waiting roots, or joining it — in the order the search finds them. A function of
    the group's roots, the choice and the observation alone, found once per group and choice however many
    explanations hold the group (`memo`, for one observation: explanations share their untouched groups) —
    and searched for once per group key, order of the roots and choice: another group with the same key whose
    roots come in the same order by start is equivalent root by root (docs/recognition.md, "Packing": the
    same categories up to open variables, indices in the same order), so its changes are the same changes by
    positions, found in the same order, to the same keys; they are replayed on its own roots (`_replay`).
    A key with no change for the choice has none whatever the order of its roots (`StepMemo.dead`: `extend`
    skips it)."""
    at = (id(group), id(choices), k)
    hit = memo.placings.get(at)
    if hit is not None and hit[0] is group:      # the group itself kept with it: an id is unique only while alive
        return hit[1]
    item = None
    if not entry.left:
        item = memo.leaves.get(at[1:])
        if item is None:
            item = memo.leaves[at[1:]] = make_item(entry, subst, (), obs, constants)
    out: list[Placing] = []
    if group is None:
        _weighed(out, (), item, None, weigh, inert, memo)
        memo.placings[at] = (group, out)
        return out
    shape = (group.kid, _order(group.roots), obs.action, obs.args, k)
    recipes = memo.recipes.get(shape)
    if recipes is not None:
        out = [_replay(group.roots, r, entry, subst, item, obs, constants) for r in recipes]
        memo.placings[at] = (group, out)
        return out
    recipes, before = [], memo.limited
    if entry.left:
        roots = group.roots
        for consumed, s in consume(roots, entry.left, subst, obs.index, constants):
            made = make_item(entry, s, consumed, obs, constants)
            rest = tuple(r for r in roots if r not in consumed)
            positions = tuple(next(i for i, r in enumerate(roots) if r is c) for c in consumed)
            for others, placed, fills in integrate(rest, made, constants):
                if _weighed(out, others, placed, None, weigh, inert, memo):
                    recipes.append(_Recipe(positions, fills, *out[-1][:5]))
    else:
        for others, placed, fills in integrate(group.roots, item, constants):
            joined = group.kid if others is group.roots and type(placed) is Node and not placed.children else None
            if _weighed(out, others, placed, joined, weigh, inert, memo):  # joined: a leaf after the group as it was
                recipes.append(_Recipe(None, fills, *out[-1][:5]))
    if not memo.keep(shape, recipes, (group.kid, obs.action, obs.args, k), before):
        return out
    memo.placings[at] = (group, out)
    return out


def _replay(roots: tuple[Root, ...], recipe: _Recipe, entry: CompiledEntry, subst: Subst, leaf: Root | None,
            obs: Observation, constants: frozenset[str]) -> Placing:
    """The placing `recipe` made, made again on `roots` (a group with the recipe's key and order of roots):
    the same roots consumed, unified in the same order, the same waiting roots filled (`_replayed`, when the
    placing's roots are first asked for)."""
    return _new(Placing, (recipe.key, recipe.log_weight, recipe.kid, recipe.finished, recipe.closed,
                          [(roots, recipe, entry, subst, leaf, obs, constants)]))


def _replayed(roots: tuple[Root, ...], recipe: _Recipe, entry: CompiledEntry, subst: Subst, leaf: Root | None,
              obs: Observation, constants: frozenset[str]) -> tuple[tuple[Root, ...], Root]:
    """The other roots and the placed root of `_replay`'s placing."""
    if recipe.consumed is None:
        item, others = leaf, roots
    else:
        consumed = tuple(roots[i] for i in recipe.consumed)
        s = subst
        for m, node in zip((m for layer in entry.left for m in layer), consumed):
            s = unify(m, node.category, s, constants)
        item = make_item(entry, s, consumed, obs, constants)
        others = tuple(r for r in roots if r not in consumed)
    for i, k in recipe.fills:
        w = others[i]
        item = fill(w, k, item, unify(w.layers[0][k], item.category, {}, constants))
        others = others[:i] + others[i + 1:]
    return others, item


def _weighed(out: list[Placing], others: tuple[Root, ...], placed: Root, joined: int | None,
             weigh: Callable[[tuple[Root, ...], int | None], tuple[tuple, float, int]],
             inert: Callable[[Node], bool], memo: StepMemo) -> bool:
    """Append the placing to `out` if some goal instance can hold its roots (`within` the bound); True if so."""
    roots = others + (placed,)
    key, lw, kid = within(weigh, roots, joined, memo)
    if lw == -math.inf:
        return False
    finished = finishes(others, placed, inert)
    out.append(Placing(key, lw, kid, finished, done_item(placed) if finished else None, [others, placed, roots]))
    return True


def build(explanation: Explanation, move: Move, log_p: float, is_goal: Callable[[str], bool],
          kinds: tuple[int, ...] | None = None, done_key: tuple | None = None) -> Explanation:
    """The explanation `move` makes of `explanation`: its group `gi` (None: a new one) changed as the placing
    says, or finished (`finishes`). `kinds` and `done_key`, when given, are the new explanation's (its
    signature, as `pack.signature_after` told it: they are not made again)."""
    gi, placing, gs = move.gi, move.placing, explanation.groups
    if placing.finished:
        rest = gs if gi is None else gs[:gi] + gs[gi + 1:]
        placed = placing.placed
        return explanation.finish(placed, rest, log_p, placing.log_weight, is_goal(placed.category.name),
                                  kinds_after(explanation, gi, None) if kinds is None else kinds, done_key)
    made = placing.made
    if len(made) == 4:                      # built before from this placing: the same group object
        group = made[3]
    else:
        if len(made) == 1:
            _make(made)
        group = _new(Group, (made[2], placing.key, placing.log_weight, placing.kid))
        made.append(group)
    groups = gs + (group,) if gi is None else gs[:gi] + (group,) + gs[gi + 1:]
    return _new(Explanation, (groups, explanation.done, explanation.log_choice + log_p, explanation.log_done,
                              explanation.done_key, explanation.done_names, explanation.done_examples,
                              kinds_after(explanation, gi, placing.kid) if kinds is None else kinds))


def _kinds(groups: tuple[Group, ...]) -> tuple[int, ...]:
    return tuple(sorted(g.kid for g in groups))
