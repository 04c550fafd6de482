"""`mgc export-hddl`: HDDL written from `.mg`, and importing it gives back an equivalent domain."""
from __future__ import annotations

from pathlib import Path

import pytest

import dsl
from dsl.core.diagnostics import MgError
from dsl.hddl import export_hddl, import_hddl, read_hddl, write_mg
from dsl.hddl.export import AFFORDS
from dsl.htn import enumerate_plans, task_network
from dsl.htn.tasks import parse_task
from mgc.cli import main
from tests.htn_domains import HDDL_CONSTRUCTS as LANG

ROOT = Path(__file__).parent.parent
FIXTURES = Path(__file__).parent / "fixtures" / "hddl"


def round_trip(domain):
    exported = export_hddl(domain)
    return import_hddl(exported.domain_text, exported.problem_text, "d.hddl", "p.hddl").domain


def types_of(domain):
    return {(t.name, t.parent if t.parent != "object" else None) for t in domain.types if t.name != "object"}


def assert_same(a, b):
    for field in ("operators", "tasks", "methods", "predicates", "init", "network"):
        assert getattr(a, field) == getattr(b, field), field
    assert set(a.objects) == set(b.objects)
    assert types_of(a) == types_of(b)


@pytest.mark.parametrize("name", ["transport", "interleave", "lights", "swap"])
def test_fixture_round_trip_hddl_mg_hddl(name):
    imported = read_hddl(str(FIXTURES / f"{name}-domain.hddl"), str(FIXTURES / f"{name}-problem.hddl"))
    mg = dsl.loads(write_mg(imported.domain), f"{name}.mg")      # HDDL → .mg
    assert_same(round_trip(mg), mg)                               # .mg → HDDL → IR
    assert mg.types == imported.domain.types


def test_section_V_D_pick_up_round_trip_keeps_the_affordances_as_preconditions():
    domain = dsl.load(str(ROOT / "grammars" / "pick_up.mg"))
    back = round_trip(domain)
    restricted = {a for aff in domain.affordances for a in aff.actions}
    for op in domain.operators:
        other = back.operator_map[op.name]
        extra = [a for a in other.pre if a.predicate.startswith(AFFORDS)]
        assert [a.predicate for a in extra] == ([AFFORDS + op.name] if op.name in restricted else [])
        assert tuple(a for a in other.pre if not a.predicate.startswith(AFFORDS)) == op.pre
        assert (other.add, other.delete, other.params) == (op.add, op.delete, op.params)
    assert back.methods == domain.methods and back.tasks == domain.tasks
    assert tuple(a for a in back.init if not a.predicate.startswith(AFFORDS)) == domain.init
    # the same plans, for a block (which affords grasping) and for the ground (which does not)
    for task in ("pick_up(block1)", "pick_up(ground)"):
        net_a = task_network(domain, [parse_task(task)])
        net_b = task_network(back, [parse_task(task)])
        plans_a = [p.actions for p in enumerate_plans(domain, net_a, 20)]
        plans_b = [p.actions for p in enumerate_plans(back, net_b, 20)]
        assert plans_a == plans_b
    assert plans_a == []                                           # ground affords no MOVE_HAND_TO


def test_language_constructs_round_trip(tmp_path):

    domain = dsl.loads(LANG, "lang.mg")
    back = round_trip(domain)
    assert_same(back, domain)


def test_strict_export_names_what_hddl_cannot_carry(tmp_path, capsys):
    with pytest.raises(MgError) as info:
        export_hddl(dsl.load(str(ROOT / "grammars" / "pick_up.mg")), strict=True)
    messages = [d.message for d in info.value.diagnostics]
    assert any("the lexicon" in m for m in messages) and any("recognize" in m for m in messages)
    assert main(["export-hddl", str(ROOT / "grammars" / "pick_up.mg"), "--strict"]) == 1
    err = capsys.readouterr().err
    assert "error[E959]" in err and "pick_up.mg:" in err


def test_names_that_differ_only_in_case_are_refused():
    text = "domain c\npredicates p, P\noperator A() add p\n"
    with pytest.raises(MgError) as info:
        export_hddl(dsl.loads(text, "c.mg"))
    assert "p and P differ only in case" in info.value.diagnostics[0].message


def test_cli_export_then_import_then_plan(tmp_path, capsys):
    out = tmp_path / "t.hddl"
    src = tmp_path / "lang.mg"
    src.write_text(LANG, encoding="utf-8")
    assert main(["export-hddl", str(src), "-o", str(out)]) == 0
    assert (tmp_path / "t-problem.hddl").exists()
    assert main(["import-hddl", str(out), str(tmp_path / "t-problem.hddl"), "-o", str(tmp_path / "back.mg")]) == 0
    capsys.readouterr()
    assert main(["plan", str(tmp_path / "back.mg"), "--format", "ipc"]) == 0
    assert "MOVE p a b" in capsys.readouterr().out


def test_an_imported_goal_is_exported_as_goal_again():
    imported = read_hddl(str(FIXTURES / "transport-domain.hddl"), str(FIXTURES / "transport-problem.hddl"))
    exported = export_hddl(imported.domain)
    assert "hddl_goal" not in exported.domain_text + exported.problem_text
    assert "(:goal (and (at package_0 city_b)))" in exported.problem_text
    back = import_hddl(exported.domain_text, exported.problem_text, "d.hddl", "p.hddl")
    assert back.goal_action == "hddl_goal" and back.domain.network == imported.domain.network


def test_exports_are_read_by_unified_planning(tmp_path):
    """An outside HDDL reader (unified-planning's) accepts what export-hddl writes."""
    reader = pytest.importorskip("unified_planning.io").PDDLReader

    # (not pick_up.mg: unified-planning 1.3 cannot read a subtask label spelled like a task, `(search (SEARCH ?o))`)
    for name, domain in (("lang", dsl.loads(LANG, "lang.mg")),
                         ("transport", read_hddl(str(FIXTURES / "transport-domain.hddl"),
                                                 str(FIXTURES / "transport-problem.hddl")).domain),
                         ("swap", read_hddl(str(FIXTURES / "swap-domain.hddl"),
                                            str(FIXTURES / "swap-problem.hddl")).domain)):
        exported = export_hddl(domain)
        d, p = tmp_path / f"{name}-d.hddl", tmp_path / f"{name}-p.hddl"
        d.write_text(exported.domain_text, encoding="utf-8")
        p.write_text(exported.problem_text, encoding="utf-8")
        problem = reader().parse_problem(str(d), str(p))
        assert len(problem.actions) == len(domain.operator_map) - (1 if "hddl_goal" in domain.operator_map else 0)
        assert len(problem.methods) == len(domain.methods) and len(problem.tasks) == len(domain.tasks)
