"""The HTN planner (seed 000, Section V.B) through .mg files and on Domain IR values built in Python."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

import dsl
import grammars
from dsl.htn import (MAX_DEPTH, MAX_NODES, NoPlan, PlanLimitExceeded, State, enumerate_plans, parse_task, plan,
                     task_network)
from dsl.htn.ground import apply_action
from dsl.core.ir import ObjectDecl, TypeDecl, Affordance
from dsl.core.diagnostics import MgError

from htn_domains import A, SEED_PLANS, interleave_domain, network, op, pick_up_domain, stack_domain

HERE = Path(__file__).parent / "fixtures" / "htn"


def load(name: str):
    return dsl.load(str(HERE / f"{name}.mg"))


def tasks(domain, *texts: str):
    return task_network(domain, [parse_task(t) for t in texts])


def names(found) -> tuple[str, ...]:
    return tuple(a.name for a in found.actions)


def final_state(domain, found) -> State:
    state = State.from_atoms((a.predicate, a.args) for a in domain.init)
    for a in found.actions:
        state = apply_action(state, domain.operator_map[a.name], a.args)
    return state


# ------------------------------------------------------------------------------------------ the seed


def test_section_V_B_pick_up_plans_are_both_interleavings():
    """GO_TO and SEARCH in either order, then MOVE_HAND_TO, CLOSE_FINGERS, MOVE_HAND_UP — and nothing else."""
    domain = load("seed")
    net = tasks(domain, "pick_up(block1)")
    found = plan(domain, net)
    assert found.verified and names(found) in SEED_PLANS
    plans = list(enumerate_plans(domain, net, 20))
    assert {names(p) for p in plans} == SEED_PLANS
    assert all(p.verified and all(a.args == ("block1",) for a in p.actions) for p in plans)


def test_section_V_B_pick_up_plans_from_python_ir():
    domain = pick_up_domain()
    plans = list(enumerate_plans(domain, network("g: pick_up(block1)"), 20))
    assert {names(p) for p in plans} == SEED_PLANS


def test_section_V_B_decomposition_tree():
    domain = load("seed")
    found = plan(domain, tasks(domain, "pick_up(block1)"))
    (root,) = found.tree
    assert (root.label, root.method, dict(root.binding), root.at) == ("t1", "m_pickup", {"o": "block1"}, 0)
    labels = {c.label: c for c in root.children}
    assert set(labels) == {"move_to", "search", "grasp", "lift_up"}
    grasp = labels["grasp"]
    assert grasp.method == "m_grasp" and [c.label for c in grasp.children] == ["reach_out", "close_fingers"]
    assert [leaf.step for leaf in grasp.leaves()] == [2, 3] and labels["lift_up"].step == 4
    doc = found.to_json()
    assert doc["verified"] is True and doc["tree"][0]["children"][2]["method"] == "m_grasp"


def test_shipped_pick_up_grammar_plans():
    """Section V: GO_TO and SEARCH are unordered, then MOVE_HAND_TO, CLOSE_FINGERS, MOVE_HAND_UP."""
    domain = dsl.load(str(grammars.path("pick_up.mg")))
    net = tasks(domain, "pick_up(block1)")
    plans = list(enumerate_plans(domain, net, 20))
    assert sorted(names(p) for p in plans) == [
        ("GO_TO", "SEARCH", "MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"),
        ("SEARCH", "GO_TO", "MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"),
    ]
    assert all(final_state(domain, p).holds("lifted", ("block1",)) for p in plans)


# ------------------------------------------------------------------------------------------ interleaving


def test_only_interleaved_plans_are_found():
    for domain in (load("interleave"), interleave_domain()):
        net = tasks(domain, "both(x)")
        found = plan(domain, net)
        assert [str(a) for a in found.actions] == ["a1(x)", "b1(x)", "a2(x)", "b2(x)"]
        assert [names(p) for p in enumerate_plans(domain, net, 10)] == [("a1", "b1", "a2", "b2")]


def test_interleaving_of_two_goals():
    """Two pick-ups unordered at the top: their steps may interleave, and every such plan is found."""
    domain = load("seed")
    net = task_network(domain, [parse_task("pick_up(block1)"), parse_task("pick_up(block2)")], ordered=False)
    plans = list(enumerate_plans(domain, net, 10_000))
    mixed = [p for p in plans if {a.args[0] for a in p.actions[:2]} == {"block1", "block2"}]
    assert mixed, "some plan starts with steps of both goals"
    assert len({tuple(map(str, p.actions)) for p in plans}) == len(plans)
    # 10 actions, each goal's 5 in one of its 2 orders, interleaved: C(10,5) * 2 * 2 = 1008 sequences,
    # restricted by each goal's partial order only.
    assert len(plans) == 1008


# ------------------------------------------------------------------------------------------ lifted


def test_lifted_unification_with_several_objects():
    domain = load("deliver")
    found = plan(domain, tasks(domain, "deliver(p1)", "deliver(p2)", "deliver(p3)"))
    end = final_state(domain, found)
    assert all(end.holds("delivered", (p,)) for p in ("p1", "p2", "p3"))
    assert all(end.holds("at", (p, l)) for p, l in (("p1", "d3"), ("p2", "d1"), ("p3", "d2")))
    first = found.tree[0]
    binding = dict(first.binding)
    assert binding["p"] == "p1" and binding["l"] == "d1" and binding["m"] == "d3" and binding["t"] in ("t1", "t2")


def test_enumerated_plans_use_every_truck():
    domain = load("deliver")
    plans = list(enumerate_plans(domain, tasks(domain, "deliver(p2)"), 50, max_length=6))
    trucks = {a.args[1] for p in plans for a in p.actions if a.name == "load"}
    assert trucks == {"t1", "t2"}
    assert all(len(p.actions) <= 6 for p in plans)
    assert len({names(p) + tuple(a.args for a in p.actions) for p in plans}) == len(plans)


def test_subtypes_bind_method_variables():
    domain = stack_domain(4)
    found = plan(domain, network("g: clear_all()"))
    assert [str(a) for a in found.actions] == ["unstack(b4, b3)", "unstack(b3, b2)", "unstack(b2, b1)"]
    assert [dict(n.binding) for n in found.tree[:1]] == [{"x": "b4", "y": "b3"}]


def test_negative_precondition_blocks_a_repeated_action():
    domain = load("seed")
    with pytest.raises(NoPlan) as info:
        plan(domain, tasks(domain, "GO_TO(block1)", "GO_TO(block1)"))
    failure = info.value.failure
    assert failure.kind == "precondition" and failure.literal == "not near(block1)"
    assert [str(a) for a in failure.done] == ["GO_TO(block1)"]


# ------------------------------------------------------------------------------------------ limits


def test_limits_are_named_constants():
    assert MAX_NODES > 10_000 and MAX_DEPTH > 100


def test_loop_of_identical_pairs_is_cut():
    domain = load("loop")
    with pytest.raises(NoPlan) as info:
        plan(domain, tasks(domain, "spin(x)"))
    assert "no plan for spin(x)" in str(info.value)


def test_unbounded_recursion_stops_at_the_node_limit():
    domain = load("loop")
    with pytest.raises(PlanLimitExceeded) as info:
        plan(domain, tasks(domain, "grow(x)"), max_nodes=40)
    message = str(info.value)
    assert "no plan within 40 nodes" in message and "--max-nodes" in message


def test_depth_limit_names_its_option():
    domain = load("deliver")
    with pytest.raises(NoPlan) as info:
        plan(domain, tasks(domain, "deliver(p1)"), max_depth=3)
    assert "no plan within depth 3" in str(info.value) and "--max-depth" in str(info.value)
    assert plan(domain, tasks(domain, "deliver(p1)"), max_depth=30).verified


def test_enumeration_respects_its_limit():
    domain = load("seed")
    assert len(list(enumerate_plans(domain, tasks(domain, "pick_up(block1)"), 1))) == 1
    assert list(enumerate_plans(domain, tasks(domain, "pick_up(block1)"), 5, max_length=4)) == []


# ------------------------------------------------------------------------------------------ explanations


def test_no_plan_reports_the_deepest_failure():
    domain = pick_up_domain()
    ops = tuple(op("MOVE_HAND_TO", "o: object", pre=[A("near", "o"), A("located", "o"), A("wooden", "o")],
                   add=[A("hand_at", "o")]) if o.name == "MOVE_HAND_TO" else o for o in domain.operators)
    domain = dataclasses.replace(domain, operators=ops)
    with pytest.raises(NoPlan) as info:
        plan(domain, network("g: pick_up(block1)"))
    f = info.value.failure
    assert (f.kind, str(f.task), f.literal) == ("precondition", "MOVE_HAND_TO(block1)", "wooden(block1)")
    assert {str(a) for a in f.done} == {"GO_TO(block1)", "SEARCH(block1)"}
    assert f.branch == ("pick_up(block1) by pick_up_1", "grasp(block1) by grasp_1")
    text = str(info.value)
    assert "MOVE_HAND_TO(block1)" in text and "wooden(block1)" in text and "grasp_1" in text


def test_method_precondition_failure_is_explained():
    domain = dsl.load(str(grammars.path("pick_up.mg")))
    method = next(m for m in domain.methods if m.name == "m_pickup_near")
    domain = dataclasses.replace(domain, methods=(method,) + tuple(m for m in domain.methods if m.task != "pick_up"))
    with pytest.raises(NoPlan) as info:
        plan(domain, tasks(domain, "pick_up(block1)"))
    f = info.value.failure
    assert f.kind == "method" and f.method == "m_pickup_near" and f.literal == "near(block1)"


def test_bad_task_is_rejected_before_search():
    domain = load("seed")
    for text, expect in (("fly(block1)", "neither a task nor an operator"), ("pick_up(ghost)", "not an object"),
                         ("pick_up(block1, block2)", "argument")):
        with pytest.raises(MgError, match=expect):
            tasks(domain, text)
    with pytest.raises(MgError, match="d1 is a depot, but p must be a package"):
        tasks(load("deliver"), "deliver(d1)")
    with pytest.raises(MgError, match="expected a task"):
        parse_task("pick_up(")


# ------------------------------------------------------------------------------------------ affordances


def test_section_V_D_affordances_restrict_the_actions_they_name():
    domain = load("seed")
    # GO_TO and SEARCH are named by no affordance: any object.
    assert names(plan(domain, tasks(domain, "GO_TO(ball1)", "SEARCH(ball1)"))) == ("GO_TO", "SEARCH")
    with pytest.raises(NoPlan) as info:
        plan(domain, tasks(domain, "GO_TO(ball1)", "SEARCH(ball1)", "MOVE_HAND_TO(ball1)"))
    assert info.value.failure.kind == "affordance" and "ball ball1 does not afford MOVE_HAND_TO" in str(info.value)
    assert names(plan(domain, tasks(domain, "pick_up(block2)")))[-1] == "MOVE_HAND_UP"


def test_method_needing_a_non_afforded_action_is_reported():
    domain = load("seed")
    with pytest.raises(NoPlan) as info:
        plan(domain, tasks(domain, "pick_up(ball1)"))
    f = info.value.failure
    # m_pickup itself needs MOVE_HAND_UP(ball1): the method is refused before its subtasks are tried.
    assert f.kind == "affordance" and f.method == "m_pickup"
    assert "m_pickup needs MOVE_HAND_UP(ball1)" in f.message and "ball ball1 does not afford" in f.message


def test_affordances_are_inherited_by_subtypes():
    domain = pick_up_domain()
    domain = dataclasses.replace(domain, types=domain.types + (TypeDecl("cube", "block"),),
                                 objects=domain.objects + (ObjectDecl("c1", "cube"), ObjectDecl("z", "ball")))
    assert plan(domain, network("g: pick_up(c1)")).verified
    with pytest.raises(NoPlan):
        plan(domain, network("g: pick_up(z)"))
    unrestricted = dataclasses.replace(domain, affordances=(Affordance("ball", ("SOMETHING_ELSE",)),))
    assert plan(unrestricted, network("g: pick_up(z)")).verified
