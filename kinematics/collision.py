"""The collision world: python-fcl objects for the robot's links, the table and the task objects.

One `DynamicAABBTreeCollisionManager` holds everything (broad phase); candidate pairs are confirmed by FCL's
narrow phase. python-fcl hands the callback fresh wrapper objects, so names are recovered from the contact's
``o1``/``o2`` — the very geometry objects this world created and keeps alive — through a map keyed by their
`id()`.

Pairs never reported: two geometries of the same link; adjacent links (parent and child in the kinematic
tree, looking through links without geometry); and *joined* pairs, which interpenetrate by design (a screw
through the bars it joins; DESIGN.md errata). An *allowed contact* — a pair that touches by design: an object
resting on the table, a grasped object and the fingers pinching it, two bars stacked under a screw — is a
contact, not a collision, while it presses in no deeper than `CONTACT_TOLERANCE` (FCL's penetration depth,
exact for boxes, cylinders and spheres); deeper, it is a collision like any other (`CollisionWorld.collisions`).
`CollisionWorld.contacts` lists every pair in contact, allowed or not, with its depth.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping

import fcl
import numpy as np

from kinematics.forward import fk
from kinematics.model import Geometry, Model

PATH_STEP = 0.01
"""Largest joint-space distance (max-norm over the coordinates, rad or m) between two configurations checked
along a path. At the LWA3's reach of about 1.05 m, 0.01 rad moves no point of the arm more than ~1 cm, less
than the thinnest collision geometry (1 cm fingers), so a collision cannot slip between two samples."""


CONTACT_TOLERANCE = 5e-4
"""Deepest penetration (m) at which an allowed contact is still *touching*: 0.5 mm, the guard ε of a
placement (`kinematics.tracking`, `mgc simulate`) — an object put down by a controller that stops within
ε of its goal touches the surface within it. Deeper is a collision, and fails the run."""


def pair(a: str, b: str) -> tuple[str, str]:
    """The canonical (sorted) form of an unordered pair of names."""
    return (a, b) if a <= b else (b, a)


@dataclass(frozen=True)
class Contact:
    """Two named objects in contact; `depth` is FCL's penetration depth (m), `point` a contact point (world),
    `allowed` whether the pair is an allowed contact (touching by design)."""

    a: str
    b: str
    depth: float
    point: tuple[float, float, float]
    allowed: bool = False

    def to_json(self) -> dict:
        return {"a": self.a, "b": self.b, "depth": self.depth, "point": list(self.point), "allowed": self.allowed}

    @property
    def collides(self) -> bool:
        """A collision: not an allowed contact, or one pressed in deeper than `CONTACT_TOLERANCE`."""
        return not self.allowed or self.depth > CONTACT_TOLERANCE


def format_contacts(contacts: Iterable[Contact]) -> str:
    """The pairs in contact as one phrase, for a message: ``"bar0 and table; screw1 and finger_left"``; an
    allowed contact pressed in too deep says how deep.

    >>> format_contacts([Contact("bar0", "table", 0.0012, (0.0, 0.0, 0.0), allowed=True),
    ...                  Contact("palm", "wall", 0.001, (0.0, 0.0, 0.0))])
    'bar0 and table (1.2 mm deep, more than the 0.5 mm an allowed contact may press in); palm and wall'
    """
    return "; ".join(f"{c.a} and {c.b}" + (f" ({c.depth * 1000:.1f} mm deep, more than the "
                                           f"{CONTACT_TOLERANCE * 1000:.1f} mm an allowed contact may press in)"
                                           if c.allowed and c.depth > CONTACT_TOLERANCE else "")
                     for c in contacts)


@dataclass(frozen=True)
class PathCheck:
    """The result of checking a path: free, or the first colliding sample (index into the input) and contacts."""

    free: bool
    index: int | None
    contacts: tuple[Contact, ...]
    samples: int


def densify(path: np.ndarray, step: float = PATH_STEP) -> tuple[np.ndarray, np.ndarray]:
    """Samples along a (K, dof) path no more than `step` apart (max-norm, linear in between), and for each
    the index of the path configuration it belongs to (a sample ends the interval leading to that index)."""
    samples, owner = [path[0]], [0]
    for k in range(1, len(path)):
        gap = float(np.max(np.abs(path[k] - path[k - 1]))) if path.shape[1] else 0.0
        pieces = max(1, int(np.ceil(gap / step)))
        for s in range(1, pieces + 1):
            samples.append(path[k - 1] + (path[k] - path[k - 1]) * (s / pieces))
            owner.append(k)
    return np.array(samples), np.array(owner)


def fcl_geometry(geom: Geometry):
    """A new FCL collision geometry for a `Geometry` (never shared: identity maps it back to its owner)."""
    if geom.kind == "box":
        return fcl.Box(*geom.size)
    if geom.kind == "cylinder":
        return fcl.Cylinder(*geom.size)
    if geom.kind == "sphere":
        return fcl.Sphere(geom.size[0])
    if geom.kind == "mesh":
        if geom.vertices is None or geom.faces is None:
            raise ValueError(f"mesh {geom.source} was not loaded (load_urdf(..., load_meshes=True))")
        bvh = fcl.BVHModel()
        bvh.beginModel(len(geom.vertices), len(geom.faces))
        bvh.addSubModel(np.asarray(geom.vertices, dtype=float), np.asarray(geom.faces, dtype=np.int32))
        bvh.endModel()
        return bvh
    raise ValueError(f"unknown geometry kind {geom.kind!r}")


def _transform(pose: np.ndarray) -> fcl.Transform:
    return fcl.Transform(np.ascontiguousarray(pose[:3, :3]), np.ascontiguousarray(pose[:3, 3]))


def adjacent_links(model: Model) -> frozenset[tuple[str, str]]:
    """Parent–child pairs of links with geometry, skipping links that have none (they join their neighbours)."""
    out = set()
    for i in range(1, len(model.links)):
        if not model.geometries[i]:
            continue
        p = int(model.parent[i])
        while p >= 0 and not model.geometries[p]:
            p = int(model.parent[p])
        if p >= 0:
            out.add(pair(model.links[i], model.links[p]))
    return frozenset(out)


class CollisionWorld:
    """FCL objects for a robot and named world objects, queried for collisions and distances.

    The world is the one stateful thing of the kinematics package (FCL objects carry their transforms); it
    holds no global state and every query names what it found. ``set_configuration(q)`` places the links.
    """

    def __init__(self, model: Model, objects: Mapping[str, tuple[Geometry, np.ndarray]] = (),
                 allowed: Iterable[tuple[str, str]] = (), joined: Iterable[tuple[str, str]] = ()):
        self.model = model
        self._names: dict[int, str] = {}          # id(fcl geometry) → object name
        self._keep: list = []                     # geometries kept alive so that their ids stay unique
        self._link_objects: list[tuple[int, fcl.CollisionObject, np.ndarray]] = []
        self._objects: dict[str, list[tuple[fcl.CollisionObject, np.ndarray]]] = {}
        self.allowed: set[tuple[str, str]] = {pair(a, b) for a, b in allowed}
        self.joined: set[tuple[str, str]] = {pair(a, b) for a, b in joined}
        self.adjacent = adjacent_links(model)
        self.manager = fcl.DynamicAABBTreeCollisionManager()
        for i, geoms in enumerate(model.geometries):
            for geom in geoms:
                obj = self._make(model.links[i], geom, np.eye(4))
                self._link_objects.append((i, obj, np.asarray(geom.origin)))
        for name, (geom, pose) in dict(objects).items():
            self.add_object(name, geom, pose)
        self.manager.setup()
        self.set_configuration(model.zero())

    # ------------------------------------------------------------------------------------------ building

    def _make(self, name: str, geom: Geometry, pose: np.ndarray) -> fcl.CollisionObject:
        shape = fcl_geometry(geom)
        self._keep.append(shape)
        self._names[id(shape)] = name
        obj = fcl.CollisionObject(shape, _transform(np.asarray(pose) @ np.asarray(geom.origin)))
        self.manager.registerObject(obj)
        return obj

    @property
    def object_names(self) -> tuple[str, ...]:
        return tuple(self._objects)

    @property
    def link_names(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(self.model.links[i] for i, _, _ in self._link_objects))

    def add_object(self, name: str, geom: Geometry, pose: np.ndarray) -> None:
        """Add a world object (box, cylinder, sphere or mesh) at a 4×4 pose; names are unique."""
        if name in self._objects or name in self.model.links:
            raise ValueError(f"collision world already has an object named {name!r}")
        obj = self._make(name, geom, pose)
        self._objects[name] = [(obj, np.asarray(geom.origin))]
        self.manager.update()

    def set_object_pose(self, name: str, pose: np.ndarray) -> None:
        for obj, origin in self._objects[name]:
            obj.setTransform(_transform(np.asarray(pose) @ origin))
        self.manager.update()

    def set_link_poses(self, poses: np.ndarray) -> None:
        """Place every link geometry from (links, 4, 4) world poses (one configuration of `fk`)."""
        for i, obj, origin in self._link_objects:
            obj.setTransform(_transform(poses[i] @ origin))
        self.manager.update()

    def set_configuration(self, q: np.ndarray) -> None:
        self.set_link_poses(fk(self.model, q))

    # ------------------------------------------------------------------------------------------ queries

    def excluded(self, a: str, b: str, allowed: Iterable[tuple[str, str]] = ()) -> bool:
        """True for pairs that never collide: one object, adjacent links, joined pairs, and allowed contacts
        (also the extra ones) — the last only while they press in no deeper than `CONTACT_TOLERANCE`."""
        p = pair(a, b)
        return (a == b or p in self.adjacent or p in self.joined or p in self.allowed
                or p in {pair(*x) for x in allowed})

    def contacts(self, allowed: Iterable[tuple[str, str]] = ()) -> tuple[Contact, ...]:
        """Every pair in contact (robot links and objects), each pair once, sorted, with its depth: allowed
        contacts (the world's and the extra `allowed`) marked so; adjacent links, one object's own
        geometries and joined pairs left out."""
        extra = {pair(*x) for x in allowed}
        request = fcl.CollisionRequest(num_max_contacts=1, enable_contact=True)
        found: dict[tuple[str, str], Contact] = {}
        names, adjacent, joined, allowed_pairs = self._names, self.adjacent, self.joined, self.allowed

        def callback(o1, o2, _data) -> bool:
            result = fcl.CollisionResult()
            if fcl.collide(o1, o2, request, result):
                for c in result.contacts:
                    a, b = names[id(c.o1)], names[id(c.o2)]
                    key = pair(a, b)
                    if a != b and key not in found and key not in adjacent and key not in joined:
                        found[key] = Contact(key[0], key[1], float(c.penetration_depth),
                                             tuple(float(v) for v in c.pos), key in allowed_pairs or key in extra)
            return False  # keep going: report every pair

        self.manager.collide(None, callback)
        return tuple(found[k] for k in sorted(found))

    def collisions(self, allowed: Iterable[tuple[str, str]] = ()) -> tuple[Contact, ...]:
        """The contacts that are collisions (`Contact.collides`): pairs not allowed, and allowed contacts
        pressed in deeper than `CONTACT_TOLERANCE`."""
        return tuple(c for c in self.contacts(allowed) if c.collides)

    def in_collision(self, allowed: Iterable[tuple[str, str]] = ()) -> bool:
        return bool(self.collisions(allowed))

    def _objects_named(self, name: str) -> list[fcl.CollisionObject]:
        if name in self._objects:
            return [o for o, _ in self._objects[name]]
        objs = [o for i, o, _ in self._link_objects if self.model.links[i] == name]
        if not objs:
            raise KeyError(f"no collision object named {name!r}")
        return objs

    def distance(self, a: str, b: str) -> float:
        """Smallest distance between two named objects (links or world objects); ≤ 0 when they overlap."""
        best = np.inf
        for oa in self._objects_named(a):
            for ob in self._objects_named(b):
                d = fcl.distance(oa, ob, fcl.DistanceRequest(), fcl.DistanceResult())
                best = min(best, float(d))
        return best

    def depth_at(self, name: str, geom: Geometry, pose: np.ndarray) -> float:
        """How deep a shape at `pose` presses into the named object (0 when they do not touch)."""
        shape = fcl_geometry(geom)
        obj = fcl.CollisionObject(shape, _transform(np.asarray(pose) @ np.asarray(geom.origin)))
        request = fcl.CollisionRequest(num_max_contacts=1, enable_contact=True)
        deepest = 0.0
        for other in self._objects_named(name):
            result = fcl.CollisionResult()
            if fcl.collide(obj, other, request, result):
                deepest = max(deepest, max(float(c.penetration_depth) for c in result.contacts))
        return deepest

    def probe(self, geom: Geometry, pose: np.ndarray, allowed: Iterable[str] = ()) -> tuple[str, ...]:
        """Names of the objects a shape at `pose` would touch (a placement probe; the shape is not added)."""
        shape = fcl_geometry(geom)
        obj = fcl.CollisionObject(shape, _transform(np.asarray(pose) @ np.asarray(geom.origin)))
        request = fcl.CollisionRequest(num_max_contacts=1, enable_contact=False)
        skip, hits = set(allowed), set()

        def callback(o1, o2, _data) -> bool:
            result = fcl.CollisionResult()
            if fcl.collide(o1, o2, request, result):
                for c in result.contacts:
                    for g in (c.o1, c.o2):
                        name = self._names.get(id(g))
                        if name is not None and g is not shape and name not in skip:
                            hits.add(name)
            return False

        self.manager.collide(obj, None, callback)
        return tuple(sorted(hits))

    def check_path(self, path: np.ndarray, step: float = PATH_STEP,
                   allowed: Iterable[tuple[str, str]] = ()) -> PathCheck:
        """Check configurations (K, dof) in order, inserting samples so that no two checked ones are more
        than `step` apart (max-norm); link poses come from one batched `fk`. Stops at the first collision."""
        samples, owner = densify(np.atleast_2d(np.asarray(path, dtype=float)), step)
        poses = fk(self.model, samples)
        for j, link_poses in enumerate(poses):
            self.set_link_poses(link_poses)
            contacts = self.collisions(allowed)
            if contacts:
                return PathCheck(False, int(owner[j]), contacts, j + 1)
        return PathCheck(True, None, (), len(samples))
