"""`kinematics.chain`: one configuration at control-loop speed — the same poses and Jacobians as the batched
`fk` and `jacobian` (the reference: one batched pass), on chains with revolute, prismatic, continuous, fixed
and mimic joints, arbitrary axes, and points on links."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import grammars
from kinematics import Chain, fk, jacobian, load_urdf
from kinematics.chain import fk_one

from test_kin_urdf import CHAIN

TREE = CHAIN.replace('<axis xyz="0 0 1"/>\n    <limit lower="-3"', '<axis xyz="0.3 -0.5 0.8"/>\n    <limit lower="-3"')


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    folder = tmp_path_factory.mktemp("chain")
    (folder / "tree.urdf").write_text(TREE)
    return [load_urdf(grammars.path("robots", "lwa3.urdf")), load_urdf(folder / "tree.urdf")]


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), which=st.integers(0, 1))
def test_one_configuration_equals_the_batched_reference(models, seed, which):
    model = models[which]
    rng = np.random.default_rng(seed)
    q = model.random_configurations(1, rng)[0]
    batch = fk(model, np.stack([q, q]))[0]                 # two rows: the batched path, not the one-pose one
    np.testing.assert_allclose(fk_one(model, q), batch, atol=1e-12)
    point = rng.uniform(-0.1, 0.1, 3)
    for link in range(len(model.links)):
        reference = jacobian(model, np.stack([q, q]), link)[0]
        pose, jac = Chain(model, link).pose_jacobian(q)
        np.testing.assert_allclose(pose, batch[link], atol=1e-12)
        np.testing.assert_allclose(jac, reference, atol=1e-12)
        np.testing.assert_allclose(jacobian(model, q, link), reference, atol=1e-12)
        np.testing.assert_allclose(jacobian(model, q, link, poses=batch), reference, atol=1e-12)
        with_point = jacobian(model, np.stack([q, q]), link, point)[0]
        np.testing.assert_allclose(Chain(model, link, point).pose_jacobian(q)[1], with_point, atol=1e-12)
        chain = Chain(model, link)
        values = q[chain.dofs]
        pose_d, jac_d = chain.pose_jacobian_dofs(values)
        np.testing.assert_allclose(pose_d, batch[link], atol=1e-12)
        np.testing.assert_allclose(jac_d, reference[:, chain.dofs], atol=1e-12)


def test_a_robot_without_joints(tmp_path):
    (tmp_path / "r.urdf").write_text('<robot name="r"><link name="a"/></robot>')
    model = load_urdf(tmp_path / "r.urdf")
    assert fk_one(model, np.zeros(0)).shape == (1, 4, 4)
    pose, jac = Chain(model, "a").pose_jacobian(np.zeros(0))
    assert np.array_equal(pose, np.eye(4)) and jac.shape == (6, 0)
