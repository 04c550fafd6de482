"""Batched forward kinematics and geometric Jacobians over a `Model`.

``fk(model, q[N, dof]) -> poses[N, links, 4, 4]``: one pass over the links in topological order, each step a
single batched product over all N configurations — the only Python loop is over the chain. Every revolute
joint is made a rotation about z by a constant change of frame computed once per model (`Model._fk_plan`),
so a link costs one product with a constant 4×4 and a planar rotation of two columns. Poses are stored
entry-major (links × 4 × 4 × N, see `fk_buffer`) so that every operation runs over contiguous memory; one
configuration takes a separate path of small 4×4 products.

The geometric Jacobian is the world-aligned one (Pinocchio's ``LOCAL_WORLD_ALIGNED``): rows are the linear
velocity of a point of the link and the angular velocity, both in world coordinates, ``[v; ω] = J q̇``.
"""
from __future__ import annotations

import math

import numpy as np

from kinematics.chain import chain_of, derived, fk_one
from kinematics.model import FIXED, PRISMATIC, REVOLUTE, Model

_I1, _I2 = np.array([1, 2, 0]), np.array([2, 0, 1])


def _as_batch(model: Model, q) -> tuple[np.ndarray, bool]:
    q = np.asarray(q, dtype=float)
    single = q.ndim == 1
    q = q.reshape(1, -1) if single else q
    if q.ndim != 2 or q.shape[1] != model.dof:
        raise ValueError(f"configurations must have shape (N, {model.dof}) for robot {model.name!r}, "
                         f"got {np.shape(q)}")
    return q, single


def _cos_sin(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin through the half-angle tangent, t = tan(θ/2): c = (1 − t²)/(1 + t²), s = 2t/(1 + t²).

    numpy vectorizes `tan` but not float64 `sin`/`cos` on this kind of machine, so one tangent and a few
    arithmetic passes cost a fifth of the two; the results agree with `np.cos`/`np.sin` to an ulp or two
    (at θ = π, tan(π/2) is finite in floating point and the formulas give −1 and ~1e-16).
    """
    t = np.multiply(angles, 0.5)
    np.tan(t, out=t)
    cos = np.multiply(t, t)
    denominator = cos + 1.0
    np.reciprocal(denominator, out=denominator)
    np.subtract(1.0, cos, out=cos)
    cos *= denominator
    np.multiply(t, denominator, out=t)
    t *= 2.0
    return cos, t


def fk_buffer(model: Model, n: int) -> np.ndarray:
    """An (n, links, 4, 4) array for `fk(..., out=)` — Pinocchio's `Data`: allocate once, fill many times.

    It is a view of an entry-major (links, 4, 4, n) block: each matrix entry of each link is contiguous
    over the n configurations, so every step of `fk` is a contiguous, vectorized operation.
    """
    block = np.empty((len(model.links), 4, 4, n))
    block[:, 3, :3, :] = 0.0
    block[:, 3, 3, :] = 1.0
    return block.transpose(3, 0, 1, 2)


def fk(model: Model, q, out: np.ndarray | None = None) -> np.ndarray:
    """World poses of every link: (N, dof) → (N, links, 4, 4); a single (dof,) configuration → (links, 4, 4).

    Vectorized over N, entry-major (see `fk_buffer`; the result is a strided view of that block): per link
    one product of a constant 4×4 of the model's FK plan (`kinematics.model._fk_plan`) with the parent's
    frames, then for a revolute joint a planar rotation of two columns. `out` (from `fk_buffer`) is filled
    and returned instead of a new array. Agrees with Pinocchio's ``framesForwardKinematics`` to rounding
    (benchmarks/bench_kinematics.py).
    """
    q, single = _as_batch(model, q)
    n = q.shape[0]
    count = len(model.links)
    if n == 1 and out is None:                    # one configuration: small products beat the batch setup
        poses = fk_one(model, q[0])
        return poses if single else poses[None]
    if out is None:
        poses = fk_buffer(model, n)
    elif out.shape != (n, count, 4, 4) or out.strides[0] != 8 or out.strides[3] != 8 * n:
        raise ValueError(f"out must come from fk_buffer(model, {n})")
    else:
        poses = out
    block = poses.transpose(1, 2, 3, 0)           # (links, 4, 4, N)
    q_t = np.ascontiguousarray(q.T)               # (dof, N)
    cos, sin = _cos_sin(q_t)
    tmp0, tmp1 = np.empty((3, n)), np.empty((3, n))
    block[0, :3] = np.eye(4)[:3, :, None]
    for i in range(1, count):
        kind, p, g, slide, _ = model._fk_plan[i]
        parent, frame = block[p, :3], block[i, :3]   # rows 0–2; row 3 is (0, 0, 0, 1) throughout
        np.matmul(g.T, parent, out=frame)            # frame[r] = gᵀ · parent[r]: F_i = F_p G_i
        k = int(model.q_index[i])
        if kind == REVOLUTE:
            if model.scale[i] == 1.0 and model.offset[i] == 0.0:
                c, s = cos[k], sin[k]
            else:
                angle = model.scale[i] * q_t[k] + model.offset[i]
                c, s = np.cos(angle), np.sin(angle)
            col0, col1 = frame[:, 0], frame[:, 1]    # (3, N) each: F Rz(θ) turns columns 0 and 1
            np.multiply(col0, s, out=tmp0)
            np.multiply(col1, s, out=tmp1)
            col0 *= c
            col0 += tmp1
            col1 *= c
            col1 -= tmp0
        elif kind == PRISMATIC:
            d = model.scale[i] * q_t[k] + model.offset[i]
            np.matmul(slide, parent, out=tmp0)       # F_p · [direction; 0] for rows 0–2
            tmp0 *= d
            frame[:, 3] += tmp0
    for i, step in enumerate(model._fk_plan):      # internal frames → link frames, once children are done
        if step is not None and step[4] is not None:
            block[i, :3, :3] = np.matmul(step[4].T, block[i, :3, :3].copy())
    return poses[0] if single else poses


def jacobian(model: Model, q, link: str | int, point=None, poses: np.ndarray | None = None) -> np.ndarray:
    """Geometric Jacobian (N, 6, dof) of a point of `link` (its origin, or `point` in the link's frame).

    Rows 0–2: linear velocity of the point, rows 3–5: angular velocity, world coordinates. A mimic joint adds
    its column, times its multiplier, to the column of the joint it follows. Pass `poses` from `fk` to reuse
    them. A single configuration gives (6, dof). Like `fk`, the result is a view of an entry-major block.
    """
    q, single = _as_batch(model, q)
    n = q.shape[0]
    k = model.link_index(link)
    if n == 1:
        if poses is None and point is None:
            jac = chain_of(model, k).pose_jacobian(q[0])[1]
        else:
            one = fk(model, q[0]) if poses is None else (poses if poses.ndim == 3 else poses[0])
            jac = _jacobian_one(model, one, k, point)
        return jac if single else jac[None]
    if poses is None:
        poses = fk(model, q)
    block = poses.transpose(1, 2, 3, 0)           # (links, 4, 4, N)
    target = block[k, :3, 3]
    if point is not None:
        point = np.asarray(point, dtype=float)
        target = target + np.tensordot(point, block[k, :3, :3], axes=([0], [1]))
    jac = np.zeros((6, model.dof, n))
    cross, tmp = np.empty((3, n)), np.empty(n)
    z_axis = np.array([0.0, 0.0, 1.0])
    for i in model.ancestors(k):
        kind = model.joint_kind[i]
        if kind == FIXED:
            continue
        a = model.axis[i]
        rot = block[i, :3, :3]
        if np.array_equal(a, z_axis):
            z = rot[:, 2]                                              # (3, N): the axis in the world
        else:
            z = a[0] * rot[:, 0] + a[1] * rot[:, 1] + a[2] * rot[:, 2]
        col, scale = model.q_index[i], model.scale[i]
        if kind == REVOLUTE:
            r = target - block[i, :3, 3]
            for row, (u, v) in enumerate(((1, 2), (2, 0), (0, 1))):    # (z × r)[row] = z_u r_v − z_v r_u
                np.multiply(z[u], r[v], out=cross[row])
                np.multiply(z[v], r[u], out=tmp)
                cross[row] -= tmp
            linear, angular = cross, z
        else:
            linear, angular = z, None
        if scale != 1.0:
            linear = scale * linear
            angular = None if angular is None else scale * angular
        jac[:3, col] += linear
        if angular is not None:
            jac[3:, col] += angular
    jac = jac.transpose(2, 0, 1)
    return jac[0] if single else jac


def _jacobian_one(model: Model, poses: np.ndarray, k: int, point) -> np.ndarray:
    """`jacobian` of one configuration from its (links, 4, 4) poses, the chain's joints all at once."""
    joints, axes_local, revolute, fold = derived(model, ("jacobian", k), lambda: _jacobian_plan(model, k))
    target = poses[k, :3, 3] if point is None else poses[k, :3, :3] @ np.asarray(point, dtype=float) + poses[k, :3, 3]
    if not len(joints):
        return np.zeros((6, model.dof))
    frames = poses[joints]
    axes = (frames[:, :3, :3] @ axes_local)[:, :, 0]
    lever = target - frames[:, :3, 3]
    columns = np.empty((6, len(joints)))
    columns[:3] = np.where(revolute, axes[:, _I1] * lever[:, _I2] - axes[:, _I2] * lever[:, _I1], axes).T
    columns[3:] = np.where(revolute, axes, 0.0).T
    return columns @ fold


def _jacobian_plan(model: Model, k: int) -> tuple:
    """Constants of `_jacobian_one` for link k: its movable ancestors, their axes (m, 3, 1), which are
    revolute (m, 1), and the (m, dof) map of joint columns to dof columns (a mimic's scale included)."""
    joints = np.array([i for i in model.ancestors(k) if model.joint_kind[i] != FIXED], dtype=int)
    fold = np.zeros((len(joints), model.dof))
    for j, i in enumerate(joints):
        fold[j, model.q_index[i]] = model.scale[i]
    return (joints, model.axis[joints].reshape(-1, 3, 1),
            (model.joint_kind[joints] == REVOLUTE).reshape(-1, 1), fold)


def link_pose(model: Model, q, link: str | int) -> np.ndarray:
    """World pose of one link: (N, 4, 4), or (4, 4) for one configuration."""
    poses = fk(model, q)
    return poses[..., model.link_index(link), :, :]
