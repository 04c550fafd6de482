"""`mgc recognize`: arguments or a stdin stream, text or JSON lines, located errors."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

import grammars
from mgc.cli import main
from recognize_support import AMBIGUOUS

PICK_UP = str(grammars.path("pick_up.mg"))
SEED = ["GO_TO(block1)", "SEARCH(block1)", "MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)"]


def json_lines(text):
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def test_json_one_object_per_step(capsys):
    assert main(["recognize", PICK_UP, *SEED, "--format", "json"]) == 0
    steps = json_lines(capsys.readouterr().out)
    assert [s["observed"] for s in steps] == SEED
    last = steps[-1]
    assert {"observed", "completed", "pending"} <= set(last)
    assert [c["task"] for c in last["completed"]] == ["Grasp(block1)"]
    (p,) = last["pending"]
    assert p == {"goal": "PickUp(block1)", "missing": ["MOVE_HAND_UP(block1)"], "next": ["MOVE_HAND_UP(block1)"],
                 "probability": 1.0}
    assert last["sentences"] == ["I have done: grasp the block.", "To pick up the block, next I will: lift up the block."]


def test_text_report_is_one_aligned_block_per_action(capsys):
    assert main(["recognize", PICK_UP, *SEED]) == 0
    blocks = capsys.readouterr().out.split("\n\n")
    assert len(blocks) == 4
    assert blocks[-1].splitlines() == [
        "4. CLOSE_FINGERS(block1)",
        "   done     Grasp(block1)",
        "   pending  PickUp(block1)  100%  next MOVE_HAND_UP(block1)",
        "                                  missing MOVE_HAND_UP(block1)",
        "   says     I have done: grasp the block.",
        "            To pick up the block, next I will: lift up the block."]
    assert blocks[0].splitlines()[:2] == ["1. GO_TO(block1)", "   done     MoveTo(block1)"]


def test_text_report_of_the_derived_lexicon_and_a_rejected_action(capsys):
    assert main(["recognize", PICK_UP, "GO_TO(block1)", "CLOSE_FINGERS(block1)", *SEED[1:], "--derived"]) == 0
    blocks = capsys.readouterr().out.split("\n\n")
    assert blocks[1].splitlines() == ["2. CLOSE_FINGERS(block1)",
                                      "   rejected no explanation absorbs it; the goals are as before"]
    last = blocks[-1].splitlines()
    assert last[0] == "5. CLOSE_FINGERS(block1)"
    assert any(line.startswith("   pending  pick_up(block1)") and "next " in line for line in last)
    assert any("I have done: " in line for line in last) and any("next I will: lift up the block" in line
                                                                  for line in last)


@pytest.mark.parametrize("action, code, column", [("FLY(block1)", "E854", 15), ("GO_TO(block1, ground)", "E855", 15),
                                                  ("GO_TO(nothing)", "E855", 15)])
def test_bad_action_is_a_located_error(capsys, action, code, column):
    assert main(["recognize", PICK_UP, "GO_TO(block1)", action]) == 1
    captured = capsys.readouterr()
    assert f"<command line>:1:{column}: error[{code}]" in captured.err
    assert captured.out.startswith("1. GO_TO(block1)\n") and "\n2. " not in captured.out   # the first was reported


def test_bad_prior_and_beam(capsys):
    assert main(["recognize", PICK_UP, "GO_TO(block1)", "--prior", "Nope=1"]) == 1
    assert "E856" in capsys.readouterr().err
    goal = "PickUp"
    for value in ("nan", "inf", "-1", "0"):  # nan and inf were taken and then rejected every observation
        assert main(["recognize", PICK_UP, "GO_TO(block1)", "--prior", f"{goal}={value}"]) == 1, value
        assert "error[E856]" in capsys.readouterr().err, value
    with pytest.raises(SystemExit):
        main(["recognize", PICK_UP, "GO_TO(block1)", "--beam", "0"])


def test_stdin_stream_reports_each_action_as_it_arrives():
    proc = subprocess.Popen([sys.executable, "-m", "mgc", "recognize", PICK_UP, "--format", "json"],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        seen = []
        for action in ["SEARCH(block1)", "# a comment", "", "GO_TO(block1)"] + SEED[2:]:
            proc.stdin.write(action + "\n")
            proc.stdin.flush()
            if action and not action.startswith("#"):
                seen.append(json.loads(proc.stdout.readline()))   # answered before the next line is sent
        proc.stdin.write("MOVE_HAND_TO(block1, block1)\n")
        proc.stdin.close()
        assert proc.wait(timeout=60) == 1
        (diag,) = json.loads(proc.stdout.read())["diagnostics"]    # JSON format: diagnostics as JSON too
        assert (diag["file"], diag["line"], diag["column"], diag["code"]) == ("<stdin>", 7, 1, "E855")
    finally:
        proc.kill()
    assert [s["observed"] for s in seen] == ["SEARCH(block1)", "GO_TO(block1)"] + SEED[2:]
    assert seen[-1]["pending"][0]["next"] == ["MOVE_HAND_UP(block1)"]


N_SHAPE = """domain n
operator A()
operator B()
operator C()
operator D()
task t
task u
method n_shape = t:
  a: A(), b: B(), c: C(), d: D()
  order a < b, c < b, c < d
method ok = u: a: A(), b: B()
  order a < b
"""


def test_derived_lexicon_warnings_are_located_and_recognition_goes_on(tmp_path, capsys):
    path = tmp_path / "n.mg"
    path.write_text(N_SHAPE, encoding="utf-8")
    assert main(["recognize", str(path), "A()", "B()", "--format", "json"]) == 0
    captured = capsys.readouterr()
    assert f"{path}:8:1: warning[W861]: method n_shape:" in captured.err
    steps = json_lines(captured.out)
    assert [c["task"] for c in steps[-1]["completed"]] == ["u"]


def test_rejected_observation_is_reported_not_fatal(capsys):
    assert main(["recognize", PICK_UP, "MOVE_HAND_UP(block1)", "GO_TO(block1)", "--format", "json"]) == 0
    first, second = json_lines(capsys.readouterr().out)
    assert first["rejected"] and first["completed"] == [] and first["pending"] == []
    assert not second["rejected"] and second["pending"][0]["goal"] == "PickUp(block1)"


def test_lexicon_option_shows_the_derived_lexicon(capsys):
    assert main(["recognize", PICK_UP, "--lexicon", "--derived"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("recognize\n")
    assert r"MOVE_HAND_UP(o) : pick_up(o)\{GO_TO(o), SEARCH(o)}\grasp(o)" in out
    assert main(["recognize", PICK_UP, "--lexicon", "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["derived"] is False and doc["goals"] == ["PickUp"]
    assert {"action": "MOVE_HAND_UP", "params": ["o"], "category": r"PickUp(o)\Grasp(o)"} in doc["entries"]


def test_beam_cut_is_said_with_a_readable_count(tmp_path, capsys):
    """Packed explanations can stand for astronomically many: the text rounds the count, JSON keeps it exact."""
    path = tmp_path / "amb.mg"
    path.write_text(AMBIGUOUS, encoding="utf-8")
    actions = ["A0()"] * 36                       # every A0 a P or a Q: 2^36 explanations, 37 classes
    assert main(["recognize", str(path), *actions, "--beam", "2", "--format", "json"]) == 0
    last = json_lines(capsys.readouterr().out)[-1]
    assert last["approximate"] is True and isinstance(last["explanations"], int)
    assert main(["recognize", str(path), *actions, "--beam", "2"]) == 0
    said = capsys.readouterr().out.splitlines()[-1]
    assert last["explanations"] >= 10 ** 6
    assert f"probabilities approximate (beam cut, about 1e{len(str(last['explanations'])) - 1} explanations kept)" \
        in said
