"""HTN planning (seed 000, Section V.B; Definitions 1–7 with DESIGN.md's errata).

Public entry points (plain functions over IR values):

``plan(domain, network, *, max_nodes=MAX_NODES, max_depth=MAX_DEPTH) -> Plan``
    Partial-order forward decomposition with backtracking (`dsl.htn.search`; on sequences, `dsl.htn.sequential`,
    when the network and its methods are totally ordered — the same search). Returns the first plan found,
    with its decomposition tree, **after `dsl.htn.checker` has verified it** (``plan.verified`` is True). Raises
    `NoPlan` (an `MgError`, ``.failure`` = the deepest failure: which action or method, which precondition,
    which branch) when no plan exists, and `PlanLimitExceeded` (a `LimitExceeded`) when the node limit is
    reached first ("no plan within N nodes").

``enumerate_plans(domain, network, limit, *, max_length=None, max_nodes=MAX_NODES, max_depth=MAX_DEPTH)``
    Yields up to `limit` plans with **distinct action sequences**, each verified, in depth-first order. With
    `max_length`, only plans of at most that many actions (branches that cannot fit are pruned), which makes
    the enumeration exhaustive for recursive domains as long as the node limit holds: when it yields fewer
    than `limit` plans and does not raise, those are all the plans of at most `max_length` actions (up to
    branches that repeat a (state, network) pair with no action in between, which yield nothing new).
    Raises `PlanLimitExceeded` when the node limit is reached; plans yielded before stay valid. Used by the
    verifier and by the recognizer's round-trip tests.

``decompose(network, label, method, binding) -> TaskNetwork``
    Definition 5 (inherited orderings only to the new subtasks), a pure function.

``parse_task(text) -> TaskInstance`` / ``task_network(domain, tasks) -> TaskNetwork``
    ``pick_up(block1)`` → a one-task (or sequential) network, checked against the domain.

Values: `State`, `Plan`, `TreeNode`, `GroundAction`, `Failure` (all with ``to_json``). Semantics, limits and
affordances are described in docs/language.md, section "HTN planning".
"""
from __future__ import annotations

from typing import Iterator

from dsl.core.diagnostics import MgError, Span, error
from dsl.core.gcpause import cyclic_gc_paused
from dsl.core.ir import Domain
from dsl.htn.checker import check_plan
from dsl.htn.verdict import result_is_valid
from dsl.core.network import TaskNetwork
from dsl.htn.decompose import decompose
from dsl.htn.result import Failure, GroundAction, Plan, TreeNode
from dsl.htn.search import MAX_DEPTH, MAX_NODES, Limits, NoPlan, PlanLimitExceeded, _Search
from dsl.htn.state import State
from dsl.htn.tasks import check_network, parse_task, task_network

__all__ = ["plan", "enumerate_plans", "decompose", "parse_task", "task_network", "check_network",
           "State", "Plan", "TreeNode", "GroundAction", "Failure", "NoPlan", "PlanLimitExceeded",
           "MAX_NODES", "MAX_DEPTH", "Limits"]


def _verified(domain: Domain, found: Plan) -> Plan:
    # the independent checker (shares no code with the search): its verdict on the plan as it is, and, only
    # if that is no, the diagnosis of the plan's JSON
    if result_is_valid(domain, found.actions, found.tree, found.network):
        return Plan(found.actions, found.tree, found.network, True, found.nodes)
    problems = check_plan(domain, found.to_json())     # (the verdict may say no to what is valid: sound only)
    if problems:
        raise MgError([error("E309", f"internal error: the planner produced a plan the checker rejects: {p}",
                             Span.unknown(domain.source)) for p in problems])
    return Plan(found.actions, found.tree, found.network, True, found.nodes)


def plan(domain: Domain, network: TaskNetwork, *, max_nodes: int = MAX_NODES,
         max_depth: int = MAX_DEPTH) -> Plan:
    """The first plan for `network` in `domain`, verified; see the module docstring."""
    check_network(domain, network)
    search = _Search(domain, network, Limits(max_nodes, max_depth), None)
    with cyclic_gc_paused():        # the search allocates many objects and no cycles (dsl.core.gcpause)
        for found in search.run(enumerate_all=False, max_length=None):
            return _verified(domain, found)
    raise search.no_plan()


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
