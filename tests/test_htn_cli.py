"""`mgc plan` end to end: --task and operator commands, JSON shape, exit codes, --check."""
from __future__ import annotations

import json
from pathlib import Path

import grammars
from mgc.cli import main

HERE = Path(__file__).parent / "fixtures" / "htn"
SEED = str(HERE / "seed.mg")
PICK_UP = str(grammars.path("pick_up.mg"))


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_task_json(capsys):
    code, out, _ = run(capsys, "plan", SEED, "--task", "pick_up(block1)", "--format", "json")
    assert code == 0
    doc = json.loads(out)
    assert doc["verified"] is True
    assert [s["action"] for s in doc["plan"]][2:] == ["MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"]
    assert {s["action"] for s in doc["plan"][:2]} == {"GO_TO", "SEARCH"}
    assert all(s["args"] == ["block1"] for s in doc["plan"])
    root = doc["tree"][0]
    assert (root["task"], root["args"], root["method"], root["binding"]) == ("pick_up", ["block1"], "m_pickup",
                                                                            {"o": "block1"})
    assert doc["network"]["tasks"] == [{"id": "t1", "task": "pick_up", "args": ["block1"]}]


def test_plan_operator_command_through_the_translator(capsys):
    code, out, _ = run(capsys, "plan", PICK_UP, "robot pick up the wooden block from the ground", "--format", "json")
    assert code == 0
    doc = json.loads(out)
    assert [s["action"] for s in doc["plan"]] == ["GO_TO", "SEARCH", "MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"]
    assert doc["verified"] is True


def test_plan_the_files_initial_network(capsys):
    code, out, _ = run(capsys, "plan", str(HERE / "interleave.mg"), "--format", "json")
    assert code == 0
    doc = json.loads(out)
    assert [s["action"] for s in doc["plan"]] == ["a1", "b1", "a2", "b2"]
    assert doc["network"]["tasks"] == [{"id": "g", "task": "both", "args": ["x"]}]


def test_plan_text(capsys):
    code, out, _ = run(capsys, "plan", PICK_UP, "--task", "pick_up(block1)")
    assert code == 0
    assert "1. GO_TO(block1)" in out and "t1: pick_up(block1)  by m_pickup" in out and "verified" in out


def test_no_plan_exits_1_with_the_explanation(capsys):
    code, _, err = run(capsys, "plan", SEED, "--task", "pick_up(ball1)")
    assert code == 1
    assert "error[E302]: no plan for pick_up(ball1)" in err and "does not afford MOVE_HAND_UP" in err
    code, out, _ = run(capsys, "plan", SEED, "--task", "pick_up(ball1)", "--format", "json")
    doc = json.loads(out)
    assert code == 1 and doc["plan"] is None and doc["verified"] is False
    assert doc["failure"]["kind"] == "affordance" and doc["diagnostics"][0]["code"] == "E302"


def test_no_plan_points_at_the_failing_literal(capsys):
    code, _, err = run(capsys, "plan", SEED, "--task", "GO_TO(block1)", "--task", "GO_TO(block1)")
    lines = Path(SEED).read_text().splitlines()
    line = next(i for i, text in enumerate(lines, start=1) if "pre not near(o)" in text)
    column = lines[line - 1].index("not near(o)") + 1
    assert code == 1 and f"{SEED}:{line}:{column}: error[E302]" in err
    assert "precondition not near(block1) does not hold" in err and "actions before it: GO_TO(block1)" in err


def test_node_limit_exits_1(capsys):
    code, _, err = run(capsys, "plan", str(HERE / "loop.mg"), "--task", "grow(x)", "--max-nodes", "30")
    assert code == 1 and "no plan within 30 nodes" in err and "--max-nodes" in err


def test_bad_task_and_bad_arguments(capsys):
    code, _, err = run(capsys, "plan", SEED, "--task", "pick_up(nothing)")
    assert code == 1 and "E301" in err and "nothing is not an object" in err
    code, _, err = run(capsys, "plan", SEED)
    assert code == 1 and "give a COMMAND or --task" in err and "no `init tasks`" in err


def test_a_bad_task_term_is_shown_with_a_caret_under_the_wrong_name(capsys):
    """A --task term is not in a file, so the diagnostic carries its text: the term and a caret under the name."""
    code, _, err = run(capsys, "plan", SEED, "--task", "pick_up(block1)", "--task", "pick_up( nothing )")
    assert code == 1
    assert "<command line>:1:10: error[E301]" in err and "\n  pick_up( nothing )\n           ^~~~~~~\n" in err
    code, _, err = run(capsys, "plan", SEED, "--task", "pick_up(block1")
    assert code == 1 and "\n  pick_up(block1\n  ^~~~~~~~~~~~~~\n" in err


def test_check_round_trip_and_tampering(capsys, tmp_path):
    out_file = tmp_path / "plan.json"
    code, _, _ = run(capsys, "plan", SEED, "--task", "pick_up(block1)", "-o", str(out_file))
    assert code == 0 and out_file.is_file()
    code, out, _ = run(capsys, "plan", "--check", str(out_file), SEED, "--format", "json")
    assert code == 0 and json.loads(out) == {"valid": True, "actions": 5, "problems": []}
    doc = json.loads(out_file.read_text())
    doc["plan"].reverse()
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    code, out, _ = run(capsys, "plan", "--check", str(bad), SEED, "--format", "json")
    result = json.loads(out)
    assert code == 1 and not result["valid"]
    assert any(p["where"] == "plan[0]" and "precondition grasped(block1)" in p["message"] for p in result["problems"])
    code, _, err = run(capsys, "plan", "--check", str(bad), SEED)
    assert code == 1 and "E305" in err


def test_check_reports_bad_json_with_its_position(capsys, tmp_path):
    bad = tmp_path / "broken.json"
    bad.write_text('{"plan": [\n  {"action": ]}')
    code, _, err = run(capsys, "plan", "--check", str(bad), SEED)
    assert code == 1 and f"{bad}:2:" in err and "E304" in err
