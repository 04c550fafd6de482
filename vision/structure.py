"""Structure recognition (Section IV.C): bars by fitting the kit's bar model, and the connections between
bars and the screws (`vision.screws` finds those by the kit's colours).

Everything metric is in a 2-D frame on the table plane (`TableFrame`). Bars are fitted in two steps: bars
already known from earlier frames (the tracks, under the stationarity assumption) claim the points inside
their outline first, then sequential RANSAC lines find the new ones; the points are then shared out to their
closest bar, each bar reaching only along its own extent (so two bars lying end to end on one line stay two
bars) and every bar refit (total least squares) a few times, two fits of one bar (parallel, less than half a
bar's width apart, overlapping) merged. A new bar passes over or under known bars: its extent is its own
points' chained across them (`exclusive_run`). A line's extent gives a new bar's centre and kind (a new bar measured
short where it runs over or under a known bar is the kind's length from its free end, even when only its
free half is its own: `over_known`); a known bar keeps its kind (`vision.known_bars` holds the rules for bars
among known ones, `vision.lines` the line fitting). Connections: an assignment of screws to bar holes
(`linear_sum_assignment`), then the intersection test: where the lines of two bars cross at a screw, that
screw joins both.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from dsl.assembly import Kit

from vision.known_bars import (KNOWN_SLACK, MIN_EXTENT, claim_known, completed_extent, ends_beside, exclusive_run,
                               over_known, refit_known)
from vision.lines import GAP, BarFit, Line, coverage, run_of, spanning_line, tls, trimmed_line
from vision.plane import Plane

LINE_ITERATIONS = 64

CANDIDATES = 6
"""RANSAC lines (by inlier count) whose longest unbroken run is compared before one is taken."""

SEARCH_RETRIES = 10
"""RANSAC searches in one cluster that may find no bar before the search stops."""

REFINE_ROUNDS = 3

MAX_BARS_PER_CLUSTER = 12
"""Bars looked for in one cluster: each is one RANSAC search, so the cost is linear in this number."""

SEARCH_GAP = 0.03
"""The same while searching, before points are shared out: a bar crossed by an already found one has a
gap of that bar's width."""

MIN_COVERAGE = 0.8
"""A run whose stretches are less often this full is not one long bar (it crosses from bar to bar)."""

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


def _search_line(pts: np.ndarray, rng: np.random.Generator, shortest, band: float, min_points: float):
    """One RANSAC line through the points with the most inliers, refit on its longest run; None when that
    run is too short or too thin to be a bar."""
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
        centre, direction = tls(pts[inl])
        for _ in range(2):
            nrm = np.array([-direction[1], direction[0]])
            inl = np.nonzero(np.abs((pts - centre) @ nrm) < band)[0]
            inl = inl[run_of((pts[inl] - centre) @ direction, SEARCH_GAP)]
            centre, direction = tls(pts[inl])
        t = (pts[inl] - centre) @ direction
        if t.max() - t.min() < 0.6 * shortest.length or len(inl) < min_points:
            continue
        if best is None or len(inl) > len(best[2]):
            best = (centre, direction, inl)
    return best


DUPLICATE_ANGLE = 10.0
"""Two lines less than this many degrees apart…"""

DUPLICATE_OVERLAP = 0.34
"""…less than half a bar's width apart, whose extents overlap by more than this fraction of the shorter
one are two fits of one bar (bars of the kit lie side by side, never one inside the other); the
line with fewer points is dropped."""


def _distances(points: np.ndarray, lines: list[Line], kit: Kit) -> np.ndarray:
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


def _owners(points: np.ndarray, lines: list[Line], kit: Kit, band: float) -> list[np.ndarray]:
    """The indices of the points closest to each line and within `band` of it."""
    dists = _distances(points, lines, kit)
    owner = np.argmin(dists, axis=1)
    near = dists[np.arange(len(points)), owner] < band
    return [np.nonzero((owner == k) & near)[0] for k in range(len(lines))]


def _merge_duplicates(lines: list[Line], mine: list[np.ndarray], width: float) -> list[Line]:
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


def fit_bars(points: np.ndarray, kit: Kit, rng: np.random.Generator, density: float,
             known: tuple[BarFit, ...] | list[BarFit] = (), heights: np.ndarray | None = None) -> list[BarFit]:
    """Bars in one cluster's 2-D points: bars `known` from earlier frames first, then sequential RANSAC lines
    for new ones, then closest-line clustering and refits (module docstring).

    `density` is the expected number of points per square metre (from the camera distance), used to tell a
    bar from stray pixels. A known bar whose outline is no longer filled is left to the search. `heights`
    (one per point, above the table) tell a new bar ending beside a lower known bar from one running on over
    or under it (`vision.known_bars.ends_beside`).
    """
    kinds = sorted(kit.bars, key=lambda b: b.length)
    shortest = kinds[0]
    band = shortest.width / 2 + 0.002
    min_points = 0.35 * shortest.length * shortest.width * density
    lines, remaining = claim_known(points, np.arange(len(points)), known, kit, band, min_points)
    failures = 0
    while len(remaining) >= min_points and len(lines) < MAX_BARS_PER_CLUSTER and failures < SEARCH_RETRIES:
        found = _search_line(points[remaining], rng, shortest, band, min_points)
        if found is None:
            failures += 1
            continue
        centre, direction, inl = found
        lines.append(spanning_line(points[remaining[inl]], centre, direction))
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
                new.append(refit_known(points[own], ln, kit))
            else:
                run = own[run_of((points[own] - ln.centre) @ ln.direction, GAP)]
                c, u = trimmed_line(points[run])
                new.append(spanning_line(points[run], c, u if float(u @ ln.direction) >= 0 else -u))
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
        run = own[run_of((points[own] - c) @ u, GAP)]
        run = exclusive_run(points, run, c, u, known_lines, kit, band, shortest.width, density, heights,
                            shortest.thickness)
        for final in (False, True):
            t = (points[run] - c) @ u
            lo, hi = float(t.min()), float(t.max())
            length = hi - lo
            kind = min(kinds, key=lambda b: abs(b.length - length))
            while kind is not kinds[0] and coverage(t, kind.width * density) < MIN_COVERAGE:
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
            c2, u2 = trimmed_line(points[inside])
            c, u = c2, (u2 if float(u2 @ u) >= 0 else -u2)
        if length < MIN_EXTENT * kind.length:
            completed = over_known(points, run, own, u, kind, known_lines, kit, band, density)
            if completed is None:
                continue
            c, u, lo, hi = completed
            length = hi - lo
        elif length < kind.length:
            beside = tuple(ends_beside(points, heights, c, u, end, sign, known_lines, kit, band, kind.width,
                                       kind.thickness) is not None for end, sign in ((lo, -1), (hi, 1)))
            lo, hi = completed_extent(c, u, lo, hi, kind.length, known_lines, kit, beside)
            length = hi - lo
        centre = c + u * (lo + hi) / 2
        out.append(BarFit((float(centre[0]), float(centre[1])), (float(u[0]), float(u[1])), length, kind.name,
                          len(run)))
    return out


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
