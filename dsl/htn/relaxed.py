"""A delete-relaxed estimate towards a problem's goal: the FF heuristic (Hoffmann & Nebel, JAIR 2001) over the
ground actions of a model, for the progression search's goal-aware component.

A task network says what to do; a ``:goal`` (`dsl.hddl` makes it a last primitive task whose precondition is
the goal) says what must hold when it is done. When the methods leave the choice open ("move, open or pick up
something, then recurse" — a recursion whose base case has no subtasks), the task-decomposition estimate is
blind: every network costs about the same. As PANDA's progression search combines HTN and classical
heuristics (Höller et al., JAIR 2020), `GoalEstimate` gives the length of a relaxed plan from the state to the
*goal facts* (the positive preconditions of the initial network's primitive tasks that nothing follows), and
the search takes the larger of it and the decomposition estimate.

The relaxed plan is read off best supporters found by a Dijkstra search over facts with h_add costs (Keyder &
Geffner 2008: FF's plan extraction on h_add supporters), restricted to the actions relevant to the goal
(those that add a fact the goal needs, transitively through their preconditions). Negative preconditions are
ignored (the relaxation); an action with alternative preconditions (``exists``) counts as one relaxed action
per alternative. A state from which the relaxation cannot reach the goal is a dead end (`DEAD_END`): no
action of the model can bring it about, so no plan goes through it.

Estimates are kept per state (`GoalEstimate.cache`): a progression search meets one state in many networks.
When a model has no goal facts, `goal_estimate` returns None and the search pays nothing.
"""
from __future__ import annotations

import heapq
from typing import NamedTuple

from dsl.htn.grounding import INFINITE, GroundModel

DEAD_END = INFINITE
"""`GoalEstimate`'s value for a state from which no relaxed plan reaches the goal."""


class _Relaxed(NamedTuple):
    """One relaxed action: its positive preconditions and add effects as fact indices."""

    pre: tuple[int, ...]
    add: tuple[int, ...]


def _bits(mask: int) -> list[int]:
    """The indices of the set bits of `mask`, lowest first.

    >>> _bits(0b10110)
    [1, 2, 4]
    """
    out = []
    while mask:
        low = mask & -mask
        out.append(low.bit_length() - 1)
        mask ^= low
    return out


def goal_tasks(model: GroundModel) -> tuple[int, ...]:
    """The positions in the initial network (`GroundModel.root`, also the tasks' ids in a partial-order
    search) of its primitive tasks that no task of the network follows, and whose precondition is one
    conjunction (a ``:goal`` read by `dsl.hddl` is one, ordered after everything)."""
    followed = {a for a, _ in model.root_order}
    out = []
    for position, t in enumerate(model.root):
        if t < 0 or position in followed:
            continue
        a = model.action_of[t]
        if a >= 0 and not model.actions[a].more and model.actions[a].pre:
            out.append(position)
    return tuple(out)


def goal_facts(model: GroundModel) -> int:
    """The goal as a fact mask: the positive preconditions of the `goal_tasks`; 0 if there are none."""
    goal = 0
    for position in goal_tasks(model):
        goal |= model.actions[model.action_of[model.root[position]]].pre
    return goal


class GoalEstimate:
    """``estimate(state)``: the number of actions of a delete-relaxed plan from `state` to the goal facts
    (0 when they hold, `DEAD_END` when no relaxed plan exists), cached per state.

    The relaxed planning graph is built in layers (FF's: an action fires in the layer after its last
    precondition is reached, the first achiever of a fact is its supporter), on integer lists, stopping at
    the layer that holds every goal fact; the relaxed plan is the supporters of the goal facts and of their
    preconditions, each counted once."""

    def __init__(self, model: GroundModel, goal: int):
        self.goal = goal
        relaxed, complements = _relaxed_actions(model)
        relevant = _relevant(relaxed, goal)
        n = len(model.facts)
        size = n + len(complements)
        self.pre = [a.pre for a in relevant]
        self.add = [a.add for a in relevant]
        self.users: list[list[int]] = [[] for _ in range(size)]
        self.free: list[int] = []                   # relaxed actions without preconditions
        for r, action in enumerate(relevant):
            if not action.pre:
                self.free.append(r)
            for f in action.pre:
                self.users[f].append(r)
        self.needed = [len(a.pre) for a in relevant]
        used = {f for a in relevant for f in a.pre}
        # the state's facts the relaxation reads: the preconditions, and the goal (a goal fact that holds must
        # be known to hold, or reaching it again would count as reaching an open goal)
        self.tested = sum(1 << f for f in used if f < n) | goal
        # the complement facts the relevant actions test, as (fact, its complement's index)
        self.complements = tuple((f, n + j) for j, f in enumerate(complements) if n + j in used)
        self.unreached = [-1] * size
        self.is_goal = [False] * size
        for f in _bits(goal):
            self.is_goal[f] = True
        self.chunks: dict[int, list[int]] = {}
        self.cache: dict[int, int] = {}

    def __call__(self, state: int) -> int:
        h = self.cache.get(state)
        if h is None:
            h = self.cache[state] = self._ff(state)
        return h

    def facts_of(self, mask: int) -> list[int]:
        """The set bits of `mask` (`_bits`), a byte at a time through a memo of each byte's bits at its place."""
        out: list[int] = []
        chunks = self.chunks
        for k, b in enumerate(mask.to_bytes((mask.bit_length() + 7) >> 3, "little")):
            if b:
                key = k << 8 | b
                bits = chunks.get(key)
                if bits is None:
                    bits = chunks[key] = [8 * k + i for i in range(8) if b >> i & 1]
                out.extend(bits)
        return out

    def _ff(self, state: int) -> int:
        missing = self.goal & ~state
        if not missing:
            return 0
        pre, add, users, is_goal = self.pre, self.add, self.users, self.is_goal
        level = self.unreached[:]
        supporter = self.unreached[:]
        waiting = self.needed[:]
        layer = self.facts_of(state & self.tested)
        for f, c in self.complements:
            if not state >> f & 1:
                layer.append(c)
        for f in layer:
            level[f] = 0
        open_goals = bin(missing).count("1")
        fired = list(self.free)                 # (actions without preconditions fire in the first layer)
        depth = 0
        while True:
            for f in layer:                     # the facts first reached at `depth`
                for r in users[f]:
                    waiting[r] -= 1
                    if not waiting[r]:
                        fired.append(r)
            following = []
            for r in fired:
                for g in add[r]:
                    if level[g] < 0:
                        level[g] = depth + 1
                        supporter[g] = r
                        following.append(g)
                        if is_goal[g]:
                            open_goals -= 1
            if not open_goals:
                break
            if not following:
                return DEAD_END
            layer, fired = following, []
            depth += 1
        # FF's extraction: the supporters of the open goals, and of their preconditions, each once
        plan: set[int] = set()
        todo = self.facts_of(missing)
        done: set[int] = set()
        while todo:
            f = todo.pop()
            if level[f] == 0 or f in done:
                continue
            done.add(f)
            r = supporter[f]
            if r not in plan:
                plan.add(r)
                todo.extend(pre[r])
        return len(plan)


def _relaxed_actions(model: GroundModel) -> tuple[list[_Relaxed], list[int]]:
    """Every action of the model as relaxed actions, and the facts that occur in a negative precondition.

    A negative precondition ``not f`` becomes a positive one on a complement fact ``f̄`` (index ``n + j``
    for the j-th such fact, n the model's fact count), which holds in a state without ``f`` and which an
    action deleting ``f`` adds: so a door must be opened before the relaxation walks through it."""
    n = len(model.facts)
    negated = 0
    for action in model.actions:
        negated |= action.neg
        for _, neg in action.more:
            negated |= neg
    complements = _bits(negated)
    complement = {f: n + j for j, f in enumerate(complements)}
    relaxed: list[_Relaxed] = []
    for action in model.actions:
        add = _bits(action.add) + [complement[f] for f in _bits(action.delete) if f in complement]
        if not add:
            continue
        for pre, neg in ((action.pre, action.neg), *action.more):
            relaxed.append(_Relaxed(tuple(_bits(pre) + [complement[f] for f in _bits(neg)]), tuple(add)))
    return relaxed, complements


def _relevant(relaxed: list[_Relaxed], goal: int) -> list[_Relaxed]:
    """The relaxed actions that add a fact the goal needs, directly or through preconditions of such actions."""
    adders: dict[int, list[int]] = {}
    for r, action in enumerate(relaxed):
        for f in action.add:
            adders.setdefault(f, []).append(r)
    keep: set[int] = set()
    needed = set(_bits(goal))
    todo = list(needed)
    while todo:
        f = todo.pop()
        for r in adders.get(f, ()):
            if r in keep:
                continue
            keep.add(r)
            for g in relaxed[r].pre:
                if g not in needed:
                    needed.add(g)
                    todo.append(g)
    return [relaxed[r] for r in sorted(keep)]


def goal_estimate(model: GroundModel) -> GoalEstimate | None:
    """The goal-aware estimate of `model`, or None when its network has no goal facts (nothing to add)."""
    goal = goal_facts(model)
    return GoalEstimate(model, goal) if goal else None
