"""`plan` and `enumerate_plans`: the search (`dsl.htn.search`) followed by the independent checker
(`dsl.htn.verdict`, then `dsl.htn.checker` to diagnose), so that every plan handed out is verified."""
from __future__ import annotations

from typing import Iterator

from dsl.core import Domain, MgError, Span, TaskNetwork, cyclic_gc_paused, error
from dsl.htn.checker import check_plan
from dsl.htn.result import GroundAction, Plan
from dsl.htn.search import MAX_DEPTH, MAX_NODES, Limits, _Search
from dsl.htn.tasks import check_network
from dsl.htn.verdict import result_is_valid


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
