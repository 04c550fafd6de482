"""The synthetic generator: ground truth per frame and the documented noise model (docs/recordings.md)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import grammars
from dsl.assembly import load_kit
from dsl.core.diagnostics import MgError
from vision import CameraPose, Intrinsics, NoiseModel, ScriptOptions, read_sequence, synthesize
from vision.noise import apply_noise
from vision.render import HAND_ID, Renderer
from vision.scene import random_sequence, script

KIT = load_kit(grammars.path("kit.json"))

FIG8_1 = "1.0-0→0.0-0 1.0-0→0.1-0 1.1-0→0.0-1 1.2-0→0.1-1 1.1-0→0.2-0 1.2-0→0.2-1".split()


def test_depth_noise_grows_with_the_square_of_range():
    rng = np.random.default_rng(0)
    model = NoiseModel(disparity_subpixel=0, edge_dropout=0, dropout=0, lighting=0, lighting_gradient=0)
    rgb = np.zeros((200, 200, 3), np.float32)
    sigmas = []
    for z in (1.0, 1.5):
        depth, _ = apply_noise(np.full((200, 200), z, np.float32), rgb, 0, 525.0, model, rng)
        sigmas.append(float(np.std(depth.astype(float) / 1000)))
    assert sigmas[0] == pytest.approx(0.0015, rel=0.1)
    assert sigmas[1] / sigmas[0] == pytest.approx(1.5 ** 2, rel=0.1)


def test_disparity_quantization_steps():
    model = NoiseModel(depth_sigma=0, edge_dropout=0, dropout=0, lighting=0, lighting_gradient=0, colour_sigma=0)
    z = np.linspace(0.95, 1.05, 400, dtype=np.float32)[None, :].repeat(2, axis=0)
    depth, _ = apply_noise(z, np.zeros(z.shape + (3,), np.float32), 0, 525.0, model, np.random.default_rng(0))
    levels = np.unique(depth)
    steps = np.diff(levels.astype(float)) / 1000
    assert 25 <= len(levels) <= 40                       # ≈ 3 mm steps over 10 cm
    assert np.median(steps) == pytest.approx(1.0 ** 2 / (525 * 0.075 * 8), rel=0.25)


def test_missing_depth_at_edges_and_colour_noise():
    model = NoiseModel(depth_sigma=0, disparity_subpixel=0, dropout=0, lighting=0, lighting_gradient=0)
    z = np.full((100, 100), 1.0, np.float32)
    z[:, 50:] = 0.95                                     # a 5 cm step
    rgb = np.full((100, 100, 3), 128, np.float32)
    depth, colour = apply_noise(z, rgb, 0, 525.0, model, np.random.default_rng(1))
    edge = depth[:, 49:51] == 0
    assert 0.45 < edge.mean() < 0.75                     # edge_dropout = 0.6
    assert (depth[:, :45] > 0).all() and (depth[:, 55:] > 0).all()
    assert np.std(colour.astype(float)) == pytest.approx(3.0, rel=0.15)
    clean, _ = apply_noise(z, rgb, 0, 525.0, NoiseModel.none(), np.random.default_rng(1))
    assert (clean[:, :50] == 1000).all() and (clean[:, 50:] == 950).all()


def test_lighting_changes_over_the_recording():
    model = NoiseModel(depth_sigma=0, colour_sigma=0, edge_dropout=0, dropout=0)
    rgb = np.full((40, 40, 3), 150, np.float32)
    z = np.ones((40, 40), np.float32)
    means = [apply_noise(z, rgb, f, 525.0, model, np.random.default_rng(0))[1].mean() for f in (0, 22, 67)]
    assert means[1] > means[0] * 1.1 and means[2] < means[0] * 0.9


def test_scene_ground_truth_follows_the_sequence():
    kit = load_kit(grammars.path("kit.json"))
    scene = script(FIG8_1, kit, CameraPose(), Intrinsics(), ScriptOptions(seed=2))
    made = [f.symbol for f in scene.frames if f.symbol]
    assert made == FIG8_1
    assert scene.frames[-1].connections == tuple(FIG8_1) and scene.frames[0].connections == ()
    assert any(f.hand is not None for f in scene.frames) and scene.frames[-1].hand is None
    # one part in the hand at a time, except a bar turned with the screws fixed to it
    assert all(len(f.carried) <= 3 for f in scene.frames)
    renderer = Renderer.make(Intrinsics(), CameraPose())
    depth, rgb, ids = renderer.render(scene.frames[-1], scene.objects, kit, scene.shoulder)
    assert set(np.unique(ids)) == set(range(len(scene.objects) + 1))   # every part visible, no hand
    hand_frame = next(f for f in scene.frames if f.hand is not None)
    assert HAND_ID in renderer.render(hand_frame, scene.objects, kit, scene.shoulder)[2]
    assert depth.min() > 0.9 and depth.max() < 1.1


def test_random_assemblies_are_canonical_and_scriptable():
    kit = load_kit(grammars.path("kit.json"))
    rng = np.random.default_rng(3)
    from dsl.assembly import canonical_symbols
    for i in range(5):
        seq = random_sequence(rng, kit)
        assert canonical_symbols(seq, kit) == seq
        frames = script(seq, kit, CameraPose(), Intrinsics(), ScriptOptions(seed=i)).frames
        assert [f.symbol for f in frames if f.symbol] == list(seq)


def test_sequence_file_and_option_errors(tmp_path):
    two = tmp_path / "two.txt"
    two.write_text('"1.0-0→0.0-0"\n"1.0-0→0.1-0"\n', encoding="utf-8")
    with pytest.raises(MgError) as exc:
        read_sequence(two)
    assert exc.value.diagnostics[0].span.line == 2
    bad = tmp_path / "bad.txt"
    bad.write_text('"1.0-0→0.0-0" "1.0-0=0.1-0"', encoding="utf-8")
    with pytest.raises(MgError) as exc:
        read_sequence(bad)
    assert (exc.value.diagnostics[0].span.line, exc.value.diagnostics[0].span.column) == (1, 15)
    with pytest.raises(MgError, match="camera-height"):
        synthesize(FIG8_1, tmp_path / "x.npz", camera=CameraPose(height=5.0), kit=KIT)
    with pytest.raises(MgError, match="probabilities"):
        synthesize(FIG8_1, tmp_path / "x.npz", noise=NoiseModel(dropout=2.0), kit=KIT)
    assert not (tmp_path / "x.npz").exists()
    with pytest.raises(MgError, match="joins a screw"):
        synthesize(["0.0-0→0.1-0"], tmp_path / "x.npz", kit=KIT)


def test_camera_height_changes_the_view():
    small = CameraPose(1.0, 0.0).visible_table(Intrinsics())
    large = CameraPose(1.5, 0.0).visible_table(Intrinsics())
    assert small[1] == pytest.approx(319.5 / 525, rel=0.01)
    assert (large[1] - large[0]) / (small[1] - small[0]) == pytest.approx(1.5, rel=0.01)
    assert math.isclose(small[0], -small[1], rel_tol=1e-6)


def test_default_model_is_unchanged_and_presets_are_named():
    """The default stays the issue-8 model (recordings and numbers stay comparable); kinect-v1 turns the
    fuller model on; none is noise-free."""
    assert NoiseModel() == NoiseModel.preset("default")
    old = NoiseModel(0.0015, 8.0, 0.075, 0.005, 0.6, 0.002, 0.15, 0.1, 90.0, 3.0)
    assert NoiseModel() == old
    k = NoiseModel.preset("kinect-v1")
    assert (k.correlation_window, k.shadows, k.min_range, k.colour_lag) == (9, True, 0.8, 1)
    assert NoiseModel.preset("none") == NoiseModel.none()
    with pytest.raises(ValueError):
        NoiseModel.preset("kinect-v9")


def test_kinect_noise_is_correlated_over_the_matching_window():
    rng = np.random.default_rng(0)
    base = dict(disparity_subpixel=0, edge_dropout=0, dropout=0, lighting=0, lighting_gradient=0)
    z = np.full((240, 240), 1.0, np.float32)
    rgb = np.zeros((240, 240, 3), np.float32)
    for window, correlated in ((1, False), (9, True)):
        depth, _ = apply_noise(z, rgb, 0, 525.0, NoiseModel(correlation_window=window, **base), rng)
        d = depth.astype(float) / 1000 - 1.0
        assert np.std(d) == pytest.approx(0.0015, rel=0.2)
        neighbour = np.corrcoef(d[:, :-1].ravel(), d[:, 1:].ravel())[0, 1]
        assert (neighbour > 0.7) if correlated else (abs(neighbour) < 0.1)


def test_projector_shadow_is_one_sided_and_range_limits_apply():
    from vision.noise import projector_shadow

    z = np.full((20, 100), 1.0, np.float32)
    z[:, 50:70] = 0.9                                    # a 10 cm high block
    shadow = projector_shadow(z, 525.0, 0.075)
    expected = 525 * 0.075 * (1 / 0.9 - 1 / 1.0)         # ≈ 4.4 px
    cols = np.nonzero(shadow[0])[0]
    assert cols.max() < 50 and abs(len(cols) - expected) <= 1.5       # only on one side, the right width
    model = NoiseModel.none()
    near = NoiseModel(**{**model.to_json(), "registration": (0.0, 0.0), "min_range": 0.95})
    depth, _ = apply_noise(z, np.zeros((20, 100, 3), np.float32), 0, 525.0, near, np.random.default_rng(0))
    assert (depth[:, 50:70] == 0).all() and (depth[:, :50] == 1000).all()


def test_registration_and_lag_in_a_recording(tmp_path):
    from vision import open_recording

    seq = ["1.0-0→0.0-0"]
    opts = ScriptOptions(start_frames=1, approach_frames=1, carry_frames=1, retract_frames=1, idle_frames=1)
    plain, shifted = tmp_path / "a.npz", tmp_path / "b.npz"
    synthesize(seq, plain, noise=NoiseModel.none(), options=opts, kit=KIT)
    synthesize(seq, shifted, noise=NoiseModel(**{**NoiseModel.none().to_json(), "registration": (4.0, 0.0),
                                                 "colour_lag": 1}), options=opts, kit=KIT)
    with open_recording(plain) as a, open_recording(shifted) as b:
        assert np.array_equal(a.frame(3)[0], b.frame(3)[0])               # depth untouched
        assert np.array_equal(a.frame(2)[1][:, 100:600], b.frame(3)[1][:, 104:604])  # colour late and shifted
