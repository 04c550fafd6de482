"""Segmentation and clustering (Section IV.A).

Each pixel is a point x = [z h s]ᵀ: height above the table, hue and saturation. The table's mean and
variance are estimated iteratively — start from the points near the plane by height, reject outliers
beyond `OUTLIER_SIGMAS` in any coordinate, repeat — and every pixel's Mahalanobis distance
``D_m = sqrt((x − μ)ᵀ E⁻¹ (x − μ))`` is computed with the diagonal weight matrix E of those variances.
Pixels with D_m above the threshold and z above the table are objects; pixels higher than
`OCCLUDER_HEIGHT` are the hand and arm. Objects are clustered by connected components on the organized
image; a cluster touching the occluder is set aside (its parts may be in the hand or hidden).
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

STATS_ITERATIONS = 3
OUTLIER_SIGMAS = 3.0
OCCLUDER_HEIGHT = 0.035
"""Higher than any stack of the kit (three bars and a screw head are 0.022 m) and lower than a hand."""
OCCLUDER_MARGIN = 6
"""Pixels the occluder mask is grown by before clusters touching it are set aside."""
MIN_CLUSTER_PIXELS = 12
"""Smaller clusters are noise (a screw head alone is about 30 pixels at 1 m)."""
MIN_SIGMA = (0.0008, 1.5, 2.0)
"""Lower bounds of the table's standard deviation in (height m, hue, saturation): noise-free recordings
have zero variance, which would make every pixel an outlier."""


@dataclass(frozen=True)
class TableStats:
    mean: tuple[float, float, float]
    sigma: tuple[float, float, float]


@dataclass(frozen=True)
class Segmentation:
    objects: np.ndarray     # bool (H, W): object pixels
    occluder: np.ndarray    # bool (H, W): hand/arm pixels (grown by OCCLUDER_MARGIN)
    labels: np.ndarray      # int32 (H, W): cluster label, 0 background
    clusters: tuple["Cluster", ...]
    stats: TableStats


@dataclass(frozen=True)
class Cluster:
    label: int
    bbox: tuple[int, int, int, int]   # x, y, w, h
    area: int
    occluded: bool


def _hue_diff(h: np.ndarray, mean: float) -> np.ndarray:
    return (h - np.float32(mean) + np.float32(90.0)) % np.float32(180.0) - np.float32(90.0)


def table_stats(height: np.ndarray, valid: np.ndarray, hue: np.ndarray, sat: np.ndarray,
                step: int = 8) -> TableStats:
    """Iterative estimate of the table's (z, h, s) mean and deviation on a sparse grid: start from the points
    near the plane by height, reject outliers beyond `OUTLIER_SIGMAS` in any coordinate, repeat."""
    ok = valid[::step, ::step].ravel()
    z = height[::step, ::step].ravel()[ok]
    h = hue[::step, ::step].ravel()[ok]
    s = sat[::step, ::step].ravel()[ok]
    keep = np.abs(z) < 0.006
    mean = np.array([0.0, 0.0, 0.0])
    sigma = np.array(MIN_SIGMA)
    for _ in range(STATS_ITERATIONS):
        if keep.sum() < 10:
            break
        zk, hk, sk = z[keep], h[keep], s[keep]
        ang = hk.astype(np.float64) * (np.pi / 90.0)
        hmean = (np.degrees(np.arctan2(np.sin(ang).mean(), np.cos(ang).mean())) / 2.0) % 180.0
        mean = np.array([zk.mean(), hmean, sk.mean()])
        dh = _hue_diff(hk, hmean)
        sigma = np.maximum([zk.std(), dh.std(), sk.std()], MIN_SIGMA)
        keep = ((np.abs(z - mean[0]) < OUTLIER_SIGMAS * sigma[0])
                & (np.abs(_hue_diff(h, mean[1])) < OUTLIER_SIGMAS * sigma[1])
                & (np.abs(s - mean[2]) < OUTLIER_SIGMAS * sigma[2]))
    return TableStats(tuple(float(v) for v in mean), tuple(float(v) for v in sigma))


def mahalanobis_squared(height: np.ndarray, valid: np.ndarray, hue: np.ndarray, sat: np.ndarray,
                        stats: TableStats) -> np.ndarray:
    """D_m² per pixel with E = diag(σ²). A pixel without depth (height 0, the table's) is measured on hue
    and saturation alone.

    Hue and saturation are 8-bit, so their terms come from two 256-entry lookup tables.
    """
    (mz, mh, ms), (sz, sh, ss) = stats.mean, stats.sigma
    levels = np.arange(256, dtype=np.float32)
    lut_h = (_hue_diff(levels, mh) / np.float32(sh)) ** 2
    lut_s = ((levels - np.float32(ms)) / np.float32(ss)) ** 2
    d2 = height - np.float32(mz)   # the pipeline stores height 0 (the table) where depth is missing
    d2 *= np.float32(1.0 / sz)
    d2 *= d2
    d2 += cv2.LUT(hue, lut_h)
    d2 += cv2.LUT(sat, lut_s)
    return d2


def segment(height: np.ndarray, valid: np.ndarray, rgb: np.ndarray, threshold: float = 6.0) -> Segmentation:
    """Objects, occluder and clusters of one frame; `height` is only meaningful where `valid`."""
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    hue, sat = hsv[..., 0], hsv[..., 1]
    stats = table_stats(height, valid, hue, sat)
    d2 = mahalanobis_squared(height, valid, hue, sat, stats)
    above = (height > np.float32(stats.mean[0])) | ~valid
    high = ((height > np.float32(OCCLUDER_HEIGHT)) & valid).astype(np.uint8)
    kernel = np.ones((3, 3), np.uint8)
    high = cv2.morphologyEx(high, cv2.MORPH_OPEN, kernel)
    occluder = cv2.dilate(high, np.ones((2 * OCCLUDER_MARGIN + 1,) * 2, np.uint8)) > 0
    objects = ((d2 > np.float32(threshold * threshold)) & above).astype(np.uint8)
    objects = cv2.morphologyEx(objects, cv2.MORPH_OPEN, np.ones((2, 2), np.uint8))
    objects = cv2.morphologyEx(objects, cv2.MORPH_CLOSE, kernel)
    n, labels, st, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
        objects | occluder.astype(np.uint8), 8, cv2.CV_32S, cv2.CCL_SPAGHETTI)
    clusters = []
    occluded_labels = set(np.unique(labels[occluder]).tolist())
    for i in range(1, n):
        x, y, w, h, area = (int(v) for v in st[i])
        if area < MIN_CLUSTER_PIXELS:
            continue
        clusters.append(Cluster(i, (x, y, w, h), area, i in occluded_labels))
    return Segmentation(objects.astype(bool) & ~occluder, occluder, labels, tuple(clusters), stats)
