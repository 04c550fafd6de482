"""The assembly's coordinates in the robot's world: part frames and shapes, grasps, and the task coordinates
the pick-and-place Motion Grammar moves in (seed 001, Section VI; Fig. 13).

Task coordinates. The pick-and-place grammar moves the tool centre point (TCP) top-down, so a Cartesian
"position" of the Motion Grammar is the 4-vector ``x = (p_x, p_y, p_z, ψ · YAW_SCALE)``: the TCP position
and its heading ψ about the vertical, scaled to metres so that Fig. 12's straight-line profiles and the guard
``|x − x_r| < ε`` treat both alike. `pose_of` turns a 4-vector into the full 4×4 reference (z axis down);
`kinematics.assembly.eq2_velocity` applies the corrected Eq. (2) to it.

Parts. A bar is a box lying on its underside; a screw is a cylinder as wide as its head, from the head's top
down to the end of its shaft. A part's frame is the centre of a bar's underside (x along the bar), or the
centre of a screw head's underside; `dsl.assembly.Pose.z` is that frame's height. Loose screws stand head up
on the table (frame at the shaft's length).

Grasps. A bar is grasped across, either way round (`grasp_heading` picks the way that winds the wrist
least); a screw is round and grasped at the wrist's neutral heading. `grasp_x4` is the TCP over a part where
it lies, `release_x4` the TCP that puts the held part at its planned frame, `hover_above` the approach pose.

    >>> x = heading_to_x4((0.5, 0.1, 0.2), 0.3)
    >>> bool(np.allclose(x4_of(pose_of(x)), x))
    True
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from dsl.assembly import BAR, Kit, ObjectId, Pose

from kinematics.model import Geometry, frozen_array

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
    """Task coordinates of a TCP at `position` (m) with heading `yaw` (rad)."""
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


RELEASE_CLEARANCE = 0.001
"""Height (m) above its planned frame at which a part is let go; it then drops onto what it rests on
(`AssemblyPlant`). The arm's path to the release pose may dip below its goal by about a millimetre while
Eq. (2) settles, and a part pressed into the table deeper than `kinematics.CONTACT_TOLERANCE` is a
collision: a careful hand lets go just above the surface."""


def release_x4(target: np.ndarray, grasp: np.ndarray, obj: ObjectId) -> np.ndarray:
    """Task coordinates of the TCP that puts a part held with TCP-to-part transform `grasp` at frame
    `target` (`RELEASE_CLEARANCE` above it); a screw (round) is turned about its axis so that the wrist
    releases it at its neutral heading. The heading is the representative nearest the neutral
    (`wrist_heading`)."""
    target = np.array(target, dtype=float)
    target[2, 3] += RELEASE_CLEARANCE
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


def hover_above(x: np.ndarray) -> np.ndarray:
    """Task coordinates `x` raised by `HOVER`: the approach pose above a grasp or release (``above(x)``)."""
    out = np.array(x, dtype=float)
    out[2] += HOVER
    return out
