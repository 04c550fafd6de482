"""The totally ordered search (`dsl.htn.sequential`) is the partial-order search on chains, step for step.

Both loops run side by side (`_Search(..., sequential=False)` forces the general one) and must agree on
everything a caller sees: the plans in order, their trees, the node counts, and — when there is no plan — the
error, its message and its deepest failure.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import dsl
from dsl.core.diagnostics import MgError
from dsl.htn import parse_task, task_network
from dsl.htn.compiled import chain_order, compile_domain
from dsl.htn.search import Limits, _Search
from dsl.htn.sequential import sequential_order
from dsl.core.ir import Atom, Domain, Method, Operator, Param, PredicateDecl, Subtask, TaskDecl
from dsl.core.network import TaskInstance, TaskNetwork
from tests.htn_domains import loop_domain, pick_up_domain, stack_domain

ROOT = Path(__file__).resolve().parents[1]


def outcome(domain: Domain, network: TaskNetwork, sequential: bool, enumerate_all: bool = False,
            max_length: int | None = None, max_nodes: int = 2_000, max_depth: int = 60):
    """What a caller sees of one search: every plan (JSON) with the node count when it was found, then how
    the search ended (exhausted, or the error with its failure)."""
    search = _Search(domain, network, Limits(max_nodes, max_depth), None, sequential=sequential)
    assert (search.chain is not None) == sequential
    seen = []
    try:
        for found in search.run(enumerate_all=enumerate_all, max_length=max_length):
            seen.append((found.to_json(), found.nodes))
            if not enumerate_all:
                break
        else:
            error = search.no_plan()
            seen.append(("no plan", str(error), _failure(error)))
    except MgError as error:
        seen.append(("error", str(error), _failure(error)))
    return seen


def _failure(error) -> dict | None:
    failure = getattr(error, "failure", None)
    return failure and dict(failure.to_json(), depth=failure.depth)


def same_both_ways(domain: Domain, network: TaskNetwork, **kw) -> list:
    assert sequential_order(compile_domain(domain), network) is not None
    general = outcome(domain, network, False, **kw)
    assert outcome(domain, network, True, **kw) == general
    return general


# ---------------------------------------------------------------------------------------------- chain_order

def test_chain_order_recognises_exactly_the_total_orders():
    assert chain_order([], ()) == []
    assert chain_order(["a"], ()) == ["a"]
    assert chain_order(["a", "b", "c"], [("c", "a"), ("a", "b")]) == ["c", "a", "b"]
    assert chain_order(["a", "b", "c"], [("a", "b"), ("b", "c"), ("a", "c")]) == ["a", "b", "c"]
    assert chain_order(["a", "b"], ()) is None                          # unordered
    assert chain_order(["a", "b", "c"], [("a", "b"), ("a", "c")]) is None  # b, c unordered
    assert chain_order(["a", "b"], [("a", "b"), ("b", "a")]) is None      # a cycle


def test_which_searches_run_on_sequences():
    blocks = dsl.load(str(ROOT / "benchmarks" / "blocks" / "bw_05_1.mg"))
    assert sequential_order(compile_domain(blocks), task_network(blocks, [parse_task("solve")])) == ["t1"]
    # the seed's pick-up: Move to and Search are unordered, so the general search runs
    pick_up = pick_up_domain()
    net = task_network(pick_up, [parse_task("pick_up(block1)")])
    assert sequential_order(compile_domain(pick_up), net) is None
    # two unordered top-level tasks
    stack = stack_domain(3)
    net = task_network(stack, [parse_task("clear_all"), parse_task("clear_all")], ordered=False)
    assert sequential_order(compile_domain(stack), net) is None


# ---------------------------------------------------------------------------------------------- fixed domains

@pytest.mark.parametrize("name", ["bw_05_1", "bw_05_2", "bw_10_1", "bw_10_2", "bw_20_1"])
def test_blocks_worlds_same_plan_tree_and_nodes(name):
    domain = dsl.load(str(ROOT / "benchmarks" / "blocks" / f"{name}.mg"))
    [(plan, nodes)] = same_both_ways(domain, task_network(domain, [parse_task("solve")]), max_nodes=200_000,
                                     max_depth=10_000)
    assert plan["plan"] and nodes > len(plan["plan"])


def test_lifted_recursion_same_plans_enumerated():
    domain = stack_domain(4)
    network = task_network(domain, [parse_task("clear_all"), parse_task("clear_all")])
    result = same_both_ways(domain, network, enumerate_all=True, max_length=6)
    assert len(result) >= 2 and result[-1][0] == "no plan"


def test_no_progress_recursion_same_limit_error():
    domain = loop_domain()
    result = same_both_ways(domain, task_network(domain, [parse_task("spin(x)")]))
    assert result[0][0] == "no plan"      # spin(x) → spin(x) is a repeated (state, network) pair: cut


def test_unsatisfiable_same_deepest_failure():
    domain = stack_domain(3)
    blocked = Domain(domain.name, types=domain.types, objects=domain.objects, predicates=domain.predicates,
                     init=domain.init, operators=domain.operators, tasks=domain.tasks,
                     methods=(Method("only", "clear_all", (), (Param("x", "block"),), (Atom("on", ("x", "x")),),
                                     (Subtask("u", "clear_all"),)),))
    [(kind, message, failure)] = same_both_ways(blocked, task_network(blocked, [parse_task("clear_all")]))
    assert kind == "no plan" and failure["method"] == "only"


# ---------------------------------------------------------------------------------------------- generated

PROPS = ("p0", "p1", "p2")
OBJECTS = ("a", "b")


def literal(variables):
    return st.builds(lambda p, v, n: Atom(p, (v,), n), st.sampled_from(PROPS), st.sampled_from(variables),
                     st.booleans())


@st.composite
def chain_method(draw, name, task, callable_tasks):
    """A method with one variable `v` (bound by its precondition or ranging over the objects), its subtasks
    in a random total order."""
    names = draw(st.lists(st.sampled_from(callable_tasks), max_size=3))
    subs = tuple(Subtask(f"s{i}", n, ("v",)) for i, n in enumerate(names))
    perm = draw(st.permutations(range(len(subs))))
    order = tuple((f"s{perm[i]}", f"s{perm[i + 1]}") for i in range(len(subs) - 1))
    pre = tuple(draw(st.lists(literal(("v",)), max_size=2)))
    return Method(name, task, (), (Param("v", "thing"),), pre, subs, order)


@st.composite
def chain_domains(draw):
    """Random lifted, totally ordered, possibly recursive domains over two objects."""
    ops = []
    for n in ("o0", "o1", "o2"):
        pre = draw(st.lists(literal(("x",)), max_size=2))
        add = draw(st.lists(st.sampled_from(PROPS), max_size=2))
        dele = draw(st.lists(st.sampled_from(PROPS), max_size=1))
        ops.append(Operator(n, (Param("x", "thing"),), tuple(pre), tuple(Atom(p, ("x",)) for p in add),
                            tuple(Atom(p, ("x",)) for p in dele)))
    tasks = ("c0", "c1")
    methods = []
    for task in tasks:
        for i in range(draw(st.integers(1, 2))):
            methods.append(draw(chain_method(f"{task}_{i}", task, ("o0", "o1", "o2") + tasks)))
    init = tuple(Atom(p, (o,)) for p, o in draw(st.sets(st.tuples(st.sampled_from(PROPS), st.sampled_from(OBJECTS)))))
    from dsl.core.ir import ObjectDecl, TypeDecl
    return Domain("chains", types=(TypeDecl("thing"),), objects=tuple(ObjectDecl(o, "thing") for o in OBJECTS),
                  predicates=tuple(PredicateDecl(p, (Param("o", "thing"),)) for p in PROPS), init=init,
                  operators=tuple(ops), tasks=tuple(TaskDecl(t) for t in tasks), methods=tuple(methods))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(chain_domains(), st.sampled_from([["c0"], ["c0", "c1"], ["c1", "o0", "c0"]]), st.booleans(),
       st.sampled_from([6, 40]))
def test_generated_chain_domains_both_searches_agree(domain, tasks, enumerate_all, max_depth):
    items = [(f"t{i}", TaskInstance(n, ("a",) if n.startswith("o") else ())) for i, n in enumerate(tasks)]
    network = TaskNetwork.build(items, [(f"t{i}", f"t{i + 1}") for i in range(len(tasks) - 1)])
    same_both_ways(domain, network, enumerate_all=enumerate_all, max_length=6 if enumerate_all else None,
                   max_nodes=400, max_depth=max_depth)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(pytest.main([__file__, "-q"]))
