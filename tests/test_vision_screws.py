"""Screw heads told from the table of their colour by the depth at their own pixels (`vision.screws`)."""
from __future__ import annotations

import numpy as np
import pytest

import grammars
from dsl.assembly import load_kit
from vision.screws import Relief, screw_candidates


@pytest.fixture(scope="module")
def kit():
    return load_kit(grammars.path("kit.json"))


def _bar_on_a_table_of_the_heads_colour(kit):
    """A bar 7 px wide (15 mm at 1.16 m) on a table (70, 91, 158) of nearly the heads' colour, its centre
    hole showing the table, a screw's head on it near one end, as the segmentation and a Kinect see it: the
    object mask reaches 2 px past the bar's sides, the depth is dropped along the bar's edges and around its
    hole (steps of 6 mm), so at the hole the disk's middle left with depth is the bar while the ring around
    it is half table (9753 default #53, frame 71)."""
    table = (70, 91, 158)
    yy, xx = np.mgrid[0:48, 0:48]
    rgb = np.empty((48, 48, 3), np.uint8)
    rgb[:] = table
    height = np.zeros((48, 48), np.float32)
    hole = (xx >= 23) & (xx <= 25) & (yy >= 30) & (yy <= 32)
    bar = (xx >= 21) & (xx <= 27) & (yy >= 4) & (yy <= 44) & ~hole
    rgb[bar] = kit.bars[0].colour
    height[bar] = kit.bars[0].thickness
    near = (xx - 24) ** 2 + (yy - 12) ** 2
    rgb[near <= 2.7 ** 2] = kit.screw.colour
    rgb[near <= 1.4 ** 2] = kit.screw.dot_colour
    height[near <= 2.7 ** 2] = kit.bars[0].thickness + kit.screw.head_height
    objects = (xx >= 18) & (xx <= 30) & (yy >= 4) & (yy <= 44)
    edge = (xx == 20) | (xx == 28) | (((xx == 21) | (xx == 27)) & (yy % 3 != 0))
    around = (xx >= 22) & (xx <= 26) & (yy >= 29) & (yy <= 33) & ((xx + yy) % 3 != 0)
    valid = ~(edge | hole | around)
    valid[31, 24] = True
    return rgb, objects, table, Relief(np.where(valid, height, 0.0).astype(np.float32), valid)


def test_the_table_of_the_heads_colour_at_a_bars_hole_is_no_head_but_the_head_on_the_bar_is(kit):
    """The table seen in a bar's hole and beside its edge has nearly the heads' colour, and fills 0.76 of a
    head's disk centred on the bar's edge. `main` took its rise from the disk's middle, whose pixels with
    depth are the bar's, 6 mm above the table in the ring, and read two screws there. The pixels of the
    head's colour are the table's, no higher than the ring: not a head. The real head on the bar, whose own
    pixels are its top, is found."""
    rgb, objects, table, relief = _bar_on_a_table_of_the_heads_colour(kit)
    found = [c for c in screw_candidates(rgb, (0, 0, 48, 48), kit, 2.71, objects=objects, table=table,
                                         relief=relief) if c.verdict == "screw"]
    assert len(found) == 1 and abs(found[0].u - 24) < 2.71 and abs(found[0].v - 12) < 1
    assert found[0].rise == pytest.approx(kit.screw.head_height, abs=1e-6)      # its top, over the bar
    at_hole = [c for c in screw_candidates(rgb, (0, 0, 48, 48), kit, 2.71, objects=objects, table=table,
                                           relief=relief) if abs(c.v - 31) < 3 and c.score >= 0.7]
    assert at_hole and all(c.verdict == "flat" for c in at_hole)



def test_before_the_registration_the_table_between_packed_bars_of_the_heads_colour_waits_for_the_depth(kit):
    """Without depth on the colour's pixels (before the registration) colour decides alone; on a table of
    the heads' own colour it cannot tell the table between two packed bars, where the object mask bridges
    the gap, from a head (probe 1010 default #8: such a piece of gap in the parts area read as a screw in the
    first frames, and its connection to a bar was confirmed before the registration was done). There a
    candidate that the table's colour explains waits for the depth; on a grey table nothing changes, and a
    head on a bar, whose colour the table does not explain, is found at once."""
    from vision.screws import heads_of_the_tables_colour
    yy, xx = np.mgrid[0:40, 0:40]
    objects = (xx >= 8) & (xx <= 30) & (yy >= 2) & (yy <= 37)
    bars = objects & ((xx <= 16) | (xx >= 20))
    bridge = objects & ~bars & (yy >= 14) & (yy <= 22)       # the closing bridges the gap here
    near = (xx - 12) ** 2 + (yy - 30) ** 2
    for table, verdict in (((67, 97, 162), "unconfirmed"), ((188, 196, 204), "screw")):
        rgb = np.empty((40, 40, 3), np.uint8)
        rgb[:] = table
        rgb[bars] = kit.bars[0].colour
        rgb[near <= 2.7 ** 2] = kit.screw.colour
        rgb[near <= 1.4 ** 2] = kit.screw.dot_colour
        assert heads_of_the_tables_colour(kit, table) == (verdict == "unconfirmed")
        cands = screw_candidates(rgb, (0, 0, 40, 40), kit, 2.71, objects=bars | bridge | (near <= 2.7 ** 2),
                                 table=table)
        heads = [c for c in cands if c.verdict == "screw" and abs(c.u - 12) < 2.71 and abs(c.v - 30) < 2.71]
        gap = [c for c in cands if abs(c.u - 18) < 2 and abs(c.v - 18) < 3]
        assert heads, table
        if verdict == "unconfirmed":
            assert gap and all(c.verdict == "unconfirmed" for c in gap), gap
        else:
            assert all(c.verdict != "screw" for c in gap)
