"""Rows of loose screws told from bars: packed screws lie in a row a few millimetres apart, as long as a bar,
and the bar model fits them as one (seed 4848 #80, 1.48 m: six screws 4–6 mm apart). A bar of the kit holds
at most one screw per hole, so a fitted outline mostly made of screw heads, or holding more screws than the
bar has holes, is a row of screws.
"""
from __future__ import annotations

import numpy as np

from dsl.assembly import Kit

from vision.structure import BarFit

SCREW_ROW = 0.5
"""A fitted bar whose outline's points lie this much or more inside the heads of the screws in its cluster is
a row of loose screws, not a bar: a bar of the kit has at most one screw per hole, and its three to five
heads cover a fifth to a third of it. So is one with more screws inside its outline than it has holes (a row
with one of its screws missed: 0.47 at 1.48 m, seed 4848 #80)."""


def distinct_heads(found: np.ndarray, known: np.ndarray, diameter: float) -> np.ndarray:
    """The screws `found` in a frame (table positions (N, 2)) and those of `known` (M, 2) that none of them is
    within a head's `diameter` of: two heads cannot overlap, so one nearer is the same screw.

    >>> distinct_heads(np.array([[0.0, 0.0]]), np.array([[0.005, 0.0], [0.02, 0.0]]), 0.012).tolist()
    [[0.0, 0.0], [0.02, 0.0]]
    """
    found, known = found.reshape(-1, 2), known.reshape(-1, 2)
    if not len(found) or not len(known):
        return np.concatenate([found, known])
    d2 = ((known[:, None, :] - found[None, :, :]) ** 2).sum(axis=2).min(axis=1)
    return np.concatenate([found, known[d2 >= diameter * diameter]])


def screw_row(bar: BarFit, points: np.ndarray, screws: np.ndarray, kit: Kit) -> bool:
    """`bar`'s outline is mostly the heads of `screws` (distinct, table positions (N, 2)), or holds more of
    them than the bar has holes: `SCREW_ROW`."""
    if not len(screws):
        return False
    c, u = np.array(bar.centre), np.array(bar.direction)
    n = np.array([-u[1], u[0]])
    half_width = kit.bar(bar.kind).width / 2
    rel = screws - c
    held = (np.abs(rel @ u) < bar.length / 2) & (np.abs(rel @ n) < half_width)
    if int(held.sum()) > len(kit.bar(bar.kind).holes):
        return True
    rel = points - c
    inside = (np.abs(rel @ u) < bar.length / 2) & (np.abs(rel @ n) < half_width)
    mine = points[inside]
    if not len(mine):
        return False
    r = kit.screw.head_diameter / 2
    d2 = ((mine[:, None, :] - screws[None, :, :]) ** 2).sum(axis=2).min(axis=1)
    return bool((d2 < r * r).mean() >= SCREW_ROW)
