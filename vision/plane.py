"""The table plane (Section IV.A): RANSAC on a sparse grid of points, refined by least squares, and refit
only when its residual on the current frame grows (the camera or the table moved).

A plane is ``height(p) = n·p + d`` in camera coordinates with the unit normal n pointing at the camera, so
the camera (the origin) is `d` above the table and objects have positive height.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

RANSAC_ITERATIONS = 64
INLIER_BAND = 0.008
"""Half-width (m) of the band of table points for RANSAC: 2σ of depth noise plus a disparity step at ~1.2 m."""
REFIT_GROWTH = 1.6
"""The plane is refit when the median table residual exceeds this factor times the one at the last fit."""
GRID_STEP = 8
"""Pixel stride of the sparse grid the plane is fitted on (80 × 60 points at 640 × 480)."""


@dataclass(frozen=True)
class Plane:
    normal: tuple[float, float, float]
    offset: float

    def heights(self, points: np.ndarray) -> np.ndarray:
        return points @ np.asarray(self.normal) + self.offset


def _orient(n: np.ndarray, d: float) -> Plane:
    if d < 0:
        n, d = -n, -d
    return Plane((float(n[0]), float(n[1]), float(n[2])), float(d))


def least_squares_plane(points: np.ndarray) -> Plane:
    """Total-least-squares plane through `points` (N, 3): the smallest singular vector of the centred set."""
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    n = vt[-1]
    return _orient(n, -float(n @ centre))


def ransac_plane(points: np.ndarray, rng: np.random.Generator, iterations: int = RANSAC_ITERATIONS,
                 band: float = INLIER_BAND) -> tuple[Plane, np.ndarray]:
    """The plane with the most points within `band`, refit by least squares on its inliers (twice)."""
    if len(points) < 3:
        raise ValueError("too few points with depth to find the table")
    idx = rng.integers(0, len(points), size=(iterations, 3))
    a, b, c = points[idx[:, 0]], points[idx[:, 1]], points[idx[:, 2]]
    normals = np.cross(b - a, c - a)
    norms = np.linalg.norm(normals, axis=1)
    ok = norms > 1e-9
    normals = normals[ok] / norms[ok, None]
    offsets = -np.einsum("ij,ij->i", normals, a[ok])
    dist = np.abs(points @ normals.T + offsets)
    counts = (dist < band).sum(axis=0)
    best = int(np.argmax(counts))
    inliers = dist[:, best] < band
    plane = least_squares_plane(points[inliers])
    for _ in range(2):
        inliers = np.abs(plane.heights(points)) < band
        plane = least_squares_plane(points[inliers])
    return plane, inliers


def residual(plane: Plane, points: np.ndarray, band: float = INLIER_BAND) -> float:
    """Median absolute height of the points near the plane: how well it still fits this frame."""
    h = np.abs(plane.heights(points))
    near = h[h < 4 * band]
    if near.size < 0.2 * h.size:
        return float("inf")
    return float(np.median(near))


def grid_points(depth_m: np.ndarray, rays: np.ndarray, step: int = GRID_STEP) -> np.ndarray:
    """3-D camera points of a sparse pixel grid with valid depth."""
    d = depth_m[::step, ::step]
    r = rays[::step, ::step]
    ok = d > 0
    return r[ok] * d[ok][:, None]


class PlaneTracker:
    """Keeps the table plane across frames; `update` refits only when the residual grows."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng
        self.plane: Plane | None = None
        self.reference = 0.0
        self.fits = 0

    def update(self, points: np.ndarray) -> tuple[Plane, bool]:
        """The plane for this frame and whether it was (re)fitted."""
        if self.plane is not None:
            r = residual(self.plane, points)
            if r <= REFIT_GROWTH * max(self.reference, 1e-4):
                return self.plane, False
        self.plane, _ = ransac_plane(points, self.rng)
        self.reference = residual(self.plane, points)
        self.fits += 1
        return self.plane, True
