"""Scripted demonstrations: a string of connection symbols → what lies where in every frame.

The final poses come from `dsl.assembly.plan_layout`. Parts start in a parts area (bars in a row along the
far edge of the table, screws in a column on the right); a hand entering from the near edge carries one
part at a time to the assembly. A part joins at its final pose unless that would make a second connection
in the same instant (Fig. 8's triangle: the last bar's far hole would land on a screw before the symbol
that joins them); then it is put down swung about the joint it makes, and the symbol that closes the
connection is the hand turning that part (with whatever is fixed to it) into place. Each frame records the
poses, the hand, the carried parts and the connections made so far: the ground truth of the recording.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dsl.assembly import (BAR, SCREW, Connection, ConnectionGraph, Kit, ObjectId, PointRef, Pose,
                          canonical_symbols,
                          format_symbol, graph_from_symbols, parse_symbol, plan_layout,
                          point_position)
from dsl.assembly import layout_conflicts
from dsl.core import MgError

from vision.camera import CameraPose, Intrinsics

E_SCRIPT = "E811"
"""A sequence the scripted demonstrator cannot perform one connection at a time, or that does not fit in view."""

SWING_ANGLES = (35.0, -35.0, 55.0, -55.0, 75.0, -75.0)
"""Degrees a part is turned about its joint when its final pose would make two connections at once."""

HOLD_HEIGHT = 0.03
"""Height (m) of the underside of a carried part."""


@dataclass(frozen=True)
class ScriptOptions:
    """Timing of the scripted demonstration, in frames, and the seed of its random placements."""

    seed: int = 0
    start_frames: int = 3
    approach_frames: int = 2
    carry_frames: int = 3
    retract_frames: int = 2
    idle_frames: int = 3
    hand: bool = True
    parts_gap: float | None = None
    """None: the parts area spreads the parts out; a number (m): bars lie side by side and screws in a row,
    that far apart (touching parts, down to a few millimetres)."""


@dataclass(frozen=True)
class Hand:
    """The occluder: a palm at (x, y) whose top is `height` above the table, an arm to the shoulder."""

    x: float
    y: float
    height: float


@dataclass(frozen=True)
class FrameState:
    poses: tuple[Pose, ...]
    hand: Hand | None
    carried: tuple[int, ...]
    connections: tuple[str, ...]
    symbol: str | None = None


@dataclass(frozen=True)
class Scene:
    objects: tuple[tuple[ObjectId, str], ...]
    frames: tuple[FrameState, ...]
    sequence: tuple[str, ...]
    shoulder: tuple[float, float]
    final: dict = field(compare=False, default_factory=dict)


def _rot(pivot: tuple[float, float], angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    px, py = pivot
    return np.array([[c, -s, px - c * px + s * py], [s, c, py - s * px - c * py], [0.0, 0.0, 1.0]])


def _angle(t: np.ndarray) -> float:
    return math.atan2(t[1, 0], t[0, 0])


def _under(t: np.ndarray, p: Pose) -> Pose:
    x, y, _ = t @ np.array([p.x, p.y, 1.0])
    return Pose(x, y, math.remainder(p.theta + _angle(t), 2 * math.pi), p.z)


def _interp_rigid(a: np.ndarray, b: np.ndarray, lam: float) -> np.ndarray:
    """The rigid motion a fraction `lam` of the way from `a` to `b` (a rotation about its fixed point)."""
    d = b @ np.linalg.inv(a)
    phi = _angle(d)
    if abs(phi) < 1e-9:
        step = np.eye(3)
        step[:2, 2] = lam * d[:2, 2]
        return step @ a
    fixed = np.linalg.solve(np.eye(2) - d[:2, :2], d[:2, 2])
    return _rot((fixed[0], fixed[1]), lam * phi) @ a


class _Planner:
    """Turns the symbols into moves while keeping every intermediate state free of accidental connections."""

    def __init__(self, graph: ConnectionGraph, final: dict[ObjectId, Pose], parts: dict[ObjectId, Pose],
                 kit: Kit):
        self.graph, self.final, self.kit = graph, final, kit
        self.current = dict(parts)
        self.group: dict[ObjectId, int] = {}
        self.transform: dict[int, np.ndarray] = {}
        self.made: list[Connection] = []
        self.moves: list[tuple] = []

    def _bad(self, poses: dict[ObjectId, Pose], made: list[Connection]) -> tuple[int, int]:
        g = ConnectionGraph(self.graph.objects, frozenset(made))
        found = layout_conflicts(g, poses, self.kit)
        bad = sum(("lies over hole" in c) or c.startswith("screws") for c in found)
        return bad, len(found) - bad

    def _placed(self) -> dict[ObjectId, Pose]:
        return {o: self.current[o] for o in self.group}

    def _new_group(self, t: np.ndarray) -> int:
        gid = len(self.transform)
        self.transform[gid] = t
        return gid

    def place(self, o: ObjectId, ref: np.ndarray, pivot: tuple[float, float] | None, made: list[Connection],
              index: int, symbol: str | None, join: int | None) -> None:
        candidates = [(ref, join)]
        if pivot is not None and o.type == BAR:
            candidates += [(ref @ _rot(pivot, math.radians(a)), None) for a in SWING_ANGLES]
        best = None
        for t, gid in candidates:
            trial = self._placed()
            trial[o] = _under(t, self.final[o])
            score = self._bad(trial, made)
            if best is None or score < best[0]:
                best = (score, t, gid)
            if score == (0, 0):
                break
        (bad, _), t, gid = best
        if bad:
            raise MgError(f"symbol {index + 1} ({symbol}) cannot be shown on its own: putting {o} down "
                          "would make another connection at the same time", code=E_SCRIPT)
        self.group[o] = gid if gid is not None else self._new_group(t)
        start = self.current[o]
        self.current[o] = _under(t, self.final[o])
        self.moves.append(("place", (o,), {o: start}, {o: self.current[o]}, symbol))

    def turn(self, moving: int, target: int, index: int, symbol: str) -> None:
        members = tuple(sorted(o for o, g in self.group.items() if g == moving))
        start = {o: self.current[o] for o in members}
        a, b = self.transform[moving], self.transform[target]
        for o in members:
            self.group[o] = target
            self.current[o] = _under(b, self.final[o])
        self.moves.append(("turn", members, start, {o: self.current[o] for o in members}, symbol, a, b))
        if self._bad(self._placed(), self.made)[0]:
            raise MgError(f"symbol {index + 1} ({symbol}) cannot be shown on its own: turning {members[0]} "
                          "into place makes another connection at the same time", code=E_SCRIPT)

    def connect(self, index: int, c: Connection) -> None:
        s, b, h = c.screw, c.bar, c.target.point
        kinds = self.graph.kinds
        joint = point_position(self.final[b], b, h, self.kit, kinds[b])
        symbol = format_symbol(c)
        made = self.made + [c]
        if s not in self.group:
            if b not in self.group:
                self.place(b, np.eye(3), joint, self.made, index, None, None)
            self.made = made
            self.place(s, self.transform[self.group[b]], None, made, index, symbol, self.group[b])
        elif b not in self.group:
            self.made = made
            self.place(b, self.transform[self.group[s]], joint, made, index, symbol, self.group[s])
        else:
            self.made = made
            gs, gb = self.group[s], self.group[b]
            if gs == gb:
                raise MgError(f"symbol {index + 1} ({symbol}) joins parts that are already held together",
                              code=E_SCRIPT)
            moving, target = (gb, gs) if not np.allclose(self.transform[gb], np.eye(3)) else (gs, gb)
            self.turn(moving, target, index, symbol)


def _packed_parts(bars, screws, kinds, kit: Kit, view, gap: float, rng) -> dict[ObjectId, Pose]:
    """Bars side by side across the far edge and screws in a row below them, `gap` metres apart."""
    xmin, xmax, ymin, ymax = view
    parts: dict[ObjectId, Pose] = {}
    x = xmin + 0.06
    longest = max((kit.bar(kinds[b]).length for b in bars), default=0.0)
    for b in bars:
        bar = kit.bar(kinds[b])
        x += bar.width / 2
        parts[b] = Pose(x, ymax - 0.03 - longest / 2, math.pi / 2 + rng.uniform(-0.005, 0.005))
        x += bar.width / 2 + gap
    d = kit.screw.head_diameter
    x = xmin + 0.06 + d / 2
    y = ymax - 0.06 - longest - d / 2
    for s in screws:
        parts[s] = Pose(x, y)
        x += d + gap
    if (bars and parts[bars[-1]].x > xmax - 0.05) or (screws and parts[screws[-1]].x > xmax - 0.05):
        raise MgError(f"{len(bars)} bars and {len(screws)} screws do not fit along the parts row; raise "
                      "--camera-height", code=E_SCRIPT)
    return parts


def _parts_area(objects, kit: Kit, view, rng, gap: float | None = None) -> dict[ObjectId, Pose]:
    xmin, xmax, ymin, ymax = view
    parts: dict[ObjectId, Pose] = {}
    bars = [o for o, _ in objects if o.type == BAR]
    screws = [o for o, _ in objects if o.type == SCREW]
    if gap is not None:
        return _packed_parts(bars, screws, dict(objects), kit, view, gap, rng)
    for i, b in enumerate(bars):
        x = xmin + 0.09 + i * 0.14
        stagger = -0.045 * (i % 2)   # neighbours never line up into what looks like one longer bar
        parts[b] = Pose(x + rng.uniform(-0.01, 0.01), ymax - 0.07 + stagger + rng.uniform(-0.005, 0.005),
                        (0.35 if i % 2 else -0.35) + rng.uniform(-0.15, 0.15))
    for i, s in enumerate(screws):
        parts[s] = Pose(xmax - 0.06 + rng.uniform(-0.005, 0.005), ymax - 0.16 - i * 0.04 + rng.uniform(-0.004, 0.004))
    if bars and parts[bars[-1]].x > xmax - 0.15:
        raise MgError(f"{len(bars)} bars do not fit along the parts row; raise --camera-height", code=E_SCRIPT)
    if screws and parts[screws[-1]].y < ymin + 0.05:
        raise MgError(f"{len(screws)} screws do not fit in the parts column; raise --camera-height",
                      code=E_SCRIPT)
    return parts


def script(sequence, kit: Kit, camera: CameraPose, intrinsics: Intrinsics,
           options: ScriptOptions = ScriptOptions(), kinds=None) -> Scene:
    """The frames of one scripted demonstration of `sequence` (connection symbols, in order); `kinds` maps
    bars (`ObjectId`) to bar kinds other than the kit's default."""
    rng = np.random.default_rng(options.seed)
    conns = [parse_symbol(c) if isinstance(c, str) else c for c in sequence]
    graph = graph_from_symbols(conns, kit, kinds)
    view = camera.visible_table(intrinsics)
    xmin, xmax, ymin, ymax = view
    centre = ((xmin + 0.05 + xmax - 0.13) / 2, (ymin + 0.05 + ymax - 0.14) / 2)
    spin = rng.uniform(-math.pi, math.pi)
    local = plan_layout(graph, kit, Pose(0.0, 0.0, spin))
    pts = []
    for o, p in local.items():
        if o.type == BAR:
            half = kit.bar(graph.kind(o)).length / 2
            pts += [p.apply(-half), p.apply(half)]
        else:
            pts.append((p.x, p.y))
    lo, hi = np.min(pts, axis=0), np.max(pts, axis=0)
    shift = np.array(centre) - (lo + hi) / 2
    if (hi - lo)[0] > (xmax - xmin) - 0.3 or (hi - lo)[1] > (ymax - ymin) - 0.3:
        raise MgError("the assembly does not fit in view; raise --camera-height", code=E_SCRIPT)
    final = {o: Pose(p.x + shift[0], p.y + shift[1], p.theta, p.z) for o, p in local.items()}
    parts = _parts_area(graph.objects, kit, view, rng, options.parts_gap)
    planner = _Planner(graph, final, parts, kit)
    for i, c in enumerate(conns):
        planner.connect(i, c)
    order = [o for o, _ in graph.objects]
    shoulder = (centre[0], ymin - 0.35)
    frames = _frames(planner.moves, order, parts, shoulder, kit, graph, options)
    return Scene(tuple(graph.objects), tuple(frames), tuple(format_symbol(c) for c in conns), shoulder, final)


def _frames(moves, order, parts, shoulder, kit: Kit, graph: ConnectionGraph, options: ScriptOptions):
    index = {o: i for i, o in enumerate(order)}
    current = dict(parts)
    made: list[str] = []
    out: list[FrameState] = []

    def state(hand, carried=(), symbol=None, override=None):
        poses = dict(current)
        poses.update(override or {})
        out.append(FrameState(tuple(poses[o] for o in order), hand if options.hand else None,
                              tuple(index[o] for o in carried), tuple(made), symbol))

    def top(objs, poses) -> float:
        tops = []
        for o in objs:
            p = poses[o]
            tops.append(p.z + (kit.bar(graph.kind(o)).thickness if o.type == BAR else kit.screw.head_height))
        return max(tops)

    def lerp(a, b, t):
        return (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)

    for _ in range(options.start_frames):
        state(None)
    for move in moves:
        kind, objs, start, end, symbol = move[:5]
        grip0 = np.mean([(start[o].x, start[o].y) for o in objs if o.type == BAR] or
                        [(start[o].x, start[o].y) for o in objs], axis=0)
        grip1 = np.mean([(end[o].x, end[o].y) for o in objs if o.type == BAR] or
                        [(end[o].x, end[o].y) for o in objs], axis=0)
        entry = (0.5 * grip0[0] + 0.5 * shoulder[0], shoulder[1] + 0.2)
        lift = HOLD_HEIGHT if kind == "place" else 0.0
        for i in range(options.approach_frames):
            t = (i + 1) / options.approach_frames
            xy = lerp(entry, grip0, t)
            state(Hand(xy[0], xy[1], top(objs, start) + 0.03 + 0.05 * (1 - t)))
        for i in range(options.carry_frames):
            t = (i + 1) / options.carry_frames
            last = i == options.carry_frames - 1
            poses = {}
            for o in objs:
                if kind == "place":
                    a, b = start[o], end[o]
                    x, y = lerp((a.x, a.y), (b.x, b.y), t)
                    theta = a.theta + math.remainder(b.theta - a.theta, 2 * math.pi) * t
                    z = b.z if last else max(a.z, b.z) + lift
                    poses[o] = Pose(x, y, theta, z)
                else:
                    rigid = _interp_rigid(move[5], move[6], t)
                    f = _under(np.linalg.inv(move[5]), start[o])
                    p = _under(rigid, f)
                    poses[o] = Pose(p.x, p.y, p.theta, end[o].z if last else end[o].z + 0.004)
            xy = lerp(grip0, grip1, t)
            if last:
                current.update(end)
                if symbol is not None:
                    made.append(symbol)
                state(Hand(xy[0], xy[1], top(objs, end) + 0.03), objs, symbol)
            else:
                state(Hand(xy[0], xy[1], top(objs, poses) + 0.03), objs, None, poses)
        exit_point = (0.5 * grip1[0] + 0.5 * shoulder[0], shoulder[1] + 0.2)
        for i in range(options.retract_frames):
            t = (i + 1) / options.retract_frames
            xy = lerp(grip1, exit_point, t)
            state(Hand(xy[0], xy[1], top(objs, end) + 0.03 + 0.05 * t))
        for _ in range(options.idle_frames):
            state(None)
    return out


def random_sequence(rng: np.random.Generator, kit: Kit, bars: tuple[int, int] = (2, 4),
                    extra_screws: float = 0.5) -> tuple[str, ...]:
    """A random connected assembly of `bars` (inclusive range) default bars as a canonical symbol string.

    Bars are joined in a tree, each by a new screw through a free hole of both; with probability
    `extra_screws` one more screw is put into a free hole. The symbols are ordered so that each one after the
    first touches a part already in the assembly, then renumbered (`dsl.assembly.canonical_symbols`).
    """
    n = int(rng.integers(bars[0], bars[1] + 1))
    holes = len(kit.bar(kit.default_bar).holes)
    free = {b: list(range(holes)) for b in range(n)}
    conns: list[Connection] = []
    screw = 0
    for b in range(1, n):
        a = int(rng.integers(0, b))
        if not free[a]:
            a = next(k for k in range(b) if free[k])
        ha = free[a].pop(int(rng.integers(0, len(free[a]))))
        hb = free[b].pop(int(rng.integers(0, len(free[b]))))
        s = PointRef(ObjectId(SCREW, screw), 0)
        conns += [Connection(s, PointRef(ObjectId(BAR, a), ha)), Connection(s, PointRef(ObjectId(BAR, b), hb))]
        screw += 1
    if rng.random() < extra_screws:
        b = int(rng.integers(0, n))
        if free[b]:
            conns.append(Connection(PointRef(ObjectId(SCREW, screw), 0),
                                    PointRef(ObjectId(BAR, b), free[b].pop(int(rng.integers(0, len(free[b])))))))
    first = conns.pop(int(rng.integers(0, len(conns))))
    ordered, used = [first], {first.screw, first.bar}
    while conns:
        options = [c for c in conns if c.screw in used or c.bar in used]
        c = options[int(rng.integers(0, len(options)))]
        conns.remove(c)
        ordered.append(c)
        used |= {c.screw, c.bar}
    return canonical_symbols(ordered, kit)
