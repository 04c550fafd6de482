"""Reach before motion: every target pose of a plan checked by inverse kinematics before the arm moves.

`check_reach` is the one function `mgc run`, `mgc simulate` and `mgc verify` call: each `ReachTarget` (the
object it is for, what the pose is — "the grasp", "above the goal" — and the 4×4 pose of the link) is solved
with `kinematics.solve_ik` from the previous target's solution (the way the arm will go), within the joint
limits; a target no configuration reaches becomes an `Unreachable` naming the object, the target pose, the
best residual found and the joints at a limit in that closest configuration. With a `CollisionWorld`, the
joint-space interpolation between consecutive solutions is checked too (`CollisionWorld.check_path`), so a
plan whose poses are reachable only through the table is reported before anything moves.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

from kinematics.collision import CollisionWorld, format_contacts
from kinematics.ik import solve_ik
from kinematics.model import Model

REACH_RESTARTS = 8
"""Random restarts of the IK of each target: a reachable target inside the workspace converges from the
previous solution at once, so restarts only matter for one that is not (each costs at most 100 iterations)."""

REACH_POSITION_TOLERANCE = 1e-4
"""Largest position residual (m) of a reached target: the controller closes the rest to its guard ε."""

REACH_ORIENTATION_TOLERANCE = 1e-3
"""Largest orientation residual (rad) of a reached target."""

LIMIT_FRACTION = 1e-3
"""A joint counts as at its limit in the closest configuration when within this fraction of its range."""


@dataclass(frozen=True, eq=False)
class ReachTarget:
    """A pose the link must reach: `pose` (4×4, world), for `object`, described by `what` ("the grasp of
    block1", the phrase messages start with)."""

    object: str
    what: str
    pose: np.ndarray


@dataclass(frozen=True, eq=False)
class Unreachable:
    """A target no configuration within the joint limits reaches (or reaches only through a collision):
    the object, what the target was, its pose, the best residuals found, the joints at a limit in the
    closest configuration, and the collision on the way when that is the reason."""

    object: str
    what: str
    pose: np.ndarray
    position_residual: float
    orientation_residual: float
    joints_at_limit: tuple[str, ...]
    collision: str = ""

    @property
    def message(self) -> str:
        x, y, z = (float(v) for v in self.pose[:3, 3])
        where = f"{self.what} at ({x:.3f}, {y:.3f}, {z:.3f}) m"
        if self.collision:
            return f"{where} is reached only through a collision: {self.collision}"
        limits = ""
        if self.joints_at_limit:
            limits = (f"; closest with {', '.join(self.joints_at_limit)} at "
                      f"{'its limit' if len(self.joints_at_limit) == 1 else 'their limits'}")
        return (f"{where} is out of the arm's reach: the closest configuration misses it by "
                f"{self.position_residual * 1000:.1f} mm and {np.degrees(self.orientation_residual):.1f}°{limits}")

    def to_json(self) -> dict:
        return {"object": self.object, "what": self.what, "position": [float(v) for v in self.pose[:3, 3]],
                "pose": [[float(v) for v in row] for row in self.pose],
                "position_residual": self.position_residual, "orientation_residual": self.orientation_residual,
                "joints_at_limit": list(self.joints_at_limit), "collision": self.collision,
                "message": self.message}


def joints_at_limit(model: Model, q: np.ndarray, dofs: np.ndarray) -> tuple[str, ...]:
    """The coordinates of `dofs` within `LIMIT_FRACTION` of their range from a limit in configuration q."""
    lo, hi = model.lower[dofs], model.upper[dofs]
    span = np.where(np.isfinite(hi - lo), hi - lo, np.inf)
    near = np.minimum(q[dofs] - lo, hi - q[dofs]) <= LIMIT_FRACTION * span
    return tuple(model.dof_names[d] for d, hit in zip(dofs.tolist(), near.tolist()) if hit)


def check_reach(model: Model, link: str | int, targets: Iterable[ReachTarget], q0: np.ndarray, *,
                world: CollisionWorld | None = None, allowed: Sequence[tuple[str, str]] = (),
                restarts: int = REACH_RESTARTS, rng: np.random.Generator | None = None,
                first_only: bool = False) -> list[Unreachable]:
    """Every target of `targets` (in the order the arm visits them) that `link` cannot reach within the joint
    limits, starting from configuration `q0`; with `world`, also every target whose joint-space path from the
    previous solution collides (pairs in `allowed` may touch). Empty when the whole plan is reachable.
    `first_only` stops at the first failure."""
    k = model.link_index(link)
    dofs = model.chain_dofs(k)
    rng = rng if rng is not None else np.random.default_rng(0)
    q = np.array(q0, dtype=float)
    out: list[Unreachable] = []
    for target in targets:
        ik = solve_ik(model, target.pose, k, q, restarts=restarts, rng=rng, tol=REACH_POSITION_TOLERANCE,
                      tol_rot=REACH_ORIENTATION_TOLERANCE)
        if not ik.success:
            out.append(Unreachable(target.object, target.what, np.array(target.pose, dtype=float),
                                   ik.position_residual, ik.orientation_residual,
                                   joints_at_limit(model, ik.q, dofs)))
        elif world is not None:
            check = world.check_path(np.array([q, ik.q]), allowed=allowed)
            if not check.free:
                out.append(Unreachable(target.object, target.what, np.array(target.pose, dtype=float),
                                       ik.position_residual, ik.orientation_residual, (),
                                       format_contacts(check.contacts)))
        if out and first_only:
            break
        if ik.success:
            q = ik.q
    return out
