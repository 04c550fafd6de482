"""Screws found by the kit's colours (Section IV.C): the least share of a screw that explains each pixel's
colour, summed over a head-sized disk at the table's distance, one screw per peak.

A pixel's chromaticity is a mixture of the colours seen through it (the screw head's and dot's, the bars',
the table's), so the screw's share of a pixel is found by unmixing, not by a nearest-colour test: a head 4
pixels across (1.4–1.6 m) whose edge pixels blend into the bar, or a colour image resampled by a fraction of
a pixel by the registration, keeps the sum of its shares (a nearest-colour test lost half the head and every
screw in a bar at 1.45 m). Two checks keep the table out: a patch of the table's colour larger than two heads
is table (a lit corner or the gaps between packed bars, read as objects), and a screw must fill most of its
head's disk and hold a pixel of pure screw colour. A correlation template was tried before the colours and
dropped: its ring mixed table and bar colours.

Colour alone cannot tell a head from a table of nearly its colour: the table seen through a bar's hole or
between packed parts reads as a head, and a row of heads on such a table joins into one patch of the table's
colour. Once the registration has put the colour on the depth, the depth is a second, independent witness
(`head_rise`): a head rises above whatever it rests on (the bar it joins, the table for a loose screw) — a
hole or a gap lies below the bars around it and is dropped, and a candidate the table's colour explains is
kept only when it rises on its own pixels, those of the screw's colour (`screw_candidates`): the table of that
colour seen in a bar's hole or beside its edge, where the Kinect drops the depth, leaves the bar as the disk's
middle, risen above the table around it, while the pixels of the head's colour lie on the table (9753 default
#53). Before the registration, and without depth, colour decides, except on a table of the heads' own colour
(`heads_of_the_tables_colour`): there a candidate that the table's colour explains waits for the depth (a bar's
hole in the parts area, read by colour alone in the first frames, was confirmed into a connection before the
registration was done).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import cv2
import numpy as np

from dsl.assembly import Kit

SCREW_FILL = 0.7
"""Fraction of a screw head's area (in pixels at the table's distance) that the screw's colours must fill,
summed as screw fractions (`screw_fraction`) over a disk half a pixel wider than the head, for a screw to be
there. The sum is kept by blur and by the sub-pixel resampling of the registration (a mixed pixel counts by
its share), so a whole head scores 0.8–1.1 at any camera height (measured over the random scenes of seeds
4242 and 8080, 1.0–1.6 m); a bar's hole and the gaps beside it, showing a table of nearly the head's colour,
score up to 0.6."""
SCREW_CORE = 0.9
"""A screw's head holds at least one pixel of this screw share (its middle, the dot and the head around it, is
pure screw colour even when its edge blends): a table whose colour lies between the bars' and a screw's,
read as objects (a lit corner), has shares about a half everywhere and none pure."""
TABLE_TOLERANCE = 0.03
"""Chromaticity distance from the table's colour within which a pixel has the table's colour: the table's own
pixels lie within 0.02 of it under the Kinect's noise and a lit corner's clipping; a head, even blended, 0.04
and more away unless the table has the head's colour."""
TABLE_PATCH = 2.0
"""Object pixels of the table's colour joined into a patch larger than this many heads (in pixels at the
table's distance) are table, whatever their screw share: a table of the dot's colour read as objects (a lit
corner) is otherwise all screw, and a table near the head's colour seen in the gaps between packed bars
(objects by the smoothed height) is otherwise a row of heads. A head of the table's own colour lying on a bar
is one head's patch, and a bar's hole showing such a table a quarter of one, so both keep their shares.
Patches are joined through pixels within twice `TABLE_TOLERANCE` (noise breaks a strip of table pixels into
pieces smaller than a head) and must hold a pixel within it. With the depth (`screw_candidates`) a patch is
not cleared but must rise: heads 3.5 mm apart on a table of nearly their colour are one such patch."""
SCREW_COLOUR_TOLERANCE = 0.04
"""Chromaticity distance beyond every mixture of the kit's and the table's colours within which a pixel is
still read as its nearest mixture (colour noise and clipping; 0.04 is about four of the Kinect's colour
σ at a head's brightness): a colour farther away is neither screw nor part (a hand, a reflection)."""


def chromaticity(rgb: np.ndarray) -> np.ndarray:
    """(r, g) / (r + g + b) per pixel (float32 (…, 2)): colour without brightness, so lighting changes and
    gradients leave it alone."""
    c = rgb.astype(np.float32)
    total = c.sum(axis=-1, keepdims=True) + np.float32(1.0)
    return c[..., :2] / total


def _unique(points: list[np.ndarray]) -> list[np.ndarray]:
    out: list[np.ndarray] = []
    for p in points:
        if all(float(np.abs(p - q).max()) > 1e-6 for q in out):
            out.append(p)
    return out


def screw_fraction(rgb: np.ndarray, kit: Kit, table: tuple[float, float, float] | None = None) -> np.ndarray:
    """The least share of a screw in each pixel (float32 (…), 0–1) that explains its colour.

    A pixel's chromaticity is a mixture of the colours seen through it: the screw head's and dot's, the bar
    kinds' and, with `table` (its colour as measured in this frame), the table's. Mixtures of colours lie in
    the convex hull of their chromaticities, and the least screw share of a mixture giving the pixel's
    chromaticity is found on a triangle of three of those colours (a linear programme's basic solution): the
    smallest screw weight over the triangles holding the pixel. Blends of bar and table are then no screw at
    all; half a head blended into the bar by a sub-pixel shift is about half a screw, and a head's edge
    pixels add up to the part of the head they hold. A pixel outside every mixture but within
    `SCREW_COLOUR_TOLERANCE` of one is read as the nearest; farther ones are no screw.

    Chromaticity has two dimensions, so four colours can explain one pixel in more than one way: a grey
    table lies on the line from the head's colour to the bar's, and a half-head pixel is then also a blend
    of bar and table. `find_screws_by_colour` therefore passes `table` only for pixels beside the table.

    >>> from dsl.assembly import BarKind, Kit, ScrewKind
    >>> kit = Kit((BarKind("bar3", 0.11, 0.015, 0.006, (-0.045, 0.045, 0.0), 0.006, (196, 146, 84)),),
    ...           ScrewKind(0.012, 0.004, 0.02, (70, 110, 190), 0.006, (240, 40, 170)), "bar3", 0.02)
    >>> head, bar, grey = np.array(kit.screw.colour, float), np.array(kit.bars[0].colour, float), (188, 196, 204)
    >>> px = np.array([head, bar, (head + bar) / 2, (2 * bar + head) / 3])
    >>> [round(float(s), 2) for s in screw_fraction(px, kit)]
    [1.0, 0.0, 0.46, 0.3]
    >>> [round(float(s), 2) for s in screw_fraction(px, kit, grey)]       # the blends are bar and table too
    [1.0, 0.0, 0.05, 0.03]
    """
    shape = rgb.shape[:-1]
    p = chromaticity(rgb).reshape(-1, 2)
    colours = [kit.screw.colour, kit.screw.dot_colour] + [b.colour for b in kit.bars] + \
        ([] if table is None else [table])
    chroma = list(chromaticity(np.array(colours, np.float32)))
    screws = _unique(chroma[:2])
    grounds = [g for g in _unique(chroma[2:]) if all(float(np.abs(g - s).max()) > 1e-6 for s in screws)]
    vertices = screws + grounds
    weight = [1.0] * len(screws) + [0.0] * len(grounds)
    px, py = np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1])
    n = len(vertices)
    # every triangle at once (rows of (triangles, pixels)), each value by the same float32 operations as
    # one triangle at a time: the shares are the same to the bit
    rows = []
    for i in range(n):
        for j in range(i + 1, n):
            for k in range(j + 1, n):
                a, b, c = vertices[i], vertices[j], vertices[k]
                e1, e2 = b - a, c - a
                det = float(e1[0] * e2[1] - e1[1] * e2[0])
                if abs(det) < 1e-9:
                    continue
                rows.append((a[0], a[1], e2[1] / det, e2[0] / det, e1[0] / det, e1[1] / det,
                             weight[i], weight[j], weight[k]))
    if rows:
        t = np.array(rows, np.float32).T[:, :, None]
        rx, ry = px - t[0], py - t[1]
        wb = rx * t[2]
        wb -= ry * t[3]
        wc = ry * t[4]
        wc -= rx * t[5]
        wa = 1.0 - wb
        wa -= wc
        share = wa * t[6]
        share += wb * t[7]
        share += wc * t[8]
        share[(wa < 0) | (wb < 0) | (wc < 0)] = np.inf
        lam = share.min(axis=0)
    else:
        lam = np.full(len(p), np.inf, np.float32)
    out = np.where(np.isfinite(lam), lam, 0.0).astype(np.float32)
    rest = np.nonzero(~np.isfinite(lam))[0]
    if len(rest):
        edges = [(vertices[i][0], vertices[i][1], *(vertices[j] - vertices[i]),
                  float((vertices[j] - vertices[i]) @ (vertices[j] - vertices[i])), weight[i], weight[j] - weight[i])
                 for i in range(n) for j in range(i + 1, n)]
        e = np.array(edges, np.float32).T[:, :, None]
        rx, ry = px[rest] - e[0], py[rest] - e[1]
        t = rx * e[2]
        t += ry * e[3]
        t /= e[4]
        np.clip(t, 0.0, 1.0, out=t)
        dx, dy = rx - t * e[2], ry - t * e[3]
        dist2 = dx * dx
        dist2 += dy * dy
        best = dist2.argmin(axis=0)              # the first nearest edge, as one edge at a time kept it
        cols = np.arange(len(rest))
        share = t * e[6]
        share += e[5]
        out[rest] = np.where(dist2[best, cols] <= SCREW_COLOUR_TOLERANCE ** 2, share[best, cols], 0.0)
    return np.clip(out, 0.0, 1.0).reshape(shape)


def screw_shares(rgb: np.ndarray, box: tuple[int, int, int, int], kit: Kit, objects: np.ndarray | None = None,
                 table: tuple[float, float, float] | None = None, radius_px: float | None = None) -> np.ndarray:
    """The screw share (`screw_fraction`, float32) of every pixel of the image region `box` = (x0, y0, x1,
    y1). With `objects` (bool (H, W)) pixels that are not objects have none, and the table's colour `table`
    is a possible mixture only in object pixels beside a table pixel (`screw_fraction`). Object pixels of the
    table's colour (`TABLE_TOLERANCE`) in patches larger than `TABLE_PATCH` heads of radius `radius_px` (any
    patch without it) have none."""
    share, tabled, _ = _shares(rgb, box, kit, objects, table, radius_px)
    share[tabled] = 0.0
    return share


class _Shares(NamedTuple):
    """A region's screw shares before the table's patches are cleared (`screw_shares`), those patches, and
    the object pixels away from the objects' edge (where the table's colour is not a mixture `screw_fraction`
    was given)."""

    share: np.ndarray
    tabled: np.ndarray
    interior: np.ndarray


def _shares(rgb: np.ndarray, box: tuple[int, int, int, int], kit: Kit, objects: np.ndarray | None,
            table: tuple[float, float, float] | None, radius_px: float | None) -> _Shares:
    """`screw_shares` before the table's patches are cleared, with those patches (`_Shares`)."""
    x0, y0, x1, y1 = box
    region = rgb[y0:y1, x0:x1]
    inner = np.ones((y1 - y0, x1 - x0), bool) if objects is None else objects[y0:y1, x0:x1]
    share = np.zeros((y1 - y0, x1 - x0), np.float32)
    edge = inner & ~cv2.erode(inner.astype(np.uint8), np.ones((3, 3), np.uint8),
                              borderType=cv2.BORDER_REPLICATE).astype(bool)
    if objects is None:
        edge[:] = True
    interior = inner & ~edge
    share[interior] = screw_fraction(region[interior], kit)
    share[edge] = screw_fraction(region[edge], kit, table)
    tabled = np.zeros(share.shape, bool)
    if table is not None:
        near = chromaticity(region) - chromaticity(np.array(table, np.float32))
        d2 = (near * near).sum(axis=-1)
        tabled = (d2 < np.float32(TABLE_TOLERANCE ** 2)) & inner
        if radius_px is not None and tabled.any():
            joined = (d2 < np.float32((2 * TABLE_TOLERANCE) ** 2)) & inner
            n, labels, stats, _ = cv2.connectedComponentsWithStats(joined.astype(np.uint8), connectivity=8)
            big = stats[:, cv2.CC_STAT_AREA] > TABLE_PATCH * math.pi * radius_px * radius_px
            big &= np.bincount(labels[tabled], minlength=n) > 0
            big[0] = False
            tabled = big[labels]
    return _Shares(share, tabled, interior)


def _table_free_score(shares: _Shares, region: np.ndarray, kit: Kit, table: tuple[float, float, float],
                      v: int, u: int, disk: np.ndarray) -> float:
    """The head-sized score at (v, u) of the region with the table's colour a possible mixture in every pixel
    (not only beside the table) and its patches cleared: what is left of a screw when each pixel may also be
    the table, seen through a hole or between parts. Computed for one disk (`disk`, (2r+1)², as the score's)."""
    r = disk.shape[0] // 2
    h, w = shares.share.shape
    v0, v1, u0, u1 = max(0, v - r), min(h, v + r + 1), max(0, u - r), min(w, u + r + 1)
    least = shares.share[v0:v1, u0:u1].copy()
    some = shares.interior[v0:v1, u0:u1] & (least > 0)    # a mixture more only lowers a share, never raises it
    if some.any():
        least[some] = screw_fraction(region[v0:v1, u0:u1][some], kit, table)
    least[shares.tabled[v0:v1, u0:u1]] = 0.0
    weights = disk[v0 - (v - r):v1 - (v - r), u0 - (u - r):u1 - (u - r)]
    return float((least * weights).sum())


HEAD_TABLE = 2 * TABLE_TOLERANCE
"""A table whose chromaticity lies within this of the screw head's has the heads' colour: its own pixels (within
`TABLE_TOLERANCE` of it) and a head's, blended or not, overlap under the Kinect's colour noise, so the table
seen in a bar's hole or between packed parts reads as a head, and only the depth can tell them."""


def heads_of_the_tables_colour(kit: Kit, table: tuple[float, float, float]) -> bool:
    """Whether the table's colour (`table`, RGB) is the screw heads' as far as colour can tell (`HEAD_TABLE`).

    >>> from dsl.assembly import BarKind, Kit, ScrewKind
    >>> kit = Kit((BarKind("bar3", 0.11, 0.015, 0.006, (-0.045, 0.045, 0.0), 0.006, (196, 146, 84)),),
    ...           ScrewKind(0.012, 0.004, 0.02, (70, 110, 190), 0.006, (240, 40, 170)), "bar3", 0.02)
    >>> heads_of_the_tables_colour(kit, (67, 97, 162)), heads_of_the_tables_colour(kit, (188, 196, 204))
    (True, False)
    """
    d = chromaticity(np.array([table, kit.screw.colour], np.float32))
    return float(np.linalg.norm(d[0] - d[1])) < HEAD_TABLE


class Relief(NamedTuple):
    """The depth beside the colour: each pixel's height above the table (m, float (H, W), on the colour's
    pixels once the registration has put the colour onto the depth) and whether it has depth (bool (H, W))."""

    height: np.ndarray
    valid: np.ndarray


HEAD_TROUGH = 0.002
"""A candidate whose head-sized middle lies more than this (m, half a head's height) below the ring around it
is no screw: a head rises above whatever it rests on (a bar, the table), while a bar's hole showing the table
and the gap between two packed bars lie below the bars around them. The heights are medians of the Kinect's
quantized depth (steps of 2–7 mm at 0.8–1.6 m), so a head's measured rise is a whole number of steps, 0 or
more; a hole's or a gap's is a step or more below."""
HEAD_RISE = 0.002
"""A candidate whose colour is explained only with pixels of the table's colour (a table near the heads'
colour: `TABLE_PATCH` would clear them) is a screw when its own pixels (`HEAD_PIXEL`) rise at least this (m)
above the ring around it: the table seen between packed parts, in a bar's hole or beside its edge does not
rise above them, a head does."""
RELIEF_INNER = 0.8
"""The middle of a head whose height is measured: this fraction of its radius (its rim blurs into what is
around it, laterally by about a pixel)."""
RELIEF_RING = (1.0, 3.0)
"""The ring around a head whose height is compared: from the head's radius plus the first to plus the second
number of pixels (beyond the blur of its rim, within a head's width of a packed neighbour)."""
RELIEF_PIXELS = 3
"""Pixels with depth needed in the middle and in the ring for the rise to be measured; fewer (a head in a
projector shadow) leave the colour's word alone."""


HEAD_PIXEL = 0.5
"""A pixel whose screw share (`screw_fraction`) is at least this is one of the head's own pixels: where the
colour says the head is, and so where the depth must show it (`head_rise` with `head`)."""


def head_rise(relief: Relief, u: float, v: float, radius_px: float,
              head: tuple[np.ndarray, np.ndarray] | None = None) -> float | None:
    """How far (m) the middle of a head-sized disk at pixel (u, v) rises above the ring around it
    (`RELIEF_INNER`, `RELIEF_RING`): the medians of their heights, None with too few pixels with depth.

    With `head` (the rows and columns of the pixels of the screw's colour, `HEAD_PIXEL`) the middle is those
    pixels within the head's radius: the colour and the depth must witness the same pixels. A head's own
    pixels are its top; the table of nearly the head's colour seen through a bar's hole or beside a bar's
    edge (9753 default #53) lies below the bar around it, though the disk's middle, on the bar, rises above
    the table in the ring (and the Kinect drops the depth at the bar's edge, so what is left of the middle is
    the bar).

    >>> h = np.zeros((21, 21), np.float32); h[8:13, 8:13] = 0.004           # a head on the table
    >>> round(head_rise(Relief(h, h >= 0), 10.0, 10.0, 2.5), 4)
    0.004
    >>> round(head_rise(Relief(0.006 - h * 1.5, h >= 0), 10.0, 10.0, 2.5), 4)   # a hole in a bar
    -0.006
    >>> bar = np.zeros((21, 21), np.float32); bar[:, 9:14] = 0.006           # a bar's edge, the table beside it
    >>> round(head_rise(Relief(bar, bar >= 0), 10.0, 10.0, 2.5), 4)        # the middle, on the bar, rises
    0.006
    >>> table = (np.repeat(np.arange(6, 15), 2), np.tile([7, 8], 9))        # but what has the head's colour is table
    >>> round(head_rise(Relief(bar, bar >= 0), 10.0, 10.0, 2.5, table), 4)
    0.0
    """
    H, W = relief.height.shape
    reach = radius_px + RELIEF_RING[1]
    k = int(math.ceil(reach))
    cu, cv = int(round(u)), int(round(v))
    u0, v0, u1, v1 = max(0, cu - k), max(0, cv - k), min(W, cu + k + 1), min(H, cv + k + 1)
    if u0 >= u1 or v0 >= v1:
        return None
    dv = np.arange(v0, v1, dtype=np.float32)[:, None] - np.float32(v)
    du = np.arange(u0, u1, dtype=np.float32)[None, :] - np.float32(u)
    d2 = dv * dv + du * du
    ok = relief.valid[v0:v1, u0:u1]
    hts = relief.height[v0:v1, u0:u1]
    middle = hts[ok & (d2 <= max(1.0, RELIEF_INNER * radius_px) ** 2)]
    ring = hts[ok & (d2 >= (radius_px + RELIEF_RING[0]) ** 2) & (d2 <= reach * reach)]
    if head is not None:
        rows, cols = head
        near = (rows - np.float32(v)) ** 2 + (cols - np.float32(u)) ** 2 <= radius_px * radius_px
        rows, cols = rows[near], cols[near]
        middle = relief.height[rows, cols][relief.valid[rows, cols]]
    if len(middle) < RELIEF_PIXELS or len(ring) < RELIEF_PIXELS:
        return None
    return _median(middle) - _median(ring)


def _median(values: np.ndarray) -> float:
    """The median of a few dozen values (`np.median` costs more in its checks than in the sort)."""
    s = np.sort(values)
    n = len(s)
    return float(s[(n - 1) // 2] + s[n // 2]) / 2


def _head_pixels(win: np.ndarray, top: int, left: int) -> tuple[np.ndarray, np.ndarray]:
    """The image rows and columns of the pixels of the screw's colour (`HEAD_PIXEL`) in the share window
    `win` whose first pixel is at image (`top`, `left`)."""
    rows, cols = np.nonzero(win >= HEAD_PIXEL)
    return rows + top, cols + left


class Candidate(NamedTuple):
    """A peak of the head-sized screw share (`screw_candidates`): its centre (u, v) in pixels, its score (the
    fraction of a head's disk the screw's colours fill), its rise above the ring around it (m; None without
    depth) and the verdict: "screw", or why not — "faint" (score below the fill), "no core" (no pure screw
    pixel), "trough" (lower than its ring, `HEAD_TROUGH`), "flat" (explained only by the table's colour and
    not rising, `HEAD_RISE`), "unconfirmed" (explained only by a table of the heads' colour, and no depth to
    confirm it yet)."""

    u: float
    v: float
    score: float
    rise: float | None
    verdict: str


def find_screws_by_colour(rgb: np.ndarray, bbox: tuple[int, int, int, int], kit: Kit, radius_px: float,
                          fill: float = SCREW_FILL, objects: np.ndarray | None = None,
                          table: tuple[float, float, float] | None = None, relief: Relief | None = None
                          ) -> list[tuple[float, float, float]]:
    """Screw centres (u, v, fill) in the region `bbox` = (x, y, w, h): the candidates of `screw_candidates`
    whose verdict is "screw", one per head diameter and a half (the better scores first)."""
    out = [c for c in screw_candidates(rgb, bbox, kit, radius_px, fill, objects, table, relief)
           if c.verdict == "screw"]
    kept: list[tuple[float, float, float]] = []
    for cand in sorted(out, key=lambda c: -c.score):
        if all((cand.u - k[0]) ** 2 + (cand.v - k[1]) ** 2 > (1.5 * radius_px) ** 2 for k in kept):
            kept.append((cand.u, cand.v, cand.score))
    return kept


def screw_candidates(rgb: np.ndarray, bbox: tuple[int, int, int, int], kit: Kit, radius_px: float,
                     fill: float = SCREW_FILL, objects: np.ndarray | None = None,
                     table: tuple[float, float, float] | None = None, relief: Relief | None = None,
                     floor: float | None = None) -> list[Candidate]:
    """Every peak of the screw share (`screw_shares`) summed over a disk half a pixel wider than the head
    (radius `radius_px`) and divided by the head's area, from `floor` (default `fill`) up, in the region
    `bbox` = (x, y, w, h), with its verdict: a screw fills at least `fill` (`SCREW_FILL`) of its disk and
    holds a pure screw pixel (`SCREW_CORE`).

    With `objects` (bool (H, W), the segmentation's object pixels) only pixels that are not table count: a
    table of the screw's or its dot's colour (a magenta one) then shows no screws between the parts, while a
    head stands out from it by height. `table` is the table's colour (`screw_fraction`).

    With `relief` (the depth on the colour's pixels) the head's height is a second, independent witness
    (`head_rise`): a candidate lower than the ring around it (`HEAD_TROUGH`: a hole, a gap between bars) is
    no screw, and the table's patches are not cleared but must be confirmed: a candidate that fills its disk
    only with pixels the table's colour also explains (a patch of it, or a bar's hole showing it) is a screw
    when its own pixels, those of the screw's colour, rise above its ring (`HEAD_RISE`; `head_rise` with
    `head`); its `rise` is then theirs. Heads on a table of nearly their own colour are then found,
    and the table seen between packed parts or through a hole is not. Without `relief`, on a table of the
    heads' own colour (`heads_of_the_tables_colour`), a candidate the table's colour explains is no screw yet
    ("unconfirmed"): colour alone cannot tell it from the table in a bar's hole."""
    floor = fill if floor is None else floor
    H, W = rgb.shape[:2]
    x, y, w, h = bbox
    reach = radius_px + 0.5
    pad = int(math.ceil(reach)) + 1
    x0, y0, x1, y1 = max(0, x - pad), max(0, y - pad), min(W, x + w + pad), min(H, y + h + pad)
    shares = _shares(rgb, (x0, y0, x1, y1), kit, objects, table, radius_px)
    confirm = relief is not None and table is not None
    ambiguous = table is not None and heads_of_the_tables_colour(kit, table)
    share = shares.share.copy() if confirm else shares.share
    if not confirm:
        share[shares.tabled] = 0.0
    r = max(1, int(math.ceil(reach)))
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    disk = ((xx * xx + yy * yy) <= reach * reach).astype(np.float32)
    disk /= np.float32(math.pi * radius_px * radius_px)
    score = cv2.filter2D(share, -1, disk, borderType=cv2.BORDER_CONSTANT)
    peaks = (score >= cv2.dilate(score, np.ones((2 * r + 1, 2 * r + 1), np.uint8))) & (score >= floor)
    out: list[Candidate] = []
    for v, u in zip(*np.nonzero(peaks)):
        lo_v, lo_u = max(0, v - r), max(0, u - r)
        win = share[lo_v:v + r + 1, lo_u:u + r + 1]
        gy, gx = np.mgrid[lo_v:lo_v + win.shape[0], lo_u:lo_u + win.shape[1]]
        m = float(win.sum())
        if m <= 0:
            continue
        cu, cv = x0 + float((gx * win).sum() / m), y0 + float((gy * win).sum() / m)
        rise = None
        if score[v, u] < fill:
            verdict = "faint"
        elif win.max() < SCREW_CORE:
            verdict = "no core"
        elif relief is not None and (rise := head_rise(relief, cu, cv, radius_px)) is not None \
                and rise < -HEAD_TROUGH:
            verdict = "trough"
        elif confirm and ((rise := head_rise(relief, cu, cv, radius_px, _head_pixels(win, lo_v + y0, lo_u + x0)))
                          is None or rise < HEAD_RISE) and \
                _table_free_score(shares, rgb[y0:y1, x0:x1], kit, table, v, u, disk) < fill:
            verdict = "flat"
        elif relief is None and ambiguous and \
                _table_free_score(shares, rgb[y0:y1, x0:x1], kit, table, v, u, disk) < fill:
            verdict = "unconfirmed"
        else:
            verdict = "screw"
        out.append(Candidate(cu, cv, float(score[v, u]), rise, verdict))
    return out
