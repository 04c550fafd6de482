"""Workspace control of seed 001, Section VI.A: the damped inverse (Eq. 1) and the control law (Eq. 2).

Eq. (1): ``J† = Jᵀ (J Jᵀ + λ I)⁻¹`` — damped least squares, robust near singularities.

Eq. (2), in its corrected form (DESIGN.md, "Seed errata"; the printed signs make the error grow):

    q̇_r = J† (ẋ_r + K_x (x_r − x)) − (I − J⁺ J) K_q (q − q_rest)

with J⁺ the exact pseudoinverse in the null-space projector (the damped one leaks into the task and leaves a
steady error of about a centimetre) and `q_rest` the zero pose of the paper unless given. The pose error
``x_r − x`` stacks the position difference and the orientation error ``log(R_r Rᵀ)`` as a rotation vector
(scipy `Rotation`, correct up to and near π — unlike a difference of rotation vectors).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation


@dataclass(frozen=True)
class Gains:
    """Gains of Eq. (2): `k_x` (scalar or 6 values: position then orientation), `k_q`, damping λ of Eq. (1).

    `q_rest` is the configuration the null-space term pulls toward (None: the zero pose, as in the paper).
    """

    k_x: float | tuple[float, ...] = 10.0
    k_q: float = 0.5
    damping: float = 1e-4
    q_rest: tuple[float, ...] | None = None


def dls_inverse(jac: np.ndarray, damping: float) -> np.ndarray:
    """Eq. (1): ``Jᵀ (J Jᵀ + λ I)⁻¹`` for a (…, m, n) Jacobian, batched over leading axes."""
    jac = np.asarray(jac, dtype=float)
    m = jac.shape[-2]
    gram = jac @ np.swapaxes(jac, -1, -2) + damping * np.eye(m)
    # Jᵀ (JJᵀ + λI)⁻¹ = ((JJᵀ + λI)⁻¹ J)ᵀ since the Gram matrix is symmetric: a solve, not an inverse
    return np.swapaxes(np.linalg.solve(gram, jac), -1, -2)


def nullspace_projector(jac: np.ndarray) -> np.ndarray:
    """``I − J⁺ J`` with the exact (SVD) pseudoinverse: J times it is zero, and it is idempotent."""
    jac = np.asarray(jac, dtype=float)
    n = jac.shape[-1]
    return np.eye(n) - np.linalg.pinv(jac) @ jac


def orientation_error(rot: np.ndarray, rot_ref: np.ndarray) -> np.ndarray:
    """Rotation vector of ``R_r Rᵀ`` (world frame): the angular velocity direction that turns R into R_r."""
    rel = np.asarray(rot_ref) @ np.swapaxes(np.asarray(rot), -1, -2)
    # products of rotation matrices are orthonormal to rounding: skip scipy's re-orthonormalization
    return Rotation.from_matrix(rel, assume_valid=True).as_rotvec()


def rotation_log(rot: np.ndarray) -> np.ndarray:
    """The rotation vector (axis times angle) of one 3×3 rotation matrix, exact up to and at π (scipy's
    `Rotation` only within 1e-3 rad of π, where the antisymmetric part vanishes).

        >>> rotation_log(np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])).round(6).tolist()
        [0.0, 0.0, 1.570796]
    """
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rot.tolist()
    cos = max(-1.0, min(1.0, (r00 + r11 + r22 - 1.0) / 2.0))
    angle = math.acos(cos)
    if angle < 1e-7:
        scale = 0.5
    elif angle < math.pi - 1e-3:
        scale = angle / (2.0 * math.sin(angle))
    else:
        return Rotation.from_matrix(rot).as_rotvec()
    return np.array([(r21 - r12) * scale, (r02 - r20) * scale, (r10 - r01) * scale])


def pose_error(pose: np.ndarray, pose_ref: np.ndarray) -> np.ndarray:
    """``x_r − x`` as a 6-vector: position difference, then `orientation_error` (batched over leading axes;
    one pose of each takes `rotation_log`'s fast path)."""
    pose, pose_ref = np.asarray(pose, dtype=float), np.asarray(pose_ref, dtype=float)
    if pose.ndim == 2 and pose_ref.ndim == 2:
        out = np.empty(6)
        out[:3] = pose_ref[:3, 3] - pose[:3, 3]
        out[3:] = rotation_log(pose_ref[:3, :3] @ pose[:3, :3].T)
        return out
    linear = pose_ref[..., :3, 3] - pose[..., :3, 3]
    angular = orientation_error(pose[..., :3, :3], pose_ref[..., :3, :3])
    return np.concatenate([linear, angular], axis=-1)


def control_law(jac: np.ndarray, q: np.ndarray, error: np.ndarray, twist_ref: np.ndarray,
                gains: Gains) -> np.ndarray:
    """Eq. (2), corrected: joint velocities for the coordinates the (6, n) Jacobian `jac` is taken over.

    `q` are those n coordinates, `error` is ``x_r − x`` (`pose_error`), `twist_ref` is ẋ_r (linear, angular).
    """
    k_x = np.broadcast_to(np.asarray(gains.k_x, dtype=float), (6,))
    rest = np.zeros_like(q) if gains.q_rest is None else np.asarray(gains.q_rest, dtype=float)
    task = dls_inverse(jac, gains.damping) @ (np.asarray(twist_ref, dtype=float) + k_x * error)
    if gains.k_q == 0:
        return task
    return task - nullspace_projector(jac) @ (gains.k_q * (np.asarray(q, dtype=float) - rest))
