"""One configuration at control-loop speed: FK of every link and the pose and Jacobian of one link's chain,
with a fixed number of numpy calls whatever the robot (Pinocchio's `Data` idea: everything constant once).

Every movable joint gets an *internal frame* whose z axis is the joint axis: ``F_i = T_i diag(Q_i, 1)`` with
Q_i e_z = axis_i. Then a child's internal frame is ``F_c = F_p · G_c · M(q_c)`` with the constant
``G_c = diag(Q_pᵀ, 1) · O_c · diag(Q_c, 1)`` (O_c the joint placement) and M a rotation about z (revolute)
or a translation along z (prismatic). A rotation about z mixes only the first two columns of G, which is one
complex product: with the columns as ``g0 + i g1``, ``(g0 + i g1) e^{−iθ} = (c g0 + s g1) + i (c g1 − s g0)``
— the two new columns, real and imaginary parts side by side in memory, so a float view of the product *is*
columns 0–1 of every local transform. All local transforms of a configuration thus take one ``exp`` and
one complex product written in place into a copy of the constant G's (`local_transforms`); the tree's
products are ⌈log₂ depth⌉ batched 4×4 products by pointer jumping (`fk_one`; a chain's, by a prefix scan
with the link's constant tip as its last element, so the scan's last product is the link's pose), and link
frames are ``T_i = F_i diag(Q_iᵀ, 1)``, one more batched product.

In internal frames the Jacobian needs no rotation of axes: the world axis of joint i is column 2 of F_i and
its position column 3, so a revolute joint's column is ``[z_i × (p − p_i); z_i]`` read off the stacked
frames (`Chain.pose_jacobian`): one gather of 24 entries per joint (the axis, the axis and the lever arm
permuted both ways for the cross product; a prismatic joint's entries point at the constant 0s and 1 of a
homogeneous frame's last row, so its ``[z_i; 0]`` comes out of the same arithmetic), one subtraction, one
product, one subtraction. `Chain` precomputes this for the movable joints that carry one link, with every
fixed joint folded into the constants — the pose and world-aligned Jacobian of one link in about fifteen
numpy calls whatever the chain, what inverse kinematics and Eq. (2) call once per iteration. Results agree with the
batched `fk` and `jacobian` to rounding (tests).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from kinematics.model import FIXED, PRISMATIC, REVOLUTE, Model, _z_to_axis, frozen_array

_CROSS_A = (1, 2, 0)
"""(a × b) = a[1 2 0] ⊙ b[2 0 1] − a[2 0 1] ⊙ b[1 2 0]: the two permutations of the cross product."""
_CROSS_B = (2, 0, 1)


class LocalPlan(NamedTuple):
    """Constants of `local_transforms` for a list of joints: ``L_j = G_j · M(value_j)``, then constant rows."""

    g01: np.ndarray          # (n, 4) complex: columns 0 and 1 of G as g0 + i g1
    frame: np.ndarray        # (n + t, 4, 4): G of every joint (columns 0–1 rewritten per call), then t constants
    columns: np.ndarray      # (n,) the coordinate each joint reads
    scale: np.ndarray | None   # (n,) mimic multipliers and offsets, None when all are 1 and 0
    offset: np.ndarray | None
    revolute: np.ndarray | None  # (n,) 1.0 for revolute joints, None when every joint is revolute
    slide: np.ndarray | None     # (n, 4): column 2 of G for prismatic joints (0 otherwise), None without any
    in_order: bool = False       # columns are 0, 1, …, n − 1


def _axis_frame(model: Model, i: int) -> np.ndarray:
    """Q_i: the rotation whose z is the joint axis (the identity for fixed joints and the root)."""
    return _z_to_axis(model.axis[i]) if i > 0 and model.joint_kind[i] != FIXED else np.eye(3)


def local_plan(model: Model, joints, placements: np.ndarray, before: np.ndarray,
               tail: np.ndarray | None = None) -> LocalPlan:
    """The constants for `joints` (link indices of movable or fixed joints) with joint placements
    `placements` (n, 4, 4) given in the *internal* frame of what comes before each: `before` (n, 3, 3) are the
    rotations Q of those frames. `tail` (t, 4, 4): constant transforms that `local_transforms` appends."""
    joints = [int(i) for i in joints]
    n = len(joints)
    g = np.zeros((n, 4, 4))
    columns, scale, offset = np.zeros(n, dtype=int), np.ones(n), np.zeros(n)
    revolute, slide = np.zeros(n), np.zeros((n, 4))
    for j, i in enumerate(joints):
        q_axis = _axis_frame(model, i)
        g[j] = placements[j]
        g[j, :3, :3] = before[j].T @ placements[j][:3, :3] @ q_axis
        g[j, :3, 3] = before[j].T @ placements[j][:3, 3]
        kind = int(model.joint_kind[i]) if i > 0 else FIXED
        if kind != FIXED:
            columns[j] = int(model.q_index[i])
            scale[j], offset[j] = float(model.scale[i]), float(model.offset[i])
        else:
            scale[j] = 0.0                  # a fixed joint reads nothing: value 0
        if kind == REVOLUTE:
            revolute[j] = 1.0
        elif kind == PRISMATIC:
            slide[j] = g[j, :, 2]
    simple = bool(np.all(scale == 1.0) and np.all(offset == 0.0))
    frame = g if tail is None else np.concatenate((g, np.asarray(tail, dtype=float).reshape(-1, 4, 4)))
    return LocalPlan(frozen_array(g[:, :, 0] + 1j * g[:, :, 1], complex), frozen_array(frame),
                     frozen_array(columns, int), None if simple else frozen_array(scale),
                     None if simple else frozen_array(offset),
                     None if bool(np.all(revolute == 1.0)) else frozen_array(revolute),
                     frozen_array(slide) if bool(np.any(slide)) else None)


def local_transforms(plan: LocalPlan, q: np.ndarray) -> np.ndarray:
    """(n + t, 4, 4) local transforms ``G_j · M(value_j)`` of one configuration (see the module docstring),
    then the plan's t constant rows: a copy of the plan's frames with columns 0–1 of the joints' rows
    overwritten in place by the complex product (no concatenation)."""
    if plan.in_order and len(q) == len(plan.columns):
        values = q                                              # the joints read q in order (a chain's dofs)
    else:
        values = q[plan.columns] if len(q) else np.zeros(len(plan.columns))   # no joints: nothing to read
    if plan.scale is not None:
        values = values * plan.scale + plan.offset
    angles = values if plan.revolute is None else values * plan.revolute
    local = plan.frame.copy()
    n = len(plan.g01)
    # columns 0 and 1 of each joint's row read as one complex column c0 + i c1, written in place
    np.multiply(plan.g01, np.exp(angles * -1j)[:, None], out=local.view(np.complex128)[:n, :, 0])
    if plan.slide is not None:
        local[:n, :, 3] += (values - angles)[:, None] * plan.slide      # prismatic: along the internal z
    return local


def fk_one(model: Model, q: np.ndarray) -> np.ndarray:
    """World poses (links, 4, 4) of every link for one configuration: `local_transforms`, one 4×4 product per
    link down the tree in internal frames, then every link frame at once."""
    plan, rounds, to_link = derived(model, "one", lambda: one_plan(model))
    frames = local_transforms(plan, np.asarray(q, dtype=float))
    frames[0] = np.eye(4)
    for links, ancestors in rounds:          # pointer jumping: ⌈log₂ depth⌉ batched products
        frames[links] = frames[ancestors] @ frames[links]
    return frames @ to_link


def derived(model: Model, key, make):
    """A constant derived from `model`, made once by `make()` and kept in the model's own cache."""
    cache = model._derived
    if key not in cache:
        cache[key] = make()
    return cache[key]


def chain_of(model: Model, link: int) -> "Chain":
    """The `Chain` of a link of `model` (made once per model and link)."""
    return derived(model, ("chain", link), lambda: Chain(model, link))


def one_plan(model: Model) -> tuple[LocalPlan, tuple, np.ndarray]:
    """`fk_one`'s constants: every link's local plan; the rounds of pointer jumping — in each, the links
    whose frame is still partial and the ancestor whose partial frame goes in front (after round r a frame
    holds the product over 2^(r+1) generations) —; and diag(Q_iᵀ, 1) per link (internal → link frame)."""
    n = len(model.links)
    before = np.array([_axis_frame(model, int(model.parent[i])) if i > 0 else np.eye(3) for i in range(n)])
    to_link = np.tile(np.eye(4), (n, 1, 1))
    for i in range(n):
        to_link[i, :3, :3] = _axis_frame(model, i).T
    pointer = np.array(model.parent, dtype=int)
    pointer[0] = -1
    rounds = []
    while (pointer > 0).any():               # the root (0) holds the identity: nothing to put in front of it
        links = np.flatnonzero(pointer > 0)
        rounds.append((frozen_array(links, int), frozen_array(pointer[links], int)))
        pointer = np.where(pointer > 0, pointer[np.maximum(pointer, 0)], pointer)
    return (local_plan(model, range(n), np.asarray(model.origin), before), tuple(rounds), frozen_array(to_link))


class Chain:
    """The movable joints that carry `link`, precomputed for one configuration at a time.

    ``pose(q)`` is the link's world pose, ``pose_jacobian(q)`` the pose and its world-aligned Jacobian
    (6, dof) at the link's origin (or at `point`, in the link's frame) — the same as
    ``fk(model, q)[link]`` and ``jacobian(model, q, link, point)``, to rounding. Fixed joints are folded
    into the neighbouring constants, so the cost grows with the movable joints only.

        >>> import grammars
        >>> from kinematics.urdf import load_urdf
        >>> arm = load_urdf(grammars.path("robots", "lwa3.urdf"))
        >>> chain = Chain(arm, "tcp")
        >>> pose, jac = chain.pose_jacobian(arm.zero())
        >>> jac.shape, len(chain.joints)
        ((6, 8), 7)
    """

    def __init__(self, model: Model, link: str | int, point=None):
        self.model = model
        self.link = model.link_index(link)
        path = list(reversed(model.ancestors(self.link)))[1:]     # the joints from the root down
        self.joints = tuple(i for i in path if model.joint_kind[i] != FIXED)
        # each movable joint's placement with the fixed joints before it folded in; the tip: the fixed joints
        # after the last movable one, then the link frame (or the point) in the last internal frame
        placements, pending = [], np.eye(4)
        for i in path:
            if model.joint_kind[i] == FIXED:
                pending = pending @ model.origin[i]
            else:
                placements.append(pending @ model.origin[i])
                pending = np.eye(4)
        if point is not None:
            pending[:3, 3] += pending[:3, :3] @ np.asarray(point, dtype=float)
        before = [np.eye(3)] + [_axis_frame(model, i) for i in self.joints[:-1]]
        last = _axis_frame(model, self.joints[-1]) if self.joints else np.eye(3)
        tip = pending.copy()
        tip[:3, :3] = last.T @ pending[:3, :3]
        tip[:3, 3] = last.T @ pending[:3, 3]
        # the tip is the scan's last row: its prefix product is the point's pose
        self._plan = local_plan(model, self.joints, np.array(placements).reshape(-1, 4, 4),
                                np.array(before).reshape(-1, 3, 3), tail=tip[None])
        kinds = [int(model.joint_kind[i]) for i in self.joints]
        self._gather = frozen_array(_jacobian_gather(kinds), int)
        # joint columns → dof columns, times each joint's scale (a mimic joint adds to the one it follows)
        fold = np.zeros((model.dof, len(self.joints)))
        for j, i in enumerate(self.joints):
            fold[int(model.q_index[i]), j] += float(model.scale[i])
        self._fold_t = frozen_array(fold.T)
        # the same chain read from the values of `dofs` alone (what inverse kinematics iterates on)
        self.dofs = model.chain_dofs(self.link)
        where = {int(d): j for j, d in enumerate(self.dofs)}
        columns = [where.get(int(c), 0) for c in self._plan.columns]
        self._plan_dofs = self._plan._replace(columns=frozen_array(columns, int),
                                              in_order=columns == list(range(len(columns))))
        fold_dofs = fold[self.dofs]
        self._fold_dofs_t = (None if np.array_equal(fold_dofs, np.eye(len(self.joints)))
                             else frozen_array(fold_dofs.T))

    def _frames(self, q: np.ndarray, plan: LocalPlan | None = None) -> np.ndarray:
        """The internal frames (m + 1, 4, 4) of the chain's joints (after their motion), root side first, then
        the point's pose: the prefix products of the local transforms by a Hillis–Steele scan, ⌈log₂ (m + 1)⌉
        batched products."""
        frames = local_transforms(plan or self._plan, np.asarray(q, dtype=float))
        shift, size = 1, len(frames)
        while shift < size:       # (a fresh product then a copy costs less than matmul's buffered overlap)
            frames[shift:] = frames[:-shift] @ frames[shift:]
            shift *= 2
        return frames

    def pose(self, q: np.ndarray) -> np.ndarray:
        """World pose (4, 4) of the chain's link (or point)."""
        return self._frames(q)[-1]

    def pose_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World pose (4, 4) and world-aligned Jacobian (6, dof) ``[v; ω] = J q̇`` of the chain's point."""
        frames = self._frames(q)
        return frames[-1], self._columns(frames) @ self._fold_t

    def pose_jacobian_dofs(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """`pose_jacobian` from the values of `dofs` alone (the coordinates that move the link), with the
        Jacobian's columns for those coordinates only: (6, len(dofs))."""
        frames = self._frames(values, self._plan_dofs)
        columns = self._columns(frames)
        return frames[-1], (columns if self._fold_dofs_t is None else columns @ self._fold_dofs_t)

    def _columns(self, frames: np.ndarray) -> np.ndarray:
        """The (6, m) Jacobian columns of the chain's joints, from their frames and the point's pose: one
        gather (`_jacobian_gather`), then ``z_j × (p − p_j)`` as two products of permuted components."""
        picked = frames.take(self._gather)                       # (24, m); rows 0–2 are filled below
        lever = np.subtract(picked[12:18], picked[18:])          # (p − p_j) permuted two ways
        np.multiply(picked[6:12], lever, out=lever)              # z_j ⊙ (p − p_j), both permutations
        np.subtract(lever[:3], lever[3:], out=picked[:3])        # z_j × (p − p_j)
        return picked[:6]


def _jacobian_gather(kinds: list[int]) -> np.ndarray:
    """Flat indices into the stacked frames (m + 1, 4, 4) of a chain whose joints have `kinds`, arranged as
    (24, m): per joint, rows 0–2 a placeholder (the linear part, computed), 3–5 the axis z_j, 6–8 and 9–11 z_j
    permuted by `_CROSS_A` and `_CROSS_B`, 12–14 and 15–17 the point p permuted by `_CROSS_B` and `_CROSS_A`,
    18–20 and 21–23 the joint's position p_j permuted the same way — so that
    ``(z ⊙ (p − p_j))[A-part] − (…)[B-part] = z_j × (p − p_j)``. A prismatic joint's column is ``[z_j; 0]``:
    its rows read the frames' constant entries instead (row 3 of a homogeneous frame is 0 0 0 1), so that the
    same arithmetic gives ``z_j · 1 − 0``.

        >>> _jacobian_gather([REVOLUTE])[:, 0].tolist()[3:9]
        [2, 6, 10, 6, 10, 2]
    """
    m = len(kinds)
    zero, one = 12, 15                                # flat entries (3, 0) and (3, 3) of a 4×4
    axis = lambda order: [4 * r + 2 for r in order]            # noqa: E731 — column 2 of a frame, rows `order`
    position = lambda order: [4 * r + 3 for r in order]        # noqa: E731 — column 3
    out = np.zeros((24, m), dtype=int)
    for j, kind in enumerate(kinds):
        base, tip = 16 * j, 16 * m - 16 * j              # the joint's frame; the point's, relative to it
        if kind == PRISMATIC:
            column = [zero] * 6 + axis((0, 1, 2)) + [zero] * 3 + [one] * 3 + [zero] * 9
        else:
            column = ([zero] * 3 + axis((0, 1, 2)) + axis(_CROSS_A) + axis(_CROSS_B)
                      + [tip + v for v in position(_CROSS_B)] + [tip + v for v in position(_CROSS_A)]
                      + position(_CROSS_B) + position(_CROSS_A))
        out[:, j] = base + np.asarray(column)
    return out
