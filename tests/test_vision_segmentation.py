"""Segmentation of parts on a table of their own colour (issue 18, eighth pass): a pixel's colour is pooled
over its neighbourhood (`vision.segment.pooled_colour`) before it is compared with the table's, as its
height is, so that bars of nearly the table's colour, whose single pixels the colour noise hides, are found
by the evidence of their neighbourhood; each pixel's own colour still carves the gaps between parts."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

import grammars
from dsl.assembly import load_kit
from vision import CameraPose, Intrinsics, NoiseModel, ScriptOptions
from vision.noise import apply_noise
from vision.pipeline import Processor
from vision.render import HAND_ID, Renderer
from vision.scene import script
from vision.segment import (TableModel, colour_distance, pooled_colour, pooled_spread, segment,
                            table_model, _LOG)

FIG8_1 = "1.0-0→0.0-0 1.0-0→0.1-0 1.1-0→0.0-1 1.2-0→0.1-1 1.1-0→0.2-0 1.2-0→0.2-1".split()


@pytest.fixture(scope="module")
def kit():
    return load_kit(grammars.path("kit.json"))


@pytest.mark.parametrize("table, height", [((200, 152, 92), 1.08), ((200, 152, 92), 0.9), ((186, 136, 80), 1.0)])
def test_bars_on_a_table_of_their_colour_are_found_by_their_neighbourhood(kit, table, height):
    """4848 kinect-v1 #73 (1.08 m, a wooden table (200, 152, 92) beside the bars' (196, 146, 84)): a bar
    pixel's own colour lies 4.5 of the table's spreads from it (D² ≈ 20) and its smoothed height 3 (the
    depth noise is correlated over 9 pixels, so smoothing does not lower it): under the object threshold
    (6), a quarter to a half of each bar was found and the bars were never fitted. The colour noise is
    the pixel's own, so the median of 3 × 3 pixels, against the spread of the same median on the table,
    shows each bar whole."""
    intr = Intrinsics()
    pose = CameraPose(height=height)
    scene = script(FIG8_1, kit, pose, intr, ScriptOptions(seed=4, start_frames=1, approach_frames=1,
                                                           carry_frames=2, retract_frames=1, idle_frames=2))
    renderer = Renderer.make(intr, pose, table_colour=table)
    proc = Processor({"intrinsics": intr.to_json(), "width": intr.width, "height": intr.height}, kit)
    for seed in range(2):
        depth, rgb, ids = renderer.render(scene.frames[0], scene.objects, kit, scene.shoulder)
        d, c = apply_noise(depth, rgb, 0, intr.fx, NoiseModel.kinect_v1(), np.random.default_rng(seed))
        seg = proc.process(d, c).segmentation
        bars = [k + 1 for k, (o, kind) in enumerate(scene.objects) if kind != "screw" and (ids == k + 1).any()]
        assert len(bars) >= 3
        for k in bars:
            part = ids == k
            assert seg.objects[part].mean() > 0.75, (seed, k, seg.objects[part].mean())
        # no object pixel more than the smoothing's reach from a part
        near = cv2.dilate(((ids > 0) & (ids != HAND_ID)).astype(np.uint8), np.ones((9, 9), np.uint8)) > 0
        assert seg.objects[~near].mean() < 1e-4


def test_each_pixels_own_colour_still_parts_packed_parts(kit):
    """On a table far from every part's colour, a pixel of the table's own colour between two parts 2 px
    apart stays table: the pooled colour (a 3 × 3 median) fills such a gap, the pixel's own does not."""
    rng = np.random.default_rng(3)
    h, w = 60, 80
    rgb = np.empty((h, w, 3), np.float64)
    rgb[:] = (40, 120, 60)
    rgb[20:28, 10:70] = kit.bar("bar3").colour
    rgb[30:38, 10:70] = kit.bar("bar3").colour            # rows 28, 29: the table between them
    rgb = np.clip(np.round(rgb + rng.normal(0, 3, rgb.shape)), 0, 255).astype(np.uint8)
    height = np.zeros((h, w), np.float32)
    height[20:28, 10:70] = height[30:38, 10:70] = 0.006
    valid = np.ones((h, w), bool)
    parts = np.array([b.colour for b in kit.bars] + [kit.screw.colour, kit.screw.dot_colour], float)
    seg = segment(height, valid, rgb, part_colours=parts)
    assert not seg.objects[28:30, 12:68].any()
    assert seg.objects[21:27, 12:68].all() and seg.objects[31:37, 12:68].all()
    pooled = pooled_colour(rgb)
    assert (pooled[28:30, 12:68] != rgb[28:30, 12:68]).any()          # the median alone would fill it


def test_the_colour_distance_on_a_box_and_the_lazy_per_pixel_map_equal_the_whole_image_one():
    rng = np.random.default_rng(5)
    rgb = rng.integers(0, 256, (48, 64, 3)).astype(np.uint8)
    log = cv2.LUT(rgb, _LOG)
    flat = np.zeros((48, 64), np.float32)
    m = pooled_spread(table_model(log, flat, flat == 0, step=2), log, cv2.LUT(pooled_colour(rgb), _LOG), flat,
                      step=2)
    assert m.pooled_sigma is not None and len(m.pooled_sigma) == 3
    for x, y, w, h in ((0, 0, 64, 48), (5, 7, 20, 30), (63, 47, 1, 1)):
        assert (colour_distance(log, m, box=(x, y, w, h)) == colour_distance(log, m)[y:y + h, x:x + w]).all()
    seg = segment(flat, flat == 0, rgb)
    assert (seg.colour_d2 == colour_distance(log, seg.stats)).all()
    assert isinstance(seg.stats, TableModel)


TIMING = ScriptOptions(start_frames=2, approach_frames=1, carry_frames=2, retract_frames=1, idle_frames=3)


@pytest.mark.slow
@pytest.mark.parametrize("preset, index, sequence, height, table, lighting, gradient, gap", [
    # 4848 kinect-v1 #73: the bars on a wooden table of nearly their colour were never fitted (one symbol for two)
    ("kinect-v1", 484800073, ("1.0-0→0.0-2", "1.0-0→0.1-0"), 1.081477946873646, (200, 152, 92),
     0.092553935768822, 0.2878913754821597, 0.0061),
    # 2468 default #70: on a table of the heads' colour the colour pooled without the pixel's own word made the
    # table between two packed bars object, read as screws joined to a bar fitted there (two symbols extra);
    # the bars' colour is far from this table's, so each pixel's own colour decides
    ("default", 246800070, ("1.0-0→0.0-0", "1.1-0→0.0-2", "1.1-0→0.1-2"), 1.1613378700903265, (63, 64, 136),
     0.2444682354600551, 0.15723663260355955, 0.0077),
])
def test_development_assemblies_of_the_pooled_colours_class_are_read(kit, tmp_path, preset, index, sequence,
                                                                     height, table, lighting, gradient, gap):
    """Seeds 4848 and 2468 (released for development), recorded again as `bench_vision.py --random --fast`
    recorded them."""
    from vision import symbols_from_recording
    from vision.evaluate import Condition, record
    condition = Condition(index, sequence, height, table, lighting, gradient, gap)
    path = tmp_path / f"{index}.npz"
    truth = record(condition, path, kit, NoiseModel.preset(preset), TIMING)
    assert truth == sequence
    assert symbols_from_recording(path, kit=kit).symbols == truth
