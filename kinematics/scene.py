"""Scene descriptions: where the objects of a `.mg` domain are in the robot's world.

The Domain IR has objects but no coordinates; a small JSON file next to the grammar supplies them
(``grammars/scenes/pick_up.json`` for ``grammars/pick_up.mg``)::

    {
      "robot": "../robots/lwa3.urdf",                  # relative to this file
      "tcp": "tcp",                                    # the link that grasps (default "tcp")
      "home": [0, 0.5, 0, 1.4, 0, 1.2, 0, 0.045],      # start configuration (default: the zero pose)
      "objects": {"block1": {"box": [0.05, 0.05, 0.05], "xyz": [0.5, 0.15, 0.025], "rpy": [0, 0, 0]}},
      "locations": {"ground": {"xyz": [0.45, -0.2, 0.0]}},
      "allowed_contacts": [["block1", "table"]]        # pairs that touch by design (resting, screwed)
    }

Objects are boxes (``box``: full edge lengths), cylinders (``cylinder``: [radius, length]) or spheres
(``sphere``: [radius]); ``xyz`` is the centre in metres, ``rpy`` roll-pitch-yaw in radians. Locations are
points on a support surface where an object may be put down: one below a surface (inside the table, say,
deeper than `kinematics.CONTACT_TOLERANCE`) is refused before anything moves (E417), as are objects that
interpenetrate at the start (E418; `kinematics.executor.check_start`). Errors name the file and line.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np
from scipy.spatial.transform import Rotation

from dsl.core import MgError, Span, error
from dsl.frontend import decode_source

from kinematics.model import Geometry, frozen_array


@dataclass(frozen=True, eq=False)
class SceneObject:
    """A task object: its collision shape and its initial 4×4 pose in the world."""

    name: str
    geometry: Geometry
    pose: np.ndarray

    @property
    def half_height(self) -> float:
        g = self.geometry
        return {"box": lambda: g.size[2] / 2, "cylinder": lambda: g.size[1] / 2,
                "sphere": lambda: g.size[0]}[g.kind]()

    @property
    def grip_width(self) -> float:
        """Width between the fingers for a top-down grasp across the object's local y axis."""
        g = self.geometry
        return {"box": lambda: g.size[1], "cylinder": lambda: 2 * g.size[0], "sphere": lambda: 2 * g.size[0]}[g.kind]()


@dataclass(frozen=True, eq=False)
class Scene:
    """A scene file read: the robot's URDF and TCP link, its home configuration (None: the zero pose), the
    task objects, named locations, the contacts allowed by design, and the file it came from."""

    robot: Path
    tcp: str
    home: tuple[float, ...] | None
    objects: Mapping[str, SceneObject]
    locations: Mapping[str, np.ndarray]
    allowed_contacts: tuple[tuple[str, str], ...]
    source: str
    lines: Mapping[str, int] = field(default_factory=dict)

    def span(self, name: str) -> Span:
        """Where object or location `name` is declared in the scene file (its line)."""
        line = self.lines.get(name, 1)
        return Span(self.source, line, 1, line, 2)


def pose_from(xyz, rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    """A 4×4 pose from a position and roll-pitch-yaw angles (URDF convention: fixed axes x, y, z)."""
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()
    pose[:3, 3] = xyz
    return pose


def _line_of(text: str, needle: str) -> int:
    at = text.find(needle)
    return text.count("\n", 0, at) + 1 if at >= 0 else 1


def _vector(value, n: int, what: str, fail) -> np.ndarray:
    if not isinstance(value, list) or len(value) != n or not all(isinstance(v, (int, float)) for v in value):
        raise fail(f"{what} must be a list of {n} numbers")
    return np.asarray(value, dtype=float)


def load_scene(path: str | os.PathLike) -> Scene:
    """Read a scene JSON file (format in the module docstring); `MgError` with file:line on any problem."""
    path = Path(path)
    file = str(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MgError(error("E410", f"cannot read scene: {exc.strerror or exc}", Span.unknown(file))) from None
    text, problems = decode_source(data, file)         # E006 at the first byte that is not UTF-8
    if text is None:
        raise MgError(problems)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        # not JSON at all (some other file named as the scene): the whole file, none of its lines shown
        span = Span.unknown(file) if exc.pos == 0 else Span(file, exc.lineno, exc.colno, exc.lineno, exc.colno + 1)
        raise MgError(error("E411", f"scene is not valid JSON: {exc.msg}", span)) from None
    except RecursionError:
        raise MgError(error("E411", "scene is JSON nested too deep", Span.unknown(file))) from None

    def fail_at(needle: str):
        line = _line_of(text, needle)
        return lambda message: MgError(error("E412", message, Span(file, line, 1, line, 2)))

    if not isinstance(data, dict):
        raise fail_at("")("a scene is a JSON object")
    robot = data.get("robot", "../robots/lwa3.urdf")
    if not isinstance(robot, str):
        raise fail_at('"robot"')("\"robot\" must be a path to a URDF file")
    objects: dict[str, SceneObject] = {}
    raw_objects = data.get("objects", {})
    if not isinstance(raw_objects, dict):
        raise fail_at('"objects"')("\"objects\" must map names to shapes")
    for name, spec in raw_objects.items():
        fail = fail_at(f'"{name}"')
        if not isinstance(spec, dict):
            raise fail(f"object {name!r} must be a JSON object with a shape and \"xyz\"")
        kinds = [k for k in ("box", "cylinder", "sphere") if k in spec]
        if len(kinds) != 1:
            raise fail(f"object {name!r} needs exactly one of \"box\", \"cylinder\", \"sphere\"")
        kind = kinds[0]
        size = _vector(spec[kind], {"box": 3, "cylinder": 2, "sphere": 1}[kind], f"{name}.{kind}", fail)
        if np.any(size <= 0):
            raise fail(f"object {name!r} has a non-positive size")
        xyz = _vector(spec.get("xyz"), 3, f"{name}.xyz", fail)
        rpy = _vector(spec.get("rpy", [0, 0, 0]), 3, f"{name}.rpy", fail)
        objects[name] = SceneObject(name, Geometry(kind, frozen_array(np.eye(4)), tuple(float(s) for s in size)),
                                    frozen_array(pose_from(xyz, rpy)))
    locations = {}
    for name, spec in (data.get("locations") or {}).items():
        fail = fail_at(f'"{name}"')
        if not isinstance(spec, dict):
            raise fail(f"location {name!r} must be a JSON object with \"xyz\"")
        locations[name] = frozen_array(_vector(spec.get("xyz"), 3, f"{name}.xyz", fail))
    allowed = []
    for item in data.get("allowed_contacts", []):
        if not (isinstance(item, list) and len(item) == 2 and all(isinstance(s, str) for s in item)):
            raise fail_at('"allowed_contacts"')("\"allowed_contacts\" must be a list of [name, name] pairs")
        allowed.append((item[0], item[1]))
    home = data.get("home")
    if home is not None and not (isinstance(home, list) and all(isinstance(v, (int, float)) for v in home)):
        raise fail_at('"home"')("\"home\" must be a list of joint values")
    tcp = data.get("tcp", "tcp")
    lines = {name: _line_of(text, f'"{name}"') for name in (*objects, *locations)}
    return Scene((path.parent / robot), str(tcp), None if home is None else tuple(float(v) for v in home),
                 objects, locations, tuple(allowed), file, lines)
