"""Seed 001, Section VI.A: Jacobians, the damped inverse (Eq. 1), the corrected law (Eq. 2), Fig. 12, IK."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

import grammars
from kinematics import (CartesianProfile, Gains, Trapezoid, control_law, dls_inverse, fk, jacobian, load_urdf,
                        nullspace_projector, orientation_error, pose_error, solve_ik, solve_ik_batch, track)

LWA3 = grammars.path("robots", "lwa3.urdf")


@pytest.fixture(scope="module")
def lwa3():
    return load_urdf(LWA3)


def finite_difference_jacobian(model, q, link, h=1e-6):
    """Central differences of the link pose: linear velocity of its origin, angular velocity from log(R+ R-ᵀ)."""
    k = model.link_index(link)
    cols = []
    for j in range(model.dof):
        dq = np.zeros(model.dof)
        dq[j] = h
        plus, minus = fk(model, q + dq)[k], fk(model, q - dq)[k]
        v = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
        w = Rotation.from_matrix(plus[:3, :3] @ minus[:3, :3].T).as_rotvec() / (2 * h)
        cols.append(np.concatenate([v, w]))
    return np.stack(cols, axis=1)


@pytest.mark.parametrize("link", ["tcp", "arm_4_link", "finger_right", "palm"])
def test_jacobian_matches_finite_differences(lwa3, link):
    rng = np.random.default_rng(11)
    qs = lwa3.random_configurations(8, rng)
    batch = jacobian(lwa3, qs, link)
    assert batch.shape == (8, 6, lwa3.dof)
    for q, jac in zip(qs, batch):
        np.testing.assert_allclose(jac, finite_difference_jacobian(lwa3, q, link), atol=1e-6)


def test_jacobian_of_a_point_and_of_mimic_finger(lwa3):
    q = lwa3.random_configurations(1, np.random.default_rng(5))[0]
    point = np.array([0.01, -0.02, 0.05])
    jac = jacobian(lwa3, q, "palm", point=point)
    h = 1e-6
    k = lwa3.link_index("palm")
    for j in range(lwa3.dof):
        dq = np.zeros(lwa3.dof)
        dq[j] = h
        p = lambda qq: (fk(lwa3, qq)[k] @ np.r_[point, 1.0])[:3]
        np.testing.assert_allclose(jac[:3, j], (p(q + dq) - p(q - dq)) / (2 * h), atol=1e-6)
    # the right finger moves along -y of the palm when the left finger's coordinate grows (mimic, ×1)
    jr = jacobian(lwa3, q, "finger_right")[:, lwa3.dof_index("finger_left_joint")]
    palm_y = fk(lwa3, q)[k][:3, 1]
    np.testing.assert_allclose(jr[:3], -palm_y, atol=1e-12)
    np.testing.assert_allclose(jr[3:], 0, atol=1e-15)


# small-integer entries: rank-deficient matrices occur often, ill-conditioned ones (where any pseudoinverse
# law holds only to cond(J) · rounding) do not
matrices = arrays(np.float64, st.tuples(st.integers(1, 6), st.integers(1, 8)), elements=st.integers(-3, 3))


@settings(max_examples=60, deadline=None)
@given(matrices, st.floats(1e-4, 10.0))
def test_eq1_damped_inverse_is_its_definition(jac, lam):
    m = jac.shape[0]
    expected = jac.T @ np.linalg.inv(jac @ jac.T + lam * np.eye(m))
    np.testing.assert_allclose(dls_inverse(jac, lam), expected, atol=1e-9, rtol=1e-7)
    # equivalently the minimiser of |J x − b|² + λ|x|²: (JᵀJ + λI)⁻¹ Jᵀ
    n = jac.shape[1]
    np.testing.assert_allclose(dls_inverse(jac, lam), np.linalg.solve(jac.T @ jac + lam * np.eye(n), jac.T),
                               atol=1e-8, rtol=1e-6)


@settings(max_examples=60, deadline=None)
@given(matrices)
def test_nullspace_projector_laws(jac):
    p = nullspace_projector(jac)
    np.testing.assert_allclose(jac @ p, 0, atol=1e-9)       # moves nothing the task sees
    np.testing.assert_allclose(p @ p, p, atol=1e-9)         # a projector
    np.testing.assert_allclose(p, p.T, atol=1e-9)           # orthogonal
    np.testing.assert_allclose(p, np.eye(jac.shape[1]) - np.linalg.pinv(jac) @ jac, atol=1e-12)


def test_damped_inverse_tends_to_pseudoinverse():
    jac = np.random.default_rng(0).normal(size=(6, 7))
    np.testing.assert_allclose(dls_inverse(jac, 1e-12), np.linalg.pinv(jac), atol=1e-8)
    np.testing.assert_allclose(dls_inverse(np.stack([jac, 2 * jac]), 0.1)[1], dls_inverse(2 * jac, 0.1))


def test_eq2_corrected_law_components(lwa3):
    q = lwa3.random_configurations(1, np.random.default_rng(2))[0][:7]
    full = np.r_[q, 0.02]
    jac = jacobian(lwa3, full, "tcp")[:, :7]
    err = np.array([0.01, -0.02, 0.005, 0.01, 0.0, -0.02])
    twist = np.array([0.1, 0.0, -0.05, 0.0, 0.2, 0.0])
    gains = Gains(k_x=(4, 4, 4, 2, 2, 2), k_q=0.7, damping=1e-3)
    qdot = control_law(jac, q, err, twist, gains)
    task = dls_inverse(jac, 1e-3) @ (twist + np.array([4, 4, 4, 2, 2, 2.0]) * err)
    null = -(np.eye(7) - np.linalg.pinv(jac) @ jac) @ (0.7 * q)
    np.testing.assert_allclose(qdot, task + null, atol=1e-12)
    # the null-space term is invisible to the task and pulls toward the zero pose
    np.testing.assert_allclose(jac @ null, 0, atol=1e-10)
    assert null @ q <= 0


def test_orientation_error_is_correct_near_pi():
    r = Rotation.from_rotvec([0, 0, 0.3]).as_matrix()
    for angle in (np.pi - 1e-3, np.pi - 1e-7, -(np.pi - 1e-3)):
        target = Rotation.from_rotvec([angle, 0, 0]).as_matrix() @ r
        e = orientation_error(r, target)
        np.testing.assert_allclose(Rotation.from_rotvec(e).as_matrix() @ r, target, atol=1e-9)
        assert abs(np.linalg.norm(e) - abs(angle)) < 1e-6
    # a difference of rotation vectors would claim a large error between two nearly equal orientations
    a = Rotation.from_rotvec([0, 0, np.pi - 1e-4]).as_matrix()
    b = Rotation.from_rotvec([0, 0, -(np.pi - 1e-4)]).as_matrix()
    assert np.linalg.norm(orientation_error(a, b)) < 1e-3


def test_pose_error_batched():
    poses = np.tile(np.eye(4), (3, 1, 1))
    refs = poses.copy()
    refs[:, :3, 3] = [[1, 0, 0], [0, 2, 0], [0, 0, 3]]
    e = pose_error(poses, refs)
    assert e.shape == (3, 6)
    np.testing.assert_allclose(e[:, :3], refs[:, :3, 3])


# --------------------------------------------------------------------------------------- Fig. 12


@pytest.mark.parametrize("distance,v,a", [(1.0, 0.5, 1.0), (0.3, 0.2, 0.4), (2.0, 1.0, 5.0)])
def test_fig12_trapezoid_stages_continuity_and_peak(distance, v, a):
    p = Trapezoid.plan(distance, v, a)
    assert not p.triangular
    assert p.t1 == pytest.approx(v / a) and p.tn - p.t2 == pytest.approx(p.t1)
    assert p.tn == pytest.approx(distance / v + v / a)
    eps = 1e-9
    assert list(p.stage([0, p.t1 - eps, p.t1, p.t2 - eps, p.t2, p.tn - eps, p.tn, p.tn + 1])) == [1, 1, 2, 2, 3, 3, 4, 4]
    for boundary in (p.t1, p.t2, p.tn):  # position and velocity continuous across every stage boundary
        (s0, s1), (v0, v1) = p.sample([boundary - eps, boundary])
        assert abs(s1 - s0) < 1e-8 and abs(v1 - v0) < 1e-8
    t = np.linspace(0, p.tn + 0.5, 4001)
    s, vel = p.sample(t)
    assert s[0] == 0 and s[-1] == pytest.approx(distance) and vel[-1] == 0
    assert vel.max() == pytest.approx(v) and np.all(vel >= 0) and np.all(np.diff(s) >= -1e-15)
    np.testing.assert_allclose(np.gradient(s, t)[5:-5], vel[5:-5], atol=a * (t[1] - t[0]) * 2)
    # the corrected acceleration terms: x = ½ ẍ_m t² in T1, ẋ = ẍ_m t
    t_acc = np.linspace(0, p.t1 * 0.99, 7)
    np.testing.assert_allclose(p.sample(t_acc)[0], 0.5 * a * t_acc ** 2)
    np.testing.assert_allclose(p.sample(t_acc)[1], a * t_acc)
    np.testing.assert_allclose(np.diff(vel[(t > 0.01) & (t < p.t1 - 0.01)]) / (t[1] - t[0]), a)


def test_fig12_triangular_when_too_short():
    p = Trapezoid.plan(0.05, 0.5, 1.0)  # would need 0.25 to reach 0.5
    assert p.triangular and p.t1 == p.t2 == pytest.approx(np.sqrt(0.05))
    assert p.peak == pytest.approx(np.sqrt(0.05 * 1.0)) and p.peak < 0.5
    s, v = p.sample(np.linspace(0, p.tn, 1001))
    assert v.max() == pytest.approx(p.peak, rel=1e-3) and s[-1] == pytest.approx(0.05)
    assert list(p.stage([0.0, p.t1, p.tn])) == [1, 3, 4]
    assert Trapezoid.plan(0.0, 1, 1).tn == 0


def test_cartesian_profile_position_and_orientation():
    start = np.eye(4)
    goal = np.eye(4)
    goal[:3, 3] = [0.3, -0.2, 0.1]
    goal[:3, :3] = Rotation.from_rotvec([0, 2.5, 0.5]).as_matrix()
    prof = CartesianProfile.plan(start, goal, 0.2, 0.5, 0.6, 1.0)
    assert prof.duration == max(prof.linear.tn, prof.angular.tn)
    mid_pose, mid_twist = prof.sample(prof.linear.t2)
    # positions stay on the straight line, orientations on the geodesic (slerp through the rotation vector)
    direction = goal[:3, 3] / np.linalg.norm(goal[:3, 3])
    np.testing.assert_allclose(np.cross(mid_pose[:3, 3], direction), 0, atol=1e-12)
    axis = Rotation.from_matrix(mid_pose[:3, :3]).as_rotvec()
    np.testing.assert_allclose(np.cross(axis, [0, 2.5, 0.5]), 0, atol=1e-9)
    end_pose, end_twist = prof.sample(prof.duration)
    np.testing.assert_allclose(end_pose, goal) and np.testing.assert_allclose(end_twist, 0)
    # the reference twist is the derivative of the reference pose
    t, h = 0.7 * prof.duration, 1e-6
    (p0, _), (p1, _), (_, tw) = prof.sample(t - h), prof.sample(t + h), prof.sample(t)
    np.testing.assert_allclose((p1[:3, 3] - p0[:3, 3]) / (2 * h), tw[:3], atol=1e-6)
    np.testing.assert_allclose(Rotation.from_matrix(p1[:3, :3] @ p0[:3, :3].T).as_rotvec() / (2 * h), tw[3:],
                               atol=1e-6)


# --------------------------------------------------------------------------------------- Eq. (2)


def test_section_VI_A_eq2_tracking_error_converges(lwa3):
    """The corrected Eq. (2) with the gains used by the executor drives the error below ε."""
    q0 = np.array([0, 0.5, 0, 1.2, 0, 0.8, 0, 0.04])
    rng = np.random.default_rng(4)
    tcp = lwa3.link_index("tcp")
    start = fk(lwa3, q0)[tcp]
    for _ in range(3):
        goal = fk(lwa3, q0 + np.r_[rng.uniform(-0.4, 0.4, 7), 0])[tcp]
        result = track(lwa3, q0, CartesianProfile.plan(start, goal), "tcp", gains=Gains())
        assert result.converged
        assert result.position_error[-1] < 1e-3 and result.orientation_error[-1] < 1e-2
        assert result.position_error.max() < 5e-3  # it follows the moving reference closely throughout
        assert np.all(result.q[:, 7] == q0[7])     # only the arm's chain moves
        assert result.times[-1] >= CartesianProfile.plan(start, goal).duration


def test_eq2_as_printed_diverges(lwa3):
    """Seed erratum: with the printed sign of the K_x term the error grows instead of shrinking."""
    q = np.array([0, 0.5, 0, 1.2, 0, 0.8, 0, 0.04])
    tcp = lwa3.link_index("tcp")
    goal = fk(lwa3, q)[tcp].copy()
    goal[:3, 3] += [0.02, 0.0, -0.01]
    errors = {}
    for sign in (+1, -1):
        qq = q.copy()
        for _ in range(100):
            e = pose_error(fk(lwa3, qq)[tcp], goal)
            jac = jacobian(lwa3, qq, tcp)[:, :7]
            qq[:7] += 0.01 * dls_inverse(jac, 1e-4) @ (sign * 5.0 * e)
        errors[sign] = np.linalg.norm(pose_error(fk(lwa3, qq)[tcp], goal)[:3])
    assert errors[+1] < 0.01 * 0.0224 and errors[-1] > 0.0224


def test_exact_projector_leaves_no_steady_error(lwa3):
    q0 = np.array([0.3, 0.9, -0.4, 1.4, 0.6, 0.8, 0.3, 0.04])  # far from the zero pose: a strong null pull
    tcp = lwa3.link_index("tcp")
    goal = fk(lwa3, q0)[tcp]
    result = track(lwa3, q0, CartesianProfile.plan(goal, goal), "tcp", gains=Gains(k_q=2.0), settle=1.0)
    assert result.converged and result.position_error.max() < 1e-3


# --------------------------------------------------------------------------------------- IK


def test_ik_random_reachable_targets(lwa3):
    rng = np.random.default_rng(7)
    qs = lwa3.random_configurations(25, rng, margin=0.05)
    targets = fk(lwa3, qs)[:, lwa3.link_index("tcp")]
    results = [solve_ik(lwa3, t, "tcp", rng=rng) for t in targets]
    assert sum(r.success for r in results) >= 24
    for r, t in zip(results, targets):
        if r.success:
            np.testing.assert_allclose(fk(lwa3, r.q)[lwa3.link_index("tcp")], t, atol=1e-5)
            assert lwa3.within_limits(r.q) and r.position_residual < 1e-6 and r.iterations >= 1


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), near=st.sampled_from([None, 0.0, 1e-9, 1e-4, 2e-3, np.pi - 1e-2,
                                                            np.pi - 5e-4, np.pi]))
def test_ik_plain_float_pose_error_equals_pose_error(seed, near):
    """`solve_ik`'s error in plain floats is `pose_error` (x_r − x) and its two norms, also at and near 0 and
    π, where the rotation log changes formula (acos is ill-conditioned near π: 1e-9 there)."""
    from kinematics.ik import _error
    rng = np.random.default_rng(seed)
    pose, target = np.eye(4), np.eye(4)
    pose[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    pose[:3, 3] = rng.normal(size=3)
    turn = (Rotation.random(random_state=rng) if near is None
            else Rotation.from_rotvec(near * Rotation.random(random_state=rng).apply([1.0, 0, 0])))
    target[:3, :3] = turn.as_matrix() @ pose[:3, :3]
    target[:3, 3] = rng.normal(size=3)
    error, ep, eo = _error(target[:3, 3].tolist(), target[:3, :3].ravel().tolist(), pose)
    reference = pose_error(pose, target)
    np.testing.assert_allclose(error[:3], reference[:3], atol=1e-12)
    # at π the rotation vector is ±axis·π, both right: compare the rotations, and the vectors below π
    np.testing.assert_allclose(Rotation.from_rotvec(error[3:]).as_matrix(),
                               Rotation.from_rotvec(reference[3:]).as_matrix(), atol=1e-9)
    if np.linalg.norm(reference[3:]) < np.pi - 1e-6:
        np.testing.assert_allclose(error[3:], reference[3:], atol=1e-9)
    assert abs(ep - np.linalg.norm(reference[:3])) < 1e-12 and abs(eo - np.linalg.norm(reference[3:])) < 1e-9


def test_ik_unreachable_target_reports_failure(lwa3):
    target = np.eye(4)
    target[:3, 3] = [3.0, 0, 0.5]
    r = solve_ik(lwa3, target, "tcp", restarts=2, max_iterations=40)
    assert not r.success and r.attempts == 3 and r.position_residual > 1.5
    assert r.to_json()["success"] is False and lwa3.within_limits(r.q)


@settings(max_examples=80, deadline=None)
@given(st.floats(0.0, 3.0), st.floats(0.05, 2.0), st.floats(0.05, 5.0))
def test_fig12_profile_laws(distance, v_max, a_max):
    p = Trapezoid.plan(distance, v_max, a_max)
    assert p.triangular == (distance * a_max < v_max ** 2)
    assert 0 <= p.t1 <= p.t2 <= p.tn and p.peak <= v_max + 1e-12
    t = np.linspace(0, p.tn, 501)
    s, v = p.sample(t)
    assert np.all(np.diff(s) >= -1e-12) and np.all(v >= -1e-12) and np.all(v <= p.peak + 1e-12)
    assert s[-1] == pytest.approx(distance, abs=1e-12) and p.sample(p.tn + 1.0)[1] == 0
    # velocity changes no faster than the acceleration limit
    assert np.all(np.abs(np.diff(v)) <= a_max * (t[1] - t[0]) + 1e-9)
    # no profile within the limits is faster: the time is the bang-bang (or bang-coast-bang) optimum
    optimal = 2 * np.sqrt(distance / a_max) if p.triangular else distance / v_max + v_max / a_max
    assert p.tn == pytest.approx(optimal)


def test_damped_projector_leaks_into_the_task_exact_one_does_not(lwa3):
    """Why Eq. (2) uses I − J⁺J: with I − J†J the null-space pull leaves a steady task error."""
    q0 = np.array([0.3, 0.9, -0.4, 1.4, 0.6, 0.8, 0.3, 0.04])
    tcp = lwa3.link_index("tcp")
    goal = fk(lwa3, q0)[tcp]
    steady = {}
    for exact in (True, False):
        q = q0.copy()
        for _ in range(400):
            e = pose_error(fk(lwa3, q)[tcp], goal)
            jac = jacobian(lwa3, q, tcp)[:, :7]
            damped = dls_inverse(jac, 0.01)
            project = nullspace_projector(jac) if exact else np.eye(7) - damped @ jac
            q[:7] += 0.01 * (damped @ (10.0 * e) - project @ (2.0 * q[:7]))
        steady[exact] = np.linalg.norm(pose_error(fk(lwa3, q)[tcp], goal)[:3])
    assert steady[True] < 1e-9 and steady[False] > 1e-3


def test_ik_batch_solves_many_targets_at_once(lwa3):
    rng = np.random.default_rng(9)
    tcp = lwa3.link_index("tcp")
    targets = fk(lwa3, lwa3.random_configurations(60, rng, margin=0.05))[:, tcp]
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.5]                       # out of reach: must fail after every attempt
    results = solve_ik_batch(lwa3, np.concatenate([targets, far[None]]), "tcp", rng=rng, restarts=5)
    assert len(results) == 61 and sum(r.success for r in results[:60]) >= 59
    for r, t in zip(results[:60], targets):
        if r.success:
            np.testing.assert_allclose(fk(lwa3, r.q)[tcp], t, atol=1e-5)
            assert lwa3.within_limits(r.q) and r.position_residual < 1e-6 and 1 <= r.attempts <= 6
            assert r.q[7] == lwa3.zero()[7]            # the finger is not part of the chain
    miss = results[60]
    assert not miss.success and miss.attempts == 6 and miss.position_residual > 1.5
