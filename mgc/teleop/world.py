"""The session's world: one simulated arm and scene that persist across commands, and motions played tick by tick.

`World` owns the `kinematics.Simulation` (robot, scene, FCL collision world) and the current `SimState` (joints,
object poses, the grasp). `World.plan_motion(action)` computes one primitive action's motion from the current
state with `kinematics.execute` (collision and joint-limit checks included) without committing it; a `Motion`
is then played one control tick at a time (`Motion.advance`), and `World.commit` takes its end state — or, when
the operator stops it, `World.interrupt` takes the state at the tick reached: the joints there, a held object
still held and carried along (an action stopped midway never releases what it holds), nothing else moved.

Before each motion the collision world is set to the current object poses, so objects stay where the arm left
them (and where a stopped motion left a held one) however the previous motion ended.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from dsl.core import MgError
from dsl.htn import GroundAction
from kinematics import check_start, ExecutedAction, Execution, SimState, Simulation, execute, fk, initial_state


@dataclass(eq=False)
class Motion:
    """One action's motion: the execution computed for it and how many of its ticks have been played."""

    action: tuple[str, tuple[str, ...]]
    origin: str
    execution: Execution
    start: SimState
    played: int = 0

    @property
    def ticks(self) -> int:
        """Control ticks the motion lasts (the samples after its first)."""
        return max(0, len(self.execution.times) - 1)

    @property
    def result(self) -> ExecutedAction | None:
        return self.execution.actions[0] if self.execution.actions else None

    @property
    def finished(self) -> bool:
        return self.played >= self.ticks

    def advance(self) -> None:
        if self.played < self.ticks:
            self.played += 1

    def q(self) -> np.ndarray:
        """The joints at the tick reached."""
        return self.execution.q[self.played]


@dataclass(eq=False)
class World:
    """The simulated arm and scene of a session (see the module docstring)."""

    sim: Simulation
    registry: Mapping
    state: SimState = field(init=False)

    def __post_init__(self) -> None:
        self.state = initial_state(self.sim)
        problems = check_start(self.sim, self.state)
        if problems:
            raise MgError(problems)

    def plan_motion(self, action: tuple[str, tuple[str, ...]], origin: str, now: float) -> Motion:
        """The motion of one primitive action from the current state, starting at session time `now`."""
        start = SimState(now, self.state.q, self.state.objects, self.state.grasped, self.state.grasp)
        for name, pose in start.objects.items():
            self.sim.world.set_object_pose(name, pose)
        name, args = action
        execution = execute(self.sim, [GroundAction(name, tuple(args))], self.registry, state=start)
        return Motion((name, tuple(args)), origin, execution, start)

    def commit(self, motion: Motion) -> None:
        """The world after the whole motion (its end state: joints, objects, grasp)."""
        self.state = motion.execution.final

    def interrupt(self, motion: Motion) -> None:
        """The world at the tick the motion reached when it was stopped."""
        q = motion.q().copy()
        start = motion.start
        objects = dict(self.state.objects)
        if start.grasped is not None:
            objects[start.grasped] = self.sim.tcp_pose(q) @ start.grasp
        time = float(motion.execution.times[motion.played])
        self.state = SimState(time, q, objects, start.grasped, start.grasp)

    def objects_at(self, motion: Motion | None) -> dict[str, np.ndarray]:
        """Object poses now (mid-motion, a held object follows the hand)."""
        if motion is None:
            return dict(self.state.objects)
        objects = dict(motion.start.objects)
        if motion.start.grasped is not None:
            objects[motion.start.grasped] = self.sim.tcp_pose(motion.q()) @ motion.start.grasp
        return objects

    def link_poses(self, q: np.ndarray) -> np.ndarray:
        """(links, 4, 4) world poses of the robot's links at `q`."""
        return fk(self.sim.model, q)

    def snapshot(self) -> dict:
        """The world as JSON: joints, object positions, what is held (what `--replay` compares)."""
        return {"q": [round(float(v), 9) for v in self.state.q],
                "objects": {n: [round(float(v), 9) for v in np.asarray(p)[:3, 3]]
                            for n, p in sorted(self.state.objects.items())},
                "grasped": self.state.grasped}

