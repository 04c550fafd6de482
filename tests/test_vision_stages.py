"""Pipeline stages against the generator's ground truth: segmentation and clusters (IV.A), tracking (IV.B),
line fits, screws and connections (IV.C)."""
from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

import grammars
from dsl.assembly import BAR, SCREW, graph_from_symbols, load_kit, plan_layout
from vision import CameraPose, Intrinsics, NoiseModel, ScriptOptions
from vision.noise import apply_noise
from vision.pipeline import Processor
from vision.render import HAND_ID, Renderer
from vision.scene import script
from vision.segment import MIN_CLUSTER_PIXELS
from vision.structure import BarFit, infer_connections
from vision.track import Detection, Track, joint_bound, update_tracks

FIG8_1 = "1.0-0→0.0-0 1.0-0→0.1-0 1.1-0→0.0-1 1.2-0→0.1-1 1.1-0→0.2-0 1.2-0→0.2-1".split()
CAMERA = CameraPose()
INTR = Intrinsics()


@pytest.fixture(scope="module")
def kit():
    return load_kit(grammars.path("kit.json"))


@pytest.fixture(scope="module")
def scene(kit):
    return script(FIG8_1, kit, CAMERA, INTR, ScriptOptions(seed=4, start_frames=1, approach_frames=1,
                                                            carry_frames=2, retract_frames=1, idle_frames=2))


def _frame(scene, kit, i, seed=0):
    renderer = Renderer.make(INTR, CAMERA)
    depth, rgb, ids = renderer.render(scene.frames[i], scene.objects, kit, scene.shoulder)
    d, c = apply_noise(depth, rgb, i, INTR.fx, NoiseModel(), np.random.default_rng(seed))
    return d, c, ids


def _header():
    return {"intrinsics": INTR.to_json(), "width": INTR.width, "height": INTR.height}


def _to_table(proc: Processor, x: float, y: float, z: float) -> np.ndarray:
    """A world point in the pipeline's own 2-D table frame."""
    pc = (np.array([x, y, z]) - CAMERA.position) @ CAMERA.rotation
    return np.array([pc @ proc.table.e1, pc @ proc.table.e2])


def test_section_IV_A_segmentation_and_clusters_match_the_masks(scene, kit):
    proc = Processor(_header(), kit)
    last = len(scene.frames) - 1
    hand = next(i for i, f in enumerate(scene.frames) if f.hand is not None)
    for i in (0, hand, last):
        d, c, ids = _frame(scene, kit, i)
        view = proc.process(d, c)
        seg = view.segmentation
        carried = np.isin(ids, [k + 1 for k in scene.frames[i].carried])   # held above the table: the hand's
        truth = (ids > 0) & (ids != HAND_ID) & ~carried
        near_hand = cv2.dilate((ids == HAND_ID).astype(np.uint8), np.ones((25, 25), np.uint8)) > 0
        found = seg.objects & ~near_hand
        want = truth & ~near_hand
        # at 640×480 a screw head is ~30 pixels, so the outline is a large part of every object: demand a
        # good overlap, most of every object, and no false object pixel away from a true one
        iou = (found & want).sum() / (found | want).sum()
        assert iou > 0.65, (i, iou)   # the closing also fills the 3-pixel holes of the bars
        for k in np.unique(ids[want]):
            part = want & (ids == k)
            if part.sum() < MIN_CLUSTER_PIXELS:   # a sliver of a part beside the hand's margin
                continue
            assert (found & part).sum() / part.sum() > 0.6, (i, k)
        # height is averaged over 5 × 5 pixels before it is compared with the table's: outlines may grow by
        # up to 3 pixels, never more
        close = cv2.dilate(want.astype(np.uint8), np.ones((7, 7), np.uint8)) > 0
        assert not (found & ~close).any()
        if i == hand:
            assert seg.occluder[ids == HAND_ID].mean() > 0.95
        away = truth & ~np.isin(ids, np.unique(ids[truth & near_hand]))   # parts wholly clear of the hand
        groups = cv2.connectedComponents(cv2.dilate(away.astype(np.uint8), np.ones((3, 3), np.uint8)))[0] - 1
        assert sum(not c.occluded for c in seg.clusters) == groups
        clear = {int(seg.labels[v, u]) for v, u in zip(*np.nonzero(away & seg.objects))}
        assert clear <= {c.label for c in seg.clusters if not c.occluded}
    assert proc.planes.fits == 1


def test_section_IV_C_line_fits_and_screws_match_the_poses(scene, kit):
    proc = Processor(_header(), kit)
    last = len(scene.frames) - 1
    d, c, _ = _frame(scene, kit, last)
    view = proc.process(d, c)
    poses = scene.frames[last].poses
    bars = [(o, p) for (o, _), p in zip(scene.objects, poses) if o.type == BAR]
    screws = [(o, p) for (o, _), p in zip(scene.objects, poses) if o.type == SCREW]
    fits = [f for _, f in view.bars]
    assert len(fits) == len(bars)
    for o, p in bars:
        centre = _to_table(proc, p.x, p.y, p.z + 0.006)
        tip = _to_table(proc, p.x + math.cos(p.theta), p.y + math.sin(p.theta), p.z + 0.006)
        axis = (tip - centre) / np.linalg.norm(tip - centre)
        best = min(fits, key=lambda f: np.linalg.norm(np.array(f.centre) - centre))
        assert np.linalg.norm(np.array(best.centre) - centre) < 0.004   # two pixels at 1 m
        assert abs(float(np.dot(best.direction, axis))) > math.cos(math.radians(2.0))
        assert best.kind == "bar3" and best.length == pytest.approx(0.11, abs=0.006)
    found = [np.array(p) for _, p in view.screws]
    assert len(found) == len(screws)
    for o, p in screws:
        want = _to_table(proc, p.x, p.y, p.z + 0.004)
        assert min(np.linalg.norm(f - want) for f in found) < 0.003


def test_section_IV_C_connection_inference_on_the_triangle(kit):
    g = graph_from_symbols(FIG8_1, kit)
    poses = plan_layout(g, kit)
    bars = sorted(o for o in poses if o.type == BAR)
    screws = sorted(o for o in poses if o.type == SCREW)
    fits = [BarFit((poses[b].x, poses[b].y), (math.cos(poses[b].theta), math.sin(poses[b].theta)), 0.11,
                   "bar3", 0) for b in bars]
    rng = np.random.default_rng(0)
    points = [(poses[s].x + rng.normal(0, 0.002), poses[s].y + rng.normal(0, 0.002)) for s in screws]
    found = infer_connections(points, fits, kit)
    want = {(c.screw.number, c.bar.number, c.target.point) for c in g.connections}
    assert found == want
    # every screw of the triangle joins two bars: the assignment gives one, the intersection test the other
    assert all(sum(1 for s, _, _ in found if s == i) == 2 for i in range(3))
    far = [(points[0][0] + 0.03, points[0][1])] + points[1:]
    assert not any(s == 0 for s, _, _ in infer_connections(far, fits, kit))


def test_section_IV_B_tracking_identical_screws_through_an_occlusion():
    def det(x, y):
        return Detection(SCREW, "screw", (x, y))

    tracks, ids, nxt = update_tracks((), [det(0.0, 0.0), det(0.05, 0.0), det(0.10, 0.0)], set(), 0)
    assert ids == [0, 1, 2]
    # the hand covers screw 0 and picks screw 1: only screw 2 is seen
    tracks, ids, nxt = update_tracks(tracks, [det(0.1002, 0.0)], {0}, nxt)
    assert ids == [2] and {t.id: t.state for t in tracks} == {0: "hidden", 1: "lost", 2: "visible"}
    # screw 1 is put down far away while screw 0 is still hidden: it is the picked-up one
    tracks, ids, nxt = update_tracks(tracks, [det(0.1, 0.2), det(0.1001, 0.0)], {0}, nxt)
    assert ids == [1, 2] and nxt == 3
    # the hand leaves: screw 0 is where it was
    tracks, ids, nxt = update_tracks(tracks, [det(0.0003, 0.0), det(0.1, 0.2), det(0.1, 0.0)], set(), nxt)
    assert ids == [0, 1, 2] and all(t.state == "visible" for t in tracks)


def test_a_hidden_track_takes_a_far_detection_only_when_no_track_in_view_can():
    def det(x, y):
        return Detection(SCREW, "screw", (x, y))

    tracks, _, nxt = update_tracks((), [det(0.0, 0.0), det(0.05, 0.0)], set(), 0)
    # screw 0 is under the hand; screw 1 is in view and picked up: a screw put down far away is screw 1
    tracks, ids, nxt = update_tracks(tracks, [], {0}, nxt)
    tracks, ids, nxt = update_tracks(tracks, [det(0.3, 0.3)], {0}, nxt)
    assert ids == [1]
    # with no lost track left, the hidden one is the part that was carried (any distance: it may be held;
    # a part joined to parts seen in place is bounded: test_a_joined_part_moves_only_about_its_joints)
    tracks, ids, nxt = update_tracks(tracks, [det(0.3, 0.3), det(-0.4, 0.2)], {0}, nxt)
    assert ids == [1, 0] and nxt == 2
    # a detection at a hidden track's place is that track, not a new one
    tracks, _, nxt = update_tracks((), [det(0.0, 0.0)], set(), 0)
    tracks, ids, nxt = update_tracks(tracks, [det(0.001, 0.0)], {0}, nxt)
    assert ids == [0] and nxt == 1


def test_a_joined_part_moves_only_about_its_joints():
    """With a bound (`Processor._joints`: a screw in the hole of a bar seen in place stays in that hole) a far
    detection goes to a hidden or missed track only where the bound lets that part be: elsewhere it is a new
    part."""
    def det(x, y):
        return Detection(SCREW, "screw", (x, y))

    def in_hole(track, d):
        return track.id != 0 or math.dist(d.position, (0.0, 0.0)) < 0.012

    tracks, _, nxt = update_tracks((), [det(0.0, 0.0)], set(), 0)
    tracks, ids, nxt = update_tracks(tracks, [det(-0.4, 0.2)], {0}, nxt, in_hole)
    assert ids == [1] and nxt == 2 and tracks[0].state == "hidden"
    # missed in view, not hidden: the same
    tracks, ids, nxt = update_tracks(tracks, [det(-0.4, 0.2), det(0.3, 0.3)], set(), nxt, in_hole)
    assert ids == [1, 2] and tracks[0].state == "lost"
    # where the bound lets it be (turned about its joint), far or near, it is that part
    tracks, ids, nxt = update_tracks(tracks, [det(-0.4, 0.2), det(0.3, 0.3), det(0.0, 0.011)], set(), nxt,
                                     in_hole)
    assert ids == [1, 2, 0]


def test_a_bar_on_a_screw_seen_in_place_turns_only_about_it():
    """`joint_bound` for a bar: held by a screw detected at its place, the bar may be turned about that screw
    (its hole over the screw, either end first) but not be anywhere else; with the screw missed, anywhere."""
    holes = {"bar3": (-0.045, 0.045, 0.0)}
    bar = Track(0, BAR, "bar3", (0.0, 0.0), (1.0, 0.0), 0.11)
    screw = Track(1, SCREW, "screw", (-0.045, 0.0))
    seen = [Detection(SCREW, "screw", (-0.0452, 0.0003))]
    bound = joint_bound((bar, screw), {(1, 0, 0)}, seen, holes, 0.012)
    a = math.radians(60)
    turned = (-0.045 + 0.045 * math.cos(a), 0.045 * math.sin(a))
    assert bound(bar, Detection(BAR, "bar3", turned, (math.cos(a), math.sin(a)), 0.11))
    assert bound(bar, Detection(BAR, "bar3", turned, (-math.cos(a), -math.sin(a)), 0.11))   # the other end first
    assert not bound(bar, Detection(BAR, "bar3", (0.3, 0.2), (1.0, 0.0), 0.11))
    assert bound(screw, Detection(SCREW, "screw", (0.3, 0.2)))          # the bar was not seen: the screw is free
    assert joint_bound((bar, screw), {(1, 0, 0)}, [], holes, 0.012) is None


def test_bars_crossing_at_their_centres_keep_their_identity():
    a = Detection(BAR, "bar3", (0.0, 0.0), (1.0, 0.0), 0.11)
    b = Detection(BAR, "bar3", (0.002, 0.0), (0.0, 1.0), 0.11)
    tracks, ids, nxt = update_tracks((), [a, b], set(), 0)
    tracks, ids, _ = update_tracks(tracks, [Detection(BAR, "bar3", (0.0, 0.001), (0.0, -1.0), 0.11),
                                            Detection(BAR, "bar3", (0.001, 0.0), (-1.0, 0.0), 0.11)], set(), nxt)
    assert ids == [1, 0]
    # directions keep their sign, so hole numbers stay put
    assert {t.id: t.direction for t in tracks}[0][0] > 0.99 and {t.id: t.direction for t in tracks}[1][1] > 0.99


def test_section_IV_B_tracks_follow_the_parts_through_the_demonstration(scene, kit):
    """Every tracked screw stays the same physical screw, although the hand passes over identical ones."""
    proc = Processor(_header(), kit)
    owner: dict[int, int] = {}
    for i in range(len(scene.frames)):
        d, c, _ = _frame(scene, kit, i, seed=i)
        proc.process(d, c)
        for t in proc.tracks:
            if t.state != "visible":
                continue
            gt = [(k, _to_table(proc, p.x, p.y, p.z)) for k, ((o, _), p) in
                  enumerate(zip(scene.objects, scene.frames[i].poses)) if o.type == t.type]
            k = min(gt, key=lambda g: np.linalg.norm(g[1] - np.array(t.position)))[0]
            assert owner.setdefault(t.id, k) == k, f"track {t.id} swapped at frame {i}"
    assert len(owner) == len(scene.objects)


def test_a_stack_of_parts_higher_than_a_hand_is_not_an_occluder():
    """Layers of bars joined by screws can rise above OCCLUDER_HEIGHT (six bars reach 4 cm); a small patch that
    high, inside the view, is the top of a stack, and the cluster under it stays in sight. A patch as large as a
    palm, or one reaching in from the border (an arm), is still a hand."""
    from vision.segment import OCCLUDER_HEIGHT, segment
    h, w = 120, 160
    height = np.zeros((h, w), np.float32)
    rng = np.random.default_rng(0)
    height += rng.normal(0, 0.0005, (h, w)).astype(np.float32)
    rgb = np.full((h, w, 3), (120, 120, 120), np.uint8)
    rgb[50:60, 40:100] = (200, 60, 40)                 # a bar on the table
    height[50:60, 40:100] = 0.012
    rgb[45:65, 55:75] = (200, 60, 40)
    height[45:65, 55:75] = 0.012
    height[48:62, 58:72] = OCCLUDER_HEIGHT + 0.006    # the stack's top: 196 px
    valid = np.ones((h, w), bool)
    seg = segment(height, valid, rgb, max_stack=400)
    assert not seg.occluder.any() and any(not c.occluded for c in seg.clusters)
    before = segment(height, valid, rgb)               # without the rule: the stack is a hand
    assert before.occluder.any() and all(c.occluded for c in before.clusters if c.area > 100)
    arm = height.copy()
    arm[0:20, 62:66] = OCCLUDER_HEIGHT + 0.05          # small, but reaching in from the border
    arm[48:62, 58:72] = 0.012
    assert segment(arm, valid, rgb, max_stack=400).occluder.any()
    palm = height.copy()
    palm[30:80, 20:120] = OCCLUDER_HEIGHT + 0.03       # larger than any part's footprint
    assert segment(palm, valid, rgb, max_stack=400).occluder.any()
