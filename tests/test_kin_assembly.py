"""The kinematics front doors and the assembly's home in the robot's world (`kinematics.assembly`, seed 001,
Section VI): every public name listed once with its line, no module named like a public function, the gripper
both the static check and the plant close with, the plant's Eq. (2), and the motion routines by action."""
from __future__ import annotations

import inspect
import pkgutil
import re

import numpy as np
import pytest

import grammars
import kinematics
import kinematics.assembly
from dsl.assembly import BAR, ObjectId, graph_from_symbols, load_kit
from kinematics import MOTION_ROUTINES, Gains, fk, load_urdf
from kinematics.assembly import (FINGER_OPEN, HOME, HOVER, AssemblyPlant, Gripper, eq2_velocity, hover_above,
                                 loose_layout, part_transform, site_layout, x4_of)

MODEL = load_urdf(grammars.path("robots", "lwa3.urdf"))
KIT = load_kit(grammars.path("kit.json"))
FIG4 = ["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.0-1", "1.2-0→0.1-1", "1.1-0→0.2-0", "1.2-0→0.2-1"]


@pytest.mark.parametrize("door", [kinematics, kinematics.assembly], ids=lambda m: m.__name__)
def test_the_door_lists_each_public_name_once_with_a_line(door):
    listed = re.findall(r"^- `([A-Za-z_0-9]+)`: \S", door.__doc__, flags=re.M)
    assert sorted(listed) == sorted(door.__all__) and len(set(listed)) == len(listed)
    for name in door.__all__:
        value = getattr(door, name)
        assert not inspect.ismodule(value), f"{door.__name__}.{name} is a module"   # `from kinematics import fk`
        assert not name.startswith("_")


def test_no_module_of_a_door_is_named_like_one_of_its_public_names():
    for door in (kinematics, kinematics.assembly):
        modules = {m.name for m in pkgutil.iter_modules(door.__path__)}
        assert not modules & set(door.__all__), door.__name__


def test_what_mgc_and_verify_use_of_the_assembly_is_at_its_door():
    used = {"AssemblyPlant", "AssemblyWorld", "static_check", "site_layout", "loose_layout", "up_front_reach",
            "E_REACH", "MoveProfile", "predict_path", "path_shortfall", "grasp_x4", "release_x4", "grasp_heading",
            "wrist_heading", "hover_above", "check_placements", "placement_order", "part_name", "part_transform",
            "planar_pose", "tilt", "REACH_TOLERANCE", "YAW_SCALE", "FINGER_SPEED"}
    assert used <= set(kinematics.assembly.__all__)


def test_the_gripper_closes_on_the_width_of_each_part():
    hand = Gripper.of(MODEL)
    assert hand.tcp == MODEL.link_index("tcp") and hand.finger not in hand.arm.tolist()
    assert hand.hand_links[-1] == "palm" and all(MODEL.q_index[MODEL.link_index(f)] == hand.finger
                                                 for f in hand.fingers)
    graph = graph_from_symbols(FIG4, KIT)
    for o, kind in graph.objects:
        half = KIT.bar(kind).width / 2 if o.type == BAR else KIT.screw.head_diameter / 2
        assert hand.closed_on(o, kind, KIT) == pytest.approx(max(float(MODEL.lower[hand.finger]), half - hand.inner))
        assert MODEL.lower[hand.finger] <= hand.closed_on(o, kind, KIT) < FINGER_OPEN


def _plant() -> tuple[AssemblyPlant, dict]:
    graph = graph_from_symbols(FIG4, KIT)
    planned = {o: part_transform(p) for o, p in site_layout(graph, KIT).items()}
    start = loose_layout(graph, KIT)
    return AssemblyPlant(MODEL, KIT, graph, planned, start), start


def test_the_plant_grasps_a_part_once_the_fingers_touch_it_and_releases_it_where_fk_puts_it():
    plant, start = _plant()
    bar = ObjectId(0, 0)
    assert plant.fingers_open() and plant.grasped is None and np.allclose(plant.q, HOME)
    plant.command_close(bar)
    for _ in range(200):                                   # 2 s: the fingers close at FINGER_SPEED
        plant.step(np.zeros(len(plant.arm)), 0.01)
    closed = plant.gripper.closed_on(bar, plant.graph.kind(bar), KIT)
    assert plant.grasped == bar and plant.q[plant.finger] == pytest.approx(closed)
    assert plant.handled == [{"part": "bar0", "grasped": plant.handled[0]["grasped"], "released": None}]
    qdot = np.zeros(len(plant.arm))
    qdot[0] = 0.2
    for _ in range(50):                                    # the held part turns with the arm
        plant.step(qdot, 0.01)
    plant.command_open(bar)
    assert plant.grasped is None and plant.handled[0]["released"] == pytest.approx(plant.time)
    expected = fk(MODEL, plant.q)[plant.tcp] @ np.linalg.inv(fk(MODEL, HOME)[plant.tcp]) @ start[bar]
    assert np.allclose(plant.parts[bar], expected, atol=1e-9)
    assert np.allclose(plant.world.poses[bar], plant.parts[bar])


def test_the_plant_s_eq2_is_the_assembly_s_eq2_at_its_configuration():
    plant, _ = _plant()
    gains = Gains(k_x=12.0, k_q=0.5, damping=1e-4)
    x_r = hover_above(x4_of(fk(MODEL, plant.q)[plant.tcp]))
    v_r = np.array([0.0, 0.0, 0.05, 0.0])
    expected = eq2_velocity(MODEL, plant.q, plant.tcp, plant.arm, x_r, v_r, gains)
    assert np.allclose(plant.eq2_velocity(x_r, v_r, gains), expected)
    assert x_r[2] == pytest.approx(x4_of(fk(MODEL, plant.q)[plant.tcp])[2] + HOVER)


def test_the_motion_routines_are_there_by_action():
    from kinematics import routines

    assert MOTION_ROUTINES._fields == ("go_to", "search", "move_hand_to", "close_fingers", "move_hand_up",
                                       "open_fingers", "place", "pick")
    for name, routine in MOTION_ROUTINES._asdict().items():
        assert routine is getattr(routines, name) and callable(routine)
