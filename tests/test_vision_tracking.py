"""Parts followed over frames (issue 18, eighth pass): the tracker (`vision.track`) and the `Processor`'s
rules that carry what was seen from frame to frame, on synthetic detections and rendered scenes."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import grammars
from dsl.assembly import BAR, SCREW, load_kit
from recording_edits import paint_in, paint_out
from seed_fig8 import FAST_SCRIPT
from vision import (CameraPose, Intrinsics, NoiseModel, ScriptOptions, open_recording,
                    symbols_from_recording, synthesize)
from vision.noise import apply_noise
from vision.pipeline import Processor
from vision.render import Renderer
from vision.scene import script
from vision.track import Detection, Track, joint_bound, update_tracks

HOLES = {"bar3": (-0.045, 0.045, 0.0)}


@pytest.fixture(scope="module")
def kit():
    return load_kit(grammars.path("kit.json"))


def test_a_joined_bar_fitted_off_its_screw_near_its_place_keeps_its_pose():
    """Seed 4848 #90 (1.21 m, a table of nearly the bars' colour): the first bar, only partly segmented, was
    fitted 25 mm along its axis once the cluster changed; near its place, so the track took the fit, and its
    confirmed connection to the screw seen in its hole was withdrawn. A bar on a screw seen in place has that
    hole over the screw: a fit that breaks the joint is a misfit, and the track keeps its pose. A fit that
    keeps it (the bar turned about the screw) is taken."""
    bar = Track(0, BAR, "bar3", (0.0, 0.0), (1.0, 0.0), 0.11)
    screw = Track(1, SCREW, "screw", (-0.045, 0.0))
    seen_screw = Detection(SCREW, "screw", (-0.0451, 0.0002))
    slid = Detection(BAR, "bar3", (0.02, 0.0), (1.0, 0.0), 0.11)
    dets = [seen_screw, slid]
    bound = joint_bound((bar, screw), {(1, 0, 0)}, dets, HOLES, 0.012)
    tracks, ids, nxt = update_tracks((bar, screw), dets, set(), 2, bound)
    assert ids == [1, 0] and nxt == 2
    kept = {t.id: t for t in tracks}[0]
    assert kept.position == bar.position and kept.direction == bar.direction and kept.state == "visible"
    # turned by 10 degrees about the screw: its hole stays over it, so the fit is taken
    a = np.radians(10.0)
    turned = Detection(BAR, "bar3", (-0.045 + 0.045 * np.cos(a), 0.045 * np.sin(a)), (np.cos(a), np.sin(a)), 0.11)
    bound = joint_bound((bar, screw), {(1, 0, 0)}, [seen_screw, turned], HOLES, 0.012)
    tracks, ids, _ = update_tracks((bar, screw), [seen_screw, turned], set(), 2, bound)
    assert ids == [1, 0]
    assert np.hypot(*np.subtract({t.id: t for t in tracks}[0].position, turned.position)) < 1e-9
    # without a bound (nothing confirmed) a near fit is the part, as before
    tracks, _, _ = update_tracks((bar, screw), dets, set(), 2)
    assert {t.id: t for t in tracks}[0].position == slid.position


def test_a_row_of_loose_screws_one_of_them_missed_is_no_bar(kit):
    """Seed 4848 #80 (1.48 m): six loose screws lie in a row 4–6 mm apart, as long as a bar. The row test
    (`SCREW_ROW`) told it from a bar only while nearly all its heads were found; with one missed in a frame
    a bar was read along the row, and a hidden bar of the assembly took its detection, with two false
    connections. A bar has at most one screw per hole, so a bar with more screws inside its outline than it
    has holes is a row of screws. Here one head shows no screw colour (as under glare) in the last frames."""
    seq = ["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.0-1", "1.2-0→0.0-2", "1.3-0→0.1-1", "1.4-0→0.1-2",
           "1.4-0→0.2-0", "1.5-0→0.2-1"]
    camera, intr = CameraPose(height=1.48), Intrinsics()
    scene = script(seq, kit, camera, intr, ScriptOptions(seed=1, parts_gap=0.004))
    renderer = Renderer.make(intr, camera, (50.0, 42.0, 42.0))
    depth, rgb, ids = renderer.render(scene.frames[0], scene.objects, kit, scene.shoulder)
    noise = replace(NoiseModel.preset("kinect-v1"), registration=(0.0, 0.0), colour_lag=0)
    depth, rgb = apply_noise(depth, rgb, 0, intr.fx, noise, np.random.default_rng(0))
    screws = [i + 1 for i, (o, _) in enumerate(scene.objects) if o.type == SCREW]
    head = ids == screws[2]
    glare = rgb.copy()
    glare[np.pad(head, 1)[2:, 1:-1] | np.pad(head, 1)[:-2, 1:-1] | np.pad(head, 1)[1:-1, 2:] |
          np.pad(head, 1)[1:-1, :-2] | head] = kit.bar("bar3").colour
    proc = Processor({"intrinsics": intr.to_json(), "width": intr.width, "height": intr.height}, kit)
    for frame in range(5):
        view = proc.process(depth, rgb if frame < 2 else glare)
        row_y = np.median([p[1] for _, p in view.screws])
        assert len([b for b in view.bars]) == 3, frame
        assert all(abs(fit.centre[1] - row_y) > 0.02 for _, fit in view.bars), frame     # main: a bar at frame 3


def test_a_part_seen_in_the_last_frame_and_hidden_now_is_not_elsewhere_in_view():
    """Seed 4848 #80: a bar of the assembly, seen in place in frame 17 and hidden in frame 18 as the hand laid
    the next bar beside it, took a detection at the far edge of the view (a row of loose screws read as a
    bar) at `HIDDEN_COST`, since its screw was hidden too and nothing bounded it. Whatever hides it is over
    its place, and no hand can have carried it elsewhere in between: the detection is a new part. Hidden
    for a second frame, it may have been taken from under the hand, and a far detection may be it."""
    def bar(x, y):
        return Detection(BAR, "bar3", (x, y), (1.0, 0.0), 0.11)

    tracks, _, nxt = update_tracks((), [bar(0.0, 0.0)], set(), 0)
    tracks, ids, nxt = update_tracks(tracks, [bar(-0.4, 0.5)], {0}, nxt)
    assert ids == [1] and {t.id: t.state for t in tracks} == {0: "hidden", 1: "visible"}
    tracks, ids, nxt = update_tracks(tracks, [bar(-0.4, 0.5), bar(0.3, -0.2)], {0}, nxt)
    assert ids == [1, 0] and nxt == 2


def test_a_packed_part_picked_up_is_the_part_put_down_although_its_neighbour_lies_within_the_gate():
    """Packed bars lie 15–27 mm apart, closer than `STATIONARY_GATE` (30 mm). A track in view with any
    detection within the gate was never matched far, so the lost track of a bar taken from between its
    neighbours could not take the detection where it was put down (seed 4848 #80: the first bar became a
    new track, and so did the first screw). Whether a track may move is now told by whether it was seen in
    the last frame: the neighbour's detection is the neighbour's."""
    def bar(x, y):
        return Detection(BAR, "bar3", (x, y), (0.0, 1.0), 0.11)

    pile = [bar(-0.8 + 0.021 * k, 0.68) for k in range(4)]
    tracks, _, nxt = update_tracks((), pile, set(), 0)
    tracks, _, nxt = update_tracks(tracks, pile[1:], {0}, nxt)            # the hand over the first
    tracks, _, nxt = update_tracks(tracks, pile[1:], set(), nxt)          # taken: its place seen empty
    assert {t.id: t.state for t in tracks}[0] == "lost"
    tracks, ids, nxt = update_tracks(tracks, pile[1:] + [bar(-0.1, 0.08)], set(), nxt)
    assert ids == [1, 2, 3, 0] and nxt == 4
    # a part seen in the last frame and missed in this one is not the new part seen far away
    tracks, ids, nxt = update_tracks(tracks, pile[1:3] + [bar(-0.1, 0.08), bar(0.2, -0.3)], set(), nxt)
    assert ids == [1, 2, 0, 4] and {t.id: t.state for t in tracks}[3] == "lost"


def test_a_connection_confirmed_at_the_end_takes_its_place_where_it_was_first_seen(kit, tmp_path):
    """Seed 4848 #73 (a table of the bars' colour): the first bar was seen on its screw in one frame only,
    then not at all; its connection, kept while the bar was out of sight, was confirmed at the end of the
    recording and came after the second bar's, made later: the parts were numbered in another order. Here
    the first bar is painted out (the empty table's depth and colour) from the frame its connection would
    have been confirmed in."""
    seq = ["1.0-0→0.0-2", "1.0-0→0.1-0"]
    plain, doctored = tmp_path / "plain.npz", tmp_path / "doctored.npz"
    truth = synthesize(seq, plain, seed=0, noise=NoiseModel.none(), options=ScriptOptions(seed=0, **FAST_SCRIPT),
                       kit=kit).symbols
    first = symbols_from_recording(plain, kit=kit).events[0].frame
    paint_out(plain, doctored, "0.0", first, truth)
    result = symbols_from_recording(doctored, kit=kit)
    assert result.symbols == truth                       # main: 1.0-0→0.0-0 1.0-0→0.1-2
    assert result.events[0].frame < first                 # the first bar's, at the frame it was first seen


def test_a_head_read_once_in_a_bars_hole_whose_place_then_shows_none_makes_no_connection(kit, tmp_path):
    """9753 default #53 (1.16 m, a blue table of nearly the screws' colour): one frame after a bar was laid,
    the table seen through its centre hole was read as a head; the screw's track was lost in the next frame
    (its place in view and empty) while the bar stayed in place, and the connection, carried because its
    screw was "seen gone", was confirmed at the recording's end: one extra symbol. A screw does not leave the
    hole of a bar that has not moved. Here a copy of the screw's head is painted into the last bar's centre
    hole in the frame before the last; painted into the last frame it is seen there, and confirmed."""
    seq = ["1.0-0→0.0-2", "1.0-0→0.1-0"]
    plain, doctored = tmp_path / "plain.npz", tmp_path / "doctored.npz"
    truth = synthesize(seq, plain, seed=0, noise=NoiseModel.none(), options=ScriptOptions(seed=0, **FAST_SCRIPT),
                       kit=kit).symbols
    frames = symbols_from_recording(plain, kit=kit).frames
    paint_in(plain, doctored, "1.0", "0.1", frames - 2, truth)
    assert symbols_from_recording(doctored, kit=kit).symbols == truth      # main: 1.1-0→0.1-2 as well
    paint_in(plain, doctored, "1.0", "0.1", frames - 1, truth)
    assert "1.1-0→0.1-2" in symbols_from_recording(doctored, kit=kit).symbols


def test_the_row_test_counts_the_screw_tracks_still_in_place(kit):
    """Seed 4848 #80: six loose screws 18 mm apart, with four of them missed in a frame (glare), leave two
    heads found inside the bar fitted along the row: a third of its outline, two screws for three holes, so
    on this frame's heads alone the row is a bar. The screw tracks not seen gone whose heads lie there are
    still in place (stationarity) and count, without counting a found one twice: six screws, a row."""
    from vision.lines import BarFit
    from vision.rows import distinct_heads, screw_row

    centres = np.array([[0.018 * k - 0.045, 0.0] for k in range(6)])
    grid = np.mgrid[-0.006:0.0061:0.001, -0.006:0.0061:0.001].reshape(2, -1).T
    disk = grid[np.hypot(grid[:, 0], grid[:, 1]) < 0.006]
    points = np.concatenate([c + disk for c in centres])
    row = BarFit((0.0, 0.0), (1.0, 0.0), 0.11, "bar3", 0)
    found = centres[[1, 4]] + 0.0005                      # two heads found this frame, a little off their tracks
    assert not screw_row(row, points, found, kit)
    heads = distinct_heads(found, centres, kit.screw.head_diameter)
    assert len(heads) == 6
    assert screw_row(row, points, heads, kit)


@pytest.mark.parametrize("confirmed, screw, bar, anchored, kept", [
    (False, "hidden", "visible", False, True),    # the screw under the hand (or a bar laid over it)
    (False, "visible", "lost", False, True),      # the bar out of sight, its screw seen in place (4848 #73)
    (False, "lost", "lost", False, True),         # both out of sight
    (False, "lost", "visible", False, False),     # its screw's place in view and empty, the bar in place (#53)
    (False, "visible", "visible", False, False),  # both in view: not seen means not there
    (False, "moved", "lost", False, False),       # the screw seen elsewhere (3737 kinect-v1 #0)
    (False, "hidden", "moved", False, False),     # the bar seen elsewhere
    (True, "lost", "visible", True, True),        # confirmed: kept through a missed frame
    (True, "visible", "visible", True, True),     # confirmed, both where they were: a misfit
    (True, "visible", "visible", False, False),   # confirmed, the bar not where it was: a change
    (True, "moved", "lost", False, True),         # confirmed: withdrawn only by `_debounce`'s streak
])
def test_which_connections_are_carried_over_a_frame_they_are_not_seen_in(confirmed, screw, bar, anchored,
                                                                         kept):
    """`Processor._carried`: a connection of the last frame not seen in this one is kept while a part of it
    is out of sight (stationarity), one not yet confirmed never once a part is seen elsewhere or while its
    screw's place is seen empty with its bar in place; a confirmed one also while both parts are where they
    were (a misfit at a junction)."""
    def track(tid, typ, kind, state):
        return Track(tid, typ, kind, (0.0, 0.0), state="visible" if state == "moved" else state,
                     moved=state == "moved")

    conn = (1, 0, 2)
    p = Processor.__new__(Processor)
    p.observed, p.stable = ({conn}, {conn}) if confirmed else ({conn}, set())
    p._in_place = lambda tr, seg: True
    by_id = {0: track(0, BAR, "bar3", bar), 1: track(1, SCREW, "screw", screw)}
    assert (conn in p._carried(by_id, {0} if anchored else set(), None)) == kept


@pytest.mark.parametrize("other_bar_in_place, kept", [(True, True), (False, False)])
def test_a_screw_held_by_a_bar_in_place_is_not_seen_gone_from_the_next_bar(other_bar_in_place, kept):
    """`Processor._carried`: the last bar laid onto a joined screw (a probe of this pass: 1.39 m, kinect-v1, a
    table (65, 122, 199) near the heads' colour) was seen on it in one frame, and in the last frame the head
    was missed. The ninth pass's rule read that as the screw's place seen empty with the new bar in place,
    dropped the connection, and the last symbol was lost. But the screw is held by its confirmed connection
    to the bar below, seen where it was (`anchored`): it cannot have left, so not finding it is a miss, and
    the connection is kept (the ninth pass's case, 9753 default #53, was a loose screw track: no bar held it)."""
    conn, joint = (1, 0, 2), (1, 2, 0)
    p = Processor.__new__(Processor)
    p.observed, p.stable = {conn, joint}, {joint}
    p._in_place = lambda tr, seg: True
    by_id = {0: Track(0, BAR, "bar3", (0.0, 0.0)), 2: Track(2, BAR, "bar3", (0.045, 0.0)),
             1: Track(1, SCREW, "screw", (0.045, 0.0), state="lost")}
    assert (conn in p._carried(by_id, {2} if other_bar_in_place else set(), None)) == kept


@pytest.mark.slow
def test_the_last_bar_laid_onto_a_joined_screw_missed_in_the_last_frame_is_read(kit, tmp_path):
    """The probe assembly of the test above, recorded again: `main` read nine symbols of ten."""
    from vision.evaluate import Condition, record
    condition = Condition(6135800002, ("1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.1-2", "1.2-0→0.0-1", "1.1-0→0.2-2",
                                       "1.3-0→0.1-1", "1.2-0→0.3-2", "1.3-0→0.4-0", "1.4-0→0.4-1", "1.4-0→0.5-2"),
                          1.3908334247089358, (65, 122, 199), 0.3407028536309487, 0.1259832575765189, None)
    path = tmp_path / "probe2.npz"
    truth = record(condition, path, kit, NoiseModel.preset("kinect-v1"),
                   ScriptOptions(start_frames=2, approach_frames=1, carry_frames=2, retract_frames=1, idle_frames=3))
    assert truth == condition.sequence
    assert symbols_from_recording(path, kit=kit).symbols == truth


def test_a_long_recording_with_bursts_of_junk_keeps_bounded_state():
    """`Processor.tracks`, `arrived` and `last_seen` kept every track ever made. A lost track takes the next
    far detection of its kind, so junk adds tracks only in bursts larger than any before (two frames' worth:
    a track seen in the last frame takes no far detection); on a long recording with such bursts (a head read
    in every hole of a pile, a shadow's edge) the state grew with them. Here 40 junk heads are read at new
    places in each of 60 consecutive frames, beside a joined bar and screw (hidden under a set-aside cluster
    for a while) and a loose bar: lost tracks beyond `LOST_KEPT` of a kind, seen longest ago, are forgotten
    with their entries; a connection's parts never are, and the parts in view keep their tracks."""
    from vision.track import LOST_KEPT

    rng = np.random.default_rng(0)
    p = Processor.__new__(Processor)
    p.tracks, p.arrived, p.last_seen, p.frames = (), {}, {}, 0
    p.stable, p.observed, p.streak_in, p.streak_out = {(1, 0, 2)}, {(1, 0, 2)}, {}, {}
    parts = [Detection(BAR, "bar3", (0.0, 0.0), (1.0, 0.0), 0.11), Detection(SCREW, "screw", (0.0, 0.0)),
             Detection(BAR, "bar3", (0.2, 0.1), (0.0, 1.0), 0.11)]
    nxt = peak = 0
    for frame in range(120):
        burst = 40 if 20 <= frame < 80 else 0
        junk = [Detection(SCREW, "screw", (float(x), float(y))) for x, y in rng.uniform(-0.4, 0.4, (burst, 2))]
        hidden = {0, 1} if 85 <= frame < 100 else set()       # the joined parts under a set-aside cluster
        dets = [d for d in parts if not hidden or d.position[0] > 0.1]
        bound = joint_bound(p.tracks, p.stable, dets, HOLES, 0.012)
        p.tracks, ids, nxt = update_tracks(p.tracks, dets + junk, hidden, nxt, bound)
        for tid in ids:
            p.arrived.setdefault(tid, frame)
        p._forget(ids)
        p.frames += 1
        assert len([t for t in p.tracks if t.state == "lost"]) <= LOST_KEPT, frame
        assert set(p.arrived) == set(p.last_seen) == {t.id for t in p.tracks}, frame
        peak = max(peak, len(p.tracks))
    assert peak <= len(parts) + LOST_KEPT + 40 and nxt > 2 * peak     # main: every track made was kept
    assert {t.id: t.state for t in p.tracks if t.id < 3} == {0: "visible", 1: "visible", 2: "visible"}


def test_a_joined_screw_hidden_with_its_bar_does_not_take_a_loose_screw_found_elsewhere(kit, tmp_path):
    """7101 default #6 (0.91 m, a table near the screws' colour): a screw in a bar, hidden with the bar under
    the hand for a second frame while the next bar was laid on it, took the detection of a loose screw found
    again in the parts area (nothing bounds a joined part whose partners are out of sight, and no lost track
    was left to take it); the screw in the bar came back as a new track, and the next bar's connection was
    made with it. A part moves only in the hand: a track is matched far only where the hand has been since it
    was last seen. Here the second loose screw is painted out of the frames before the screw in the bar is
    hidden a second time."""
    seq = ["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.1-1"]
    plain, doctored = tmp_path / "plain.npz", tmp_path / "doctored.npz"
    truth = synthesize(seq, plain, seed=0, noise=NoiseModel.none(), options=ScriptOptions(seed=0, **FAST_SCRIPT),
                       kit=kit).symbols
    with open_recording(plain) as rec:
        proc = Processor(rec.header, kit)
        hidden = 0
        for i in range(rec.frames):
            proc.process(*rec.frame(i))
            screw = [t for t in proc.tracks if t.type == SCREW and math.hypot(*t.position) < 0.1]
            hidden = hidden + 1 if screw and screw[0].state == "hidden" else 0
            if hidden == 2:
                break
    paint_out(plain, doctored, "1.1", 0, truth, end=i, empty=-1)
    assert symbols_from_recording(doctored, kit=kit).symbols == truth     # main: 1.0-0→0.0-0 1.1-0→0.1-0 …


@pytest.mark.parametrize("height", [1.45, 1.6])
def test_a_row_of_loose_screws_on_a_table_of_their_colour_is_no_bar(kit, height):
    """On a table of the heads' own colour the screws wait for the registration (`vision.screws`: colour
    alone cannot tell a head from the table in a bar's hole), so in the first frames a row of six loose
    screws, found by its depth, was fitted as a bar; that fit was reused while the cluster stayed the same
    (`Processor._cached`), and once the heads were seen they lay in its holes: three false connections, one
    confirmed (1.45 m; a held-out assembly read an extra symbol so). At 1.6 m the heads' rise is within a
    depth step and one or two of them are confirmed: the row, fitted as a bar, held one in a hole in every
    frame. The row test now judges reused fits too, and a fit of the heads' colour is no bar (`heads_coloured`);
    both wrong before this test."""
    seq = ["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.1-2", "1.1-0→0.2-0", "1.2-0→0.2-2", "1.2-0→0.3-0",
           "1.3-0→0.3-2", "1.3-0→0.4-0", "1.4-0→0.4-2", "1.4-0→0.5-0", "1.5-0→0.5-2"]
    camera, intr = CameraPose(height=height), Intrinsics()
    scene = script(seq, kit, camera, intr, ScriptOptions(seed=1, parts_gap=0.005))
    renderer = Renderer.make(intr, camera, (70.0, 88.0, 166.0))
    depth0, rgb0, _ = renderer.render(scene.frames[0], scene.objects, kit, scene.shoulder)
    proc = Processor({"intrinsics": intr.to_json(), "width": intr.width, "height": intr.height}, kit)
    rng = np.random.default_rng(0)
    for frame in range(14):
        depth, rgb = apply_noise(depth0, rgb0, frame, intr.fx, NoiseModel(), rng)
        view = proc.process(depth, rgb)
        if len(view.screws) >= 3:
            row_y = np.median([p[1] for _, p in view.screws])
            assert all(abs(fit.centre[1] - row_y) > 0.01 for _, fit in view.bars), frame
    assert not proc.stable and not proc.events
