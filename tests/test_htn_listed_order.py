"""Roots and subtasks are listed in an order consistent with every ordering (issue 16, item 4).

The IPC 2020 verifier reads the ``root`` line and each method line in their listed order: a plan whose actions
are executable but whose lines list a task before one it must follow is refused. The planner lists them in a
consistent order (also in its JSON tree), and both plan checkers — the lean verdict and the diagnosing
checker — refuse a tampered listing, for the root network and for a method, even when the tasks listed out of
order have no actions (an empty decomposition has no steps to betray it)."""
from __future__ import annotations

import json

import pytest

from dsl.hddl import format_ipc, import_hddl, parse_ipc, to_document
from dsl.htn import linear_order, plan
from dsl.htn.checker import check_plan, diagnose_plan
from dsl.htn.verdict import plan_is_valid
from mgc.cli import main

DOMAIN = """(define (domain ord) (:requirements :hierarchy)
  (:predicates (a) (b))
  (:task t) (:task u)
  (:method m :parameters () :task (t) :subtasks (and (x (u)) (y (mark))) :ordering (and (< y x)))
  (:method mu :parameters () :task (u) :subtasks ())
  (:action step :parameters () :effect (a))
  (:action mark :parameters () :effect (b)))"""

PROBLEM = """(define (problem p) (:domain ord)
  (:htn :parameters () :subtasks (and (t0 (t)) (t1 (step))) :ordering (and (< t1 t0)))
  (:init))"""

GOOD = "==>\n0 step\n1 mark\nroot 0 2\n2 t -> m 1 3\n3 u -> mu\n<==\n"
ROOT_TAMPERED = "==>\n0 step\n1 mark\nroot 2 0\n2 t -> m 1 3\n3 u -> mu\n<==\n"
METHOD_TAMPERED = "==>\n0 step\n1 mark\nroot 0 2\n2 t -> m 3 1\n3 u -> mu\n<==\n"


def imported():
    return import_hddl(DOMAIN, PROBLEM, "ord-domain.hddl", "ord-problem.hddl")


def test_the_planner_lists_roots_and_subtasks_in_the_order_they_must_run():
    imp = imported()
    found = plan(imp.domain, imp.domain.network)
    assert [r.label for r in found.tree] == ["t1", "t0"]
    assert [c.label for c in found.tree[1].children] == ["y", "x"]
    assert format_ipc(found, imp.hddl) == GOOD


@pytest.mark.parametrize("text, where", [(ROOT_TAMPERED, "network"), (METHOD_TAMPERED, "tree t0")])
def test_both_checkers_refuse_a_listing_against_an_ordering(text, where):
    imp = imported()
    document = to_document(parse_ipc(text), imp.domain)
    assert not plan_is_valid(imp.domain, document)
    problems = diagnose_plan(imp.domain, document)
    assert [p.where for p in problems] == [where] and "is listed after" in problems[0].message
    assert check_plan(imp.domain, document) == problems
    assert check_plan(imp.domain, to_document(parse_ipc(GOOD), imp.domain)) == []


@pytest.mark.parametrize("text", [ROOT_TAMPERED, METHOD_TAMPERED])
def test_plan_check_refuses_a_tampered_ipc_plan(tmp_path, capsys, text):
    d, p, f = tmp_path / "d.hddl", tmp_path / "p.hddl", tmp_path / "plan.txt"
    d.write_text(DOMAIN)
    p.write_text(PROBLEM)
    f.write_text(text)
    assert main(["plan", "--hddl", str(d), str(p), "--check", str(f), "--format", "json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert not report["valid"] and "is listed after" in report["problems"][0]["message"]
    f.write_text(GOOD)
    assert main(["plan", "--hddl", str(d), str(p), "--check", str(f), "--format", "json"]) == 0


def test_a_json_tree_with_children_swapped_is_refused():
    imp = imported()
    document = json.loads(json.dumps(plan(imp.domain, imp.domain.network).to_json()))
    assert check_plan(imp.domain, document) == []
    document["tree"][1]["children"].reverse()
    assert not plan_is_valid(imp.domain, document)
    assert any("y < x violated: y is listed after x" in p.message for p in check_plan(imp.domain, document))
    document["tree"][1]["children"].reverse()
    document["tree"].reverse()
    assert [p.where for p in check_plan(imp.domain, document)] == ["network"]


def test_linear_order_keeps_the_given_order_where_it_may():
    assert linear_order(["a", "b", "c", "d"], [("c", "a"), ("d", "b")]) == ("c", "a", "d", "b")
    assert linear_order(["a", "b"], []) == ("a", "b")
