"""Lines fitted to a bar's points on the table (`vision.structure`): the fitted bar, a bar being fitted,
total least squares, and the runs of points along a line (a bar's holes leave gaps in them)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BarFit:
    """A fitted bar: its centre and unit direction on the table (m), its length, kind and the points it
    was fitted on."""

    centre: tuple[float, float]
    direction: tuple[float, float]
    length: float
    kind: str
    points: int


GAP = 0.015
"""Largest gap (m) along a line among the points closest to it inside one bar (a hole or missing pixels
leave less); a line that bridges from one bar to another across a crossing has larger gaps."""

END_TRIM = 0.015
"""Length (m) at each end of a bar left out when its direction is refit: joints sit at the end holes."""

EXTENT_STEP = 0.005
"""Length (m) of the stretches along a new bar in which its points are counted (`exclusive_run`)."""


@dataclass(frozen=True)
class Line:
    """A bar being fitted: the middle of its extent, its direction and half its length; `kind` is set for a
    bar known from earlier frames (its extent is then its kind's)."""

    centre: np.ndarray
    direction: np.ndarray
    half: float
    kind: str | None = None


def spanning_line(points: np.ndarray, c: np.ndarray, u: np.ndarray, kind: str | None = None) -> Line:
    """The line through `c` along `u` spanning the projections of `points` (a new bar's run)."""
    t = (points - c) @ u
    return Line(c + u * float(t.max() + t.min()) / 2, u, float(np.ptp(t)) / 2, kind)


def tls(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Total least squares: the centroid of `points` (N, 2) and the direction of their principal axis."""
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    return centre, vt[0]


def trimmed_line(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Total least squares on a bar's points without its two ends, where screws and crossing bars sit."""
    centre, direction = tls(points)
    t = (points - centre) @ direction
    inner = (t > t.min() + END_TRIM) & (t < t.max() - END_TRIM)
    if inner.sum() < 20:
        return centre, direction
    c2, u2 = tls(points[inner])
    return c2, (u2 if float(u2 @ direction) >= 0 else -u2)


def coverage(t: np.ndarray, per_metre: float, step: float = 0.005) -> float:
    """Fraction of `step`-long stretches of a run holding at least half the points a bar puts there."""
    edges = np.arange(t.min(), t.max() + step, step)
    counts, _ = np.histogram(t, edges)
    return float((counts >= 0.5 * per_metre * step).mean()) if len(counts) else 0.0


def run_of(t: np.ndarray, gap: float) -> np.ndarray:
    """Indices of the largest run of sorted projections `t` without a gap larger than `gap`."""
    order = np.argsort(t)
    ts = t[order]
    cuts = np.nonzero(np.diff(ts) > gap)[0]
    starts = np.concatenate([[0], cuts + 1])
    ends = np.concatenate([cuts + 1, [len(ts)]])
    best = int(np.argmax(ends - starts))
    return order[starts[best]:ends[best]]

