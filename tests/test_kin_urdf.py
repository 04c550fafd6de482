"""URDF loading and forward kinematics: hand-computed chains, the shipped LWA3, located errors."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import grammars
from dsl.core.diagnostics import MgError
from kinematics import fk, load_urdf
from kinematics.urdf import resolve_filename

LWA3 = grammars.path("robots", "lwa3.urdf")


def write(tmp_path, text: str, name: str = "robot.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


CHAIN = """<robot name="chain">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1"/>
  </joint>
  <link name="l1"/>
  <joint name="f" type="fixed">
    <parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/>
  </joint>
  <link name="l2"/>
  <joint name="slide" type="prismatic">
    <parent link="l2"/><child link="l3"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.5" velocity="1"/>
  </joint>
  <link name="l3"/>
  <joint name="twin" type="prismatic">
    <parent link="l2"/><child link="l4"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.5" velocity="1"/>
    <mimic joint="slide" multiplier="2" offset="0.1"/>
  </joint>
  <link name="l4"/>
  <joint name="spin" type="continuous">
    <parent link="l3"/><child link="l5"/><origin xyz="0 0 1" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="l5"/>
</robot>
"""


def test_chain_structure(tmp_path):
    m = load_urdf(write(tmp_path, CHAIN))
    assert m.links[0] == "base" and set(m.links) == {"base", "l1", "l2", "l3", "l4", "l5"}
    assert m.dof_names == ("j1", "slide", "spin")  # the mimic joint follows `slide`
    assert m.lower[2] == -np.inf and m.upper[2] == np.inf  # continuous
    assert list(m.lower[:2]) == [-3, 0] and list(m.upper[:2]) == [3, 0.5]
    for i in range(1, len(m.links)):
        assert m.parent[i] < i  # topological order
    with pytest.raises(ValueError):
        m.parent[0] = 5  # frozen arrays


@pytest.mark.parametrize("theta,d,phi", [(0.0, 0.0, 0.0), (0.7, 0.3, -1.2), (-2.5, 0.45, 3.0),
                                         (np.pi, 0.1, 40.0), (-np.pi, 0.2, -1e3)])  # π, far-turned continuous
def test_fk_matches_hand_computed_chain(tmp_path, theta, d, phi):
    m = load_urdf(write(tmp_path, CHAIN))
    poses = fk(m, np.array([[theta, d, phi]] * 2))[1]   # the batched path (one configuration has its own)
    np.testing.assert_allclose(fk(m, np.array([theta, d, phi])), poses, atol=1e-13)
    c, s = np.cos(theta), np.sin(theta)
    rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    at = {name: poses[m.link_index(name)] for name in m.links}
    np.testing.assert_allclose(at["l1"][:3, 3], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(at["l1"][:3, :3], rz, atol=1e-15)
    np.testing.assert_allclose(at["l2"][:3, 3], [1 + c, s, 0], atol=1e-15)
    np.testing.assert_allclose(at["l3"][:3, 3], [1 + (1 + d) * c, (1 + d) * s, 0], atol=1e-15)
    # mimic: 2 d + 0.1 along l2's y axis
    np.testing.assert_allclose(at["l4"][:3, 3], [1 + c - (2 * d + 0.1) * s, s + (2 * d + 0.1) * c, 0], atol=1e-15)
    # l5: 1 up from l3, frame rotated by +90° about x, then spun by phi about its own z
    cp, sp = np.cos(phi), np.sin(phi)
    rx = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]])
    r5 = rz @ rx @ np.array([[cp, -sp, 0], [sp, cp, 0], [0, 0, 1]])
    np.testing.assert_allclose(at["l5"][:3, :3], r5, atol=1e-14)
    np.testing.assert_allclose(at["l5"][:3, 3], at["l3"][:3, 3] + [0, 0, 1], atol=1e-15)


def test_fk_batched_equals_one_at_a_time(tmp_path):
    m = load_urdf(LWA3)
    q = m.random_configurations(64, np.random.default_rng(3))
    batch = fk(m, q)
    assert batch.shape == (64, len(m.links), 4, 4)
    for k in (0, 17, 63):
        np.testing.assert_allclose(batch[k], fk(m, q[k]), atol=1e-14)  # the one-configuration path
    np.testing.assert_allclose(batch[:, :, 3], np.tile([0, 0, 0, 1.0], (64, len(m.links), 1)))
    rot = batch[:, :, :3, :3]
    np.testing.assert_allclose(rot @ np.swapaxes(rot, -1, -2), np.broadcast_to(np.eye(3), rot.shape), atol=1e-12)


def test_lwa3_figures():
    m = load_urdf(LWA3)
    assert m.dof == 8 and m.dof_names[:7] == tuple(f"arm_{i}_joint" for i in range(1, 8))
    odd, even = m.upper[[0, 2, 4, 6]], m.upper[[1, 3, 5]]
    np.testing.assert_allclose(odd, 3.14)
    np.testing.assert_allclose(even, 1.97)
    np.testing.assert_allclose(m.lower[:7], -m.upper[:7])
    assert all(m.joints[m.link_index(f"arm_{i}_link")].type == "revolute" for i in range(1, 8))
    np.testing.assert_allclose(m.axis[[m.link_index(f"arm_{i}_link") for i in range(1, 8)]], [[0, 0, 1]] * 7)
    # the gripper: one prismatic finger drives the other through <mimic>
    right = m.joints[m.link_index("finger_right")]
    assert right.type == "prismatic" and right.mimic == "finger_left_joint"
    kinds = {g.kind for geoms in m.geometries for g in geoms}
    assert kinds <= {"box", "cylinder", "sphere"} and "table" in m.links


TCP_OFFSET = 0.03 + 0.095  # flange → palm → tool centre point


@pytest.mark.parametrize("q,position,z_axis", [
    ({}, [0, 0, 0.25 + 0.408 + 0.3165 + 0.1927 + TCP_OFFSET], [0, 0, 1]),
    ({1: np.pi / 2}, [0.408 + 0.3165 + 0.1927 + TCP_OFFSET, 0, 0.25], [1, 0, 0]),
    ({0: np.pi / 2, 1: np.pi / 2}, [0, 0.408 + 0.3165 + 0.1927 + TCP_OFFSET, 0.25], [0, 1, 0]),
    ({3: np.pi / 2}, [0.3165 + 0.1927 + TCP_OFFSET, 0, 0.25 + 0.408], [1, 0, 0]),
    ({5: -np.pi / 2}, [-(0.1927 + TCP_OFFSET), 0, 0.25 + 0.408 + 0.3165], [-1, 0, 0]),
    ({1: 1.0, 3: -1.0}, [0.408 * np.sin(1.0), 0, 0.25 + 0.408 * np.cos(1.0) + 0.3165 + 0.1927 + TCP_OFFSET],
     [0, 0, 1]),
])
def test_lwa3_known_configurations(q, position, z_axis):
    m = load_urdf(LWA3)
    config = m.zero()
    for k, v in q.items():
        config[k] = v
    tcp = fk(m, config)[m.link_index("tcp")]
    np.testing.assert_allclose(tcp[:3, 3], position, atol=1e-12)
    np.testing.assert_allclose(tcp[:3, 2], z_axis, atol=1e-12)


def test_fingers_open_symmetrically():
    m = load_urdf(LWA3)
    q = m.zero()
    q[m.dof_index("finger_left_joint")] = 0.03
    poses = fk(m, q)
    palm = poses[m.link_index("palm")]
    left = np.linalg.inv(palm) @ poses[m.link_index("finger_left")]
    right = np.linalg.inv(palm) @ poses[m.link_index("finger_right")]
    np.testing.assert_allclose(left[:3, 3], [0, 0.03, 0.04], atol=1e-12)
    np.testing.assert_allclose(right[:3, 3], [0, -0.03, 0.04], atol=1e-12)


# ------------------------------------------------------------------------------------------- meshes

TETRA = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


def mesh_robot(filename: str, scale: str = "1 1 1") -> str:
    return f"""<robot name="m">
  <link name="base">
    <collision><origin xyz="0 0 0.5"/><geometry><mesh filename="{filename}" scale="{scale}"/></geometry></collision>
  </link>
</robot>"""


def test_relative_mesh_is_loaded(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "tetra.obj").write_text(TETRA)
    m = load_urdf(write(tmp_path, mesh_robot("meshes/tetra.obj", "2 2 2")))
    (geom,) = m.geometries[0]
    assert geom.kind == "mesh" and geom.faces.shape == (4, 3)
    np.testing.assert_allclose(geom.vertices.max(axis=0), [0.2, 0.2, 0.2])
    np.testing.assert_allclose(geom.origin[:3, 3], [0, 0, 0.5])


def test_package_uri_is_resolved_without_ros(tmp_path):
    pkg = tmp_path / "share" / "my_robot"
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "urdf").mkdir()
    (pkg / "meshes" / "tetra.obj").write_text(TETRA)
    urdf = write(pkg / "urdf", mesh_robot("package://my_robot/meshes/tetra.obj"))
    assert load_urdf(urdf).geometries[0][0].source == str(pkg / "meshes" / "tetra.obj")
    # a package folder given explicitly, the URDF elsewhere
    elsewhere = write(tmp_path, mesh_robot("package://my_robot/meshes/tetra.obj"), "other.urdf")
    found = resolve_filename("package://my_robot/meshes/tetra.obj", elsewhere, [tmp_path / "share"])
    assert found == pkg / "meshes" / "tetra.obj"


def test_example_robot_data_panda_loads():
    candidates = list(Path(sys.prefix).glob("lib/python*/site-packages/cmeel.prefix/share/example-robot-data/"
                                            "robots/panda_description/urdf/panda.urdf"))
    if not candidates:
        pytest.skip("example-robot-data (bench extra) not installed")
    m = load_urdf(candidates[0])
    assert m.dof == 8 and all(g.kind == "mesh" and g.faces is not None for g in m.geometries[1])


# ------------------------------------------------------------------------------------------- errors


def located_error(path) -> str:
    with pytest.raises(MgError) as info:
        load_urdf(path)
    (d,) = info.value.diagnostics
    return d


def test_missing_mesh_is_a_warning_naming_file_and_line_and_a_visual_primitive_stands_in(tmp_path):
    m = load_urdf(write(tmp_path, mesh_robot("meshes/nope.stl")))
    assert m.geometries[0] == () and len(m.notes) == 1
    assert "nope.stl" in m.notes[0] and "not found" in m.notes[0] and "line 3" in m.notes[0]
    with_visual = mesh_robot("package://absent_pkg/meshes/arm.stl").replace(
        "<collision>", '<visual><geometry><cylinder radius="0.05" length="0.3"/></geometry></visual><collision>')
    m = load_urdf(write(tmp_path, with_visual, "visual.urdf"))
    (geom,) = m.geometries[0]
    assert geom.kind == "cylinder" and geom.size == (0.05, 0.3) and "cylinder stands in" in m.notes[0]
    # meshes not needed: nothing is looked up, nothing to warn about
    assert load_urdf(write(tmp_path, mesh_robot("package://absent_pkg/x.stl"), "off.urdf"), load_meshes=False).notes == ()


def test_convex_hull_collision(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "tetra.obj").write_text(TETRA)
    m = load_urdf(write(tmp_path, mesh_robot("meshes/tetra.obj")), mesh_collision="hull")
    assert m.geometries[0][0].faces.shape == (4, 3)


@pytest.mark.parametrize("geometry,needle", [
    ('<box size="nan inf -1"/>', "size"), ('<box size="0.1 0.1 0"/>', "size"), ('<box size="0.1 0.1"/>', "3 numbers"),
    ('<cylinder radius="-0.1" length="1"/>', "radius"), ('<cylinder radius="0.1" length="inf"/>', "length"),
    ('<sphere radius="nan"/>', "radius"), ('<sphere/>', "radius"), ('<mesh filename="a.stl" scale="1 0 1"/>', "scale"),
])
def test_every_geometry_number_is_validated(tmp_path, geometry, needle):
    text = f"""<robot name="g">
  <link name="base">
    <collision><geometry>{geometry}</geometry></collision>
  </link>
</robot>"""
    d = located_error(write(tmp_path, text))
    assert d.code == "E409" and needle in d.message and d.span.line == 3


def test_a_mirrored_mesh_is_accepted(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "tetra.obj").write_text(TETRA)
    m = load_urdf(write(tmp_path, mesh_robot("meshes/tetra.obj", "1 -1 1")))
    assert m.geometries[0][0].vertices[:, 1].min() == pytest.approx(-0.1)


@pytest.mark.parametrize("attr,value", [("xyz", "0 nan 0"), ("rpy", "0 0 inf")])
def test_origins_with_nan_or_inf_are_refused(tmp_path, attr, value):
    text = CHAIN.replace('<origin xyz="1 0 0" rpy="0 0 0"/>', f'<origin {attr}="{value}"/>')
    d = located_error(write(tmp_path, text))
    assert d.code == "E409" and value in d.message


def test_robot_without_a_name_is_named_after_its_file_and_one_without_links_is_refused(tmp_path):
    m = load_urdf(write(tmp_path, CHAIN.replace('<robot name="chain">', "<robot>"), "my_arm.urdf"))
    assert m.name == "my_arm" and any("no name" in n for n in m.notes)
    d = located_error(write(tmp_path, "<robot/>", "empty.urdf"))
    assert d.code == "E404" and "no links" in d.message and "KeyError" not in d.message


def test_revolute_joint_without_limits_is_unbounded_as_pinocchio_reads_it(tmp_path):
    text = CHAIN.replace('<limit lower="-3" upper="3" velocity="1"/>', "")
    m = load_urdf(write(tmp_path, text))
    j1 = m.dof_index("j1")
    assert m.lower[j1] == -np.inf and m.upper[j1] == np.inf and any("'j1'" in n for n in m.notes)


def test_chained_mimics_compose_and_a_cycle_is_refused(tmp_path):
    text = CHAIN.replace("</robot>", """  <joint name="third" type="prismatic">
    <parent link="l2"/><child link="l6"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="5" velocity="1"/>
    <mimic joint="twin" multiplier="3" offset="0.5"/>
  </joint>
  <link name="l6"/>
</robot>""")
    m = load_urdf(write(tmp_path, text))
    i = m.link_index("l6")
    # third = 3 · twin + 0.5 = 3 · (2 · slide + 0.1) + 0.5 = 6 · slide + 0.8
    assert m.q_index[i] == m.dof_index("slide") and m.scale[i] == pytest.approx(6.0) and m.offset[i] == pytest.approx(0.8)
    q = m.zero()
    q[m.dof_index("slide")] = 0.25
    assert fk(m, q)[i][2, 3] == pytest.approx(6 * 0.25 + 0.8)
    cycle = text.replace('<mimic joint="slide" multiplier="2" offset="0.1"/>', '<mimic joint="third"/>')
    d = located_error(write(tmp_path, cycle, "cycle.urdf"))
    assert d.code == "E407" and "cycle" in d.message


def test_mimic_of_a_joint_the_robot_lacks_is_an_independent_joint(tmp_path):
    m = load_urdf(write(tmp_path, CHAIN.replace('<mimic joint="slide"', '<mimic joint="ghost"')))
    assert "twin" in m.dof_names and any("ghost" in n for n in m.notes)


def test_continuous_joints_give_no_numpy_warning(tmp_path):
    import warnings

    from kinematics import solve_ik

    m = load_urdf(write(tmp_path, CHAIN))
    target = fk(m, np.array([0.3, 0.2, 0.5]))[m.link_index("l5")]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = solve_ik(m, target, "l5")
    assert result.success


# ------------------------------------------------------------------------------------------- xacro

XACRO = """<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="two_link">
  <xacro:property name="length" value="0.4"/>
  <xacro:arg name="prefix" default="arm_"/>
  <xacro:include filename="$(find my_description)/urdf/link.xacro"/>
  <link name="$(arg prefix)base"/>
  <xacro:segment name="$(arg prefix)upper" parent="$(arg prefix)base" offset="0"/>
  <xacro:segment name="$(arg prefix)fore" parent="$(arg prefix)upper" offset="${length}"/>
</robot>
"""

LINK_XACRO = """<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="segment" params="name parent offset">
    <joint name="${name}_joint" type="revolute">
      <parent link="${parent}"/><child link="${name}"/>
      <origin xyz="${offset} 0 0"/><axis xyz="0 0 1"/>
      <limit lower="${-pi}" upper="${pi}" velocity="1"/>
    </joint>
    <link name="${name}">
      <collision><geometry><mesh filename="package://my_description/meshes/tetra.obj"/></geometry></collision>
    </link>
  </xacro:macro>
</robot>
"""


def xacro_package(tmp_path):
    pkg = tmp_path / "ws" / "src" / "my_description"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    (pkg / "urdf" / "link.xacro").write_text(LINK_XACRO)
    (pkg / "meshes" / "tetra.obj").write_text(TETRA)
    robot = tmp_path / "elsewhere"
    robot.mkdir()
    (robot / "robot.urdf.xacro").write_text(XACRO)
    return robot / "robot.urdf.xacro", tmp_path / "ws" / "src"


def test_xacro_file_with_find_include_macro_and_package_meshes(tmp_path, monkeypatch):
    path, src = xacro_package(tmp_path)
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    m = load_urdf(path, package_dirs=[src])
    assert m.links == ("arm_base", "arm_upper", "arm_fore") and m.dof == 2
    assert m.upper[0] == pytest.approx(np.pi) and m.origin[2][0, 3] == pytest.approx(0.4)
    assert m.geometries[1][0].faces.shape == (4, 3)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(src))             # the ROS way
    assert load_urdf(path, xacro_args={"prefix": "r_"}).links[0] == "r_base"


def test_xacro_errors_are_in_words(tmp_path, monkeypatch):
    path, _ = xacro_package(tmp_path)
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    d = located_error(path)                                      # no package folder given
    assert d.code == "E408" and "my_description" in d.message and "not found" in d.message
    bad = tmp_path / "bad.urdf.xacro"
    bad.write_text(XACRO.replace("${length}", "${__import__('os')}").replace(
        '<xacro:include filename="$(find my_description)/urdf/link.xacro"/>', ""))
    d = located_error(bad)
    assert d.code == "E408" and "Traceback" not in d.message


def test_bad_joint_type_names_joint_and_line(tmp_path):
    text = CHAIN.replace('name="slide" type="prismatic"', 'name="slide" type="telescopic"')
    d = located_error(write(tmp_path, text))
    assert d.code == "E405" and "'slide'" in d.message and "telescopic" in d.message
    assert d.span.line == text.splitlines().index(next(l for l in text.splitlines() if "telescopic" in l)) + 1


def test_broken_xml_gives_line_and_column(tmp_path):
    d = located_error(write(tmp_path, CHAIN.replace("<link name=\"l1\"/>", "<link name=\"l1\">")))
    assert d.code == "E401" and d.span.line > 1 and "well-formed" in d.message


@pytest.mark.parametrize("edit,code,needle", [
    (('<parent link="l2"/><child link="l3"/>', '<parent link="l9"/><child link="l3"/>'), "E404", "l9"),
    (('<limit lower="0" upper="0.5" velocity="1"/>\n  </joint>\n  <link name="l3"/>',
      '<limit lower="0.6" upper="0.5" velocity="1"/>\n  </joint>\n  <link name="l3"/>'), "E406", "lower limit"),
    (('<joint name="f" type="fixed">\n    <parent link="l1"/><child link="l2"/>',
      '<joint name="f" type="fixed">\n    <parent link="l1"/><child link="l1"/>'), "E404", "two joints"),
    (('<joint name="j1" type="revolute">', '<joint type="revolute">'), "E402", "without a name"),
])
def test_malformed_structure_is_located(tmp_path, edit, code, needle):
    text = CHAIN.replace(*edit)
    assert text != CHAIN
    d = located_error(write(tmp_path, text))
    assert d.code == code and needle in d.message and d.span.line > 1


def test_unreadable_file(tmp_path):
    d = located_error(tmp_path / "absent.urdf")
    assert d.code == "E400" and "absent.urdf" in d.span.file


def test_fk_with_arbitrary_axes_matches_rodrigues(tmp_path):
    """Revolute joints about arbitrary axes (not only z) against an independent composition with scipy."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(8)
    axes = [rng.normal(size=3) for _ in range(4)] + [np.array([1.0, 0, 0]), np.array([0, -1.0, 0])]
    offsets = rng.uniform(-0.5, 0.5, size=(len(axes), 3))
    rpys = rng.uniform(-np.pi, np.pi, size=(len(axes), 3))
    joints = "".join(f"""
  <joint name="j{k}" type="revolute"><parent link="l{k}"/><child link="l{k + 1}"/>
    <origin xyz="{' '.join(map(str, offsets[k]))}" rpy="{' '.join(map(str, rpys[k]))}"/>
    <axis xyz="{' '.join(map(str, a))}"/><limit lower="-3" upper="3" velocity="1"/></joint>
  <link name="l{k + 1}"/>""" for k, a in enumerate(axes))
    m = load_urdf(write(tmp_path, f'<robot name="axes"><link name="l0"/>{joints}</robot>'))
    qs = m.random_configurations(5, rng)
    poses = fk(m, qs)
    for q, got in zip(qs, poses):
        pose = np.eye(4)
        for k, a in enumerate(axes):
            place = np.eye(4)
            place[:3, :3] = Rotation.from_euler("xyz", rpys[k]).as_matrix()
            place[:3, 3] = offsets[k]
            turn = np.eye(4)
            turn[:3, :3] = Rotation.from_rotvec(q[k] * a / np.linalg.norm(a)).as_matrix()
            pose = pose @ place @ turn
            np.testing.assert_allclose(got[m.link_index(f"l{k + 1}")], pose, atol=1e-12)
        np.testing.assert_allclose(fk(m, q), got, atol=1e-13)     # the single-configuration path
