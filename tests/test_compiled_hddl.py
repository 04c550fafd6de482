"""`mgc compile` / `dsl.compiled.domain_to_json` keeps the meaning of the HDDL fragment: types with several
supertypes (`TypeDecl.more_parents`), quantified preconditions of operators and methods (nested, with
(in)equalities), and the task standing for a lifted initial network (`Domain.top_task`).

The round trip: the JSON document is decoded by a reference reader written here (the planning part of the
document, by docs/cli.md) and compared field by field with the Domain it came from."""
from __future__ import annotations

import json

import dsl
from dsl.compiled import domain_to_json
from dsl.core import (Atom, Constraint, ForallEffect, Method, Operator, Param, PredicateDecl, Quantified, Subtask,
                      TaskDecl, TaskInstance, TaskNetwork, TypeDecl)
from dsl.hddl import import_hddl, write_mg
from mgc.cli import main

DOMAIN = """(define (domain Sweep)
  (:requirements :typing :hierarchy :negative-preconditions :universal-preconditions
                 :existential-preconditions :equality)
  (:types room - place  room - thing  place thing robot)
  (:predicates (dirty ?r - room) (at ?x - robot ?p - place) (door ?a ?b - place) (tidy ?t - thing))
  (:task sweep :parameters (?x - robot))
  (:method sweep_done :parameters (?x - robot) :task (sweep ?x)
    :precondition (forall (?r - room) (and (not (dirty ?r))
                                           (exists (?p - place) (and (door ?p ?r) (not (= ?p ?r))))))
    :subtasks ())
  (:method sweep_one :parameters (?x - robot ?r - room) :task (sweep ?x)
    :precondition (and (dirty ?r) (exists (?p - place) (at ?x ?p)))
    :ordered-subtasks (and (clean ?x ?r) (sweep ?x)))
  (:action clean :parameters (?x - robot ?r - room)
    :precondition (and (dirty ?r) (exists (?s - room) (and (tidy ?s) (not (= ?s ?r)))))
    :effect (and (not (dirty ?r)) (forall (?t - thing) (tidy ?t)))))"""

PROBLEM = """(define (problem p1) (:domain sweep)
  (:objects a b - room  bot - robot)
  (:htn :parameters (?who - robot) :ordered-subtasks (and (t0 (sweep ?who))))
  (:init (dirty a) (door a b) (door b a) (at bot a) (tidy a))
  (:goal (and (not (dirty b)))))"""


def _params(items) -> tuple[Param, ...]:
    return tuple(Param(p["name"], p["type"]) for p in items)


def _atom(d) -> Atom:
    return Atom(d["predicate"], tuple(d["args"]), d["negated"])


def _constraint(c) -> Constraint:
    left, op, right = c
    return Constraint(left, right, op == "!=")


def _condition(d):
    if "constraint" in d:
        return _constraint(d["constraint"])
    if "quantifier" in d:
        return Quantified(d["quantifier"], _params(d["params"]), tuple(_condition(c) for c in d["conditions"]))
    return _atom(d)


def _parts(d) -> dict:
    return {"constraints": tuple(_constraint(c) for c in d.get("constraints", [])),
            "quantified": tuple(_condition(q) for q in d.get("quantified", []))}


def decode(doc: dict) -> dict:
    """The planning part of a compiled document, as Domain IR values (the reference reader of this test)."""
    out = {
        "types": tuple(TypeDecl(t["name"], t["parent"], more_parents=tuple(t.get("more_parents", [])))
                       for t in doc["types"]),
        "predicates": tuple(PredicateDecl(p["name"], _params(p["params"])) for p in doc["predicates"]),
        "init": tuple(_atom(a) for a in doc["init"]),
        "operators": tuple(Operator(o["name"], _params(o["params"]), tuple(_atom(a) for a in o["pre"]),
                                    tuple(_atom(a) for a in o["add"]), tuple(_atom(a) for a in o["del"]),
                                    forall=tuple(ForallEffect(_params(e["params"]), _atom(e["atom"]), e["delete"])
                                                 for e in o.get("forall", [])), **_parts(o))
                           for o in doc["operators"]),
        "tasks": tuple(TaskDecl(t["name"], _params(t["params"])) for t in doc["tasks"]),
        "methods": tuple(Method(m["name"], m["task"], tuple(m["args"]), _params(m["params"]),
                                tuple(_atom(a) for a in m["pre"]),
                                tuple(Subtask(s["label"], s["task"], tuple(s["args"])) for s in m["subtasks"]),
                                tuple(tuple(p) for p in m["order"]), **_parts(m))
                         for m in doc["methods"]),
        "top_task": doc.get("top_task"),
    }
    net = doc.get("network")
    out["network"] = None if net is None else TaskNetwork.build(
        [(t["id"], TaskInstance(t["task"], tuple(t["args"]))) for t in net["tasks"]],
        [tuple(p) for p in net["order"]])
    return out


FIELDS = ("types", "predicates", "init", "operators", "tasks", "methods", "network", "top_task")


def imported():
    return import_hddl(DOMAIN, PROBLEM, "sweep-domain.hddl", "sweep-problem.hddl").domain


def test_the_fixture_uses_every_construct_the_document_must_carry():
    domain = imported()
    assert domain.type_map["room"].more_parents
    assert any(m.quantified for m in domain.methods) and any(o.quantified for o in domain.operators)
    assert any(isinstance(c, Quantified) for m in domain.methods for q in m.quantified for c in q.conditions)
    assert any(isinstance(c, Constraint) for o in domain.operators for q in o.quantified for c in q.conditions)
    assert domain.top_task is not None


def test_the_compiled_document_round_trips_the_planning_part():
    domain = imported()
    doc = json.loads(json.dumps(domain_to_json(domain)))
    back = decode(doc)
    for field in FIELDS:
        assert back[field] == getattr(domain, field), field
    assert doc["top_task"] == domain.top_task
    room = next(t for t in doc["types"] if t["name"] == "room")
    assert [room["parent"], *room["more_parents"]] == list(domain.type_map["room"].parents)


def test_a_domain_without_the_constructs_keeps_the_old_shape():
    domain = dsl.loads("domain d\ntypes\n  block\npredicates\n  clear(b: block)\noperator noop(b: block)\n"
                       "  pre clear(b)\n", "d.mg")
    doc = domain_to_json(domain)
    assert "top_task" not in doc and all("more_parents" not in t for t in doc["types"])
    assert all("quantified" not in o for o in doc["operators"])


def test_mgc_compile_of_the_fragment_round_trips(tmp_path, capsys):
    source = tmp_path / "sweep.mg"
    source.write_text(write_mg(imported()))
    out = tmp_path / "sweep.json"
    assert main(["compile", str(source), "-o", str(out)]) == 0
    capsys.readouterr()
    checked = dsl.loads(source.read_text(), str(source))
    back = decode(json.loads(out.read_text()))
    for field in FIELDS:
        assert back[field] == getattr(checked, field), field
