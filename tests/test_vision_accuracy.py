"""Regressions of the random-assembly evaluation (issue 18), each on a small generated scene of the kind that
failed: colour/depth registration estimated wrongly (noise-free and noisy recordings alike), a table of the
screws' dot colour read as screws, a bar fitted as a longer kind through a neighbour's end, a table lit into
saturation, a registration that waited until the parts were gathered."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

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
                  frames=5, seed=3, at=0):
    """`frames` noisy frames of one still, hand-free frame (`at`: the script's first by default) of a small
    scripted scene."""
    scene = script(SEQ, kit, camera, INTR, ScriptOptions(seed=seed, start_frames=2, approach_frames=1,
                                                         carry_frames=1, retract_frames=1, idle_frames=1))
    renderer = Renderer.make(INTR, camera, table)
    depth, rgb, ids = renderer.render(scene.frames[at], scene.objects, kit, scene.shoulder)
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


# --- issue 18, third pass: bars packed 3 mm apart, bars end to end, two fits of one bar -----------------------

def _bar_points(kit, centre, angle, kind="bar3", spacing=0.0025):
    """Table points on a grid of `spacing` m inside a bar's outline (what a cluster of its pixels gives)."""
    bar = kit.bar(kind)
    u = np.array([np.cos(angle), np.sin(angle)])
    n = np.array([-u[1], u[0]])
    ts = np.arange(-bar.length / 2, bar.length / 2 + 1e-9, spacing)
    vs = np.arange(-bar.width / 2 + spacing / 2, bar.width / 2, spacing)
    return np.array([np.asarray(centre) + t * u + v * n for t in ts for v in vs])


def _kinds(fits):
    return sorted(f.kind for f in fits)


def test_two_bars_end_to_end_stay_two_bars_when_one_is_known(kit):
    """Two bar3 on one line 4 mm apart have the extent of a bar5: the bar already tracked there keeps its
    kind and the rest of the line is a bar of its own (the fit made one five-hole bar of them)."""
    from vision.structure import BarFit, fit_bars
    spacing = 0.0025
    a = _bar_points(kit, (0.0, 0.0), 0.3)
    u = np.array([np.cos(0.3), np.sin(0.3)])
    b = _bar_points(kit, tuple(u * (kit.bar("bar3").length + 0.004)), 0.3)
    known = [BarFit((0.0, 0.0), tuple(u), kit.bar("bar3").length, "bar3", 0)]
    fits = fit_bars(np.vstack([a, b]), kit, np.random.default_rng(0), 1 / spacing ** 2, known)
    assert _kinds(fits) == ["bar3", "bar3"]
    centres = sorted(np.linalg.norm(f.centre) for f in fits)
    assert centres[0] < 0.004 and abs(centres[1] - (kit.bar("bar3").length + 0.004)) < 0.006


def test_a_new_bar_crossing_a_known_one_is_measured_on_its_own_points(kit):
    """A bar joined at its end hole to the middle of a known bar: the line runs on across the known bar, but
    the new bar's length (and kind) comes from its own points, not from the other bar's."""
    from vision.structure import BarFit, fit_bars
    spacing = 0.0025
    bar3 = kit.bar("bar3")
    base = _bar_points(kit, (0.0, 0.0), 0.0)
    # the new bar's end hole (0.045 from its centre) on the known bar's centre hole, at 60°
    u = np.array([np.cos(np.pi / 3), np.sin(np.pi / 3)])
    new = _bar_points(kit, tuple(u * 0.045), np.pi / 3)
    far = _bar_points(kit, tuple(-u * 0.075 + np.array([0.0, -0.03])), 0.0)   # a third bar further along
    known = [BarFit((0.0, 0.0), (1.0, 0.0), bar3.length, "bar3", 0),
             BarFit(tuple(-u * 0.075 + np.array([0.0, -0.03])), (1.0, 0.0), bar3.length, "bar3", 0)]
    fits = fit_bars(np.vstack([base, new, far]), kit, np.random.default_rng(1), 1 / spacing ** 2, known)
    assert _kinds(fits) == ["bar3", "bar3", "bar3"]
    mid = [f for f in fits if abs(f.direction[0]) < 0.9]
    assert len(mid) == 1 and np.linalg.norm(np.array(mid[0].centre) - u * 0.045) < 0.008


def test_one_bar_is_fitted_once(kit):
    """However the search splits a bar's points, one bar comes out (two fits of one bar were two tracks and
    an extra symbol)."""
    from vision.structure import fit_bars
    spacing = 0.0025
    for seed in range(8):
        pts = _bar_points(kit, (0.01, -0.02), 0.7 + seed * 0.3)
        fits = fit_bars(pts, kit, np.random.default_rng(seed), 1 / spacing ** 2)
        assert _kinds(fits) == ["bar3"]


SIX_BARS = ("1.0-0→0.0-2 1.0-0→0.1-0 1.1-0→0.0-0 1.2-0→0.0-1 1.2-0→0.2-2 1.3-0→0.1-1 1.3-0→0.3-0 1.4-0→0.3-2 "
            "1.5-0→0.3-1 1.5-0→0.4-0 1.4-0→0.5-2").split()


def _six_bars_packed(kit, camera, gap: float, table: tuple):
    """Six bars and their screws laid out `gap` metres apart, rendered once on a table of colour `table`:
    (scene, depth, colour) of its first frame."""
    scene = script(SIX_BARS, kit, camera, INTR, ScriptOptions(seed=0, parts_gap=gap, start_frames=1,
                                                              approach_frames=1, carry_frames=1, retract_frames=1,
                                                              idle_frames=1))
    depth, rgb, _ = Renderer.make(INTR, camera, table).render(scene.frames[0], scene.objects, kit, scene.shoulder)
    return scene, depth, rgb


def _six_bars_read_with_kinect_noise(kit, camera, gap: float, table: tuple, frames: int, seed: int):
    """`_six_bars_packed` read by the pipeline over `frames` frames of kinect-v1 noise: (scene, processor,
    view of the last frame)."""
    scene, depth, rgb = _six_bars_packed(kit, camera, gap, table)
    rng = np.random.default_rng(seed)
    proc = Processor(_header(), kit)
    for i in range(frames):
        d, c = apply_noise(depth, rgb, i, INTR.fx, NoiseModel.kinect_v1(), rng)
        view = proc.process(d, c)
    return scene, proc, view


def test_parts_packed_three_millimetres_apart_are_told_apart_without_noise(kit):
    """Six bars and six screws packed 3 mm apart on a table of nearly the bars' colour, without noise: the
    smoothed height and the closing bridged the 2-pixel gaps into one block (seven bars were fitted across
    it); each pixel's own depth shows the table there, so every bar and screw is found."""
    table = tuple(int(c) + d for c, d in zip(kit.bar(kit.default_bar).colour, (5, -14, 3)))
    scene, depth, rgb = _six_bars_packed(kit, CameraPose(0.9), 0.003, table)
    d, c = apply_noise(depth, rgb, 0, INTR.fx, NoiseModel.none(), np.random.default_rng(0))
    proc = Processor(_header(), kit)
    for _ in range(2):
        view = proc.process(d, c)
    bars = [o for o, _ in scene.objects if o.type == BAR]
    screws = [o for o, _ in scene.objects if o.type == SCREW]
    assert len(view.bars) == len(bars)
    assert len(view.screws) == len(screws)


def test_parts_packed_a_few_millimetres_apart_are_told_apart_under_kinect_noise(kit):
    """Six bars packed 4.8 mm apart on a green table with the kinect-v1 preset: the depth cannot see the
    gaps, but their pixels have the table's colour, which no part of the kit has; lines were fitted
    diagonally across the merged block (seven bars, one a bar5)."""
    scene, proc, view = _six_bars_read_with_kinect_noise(kit, CameraPose(0.94), 0.0048, (145, 209, 67), 4, 2)
    kinds = sorted(proc.tracks[[t.id for t in proc.tracks].index(b)].kind for b, _ in view.bars)
    assert kinds == ["bar3"] * sum(o.type == BAR for o, _ in scene.objects)


# --- issue 18, fourth pass: a table lit into saturation, parts spread while the registration is sought ----

@pytest.mark.parametrize("table", [(129, 206, 78), (153, 35, 217)])
def test_a_table_lit_into_saturation_gives_no_junk_bars(kit, table):
    """Strong light (gain 1.35, a 30 % gradient) drives one of the table's channels to 255 over most of the
    image: the clipped pixels have no noise, so the channel's spread fell to its floor, and the darker corner
    still below 255 became objects (9–17 bars fitted where 4–5 lay). The saturated samples are censored."""
    noise = replace(NoiseModel.kinect_v1(), lighting=0.35, lighting_gradient=0.3)
    scene = script(SEQ, kit, CameraPose(0.95), INTR, ScriptOptions(seed=3, start_frames=2, approach_frames=1,
                                                                  carry_frames=1, retract_frames=1,
                                                                  idle_frames=1))
    depth, rgb, _ = Renderer.make(INTR, CameraPose(0.95), table).render(scene.frames[0], scene.objects, kit,
                                                                       scene.shoulder)
    rng = np.random.default_rng(5)
    proc = Processor(_header(), kit)
    for frame in range(20, 25):          # the gain's peak (period 90 frames)
        d, c = apply_noise(depth, rgb, frame, INTR.fx, noise, rng)
        view = proc.process(d, c)
        assert len(view.bars) == sum(o.type == BAR for o, _ in scene.objects), frame


def test_registration_is_estimated_while_the_parts_are_spread_over_the_table(kit):
    """Half-way through an assembly (the assembly in the middle, the rest of the parts along the table's far
    edge and right side) one box around all the parts covered most of the image and was refused: the
    estimate waited until the parts were gathered, 20–40 frames into a recording, and every position found
    by colour jumped by a centimetre then. Each group of parts is a template of its own."""
    scene = script(SEQ, kit, CameraPose(1.3), INTR, ScriptOptions(seed=3, start_frames=2, approach_frames=1,
                                                                  carry_frames=1, retract_frames=1,
                                                                  idle_frames=1))
    half = [i for i, f in enumerate(scene.frames) if f.hand is None and 0 < len(f.connections) < len(SEQ)]
    _, frames = _still_frames(kit, camera=CameraPose(1.3), noise=NoiseModel.kinect_v1(), shift=(3.0, 2.0),
                              frames=4, at=half[0])
    proc = Processor(_header(), kit)
    for d, c in frames:
        proc.process(d, c)
    assert proc.registration.done
    assert proc.registration.shift == pytest.approx((3.0, 2.0), abs=0.6)


@pytest.mark.parametrize("seed", [3, 4])
def test_the_registration_is_refined_as_frames_add_up(kit, seed):
    """A far camera (1.5 m, kinect-v1): four frames' evidence left the shift up to 0.7 px off, which loses
    screw heads five pixels across; the estimate is made again as the average grows (21 frames here)."""
    _, frames = _still_frames(kit, camera=CameraPose(1.5), noise=NoiseModel.kinect_v1(), shift=(3.0, 2.0),
                              frames=21, seed=seed)
    proc = Processor(_header(), kit)
    for d, c in frames:
        proc.process(d, c)
    assert proc.registration.count == 21
    assert proc.registration.shift == pytest.approx((3.0, 2.0), abs=0.3)


@st.composite
def _grown_assembly(draw):
    """A connected assembly as (screw, bar, hole) triples in joining order, split into the ones confirmed
    before a frame and the ones confirmed together in it (shuffled)."""
    conns = [(0, 0, draw(st.integers(0, 2)))]
    for _ in range(draw(st.integers(1, 8))):
        s, b, _ = draw(st.sampled_from(conns))
        if draw(st.booleans()):          # a new screw into a part's bar, or a new bar onto a part's screw
            conns.append((max(c[0] for c in conns) + 1, b, draw(st.integers(0, 2))))
        else:
            conns.append((s, max(c[1] for c in conns) + 1, draw(st.integers(0, 2))))
    # track numbers come from the first sight of each part (the parts area), not from the joining order
    screws = draw(st.permutations(range(max(c[0] for c in conns) + 1)))
    bars = draw(st.permutations(range(max(c[1] for c in conns) + 1)))
    conns = [(screws[s], bars[b], r) for s, b, r in conns]
    cut = draw(st.integers(0, len(conns) - 2))
    late = draw(st.permutations(conns[cut:]))
    return set(conns[:cut]), list(late)


@given(_grown_assembly())
@settings(max_examples=200, deadline=None)
def test_connections_confirmed_together_are_emitted_as_the_assembly_can_grow(case):
    """Several connections confirmed in one frame (seen late together): each emitted one joins a part already
    in the assembly, whatever order they were found in (they were emitted by track number, and a part that
    joined later could be numbered first)."""
    stable, late = case
    proc = Processor.__new__(Processor)
    proc.stable = stable
    bars = sorted({b for _, b, _ in late})
    for arrived in ({}, {b: -b for b in bars}):      # whenever the bars came to their places
        proc.arrived = arrived
        order = proc._joining_order(late)
        assert sorted(order) == sorted(late)
        used = {("s", s) for s, _, _ in stable} | {("b", b) for _, b, _ in stable}
        for k, (s, b, _) in enumerate(order):
            assert k == 0 and not stable or ("s", s) in used or ("b", b) in used
            used |= {("s", s), ("b", b)}
        assert proc._joining_order(list(reversed(late))) == order

# --- issue 18, fourth pass: screws in bars at a distance, a bar joined over a known one ------------------------

def _pieces_setting(kit, height: float, table):
    """What a test of `Processor._pieces` paints its pieces into: a processor that has seen the assembled scene
    (noise-free depth) at `height` m on a plain table of colour `table`, that frame's segmentation, an image of
    the bare table and the bar's colour (uint8)."""
    _, depth, rgb = _assembled(kit, CameraPose(height), table)
    depth, _ = apply_noise(depth, rgb, 0, INTR.fx, NoiseModel.none(), np.random.default_rng(0))
    proc = Processor(_header(), kit)
    rgb = np.full((INTR.height, INTR.width, 3), table, np.uint8)
    seg = proc.process(depth, rgb).segmentation
    return proc, seg, rgb, np.array(kit.bar("bar3").colour, np.uint8)


def _assembled(kit, camera, table=(188, 196, 204)):
    """(scene, depth, colour) of the last, hand-free frame of the small scene `SEQ`: every screw in its bars."""
    scene = script(SEQ, kit, camera, INTR, ScriptOptions(seed=5, start_frames=1, approach_frames=1,
                                                         carry_frames=1, retract_frames=1, idle_frames=2))
    last = scene.frames[-1]
    assert last.hand is None
    depth, rgb, _ = Renderer.make(INTR, camera, table).render(last, scene.objects, kit, scene.shoulder)
    return scene, depth, rgb


@pytest.mark.parametrize("height, shift", [(1.45, (0.5, 0.5)), (1.5, (0.0, 0.5)), (1.0, (0.5, 0.0))])
def test_screws_in_bars_are_found_when_their_heads_blend_into_the_bar(kit, height, shift):
    """At 1.45–1.5 m a head is 4 pixels across; a colour image resampled by half a pixel (as the estimated
    registration does) blends its edge pixels with the bar's, and a test of each pixel's colour found half
    the head and no screw. The screw share of each pixel, summed over the head's area, finds every screw in
    its bars, and only those."""
    from vision.screws import find_screws_by_colour
    camera = CameraPose(height)
    scene, depth, rgb = _assembled(kit, camera)
    rng = np.random.default_rng(4)
    d, c = apply_noise(depth, rgb, 0, INTR.fx, replace(NoiseModel.kinect_v1(), lighting=0.3), rng)
    c = shift_image(c, *shift)
    proc = Processor(_header(), kit)
    view = proc.process(d, c)
    radius = INTR.fx * kit.screw.head_diameter / 2 / proc.table.plane.offset
    found = []
    for cl in view.segmentation.clusters:
        ground = view.segmentation.stats.colour(0.0, 0.0)
        found += find_screws_by_colour(c, cl.bbox, kit, radius, objects=view.segmentation.objects, table=ground)
    poses = [p for (o, _), p in zip(scene.objects, scene.frames[-1].poses) if o.type == SCREW]
    truth = camera.project(INTR, np.array([[p.x, p.y, p.z + kit.screw.head_height] for p in poses]))[:, :2]
    truth += np.array(shift)          # where the colour shows the heads
    assert len(found) == len(poses)
    for u, v, _ in found:
        assert np.min(np.linalg.norm(truth - np.array([u, v]), axis=1)) < 1.0


def test_a_bar_laid_over_a_known_one_reaches_across_it(kit):
    """A bar joined at its end hole over the middle of a known bar: its points over the known bar are that
    bar's, so its own points stop at the known bar's edge, 10 mm short. The bar is then the kind's length
    from its free end, not centred on what was measured (5.5 mm off: its centre hole missed the screw
    there once the registration error added to it)."""
    from vision.structure import BarFit, fit_bars
    spacing = 0.0025
    bar3 = kit.bar("bar3")
    base = _bar_points(kit, (0.0, 0.0), 0.0)
    for angle in (np.pi / 2, np.pi / 3, 2.2):
        u = np.array([np.cos(angle), np.sin(angle)])
        new = _bar_points(kit, tuple(u * 0.045), angle)
        known = [BarFit((0.0, 0.0), (1.0, 0.0), bar3.length, "bar3", 0)]
        fits = fit_bars(np.vstack([base, new]), kit, np.random.default_rng(0), 1 / spacing ** 2, known)
        mid = [f for f in fits if abs(f.direction[0]) < 0.9]
        assert len(mid) == 1 and mid[0].kind == "bar3"
        assert np.linalg.norm(np.array(mid[0].centre) - u * 0.045) < 0.0015
        assert mid[0].length == pytest.approx(bar3.length)


@pytest.mark.parametrize("table", [(224, 223, 191), (186, 38, 127), (188, 96, 137)])
def test_a_table_read_as_objects_shows_no_screws(kit, table):
    """A lit table corner read as objects (the segmentation's failure, seen on three random scenes): a table
    whose colour lies between the bars' and a screw's has a screw share of about a half everywhere, one of
    the dot's colour a share of 1. Table-coloured pixels are table and a screw needs a pure screw pixel, so
    only the real screws are found, even with every pixel an object."""
    from vision.screws import find_screws_by_colour
    camera = CameraPose(1.1)
    scene, depth, rgb = _assembled(kit, camera, table)
    d, c = apply_noise(depth, rgb, 0, INTR.fx, replace(NoiseModel.kinect_v1(), lighting_gradient=0.3),
                       np.random.default_rng(1))
    radius = INTR.fx * kit.screw.head_diameter / 2 / camera.height
    everything = np.ones(c.shape[:2], bool)
    found = find_screws_by_colour(c, (0, 0, INTR.width, INTR.height), kit, radius, objects=everything,
                                  table=table)
    assert len(found) == sum(o.type == SCREW for o, _ in scene.objects)


@pytest.mark.parametrize("noise", [NoiseModel.none(), NoiseModel.kinect_v1()])
def test_screws_in_bars_on_a_table_of_the_heads_colour_are_found(kit, noise):
    """A dark blue table of the heads' own chromaticity (a failing random scene): a head on a bar is a patch of
    the table's colour the size of one head, not table, so the screws in the bars are found; the lit-corner
    rule (large patches of the table's colour are table) leaves it alone."""
    from vision.screws import find_screws_by_colour
    camera = CameraPose(1.14)
    table = (44, 66, 118)
    scene, depth, rgb = _assembled(kit, camera, table)
    d, c = apply_noise(depth, rgb, 0, INTR.fx, noise, np.random.default_rng(2))
    view = Processor(_header(), kit).process(d, c)
    radius = INTR.fx * kit.screw.head_diameter / 2 / camera.height
    found = []
    for cl in view.segmentation.clusters:
        found += find_screws_by_colour(c, cl.bbox, kit, radius, objects=view.segmentation.objects, table=table)
    assert len(found) == sum(o.type == SCREW for o, _ in scene.objects)


def test_the_gaps_between_packed_bars_on_a_table_of_nearly_the_heads_colour_are_not_screws(kit):
    """Bars packed 6 mm apart on a blue table 0.04 in chromaticity from the heads (a failing random scene):
    the gaps and the bars' holes are objects by the smoothed height and show the table, so their screw share
    is high; pieces of gap and a hole filled 0.6 of a head's disk and were read as screws. A head fills
    0.8 and more."""
    scene, _, view = _six_bars_read_with_kinect_noise(kit, CameraPose(1.19), 0.0061, (100, 123, 223), 3, 3)
    assert len(view.screws) == sum(o.type == SCREW for o, _ in scene.objects)


# --- issue 18, fifth pass: screws told from a table of nearly their colour by the head's height ----------------

def test_loose_screws_packed_on_a_table_of_nearly_the_heads_colour_are_found(kit):
    """Screws in a row 3.5 mm apart on a dark blue table 0.04 in chromaticity from the heads (a failing random
    scene): the heads and the table between them joined into one patch of the table's colour, cleared as
    table, and no loose screw was ever found; a joined screw whose place the hand hid was then matched to
    the first of them seen, and its identity was lost. Once the registration puts the colour on the depth, a
    head explained only by the table's colour is a screw when it rises above the ring around it."""
    scene, proc, view = _six_bars_read_with_kinect_noise(kit, CameraPose(0.97), 0.0035, (43, 56, 118), 7, 1)
    assert proc.registration.done
    assert sum(t.type == SCREW for t in proc.tracks) == sum(o.type == SCREW for o, _ in scene.objects)


def test_a_bars_hole_showing_a_table_of_nearly_the_heads_colour_is_no_screw(kit):
    """Bars packed 6.7 mm apart on a light blue table near the heads' colour, the colour half a pixel off the
    depth (a failing random scene: one false screw in an end hole, 7 symbols for 6): inside a bar a hole
    showing the table reads as a head's colour, and blends of it with the bar as screw. A hole lies below the
    bar around it, a head above: the holes are not screws (19 screws were tracked), the loose screws are."""
    from vision.noise import shift_image
    scene, depth, rgb = _six_bars_packed(kit, CameraPose(1.18), 0.0067, (86, 134, 203))
    rng = np.random.default_rng(1)
    proc = Processor(_header(), kit)
    for i in range(7):
        d, c = apply_noise(depth, rgb, i, INTR.fx, NoiseModel.kinect_v1(), rng)
        proc.process(d, shift_image(c, 0.5, 0.5))
    assert proc.registration.done
    assert sum(t.type == SCREW for t in proc.tracks) == sum(o.type == SCREW for o, _ in scene.objects)


def test_a_head_rises_above_its_ring_and_a_hole_lies_below_it():
    """`head_rise` on an exact height map: a head on a bar rises by the head's height above the bar, a hole
    in a bar (the table seen through it) lies a bar's thickness below, and a pixel without depth is no
    evidence either way."""
    from vision.screws import Relief, head_rise
    yy, xx = np.mgrid[0:41, 0:41]
    near = (xx - 20) ** 2 + (yy - 20) ** 2
    bar = np.where(np.abs(yy - 20) <= 6, 0.006, 0.0).astype(np.float32)
    head = np.where(near <= 16, 0.010, bar).astype(np.float32)
    hole = np.where(near <= 4, 0.0, bar).astype(np.float32)
    ok = np.ones(bar.shape, bool)
    assert head_rise(Relief(head, ok), 20.0, 20.0, 4.0) > 0.003
    assert head_rise(Relief(hole, ok), 20.0, 20.0, 2.0) < -0.005
    assert head_rise(Relief(head, np.zeros(bar.shape, bool)), 20.0, 20.0, 4.0) is None


# --- issue 18, fifth pass: packed parts parted by the table between them, a bar laid end hole on end hole ----

def test_six_bars_packed_as_a_square_are_fitted_along_their_length(kit):
    """Six bar3 side by side 3.3 mm apart make a block as wide as it is long, merged into one cluster by the
    smoothed height; its diagonal holds more points than any bar, so bars were fitted across the block (and
    the row of loose screws 3.3 mm apart was fitted as a bar). The table seen between the parts (one or two
    pixels of its colour) parts them, and a bar's outline must not be the heads of screws."""
    scene, proc, view = _six_bars_read_with_kinect_noise(kit, CameraPose(1.06), 0.0033, (39, 34, 89), 3, 1)
    poses = [p for (o, _), p in zip(scene.objects, scene.frames[0].poses) if o.type == BAR]
    assert len(view.bars) == len(poses)
    half = kit.bar("bar3").length / 2
    top = kit.bar("bar3").thickness
    truth = [CameraPose(1.06).project(INTR, np.array([[p.x + s * half * np.cos(p.theta),
                                                       p.y + s * half * np.sin(p.theta), p.z + top]
                                                      for s in (-1, 1)]))[:, :2] for p in poses]
    for _, bar in view.bars:
        c, u = np.array(bar.centre), np.array(bar.direction)
        ends = proc.table.to_pixel(np.array([c - half * u, c + half * u]), top, proc.fx, proc.fy, proc.cx, proc.cy)
        near = min(truth, key=lambda t: np.linalg.norm(t.mean(axis=0) - ends.mean(axis=0)))
        assert np.linalg.norm(near.mean(axis=0) - ends.mean(axis=0)) < 5.0       # pixels: 1 cm at 1.06 m
        a, b = near[1] - near[0], ends[1] - ends[0]
        assert abs(a @ b) / np.linalg.norm(a) / np.linalg.norm(b) > np.cos(np.radians(5))


def _grid_points(kit, centre, angle, pitch: float, phase: tuple[float, float], kind="bar3"):
    """Table points of a camera's pixel grid (`pitch` m, offset by `phase`) inside a bar's outline: unlike
    `_bar_points` the grid does not follow the bar, so stretches along it hold whole and partial pixel rows."""
    bar = kit.bar(kind)
    u = np.array([np.cos(angle), np.sin(angle)])
    n = np.array([-u[1], u[0]])
    r = bar.length / 2 + pitch
    xs = np.arange(-r, r, pitch) + centre[0] + phase[0]
    ys = np.arange(-r, r, pitch) + centre[1] + phase[1]
    g = np.stack(np.meshgrid(xs, ys), -1).reshape(-1, 2)
    rel = g - np.asarray(centre)
    inside = (np.abs(rel @ u) <= bar.length / 2) & (np.abs(rel @ n) <= bar.width / 2)
    return g[inside]


def test_a_bar_laid_end_hole_on_a_known_bars_end_hole_is_centred(kit):
    """A bar laid with its end hole on a known bar's end hole, seen at 1.39 m (a pixel is 2.65 mm, so a 5 mm
    stretch along the bar holds one or two pixel rows). Beside the step up onto the known bar the depth is
    noisy (the matching window straddles it) and the stretch there keeps half its points where they belong;
    the known bar's outline, as tracked (1.3 mm and 1.2 degrees off), takes the first row. The stretch
    between was too thin to count, the bar's own extent stopped short of the known bar, and it was centred
    on what was measured: 10-15 mm off along its axis, so its connection was never seen."""
    from vision.structure import BarFit, fit_bars
    bar3 = kit.bar("bar3")
    pitch = 0.00265
    centre = np.array([-0.047, 0.0445])
    known = [BarFit((0.0, 0.0013), (-0.99978, -0.0208), bar3.length, "bar3", 0)]
    for i in range(0, 8, 2):
        for j in range(0, 8, 2):
            phase = (pitch * i / 8, pitch * j / 8)
            new = _grid_points(kit, tuple(centre), -np.pi / 2, pitch, phase)
            step = (new[:, 1] > 0.0085) & (new[:, 1] < 0.0145) & (np.arange(len(new)) % 2 == 0)
            pts = np.vstack([_grid_points(kit, (0.0, 0.0), 0.0, pitch, phase), new[~step]])
            fits = fit_bars(pts, kit, np.random.default_rng(i * 8 + j), 1 / pitch ** 2, known)
            found = [f for f in fits if abs(f.direction[0]) < 0.9]
            assert len(found) == 1 and found[0].kind == "bar3"
            assert np.linalg.norm(np.array(found[0].centre) - centre) < 0.006, phase


@pytest.mark.parametrize("table", [(59, 146, 201), (128, 128, 128), (39, 34, 89)])
def test_screw_heads_are_never_read_as_the_table_between_parts(kit, table):
    """Where the table's colour is close to the heads' (a light blue table) or a mixture of the bars' and
    the heads' (grey), a head on a bar read as the table seen between parts: a bar crossing a known one at a
    screw was cut there, its run stopped at the screw, and the bar was not fitted (its last connection
    missed). No head pixel is a gap, and on a dark table (where heads and gaps differ) the gaps are read."""
    from vision.pieces import table_gaps
    camera = CameraPose(1.05)
    scene = script(SEQ, kit, camera, INTR, ScriptOptions(seed=5, start_frames=1, approach_frames=1,
                                                         carry_frames=1, retract_frames=1, idle_frames=2))
    depth, rgb, ids = Renderer.make(INTR, camera, table).render(scene.frames[-1], scene.objects, kit,
                                                               scene.shoulder)
    d, c = apply_noise(depth, rgb, 0, INTR.fx, NoiseModel.kinect_v1(), np.random.default_rng(3))
    view = Processor(_header(), kit).process(d, c)
    heads = np.isin(ids, [i + 1 for i, (o, _) in enumerate(scene.objects) if o.type == SCREW])
    read = False
    for cl in view.segmentation.clusters:
        vv, uu = np.nonzero(view.segmentation.labels == cl.label)
        colours = view.segmentation.stats.colours(uu / INTR.width - 0.5, vv / INTR.height - 0.5)
        gaps = table_gaps(c[vv, uu], colours, view.segmentation.stats.sigma, kit.bar("bar3").colour,
                          kit.screw.colour)
        if gaps is not None:
            read = read or bool(gaps.any())
            assert not (gaps & heads[vv, uu]).any()
    assert read == (table == (39, 34, 89))


def test_a_connection_is_confirmed_by_the_frames_it_was_seen_in(kit):
    """A screw read once between packed bars while the hand passed (5151 #98) was lost in the next frame, and
    a part out of sight keeps its connections, so the junk connection counted that frame too and was
    confirmed: a symbol between two parts-area bars, and every number after it shifted. Frames a connection is
    only carried over in neither confirm nor break its streak."""
    from vision.pipeline import PipelineOptions
    p = Processor.__new__(Processor)
    p.options, p.stable, p.streak_in, p.streak_out, p.events, p.frames = PipelineOptions(), set(), {}, {}, [], 0
    p.arrived, p.since = {}, {}
    junk, real = (10, 1, 0), (6, 9, 2)
    assert p._debounce({junk, real}, {junk, real}) == []
    assert p._debounce({junk, real}, {real}) == ["1.6-0→0.9-2"]      # the junk screw lost, carried over
    assert p._debounce({junk}, set()) == []
    assert p._debounce({junk}, {junk}) == ["1.10-0→0.1-0"]            # seen a second time: confirmed


def test_a_bars_hole_does_not_cut_it_in_two(kit):
    """A bar's holes show the table too, and at 1.5 m the bar beside a hole is a pixel or two, blended: the
    hole's pixels read as a gap cut a bar in two halves too short to be a bar (9317 #19: a bar laid on a
    screw was not seen, one symbol missed). Pieces that together are no wider than a bar are one bar's: a hole
    as wide as the bar leaves it one piece (without the hole), the table seen along two bars parts them."""
    from vision.segment import Cluster
    table = (92, 92, 40)
    proc, seg, rgb, bar = _pieces_setting(kit, 1.47, table)
    y0, x0 = 200, 300
    img = rgb.copy()
    img[y0:y0 + 40, x0:x0 + 6] = bar                     # a bar 40 px long, 6 px wide (15 mm at 1.47 m)
    img[y0 + 18:y0 + 21, x0:x0 + 6] = table              # a hole read as wide as the bar
    img[y0:y0 + 40, x0 + 20:x0 + 26] = bar               # two bars with one pixel of table between them
    img[y0:y0 + 40, x0 + 27:x0 + 33] = bar
    box = np.zeros((40, 33), bool)
    box[:, :6] = box[:, 20:] = True
    vv, uu = np.nonzero(box)
    vv, uu = vv + y0, uu + x0
    cluster = Cluster(1, (x0, y0, 33, 40), len(vv), False)
    sizes = sorted(len(p) for p in proc._pieces(cluster, seg, img, vv, uu))
    assert sizes == [6 * 40 - 3 * 6, 6 * 40, 6 * 40]


@pytest.mark.parametrize("corner", [False, True])
def test_a_bars_end_cut_off_at_its_end_hole_is_joined_again(kit, corner):
    """4848 kinect-v1 #51 (1.29 m): the last bar's end beyond its end hole was a piece of its own (22 px), its
    own bar joined at its other end to two more (one piece of three bars). The end is never half a bar's
    square (the kit's end beyond the hole is 7 mm of the bar's 15), and the piece of three bars has no axis
    of this bar, so the end was dropped, and the bar, measured from there, was completed 11 mm into the joint
    at its other end: a symbol missed. The end carries on the strip of its piece's pixels next to it; it may
    touch it only at a corner, with no gap pixel between (4-connectivity parts them there)."""
    from vision.segment import Cluster
    table = (49, 111, 88)
    proc, seg, rgb, bar = _pieces_setting(kit, 1.29, table)
    y0, x0 = 200, 300
    box = np.zeros((46, 46), bool)
    box[40:46, 0:40] = True                  # a bar along u, 6 px wide (15 mm at 1.29 m), its end hole at u 40
    box[0:40, 0:6] = True                    # a second bar joined at its other end (at u = 0)
    box[40:46, 42:45] = True                 # its end beyond the hole: 3 x 6 px
    img = rgb.copy()
    img[y0:y0 + 46, x0:x0 + 46][box] = bar
    if corner:                               # the end touches the bar only at a corner; a gap pixel elsewhere
        box[40:46, 40:42] = False
        box[40:45, 40] = True
        box[45, 41] = True
        box[44, 41] = False
        box[41:46, 42] = False
        box[45, 42] = True
        img[y0 + 20, x0 + 3] = table         # one pixel of the second bar's middle hole
    else:                                    # the hole shows the table across the bar
        box[40:46, 40:42] = True
        img[y0 + 40:y0 + 46, x0 + 40:x0 + 42] = table
    vv, uu = np.nonzero(box)
    vv, uu = vv + y0, uu + x0
    cluster = Cluster(1, (x0, y0, 46, 46), len(vv), False)
    pieces = proc._pieces(cluster, seg, img, vv, uu)
    end = {(v, u) for v in range(y0 + 40, y0 + 46) for u in range(x0 + 43, x0 + 45)}
    holding = [p for p in pieces if end & set(zip(vv[p].tolist(), uu[p].tolist()))]
    assert len(holding) == 1 and len(holding[0]) > 200, sorted(len(p) for p in pieces)


# --- issue 18, sixth pass: a head of the table's colour at a bar's end, a screw held by a bar in place ------------

@pytest.mark.xfail(strict=True, reason="open (issue 18): the faint-head rule (HEAD_FAINT) that found these heads "
                   "took a false screw on fresh held-out assemblies (2468 default #52 at 1.59 m; measured on the "
                   "head's own pixels, 7919 kinect-v1 #091 at 1.47 m) and was withdrawn; docs/benchmarks.md, "
                   "'Held-out measurement of the ninth and tenth passes'")
@pytest.mark.parametrize("height", [1.53, 1.6])
def test_a_head_of_the_tables_colour_in_a_bars_end_hole_far_away_is_found(kit, height):
    """A head of nearly the table's colour (a blue table, a failing random scene at 1.53 m) in a lone bar's end
    hole reaches the bar's edge: its edge pixels read as a blend of bar and table, it filled 0.6-0.7 of its
    disk and was too faint to be a screw, even without noise (3 of these 8 placements). It rises above the bar
    around it: once the colour is on the depth, that rise and the colours without the table's make it one."""
    seq = ["1.0-0→0.0-0", "1.0-0→0.1-0"]
    camera = CameraPose(height)
    for seed in range(4):
        scene = script(seq, kit, camera, INTR, ScriptOptions(seed=seed, start_frames=1, approach_frames=1,
                                                             carry_frames=1, retract_frames=1, idle_frames=2))
        placed = next(f for f in scene.frames if f.hand is None and f.connections == (seq[0],))
        depth, rgb, _ = Renderer.make(INTR, camera, (34, 103, 209)).render(placed, scene.objects, kit,
                                                                         scene.shoulder)
        proc = Processor(_header(), kit)
        rng = np.random.default_rng(seed)
        for i in range(7):
            proc.process(*apply_noise(depth, rgb, i, INTR.fx, NoiseModel.none(), rng))
        assert proc.registration.done
        assert [t.state for t in proc.tracks if t.type == SCREW] == ["visible"], seed
