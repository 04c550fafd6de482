"""The FCL collision world: primitive pairs, names mapped back, adjacency, allowed contacts, paths."""
from __future__ import annotations

import numpy as np
import pytest

import grammars
from kinematics import CONTACT_TOLERANCE, PATH_STEP, CollisionWorld, Geometry, load_urdf
from kinematics.collision import adjacent_links, densify
from kinematics.scene import pose_from

LWA3 = grammars.path("robots", "lwa3.urdf")
EMPTY = """<robot name="empty"><link name="root"/></robot>"""


@pytest.fixture(scope="module")
def lwa3():
    return load_urdf(LWA3)


@pytest.fixture
def empty(tmp_path):
    path = tmp_path / "empty.urdf"
    path.write_text(EMPTY)
    return load_urdf(path)


def shape(kind, *size):
    return Geometry(kind, np.eye(4), tuple(size))


def at(x, y=0.0, z=0.0):
    return pose_from([x, y, z])


@pytest.mark.parametrize("a,b,gap", [
    (shape("box", 1, 1, 1), shape("box", 1, 1, 1), 0.5),          # faces 0.5 apart
    (shape("sphere", 0.5), shape("sphere", 0.25), 0.25),
    (shape("box", 1, 1, 1), shape("sphere", 0.5), 0.3),
    (shape("cylinder", 0.5, 2.0), shape("sphere", 0.5), 0.7),      # cylinder axis z, sphere along x
])
def test_primitive_pairs_hit_miss_distance(empty, a, b, gap):
    half_a = a.size[0] if a.kind in ("sphere", "cylinder") else a.size[0] / 2
    half_b = b.size[0] if b.kind in ("sphere", "cylinder") else b.size[0] / 2
    world = CollisionWorld(empty, {"a": (a, at(0)), "b": (b, at(half_a + half_b + gap))})
    assert world.collisions() == ()
    assert world.distance("a", "b") == pytest.approx(gap, abs=1e-6)
    world.set_object_pose("b", at(half_a + half_b - 0.1))
    (contact,) = world.collisions()
    assert (contact.a, contact.b) == ("a", "b") and contact.depth == pytest.approx(0.1, abs=1e-6)
    assert world.distance("a", "b") <= 0


def test_names_are_recovered_among_many(empty):
    objects = {f"box{i}": (shape("box", 0.1, 0.1, 0.1), at(i * 0.3)) for i in range(10)}
    objects["probe"] = (shape("sphere", 0.1), at(1.5, 0.12))   # touches box5 only
    world = CollisionWorld(empty, objects)
    assert [(c.a, c.b) for c in world.collisions()] == [("box5", "probe")]
    assert world.probe(shape("box", 0.5, 0.05, 0.05), at(0.45)) == ("box1", "box2")
    assert world.probe(shape("box", 0.5, 0.05, 0.05), at(0.45), allowed=["box1"]) == ("box2",)
    assert world.probe(shape("sphere", 0.01), at(0.15)) == ()


def test_joined_pairs_are_never_reported_and_allowed_contacts_only_within_the_tolerance(empty):
    objects = {"bar": (shape("box", 0.2, 0.02, 0.02), at(0)), "screw": (shape("cylinder", 0.005, 0.05), at(0.1))}
    assert len(CollisionWorld(empty, objects).collisions()) == 1
    assert CollisionWorld(empty, objects, joined=[("screw", "bar")]).collisions() == ()
    assert CollisionWorld(empty, objects, joined=[("screw", "bar")]).contacts() == ()
    # the screw presses 5 mm into the bar: an allowed contact that deep is a collision
    deep = CollisionWorld(empty, objects, allowed=[("screw", "bar")]).collisions()
    assert [(c.a, c.b, c.allowed) for c in deep] == [("bar", "screw", True)] and deep[0].depth == pytest.approx(0.005, abs=1e-6)


@pytest.mark.parametrize("depth", [0.0, 1e-5, 0.0004, 0.0006, 0.0092])
def test_an_allowed_contact_is_touching_within_the_tolerance(empty, depth):
    """A box resting on a slab, pressed `depth` into it: a contact while depth ≤ CONTACT_TOLERANCE (0.5 mm)."""
    slab = (shape("box", 1.0, 1.0, 0.04), at(0.0, 0.0, -0.02))
    block = (shape("box", 0.05, 0.05, 0.05), at(0.1, 0.0, 0.025 - depth))
    world = CollisionWorld(empty, {"table": slab, "block": block}, allowed=[("block", "table")])
    (contact,) = world.contacts()
    assert contact.allowed and contact.depth == pytest.approx(depth, abs=1e-9)
    assert bool(world.collisions()) == (depth > CONTACT_TOLERANCE)
    lifted = CollisionWorld(empty, {"table": slab, "block": (block[0], at(0.1, 0.0, 0.0252))}, allowed=[("block", "table")])
    assert lifted.contacts() == ()


def test_adjacent_links_skip_links_without_geometry(lwa3):
    adj = adjacent_links(lwa3)
    assert ("base_link", "table") in adj and ("arm_1_link", "base_link") in adj
    assert ("finger_left", "palm") in adj and ("arm_7_link", "palm") in adj
    assert ("finger_left", "finger_right") not in adj and ("arm_2_link", "base_link") not in adj
    assert all("tcp" not in p and "world" not in p for p in adj)


def test_lwa3_self_collision_and_table(lwa3):
    world = CollisionWorld(lwa3)
    assert world.collisions() == ()                    # upright: adjacent links touch, nothing else
    home = np.array([0, 0.2258, 0, 1.1218, 0, 1.794, 0, 0.045])
    world.set_configuration(home)
    assert world.collisions() == ()
    folded = np.array([0, 1.97, 0, 1.97, 0, 1.97, 0, 0.0])  # folded down into the base and the table
    world.set_configuration(folded)
    pairs = {(c.a, c.b) for c in world.collisions()}
    assert ("arm_4_link", "table") in pairs and ("arm_2_link", "base_link") in pairs
    assert not pairs & adjacent_links(lwa3)
    # the fingers closed completely still leave a gap between them
    closed = home.copy()
    closed[7] = 0.0
    world.set_configuration(closed)
    assert world.collisions() == () and world.distance("finger_left", "finger_right") == pytest.approx(0.004)


def test_link_and_object_collide_with_names(lwa3):
    world = CollisionWorld(lwa3, {"pillar": (shape("box", 0.1, 0.1, 0.6), at(0.3, 0, 0.3))},
                           allowed=[("pillar", "table")])  # it stands on the table
    assert world.collisions() == ()
    world.set_configuration(np.array([0, 0.6, 0, 0, 0, 0, 0, 0]))  # lean the arm onto the pillar
    pairs = {(c.a, c.b) for c in world.collisions()}
    assert pairs and all("pillar" in p for p in pairs) and ("arm_3_link", "pillar") in pairs  # the elbow


def test_path_check_samples_within_step(lwa3):
    world = CollisionWorld(lwa3, {"pillar": (shape("box", 0.1, 0.1, 0.6), at(0.3, 0, 0.3))},
                           allowed=[("pillar", "table")])  # it stands on the table
    start, end = lwa3.zero(), np.array([0, 0.6, 0, 0, 0, 0, 0, 0])
    samples, owner = densify(np.stack([start, end]))
    assert np.max(np.abs(np.diff(samples, axis=0))) <= PATH_STEP + 1e-12 and len(samples) == 61
    assert owner[0] == 0 and set(owner[1:]) == {1}
    hit = world.check_path(np.stack([start, end]))
    assert not hit.free and hit.index == 1 and any("pillar" in (c.a, c.b) for c in hit.contacts)
    assert 1 < hit.samples < 61  # stopped at the first colliding sample
    away = np.array([np.pi, 0.3, 0, 0, 0, 0, 0, 0])
    free = world.check_path(np.stack([start, np.array([0, 0, 0, 0, 0, 0, 0, 0.0]), away]))
    assert free.free and free.index is None


def test_mesh_geometry_collides(tmp_path):
    (tmp_path / "tetra.obj").write_text("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
    (tmp_path / "m.urdf").write_text('<robot name="m"><link name="base"><collision><geometry>'
                                     '<mesh filename="tetra.obj"/></geometry></collision></link></robot>')
    model = load_urdf(tmp_path / "m.urdf")
    world = CollisionWorld(model, {"ball": (shape("sphere", 0.02), at(0.03, 0.03, 0.03))})
    assert [(c.a, c.b) for c in world.collisions()] == [("ball", "base")]
    world.set_object_pose("ball", at(0.2, 0.2, 0.2))
    assert world.collisions() == () and world.distance("ball", "base") > 0.2
