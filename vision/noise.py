"""The sensor and scene noise model of the synthetic recordings — fixed and documented before any tuning.

Applied to every rendered frame, in this order (docs/recordings.md gives the same list and the sources):

1. Depth noise: Gaussian with standard deviation ``depth_sigma · z²`` (z in metres; 1.5 mm at 1 m, the
   Kinect's structured-light error grows with the square of range, Khoshelham & Elberink 2012). With
   `correlation_window` k > 1 the noise is smoothed over k × k pixels (the block-matching window of the
   disparity search) and rescaled to the same σ, so neighbouring pixels err together.
2. Lateral noise: with `lateral_sigma` > 0 every pixel takes the depth of a neighbour displaced by a
   Gaussian offset of that many pixels (Nguyen et al. 2012: edges wander by about 0.8 px).
3. Disparity quantization: depth is turned into disparity ``fx · baseline / z``, rounded to
   ``1/disparity_subpixel`` pixel and turned back (steps of about 3 mm at 1 m), then stored in millimetres.
4. Missing depth: where the depth in a 3×3 neighbourhood spans more than `edge_threshold` metres a pixel is
   dropped (depth 0) with probability `edge_dropout`; any pixel is dropped with probability `dropout`;
   with `shadows`, every pixel the projector (`baseline` to the side of the depth camera) cannot see past a
   nearer surface has no depth (the one-sided shadow beside every raised edge); depth nearer than
   `min_range` or farther than `max_range` is dropped.
5. Lighting: a gain ``1 + lighting · sin(2π f / lighting_period)`` over the recording times a linear
   gradient of `lighting_gradient` across the image whose direction turns with the frame number.
6. Colour noise: Gaussian, `colour_sigma` (0–255 scale) per channel, then clipped and rounded to 8 bits.
7. Registration and lag: the colour image is shifted by `registration` (dx, dy) pixels against depth and
   comes `colour_lag` frames late (`vision.synth` keeps the frames it needs).

Hand occlusion and identical objects passing each other are part of the scripted scene (`vision.scene`).
`NoiseModel()` is the model the project's numbers were measured with since issue 8 (steps 1, 3–6 with the
fuller options off); `NoiseModel.kinect_v1()` turns everything on; `NoiseModel.none()` switches everything
off: the noise-free recordings of the accuracy requirement.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import cv2
import numpy as np

PRESETS = ("default", "kinect-v1", "none")
"""Names accepted by `NoiseModel.preset` (and `mgc vision synth --noise`)."""


@dataclass(frozen=True)
class NoiseModel:
    """Every parameter of the synthetic sensor; the defaults are the model of the issue-8 numbers."""

    depth_sigma: float = 0.0015
    disparity_subpixel: float = 8.0
    baseline: float = 0.075
    edge_threshold: float = 0.005
    edge_dropout: float = 0.6
    dropout: float = 0.002
    lighting: float = 0.15
    lighting_gradient: float = 0.1
    lighting_period: float = 90.0
    colour_sigma: float = 3.0
    correlation_window: int = 1
    lateral_sigma: float = 0.0
    shadows: bool = False
    min_range: float = 0.0
    max_range: float = 0.0
    registration: tuple[float, float] = (0.0, 0.0)
    colour_lag: int = 0

    @staticmethod
    def none() -> "NoiseModel":
        """No noise at all: exact depth (to the millimetre) and colour."""
        return NoiseModel(0.0, 0.0, 0.075, 0.0, 0.0, 0.0, 0.0, 0.0, 90.0, 0.0)

    @staticmethod
    def kinect_v1() -> "NoiseModel":
        """The fuller model of a Kinect v1 (docs/recordings.md cites the figures): noise correlated over a
        9 × 9 matching window, 0.8 px lateral noise, projector shadows with the 7.5 cm baseline, the
        0.8–4 m range, colour registered 3 px right and 2 px down of depth and one frame late."""
        return NoiseModel(correlation_window=9, lateral_sigma=0.8, shadows=True, min_range=0.8, max_range=4.0,
                          registration=(3.0, 2.0), colour_lag=1)

    @staticmethod
    def preset(name: str) -> "NoiseModel":
        """The model called `name` (one of `PRESETS`)."""
        if name == "default":
            return NoiseModel()
        if name == "kinect-v1":
            return NoiseModel.kinect_v1()
        if name == "none":
            return NoiseModel.none()
        raise ValueError(f"unknown noise preset {name!r} (known: {', '.join(PRESETS)})")

    def to_json(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["registration"] = list(self.registration)
        return out


def _correlated(rng: np.random.Generator, shape: tuple[int, int], window: int) -> np.ndarray:
    """Unit-variance Gaussian noise smoothed over `window` × `window` pixels."""
    white = rng.standard_normal(shape, dtype=np.float32)
    if window <= 1:
        return white
    smooth = cv2.blur(white, (window, window), borderType=cv2.BORDER_REFLECT)
    return smooth * np.float32(window)   # a mean of window² unit variables has σ 1/window


def _lateral(z: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """Each pixel takes the value of a neighbour displaced by rounded Gaussian offsets of σ `sigma` px."""
    h, w = z.shape
    dv = np.rint(rng.standard_normal((h, w), dtype=np.float32) * np.float32(sigma)).astype(np.int32)
    du = np.rint(rng.standard_normal((h, w), dtype=np.float32) * np.float32(sigma)).astype(np.int32)
    vv = np.clip(np.arange(h, dtype=np.int32)[:, None] + dv, 0, h - 1)
    uu = np.clip(np.arange(w, dtype=np.int32)[None, :] + du, 0, w - 1)
    return z[vv, uu]


def projector_shadow(depth: np.ndarray, fx: float, baseline: float) -> np.ndarray:
    """Pixels the projector cannot light: bool (H, W) for depth (m) seen by a camera whose projector sits
    `baseline` metres along +x. A pixel at column u lies on projector column ``u − fx·b/z``; it is in shadow
    when a pixel further right in its row reaches a smaller projector column, so it is nearer along the
    same projector ray."""
    with np.errstate(divide="ignore"):
        disparity = np.where(depth > 0, np.float32(fx * baseline) / depth, np.float32(0.0))
    u = np.arange(depth.shape[1], dtype=np.float32)[None, :]
    column = u - disparity
    right_min = np.minimum.accumulate(column[:, ::-1], axis=1)[:, ::-1]
    nearest_right = np.concatenate([right_min[:, 1:], np.full((depth.shape[0], 1), np.inf, np.float32)], axis=1)
    return (nearest_right < column - np.float32(0.5)) & (depth > 0)


def shift_image(image: np.ndarray, dx: float, dy: float) -> np.ndarray:
    """`image` moved by (dx, dy) pixels (content at (u, v) goes to (u + dx, v + dy)), edges replicated."""
    if dx == 0 and dy == 0:
        return image
    m = np.float32([[1, 0, dx], [0, 1, dy]])
    return cv2.warpAffine(image, m, (image.shape[1], image.shape[0]), flags=cv2.INTER_LINEAR,
                          borderMode=cv2.BORDER_REPLICATE)


def apply_noise(depth: np.ndarray, rgb: np.ndarray, frame: int, fx: float, model: NoiseModel,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Rendered depth (m, float) and colour (float 0–255) → stored depth (uint16 mm, 0 = missing), rgb uint8.

    Registration and lag (step 7) are applied by the caller to whole streams (`vision.synth`); here the
    colour stays on the depth's pixels and the frame's own."""
    z = depth.astype(np.float32, copy=True)
    if model.depth_sigma > 0:
        z += _correlated(rng, z.shape, model.correlation_window) * np.float32(model.depth_sigma) * z * z
    if model.lateral_sigma > 0:
        z = _lateral(z, model.lateral_sigma, rng)
    if model.disparity_subpixel > 0:
        k = np.float32(fx * model.baseline)
        disparity = np.round(k / z * np.float32(model.disparity_subpixel)) / np.float32(model.disparity_subpixel)
        z = k / np.maximum(disparity, np.float32(1e-3))
    stored = np.clip(np.round(z * 1000.0), 0, 65535).astype(np.uint16)
    drop = None
    if model.edge_dropout > 0 and model.edge_threshold > 0:
        kernel = np.ones((3, 3), np.uint8)
        spread = cv2.dilate(depth, kernel) - cv2.erode(depth, kernel)
        edges = spread > model.edge_threshold
        drop = edges & (rng.random(z.shape, dtype=np.float32) < model.edge_dropout)
    if model.dropout > 0:
        extra = rng.random(z.shape, dtype=np.float32) < model.dropout
        drop = extra if drop is None else (drop | extra)
    if model.shadows:
        shadow = projector_shadow(depth.astype(np.float32), fx, model.baseline)
        drop = shadow if drop is None else (drop | shadow)
    if model.min_range > 0 or model.max_range > 0:
        out = z < np.float32(model.min_range)
        if model.max_range > 0:
            out |= z > np.float32(model.max_range)
        drop = out if drop is None else (drop | out)
    if drop is not None:
        stored[drop] = 0
    colour = rgb
    if model.lighting > 0 or model.lighting_gradient > 0:
        h, w = depth.shape
        gain = 1.0 + model.lighting * math.sin(2 * math.pi * frame / model.lighting_period)
        phi = 2 * math.pi * frame / (2.7 * model.lighting_period)
        xs = (np.arange(w, dtype=np.float32) / w - 0.5) * math.cos(phi)
        ys = (np.arange(h, dtype=np.float32) / h - 0.5) * math.sin(phi)
        light = np.float32(gain) * (1.0 + np.float32(model.lighting_gradient) * (ys[:, None] + xs[None, :]))
        colour = rgb * light[..., None]
    if model.colour_sigma > 0:
        colour = colour + rng.standard_normal(rgb.shape, dtype=np.float32) * np.float32(model.colour_sigma)
    return stored, np.clip(np.round(colour), 0, 255).astype(np.uint8)
