"""Eq. (2) on the assembly's task coordinates, and the arm paths it predicts (seed 001, Figs. 12–13;
DESIGN.md errata).

`eq2_velocity` is the corrected law for a task-coordinate reference (`kinematics.assembly.coordinates`):
the TCP's position and heading follow ``x_r``, the orientation error is ``log(R_r Rᵀ)``. `MoveProfile` holds
the constants of one straight move of Fig. 12 (what ``{trapezoid(x_g)}`` sets); `predict_path` simulates the
controller along it so that a path can be checked before the arm moves, and `path_shortfall` says how far
such a path ends from its goal and which joints stopped it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from kinematics.assembly.coordinates import YAW_SCALE, pose_of, x4_of
from kinematics.control import Gains
from kinematics.forward import fk
from kinematics.model import Model
from kinematics.profiles import Trapezoid
from kinematics.task_control import ArmChain, chain_jacobian, eq2
from kinematics.task_control import pose_error as task_pose_error
from kinematics.tracking import limit_velocity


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
        """The straight move from `x_0` to `x_n` (task coordinates) within speed `v_max` and acceleration
        `a_max`: Fig. 12's trapezoid, triangular when the move is too short to reach `v_max`."""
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
