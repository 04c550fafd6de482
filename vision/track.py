"""Tracking identical objects across frames (Section IV.B) as an assignment problem.

Most objects are stationary (the person has two hands), so detections of this frame are matched to the
tracks of the last by `scipy.optimize.linear_sum_assignment` on centroid distances (for bars, the distance
of their end points, which also tells apart two bars crossing at their centres). A track whose place is in
view but empty has been picked up ("lost") and is the preferred match for a detection far from every track.
A bar keeps the sign of its direction from frame to frame so its hole numbers stay put.

A track seen in the last frame takes no far detection: a part is picked up under the hand, so its place is
hidden, or seen empty, for a frame before it can be put down elsewhere. Its place may be hidden now (the
hand is over it) or empty (its detection failed, or it has just been taken): either way it is not elsewhere
in view yet (seed 4848 #80: a bar of the assembly, hidden as the next bar was laid beside it, took a row of
loose screws read as a bar at the far edge of the view). Whether a track may be matched far depends on that
alone, not on detections near its place: packed parts lie 15–27 mm apart, closer than `STATIONARY_GATE`, so a
neighbour's detection within the gate once kept the picked-up part's lost track from the detection where it
was put down (it became a new track, and the stale one took the next part put down). More generally, a part
is seen where it was put down only after the hand has been there: a track is matched far only to a detection
whose place was hidden (under the hand, or in a cluster set aside) in a frame since the track was last seen
(`update_tracks`' `put_down`, from the pipeline's record of hidden pixels; the rule above is its case of a
track seen in the last frame). Without it, a screw in a bar hidden with its bar for a second frame took a
loose screw found again in the parts area, its place in view all along (7101 default #6).

A track whose place is hidden (by the hand, or in a cluster set aside) keeps its state. A detection near
its place is that track, as for any track; a far one is matched to it at the highest cost (`HIDDEN_COST`),
so only when no lost or just-uncovered track in view can take it — a part taken from under the hand is still
that part when it is put down elsewhere. The far match is not bounded by distance: while out of sight a held
part may be carried anywhere and turned about its joint by 35–75°, so no gate in position or angle separates
it from a new part. What bounds it is what the part is joined to (`update_tracks`' `bound`, `joint_bound`
from the pipeline's confirmed connections): a part joined into the assembly moves only about its joints with parts seen
where they were — a screw in the hole of a bar seen in place is still in that hole, and a bar on a screw seen
in place still has that hole over it. Without it, a joined screw hidden or missed for a frame took the
detection of a loose screw seen for the first time elsewhere (one that lay unseen on a table of its colour),
and came back as a new screw. Pinning joined screws whose bars are in view (never matched far) was tried
before and withdrawn: a screw taken while its bars were hidden too (nothing bounds it then) could no longer
come back to its hole; the bound lets it, since its hole is where its bar holds it. The same bound tells a
misfit near a part's place from a move: a bar on a screw seen in place that is fitted where that hole is not
over the screw (slid along its axis over a partly seen outline) keeps its pose.

Lost tracks in no connection beyond `LOST_KEPT` of a kind, seen longest ago, are forgotten (`forget_lost`),
so the state of a long recording stays bounded.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable, Mapping, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

STATIONARY_GATE = 0.03
"""A detection within this distance (m) of a track's place is that track, unmoved."""
MOVED_COST = 1.0
"""Added to the distance when a detection is matched to a track that was picked up (its place in view and
empty since an earlier frame)."""
MISSED_COST = 2.0
"""Added when matched to a track hidden in the last frame whose place is in view but empty only now (taken from
under the hand, or its detection failed as the hand left)."""
HIDDEN_COST = 3.0
"""Added when matched to a track whose place is hidden: only when no picked-up track is left."""
SMOOTHING = 0.5
"""Weight of the new measurement for an unmoved track (noise averaging under stationarity)."""
NOISE_GATE = (0.004, 0.07)
"""A measurement within this distance (m) and angle (rad) of its track is noise and is averaged in; a larger
change (a bar turned about one of its screws) replaces the track's pose."""

LOST_KEPT = 32
"""Lost tracks kept of each type and kind of part, besides those of a connection: the ones seen last. A lost
track is kept to take its part where it is put down again (a few frames after it was picked up), and takes the
next far detection of its kind, so their number stays at the most detections of a kind read at once beyond the
parts in view (on the development recordings: none left over, or one; 9753 default #53: the screw read once in
a bar's centre hole). The limit bounds the state of a long recording in which bursts of junk (a head read in a
hole, a shadow's edge) leave more than that; the tracks forgotten are the ones longest out of sight, never a
part of a connection, so no symbol depends on them. Raise it only for scenes with more parts of one kind
picked up at once."""


@dataclass(frozen=True)
class Track:
    id: int
    type: int                 # 0 bar, 1 screw
    kind: str
    position: tuple[float, float]
    direction: tuple[float, float] = (1.0, 0.0)
    length: float = 0.0
    state: str = "visible"    # visible | hidden | lost
    moved: bool = False       # jumped to a new place this frame


@dataclass(frozen=True)
class Detection:
    type: int
    kind: str
    position: tuple[float, float]
    direction: tuple[float, float] = (1.0, 0.0)
    length: float = 0.0
    cluster: int = 0


def _distance(d: Detection, t: Track) -> float:
    """Centroid distance; for bars the mean distance of their end points (with the better pairing of
    ends), so two bars crossing at their centres are not confused."""
    dc = np.array(d.position) - np.array(t.position)
    if d.type != 0:
        return float(np.hypot(dc[0], dc[1]))
    half = (d.length + t.length) / 4
    du = np.array(d.direction) * half
    tu = np.array(t.direction) * half
    best = np.inf
    for sign in (1.0, -1.0):
        e = du - sign * tu
        best = min(best, (np.linalg.norm(dc + e) + np.linalg.norm(dc - e)) / 2)
    return float(best)


def in_place(tracks: tuple[Track, ...], detections: list[Detection], gate: float = STATIONARY_GATE) -> set[int]:
    """Ids of the tracks with a detection of their type and kind within `gate` (m) of their place: parts
    seen where they were (even if partly hidden).

    >>> t = (Track(0, 1, "screw", (0.0, 0.0)), Track(1, 1, "screw", (0.1, 0.0)))
    >>> sorted(in_place(t, [Detection(1, "screw", (0.001, 0.0))]))
    [0]
    """
    return {t.id for t in tracks
            if any(d.type == t.type and d.kind == t.kind and _distance(d, t) < gate for d in detections)}


Bound = Callable[[Track, Detection], bool]
"""``bound(track, detection)``: whether the part of `track` can physically be where `detection` shows a part
of its kind, far from its place (`update_tracks`)."""


def joint_bound(tracks: tuple[Track, ...], joints: set[tuple[int, int, int]], detections: list[Detection],
                holes: Mapping[str, Sequence[float]], tolerance: float) -> Bound | None:
    """What a joined part can have done while it was out of sight or missed: it moves only about its joints
    with parts seen where they were (`in_place` within `tolerance`, m). `joints` holds the confirmed
    connections (screw track, bar track, hole), `holes` each bar kind's hole offsets along its axis. A screw
    in the hole of a bar seen in place is still in that hole; a bar on a screw seen in place has that hole
    over the screw (turned about it, either end first). A part whose partners are all out of sight or missed
    may have been carried with them anywhere. None when nothing is held.

    >>> t = (Track(0, 0, "bar3", (0.0, 0.0), (1.0, 0.0), 0.11), Track(1, 1, "screw", (-0.045, 0.0)))
    >>> bound = joint_bound(t, {(1, 0, 0)}, [Detection(0, "bar3", (0.0, 0.0), (1.0, 0.0), 0.11)],
    ...                     {"bar3": (-0.045, 0.045, 0.0)}, 0.012)
    >>> bound(t[1], Detection(1, "screw", (-0.3, 0.2))), bound(t[1], Detection(1, "screw", (-0.046, 0.001)))
    (False, True)
    """
    joined = {s for s, _, _ in joints} | {b for _, b, _ in joints}
    by_id = {t.id: t for t in tracks if t.id in joined}
    still = in_place(tuple(by_id.values()), detections, tolerance)
    held: dict[int, list[tuple[float | None, tuple[float, float]]]] = {}     # (a bar's hole offset, point)
    for s, b, r in joints:
        screw, bar = by_id.get(s), by_id.get(b)
        if screw is None or bar is None:
            continue
        if b in still:      # the screw is in that hole
            offset = holes[bar.kind][r]
            held.setdefault(s, []).append((None, (bar.position[0] + offset * bar.direction[0],
                                                  bar.position[1] + offset * bar.direction[1])))
        if s in still:      # the bar has that hole over the screw
            held.setdefault(b, []).append((holes[bar.kind][r], screw.position))
    if not held:
        return None

    def bound(track: Track, det: Detection) -> bool:
        for offset, point in held.get(track.id, ()):
            if offset is None:
                if math.dist(det.position, point) >= tolerance:
                    return False
            elif all(math.dist((det.position[0] + sign * offset * det.direction[0],
                                det.position[1] + sign * offset * det.direction[1]), point) >= tolerance
                     for sign in (1.0, -1.0)):
                return False
        return True

    return bound


def update_tracks(tracks: tuple[Track, ...], detections: list[Detection], hidden: set[int],
                  next_id: int, bound: Bound | None = None,
                  put_down: Bound | None = None) -> tuple[tuple[Track, ...], list[int], int]:
    """Match `detections` to `tracks`; `hidden` holds ids of tracks whose place is out of sight. With `bound`
    a detection far from a track's place (`STATIONARY_GATE` or more) is matched to it only when
    ``bound(track, detection)`` holds (a part joined to parts that stayed where they were moves only about
    its joints); a near one where the bound does not hold is the part seen at its place, misfitted (a bar
    fitted along its axis to a partly seen outline), and the track keeps its pose. With `put_down` a far
    detection is matched to a track only when ``put_down(track, detection)`` holds: the hand has been over the
    detection's place since the track was last seen (a part moves only in the hand, and is seen where it was
    put down only after the hand has been there).

    Returns the new tracks, the track id of each detection, and the next free id. Unmatched detections
    become new tracks; unmatched tracks in view become "lost".
    """
    by_id = {t.id: t for t in tracks}
    assigned: list[int] = [-1] * len(detections)
    groups: dict[tuple[int, str], list[int]] = {}
    for i, d in enumerate(detections):
        groups.setdefault((d.type, d.kind), []).append(i)
    new_tracks: dict[int, Track] = {t.id: replace(t, moved=False,
                                                  state="hidden" if t.id in hidden else t.state)
                                    for t in tracks}
    for (typ, kind), idx in groups.items():
        cands = [t for t in tracks if t.type == typ and t.kind == kind]
        if not cands:
            continue
        dist = np.array([[_distance(detections[i], t) for t in cands] for i in idx])
        cost = np.full(dist.shape, 1e6)
        for j, t in enumerate(cands):
            near = dist[:, j] < STATIONARY_GATE
            if t.id in hidden:
                far = HIDDEN_COST
            elif t.state == "lost":
                far = MOVED_COST
            else:                 # hidden in the last frame, its place empty now: taken from under the hand
                far = MISSED_COST
            cost[:, j] = np.where(near, dist[:, j], far + dist[:, j])
        # a track seen in the last frame is where it was, or under the hand: not elsewhere in view (a part is
        # picked up under the hand, so its place is hidden or seen empty a frame before it can be put down)
        for j, t in enumerate(cands):
            if t.state == "visible":
                cost[dist[:, j] >= STATIONARY_GATE, j] = 1e6
            else:
                for r, i in enumerate(idx):
                    if dist[r, j] >= STATIONARY_GATE and (bound is not None and not bound(t, detections[i]) or
                                                          put_down is not None and not put_down(t, detections[i])):
                        cost[r, j] = 1e6
        rows, cols = linear_sum_assignment(cost)
        for r, c in zip(rows, cols):
            if cost[r, c] >= 1e6:
                continue
            assigned[idx[r]] = cands[c].id
    for i, d in enumerate(detections):
        if assigned[i] >= 0:
            old = by_id[assigned[i]]
            moved = _distance(d, old) >= STATIONARY_GATE
            if not moved and bound is not None and not bound(old, d):
                # seen at its place, but where its joints with parts seen in place do not allow: a misfit
                new_tracks[old.id] = replace(old, state="visible", moved=False)
                continue
            direction = d.direction
            if float(np.dot(direction, old.direction)) < 0:
                direction = (-direction[0], -direction[1])
            still = float(np.hypot(d.position[0] - old.position[0], d.position[1] - old.position[1])) \
                < NOISE_GATE[0] and float(np.dot(direction, old.direction)) > np.cos(NOISE_GATE[1])
            if not still:
                position, length = d.position, d.length
            else:
                w = SMOOTHING
                position = (old.position[0] * (1 - w) + d.position[0] * w,
                            old.position[1] * (1 - w) + d.position[1] * w)
                blend = np.array(old.direction) * (1 - w) + np.array(direction) * w
                direction = tuple(float(v) for v in blend / np.linalg.norm(blend))
                length = old.length * (1 - w) + d.length * w
            new_tracks[old.id] = replace(old, position=position, direction=direction, length=length,
                                         state="visible", moved=moved)
        else:
            new_tracks[next_id] = Track(next_id, d.type, d.kind, d.position, d.direction, d.length)
            assigned[i] = next_id
            next_id += 1
    seen = set(assigned)
    for tid, t in list(new_tracks.items()):
        if tid not in seen and tid not in hidden:
            new_tracks[tid] = replace(t, state="lost")
    return tuple(sorted(new_tracks.values(), key=lambda t: t.id)), assigned, next_id


def forget_lost(tracks: tuple[Track, ...], keep: set[int], last_seen: Mapping[int, int],
                limit: int = LOST_KEPT) -> tuple[Track, ...]:
    """`tracks` with, of each type and kind, at most `limit` lost tracks besides those in `keep` (parts of a
    connection): the ones seen last (`last_seen`: track id → the frame it was last matched), `LOST_KEPT`.

    >>> lost = tuple(Track(i, 1, "screw", (0.01 * i, 0.0), state="lost") for i in range(5))
    >>> [t.id for t in forget_lost(lost, {0}, {0: 1, 1: 9, 2: 4, 3: 7, 4: 2}, limit=2)]
    [0, 1, 3]
    """
    ranked: dict[tuple[int, str], list[Track]] = {}
    for t in tracks:
        if t.state == "lost" and t.id not in keep:
            ranked.setdefault((t.type, t.kind), []).append(t)
    gone: set[int] = set()
    for group in ranked.values():
        if len(group) > limit:
            group.sort(key=lambda t: (last_seen.get(t.id, -1), t.id), reverse=True)
            gone |= {t.id for t in group[limit:]}
    return tracks if not gone else tuple(t for t in tracks if t.id not in gone)
