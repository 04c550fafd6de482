"""Executing a plan's primitive actions on the simulated arm, with collision and joint-limit checks.

Action names are bound to motion routines through a *registry* — a plain ``dict`` name → callable that the
application fills (``mgc/run.py``) and passes in; nothing here is global. A routine receives the
`Simulation`, the current `SimState` and the action's arguments and returns a `Segment`: the configurations
it drives through at the control rate, the state it ends in and the contacts that are allowed while it runs
(the fingers closing on an object). The executor checks every segment before accepting it — joint limits
and collisions at samples no more than `kinematics.collision.PATH_STEP` apart — and stops at the first
violation with a report naming the links and the time. A grasped object moves with the hand; nothing else
moves. The result lists the actions actually executed with their outcomes, which is what plan recognition
must see (not the plan).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping, Protocol, Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from dsl.core import MgError, Span, error

from kinematics.collision import CollisionWorld, densify, pair
from kinematics.control import Gains
from kinematics.forward import fk
from kinematics.model import PRISMATIC, Model
from kinematics.scene import Scene
from kinematics.tracking import CONTROL_RATE, EPS_ORIENTATION, EPS_POSITION


class Action(Protocol):
    """A ground primitive action (`dsl.htn.result.GroundAction`, `dsl.core.network.TaskInstance` fit)."""

    name: str
    args: tuple[str, ...]


@dataclass(frozen=True)
class MotionSettings:
    """Speeds, heights and control parameters of the motion routines (SI units)."""

    rate: float = CONTROL_RATE
    v_lin: float = 0.2
    a_lin: float = 0.4
    v_ang: float = 0.8
    a_ang: float = 1.6
    hover: float = 0.10
    lift: float = 0.15
    finger_speed: float = 0.05
    dwell: float = 0.4
    gains: Gains = Gains()
    eps: float = EPS_POSITION
    eps_rot: float = EPS_ORIENTATION


@dataclass(frozen=True, eq=False)
class SimState:
    """The simulated world at `time`: joints, object poses, and the grasped object's pose in the TCP frame."""

    time: float
    q: np.ndarray
    objects: Mapping[str, np.ndarray]
    grasped: str | None = None
    grasp: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Segment:
    """What a routine produced: configurations (K, dof) at the control rate, starting at the current one."""

    q: np.ndarray
    end: SimState
    allowed: frozenset = frozenset()
    outcome: str = "ok"
    message: str = ""


Routine = Callable[["Simulation", SimState, tuple[str, ...]], Segment]


@dataclass(frozen=True, eq=False)
class Simulation:
    """The robot, its scene and collision world, and the motion settings; built by `make_simulation`."""

    model: Model
    scene: Scene
    world: CollisionWorld
    tcp: int
    arm: np.ndarray
    finger: int | None
    finger_links: tuple[str, ...]
    hand_links: tuple[str, ...]
    settings: MotionSettings = MotionSettings()

    def tcp_pose(self, q: np.ndarray) -> np.ndarray:
        return fk(self.model, q)[self.tcp]


def make_simulation(scene: Scene, model: Model, settings: MotionSettings = MotionSettings()) -> Simulation:
    """Bind a scene to a robot model: the collision world with the scene's objects, the TCP, the gripper."""
    tcp = model.link_index(scene.tcp)
    arm = model.chain_dofs(tcp)
    others = [d for d in range(model.dof) if d not in set(arm.tolist())]
    prismatic = [d for d in others if any(model.q_index[i] == d and model.joint_kind[i] == PRISMATIC
                                          for i in range(len(model.links)))]
    finger = prismatic[0] if prismatic else None
    finger_links = tuple(model.links[i] for i in range(len(model.links))
                         if finger is not None and model.q_index[i] == finger)
    hand_root = int(model.parent[model.link_index(finger_links[0])]) if finger_links else tcp
    hand_links = tuple(dict.fromkeys(finger_links + (model.links[hand_root],)))
    world = CollisionWorld(model, {n: (o.geometry, o.pose) for n, o in scene.objects.items()},
                           allowed=scene.allowed_contacts)
    return Simulation(model, scene, world, tcp, arm, finger, finger_links, hand_links, settings)


def initial_state(sim: Simulation) -> SimState:
    """The world before the first action: the arm at the scene's ``home`` (the zero pose when it names none),
    every object at its scene pose, nothing grasped."""
    home = sim.model.zero() if sim.scene.home is None else np.asarray(sim.scene.home, dtype=float)
    if home.shape != (sim.model.dof,):
        raise MgError(error("E413", f"scene home has {home.size} joint values, robot {sim.model.name!r} has "
                            f"{sim.model.dof}", Span.unknown(sim.scene.source)))
    return SimState(0.0, home, {n: np.asarray(o.pose) for n, o in sim.scene.objects.items()})


# ---------------------------------------------------------------------------------------------- results


@dataclass(frozen=True)
class ExecutedAction:
    """An action as executed: outcome ok | failed | collision | joint_limit, with its start and end times."""

    name: str
    args: tuple[str, ...]
    outcome: str
    start: float
    end: float
    message: str = ""

    def __str__(self) -> str:
        return f"{self.name}({', '.join(self.args)})"

    def to_json(self) -> dict:
        return {"action": self.name, "args": list(self.args), "outcome": self.outcome, "start": self.start,
                "end": self.end, "message": self.message}


@dataclass(frozen=True)
class Violation:
    """A collision (`links`: the two objects in contact) or a joint-limit violation (`links`: the joint's
    child link, `joints`: the joint) at `time`, during `action`."""

    kind: str
    time: float
    action: str
    links: tuple[str, ...]
    joints: tuple[str, ...] = ()
    depth: float = 0.0

    def to_json(self) -> dict:
        return {"kind": self.kind, "time": self.time, "action": self.action, "links": list(self.links),
                "joints": list(self.joints), "depth": self.depth}

    def __str__(self) -> str:
        what = (f"collision between {' and '.join(self.links)}" if self.kind == "collision"
                else f"joint limit of {', '.join(self.joints)} (link {', '.join(self.links)})")
        return f"{what} at t = {self.time:.2f} s during {self.action}"


@dataclass(frozen=True)
class Event:
    time: float
    action: str
    kind: str
    message: str = ""

    def to_json(self) -> dict:
        return {"time": self.time, "action": self.action, "event": self.kind, "message": self.message}


@dataclass(frozen=True, eq=False)
class Execution:
    """The executed actions, the trajectory (per control tick) and every violation that stopped the run."""

    actions: tuple[ExecutedAction, ...]
    times: np.ndarray
    q: np.ndarray
    tcp: np.ndarray
    events: tuple[Event, ...]
    violations: tuple[Violation, ...]
    final: SimState
    dof_names: tuple[str, ...] = field(default=())

    @property
    def succeeded(self) -> bool:
        return all(a.outcome == "ok" for a in self.actions) and not self.violations

    def log_json(self) -> dict:
        """The trajectory log: per sample time, joints, TCP position and quaternion (x, y, z, w); events."""
        quats = Rotation.from_matrix(self.tcp[:, :3, :3]).as_quat() if len(self.tcp) else np.zeros((0, 4))
        return {
            "joints": list(self.dof_names),
            "samples": [{"time": float(t), "q": [float(v) for v in q], "tcp": {
                "position": [float(v) for v in pose[:3, 3]], "quaternion": [float(v) for v in quat]}}
                for t, q, pose, quat in zip(self.times, self.q, self.tcp, quats)],
            "events": [e.to_json() for e in self.events],
            "actions": [a.to_json() for a in self.actions],
            "collisions": [v.to_json() for v in self.violations if v.kind == "collision"],
            "violations": [v.to_json() for v in self.violations],
        }


# ---------------------------------------------------------------------------------------------- checking


def grasp_contacts(sim: Simulation, obj: str | None) -> frozenset:
    """Contacts allowed while `obj` is held: the object and every link of the hand."""
    return frozenset() if obj is None else frozenset(pair(obj, link) for link in sim.hand_links)


def check_segment(sim: Simulation, start: SimState, segment: Segment, action: str) -> tuple[int | None, Violation | None]:
    """First sample index of `segment.q` at which a joint limit or a collision is violated (with its report)."""
    model, world = sim.model, sim.world
    samples, owner = densify(segment.q)
    allowed = set(segment.allowed) | set(grasp_contacts(sim, start.grasped))
    poses = fk(model, samples)
    inside = model.within_limits(samples)
    dt = 1.0 / sim.settings.rate
    for j in range(len(samples)):
        t = start.time + float(owner[j]) * dt
        if not inside[j]:
            bad = [d for d in range(model.dof)
                   if not (model.lower[d] - 1e-9 <= samples[j, d] <= model.upper[d] + 1e-9)]
            joints = tuple(model.dof_names[d] for d in bad)
            links = tuple(model.links[i] for i in range(len(model.links))
                          if model.joints[i] is not None and model.joints[i].name in joints)
            return int(owner[j]), Violation("joint_limit", t, action, links, joints)
        world.set_link_poses(poses[j])
        if start.grasped is not None:
            world.set_object_pose(start.grasped, poses[j, sim.tcp] @ start.grasp)
        contacts = world.collisions(allowed)
        if contacts:
            c = contacts[0]
            return int(owner[j]), Violation("collision", t, action, (c.a, c.b), (), c.depth)
    return None, None


def _matches(action: Action, fail_at: str | None) -> bool:
    if not fail_at:
        return False
    text = fail_at.replace(" ", "")
    return text == action.name or text == f"{action.name}({','.join(action.args)})"


def bind(actions: Sequence[Action], registry: Mapping[str, Routine], source: str = "<plan>") -> list[Routine]:
    """The routine of every action, or an `MgError` naming the actions no routine is registered for."""
    missing = sorted({a.name for a in actions if a.name not in registry})
    if missing:
        raise MgError(error("E420", f"no motion routine bound to {', '.join(missing)}", Span.unknown(source),
                            "bound actions: " + ", ".join(sorted(registry))))
    return [registry[a.name] for a in actions]


def execute(sim: Simulation, actions: Sequence[Action], registry: Mapping[str, Routine], *,
            fail_at: str | None = None, state: SimState | None = None,
            progress: Callable[[int, int, str], None] | None = None) -> Execution:
    """Run `actions` in order; stop at the first failure, collision or joint-limit violation.

    `fail_at` (an action name, or ``NAME(arg,…)``) makes that action fail in simulation without moving.
    `progress(i, n, text)` is called before each action and once more at the end with ``i == n``.
    """
    routines = bind(actions, registry)
    if fail_at and not any(_matches(a, fail_at) for a in actions):
        raise MgError(error("E421", f"--fail-at {fail_at} matches no action of the plan",
                            Span.unknown("<command line>"),
                            "plan: " + " ".join(f"{a.name}({','.join(a.args)})" for a in actions)))
    state = state or initial_state(sim)
    dt = 1.0 / sim.settings.rate
    times, qs, events, done, violations = [state.time], [state.q.copy()], [], [], []
    total = len(actions)
    for i, (action, routine) in enumerate(zip(actions, routines)):
        label = f"{action.name}({', '.join(action.args)})"
        if progress:
            progress(i, total, label)
        start_time = state.time
        events.append(Event(start_time, label, "start"))
        if _matches(action, fail_at):
            message = "failed in simulation (--fail-at)"
            done.append(ExecutedAction(action.name, tuple(action.args), "failed", state.time, state.time, message))
            events.append(Event(state.time, label, "failed", message))
            break
        segment = routine(sim, state, tuple(action.args))
        stop, violation = check_segment(sim, state, segment, label)
        keep = segment.q if stop is None else segment.q[:stop + 1]
        new_times = state.time + dt * np.arange(1, len(keep))
        times.extend(new_times.tolist())
        qs.extend(keep[1:])
        end_time = float(new_times[-1]) if len(new_times) else state.time
        if violation is not None:
            violations.append(violation)
            done.append(ExecutedAction(action.name, tuple(action.args), violation.kind, start_time, end_time,
                                       str(violation)))
            events.append(Event(violation.time, label, violation.kind, str(violation)))
            state = SimState(end_time, keep[-1].copy(), _moved(sim, state, keep[-1]), state.grasped, state.grasp)
            break
        state = segment.end if segment.end.time == end_time else _retime(segment.end, end_time)
        done.append(ExecutedAction(action.name, tuple(action.args), segment.outcome, start_time, end_time,
                                   segment.message))
        events.append(Event(end_time, label, "end" if segment.outcome == "ok" else segment.outcome,
                            segment.message))
        if segment.outcome != "ok":
            break
    if progress:
        progress(total, total, "done")
    q = np.array(qs)
    tcp = fk(sim.model, q)[:, sim.tcp]
    return Execution(tuple(done), np.array(times), q, tcp, tuple(events), tuple(violations), state,
                     sim.model.dof_names)


def _moved(sim: Simulation, state: SimState, q: np.ndarray) -> dict:
    objects = dict(state.objects)
    if state.grasped is not None:
        objects[state.grasped] = sim.tcp_pose(q) @ state.grasp
    return objects


def _retime(state: SimState, time: float) -> SimState:
    return SimState(time, state.q, state.objects, state.grasped, state.grasp)

