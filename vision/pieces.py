"""Pieces of a cluster parted by the table seen between them, joined again where one carries on another's
strip: a bar's hole shows the table too, and at 1.5 m the bar beside it is a pixel or two away, so two pieces
touching one patch of gap pixels, one continuing the other past its end, are one bar's (`Processor._pieces`).
"""
from __future__ import annotations

import cv2
import numpy as np

PIECE_SLACK = 1.0
"""Pixels beyond half a bar's width (at the table's distance) from a piece's axis within which another piece
continues it (its edges blur); a neighbour lying 3 mm beside it starts farther out, even at 1.6 m."""


def _continues(a: np.ndarray, b: np.ndarray, width: float) -> bool:
    """Pixels `b` (N, 2) carry on the strip of pixels `a` beyond one of its ends: at least half a bar's
    square (`width` pixels a side) of them within `PIECE_SLACK` of half a bar's width from `a`'s axis and no
    farther than two widths past its end (a bar cut at a hole: its two halves, one maybe joined to a crossing
    bar). A piece lying beside `a` (a packed neighbour) is alongside it, not past its ends."""
    if len(a) < 3:
        return False
    centre = a.mean(axis=0)
    _, _, vt = np.linalg.svd(a - centre, full_matrices=False)
    t = (a - centre) @ vt[0]
    rel = b - centre
    tb, vb = rel @ vt[0], np.abs(rel @ vt[1])
    band = vb <= width / 2 + PIECE_SLACK
    beyond = ((tb > t.max()) & (tb < t.max() + 2 * width)) | ((tb < t.min()) & (tb > t.min() - 2 * width))
    return int((band & beyond).sum()) >= 0.5 * width * width


def joined_pieces(labels: np.ndarray, pieces: list[np.ndarray], gap_rows: np.ndarray, gap_cols: np.ndarray,
                   uv: np.ndarray, width: float) -> list[np.ndarray]:
    """`pieces` (indices into `uv`, the pixels (N, 2); piece k has label k + 1 in `labels`) with those that
    touch one patch of gap pixels and continue one another (`_continues`, `width` a bar's width in pixels)
    joined: a union-find over the pairs."""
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
    parent = list(range(len(pieces) + 1))

    def root(k: int) -> int:
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for a, b in sorted(pairs):
        ra, rb = root(a), root(b)
        if ra != rb and (_continues(uv[pieces[a - 1]], uv[pieces[b - 1]], width) or
                         _continues(uv[pieces[b - 1]], uv[pieces[a - 1]], width)):
            parent[rb] = ra
    groups: dict[int, list[np.ndarray]] = {}
    for k in range(1, len(pieces) + 1):
        groups.setdefault(root(k), []).append(pieces[k - 1])
    return [np.concatenate(g) for g in groups.values()]
