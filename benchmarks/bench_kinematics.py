"""kinematics next to Pinocchio on the Panda of example-robot-data (both from the `bench` extra).

Measures, on the same URDF and the same configurations:
- forward kinematics of every link for 1 configuration, and for 10,000 (ours batched, Pinocchio in a Python
  loop of `framesForwardKinematics`), with the largest difference of any link pose;
- world-aligned frame Jacobians of the hand's TCP, 10,000 configurations, with the largest difference;
- IK on 300 random reachable targets (ours: `kinematics.solve_ik` one target at a time, and
  `kinematics.solve_ik_batch` all at once; Pinocchio: the same damped least squares law and restart policy
  written with Pinocchio's FK and Jacobians), success rate and time per solve;
- collision checks per second for a placement probe (a box) against 50 boxes on a table: our broad phase
  (`CollisionWorld.probe`, a DynamicAABBTree) and a naive loop of 50 narrow-phase checks.

Run: ``.venv/bin/python benchmarks/bench_kinematics.py`` (after ``pip install -e '.[bench]'``).
"""
from __future__ import annotations

import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from kinematics import CollisionWorld, Geometry, fk, fk_buffer, jacobian, load_urdf, solve_ik, solve_ik_batch
from kinematics.collision import fcl_geometry
from kinematics.ik import IK_GAINS, IK_MAX_ITERATIONS, IK_RESTARTS, IK_STALL, IK_STEP, _limited_step
from kinematics.scene import pose_from

N_BATCH = 10_000
N_IK = 300
N_OBJECTS = 50
N_PROBES = 2_000
TCP = "panda_hand_tcp"


def panda_urdf() -> Path:
    found = sorted(Path(sys.prefix).glob("lib/python*/site-packages/cmeel.prefix/share/example-robot-data/"
                                         "robots/panda_description/urdf/panda.urdf"))
    if not found:
        raise SystemExit("example-robot-data is not installed: pip install -e '.[bench]'")
    return found[0]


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


def pin_ik(pin, pmodel, pdata, fid, target, dofs_v, lo, hi, rng) -> tuple[bool, int]:
    """The same algorithm as `kinematics.solve_ik` (its DLS step with frozen limits, the same stall restarts)
    with Pinocchio's forward kinematics and Jacobians."""
    se3_target = pin.SE3(target[:3, :3], target[:3, 3])
    gains, no_twist = replace(IK_GAINS, q_rest=tuple(np.zeros(len(dofs_v)))), np.zeros(6)
    q = np.clip(np.zeros(pmodel.nq), pmodel.lowerPositionLimit, pmodel.upperPositionLimit)
    iterations = 0
    for attempt in range(IK_RESTARTS + 1):
        if attempt:
            q = rng.uniform(pmodel.lowerPositionLimit, pmodel.upperPositionLimit)
        best, stalled = np.inf, 0
        for _ in range(IK_MAX_ITERATIONS):
            pin.framesForwardKinematics(pmodel, pdata, q)
            current = pdata.oMf[fid]
            err = np.concatenate([se3_target.translation - current.translation,
                                  pin.log3(se3_target.rotation @ current.rotation.T)])
            ep, eo = np.linalg.norm(err[:3]), np.linalg.norm(err[3:])
            if ep < 1e-6 and eo < 1e-6:
                return True, iterations
            iterations += 1
            jac = pin.computeFrameJacobian(pmodel, pdata, q, fid, pin.LOCAL_WORLD_ALIGNED)[:, dofs_v]
            qa = q[dofs_v]
            step = _limited_step(jac, qa, lo, hi, err, no_twist, gains)     # our law, on Pinocchio's Jacobian
            norm = np.linalg.norm(step)
            if norm > IK_STEP:
                step *= IK_STEP / norm
            q[dofs_v] = np.clip(qa + step, lo, hi)
            if ep + eo < best - 1e-12:
                best, stalled = ep + eo, 0
            else:
                stalled += 1
                if stalled >= IK_STALL:
                    break
    return False, iterations


def main() -> int:
    import pinocchio as pin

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
    ours_1, pin_1 = best_of_pair(lambda: [fk(model, q1) for _ in range(reps)],
                                 lambda: [pin.framesForwardKinematics(pmodel, pdata, pq1) for _ in range(reps)], 5)
    ours_1, pin_1 = ours_1 / reps, pin_1 / reps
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
    rng_ours, rng_pin = np.random.default_rng(2), np.random.default_rng(2)
    t = time.perf_counter()
    results = [solve_ik(model, target, k_tcp, rng=rng_ours) for target in targets]
    ours_ik = (time.perf_counter() - t) / N_IK
    ours_ok = sum(r.success for r in results)
    dofs = model.chain_dofs(k_tcp)
    lo, hi = model.lower[dofs], model.upper[dofs]
    t = time.perf_counter()
    pin_results = [pin_ik(pin, pmodel, pdata, fid, target, arm_v, lo, hi, rng_pin) for target in targets]
    pin_ik_time = (time.perf_counter() - t) / N_IK
    pin_ok = sum(ok for ok, _ in pin_results)
    print(f"{'IK, 300 random reachable targets: solved':44s} {ours_ok / N_IK:12.1%} {pin_ok / N_IK:12.1%}")
    print(f"{'IK, time per solve (ms)':44s} {ours_ik * 1e3:12.1f} {pin_ik_time * 1e3:12.1f} "
          f"{ours_ik / pin_ik_time:8.2f}")
    t = time.perf_counter()
    batch = solve_ik_batch(model, targets, k_tcp, rng=np.random.default_rng(2))
    ours_batch = (time.perf_counter() - t) / N_IK
    print(f"{'IK batched (solve_ik_batch): solved':44s} {sum(r.success for r in batch) / N_IK:12.1%}")
    print(f"{'IK batched, time per target (ms)':44s} {ours_batch * 1e3:12.2f} {pin_ik_time * 1e3:12.1f} "
          f"{ours_batch / pin_ik_time:8.2f}")
    print(f"{'IK, mean iterations':44s} {np.mean([r.iterations for r in results]):12.1f} "
          f"{np.mean([n for _, n in pin_results]):12.1f}")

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
