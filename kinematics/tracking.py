"""Tracking a Cartesian trajectory with Eq. (2) at a fixed control rate (seed 001, Section VI.A, Fig. 13).

Each control tick reads the reference of a `CartesianProfile`, computes ``q̇_r`` with the corrected control
law and integrates it for one period. The move ends on the Motion Grammar's guard ``[|x − x_r| < ε]``: once
the profile has reached its last stage (T4), as soon as the position error is below `eps` and the
orientation error below `eps_rot`. A tracker that has not settled `SETTLE_TIME` seconds after the profile
ended reports ``converged = False`` instead of looping for ever.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinematics.control import Gains, control_law, pose_error
from kinematics.forward import fk, jacobian
from kinematics.model import Model
from kinematics.profiles import CartesianProfile

CONTROL_RATE = 100.0
"""Control ticks per second (Hz): a period of 10 ms, small against the arm's 1.2 rad/s joint speed."""

SETTLE_TIME = 2.0
"""Seconds the tracker may keep correcting after the reference has stopped before it gives up."""

EPS_POSITION = 1e-3
"""Default ε of the guard ``|x − x_r| < ε`` for position (m)."""

EPS_ORIENTATION = 1e-2
"""Default ε for the orientation error (rad)."""


@dataclass(frozen=True, eq=False)
class Tracking:
    """A tracked move: per tick the time, configuration, actual and reference pose of the link, and errors."""

    times: np.ndarray
    q: np.ndarray
    poses: np.ndarray
    references: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    converged: bool

    @property
    def final_q(self) -> np.ndarray:
        return self.q[-1]


def limit_velocity(qdot: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """Scale the whole joint velocity down (direction kept) when any coordinate exceeds its limit."""
    finite = np.isfinite(limits)
    if not finite.any():
        return qdot
    ratio = float(np.max(np.abs(qdot[finite]) / limits[finite]))
    return qdot / ratio if ratio > 1.0 else qdot


def track(model: Model, q0: np.ndarray, profile: CartesianProfile, link: str | int, *,
          gains: Gains = Gains(), rate: float = CONTROL_RATE, eps: float = EPS_POSITION,
          eps_rot: float = EPS_ORIENTATION, dofs: np.ndarray | None = None,
          settle: float = SETTLE_TIME) -> Tracking:
    """Follow `profile` with the pose of `link` from configuration `q0`; only the coordinates `dofs` move
    (default: those of the link's chain). Joint velocities are scaled into the URDF velocity limits."""
    k = model.link_index(link)
    dofs = model.chain_dofs(k) if dofs is None else np.asarray(dofs, dtype=int)
    dt = 1.0 / rate
    q = np.array(q0, dtype=float)
    limits = model.velocity[dofs]
    times, qs, poses, refs, ep, eo = [], [], [], [], [], []
    converged = False
    max_ticks = int(np.ceil((profile.duration + settle) * rate)) + 1
    for tick in range(max_ticks):
        t = tick * dt
        all_poses = fk(model, q)
        pose = all_poses[k]
        ref, twist = profile.sample(t)
        error = pose_error(pose, ref)
        times.append(t), qs.append(q.copy()), poses.append(pose), refs.append(ref)
        ep.append(float(np.linalg.norm(error[:3]))), eo.append(float(np.linalg.norm(error[3:])))
        if t >= profile.duration and ep[-1] < eps and eo[-1] < eps_rot:
            converged = True
            break
        jac = jacobian(model, q, k, poses=all_poses)[:, dofs]
        qdot = limit_velocity(control_law(jac, q[dofs], error, twist, gains), limits)
        q[dofs] += qdot * dt
    return Tracking(np.array(times), np.array(qs), np.array(poses), np.array(refs), np.array(ep),
                    np.array(eo), converged)
