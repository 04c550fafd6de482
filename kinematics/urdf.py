"""URDF → `Model`: parsed by yourdfpy, checked here, every problem reported with its file and line.

The XML is first read with lxml's strict parser (so a broken file gives its line and column, and every later
error can name the line of the element at fault), then handed to yourdfpy for the URDF elements. Mesh file
names are resolved without ROS: ``package://PKG/rest`` is looked up in the `package_dirs` given, in
``ROS_PACKAGE_PATH``, and in the folders above the URDF (a folder named PKG, or one containing PKG);
relative names are relative to the URDF's folder; ``file://`` is stripped. Nothing in the file is executed.

As ROS users have them:

- ``.xacro`` files (``robot.urdf.xacro``) are expanded with the `xacro` package first — no ROS install:
  ``$(find PKG)`` resolves through the same package folders (`package_dirs`, ``ROS_PACKAGE_PATH``, the folders
  above the file), ``$(arg NAME)`` through `xacro_args`. xacro evaluates ``${…}`` expressions itself, with no
  builtins and no dunder names (its own sandbox); a xacro error is reported in words at the file (E408).
- Meshes are optional where they are not needed: with ``load_meshes=False`` no mesh file is looked up, and a
  mesh file that cannot be found with ``load_meshes=True`` is replaced by its `<visual>` primitive when the
  link has one, else the link keeps no collision geometry for it — each with a warning in `Model.notes` (a
  collision check then cannot see that part). ``mesh_collision="hull"`` uses each mesh's convex hull (what
  FCL checks fastest and what most planners use).
- Accepted as Pinocchio accepts them: a revolute or prismatic joint without ``<limit>`` (Pinocchio loads it
  with its limits unset; here it is unbounded, like a continuous joint, with a note), a mimic of a mimic
  (resolved to the actuated joint at the end of the chain: multipliers multiply, offsets compose; a cycle is
  E407), a mimic of a joint the file does not have (an independent joint, as Pinocchio reads every mimic
  joint, with a note), and a robot without a name (named after its file, with a note).
- Every number is checked: a box size, cylinder radius or length or sphere radius that is not a finite
  positive number, a mesh scale that is nan, inf or 0 (a negative one mirrors the mesh, as URDFs do for left
  and right parts), an origin, axis or limit with nan or inf — E409, at the element.
"""
from __future__ import annotations

import io
import math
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
        for root in _package_roots(urdf_path, package_dirs):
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


def _load_mesh(path: Path, scale: np.ndarray, file: str, element, hull: bool = False) -> tuple[np.ndarray, np.ndarray]:
    import trimesh  # a yourdfpy dependency; imported lazily because it is slow to import

    try:
        mesh = trimesh.load(str(path), force="mesh")
        if hull:
            mesh = mesh.convex_hull
        vertices = np.asarray(mesh.vertices, dtype=float) * scale
        faces = np.asarray(mesh.faces, dtype=np.int64)
    except Exception as exc:  # trimesh raises many kinds; report them all at the mesh element
        raise _fail(file, "E403", f"cannot read mesh {path}: {type(exc).__name__}: {exc}", element) from None
    if len(faces) == 0:
        raise _fail(file, "E403", f"mesh {path} has no triangles", element)
    return vertices, faces


def _visual_primitive(link) -> Geometry | None:
    """The first box, cylinder or sphere among a link's <visual> elements, as a collision geometry."""
    for visual in link.visuals:
        geom = visual.geometry
        origin = frozen_array(_origin(visual.origin))
        if geom is None:
            continue
        if geom.box is not None:
            return Geometry("box", origin, tuple(float(v) for v in geom.box.size))
        if geom.cylinder is not None:
            return Geometry("cylinder", origin, (float(geom.cylinder.radius), float(geom.cylinder.length)))
        if geom.sphere is not None:
            return Geometry("sphere", origin, (float(geom.sphere.radius),))
    return None


def _geometries(link, link_el, urdf_path: Path, file: str, package_dirs, load_meshes: bool,
                mesh_collision: str = "mesh", notes: list | None = None) -> tuple[Geometry, ...]:
    notes = [] if notes is None else notes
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
            if not load_meshes:           # not needed: the file is not even looked for
                out.append(Geometry("mesh", origin, tuple(float(s) for s in scale), source=geom.mesh.filename))
                continue
            path = resolve_filename(geom.mesh.filename, urdf_path, package_dirs)
            if path is None:
                stand_in = _visual_primitive(link)
                notes.append(f"mesh {geom.mesh.filename!r} of link {link.name!r} not found (line "
                             f"{getattr(mesh_el, 'sourceline', '?')}): "
                             + (f"its <visual> {stand_in.kind} stands in for it" if stand_in is not None else
                                "the link has no collision geometry for it")
                             + " — give --package-dir or set ROS_PACKAGE_PATH")
                if stand_in is not None:
                    out.append(stand_in)
                continue
            vertices, faces = _load_mesh(path, scale, file, mesh_el, hull=mesh_collision == "hull")
            out.append(Geometry("mesh", origin, tuple(float(s) for s in scale), frozen_array(vertices),
                                frozen_array(faces, dtype=np.int64), str(path)))
        else:
            raise _fail(file, "E402", f"collision geometry of link {link.name!r} is not a box, cylinder, "
                        "sphere or mesh", geom_el)
    return tuple(out)


def _package_roots(path: Path, package_dirs: Sequence[str | os.PathLike]) -> list[Path]:
    """Where ``package://PKG`` and ``$(find PKG)`` are looked for, in order."""
    roots: list[Path] = [Path(d) for d in package_dirs]
    roots += [Path(d) for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if d]
    return roots + list(path.resolve().parent.parents) + [path.resolve().parent]


def find_package(name: str, path: Path, package_dirs: Sequence[str | os.PathLike] = ()) -> Path | None:
    """The folder of ROS package `name` (a folder named so, directly or inside a root), or None."""
    for root in _package_roots(path, package_dirs):
        for candidate in ((root if root.name == name else None), root / name):
            if candidate is not None and candidate.is_dir():
                return candidate
    return None


def expand_xacro(path: Path, package_dirs: Sequence[str | os.PathLike] = (),
                 args: dict[str, str] | None = None) -> bytes:
    """The URDF a ``.xacro`` file expands to, with the `xacro` package; E408 in words on any xacro error."""
    import xacro
    import xacro.substitution_args as substitution

    file = str(path)

    def find(pkg: str) -> str:
        found = find_package(pkg, path, package_dirs)
        if found is None:
            raise xacro.XacroException(f"package {pkg!r} not found (give --package-dir or set ROS_PACKAGE_PATH)")
        return str(found)

    saved = substitution._eval_find            # xacro keeps its resolver as a module global: swapped for ours
    substitution._eval_find = find             # for this call only, restored below
    try:
        doc = xacro.process_file(file, mappings=dict(args or {}))
        return doc.toprettyxml(indent="  ").encode("utf-8")
    except Exception as exc:  # xacro raises XacroException, XML and name errors of many kinds
        message = str(exc).strip() or type(exc).__name__
        raise MgError(error("E408", f"cannot expand xacro: {message}", Span.unknown(file))) from None
    finally:
        substitution._eval_find = saved


def _parse(path: Path, file: str, package_dirs: Sequence[str | os.PathLike] = (),
           xacro_args: dict[str, str] | None = None):
    import yourdfpy

    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MgError(error("E400", f"cannot read URDF: {exc.strerror or exc}", Span.unknown(file))) from None
    if path.name.endswith(".xacro"):
        data = expand_xacro(path, package_dirs, xacro_args)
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
    notes: list[str] = []
    if not root.get("name"):
        root.set("name", path.name.split(".")[0])
        notes.append(f"the robot has no name; it is called {root.get('name')!r} after its file")
    if root.find("link") is None:
        raise _fail(file, "E404", "the robot has no links", root)
    for tag in ("link", "joint"):
        for el in root.findall(tag):
            if not el.get("name"):
                raise _fail(file, "E402", f"<{tag}> without a name attribute", el)
    for el in root.findall("joint"):
        for part in ("parent", "child"):
            sub = el.find(part)
            if sub is None or not sub.get("link"):
                raise _fail(file, "E402", f"joint {el.get('name')!r} has no <{part} link=...>", el)
    _check_numbers(root, file)
    try:
        urdf = yourdfpy.URDF.load(io.BytesIO(etree.tostring(root)), build_scene_graph=False, load_meshes=False,
                                  build_collision_scene_graph=False, load_collision_meshes=False)
    except Exception as exc:  # yourdfpy raises ValueError/KeyError/AttributeError on malformed elements
        what = f"missing attribute {exc}" if isinstance(exc, KeyError) else str(exc)
        raise _fail(file, "E402", f"malformed URDF: {what}", root) from None
    return root, urdf.robot, notes


_POSITIVE = {"box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",), "mesh": ("scale",)}
"""Geometry attributes that must be finite positive numbers."""


def _numbers(text: str) -> list[float] | None:
    try:
        return [float(v) for v in text.split()]
    except ValueError:
        return None


def _check_numbers(root, file: str) -> None:
    """E409 at the element for a geometry number that is not finite and positive, and for an origin, axis or
    limit that is not a finite number (limits may be absent)."""
    for kind, attributes in _POSITIVE.items():
        for el in root.iter(kind):
            if el.getparent() is None or el.getparent().tag != "geometry":
                continue
            for attr in attributes:
                text = el.get(attr)
                if text is None:
                    if kind != "mesh":
                        raise _fail(file, "E409", f"<{kind}> has no {attr}", el)
                    continue
                values = _numbers(text)
                count = {"box": (3,), "mesh": (1, 3)}.get(kind, (1,))
                if values is not None and len(values) not in count:
                    raise _fail(file, "E409", f"<{kind} {attr}=\"{text}\">: {attr} takes "
                                f"{' or '.join(map(str, count))} number{'s' if max(count) > 1 else ''}", el)
                if kind == "mesh":           # a negative scale mirrors the mesh (left and right parts share one)
                    if not values or any(not math.isfinite(v) or v == 0 for v in values):
                        raise _fail(file, "E409", f"<mesh scale=\"{text}\">: every scale must be a finite "
                                    "non-zero number", el)
                elif not values or any(not math.isfinite(v) or v <= 0 for v in values):
                    raise _fail(file, "E409", f"<{kind} {attr}=\"{text}\">: every {attr} must be a finite "
                                "number greater than zero", el)
    for tag, attributes in (("origin", ("xyz", "rpy")), ("axis", ("xyz",)),
                            ("limit", ("lower", "upper", "velocity", "effort"))):
        for el in root.iter(tag):
            for attr in attributes:
                text = el.get(attr)
                if text is None:
                    continue
                values = _numbers(text)
                if values is None or any(not math.isfinite(v) for v in values):
                    raise _fail(file, "E409", f"<{tag} {attr}=\"{text}\">: not a finite number", el)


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


def _broken_mimic(joint, joints: dict) -> bool:
    """The chain of mimics from `joint` reaches a joint name the robot does not have."""
    seen, current = {joint.name}, joint
    while current.mimic is not None:
        name = current.mimic.joint
        if name not in joints:
            return True
        if name in seen:
            return False                   # a cycle: reported by _mimic_source
        seen.add(name)
        current = joints[name]
    return False


def _mimic_source(joint, joints: dict, file: str, el) -> tuple[str, float, float]:
    """The joint at the end of a chain of mimics and the composed law ``value = m · q + o``: following
    ``a = m₁ b + o₁`` and ``b = m₂ c + o₂`` gives ``a = m₁ m₂ c + (m₁ o₂ + o₁)``. E407 for a cycle or a
    mimic of a joint that does not exist."""
    multiplier, shift, seen, current = 1.0, 0.0, {joint.name}, joint
    while current.mimic is not None:
        m = 1.0 if current.mimic.multiplier is None else float(current.mimic.multiplier)
        o = 0.0 if current.mimic.offset is None else float(current.mimic.offset)
        multiplier, shift = multiplier * m, shift + multiplier * o
        name = current.mimic.joint
        if name not in joints:
            raise _fail(file, "E407", f"joint {joint.name!r} mimics {name!r}, which is not a joint of the robot", el)
        if name in seen:
            raise _fail(file, "E407", f"joint {joint.name!r}: its mimics form a cycle through {name!r}", el)
        seen.add(name)
        current = joints[name]
    return current.name, multiplier, shift


def load_urdf(path: str | os.PathLike, package_dirs: Iterable[str | os.PathLike] = (),
              load_meshes: bool = True, *, mesh_collision: str = "mesh",
              xacro_args: dict[str, str] | None = None) -> Model:
    """Read a URDF (or ``.xacro``) file into a frozen `Model`; raises `MgError` (file:line) on any problem.
    Warnings (a mesh not found, a joint without limits…) are in `Model.notes`. `mesh_collision` is
    ``"mesh"`` or ``"hull"`` (each mesh's convex hull).

    >>> import grammars
    >>> model = load_urdf(grammars.path("robots", "lwa3.urdf"))
    >>> model.dof
    8
    """
    path = Path(path)
    file = str(path)
    package_dirs = tuple(package_dirs)
    root_el, robot, notes = _parse(path, file, package_dirs, xacro_args)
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

    joint_map = {j.name: j for j in robot.joints}
    for j in robot.joints:             # a mimic of a joint the file does not have: independent, as Pinocchio reads it
        if j.mimic is not None and _broken_mimic(j, joint_map):
            notes.append(f"joint {j.name!r} mimics {j.mimic.joint!r}, which the robot does not have (or which "
                         "leads to no such joint): it is an independent joint, as Pinocchio reads it")
            j.mimic = None
    actuated = [j for j in robot.joints if j.type != "fixed" and j.mimic is None]
    dof_of = {j.name: k for k, j in enumerate(actuated)}
    lower, upper, velocity = [], [], []
    for j in actuated:
        el = joint_els.get(j.name)
        if j.type == "continuous":
            lo, hi = -np.inf, np.inf
        else:
            if j.limit is None or j.limit.lower is None or j.limit.upper is None:
                lo, hi = -np.inf, np.inf
                notes.append(f"{j.type} joint {j.name!r} has no <limit lower upper>: it is taken as unbounded "
                             "(Pinocchio loads it with its limits unset)")
            else:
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
                source, multiplier, shift = _mimic_source(j, joint_map, file, el)
                if source not in dof_of:
                    raise _fail(file, "E407", f"joint {j.name!r} mimics {j.mimic.joint!r}, which is not a "
                                "movable joint", el)
                q_index[i] = dof_of[source]
                scale[i], offset[i] = multiplier, shift
            else:
                q_index[i] = dof_of[j.name]
        lo = lower[dof_of[j.name]] if j.name in dof_of else -np.inf
        hi = upper[dof_of[j.name]] if j.name in dof_of else np.inf
        infos[i] = JointInfo(j.name, j.type, j.parent, j.child, lo, hi,
                             velocity[dof_of[j.name]] if j.name in dof_of else np.inf,
                             j.mimic.joint if j.mimic is not None else None, float(scale[i]), float(offset[i]))

    link_map = {l.name: l for l in robot.links}
    geometries = tuple(_geometries(link_map[name], link_els[name], path, file, package_dirs, load_meshes,
                                   mesh_collision, notes) for name in order)
    return Model(
        name=robot.name or path.stem, links=tuple(order), parent=frozen_array(parent, int),
        origin=frozen_array(origin), joint_kind=frozen_array(kind, int), axis=frozen_array(axis),
        q_index=frozen_array(q_index, int), scale=frozen_array(scale), offset=frozen_array(offset),
        joints=tuple(infos), dof_names=tuple(j.name for j in actuated), lower=frozen_array(lower),
        upper=frozen_array(upper), velocity=frozen_array(velocity), geometries=geometries, source=file,
        notes=tuple(notes))

