"""The executor: primitive actions of seed 000 on the simulated LWA3, grasping, failures, violations."""
from __future__ import annotations

import json

import numpy as np
import pytest

import grammars
from dsl.core.diagnostics import MgError
from dsl.core.network import TaskInstance
from kinematics import Segment, execute, load_scene, load_urdf, make_simulation
from kinematics import MOTION_ROUTINES as r

SCENE = grammars.path("scenes", "pick_up.json")
PICK_UP = ["GO_TO", "SEARCH", "MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"]


def registry() -> dict:
    return {"GO_TO": r.go_to, "SEARCH": r.search, "MOVE_HAND_TO": r.move_hand_to,
            "CLOSE_FINGERS": r.close_fingers, "MOVE_HAND_UP": r.move_hand_up, "OPEN_FINGERS": r.open_fingers,
            "PLACE": r.place, "PICK": r.pick}


def plan(names, obj="block1"):
    return [TaskInstance(n, (obj,)) for n in names]


def scene_file(tmp_path, **changes):
    data = json.loads(SCENE.read_text())
    data["robot"] = str(grammars.path("robots", "lwa3.urdf"))
    for key, value in changes.items():
        data[key].update(value) if isinstance(value, dict) else data.__setitem__(key, value)
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(data, indent=1))
    return path


@pytest.fixture(scope="module")
def model():
    return load_urdf(grammars.path("robots", "lwa3.urdf"))


def simulation(model, path=SCENE):
    return make_simulation(load_scene(path), model)


def test_section_III_A_pick_up_executes_and_the_block_moves_with_the_hand(model, tmp_path):
    path = scene_file(tmp_path, objects={"cup": {"box": [0.04, 0.04, 0.08], "xyz": [0.3, -0.3, 0.04]}},
                      allowed_contacts=[["block1", "table"], ["cup", "table"]])
    sim = simulation(model, path)
    ticks = []
    ex = execute(sim, plan(PICK_UP), registry(), progress=lambda i, n, text: ticks.append((i, n, text)))
    assert [a.name for a in ex.actions] == PICK_UP and all(a.outcome == "ok" for a in ex.actions)
    assert ex.succeeded and ex.violations == ()
    assert ticks[0] == (0, 5, "GO_TO(block1)") and ticks[-1] == (5, 5, "done")
    assert ex.final.grasped == "block1"
    start = load_scene(path).objects
    block = ex.final.objects["block1"]
    np.testing.assert_allclose(block[:3, 3], start["block1"].pose[:3, 3] + [0, 0, 0.15], atol=2e-3)
    np.testing.assert_array_equal(ex.final.objects["cup"], start["cup"].pose)   # nothing else moves
    # held: the block keeps its pose in the hand's frame; the fingers touch it
    np.testing.assert_allclose(ex.final.grasp[:3, 3], 0, atol=2e-3)
    finger = ex.final.q[sim.finger]
    assert finger == pytest.approx(0.025 - 0.002, abs=1e-6)
    times = [a.start for a in ex.actions] + [ex.actions[-1].end]
    assert times == sorted(times) and ex.times[-1] == pytest.approx(ex.actions[-1].end)
    assert np.all(np.diff(ex.times) > 0) and len(ex.times) == len(ex.q) == len(ex.tcp)
    assert model.within_limits(ex.q).all()
    log = ex.log_json()
    assert log["collisions"] == [] and len(log["samples"]) == len(ex.times)
    assert {e["event"] for e in log["events"]} == {"start", "end"}
    assert len(log["samples"][0]["tcp"]["quaternion"]) == 4 and log["joints"][0] == "arm_1_joint"


def test_pick_and_place(model):
    sim = simulation(model)
    ex = execute(sim, plan(PICK_UP) + [TaskInstance("PLACE", ("block1", "ground"))], registry())
    assert ex.succeeded and ex.final.grasped is None
    np.testing.assert_allclose(ex.final.objects["block1"][:3, 3], [0.45, -0.2, 0.025], atol=2e-3)


def test_fail_at_stops_with_the_action_failed(model):
    ex = execute(simulation(model), plan(PICK_UP), registry(), fail_at="CLOSE_FINGERS")
    assert [(a.name, a.outcome) for a in ex.actions] == [
        ("GO_TO", "ok"), ("SEARCH", "ok"), ("MOVE_HAND_TO", "ok"), ("CLOSE_FINGERS", "failed")]
    assert ex.final.grasped is None and not ex.succeeded
    np.testing.assert_array_equal(ex.final.objects["block1"], load_scene(SCENE).objects["block1"].pose)
    ex2 = execute(simulation(model), plan(PICK_UP), registry(), fail_at="SEARCH(block1)")
    assert [a.outcome for a in ex2.actions] == ["ok", "failed"]


def test_fail_at_must_name_a_planned_action(model):
    with pytest.raises(MgError) as info:
        execute(simulation(model), plan(PICK_UP), registry(), fail_at="DANCE")
    d = info.value.diagnostics[0]
    assert d.code == "E421" and "DANCE" in d.message and "GO_TO(block1)" in d.notes[0]


def test_closing_on_nothing_fails(model):
    ex = execute(simulation(model), plan(["GO_TO", "CLOSE_FINGERS"]), registry())
    assert [a.outcome for a in ex.actions] == ["ok", "failed"]
    assert "not between the fingers" in ex.actions[-1].message and ex.final.grasped is None


def test_collision_stops_the_run_and_names_links_and_time(model, tmp_path):
    wall = {"wall": {"box": [0.3, 0.02, 0.3], "xyz": [0.45, 0.075, 0.3]}}
    ex = execute(simulation(model, scene_file(tmp_path, objects=wall)), plan(PICK_UP), registry())
    (v,) = ex.violations
    assert v.kind == "collision" and "wall" in v.links and v.action == "GO_TO(block1)"
    assert 0 < v.time <= ex.times[-1] + 1e-9 and ex.times[-1] == pytest.approx(v.time)
    assert [(a.name, a.outcome) for a in ex.actions] == [("GO_TO", "collision")]
    assert "collision between" in ex.actions[0].message and "wall" in ex.actions[0].message
    log = ex.log_json()
    assert log["collisions"][0]["links"] == list(v.links) and log["collisions"][0]["time"] == v.time


def test_joint_limit_violation_is_reported(model):
    def overreach(sim, state, args):
        qs = np.repeat(state.q[None], 50, axis=0)
        qs[:, 6] = np.linspace(state.q[6], 3.3, 50)  # the wrist's roll arm_7_joint is limited to ±3.14
        return Segment(qs, state)
    reg = dict(registry(), REACH=overreach)
    ex = execute(simulation(model), [TaskInstance("SEARCH", ("block1",)), TaskInstance("REACH", ())], reg)
    (v,) = ex.violations
    assert v.kind == "joint_limit" and v.joints == ("arm_7_joint",) and v.links == ("arm_7_link",)
    assert ex.actions[-1].outcome == "joint_limit"
    inside = model.within_limits(ex.q)  # the log ends at the first sample past the limit
    assert inside[:-1].all() and not inside[-1] and ex.times[-1] == pytest.approx(v.time)


def test_unbound_action_is_an_error_before_anything_moves(model):
    with pytest.raises(MgError) as info:
        execute(simulation(model), plan(["GO_TO", "DANCE"]), registry())
    assert "DANCE" in info.value.diagnostics[0].message


def test_scene_errors_are_located(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{\n  "objects": {\n    "b": {"box": [1, 1]\n  }\n}')
    with pytest.raises(MgError) as info:
        load_scene(bad)
    assert info.value.diagnostics[0].code == "E411" and info.value.diagnostics[0].span.line == 5
    bad.write_text('{\n  "objects": {\n    "b": {"box": [1, 1, 1]}\n  }\n}')
    with pytest.raises(MgError) as info:
        load_scene(bad)
    d = info.value.diagnostics[0]
    assert d.code == "E412" and d.span.line == 3 and "xyz" in d.message


@pytest.mark.parametrize("obj", ["red_big", "ball1"])  # a block turned by 0.3 rad about z; a sphere
def test_pick_up_turned_block_and_sphere(model, obj):
    scene = grammars.path("scenes", "tabletop.json")
    start = load_scene(scene).objects[obj].pose
    ex = execute(simulation(model, scene), plan(PICK_UP, obj), registry())
    assert ex.succeeded and ex.final.grasped == obj
    end = ex.final.objects[obj]
    np.testing.assert_allclose(end[:3, 3], start[:3, 3] + [0, 0, 0.15], atol=2e-3)
    np.testing.assert_allclose(end[:3, :3], start[:3, :3], atol=1e-2)   # carried without turning
    others = [n for n in ex.final.objects if n != obj]
    assert all(np.array_equal(ex.final.objects[n], load_scene(scene).objects[n].pose) for n in others)
