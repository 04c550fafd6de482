"""Motion routines for the primitive actions of seed 000 (and pick/place of seed 001, Fig. 13).

Every routine has the signature ``routine(sim, state, args) -> Segment`` (see `kinematics.executor`) and is
bound to an action name by the application's registry (`MOTION_ROUTINES` holds them by the action they
perform). Cartesian moves are trapezoidal profiles (Fig. 12) tracked with Eq. (2) and end on the guard
``|x − x_r| < ε``; finger moves are linear at a fixed speed.

    GO_TO(o)          the hand above o (a hover height above its top), fingers open  → near(o)
    SEARCH(o)         hold still for a moment and locate o in the scene               → located(o)
    MOVE_HAND_TO(o)   straight down to the grasp pose around o                        → hand_at(o)
    CLOSE_FINGERS(o)  close until the fingers touch o; o is then held                 → grasped(o)
    MOVE_HAND_UP(o)   straight up by the lift height; a held o moves with the hand    → lifted(o)
    OPEN_FINGERS(o)   open the hand; o stays where it is
    PLACE(o, l)       above l, down until o rests on the surface, open, back up
    PICK(o)           GO_TO, SEARCH, MOVE_HAND_TO, CLOSE_FINGERS, MOVE_HAND_UP

A grasp is top-down: the TCP's z axis points down, its y axis (the fingers' direction) along the object's
y axis, the TCP at the object's centre.
"""
from __future__ import annotations

from typing import Callable, NamedTuple

import numpy as np
from scipy.spatial.transform import Rotation

from kinematics.executor import Routine, Segment, SimState, Simulation, grasp_contacts
from kinematics.profiles import CartesianProfile
from kinematics.reach import ReachTarget, check_reach
from kinematics.tracking import track

FINGER_CONTACT_TOLERANCE = 0.003
"""A finger this close to the object (m) after closing counts as touching it: the grasp holds."""


def _obj_pose(sim: Simulation, state: SimState, name: str) -> np.ndarray | None:
    if name in state.objects:
        return np.asarray(state.objects[name])
    if name in sim.scene.locations:
        pose = np.eye(4)
        pose[:3, 3] = sim.scene.locations[name]
        return pose
    return None


def _fail(state: SimState, message: str) -> Segment:
    return Segment(state.q[None].copy(), state, frozenset(), "failed", message)


def grasp_rotation(obj_pose: np.ndarray) -> np.ndarray:
    """TCP orientation for a top-down grasp of an object: z down, y along the object's y (yaw folded into
    (−π/2, π/2] so the wrist turns as little as possible)."""
    yaw = float(np.arctan2(obj_pose[1, 0], obj_pose[0, 0]))
    yaw = (yaw + np.pi / 2) % np.pi - np.pi / 2
    return Rotation.from_euler("z", yaw).as_matrix() @ np.diag([-1.0, 1.0, -1.0])


def _cartesian(sim: Simulation, state: SimState, goal: np.ndarray, what: str) -> Segment:
    s = sim.settings
    start = sim.tcp_pose(state.q)
    profile = CartesianProfile.plan(start, goal, s.v_lin, s.a_lin, s.v_ang, s.a_ang)
    result = track(sim.model, state.q, profile, sim.tcp, gains=s.gains, rate=s.rate, eps=s.eps,
                   eps_rot=s.eps_rot, dofs=sim.arm)
    end_q = result.final_q
    end_time = state.time + (len(result.q) - 1) / s.rate
    objects = dict(state.objects)
    if state.grasped is not None:
        objects[state.grasped] = sim.tcp_pose(end_q) @ state.grasp
    end = SimState(end_time, end_q.copy(), objects, state.grasped, state.grasp)
    if not result.converged:
        return Segment(result.q, end, frozenset(), "failed",
                       f"{what}: did not converge (position error {result.position_error[-1]:.4f} m, "
                       f"orientation error {result.orientation_error[-1]:.4f} rad)")
    return Segment(result.q, end, frozenset(), "ok", what)


def _fingers(sim: Simulation, state: SimState, target: float, allowed=frozenset(), what: str = "") -> Segment:
    if sim.finger is None:
        return _fail(state, "the robot has no gripper")
    s = sim.settings
    now = float(state.q[sim.finger])
    target = float(np.clip(target, sim.model.lower[sim.finger], sim.model.upper[sim.finger]))
    ticks = max(1, int(np.ceil(abs(target - now) / s.finger_speed * s.rate)))
    qs = np.repeat(state.q[None], ticks + 1, axis=0)
    qs[:, sim.finger] = np.linspace(now, target, ticks + 1)
    end = SimState(state.time + ticks / s.rate, qs[-1].copy(), dict(state.objects), state.grasped, state.grasp)
    return Segment(qs, end, frozenset(allowed), "ok", what)


def _chain(sim: Simulation, state: SimState, steps: list[Callable[[SimState], Segment]]) -> Segment:
    """Run steps one after another; the first that fails ends the chain."""
    parts, allowed, messages = [state.q[None]], set(), []
    for step in steps:
        seg = step(state)
        parts.append(seg.q[1:])
        allowed |= set(seg.allowed)
        if seg.message:
            messages.append(seg.message)
        state = seg.end
        if seg.outcome != "ok":
            return Segment(np.concatenate(parts), state, frozenset(allowed), seg.outcome, "; ".join(messages))
    return Segment(np.concatenate(parts), state, frozenset(allowed), "ok", "; ".join(messages))


def _open_if_needed(sim: Simulation, state: SimState) -> Segment:
    if sim.finger is None or state.grasped is not None or state.q[sim.finger] >= sim.model.upper[sim.finger] - 1e-9:
        return Segment(state.q[None].copy(), state)
    return _fingers(sim, state, float(sim.model.upper[sim.finger]))


def _grasp_pose(obj_pose: np.ndarray) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = grasp_rotation(obj_pose)
    pose[:3, 3] = obj_pose[:3, 3]
    return pose


def _hover_pose(sim: Simulation, obj_pose: np.ndarray, name: str) -> np.ndarray:
    """GO_TO's target: the grasp pose raised by the object's half height and the hover height."""
    target = _grasp_pose(obj_pose)
    target[2, 3] += _height(sim, name) + sim.settings.hover
    return target


def _place_poses(sim: Simulation, obj_pose: np.ndarray, grasp: np.ndarray, name: str,
                 spot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """PLACE's targets: the TCP above the spot and the TCP that rests the held object on it."""
    obj_goal = np.asarray(obj_pose).copy()
    obj_goal[:3, 3] = spot[:3, 3] + np.array([0.0, 0.0, _height(sim, name)])
    down = obj_goal @ np.linalg.inv(grasp)
    above = down.copy()
    above[2, 3] += sim.settings.hover
    return above, down


def _height(sim: Simulation, name: str) -> float:
    obj = sim.scene.objects.get(name)
    return obj.half_height if obj is not None else 0.0


def go_to(sim: Simulation, state: SimState, args: tuple[str, ...]) -> Segment:
    """GO_TO(o): the hand to the hover pose above o, fingers opened first."""
    if not args or _obj_pose(sim, state, args[0]) is None:
        return _fail(state, f"GO_TO: unknown object {args[0] if args else '(none)'!r} in the scene")
    target = _hover_pose(sim, _obj_pose(sim, state, args[0]), args[0])
    return _chain(sim, state, [lambda s: _open_if_needed(sim, s),
                               lambda s: _cartesian(sim, s, target, f"near {args[0]}")])


def search(sim: Simulation, state: SimState, args: tuple[str, ...]) -> Segment:
    """SEARCH(o): a still look (`dwell` seconds); fails when o is not in the scene."""
    pose = _obj_pose(sim, state, args[0]) if args else None
    if pose is None:
        return _fail(state, f"SEARCH: {args[0] if args else 'object'} not found")
    ticks = max(1, int(round(sim.settings.dwell * sim.settings.rate)))
    qs = np.repeat(state.q[None], ticks + 1, axis=0)
    end = SimState(state.time + ticks / sim.settings.rate, state.q.copy(), dict(state.objects), state.grasped,
                   state.grasp)
    x, y, z = pose[:3, 3]
    return Segment(qs, end, frozenset(), "ok", f"located {args[0]} at ({x:.3f}, {y:.3f}, {z:.3f})")


def move_hand_to(sim: Simulation, state: SimState, args: tuple[str, ...]) -> Segment:
    """MOVE_HAND_TO(o): straight to the grasp pose (TCP at o's centre), fingers open."""
    pose = _obj_pose(sim, state, args[0]) if args else None
    if pose is None:
        return _fail(state, f"MOVE_HAND_TO: unknown object {args[0] if args else '(none)'!r}")
    target = _grasp_pose(pose)
    return _chain(sim, state, [lambda s: _open_if_needed(sim, s),
                               lambda s: _cartesian(sim, s, target, f"hand at {args[0]}")])


def close_fingers(sim: Simulation, state: SimState, args: tuple[str, ...]) -> Segment:
    """CLOSE_FINGERS(o): close until a finger touches o (a distance query); o is held when both do."""
    if sim.finger is None:
        return _fail(state, "the robot has no gripper")
    name = args[0] if args else _nearest_object(sim, state)
    if name is None or name not in state.objects:
        seg = _fingers(sim, state, float(sim.model.lower[sim.finger]))
        return Segment(seg.q, seg.end, seg.allowed, "failed", "nothing to grasp")
    world = sim.world
    world.set_configuration(state.q)
    gaps = [world.distance(link, name) for link in sim.finger_links]
    travel = max(0.0, min(gaps))
    now = float(state.q[sim.finger])
    seg = _fingers(sim, state, now - travel, grasp_contacts(sim, name), f"closed on {name}")
    world.set_configuration(seg.end.q)
    after = [world.distance(link, name) for link in sim.finger_links]
    if travel >= now - sim.model.lower[sim.finger] or max(after) > FINGER_CONTACT_TOLERANCE:
        return Segment(seg.q, seg.end, seg.allowed, "failed", f"{name} is not between the fingers")
    tcp = sim.tcp_pose(seg.end.q)
    grasp = np.linalg.inv(tcp) @ np.asarray(state.objects[name])
    end = SimState(seg.end.time, seg.end.q, dict(state.objects), name, grasp)
    return Segment(seg.q, end, seg.allowed, "ok", f"grasped {name}")


def _nearest_object(sim: Simulation, state: SimState) -> str | None:
    if not state.objects:
        return None
    tcp = sim.tcp_pose(state.q)[:3, 3]
    return min(state.objects, key=lambda n: float(np.linalg.norm(np.asarray(state.objects[n])[:3, 3] - tcp)))


def move_hand_up(sim: Simulation, state: SimState, args: tuple[str, ...]) -> Segment:
    """MOVE_HAND_UP(o): straight up by `lift`; a held object goes along."""
    target = sim.tcp_pose(state.q)
    target[2, 3] += sim.settings.lift
    return _cartesian(sim, state, target, "lifted" + (f" {args[0]}" if args else ""))


def open_fingers(sim: Simulation, state: SimState, args: tuple[str, ...]) -> Segment:
    """OPEN_FINGERS(o): open fully; a held object is released where it is."""
    if sim.finger is None:
        return _fail(state, "the robot has no gripper")
    seg = _fingers(sim, state, float(sim.model.upper[sim.finger]), grasp_contacts(sim, state.grasped),
                   f"released {state.grasped}" if state.grasped else "opened")
    objects = dict(state.objects)
    if state.grasped is not None:
        objects[state.grasped] = sim.tcp_pose(state.q) @ state.grasp
    return Segment(seg.q, SimState(seg.end.time, seg.end.q, objects), seg.allowed, "ok", seg.message)


def place(sim: Simulation, state: SimState, args: tuple[str, ...]) -> Segment:
    """PLACE(o, l): carry the held o above l, lower it onto the surface at l, open, move back up."""
    if len(args) < 2 or state.grasped != args[0]:
        return _fail(state, f"PLACE: {args[0] if args else 'the object'} is not held")
    spot = _obj_pose(sim, state, args[1])
    if spot is None:
        return _fail(state, f"PLACE: unknown location {args[1]!r}")
    above, down = _place_poses(sim, state.objects[args[0]], state.grasp, args[0], spot)
    return _chain(sim, state, [lambda s: _cartesian(sim, s, above, f"above {args[1]}"),
                               lambda s: _cartesian(sim, s, down, f"{args[0]} on {args[1]}"),
                               lambda s: open_fingers(sim, s, args[:1]),
                               lambda s: move_hand_up(sim, s, ())])


def pick(sim: Simulation, state: SimState, args: tuple[str, ...]) -> Segment:
    """PICK(o): the whole pick-up of seed 000 as one routine."""
    return _chain(sim, state, [lambda s, f=f: f(sim, s, args)
                               for f in (go_to, search, move_hand_to, close_fingers, move_hand_up)])


def plan_targets(sim: Simulation, state: SimState, actions) -> list[ReachTarget]:
    """The TCP poses the routines of `actions` (name, args; names as the routines are called: ``GO_TO``,
    ``PICK``…) will drive to, in order, from `state` — computed by the same functions the routines use,
    with a grasped object following the hand — for `kinematics.check_reach` before anything moves. Actions
    this module has no routine for (or whose objects the scene does not place) add no target."""
    objects = {n: np.asarray(p) for n, p in state.objects.items()}
    held, grasp = state.grasped, state.grasp
    tcp = sim.tcp_pose(state.q)
    out: list[ReachTarget] = []

    def pose_of(name: str) -> np.ndarray | None:
        return _obj_pose(sim, SimState(0.0, state.q, objects), name)

    def visit(name: str, args: tuple[str, ...]) -> None:
        nonlocal tcp, held, grasp
        pose = pose_of(args[0]) if args else None
        if name == "PICK":
            for step in ("GO_TO", "MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"):
                visit(step, args)
        elif name == "GO_TO" and pose is not None:
            tcp = _hover_pose(sim, pose, args[0])
            out.append(ReachTarget(args[0], f"the approach above {args[0]}", tcp))
        elif name == "MOVE_HAND_TO" and pose is not None:
            tcp = _grasp_pose(pose)
            out.append(ReachTarget(args[0], f"the grasp of {args[0]}", tcp))
        elif name == "CLOSE_FINGERS" and args and args[0] in objects:
            held, grasp = args[0], np.linalg.inv(tcp) @ objects[args[0]]
        elif name == "MOVE_HAND_UP":
            tcp = tcp.copy()
            tcp[2, 3] += sim.settings.lift
            what = held or (args[0] if args else "")
            out.append(ReachTarget(what, f"the lift of {what}" if what else "the lift", tcp))
        elif name in ("PLACE", "PUT_DOWN") and len(args) >= 2 and held == args[0] and pose_of(args[1]) is not None:
            above, down = _place_poses(sim, objects[held], grasp, held, pose_of(args[1]))
            out.append(ReachTarget(held, f"the approach above {args[1]} with {held}", above))
            out.append(ReachTarget(held, f"the put-down of {held} on {args[1]}", down))
            objects[held] = down @ grasp
            held, grasp = None, None
            tcp = down.copy()
            tcp[2, 3] += sim.settings.lift
            out.append(ReachTarget(args[0], f"the lift from {args[1]}", tcp))
            return
        elif name == "OPEN_FINGERS" and held is not None:
            held, grasp = None, None
        if held is not None and grasp is not None:
            objects[held] = tcp @ grasp

    for action in actions:
        visit(action[0], tuple(action[1]))
    return out


class MotionRoutines(NamedTuple):
    """The motion routines, one field per primitive action of the module docstring: what an application binds
    its action names to (``{"GO_TO": MOTION_ROUTINES.go_to, …}``, the registry `execute` takes)."""

    go_to: Routine
    search: Routine
    move_hand_to: Routine
    close_fingers: Routine
    move_hand_up: Routine
    open_fingers: Routine
    place: Routine
    pick: Routine


MOTION_ROUTINES = MotionRoutines(go_to, search, move_hand_to, close_fingers, move_hand_up, open_fingers, place, pick)
"""Every routine of this module, by the name of the primitive action it performs."""


def plan_reach(sim: Simulation, actions, registry, state: SimState, *, check_paths: bool = False) -> list:
    """`kinematics.check_reach` of every TCP pose the plan's routines will drive to (`plan_targets`), from
    `state`, through `registry` (action name → routine; routines of `MOTION_ROUTINES` are recognised
    whatever the action is called). With `check_paths`, the joint-space path between consecutive poses is
    checked against the scene too (the hand may touch every object) — off by default: the routines move in
    straight Cartesian lines, which the executor checks sample by sample as each segment is planned, and a
    joint-space interpolation can cross an obstacle the Cartesian path does not."""
    kinds = {id(routine): field.upper() for field, routine in zip(MotionRoutines._fields, MOTION_ROUTINES)}
    steps = [(kinds[id(registry[a.name])], tuple(a.args)) for a in actions
             if a.name in registry and id(registry[a.name]) in kinds]
    targets = plan_targets(sim, state, steps)
    allowed = [(o, link) for o in sim.scene.objects for link in sim.hand_links]
    return check_reach(sim.model, sim.tcp, targets, state.q, world=sim.world if check_paths else None,
                       allowed=allowed)
