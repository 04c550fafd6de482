"""`mgc run`: the command translated, planned, executed on the simulated arm, and the executed actions recognized."""
from __future__ import annotations

import json

import pytest

import grammars
from mgc.cli import main

PICK_UP = str(grammars.path("pick_up.mg"))
COMMAND = "robot pick up the wooden block from the ground"
ACTIONS = ["GO_TO", "SEARCH", "MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"]


def run_json(capsys, *argv):
    code = main(["run", *argv, "--format", "json"])
    captured = capsys.readouterr()
    return code, json.loads(captured.out), captured.err


def test_run_command_end_to_end_writes_log_and_plot(capsys, tmp_path):
    code, summary, err = run_json(capsys, PICK_UP, COMMAND, "--out", str(tmp_path / "out"))
    assert code == 0 and summary["completed"] is True and summary["collisions"] == []
    assert [a["action"] for a in summary["plan"]] == ACTIONS
    assert [(a["action"], a["args"], a["outcome"]) for a in summary["executed"]] == [
        (n, ["block1"], "ok") for n in ACTIONS]
    assert [r["observed"] for r in summary["recognition"]] == [f"{n}(block1)" for n in ACTIONS]
    assert summary["goals"]["completed"][0]["task"] == "PickUp(block1)" and summary["goals"]["pending"] == []
    assert "[" not in err  # stderr is not a terminal here: no progress bar litters it
    log = json.loads((tmp_path / "out" / "trajectory.json").read_text())
    assert log["joints"][:2] == ["arm_1_joint", "arm_2_joint"] and log["collisions"] == []
    times = [s["time"] for s in log["samples"]]
    assert times == sorted(times) and times[-1] == pytest.approx(summary["duration"])
    assert all(len(s["q"]) == 8 and len(s["tcp"]["position"]) == 3 for s in log["samples"][:5])
    # the hand ends above the block's place: its centre height (0.025 m) plus the lift (0.15 m)
    assert log["samples"][-1]["tcp"]["position"] == pytest.approx([0.5, 0.15, 0.175], abs=2e-3)
    assert {e["event"] for e in log["events"]} == {"start", "end"}
    png = (tmp_path / "out" / "trajectory.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["completed"] is True


def test_run_fail_at_leaves_the_goal_pending(capsys):
    code, summary, _ = run_json(capsys, PICK_UP, "--task", "pick_up(block1)", "--fail-at", "CLOSE_FINGERS",
                                "--no-progress")
    assert code == 1 and summary["completed"] is False
    assert [a["outcome"] for a in summary["executed"]] == ["ok", "ok", "ok", "failed"]
    # recognition sees only what was executed successfully
    assert [r["observed"] for r in summary["recognition"]][-1] == "MOVE_HAND_TO(block1)"
    (pending,) = summary["goals"]["pending"]
    assert pending["goal"] == "PickUp(block1)" and "CLOSE_FINGERS(block1)" in pending["missing"]
    assert summary["goals"]["completed"] == []


def test_run_collision_is_reported_with_links_and_time(capsys, tmp_path):
    scene = json.loads(grammars.path("scenes", "pick_up.json").read_text())
    scene["robot"] = str(grammars.path("robots", "lwa3.urdf"))
    scene["objects"]["wall"] = {"box": [0.3, 0.02, 0.3], "xyz": [0.45, 0.075, 0.3]}
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    code, summary, _ = run_json(capsys, PICK_UP, COMMAND, "--scene", str(tmp_path / "scene.json"), "--no-progress")
    assert code == 1
    (c,) = summary["collisions"]
    assert "wall" in c["links"] and c["time"] > 0 and c["action"] == "GO_TO(block1)"
    assert summary["executed"][-1]["outcome"] == "collision" and summary["recognition"] == []
    main(["run", PICK_UP, COMMAND, "--scene", str(tmp_path / "scene.json"), "--no-progress"])
    text = capsys.readouterr().out
    assert "collisions: collision between" in text and "wall" in text and "stopped after" in text


def test_run_text_summary(capsys):
    assert main(["run", PICK_UP, "--task", "pick_up(block1)", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "collisions: none" in out and "recognized: PickUp(block1)" in out and "completed after" in out


@pytest.mark.parametrize("argv,needle", [
    ([PICK_UP, "robot dance"], "dance"),
    ([PICK_UP, "--task", "pick_up(block1)", "--scene", "/nonexistent/scene.json"], "cannot read scene"),
    ([PICK_UP], "give a COMMAND or --task"),
])
def test_run_errors_are_diagnostics(capsys, argv, needle):
    assert main(["run", *argv, "--no-progress"]) == 1
    assert needle in capsys.readouterr().err


def test_run_scene_must_place_every_object(capsys, tmp_path):
    scene = {"robot": str(grammars.path("robots", "lwa3.urdf")), "objects": {}}
    (tmp_path / "empty.json").write_text(json.dumps(scene))
    assert main(["run", PICK_UP, "--task", "pick_up(block1)", "--scene", str(tmp_path / "empty.json"),
                 "--no-progress"]) == 1
    err = capsys.readouterr().err
    assert "block1" in err and "E416" in err


def test_run_draws_a_progress_bar_on_a_terminal(monkeypatch, capsys):
    import io
    import sys

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert main(["run", PICK_UP, "--task", "pick_up(block1)"]) == 0     # with --format json it draws nothing
    drawn = terminal.getvalue()
    assert "executing [" in drawn and "4/5 MOVE_HAND_UP" in drawn
    capsys.readouterr()


# ------------------------------------------------------------------------------ contacts, reach (issue 19)

PUT_ON = str(grammars.path("put_on_table.mg"))


def scene_file(tmp_path, base: str, edit) -> str:
    scene = json.loads(grammars.path("scenes", base).read_text())
    scene["robot"] = str(grammars.path("robots", "lwa3.urdf"))
    edit(scene)
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene, indent=1))
    return str(path)


def diagnostics(capsys, *argv) -> list[dict]:
    code = main(["run", *argv, "--format", "json", "--no-progress"])
    assert code == 1
    return json.loads(capsys.readouterr().out)["diagnostics"]


def test_a_location_below_the_table_is_refused_at_its_line(capsys, tmp_path):
    scene = scene_file(tmp_path, "put_on_table.json",
                       lambda s: s["locations"]["table1"].update(xyz=[0.45, -0.2, -0.009]))
    (d,) = diagnostics(capsys, PUT_ON, "--task", "put_on(block1, table1)", "--scene", scene)
    lines = open(scene).read().splitlines()
    assert d["code"] == "E417" and "9.0 mm inside the table" in d["message"]
    assert d["file"] == scene and "\"table1\"" in lines[d["line"] - 1]


def test_objects_interpenetrating_at_the_start_are_refused(capsys, tmp_path):
    scene = scene_file(tmp_path, "put_on_table.json", lambda s: s["objects"]["block1"].update(xyz=[0.5, 0.15, 0.016]))
    (d,) = diagnostics(capsys, PUT_ON, "--task", "put_on(block1, table1)", "--scene", scene)
    assert d["code"] == "E418" and "block1 and table" in d["message"] and "9.0 mm deep" in d["message"]


@pytest.mark.parametrize("x", [1.15, 3.0])
def test_an_unreachable_block_is_diagnosed_before_the_arm_moves(capsys, tmp_path, x):
    scene = scene_file(tmp_path, "pick_up.json", lambda s: s["objects"]["block1"].update(xyz=[x, 0.15, 0.025]))
    found = diagnostics(capsys, PICK_UP, COMMAND, "--scene", scene)
    assert {d["code"] for d in found} == {"E419"}
    grasp = next(d for d in found if "the grasp of block1" in d["message"])
    assert f"({x:.3f}, 0.150, 0.025) m" in grasp["message"] and "misses it by" in grasp["message"]


def test_every_contact_is_listed_with_its_pair_time_and_depth(capsys):
    code, summary, _ = run_json(capsys, PUT_ON, "--task", "put_on(block1, table1)", "--no-progress")
    assert code == 0 and summary["collisions"] == []
    on_table = [c for c in summary["contacts"] if {c["a"], c["b"]} == {"block1", "table"}]
    assert len(on_table) == 2                                      # at the start, and after the put-down
    assert on_table[0]["start"] == 0.0 and on_table[1]["start"] > on_table[0]["end"]
    assert all(c["allowed"] and 0.0 <= c["depth"] <= 5e-4 for c in summary["contacts"])


def test_an_allowed_contact_pressed_in_too_deep_is_a_collision(tmp_path):
    """The executor's own check, below the scene refusal: a segment driving the held block 3 mm into the table."""
    import numpy as np

    from kinematics import execute, load_scene, load_urdf, make_simulation
    from kinematics.executor import Segment, SimState, initial_state

    sim = make_simulation(load_scene(grammars.path("scenes", "pick_up.json")),
                          load_urdf(grammars.path("robots", "lwa3.urdf")))
    start = initial_state(sim)

    def press(sim, state, args):
        objects = dict(state.objects)
        pose = np.array(objects["block1"])
        pose[2, 3] -= 0.003
        objects["block1"] = pose
        sim.world.set_object_pose("block1", pose)
        return Segment(np.repeat(state.q[None], 3, axis=0), SimState(state.time + 0.02, state.q, objects))

    class Act:
        name, args = "PRESS", ("block1",)

    ex = execute(sim, [Act()], {"PRESS": press}, state=start)
    (v,) = ex.violations
    assert v.kind == "collision" and set(v.links) == {"block1", "table"} and v.allowed
    assert v.depth == pytest.approx(0.003, abs=1e-6) and "3.0 mm deep" in str(v)
