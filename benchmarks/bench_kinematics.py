"""kinematics next to Pinocchio on example-robot-data (both from the `bench` extra): every arm, then the Panda.

Part 1, every arm of example-robot-data that both load (`arms`: a URDF whose longest root-to-leaf chain has at
least `MIN_ARM_DOF` coordinates; that leaf is the tip), on the same random reachable targets (FK of random
configurations 0.05 rad inside the limits): single-target IK with `kinematics.solve_ik` and the same
algorithm on Pinocchio (`pin_ik`: Pinocchio's FK, frame Jacobian and log3, our `dls_step`, the same
tolerances, iteration caps, stall rule and restart configurations), solve rate and time per solve; and FK +
Jacobian of the tip for one configuration (`Chain.pose_jacobian` against ``computeJointJacobians`` +
``updateFramePlacements`` + ``getFrameJacobian``), CPU µs per call. Part 2, on the Panda:
- forward kinematics of every link for 1 configuration, and for 10,000 (ours batched, Pinocchio in a Python
  loop of `framesForwardKinematics`), with the largest difference of any link pose;
- world-aligned frame Jacobians of the hand's TCP, 10,000 configurations, with the largest difference;
- IK on 300 random reachable targets (ours: `kinematics.solve_ik` one target at a time, and
  `kinematics.solve_ik_batch` all at once; Pinocchio: the same damped least squares law and restart policy
  written with Pinocchio's FK and Jacobians), success rate and time per solve;
- collision checks per second for a placement probe (a box) against 50 boxes on a table: our broad phase
  (`CollisionWorld.probe`, a DynamicAABBTree) and a naive loop of 50 narrow-phase checks.

Run: ``.venv/bin/python benchmarks/bench_kinematics.py [N_TARGETS]`` (after ``pip install -e '.[bench]'``).
Times are CPU time of this process (`time.process_time`), best of alternating rounds, so that a shared
machine's load inflates both columns alike.
"""
from __future__ import annotations

import math
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from kinematics import (Chain, CollisionWorld, dls_step, fk, fk_buffer, Geometry, jacobian, load_urdf, solve_ik,
                        solve_ik_batch)
from kinematics.collision import fcl_geometry
from kinematics.ik import IK_ERROR_DAMPING, IK_GAINS, IK_MAX_ITERATIONS, IK_RESTARTS, IK_STALL, IK_STEP
from kinematics.scene import pose_from

N_BATCH = 10_000
N_IK = 300
N_OBJECTS = 50
N_PROBES = 2_000
TCP = "panda_hand_tcp"
MIN_ARM_DOF = 6
"""A chain with fewer coordinates (a leg, a finger, a pendulum) is not counted as an arm."""


def robots_dir() -> Path:
    found = sorted(Path(sys.prefix).glob("lib/python*/site-packages/cmeel.prefix/share/example-robot-data/robots"))
    if not found:
        raise SystemExit("example-robot-data is not installed: pip install -e '.[bench]'")
    return found[0]


def panda_urdf() -> Path:
    return robots_dir() / "panda_description" / "urdf" / "panda.urdf"


def cpu(fn, n: int) -> float:
    """CPU seconds per call of `fn`, over `n` calls."""
    t = time.process_time()
    for _ in range(n):
        fn()
    return (time.process_time() - t) / n


def best_of(fn, repeat: int = 3) -> float:
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def best_of_pair(ours, theirs, rounds: int = 9) -> tuple[float, float]:
    """Best times of two functions measured in alternation, so that both see the same machine load."""
    a = b = np.inf
    for _ in range(rounds):
        a = min(a, best_of(ours, 1))
        b = min(b, best_of(theirs, 1))
    return a, b


def to_pin(model, pmodel, q: np.ndarray) -> np.ndarray:
    """Our configuration (mimic joints folded) → Pinocchio's (every joint independent)."""
    out = np.zeros(pmodel.nq)
    by_name = {j.name: i for i, j in enumerate(model.joints) if j is not None}
    for jid in range(1, pmodel.njoints):
        i = by_name[pmodel.names[jid]]
        out[pmodel.joints[jid].idx_q] = model.scale[i] * q[model.q_index[i]] + model.offset[i]
    return out


class PinArm:
    """Pinocchio's model of the same URDF, and the map from our coordinates of a chain to its q."""

    def __init__(self, pin, path: Path, model, tip: int):
        self.pin = pin
        self.pmodel = pin.buildModelFromUrdf(str(path))
        self.pdata = self.pmodel.createData()
        self.fid = self.pmodel.getFrameId(model.links[tip])
        self.dofs = model.chain_dofs(tip)
        by_name = {model.dof_names[d]: d for d in self.dofs}
        self.idx_v = np.array([self.pmodel.joints[self.pmodel.getJointId(model.dof_names[d])].idx_v
                               for d in self.dofs])
        self.idx_q = np.array([self.pmodel.joints[self.pmodel.getJointId(model.dof_names[d])].idx_q
                               for d in self.dofs])
        self.unbounded = np.array([self.pmodel.joints[self.pmodel.getJointId(model.dof_names[d])].nq == 2
                                   for d in self.dofs])
        assert len(by_name) == len(self.dofs)
        self.base = to_pin(model, self.pmodel, model.zero())

    def q_of(self, qa: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Pinocchio's q for our chain coordinates `qa` (continuous joints as cos, sin)."""
        if self.unbounded.any():
            bounded = ~self.unbounded
            out[self.idx_q[bounded]] = qa[bounded]
            out[self.idx_q[self.unbounded]] = np.cos(qa[self.unbounded])
            out[self.idx_q[self.unbounded] + 1] = np.sin(qa[self.unbounded])
        else:
            out[self.idx_q] = qa
        return out

    def pose_jacobian(self, q_pin: np.ndarray) -> tuple:
        pin = self.pin
        pin.computeJointJacobians(self.pmodel, self.pdata, q_pin)
        pin.updateFramePlacements(self.pmodel, self.pdata)
        return (self.pdata.oMf[self.fid],
                pin.getFrameJacobian(self.pmodel, self.pdata, self.fid, pin.LOCAL_WORLD_ALIGNED))


def pin_ik(arm: PinArm, model, target: np.ndarray, rng) -> tuple[bool, int]:
    """`kinematics.solve_ik`'s loop on Pinocchio: its FK, frame Jacobian (LOCAL_WORLD_ALIGNED) and log3 in
    place of ours; the rest line for line the same — our `dls_step` (the same law, error-scaled damping and
    limit freezing), step cap, stall rule, best-so-far bookkeeping, tolerances and the same random restart
    configurations (drawn from `rng` as `solve_ik` draws them)."""
    pin = arm.pin
    rot_t = np.ascontiguousarray(target[:3, :3])
    gx, gy, gz = target[:3, 3].tolist()
    lo, hi = model.lower[arm.dofs], model.upper[arm.dofs]
    q_pin = arm.base.copy()
    best, q_best = math.inf, None
    iterations = 0
    for attempt in range(IK_RESTARTS + 1):
        qa = model.zero()[arm.dofs] if attempt == 0 else model.random_configurations(1, rng)[0][arm.dofs]
        attempt_best, stalled = math.inf, 0
        for _ in range(IK_MAX_ITERATIONS):
            current, jac = arm.pose_jacobian(arm.q_of(qa, q_pin))
            px, py, pz = current.translation.tolist()
            ex, ey, ez = gx - px, gy - py, gz - pz
            rx, ry, rz = pin.log3(rot_t @ current.rotation.T).tolist()
            err = np.array((ex, ey, ez, rx, ry, rz))
            ep, eo = math.sqrt(ex * ex + ey * ey + ez * ez), math.sqrt(rx * rx + ry * ry + rz * rz)
            if ep + eo < best:
                best, q_best = ep + eo, qa.copy()
            if ep < 1e-6 and eo < 1e-6:
                return True, iterations
            iterations += 1
            step = dls_step(jac[:, arm.idx_v], qa, lo, hi, err,
                            IK_GAINS.damping + IK_ERROR_DAMPING * (ep * ep + eo * eo))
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
    return False, iterations


def arms(root: Path) -> list[tuple[Path, object, int]]:
    """Every URDF of example-robot-data our loader reads whose longest chain has ≥ MIN_ARM_DOF coordinates:
    (path, model, tip link index)."""
    out = []
    for path in sorted(root.rglob("*.urdf")):
        try:
            model = load_urdf(path, load_meshes=False)
        except Exception as exc:  # noqa: BLE001 — reported and skipped
            print(f"  (not loaded: {path.relative_to(root)}: {str(exc).splitlines()[0][-120:]})")
            continue
        leaves = [i for i in range(len(model.links)) if i not in set(model.parent.tolist())]
        if not leaves:
            continue
        tip = max(leaves, key=lambda i: (len(model.chain_dofs(i)), -i))
        if len(model.chain_dofs(tip)) >= MIN_ARM_DOF:
            out.append((path, model, tip))
    return out


def every_arm(pin, n_targets: int) -> None:
    """Part 1 (see the module docstring): one row per arm."""
    root = robots_dir()
    print(f"{'arm (example-robot-data)':44s} {'dof':>3s} {'solved ours':>11s} {'Pinocchio':>9s} "
          f"{'ms/solve ours':>13s} {'Pinocchio':>9s} {'ratio':>5s} {'iter ours':>9s} {'Pin':>5s} "
          f"{'FK+J µs ours':>12s} {'Pinocchio':>9s}")
    worst_rate, ratios = 1.0, []
    for path, model, tip in arms(root):
        try:
            arm = PinArm(pin, path, model, tip)
        except Exception as exc:  # noqa: BLE001 — a URDF Pinocchio reads differently is reported, not compared
            print(f"  (Pinocchio differs on {path.relative_to(root)}: {type(exc).__name__})")
            continue
        targets = fk(model, model.random_configurations(n_targets, np.random.default_rng(1), margin=0.05))[:, tip]
        ours_t = pin_t = 0.0
        ours, theirs = [], []
        rng_ours, rng_pin = np.random.default_rng(2), np.random.default_rng(2)
        for target in targets:                     # alternate target by target: both see the same load
            t = time.process_time()
            ours.append(solve_ik(model, target, tip, rng=rng_ours))
            ours_t += time.process_time() - t
            t = time.process_time()
            theirs.append(pin_ik(arm, model, target, rng_pin))
            pin_t += time.process_time() - t
        chain = Chain(model, tip)
        q1 = model.random_configurations(1, np.random.default_rng(3))[0]
        q_pin = to_pin(model, arm.pmodel, q1)
        fkj_ours = fkj_pin = np.inf
        for _ in range(5):
            fkj_ours = min(fkj_ours, cpu(lambda: chain.pose_jacobian(q1), 400))
            fkj_pin = min(fkj_pin, cpu(lambda: arm.pose_jacobian(q_pin), 400))
        ok_ours, ok_pin = sum(r.success for r in ours), sum(ok for ok, _ in theirs)
        ratio = ours_t / pin_t
        ratios.append(ratio)
        worst_rate = min(worst_rate, ok_ours / n_targets)
        name = str(path.relative_to(root)).replace("_description", "")
        print(f"{name[:44]:44s} {len(arm.dofs):3d} {ok_ours / n_targets:11.1%} {ok_pin / n_targets:9.1%} "
              f"{ours_t / n_targets * 1e3:13.2f} {pin_t / n_targets * 1e3:9.2f} {ratio:5.2f} "
              f"{np.mean([r.iterations for r in ours]):9.1f} {np.mean([n for _, n in theirs]):5.1f} "
              f"{fkj_ours * 1e6:12.1f} {fkj_pin * 1e6:9.1f}")
    print(f"{len(ratios)} arms; time per solve ours / Pinocchio: median {np.median(ratios):.2f}, worst "
          f"{max(ratios):.2f}; lowest solve rate (ours) {worst_rate:.1%}")


def main() -> int:
    import pinocchio as pin

    n_targets = int(sys.argv[1]) if len(sys.argv) > 1 else N_IK
    print(f"Python {sys.version.split()[0]}, numpy {np.__version__}, pinocchio {pin.__version__}; "
          f"{n_targets} targets per arm\n")
    every_arm(pin, n_targets)
    print()
    path = panda_urdf()
    model = load_urdf(path, load_meshes=False)
    pmodel = pin.buildModelFromUrdf(str(path))
    pdata = pmodel.createData()
    rng = np.random.default_rng(0)
    qs = model.random_configurations(N_BATCH, rng)
    pqs = np.array([to_pin(model, pmodel, q) for q in qs])
    frames = [(i, pmodel.getFrameId(name)) for i, name in enumerate(model.links) if pmodel.existFrame(name)]
    print(f"Panda ({path.name}): {len(model.links)} links, {model.dof} dof (ours, mimic folded), "
          f"nq = {pmodel.nq} (Pinocchio); Python {sys.version.split()[0]}, numpy {np.__version__}, "
          f"pinocchio {pin.__version__}")

    # ---------------------------------------------------------------------------------------- FK
    q1, pq1 = qs[0], pqs[0]
    reps = 2000
    ours_1 = min(cpu(lambda: fk(model, q1), reps) for _ in range(5))
    pin_1 = min(cpu(lambda: pin.framesForwardKinematics(pmodel, pdata, pq1), reps) for _ in range(5))
    buffer = fk_buffer(model, N_BATCH)
    pin_loop = lambda: [pin.framesForwardKinematics(pmodel, pdata, q) for q in pqs]  # noqa: E731
    ours_n, pin_n = best_of_pair(lambda: fk(model, qs), pin_loop)
    ours_buf, _ = best_of_pair(lambda: fk(model, qs, out=buffer), pin_loop, 5)
    poses = fk(model, qs)
    worst = 0.0
    for k in range(0, N_BATCH, 10):
        pin.framesForwardKinematics(pmodel, pdata, pqs[k])
        for i, fid in frames:
            worst = max(worst, float(np.abs(pdata.oMf[fid].homogeneous - poses[k, i]).max()))
    print(f"\n{'measure':44s} {'ours':>12s} {'Pinocchio':>12s} {'ratio':>8s}")
    print(f"{'FK, 1 configuration (µs)':44s} {ours_1 * 1e6:12.1f} {pin_1 * 1e6:12.1f} {ours_1 / pin_1:8.1f}")
    print(f"{'FK, 10,000 configurations (ms)':44s} {ours_n * 1e3:12.1f} {pin_n * 1e3:12.1f} "
          f"{ours_n / pin_n:8.2f}")
    print(f"{'FK, 10,000 into a reused fk_buffer (ms)':44s} {ours_buf * 1e3:12.1f} {pin_n * 1e3:12.1f} "
          f"{ours_buf / pin_n:8.2f}")
    print(f"{'FK agreement, max |Δ| over all link poses':44s} {worst:12.1e}")

    # ---------------------------------------------------------------------------------------- Jacobians
    k_tcp = model.link_index(TCP)
    fid = pmodel.getFrameId(TCP)
    ours_j, pin_j = best_of_pair(lambda: jacobian(model, qs, k_tcp),
                                 lambda: [pin.computeFrameJacobian(pmodel, pdata, q, fid, pin.LOCAL_WORLD_ALIGNED)
                                          for q in pqs], 5)
    jacs = jacobian(model, qs, k_tcp)
    arm_v = [pmodel.joints[pmodel.getJointId(n)].idx_v for n in model.dof_names[:7]]
    worst_j = max(float(np.abs(pin.computeFrameJacobian(pmodel, pdata, pqs[k], fid, pin.LOCAL_WORLD_ALIGNED)
                               [:, arm_v] - jacs[k][:, :7]).max()) for k in range(0, N_BATCH, 10))
    print(f"{'TCP Jacobian, 10,000 configurations (ms)':44s} {ours_j * 1e3:12.1f} {pin_j * 1e3:12.1f} "
          f"{ours_j / pin_j:8.2f}")
    print(f"{'Jacobian agreement, max |Δ|':44s} {worst_j:12.1e}")

    # ---------------------------------------------------------------------------------------- IK
    targets = fk(model, model.random_configurations(N_IK, np.random.default_rng(1), margin=0.05))[:, k_tcp]
    arm = PinArm(pin, path, model, k_tcp)
    rng_ours, rng_pin = np.random.default_rng(2), np.random.default_rng(2)
    t = time.process_time()
    results = [solve_ik(model, target, k_tcp, rng=rng_ours) for target in targets]
    ours_ik = (time.process_time() - t) / N_IK
    t = time.process_time()
    pin_results = [pin_ik(arm, model, target, rng_pin) for target in targets]
    pin_ik_time = (time.process_time() - t) / N_IK
    t = time.process_time()
    batch = solve_ik_batch(model, targets, k_tcp, rng=np.random.default_rng(2))
    ours_batch = (time.process_time() - t) / N_IK
    print(f"{'IK, 300 targets one at a time (ms/solve)':44s} {ours_ik * 1e3:12.2f} {pin_ik_time * 1e3:12.2f} "
          f"{ours_ik / pin_ik_time:8.2f}   (solved {sum(r.success for r in results)}, "
          f"{sum(ok for ok, _ in pin_results)})")
    print(f"{'IK batched (solve_ik_batch), ms/target':44s} {ours_batch * 1e3:12.2f} {pin_ik_time * 1e3:12.2f} "
          f"{ours_batch / pin_ik_time:8.2f}   (solved {sum(r.success for r in batch)})")
    chain = Chain(model, k_tcp)
    q1 = qs[1]
    fkj = min(cpu(lambda: chain.pose_jacobian(q1), 1000) for _ in range(5))
    fkj_all = min(cpu(lambda: jacobian(model, q1, k_tcp, poses=fk(model, q1)), 1000) for _ in range(5))
    fkj_pin = min(cpu(lambda: arm.pose_jacobian(pqs[1]), 1000) for _ in range(5))
    print(f"{'FK + TCP Jacobian, 1 configuration (µs)':44s} {fkj * 1e6:12.1f} {fkj_pin * 1e6:12.1f} "
          f"{fkj / fkj_pin:8.1f}   (Chain.pose_jacobian)")
    print(f"{'fk (all links) + jacobian, 1 configuration (µs)':44s} {fkj_all * 1e6:12.1f} {fkj_pin * 1e6:12.1f} "
          f"{fkj_all / fkj_pin:8.1f}")

    # ---------------------------------------------------------------------------------------- collisions
    import fcl

    with tempfile.TemporaryDirectory() as tmp:
        empty = Path(tmp) / "empty.urdf"
        empty.write_text('<robot name="empty"><link name="root"/></robot>')
        bare = load_urdf(empty)
    crng = np.random.default_rng(3)
    objects = {f"box{i}": (Geometry("box", np.eye(4), tuple(crng.uniform(0.03, 0.08, 3))),
                           pose_from([*crng.uniform([-0.6, -0.6], [0.6, 0.6]), 0.04], [0, 0, crng.uniform(-3, 3)]))
               for i in range(N_OBJECTS)}
    world = CollisionWorld(bare, objects)
    probe = Geometry("box", np.eye(4), (0.05, 0.05, 0.05))
    probes = [pose_from([*crng.uniform([-0.6, -0.6], [0.6, 0.6]), 0.04]) for _ in range(N_PROBES)]
    t = time.perf_counter()
    hits = [world.probe(probe, p) for p in probes]
    ours_c = N_PROBES / (time.perf_counter() - t)
    shape = fcl_geometry(probe)
    others = [fcl.CollisionObject(fcl_geometry(g), fcl.Transform(p[:3, :3], p[:3, 3])) for g, p in objects.values()]
    request = fcl.CollisionRequest()
    t = time.perf_counter()
    naive = []
    for p in probes:
        obj = fcl.CollisionObject(shape, fcl.Transform(p[:3, :3], p[:3, 3]))
        naive.append(sum(fcl.collide(obj, o, request, fcl.CollisionResult()) for o in others))
    naive_c = N_PROBES / (time.perf_counter() - t)
    agree = all(len(h) == n for h, n in zip(hits, naive))
    print(f"{'placement probe vs 50 objects (checks/s)':44s} {ours_c:12.0f} {naive_c:12.0f} "
          f"{ours_c / naive_c:8.2f}   (right column: naive loop of 50 fcl.collide; same answers: {agree})")
    print(f"{'  probes that hit something':44s} {sum(bool(h) for h in hits):12d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
