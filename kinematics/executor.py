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

from kinematics.collision import CONTACT_TOLERANCE, CollisionWorld, densify, pair
from kinematics.control import Gains
from kinematics.forward import fk
from kinematics.model import PRISMATIC, Geometry, Model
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


E_BELOW_SURFACE = "E417"
"""A scene location lies below a support surface (inside an object or the table) deeper than the contact
tolerance: an object put down there would be pressed into it."""

E_INTERPENETRATE = "E418"
"""Objects of the scene (or the arm at its home) interpenetrate at the start."""

E_UNREACHABLE = "E419"
"""A target pose of the plan that no configuration within the joint limits reaches (found before moving)."""

LOCATION_PROBE = 1e-6
"""Radius (m) of the sphere that probes whether a location lies inside something."""


def check_start(sim: Simulation, state: SimState) -> list:
    """Diagnostics for a scene that cannot start: every location below a support surface (E417) and every
    pair that collides in `state` — objects interpenetrating, or an allowed contact (the scene's, and the hand
    on the object it holds) pressed in deeper than `kinematics.CONTACT_TOLERANCE` (E418) — each at its line of
    the scene file."""

    world, scene = sim.world, sim.scene
    out = []
    probe = Geometry("sphere", np.eye(4), (LOCATION_PROBE,))
    objects = set(state.objects)
    for name, xyz in scene.locations.items():
        pose = np.eye(4)
        pose[:3, 3] = xyz
        for hit in world.probe(probe, pose):
            depth = world.depth_at(hit, probe, pose) - LOCATION_PROBE
            if depth > CONTACT_TOLERANCE:
                what = "the table" if hit == "table" else hit
                out.append(error(E_BELOW_SURFACE, f"location {name} at ({xyz[0]:.3f}, {xyz[1]:.3f}, {xyz[2]:.3f}) m "
                                 f"is {depth * 1000:.1f} mm inside {what}, below its surface",
                                 scene.span(name), "a location is a point on a support surface; an object put "
                                 f"down there may press in at most {CONTACT_TOLERANCE * 1000:.1f} mm"))
    world.set_configuration(state.q)
    for name, pose in state.objects.items():
        world.set_object_pose(name, pose)
    if state.grasped is not None:
        world.set_object_pose(state.grasped, sim.tcp_pose(state.q) @ state.grasp)
    for c in world.collisions(grasp_contacts(sim, state.grasped)):
        where = c.a if c.a in objects else c.b
        how = (f"{c.depth * 1000:.1f} mm deep, more than the {CONTACT_TOLERANCE * 1000:.1f} mm an allowed contact "
               "may press in" if c.allowed else f"{c.depth * 1000:.1f} mm deep")
        out.append(error(E_INTERPENETRATE, f"at the start {c.a} and {c.b} interpenetrate ({how})",
                         scene.span(where) if where in objects else Span.unknown(scene.source)))
    return out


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
    allowed: bool = False

    def to_json(self) -> dict:
        return {"kind": self.kind, "time": self.time, "action": self.action, "links": list(self.links),
                "joints": list(self.joints), "depth": self.depth, "allowed": self.allowed}

    def __str__(self) -> str:
        deep = (f" ({self.depth * 1000:.1f} mm deep, more than the {CONTACT_TOLERANCE * 1000:.1f} mm an allowed "
                "contact may press in)") if self.allowed else ""
        what = (f"collision between {' and '.join(self.links)}{deep}" if self.kind == "collision"
                else f"joint limit of {', '.join(self.joints)} (link {', '.join(self.links)})")
        return f"{what} at t = {self.time:.2f} s during {self.action}"


@dataclass(frozen=True)
class ContactSpan:
    """Two objects in contact from `start` to `end` (s), pressed in at most `depth` (m); `allowed` when the
    pair touches by design (an allowed contact deeper than `kinematics.CONTACT_TOLERANCE` is also a
    collision, in the violations)."""

    a: str
    b: str
    start: float
    end: float
    depth: float
    allowed: bool

    def to_json(self) -> dict:
        return {"a": self.a, "b": self.b, "start": round(self.start, 4), "end": round(self.end, 4), "depth": self.depth,
                "allowed": self.allowed}


class ContactLog:
    """Every contact of an execution as spans of time: `observe` the contacts of each checked sample."""

    def __init__(self) -> None:
        self._open: dict[tuple[str, str], list] = {}
        self.spans: list[ContactSpan] = []

    def observe(self, time: float, contacts) -> None:
        """The contacts found at `time`; pairs seen before and now gone are closed at their last time."""
        seen = set()
        for c in contacts:
            key = (c.a, c.b)
            seen.add(key)
            span = self._open.get(key)
            if span is None:
                self._open[key] = [time, time, c.depth, c.allowed]
            else:
                span[1], span[2] = time, max(span[2], c.depth)
        for key in [k for k in self._open if k not in seen]:
            self._close(key)

    def _close(self, key) -> None:
        start, end, depth, allowed = self._open.pop(key)
        self.spans.append(ContactSpan(key[0], key[1], start, end, depth, allowed))

    def finish(self) -> tuple[ContactSpan, ...]:
        """Close every open span; all spans, in order of their start."""
        for key in list(self._open):
            self._close(key)
        return tuple(sorted(self.spans, key=lambda s: (s.start, s.a, s.b)))


@dataclass(frozen=True, eq=False)
class Hold:
    """Samples `first`…`last` of a trajectory during which `grasped` (or nothing) moved with the hand."""

    first: int
    last: int
    grasped: str | None
    grasp: np.ndarray | None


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
    contacts: tuple[ContactSpan, ...] = ()
    holds: tuple["Hold", ...] = ()
    start_objects: Mapping[str, np.ndarray] = field(default_factory=dict)

    def object_poses(self, tcp_poses: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Every object's pose at every sample (K, 4, 4): where it lay, or moving with the hand while held
        (from the TCP poses of the trajectory)."""
        tcp_poses = self.tcp if tcp_poses is None else tcp_poses
        out = {n: np.repeat(np.asarray(p)[None], len(self.times), axis=0) for n, p in self.start_objects.items()}
        for hold in self.holds:
            if hold.grasped is not None and hold.grasped in out:
                moving = tcp_poses[hold.first:hold.last + 1] @ hold.grasp
                out[hold.grasped][hold.first:hold.last + 1] = moving
                out[hold.grasped][hold.last + 1:] = moving[-1]
        return out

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
            "contacts": [c.to_json() for c in self.contacts],
        }


# ---------------------------------------------------------------------------------------------- checking


def grasp_contacts(sim: Simulation, obj: str | None) -> frozenset:
    """Contacts allowed while `obj` is held: the object and every link of the hand."""
    return frozenset() if obj is None else frozenset(pair(obj, link) for link in sim.hand_links)


def check_segment(sim: Simulation, start: SimState, segment: Segment, action: str,
                  log: ContactLog | None = None) -> tuple[int | None, Violation | None]:
    """First sample index of `segment.q` at which a joint limit or a collision is violated (with its report);
    the contacts of every sample checked go to `log`."""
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
        contacts = world.contacts(allowed)
        if log is not None:
            log.observe(t, contacts)
        hits = [c for c in contacts if c.collides]
        if hits:
            c = hits[0]
            return int(owner[j]), Violation("collision", t, action, (c.a, c.b), (), c.depth, c.allowed)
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
            progress: Callable[[int, int, str], None] | None = None,
            reach: Callable | None = None) -> Execution:
    """Run `actions` in order; stop at the first failure, collision or joint-limit violation.

    Before anything moves: a run from the scene's start (no `state`) checks it (`check_start`: E417, E418; a
    given `state` continues a run whose contacts were checked as they arose) and, with `reach`
    (``reach(sim, actions, registry, state) -> [Unreachable]``, e.g. `kinematics.routines.plan_reach`), every
    target pose of the plan — an unreachable one is E419, naming the object, the pose, the best residual and
    the joints at a limit.

    `fail_at` (an action name, or ``NAME(arg,…)``) makes that action fail in simulation without moving.
    `progress(i, n, text)` is called before each action and once more at the end with ``i == n``.
    """
    routines = bind(actions, registry)
    if fail_at and not any(_matches(a, fail_at) for a in actions):
        raise MgError(error("E421", f"--fail-at {fail_at} matches no action of the plan",
                            Span.unknown("<command line>"),
                            "plan: " + " ".join(f"{a.name}({','.join(a.args)})" for a in actions)))
    if state is None:
        state = initial_state(sim)
        problems = check_start(sim, state)
        if problems:
            raise MgError(problems)
    if reach is not None:
        unreachable = reach(sim, actions, registry, state)
        if unreachable:
            raise MgError([error(E_UNREACHABLE, u.message,
                                 sim.scene.span(u.object) if u.object in sim.scene.lines else Span.unknown(sim.scene.source),
                                 "checked by inverse kinematics before the arm moved (kinematics.check_reach)")
                           for u in unreachable])
    log = ContactLog()
    dt = 1.0 / sim.settings.rate
    times, qs, events, done, violations = [state.time], [state.q.copy()], [], [], []
    holds: list[Hold] = []
    start_objects = {n: np.asarray(p) for n, p in state.objects.items()}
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
        stop, violation = check_segment(sim, state, segment, label, log)
        keep = segment.q if stop is None else segment.q[:stop + 1]
        new_times = state.time + dt * np.arange(1, len(keep))
        first = len(qs) - 1
        times.extend(new_times.tolist())
        qs.extend(keep[1:])
        holds.append(Hold(first, len(qs) - 1, state.grasped, state.grasp))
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
                     sim.model.dof_names, log.finish(), tuple(holds), start_objects)


def _moved(sim: Simulation, state: SimState, q: np.ndarray) -> dict:
    objects = dict(state.objects)
    if state.grasped is not None:
        objects[state.grasped] = sim.tcp_pose(q) @ state.grasp
    return objects


def _retime(state: SimState, time: float) -> SimState:
    return SimState(time, state.q, state.objects, state.grasped, state.grasp)

