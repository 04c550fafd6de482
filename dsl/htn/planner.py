"""`plan` and `enumerate_plans`: the searches (`dsl.htn.search`, `dsl.htn.progression`) followed by the independent
checker (`dsl.htn.verdict`, then `dsl.htn.checker` to diagnose), so that every plan handed out is verified.

`plan` runs a **portfolio** within one budget (nodes, an optional deadline, a memory ceiling):

1. the lifted depth-first search (forward decomposition with backtracking, `dsl.htn.search`). It wins where
   the domain's methods say what to do (SHOP-style domains, the shipped grammars, blocks worlds) and explains
   failures best (the deepest failure). If it exhausts its space without cutting a branch at ``max_depth``,
   there is no plan, and it says why;
2. grounding with reachability (`dsl.htn.grounding`, once, before the first turn of the next search) —
   which may already prove that there is no plan — and the greedy best-first progression search on the
   ground model (`dsl.htn.progression`). Its space is finite (visited states and networks are pruned), so when
   it is exhausted there is no plan.

They take turns (`_Portfolio`): `FIRST_SLICE` nodes or `FIRST_SLICE_SECONDS` of CPU time each, whichever
comes first, both doubling every round, the progression search's growing `PROGRESSION_GROWTH` times faster
(it gets most of a long budget), until one of them finds a plan or proves there is none, or the node budget
(shared), the deadline or the memory ceiling is reached.
A search that stops at its own limit (the depth-first search's ``max_depth``; grounding past
`dsl.htn.grounding.MAX_GROUND`) leaves the turns to the other.

``strategy="depth-first"`` or ``"progression"`` runs one of them alone, with the whole budget.
"""
from __future__ import annotations

import gc
import time
from typing import Iterator

from dsl.core import Domain, MgError, Span, TaskNetwork, cyclic_gc_paused, error
from dsl.htn.checker import check_plan
from dsl.htn.ground_tree import plan_of
from dsl.htn.grounding import GroundingTooLarge, ground
from dsl.htn.budget import BudgetExhausted, SearchBudget
from dsl.htn.progression import Progression
from dsl.htn.result import GroundAction, Plan
from dsl.htn.search import (MAX_DEPTH, MAX_MEMORY_MB, MAX_NODES, Limits, NoPlan, PlanLimitExceeded, _Search,
                            limit_message, _show_network)
from dsl.htn.tasks import check_network
from dsl.htn.verdict import result_is_valid

STRATEGIES = ("portfolio", "depth-first", "progression")
"""`plan`'s ``strategy`` values (``mgc plan --search``)."""


def _verified(domain: Domain, found: Plan) -> Plan:
    # the independent checker (shares no code with the search): its verdict on the plan as it is, and, only
    # if that is no, the diagnosis of the plan's JSON
    if result_is_valid(domain, found.actions, found.tree, found.network):
        return Plan(found.actions, found.tree, found.network, True, found.nodes, found.search, found.ground)
    problems = check_plan(domain, found.to_json())     # (the verdict may say no to what is valid: sound only)
    if problems:
        raise MgError([error("E309", f"internal error: the planner produced a plan the checker rejects: {p}",
                             Span.unknown(domain.source)) for p in problems])
    return Plan(found.actions, found.tree, found.network, True, found.nodes, found.search, found.ground)


def plan(domain: Domain, network: TaskNetwork, *, max_nodes: int = MAX_NODES, max_depth: int = MAX_DEPTH,
         max_memory_mb: int | None = MAX_MEMORY_MB, timeout: float | None = None,
         strategy: str = "portfolio") -> Plan:
    """The first plan for `network` in `domain`, verified; see the module docstring. Raises `NoPlan` (E302),
    or `PlanLimitExceeded` when the nodes (E303), the memory (E306) or the time (E307) run out first."""
    if strategy not in STRATEGIES:
        raise ValueError(f"strategy must be one of {STRATEGIES}, not {strategy!r}")
    check_network(domain, network)
    deadline = time.process_time() + timeout if timeout is not None else None
    memory = max_memory_mb << 20 if max_memory_mb is not None else None
    limits = Limits(max_nodes, max_depth, deadline, memory)
    with cyclic_gc_paused():        # the searches allocate many objects and no cycles (dsl.core.gcpause)
        return _Portfolio(domain, network, limits, strategy).run()


FIRST_SLICE_SECONDS = 0.5
"""CPU seconds of each search's first turn, if it uses its `FIRST_SLICE` nodes no sooner (the turns double):
a search whose nodes are expensive (large partial-order networks) gives its turn up in time too."""

FIRST_SLICE = 20_000
"""Nodes of each search's first turn in the portfolio (the turns double): the depth-first search solves what it solves
at all (the shipped grammars, SHOP-style domains) well within it, so the plans of `.mg` domains stay the ones it
finds, and it costs a fraction of a second where the heuristic search is needed."""


PROGRESSION_GROWTH = 2
"""How much more the progression search's turns grow each round than the depth-first search's (both double;
the progression search's are multiplied by this once more per round: 1, 2, 4, … times the depth-first turn).
The depth-first search wins what it wins at all within its first turns (a domain whose methods say what to
do); past them its chances fall — one wrong choice near the root is searched to exhaustion — while the
heuristic search's grow with its budget, so it gets most of a long budget: about 0.5 + 1 + 2 + 4 CPU s of the
depth-first search against 0.5 + 2 + 8 + 32 of the progression search."""


class _Portfolio:
    """The searches of `plan`, run in turns on slices of the node budget that double each round (so that the
    nodes spent are at most about twice those of the search that wins), until one finds a plan, one proves
    there is none, or the budget is spent."""

    def __init__(self, domain: Domain, network: TaskNetwork, limits: Limits, strategy: str):
        self.domain, self.network, self.limits = domain, network, limits
        self.where = Span.unknown(domain.source)
        self.first = _Search(domain, network, limits, None)
        if strategy == "portfolio" and limits.max_memory is not None:
            # the depth-first search may use a quarter of the memory: past it, it gives its turns to the other
            self.first.max_memory = limits.max_memory // 4
        self.strategy = strategy
        self.depth_first = self.first.run(enumerate_all=False, max_length=None) if strategy != "progression" else None
        self.progression: Progression | None = None
        self.steps = None
        self.grounded = strategy == "depth-first"       # (nothing to ground: the progression search is off)
        self.model = None
        self.stopped: MgError | None = None            # why the depth-first search stopped, for the notes
        self.ungrounded: GroundingTooLarge | None = None  # why the progression search could not start

    def used(self) -> int:
        return self.first.nodes + (self.progression.nodes if self.progression is not None else 0)

    def run(self) -> Plan:
        slice_nodes, slice_seconds = FIRST_SLICE, FIRST_SLICE_SECONDS
        share = 1                       # the progression search's turn, in depth-first turns (see PROGRESSION_GROWTH)
        while self.depth_first is not None or self.steps is not None or not self.grounded:
            if self.limits.max_nodes - self.used() <= 0:
                break
            if self.depth_first is not None:
                found = self.turn_depth_first(min(slice_nodes, self.limits.max_nodes - self.used()), slice_seconds)
                if found is not None:
                    return _verified(self.domain, found)
            if self.limits.max_nodes - self.used() <= 0:
                break
            if not self.grounded:
                self.ground()
            if self.steps is not None:
                found = self.turn_progression(min(slice_nodes * share, self.limits.max_nodes - self.used()),
                                              slice_seconds * share)
                if found is not None:
                    return found
                share *= PROGRESSION_GROWTH
            slice_nodes *= 2
            slice_seconds *= 2
        if self.used() < self.limits.max_nodes:
            self.stopped_early()
        raise PlanLimitExceeded(limit_message("nodes", self.limits, self.network), self.first.best,
                                self.notes(), self.where, "nodes")

    def stopped_early(self) -> None:
        """Both searches stopped with nodes of the budget left: raise what stopped them, not E303.

        The depth-first search stops at a depth cut (E302, nothing else is left) or at its share of the memory
        (E306); the progression search may never have started (its ground model too large, E308, said in a
        note)."""
        if isinstance(self.stopped, NoPlan):
            raise self.stopped          # the depth-first search cut at max_depth, and nothing else is left
        if isinstance(self.stopped, PlanLimitExceeded):
            notes = self.notes()
            if self.ungrounded is not None:
                share = (self.first.max_memory or 0) >> 20
                notes += (f"the depth-first search stopped at its share of the memory ({share} MiB); the heuristic "
                          f"search could not start: {self.ungrounded.diagnostics[0].message}",)
            raise PlanLimitExceeded(limit_message(self.stopped.which, self.limits, self.network), self.first.best,
                                    notes, self.where, self.stopped.which)

    def notes(self) -> tuple[str, ...]:
        if self.first.best is not None:
            return (f"deepest failure: {self.first.best.describe()}",)
        return _notes(self.stopped) if self.stopped is not None else ()

    def turn_depth_first(self, nodes: int, seconds: float) -> Plan | None:
        search = self.first
        search.pause_at = search.nodes + nodes
        search.pause_time = time.process_time() + seconds if self.strategy == "portfolio" else None
        try:
            found = next(self.depth_first)
        except StopIteration:
            self.depth_first = None
            if not search.depth_cut:
                raise search.no_plan() from None         # the whole space searched: there is no plan
            self.stopped = search.no_plan()
            return None
        except PlanLimitExceeded as exc:
            if exc.which == "time" or (exc.which == "memory" and self.strategy != "portfolio"):
                raise
            self.depth_first.close()        # (its stack and visited set are freed)
            self.depth_first = None
            self.stopped = exc
            gc.collect()
            return None
        return found

    def ground(self) -> None:
        self.grounded = True
        try:
            self.model = ground(self.domain, self.network, self.limits.deadline)
        except GroundingTooLarge as exc:
            if self.limits.deadline is not None and time.process_time() > self.limits.deadline:
                raise PlanLimitExceeded(limit_message("time", self.limits, self.network), self.first.best,
                                        self.notes(), self.where, "time") from None
            self.ungrounded = exc       # (the depth-first search goes on alone)
            return
        model = self.model
        if any(t < 0 for t in model.root):
            missing = [str(self.network.alpha[l]) for l, t in zip(model.root_labels, model.root) if t < 0]
            raise NoPlan(f"no plan for {_show_network(self.network)}: no decomposition of {', '.join(missing)} "
                         f"into actions is reachable from the initial state (even ignoring delete effects)",
                         self.first.best, self.notes(), self.where)
        self.progression = Progression(model, SearchBudget(self.limits.max_nodes, self.limits.deadline,
                                                           self.limits.max_memory, self.limits.max_depth))
        self.steps = self.progression.run()

    def turn_progression(self, nodes: int, seconds: float) -> Plan | None:
        run = self.progression
        run.pause_at = run.nodes + nodes
        run.pause_time = time.process_time() + seconds if self.strategy == "portfolio" else None
        try:
            found = next(self.steps)
        except StopIteration:
            size = self.model.size()
            if run.depth_cut:           # not a proof: a branch was cut at max_depth
                if isinstance(self.stopped, NoPlan):
                    raise self.stopped from None
                self.steps = None
                return None
            raise NoPlan(f"no plan for {_show_network(self.network)}: the heuristic search exhausted the ground "
                         f"model ({size['actions']} actions, {size['methods']} methods)", self.first.best,
                         self.notes(), self.where) from None
        except BudgetExhausted as exc:
            if exc.which != "nodes":
                raise PlanLimitExceeded(limit_message(exc.which, self.limits, self.network), self.first.best,
                                        self.notes(), self.where, exc.which) from None
            self.steps = None
            return None
        if found is None:
            return None
        result = plan_of(self.model, found, self.network, self.used())
        result = Plan(result.actions, result.tree, self.network, False, self.used(), "progression",
                      self.model.size())
        return _verified(self.domain, result)


def _notes(exc: MgError) -> tuple[str, ...]:
    """The depth-first search's own note (its deepest failure), to carry into a later failure."""
    out = []
    for d in exc.diagnostics:
        out.extend(n for n in d.notes)
        if not d.notes:
            out.append(f"depth-first search: {d.message}")
    return tuple(out[:1])


def enumerate_plans(domain: Domain, network: TaskNetwork, limit: int, *, max_length: int | None = None,
                    max_nodes: int = MAX_NODES, max_depth: int = MAX_DEPTH) -> Iterator[Plan]:
    """Up to `limit` verified plans with distinct action sequences; see the module docstring."""
    check_network(domain, network)
    if limit <= 0:
        return
    search = _Search(domain, network, Limits(max_nodes, max_depth), None)
    seen: set[tuple[GroundAction, ...]] = set()
    for found in search.run(enumerate_all=True, max_length=max_length):
        if found.actions in seen:
            continue
        seen.add(found.actions)
        yield _verified(domain, found)
        if len(seen) >= limit:
            return
