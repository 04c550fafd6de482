"""Trapezoidal velocity profiles: the four stages of seed 001, Fig. 12, with the corrected acceleration terms.

For a move of length D with peak velocity ẋ_m and acceleration ẍ_m (DESIGN.md, "Seed errata"):

    T1  0 ≤ t < t1:   x_r = x_0 + ½ ẍ_m t²,                    ẋ_r = ẍ_m t
    T2  t1 ≤ t < t2:  x_r = x_0 + ½ ẍ_m t1² + ẋ_m (t − t1),     ẋ_r = ẋ_m
    T3  t2 ≤ t < tn:  x_r = x_n − ½ ẍ_m (tn − t)²,              ẋ_r = ẋ_m + ẍ_m (t2 − t) = ẍ_m (tn − t)
    T4  tn ≤ t:       x_r = x_n,                                ẋ_r = 0

with t1 = ẋ_m / ẍ_m, t2 = D / ẋ_m and tn = t2 + t1. A move too short to reach ẋ_m (D < ẋ_m² / ẍ_m) uses
the triangular profile: peak √(D ẍ_m), t1 = t2 = √(D / ẍ_m), tn = 2 t1. The times t0…t3 are the Motion
Grammar's time tokens.

`CartesianProfile` applies one profile to the straight line between two positions and one to the rotation
between two orientations, ``R_r(t) = exp(s(t) u) R_0`` with ``θ u = log(R_n R_0ᵀ)`` (a slerp through the
rotation vector); each channel has its own limits and the move ends when both have.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation


@dataclass(frozen=True)
class Trapezoid:
    """A scalar profile from 0 to `distance`: the stage times t1, t2, tn and the velocity actually reached."""

    distance: float
    v_max: float
    a_max: float
    t1: float
    t2: float
    tn: float
    peak: float

    @staticmethod
    def plan(distance: float, v_max: float, a_max: float) -> "Trapezoid":
        """The fastest profile covering `distance` (≥ 0) within the velocity and acceleration limits (> 0)."""
        if distance < 0 or v_max <= 0 or a_max <= 0:
            raise ValueError("a trapezoid needs distance >= 0 and positive velocity and acceleration limits")
        if distance * a_max < v_max * v_max:  # triangular: the peak velocity is never reached
            t1 = float(np.sqrt(distance / a_max))
            return Trapezoid(distance, v_max, a_max, t1, t1, 2.0 * t1, a_max * t1)
        t1 = v_max / a_max
        t2 = distance / v_max
        return Trapezoid(distance, v_max, a_max, t1, t2, t2 + t1, v_max)

    @property
    def triangular(self) -> bool:
        """True when the move is too short to reach ẋ_m (then t1 = t2: no cruise stage)."""
        return self.peak < self.v_max

    def stage(self, t) -> np.ndarray:
        """Fig. 12's stage (1–4) at each time: T1 before t1, T2 before t2, T3 before tn, T4 after."""
        t = np.asarray(t, dtype=float)
        return 1 + (t >= self.t1).astype(int) + (t >= self.t2).astype(int) + (t >= self.tn).astype(int)

    def sample(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Distance covered and velocity at each time (vectorized over `t`)."""
        t = np.asarray(t, dtype=float)
        a, t1, tn = self.a_max, self.t1, self.tn
        peak = self.peak
        stage = self.stage(t)
        s = np.select(
            [stage == 1, stage == 2, stage == 3],
            [0.5 * a * t * t, 0.5 * a * t1 * t1 + peak * (t - t1), self.distance - 0.5 * a * (tn - t) ** 2],
            default=self.distance)
        v = np.select([stage == 1, stage == 2, stage == 3], [a * t, np.full_like(t, peak), a * (tn - t)],
                      default=0.0)
        return s, v


@dataclass(frozen=True, eq=False)
class CartesianProfile:
    """Reference pose and twist from `start` to `goal` (4×4 poses): a trapezoid along the line, another on
    the rotation angle; ``sample(t)`` gives (pose_r, twist_r) with the twist as (linear, angular) velocity."""

    start: np.ndarray
    goal: np.ndarray
    linear: Trapezoid
    angular: Trapezoid
    direction: np.ndarray
    rot_axis: np.ndarray

    @staticmethod
    def plan(start: np.ndarray, goal: np.ndarray, v_lin: float = 0.25, a_lin: float = 0.5,
             v_ang: float = 0.8, a_ang: float = 1.6) -> "CartesianProfile":
        start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
        delta = goal[:3, 3] - start[:3, 3]
        dist = float(np.linalg.norm(delta))
        rotvec = Rotation.from_matrix(goal[:3, :3] @ start[:3, :3].T).as_rotvec()
        angle = float(np.linalg.norm(rotvec))
        direction = delta / dist if dist > 0 else np.zeros(3)
        axis = rotvec / angle if angle > 0 else np.zeros(3)
        return CartesianProfile(start, goal, Trapezoid.plan(dist, v_lin, a_lin),
                                Trapezoid.plan(angle, v_ang, a_ang), direction, axis)

    @property
    def duration(self) -> float:
        return max(self.linear.tn, self.angular.tn)

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        s, v = self.linear.sample(t)
        a, w = self.angular.sample(t)
        pose = np.eye(4)
        pose[:3, 3] = self.start[:3, 3] + float(s) * self.direction
        pose[:3, :3] = Rotation.from_rotvec(float(a) * self.rot_axis).as_matrix() @ self.start[:3, :3]
        if t >= self.duration:  # land exactly on the goal, free of rounding
            pose = self.goal.copy()
        return pose, np.concatenate([float(v) * self.direction, float(w) * self.rot_axis])
