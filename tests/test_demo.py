"""`mgc demo`: both seeds end to end (000: command → plan → execution → recognition; 001: recordings →
vision → minimum DFA → verification → reenactment), run once with fewer video frames and asserted stage by
stage; the report page; failing stages named, with their dependents skipped and a non-zero exit."""
from __future__ import annotations

import io
import json
import re
import shutil
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest

import grammars
from mgc.cli import main
from mgc.report.html import SECTIONS
from dsl.core.drawing import automaton_drawing as to_svg, layers

STAGES = ["grammars", "command", "plan", "execution", "recordings", "vision", "learning", "verification",
          "reenactment"]
FIG8 = [line.replace('"', "").split() for line in grammars.path("demos", "fig8.txt").read_text("utf-8").splitlines()
        if line.strip()]
PICK_UP = ["GO_TO(block1)", "SEARCH(block1)", "MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)", "MOVE_HAND_UP(block1)"]


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    """The whole demo, once: `mgc demo --format json --frames 1` (only the frames are fewer)."""
    out = tmp_path_factory.mktemp("demo") / "report"
    code, stdout, stderr = run_cli(["demo", "--out", str(out), "--format", "json", "--frames", "1"])
    return code, json.loads(stdout), stderr, out


def stage(summary: dict, name: str) -> dict:
    return next(s for s in summary["stages"] if s["name"] == name)


def test_demo_succeeds_with_every_stage_in_order(demo):
    code, summary, stderr, out = demo
    assert code == 0, summary
    assert summary["ok"] is True and summary["format"] == "mgc-demo/1"
    assert [s["name"] for s in summary["stages"]] == STAGES
    assert all(s["status"] == "ok" and s["message"] is None for s in summary["stages"])
    assert summary["frames"] == 1
    assert "\r" not in stderr and "[#" not in stderr  # no progress bars with --format json
    assert summary["files"] == {"report": str(out / "report.html"), "summary": str(out / "summary.json")}
    assert json.loads((out / "summary.json").read_text("utf-8")) == summary


def test_demo_stage_grammars_checks_every_shipped_grammar(demo):
    s = stage(demo[1], "grammars")
    shipped = grammars.shipped_grammars()
    assert s["files"] == len(shipped) and s["failed"] == []
    assert sorted(Path(c["file"]).name for c in s["checked"]) == sorted(p.name for p in shipped)
    for c in s["checked"]:
        assert json.loads(Path(c["compiled"]).read_text("utf-8"))["format"] == "mgc-domain/1"


def test_section_IV_demo_command_has_one_reading_and_its_task_network(demo):
    s = stage(demo[1], "command")
    assert s["command"] == "robot pick up the wooden block from the ground"
    assert s["readings"] == 1
    assert s["logical_form"] == "pick_up(from(the(and(block, wooden)), the(ground)))"
    assert s["task_network"] == {"tasks": [{"id": "t1", "task": "pick_up", "args": ["block1"]}], "order": []}
    doc = json.loads(Path(s["files"]["derivation"]).read_text("utf-8"))
    assert doc["derivation"]["category"] == "S" and "S/NP" in doc["derivation_text"]


def test_section_V_B_demo_plan_is_verified(demo):
    s = stage(demo[1], "plan")
    assert s["actions"] == PICK_UP and s["length"] == 5 and s["verified"] is True
    doc = json.loads(Path(s["files"]["plan"]).read_text("utf-8"))
    assert doc["tree"][0]["task"] == "pick_up" and doc["verified"] is True


def test_section_V_A_demo_execution_is_collision_free_and_recognized(demo):
    s = stage(demo[1], "execution")
    assert s["executed"] == s["planned"] == 5 and s["completed"] is True
    assert s["collisions"] == 0 and s["violations"] == 0 and s["duration"] > 0
    assert s["recognized"] == ["PickUp(block1)"]
    assert s["final_report"] == ["I have done: pick up the block."]
    timeline = json.loads(Path(s["files"]["recognition"]).read_text("utf-8"))
    assert [t["action"] for t in timeline] == PICK_UP  # one report after every executed primitive
    assert all(t["outcome"] == "ok" and t["sentences"] for t in timeline)
    assert all(t["pending"] == ["PickUp(block1)"] for t in timeline[:-1]) and timeline[-1]["pending"] == []
    for key in ("trajectory", "plot", "summary"):
        assert Path(s["files"][key]).is_file()


def test_section_IV_demo_recordings_and_vision_read_the_fig8_strings(demo):
    rec, vis = stage(demo[1], "recordings"), stage(demo[1], "vision")
    out = demo[3]
    assert rec["synthesized"] is True and rec["truth"] == FIG8 and rec["frames_per_phase"] == 1
    assert len(rec["paths"]) == 3 and all(Path(p).is_file() and Path(p).is_relative_to(out) for p in rec["paths"])
    assert vis["strings"] == FIG8 and vis["matches_truth"] is True
    assert vis["frames"] == sum(rec["frames"]) and vis["fps"] > 0


def test_section_V_demo_learning_gives_fig11_dfa(demo):
    s = stage(demo[1], "learning")
    assert s["demonstrations"] == 3 and s["alphabet"] == 8 and s["fig8"] is True
    assert s["dfa"] == {"states": 11, "transitions": 12, "accepting": 1}
    assert s["expected"] == {"states": 11, "transitions": 12}
    assert s["nfa"]["states"] > s["dfa"]["states"]
    assert "automaton demonstrated strings" in Path(s["files"]["learned"]).read_text("utf-8")
    svg = Path(s["files"]["svg"]).read_text("utf-8")
    assert svg.startswith("<svg") and "</svg>" in svg  # Graphviz's drawing or the built-in one: both are SVG
    dfa = json.loads(Path(s["files"]["dfa"]).read_text("utf-8"))["dfa"]
    builtin = to_svg(dfa["states"], dfa["start"], dfa["accepting"], [tuple(t) for t in dfa["transitions"]])
    assert builtin.count("<circle") == 11 + 1  # one more ring for the accepting state


def test_demo_verification_of_learned_automaton_and_motion_grammars(demo):
    s = stage(demo[1], "verification")
    assert set(s["reports"]) == {"learned", "assembly"}
    assert all(r["ok"] and r["summary"]["fail"] == 0 and r["summary"]["pass"] > 0 for r in s["reports"].values())
    assert s["learned_equals_fig8"] is True
    results = json.loads(Path(s["files"]["assembly_json"]).read_text("utf-8"))["results"]
    assert {("grammar.ll1", "pick_place"), ("grammar.ll1", "trapezoid")} <= {(r["rule"], r["subject"]) for r in results}


def test_section_VI_demo_reenactment_matches_the_graph(demo):
    s = stage(demo[1], "reenactment")
    assert s["simulation"] == "completed" and s["completed"] is True and s["graph_matches"] is True
    assert s["collisions"] == 0 and s["placements_checked"] == 6 and s["paths_checked"] > 0
    assert s["string"] in FIG8
    assert s["max_position_error_mm"] <= 2.0 and s["max_angle_error_deg"] <= 2.0
    assert Path(s["files"]["plot"]).is_file()


def test_demo_report_page_has_every_section_and_is_self_contained(demo):
    html = (demo[3] / "report.html").read_text("utf-8")
    for name in SECTIONS:
        assert f'<section id="{name}">' in html
    assert html.count("data:image/png;base64,") == 2  # trajectory and assembly plots embedded
    assert "<svg" in html and "S/NP" in html and "I have done: pick up the block." in html
    assert "grammar.ll1" in html and "11 states, 12 transitions" in html
    assert not re.search(r'src="(?!data:)[^"#]', html)  # nothing loaded from elsewhere
    assert not re.search(r'<link[^>]+href="(?!data:)[^"#]', html)
    # the two 3D replays are linked (not loaded), beside the report
    assert 'href="teleoperation/replay.html"' in html and 'href="assembly/reenactment/replay.html"' in html
    links = re.findall(r'href="([^"]+)"', html)
    # every file the demo wrote is linked, relative to the page, and exists; no absolute path is shown
    assert {"summary.json", "assembly/dfa.svg", "assembly/verify-learned.html", "assembly/learned.mg"} <= set(links)
    assert all(not link.startswith(("/", "file:", "http")) and (demo[3] / link).is_file() for link in links)
    assert str(demo[3]) not in html and str(grammars.path()) not in html


def test_demo_broken_grammar_directory_fails_stage_grammars(tmp_path):
    folder = tmp_path / "grammars"
    shutil.copytree(grammars.path(), folder, ignore=shutil.ignore_patterns("__pycache__", "*.py"))
    (folder / "pick_up.mg").write_text("domain broken\ninit far(x)\n", encoding="utf-8")
    code, stdout, stderr = run_cli(["demo", "--out", str(tmp_path / "out"), "--grammars", str(folder),
                                    "--format", "json"])
    assert code == 1
    summary = json.loads(stdout)
    first = stage(summary, "grammars")
    assert first["status"] == "failed" and summary["ok"] is False
    assert first["message"].startswith("stage grammars failed: 1 of ")
    assert "pick_up.mg:2:6: error[E102]" in first["message"] and "--verbose" in first["message"]
    assert [s["status"] for s in summary["stages"][1:]] == ["skipped"] * (len(STAGES) - 1)
    assert stage(summary, "plan")["message"] == "skipped: needs stage command"
    html = (tmp_path / "out" / "report.html").read_text("utf-8")
    assert all(f'<section id="{n}">' in html for n in SECTIONS) and "skipped: needs stage" in html


def test_demo_corrupt_recording_fails_stage_vision_and_skips_the_rest(tmp_path):
    bad = tmp_path / "corrupt.npz"
    bad.write_bytes(b"PK\x03\x04 this is not a recording")
    code, stdout, stderr = run_cli(["demo", "--out", str(tmp_path / "out"), "--recording", str(bad)])
    assert code == 1
    assert "[FAILED ] assembly      vision" in stdout
    assert re.search(r"stage vision failed: .*corrupt\.npz.*E810.*run `mgc demo --verbose` to see more", stdout)
    for name in ("learning", "verification", "reenactment"):
        assert re.search(rf"\[skipped\] assembly +{name} .*skipped: needs stage", stdout)
    assert "[ok     ] teleoperation execution" in stdout  # the other part does not depend on it
    assert "      after CLOSE_FINGERS(block1): I have done: grasp the block. To pick up the block, next I will: " \
           "lift up the block." in stdout  # the recognizer's running report, in controlled language
    assert "mgc demo: 5 of 9 stages ok, 1 failed, 3 skipped" in stdout
    assert "Traceback" not in stdout + stderr


def test_demo_verbose_failure_shows_the_diagnostics(tmp_path):
    code, stdout, stderr = run_cli(["demo", "--out", str(tmp_path / "out"), "--verbose",
                                    "--recording", str(tmp_path / "missing.npz")])
    assert code == 1
    assert "stage recordings failed: no such recording" in stdout and "(details below)" in stdout
    assert "derivation:" in stdout  # --verbose prints the stages' details


def test_demo_usage_errors():
    with pytest.raises(SystemExit) as exc:
        run_cli(["demo", "--frames", "0"])
    assert exc.value.code == 2
    assert run_cli(["demo", "--grammars", "/nonexistent/folder"])[0] == 2


def test_dfa_svg_layers_by_breadth_first_distance():
    edges = [(0, "a", 1), (0, "b", 2), (1, "c", 3), (2, "d", 3), (3, "e", 3), (3, "f", 0)]
    where = layers(4, 0, edges)
    assert [where[q][0] for q in range(4)] == [0, 1, 1, 2]
    assert where[1] != where[2]
    svg = to_svg(4, 0, {3}, edges, "t")
    assert svg.count("<circle") == 5 and all(f">{s}<" in svg for s in "abcdef")
    assert to_svg(1, 0, set(), [(0, "<&>", 0)]).count("&lt;&amp;&gt;") == 1


def test_progress_draws_only_when_enabled():
    from mgc.progress import Progress

    quiet = io.StringIO()
    Progress(quiet).bar("x")(1, 2, "a")  # a StringIO is no terminal: nothing drawn
    assert quiet.getvalue() == ""
    shown = io.StringIO()
    bar = Progress(shown, enabled=True).bar("reading")
    bar(1, 4, "demo0.npz")
    assert shown.getvalue() == "\r\x1b[K  reading [######..................] 1/4 demo0.npz"
    bar(4, 4, "done")
    assert shown.getvalue().endswith("\r\x1b[K")  # the finished bar is erased
    with Progress(shown, enabled=True).clock("waiting"):
        pass
    assert shown.getvalue().endswith("\r\x1b[K")
