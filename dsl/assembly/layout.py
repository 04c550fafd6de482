"""Planar layout of an assembly: where every part lies once its connection graph is built.

Seed 001, Section VI.B in the corrected form (DESIGN.md, "Seed errata"): a screw joining hole ``ℓ`` of bar
``k`` and hole ``p`` of bar ``m`` forces ``pose_k(hole ℓ) = pose_m(hole p)``; positions *and* orientations of
all bars are solved together, so closed loops (Fig. 8's triangle of three bars) close. Bars are placed by a
breadth-first walk that gives each new bar a heading relative to the bar it joins (the free directions of a
tree), then every loop constraint is solved at once with `scipy.optimize.least_squares`. Several candidate
headings are tried so that no screw ends up over a hole it does not join (the vision pipeline would read that
as a connection) and no two unjoined bars overlap.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from typing import Mapping

from dsl.assembly.graph import ConnectionGraph, ObjectId
from dsl.assembly.kit import BAR, E_LAYOUT, SCREW, BarKind, Kit
from dsl.core import MgError

@dataclass(frozen=True)
class Pose:
    """Planar pose of a part lying on the table: centre (x, y), heading `theta` of the bar's +x axis, and
    `z`, the height of the part's underside above the table (bars stack at screws)."""

    x: float
    y: float
    theta: float = 0.0
    z: float = 0.0

    def __post_init__(self) -> None:
        for name in ("x", "y", "theta", "z"):
            object.__setattr__(self, name, float(getattr(self, name)))

    def apply(self, u: float, v: float = 0.0) -> tuple[float, float]:
        """The table position of the point at local coordinates (u, v)."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return (self.x + c * u - s * v, self.y + s * u + c * v)

    def to_json(self) -> dict:
        return {"x": self.x, "y": self.y, "theta": self.theta, "z": self.z}


def point_position(pose: Pose, obj: ObjectId, point: int, kit: Kit, kind: str | None = None
                   ) -> tuple[float, float]:
    """Where connection point `point` of an object at `pose` lies on the table."""
    if obj.type == SCREW:
        return (pose.x, pose.y)
    return pose.apply(kit.bar(kind or kit.default_bar).holes[point])


def bar_pose(bar: BarKind, holes: Mapping[int, tuple[float, float]], theta: float | None = None,
             z: float = 0.0) -> Pose:
    """The pose of a bar from where its screws are: ``holes`` maps hole numbers to table positions.

    Two or more holes fix the pose (a least-squares rigid fit of the holes' offsets, so a measured set is
    averaged); one hole needs the heading `theta`. Example: holes 0 and 1 of a bar3 at (0, 0) and (0.09, 0)
    give the pose (0.045, 0, 0).
    """
    if not holes:
        raise ValueError("bar_pose needs the position of at least one hole")
    if len(holes) == 1:
        if theta is None:
            raise ValueError("one hole fixes a bar's pose only with its heading")
        (r, (x, y)), = holes.items()
        off = bar.holes[r]
        return Pose(x - math.cos(theta) * off, y - math.sin(theta) * off, theta, z)
    local = [(bar.holes[r], 0.0) for r in holes]
    world = list(holes.values())
    lx = sum(p[0] for p in local) / len(local)
    wx = sum(p[0] for p in world) / len(world)
    wy = sum(p[1] for p in world) / len(world)
    sxx = sum((a[0] - lx) * (b[0] - wx) for a, b in zip(local, world))
    sxy = sum((a[0] - lx) * (b[1] - wy) for a, b in zip(local, world))
    heading = math.atan2(sxy, sxx)
    c, s = math.cos(heading), math.sin(heading)
    return Pose(wx - c * lx, wy - s * lx, heading, z)


LAYOUT_ATTEMPTS = 14
"""Different start headings tried before the layout with the fewest conflicts is returned; each attempt is
one breadth-first placement and one least-squares solve, so the cost is linear in this number."""

CLOSURE_TOLERANCE = 1e-6
"""Largest distance (m) between two holes one screw joins for a loop to count as closed."""

_HEADINGS = (90, -90, 60, -60, 120, -120, 45, -45, 135, -135, 30, -30, 150, -150)
_COMPONENT_GAP = 0.05
RIGHT_ANGLE_WEIGHT = 0.01
"""Weight (metres of closure error per unit cosine) of the preference for right angles between joined bars.

Rigid loops (Fig. 8's triangle) do not depend on it: the second, exact solve closes them. Loops that can flex
(four or more bars) keep the shape nearest to right angles instead of wherever the first guess folded them."""
_COLLINEAR_GAP = 0.06
"""Bars in line with a smaller gap between their ends look like one longer bar from above."""
_LOOSE_SPACING = 0.03


def _attachments(graph: ConnectionGraph):
    by_screw: dict[ObjectId, list[tuple[ObjectId, int]]] = {}
    by_bar: dict[ObjectId, list[tuple[ObjectId, int]]] = {}
    for c in sorted(graph.connections):
        by_screw.setdefault(c.screw, []).append((c.bar, c.target.point))
        by_bar.setdefault(c.bar, []).append((c.screw, c.target.point))
    return by_screw, by_bar


def _components(bars: list[ObjectId], by_screw, by_bar) -> list[list[ObjectId]]:
    seen: set[ObjectId] = set()
    out = []
    for root in bars:
        if root in seen:
            continue
        comp, queue = [], deque([root])
        seen.add(root)
        while queue:
            b = queue.popleft()
            comp.append(b)
            for s, _ in by_bar.get(b, []):
                for other, _ in by_screw[s]:
                    if other not in seen:
                        seen.add(other)
                        queue.append(other)
        out.append(comp)
    return out


def _segment_distance(p1, p2, q1, q2) -> float:
    """Smallest distance between segments p1p2 and q1q2 in the plane."""
    def point_seg(p, a, b):
        ab = b - a
        t = float(np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-12), 0.0, 1.0))
        return float(np.linalg.norm(p - (a + t * ab)))

    d1, d2 = p2 - p1, q2 - q1
    cross = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(cross) > 1e-12:
        t = ((q1 - p1)[0] * d2[1] - (q1 - p1)[1] * d2[0]) / cross
        u = ((q1 - p1)[0] * d1[1] - (q1 - p1)[1] * d1[0]) / cross
        if 0 <= t <= 1 and 0 <= u <= 1:
            return 0.0
    return min(point_seg(p1, q1, q2), point_seg(p2, q1, q2), point_seg(q1, p1, p2), point_seg(q2, p1, p2))


def _line_offset(p1, p2, q1, q2) -> float:
    """Largest distance of q1, q2 from the infinite line through p1 and p2."""
    u = (p2 - p1) / np.linalg.norm(p2 - p1)
    return max(abs(float((q - p1)[0] * u[1] - (q - p1)[1] * u[0])) for q in (q1, q2))


def layout_conflicts(graph: ConnectionGraph, poses: dict[ObjectId, Pose], kit: Kit) -> list[str]:
    """Why a layout would be misread: a screw over a hole it does not join, screws on top of each other,
    unjoined bars that overlap, or joined bars lying along one line. Only objects in `poses` count."""
    kinds = graph.kinds
    by_screw, _ = _attachments(graph)
    out: list[str] = []
    screws = [o for o in poses if o.type == SCREW]
    bars = [o for o in poses if o.type == BAR]
    for s in screws:
        joined = set(by_screw.get(s, []))
        sp = np.array(point_position(poses[s], s, 0, kit))
        for b in bars:
            for h in range(len(kit.bar(kinds[b]).holes)):
                if (b, h) in joined:
                    continue
                hp = np.array(point_position(poses[b], b, h, kit, kinds[b]))
                if np.linalg.norm(sp - hp) < kit.clearance:
                    out.append(f"screw {s} lies over hole {b}-{h}")
        for t in screws:
            if t > s and np.linalg.norm(sp - np.array(point_position(poses[t], t, 0, kit))) < kit.clearance:
                out.append(f"screws {s} and {t} overlap")
    shared = {}
    for s, att in by_screw.items():
        for i, (a, _) in enumerate(att):
            for b, _ in att[i + 1:]:
                shared[frozenset((a, b))] = True
    for i, a in enumerate(bars):
        ka = kit.bar(kinds[a])
        pa, qa = (np.array(poses[a].apply(-ka.length / 2)), np.array(poses[a].apply(ka.length / 2)))
        for b in bars[i + 1:]:
            kb = kit.bar(kinds[b])
            pb, qb = (np.array(poses[b].apply(-kb.length / 2)), np.array(poses[b].apply(kb.length / 2)))
            gap = _segment_distance(pa, qa, pb, qb)
            near = gap < (ka.width + kb.width) / 2 + 0.005
            angle = abs(math.remainder(poses[a].theta - poses[b].theta, math.pi))
            if not near:
                offset = min(_line_offset(pa, qa, pb, qb), _line_offset(pb, qb, pa, qa))
                if angle < math.radians(25) and offset < 2 * (ka.width + kb.width) and gap < _COLLINEAR_GAP:
                    out.append(f"bars {a} and {b} lie along one line")
                continue
            if frozenset((a, b)) not in shared:
                out.append(f"bars {a} and {b} overlap without a screw")
            elif angle < math.radians(25):
                out.append(f"bars {a} and {b} lie along one line")
    return out


def _solve_component(comp, graph, kit, by_screw, by_bar, attempt):
    """One breadth-first placement (headings rotated by `attempt`) closed by least squares."""
    kinds = graph.kinds
    headings = _HEADINGS[attempt % len(_HEADINGS):] + _HEADINGS[:attempt % len(_HEADINGS)]
    root = comp[0]
    poses: dict[ObjectId, Pose] = {root: Pose(0.0, 0.0, 0.0)}
    queue = deque([root])
    while queue:
        a = queue.popleft()
        for s, ha in by_bar.get(a, []):
            px, py = point_position(poses[a], a, ha, kit, kinds[a])
            for b, hb in by_screw[s]:
                if b in poses:
                    continue
                best, best_n = None, None
                for deg in headings:
                    theta = poses[a].theta + math.radians(deg)
                    off = kit.bar(kinds[b]).holes[hb]
                    cand = Pose(px - math.cos(theta) * off, py - math.sin(theta) * off, theta)
                    trial = dict(poses)
                    trial[b] = cand
                    n = len(layout_conflicts(graph, _with_screws(trial, graph, kit, by_screw),
                                             kit))
                    if best_n is None or n < best_n:
                        best, best_n = cand, n
                    if n == 0:
                        break
                poses[b] = best
                queue.append(b)
    movable = [b for b in comp if b != root]
    loops = [(s, att) for s, att in by_screw.items() if len(att) > 1 and att[0][0] in poses]
    residual = 0.0
    if movable and loops:
        index = {b: i for i, b in enumerate(movable)}

        def pose_of(b, v):
            if b == root:
                return poses[root]
            i = index[b]
            return Pose(v[3 * i], v[3 * i + 1], v[3 * i + 2])

        def fun(v):
            res = []
            for s, att in loops:
                b0, h0 = att[0]
                p0 = point_position(pose_of(b0, v), b0, h0, kit, kinds[b0])
                for b, h in att[1:]:
                    p = point_position(pose_of(b, v), b, h, kit, kinds[b])
                    res.extend((p[0] - p0[0], p[1] - p0[1]))
            return np.array(res)

        def right_angles(v):
            """Small pull toward right angles between bars sharing a screw (see `RIGHT_ANGLE_WEIGHT`)."""
            res = []
            for s, att in loops:
                t0 = pose_of(att[0][0], v).theta
                res.extend(RIGHT_ANGLE_WEIGHT * math.cos(pose_of(b, v).theta - t0) for b, _ in att[1:])
            return np.array(res)

        x0 = np.array([c for b in movable for c in (poses[b].x, poses[b].y, poses[b].theta)])
        if fun(x0).size:
            # A loop of four or more bars can flex; first settle near right angles, then close the loops exactly
            # from there, so a square of bars is laid out square rather than as a thin rhombus.
            # The breadth-first placement already satisfies every tree connection exactly (and its headings
            # were chosen to avoid layouts the camera misreads); only a loop it left open is reshaped.
            start = x0
            if np.max(np.abs(fun(x0))) > CLOSURE_TOLERANCE:
                start = least_squares(lambda v: np.concatenate([fun(v), right_angles(v)]), x0, method="trf",
                                      max_nfev=2000).x
            sol = least_squares(fun, start, method="trf", xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=2000)
            residual = float(np.max(np.abs(sol.fun))) if sol.fun.size else 0.0
            for b in movable:
                poses[b] = pose_of(b, sol.x)
    return poses, residual


def _with_screws(bar_poses, graph, kit, by_screw) -> dict[ObjectId, Pose]:
    kinds = graph.kinds
    out = dict(bar_poses)
    for s, att in by_screw.items():
        pts = [point_position(bar_poses[b], b, h, kit, kinds[b]) for b, h in att if b in bar_poses]
        if pts:
            out[s] = Pose(float(np.mean([p[0] for p in pts])), float(np.mean([p[1] for p in pts])))
    return out


def _stack(poses: dict[ObjectId, Pose], graph: ConnectionGraph, kit: Kit, by_screw) -> dict[ObjectId, Pose]:
    """Heights: a bar lies on the highest lower-numbered bar it shares a screw with; a screw's head sits on
    the top bar it joins."""
    kinds = graph.kinds
    top: dict[ObjectId, float] = {}
    out = dict(poses)
    for b in sorted(o for o in poses if o.type == BAR):
        z = 0.0
        for s, att in by_screw.items():
            if any(o == b for o, _ in att):
                z = max([z] + [top[o] for o, _ in att if o < b and o in top])
        top[b] = z + kit.bar(kinds[b]).thickness
        out[b] = Pose(poses[b].x, poses[b].y, poses[b].theta, z)
    for s in (o for o in poses if o.type == SCREW):
        z = max([0.0] + [top[b] for b, _ in by_screw.get(s, []) if b in top])
        out[s] = Pose(poses[s].x, poses[s].y, 0.0, z)
    return out


def plan_layout(graph: ConnectionGraph, kit: Kit, origin: Pose = Pose(0.0, 0.0)) -> dict[ObjectId, Pose]:
    """Poses of every object of `graph` when it is fully built, with the first bar's frame at `origin`.

    Separate sub-assemblies are laid side by side; screws joined to nothing lie in a row below. A loop that
    cannot close (for example a triangle whose sides cannot meet) raises `MgError` (E804). Example: for
    Fig. 8's triangle every screw lies at the same point of both bars it joins.
    """
    by_screw, by_bar = _attachments(graph)
    bars = sorted(o for o, _ in graph.objects if o.type == BAR)
    loose = sorted(o for o, _ in graph.objects if o.type == SCREW and o not in by_screw)
    layout: dict[ObjectId, Pose] = {}
    cursor = 0.0
    for comp in _components(bars, by_screw, by_bar):
        best = None
        for attempt in range(LAYOUT_ATTEMPTS):
            bar_poses, residual = _solve_component(comp, graph, kit, by_screw, by_bar, attempt)
            poses = _with_screws(bar_poses, graph, kit, by_screw)
            poses = {o: p for o, p in poses.items() if o in bar_poses or
                     any(b in bar_poses for b, _ in by_screw.get(o, []))}
            closed = residual <= CLOSURE_TOLERANCE
            score = (not closed, len(layout_conflicts(graph, poses, kit)))
            if best is None or score < best[0]:
                best = (score, poses, residual)
            if score == (False, 0):
                break
        (failed, _), poses, residual = best
        if failed:
            raise MgError(f"the connection graph cannot be laid out flat: a loop through bar {comp[0]} "
                          f"misses closing by {residual * 1000:.1f} mm", code=E_LAYOUT)
        xs = [x for o, p in poses.items() for x in _extent_x(o, p, graph, kit)]
        shift = cursor - min(xs)
        layout.update({o: Pose(p.x + shift, p.y, p.theta) for o, p in poses.items()})
        cursor += (max(xs) - min(xs)) + _COMPONENT_GAP
    if layout:
        low = max(p.y for p in layout.values()) + _LOOSE_SPACING
    else:
        low = 0.0
    for i, s in enumerate(loose):
        layout[s] = Pose(i * _LOOSE_SPACING, low)
    if layout and bars:
        first = layout[bars[0]]
        base = Pose(first.x, first.y, first.theta)
        layout = {o: _relative(base, p) for o, p in layout.items()}
    layout = {o: _compose(origin, p) for o, p in layout.items()}
    return _stack(layout, graph, kit, by_screw)


def _extent_x(o: ObjectId, p: Pose, graph: ConnectionGraph, kit: Kit) -> list[float]:
    if o.type == BAR:
        half = kit.bar(graph.kind(o)).length / 2
        return [p.apply(-half)[0], p.apply(half)[0]]
    return [p.x]


def _relative(base: Pose, p: Pose) -> Pose:
    c, s = math.cos(-base.theta), math.sin(-base.theta)
    dx, dy = p.x - base.x, p.y - base.y
    return Pose(c * dx - s * dy, s * dx + c * dy, math.remainder(p.theta - base.theta, 2 * math.pi), p.z)


def _compose(base: Pose, p: Pose) -> Pose:
    x, y = base.apply(p.x, p.y)
    return Pose(x, y, math.remainder(base.theta + p.theta, 2 * math.pi), p.z)
