"""A cluster's pieces (`vision.pipeline.Processor._pieces`): which of its pixels show the table between parts
(`table_gaps`: mixtures of the table's colour and the bars' that are mostly table, the gap of parts lying a
few millimetres apart or a bar's hole), and which of the pieces those pixels part it into are one bar's again
(`joined_pieces`: one carries on the other's strip past its end, `continues`)."""
from __future__ import annotations

import cv2
import numpy as np

PIECE_SLACK = 1.0
"""Pixels beyond half a bar's width (at the table's distance) from a piece's axis within which another piece
continues it (its edges blur); a neighbour lying 3 mm beside it starts farther out, even at 1.6 m."""

PIECE_REACH = 2.0
"""Bar widths around a piece within which the pixels of the piece it touches are the strip it may carry on
(`continues`): that piece's own bar there, even when the piece holds several bars joined at a junction."""


def continues(a: np.ndarray, b: np.ndarray, width: float, tip: float = 0.0) -> bool:
    """Pixels `b` (N, 2) carry on the strip of pixels `a` beyond one of its ends: at least half a bar's
    square (`width` pixels a side) of them within `PIECE_SLACK` of half a bar's width from `a`'s axis and no
    farther than two widths past its end (a bar cut at a hole: its two halves, one maybe joined to a crossing
    bar). A piece lying beside `a` (a packed neighbour) is alongside it, not past its ends. With `tip` (the
    pixels of the smallest piece a hole cuts off a bar of the kit: its end beyond the end hole), also when
    half that many of them lie so beyond the strip of `a`'s pixels within `PIECE_REACH` widths of `b` (the
    end of a bar cut off at its end hole: a few pixels, while `a` may hold the bars joined at its other end).

    >>> bar = [(u, v) for u in range(40) for v in range(6)]                        # 40 x 6 px, along u
    >>> ell = np.array(bar + [(u, v) for u in range(6) for v in range(6, 40)], float)  # a second bar at u = 0
    >>> end = np.array([(u, v) for u in range(42, 44) for v in range(6)], float)  # 2 x 6 px past the first's end
    >>> continues(ell, end, 6.0), continues(ell, end, 6.0, tip=0.47 * 36)
    (False, True)
    >>> continues(ell, end + (0, 9), 6.0, tip=0.47 * 36)                         # beside the strip: no
    False
    """
    for strip, least in ((a, 0.5 * width * width), (a[np.hypot(*(a - b.mean(axis=0)).T) < PIECE_REACH * width]
                                                    if tip and len(b) else a[:0], 0.5 * tip)):
        if len(strip) < 3:
            continue
        centre = strip.mean(axis=0)
        _, _, vt = np.linalg.svd(strip - centre, full_matrices=False)
        t = (strip - centre) @ vt[0]
        rel = b - centre
        tb, vb = rel @ vt[0], np.abs(rel @ vt[1])
        band = vb <= width / 2 + PIECE_SLACK
        beyond = ((tb > t.max()) & (tb < t.max() + 2 * width)) | ((tb < t.min()) & (tb > t.min() - 2 * width))
        if int((band & beyond).sum()) >= least:
            return True
    return False


def joined_pieces(labels: np.ndarray, pieces: list[np.ndarray], gap_rows: np.ndarray, gap_cols: np.ndarray,
                   uv: np.ndarray, width: float, tip: float = 0.0) -> list[np.ndarray]:
    """`pieces` (indices into `uv`, the pixels (N, 2); piece k has label k + 1 in `labels`) with those that
    touch one patch of gap pixels, or touch at a corner (4-connectivity parts them there), and continue one
    another (`continues`, `width` a bar's width and `tip` its end's area in pixels) joined: a union-find over
    the pairs."""
    gap = np.zeros(labels.shape, np.uint8)
    gap[gap_rows, gap_cols] = 1
    _, patches = cv2.connectedComponents(gap, connectivity=8)
    near = cv2.dilate(patches.astype(np.float32), np.ones((3, 3), np.uint8)).astype(np.int32)
    touching = (labels > 0) & (near > 0)
    incidences = {(int(g), int(k)) for g, k in zip(near[touching], labels[touching])}
    by_patch: dict[int, set[int]] = {}
    for g, k in incidences:
        by_patch.setdefault(g, set()).add(k)
    pairs = {(a, b) for ks in by_patch.values() for a in ks for b in ks if a < b}
    for p, q in ((labels[:-1, :-1], labels[1:, 1:]), (labels[:-1, 1:], labels[1:, :-1])):
        corner = (p > 0) & (q > 0) & (p != q)
        pairs |= {(min(a, b), max(a, b)) for a, b in zip(p[corner].tolist(), q[corner].tolist())}
    parent = list(range(len(pieces) + 1))

    def root(k: int) -> int:
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for a, b in sorted(pairs):
        ra, rb = root(a), root(b)
        if ra != rb and (continues(uv[pieces[a - 1]], uv[pieces[b - 1]], width, tip) or
                         continues(uv[pieces[b - 1]], uv[pieces[a - 1]], width, tip)):
            parent[rb] = ra
    groups: dict[int, list[np.ndarray]] = {}
    for k in range(1, len(pieces) + 1):
        groups.setdefault(root(k), []).append(pieces[k - 1])
    return [np.concatenate(g) for g in groups.values()]


GAP_SHARE = 0.5
"""A pixel on the mixing line of the table's colour and the bars' whose table share is at least this shows
the table between two parts (the gap of parts lying a few millimetres apart, or a bar's hole), not a part."""
GAP_NOISE = 4.0
"""Distance from a mixing line, in the table's colour spreads, within which a pixel is that mixture."""
MIN_GAP_NOISE = 2.0
"""Floor of the table's colour spread (RGB units) for that test: rounding to 8 bits, and noise-free images."""
GAP_CONTRAST = 10.0
"""The bar-table colour difference must be this many of the table's colour spreads for a pixel's table share
to be read (its error is then at most a tenth), and their chromaticities twice `BAR_CHROMA` apart: a table
near the bars' colour, or differing from it in brightness only (a bar in shade would read as table), shows no
gaps in colour."""
MIN_BAR_PIXELS = 20
"""Fewest pixels of the bars' chromaticity in a cluster from which its bar colour (as lit) is measured."""
BAR_CHROMA = 0.03
"""Chromaticity distance from the kit's bar colour within which a pixel is of the bars' colour (as lit)."""


def _chroma(rgb: np.ndarray) -> np.ndarray:
    c = np.asarray(rgb, np.float32)
    return c[..., :2] / (c.sum(axis=-1, keepdims=True) + np.float32(1.0))


def _to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points `p` (N, 3) from the segments from `a` to `b` ((3,) or (N, 3) each)."""
    d = b - a
    t = np.clip(((p - a) * d).sum(axis=-1) / np.maximum((d * d).sum(axis=-1), np.float32(1e-6)), 0.0, 1.0)
    return np.linalg.norm(p - a - t[..., None] * d, axis=-1)


def table_gaps(pixels: np.ndarray, table: np.ndarray, sigma: tuple[float, float, float],
               bar_colour: tuple[float, float, float], screw_colour: tuple[float, float, float]
               ) -> np.ndarray | None:
    """Which of a cluster's pixels (RGB (N, 3)) show the table between parts: mixtures of the table's colour
    there (`table`, (N, 3) or (3,), the table model's) and the bars' (measured as lit on the cluster's own
    pixels of the bars' chromaticity) that are mostly table (`GAP_SHARE`), and that no mixture of the bars'
    and the screw heads' colours (lit as the bars are) explains as well. Packed parts merged into one cluster
    by the smoothed height and the closing are separated by these pixels (a gap of 3 mm is a line of one or
    two of them). None when colour cannot show gaps: the cluster holds too few bar-coloured pixels, the
    table's colour is too near the bars' (`GAP_CONTRAST`, with `sigma` the table's log-colour spreads), or
    the table's colour is itself a mixture of the bars' and a head's (a blue or grey table, where a head
    would read as a gap).

    >>> T, B, S = (39, 34, 89), (196, 146, 84), (70, 110, 190)
    >>> px = np.array([B] * 30 + [T, (102, 79, 87), (157, 118, 85), S], float)
    >>> table_gaps(px, np.array(T, float), (0.02,) * 3, B, S)[-4:].tolist()   # table, 60 % table, 25 %, a head
    [True, True, False, False]
    >>> table_gaps(px, np.array((150, 110, 70), float), (0.02,) * 3, B, S) is None   # a wooden table
    True
    >>> table_gaps(px, np.array((59, 146, 201), float), (0.02,) * 3, B, S) is None   # a table like the heads
    True
    """
    pixels = np.asarray(pixels, np.float32)
    t = np.broadcast_to(np.asarray(table, np.float32), pixels.shape)
    near = np.linalg.norm(_chroma(pixels) - _chroma(np.array(bar_colour, np.float32)), axis=1) < BAR_CHROMA
    if near.sum() < MIN_BAR_PIXELS:
        return None
    b = np.median(pixels[near], axis=0)
    head = np.asarray(screw_colour, np.float32) * b / np.maximum(np.asarray(bar_colour, np.float32), 1.0)
    centre = np.median(t, axis=0)
    noise = max(float(np.linalg.norm(centre * np.asarray(sigma, np.float32))), MIN_GAP_NOISE)
    tol = GAP_NOISE * noise
    if float(np.linalg.norm(b - centre)) < GAP_CONTRAST * noise or \
            float(np.linalg.norm(_chroma(b) - _chroma(centre))) < 2 * BAR_CHROMA or \
            float(_to_segment(centre[None], b, head)[0]) < 2 * tol:
        return None
    d = b - t
    rel = pixels - t
    s = (rel * d).sum(axis=1) / np.maximum((d * d).sum(axis=1), np.float32(1e-6))
    off = np.linalg.norm(rel - s[:, None] * d, axis=1)
    gap = (off < tol) & (s < GAP_SHARE) & (s > -GAP_SHARE)
    if gap.any():
        gap[gap] = _to_segment(pixels[gap], b, head) > tol
    return gap
