"""Structure recognition (Section IV.C): bars by fitting the kit's bar model, and the connections between
bars and the screws (`vision.screws` finds those by the kit's colours).

Everything metric is in a 2-D frame on the table plane (`TableFrame`). Bars are fitted in two steps: bars
already known from earlier frames (the tracks, under the stationarity assumption) claim the points inside
their outline first, then sequential RANSAC lines find the new ones; the points are then shared out to their
closest bar, each bar reaching only along its own extent (so two bars lying end to end on one line stay two
bars) and every bar refit (total least squares) a few times, two fits of one bar (parallel, less than half a
bar's width apart, overlapping) merged. A line's extent gives a new bar's centre and kind (a new bar measured
short where it runs over or under a known bar is the kind's length from its free end); a known bar keeps its
kind. Connections: an assignment of screws to bar holes (`linear_sum_assignment`), then the intersection
test: where the lines of two bars cross at a screw, that screw joins both.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from dsl.assembly import Kit

from vision.plane import Plane

LINE_ITERATIONS = 64
CANDIDATES = 6
"""RANSAC lines (by inlier count) whose longest unbroken run is compared before one is taken."""
SEARCH_RETRIES = 10
"""RANSAC searches in one cluster that may find no bar before the search stops."""
REFINE_ROUNDS = 3
MAX_BARS_PER_CLUSTER = 12
"""Bars looked for in one cluster: each is one RANSAC search, so the cost is linear in this number."""
GAP = 0.015
"""Largest gap (m) along a line among the points closest to it inside one bar (a hole or missing pixels
leave less); a line that bridges from one bar to another across a crossing has larger gaps."""
SEARCH_GAP = 0.03
"""The same while searching, before points are shared out: a bar crossed by an already found one has a
gap of that bar's width."""
MIN_COVERAGE = 0.8
"""A run whose stretches are less often this full is not one long bar (it crosses from bar to bar)."""
END_TRIM = 0.015
"""Length (m) at each end of a bar left out when its direction is refit: joints sit at the end holes."""
LENGTH_SLACK = 0.006
"""A run longer than its bar kind by more than this (m) is cut back to the kind's length."""
CONNECT_TOLERANCE = 0.012
"""Largest distance (m) between a screw and a hole it is in: well under the 0.045 m between holes."""


@dataclass(frozen=True)
class TableFrame:
    """Metric 2-D coordinates on the table plane: origin below the camera, axes along camera x and y."""

    plane: Plane
    e1: np.ndarray
    e2: np.ndarray
    rays_dot_n: np.ndarray  # (H, W): n·ray, for ray–plane intersection

    @staticmethod
    def make(plane: Plane, rays: np.ndarray) -> "TableFrame":
        n = np.asarray(plane.normal)
        e1 = np.array([1.0, 0.0, 0.0]) - n[0] * n
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n, e1)
        return TableFrame(plane, e1, e2, (rays @ n).astype(np.float32))

    def points(self, rays: np.ndarray, heights: np.ndarray) -> np.ndarray:
        """Rays (N, 3) meeting the planes `heights` (N,) above the table → 2-D table coordinates (N, 2)."""
        t = (heights - self.plane.offset) / (rays @ np.asarray(self.plane.normal))
        p = rays * t[:, None]
        return np.stack([p @ self.e1, p @ self.e2], axis=1)

    def to_pixel(self, xy: np.ndarray, height: float, fx: float, fy: float, cx: float, cy: float) -> np.ndarray:
        """2-D table coordinates (N, 2) at `height` → pixel coordinates (N, 2)."""
        n = np.asarray(self.plane.normal)
        p = xy[:, :1] * self.e1 + xy[:, 1:2] * self.e2 + (height - self.plane.offset) * n
        return np.stack([fx * p[:, 0] / p[:, 2] + cx, fy * p[:, 1] / p[:, 2] + cy], axis=1)


@dataclass(frozen=True)
class BarFit:
    centre: tuple[float, float]
    direction: tuple[float, float]
    length: float
    kind: str
    points: int


def _tls(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    return centre, vt[0]


def _trimmed_line(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Total least squares on a bar's points without its two ends, where screws and crossing bars sit."""
    centre, direction = _tls(points)
    t = (points - centre) @ direction
    inner = (t > t.min() + END_TRIM) & (t < t.max() - END_TRIM)
    if inner.sum() < 20:
        return centre, direction
    c2, u2 = _tls(points[inner])
    return c2, (u2 if float(u2 @ direction) >= 0 else -u2)


def _coverage(t: np.ndarray, per_metre: float, step: float = 0.005) -> float:
    """Fraction of `step`-long stretches of a run holding at least half the points a bar puts there."""
    edges = np.arange(t.min(), t.max() + step, step)
    counts, _ = np.histogram(t, edges)
    return float((counts >= 0.5 * per_metre * step).mean()) if len(counts) else 0.0


def _run(t: np.ndarray, gap: float) -> np.ndarray:
    """Indices of the largest run of sorted projections `t` without a gap larger than `gap`."""
    order = np.argsort(t)
    ts = t[order]
    cuts = np.nonzero(np.diff(ts) > gap)[0]
    starts = np.concatenate([[0], cuts + 1])
    ends = np.concatenate([cuts + 1, [len(ts)]])
    best = int(np.argmax(ends - starts))
    return order[starts[best]:ends[best]]


def _run_over(t: np.ndarray, cover: np.ndarray, gap: float) -> np.ndarray:
    """Indices of the run of a new bar's projections `t` holding most of them, its gaps (larger than `gap`)
    measured over `t` and `cover` together, the projections of the points inside known bars' outlines on the
    line: where the bar passes over or under known bars their points fill the gap between its own (a bar
    laid across a known one at its centre hole, with a third one's end under its side, showed a gap of 40 mm).
    Without `cover` it is `_run`.

    >>> _run_over(np.array([0.0, 0.01, 0.06, 0.07]), np.array([0.02, 0.03, 0.04, 0.05]), 0.015).tolist()
    [0, 1, 2, 3]
    >>> _run_over(np.array([0.0, 0.01, 0.06, 0.07, 0.08]), np.array([0.02]), 0.015).tolist()
    [2, 3, 4]
    """
    if not len(cover):
        return _run(t, gap)
    both = np.concatenate([t, cover])
    order = np.argsort(both, kind="stable")
    runs = np.concatenate([[0], np.cumsum(np.diff(both[order]) > gap)])
    mine = order < len(t)
    best = int(np.argmax(np.bincount(runs[mine], minlength=int(runs[-1]) + 1)))
    return np.sort(order[mine & (runs == best)])


def _search_line(pts: np.ndarray, rng: np.random.Generator, shortest, band: float, min_points: float,
                 cover: np.ndarray | None = None):
    """One RANSAC line through the points with the most inliers, refit on its longest run (its gaps filled
    by the points of `cover` on it, those of the known bars: `_run_over`); None when that run is too short
    or too thin to be a bar."""
    cover = np.empty((0, 2)) if cover is None else cover
    pairs = rng.integers(0, len(pts), size=(LINE_ITERATIONS, 2))
    d = pts[pairs[:, 1]] - pts[pairs[:, 0]]
    norm = np.linalg.norm(d, axis=1)
    ok = norm > shortest.width
    if not ok.any():
        return None
    d = d[ok] / norm[ok, None]
    base = pts[pairs[ok, 0]]
    normal = np.stack([-d[:, 1], d[:, 0]], axis=1)
    dist = np.abs(((pts[:, None, :] - base[None, :, :]) * normal[None, :, :]).sum(axis=2))
    counts = (dist < band).sum(axis=0)
    best = None
    for cand in np.argsort(-counts)[:CANDIDATES]:        # the most inliers may be a line across a junction:
        inl = np.nonzero(dist[:, cand] < band)[0]         # keep the one with the longest unbroken run
        if len(inl) < min_points:
            break
        centre, direction = _tls(pts[inl])
        for _ in range(2):
            nrm = np.array([-direction[1], direction[0]])
            inl = np.nonzero(np.abs((pts - centre) @ nrm) < band)[0]
            on = np.abs((cover - centre) @ nrm) < band
            inl = inl[_run_over((pts[inl] - centre) @ direction, (cover[on] - centre) @ direction, SEARCH_GAP)]
            centre, direction = _tls(pts[inl])
        t = (pts[inl] - centre) @ direction
        if t.max() - t.min() < 0.6 * shortest.length or len(inl) < min_points:
            continue
        if best is None or len(inl) > len(best[2]):
            best = (centre, direction, inl)
    return best


KNOWN_EXTENT = 0.8
"""A bar known from earlier frames claims the points inside its outline only when they span at least this
fraction of its kind's length (the bar is still all there, not picked up or covered)."""
KNOWN_SLACK = 0.003
"""Distance (m) beyond a known bar's ends within which points are still its own (its outline blurs)."""
DUPLICATE_ANGLE = 10.0
"""Two lines less than this many degrees apart…"""
DUPLICATE_OVERLAP = 0.34
"""…less than half a bar's width apart, whose extents overlap by more than this fraction of the shorter
one are two fits of one bar (bars of the kit lie side by side, never one inside the other); the
line with fewer points is dropped."""


@dataclass(frozen=True)
class _Line:
    """A bar being fitted: the middle of its extent, its direction and half its length; `kind` is set for a
    bar known from earlier frames (its extent is then its kind's)."""

    centre: np.ndarray
    direction: np.ndarray
    half: float
    kind: str | None = None


def _segment(points: np.ndarray, c: np.ndarray, u: np.ndarray, kind: str | None = None) -> _Line:
    """The line through `c` along `u` spanning the projections of `points` (a new bar's run)."""
    t = (points - c) @ u
    return _Line(c + u * float(t.max() + t.min()) / 2, u, float(np.ptp(t)) / 2, kind)


def _distances(points: np.ndarray, lines: list[_Line], kit: Kit) -> np.ndarray:
    """Distance (N, L) of every point to every line's segment (its extent: a known bar's length, a new bar's
    run), infinite beyond the extent and `GAP` more (a new bar grows to its length while refit): a bar lying
    end to end with another is another bar, not part of the same line, and a point inside one bar's extent
    is that bar's rather than a collinear neighbour's."""
    out = np.empty((len(points), len(lines)))
    for k, ln in enumerate(lines):
        rel = points - ln.centre
        along = np.abs(rel @ ln.direction)
        out[:, k] = np.abs(rel @ np.array([-ln.direction[1], ln.direction[0]])) + np.maximum(along - ln.half, 0.0)
        out[along > ln.half + (KNOWN_SLACK if ln.kind is not None else GAP), k] = np.inf
    return out


def _owners(points: np.ndarray, lines: list[_Line], kit: Kit, band: float) -> list[np.ndarray]:
    """The indices of the points closest to each line and within `band` of it."""
    dists = _distances(points, lines, kit)
    owner = np.argmin(dists, axis=1)
    near = dists[np.arange(len(points)), owner] < band
    return [np.nonzero((owner == k) & near)[0] for k in range(len(lines))]


def _merge_duplicates(lines: list[_Line], mine: list[np.ndarray], width: float) -> list[_Line]:
    """`lines` without second fits of one bar (`DUPLICATE_OVERLAP`); a known bar wins over a new one, then the
    line with more points."""
    order = sorted(range(len(lines)), key=lambda k: (lines[k].kind is None, -len(mine[k])))
    kept: list[int] = []
    cos = math.cos(math.radians(DUPLICATE_ANGLE))
    for k in order:
        a = lines[k]
        duplicate = False
        for j in kept:
            b = lines[j]
            if abs(float(a.direction @ b.direction)) < cos:
                continue
            rel = a.centre - b.centre
            if abs(float(rel @ np.array([-b.direction[1], b.direction[0]]))) >= width / 2:
                continue
            t = float(rel @ b.direction)
            overlap = min(t + a.half, b.half) - max(t - a.half, -b.half)
            if overlap > DUPLICATE_OVERLAP * 2 * min(a.half, b.half):
                duplicate = True
                break
        if not duplicate:
            kept.append(k)
    return [lines[k] for k in sorted(kept)]


def _claim_known(points: np.ndarray, remaining: np.ndarray, known, kit: Kit, band: float, min_points: float
                 ) -> tuple[list[_Line], np.ndarray]:
    """Bars known from earlier frames whose outline is still filled with points (`KNOWN_EXTENT`), each taking
    the points inside it, in the order given (older bars first)."""
    lines: list[_Line] = []
    for bar in known:
        c, u = np.array(bar.centre, float), np.array(bar.direction, float)
        kind = kit.bar(bar.kind)
        rel = points[remaining] - c
        t = rel @ u
        inside = (np.abs(rel @ np.array([-u[1], u[0]])) < band) & (np.abs(t) < kind.length / 2 + KNOWN_SLACK)
        if inside.sum() < min_points or np.ptp(t[inside]) < KNOWN_EXTENT * kind.length:
            continue
        lines.append(_Line(c, u, kind.length / 2, bar.kind))
        remaining = remaining[~inside]
    return lines, remaining


def _refit_known(points: np.ndarray, line: _Line, kit: Kit) -> _Line:
    """A known bar refit on its own points: the direction by total least squares, the centre at the middle of
    the points' extent when they span its length (else where it was, moved across to the new line)."""
    c, u = _trimmed_line(points)
    u = u if float(u @ line.direction) >= 0 else -u
    t = (points - c) @ u
    length = kit.bar(line.kind).length
    if np.ptp(t) >= KNOWN_EXTENT * length:
        centre = c + u * (t.max() + t.min()) / 2
    else:
        centre = c + u * float((line.centre - c) @ u)
    return _Line(centre, u, line.half, line.kind)


EXTENT_STEP = 0.005
"""Length (m) of the stretches along a new bar in which its points are counted (`_exclusive_run`)."""
MIN_PIECE = 0.015
"""A stretch of a new bar's own points beyond a known bar it crosses counts only when at least this long (m):
less is the blurred outline of the crossing, not the rest of the bar."""


def _bridged(filled: np.ndarray, covered: np.ndarray, hole: int) -> np.ndarray:
    """`filled` stretches with the short gaps inside one bar bridged: a gap of at most `hole` stretches
    that are neither filled nor covered by a known bar, between a filled stretch and a filled or covered one
    (a hole, a few missing pixels, or the stretch a known bar's outline cuts short, which holds only part of
    its points: at 1.4 m a 5 mm stretch is two pixel rows).

    >>> f = np.array([1, 1, 0, 1, 0, 0, 0, 1, 1, 0, 0, 0], bool)
    >>> c = np.array([0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1], bool)
    >>> _bridged(f, c, 2).astype(int).tolist()
    [1, 1, 1, 1, 0, 0, 0, 1, 1, 1, 0, 0]
    """
    out = filled.copy()
    solid = filled | covered
    k, n = 0, len(filled)
    while k < n:
        if solid[k]:
            k += 1
            continue
        b = k
        while b < n and not solid[b]:
            b += 1
        if 0 < k and b < n and b - k <= hole and (filled[k - 1] or filled[b]):
            out[k:b] = True
        k = b
    return out


def _in_outlines(points: np.ndarray, known: list[_Line], kit: Kit, band: float) -> np.ndarray:
    """Which of `points` (N, 2) lie inside a known bar's outline (within `band` of its axis, `KNOWN_SLACK`
    beyond its ends)."""
    inside = np.zeros(len(points), bool)
    for ln in known:
        rel = points - ln.centre
        inside |= (np.abs(rel @ np.array([-ln.direction[1], ln.direction[0]])) < band) & \
            (np.abs(rel @ ln.direction) < kit.bar(ln.kind).length / 2 + KNOWN_SLACK)
    return inside


def _exclusive_run(points: np.ndarray, run: np.ndarray, c: np.ndarray, u: np.ndarray, known: list[_Line],
                   kit: Kit, band: float, per_metre: float) -> np.ndarray:
    """The part of a new bar's run that is its own: where the line crosses known bars the points inside their
    outlines say nothing about this bar's extent, so the run is the longest chain of stretches filled with
    points outside them (each piece at least `MIN_PIECE`), joined across the known bars (where every stretch
    between two pieces is covered by a known bar or holds its own points: a bar crossing a known one at a
    slant shows short bits of itself beside the crossing) and ending at most a bar's width into one. Without
    known bars the run is returned as it is."""
    t = (points[run] - c) @ u
    inside = _in_outlines(points[run], known, kit, band)
    if not inside.any() or inside.all():
        return run
    edges = np.arange(t.min(), t.max() + EXTENT_STEP, EXTENT_STEP)
    if len(edges) < 2:
        return run
    own, _ = np.histogram(t[~inside], edges)
    cov, _ = np.histogram(t[inside], edges)
    filled = own >= 0.5 * per_metre * EXTENT_STEP
    covered = ~filled & (cov > 0)
    filled = _bridged(filled, covered, int(GAP / EXTENT_STEP) - 1)
    piece = int(math.ceil(MIN_PIECE / EXTENT_STEP - 1e-9))
    pieces: list[tuple[int, int]] = []          # filled stretches [a, b) long enough to be this bar
    k = 0
    while k < len(filled):
        if filled[k]:
            b = k
            while b < len(filled) and filled[b]:
                b += 1
            if b - k >= piece:
                pieces.append((k, b))
            k = b
        else:
            k += 1
    if not pieces:
        return run
    best, chains = None, []
    chain = list(pieces[0])
    solid = filled | covered
    for a, b in pieces[1:]:
        if solid[chain[1]:a].all():             # known bars (and bits of its own beside them) between, no
            chain[1] = b                        # empty stretch: the same bar passing them
        else:
            chains.append(tuple(chain))
            chain = [a, b]
    chains.append(tuple(chain))
    for a, b in chains:
        n = int(own[a:b].sum())
        if best is None or n > best[2]:
            best = (a, b, n)
    a, b, _ = best
    lo_bin, hi_bin = a, b
    while lo_bin > 0 and covered[lo_bin - 1] and a - lo_bin < piece:
        lo_bin -= 1
    while hi_bin < len(covered) and covered[hi_bin] and hi_bin - b < piece:
        hi_bin += 1
    return run[(t >= edges[lo_bin]) & (t <= edges[hi_bin])]


def _covering(points: np.ndarray, in_known: np.ndarray, own: np.ndarray, c: np.ndarray, u: np.ndarray,
              band: float) -> np.ndarray:
    """Projections on the line `c`, `u` of the points within `band` of it that lie inside known bars'
    outlines (`in_known`) and are not the line's `own`: what fills the gaps of its run (`_run_over`)."""
    mask = in_known.copy()
    mask[own] = False
    rel = points[mask] - c
    return (rel @ u)[np.abs(rel @ np.array([-u[1], u[0]])) < band]


def fit_bars(points: np.ndarray, kit: Kit, rng: np.random.Generator, density: float,
             known: tuple[BarFit, ...] | list[BarFit] = ()) -> list[BarFit]:
    """Bars in one cluster's 2-D points: bars `known` from earlier frames first, then sequential RANSAC lines
    for new ones, then closest-line clustering and refits (module docstring).

    `density` is the expected number of points per square metre (from the camera distance), used to tell a
    bar from stray pixels. A known bar whose outline is no longer filled is left to the search.
    """
    kinds = sorted(kit.bars, key=lambda b: b.length)
    shortest = kinds[0]
    band = shortest.width / 2 + 0.002
    min_points = 0.35 * shortest.length * shortest.width * density
    lines, remaining = _claim_known(points, np.arange(len(points)), known, kit, band, min_points)
    in_known = _in_outlines(points, lines, kit, band)
    cover = points[in_known]
    failures = 0
    while len(remaining) >= min_points and len(lines) < MAX_BARS_PER_CLUSTER and failures < SEARCH_RETRIES:
        found = _search_line(points[remaining], rng, shortest, band, min_points, cover)
        if found is None:
            failures += 1
            continue
        centre, direction, inl = found
        lines.append(_segment(points[remaining[inl]], centre, direction))
        remaining = np.setdiff1d(remaining, remaining[inl], assume_unique=True)
    if not lines:
        return []
    for _ in range(REFINE_ROUNDS):
        mine = _owners(points, lines, kit, band)
        lines = _merge_duplicates(lines, mine, shortest.width)
        mine = _owners(points, lines, kit, band)
        new = []
        for ln, own in zip(lines, mine):
            if len(own) < min_points:
                new.append(ln)
            elif ln.kind is not None:
                new.append(_refit_known(points[own], ln, kit))
            else:
                run = own[_run_over((points[own] - ln.centre) @ ln.direction,
                                    _covering(points, in_known, own, ln.centre, ln.direction, band), GAP)]
                c, u = _trimmed_line(points[run])
                new.append(_segment(points[run], c, u if float(u @ ln.direction) >= 0 else -u))
        lines = new
    mine = _owners(points, lines, kit, band)
    lines = _merge_duplicates(lines, mine, shortest.width)
    mine = _owners(points, lines, kit, band)
    known_lines = [k for k in lines if k.kind is not None]
    out = []
    for ln, own in zip(lines, mine):
        if len(own) < min_points:
            continue
        c, u = ln.centre, ln.direction
        if ln.kind is not None:
            out.append(BarFit((float(c[0]), float(c[1])), (float(u[0]), float(u[1])), kit.bar(ln.kind).length,
                              ln.kind, len(own)))
            continue
        run = own[_run_over((points[own] - c) @ u, _covering(points, in_known, own, c, u, band), GAP)]
        run = _exclusive_run(points, run, c, u, known_lines, kit, band,
                             shortest.width * density)
        for final in (False, True):
            t = (points[run] - c) @ u
            lo, hi = float(t.min()), float(t.max())
            length = hi - lo
            kind = min(kinds, key=lambda b: abs(b.length - length))
            while kind is not kinds[0] and _coverage(t, kind.width * density) < MIN_COVERAGE:
                kind = kinds[kinds.index(kind) - 1]   # a line through several bars: take the shorter kind
            if length > kind.length + LENGTH_SLACK:
                # the run reaches into a bar crossing this one's end: the bar is the densest stretch of its
                # own length
                ts = np.sort(t)
                counts = np.searchsorted(ts, ts + kind.length, side="right") - np.arange(len(ts))
                lo = float(ts[int(np.argmax(counts))])
                hi = lo + kind.length
                length = kind.length
            if final:
                break
            inside = run[(t >= lo) & (t <= hi)]
            c2, u2 = _trimmed_line(points[inside])
            c, u = c2, (u2 if float(u2 @ u) >= 0 else -u2)
        if length < MIN_EXTENT * kind.length:
            completed = _over_known(points, run, own, u, kind, known_lines, kit, band, density)
            if completed is None:
                continue
            c, u, lo, hi = completed
            length = hi - lo
        elif length < kind.length:
            lo, hi = _completed(c, u, lo, hi, kind.length, known_lines, kit)
            length = hi - lo
        centre = c + u * (lo + hi) / 2
        out.append(BarFit((float(centre[0]), float(centre[1])), (float(u[0]), float(u[1])), length, kind.name,
                          len(run)))
    return out


MIN_EXTENT = 0.7
"""A new bar's own extent shorter than this fraction of its kind's length is no bar (a stub of a cluster)…"""
OVER_KNOWN_EXTENT = 0.3
"""…unless its points outside the known bars span at least this fraction, one end stops at a known bar and
the rest of its kind's length lies on the cluster's points (`_over_known`): a bar laid with its centre hole
on a screw at a known bar's end can have its whole other half over known parts, and its free half (0.5 of
its length) loses up to a fifth of its length more inside the outline of the bar it joins, crossed at a
slant."""
OVER_KNOWN_FILLED = 0.9
"""Fraction of the points sampled on a completed bar's outline (`_on_points`) that must have a point of the
cluster near them (holes, and the blend at its edges, leave a few without)."""


ABUT_STEP = 0.004
"""Distance (m) beyond a new bar's measured end at which a known bar's outline means the end lies over or
under that bar (hidden among its points) rather than where the measurement stops."""


def _inside_known(p: np.ndarray, known: list[_Line], kit: Kit) -> bool:
    for ln in known:
        rel = p - ln.centre
        kind = kit.bar(ln.kind)
        if abs(float(rel @ np.array([-ln.direction[1], ln.direction[0]]))) < kind.width / 2 + KNOWN_SLACK and \
                abs(float(rel @ ln.direction)) < kind.length / 2 + KNOWN_SLACK:
            return True
    return False


def _completed(c: np.ndarray, u: np.ndarray, lo: float, hi: float, length: float, known: list[_Line],
               kit: Kit) -> tuple[float, float]:
    """The extent (lo, hi) along `u` of a new bar measured shorter than its kind (`length`): when exactly one
    measured end stops at a known bar's outline, the bar runs on over or under that bar (its points there
    are the known bar's), so it is the kind's length from its other, free end; otherwise it is centred on
    what was measured."""
    at_lo = _inside_known(c + u * (lo - ABUT_STEP), known, kit)
    at_hi = _inside_known(c + u * (hi + ABUT_STEP), known, kit)
    if at_lo and not at_hi:
        return hi - length, hi
    if at_hi and not at_lo:
        return lo, lo + length
    mid = (lo + hi) / 2
    return mid - length / 2, mid + length / 2


def _on_points(points: np.ndarray, c: np.ndarray, u: np.ndarray, lo: float, hi: float, width: float,
               density: float) -> float:
    """Fraction of points sampled along the outline of the bar [lo, hi] along `u` from `c` (its axis and two
    lines a quarter of its width beside it, every `EXTENT_STEP`) with a point of `points` within one and a
    half pixels (from `density`, points per square metre)."""
    n = np.array([-u[1], u[0]])
    ts = np.arange(lo + EXTENT_STEP / 2, hi, EXTENT_STEP)
    samples = np.array([c + t * u + v * n for t in ts for v in (-width / 4, 0.0, width / 4)]).reshape(-1, 2)
    if not len(samples) or not len(points):
        return 0.0
    reach = 1.5 / math.sqrt(density)
    box = (points[:, 0] > samples[:, 0].min() - reach) & (points[:, 0] < samples[:, 0].max() + reach) & \
        (points[:, 1] > samples[:, 1].min() - reach) & (points[:, 1] < samples[:, 1].max() + reach)
    near = points[box]
    if not len(near):
        return 0.0
    d2 = ((samples[:, None, :] - near[None, :, :]) ** 2).sum(axis=2).min(axis=1)
    return float((d2 < reach * reach).mean())


WHOLE_SECTION = 0.7
"""A stretch of a bar's piece whose points span at least this fraction of the bar's width across it holds
the bar's whole cross-section (both edges), not one cut by a crossing's outline (`_axis`)."""


def _axis(points: np.ndarray, c: np.ndarray, u: np.ndarray, width: float) -> tuple[np.ndarray, np.ndarray]:
    """The axis of a piece of a bar (its `points`, the line `c`, `u` a first guess) through the middles of
    its whole cross-sections (`WHOLE_SECTION`, per `EXTENT_STEP` along it), fitted twice: where a known
    bar's outline cuts the piece at a slant, the points' own principal axis tilts towards the cut (by up to
    6 degrees on a free half bar), but the middle of a cross-section that still has both edges lies on the
    bar's axis. The first guess when fewer than three stretches are whole.

    >>> pts = np.array([(x, y) for x in np.arange(0, 0.04, 0.002) for y in np.arange(-0.007, 0.0071, 0.002)
    ...                 if y > -0.007 + (0.012 - x) or x > 0.012])     # a bar's end cut at 45 degrees
    >>> c, u = _axis(pts, np.array([0.02, 0.001]), np.array([0.995, 0.0998]), 0.015)
    >>> bool(abs(u[1]) < 0.02 and abs(c[1]) < 0.001)
    True
    """
    for _ in range(2):
        n = np.array([-u[1], u[0]])
        rel = points - c
        t, v = rel @ u, rel @ n
        k = np.floor((t - t.min()) / EXTENT_STEP).astype(np.int64)
        order = np.argsort(k, kind="stable")
        ks, vs, ts = k[order], v[order], t[order]
        starts = np.concatenate([[0], np.nonzero(np.diff(ks))[0] + 1])
        lo, hi = np.minimum.reduceat(vs, starts), np.maximum.reduceat(vs, starts)
        whole = hi - lo >= WHOLE_SECTION * width
        if whole.sum() < 3:
            return c, u
        mid_t = np.add.reduceat(ts, starts) / np.diff(np.concatenate([starts, [len(ks)]]))
        slope, offset = np.polyfit(mid_t[whole], ((lo + hi) / 2)[whole], 1)
        c = c + offset * n
        u = (u + slope * n) / math.hypot(1.0, slope)
    return c, u


def _over_known(points: np.ndarray, run: np.ndarray, own: np.ndarray, u: np.ndarray, kind, known: list[_Line],
                kit: Kit, band: float, density: float) -> tuple[np.ndarray, np.ndarray, float, float] | None:
    """A new bar whose own points (`run`, indices into `points`: `_exclusive_run`) span less than
    `MIN_EXTENT` of its kind because the rest of it lies over (or under) known bars: its axis through
    the run's points outside the known bars' outlines (`_axis`; the points it shares with them lean towards
    its own side), at least `OVER_KNOWN_EXTENT` of its length measured on them, exactly one end stopping at a
    known bar's outline (`_completed`), and the kind's length from the free end on the cluster's `points`
    (`OVER_KNOWN_FILLED`; a stub whose completion would reach onto the table is none). The free end is the
    last of the line's `own` points there (the run stops at the last stretch filled by half). Returns
    (centre, direction, lo, hi), the extent along the direction from the centre, or None when it is no
    bar."""
    free = points[run[~_in_outlines(points[run], known, kit, band)]]
    if len(free) < 3:
        return None
    c, w = _tls(free)
    c, w = _axis(free, c, w if float(w @ u) >= 0 else -w, kind.width)
    t = (free - c) @ w
    lo, hi = float(t.min()), float(t.max())
    if hi - lo < OVER_KNOWN_EXTENT * kind.length:
        return None
    at_lo = _inside_known(c + w * (lo - ABUT_STEP), known, kit)
    at_hi = _inside_known(c + w * (hi + ABUT_STEP), known, kit)
    if at_lo == at_hi:
        return None
    rel = points[own] - c
    t_own = rel @ w
    beside = np.abs(rel @ np.array([-w[1], w[0]])) < band
    if at_lo:
        beyond = t_own[beside & (t_own > hi) & (t_own <= hi + EXTENT_STEP)]
        hi = float(beyond.max()) if len(beyond) else hi
        lo = hi - kind.length
    else:
        beyond = t_own[beside & (t_own < lo) & (t_own >= lo - EXTENT_STEP)]
        lo = float(beyond.min()) if len(beyond) else lo
        hi = lo + kind.length
    if _on_points(points, c, w, lo, hi, kind.width, density) < OVER_KNOWN_FILLED:
        return None
    return c, w, lo, hi


def explained(points: np.ndarray, bars: list[BarFit], kit: Kit) -> float:
    """Fraction of a cluster's points lying on one of its fitted bars (1.0 for a cluster with no points)."""
    if len(points) == 0:
        return 1.0
    covered = np.zeros(len(points), bool)
    for bar in bars:
        c, u = np.array(bar.centre), np.array(bar.direction)
        rel = points - c
        t = rel @ u
        v = rel @ np.array([-u[1], u[0]])
        k = kit.bar(bar.kind)
        covered |= (np.abs(v) < k.width / 2 + 0.003) & (np.abs(t) < bar.length / 2 + 0.003)
    return float(covered.mean())


def hole_positions(bar: BarFit, kit: Kit) -> np.ndarray:
    """Table positions (n, 2) of a fitted bar's holes, in the kit's numbering along its direction."""
    c, u = np.array(bar.centre), np.array(bar.direction)
    return np.array([c + off * u for off in kit.bar(bar.kind).holes])


def infer_connections(screws: list[tuple[float, float]], bars: list[BarFit], kit: Kit,
                      tolerance: float = CONNECT_TOLERANCE) -> set[tuple[int, int, int]]:
    """(screw index, bar index, hole) for every connection in one cluster.

    First an assignment of screws to all bars' holes (Section IV.C: "another assignment problem"), which
    gives each screw one bar; then the intersection test adds the second bar of screws at line crossings.
    """
    out: set[tuple[int, int, int]] = set()
    if not screws or not bars:
        return out
    holes = [(b, r, p) for b, bar in enumerate(bars) for r, p in enumerate(hole_positions(bar, kit))]
    sp = np.array(screws)
    hp = np.array([p for _, _, p in holes])
    cost = np.linalg.norm(sp[:, None, :] - hp[None, :, :], axis=2)
    rows, cols = linear_sum_assignment(cost)
    for i, j in zip(rows, cols):
        if cost[i, j] < tolerance:
            out.add((int(i), holes[j][0], holes[j][1]))
    for a in range(len(bars)):
        for b in range(a + 1, len(bars)):
            ca, ua = np.array(bars[a].centre), np.array(bars[a].direction)
            cb, ub = np.array(bars[b].centre), np.array(bars[b].direction)
            cross = ua[0] * ub[1] - ua[1] * ub[0]
            if abs(cross) < math.sin(math.radians(10)):
                continue
            diff = cb - ca
            ta = (diff[0] * ub[1] - diff[1] * ub[0]) / cross
            tb = (diff[0] * ua[1] - diff[1] * ua[0]) / cross
            if abs(ta) > bars[a].length / 2 + tolerance or abs(tb) > bars[b].length / 2 + tolerance:
                continue
            x = ca + ta * ua
            ds = np.linalg.norm(sp - x, axis=1)
            i = int(np.argmin(ds))
            if ds[i] >= tolerance:
                continue
            for k in (a, b):
                hk = hole_positions(bars[k], kit)
                dh = np.linalg.norm(hk - sp[i], axis=1)
                r = int(np.argmin(dh))
                if dh[r] < tolerance:
                    out.add((i, k, r))
    return out
