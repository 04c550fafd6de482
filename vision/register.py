"""Colour-to-depth registration estimated from the recording itself.

A real RGBD camera's colour image is registered to its depth image only to a few pixels (factory
calibration, or none). The shift is measured in the data: the depth's evidence of objects (smoothed height
over its spread) and the colour's (distance from the table model) are two pictures of the same parts. The
evidence of the frames with no occluder in view is averaged (the sensor's noise is independent from frame to
frame; parts moved between two of them are averaged alike in both pictures), and from `REGISTRATION_FRAMES`
such frames on, the depth evidence around each group of parts is slid over the colour evidence, every
whole-pixel shift within `MAX_SHIFT` tried (`cv2.matchTemplate`, normalized correlation coefficient), the
groups' correlation maps averaged (weighted by their parts' pixels), and the best shift refined to a
fraction of a pixel by a parabola through its neighbours. A best shift on the window's edge is no peak and no
estimate: where the colour shows only some of the parts the depth shows (screws on a table of the bars'
colour), sliding the colour's parts onto the depth's others can correlate better than leaving them in place,
and rises towards the edge. The colour image is shifted back onto the depth
image in every frame from the first clear estimate on, and the average keeps growing over the first
`REGISTRATION_ATTEMPTS` hand-free frames, estimated again each time it has grown by `RETRY_GROWTH`: an
estimate from four frames of a far camera is off by up to 0.7 px, one from twenty by about 0.1 px (measured on
kinect-v1 recordings at 1.1–1.6 m), and at 1.5 m a screw head is five pixels across.

One template per group of parts, not one box around all of them: parts spread over the table (a parts area
in one corner, the assembly in the middle) made a box over most of the image, refused as a failed colour
model, and the estimate waited until the parts were gathered — 20 to 40 frames into a recording, with every
colour-found position jumping by a centimetre when it came.

An exhaustive search over the small window of believable shifts, rather than phase correlation of the whole
images: phase correlation whitens the spectrum, so in frames where the parts cover a few per cent of the
image the sensor's noise and the lighting gradient decide its peak (shifts of 5–10 px were measured on
recordings registered to 3 px, and on noise-free ones that needed none).
"""
from __future__ import annotations

from typing import NamedTuple

import cv2
import numpy as np

REGISTRATION_FRAMES = 4
"""Frames whose evidence is averaged before the shift is first estimated."""
RETRY_GROWTH = 1.5
"""The shift is estimated again once the average holds this many times as many frames as at the last
estimate (its noise has fallen by a fifth): six template searches per recording, not one per frame."""
REGISTRATION_ATTEMPTS = 40
"""Hand-free frames averaged before the estimate is final (a table the colour of the parts may give no clear
estimate at all: the colour is then left as it is)."""
MIN_RESPONSE = 0.3
"""Correlation of the best shift below which an estimate is not clear (the colour shows too little of the
parts the depth shows)."""
MAX_SHIFT = 16
"""Largest shift (whole pixels, each way) searched: the colour/depth misregistration of uncalibrated
RGBD cameras is a few pixels; a larger search only adds chances of a false peak (and cost: (2·16+1)² shifts)."""
COLOUR_EVIDENCE = 6.0
"""Colour evidence (√ of the colour term of D², the segmentation's threshold) above which a pixel is a part:
each group of such pixels (closer than 2 · `TEMPLATE_MARGIN` to each other), its box grown by
`TEMPLATE_MARGIN` + `MAX_SHIFT`, gives a depth template."""
TEMPLATE_MARGIN = 4
"""Pixels added around a group's box so the parts' outlines are in the template whatever the shift."""
MAX_TEMPLATE = 0.5
"""A group's box over more than this fraction of the image is not parts on a table (the colour model
failed)."""
MAX_EVIDENCE = 0.2
"""Colour evidence over more than this fraction of the image is a failed colour model, not parts."""
MAX_GROUPS = 16
"""The largest groups of parts (by evidence pixels) whose correlation maps are averaged; more add little
and cost a template match each."""
MIN_GROUP = 8
"""Evidence pixels below which a group is noise rather than a part."""


class Shift(NamedTuple):
    dx: float
    dy: float
    response: float


def _maps(height_z: np.ndarray, colour_d2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    depth_map = np.clip(height_z, 0.0, 6.0).astype(np.float32)
    colour_map = np.sqrt(np.clip(colour_d2, 0.0, 144.0)).astype(np.float32)
    return depth_map, colour_map


def _negligible(dx: float, dy: float) -> bool:
    """A shift under a quarter pixel each way is not applied."""
    return abs(dx) < 0.25 and abs(dy) < 0.25


def _vertex(a: float, b: float, c: float) -> float:
    """Offset (−0.5…0.5) of the top of the parabola through three equally spaced values, b the middle."""
    den = a - 2 * b + c
    return 0.0 if den >= 0 else float(np.clip(0.5 * (a - c) / den, -0.5, 0.5))


def match_shift(depth_map: np.ndarray, colour_map: np.ndarray, max_shift: int = MAX_SHIFT) -> Shift:
    """The translation (dx, dy) of the colour's object evidence relative to the depth's (colour content seen
    at (u + dx, v + dy) is the depth's at (u, v)), with the correlation at that shift; response 0 when the
    colour shows no part, or parts over most of the image.

    The depth evidence around each group of parts the colour shows is a template (their correlation maps
    averaged): where the depth cannot see the parts (6 mm bars are below a Kinect's depth step beyond about
    1.4 m) it holds only noise, the correlation stays low and no shift is believed. Nor is a best shift on the
    edge of the window (response 0): the true one may lie beyond it, or the colour shows only some of the parts.

    >>> d = np.zeros((60, 80), np.float32); d[20:30, 30:50] = 6.0; d[30:40, 30:35] = 6.0
    >>> c = np.roll(np.roll(d, 3, axis=1), -2, axis=0) * 2
    >>> s = match_shift(d, c, 8); (round(s.dx, 2), round(s.dy, 2), s.response > 0.9)
    (3.0, -2.0, True)

    Parts in opposite corners (one box around both would cover the whole image):

    >>> d = np.zeros((240, 320), np.float32); d[10:16, 10:40] = 6.0; d[220:226, 280:310] = 6.0
    >>> d[200:230, 300:305] = 6.0
    >>> s = match_shift(d, np.roll(np.roll(d, 3, axis=1), 2, axis=0) * 2); (round(s.dx, 2), round(s.dy, 2))
    (3.0, 2.0)
    """
    h, w = depth_map.shape
    parts = cv2.morphologyEx((colour_map > COLOUR_EVIDENCE).astype(np.uint8), cv2.MORPH_OPEN,
                             np.ones((3, 3), np.uint8))
    if not parts.any() or parts.mean() > MAX_EVIDENCE:
        return Shift(0.0, 0.0, 0.0)
    s = int(max_shift)
    near = cv2.dilate(parts, np.ones((2 * TEMPLATE_MARGIN + 1,) * 2, np.uint8))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(near, connectivity=8)
    counts = np.bincount(labels[parts > 0], minlength=n)
    groups = [i for i in np.argsort(-counts[1:])[:MAX_GROUPS] + 1 if counts[i] >= MIN_GROUP]
    padded = cv2.copyMakeBorder(colour_map, s, s, s, s, cv2.BORDER_REPLICATE)
    total = np.zeros((2 * s + 1, 2 * s + 1), np.float64)
    weight = 0.0
    for g in groups:
        x, y, bw, bh = (int(v) for v in stats[g, :4])     # the group's box, already grown by the margin
        x0, x1 = max(0, x - s), min(w, x + bw + s)
        y0, y1 = max(0, y - s), min(h, y + bh + s)
        if (x1 - x0) * (y1 - y0) > MAX_TEMPLATE * h * w:
            continue
        template = np.ascontiguousarray(depth_map[y0:y1, x0:x1])
        region = np.ascontiguousarray(padded[y0:y1 + 2 * s, x0:x1 + 2 * s])
        if float(template.std()) == 0.0 or float(region.std()) == 0.0:
            continue
        score = np.nan_to_num(cv2.matchTemplate(region, template, cv2.TM_CCOEFF_NORMED), nan=-1.0)
        total += float(counts[g]) * score
        weight += float(counts[g])
    if weight == 0.0:
        return Shift(0.0, 0.0, 0.0)
    score = total / weight
    j, i = np.unravel_index(int(np.argmax(score)), score.shape)
    if not (0 < i < 2 * s and 0 < j < 2 * s):
        return Shift(0.0, 0.0, 0.0)    # the best shift on the window's edge: no peak within it, no estimate
    fx = _vertex(score[j, i - 1], score[j, i], score[j, i + 1])
    fy = _vertex(score[j - 1, i], score[j, i], score[j + 1, i])
    return Shift(float(i - s + fx), float(j - s + fy), float(score[j, i]))


class Registration:
    """Averages the object evidence of the frames with no occluder (the sensor's noise is independent from
    frame to frame) and estimates the shift from the averages once there are `REGISTRATION_FRAMES` of them,
    again each time the average has grown by `RETRY_GROWTH`, until `REGISTRATION_ATTEMPTS` frames.

    Frames observed after an estimate come with their colour already shifted by it; their colour evidence is
    summed apart and moved back by that shift before it joins the average of the unshifted evidence."""

    def __init__(self):
        self.depth_sum: np.ndarray | None = None
        self.colour_sum: np.ndarray | None = None     # unshifted colour evidence
        self.shifted_sum: np.ndarray | None = None    # colour evidence observed under `self.shift`
        self.count = 0
        self.next_try = REGISTRATION_FRAMES
        self.attempts = 0
        self.shift = (0.0, 0.0)
        self.response = 0.0
        self.done = False

    @property
    def settled(self) -> bool:
        """No more frames are needed: the estimate is final."""
        return self.attempts >= REGISTRATION_ATTEMPTS

    def observe(self, height_z: np.ndarray, colour_d2: np.ndarray) -> bool:
        """Add one hand-free frame (its colour shifted by the current estimate, as `apply` does); True when
        the estimate changed with this frame (the frame is then to be looked at again)."""
        if self.settled:
            return False
        self.attempts += 1
        depth_map, colour_map = _maps(height_z, colour_d2)
        if self.depth_sum is None or self.depth_sum.shape != depth_map.shape:
            self.depth_sum, self.colour_sum, self.count = depth_map, np.zeros_like(colour_map), 0
            self.shifted_sum = np.zeros_like(colour_map)
        else:
            self.depth_sum += depth_map
        self.shifted_sum += colour_map
        self.count += 1
        if self.count < self.next_try and self.attempts < REGISTRATION_ATTEMPTS:
            return False
        self.next_try = min(int(np.ceil(self.count * RETRY_GROWTH)), REGISTRATION_ATTEMPTS)
        self.colour_sum += self._unshift(self.shifted_sum)
        self.shifted_sum[:] = 0.0
        n = np.float32(self.count)
        found = match_shift(self.depth_sum / n, self.colour_sum / n)
        if found.response < MIN_RESPONSE or found.response < 0.5 * self.response:
            return False                   # not clear (yet): the next frames add to the average
        changed = (found.dx, found.dy) != self.shift and \
            not (_negligible(found.dx, found.dy) and _negligible(*self.shift))
        self.shift, self.response, self.done = (found.dx, found.dy), found.response, True
        return changed

    def _unshift(self, colour_map: np.ndarray) -> np.ndarray:
        """Evidence observed under the current shift, moved back to where the unshifted colour shows it."""
        dx, dy = self.shift
        if _negligible(dx, dy):
            return colour_map
        m = np.float32([[1, 0, dx], [0, 1, dy]])
        return cv2.warpAffine(colour_map, m, (colour_map.shape[1], colour_map.shape[0]), flags=cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_REPLICATE)

    def apply(self, rgb: np.ndarray) -> np.ndarray:
        """The colour image moved back onto the depth image."""
        dx, dy = self.shift
        if _negligible(dx, dy):
            return rgb
        m = np.float32([[1, 0, -dx], [0, 1, -dy]])
        return cv2.warpAffine(rgb, m, (rgb.shape[1], rgb.shape[0]), flags=cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_REPLICATE)
