"""The HDDL reader: every construct of the IPC fragment on small domains of our own, plans checked by
`dsl.htn.checker`, and every error located (file:line:col) with the construct named."""
from __future__ import annotations

from pathlib import Path

import pytest

import dsl
from dsl.core.diagnostics import MgError
from dsl.hddl import hddl_to_mg, import_hddl, read_hddl, write_mg
from dsl.htn import enumerate_plans, plan
from dsl.htn.checker import check_plan
from mgc.cli import main

FIXTURES = Path(__file__).parent / "fixtures" / "hddl"


def fixture(name: str):
    return read_hddl(str(FIXTURES / f"{name}-domain.hddl"), str(FIXTURES / f"{name}-problem.hddl"))


def solve(name: str):
    imported = fixture(name)
    found = plan(imported.domain, imported.domain.network)
    assert found.verified and check_plan(imported.domain, found.to_json()) == []
    return imported, found


@pytest.mark.parametrize("name", ["transport", "interleave", "lights", "swap"])
def test_every_fixture_imports_to_a_checked_mg_with_the_same_plans(name):
    imported = fixture(name)
    text, _ = hddl_to_mg(str(FIXTURES / f"{name}-domain.hddl"), str(FIXTURES / f"{name}-problem.hddl"))
    reloaded = dsl.loads(text, f"{name}.mg")
    for field in ("operators", "tasks", "methods", "predicates", "init"):
        assert getattr(reloaded, field) == getattr(imported.domain, field), field
    assert reloaded.network == imported.domain.network
    assert set(reloaded.objects) == set(imported.domain.objects)
    a = plan(imported.domain, imported.domain.network)
    b = plan(reloaded, reloaded.network)
    assert a.actions == b.actions


def test_typed_transport_with_supertypes_and_constants():
    imported, found = solve("transport")
    d = imported.domain
    assert d.supertypes("truck") == ("truck", "vehicle", "locatable", "object")
    assert d.object_map["depot"].type == "location"                     # a :constants entry
    assert imported.hddl("package_0") == "package-0" and imported.mg("DEPOT") == "depot"
    assert found.network.alpha["task1"].args == ("package_1", "depot")  # DEPOT, case-insensitively
    assert [str(a) for a in found.actions][-2:] == ["drop(truck_0, depot, package_1)", "hddl_goal()"]


def test_interleaving_only_domain_has_exactly_the_interleaved_plan():
    imported, found = solve("interleave")
    assert [a.name for a in found.actions] == ["a1", "b1", "a2", "b2"]
    plans = list(enumerate_plans(imported.domain, imported.domain.network, 10))
    assert [[a.name for a in p.actions] for p in plans] == [["a1", "b1", "a2", "b2"]]
    m_a = next(m for m in imported.domain.methods if m.name == "m_a")
    assert m_a.order == (("x", "y"),)                                   # :ordered-subtasks


def test_forall_effects_including_nested_ones():
    imported, found = solve("lights")
    look = imported.domain.operator_map["look"]
    assert [(e.delete, e.atom.predicate, [p.type for p in e.params]) for e in look.forall] == [
        (False, "checked", ["light", "room"]), (True, "in", ["light", "room"])]
    assert [str(a) for a in found.actions] == ["all_off()", "switch_on(l2)", "look(kitchen)"]
    # without the forall delete, switch-on(l2) is inapplicable: the checker sees the difference
    document = found.to_json()
    document["plan"] = document["plan"][1:]
    assert check_plan(imported.domain, document)


def test_constraints_on_method_variables():
    imported, found = solve("swap")
    assert [str(a) for a in found.actions] == ["go(x, a, b)", "go(x, b, a)", "go(x, a, c)"]
    shuffle = next(m for m in imported.domain.methods if m.name == "m_shuffle")
    assert sorted(str(c) for c in shuffle.constraints) == ["via != from_", "via != home"]
    for p in enumerate_plans(imported.domain, imported.domain.network, 20):
        for root in p.tree:
            for node in _nodes(root):
                b = dict(node.binding)
                if node.method == "m_shuffle":
                    assert b["via"] not in (b["from_"], "home")
                if node.method == "m_relocate":
                    assert b["from_"] != b["to"]
    # a tree that breaks a constraint is rejected
    document = found.to_json()
    document["tree"][0]["binding"]["via"] = "home"
    assert any("constraint" in str(p) for p in check_plan(imported.domain, document))


def _nodes(node):
    yield node
    for c in node.children:
        yield from _nodes(c)


BASE = """(define (domain base)
  (:types thing - object box - thing place)
  (:constants spot - place)
  (:predicates (at ?t - thing ?p - place) (open ?b - box))
  (:task fetch :parameters (?t - thing ?p - place))
  (:method m-fetch :parameters (?b - box ?p - place) :task (fetch ?b ?p)
    :precondition (and (not (open ?b)))
    :ordered-subtasks (and (s1 (unlock ?b)) (s2 (carry ?b spot ?p))))
  (:method m-here :parameters (?t - thing) :task (fetch ?t ?t2) :subtasks ())
  (:action unlock :parameters (?b - box) :effect (open ?b))
  (:action carry :parameters (?t - thing ?from ?to - place)
    :precondition (and (at ?t ?from)) :effect (and (not (at ?t ?from)) (at ?t ?to))))
"""
GOOD = BASE.replace("(:method m-here :parameters (?t - thing) :task (fetch ?t ?t2) :subtasks ())\n", "")


def test_method_head_narrowing_and_case_insensitive_symbols():
    text = GOOD.replace("(:action UNLOCK", "(:action unlock").replace("(s1 (unlock ?b))", "(S1 (UNLOCK ?B))")
    imported = import_hddl(text, None, "d.hddl")
    m = imported.domain.methods[0]
    assert [(p.name, p.type) for p in m.params] == [("b", "box"), ("p", "place")]   # ?b narrows thing to box
    assert [s.task for s in m.subtasks] == ["unlock", "carry"] and m.subtasks[0].label == "S1"


def test_head_constants_and_repeated_variables_become_equalities():
    text = GOOD.replace("(:task fetch :parameters (?t - thing ?p - place))",
                        "(:task fetch :parameters (?t - thing ?p - place)) (:task park :parameters (?a ?b - place))"
                        "(:method m-park :parameters (?a - place) :task (park ?a ?a) :subtasks ())"
                        "(:method m-spot :parameters () :task (park spot spot) :subtasks ())")
    imported = import_hddl(text, None, "d.hddl")
    park = next(m for m in imported.domain.methods if m.name == "m_park")
    assert len(set(park.task_args)) == 2 and [str(c) for c in park.constraints] == [f"{park.task_args[1]} == a"]
    spot = next(m for m in imported.domain.methods if m.name == "m_spot")
    assert sorted(c.right for c in spot.constraints) == ["spot", "spot"]


ERRORS = [
    ("(define (domain d)\n  (:predicates (p)\n", "E951", 2, 3, "never closed"),
    (GOOD.replace("(:constants", "(:derived (d) (p))\n  (:constants"), "E952", 3, 3, "(:derived …)"),
    (GOOD.replace("(and (not (open ?b)))", "(or (open ?b) (at ?b spot))"), "E952", 7, 19, "(or …)"),
    (GOOD.replace(":effect (open ?b)", ":effect (when (open ?b) (open ?b))"), "E952", 9, 52, "(when …)"),
    (GOOD.replace("(not (open ?b))", "(not (shut ?b))"), "E953", 7, 30, "undefined predicate shut"),
    (GOOD.replace("(unlock ?b)", "(unlock ?q)"), "E954", 8, 40, "undeclared variable ?q"),
    (GOOD.replace("(carry ?b spot ?p)", "(carry ?b spot)"), "E955", 8, 49, "carry takes 3"),
    (GOOD.replace("(carry ?b spot ?p)", "(carry spot ?b ?p)"), "E955", 8, 49, "spot is a place, but carry needs a thing"),
    (GOOD.replace("(?t - thing ?from ?to - place)", "(?t - (union thing box) ?from ?to - place)"), "E952", 10, 36,
     "(union …)"),
    (GOOD.replace("(and (not (open ?b)))", "(forall (?x - box) (or (open ?x) (open ?b)))"), "E952", 7, 38, "(or …)"),
    (GOOD.replace("(and (not (open ?b)))", "(not (forall (?x - box) (open ?x)))"), "E952", 7, 24, "(not (forall …))"),
    (GOOD.replace(":ordered-subtasks", ":ordering (< s1 s9) :subtasks"), "E954", 8, 21, "ordering names s9"),
    (GOOD.replace("(s2 (carry ?b spot ?p))))", "(s2 (carry ?b spot ?p))) :ordering (< s2 s1))"), "E952", 8, 80,
     ":ordering with ordered subtasks"),
    (GOOD.replace(":task (fetch ?b ?p)", ":task (steal ?b ?p)"), "E953", 6, 61, "not a declared :task"),
]


@pytest.mark.parametrize("text, code, line, column, needle", ERRORS)
def test_errors_are_located_and_name_the_construct(text, code, line, column, needle):
    with pytest.raises(MgError) as info:
        import_hddl(text, None, "bad.hddl")
    [d] = info.value.diagnostics
    assert (d.code, d.span.file, d.span.line, d.span.column) == (code, "bad.hddl", line, column), d
    assert needle in d.message


def test_ordering_with_an_unknown_label():
    text = GOOD.replace(":ordered-subtasks (and (s1 (unlock ?b)) (s2 (carry ?b spot ?p)))",
                        ":subtasks (and (s1 (unlock ?b)) (s2 (carry ?b spot ?p))) :ordering (< s1 s9)")
    with pytest.raises(MgError) as info:
        import_hddl(text, None, "bad.hddl")
    [d] = info.value.diagnostics
    assert d.code == "E954" and "s9" in d.message and d.span.line == 8


PROBLEM = """(define (problem p) (:domain base)
  (:objects b1 - box home - place)
  (:htn :parameters () :subtasks (and (t1 (fetch b1 home))))
  (:init (at b1 spot)))
"""


def test_problem_constructs_and_errors():
    imported = import_hddl(GOOD, PROBLEM, "d.hddl", "p.hddl")
    assert imported.warnings == ()
    found = plan(imported.domain, imported.domain.network)
    assert [str(a) for a in found.actions] == ["unlock(b1)", "carry(b1, spot, home)"]
    lifted = import_hddl(GOOD, PROBLEM.replace(":parameters ()", ":parameters (?x - box)")
                         .replace("(fetch b1 home)", "(fetch ?x home)"), "d.hddl", "p.hddl")
    top = lifted.domain.top_task
    assert top == "__top" and [str(t) for t in lifted.domain.network.alpha.values()] == ["__top()"]
    [method] = [m for m in lifted.domain.methods if m.task == top]
    assert [(p.name, p.type) for p in method.params] == [("x", "box")]
    assert [str(a) for a in plan(lifted.domain, lifted.domain.network).actions] == ["unlock(b1)", "carry(b1, spot, home)"]
    with pytest.raises(MgError) as info:
        import_hddl(PROBLEM, None, "p.hddl")
    assert "is this a problem file?" in info.value.diagnostics[0].message
    with pytest.raises(MgError) as info:
        import_hddl(GOOD, PROBLEM.replace("(at b1 spot)", "(at b1 nowhere)"), "d.hddl", "p.hddl")
    d = info.value.diagnostics[0]
    assert (d.code, d.span.file, d.span.line) == ("E954", "p.hddl", 4)


def test_cli_errors_have_no_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.hddl"
    bad.write_text(ERRORS[2][0], encoding="utf-8")
    assert main(["import-hddl", str(bad), "-o", str(tmp_path / "x.mg")]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:7:19: error[E952]" in err and "Traceback" not in err
    assert not (tmp_path / "x.mg").exists()
    assert main(["import-hddl", str(tmp_path / "missing.hddl")]) == 1
    assert "E950" in capsys.readouterr().err


def test_keywords_and_symbols_in_any_case():
    upper = import_hddl(GOOD.upper(), PROBLEM.upper(), "d.hddl", "p.hddl")
    lower = import_hddl(GOOD, PROBLEM, "d.hddl", "p.hddl")
    a = plan(upper.domain, upper.domain.network)
    b = plan(lower.domain, lower.domain.network)
    assert [str(x).lower() for x in a.actions] == [str(x) for x in b.actions]
    assert upper.hddl("CARRY") == "CARRY" and upper.mg("carry") == "CARRY"
    assert upper.warnings == ()                                    # (:DOMAIN BASE) is the domain base


def test_subtask_labels_are_made_safe_unique_and_keep_their_ordering():
    text = GOOD.replace(":ordered-subtasks (and (s1 (unlock ?b)) (s2 (carry ?b spot ?p)))",
                        ":subtasks (and (ORDER (unlock ?b)) (s-2 (carry ?b spot ?p)) (s_2 (unlock ?b)))"
                        " :ordering (and (< order S-2) (< s-2 s_2))")
    imported = import_hddl(text, PROBLEM, "d.hddl", "p.hddl")
    m = imported.domain.methods[0]
    assert [s.label for s in m.subtasks] == ["ORDER", "s_2", "s_2_"]
    assert m.order == (("ORDER", "s_2"), ("s_2", "s_2_"))
    reloaded = dsl.loads(write_mg(imported.domain), "x.mg")          # `order` is a keyword only in lower case
    assert reloaded.methods == imported.domain.methods
    dup = text.replace("(s_2 (unlock ?b))", "(S-2 (unlock ?b))")
    with pytest.raises(MgError) as info:
        import_hddl(dup, None, "d.hddl")
    assert "duplicate subtask label S-2" in info.value.diagnostics[0].message
