"""The construction kit in the robot's world: part geometry, grasps, Eq. (2) on task coordinates, and the
collision checks of placements and arm paths (seed 001, Section VI; DESIGN.md errata).

Task coordinates. The pick-and-place grammar moves the tool centre point (TCP) top-down, so a Cartesian
"position" of the Motion Grammar is the 4-vector ``x = (p_x, p_y, p_z, ψ · YAW_SCALE)``: the TCP position
and its heading ψ about the vertical, scaled to metres so that Fig. 12's straight-line profiles and the guard
``|x − x_r| < ε`` treat both alike. `pose_of` turns a 4-vector into the full 4×4 reference (z axis down),
`eq2_velocity` applies the corrected Eq. (2) to it (orientation error ``log(R_r Rᵀ)``).

Parts. A bar is a box lying on its underside; a screw is a cylinder as wide as its head, from the head's top
down to the end of its shaft. A part's frame is the centre of a bar's underside (x along the bar), or the
centre of a screw head's underside; `dsl.assembly.Pose.z` is that frame's height. Loose screws stand head up
on the table (frame at the shaft's length).

Collisions. `AssemblyWorld` holds one `CollisionWorld` with the arm, the table and every part. Allowed
contacts: a part and the table (it rests on it; a screw's shaft goes through its bars into the table), a
screw and the bars it joins, two bars joined by a screw (stacked), and the part being grasped or released
with the fingers and palm. `check_placement` probes a part at its planned pose; `check_path` checks an arm
path — with the carried part moving with the hand — at samples no more than `PATH_STEP` apart.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

import numpy as np

from dsl.assembly import BAR, SCREW, ConnectionGraph, Kit, ObjectId, Pose

from kinematics.collision import CollisionWorld, Contact, PathCheck, densify, pair
from kinematics.control import Gains
from kinematics.fk import fk
from kinematics.model import Geometry, Model, frozen_array
from kinematics.profiles import Trapezoid
from kinematics.task_control import ArmChain, chain_jacobian, eq2
from kinematics.task_control import pose_error as task_pose_error
from kinematics.tracking import limit_velocity

YAW_SCALE = 0.1
"""Metres per radian of TCP heading in task coordinates: a quarter turn weighs like 16 cm of travel, so
turning the wrist takes about as long as moving across the table."""

FINGERTIP_BELOW_TCP = 0.015
"""How far the fingertips reach below the TCP along its (downward) z axis, from the LWA3 URDF: fingers end
0.11 m below the palm frame, the TCP is 0.095 m below it."""

TIP_CLEARANCE = 0.002
"""Height of the fingertips above a part's underside (a bar's, a screw head's) when grasping it: close to the
table, never on it, and clear of the bar a screw head rests on."""

HOVER = 0.06
"""Height of the approach pose above a grasp or release pose (``above(x)``)."""

FINGER_OPEN = 0.025
"""Finger joint value of the open hand (m from the centre): wide enough around every part of the kit (a bar is
1.5 cm wide), narrow enough to miss the neighbours of a part in the loose rows (6 cm apart)."""

HOME = (0.0, 0.2258, 0.0, 1.1218, 0.0, 1.794, 0.0, FINGER_OPEN)
"""Start configuration: the TCP 0.4 m above the table at (0.4, 0), pointing down, fingers open."""

ASSEMBLY_ORIGIN = Pose(0.45, -0.17, 0.0)
"""Where the first bar of the assembly goes when the whole assembly then lies in the site (`site_layout`);
the loose parts lie in rows at y ≥ 0.12 m."""

REACH = (0.43, 0.66)
"""Distances (m) from the arm's base axis between which the site's grasps lie. Top-down grasps at table height
are reachable within the joint limits from 0.40 to 0.70 m (inverse kinematics over the table; closer in, the
elbow `arm_4_joint` would have to fold past its 1.97 rad limit, farther out the arm is stretched); the margins
leave room for the straight-line moves of Fig. 12 between them."""

SITE_Y_MAX = 0.06
"""The assembly site ends 6 cm before the row of loose screws (y = 0.12 m), so the hand never reaches for a
loose part over the assembly."""

E_REACH = "E805"
"""An assembly the arm cannot build: a part's planned or start pose out of the LWA3's reach."""


def part_name(obj: ObjectId) -> str:
    """``bar0``, ``screw2``: the collision world's name of an object."""
    return f"{'bar' if obj.type == BAR else 'screw'}{obj.number}"


def part_geometry(obj: ObjectId, kind: str, kit: Kit) -> Geometry:
    """The collision shape of a part, placed in the part's frame (see the module docstring)."""
    origin = np.eye(4)
    if obj.type == BAR:
        bar = kit.bar(kind)
        origin[2, 3] = bar.thickness / 2
        return Geometry("box", frozen_array(origin), (bar.length, bar.width, bar.thickness))
    s = kit.screw
    length = s.head_height + s.shaft_length
    origin[2, 3] = (s.head_height - s.shaft_length) / 2
    return Geometry("cylinder", frozen_array(origin), (s.head_diameter / 2, length))


def part_transform(pose: Pose) -> np.ndarray:
    """The 4×4 frame of a part lying at a planar `Pose` (heading about z, height `z`)."""
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    out = np.eye(4)
    out[:2, :2] = [[c, -s], [s, c]]
    out[:3, 3] = (pose.x, pose.y, pose.z)
    return out


def planar_pose(transform: np.ndarray) -> Pose:
    """The planar pose of a part frame (heading from its x axis)."""
    return Pose(float(transform[0, 3]), float(transform[1, 3]),
                float(math.atan2(transform[1, 0], transform[0, 0])), float(transform[2, 3]))


def tilt(transform: np.ndarray) -> float:
    """Angle (rad) between a part's z axis and the vertical."""
    return float(math.acos(max(-1.0, min(1.0, float(transform[2, 2])))))


def grip_height(obj: ObjectId, kit: Kit) -> float:
    """Height of the TCP above the part frame when grasping it."""
    if obj.type == BAR:
        return TIP_CLEARANCE + FINGERTIP_BELOW_TCP
    return min(TIP_CLEARANCE, kit.screw.head_height / 2) + FINGERTIP_BELOW_TCP  # the head's upper half


def grip_half_width(obj: ObjectId, kind: str, kit: Kit) -> float:
    """Half the width the fingers close on: a bar's width, a screw head's diameter."""
    return kit.bar(kind).width / 2 if obj.type == BAR else kit.screw.head_diameter / 2


def heading_to_x4(position: Sequence[float], yaw: float) -> np.ndarray:
    return np.array([position[0], position[1], position[2], yaw * YAW_SCALE], dtype=float)


def tcp_yaw(pose: np.ndarray) -> float:
    """Heading ψ of a top-down TCP pose ``Rz(ψ) · diag(−1, 1, −1)`` (its y axis is ``Rz(ψ) e_y``)."""
    return float(math.atan2(-pose[0, 1], pose[1, 1]))


def x4_of(pose: np.ndarray) -> np.ndarray:
    """Task coordinates of a TCP pose."""
    return heading_to_x4(pose[:3, 3], tcp_yaw(pose))


def pose_of(x4: np.ndarray) -> np.ndarray:
    """The top-down TCP pose of task coordinates: ``Rz(ψ) · diag(−1, 1, −1)`` at the position."""
    yaw = float(x4[3]) / YAW_SCALE
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[-c, -s, 0.0, x4[0]], [-s, c, 0.0, x4[1]], [0.0, 0.0, -1.0, x4[2]], [0.0, 0.0, 0.0, 1.0]])


def neutral_yaw(position: Sequence[float]) -> float:
    """The TCP heading at a table position with the wrist joint `arm_7_joint` near zero: the heading of `HOME`
    (0 at (0.4, 0)) turned toward the position by the base joint (heading ≈ q1 − q7 for the top-down arm).
    Headings chosen near it keep the wrist in the middle of its ±3.14 rad range wherever the hand goes."""
    return math.atan2(float(position[1]), float(position[0]))


def wrist_heading(yaw: float, position: Sequence[float]) -> float:
    """The representative of heading `yaw` (mod 2π) nearest `neutral_yaw(position)`."""
    n = neutral_yaw(position)
    return n + math.remainder(yaw - n, 2 * math.pi)


def bar_grasp_heading(part: np.ndarray, goal: np.ndarray) -> float:
    """The TCP heading for grasping a bar at frame `part` that goes to frame `goal`: one of the two (the bar
    is grasped across, either way round) whose turn from the wrist's neutral heading, at the grasp plus at the
    release, is smallest — so carrying the bar through a half turn never winds the wrist to its limit."""
    theta = math.atan2(part[1, 0], part[0, 0])
    turn = math.atan2(goal[1, 0], goal[0, 0]) - theta
    n_pick, n_place = neutral_yaw(part[:2, 3]), neutral_yaw(goal[:2, 3])
    options = [wrist_heading(theta + k * math.pi, part[:2, 3]) for k in (0, 1)]
    return min(options, key=lambda g: abs(math.remainder(g - n_pick, 2 * math.pi))
               + abs(math.remainder(g + turn - n_place, 2 * math.pi)))


def grasp_heading(part: np.ndarray, obj: ObjectId, goal: np.ndarray) -> float:
    """The TCP heading for grasping `obj` at frame `part` on its way to frame `goal`: `bar_grasp_heading`
    for a bar; a screw is round, grasped at the wrist's neutral heading."""
    return bar_grasp_heading(part, goal) if obj.type == BAR else neutral_yaw(part[:2, 3])


def release_x4(target: np.ndarray, grasp: np.ndarray, obj: ObjectId) -> np.ndarray:
    """Task coordinates of the TCP that puts a part held with TCP-to-part transform `grasp` at frame
    `target`; a screw (round) is turned about its axis so that the wrist releases it at its neutral heading.
    The heading is the representative nearest the neutral (`wrist_heading`)."""
    tcp = target @ np.linalg.inv(grasp)
    if obj.type != BAR:
        turn = neutral_yaw(target[:2, 3]) - tcp_yaw(tcp)
        c, s = math.cos(turn), math.sin(turn)
        spin = np.eye(4)
        spin[:2, :2] = [[c, -s], [s, c]]
        axis = np.eye(4)
        axis[:3, 3] = target[:3, 3]
        tcp = axis @ spin @ np.linalg.inv(axis) @ tcp
    x = x4_of(tcp)
    x[3] = wrist_heading(x[3] / YAW_SCALE, x[:2]) * YAW_SCALE
    return x


def grasp_x4(part: np.ndarray, obj: ObjectId, kit: Kit, near_yaw: float = 0.0) -> np.ndarray:
    """Task coordinates of the TCP grasping a part at frame `part`: above its frame by `grip_height`,
    fingers across a bar (heading = the bar's, up to a half turn: the one nearest `near_yaw`), any heading
    for a screw (`near_yaw` itself)."""
    pos = part[:3, 3] + part[:3, 2] * grip_height(obj, kit)
    if obj.type == BAR:
        theta = math.atan2(part[1, 0], part[0, 0])
        yaw = near_yaw + math.remainder(theta - near_yaw, math.pi)
    else:
        yaw = near_yaw
    return heading_to_x4(pos, yaw)


def eq2_velocity(model: Model, q: np.ndarray, tcp: int, arm: np.ndarray, x_r: np.ndarray, v_r: np.ndarray,
                 gains: Gains, poses: np.ndarray | None = None, chain: ArmChain | None = None) -> np.ndarray:
    """Eq. (2), corrected, for task-coordinate reference `x_r` and velocity `v_r`: joint velocities of `arm`
    (scaled into the URDF velocity limits). Pass `poses` (from `fk`) and a prebuilt `chain`
    (``ArmChain.build(model, tcp, arm)``) in a control loop."""
    poses = fk(model, q) if poses is None else poses
    chain = ArmChain.build(model, tcp, arm) if chain is None else chain
    v_r = np.broadcast_to(np.asarray(v_r, dtype=float), (4,))
    error = task_pose_error(poses[tcp], pose_of(x_r))
    twist = np.array([v_r[0], v_r[1], v_r[2], 0.0, 0.0, v_r[3] / YAW_SCALE])
    qdot = eq2(chain_jacobian(chain, poses), q[chain.dofs], error, twist, gains)
    return limit_velocity(qdot, model.velocity[chain.dofs])


@dataclass(frozen=True)
class MoveProfile:
    """Fig. 12's constants for one straight move in task coordinates (what ``{trapezoid(x_g)}`` sets)."""

    x_0: np.ndarray
    x_n: np.ndarray
    a_m: np.ndarray
    v_m: np.ndarray
    t1: float
    t2: float
    tn: float

    @staticmethod
    def plan(x_0: np.ndarray, x_n: np.ndarray, v_max: float, a_max: float) -> "MoveProfile":
        delta = np.asarray(x_n, dtype=float) - np.asarray(x_0, dtype=float)
        dist = float(np.linalg.norm(delta))
        u = delta / dist if dist > 0 else np.zeros(4)
        tr = Trapezoid.plan(dist, v_max, a_max)
        return MoveProfile(np.array(x_0, dtype=float), np.array(x_n, dtype=float), a_max * u, tr.peak * u,
                           tr.t1, tr.t2, tr.tn)

    def variables(self, clock: float) -> dict:
        """The names Fig. 12's grammar reads (t0 … t3, t_n, x_0, x_n, a_m, v_m) and the clock."""
        return {"x_0": self.x_0, "x_n": self.x_n, "a_m": self.a_m, "v_m": self.v_m, "t0": 0.0, "t1": self.t1,
                "t2": self.t2, "t3": self.tn, "t_n": self.tn, "clock": clock}

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The reference at time t (the same closed forms as the grammar; used to predict the path)."""
        if t < self.t1:
            return self.x_0 + 0.5 * self.a_m * t * t, self.a_m * t
        if t < self.t2:
            return self.x_0 + 0.5 * self.a_m * self.t1 ** 2 + self.v_m * (t - self.t1), self.v_m
        if t < self.tn:
            return self.x_n - 0.5 * self.a_m * (self.tn - t) ** 2, self.a_m * (self.tn - t)
        return self.x_n, np.zeros(4)


PREDICTION_RATE = 25.0
"""Control rate (Hz) of the path prediction checked before a move: coarse, since `check_path` inserts
samples every `PATH_STEP` anyway; the prediction follows the same Eq. (2) as the controller."""


SETTLE_LIMIT = 5.0
"""Seconds after a move's profile ends that `predict_path` (given ``until``) keeps settling the predicted arm
toward the goal: a long move combined with a large wrist turn lags its reference by a few centimetres and
settles in about a second; one still short after this long is stopped (a joint limit, out of reach)."""


def predict_path(model: Model, q0: np.ndarray, tcp: int, arm: np.ndarray, move: MoveProfile, gains: Gains,
                 rate: float = PREDICTION_RATE, settle: float = 0.3, until: float | None = None) -> np.ndarray:
    """The joint path (K, dof) the arm will follow for `move`, simulated with Eq. (2) at `rate`; the joints
    stop at their URDF limits, as the simulated arm's do. With `until` (m), the prediction goes on settling
    after the profile (at most `SETTLE_LIMIT` s) until the TCP is within `until` of the goal in task
    coordinates, as the controller waits on ``[|x − x_r| < ε]``."""
    dt = 1.0 / rate
    q = np.array(q0, dtype=float)
    out = [q.copy()]
    chain = ArmChain.build(model, tcp, arm)
    lo, hi = model.lower[arm], model.upper[arm]
    steps = int(math.ceil((move.tn + settle) * rate))
    extra = int(math.ceil(SETTLE_LIMIT * rate)) if until is not None else 0
    for k in range(1, steps + extra + 1):
        if k > steps:
            x = x4_of(fk(model, q)[tcp])
            x[3] = move.x_n[3] + math.remainder(x[3] - move.x_n[3], 2 * math.pi * YAW_SCALE)
            if float(np.linalg.norm(x - move.x_n)) <= until:
                break
        x_r, v_r = move.sample((k - 1) * dt)
        q[arm] = np.clip(q[arm] + eq2_velocity(model, q, tcp, arm, x_r, v_r, gains, chain=chain) * dt, lo, hi)
        out.append(q.copy())
    return np.array(out)


REACH_TOLERANCE = 0.005
"""Largest distance (m, task coordinates: position and heading · `YAW_SCALE`) between a move's goal and where
the predicted path ends for the goal to count as reached; the settling controller then closes the rest to ε.
A path that ends farther away has run into a joint limit or out of the arm's reach."""


def path_shortfall(model: Model, path: np.ndarray, tcp: int, arm: np.ndarray, goal: np.ndarray
                   ) -> tuple[float, tuple[str, ...]]:
    """How far (task coordinates) the end of a predicted `path` is from `goal`, and the joints of `arm`
    that end at a limit (what stops the arm when it falls short)."""
    end = path[-1]
    x = x4_of(fk(model, end)[tcp])
    x[3] = goal[3] + math.remainder(x[3] - goal[3], 2 * math.pi * YAW_SCALE)
    at_limit = tuple(model.dof_names[d] for d in arm
                     if end[d] <= model.lower[d] + 1e-6 or end[d] >= model.upper[d] - 1e-6)
    return float(np.linalg.norm(x - goal)), at_limit


def allowed_contacts(graph: ConnectionGraph, table: str = "table") -> frozenset[tuple[str, str]]:
    """Contacts by design: every part on the table, each screw with its bars, bars joined by a screw."""
    out = {pair(part_name(o), table) for o, _ in graph.objects}
    by_screw: dict[ObjectId, list[ObjectId]] = {}
    for c in graph.connections:
        out.add(pair(part_name(c.screw), part_name(c.bar)))
        by_screw.setdefault(c.screw, []).append(c.bar)
    for bars in by_screw.values():
        for i, a in enumerate(bars):
            for b in bars[i + 1:]:
                out.add(pair(part_name(a), part_name(b)))
    return frozenset(out)


class AssemblyWorld:
    """The arm and the kit's parts in one FCL world (see the module docstring)."""

    def __init__(self, model: Model, graph: ConnectionGraph, kit: Kit, poses: Mapping[ObjectId, np.ndarray],
                 hand_links: Iterable[str] = ()):
        self.model, self.graph, self.kit = model, graph, kit
        self.kinds = graph.kinds
        self.geometry = {o: part_geometry(o, k, kit) for o, k in graph.objects}
        self.names = {o: part_name(o) for o, _ in graph.objects}
        self.allowed = allowed_contacts(graph)
        self.hand_links = tuple(hand_links)
        self.world = CollisionWorld(model, {self.names[o]: (self.geometry[o], np.asarray(poses[o]))
                                            for o, _ in graph.objects}, allowed=self.allowed)
        self.poses = {o: np.array(p, dtype=float) for o, p in poses.items()}

    def set_part(self, obj: ObjectId, transform: np.ndarray) -> None:
        self.poses[obj] = np.array(transform, dtype=float)
        self.world.set_object_pose(self.names[obj], transform)

    def hand_contacts(self, obj: ObjectId | None) -> frozenset[tuple[str, str]]:
        return frozenset() if obj is None else frozenset(pair(self.names[obj], l) for l in self.hand_links)

    def check_placement(self, obj: ObjectId, transform: np.ndarray) -> tuple[str, ...]:
        """Names of the objects (parts, table, arm links) a part at `transform` would collide with, leaving
        out its allowed contacts."""
        name = self.names[obj]
        hits = self.world.probe(self.geometry[obj], transform, allowed=(name,))
        return tuple(h for h in hits if pair(name, h) not in self.allowed)

    def check_path(self, path: np.ndarray, carried: tuple[ObjectId, np.ndarray] | None = None,
                   touching: ObjectId | None = None) -> PathCheck:
        """Check an arm path (K, dof); `carried` (part, TCP-to-part transform) moves with the hand;
        `touching` is a part the fingers may touch (the one about to be grasped or just released)."""
        samples, owner = densify(np.atleast_2d(np.asarray(path, dtype=float)))
        poses = fk(self.model, samples)
        tcp = self.model.link_index("tcp")
        allowed = set(self.hand_contacts(touching))
        if carried is not None:
            allowed |= self.hand_contacts(carried[0])
        name = self.names[carried[0]] if carried is not None else None
        try:
            for j in range(len(samples)):
                self.world.set_link_poses(poses[j])
                if carried is not None:
                    self.world.set_object_pose(name, poses[j, tcp] @ carried[1])
                contacts = self.world.collisions(allowed)
                if contacts:
                    return PathCheck(False, int(owner[j]), contacts, j + 1)
            return PathCheck(True, None, (), len(samples))
        finally:
            if carried is not None:
                self.world.set_object_pose(name, self.poses[carried[0]])


def describe(contacts: Sequence[Contact]) -> str:
    return "; ".join(f"{c.a} and {c.b}" for c in contacts)


def placement_order(connections: Sequence) -> tuple[ObjectId, ...]:
    """The order in which Fig. 13 places parts for a string of connections: for each symbol its screw o_i if
    not yet placed, then its bar o_k if not yet placed."""
    out: list[ObjectId] = []
    for c in connections:
        for o in (c.screw, c.bar):
            if o not in out:
                out.append(o)
    return tuple(out)


def check_placements(world: AssemblyWorld, order: Sequence[ObjectId],
                     planned: Mapping[ObjectId, np.ndarray]) -> list[tuple[ObjectId, tuple[str, ...]]]:
    """Place the parts at their planned poses one after another (the others where they lie) and report every
    part whose placement collides, with the names it collides with. The world is restored afterwards."""
    before = {o: p.copy() for o, p in world.poses.items()}
    out = []
    try:
        for o in order:
            hits = world.check_placement(o, planned[o])
            if hits:
                out.append((o, hits))
            world.set_part(o, planned[o])
    finally:
        for o, p in before.items():
            world.set_part(o, p)
    return out


LOOSE_BARS_PER_COLUMN = 4
"""Loose bars lie side by side, this many per column, the columns one bar length (plus a gap) apart."""


SCREWS_PER_ROW = 4
"""Loose screws stand in rows of this many, 4.5 cm apart: the first row from (0.52, 0.12) ends at x = 0.655 m,
inside the arm's reach (`REACH`); the next rows lie beyond the loose bars, from (0.31, 0.40) outward."""


def loose_layout(graph: ConnectionGraph, kit) -> dict[ObjectId, np.ndarray]:
    """Where the parts lie before the assembly, well inside the arm's reach: bars along x, side by side at
    6 cm spacing from (0.40, 0.16); screws standing head up in rows of `SCREWS_PER_ROW`, 4.5 cm apart, the
    first from (0.52, 0.12), the others beyond the bars from (0.31, 0.40)."""
    out = {}
    x, row, widest = 0.40, 0, 0.0
    for o, kind in graph.objects:
        if o.type == BAR:
            length = kit.bar(kind).length
            if row == LOOSE_BARS_PER_COLUMN:
                x, row, widest = x + widest + 0.04, 0, 0.0
            widest = max(widest, length)
            out[o] = part_transform(Pose(x, 0.16 + 0.06 * row, 0.0, 0.0))
            row += 1
    for i, o in enumerate(sorted(o for o, _ in graph.objects if o.type == SCREW)):
        row, col = divmod(i, SCREWS_PER_ROW)
        x, y = (0.52 + 0.045 * col, 0.12) if row == 0 else (0.31 + 0.045 * col, 0.40 + 0.045 * (row - 1))
        out[o] = part_transform(Pose(x, y, 0.0, kit.screw.shaft_length))
    return out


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
    findings: tuple[Finding, ...]
    placements: int
    paths: int

    @property
    def free(self) -> bool:
        return not self.findings


def static_check(model: Model, kit: Kit, connections: Sequence, gains: Gains, v_max: float, a_max: float,
                 start: Mapping[ObjectId, np.ndarray] | None = None) -> StaticCheck:
    """Every placement and every arm path of Fig. 13's expansion of `connections`, checked before anything
    moves: the parts are placed in the grammar's order at the poses `site_layout` gives; each object's six
    moves (above, down, grasp; up, above the goal, down, release; up) are predicted with Eq. (2)
    (`predict_path`) and checked with the carried part moving with the hand. `start` overrides where the
    loose parts lie (default `loose_layout`)."""
    from dsl.assembly import graph_from_symbols

    graph = graph_from_symbols(connections, kit)
    planned = {o: part_transform(p) for o, p in site_layout(graph, kit).items()}
    poses = dict(loose_layout(graph, kit))
    poses.update(start or {})
    tcp = model.link_index("tcp")
    arm = model.chain_dofs(tcp)
    finger = [d for d in range(model.dof) if d not in set(arm.tolist())][0]
    fingers = tuple(model.links[i] for i in range(len(model.links)) if model.q_index[i] == finger)
    left = model.geometries[model.link_index(fingers[0])][0]
    inner = abs(float(left.origin[1, 3])) - left.size[1] / 2
    world = AssemblyWorld(model, graph, kit, poses, fingers + ("palm",))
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

    def lifted(x: np.ndarray) -> np.ndarray:
        out = np.array(x, dtype=float)
        out[2] += HOVER
        return out

    for o in order:
        g = grasp_x4(world.poses[o], o, kit, grasp_heading(world.poses[o], o, planned[o]))
        move(lifted(g), o, "above the part")
        move(g, o, "down to the grasp")
        q[finger] = max(float(model.lower[finger]), grip_half_width(o, graph.kind(o), kit) - inner)
        grasp = np.linalg.inv(fk(model, q)[tcp]) @ world.poses[o]
        move(lifted(g), o, "lift", (o, grasp))
        r = release_x4(planned[o], grasp, o)
        move(lifted(r), o, "above the goal", (o, grasp))
        move(r, o, "down to the goal", (o, grasp))
        world.set_part(o, fk(model, q)[tcp] @ grasp)
        q[finger] = FINGER_OPEN
        move(lifted(r), o, "up from the goal")
    return StaticCheck(tuple(findings), len(order), paths)


def graph_connections_in_order(connections: Sequence):
    """Connections as values (symbols parsed), in the given order."""
    from dsl.assembly import parse_symbol

    return [parse_symbol(c) if isinstance(c, str) else c for c in connections]


SITE_STEP = 0.005
"""Grid step (m) of the translations `site_layout` tries; 161 × 161 translations per rotation, vectorized."""

SITE_SHIFT = 0.4
"""Largest translation (m, each axis) `site_layout` tries from `ASSEMBLY_ORIGIN`."""

SITE_TURNS = tuple(sorted(range(-180, 181, 15), key=lambda d: (abs(d), d)))
"""Rotations (degrees) of the whole assembly about its first bar that `site_layout` tries, smallest first."""


def _site_points(layout: Mapping[ObjectId, Pose], graph: ConnectionGraph, kit: Kit):
    """Grasp points (a part's frame: they must be within `REACH`) and outline points (bar ends and screws:
    they must stay on the site's side of `SITE_Y_MAX`), with the part each belongs to."""
    kinds = graph.kinds
    grasp, outline = [], []
    for o, p in sorted(layout.items()):
        grasp.append((o, (p.x, p.y)))
        if o.type == BAR:
            half = kit.bar(kinds[o]).length / 2
            outline.extend((o, p.apply(u)) for u in (-half, half))
        else:
            outline.append((o, (p.x, p.y)))
    return grasp, outline


def _site_violation(pts: np.ndarray, kind: np.ndarray) -> np.ndarray:
    """(…, n) violation (m) of each point: grasp points outside the `REACH` annulus, any point past
    `SITE_Y_MAX`."""
    r = np.hypot(pts[..., 0], pts[..., 1])
    reach = np.where(kind, np.maximum(REACH[0] - r, 0.0) + np.maximum(r - REACH[1], 0.0), 0.0)
    return reach + np.maximum(pts[..., 1] - SITE_Y_MAX, 0.0)


def site_layout(graph: ConnectionGraph, kit: Kit, span=None) -> dict[ObjectId, Pose]:
    """Every part's planned pose (`dsl.assembly.plan_layout`) placed inside the arm's assembly site.

    The layout is planned with the first bar at `ASSEMBLY_ORIGIN`; when a grasp point then lies outside the
    `REACH` annulus or a part beyond `SITE_Y_MAX`, the whole assembly is moved rigidly — the smallest
    rotation of `SITE_TURNS`, then the smallest translation — to where everything fits. An assembly that fits
    nowhere is an `MgError` (E805) at `span` naming the parts that stay out of reach."""
    from dsl.assembly import plan_layout
    from dsl.core import MgError, Span, error

    layout = plan_layout(graph, kit, ASSEMBLY_ORIGIN)
    grasp, outline = _site_points(layout, graph, kit)
    owners = [o for o, _ in grasp] + [o for o, _ in outline]
    pts = np.array([p for _, p in grasp] + [p for _, p in outline], dtype=float)
    kind = np.array([True] * len(grasp) + [False] * len(outline))
    centre = np.array([ASSEMBLY_ORIGIN.x, ASSEMBLY_ORIGIN.y])
    steps = np.arange(-SITE_SHIFT, SITE_SHIFT + 1e-9, SITE_STEP)
    dx, dy = np.meshgrid(steps, steps, indexing="ij")
    shifts = np.stack([dx.ravel(), dy.ravel()], axis=1)
    order = np.argsort(np.hypot(shifts[:, 0], shifts[:, 1]), kind="stable")
    shifts = shifts[order]
    for deg in SITE_TURNS:
        c, s_ = math.cos(math.radians(deg)), math.sin(math.radians(deg))
        turned = (pts - centre) @ np.array([[c, s_], [-s_, c]]) + centre
        bad = _site_violation(turned[None, :, :] + shifts[:, None, :], kind).max(axis=1)
        ok = np.flatnonzero(bad <= 0.0)
        if ok.size:
            shift = shifts[ok[0]]
            if deg == 0 and not shift.any():
                return layout
            turn = Pose(centre[0] + shift[0], centre[1] + shift[1], math.radians(deg))
            return {o: _moved(turn, centre, p) for o, p in layout.items()}
    worst = _site_violation(pts, kind)
    out = sorted({part_name(o) for o, v in zip(owners, worst) if v > 0.0})
    listed = [f"{part_name(o)} at ({p.x:.3f}, {p.y:.3f}) m, {math.hypot(p.x, p.y):.3f} m from the base"
              for o, p in sorted(layout.items()) if part_name(o) in out]
    where = "; ".join(listed[:4]) + (f" and {len(listed) - 4} more" if len(listed) > 4 else "")
    raise MgError(error(E_REACH, f"the assembly does not fit the arm's reach: no rigid placement keeps every "
                        f"grasp {REACH[0]:.2f}–{REACH[1]:.2f} m from the LWA3's base and every part below "
                        f"y = {SITE_Y_MAX:.2f} m (the loose parts' rows); out of reach as planned: {where}",
                        span or Span.unknown()))


def _moved(turn: Pose, centre: np.ndarray, p: Pose) -> Pose:
    """`p` rotated by ``turn.theta`` about `centre` and then moved so that `centre` goes to ``turn``'s
    position."""
    c, s = math.cos(turn.theta), math.sin(turn.theta)
    u, v = p.x - centre[0], p.y - centre[1]
    return Pose(turn.x + c * u - s * v, turn.y + s * u + c * v, math.remainder(p.theta + turn.theta, 2 * math.pi),
                p.z)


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
    description)."""
    from kinematics.ik import solve_ik

    out = []
    q0 = np.array(HOME, dtype=float)
    arm = model.chain_dofs(model.link_index("tcp"))
    for o, frame in sorted(poses.items()):
        g = grasp_x4(frame, o, kit, 0.0)
        for lift in (0.0, HOVER):
            x = g.copy()
            x[2] += lift
            ik = solve_ik(model, pose_of(x), "tcp", q0, restarts=REACH_IK_RESTARTS, tol=1e-4, tol_rot=1e-3)
            if not ik.success:
                r = math.hypot(x[0], x[1])
                span = model.upper[arm] - model.lower[arm]
                at = np.minimum(ik.q[arm] - model.lower[arm], model.upper[arm] - ik.q[arm]) <= 1e-3 * span
                joints = tuple(model.dof_names[d] for d, hit in zip(arm.tolist(), at.tolist()) if hit)
                limits = (f" (closest: {', '.join(joints)} at {'its' if len(joints) == 1 else 'their'} limit"
                          f"{'' if len(joints) == 1 else 's'})") if joints else ""
                out.append((o, joints, f"{part_name(o)} {what} at ({frame[0, 3]:.3f}, {frame[1, 3]:.3f}) m: "
                                       f"its grasp {'approach ' if lift else ''}{r:.3f} m from the base is out "
                                       f"of the arm's reach{limits}"))
                break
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
