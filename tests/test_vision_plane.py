"""Section IV.A: the table plane by RANSAC, refined by least squares, refit only when the residual grows."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vision.plane import PlaneTracker, least_squares_plane, ransac_plane


def _cloud(rng, normal, offset, n=4000, noise=0.0015, outliers=0.25):
    """Points on the plane n·p + d = 0 seen by a camera at the origin, with objects above it."""
    normal = np.asarray(normal) / np.linalg.norm(normal)
    rays = np.stack([rng.uniform(-0.6, 0.6, n), rng.uniform(-0.45, 0.45, n), np.ones(n)], axis=1)
    t = -offset / (rays @ normal)
    pts = rays * t[:, None]
    pts += normal * rng.normal(0, noise, n)[:, None]
    k = int(outliers * n)
    pts[:k] += normal * rng.uniform(0.005, 0.2, k)[:, None]    # objects and a hand above the table
    return pts


@settings(max_examples=25, deadline=None)
@given(st.floats(-0.25, 0.25), st.floats(-0.25, 0.25), st.floats(0.8, 1.4), st.integers(0, 10_000))
def test_section_IV_A_plane_fit_under_noise(tx, ty, height, seed):
    rng = np.random.default_rng(seed)
    normal = np.array([math.sin(tx), math.sin(ty), -1.0])
    normal /= np.linalg.norm(normal)
    pts = _cloud(rng, -normal, height)
    plane, inliers = ransac_plane(pts, rng)
    n = np.array(plane.normal)
    angle = math.degrees(math.acos(min(1.0, abs(float(n @ -normal)))))
    assert angle < 0.3
    assert plane.offset == pytest.approx(height, abs=0.0015)
    assert inliers.mean() > 0.65


def test_least_squares_plane_is_exact_without_noise():
    rng = np.random.default_rng(0)
    pts = _cloud(rng, [0.1, -0.2, -1.0], 1.0, noise=0.0, outliers=0.0)
    plane = least_squares_plane(pts)
    assert np.abs(plane.heights(pts)).max() < 1e-9


def test_plane_is_refit_only_when_the_residual_grows():
    rng = np.random.default_rng(1)
    tracker = PlaneTracker(rng)
    first, refit = tracker.update(_cloud(rng, [0.0, 0.0, -1.0], 1.0))
    assert refit and tracker.fits == 1
    for _ in range(5):                                 # same table, new noise: kept
        plane, refit = tracker.update(_cloud(rng, [0.0, 0.0, -1.0], 1.0))
        assert not refit and plane is first
    moved, refit = tracker.update(_cloud(rng, [0.0, 0.05, -1.0], 1.03))   # camera bumped
    assert refit and tracker.fits == 2 and moved.offset == pytest.approx(1.03, abs=0.002)
