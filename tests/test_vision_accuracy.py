"""Regressions of the random-assembly evaluation (issue 18), each on a small generated scene of the kind that
failed: colour/depth registration estimated wrongly (noise-free and noisy recordings alike), a table of the
screws' dot colour read as screws, a bar fitted as a longer kind through a neighbour's end."""
from __future__ import annotations

import numpy as np
import pytest

import grammars
from dsl.assembly import BAR, SCREW, load_kit
from vision import CameraPose, Intrinsics, NoiseModel, ScriptOptions
from vision.noise import apply_noise, shift_image
from vision.pipeline import Processor
from vision.register import MIN_RESPONSE, match_shift
from vision.render import Renderer
from vision.scene import script

SEQ = "1.0-0→0.0-0 1.0-0→0.1-0 1.1-0→0.1-1 1.1-0→0.2-2".split()
INTR = Intrinsics()


@pytest.fixture(scope="module")
def kit():
    return load_kit(grammars.path("kit.json"))


def _header():
    return {"intrinsics": INTR.to_json(), "width": INTR.width, "height": INTR.height}


def _still_frames(kit, *, camera=CameraPose(), table=(188, 196, 204), noise=NoiseModel.none(), shift=(0.0, 0.0),
                  frames=5, seed=3):
    """`frames` noisy frames of the first (still, hand-free) frame of a small scripted scene."""
    scene = script(SEQ, kit, camera, INTR, ScriptOptions(seed=seed, start_frames=2, approach_frames=1,
                                                         carry_frames=1, retract_frames=1, idle_frames=1))
    renderer = Renderer.make(INTR, camera, table)
    depth, rgb, ids = renderer.render(scene.frames[0], scene.objects, kit, scene.shoulder)
    rng = np.random.default_rng(seed)
    out = []
    for i in range(frames):
        d, c = apply_noise(depth, rgb, i, INTR.fx, noise, rng)
        out.append((d, shift_image(c, *shift)))
    return scene, out


@pytest.mark.parametrize("noise, shift", [(NoiseModel.none(), (0.0, 0.0)), (NoiseModel(), (0.0, 0.0)),
                                          (NoiseModel(), (5.0, -3.0)), (NoiseModel.kinect_v1(), (-8.0, 4.0))])
def test_registration_is_estimated_from_the_parts(kit, noise, shift):
    """The shift measured is the one applied, to a fraction of a pixel, with and without noise (phase
    correlation of whole frames gave 5–10 px on recordings that needed none)."""
    _, frames = _still_frames(kit, camera=CameraPose(1.0), noise=noise, shift=shift)
    proc = Processor(_header(), kit)
    for d, c in frames:
        proc.process(d, c)
    assert proc.registration.done
    assert proc.registration.shift == pytest.approx(shift, abs=0.6)


def test_no_shift_is_believed_when_the_depth_shows_no_part():
    """Depth evidence that is only noise (parts below the depth step of a far camera) correlates with
    nothing: the estimate is refused rather than taken from the noise."""
    rng = np.random.default_rng(0)
    colour = np.zeros((240, 320), np.float32)
    colour[40:50, 30:100] = 12.0
    colour[50:90, 60:68] = 12.0
    depth = np.clip(rng.standard_normal((240, 320)).astype(np.float32), 0, 6)
    assert match_shift(depth, colour).response < MIN_RESPONSE
    assert match_shift(colour / 2, np.roll(colour, 4, axis=1)).dx == pytest.approx(4.0, abs=0.3)


@pytest.mark.parametrize("noise, table", [(NoiseModel.none(), None), (NoiseModel.kinect_v1(), (216, 46, 227))])
def test_a_table_of_the_dot_colour_is_not_read_as_screws(kit, noise, table):
    """A table of the screws' dot colour (exactly, or the magenta of a failing random scene): as many screws
    as lie there, and bars."""
    camera = CameraPose(1.0)
    scene, frames = _still_frames(kit, camera=camera, table=table or tuple(kit.screw.dot_colour), noise=noise)
    proc = Processor(_header(), kit)
    for d, c in frames:
        view = proc.process(d, c)
    screws = [p for (o, _), p in zip(scene.objects, scene.frames[0].poses) if o.type == SCREW]
    bars = [p for (o, _), p in zip(scene.objects, scene.frames[0].poses) if o.type == BAR]
    assert len(view.screws) == len(screws)
    assert len(view.bars) == len(bars)


def test_object_pixels_lie_where_the_parts_are(kit):
    """The object mask is not moved by its clean-up (a 2 × 2 opening moved it a pixel right and down, off
    the colour's screws): it overlaps the parts' true pixels best where it is, not a pixel aside."""
    camera = CameraPose(1.0)
    scene = script(SEQ, kit, camera, INTR, ScriptOptions(seed=3))
    depth, rgb, ids = Renderer.make(INTR, camera).render(scene.frames[0], scene.objects, kit, scene.shoulder)
    d, c = apply_noise(depth, rgb, 0, INTR.fx, NoiseModel.none(), np.random.default_rng(0))
    view = Processor(_header(), kit).process(d, c)
    found = view.segmentation.objects
    truth = (ids > 0) & (ids < 255)

    def overlap(dv, du):
        return int((np.roll(np.roll(found, dv, axis=0), du, axis=1) & truth).sum())

    here = overlap(0, 0)
    assert all(here > overlap(dv, du) for dv, du in ((1, 0), (-1, 0), (0, 1), (0, -1)))
