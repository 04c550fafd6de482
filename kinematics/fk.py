"""Batched forward kinematics and geometric Jacobians over a `Model`.

``fk(model, q[N, dof]) -> poses[N, links, 4, 4]``: one pass over the links in topological order, each step a
single batched matrix product over all N configurations — the only Python loop is over the chain. A
revolute joint's motion is Rodrigues' formula ``R(θ) = I + sin θ K + (1 − cos θ) K²`` with K the axis' cross
product matrix, folded into the joint placement beforehand so that a link costs one 3×3 product per
configuration.

The geometric Jacobian is the world-aligned one (Pinocchio's ``LOCAL_WORLD_ALIGNED``): rows are the linear
velocity of a point of the link and the angular velocity, both in world coordinates, ``[v; ω] = J q̇``.
"""
from __future__ import annotations

import numpy as np

from .model import FIXED, PRISMATIC, REVOLUTE, Model


def _skew(a: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _as_batch(model: Model, q) -> tuple[np.ndarray, bool]:
    q = np.asarray(q, dtype=float)
    single = q.ndim == 1
    q = q.reshape(1, -1) if single else q
    if q.ndim != 2 or q.shape[1] != model.dof:
        raise ValueError(f"configurations must have shape (N, {model.dof}) for robot {model.name!r}, "
                         f"got {np.shape(q)}")
    return q, single


def joint_values(model: Model, q) -> np.ndarray:
    """(N, links) value of each link's joint: ``scale * q[q_index] + offset`` (mimic law; 0 when fixed)."""
    q, _ = _as_batch(model, q)
    padded = np.concatenate([q, np.zeros((q.shape[0], 1))], axis=1)  # q_index -1 reads the zero column
    values = padded[:, model.q_index] * model.scale + model.offset
    values[:, model.joint_kind == FIXED] = 0.0
    return values


def fk(model: Model, q) -> np.ndarray:
    """World poses of every link: (N, dof) → (N, links, 4, 4); a single (dof,) configuration → (links, 4, 4).

    Vectorized over N; agrees with Pinocchio's ``forwardKinematics`` to rounding (benchmarks/).
    """
    q, single = _as_batch(model, q)
    n = q.shape[0]
    values = joint_values(model, q)
    poses = np.zeros((n, len(model.links), 4, 4))
    poses[:, :, 3, 3] = 1.0
    poses[:, 0, :3, :3] = np.eye(3)
    rot = poses[:, :, :3, :3]
    pos = poses[:, :, :3, 3]
    for i in range(1, len(model.links)):
        p = model.parent[i]
        r_p = rot[:, p]
        placement = model.origin[i, :3, :3]
        offset = model.origin[i, :3, 3]
        kind = model.joint_kind[i]
        if kind == REVOLUTE:
            k = _skew(model.axis[i])
            theta = values[:, i, None, None]
            local = placement + np.sin(theta) * (placement @ k) + (1.0 - np.cos(theta)) * (placement @ k @ k)
            np.matmul(r_p, local, out=rot[:, i])
            pos[:, i] = pos[:, p] + r_p @ offset
        elif kind == PRISMATIC:
            np.matmul(r_p, placement, out=rot[:, i])
            shift = offset + values[:, i, None] * (placement @ model.axis[i])
            pos[:, i] = pos[:, p] + np.einsum("nij,nj->ni", r_p, shift)
        else:
            np.matmul(r_p, placement, out=rot[:, i])
            pos[:, i] = pos[:, p] + r_p @ offset
    return poses[0] if single else poses


def jacobian(model: Model, q, link: str | int, point=None, poses: np.ndarray | None = None) -> np.ndarray:
    """Geometric Jacobian (N, 6, dof) of a point of `link` (its origin, or `point` in the link's frame).

    Rows 0–2: linear velocity of the point, rows 3–5: angular velocity, world coordinates. A mimic joint adds
    its column, times its multiplier, to the column of the joint it follows. Pass `poses` from `fk` to reuse
    them. A single configuration gives (6, dof).
    """
    q, single = _as_batch(model, q)
    if poses is None:
        poses = fk(model, q)
    elif single and poses.ndim == 3:
        poses = poses[None]
    k = model.link_index(link)
    target = poses[:, k, :3, 3]
    if point is not None:
        target = target + poses[:, k, :3, :3] @ np.asarray(point, dtype=float)
    jac = np.zeros((q.shape[0], 6, model.dof))
    for i in model.ancestors(k):
        kind = model.joint_kind[i]
        if kind == FIXED:
            continue
        z = poses[:, i, :3, :3] @ model.axis[i]
        col = model.q_index[i]
        if kind == REVOLUTE:
            jac[:, :3, col] += model.scale[i] * np.cross(z, target - poses[:, i, :3, 3])
            jac[:, 3:, col] += model.scale[i] * z
        else:
            jac[:, :3, col] += model.scale[i] * z
    return jac[0] if single else jac


def link_pose(model: Model, q, link: str | int) -> np.ndarray:
    """World pose of one link: (N, 4, 4), or (4, 4) for one configuration."""
    poses = fk(model, q)
    return poses[..., model.link_index(link), :, :]
