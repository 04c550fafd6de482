"""The plant `mgc simulate` drives: the simulated arm, the kit's parts and the grasp, tick by tick (seed 001,
Section VI; Fig. 13).

The Motion Grammar's semantic actions (bound to the plant by the application's registry) read its sensors —
the TCP in task coordinates with a continuous heading (`AssemblyPlant.x`), how far a part lies from its
planned pose, whether the fingers are open — and command its actuators: close the fingers on a part (it is
grasped once they touch it), open them (the part is released at the gripper's forward-kinematics pose), and
`AssemblyPlant.step` the joints by the joint velocities of Eq. (2) (`AssemblyPlant.eq2_velocity`). The joints
stop at their URDF limits, as a real arm's do; a part moves only while grasped. `AssemblyPlant.world` is the
collision world the placements and paths are checked in.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from dsl.assembly import BAR, ConnectionGraph, Kit, ObjectId

from kinematics.assembly.coordinates import FINGER_OPEN, HOME, YAW_SCALE, part_name, planar_pose, tcp_yaw, tilt, x4_of
from kinematics.assembly.motion import eq2_velocity
from kinematics.assembly.world import AssemblyWorld, Gripper
from kinematics.collision import CONTACT_TOLERANCE  # noqa: F401  (named in the docstrings)
from kinematics.control import Gains
from kinematics.forward import fk
from kinematics.model import Model
from kinematics.task_control import ArmChain

FINGER_SPEED = 0.06
"""Speed (m/s) at which each finger opens and closes: a grasp of a bar from the open hand takes about 0.3 s."""


DROP_LIMIT = 0.005
"""Farthest (m) a released part falls onto its support: it is let go `RELEASE_CLEARANCE` above it, and the
arm's settling error is within a millimetre; a part let go higher stays where it was released."""


class AssemblyPlant:
    """The simulated world the controller acts on: joints, parts, the grasp, and the collision world.

    `planned` and `start` map every part to a 4×4 frame: where the plan puts it, and where it lies now.
    Built at `HOME` with the hand open; `time` counts the simulated seconds of `step`.
    """

    def __init__(self, model: Model, kit: Kit, graph: ConnectionGraph, planned: Mapping[ObjectId, np.ndarray],
                 start: Mapping[ObjectId, np.ndarray], finger_speed: float = FINGER_SPEED):
        self.model, self.kit, self.graph = model, kit, graph
        self.finger_speed = finger_speed
        self.planned = planned
        self.parts = {o: np.array(p, dtype=float) for o, p in start.items()}
        self.gripper = Gripper.of(model)
        self.tcp, self.arm, self.finger = self.gripper.tcp, self.gripper.arm, self.gripper.finger
        self.chain = ArmChain.build(model, self.tcp, self.arm)
        self.world = AssemblyWorld(model, graph, kit, self.parts, self.gripper.hand_links)
        self.q = np.array(HOME, dtype=float)
        self.time = 0.0
        self.grasped: ObjectId | None = None
        self.grasp: np.ndarray | None = None
        self.focus: ObjectId | None = None
        self.finger_target = FINGER_OPEN
        self.closing: ObjectId | None = None
        self.collisions: list[dict] = []
        self.contacts: list[dict] = []
        self.paths_checked = 0
        self.last_qdot = np.zeros(len(self.arm))
        self.handled: list[dict] = []
        self.lower, self.upper = model.lower[self.arm], model.upper[self.arm]
        self.poses = fk(model, self.q)
        self.heading = tcp_yaw(self.poses[self.tcp])
        parts = set(self.world.names.values()) | {"table"}
        for c in self.world.world.contacts():      # the parts as they lie at the start, on the table
            if c.a in parts and c.b in parts:
                self.contacts.append({"a": c.a, "b": c.b, "time": 0.0, "depth": c.depth, "allowed": c.allowed})

    # sensors -------------------------------------------------------------------------------------------
    def x(self) -> np.ndarray:
        """Task coordinates of the TCP with a continuous heading (see `yaw`)."""
        x = x4_of(self.poses[self.tcp])
        x[3] = self.heading * YAW_SCALE
        return x

    def yaw(self) -> float:
        """The TCP heading, unwrapped from tick to tick: a wrist turning through ±π reads on continuously
        (π + 0.1, not −π + 0.1), as the references of Fig. 12's profiles do, so the guard
        ``|x − x_r| < ε`` compares like with like."""
        return self.heading

    def placement_error(self, o: ObjectId) -> tuple[float, float]:
        """How far part `o` lies from its planned pose: position (m) and angle (rad: its tilt, and for a bar
        its heading error)."""
        now, plan = self.parts[o], self.planned[o]
        position = float(np.linalg.norm(now[:3, 3] - plan[:3, 3]))
        angle = tilt(now)
        if o.type == BAR:
            angle = max(angle, abs(math.remainder(planar_pose(now).theta - planar_pose(plan).theta, 2 * math.pi)))
        return position, angle

    def fingers_open(self) -> bool:
        """The fingers are fully open."""
        return self.q[self.finger] >= FINGER_OPEN - 1e-9

    def eq2_velocity(self, x_r: np.ndarray, v_r: np.ndarray, gains: Gains) -> np.ndarray:
        """Eq. (2) at the current configuration for task-coordinate reference `x_r` and velocity `v_r`: the
        arm's joint velocities (`kinematics.assembly.eq2_velocity`)."""
        return eq2_velocity(self.model, self.q, self.tcp, self.arm, np.asarray(x_r, dtype=float),
                            np.asarray(v_r, dtype=float), gains, self.poses, self.chain)

    # actuators -----------------------------------------------------------------------------------------
    def command_close(self, o: ObjectId) -> None:
        """Close the fingers on part `o`; it is grasped once they touch it (in `step`)."""
        self.finger_target = self.gripper.closed_on(o, self.graph.kind(o), self.kit)
        self.closing = o

    def command_open(self, o: ObjectId) -> None:
        """Open the fingers; the held part is released where the gripper's forward kinematics puts it."""
        if self.grasped is not None:
            self.parts[self.grasped] = self.poses[self.tcp] @ self.grasp  # released at the FK pose
            self.world.set_part(self.grasped, self.parts[self.grasped])
            self.handled[-1]["released"] = round(self.time, 4)
            self._settle(self.grasped)
        self.grasped, self.grasp, self.closing = None, None, None
        self.finger_target = FINGER_OPEN

    def _settle(self, o: ObjectId) -> None:
        """The part just released comes to rest: every contact it makes (the hand's left out) is recorded
        with its depth in `contacts` — one pressed deeper than `CONTACT_TOLERANCE`, or not allowed at all, is
        a collision — and a part released pressed into what it rests on (within the tolerance, as a guard ε
        allows) is pushed back up onto its surface."""
        name = part_name(o)
        hand = set(self.gripper.hand_links)
        self._drop(o)
        touching = [c for c in self.world.world.contacts()
                    if name in (c.a, c.b) and not ({c.a, c.b} & hand)]
        lift = 0.0
        for c in touching:
            other = c.b if c.a == name else c.a
            self.contacts.append({"a": c.a, "b": c.b, "time": round(self.time, 4), "depth": c.depth,
                                  "allowed": c.allowed})
            if c.collides:
                self.collisions.append({"kind": "contact", "objects": [name, other], "time": round(self.time, 4),
                                        "depth": c.depth})
            elif c.point[2] < self.parts[o][2, 3] + 1e-9:   # resting on what is below it
                lift = max(lift, c.depth)
        if lift > 0.0:
            self.parts[o][2, 3] += lift
            self.world.set_part(o, self.parts[o])

    def _drop(self, o: ObjectId) -> None:
        """A part let go above its support (by at most `DROP_LIMIT`) falls onto it: the table, or a bar it
        may rest on (an allowed contact), whichever is nearest below."""
        name = part_name(o)
        world = self.world
        supports = [b for a, b in (sorted(p) for p in world.allowed) if a == name] + \
                   [a for a, b in (sorted(p) for p in world.allowed) if b == name]
        gaps = [world.world.distance(name, other) for other in supports
                if other == "table" or self.parts[next(k for k, v in world.names.items() if v == other)][2, 3]
                < self.parts[o][2, 3]]
        gap = min(gaps, default=math.inf)
        if 0.0 < gap <= DROP_LIMIT:
            self.parts[o][2, 3] -= gap
            world.set_part(o, self.parts[o])

    def step(self, qdot_arm: np.ndarray | None, dt: float) -> None:
        """Advance `dt` seconds: the arm at joint velocities `qdot_arm` (None: nothing moves, not even the
        fingers), the fingers toward their target at `finger_speed`."""
        if qdot_arm is not None:
            # the joints stop at their URDF limits, as a real arm's do
            self.q[self.arm] = np.clip(self.q[self.arm] + qdot_arm * dt, self.lower, self.upper)
            f = self.q[self.finger]
            move = float(np.clip(self.finger_target - f, -self.finger_speed * dt, self.finger_speed * dt))
            self.q[self.finger] = f + move
            if self.closing is not None and abs(self.q[self.finger] - self.finger_target) < 1e-9:
                self.poses = fk(self.model, self.q)
                self.grasped, self.closing = self.closing, None
                self.grasp = np.linalg.inv(self.poses[self.tcp]) @ self.parts[self.grasped]
                self.handled.append({"part": part_name(self.grasped), "grasped": round(self.time, 4),
                                     "released": None})
        self.time += dt
        self.poses = fk(self.model, self.q)
        raw = tcp_yaw(self.poses[self.tcp])
        self.heading += math.remainder(raw - self.heading, 2 * math.pi)
