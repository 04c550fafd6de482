"""The IPC HDDL fragment beyond STRIPS (issue 16, item 1): forall / exists preconditions, (in)equality, types
with several supertypes and ``(either …)``, lifted initial networks, method preconditions, ``:goal`` with the
HTN, the official parser's lexical latitude — read, planned, checked by both checkers, written as `.mg` and
HDDL and read back; what stays outside is a located E952 naming the construct."""
from __future__ import annotations

import json

import pytest

import dsl
from dsl.core import MgError, Quantified
from dsl.hddl import export_hddl, format_ipc, import_hddl, parse_ipc, to_document, write_mg
from dsl.htn import plan
from dsl.htn.checker import check_plan, diagnose_plan
from dsl.htn.verdict import plan_is_valid
from mgc.cli import main

HUNT = """; a snake hunts every mouse: a method precondition with forall ends the recursion
(define (domain Hunt)
  (:requirements :typing :hierarchy :negative-preconditions :universal-preconditions :equality)
  (:types cell - place   cell - thing  place thing)   ; a type under two supertypes
  (:predicates (mouse ?c - (either cell thing)) (at ?c - place) (adj ?a ?b - place) (fed))
  (:task hunt)
  (:task goto :parameters (?to - place))
  (:method hunt_done :parameters () :task (hunt)
    :precondition (forall (?c - cell) (not (mouse ?c))) :subtasks ())
  (:method hunt_one :parameters (?c - cell) :task (hunt)
    :precondition (and (mouse ?c) (exists (?d - place) (at ?d)))
    :ordered-subtasks (and (goto ?c) (eat ?c) (hunt)))
  (:method goto_here :parameters (?to - place) :task (goto ?to) :precondition (at ?to) :subtasks ())
  (:method goto_step :parameters (?to ?from ?mid - place) :task (goto ?to)
    :precondition (and (at ?from) (adj ?from ?mid) (not (= ?from ?to)))
    :ordered-subtasks (and (move ?from ?mid) (goto ?to)))
  (:action move :parameters (?from ?to -place) :precondition (and (at ?from) (adj ?from ?to))
    :effect (and (not (at ?from)) (at ?to)))
  (:action eat :parameters (?c - (either cell thing)) :precondition (and (mouse ?c))
    :effect (and (not (mouse ?c)) (fed)))
  (:action done :parameters () :precondition (forall (?c - cell) (not (mouse ?c))) :effect ()))"""

HUNT_PROBLEM = """(define (problem p1) (:domain hunt)
  (:objects a b c - cell)
  (:htn :parameters (?start - place) :constraints (not (= ?start c))
        :ordered-subtasks (and (t0 (goto ?start)) (t1 (hunt)) (t2 (done))))
  (:init (at a) (adj a b) (adj b c) (mouse b) (mouse c))
  (:goal (and (fed) (forall (?c - cell) (not (mouse ?c))))))"""


def imported():
    return import_hddl(HUNT, HUNT_PROBLEM, "hunt-domain.hddl", "hunt-problem.hddl")


def test_the_fragment_is_read_into_the_ir():
    domain = imported().domain
    assert domain.type_map["cell"].parents[:2] == ("place", "thing")      # (and the union below)
    assert domain.is_subtype("cell", "thing") and domain.is_subtype("cell", "place")
    done = domain.method_map["hunt_done"] if hasattr(domain, "method_map") else \
        next(m for m in domain.methods if m.name == "hunt_done")
    [q] = done.quantified
    assert isinstance(q, Quantified) and q.quantifier == "forall" and str(q.conditions[0]) == "not mouse(c)"
    eat = domain.operator_map["eat"]
    assert domain.is_subtype("cell", eat.params[0].type)             # (either cell thing)
    assert domain.operator_map["move"].params[1].type == "place"     # "-place": the dash touching the type
    assert domain.top_task == "__top" and [str(t) for t in domain.network.alpha.values()] == ["__top()"]
    top = next(m for m in domain.methods if m.task == "__top")
    assert [s.task for s in top.subtasks] == ["goto", "hunt", "done", "hddl_goal"]     # the :goal, last
    assert [str(c) for c in top.constraints] == ["start != c"]


def test_the_fragment_plans_and_both_checkers_accept_the_plan():
    imp = imported()
    found = plan(imp.domain, imp.domain.network)
    assert [str(a) for a in found.actions] == ["move(a, b)", "eat(b)", "move(b, c)", "eat(c)", "done()", "hddl_goal()"]
    document = json.loads(json.dumps(found.to_json()))
    assert plan_is_valid(imp.domain, document) and diagnose_plan(imp.domain, document) == []
    text = format_ipc(found, imp.hddl, [imp.goal_action], imp.domain.top_task)
    assert "__top" not in text and "hddl_goal" not in text
    assert text.splitlines()[6].startswith("root ")         # the lifted network's tasks are the roots
    assert check_plan(imp.domain, to_document(parse_ipc(text), imp.domain, rename=imp.mg,
                                              hidden=[imp.goal_action])) == []


def test_a_plan_that_breaks_a_forall_is_refused_by_both_checkers():
    imp = imported()
    document = json.loads(json.dumps(plan(imp.domain, imp.domain.network).to_json()))
    # drop the second mouse from the plan: `done` (forall … not mouse) then fails, and so does the goal
    steps = document["plan"]
    assert [s["action"] for s in steps[2:4]] == ["move", "eat"]
    tampered = json.loads(json.dumps(document))
    tampered["plan"] = steps[:2] + steps[4:]
    assert not plan_is_valid(imp.domain, tampered)
    messages = [p.message for p in diagnose_plan(imp.domain, tampered)]
    assert any("done(): precondition forall (c: cell) (not mouse(c)) does not hold" in m for m in messages)


def test_a_method_forall_that_does_not_hold_is_a_failure_that_names_it():
    imp = import_hddl(HUNT, HUNT_PROBLEM.replace("(adj b c)", ""), "hunt-domain.hddl", "hunt-problem.hddl")
    with pytest.raises(MgError) as info:
        plan(imp.domain, imp.domain.network)
    assert info.value.diagnostics[0].code in ("E302", "E303")


def test_mg_round_trip_of_the_fragment():
    imp = imported()
    text = write_mg(imp.domain)
    assert "init tasks vars start: place pre start != c :" in text
    assert "cell < (place, thing, either_cell_thing)" in text and "forall (c: cell) (not mouse(c))" in text
    back = dsl.loads(text, "hunt.mg")
    for field in ("types", "predicates", "init", "operators", "tasks", "network", "top_task"):
        assert getattr(back, field) == getattr(imp.domain, field), field
    assert {m.name: m for m in back.methods}.keys() == {m.name: m for m in imp.domain.methods}.keys()
    assert [str(a) for a in plan(back, back.network).actions] == \
        [str(a) for a in plan(imp.domain, imp.domain.network).actions]


def test_hddl_round_trip_of_the_fragment():
    imp = imported()
    out = export_hddl(imp.domain)
    assert "(:htn :parameters (?start - place)" in out.problem_text and ":universal-preconditions" in out.domain_text
    back = import_hddl(out.domain_text, out.problem_text, "d.hddl", "p.hddl").domain
    for field in ("types", "predicates", "init", "operators", "tasks", "methods", "network", "top_task"):
        assert getattr(back, field) == getattr(imp.domain, field), field


def test_mg_syntax_of_quantified_preconditions_and_lifted_networks(tmp_path, capsys):
    source = tmp_path / "hunt.mg"
    source.write_text("""domain hunt
types place, cell < (place, object)
objects a, b: cell
predicates mouse(place), at(place)
init at(a), mouse(a), mouse(b)
operator EAT(c: place)
  pre at(c), mouse(c)
  del mouse(c)
operator JUMP(c: place)
  pre exists (d: place) (at(d), d != c)
  add at(c)
task hunt
method done = hunt pre forall (c: place) (not mouse(c)) :
method more = hunt vars c: place pre mouse(c) : j: JUMP(c), e: EAT(c), h: hunt
  order j < e, e < h
init tasks vars x: cell pre x != b : t: hunt
""", encoding="utf-8")
    assert main(["plan", str(source), "--format", "json"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert [s["action"] for s in document["plan"]][-1] == "EAT"
    assert main(["plan", str(source), "--format", "ipc"]) == 0
    assert "__top" not in capsys.readouterr().out


@pytest.mark.parametrize("bad, needle", [
    ("(and (mouse ?c) (exists (?d - place) (and (at ?d) (not (= ?d ?c)))))", None),
    ("(or (mouse ?c) (fed))", "(or …)"),
    ("(imply (mouse ?c) (fed))", "(imply …)"),
    ("(not (forall (?d - place) (at ?d)))", "(not (forall …))"),
    ("(not (exists (?d - place) (and (at ?d) (fed))))", "a disjunction"),
    ("(forall () (fed))", "without variables"),
])
def test_unsupported_constructs_are_located_errors_naming_them(bad, needle):
    text = HUNT.replace("(and (mouse ?c) (exists (?d - place) (at ?d)))", bad)
    if needle is None:
        import_hddl(text, None, "d.hddl")
        return
    with pytest.raises(MgError) as info:
        import_hddl(text, None, "d.hddl")
    [d] = info.value.diagnostics
    assert d.code == "E952" and d.span.file == "d.hddl" and d.span.line == 11 and needle in d.message


def test_conditional_effects_are_a_located_error():
    text = HUNT.replace("(and (not (mouse ?c)) (fed))", "(when (mouse ?c) (fed))")
    with pytest.raises(MgError) as info:
        import_hddl(text, None, "d.hddl")
    [d] = info.value.diagnostics
    assert d.code == "E952" and "(when …)" in d.message and d.span.line == 20


def test_lexical_latitude_of_the_official_parser():
    spaced = HUNT.replace("(:action move :parameters (?from ?to -place)",
                          "( :ACTION   Move\n :parameters\n( ?from  ?to\n-\nplace )")
    imp = import_hddl(spaced.upper().replace("; A SNAKE", "; a snake"), HUNT_PROBLEM.upper(), "d.hddl", "p.hddl")
    assert [str(a) for a in plan(imp.domain, imp.domain.network).actions][:2] == ["move(a, b)", "eat(b)"] or \
        [str(a) for a in plan(imp.domain, imp.domain.network).actions][:2] == ["MOVE(A, B)", "EAT(B)"]
