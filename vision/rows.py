"""Rows of loose screws told from bars: packed screws lie in a row a few millimetres apart, as long as a bar,
and the bar model fits them as one (seed 4848 #80, 1.48 m: six screws 4–6 mm apart). A bar of the kit holds
at most one screw per hole, so a fitted outline mostly made of screw heads, or holding more screws than the
bar has holes, is a row of screws; and on a table of the heads' own colour, one whose outline is of the heads'
colour (`heads_coloured`): there the row is found by its depth while few of its heads are confirmed.
"""
from __future__ import annotations

import numpy as np

from dsl.assembly import Kit

from vision.screws import chromaticity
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


HEAD_COLOURED = 0.75
"""On a table of the heads' own colour, once the registration has put the colour on the depth, a fitted bar
whose outline's pixels are this much or more nearer the heads' colour than any bar's is a row of loose
screws, or the table: the kit's bars are not of the heads' colour, and a bar's pixels are (more than half of
them even with the bars packed 3 mm apart, when the lead probed tables of the heads' colour at 1.2–1.6 m;
a row fitted as a bar, one or two of its heads confirmed by their depth, 0.89–0.93)."""


def heads_coloured(bar: BarFit, points: np.ndarray, colours: np.ndarray, kit: Kit) -> bool:
    """`bar`'s outline is of the screw heads' colour (`HEAD_COLOURED`): `colours` (RGB (N, 3)) are those of
    the cluster's `points` (table positions (N, 2)).

    >>> from dsl.assembly import BarKind, ScrewKind
    >>> kit = Kit((BarKind("bar3", 0.11, 0.015, 0.006, (-0.045, 0.045, 0.0), 0.006, (196, 146, 84)),),
    ...           ScrewKind(0.012, 0.004, 0.02, (70, 110, 190), 0.006, (240, 40, 170)), "bar3", 0.02)
    >>> row = BarFit((0.0, 0.0), (1.0, 0.0), 0.11, "bar3", 0)
    >>> points = np.array([[x, 0.0] for x in np.linspace(-0.05, 0.05, 20)])
    >>> heads_coloured(row, points, np.tile([72, 108, 185], (20, 1)), kit)
    True
    >>> heads_coloured(row, points, np.tile([190, 150, 90], (20, 1)), kit)
    False
    """
    c, u = np.array(bar.centre), np.array(bar.direction)
    n = np.array([-u[1], u[0]])
    rel = points - c
    inside = (np.abs(rel @ u) < bar.length / 2) & (np.abs(rel @ n) < kit.bar(bar.kind).width / 2)
    if not inside.any():
        return False
    mine = chromaticity(colours[inside])
    heads = chromaticity(np.array([kit.screw.colour], np.float32))
    bars = chromaticity(np.array([b.colour for b in kit.bars], np.float32))
    to_head = np.linalg.norm(mine - heads, axis=1)
    to_bar = np.linalg.norm(mine[:, None, :] - bars[None, :, :], axis=2).min(axis=1)
    return bool((to_head < to_bar).mean() >= HEAD_COLOURED)
