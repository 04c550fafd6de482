"""Eq. (2) for one configuration at control-loop speed: the serial chain of one link, precomputed once.

`kinematics.control` and `kinematics.forward` are general (batched, any tree); a controller ticking at 1 kHz needs
the same quantities for one configuration with as little Python per tick as possible. `ArmChain` keeps the
chain's joint indices, axes and Jacobian columns; `chain_jacobian` is the world-aligned Jacobian in a handful
of vectorized operations; `rotation_log` and `pose_error` (from `kinematics.control`) are the one-pose error;
`eq2` is the corrected law of DESIGN.md,

    q̇_r = J† (ẋ_r + K_x (x_r − x)) − (I − J⁺ J) K_q (q − q_rest),

with both inverses from the Gram matrix J Jᵀ: J† e = Jᵀ (J Jᵀ + λ I)⁻¹ e and J⁺ J v = Jᵀ (J Jᵀ)⁻¹ J v (the
exact pseudoinverse when J has full row rank; the SVD pseudoinverse otherwise). The results agree with
`kinematics.control.control_law` to rounding (tests/test_simulate_eq2.py).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinematics.control import Gains, pose_error, rotation_log  # noqa: F401  (re-exported for Eq. 2 callers)
from kinematics.model import FIXED, REVOLUTE, Model, frozen_array

RANK_TOLERANCE = 1e-10
"""Smallest determinant of J Jᵀ (relative to the cube of its squared trace) for which the Gram-matrix
pseudoinverse is used; below it the arm is singular and the SVD pseudoinverse takes over."""


@dataclass(frozen=True, eq=False)
class ArmChain:
    """The joints that move `link`, restricted to the coordinates `dofs`, in a form for `chain_jacobian`."""

    link: int
    dofs: np.ndarray
    joints: np.ndarray          # link indices of the moving joints of the chain
    axes: np.ndarray            # (k, 3) joint axes in their link frames
    revolute: np.ndarray        # (k,) bool
    columns: np.ndarray         # (k,) column in `dofs` order each joint adds to (−1: not a chosen dof)
    scale: np.ndarray           # (k,) mimic multipliers

    @staticmethod
    def build(model: Model, link: str | int, dofs: np.ndarray | None = None) -> "ArmChain":
        k = model.link_index(link)
        dofs = model.chain_dofs(k) if dofs is None else np.asarray(dofs, dtype=int)
        where = {int(d): i for i, d in enumerate(dofs)}
        joints = [i for i in model.ancestors(k) if model.joint_kind[i] != FIXED]
        return ArmChain(k, frozen_array(dofs, int), frozen_array(joints, int),
                        frozen_array([model.axis[i] for i in joints]),
                        frozen_array([model.joint_kind[i] == REVOLUTE for i in joints], bool),
                        frozen_array([where.get(int(model.q_index[i]), -1) for i in joints], int),
                        frozen_array([model.scale[i] for i in joints]))


def chain_jacobian(chain: ArmChain, poses: np.ndarray) -> np.ndarray:
    """(6, len(dofs)) world-aligned Jacobian of the chain's link origin from one configuration's poses."""
    rot = poses[chain.joints, :3, :3]
    z = np.einsum("kij,kj->ki", rot, chain.axes)
    r = poses[chain.link, :3, 3] - poses[chain.joints, :3, 3]
    lin = np.empty_like(z)
    lin[:, 0] = z[:, 1] * r[:, 2] - z[:, 2] * r[:, 1]
    lin[:, 1] = z[:, 2] * r[:, 0] - z[:, 0] * r[:, 2]
    lin[:, 2] = z[:, 0] * r[:, 1] - z[:, 1] * r[:, 0]
    rev = chain.revolute[:, None]
    cols = np.concatenate([np.where(rev, lin, z), np.where(rev, z, 0.0)], axis=1) * chain.scale[:, None]
    jac = np.zeros((len(chain.dofs), 6))
    keep = chain.columns >= 0
    np.add.at(jac, chain.columns[keep], cols[keep])
    return jac.T


def eq2(jac: np.ndarray, q: np.ndarray, error: np.ndarray, twist_ref: np.ndarray, gains: Gains) -> np.ndarray:
    """Eq. (2), corrected (see the module docstring), for the coordinates of the (6, n) Jacobian."""
    k_x = np.broadcast_to(np.asarray(gains.k_x, dtype=float), (6,))
    gram = jac @ jac.T
    task = jac.T @ np.linalg.solve(gram + gains.damping * np.eye(6), twist_ref + k_x * error)
    if gains.k_q == 0:
        return task
    rest = 0.0 if gains.q_rest is None else np.asarray(gains.q_rest, dtype=float)
    v = gains.k_q * (q - rest)
    scale = float(np.trace(gram))
    if np.linalg.det(gram) > RANK_TOLERANCE * max(scale, 1e-300) ** 6 / 6 ** 6:
        projected = v - jac.T @ np.linalg.solve(gram, jac @ v)
    else:
        projected = v - np.linalg.pinv(jac) @ (jac @ v)
    return task - projected
