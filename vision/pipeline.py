"""RGBD frames → connection graphs → symbols (Section IV), one frame at a time.

Per frame: table plane (`vision.plane`), height above it, segmentation and clusters (`vision.segment`),
screws and bars in every cluster in view (`vision.structure`), tracking (`vision.track`), connections
between tracked parts, and symbol generation (Section IV.D): a connection seen in `confirm_frames`
consecutive frames enters the graph and its symbol is emitted (several in one frame in an order in which the
assembly can have grown, each joining a part already in it); connections of parts that are out of sight
are kept (stationarity), but one not yet confirmed is dropped when a part of it is seen elsewhere (3737
kinect-v1 #0: a loose screw read once on a packed bar was carried while that bar's track was lost, through
the screw's move into the assembly, and confirmed at the end), nor while its screw's place is in view and
shows no screw with its bar seen where it was (9753 default #53: a screw does not leave the hole of a bar that
has not moved). At the end the objects are renumbered in the order they joined the assembly
(`dsl.assembly.renumber`).
"""
from __future__ import annotations

import bisect
import math
import time
from dataclasses import dataclass, replace

import cv2
import numpy as np

from dsl.assembly import (BAR, SCREW, SCREW_KIND, Connection, Kit, ObjectId, PointRef, format_symbol,
                          parse_symbol, renumber)

from dsl.core import MgError

from vision.plane import GRID_STEP, PlaneTracker, grid_points
from vision.pieces import joined_pieces, table_gaps
from vision.segment import Segmentation, TableModel, segment
from vision.register import Registration
from vision.result import Event
from vision.rows import distinct_heads, heads_coloured, screw_row
from vision.screws import Relief, find_screws_by_colour, heads_of_the_tables_colour
from vision.structure import CONNECT_TOLERANCE, BarFit, TableFrame, explained, fit_bars, infer_connections
from vision.track import Detection, Track, forget_lost, joint_bound, update_tracks

CACHE_BOX_PX = 2
"""A cluster whose bounding box moved by at most this many pixels…"""
CACHE_AREA = 0.04
"""…and whose area changed by at most this fraction keeps the bar fits of the last frame…"""
CACHE_EXPLAINED = 0.9
"""…provided those fits covered at least this fraction of its points (a poor fit is tried again)."""

FOOTPRINT_SAMPLES = 7
"""Points along a bar's outline tested to tell whether it is still where it was."""
FOOTPRINT_FILLED = 0.85
"""Fraction of those points on object pixels for the bar to count as unmoved."""
ANCHOR_SLACK = 0.004
"""A joined, unmoved bar whose fit moves further than this (m)…"""
ANCHOR_TURN = 4.0
"""…or turns more than this (degrees) keeps its old pose."""

MAX_CLUSTER_BARS = 40
"""A cluster covering more pixels than this many of the kit's default bars is not parts on the table (a hand
seen only in colour, a shadow) and is set aside."""

MIN_PLANE_FRACTION = 0.05
"""Fraction of the sparse plane grid with depth below which no table is sought (240 of 4,800 points)."""
E_FRAME = "E815"
"""A frame the pipeline cannot use (no table in view)."""

STAGES = ("plane", "segmentation", "structure", "tracking", "connections")


@dataclass(frozen=True)
class PipelineOptions:
    """Tuning of the pipeline (never of the noise model)."""

    threshold: float = 6.0
    confirm_frames: int = 2
    tolerance: float = CONNECT_TOLERANCE
    seed: int = 0


@dataclass
class FrameView:
    """What the pipeline saw in one frame (for debug images and tests)."""

    index: int
    segmentation: Segmentation
    bars: list[tuple[int, BarFit]]
    screws: list[tuple[int, tuple[float, float]]]
    connections: set[tuple[int, int, int]]
    new: list[str]
    frame: TableFrame
    relief: Relief | None = None     # the depth the screws' heads were checked against (once registered)
    gaps: tuple = ()    # (rows, columns) of the pixels that parted clusters into pieces (`Processor._pieces`)


class Processor:
    """Holds the state carried from frame to frame: plane, tracks, graph and debounce counters."""

    def __init__(self, header: dict, kit: Kit, options: PipelineOptions = PipelineOptions(),
                 clock=time.perf_counter):
        """`clock` times the stages (wall time by default; a benchmark may pass ``time.thread_time``)."""
        self.clock = clock
        intr = header["intrinsics"]
        self.fx, self.fy, self.cx, self.cy = (float(intr[k]) for k in ("fx", "fy", "cx", "cy"))
        self.h, self.w = int(header["height"]), int(header["width"])
        u = (np.arange(self.w) - self.cx) / self.fx
        v = (np.arange(self.h) - self.cy) / self.fy
        self.rays = np.stack(np.broadcast_arrays(u[None, :], v[:, None], np.ones((1, 1))), axis=-1)
        self.kit, self.options = kit, options
        default = kit.bar(kit.default_bar)
        self.bar_area = default.length * default.width
        self.largest_bar_area = max(b.length * b.width for b in kit.bars)
        self.bar_colour = kit.bar(kit.default_bar).colour
        self.holes = {b.name: b.holes for b in kit.bars}
        # the smallest piece a hole cuts off a bar (m²): its end beyond the end hole's edge, the bar's width wide
        self.tip_area = min((b.length / 2 - max(abs(h) for h in b.holes) - b.hole_diameter / 2) * b.width
                            for b in kit.bars if b.holes)
        self.bar_colours = np.array([b.colour for b in kit.bars], np.float64)
        self.part_colours = np.array([b.colour for b in kit.bars] + [kit.screw.colour, kit.screw.dot_colour],
                                     np.float64)
        self.rng = np.random.default_rng(options.seed)
        self.planes = PlaneTracker(self.rng)
        self.table: TableFrame | None = None
        self.registration = Registration()
        self.last_occluder: np.ndarray | None = None
        self.last_table: TableModel | None = None
        self.tracks: tuple[Track, ...] = ()
        self.next_id = 0
        self.observed: set[tuple[int, int, int]] = set()
        self.stable: set[tuple[int, int, int]] = set()
        self.streak_in: dict = {}
        self.since: dict = {}     # connection → the frame its current streak began (it was first seen)
        self.streak_out: dict = {}
        self.events: list[Event] = []
        self.arrived: dict[int, int] = {}     # track id → the frame its part was first seen where it is
        self.last_seen: dict[int, int] = {}   # track id → the frame it was last matched (`_forget`)
        self.last_hidden = np.full((self.h, self.w), -1, np.int32)   # pixel → the last frame it was hidden
        self.stages = {s: 0.0 for s in STAGES}
        self.frames = 0
        self.cache: list = []
        self.gaps: list = []

    def _clock(self, stage: str, start: float) -> float:
        now = self.clock()
        self.stages[stage] += now - start
        return now

    def process(self, depth: np.ndarray, rgb: np.ndarray) -> FrameView:
        t = self.clock()
        raw_rgb = rgb
        depth_m = depth.astype(np.float32)
        depth_m *= np.float32(0.001)
        grid = grid_points(depth_m, self.rays)
        needed = max(20, int(MIN_PLANE_FRACTION * depth[::GRID_STEP, ::GRID_STEP].size))
        if len(grid) < needed:
            if self.planes.plane is None:
                raise MgError(f"frame {self.frames}: too few pixels with depth to find the table "
                              f"({len(grid)} of the {needed} needed on the sparse grid)", code=E_FRAME)
            plane, refit = self.planes.plane, False   # a blank frame: keep the table of the last one
        else:
            plane, refit = self.planes.update(grid)
        if refit or self.table is None:
            self.table = TableFrame.make(plane, self.rays)
        table = self.table
        height = depth_m                    # the depth in metres is not needed after the plane
        height *= table.rays_dot_n
        height += np.float32(plane.offset)
        valid = depth > 0
        height[~valid] = 0.0
        t = self._clock("plane", t)
        rgb = self.registration.apply(rgb)
        density = (self.fx / plane.offset) ** 2              # pixels per square metre of the table
        biggest = int(MAX_CLUSTER_BARS * self.bar_area * density)
        stack = int(self.largest_bar_area * density)
        warm = None if refit else self.last_table      # a new plane: the camera or the table moved
        seg = segment(height, valid, rgb, self.options.threshold, self.last_occluder, biggest, self.part_colours,
                      stack, warm, self.bar_colours)
        if not self.registration.settled and not seg.occluder.any():
            if self.registration.observe(seg.height_z, seg.colour_d2):
                rgb = self.registration.apply(raw_rgb)
                seg = segment(height, valid, rgb, self.options.threshold, self.last_occluder, biggest,
                              self.part_colours, stack, warm, self.bar_colours)
        self.last_occluder = seg.own_occluder
        self.last_table = seg.stats
        t = self._clock("segmentation", t)
        detections: list[Detection] = []
        hidden_px = seg.occluder.copy()
        for c in seg.clusters:
            if c.occluded:
                x, y, w, h = c.bbox
                hidden_px[y:y + h, x:x + w] |= seg.labels[y:y + h, x:x + w] == c.label
        cache: list = []
        relief = Relief(height, valid) if self.registration.done else None   # depth on the colour's pixels
        self.gaps = []
        for c in seg.clusters:
            if not c.occluded:
                detections += self._detect(c, seg, height, valid, rgb, density, cache, relief)
        self.cache = cache
        t = self._clock("structure", t)
        hidden = set()
        for tr in self.tracks:
            uv = table.to_pixel(np.array([tr.position]), 0.01, self.fx, self.fy, self.cx, self.cy)[0]
            iu, iv = int(round(uv[0])), int(round(uv[1]))
            if not (0 <= iv < self.h and 0 <= iu < self.w) or hidden_px[iv, iu]:
                hidden.add(tr.id)
        hidden |= self._held(hidden, seg)
        before = {tr.id: tr for tr in self.tracks}
        first = self.next_id
        bound = joint_bound(self.tracks, self.stable, detections, self.holes, CONNECT_TOLERANCE)
        self.tracks, ids, self.next_id = update_tracks(self.tracks, detections, hidden, self.next_id, bound,
                                                       self._put_down)
        self.last_hidden[hidden_px] = self.frames
        moved = {tr.id for tr in self.tracks if tr.moved}
        for tid in ids:
            if tid >= first or tid in moved:
                self.arrived[tid] = self.frames
        self.tracks, anchored = self._anchor(before, seg)
        self._forget(ids)
        t = self._clock("tracking", t)
        by_id = {tr.id: tr for tr in self.tracks}
        observed: set[tuple[int, int, int]] = set()
        per_cluster: dict[int, tuple[list, list]] = {}
        for d, tid in zip(detections, ids):
            screws, bars = per_cluster.setdefault(d.cluster, ([], []))
            (screws if d.type == SCREW else bars).append(tid)
        view_bars, view_screws = [], []
        for screws, bars in per_cluster.values():
            fits = [BarFit(by_id[b].position, by_id[b].direction, by_id[b].length, by_id[b].kind, 0) for b in bars]
            view_bars += list(zip(bars, fits))
            view_screws += [(s, by_id[s].position) for s in screws]
            for i, b, r in infer_connections([by_id[s].position for s in screws], fits, self.kit,
                                             self.options.tolerance):
                observed.add((screws[i], bars[b], r))
        seen = set(observed)
        observed |= self._carried(by_id, anchored, seg)
        observed = self._consistent(observed)
        self.observed = observed
        new = self._debounce(observed, seen)
        self._clock("connections", t)
        view = FrameView(self.frames, seg, view_bars, view_screws, observed, new, table, relief,
                         tuple(self.gaps))
        self.frames += 1
        return view

    def _carried(self, by_id: dict, anchored: set[int], seg: Segmentation) -> set:
        """Connections of the last frame (observed or confirmed) kept without being seen in this one: a part
        of it is out of sight or seen gone (stationarity), or both its parts are where they were when it was
        confirmed (a misfit, not a change). One not yet confirmed is not kept once a part of it is seen
        elsewhere (3737 kinect-v1 #0: a screw read once on a packed bar, its track then lost, was carried
        through the screw's move into the assembly), nor while its screw's place is in view (not `hidden`:
        the hand's and set-aside clusters' pixels) with no screw found and its bar seen where it was: a screw
        does not leave the hole of a bar that has not moved (9753 default #53: the table seen through a
        bar's centre hole, read as a head once, was confirmed at the end). A screw under the hand, or a bar
        out of sight with its screw in place (4848 #73), or a screw held by another bar in place, keeps it.

        >>> p = Processor.__new__(Processor); p.observed, p.stable = {(1, 0, 0)}, set()
        >>> bar, screw = Track(0, BAR, "bar3", (0.0, 0.0), state="lost"), Track(1, SCREW, "screw", (-0.045, 0.0))
        >>> p._carried({0: bar, 1: screw}, set(), None)                   # the bar out of sight or gone
        {(1, 0, 0)}
        >>> p._carried({0: bar, 1: replace(screw, moved=True)}, set(), None)   # the screw seen elsewhere
        set()
        >>> bar = replace(bar, state="visible")                          # the bar seen where it was, and its
        >>> p._carried({0: bar, 1: replace(screw, state="hidden")}, set(), None)    # screw under the hand
        {(1, 0, 0)}
        >>> p._carried({0: bar, 1: replace(screw, state="lost")}, set(), None)     # or its place seen empty
        set()
        """
        out, held = set(), {s for s, b, _ in self.stable if b in anchored}    # screws held by a bar in place
        for conn in self.observed | self.stable:
            s, b, _ = conn
            if by_id.get(s) is None or by_id.get(b) is None:
                continue
            if conn not in self.stable and (by_id[s].moved or by_id[b].moved):
                continue               # not confirmed, and a part of it is seen elsewhere: it is not there
            if conn not in self.stable and by_id[s].state == "lost" and by_id[b].state == "visible" and s not in held:
                continue               # not confirmed, its screw's place in view and empty, its bar in place
            if by_id[s].state != "visible" or by_id[b].state != "visible":
                out.add(conn)
            elif conn in self.stable and b in anchored and self._in_place(by_id[s], seg):
                out.add(conn)          # both parts where they were when it was made: a misfit, not a change
        return out

    def _put_down(self, track: Track, det: Detection) -> bool:
        """Whether the hand (or a cluster set aside) has hidden `det`'s place in a frame since `track` was last
        seen: a part is put down by the hand, so a track matched far takes a part only where the hand has
        been since (7101 default #6: a joined screw hidden with its bar took a loose screw seen again in the
        parts area, its place in view all along; the screw in the bar came back as a new track)."""
        uv = self.table.to_pixel(np.array([det.position]), 0.01, self.fx, self.fy, self.cx, self.cy)[0]
        iu, iv = int(round(uv[0])), int(round(uv[1]))
        if not (0 <= iv < self.h and 0 <= iu < self.w):
            return True
        return bool(self.last_hidden[iv, iu] > self.last_seen.get(track.id, -1))

    def _forget(self, ids: list[int]) -> None:
        """Bounded state: lost tracks in no connection beyond `vision.track.LOST_KEPT` of a kind (seen
        longest ago first) are forgotten, with their `arrived` and `last_seen` entries."""
        for tid in ids:
            self.last_seen[tid] = self.frames
        keep = {i for conns in (self.stable, self.observed, self.streak_in, self.streak_out)
                for s, b, _ in conns for i in (s, b)}
        self.tracks = forget_lost(self.tracks, keep, self.last_seen)
        if len(self.last_seen) > len(self.tracks):
            alive = {t.id for t in self.tracks}
            self.arrived = {t: f for t, f in self.arrived.items() if t in alive}
            self.last_seen = {t: f for t, f in self.last_seen.items() if t in alive}

    def _detect(self, c, seg: Segmentation, height: np.ndarray, valid: np.ndarray, rgb: np.ndarray,
                density: float, cache: list, relief: Relief | None = None) -> list[Detection]:
        """Screws (their colours, their heads' height in `relief` a second witness) and bars (the bar model
        fitted, known bars first, fits reused while the cluster is unchanged; no row of the heads found,
        `vision.rows.screw_row`, nor, on a table of their colour, a fit of it: `heads_coloured`) of a cluster."""
        table = self.table
        x, y, w, h = c.bbox
        vv, uu = np.nonzero(seg.labels[y:y + h, x:x + w] == c.label)
        vv, uu = vv + y, uu + x
        hts = height[vv, uu]
        ok = valid[vv, uu]
        med = float(np.median(hts[ok])) if ok.any() else 0.006
        hts = np.clip(np.where(ok, hts, med), 0.0, 0.03)
        pts = table.points(self.rays[vv, uu], hts.astype(np.float64))
        out: list[Detection] = []
        radius = self.fx * self.kit.screw.head_diameter / 2 / self.table.plane.offset
        ground = seg.stats.colour((x + w / 2) / self.w - 0.5, (y + h / 2) / self.h - 0.5)
        for (su, sv, _) in find_screws_by_colour(rgb, c.bbox, self.kit, radius, objects=seg.objects,
                                                 table=ground, relief=relief):
            iu, iv = int(round(su)), int(round(sv))
            if not (0 <= iv < self.h and 0 <= iu < self.w) or seg.labels[iv, iu] != c.label:
                continue
            win = height[max(0, iv - 1):iv + 2, max(0, iu - 1):iu + 2]
            wok = valid[max(0, iv - 1):iv + 2, max(0, iu - 1):iu + 2]
            sh = float(np.median(win[wok])) if wok.any() else med
            ray = np.array([[(su - self.cx) / self.fx, (sv - self.cy) / self.fy, 1.0]])
            p = table.points(ray, np.array([min(max(sh, 0.0), 0.03)]))[0]
            out.append(Detection(SCREW, SCREW_KIND, (float(p[0]), float(p[1])), cluster=c.label))
        fits = self._cached(c)
        if fits is None:
            known = self._known(c, seg)
            fits = []
            for piece in self._pieces(c, seg, rgb, vv, uu):
                fits += fit_bars(pts[piece], self.kit, self.rng, density, known, hts[piece])
            fits = [b for b in fits if not screw_row(b, pts, self._heads(c, seg, out), self.kit)]
            if fits and explained(pts, fits, self.kit) >= CACHE_EXPLAINED:
                cache.append((c.bbox, c.area, fits))
        else:
            if out:        # heads seen now that the cached fits were made without: a row of them is no bar
                fits = [b for b in fits if not screw_row(b, pts, self._heads(c, seg, out), self.kit)]
            cache.append((c.bbox, c.area, fits))
        if relief is not None and heads_of_the_tables_colour(self.kit, ground):    # a row of the table's colour
            fits = [b for b in fits if not heads_coloured(b, pts, rgb[vv, uu], self.kit)]
        out += [Detection(BAR, b.kind, b.centre, b.direction, b.length, c.label) for b in fits]
        return out

    def _heads(self, c, seg: Segmentation, found: list[Detection]) -> np.ndarray:
        """Distinct heads of cluster `c` (table (N, 2)): those `found` now and the screw tracks known in it."""
        return distinct_heads(np.array([d.position for d in found], float),
                              np.array(self._known_screws(c, seg), float), self.kit.screw.head_diameter)

    def _pieces(self, c, seg: Segmentation, rgb: np.ndarray, vv: np.ndarray, uu: np.ndarray) -> list[np.ndarray]:
        """The cluster's pixels (indices into `vv`, `uu`) in the pieces the table seen between them separates
        (`vision.pieces.table_gaps`; 4-connected, so a gap one pixel wide on a diagonal still parts them):
        parts lying a few millimetres apart are joined into one cluster by the smoothed height, and a block
        of packed bars as wide as it is long is otherwise fitted along its diagonal. A bar's hole shows the
        table too, and at 1.5 m the bar beside it is a pixel or two: two pieces that touch across a gap or at a
        corner, one carrying on the other's strip past its end (`vision.pieces.joined_pieces`; a bar's end cut
        off at its end hole is a few pixels), are one bar's, and are joined again. The whole cluster is one
        piece when colour shows no gaps."""
        table = seg.stats.colours(uu / self.w - 0.5, vv / self.h - 0.5)
        gaps = table_gaps(rgb[vv, uu], table, seg.stats.sigma, self.bar_colour, self.kit.screw.colour)
        if gaps is None or not gaps.any():
            return [np.arange(len(vv))]
        x, y, w, h = c.bbox
        mask = np.zeros((h, w), np.uint8)
        keep = ~gaps
        mask[vv[keep] - y, uu[keep] - x] = 1
        n, labels = cv2.connectedComponents(mask, connectivity=4)
        if n <= 2:
            return [np.arange(len(vv))[keep]]
        lab = labels[vv - y, uu - x]
        lab[gaps] = 0
        order = np.argsort(lab, kind="stable")
        bounds = np.searchsorted(lab[order], np.arange(1, n + 1))
        pieces = [p for p in np.split(order, bounds)[1:]]
        px = self.fx / self.table.plane.offset                  # pixels per metre on the table
        width = self.kit.bar(self.kit.default_bar).width * px
        merged = joined_pieces(labels, pieces, vv[gaps] - y, uu[gaps] - x,
                                np.stack([uu, vv], axis=1).astype(np.float64), width, self.tip_area * px * px)
        self.gaps.append((vv[gaps], uu[gaps]))
        return [p for p in merged if len(p)]

    def _known(self, c, seg: Segmentation) -> list[BarFit]:
        """Bar tracks whose outline lies on this cluster's pixels (`FOOTPRINT_FILLED`), oldest first: under
        stationarity they are still there, so the fit keeps them (and their kinds) before it looks for new
        bars."""
        out = []
        for tr in self.tracks:
            if tr.type != BAR:
                continue
            uv = self.table.to_pixel(self._footprint(tr), self.kit.bar(tr.kind).thickness, self.fx, self.fy,
                                     self.cx, self.cy)
            iu, iv = np.rint(uv[:, 0]).astype(int), np.rint(uv[:, 1]).astype(int)
            inside = (iu >= 0) & (iu < self.w) & (iv >= 0) & (iv < self.h)
            if inside.all() and (seg.labels[iv, iu] == c.label).mean() >= FOOTPRINT_FILLED:
                out.append(BarFit(tr.position, tr.direction, tr.length, tr.kind, 0))
        return out

    def _known_screws(self, c, seg: Segmentation) -> list[tuple[float, float]]:
        """Places of the screw tracks not seen gone (visible or hidden in the last frame) whose head lies on
        this cluster's pixels: under stationarity they are still there, found in this frame or not, so a row
        of loose screws one of which was missed in this frame is still told from a bar (`vision.rows`)."""
        mine = [tr for tr in self.tracks if tr.type == SCREW and tr.state != "lost"]
        if not mine:
            return []
        uv = self.table.to_pixel(np.array([tr.position for tr in mine]), self.kit.screw.head_height, self.fx,
                                 self.fy, self.cx, self.cy)
        iu, iv = np.rint(uv[:, 0]).astype(int), np.rint(uv[:, 1]).astype(int)
        inside = (iu >= 0) & (iu < self.w) & (iv >= 0) & (iv < self.h)
        return [tr.position for tr, ok, u, v in zip(mine, inside, iu, iv) if ok and seg.labels[v, u] == c.label]

    def _covered(self, points_xy: np.ndarray, height: float, seg: Segmentation) -> float:
        """Fraction of table points (N, 2) at `height` whose pixels are object pixels (an occluder's say
        nothing about what lies under it)."""
        uv = self.table.to_pixel(points_xy, height, self.fx, self.fy, self.cx, self.cy)
        iu, iv = np.rint(uv[:, 0]).astype(int), np.rint(uv[:, 1]).astype(int)
        inside = (iu >= 0) & (iu < self.w) & (iv >= 0) & (iv < self.h)
        if not inside.any():
            return 0.0
        hit = seg.objects[iv[inside], iu[inside]]
        return float(hit.sum()) / len(iu)

    def _footprint(self, tr: Track) -> np.ndarray:
        """Points inside a bar track's outline (away from its edges), in table coordinates."""
        kind = self.kit.bar(tr.kind)
        c, u = np.array(tr.position), np.array(tr.direction)
        n = np.array([-u[1], u[0]])
        ts = np.linspace(-kind.length / 2 + kind.width / 2, kind.length / 2 - kind.width / 2, FOOTPRINT_SAMPLES)
        return np.array([c + t * u + v * n for t in ts for v in (-kind.width / 4, kind.width / 4)])

    def _anchor(self, before: dict, seg: Segmentation) -> tuple[tuple[Track, ...], set[int]]:
        """Stationarity: a bar holding a confirmed connection whose old outline is still filled keeps its
        old pose when this frame's fit moved it (a misfit at a junction, not a move). Returns the tracks and
        the ids of such bars that stayed in place."""
        joined = {b for _, b, _ in self.stable}
        out, anchored = [], set()
        for tr in self.tracks:
            old = before.get(tr.id)
            if tr.type == BAR and tr.id in joined and old is not None and tr.state == "visible":
                thick = self.kit.bar(old.kind).thickness
                if self._covered(self._footprint(old), thick, seg) >= FOOTPRINT_FILLED:
                    anchored.add(tr.id)
                    moved = np.hypot(tr.position[0] - old.position[0], tr.position[1] - old.position[1])
                    turned = abs(float(np.dot(tr.direction, old.direction)))
                    if moved > ANCHOR_SLACK or turned < math.cos(math.radians(ANCHOR_TURN)):
                        tr = replace(tr, position=old.position, direction=old.direction, length=old.length)
            out.append(tr)
        return tuple(out), anchored

    def _held(self, hidden: set[int], seg: Segmentation) -> set[int]:
        """Bars that cannot have been picked up: each is joined by a confirmed connection to a screw whose
        head is in view where it was (`_in_place`: an object pixel, not the hand's). Picking such a bar up
        would carry its screw along, so when its detection fails the bar is out of sight, not gone: it is
        passed to the tracker as hidden, and a part put down elsewhere is the one that was really picked up,
        not this one."""
        by_id = {tr.id: tr for tr in self.tracks}
        held = set()
        for s, b, _ in self.stable:
            screw = by_id.get(s)
            if screw is None or b in hidden:
                continue
            if self._in_place(screw, seg):
                held.add(b)
        return held

    def _in_place(self, screw: Track, seg: Segmentation) -> bool:
        """A screw track's place is still an object pixel (its head is there)."""
        return self._covered(np.array([screw.position]), self.kit.screw.head_height, seg) > 0

    def _consistent(self, observed: set) -> set:
        """Drop observed connections the kit makes impossible next to confirmed ones: a hole holds one screw,
        and a screw goes through one hole of a bar."""
        taken = {(b, r): s for s, b, r in self.stable}
        through = {(s, b): r for s, b, r in self.stable}
        out = set()
        for conn in observed:
            s, b, r = conn
            if conn in self.stable:
                out.add(conn)
            elif taken.get((b, r), s) == s and through.get((s, b), r) == r:
                out.add(conn)
        return out

    def _cached(self, c) -> list | None:
        """Bar fits of the same cluster in the last frame, if its box and area are unchanged: under the
        stationarity assumption a cluster whose outline did not change holds the same bars."""
        for bbox, area, fits in self.cache:
            if max(abs(a - b) for a, b in zip(bbox, c.bbox)) <= CACHE_BOX_PX and \
                    abs(area - c.area) <= CACHE_AREA * area:
                return fits
        return None

    def _debounce(self, observed: set, seen: set) -> list[str]:
        """Connections confirmed and withdrawn this frame. A connection enters the graph once it has been
        `seen` (measured in this frame, not carried over) in `confirm_frames` frames while it stayed
        `observed` (seen, or kept because a part of it is out of sight): a part found in one frame only (a
        screw read between packed bars while the hand passed) and lost in the next no longer confirms its
        connection on the strength of the frames it was missing in."""
        k = self.options.confirm_frames
        new: list[str] = []
        for conn in observed | set(self.streak_in):
            if conn in observed:
                if conn not in self.streak_in:
                    self.since[conn] = self.frames
                self.streak_in[conn] = self.streak_in.get(conn, 0) + (conn in seen)
            else:
                self.streak_in.pop(conn, None)
                self.since.pop(conn, None)
        for conn in self._joining_order([c for c in observed - self.stable if self.streak_in.get(c, 0) >= k]):
            self.stable.add(conn)
            self.streak_out.pop(conn, None)
            sym = self._symbol(conn)
            self.events.append(Event(self.frames, sym))
            new.append(sym)
        for conn in sorted(self.stable - observed):
            self.streak_out[conn] = self.streak_out.get(conn, 0) + 1
            if self.streak_out[conn] >= k:
                self.stable.discard(conn)
                self.streak_out.pop(conn)
                self.events.append(Event(self.frames, self._symbol(conn), made=False))
        for conn in self.stable & observed:
            self.streak_out.pop(conn, None)
        return new

    def _joining_order(self, conns: list) -> list:
        """Connections confirmed in the same frame, in the order the assembly can have grown: each next one
        joins a part already in it (confirmed before, or earlier in this list) where one can, the oldest
        tracks first. Connections seen late together (a screw found only once a later part covers its
        neighbours) were emitted by track number alone, and a part that joined later was numbered first.
        Where none joins the assembly, the one whose bar has lain longest where it is (`arrived`) comes first,
        then (into one bar) the one whose screw has: a screw goes into a bar lying there before the next bar
        is laid onto it, and a track's number says when the part was first seen, not when it came to its
        place (a part put down may take the track of one picked up earlier).

        >>> p = Processor.__new__(Processor); p.stable = {(0, 5, 0)}; p.arrived = {}
        >>> p._joining_order([(2, 7, 1), (1, 6, 0), (2, 5, 2)])      # screw 2 joins bar 5, then bar 7 through it
        [(2, 5, 2), (2, 7, 1), (1, 6, 0)]
        >>> p.stable = set(); p.arrived = {0: 20, 6: 6}               # bar 6 put down at frame 6, bar 0 at 20
        >>> p._joining_order([(7, 0, 0), (7, 6, 1)])
        [(7, 6, 1), (7, 0, 0)]
        """
        used = {c for s, b, _ in self.stable for c in ((SCREW, s), (BAR, b))}
        left, out, at = sorted(conns), [], self.arrived.get
        while left:
            joined = [c for c in left if (SCREW, c[0]) in used or (BAR, c[1]) in used]
            conn = joined[0] if joined else min(left, key=lambda c: (at(c[1], -1), at(c[0], -1), c))
            left.remove(conn)
            out.append(conn)
            used |= {(SCREW, conn[0]), (BAR, conn[1])}
        return out

    @staticmethod
    def _symbol(conn) -> str:
        s, b, r = conn
        return format_symbol(Connection(PointRef(ObjectId(SCREW, s), 0), PointRef(ObjectId(BAR, b), r)))

    def finish(self) -> list[str]:
        """The end of the recording: connections seen in its last frame but not yet for `confirm_frames`
        frames are confirmed (no later frame can confirm them; the recording ends on the built assembly,
        often with the colour stream's lag still hiding the hand's last place). Returns their symbols.

        Each takes its place among the symbols at the frame it was first seen (its event's `frame`), not
        after every connection confirmed since: it has been there from then on, and only frames without its
        parts in sight kept it from confirmation (seed 4848 #73: the first bar, on a table of its colour, was
        seen on its screw in one frame only, and the second bar's connection, made later, came first).

        >>> p = Processor.__new__(Processor); p.frames = 23; p.stable = {(0, 1, 1)}; p.arrived = {}
        >>> p.events = [Event(21, Processor._symbol((0, 1, 1)))]
        >>> p.observed = {(0, 1, 1), (0, 2, 2)}; p.streak_in = {(0, 2, 2): 1}; p.since = {(0, 2, 2): 16}
        >>> p.finish(), [(e.frame, e.symbol) for e in p.events]
        (['1.0-0→0.2-2'], [(16, '1.0-0→0.2-2'), (21, '1.0-0→0.1-1')])
        """
        new: list[str] = []
        last = max(0, self.frames - 1)
        earliest = 0
        for conn in self._joining_order([c for c in self.observed - self.stable if self.streak_in.get(c, 0) >= 1]):
            self.stable.add(conn)
            sym = self._symbol(conn)
            earliest = max(earliest, min(self.since.get(conn, last), last))     # kept in joining order
            at = bisect.bisect_right([e.frame for e in self.events], earliest)
            self.events.insert(at, Event(earliest, sym))
            new.append(sym)
        return new

    def symbols(self) -> tuple[str, ...]:
        """The demonstration's string: connections made (and kept), renumbered in joining order."""
        kinds = {ObjectId(tr.type, tr.id): tr.kind for tr in self.tracks}
        final = {self._symbol(c) for c in self.stable}
        kept: list[str] = []
        for e in self.events:
            if e.made and e.symbol in final and e.symbol not in kept:
                kept.append(e.symbol)
        conns = [parse_symbol(s) for s in kept]
        return tuple(format_symbol(c) for c in renumber(conns, self.kit, kinds).symbols)
