"""The reach checks made before anything moves (seed 001, Section VI.B; `mgc simulate` and `mgc verify`
make the same ones, by these functions).

After `kinematics.assembly.site_layout` has placed the planned layout in the arm's site, `up_front_reach`
asks, in order: does every screw reach down into each bar it joins (`stack_check`: bars stacked on bars climb,
and a loop may climb too high for its closing screw), and does every planned and every loose grasp, and the
approach above it, have an IK solution within the joint limits (`reach_check`)? Each failure is a
`ReachProblem` naming the part and the joints involved; the application reports them as E805 (`E_REACH`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from dsl.assembly import ConnectionGraph, Kit, ObjectId, Pose

from kinematics.assembly.coordinates import HOME, HOVER, grasp_x4, part_name, part_transform, pose_of
from kinematics.reach import ReachTarget, check_reach
from kinematics.model import Model

E_REACH = "E805"
"""An assembly the arm cannot build: a part's planned or start pose out of the LWA3's reach."""


def stack_check(layout: Mapping[ObjectId, Pose], graph: ConnectionGraph, kit: Kit) -> list[str]:
    """Screws of the planned layout whose shaft does not reach down into every bar they join: each bar lies
    on the earlier bars it is screwed to (`dsl.assembly.plan_layout`), so a loop of many bars climbs, and the
    screw closing it may stand too high above the first bar (a pentagon built around in order: 24 mm for a
    20 mm shaft). One message per such screw."""
    return [why for _, _, why in _stack_failures(layout, graph, kit)]


def _stack_failures(layout: Mapping[ObjectId, Pose], graph: ConnectionGraph,
                    kit: Kit) -> list[tuple[ObjectId, ObjectId, str]]:
    """`stack_check`'s failures as (screw, bar, description)."""
    kinds = graph.kinds
    out = []
    by_screw: dict[ObjectId, list[ObjectId]] = {}
    for c in sorted(graph.connections):
        by_screw.setdefault(c.screw, []).append(c.bar)
    for s, bars in sorted(by_screw.items()):
        bottom = layout[s].z - kit.screw.shaft_length
        for b in bars:
            top = layout[b].z + kit.bar(kinds[b]).thickness
            if bottom >= top:
                out.append((s, b, f"{part_name(s)} cannot reach down into {part_name(b)}: it stands on the bars "
                                  f"stacked {(layout[s].z - layout[b].z) * 1000:.0f} mm above {part_name(b)}'s "
                                  f"underside and its shaft is {kit.screw.shaft_length * 1000:.0f} mm long"))
    return out


REACH_IK_RESTARTS = 4
"""Restarts of the inverse kinematics that checks each grasp before the first move (`reach_check`); a grasp
inside `REACH` converges from `HOME` at once, so the restarts only matter for one that is not."""


def reach_check(model: Model, kit: Kit, graph: ConnectionGraph, poses: Mapping[ObjectId, np.ndarray],
                what: str) -> list[tuple[ObjectId, str]]:
    """Every part of `poses` (4×4 frames; `what` says which: ``planned``, ``start``) whose top-down grasp, or
    the approach `HOVER` above it, no configuration within the joint limits reaches: (part, description)."""
    return [(o, why) for o, _, why in _ik_failures(model, kit, poses, what)]


def _ik_failures(model: Model, kit: Kit, poses: Mapping[ObjectId, np.ndarray],
                 what: str) -> list[tuple[ObjectId, tuple[str, ...], str]]:
    """`reach_check`'s failures as (part, the arm joints at a limit in the closest configuration found,
    description), by `kinematics.check_reach` — the one reach check of `mgc run`, `simulate` and `verify`."""
    out = []
    q0 = np.array(HOME, dtype=float)
    for o, frame in sorted(poses.items()):
        g = grasp_x4(frame, o, kit, 0.0)
        targets = []
        for lift in (0.0, HOVER):
            x = g.copy()
            x[2] += lift
            r = math.hypot(x[0], x[1])
            targets.append(ReachTarget(part_name(o), f"{part_name(o)} {what} at ({frame[0, 3]:.3f}, "
                                                      f"{frame[1, 3]:.3f}) m: its grasp {'approach ' if lift else ''}"
                                                      f"{r:.3f} m from the base", pose_of(x)))
        for miss in check_reach(model, "tcp", targets, q0, restarts=REACH_IK_RESTARTS, first_only=True):
            limits = (f", closest with {', '.join(miss.joints_at_limit)} at "
                      f"{'its limit' if len(miss.joints_at_limit) == 1 else 'their limits'}"
                      if miss.joints_at_limit else "")
            out.append((o, miss.joints_at_limit,
                        f"{miss.what} is out of the arm's reach (missed by {miss.position_residual * 1000:.0f} mm"
                        f"{limits})"))
    return out


@dataclass(frozen=True)
class ReachProblem:
    """One failed up-front reach check (E805): the part it names, the joints involved (the screw joint that
    does not reach into a bar, or the arm joints at a limit), and the message `mgc simulate` and
    `mgc verify` both report."""

    part: str
    joints: tuple[str, ...]
    message: str

    def to_json(self) -> dict:
        return {"part": self.part, "joints": list(self.joints), "message": self.message}


def up_front_reach(model: Model, kit: Kit, graph: ConnectionGraph, layout: Mapping[ObjectId, Pose],
                   start: Mapping[ObjectId, np.ndarray]) -> list[ReachProblem]:
    """The reach checks made before anything moves, after `site_layout` has placed the plan (`layout`) in
    the site: every screw reaches into each bar it joins (`stack_check`; when one does not, the arm is not
    asked), then every planned and every loose (`start`) grasp by IK within the joint limits
    (`reach_check`). Empty when the arm can build the assembly."""
    too_high = _stack_failures(layout, graph, kit)
    if too_high:
        return [ReachProblem(part_name(s), (f"{part_name(s)}→{part_name(b)}",),
                             f"the kit cannot build this assembly flat: {why}") for s, b, why in too_high]
    planned = {o: part_transform(p) for o, p in layout.items()}
    return [ReachProblem(part_name(o), joints, f"the arm cannot build this assembly: {why}")
            for poses, what in ((planned, "planned"), (start, "start"))
            for o, joints, why in _ik_failures(model, kit, poses, what)]
