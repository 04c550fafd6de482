"""Inverse kinematics as a service, built on the control law of Eq. (2) with a constant reference.

Each iteration is one step of ``q̇ = J† K_x (x_r − x) − (I − J⁺J) K_q (q − q_rest)`` with unit period,
clipped into the joint limits; a run that stalls starts again from a random configuration inside the limits.
The null-space term pulls toward `q_rest` — the zero pose when the gains do not name one and the limits
contain it, otherwise the middle of the limits.

`solve_ik` solves one target; `solve_ik_batch` runs the same algorithm for many targets with every attempt
in one batch: each target runs `seeds` attempts side by side (the first from `q0`, the others from random
configurations inside the limits); one iteration advances every live attempt of every target with one
batched `fk`, one batched `jacobian` and one batched damped least-squares solve (Eq. 1 with the law of Eq. 2
at a constant reference, K_x = I, no null-space term). A coordinate on a limit that the step would push past
it is frozen (its Jacobian column masked), as in `solve_ik`. An attempt that stalls for `IK_STALL`
iterations or reaches `max_iterations` is replaced by a new random one while the target has attempts left
(``restarts + 1`` in all); a target is done at its first attempt within tolerance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from kinematics.chain import chain_of
from kinematics.control import Gains, control_law, pose_error, rotation_log
from kinematics.forward import fk, jacobian
from kinematics.model import Model

IK_MAX_ITERATIONS = 100
"""Iterations per attempt; DLS converges in well under 30 from a reasonable start, so a longer run is stuck."""

IK_RESTARTS = 30
"""Attempts from random configurations after the first; each costs at most `IK_MAX_ITERATIONS`."""

IK_STEP = 0.5
"""Largest joint-space step (rad or m, Euclidean norm) of one iteration: keeps far-off targets stable."""

IK_STALL = 8
"""Iterations without progress after which an attempt is abandoned for a restart."""

IK_GAINS = Gains(k_x=1.0, k_q=0.0, damping=1e-9)
"""A unit task gain makes each iteration a (damped) Gauss-Newton step; the damping λ of Eq. (1) is this small
bias plus `IK_ERROR_DAMPING` times the squared error. No null-space pull by default: its
second-order leak into the task turns the quadratic convergence into a linear one at tight tolerances; pass
gains with ``k_q > 0`` to prefer solutions near `q_rest`."""

IK_ERROR_DAMPING = 0.01
"""Levenberg–Marquardt damping that follows the error (Sugihara's rule, λ = λ₀ + w‖e‖², with e in m and
rad): large far from the target, where a Gauss-Newton step overshoots, and vanishing near it, where the step
must be exact. Against a constant λ = 1e-6 it halves the iterations on the arms of example-robot-data and
solves the targets near singular wrists that a constant damping stalls on (docs/benchmarks.md)."""

IK_SEEDS = 4
"""Attempts per target running side by side: enough that most targets need no restart, few enough that the
batch does not carry many attempts of targets already solved."""

FREEZE_PASSES = 3
"""Rounds of freezing coordinates that a step pushes past their limits (each round re-solves the step)."""


@dataclass(frozen=True, eq=False)
class IkResult:
    """`success` when both residuals are below the tolerance; `iterations` counts every attempt's steps."""

    success: bool
    q: np.ndarray
    iterations: int
    attempts: int
    position_residual: float
    orientation_residual: float

    def to_json(self) -> dict:
        return {"success": self.success, "q": [float(v) for v in self.q], "iterations": self.iterations,
                "attempts": self.attempts, "position_residual": self.position_residual,
                "orientation_residual": self.orientation_residual}


def _limited_step(jac, q, lo, hi, error, twist, gains: Gains) -> np.ndarray:
    """One step of the law, with the coordinates that sit on a limit and would be pushed past it frozen
    (their Jacobian columns removed) — plain clipping stalls on the boundary."""
    step = control_law(jac, q, error, twist, gains)
    free = np.ones(len(q), dtype=bool)
    rest = np.asarray(gains.q_rest, dtype=float)
    for _ in range(len(q)):
        blocked = free & (((q <= lo + 1e-12) & (step < 0)) | ((q >= hi - 1e-12) & (step > 0)))
        if not blocked.any():
            return step
        free &= ~blocked
        step = np.zeros(len(q))
        if not free.any():
            return step
        step[free] = control_law(jac[:, free], q[free], error, twist, replace(gains, q_rest=tuple(rest[free])))
    return step


def _rest(model: Model, dofs: np.ndarray, gains: Gains) -> np.ndarray:
    if gains.q_rest is not None:
        return np.asarray(gains.q_rest, dtype=float)
    lo, hi = model.lower[dofs], model.upper[dofs]
    zero_inside = (lo <= 0) & (hi >= 0)
    finite = np.isfinite(lo) & np.isfinite(hi)
    middle = np.where(finite, 0.5 * (np.where(finite, lo, 0.0) + np.where(finite, hi, 0.0)), 0.0)
    return np.where(zero_inside, 0.0, middle)


def dls_step(jac: np.ndarray, q: np.ndarray, lo: np.ndarray, hi: np.ndarray, error: np.ndarray,
             damping: float) -> np.ndarray:
    """One damped least-squares step ``J_fᵀ (J_f J_fᵀ + λI)⁻¹ e`` (Eq. 1 with K_x = I and no null-space
    term) for the coordinates `q` of the (6, n) Jacobian, with every coordinate that sits on a limit and
    would be pushed past it frozen (its column of J zeroed, the step solved again) — plain clipping stalls on
    the boundary. What `solve_ik` runs each iteration (and the benchmark's Pinocchio loop, on its Jacobian).

        >>> import numpy as np
        >>> dls_step(np.eye(6), np.zeros(6), -np.ones(6), np.ones(6), np.ones(6), 0.0).round(6).tolist()
        [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    """
    eye = damping * np.eye(jac.shape[0])
    step = jac.T @ np.linalg.solve(jac @ jac.T + eye, error)
    at_lower, at_upper = q <= lo + 1e-12, q >= hi - 1e-12
    if not (at_lower.any() or at_upper.any()):
        return step
    free = np.ones(len(q), dtype=bool)
    for _ in range(len(q)):
        blocked = free & ((at_lower & (step < 0)) | (at_upper & (step > 0)))
        if not blocked.any():
            return step
        free &= ~blocked
        masked = jac * free
        step = masked.T @ np.linalg.solve(masked @ masked.T + eye, error)
    return step


def solve_ik(model: Model, target: np.ndarray, link: str | int, q0: np.ndarray | None = None, *,
             dofs: np.ndarray | None = None, rng: np.random.Generator | None = None,
             restarts: int = IK_RESTARTS, max_iterations: int = IK_MAX_ITERATIONS, tol: float = 1e-6,
             tol_rot: float = 1e-6, gains: Gains = IK_GAINS) -> IkResult:
    """A configuration placing `link` at the 4×4 `target`; coordinates outside `dofs` keep their q0 values.

    Each iteration costs one `kinematics.chain.Chain` pose and Jacobian, one orientation error and one
    `dls_step` on the coordinates that move the link; gains with a null-space pull (``k_q > 0``), a task
    gain other than 1, or `dofs` other than the link's chain take the general law of Eq. (2)
    (`kinematics.control.control_law`) on the full configuration instead. When no attempt reaches the
    tolerance the result carries the best configuration found and its residuals."""
    k = model.link_index(link)
    chain = chain_of(model, k)
    dofs = chain.dofs if dofs is None else np.asarray(dofs, dtype=int)
    rng = rng if rng is not None else np.random.default_rng(0)
    gains = replace(gains, q_rest=tuple(_rest(model, dofs, gains)))
    plain = (gains.k_q == 0 and bool(np.all(np.asarray(gains.k_x, dtype=float) == 1.0))
             and np.array_equal(dofs, chain.dofs))
    lo, hi = model.lower[dofs], model.upper[dofs]
    q = model.zero() if q0 is None else np.array(q0, dtype=float)
    target = np.asarray(target, dtype=float)
    goal_rot, goal_pos = target[:3, :3].ravel().tolist(), target[:3, 3].tolist()
    best = (math.inf, q[dofs].copy(), math.inf, math.inf)
    iterations = 0
    zero_twist = np.zeros(6)
    damping = gains.damping
    for attempt in range(restarts + 1):
        qa = q[dofs].copy() if attempt == 0 else model.random_configurations(1, rng)[0][dofs]
        attempt_best, stalled = math.inf, 0
        for _ in range(max_iterations):
            if plain:
                pose, jac = chain.pose_jacobian_dofs(qa)
            else:
                full = q.copy()
                full[dofs] = qa
                pose, jac = chain.pose_jacobian(full)
                jac = jac[:, dofs]
            error, ep, eo = _error(goal_pos, goal_rot, pose)
            if ep + eo < best[0]:
                best = (ep + eo, qa.copy(), ep, eo)
            if ep < tol and eo < tol_rot:
                return IkResult(True, _with(q, dofs, qa), iterations, attempt + 1, ep, eo)
            iterations += 1
            if plain:
                step = dls_step(jac, qa, lo, hi, error, damping + IK_ERROR_DAMPING * (ep * ep + eo * eo))
            else:
                step = _limited_step(jac, qa, lo, hi, error, zero_twist, gains)
            norm = math.sqrt(float(step @ step))
            if norm > IK_STEP:
                step *= IK_STEP / norm
            qa = np.minimum(np.maximum(qa + step, lo), hi)
            if ep + eo < attempt_best - 1e-12:
                attempt_best, stalled = ep + eo, 0
            else:
                stalled += 1
                if stalled >= IK_STALL:
                    break
    return IkResult(False, _with(q, dofs, best[1]), iterations, restarts + 1, best[2], best[3])


def _with(q: np.ndarray, dofs: np.ndarray, values: np.ndarray) -> np.ndarray:
    out = q.copy()
    out[dofs] = values
    return out


def _error(goal_pos: list, goal_rot: list, pose: np.ndarray) -> tuple[np.ndarray, float, float]:
    """``x_r − x`` (`kinematics.control.pose_error`) for one pose, with its position and orientation norms;
    `goal_pos` is the target's position (3 floats), `goal_rot` its rotation row by row (9 floats). In plain
    floats (one `tolist` of the pose, ``R_r Rᵀ`` as 27 products): numpy calls on 3×3 cost more than the
    arithmetic. Near π, where the antisymmetric part vanishes, `rotation_log` takes over."""
    (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz), _ = pose.tolist()
    g00, g01, g02, g10, g11, g12, g20, g21, g22 = goal_rot
    ex, ey, ez = goal_pos[0] - px, goal_pos[1] - py, goal_pos[2] - pz
    # a_ij = (R_r Rᵀ)_ij = row i of R_r · row j of R: the trace and the antisymmetric part
    a00 = g00 * r00 + g01 * r01 + g02 * r02
    a11 = g10 * r10 + g11 * r11 + g12 * r12
    a22 = g20 * r20 + g21 * r21 + g22 * r22
    a01, a10 = g00 * r10 + g01 * r11 + g02 * r12, g10 * r00 + g11 * r01 + g12 * r02
    a02, a20 = g00 * r20 + g01 * r21 + g02 * r22, g20 * r00 + g21 * r01 + g22 * r02
    a12, a21 = g10 * r20 + g11 * r21 + g12 * r22, g20 * r10 + g21 * r11 + g22 * r12
    cos = max(-1.0, min(1.0, (a00 + a11 + a22 - 1.0) / 2.0))
    angle = math.acos(cos)
    if angle < math.pi - 1e-3:
        scale = 0.5 if angle < 1e-7 else angle / (2.0 * math.sin(angle))
        rx, ry, rz = (a21 - a12) * scale, (a02 - a20) * scale, (a10 - a01) * scale
    else:
        rx, ry, rz = rotation_log(np.array(((a00, a01, a02), (a10, a11, a12), (a20, a21, a22)))).tolist()
    return (np.array((ex, ey, ez, rx, ry, rz)), math.sqrt(ex * ex + ey * ey + ez * ez),
            math.sqrt(rx * rx + ry * ry + rz * rz))


def _steps(jac: np.ndarray, error: np.ndarray, q: np.ndarray, lo: np.ndarray, hi: np.ndarray,
           damping: float) -> np.ndarray:
    """Batched DLS steps ``J_fᵀ (J_f J_fᵀ + λI)⁻¹ e`` with frozen columns of J masked to zero."""
    free = np.ones(q.shape, dtype=bool)
    eye = np.eye(jac.shape[1])
    step = np.zeros(q.shape)
    for _ in range(FREEZE_PASSES):
        masked = jac * free[:, None, :]
        gram = masked @ np.swapaxes(masked, 1, 2) + np.asarray(damping)[..., None, None] * eye
        step = np.einsum("bij,bi->bj", masked, np.linalg.solve(gram, error[..., None])[..., 0])
        blocked = free & (((q <= lo + 1e-12) & (step < 0)) | ((q >= hi - 1e-12) & (step > 0)))
        if not blocked.any():
            break
        free &= ~blocked
    return np.where(free, step, 0.0)


def solve_ik_batch(model: Model, targets: np.ndarray, link: str | int, q0: np.ndarray | None = None, *,
                   seeds: int = IK_SEEDS, rng: np.random.Generator | None = None,
                   restarts: int = IK_RESTARTS, max_iterations: int = IK_MAX_ITERATIONS, tol: float = 1e-6,
                   tol_rot: float = 1e-6, damping: float = IK_GAINS.damping) -> list[IkResult]:
    """One `IkResult` per 4×4 target of `targets` (M, 4, 4); coordinates outside `link`'s chain keep q0.

    `iterations` of a result counts the steps of all its attempts; `attempts` how many were started.
    """
    targets = np.asarray(targets, dtype=float).reshape(-1, 4, 4)
    m = len(targets)
    k = model.link_index(link)
    dofs = model.chain_dofs(k)
    lo, hi = model.lower[dofs], model.upper[dofs]
    rng = rng if rng is not None else np.random.default_rng(0)
    base = model.zero() if q0 is None else np.array(q0, dtype=float)
    seeds = max(1, min(seeds, restarts + 1))

    owner = np.repeat(np.arange(m), seeds)                 # target of each attempt row
    q = np.tile(base, (m * seeds, 1))
    fresh = np.arange(m * seeds) % seeds != 0
    q[np.ix_(fresh, dofs)] = model.random_configurations(int(fresh.sum()), rng)[:, dofs]
    steps_taken = np.zeros(m * seeds, dtype=int)           # in the current attempt
    best_attempt = np.full(m * seeds, np.inf)
    stalled = np.zeros(m * seeds, dtype=int)
    live = np.ones(m * seeds, dtype=bool)
    started = np.full(m, seeds)
    iterations = np.zeros(m, dtype=int)
    done = np.zeros(m, dtype=bool)
    best = [(np.inf, base.copy(), np.inf, np.inf)] * m
    results: list[IkResult | None] = [None] * m

    while live.any():
        rows = np.flatnonzero(live)
        poses = fk(model, q[rows])
        error = pose_error(poses[:, k], targets[owner[rows]])
        ep = np.linalg.norm(error[:, :3], axis=1)
        eo = np.linalg.norm(error[:, 3:], axis=1)
        for j, r in enumerate(rows):
            t = owner[r]
            if ep[j] + eo[j] < best[t][0]:
                best[t] = (ep[j] + eo[j], q[r].copy(), float(ep[j]), float(eo[j]))
        solved = (ep < tol) & (eo < tol_rot)
        for j in np.flatnonzero(solved):
            t = owner[rows[j]]
            if not done[t]:
                done[t] = True
                results[t] = IkResult(True, q[rows[j]].copy(), int(iterations[t]), int(started[t]),
                                      float(ep[j]), float(eo[j]))
        live[rows[done[owner[rows]]]] = False
        keep = ~done[owner[rows]]
        rows, error, ep, eo = rows[keep], error[keep], ep[keep], eo[keep]
        if len(rows) == 0:
            break
        np.add.at(iterations, owner[rows], 1)
        jac = jacobian(model, q[rows], k, poses=poses[keep])[:, :, dofs]
        step = _steps(jac, error, q[np.ix_(rows, dofs)], lo, hi, damping + IK_ERROR_DAMPING * (ep * ep + eo * eo))
        norm = np.linalg.norm(step, axis=1, keepdims=True)
        step *= np.minimum(1.0, IK_STEP / np.maximum(norm, 1e-300))
        q[np.ix_(rows, dofs)] = np.clip(q[np.ix_(rows, dofs)] + step, lo, hi)
        progress = ep + eo < best_attempt[rows] - 1e-12
        best_attempt[rows] = np.where(progress, ep + eo, best_attempt[rows])
        stalled[rows] = np.where(progress, 0, stalled[rows] + 1)
        steps_taken[rows] += 1
        over = rows[(stalled[rows] >= IK_STALL) | (steps_taken[rows] >= max_iterations)]
        for r in over:
            t = owner[r]
            if started[t] < restarts + 1:
                started[t] += 1
                q[r] = base
                q[r, dofs] = model.random_configurations(1, rng)[0][dofs]
                steps_taken[r], stalled[r], best_attempt[r] = 0, 0, np.inf
            else:
                live[r] = False
    for t in range(m):
        if results[t] is None:
            _, q_best, ep_best, eo_best = best[t]
            results[t] = IkResult(False, q_best, int(iterations[t]), int(started[t]), ep_best, eo_best)
    return results
