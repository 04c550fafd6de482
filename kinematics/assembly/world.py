"""The assembly's collision world: the arm, the table and the kit's parts in one FCL world (seed 001,
Section VI; DESIGN.md errata: objects joined by a screw touch by design).

Allowed contacts (`allowed_contacts`, touching within `kinematics.CONTACT_TOLERANCE`): a bar and the table
(it rests on it), two bars joined by a screw (stacked), and the part being grasped or released with the
fingers and palm (`AssemblyWorld.hand_contacts`). Joined pairs (`joined_contacts`, any depth): a screw and
the bars it joins (its shaft through their holes, which the boxes of the bars do not have) and a screw and the
table (the shaft reaches below the bars). `AssemblyWorld.check_placement`
probes a part at its planned pose; `AssemblyWorld.check_path` checks an arm path — with the carried part
moving with the hand — at samples no more than `kinematics.PATH_STEP` apart. `check_placements` places the parts in
Fig. 13's order (`placement_order`) and reports every placement that collides. `Gripper` is the hand that
touches the parts: its links and how far its fingers close on each part.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

import numpy as np

from dsl.assembly import SCREW, ConnectionGraph, Kit, ObjectId

from kinematics.assembly.coordinates import grip_half_width, part_geometry, part_name
from kinematics.collision import CollisionWorld, PathCheck, densify, pair
from kinematics.forward import fk
from kinematics.model import Model

PALM = "palm"
"""The link between the fingers: it may touch the part being grasped or released, as the fingers may."""


@dataclass(frozen=True, eq=False)
class Gripper:
    """The hand that grasps the parts: the `tcp` link, the `arm` coordinates that move it, the one `finger`
    coordinate (both fingers move with it, mirrored), the finger links, and `inner`, the distance (m) of each
    finger's inner face from the finger frame (so fingers at value ``w`` grip a part ``2 (w + inner)`` wide).
    """

    tcp: int
    arm: np.ndarray
    finger: int
    fingers: tuple[str, ...]
    inner: float
    finger_lower: float

    @staticmethod
    def of(model: Model) -> "Gripper":
        """The gripper of an arm whose TCP link is ``tcp`` and whose one coordinate outside the TCP's chain
        moves the fingers (the LWA3 of ``grammars/robots``)."""
        tcp = model.link_index("tcp")
        arm = model.chain_dofs(tcp)
        finger = [d for d in range(model.dof) if d not in set(arm.tolist())][0]
        fingers = tuple(model.links[i] for i in range(len(model.links)) if model.q_index[i] == finger)
        left = model.geometries[model.link_index(fingers[0])][0]
        inner = abs(float(left.origin[1, 3])) - left.size[1] / 2
        return Gripper(tcp, arm, finger, fingers, inner, float(model.lower[finger]))

    @property
    def hand_links(self) -> tuple[str, ...]:
        """The links that touch a part being grasped or released: the fingers and the palm."""
        return self.fingers + (PALM,)

    def closed_on(self, obj: ObjectId, kind: str, kit: Kit) -> float:
        """The finger value at which the fingers touch `obj` (a bar's width, a screw head's diameter), never
        below the finger's lower limit."""
        return max(self.finger_lower, grip_half_width(obj, kind, kit) - self.inner)


def allowed_contacts(graph: ConnectionGraph, table: str = "table") -> frozenset[tuple[str, str]]:
    """Contacts by design that touch (within `kinematics.CONTACT_TOLERANCE`): every bar on the table, bars
    joined by a screw (stacked)."""
    out = {pair(part_name(o), table) for o, _ in graph.objects if o.type != SCREW}
    by_screw: dict[ObjectId, list[ObjectId]] = {}
    for c in graph.connections:
        by_screw.setdefault(c.screw, []).append(c.bar)
    for bars in by_screw.values():
        for i, a in enumerate(bars):
            for b in bars[i + 1:]:
                out.add(pair(part_name(a), part_name(b)))
    return frozenset(out)


def joined_contacts(graph: ConnectionGraph, table: str = "table") -> frozenset[tuple[str, str]]:
    """Pairs that interpenetrate by design: each screw with the bars it joins and with the table."""
    out = {pair(part_name(o), table) for o, _ in graph.objects if o.type == SCREW}
    out |= {pair(part_name(c.screw), part_name(c.bar)) for c in graph.connections}
    return frozenset(out)


class AssemblyWorld:
    """The arm and the kit's parts in one FCL world (see the module docstring)."""

    def __init__(self, model: Model, graph: ConnectionGraph, kit: Kit, poses: Mapping[ObjectId, np.ndarray],
                 hand_links: Iterable[str] = ()):
        self.model, self.graph, self.kit = model, graph, kit
        self.kinds = graph.kinds
        self.geometry = {o: part_geometry(o, k, kit) for o, k in graph.objects}
        self.names = {o: part_name(o) for o, _ in graph.objects}
        self.allowed = allowed_contacts(graph)
        self.joined = joined_contacts(graph)
        self.hand_links = tuple(hand_links)
        self.world = CollisionWorld(model, {self.names[o]: (self.geometry[o], np.asarray(poses[o]))
                                            for o, _ in graph.objects}, allowed=self.allowed, joined=self.joined)
        self.poses = {o: np.array(p, dtype=float) for o, p in poses.items()}

    def set_part(self, obj: ObjectId, transform: np.ndarray) -> None:
        """Move part `obj` to the 4×4 frame `transform` (where it now lies)."""
        self.poses[obj] = np.array(transform, dtype=float)
        self.world.set_object_pose(self.names[obj], transform)

    def hand_contacts(self, obj: ObjectId | None) -> frozenset[tuple[str, str]]:
        """The contacts allowed between part `obj` and the hand's links (none for None)."""
        return frozenset() if obj is None else frozenset(pair(self.names[obj], l) for l in self.hand_links)

    def check_placement(self, obj: ObjectId, transform: np.ndarray) -> tuple[str, ...]:
        """Names of the objects (parts, table, arm links) a part at `transform` would collide with, leaving
        out its allowed contacts."""
        name = self.names[obj]
        hits = self.world.probe(self.geometry[obj], transform, allowed=(name,))
        return tuple(h for h in hits if pair(name, h) not in self.allowed and pair(name, h) not in self.joined)

    def check_path(self, path: np.ndarray, carried: tuple[ObjectId, np.ndarray] | None = None,
                   touching: ObjectId | None = None) -> PathCheck:
        """Check an arm path (K, dof); `carried` (part, TCP-to-part transform) moves with the hand;
        `touching` is a part the fingers may touch (the one about to be grasped or just released)."""
        samples, owner = densify(np.atleast_2d(np.asarray(path, dtype=float)))
        poses = fk(self.model, samples)
        tcp = self.model.link_index("tcp")
        allowed = set(self.hand_contacts(touching))
        if carried is not None:
            allowed |= self.hand_contacts(carried[0])
        name = self.names[carried[0]] if carried is not None else None
        try:
            for j in range(len(samples)):
                self.world.set_link_poses(poses[j])
                if carried is not None:
                    self.world.set_object_pose(name, poses[j, tcp] @ carried[1])
                contacts = self.world.collisions(allowed)
                if contacts:
                    return PathCheck(False, int(owner[j]), contacts, j + 1)
            return PathCheck(True, None, (), len(samples))
        finally:
            if carried is not None:
                self.world.set_object_pose(name, self.poses[carried[0]])


def placement_order(connections: Sequence) -> tuple[ObjectId, ...]:
    """The order in which Fig. 13 places parts for a string of connections: for each symbol its screw o_i if
    not yet placed, then its bar o_k if not yet placed."""
    out: list[ObjectId] = []
    for c in connections:
        for o in (c.screw, c.bar):
            if o not in out:
                out.append(o)
    return tuple(out)


def check_placements(world: AssemblyWorld, order: Sequence[ObjectId],
                     planned: Mapping[ObjectId, np.ndarray]) -> list[tuple[ObjectId, tuple[str, ...]]]:
    """Place the parts at their planned poses one after another (the others where they lie) and report every
    part whose placement collides, with the names it collides with. The world is restored afterwards."""
    before = {o: p.copy() for o, p in world.poses.items()}
    out = []
    try:
        for o in order:
            hits = world.check_placement(o, planned[o])
            if hits:
                out.append((o, hits))
            world.set_part(o, planned[o])
    finally:
        for o, p in before.items():
            world.set_part(o, p)
    return out
