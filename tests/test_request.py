"""One request → task network function (`dsl.request.task_request`) behind `mgc parse`, `mgc plan` and
`mgc run`: a command, `--task` terms, or the file's own `init tasks`; the commands accept the same requests."""
from __future__ import annotations

import json

import pytest

import dsl
import grammars
from dsl.request import COMMAND_LINE, task_request
from mgc.cli import main

PICK_UP = grammars.path("pick_up.mg")


@pytest.fixture(scope="module")
def domain():
    return dsl.load(PICK_UP)


def test_a_command_is_parsed_with_the_lexicon(domain):
    request = task_request(domain, "pick up the block")
    assert request.ok and request.origin == "command" and request.parse is not None
    assert [str(t) for t in request.network.alpha.values()] == ["pick_up(block1)"]


def test_task_terms_are_done_in_sequence(domain):
    request = task_request(domain, tasks=["grasp(block1)", "pick_up(block1)"])
    assert request.ok and request.origin == "tasks"
    assert request.network.order == frozenset({("t1", "t2")})


@pytest.mark.parametrize("command, tasks", [("pick up the block", ["pick_up(block1)"]), (None, [])])
def test_both_or_neither_is_a_located_error(domain, command, tasks):
    request = task_request(domain, command, tasks)       # pick_up.mg has no `init tasks`
    assert not request.ok
    (d,) = request.diagnostics
    assert d.code == "E301" and d.span.file == COMMAND_LINE
    with pytest.raises(dsl.MgError):
        request.require()


def test_a_bad_command_or_task_keeps_its_diagnostics(domain):
    assert task_request(domain, "pick up the spaceship").diagnostics
    assert task_request(domain, tasks=["pick_up("]).diagnostics[0].code == "E301"


def _with_init_tasks(tmp_path):
    """pick_up.mg with an initial task network."""
    path = tmp_path / "pick_up_init.mg"
    path.write_text(PICK_UP.read_text(encoding="utf-8") + "\ninit tasks pick_up(block1)\n", encoding="utf-8")
    return path


def test_plan_and_run_accept_the_files_init_tasks(tmp_path, capsys):
    path = _with_init_tasks(tmp_path)
    assert main(["plan", str(path), "--format", "json"]) == 0
    planned = json.loads(capsys.readouterr().out)
    scene = str(grammars.path("scenes", "pick_up.json"))
    assert main(["run", str(path), "--scene", scene, "--format", "json", "--no-progress"]) == 0
    ran = json.loads(capsys.readouterr().out)
    assert ran["completed"] and ran["plan"] == planned["plan"]
    assert [a["action"] for a in ran["plan"]] == ["GO_TO", "SEARCH", "MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"]


def test_run_without_a_request_says_what_to_give(capsys):
    assert main(["run", str(PICK_UP), "--no-progress"]) == 1
    err = capsys.readouterr().err
    assert "<command line>" in err and "E301" in err and "init tasks" in err
