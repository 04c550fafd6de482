"""The table model and the segmentation's fast paths (issue 18, sixth pass): the plane by its normal equations
and the partition medians equal the least-squares fit and NumPy's medians they replace (a reference
implementation below), the bounding-box connected components equal OpenCV's on the whole image, and the warm
start from the last frame's model is taken only while that model still fits: a change of light or a moved
camera is fitted from scratch."""
from __future__ import annotations

import cv2
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import grammars
from dsl.assembly import load_kit
from vision import CameraPose, Intrinsics, NoiseModel, ScriptOptions
from vision.noise import apply_noise
from vision.pipeline import Processor
from vision.render import Renderer
from vision.scene import script
from vision.segment import (_LOG, _LOG_TOP, MIN_CHANNEL_SAMPLES, MIN_COLOUR_SIGMA, MIN_HEIGHT_SIGMA,
                            OUTLIER_SIGMAS, TABLE_BAND, TABLE_ITERATIONS, WARM_ITERATIONS, _median, components,
                            smoothed_height, table_model)


def _reference_table_model(log_rgb, hs, valid, step=8, raw=None):
    """The table model as fitted before the sixth pass: `np.linalg.lstsq` on the samples, `np.median`."""
    def mad(x):
        return float(1.4826 * np.median(np.abs(x - np.median(x)))) if x.size else 0.0
    h, w = hs.shape
    g = log_rgb[::step, ::step].reshape(-1, 3).astype(np.float64)
    z = hs[::step, ::step].ravel().astype(np.float64)
    ok = valid[::step, ::step].ravel()
    vv, uu = np.mgrid[0:h:step, 0:w:step]
    design = np.stack([np.ones(z.size), uu.ravel() / w - 0.5, vv.ravel() / h - 0.5], axis=1)
    below = g < _LOG_TOP - 1e-6
    keep = ok & (np.abs(z) < TABLE_BAND)
    if keep.sum() < 12:
        keep = np.abs(z) < TABLE_BAND
    coef = np.zeros((3, 3))
    sigma = np.full(3, MIN_COLOUR_SIGMA)
    zsig = MIN_HEIGHT_SIGMA
    for _ in range(TABLE_ITERATIONS):
        if keep.sum() < 12:
            break
        if below[keep].all():
            coef = np.linalg.lstsq(design[keep], g[keep], rcond=None)[0].T
        else:
            for c in range(3):
                fit = keep & below[:, c]
                if fit.sum() >= MIN_CHANNEL_SAMPLES:
                    coef[c] = np.linalg.lstsq(design[fit], g[fit, c], rcond=None)[0]
                else:
                    coef[c] = (_LOG_TOP, 0.0, 0.0)
        model = np.minimum(design @ coef.T, _LOG_TOP)
        resid = g - model
        sigma = np.maximum([mad(resid[keep & below[:, c], c]) for c in range(3)], MIN_COLOUR_SIGMA)
        zsig = max(mad(z[keep & ok]), MIN_HEIGHT_SIGMA)
        keep = (np.abs(resid) < OUTLIER_SIGMAS * sigma).all(axis=1) & \
            (np.abs(z) < max(TABLE_BAND, OUTLIER_SIGMAS * zsig))
    raw_sigma = mad(raw[::step, ::step].ravel()[keep & ok].astype(np.float64)) \
        if raw is not None and (keep & ok).sum() >= 12 else 0.0
    return coef, sigma, zsig, raw_sigma


def _table_frame(rng, h=120, w=160, colour=None, gradient=None, light=1.0, parts=4, noise=3.0):
    """A generated frame: a table of a random colour under a lighting gradient, bars of other colours on it
    (6 mm high), depth noise and holes; colours may saturate."""
    colour = rng.uniform(20, 250, 3) if colour is None else np.asarray(colour, float)
    gradient = rng.uniform(-0.4, 0.4, 2) if gradient is None else gradient
    u = np.linspace(-0.5, 0.5, w)[None, :, None]
    v = np.linspace(-0.5, 0.5, h)[:, None, None]
    rgb = colour * light * np.exp(gradient[0] * u + gradient[1] * v) + rng.normal(0, noise, (h, w, 3))
    height = rng.normal(0, 0.0015, (h, w))
    for _ in range(parts):
        y, x = rng.integers(0, h - 10), rng.integers(0, w - 30)
        rgb[y:y + 8, x:x + 28] = rng.uniform(20, 250, 3) * light
        height[y:y + 8, x:x + 28] += 0.006
    valid = rng.random((h, w)) > 0.05
    height[~valid] = 0
    rgb8 = np.clip(np.round(rgb), 0, 255).astype(np.uint8)
    height = height.astype(np.float32)
    return cv2.LUT(rgb8, _LOG), smoothed_height(height, valid), valid, height


@pytest.mark.parametrize("seed", range(12))
def test_the_plane_by_normal_equations_equals_the_least_squares_fit(seed):
    rng = np.random.default_rng(seed)
    log, hs, valid, raw = _table_frame(rng, colour=(250, 240, 90) if seed % 4 == 0 else None)
    m = table_model(log, hs, valid, step=4, raw=raw)
    coef, sigma, zsig, raw_sigma = _reference_table_model(log, hs, valid, step=4, raw=raw)
    assert m.iterations == TABLE_ITERATIONS
    np.testing.assert_allclose(m.coefficients, coef, rtol=0, atol=1e-9)
    np.testing.assert_allclose(m.sigma, sigma, rtol=1e-9, atol=0)
    assert m.height_sigma == pytest.approx(zsig, rel=1e-12)
    assert m.raw_height_sigma == pytest.approx(raw_sigma, rel=1e-12)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from([-2.5, -1.0, 0.0, 0.25, 1.0, 3.0]) | st.floats(-1e6, 1e6), min_size=1,
                max_size=60))
def test_the_partition_median_is_numpys(values):
    x = np.array(values, np.float64)
    assert _median(x) == float(np.median(x))


@settings(max_examples=150, deadline=None)
@given(st.integers(1, 40), st.integers(1, 40), st.floats(0.02, 0.7), st.integers(0, 2 ** 31 - 1))
def test_components_on_the_bounding_box_equal_opencvs_on_the_whole_image(h, w, density, seed):
    rng = np.random.default_rng(seed)
    mask = (rng.random((h, w)) < density).astype(np.uint8)
    mask[:rng.integers(0, h)] = 0
    mask[:, :rng.integers(0, w)] = 0
    n, labels, stats, _ = cv2.connectedComponentsWithStatsWithAlgorithm(mask, 8, cv2.CV_32S, cv2.CCL_SPAGHETTI)
    found = components(mask)
    assert found.count == n
    assert np.array_equal(found.labels, labels)
    assert np.array_equal(found.stats[1:], stats[1:])
    x0, y0, x1, y1 = found.box
    outside = np.ones((h, w), bool)
    outside[y0:y1, x0:x1] = False
    assert not labels[outside].any()


def test_the_warm_start_follows_the_same_table_and_refits_a_changed_light():
    rng = np.random.default_rng(7)
    colour, gradient = (150, 110, 70), np.array([0.3, -0.2])
    first = table_model(*_table_frame(rng, colour=colour, gradient=gradient)[:3])
    assert first.iterations == TABLE_ITERATIONS and first.table_share > 0.9
    for light in (1.0, 1.0, 1.02):                      # new noise, parts moved; a light drifting by 2 %
        frame = _table_frame(rng, colour=colour, gradient=gradient, light=light)
        warm = table_model(*frame[:3], previous=first)
        fresh = table_model(*frame[:3])
        assert warm.iterations == WARM_ITERATIONS
        # the model from the last frame's inliers is the model from scratch, to a tenth of the colour's spread
        assert np.abs(np.subtract(warm.coefficients, fresh.coefficients))[:, 0].max() < 0.1 * min(fresh.sigma)
        np.testing.assert_allclose(warm.sigma, fresh.sigma, rtol=0.1)
        first = warm
    for light in (2.0, 0.6):                            # the light doubled, or dimmed: no warm start
        frame = _table_frame(rng, colour=colour, gradient=gradient, light=light)
        again = table_model(*frame[:3], previous=first)
        assert again.iterations == TABLE_ITERATIONS
        assert again == table_model(*frame[:3])
    other = _table_frame(rng, colour=(60, 90, 160), gradient=gradient)   # another table (or a moved camera)
    assert table_model(*other[:3], previous=first) == table_model(*other[:3])
    turned = _table_frame(rng, colour=colour, gradient=-gradient)       # the light from the other side
    assert table_model(*turned[:3], previous=first).iterations == TABLE_ITERATIONS


FIG8_1 = "1.0-0→0.0-0 1.0-0→0.1-0 1.1-0→0.0-1 1.2-0→0.1-1 1.1-0→0.2-0 1.2-0→0.2-1".split()


def test_the_pipeline_refits_the_table_model_when_the_light_changes_or_the_camera_moves():
    """Frames of one scene: the model is fitted from scratch in the first, warm in the next, from scratch
    again when the light is doubled (and warm after it), and from scratch when the camera is lowered (the
    plane is fitted again, so the last model is not used at all)."""
    kit = load_kit(grammars.path("kit.json"))
    intr = Intrinsics()
    near, far = CameraPose(), CameraPose(height=1.3)
    scene = script(FIG8_1, kit, near, intr, ScriptOptions(seed=4, start_frames=1, approach_frames=1,
                                                           carry_frames=2, retract_frames=1, idle_frames=2))

    def frame(i, pose, light=1.0):
        depth, rgb, _ = Renderer.make(intr, pose).render(scene.frames[i], scene.objects, kit, scene.shoulder)
        d, c = apply_noise(depth, rgb, i, intr.fx, NoiseModel(), np.random.default_rng(i))
        return d, np.clip(np.round(c * light), 0, 255).astype(np.uint8)

    proc = Processor({"intrinsics": intr.to_json(), "width": intr.width, "height": intr.height}, kit)
    seen = [proc.process(*frame(i, pose, light)).segmentation.stats.iterations
            for i, pose, light in ((0, near, 1), (0, near, 1), (0, near, 2), (0, near, 2), (0, far, 2))]
    assert seen == [TABLE_ITERATIONS, WARM_ITERATIONS, TABLE_ITERATIONS, WARM_ITERATIONS, TABLE_ITERATIONS]
    assert proc.planes.fits == 2
