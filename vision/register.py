"""Colour-to-depth registration estimated from the recording itself.

A real RGBD camera's colour image is registered to its depth image only to a few pixels (factory
calibration, or none). The shift is measured in the data: the depth's evidence of objects (smoothed height
over its spread) and the colour's (distance from the table model) are two pictures of the same parts, and the
phase correlation of the two (`cv2.phaseCorrelate`, Hanning-windowed) gives the translation between them.
The evidence of the first `REGISTRATION_FRAMES` frames with no occluder in view is averaged (the parts lie
still and the sensor's noise is independent from frame to frame) before the one estimate; the colour image
is then shifted back onto the depth image in every frame.
"""
from __future__ import annotations

from typing import NamedTuple

import cv2
import numpy as np

REGISTRATION_FRAMES = 4
"""Frames whose evidence is averaged before the shift is estimated."""
REGISTRATION_ATTEMPTS = 40
"""Frames tried before the search stops (a table the colour of the parts gives no clear estimate)."""
MIN_RESPONSE = 0.05
"""Phase-correlation peak below which an estimate is not clear."""
MAX_SHIFT = 16.0
"""Largest shift (pixels) believed; anything larger is a false peak."""


class Shift(NamedTuple):
    dx: float
    dy: float
    response: float


def estimate_shift(height_z: np.ndarray, colour_d2: np.ndarray, window: np.ndarray | None = None) -> Shift:
    # one frame's estimate (for tests and debugging; `Registration` averages frames first)
    """The translation (dx, dy) of the colour's object evidence relative to the depth's, with the
    phase-correlation response."""
    depth_map = np.clip(height_z, 0.0, 6.0)
    colour_map = np.sqrt(np.clip(colour_d2, 0.0, 144.0))
    if window is None:
        window = cv2.createHanningWindow(depth_map.shape[::-1], cv2.CV_32F)
    (dx, dy), response = cv2.phaseCorrelate(depth_map.astype(np.float32), colour_map.astype(np.float32), window)
    return Shift(float(dx), float(dy), float(response))


class Registration:
    """Averages the object evidence of the first frames with no occluder (the parts lie still, the sensor's
    noise is independent from frame to frame), then estimates the shift once from the averages."""

    def __init__(self):
        self.depth_sum: np.ndarray | None = None
        self.colour_sum: np.ndarray | None = None
        self.count = 0
        self.attempts = 0
        self.shift = (0.0, 0.0)
        self.response = 0.0
        self.done = False

    @property
    def settled(self) -> bool:
        return self.done or self.attempts >= REGISTRATION_ATTEMPTS

    def observe(self, height_z: np.ndarray, colour_d2: np.ndarray) -> bool:
        """Add one frame (its colour not yet shifted); True when the shift was estimated with this frame."""
        if self.settled:
            return False
        self.attempts += 1
        depth_map = np.clip(height_z, 0.0, 6.0)
        colour_map = np.sqrt(np.clip(colour_d2, 0.0, 144.0))
        if self.depth_sum is None or self.depth_sum.shape != depth_map.shape:
            self.depth_sum, self.colour_sum, self.count = depth_map.copy(), colour_map.copy(), 1
        else:
            self.depth_sum += depth_map
            self.colour_sum += colour_map
            self.count += 1
        if self.count < REGISTRATION_FRAMES:
            return False
        window = cv2.createHanningWindow(depth_map.shape[::-1], cv2.CV_32F)
        (dx, dy), response = cv2.phaseCorrelate(self.depth_sum, self.colour_sum, window)
        if response < MIN_RESPONSE or max(abs(dx), abs(dy)) > MAX_SHIFT:
            self.depth_sum = None          # start again on the next frames
            return False
        self.shift, self.response, self.done = (float(dx), float(dy)), float(response), True
        return True

    def apply(self, rgb: np.ndarray) -> np.ndarray:
        """The colour image moved back onto the depth image."""
        dx, dy = self.shift
        if abs(dx) < 0.25 and abs(dy) < 0.25:
            return rgb
        m = np.float32([[1, 0, -dx], [0, 1, -dy]])
        return cv2.warpAffine(rgb, m, (rgb.shape[1], rgb.shape[0]), flags=cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_REPLICATE)
