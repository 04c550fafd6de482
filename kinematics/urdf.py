"""URDF → `Model`: parsed by yourdfpy, checked here, every problem reported with its file and line.

The XML is first read with lxml's strict parser (so a broken file gives its line and column, and every later
error can name the line of the element at fault), then handed to yourdfpy for the URDF elements. Mesh file
names are resolved without ROS: ``package://PKG/rest`` is looked up in the `package_dirs` given, in
``ROS_PACKAGE_PATH``, and in the folders above the URDF (a folder named PKG, or one containing PKG);
relative names are relative to the URDF's folder; ``file://`` is stripped. Nothing in the file is executed.
"""
from __future__ import annotations

import io
import os
from collections import deque
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np
from lxml import etree

from dsl.core import MgError, Span, error

from kinematics.model import FIXED, PRISMATIC, REVOLUTE, Geometry, JointInfo, Model, frozen_array

SUPPORTED_JOINTS = {"revolute": REVOLUTE, "continuous": REVOLUTE, "prismatic": PRISMATIC, "fixed": FIXED}
"""Joint types the model represents; floating and planar joints are rejected with a located error."""


def _span(file: str, element=None, line: int | None = None, column: int = 1) -> Span:
    ln = line if line is not None else (getattr(element, "sourceline", None) or 1)
    return Span(file, int(ln), int(column), int(ln), int(column) + 1)


def _fail(file: str, code: str, message: str, element=None, *notes: str) -> MgError:
    return MgError(error(code, message, _span(file, element), *notes))


def resolve_filename(name: str, urdf_path: Path, package_dirs: Sequence[str | os.PathLike] = ()) -> Path | None:
    """The file a URDF mesh name refers to, or None when no candidate exists (see the module docstring)."""
    if name.startswith("file://"):
        name = name[len("file://"):]
    if name.startswith("package://"):
        package, _, rest = name[len("package://"):].partition("/")
        roots: list[Path] = [Path(d) for d in package_dirs]
        roots += [Path(d) for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if d]
        roots += list(urdf_path.resolve().parent.parents) + [urdf_path.resolve().parent]
        for root in roots:
            for candidate in ((root / rest) if root.name == package else None, root / package / rest):
                if candidate is not None and candidate.is_file():
                    return candidate
        return None
    candidate = Path(name)
    if not candidate.is_absolute():
        candidate = urdf_path.parent / candidate
    return candidate if candidate.is_file() else None


def _origin(matrix) -> np.ndarray:
    return np.eye(4) if matrix is None else np.asarray(matrix, dtype=float)


def _load_mesh(path: Path, scale: np.ndarray, file: str, element) -> tuple[np.ndarray, np.ndarray]:
    import trimesh  # a yourdfpy dependency; imported lazily because it is slow to import

    try:
        mesh = trimesh.load(str(path), force="mesh")
        vertices = np.asarray(mesh.vertices, dtype=float) * scale
        faces = np.asarray(mesh.faces, dtype=np.int64)
    except Exception as exc:  # trimesh raises many kinds; report them all at the mesh element
        raise _fail(file, "E403", f"cannot read mesh {path}: {type(exc).__name__}: {exc}", element) from None
    if len(faces) == 0:
        raise _fail(file, "E403", f"mesh {path} has no triangles", element)
    return vertices, faces


def _geometries(link, link_el, urdf_path: Path, file: str, package_dirs, load_meshes: bool) -> tuple[Geometry, ...]:
    out: list[Geometry] = []
    for coll, coll_el in zip(link.collisions, link_el.findall("collision")):
        geom = coll.geometry
        origin = frozen_array(_origin(coll.origin))
        geom_el = coll_el.find("geometry")
        if geom is None or geom_el is None:
            raise _fail(file, "E402", f"collision of link {link.name!r} has no <geometry>", coll_el)
        if geom.box is not None:
            out.append(Geometry("box", origin, tuple(float(v) for v in geom.box.size)))
        elif geom.cylinder is not None:
            out.append(Geometry("cylinder", origin, (float(geom.cylinder.radius), float(geom.cylinder.length))))
        elif geom.sphere is not None:
            out.append(Geometry("sphere", origin, (float(geom.sphere.radius),)))
        elif geom.mesh is not None:
            mesh_el = geom_el.find("mesh")
            scale = np.ones(3) if geom.mesh.scale is None else np.broadcast_to(
                np.asarray(geom.mesh.scale, dtype=float), (3,)).copy()
            path = resolve_filename(geom.mesh.filename, urdf_path, package_dirs)
            if path is None:
                raise _fail(file, "E403", f"mesh file {geom.mesh.filename!r} of link {link.name!r} not found",
                            mesh_el, f"relative names are resolved against {urdf_path.parent}; "
                            "package:// names against package_dirs, ROS_PACKAGE_PATH and the folders above the URDF")
            vertices, faces = _load_mesh(path, scale, file, mesh_el) if load_meshes else (None, None)
            out.append(Geometry("mesh", origin, tuple(float(s) for s in scale),
                                None if vertices is None else frozen_array(vertices),
                                None if faces is None else frozen_array(faces, dtype=np.int64), str(path)))
        else:
            raise _fail(file, "E402", f"collision geometry of link {link.name!r} is not a box, cylinder, "
                        "sphere or mesh", geom_el)
    return tuple(out)


def _parse(path: Path, file: str):
    import yourdfpy

    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MgError(error("E400", f"cannot read URDF: {exc.strerror or exc}", Span.unknown(file))) from None
    try:
        root = etree.fromstring(data, parser=etree.XMLParser(remove_comments=True))
    except etree.XMLSyntaxError as exc:
        line, column = (exc.position if exc.position else (exc.lineno or 1, 1))
        at_start = (line or 1, max(1, column or 1)) == (1, 1)  # not XML at all: the file as a whole, no line shown
        raise MgError(error("E401", f"URDF is not well-formed XML: {exc.msg}",
                            Span.unknown(file) if at_start else
                            _span(file, line=line or 1, column=max(1, column or 1)))) from None
    if root.tag != "robot":
        raise _fail(file, "E402", f"root element is <{root.tag}>, expected <robot>", root)
    for tag in ("link", "joint"):
        for el in root.findall(tag):
            if not el.get("name"):
                raise _fail(file, "E402", f"<{tag}> without a name attribute", el)
    for el in root.findall("joint"):
        for part in ("parent", "child"):
            sub = el.find(part)
            if sub is None or not sub.get("link"):
                raise _fail(file, "E402", f"joint {el.get('name')!r} has no <{part} link=...>", el)
    try:
        urdf = yourdfpy.URDF.load(io.BytesIO(data), build_scene_graph=False, load_meshes=False,
                                  build_collision_scene_graph=False, load_collision_meshes=False)
    except Exception as exc:  # yourdfpy raises ValueError/KeyError/AttributeError on malformed elements
        raise _fail(file, "E402", f"malformed URDF: {type(exc).__name__}: {exc}", root) from None
    return root, urdf.robot


def _topological(file: str, root_el, robot) -> tuple[str, dict]:
    """The root link and a map child link → joint; errors for unknown links, two parents, cycles."""
    links = {l.name for l in robot.links}
    joint_els = {el.get("name"): el for el in root_el.findall("joint")}
    by_child: dict = {}
    for joint in robot.joints:
        el = joint_els.get(joint.name)
        for end in (joint.parent, joint.child):
            if end not in links:
                raise _fail(file, "E404", f"joint {joint.name!r} refers to undefined link {end!r}", el)
        if joint.child in by_child:
            raise _fail(file, "E404", f"link {joint.child!r} is the child of two joints "
                        f"({by_child[joint.child].name!r} and {joint.name!r})", el)
        by_child[joint.child] = joint
    roots = [l.name for l in robot.links if l.name not in by_child]
    if len(roots) != 1:
        what = "no root link (the joints form a cycle)" if not roots else f"several root links: {', '.join(roots)}"
        raise _fail(file, "E404", f"the links do not form one tree: {what}", root_el)
    return roots[0], by_child


def load_urdf(path: str | os.PathLike, package_dirs: Iterable[str | os.PathLike] = (),
              load_meshes: bool = True) -> Model:
    """Read a URDF file into a frozen `Model`; raises `MgError` (file:line) on any problem.

    >>> import grammars
    >>> model = load_urdf(grammars.path("robots", "lwa3.urdf"))
    >>> model.dof
    8
    """
    path = Path(path)
    file = str(path)
    package_dirs = tuple(package_dirs)
    root_el, robot = _parse(path, file)
    joint_els = {el.get("name"): el for el in root_el.findall("joint")}
    link_els = {el.get("name"): el for el in root_el.findall("link")}
    for joint in robot.joints:
        if joint.type not in SUPPORTED_JOINTS:
            raise _fail(file, "E405", f"joint {joint.name!r} has unsupported type {joint.type!r}",
                        joint_els.get(joint.name), "supported types: " + ", ".join(SUPPORTED_JOINTS))
    root, by_child = _topological(file, root_el, robot)

    children: dict[str, list] = {}
    for joint in robot.joints:
        children.setdefault(joint.parent, []).append(joint)
    order, queue = [root], deque([root])
    while queue:
        for joint in children.get(queue.popleft(), []):
            order.append(joint.child)
            queue.append(joint.child)
    index = {name: i for i, name in enumerate(order)}

    actuated = [j for j in robot.joints if j.type != "fixed" and j.mimic is None]
    dof_of = {j.name: k for k, j in enumerate(actuated)}
    lower, upper, velocity = [], [], []
    for j in actuated:
        el = joint_els.get(j.name)
        if j.type == "continuous":
            lo, hi = -np.inf, np.inf
        else:
            if j.limit is None or j.limit.lower is None or j.limit.upper is None:
                raise _fail(file, "E406", f"{j.type} joint {j.name!r} needs <limit lower=... upper=...>", el)
            lo, hi = float(j.limit.lower), float(j.limit.upper)
            if lo > hi:
                raise _fail(file, "E406", f"joint {j.name!r} has lower limit {lo} above upper limit {hi}", el)
        lower.append(lo)
        upper.append(hi)
        velocity.append(float(j.limit.velocity) if j.limit is not None and j.limit.velocity else np.inf)

    n = len(order)
    parent = np.full(n, -1, dtype=int)
    origin = np.tile(np.eye(4), (n, 1, 1))
    kind = np.zeros(n, dtype=int)
    axis = np.tile([0.0, 0.0, 1.0], (n, 1))
    q_index = np.full(n, -1, dtype=int)
    scale, offset = np.ones(n), np.zeros(n)
    infos: list[JointInfo | None] = [None] * n
    for name in order[1:]:
        i = index[name]
        j = by_child[name]
        el = joint_els.get(j.name)
        parent[i] = index[j.parent]
        origin[i] = _origin(j.origin)
        kind[i] = SUPPORTED_JOINTS[j.type]
        if kind[i] != FIXED:
            a = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, dtype=float)
            norm = float(np.linalg.norm(a))
            if norm < 1e-12:
                raise _fail(file, "E406", f"joint {j.name!r} has a zero axis", el)
            axis[i] = a / norm
            if j.mimic is not None:
                source = j.mimic.joint
                if source not in dof_of:
                    raise _fail(file, "E407", f"joint {j.name!r} mimics {source!r}, which is not an actuated "
                                "(non-fixed, non-mimic) joint", el)
                q_index[i] = dof_of[source]
                scale[i] = 1.0 if j.mimic.multiplier is None else float(j.mimic.multiplier)
                offset[i] = 0.0 if j.mimic.offset is None else float(j.mimic.offset)
            else:
                q_index[i] = dof_of[j.name]
        lo = lower[dof_of[j.name]] if j.name in dof_of else -np.inf
        hi = upper[dof_of[j.name]] if j.name in dof_of else np.inf
        infos[i] = JointInfo(j.name, j.type, j.parent, j.child, lo, hi,
                             velocity[dof_of[j.name]] if j.name in dof_of else np.inf,
                             j.mimic.joint if j.mimic is not None else None, float(scale[i]), float(offset[i]))

    link_map = {l.name: l for l in robot.links}
    geometries = tuple(_geometries(link_map[name], link_els[name], path, file, package_dirs, load_meshes)
                       for name in order)
    return Model(
        name=robot.name or path.stem, links=tuple(order), parent=frozen_array(parent, int),
        origin=frozen_array(origin), joint_kind=frozen_array(kind, int), axis=frozen_array(axis),
        q_index=frozen_array(q_index, int), scale=frozen_array(scale), offset=frozen_array(offset),
        joints=tuple(infos), dof_names=tuple(j.name for j in actuated), lower=frozen_array(lower),
        upper=frozen_array(upper), velocity=frozen_array(velocity), geometries=geometries, source=file)

