"""The static check of an assembly plan: every placement and every arm path of Fig. 13's expansion, checked
before anything moves (seed 001, Section VI) — what `mgc verify`'s ``collision_free`` proves.

`static_check` places the parts in the grammar's order at the poses `site_layout` gives and predicts each of
an object's six moves with Eq. (2) (`predict_path`), checking the carried part with the hand; the checks are
the ones `mgc simulate` makes before each move. A `Finding` names the objects in contact.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from dsl.assembly import Kit, ObjectId, graph_from_symbols, parse_symbol

from kinematics.assembly.coordinates import (FINGER_OPEN, HOME, YAW_SCALE, grasp_heading, grasp_x4, hover_above,
                                             part_name, part_transform, release_x4, wrist_heading, x4_of)
from kinematics.assembly.motion import MoveProfile, predict_path
from kinematics.assembly.site import loose_layout, site_layout
from kinematics.assembly.world import AssemblyWorld, Gripper, check_placements, placement_order
from kinematics.control import Gains
from kinematics.forward import fk
from kinematics.model import Model


@dataclass(frozen=True)
class Finding:
    """A collision found before anything moves: a `placement` of `part`, or the arm's `path` while handling
    it (`move` says which of its moves), with the names of the objects in contact."""

    kind: str
    part: str
    objects: tuple[str, ...]
    move: str = ""

    def to_json(self) -> dict:
        return {"kind": self.kind, "part": self.part, "objects": list(self.objects), "move": self.move}

    def __str__(self) -> str:
        what = f"placing {self.part}" if self.kind == "placement" else f"the arm path ({self.move}) for {self.part}"
        return f"{what} collides: {', '.join(self.objects)}"


@dataclass(frozen=True)
class StaticCheck:
    """What `static_check` found (nothing when the plan is `free`), and how many placements and arm paths it
    checked."""

    findings: tuple[Finding, ...]
    placements: int
    paths: int

    @property
    def free(self) -> bool:
        """No placement and no arm path collides."""
        return not self.findings


def static_check(model: Model, kit: Kit, connections: Sequence, gains: Gains, v_max: float, a_max: float,
                 start: Mapping[ObjectId, np.ndarray] | None = None) -> StaticCheck:
    """Every placement and every arm path of Fig. 13's expansion of `connections`, checked before anything
    moves: the parts are placed in the grammar's order at the poses `site_layout` gives; each object's six
    moves (above, down, grasp; up, above the goal, down, release; up) are predicted with Eq. (2)
    (`predict_path`) and checked with the carried part moving with the hand. `start` overrides where the
    loose parts lie (default `loose_layout`)."""
    graph = graph_from_symbols(connections, kit)
    planned = {o: part_transform(p) for o, p in site_layout(graph, kit).items()}
    poses = dict(loose_layout(graph, kit))
    poses.update(start or {})
    hand = Gripper.of(model)
    tcp, arm = hand.tcp, hand.arm
    world = AssemblyWorld(model, graph, kit, poses, hand.hand_links)
    order = placement_order(tuple(graph_connections_in_order(connections)))
    findings = [Finding("placement", part_name(o), hits) for o, hits in check_placements(world, order, planned)]
    q = np.array(HOME, dtype=float)
    paths = 0

    def move(goal: np.ndarray, part: ObjectId, label: str, carried=None) -> None:
        nonlocal q, paths
        x_0 = x4_of(fk(model, q)[tcp])
        goal = np.array(goal, dtype=float)
        goal[3] = wrist_heading(goal[3] / YAW_SCALE, goal[:2]) * YAW_SCALE
        path = predict_path(model, q, tcp, arm, MoveProfile.plan(x_0, goal, v_max, a_max), gains)
        paths += 1
        check = world.check_path(path, carried, part)
        if not check.free:
            findings.append(Finding("path", part_name(part), tuple(sorted({n for c in check.contacts
                                                                           for n in (c.a, c.b)})), label))
        q = path[-1].copy()

    for o in order:
        g = grasp_x4(world.poses[o], o, kit, grasp_heading(world.poses[o], o, planned[o]))
        move(hover_above(g), o, "above the part")
        move(g, o, "down to the grasp")
        q[hand.finger] = hand.closed_on(o, graph.kind(o), kit)
        grasp = np.linalg.inv(fk(model, q)[tcp]) @ world.poses[o]
        move(hover_above(g), o, "lift", (o, grasp))
        r = release_x4(planned[o], grasp, o)
        move(hover_above(r), o, "above the goal", (o, grasp))
        move(r, o, "down to the goal", (o, grasp))
        world.set_part(o, planned[o])    # let go RELEASE_CLEARANCE above its plan, it drops onto its support
        q[hand.finger] = FINGER_OPEN
        move(hover_above(r), o, "up from the goal")
    return StaticCheck(tuple(findings), len(order), paths)


def graph_connections_in_order(connections: Sequence):
    """Connections as values (symbols parsed), in the given order."""
    return [parse_symbol(c) if isinstance(c, str) else c for c in connections]
