"""The planner's portfolio (issue 16, items 2–3): grounding with reachability, the heuristic progression search,
their turns with the depth-first search, and the limits (nodes, depth, memory, CPU time) reached quickly with
their codes; every plan, whichever search found it, verified by the independent checker."""
from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

import dsl
from dsl.hddl import import_hddl, read_hddl
from dsl.htn import NoPlan, PlanLimitExceeded, STRATEGIES, parse_task, plan, task_network
from dsl.htn import planner
from dsl.htn.checker import check_plan
from dsl.core import Span, error
from dsl.htn.grounding import INFINITE, GroundingTooLarge, ground
from dsl.htn.budget import SearchBudget
from dsl.htn.progression import search
from mgc.cli import main

HERE = Path(__file__).parent / "fixtures"

TREE = """domain tree
types node
objects {objects}: node
predicates child(x: node, y: node), mark(x: node), goal(x: node), unused(x: node)
init {links}, goal(n0)
operator bump(x: node, y: node)
  pre child(x, y), not mark(y)
  add mark(y)
operator never(x: node)
  pre unused(x)
task count(x: node)
method up = count(x) vars y: node pre child(x, y): b: bump(x, y), c: count(y)
  order b < c
method done = count(x) pre goal(x):
method odd = count(x): n: never(x)
init tasks t: count(n0)
"""


def tree_domain(depth: int = 7):
    """A binary tree of nodes: `up` (tried first) walks down it, marking nodes, and fails at the leaves; only
    `done` at the root succeeds. The depth-first search explores the whole tree before backtracking to it; the
    progression search's estimate (0 actions for `done`) takes it at once."""
    n = 2 ** (depth + 1) - 1
    objects = ", ".join(f"n{i}" for i in range(n))
    links = ", ".join(f"child(n{i}, n{c})" for i in range(n) for c in (2 * i + 1, 2 * i + 2) if c < n)
    return dsl.loads(TREE.format(objects=objects, links=links), "tree.mg")


def test_grounding_prunes_what_is_unreachable_and_costs_the_rest():
    domain = tree_domain(2)
    model = ground(domain, domain.network)
    # `never` needs the static `unused`, which no object has: not instantiated, and `odd` with it; `up` on a
    # leaf has no count(child) to reach, and so, bottom-up, no `up` at all: only `done` at the root is left
    assert {m.name for m in model.methods} == {"done"} and model.actions == ()
    assert all(not name.startswith("child") for name, _ in model.facts)        # static: compiled away
    assert {name for name, _ in model.facts} == {"mark"}
    [root] = model.root
    assert model.cost[root] == 0                         # `done` needs no action
    size = model.size()
    assert set(size) == {"facts", "actions", "methods", "tasks", "seconds"} and size["methods"] == 1
    leaves = dsl.loads(TREE.format(objects="n0, n1, n2", links="child(n0, n1), child(n0, n2)")
                       .replace("goal(n0)", "goal(n1)"), "t.mg")
    model = ground(leaves, leaves.network)
    assert {m.name for m in model.methods} == {"up", "done"} and [a.args for a in model.actions] == [("n0", "n1")]


def test_grounding_proves_there_is_no_plan_when_no_decomposition_is_reachable():
    domain = tree_domain(2)
    network = task_network(domain, [parse_task("count(n1)")])
    model = ground(domain, network)
    assert model.root == (-1,) or model.cost[model.root[0]] >= INFINITE
    with pytest.raises(NoPlan) as info:
        plan(domain, network, strategy="progression")
    assert "no decomposition of count(n1) into actions is reachable" in str(info.value)


def test_the_progression_search_finds_a_verified_plan():
    domain = tree_domain(4)
    found = plan(domain, domain.network, strategy="progression")
    assert found.verified and found.search == "progression" and found.actions == ()
    assert found.ground["methods"] > 0
    assert check_plan(domain, json.loads(json.dumps(found.to_json()))) == []
    model = ground(domain, domain.network)
    assert search(model, SearchBudget(1000)).events == [~next(k for k, m in enumerate(model.methods)
                                                               if m.name == "done")]


def test_the_portfolio_hands_over_to_the_progression_search(monkeypatch):
    domain = tree_domain(7)
    depth_first = plan(domain, domain.network, strategy="depth-first")
    assert depth_first.search == "depth-first" and depth_first.nodes > 200
    monkeypatch.setattr(planner, "FIRST_SLICE", 50)
    found = plan(domain, domain.network)
    assert found.search == "progression" and found.verified and found.nodes < depth_first.nodes


@pytest.mark.parametrize("strategy", STRATEGIES)
def test_every_strategy_plans_the_shipped_domain_and_the_fixtures(strategy):
    domain = dsl.load(str(HERE.parent.parent / "grammars" / "pick_up.mg"))
    found = plan(domain, task_network(domain, [parse_task("pick_up(block1)")]), strategy=strategy)
    assert found.verified and len(found.actions) == 5
    for name in ("transport", "interleave", "lights", "swap"):
        imported = read_hddl(str(HERE / "hddl" / f"{name}-domain.hddl"), str(HERE / "hddl" / f"{name}-problem.hddl"))
        d = imported.domain
        found = plan(d, d.network, strategy=strategy)
        assert found.verified and check_plan(d, json.loads(json.dumps(found.to_json()))) == []
        if strategy != "portfolio":
            assert found.search == strategy


def test_partial_order_progression_interleaves_subtasks():
    imported = read_hddl(str(HERE / "hddl" / "interleave-domain.hddl"), str(HERE / "hddl" / "interleave-problem.hddl"))
    d = imported.domain
    found = plan(d, d.network, strategy="progression")
    assert found.verified and not ground(d, d.network).totally_ordered


def test_limits_are_reached_quickly_with_their_codes():
    domain = dsl.load(str(HERE / "htn" / "loop.mg"))
    grow = task_network(domain, [parse_task("grow(x)")])
    with pytest.raises(PlanLimitExceeded) as info:
        plan(domain, grow, max_nodes=10 ** 9, timeout=0.2, strategy="depth-first")
    [d] = info.value.diagnostics
    assert d.code == "E307" and "--timeout" in d.message and info.value.which == "time"
    with pytest.raises(PlanLimitExceeded) as info:
        plan(domain, grow, max_nodes=10 ** 9, max_memory_mb=1, strategy="depth-first")
    [d] = info.value.diagnostics
    assert d.code == "E306" and "--max-memory" in d.message and "1 MiB" in d.message


def test_a_search_stopped_early_is_not_reported_as_the_nodes_running_out(monkeypatch):
    """With the node budget nearly untouched, the depth-first search stopped at its share of the memory and the
    progression search never started (its ground model too large, or grounding passed the deadline): the
    error says that (E306, E307), not E303 "no plan within N nodes". (An IPC problem, Entertainment pfile10 at
    --max-nodes 50000000, printed E303 after 1.2 M nodes.)"""
    domain = dsl.load(str(HERE / "htn" / "loop.mg"))
    grow = task_network(domain, [parse_task("grow(x)")])

    def too_large(domain, network, deadline):
        raise GroundingTooLarge(error("E308", "grounding passed 1000000 instances", Span.unknown()))

    monkeypatch.setattr(planner, "ground", too_large)
    with pytest.raises(PlanLimitExceeded) as info:
        plan(domain, grow, max_nodes=10 ** 9, max_memory_mb=1)
    [d] = info.value.diagnostics
    assert d.code == "E306" and info.value.which == "memory" and "--max-memory" in d.message, d.message
    assert any("could not start: grounding passed 1000000 instances" in n for n in d.notes), d.notes

    def past_deadline(domain, network, deadline):
        while time.process_time() <= deadline:
            pass
        raise GroundingTooLarge(error("E308", "grounding passed its deadline", Span.unknown()))

    monkeypatch.setattr(planner, "ground", past_deadline)
    with pytest.raises(PlanLimitExceeded) as info:
        plan(domain, grow, max_nodes=10 ** 9, max_memory_mb=1, timeout=0.3)
    [d] = info.value.diagnostics
    assert d.code == "E307" and info.value.which == "time" and "--timeout" in d.message, d.message


def test_the_failure_note_stays_short():
    domain = tree_domain(9)
    with pytest.raises(PlanLimitExceeded) as info:
        plan(domain, domain.network, max_nodes=3000, strategy="depth-first")
    text = "\n".join(n for d in info.value.diagnostics for n in (d.message, *d.notes))
    assert len(text) < 1500 and "decompositions >" in text and "actions, the last:" in text


def test_plan_json_reports_the_search_and_the_ground_model(tmp_path, capsys):
    d = HERE / "hddl" / "transport-domain.hddl"
    p = HERE / "hddl" / "transport-problem.hddl"
    assert main(["plan", "--hddl", str(d), str(p), "--format", "json", "--search", "progression",
                 "--timeout", "60", "--max-memory", "2048"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert document["verified"] and document["search"] == "progression"
    assert set(document["ground"]) == {"facts", "actions", "methods", "tasks", "seconds"}
    with pytest.raises(SystemExit) as info:
        main(["plan", "--hddl", str(d), str(p), "--timeout", "0"])
    assert info.value.code == 2 and "positive number" in capsys.readouterr().err


def test_a_lifted_network_is_grounded_through_its_top_method():
    text = """(define (domain lift) (:requirements :typing :hierarchy)
      (:types obj) (:predicates (ok ?x - obj))
      (:task t :parameters (?x - obj))
      (:method m :parameters (?x - obj) :task (t ?x) :ordered-subtasks (and (step ?x)))
      (:action step :parameters (?x - obj) :precondition (ok ?x) :effect (not (ok ?x))))"""
    problem = """(define (problem p) (:domain lift) (:objects a b - obj)
      (:htn :parameters (?v - obj) :subtasks (and (t0 (t ?v)))) (:init (ok b)))"""
    imported = import_hddl(text, problem, "d.hddl", "p.hddl")
    for strategy in ("depth-first", "progression"):
        found = plan(imported.domain, imported.domain.network, strategy=strategy)
        assert [str(a) for a in found.actions] == ["step(b)"]


STAGES = """(define (domain stages)
  (:requirements :hierarchy :negative-preconditions)
  (:predicates (ga) (fa) (gb) (done))
  (:task pair) (:task inner) (:task finish)
  (:method m_pair :parameters () :task (pair) :subtasks (and (x (inner)) (y (step_b))))
  (:method m_inner :parameters () :task (inner) :subtasks (and (u (step_a)) (v (note))))
  (:method m_finish :parameters () :task (finish) :subtasks (and (p (last)) (q (note))))
  (:action step_a :parameters () :precondition (not (ga)) :effect (ga))
  (:action free :parameters () :precondition (ga) :effect (fa))
  (:action step_b :parameters () :precondition (fa) :effect (gb))
  (:action note :parameters () :precondition () :effect ())
  (:action last :parameters () :precondition (not (done)) :effect (done)))"""

STAGES_PROBLEM = """(define (problem p) (:domain stages)
  (:htn :subtasks (and (t1 (pair)) (t2 (finish)) (t3 (free))) :ordering (and (< t1 t2)))
  (:init))"""


def test_partial_order_decompositions_keep_the_successors_after_every_subtask():
    """A decomposed task with successors and several subtasks stays as a marker between them: `finish` (and
    both its subtasks) after all of `pair`'s, nested decompositions included, while `free` interleaves."""
    d = import_hddl(STAGES, STAGES_PROBLEM, "stages-domain.hddl", "stages-problem.hddl").domain
    found = plan(d, d.network, strategy="progression")
    names = [a.name for a in found.actions]
    assert found.verified and check_plan(d, json.loads(json.dumps(found.to_json()))) == []
    assert names.index("step_a") < names.index("free") < names.index("step_b")
    assert max(i for i, n in enumerate(names) if n in ("step_a", "step_b")) < names.index("last")
    assert names.count("note") == 2 and names.index("note") < names.index("last")


WIDE = """(define (domain wide)
  (:requirements :hierarchy)
  (:predicates (x))
  (:task big :parameters ()) (:task small :parameters ())
  (:method m_big :parameters () :task (big) :subtasks (and (a (a1)) (b (a2)) (c (a3))))
  (:method m_small :parameters () :task (small) :subtasks (and (a (s1)) (b (s2))))
  (:action a1 :parameters () :precondition () :effect ())
  (:action a2 :parameters () :precondition () :effect ())
  (:action a3 :parameters () :precondition () :effect ())
  (:action s1 :parameters () :precondition () :effect ())
  (:action s2 :parameters () :precondition () :effect ())
  (:action after1 :parameters () :precondition () :effect ())
  (:action after2 :parameters () :precondition () :effect ())
  (:action after3 :parameters () :precondition () :effect ())
  (:action free :parameters () :precondition () :effect ()))"""

WIDE_PROBLEM = """(define (problem p) (:domain wide)
  (:htn :subtasks (and (t1 (big)) (t2 (after1)) (t3 (after2)) (t4 (small)) (t5 (after3)) (t6 (free)))
   :ordering (and (< t1 t2) (< t1 t3) (< t4 t5)))
  (:init))"""


def test_partial_order_successors_follow_every_subtask_with_and_without_a_marker():
    """`big` (three subtasks, two successors: a marker saves pairs) and `small` (two subtasks, one successor: each
    subtask inherits it) — either way every subtask comes before every successor."""
    d = import_hddl(WIDE, WIDE_PROBLEM, "wide-domain.hddl", "wide-problem.hddl").domain
    found = plan(d, d.network, strategy="progression")
    names = [a.name for a in found.actions]
    assert found.verified and check_plan(d, json.loads(json.dumps(found.to_json()))) == []
    assert sorted(names) == sorted(["a1", "a2", "a3", "s1", "s2", "after1", "after2", "after3", "free"])
    big_done = max(names.index(a) for a in ("a1", "a2", "a3"))
    assert big_done < names.index("after2") and big_done < names.index("after1")
    assert max(names.index("s1"), names.index("s2")) < names.index("after3")
