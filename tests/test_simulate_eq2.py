"""The control-loop Eq. (2) of the simulation (kinematics.task_control) against the general kinematics
package: the same Jacobian, orientation error and joint velocities (seed 001, Section VI.A, corrected)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import grammars
from kinematics import Gains, control_law, fk, jacobian, load_urdf, pose_error
from kinematics.assembly import HOME, YAW_SCALE, pose_of, tcp_yaw, x4_of
from kinematics.task_control import ArmChain, chain_jacobian, eq2, rotation_log
from kinematics.task_control import pose_error as fast_pose_error

MODEL = load_urdf(grammars.path("robots", "lwa3.urdf"))
TCP = MODEL.link_index("tcp")
ARM = MODEL.chain_dofs(TCP)
CHAIN = ArmChain.build(MODEL, TCP, ARM)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_section_VI_A_eq2_agrees_with_the_general_control_law(seed):
    rng = np.random.default_rng(seed)
    q = MODEL.random_configurations(1, rng, margin=0.3)[0]
    poses = fk(MODEL, q)
    ref = poses[TCP].copy()
    ref[:3, 3] += rng.normal(0, 0.02, 3)
    ref[:3, :3] = Rotation.from_rotvec(rng.normal(0, 0.2, 3)).as_matrix() @ ref[:3, :3]
    want_j = jacobian(MODEL, q, TCP, poses=poses)[:, ARM]
    got_j = chain_jacobian(CHAIN, poses)
    assert np.allclose(got_j, want_j, atol=1e-12)
    assert np.allclose(fast_pose_error(poses[TCP], ref), pose_error(poses[TCP], ref), atol=1e-9)
    gains = Gains(k_x=12.0, k_q=0.5, damping=1e-4)
    twist = rng.normal(0, 0.1, 6)
    error = pose_error(poses[TCP], ref)
    assert np.allclose(eq2(got_j, q[ARM], error, twist, gains), control_law(want_j, q[ARM], error, twist, gains),
                       atol=1e-7)


def test_rotation_log_near_pi_and_identity():
    for angle in (0.0, 1e-9, 0.5, np.pi - 1e-6, np.pi):
        axis = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
        r = Rotation.from_rotvec(angle * axis).as_matrix()
        got = rotation_log(r)
        assert np.linalg.norm(got) == pytest.approx(angle, abs=1e-6)
        assert np.allclose(Rotation.from_rotvec(got).as_matrix(), r, atol=1e-6)


@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.5, 3.1])
def test_task_coordinates_round_trip(yaw):
    x = np.array([0.4, -0.1, 0.2, yaw * YAW_SCALE])
    pose = pose_of(x)
    assert np.allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3)) and pose[2, 2] == -1.0   # z axis down
    assert np.allclose(x4_of(pose), x) and tcp_yaw(pose) == pytest.approx(yaw)
    home = fk(MODEL, np.array(HOME))[TCP]
    assert np.allclose(pose_of(x4_of(home)), home, atol=1e-3)                            # HOME points down
