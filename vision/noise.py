"""The sensor and scene noise model of the synthetic recordings — fixed and documented before any tuning.

Applied to every rendered frame, in this order (docs/recordings.md gives the same list):

1. Depth noise: Gaussian with standard deviation ``depth_sigma · z²`` (z in metres; 1.5 mm at 1 m, the
   Kinect's structured-light error grows with the square of range).
2. Disparity quantization: depth is turned into disparity ``fx · baseline / z``, rounded to
   ``1/disparity_subpixel`` pixel and turned back (steps of about 3 mm at 1 m), then stored in millimetres.
3. Missing depth: where the depth in a 3×3 neighbourhood spans more than `edge_threshold` metres a pixel is
   dropped (depth 0) with probability `edge_dropout`; any pixel is dropped with probability `dropout`.
4. Lighting: a gain ``1 + lighting · sin(2π f / lighting_period)`` over the recording times a linear
   gradient of `lighting_gradient` across the image whose direction turns with the frame number.
5. Colour noise: Gaussian, `colour_sigma` (0–255 scale) per channel, then clipped and rounded to 8 bits.

Hand occlusion and identical objects passing each other are part of the scripted scene (`vision.scene`).
`NoiseModel.none()` switches everything off: the noise-free recordings of the accuracy requirement.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import cv2
import numpy as np


@dataclass(frozen=True)
class NoiseModel:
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

    @staticmethod
    def none() -> "NoiseModel":
        """No noise at all: exact depth (to the millimetre) and colour."""
        return NoiseModel(0.0, 0.0, 0.075, 0.0, 0.0, 0.0, 0.0, 0.0, 90.0, 0.0)

    def to_json(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def apply_noise(depth: np.ndarray, rgb: np.ndarray, frame: int, fx: float, model: NoiseModel,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Rendered depth (m, float) and colour (float 0–255) → stored depth (uint16 mm, 0 = missing), rgb uint8."""
    z = depth.astype(np.float32, copy=True)
    if model.depth_sigma > 0:
        z += rng.standard_normal(z.shape, dtype=np.float32) * np.float32(model.depth_sigma) * z * z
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
