"""Bar fitting among known bars (`vision.structure.fit_bars` with `known`): new bars laid across or beside
parts already tracked, on table points of a camera's pixel grid (issue 18, seventh pass)."""
from __future__ import annotations

import numpy as np
import pytest

import grammars
from dsl.assembly import load_kit
from vision.structure import BarFit, fit_bars


@pytest.fixture(scope="module")
def kit():
    return load_kit(grammars.path("kit.json"))


def _unit(angle: float) -> np.ndarray:
    return np.array([np.cos(angle), np.sin(angle)])


def _grid(kit, bars, pitch: float, phase=(0.0, 0.0)) -> np.ndarray:
    """Table points of a camera's pixel grid (`pitch` m, offset by `phase`) inside the outline of any of
    `bars` ((centre, angle) pairs of bar3): a cluster's points, each pixel once."""
    bar = kit.bar("bar3")
    cs = np.array([c for c, _ in bars], float)
    lo, hi = cs.min(axis=0) - bar.length, cs.max(axis=0) + bar.length
    xs = np.arange(lo[0], hi[0], pitch) + phase[0]
    ys = np.arange(lo[1], hi[1], pitch) + phase[1]
    g = np.stack(np.meshgrid(xs, ys), -1).reshape(-1, 2)
    inside = np.zeros(len(g), bool)
    for c, angle in bars:
        u = _unit(angle)
        rel = g - np.asarray(c, float)
        inside |= (np.abs(rel @ u) <= bar.length / 2) & (np.abs(rel @ np.array([-u[1], u[0]])) <= bar.width / 2)
    return g[inside]


def _known(kit, bars) -> list[BarFit]:
    return [BarFit(tuple(map(float, c)), tuple(map(float, _unit(a))), kit.bar("bar3").length, "bar3", 0)
            for c, a in bars]


def _new(fits, known):
    """The fits that are none of the known bars."""
    return [f for f in fits if all(np.hypot(f.centre[0] - k.centre[0], f.centre[1] - k.centre[1]) > 0.01 or
                                   abs(np.dot(f.direction, k.direction)) < 0.99 for k in known)]


@pytest.mark.parametrize("angle", [1.1, 1.35, 2.0])
def test_a_bar_crossing_a_known_one_at_their_centre_holes_is_one_bar(kit, angle):
    """A bar laid with its centre hole on a known bar's centre hole, at a slant (3737 #33: 0.96 m, a pixel
    is 1.8 mm): both halves are its own points, but beside the crossing the known bar's outline takes part
    of each stretch, and a short bit of the new bar there, too short to count as a piece, split it into two
    half bars, each too short to be a bar: it was never fitted."""
    pitch = 0.0018
    base = ((0.0, 0.0), 0.0)
    centre = np.array([0.002, -0.001])
    for i in range(4):
        phase = (pitch * i / 4, pitch * (3 - i) / 4)
        pts = _grid(kit, [base, (centre, angle)], pitch, phase)
        known = _known(kit, [base])
        fits = fit_bars(pts, kit, np.random.default_rng(i), 1 / pitch ** 2, known)
        new = _new(fits, known)
        assert len(new) == 1 and new[0].kind == "bar3", (angle, phase)
        assert np.linalg.norm(np.array(new[0].centre) - centre) < 0.004
        assert abs(np.dot(new[0].direction, _unit(angle))) > np.cos(np.radians(3))


@pytest.mark.parametrize("cross", [1.1, 1.35])
def test_a_bar_laid_across_a_known_one_with_a_third_ones_end_under_its_side_is_one_bar(kit, cross):
    """3737 #33 (0.96 m): the new bar crosses a known bar at their centre holes, and a third, known bar's end
    lies under its side beside the crossing. The known outlines take all or part of the stretches there:
    the bits of the new bar left between them split it into halves, each too short to be a bar. (With the
    third bar's end 4 mm further under it, its own points show a gap longer than the search bridges, and it
    is not found at all: not handled, docs/benchmarks.md, seventh pass.)"""
    pitch = 0.0018
    for along in (-0.015, -0.02, -0.025, -0.03):
        for side in (0.0, 0.004):
            under = -2.35                       # the third bar comes from below, its end hole near the crossing
            end = np.array([along, side])
            knowns = [((0.0, 0.0), cross), (tuple(end - _unit(under) * 0.055), under)]
            for i in range(2):
                phase = (pitch * i / 2, pitch * (1 - i) / 3)
                pts = _grid(kit, knowns + [((0.0, 0.0), 0.0)], pitch, phase)
                known = _known(kit, knowns)
                new = _new(fit_bars(pts, kit, np.random.default_rng(i), 1 / pitch ** 2, known), known)
                assert len(new) == 1 and new[0].kind == "bar3", (along, side, phase)
                assert np.linalg.norm(new[0].centre) < 0.004 and abs(new[0].direction[0]) > np.cos(np.radians(3))


def _over_known_parts(kit, angles=(0.73, 1.0, 0.35)):
    """A new bar (centre (0, 0), along x) laid with its centre hole on a screw in a known bar's end hole,
    its other half over two more known bars (3737 #24: the crossings at 42, 58 and 20 degrees)."""
    a, b, c = angles
    ends = [(-_unit(np.pi + a) * 0.045, np.pi + a),                       # its end hole 1 at (0, 0)
            ((-0.025, 0.0), np.pi / 2 + b),                               # across the hidden half
            ((-0.048, 0.0) - _unit(np.pi - c) * 0.04, np.pi - c)]         # its end under the new bar's end
    return ends


def test_a_bar_whose_other_half_lies_over_known_bars_is_completed_from_its_free_end(kit):
    """Only the new bar's free half is its own; the rest of it lies over known bars, every pixel an object
    pixel. It is the kind's length from its free end (it was dropped: its own extent, half a bar, was under
    0.7 of its kind)."""
    pitch = 0.0024
    knowns = _over_known_parts(kit)
    for i in range(4):
        phase = (pitch * i / 4, pitch * (i % 2) / 2)
        pts = _grid(kit, knowns + [((0.0, 0.0), 0.0)], pitch, phase)
        known = _known(kit, knowns)
        fits = fit_bars(pts, kit, np.random.default_rng(i), 1 / pitch ** 2, known)
        new = _new(fits, known)
        assert len(new) == 1 and new[0].kind == "bar3", phase
        assert np.linalg.norm(np.array(new[0].centre)) < 0.004
        assert abs(new[0].direction[0]) > np.cos(np.radians(5))
        assert new[0].length == pytest.approx(kit.bar("bar3").length)


def test_half_a_bar_beside_a_known_one_with_the_table_beyond_is_no_bar(kit):
    """The same free half with only the first known bar at its end: its kind's length from the free end
    reaches onto the table, where no points are, so it is no bar (a stub of a cluster)."""
    pitch = 0.0024
    knowns = _over_known_parts(kit)[:1]
    half = [p for p in _grid(kit, [((0.0, 0.0), 0.0)], pitch) if p[0] > 0.0]
    pts = np.vstack([_grid(kit, knowns, pitch), np.array(half)])
    known = _known(kit, knowns)
    for seed in range(4):
        assert _new(fit_bars(pts, kit, np.random.default_rng(seed), 1 / pitch ** 2, known), known) == []


@pytest.mark.slow
def test_a_bar_laid_with_its_centre_hole_on_a_screw_at_a_known_bars_end_is_read(kit, tmp_path):
    """Seed 3737 #24 (released for development), recorded without noise: the last bar is laid with its
    centre hole on a screw in a known bar's end hole, its other half over three known bars (1.33 m, a cyan
    table, parts 5.6 mm apart). Five bars were found for six and the last symbol was missed."""
    from vision import NoiseModel, ScriptOptions, symbols_from_recording
    from vision.evaluate import Condition, record
    sequence = ("1.0-0→0.0-0", "1.1-0→0.0-2", "1.0-0→0.1-0", "1.1-0→0.2-0", "1.2-0→0.2-2", "1.2-0→0.3-0",
                "1.3-0→0.2-1", "1.3-0→0.4-2", "1.4-0→0.4-0", "1.4-0→0.5-2")
    condition = Condition(373700024, sequence, 1.325, (106, 225, 224), 0.433, 0.011, 0.0056)
    timing = ScriptOptions(start_frames=2, approach_frames=1, carry_frames=2, retract_frames=1, idle_frames=3)
    path = tmp_path / "centre_hole_over_known.npz"
    truth = record(condition, path, kit, NoiseModel.none(), timing)
    assert truth == sequence
    assert symbols_from_recording(path, kit=kit).symbols == truth
