"""The IPC 2020 HTN plan format: written from verified plans, parsed back into the same plan and tree, and
rebuilt into a plan document that `dsl.htn.checker` accepts; malformed files are located errors."""
from __future__ import annotations

from pathlib import Path

import pytest

import dsl
from dsl.core.diagnostics import MgError
from dsl.hddl import format_ipc, parse_ipc, read_hddl, to_document
from dsl.htn import enumerate_plans, plan, task_network
from dsl.htn.tasks import parse_task
from dsl.htn.checker import check_plan

ROOT = Path(__file__).parent.parent
FIXTURES = Path(__file__).parent / "fixtures" / "hddl"


def shape(node):
    """A TreeNode as the IPC format sees it: task, args, method, children."""
    if node.primitive:
        return node.task.name, node.task.args, None, ()
    return node.task.name, node.task.args, node.method, tuple(shape(c) for c in node.children)


@pytest.mark.parametrize("name", ["transport", "interleave", "lights", "swap"])
def test_ipc_output_parses_back_into_the_same_plan_and_tree(name):
    imported = read_hddl(str(FIXTURES / f"{name}-domain.hddl"), str(FIXTURES / f"{name}-problem.hddl"))
    domain = imported.domain
    hidden = [imported.goal_action] if imported.goal_action else []
    for found in enumerate_plans(domain, domain.network, 5):
        text = format_ipc(found, imported.hddl, hidden)
        ipc = parse_ipc(text, "plan.txt")
        assert [(imported.mg(s.name), tuple(map(imported.mg, s.args))) for s in ipc.actions] == \
            [(a.name, a.args) for a in found.actions if a.name not in hidden]
        rename = imported.mg
        parsed = [_renamed(t, rename) for t in ipc.tree()]
        assert parsed == [shape(r) for r in found.tree if r.task.name not in hidden]
        document = to_document(ipc, domain, rename=rename, hidden=hidden)
        assert check_plan(domain, document) == []
        assert [(s["action"], tuple(s["args"])) for s in document["plan"]] == [(a.name, a.args) for a in found.actions]


def _renamed(t, rename):
    task, args, method, kids = t
    return rename(task), tuple(map(rename, args)), rename(method) if method else None, \
        tuple(_renamed(k, rename) for k in kids)


def test_section_V_B_seed_plan_in_the_ipc_format():
    domain = dsl.load(str(ROOT / "grammars" / "pick_up.mg"))
    network = task_network(domain, [parse_task("pick_up(block1)")])
    for found in enumerate_plans(domain, network, 5):
        text = format_ipc(found)
        ipc = parse_ipc(text)
        assert [shape(r) for r in found.tree] == ipc.tree()
        assert check_plan(domain, to_document(ipc, domain, network)) == []


def test_a_tampered_ipc_plan_is_rejected():
    imported = read_hddl(str(FIXTURES / "swap-domain.hddl"), str(FIXTURES / "swap-problem.hddl"))
    found = plan(imported.domain, imported.domain.network)
    text = format_ipc(found, imported.hddl).replace("2 go x a c", "2 go x b c")
    document = to_document(parse_ipc(text), imported.domain, rename=imported.mg)
    assert check_plan(imported.domain, document)


@pytest.mark.parametrize("text, line, needle", [
    ("0 a\nroot 0\n<==\n", 1, "no '==>'"),
    ("==>\n0 a\nroot 0\n", 3, "no '<=='"),
    ("==>\n0 a\n<==\n", 3, "no 'root'"),
    ("==>\nx a\nroot 0\n<==\n", 2, "expected an id"),
    ("==>\n0 a\n0 b\nroot 0\n<==\n", 3, "used twice"),
    ("==>\n0 a\nroot 0\n1 t -> m 7\n<==\n", 4, "child 7"),
    ("==>\n0 a\nroot 0\n1 t ->\n<==\n", 4, "ID TASK ARGS… -> METHOD"),
])
def test_malformed_ipc_plans_are_located_errors(text, line, needle):
    with pytest.raises(MgError) as info:
        parse_ipc(text, "p.txt")
    [d] = info.value.diagnostics
    assert d.code == "E957" and d.span.file == "p.txt" and d.span.line == line and needle in d.message


def test_repeated_subtasks_listed_against_the_ordering_are_refused():
    """The competition's verifier reads a method's subtasks in their listed order: ``-> m 2 1 0`` against
    ``first < mid < second`` is refused by it, and so by our checker; ``0 1 2`` is accepted."""
    text = """(define (domain twice) (:predicates (a) (b))
      (:task t) (:method m :parameters () :task (t)
        :subtasks (and (first (step)) (mid (mark)) (second (step))) :ordering (and (< first mid) (< mid second)))
      (:action step :parameters () :effect (a))
      (:action mark :parameters () :precondition (a) :effect (b)))"""
    problem = "(define (problem p) (:domain twice) (:htn :parameters () :subtasks (t)) (:init))"
    from dsl.hddl import import_hddl

    imported = import_hddl(text, problem, "d.hddl", "p.hddl")
    found = plan(imported.domain, imported.domain.network)
    ipc_text = format_ipc(found)
    assert "-> m 0 1 2" in ipc_text
    assert check_plan(imported.domain, to_document(parse_ipc(ipc_text), imported.domain)) == []
    tampered = ipc_text.replace("-> m 0 1 2", "-> m 2 1 0")
    assert check_plan(imported.domain, to_document(parse_ipc(tampered), imported.domain))


def test_a_decomposition_thousands_of_levels_deep_is_printed_without_recursion():
    """A recursive domain's tree is as deep as its plan is long (`walk → step, walk`): the IPC output numbers
    its methods with a stack, in the same pre-order."""
    from dsl.core import TaskInstance
    from dsl.htn import GroundAction, Plan, TreeNode

    depth = 5000
    node = TreeNode("t", TaskInstance("walk", ()), "stop", (), depth, None, ())
    for i in reversed(range(depth)):
        step = TreeNode("s", TaskInstance("step", (f"x{i}",)), None, (), i, i, ())
        node = TreeNode("t", TaskInstance("walk", ()), "again", (), i, None, (step, node))
    actions = tuple(GroundAction("step", (f"x{i}",)) for i in range(depth))
    text = format_ipc(Plan(actions, (node,), None, True))
    lines = text.splitlines()
    assert lines[depth + 1] == f"root {depth}"
    assert lines[depth + 2] == f"{depth} walk -> again 0 {depth + 1}"
    assert lines[-2] == f"{2 * depth} walk -> stop"


WALK = Path(__file__).parent / "fixtures" / "hddl" / "walk-domain.hddl"


def _walk_problem(tmp_path: Path, steps: int) -> Path:
    """A path of `steps` places to walk along: `go → step, go` recurses once per step."""
    places = " ".join(f"p{i}" for i in range(steps + 1))
    nexts = " ".join(f"(next p{i} p{i + 1})" for i in range(steps))
    problem = tmp_path / "walk-problem.hddl"
    problem.write_text(f"(define (problem walk-{steps}) (:domain walk)\n (:objects {places} - place)\n"
                       f" (:htn :ordered-subtasks (and (go)))\n (:init (at p0) {nexts} (goal p{steps})))\n")
    return problem


def test_an_ipc_plan_thousands_of_levels_deep_is_checked_without_recursion(tmp_path, capsys):
    """`mgc plan --check` reads an IPC plan whose tree is as deep as the plan is long (it was E012, recursion
    too deep, past about a thousand levels), and a decomposition listed below itself is E958 at its line."""
    from mgc.cli import main

    problem = _walk_problem(tmp_path, 2500)
    assert main(["plan", "--hddl", str(WALK), str(problem), "--format", "ipc", "-o", str(tmp_path / "p.ipc")]) == 0
    capsys.readouterr()
    assert main(["plan", "--hddl", str(WALK), str(problem), "--check", str(tmp_path / "p.ipc")]) == 0
    assert "valid plan of 2500 actions" in capsys.readouterr().out
    loop = tmp_path / "loop.ipc"
    loop.write_text("==>\n0 step p0 p1\nroot 1\n1 go -> again 0 2\n2 go -> again 0 1\n<==\n")
    assert main(["plan", "--hddl", str(WALK), str(problem), "--check", str(loop)]) == 1
    assert f"{loop}:4:1: error[E958]: decomposition 1 is below itself" in capsys.readouterr().err
