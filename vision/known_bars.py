"""A new bar among the bars known from earlier frames (`vision.structure.fit_bars`): the known bars claim
the points inside their outlines first, so a new bar laid over or under them has only part of its points.
Its extent is its own points chained across them (`exclusive_run`; a short bit of it between their outlines
counts where it shows the bar's whole width), and a bar measured short where it runs
over a known bar is its kind's length from its free end (`completed_extent`), even when only its free half is
its own (`over_known`). An end beyond which a known bar lies a layer lower is a free end (`ends_beside`: the
points' heights tell a bar ending beside a lower one from one running on over or under it).
"""
from __future__ import annotations

import math

import numpy as np

from dsl.assembly import Kit

from vision.lines import EXTENT_STEP, GAP, Line, tls, trimmed_line

KNOWN_EXTENT = 0.8
"""A bar known from earlier frames claims the points inside its outline only when they span at least this
fraction of its kind's length (the bar is still all there, not picked up or covered)."""

KNOWN_SLACK = 0.003
"""Distance (m) beyond a known bar's ends within which points are still its own (its outline blurs)."""


def claim_known(points: np.ndarray, remaining: np.ndarray, known, kit: Kit, band: float, min_points: float
                ) -> tuple[list[Line], np.ndarray]:
    """Bars known from earlier frames (`known`: `vision.lines.BarFit`s) whose outline is still filled with
    points (`KNOWN_EXTENT`), each taking the points inside it, in the order given (older bars first)."""
    lines: list[Line] = []
    for bar in known:
        c, u = np.array(bar.centre, float), np.array(bar.direction, float)
        kind = kit.bar(bar.kind)
        rel = points[remaining] - c
        t = rel @ u
        inside = (np.abs(rel @ np.array([-u[1], u[0]])) < band) & (np.abs(t) < kind.length / 2 + KNOWN_SLACK)
        if inside.sum() < min_points or np.ptp(t[inside]) < KNOWN_EXTENT * kind.length:
            continue
        lines.append(Line(c, u, kind.length / 2, bar.kind))
        remaining = remaining[~inside]
    return lines, remaining


def refit_known(points: np.ndarray, line: Line, kit: Kit) -> Line:
    """A known bar refit on its own points: the direction by total least squares, the centre at the middle of
    the points' extent when they span its length (else where it was, moved across to the new line)."""
    c, u = trimmed_line(points)
    u = u if float(u @ line.direction) >= 0 else -u
    t = (points - c) @ u
    length = kit.bar(line.kind).length
    if np.ptp(t) >= KNOWN_EXTENT * length:
        centre = c + u * (t.max() + t.min()) / 2
    else:
        centre = c + u * float((line.centre - c) @ u)
    return Line(centre, u, line.half, line.kind)


MIN_PIECE = 0.015
"""A stretch of a new bar's own points beyond a known bar it crosses counts only when at least this long (m):
less is the blurred outline of the crossing, not the rest of the bar (unless it shows the bar's whole
cross-section: `exclusive_run`)."""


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


def in_outlines(points: np.ndarray, known: list[Line], kit: Kit, band: float) -> np.ndarray:
    """Which of `points` (N, 2) lie inside a known bar's outline (within `band` of its axis, `KNOWN_SLACK`
    beyond its ends)."""
    inside = np.zeros(len(points), bool)
    for ln in known:
        rel = points - ln.centre
        inside |= (np.abs(rel @ np.array([-ln.direction[1], ln.direction[0]])) < band) & \
            (np.abs(rel @ ln.direction) < kit.bar(ln.kind).length / 2 + KNOWN_SLACK)
    return inside


WHOLE_SECTION = 0.7
"""A stretch of a bar's piece whose points span at least this fraction of the bar's width across it holds
the bar's whole cross-section (both edges), not one cut by a crossing's outline (`_axis`, `_whole_sections`)."""


def _whole_sections(points: np.ndarray, t: np.ndarray, c: np.ndarray, u: np.ndarray, edges: np.ndarray,
                    width: float, pixel: float) -> np.ndarray:
    """Per stretch between `edges` along the line (`c`, `u`): whether the `points` in it (their projections
    `t`) span the bar's whole cross-section, both edges of a bar of `width` (`WHOLE_SECTION` of it, less one
    `pixel`, the spacing of the points: a pixel grid samples a bar a pixel short of its width), not the sliver
    of a known bar's outline blurred beyond it."""
    v = (points - c) @ np.array([-u[1], u[0]])
    k = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, len(edges) - 2)
    lo = np.full(len(edges) - 1, np.inf)
    hi = np.full(len(edges) - 1, -np.inf)
    np.minimum.at(lo, k, v)
    np.maximum.at(hi, k, v)
    return hi - lo >= WHOLE_SECTION * width - pixel


LOWER = 0.75
"""A new bar ends beside a known bar, not over or under it, when that bar's points just beyond its end lie
more than this fraction of a bar's thickness below the new bar's top at that end (`ends_beside`): passing
over it, the new bar would be seen at its own height there; passing under it, that bar would be higher."""

BESIDE_REACH = 0.01
"""How far (m) beyond a new bar's measured end, and before it, `ends_beside` compares heights, within its
width (a lower bar beside its edges, or beyond its real end, says nothing about whether it runs on over a
known bar: its measured end may stop short of its real one where the known bar owns the points)."""

BESIDE_QUANTILE = 0.75
"""The height `ends_beside` takes of a new bar's own points before an end for its top: a bar's top is its
highest surface, and its holes (one a centimetre from each end), the blur at its end and any head in a hole
lie lower or are few, so the quantile is its top where the median can be the hole's floor."""

BESIDE_LEVEL = 0.3
"""Fraction of the known bars' points beyond a new bar's end at its top's level (no more than `LOWER` of a
thickness below it) under which the bar ends there (`ends_beside`). Where it runs on over a known bar, most
of them are its own top (its end hole and the depth's noise take some); beside a bar a layer lower, only the
blur of its end and that noise reach its level (at 1.6 m the depth's steps are 8 mm, more than a layer, so
a fraction is steadier than comparing two quantiles)."""


def ends_beside(points: np.ndarray, heights: np.ndarray | None, c: np.ndarray, u: np.ndarray, end: float,
                sign: int, known: list[Line], kit: Kit, band: float, width: float, thickness: float) -> float | None:
    """Whether the new bar on the line (`c`, `u`) ends at `end` (along `u`; `sign` +1 for its high end, -1
    for its low one) beside a known bar lower than itself: fewer than `BESIDE_LEVEL` of the known bars'
    points within its `width` and `BESIDE_REACH` beyond the end at its top's level (`LOWER`), its top the
    `BESIDE_QUANTILE` of the `heights` (one per point) of its own points (outside the known outlines) within
    `BESIDE_REACH` before it. Returns the height of its top there when it ends beside one, else None (also
    without heights or with fewer than three points either side).

    >>> from dsl.assembly import BarKind, Kit, ScrewKind
    >>> kit = Kit((BarKind("bar3", 0.11, 0.015, 0.006, (-0.045, 0.045, 0.0), 0.006, (196, 146, 84)),),
    ...           ScrewKind(0.012, 0.004, 0.02, (70, 110, 190), 0.006, (240, 40, 170)), "bar3", 0.02)
    >>> xs = np.arange(-0.06, 0.03, 0.002)
    >>> pts = np.array([(x, y) for x in xs for y in (-0.004, 0.0, 0.004)])
    >>> known = [Line(np.array([-0.0575, 0.0]), np.array([0.0, 1.0]), 0.055, "bar3")]   # across the line
    >>> low = np.where(pts[:, 0] < -0.05, 0.012, 0.024)                 # the known bar a layer below
    >>> ends_beside(pts, low, np.zeros(2), np.array([1.0, 0.0]), -0.05, -1, known, kit, 0.0095, 0.015, 0.006)
    0.024
    >>> ends_beside(pts, np.full(len(pts), 0.024), np.zeros(2), np.array([1.0, 0.0]), -0.05, -1, known,
    ...             kit, 0.0095, 0.015, 0.006) is None    # the same height there: it may run on over it
    True
    """
    if heights is None or not known:
        return None
    rel = points - c
    t = sign * (rel @ u - end)
    on = (np.abs(rel @ np.array([-u[1], u[0]])) < width / 2) & (np.abs(t) <= BESIDE_REACH)
    inside = in_outlines(points[on], known, kit, band)
    h, t = heights[on], t[on]
    beyond = h[inside & (t > 0)]
    mine = h[~inside & (t <= 0)]
    if len(beyond) < 3 or len(mine) < 3:
        return None
    top = float(np.quantile(mine, BESIDE_QUANTILE))
    return top if float(np.mean(beyond >= top - LOWER * thickness)) < BESIDE_LEVEL else None


def exclusive_run(points: np.ndarray, run: np.ndarray, c: np.ndarray, u: np.ndarray, known: list[Line],
                  kit: Kit, band: float, width: float, density: float, heights: np.ndarray | None = None,
                  thickness: float = 0.0) -> np.ndarray:
    """The part of a new bar's run that is its own: where the line crosses known bars the points inside their
    outlines say nothing about this bar's extent, so the run is the longest chain of stretches filled with
    points outside them (each piece at least `MIN_PIECE`, or shorter where it shows the bar's whole
    cross-section, `_whole_sections`: a bar laid among known ones shows bits of itself 10 mm long between
    their outlines, held-out 7919 #061), joined across the known bars (where every stretch between two pieces
    is covered by a known bar's points on the line, whichever line they are closest to, or holds its own
    points: a bar crossing a known one at a slant shows short bits of itself beside the crossing), holding at
    least one piece of `MIN_PIECE`, and ending at most a bar's width into a known bar, not at all into one
    lower than itself (`ends_beside`, with the points' `heights` and the bar's `thickness`: held-out 40961
    #044, a bar laid over one known bar's end and beside another's edge). `width` is the bar's,
    `density` the points per square metre. Without known bars the run is returned as it is."""
    t = (points[run] - c) @ u
    inside = in_outlines(points[run], known, kit, band)
    if not inside.any() or inside.all():
        return run
    edges = np.arange(t.min(), t.max() + EXTENT_STEP, EXTENT_STEP)
    if len(edges) < 2:
        return run
    own, _ = np.histogram(t[~inside], edges)
    rel = points - c                            # a stretch is covered by the known bars' points on the line,
    on = np.abs(rel @ np.array([-u[1], u[0]])) < band     # whichever line they are closest to (where a known
    t_on = rel[on] @ u                          # bar crosses at a right angle, all of them are its own)
    cov, _ = np.histogram(t_on[in_outlines(points[on], known, kit, band)], edges)
    full = own >= 0.5 * width * density * EXTENT_STEP
    covered = ~full & (cov > 0)
    filled = _bridged(full, covered, int(GAP / EXTENT_STEP) - 1)
    piece = int(math.ceil(MIN_PIECE / EXTENT_STEP - 1e-9))
    whole = _whole_sections(points[run[~inside]], t[~inside], c, u, edges, width, 1 / math.sqrt(density))
    pieces: list[tuple[int, int]] = []          # filled stretches [a, b) long enough to be this bar, or
    k = 0                                       # shorter ones showing its whole cross-section
    while k < len(filled):
        if filled[k]:
            b = k
            while b < len(filled) and filled[b]:
                b += 1
            if b - k >= piece or whole[k:b].any():
                pieces.append((k, b))
            k = b
        else:
            k += 1
    if not any(b - a >= piece for a, b in pieces):
        return run
    best, chains = None, []
    chain = [*pieces[0], pieces[0][1] - pieces[0][0] >= piece]
    solid = filled | covered
    for a, b in pieces[1:]:
        if solid[chain[1]:a].all():             # known bars (and bits of its own beside them) between, no
            chain[1] = b                        # empty stretch: the same bar passing them
            chain[2] = chain[2] or b - a >= piece
        else:
            chains.append(tuple(chain))
            chain = [a, b, b - a >= piece]
    chains.append(tuple(chain))
    for a, b, long in chains:                   # a chain of short pieces alone is no bar
        n = int(own[a:b].sum())
        if long and (best is None or n > best[2]):
            best = (a, b, n)
    a, b, _ = best
    lo_bin, hi_bin = a, b
    beside = [ends_beside(points, heights, c, u, edges[k], sign, known, kit, band, width, thickness)
              for k, sign in ((a, -1), (b, 1))]
    while beside[0] is None and lo_bin > 0 and covered[lo_bin - 1] and a - lo_bin < piece:
        lo_bin -= 1
    while beside[1] is None and hi_bin < len(covered) and covered[hi_bin] and hi_bin - b < piece:
        hi_bin += 1
    keep = (t >= edges[lo_bin]) & (t <= edges[hi_bin])
    for top, near in ((beside[0], (t >= edges[max(a - 1, 0)]) & (t <= edges[hi_bin])),
                      (beside[1], (t <= edges[min(b + 1, len(edges) - 1)]) & (t >= edges[lo_bin]))):
        if top is not None:                     # its own points at its height where it ends beside one
            keep |= near & ~inside & (heights[run] >= top - LOWER * thickness)
    return run[keep]


MIN_EXTENT = 0.7
"""A new bar's own extent shorter than this fraction of its kind's length is no bar (a stub of a cluster)…"""

OVER_KNOWN_EXTENT = 0.3
"""…unless its points outside the known bars span at least this fraction, one end stops at a known bar and
the rest of its kind's length lies on the cluster's points (`over_known`): a bar laid with its centre hole
on a screw at a known bar's end can have its whole other half over known parts, and its free half (0.5 of
its length) loses up to a fifth of its length more inside the outline of the bar it joins, crossed at a
slant."""

OVER_KNOWN_FILLED = 0.9
"""Fraction of the points sampled on a completed bar's outline (`_on_points`) that must have a point of the
cluster near them (holes, and the blend at its edges, leave a few without)."""

ABUT_STEP = 0.004
"""Distance (m) beyond a new bar's measured end at which a known bar's outline means the end lies over or
under that bar (hidden among its points) rather than where the measurement stops."""


def _inside_known(p: np.ndarray, known: list[Line], kit: Kit) -> bool:
    for ln in known:
        rel = p - ln.centre
        kind = kit.bar(ln.kind)
        if abs(float(rel @ np.array([-ln.direction[1], ln.direction[0]]))) < kind.width / 2 + KNOWN_SLACK and \
                abs(float(rel @ ln.direction)) < kind.length / 2 + KNOWN_SLACK:
            return True
    return False


def completed_extent(c: np.ndarray, u: np.ndarray, lo: float, hi: float, length: float, known: list[Line],
                     kit: Kit, beside: tuple[bool, bool] = (False, False)) -> tuple[float, float]:
    """The extent (lo, hi) along `u` of a new bar measured shorter than its kind (`length`): when exactly one
    measured end stops at a known bar's outline, the bar runs on over or under that bar (its points there
    are the known bar's), so it is the kind's length from its other, free end; otherwise it is centred on
    what was measured. An end `beside` a lower known bar (`ends_beside`; for lo, hi) stops there."""
    at_lo = not beside[0] and _inside_known(c + u * (lo - ABUT_STEP), known, kit)
    at_hi = not beside[1] and _inside_known(c + u * (hi + ABUT_STEP), known, kit)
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


def over_known(points: np.ndarray, run: np.ndarray, own: np.ndarray, u: np.ndarray, kind, known: list[Line],
               kit: Kit, band: float, density: float) -> tuple[np.ndarray, np.ndarray, float, float] | None:
    """A new bar whose own points (`run`, indices into `points`: `exclusive_run`) span less than
    `MIN_EXTENT` of its kind because the rest of it lies over (or under) known bars: its axis through
    the run's points outside the known bars' outlines (`_axis`; the points it shares with them lean towards
    its own side), at least `OVER_KNOWN_EXTENT` of its length measured on them, exactly one end stopping at a
    known bar's outline (`completed_extent`), and the kind's length from the free end on the cluster's `points`
    (`OVER_KNOWN_FILLED`; a stub whose completion would reach onto the table is none). The free end is the
    last of the line's `own` points there (the run stops at the last stretch filled by half). Returns
    (centre, direction, lo, hi), the extent along the direction from the centre, or None when it is no
    bar."""
    free = points[run[~in_outlines(points[run], known, kit, band)]]
    if len(free) < 3:
        return None
    c, w = tls(free)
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
