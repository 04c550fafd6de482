"""Segmentation and clustering (Section IV.A) against a table model estimated from each frame's own data.

Each pixel is a point x = [z, log R, log G, log B]: height above the table plane and log colour. The table
model is fitted per frame on a sparse grid of the pixels near the plane by height: its log colour as a
linear function of the image position (a lighting gradient is a plane in log colour, a global brightness
change an offset), refit twice without the outliers beyond `OUTLIER_SIGMAS`, with the spread of the
residuals per channel (median absolute deviation). The camera is still between frames: while the last
frame's model explains nearly the share of this frame's table it explained in its own (`WARM_SHARE`), the fit
starts from its inliers and is made once; a change of light, another table or a moved camera (a new plane)
leave it far fewer, and the model is fitted from scratch. A channel at the sensor's top value (`SATURATED`) says
only that the colour is at least that bright: such samples are censored — left out of that channel's fit and
spread, and the modelled colour is clipped to the top value before it is compared — so a table lit into
saturation (most of it at 255, noise clipped away, a darker corner still below) keeps the spread of the
pixels that can show one, rather than the clipped ones' zero. Height is smoothed over `HEIGHT_WINDOW` pixels (the
depth noise is averaged, a bar's 6 mm stand out) and scaled by the spread of the smoothed table heights. A
pixel's distance ``D² = Σ_c (r_c/σ_c)² + (z/σ_z)²`` (for z above the table) above the threshold makes it an
object: a part of the table's own colour is still separated by height, and one too thin to measure by its
colour. Where the bars' colour is near the table's (`parts_apart` of the kit's bar colours: a wooden table),
the colour term is pooled too, as the median of `COLOUR_WINDOW` pixels (`pooled_colour`: the colour noise is
each pixel's own, and a median keeps the parts' edges) against the spread of the same median on the table's
pixels (`pooled_spread`), wherever a pixel's own colour lies nearer that median than the table's
(`_pooled_evidence`): a bar of nearly the table's colour, whose single pixels' colour and height are both
within the noise, is found by its neighbourhood, and a table pixel beside a part keeps its own colour's word
(a head, 12 mm across, is found by its colour shares and height in `vision.screws`, which read each pixel's
own colour; on a table of the heads' colour the pooled mask doubled a loose screw, 3737 kinect-v1 #0).
A pixel whose own colour is the table's stays table even when the smoothing or the closing of the mask made it
object, when no part of the kit can have that colour, or else when single pixels' depth is fine enough
(measured on the table) and puts it at the table's height: parts a few millimetres apart stay apart. Pixels
whose smoothed height exceeds `OCCLUDER_HEIGHT` (plus the noise), or in a large region with no depth (a hand
nearer than the sensor's minimum range), are the hand and arm. Objects are clustered by connected components
on the organized image; a cluster touching the occluder is set aside (its parts may be in the hand or hidden).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, replace
from typing import NamedTuple

import cv2
import numpy as np

TABLE_ITERATIONS = 3
"""Fits of the table model from scratch: from the pixels near the plane by height, each without the last
one's outliers."""
WARM_ITERATIONS = 1
"""Fits of the table model when it starts from the last frame's (the camera and the light unchanged): that
model's inliers in this frame are where the from-scratch fits end, so one fit on them gives the model."""
WARM_SHARE = 0.9
"""The last frame's model starts this frame's fit only while it explains at least this share of the pixels
it explained there (the inliers among the samples near the plane by height): a moved camera, a change of
light or a new table leave far fewer (a doubled light, none) and the model is fitted from scratch. Parts
laid down or a hand rise above the plane and are no samples either way."""
OUTLIER_SIGMAS = 3.0
OCCLUDER_HEIGHT = 0.035
"""Higher than any stack of the kit (three bars and a screw head are 0.022 m) and lower than a hand."""
OCCLUDER_SIGMAS = 4.0
"""The occluder test adds this many of the table's smoothed-height spreads to `OCCLUDER_HEIGHT`, so a stack of
parts seen through far, noisy depth is not taken for a hand."""
OCCLUDER_MARGIN = 6
"""Pixels the occluder mask is grown by before clusters touching it are set aside."""
MIN_CLUSTER_PIXELS = 8
"""Smaller clusters are noise (a screw head alone is about 12 pixels at 1.6 m)."""
HEIGHT_WINDOW = 5
"""Pixels (square) over which height is averaged before it is compared with the table's."""
TABLE_BAND = 0.004
"""Height (m) within which a grid pixel may be table when the colour model is fitted."""
MIN_COLOUR_SIGMA = 0.01
"""Lower bound of the table's log-colour spread (1 %): noise-free recordings have none."""
MIN_HEIGHT_SIGMA = 0.0005
"""Lower bound of the table's smoothed-height spread (m)."""
GAP_HEIGHT = 0.003
"""Half the height of the kit's thinnest part (a bar is 6 mm): a pixel whose own depth puts it lower than this
above the table, with the table's colour, is table, even where smoothing and closing made it object."""
GAP_SIGMAS = 3.0
"""Such pixels are carved out of the objects only when the depth of single pixels is this many times finer
than `GAP_HEIGHT` (the spread of the table's unsmoothed heights, measured): noisy depth cannot tell them."""
COLOUR_APART = 2.0
"""The parts' colours (any brightness) lie this many object thresholds from the table's: a pixel of the
table's colour is then table, whatever the smoothed height says (the gap between parts a few millimetres
apart)."""
SATURATED = 255
"""The sensor's top value: a channel reading it is censored (the true colour is at least as bright)."""
MIN_CHANNEL_SAMPLES = 12
"""Fewest unsaturated table samples a channel's fit needs; with fewer the channel is taken as saturated over
the whole table (its model the top value, its spread the floor)."""
MISSING_BLOB = 400
"""A region without depth larger than this many pixels (after an opening that removes the thin shadows
and edges) is something nearer than the sensor sees: an occluder."""

COLOUR_WINDOW = 3
"""Pixels (square) of the median that pools a pixel's colour before it is compared with the table's, where the
bars' colour is near the table's (`_pooled_evidence`): the smallest window that pools (the median of nine
pixels has 0.4 of one pixel's noise; on 4848 kinect-v1 #73 a bar's colour distance, D² 21 in one pixel, under
the object threshold of 36, is 55 in the median's, the spread's floor `MIN_COLOUR_SIGMA` holding it there) and
keeps the parts' straight edges and corners to a pixel; beside a part, and in the gap of parts lying a few
millimetres apart (a pixel or two), each pixel's own colour decides."""


def pooled_colour(rgb: np.ndarray) -> np.ndarray:
    """The colour image with each channel the median of its `COLOUR_WINDOW` neighbourhood (uint8)."""
    return cv2.medianBlur(rgb, COLOUR_WINDOW)


_LOG = np.log1p(np.arange(256, dtype=np.float32)).astype(np.float32)
_LOG_TOP = float(np.log1p(np.float32(SATURATED)))


@dataclass(frozen=True)
class TableModel:
    """The table's appearance in one frame: log colour ``a + b·u + c·v`` per channel (u, v in image
    fractions), the residual spread per channel, and the spread of smoothed heights."""

    coefficients: tuple[tuple[float, float, float], ...]
    sigma: tuple[float, float, float]
    height_sigma: float
    raw_height_sigma: float = 0.0
    table_share: float = 0.0
    """Share of the grid samples near the plane by height that are inliers of the model (0: unknown)."""
    iterations: int = 0
    """Fits made: `TABLE_ITERATIONS` from scratch, `WARM_ITERATIONS` from the last frame's model."""
    pooled_sigma: tuple[float, float, float] | None = None
    """The residual spread per channel of the colour pooled over `COLOUR_WINDOW` (`pooled_colour`) on the
    same table pixels (None: not measured)."""

    def colour(self, u: float, v: float) -> tuple[float, float, float]:
        """The modelled table colour (0–255, clipped at the sensor's top value) at image fractions (u, v)."""
        return tuple(float(np.expm1(min(a + b * u + c * v, _LOG_TOP)))  # type: ignore
                     for a, b, c in self.coefficients)

    def colours(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """`colour` at many image fractions (N,) each: (N, 3) float32."""
        coef = np.asarray(self.coefficients, np.float32)
        log = coef[:, 0][None, :] + np.asarray(u, np.float32)[:, None] * coef[:, 1][None, :] + \
            np.asarray(v, np.float32)[:, None] * coef[:, 2][None, :]
        return np.expm1(np.minimum(log, np.float32(_LOG_TOP)))


@dataclass(frozen=True)
class Segmentation:
    objects: np.ndarray     # bool (H, W): object pixels
    occluder: np.ndarray    # bool (H, W): hand/arm pixels (grown by OCCLUDER_MARGIN)
    labels: np.ndarray      # int32 (H, W): cluster label, 0 background
    clusters: tuple["Cluster", ...]
    stats: TableModel
    height_z: np.ndarray | None = None    # float32 (H, W): smoothed height over its spread
    own_occluder: np.ndarray | None = None  # bool (H, W): this frame's occluder without the last frame's
    log_rgb: np.ndarray | None = None     # float32 (H, W, 3): the frame's log colour
    own_d2: np.ndarray | None = None      # float32 (H, W): `colour_d2` when the segmentation computed it

    @functools.cached_property
    def colour_d2(self) -> np.ndarray | None:
        """float32 (H, W): each pixel's own colour distance from the table (`colour_distance`, for the
        registration and the debug images), computed when first asked for if the segmentation did not."""
        if self.own_d2 is not None or self.log_rgb is None:
            return self.own_d2
        return colour_distance(self.log_rgb, self.stats)


@dataclass(frozen=True)
class Cluster:
    label: int
    bbox: tuple[int, int, int, int]   # x, y, w, h
    area: int
    occluded: bool


def smoothed_height(height: np.ndarray, valid: np.ndarray, window: int = HEIGHT_WINDOW) -> np.ndarray:
    """Mean height of the valid pixels in a `window` × `window` neighbourhood (0 where none is valid)."""
    num = cv2.boxFilter(height * valid, cv2.CV_32F, (window, window), normalize=False,
                        borderType=cv2.BORDER_REPLICATE)
    counts = np.ascontiguousarray(valid, dtype=bool).view(np.uint8)     # summed exactly in float32
    den = cv2.boxFilter(counts, cv2.CV_32F, (window, window), normalize=False, borderType=cv2.BORDER_REPLICATE)
    np.maximum(den, np.float32(1.0), out=den)
    return np.divide(num, den, out=num)


def open_2x2(mask: np.ndarray) -> np.ndarray:
    """Morphological opening by a 2 × 2 square that leaves the mask where it was (uint8 in and out).

    OpenCV's `MORPH_OPEN` with an even kernel erodes and dilates about the same anchor, which moves every
    shape one pixel right and down; here the dilation uses the opposite anchor.

    >>> m = np.zeros((1, 8), np.uint8); m[0, 2:6] = 1; m[0, 7] = 1
    >>> open_2x2(m)[0].tolist()
    [0, 0, 1, 1, 1, 1, 0, 0]
    """
    k = np.ones((2, 2), np.uint8)
    return cv2.dilate(cv2.erode(mask, k, anchor=(1, 1)), k, anchor=(0, 0))


def _median(x: np.ndarray) -> float:
    """`np.median` of a 1-D float64 array without NaN, by partition alone (the same value: the middle one, or
    the mean of the middle two): `np.median`'s checks cost more than its partition on a few thousand values.
    The partition is always asked for two places: with a single one NumPy takes another, slower selection
    (three times as long on 4,800 values, NumPy 2.4).

    >>> _median(np.array([3.0, 1.0, 2.0])), _median(np.array([4.0, 1.0, 3.0, 2.0])), _median(np.array([5.0]))
    (2.0, 2.5, 5.0)
    """
    n = x.size
    k = n // 2
    if n % 2:
        return float(np.partition(x, (k, k + 1))[k]) if n > 1 else float(x[0])
    p = np.partition(x, (k - 1, k))
    return float((p[k - 1] + p[k]) / 2)


def _mad(x: np.ndarray) -> float:
    """Median absolute deviation scaled to a normal distribution's σ (0 for no values)."""
    return float(1.4826 * _median(np.abs(x - _median(x)))) if x.size else 0.0


def _plane_fit(design: np.ndarray, values: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Least-squares coefficients of `values` ((k, N): k channels) on the rows of `design` ((3, N): 1, u, v)
    where `mask`: (k, 3). The normal equations of three unknowns (a 3 × 3 system, solved by SVD so that a
    degenerate grid — every sample on one row — gives the minimum-norm solution, as `np.linalg.lstsq` on the
    samples does) rather than a factorization of the N × 3 sample matrix: the same plane to rounding, and
    the grid's samples are summed once."""
    weighted = design * mask
    normal = weighted @ design.T
    return np.linalg.lstsq(normal, weighted @ values.T, rcond=None)[0].T


def _residuals(g: np.ndarray, design: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """Log colours `g` (3, N) less the model `coef` (3, 3) on the samples `design` (3, N), the model clipped
    at the top value."""
    model = coef @ design
    if model.max() > _LOG_TOP:
        model = np.minimum(model, _LOG_TOP)
    return g - model


def _inliers(resid: np.ndarray, z: np.ndarray, sigma: np.ndarray, zsig: float) -> np.ndarray:
    """Samples within `OUTLIER_SIGMAS` spreads of the model in every channel and near the plane by height."""
    return (np.abs(resid) < OUTLIER_SIGMAS * sigma[:, None]).all(axis=0) & (np.abs(z) < _near(zsig))


def _near(zsig: float) -> float:
    """Height within which a sample may be table, with the smoothed heights' spread `zsig`."""
    return max(TABLE_BAND, OUTLIER_SIGMAS * zsig)


def table_model(log_rgb: np.ndarray, hs: np.ndarray, valid: np.ndarray, step: int = 8,
                raw: np.ndarray | None = None, previous: TableModel | None = None) -> TableModel:
    """Fit the table's log colour (linear in the image position) and height spread on a sparse grid,
    starting from the pixels near the plane and rejecting outliers in any channel, `TABLE_ITERATIONS` times.
    Saturated samples of a channel are left out of its fit and spread (censored), and residuals are taken
    against the model clipped at the top value. With `raw` (unsmoothed heights) the spread of those on the
    table pixels is measured too.

    With `previous` (the last frame's model) the fit starts from that model's inliers in this frame and is
    made `WARM_ITERATIONS` times, as long as they are at least `WARM_SHARE` of its share there; else (the
    camera moved, the light changed) from scratch.

    >>> rng = np.random.default_rng(0)
    >>> u = np.linspace(0, 1, 64, dtype=np.float32)[None, :].repeat(48, 0)
    >>> rgb = np.stack([100 + 0 * u, 220 + 80 * u, 60 + 0 * u], -1) + rng.normal(0, 3, (48, 64, 3))
    >>> log = cv2.LUT(np.clip(np.round(rgb), 0, 255).astype(np.uint8), _LOG)
    >>> flat = np.zeros((48, 64), np.float32)
    >>> m = table_model(log, flat, flat == 0, step=2)
    >>> 0.01 <= m.sigma[1] < 0.03    # green saturated over half the table: the spread of the rest
    True
    >>> bool(colour_distance(log, m).mean() < 3)
    True
    >>> table_model(log, flat, flat == 0, step=2, previous=m).iterations    # the same table: one fit
    1
    >>> table_model(np.float32(0.7) + log, flat, flat == 0, step=2, previous=m).iterations   # twice the light
    3
    """
    h, w = hs.shape
    g = np.ascontiguousarray(log_rgb[::step, ::step].reshape(-1, 3).T, dtype=np.float64)    # (3, N)
    z = hs[::step, ::step].ravel().astype(np.float64)
    ok = valid[::step, ::step].ravel()
    design = _grid((h, w), step)                                                            # (3, N): 1, u, v
    below = g < _LOG_TOP - 1e-6          # per channel: not censored by the sensor's top value
    uncensored = below.all(axis=0)
    keep = ok & (np.abs(z) < TABLE_BAND)
    if np.count_nonzero(keep) < 12:
        keep = np.abs(z) < TABLE_BAND
    iterations = TABLE_ITERATIONS
    if previous is not None and previous.table_share > 0:
        warm = _inliers(_residuals(g, design, np.array(previous.coefficients)), z, np.array(previous.sigma),
                        previous.height_sigma)
        near = np.count_nonzero(np.abs(z) < _near(previous.height_sigma))
        if near and np.count_nonzero(warm) >= WARM_SHARE * previous.table_share * near:
            keep, iterations = warm, WARM_ITERATIONS
    coef = np.zeros((3, 3))
    sigma = np.full(3, MIN_COLOUR_SIGMA)
    zsig = MIN_HEIGHT_SIGMA
    for _ in range(iterations):
        if np.count_nonzero(keep) < 12:
            break
        if not np.any(keep & ~uncensored):      # nothing censored: one fit of the three channels
            coef = _plane_fit(design, g, keep)
        else:
            for c in range(3):
                fit = keep & below[c]
                if np.count_nonzero(fit) >= MIN_CHANNEL_SAMPLES:
                    coef[c] = _plane_fit(design, g[c:c + 1], fit)[0]
                else:
                    coef[c] = (_LOG_TOP, 0.0, 0.0)
        resid = _residuals(g, design, coef)
        sigma = np.maximum([_mad(resid[c][keep & below[c]]) for c in range(3)], MIN_COLOUR_SIGMA)
        zsig = max(_mad(z[keep & ok]), MIN_HEIGHT_SIGMA)
        keep = _inliers(resid, z, sigma, zsig)
    raw_sigma = 0.0
    if raw is not None and np.count_nonzero(keep & ok) >= 12:
        raw_sigma = _mad(raw[::step, ::step].ravel()[keep & ok].astype(np.float64))
    near = np.count_nonzero(np.abs(z) < _near(zsig))
    share = np.count_nonzero(keep) / near if near else 0.0
    return TableModel(tuple(tuple(float(v) for v in row) for row in coef), tuple(float(s) for s in sigma),
                      float(zsig), float(raw_sigma), float(share), iterations)


def _grid(shape: tuple[int, int], step: int) -> np.ndarray:
    """The design (3, N) of the sparse grid's samples: 1, u, v (image fractions less a half)."""
    h, w = shape
    rows, cols = len(range(0, h, step)), len(range(0, w, step))
    return np.stack([np.ones(rows * cols), np.tile(np.arange(0, w, step) / w - 0.5, rows),
                     np.repeat(np.arange(0, h, step) / h - 0.5, cols)])


def pooled_spread(model: TableModel, log_rgb: np.ndarray, log_pooled: np.ndarray, hs: np.ndarray,
                  step: int = 8) -> TableModel:
    """`model` with `pooled_sigma`: the spread per channel of the pooled log colour `log_pooled` about the
    model on the model's own table pixels of the sparse grid (its inliers, in `log_rgb` and the smoothed
    heights `hs`), floored like the per-pixel spread.

    >>> rng = np.random.default_rng(0)
    >>> rgb = np.clip(np.round(120 + rng.normal(0, 3, (48, 64, 3))), 0, 255).astype(np.uint8)
    >>> flat = np.zeros((48, 64), np.float32)
    >>> m = table_model(cv2.LUT(rgb, _LOG), flat, flat == 0, step=2)
    >>> p = pooled_spread(m, cv2.LUT(rgb, _LOG), cv2.LUT(pooled_colour(rgb), _LOG), flat, step=2)
    >>> bool(all(0.3 < q / s < 0.6 for q, s in zip(p.pooled_sigma, p.sigma)))   # the median's spread
    True
    """
    design = _grid(hs.shape, step)
    coef = np.array(model.coefficients)
    g = np.ascontiguousarray(log_rgb[::step, ::step].reshape(-1, 3).T, dtype=np.float64)
    z = hs[::step, ::step].ravel().astype(np.float64)
    keep = _inliers(_residuals(g, design, coef), z, np.array(model.sigma), model.height_sigma)
    gp = np.ascontiguousarray(log_pooled[::step, ::step].reshape(-1, 3).T, dtype=np.float64)
    resid = _residuals(gp, design, coef)
    below = gp < _LOG_TOP - 1e-6
    return replace(model, pooled_sigma=tuple(max(_mad(resid[c][keep & below[c]]), MIN_COLOUR_SIGMA)
                                             for c in range(3)))


def colour_distance(log_rgb: np.ndarray, model: TableModel, sigma: tuple[float, float, float] | None = None,
                    box: tuple[int, int, int, int] | None = None) -> np.ndarray:
    """Σ_c ((log c − table_c(u, v)) / σ_c)² per pixel (float32 (H, W)), summed over the channels in order
    into one buffer (each channel's modelled plane, residual and square in a second); σ the table model's
    per-pixel spreads unless `sigma` is given (those of the pooled colour). With `box` = (x, y, w, h) only
    the pixels in it ((h, w), the same values).

    >>> m = TableModel(((4.0, 0.5, -0.2), (4.5, 0.0, 0.1), (3.0, 0.0, 0.0)), (0.02, 0.03, 0.05), 0.001)
    >>> log = cv2.LUT(np.random.default_rng(1).integers(0, 256, (6, 8, 3)).astype(np.uint8), _LOG)
    >>> bool((colour_distance(log, m, box=(2, 1, 5, 4)) == colour_distance(log, m)[1:5, 2:7]).all())
    True
    """
    h, w = log_rgb.shape[:2]
    x0, y0, bw, bh = (0, 0, w, h) if box is None else box
    u = (np.arange(x0, x0 + bw, dtype=np.float32) / w - np.float32(0.5))[None, :]
    v = (np.arange(y0, y0 + bh, dtype=np.float32) / h - np.float32(0.5))[:, None]
    return _distance(log_rgb[y0:y0 + bh, x0:x0 + bw], model, sigma or model.sigma, u, v, (bh, bw))


def _distance(log_rgb: np.ndarray, model: TableModel, sigma, u: np.ndarray, v: np.ndarray,
              shape: tuple) -> np.ndarray:
    """`colour_distance` of log colours (shape + (3,)) at image fractions `u`, `v` (broadcast to `shape`)."""
    d2 = np.empty(shape, np.float32)
    r = np.empty(shape, np.float32)
    for c, ((a, b, cc), s) in enumerate(zip(model.coefficients, sigma)):
        np.add(np.float32(a) + np.float32(b) * u, np.float32(cc) * v, out=r)
        if a + 0.5 * (abs(b) + abs(cc)) > _LOG_TOP:     # the plane's brightest corner is past the top value
            np.minimum(r, np.float32(_LOG_TOP), out=r)
        np.subtract(log_rgb[..., c], r, out=r)
        r *= np.float32(1.0 / s)
        if c == 0:
            np.multiply(r, r, out=d2)
        else:
            np.multiply(r, r, out=r)
            d2 += r
    return d2


def parts_apart(model: TableModel, part_colours: np.ndarray) -> float:
    """The smallest colour distance (in the table's spreads, the D² units) of any part colour (N, 3) from the
    table's at the image centre, over every brightness of the part (a common offset in log colour).

    >>> m = TableModel(((np.log1p(100.0), 0, 0),) * 3, (0.02, 0.02, 0.02), 0.001)
    >>> round(parts_apart(m, np.array([[50, 50, 50]])), 6)   # grey on grey: only darker
    0.0
    >>> parts_apart(m, np.array([[200, 100, 40]])) > 1000
    True
    """
    a = np.minimum([row[0] for row in model.coefficients], _LOG_TOP)
    w = 1.0 / np.square(np.array(model.sigma))
    d = np.log1p(np.asarray(part_colours, np.float64)) - a
    b = -(d * w).sum(axis=1, keepdims=True) / w.sum()
    return float(((d + b) ** 2 * w).sum(axis=1).min())


class Components(NamedTuple):
    """Connected components of a mask: `count` labels (0 the background), the label image (int32, the mask's
    shape), one stats row per label (`cv2.CC_STAT_*` columns; row 0 is left zero) and the `box` (x0, y0, x1,
    y1) outside which every label is 0."""

    count: int
    labels: np.ndarray
    stats: np.ndarray
    box: tuple[int, int, int, int]


def components(mask: np.ndarray) -> Components:
    """The 8-connected components of `mask` (uint8) with their stats: the labels and stats (rows 1…) of
    ``cv2.connectedComponentsWithStatsWithAlgorithm(mask, 8, cv2.CV_32S, cv2.CCL_SPAGHETTI)``, computed on the
    mask's bounding box only. OpenCV's statistics pass visits every pixel of its input, background included,
    and costs several times the labelling; the parts and the hand cover a fraction of the image. The box's
    corner is put on even coordinates: the labelling scans 2 × 2 blocks, so its labels are then numbered as on
    the whole image (the clusters keep their order).

    >>> m = np.zeros((6, 9), np.uint8); m[3, 4:7] = 1; m[5, 8] = 1
    >>> c = components(m); c.count, c.box, c.stats[1:, cv2.CC_STAT_LEFT].tolist()
    (3, (4, 2, 9, 6), [4, 8])
    """
    h, w = mask.shape
    x, y, bw, bh = cv2.boundingRect(mask)
    if bw == 0:
        return Components(1, np.zeros((h, w), np.int32), np.zeros((1, 5), np.int32), (0, 0, 0, 0))
    x0, y0, x1, y1 = x & ~1, y & ~1, x + bw, y + bh
    n, sub, stats, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
        np.ascontiguousarray(mask[y0:y1, x0:x1]), 8, cv2.CV_32S, cv2.CCL_SPAGHETTI)
    labels = np.zeros((h, w), np.int32)
    labels[y0:y1, x0:x1] = sub
    stats[1:, cv2.CC_STAT_LEFT] += x0
    stats[1:, cv2.CC_STAT_TOP] += y0
    stats[0] = 0
    return Components(int(n), labels, stats, (x0, y0, x1, y1))


def _not_stacks(high: np.ndarray, max_stack: int) -> np.ndarray:
    """`high` (uint8 mask of pixels above `OCCLUDER_HEIGHT`) without its components that can be the top of a
    stack of parts: no larger than `max_stack` pixels and away from the image's border. A hand is a palm and an
    arm reaching in from outside the view; layers of bars joined by screws can rise above any fixed height
    (six bars reach 4 cm), and taken for a hand such a stack hid its assembly from then on."""
    if not cv2.countNonZero(high):                  # most frames: no hand, nothing that high
        return high
    found = components(high)
    st = found.stats
    h, w = high.shape
    x, y, bw, bh, area = (st[1:, k] for k in (cv2.CC_STAT_LEFT, cv2.CC_STAT_TOP, cv2.CC_STAT_WIDTH,
                                              cv2.CC_STAT_HEIGHT, cv2.CC_STAT_AREA))
    border = (x == 0) | (y == 0) | (x + bw == w) | (y + bh == h)
    stacks = np.nonzero((area <= max_stack) & ~border)[0] + 1
    if not stacks.size:
        return high
    x0, y0, x1, y1 = found.box
    out = high.copy()
    out[y0:y1, x0:x1][np.isin(found.labels[y0:y1, x0:x1], stacks)] = 0
    return out


def segment(height: np.ndarray, valid: np.ndarray, rgb: np.ndarray, threshold: float = 6.0,
            previous_occluder: np.ndarray | None = None, max_cluster: int | None = None,
            part_colours: np.ndarray | None = None, max_stack: int | None = None,
            previous_table: TableModel | None = None, bar_colours: np.ndarray | None = None) -> Segmentation:
    """Objects, occluder and clusters of one frame; `height` is only meaningful where `valid`.

    `previous_occluder` (the last frame's) is part of this frame's occluder: a colour image up to one frame behind
    the depth still shows the hand where it was (parts there are looked at one frame later). A cluster larger than
    `max_cluster` pixels is set aside like an occluded one (no set of parts covers that much). With `part_colours`
    (RGB (N, 3): the kit's bars and screws), a pixel of the table's colour is table when no part can have it
    (`COLOUR_APART`). With `max_stack` (pixels: the footprint of the kit's largest bar), a patch higher than
    `OCCLUDER_HEIGHT` that is no larger and does not reach the image's border is the top of a stack of parts, not a
    hand (`_not_stacks`). With `previous_table` (the last frame's table model) the table model starts from it while
    it still fits (`table_model`). With `bar_colours` (RGB (N, 3): the kit's bars) the colour is pooled where the
    bars' colour is near the table's (`_pooled_evidence`)."""
    log_rgb = cv2.LUT(rgb, _LOG)
    hs = smoothed_height(height, valid)
    model = table_model(log_rgb, hs, valid, raw=height, previous=previous_table)
    hz = hs * np.float32(1.0 / model.height_sigma)
    d2 = np.maximum(hz, np.float32(0.0))              # only heights above the table count
    np.multiply(d2, d2, out=d2)
    limit = np.float32(threshold * threshold)
    apart = part_colours is not None and parts_apart(model, part_colours) > (COLOUR_APART * threshold) ** 2
    if apart or bar_colours is None or parts_apart(model, bar_colours) > (COLOUR_APART * threshold) ** 2:
        cd2 = colour_distance(log_rgb, model)      # each pixel's own colour tells the bars from the table
        d2 += cd2
    else:
        cd2 = None
        model = _pooled_evidence(d2, rgb, log_rgb, hs, model, limit)
    kernel = np.ones((3, 3), np.uint8)
    occluder_height = OCCLUDER_HEIGHT + OCCLUDER_SIGMAS * model.height_sigma
    high = ((hs > np.float32(occluder_height)) & valid).astype(np.uint8)
    high = cv2.morphologyEx(high, cv2.MORPH_OPEN, kernel)
    if max_stack is not None:
        high = _not_stacks(high, max_stack)
    missing = cv2.morphologyEx((~valid).astype(np.uint8), cv2.MORPH_OPEN, np.ones((5, 5), np.uint8))
    if cv2.countNonZero(missing) > MISSING_BLOB:     # else no region of it can be that large
        gone = components(missing)
        big = np.nonzero(gone.stats[1:, cv2.CC_STAT_AREA] > MISSING_BLOB)[0] + 1
        if big.size:
            high |= np.isin(gone.labels, big).astype(np.uint8)
    if cv2.countNonZero(high):
        occluder = cv2.dilate(high, np.ones((2 * OCCLUDER_MARGIN + 1,) * 2, np.uint8)) > 0
    else:                                           # most frames: no hand
        occluder = np.zeros(high.shape, bool)
    own = occluder
    if previous_occluder is not None and previous_occluder.shape == occluder.shape:
        occluder = occluder | previous_occluder
    objects = (d2 > np.float32(threshold * threshold)).astype(np.uint8)
    objects = open_2x2(objects)
    objects = cv2.morphologyEx(objects, cv2.MORPH_CLOSE, kernel)
    # parts a few millimetres apart: the smoothed height and the closing bridge the gap, while the pixel's own
    # colour (when no part has the table's) or its own depth (when fine enough) shows the table there
    if apart:
        objects[cd2 < limit] = 0
    elif GAP_SIGMAS * model.raw_height_sigma < GAP_HEIGHT and cd2 is not None:
        objects[(cd2 < limit) & valid & (np.abs(height) < np.float32(GAP_HEIGHT))] = 0
    elif GAP_SIGMAS * model.raw_height_sigma < GAP_HEIGHT:
        box = cv2.boundingRect(objects)              # each pixel's own colour, on the objects' box only
        if box[2]:
            x, y, w, h = box
            table = (colour_distance(log_rgb, model, box=box) < limit) & valid[y:y + h, x:x + w] & \
                (np.abs(height[y:y + h, x:x + w]) < np.float32(GAP_HEIGHT))
            objects[y:y + h, x:x + w][table] = 0
    n, labels, st, (x0, y0, x1, y1) = components(objects | occluder.astype(np.uint8))
    clusters = []
    occluded_labels = set(np.unique(labels[y0:y1, x0:x1][occluder[y0:y1, x0:x1]]).tolist())
    for i in range(1, n):
        x, y, w, h, area = (int(v) for v in st[i])
        if area < MIN_CLUSTER_PIXELS:
            continue
        too_big = max_cluster is not None and area > max_cluster
        clusters.append(Cluster(i, (x, y, w, h), area, i in occluded_labels or too_big))
    return Segmentation(objects.astype(bool) & ~occluder, occluder, labels, tuple(clusters), model, hz, own,
                        log_rgb, cd2)


def _pooled_evidence(d2: np.ndarray, rgb: np.ndarray, log_rgb: np.ndarray, hs: np.ndarray, model: TableModel,
                     limit: np.float32) -> TableModel:
    """Add to `d2` (the height term, (H, W)) the colour term of a frame whose table is near the bars' colour:
    the pooled colour's distance (`pooled_colour`, against its own spread on the table: `pooled_spread`),
    where a pixel's own colour lies nearer its neighbourhood's (pooled) colour than the table's; else the
    pixel's own distance. Next to a part, a table pixel's neighbourhood holds the part and its median leans
    towards it (three of nine pixels: the fifth of six table values), while its own colour is the table's: the
    parts keep their outlines, and the table seen between packed parts is not made object. The pixels' own
    colours are looked at only in the box of the pixels the pooled colour makes objects. Returns the model
    with its pooled spread."""
    log_pooled = cv2.LUT(pooled_colour(rgb), _LOG)
    model = pooled_spread(model, log_rgb, log_pooled, hs)
    colour = colour_distance(log_pooled, model, model.pooled_sigma)
    x, y, w, h = cv2.boundingRect(((d2 + colour) > limit).view(np.uint8))
    if w:
        own = colour_distance(log_rgb, model, box=(x, y, w, h))
        diff = (log_rgb[y:y + h, x:x + w] - log_pooled[y:y + h, x:x + w]) / np.asarray(model.sigma, np.float32)
        near = np.einsum("ijc,ijc->ij", diff, diff)
        sub = colour[y:y + h, x:x + w]
        np.copyto(sub, own, where=near >= own)
    d2 += colour
    return model
