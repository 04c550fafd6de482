"""The colour-to-depth registration's search (`vision.register.match_shift`): what it refuses to believe."""
from __future__ import annotations

import cv2
import numpy as np

from vision.register import MAX_SHIFT, match_shift


def _parts_corner(screws_below: int) -> tuple[np.ndarray, np.ndarray]:
    """A parts corner on a table of the bars' colour: the depth shows three packed bars and two screws
    `screws_below` pixels below their ends, the colour only the screws (the bars are the table's colour),
    in place (the true shift is 0)."""
    depth = np.zeros((240, 320), np.float32)
    colour = np.zeros_like(depth)
    for x in (20, 30, 40):
        depth[10:50, x:x + 4] = 6.0
    for x in (22, 34):
        cv2.circle(depth, (x, 50 + screws_below), 3, 3.0, -1)
        cv2.circle(colour, (x, 50 + screws_below), 3, 12.0, -1)
    return depth, colour


def test_a_best_shift_on_the_edge_of_the_search_is_no_estimate():
    """The colour's screws slid onto the depth's bars correlate better than in place: the best shift lay on
    the window's edge (dy = 16 px, a held-out wood-coloured table at 1.35 m), was believed, moved every
    colour-found screw by two centimetres onto a loose bar's hole and made false connections. A maximum on
    the edge is no peak: the estimate is refused (the colour is left as it is until a clear one)."""
    depth, colour = _parts_corner(12)
    found = match_shift(depth, colour)
    assert found.response == 0.0 and (found.dx, found.dy) == (0.0, 0.0)


def test_a_shift_inside_the_search_is_still_found_to_a_fraction_of_a_pixel():
    """The rule leaves shifts within the window alone, up to one pixel inside its edge."""
    rng = np.random.default_rng(0)
    depth = np.zeros((240, 320), np.float32)
    depth[100:110, 100:160] = 6.0
    depth[110:150, 100:106] = 6.0
    noisy = np.clip(depth + 0.3 * rng.standard_normal(depth.shape).astype(np.float32), 0, 6)
    for dx, dy in [(3, -2), (-8, 4), (MAX_SHIFT - 1, 1 - MAX_SHIFT)]:
        colour = np.roll(np.roll(depth, dx, axis=1), dy, axis=0) * 2
        found = match_shift(noisy, colour)
        assert found.response > 0.5
        assert abs(found.dx - dx) < 0.3 and abs(found.dy - dy) < 0.3
    colour = np.roll(depth, MAX_SHIFT + 4, axis=1) * 2       # beyond the window: its edge is the best
    assert match_shift(noisy, colour).response == 0.0
