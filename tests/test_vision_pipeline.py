"""Section IV end to end: synthetic recordings → symbol strings, through the API and `mgc vision`.

A small version of the accuracy requirement (benchmarks/bench_vision.py runs the full one): the three Fig. 8
demonstrations and random assemblies, with the documented noise and the hand, give exactly the ground-truth
strings; without noise too. Recordings are short (one or two frames per phase) and written into tmp_path.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

import grammars
from dsl.assembly import graph_from_symbols, load_kit, same_assembly
from mgc.cli import main
from recording_edits import paint_out
from seed_fig8 import FAST_SCRIPT, FIG8
from vision import (NoiseModel, ScriptOptions, open_recording, random_sequence, symbols_from_recording,
                    symbols_from_recordings, synthesize)
from vision.recording import write_recording

KIT = load_kit(grammars.path("kit.json"))

FAST = FAST_SCRIPT


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    """The three Fig. 8 demonstrations and two random assemblies, with noise and the hand."""
    folder = tmp_path_factory.mktemp("recordings")
    kit = load_kit(grammars.path("kit.json"))
    rng = np.random.default_rng(11)
    sequences = [list(s) for s in FIG8] + [list(random_sequence(rng, kit)) for _ in range(2)]
    out = []
    for i, seq in enumerate(sequences):
        path = folder / f"demo{i}.npz"
        summary = synthesize(seq, path, seed=i, options=ScriptOptions(seed=i, **FAST), kit=KIT)
        out.append((path, summary.symbols))
    return out


def test_section_IV_fig8_recordings_give_the_fig8_strings(recordings):
    for (path, truth), fig8 in zip(recordings[:3], FIG8):
        assert truth == tuple(fig8)
        result = symbols_from_recording(path, kit=KIT)
        assert result.symbols == tuple(fig8), path.name
        assert result.frames > 20 and result.fps > 0
        assert set(result.stages) == {"plane", "segmentation", "structure", "tracking", "connections"}


def test_section_IV_D_symbols_are_renumbered_in_joining_order(recordings):
    kit = load_kit(grammars.path("kit.json"))
    path, truth = recordings[0]
    result = symbols_from_recording(path, kit=KIT)
    raw = [e.symbol for e in result.events if e.made]
    assert len(raw) == len(truth) and raw != list(truth)      # raw track numbers are not the paper's
    assert same_assembly(graph_from_symbols(raw, kit), graph_from_symbols(truth, kit), kit)
    frames = [e.frame for e in result.events]
    assert frames == sorted(frames) and len(set(frames)) == len(frames)  # one new symbol per graph change


def test_noisy_random_assemblies_and_parallel_processing(recordings):
    paths = [p for p, _ in recordings]
    seen = []
    results = symbols_from_recordings(paths, jobs=2, progress=lambda p, done, total: seen.append((done, total)), kit=KIT)
    assert [r.path for r in results] == [str(p) for p in paths]
    mismatches = [r.path for r, (_, truth) in zip(results, recordings) if r.symbols != truth]
    assert mismatches == []
    assert sorted(seen) == [(k, len(paths)) for k in range(1, len(paths) + 1)]


def test_noise_free_recording_equals_ground_truth(tmp_path):
    kit = load_kit(grammars.path("kit.json"))
    seq = random_sequence(np.random.default_rng(5), kit, bars=(3, 4))
    path = tmp_path / "clean.npz"
    summary = synthesize(seq, path, seed=9, noise=NoiseModel.none(), options=ScriptOptions(seed=9, **FAST), kit=KIT)
    assert symbols_from_recording(path, kit=KIT).symbols == summary.symbols == seq


def test_recordings_on_a_dask_cluster_through_the_batch_runner(recordings):
    """A Dask cluster is the application's (`mgc.batch.symbols_batch`): the same symbols as one by one."""
    import distributed

    from mgc.batch import symbols_batch

    paths = [p for p, _ in recordings[:2]]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address="127.0.0.1:0") as cluster:
        results = symbols_batch(paths, cluster=cluster.scheduler_address, kit=KIT)
    assert [r.symbols for r in results] == [truth for _, truth in recordings[:2]]


def test_recordings_errors_are_collected(recordings, tmp_path):
    from dsl.core.diagnostics import MgError
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(MgError) as exc:
        symbols_from_recordings([recordings[0][0], bad], jobs=1, kit=KIT)
    assert [d.span.file for d in exc.value.diagnostics] == [str(bad)]


def test_cli_synth_then_vision_with_debug_images(tmp_path, capsys):
    seq = tmp_path / "seq.txt"
    seq.write_text('"' + '" "'.join(FIG8[2]) + '"\n', encoding="utf-8")
    rec = tmp_path / "rec.npz"
    assert main(["vision", "synth", str(seq), "-o", str(rec), "--seed", "4", "--format", "json",
                 "--approach-frames", "1", "--carry-frames", "1", "--retract-frames", "1",
                 "--idle-frames", "3", "--camera-height", "1.1", "--lighting", "0.1"]) == 0
    made = json.loads(capsys.readouterr().out)
    assert made["symbols"] == FIG8[2] and made["frames"] > 20
    debug = tmp_path / "debug"
    assert main(["vision", str(rec), "--format", "json", "--debug", str(debug)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out)[:3] == ["symbols", "frames", "fps"]
    assert out["symbols"] == FIG8[2] and out["frames"] == made["frames"]
    names = {p.name for p in debug.iterdir()}
    for kind in ("evidence", "segmentation", "clusters", "screws", "lines", "connections"):
        assert sum(n.endswith(f"_{kind}.png") for n in names) == len(FIG8[2]) + 2   # first, last, each symbol
    assert main(["vision", str(rec)]) == 0
    assert capsys.readouterr().out.startswith('"1.0-0→0.0-0"')


def test_a_five_hole_bar_is_recognised_by_its_length(tmp_path):
    from dsl.assembly import ObjectId
    seq = ["1.0-0→0.0-1", "1.0-0→0.1-3", "1.1-0→0.1-1"]
    path = tmp_path / "bar5.npz"
    summary = synthesize(seq, path, seed=2, noise=NoiseModel.none(), options=ScriptOptions(seed=2, **FAST),
                         kinds={ObjectId(0, 1): "bar5"}, kit=KIT)
    assert summary.symbols == ("1.0-0→0.0-0", "1.0-0→0.1-2", "1.1-0→0.1-0")   # bar 0 turned, bar 5 turned
    result = symbols_from_recording(path, kit=KIT)
    assert result.symbols == summary.symbols


def test_random_evaluation_on_a_few_assemblies(tmp_path):
    """The evaluation of benchmarks/bench_vision.py --random on two noise-free random scenes (any table colour,
    camera height, lighting, packed parts) runs and its breakdown adds up (the rates are the benchmark's)."""
    from vision import evaluate, evaluation_summary

    outcomes = evaluate(2, 7, kit=KIT, noise=NoiseModel.none(), timing=ScriptOptions(**FAST), folder=tmp_path)
    summary = evaluation_summary(outcomes, KIT)
    assert summary["recordings"] == 2 and summary["frames"] > 0
    assert summary["exact"] == sum(o.found == o.truth for o in outcomes) == 2 - len(summary["mismatches"])
    for m in summary["mismatches"]:
        assert m["missed"] + m["extra"] > 0 or m["misordered"] or m["error"]
    assert all(1 <= len(o.truth) and 0.8 <= o.condition.camera_height <= 1.6 for o in outcomes)


def test_centre_hole_joints(tmp_path):
    """Bars joined at their centre holes (issue 18): a T and a cross, without noise."""
    seq = ["1.0-0→0.0-2", "1.0-0→0.1-0", "1.1-0→0.1-2", "1.1-0→0.2-2"]
    path = tmp_path / "centre.npz"
    truth = synthesize(seq, path, seed=4, noise=NoiseModel.none(), options=ScriptOptions(seed=4, **FAST),
                       kit=KIT).symbols
    assert symbols_from_recording(path, kit=KIT).symbols == truth


def test_a_joined_bar_lost_by_the_segmentation_is_not_the_next_bar_put_down(tmp_path):
    """A bar held by a confirmed screw that stays in place cannot have been picked up: when its pixels stop
    showing (a bar of nearly the table's colour and height, far from the camera), the next bar put down is
    still the bar that was picked up, and the first bar's connections stay. Here the first bar is painted out
    of the frames (depth and colour of the empty table) from just after its first connection is confirmed."""
    seq = ["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.1-1", "1.1-0→0.2-0"]
    plain, doctored = tmp_path / "plain.npz", tmp_path / "doctored.npz"
    truth = synthesize(seq, plain, seed=0, noise=NoiseModel.none(), options=ScriptOptions(seed=0, **FAST),
                       kit=KIT).symbols
    first = symbols_from_recording(plain, kit=KIT).events[0].frame
    paint_out(plain, doctored, "0.0", first + 3, truth)
    assert symbols_from_recording(doctored, kit=KIT).symbols == truth


def _paint(depth: np.ndarray, rgb: np.ndarray, mask: np.ndarray, part: int, under: int) -> None:
    """The pixels of mask label `part` (and its blended rim) take the depth and colour of the pixels of
    label `under` beside them (medians): the part is not seen, what lies under it is."""
    region = mask == part
    if not region.any():
        return
    vv, uu = np.nonzero(region)
    yy, xx = np.mgrid[:mask.shape[0], :mask.shape[1]]
    ring = (mask == under) & (np.abs(yy - vv.mean()) < 15) & (np.abs(xx - uu.mean()) < 15)
    box = np.zeros_like(region)
    box[max(vv.min() - 1, 0):vv.max() + 2, max(uu.min() - 1, 0):uu.max() + 2] = True
    painted = region | (box & ~ring & (mask == under))
    depth[painted] = np.median(depth[ring])
    rgb[painted] = np.median(rgb[ring], axis=0)


def test_a_joined_screw_missed_does_not_take_a_new_screw_far_away(tmp_path):
    """A screw in the hole of a bar seen where it was cannot have moved (it would have to leave the hole):
    when its detection fails just as a new screw appears elsewhere, the new one is a new screw, not the
    joined one carried off (whose track would then come back as a third screw and its connections with it).
    Here the loose screws are never seen (as on a table of their colour) and the first screw is painted out
    (the bar's depth and colour) for three frames from the one the second screw is put in."""
    seq = ["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.1-1", "1.1-0→0.2-0"]
    plain, doctored = tmp_path / "plain.npz", tmp_path / "doctored.npz"
    truth = synthesize(seq, plain, seed=0, noise=NoiseModel.none(), options=ScriptOptions(seed=0, **FAST),
                       kit=KIT).symbols
    with open_recording(plain) as rec:
        header, frame_truth = rec.header, rec.truth()
        ids = {o["id"]: o["mask_id"] for o in header["objects"]}
        frames, placed = [], None
        for i in range(rec.frames):
            depth, rgb = (a.copy() for a in rec.frame(i))
            mask = rec.mask(i)
            joined = {c.split("→")[0].split("-")[0] for c in frame_truth[i]["connections"]}
            for o in header["objects"]:
                if o["kind"] == "screw" and o["id"] not in joined:
                    _paint(depth, rgb, mask, o["mask_id"], 0)
            if placed is None and seq[2] in frame_truth[i]["connections"]:
                placed = i
            if placed is not None and i <= placed + 2:
                _paint(depth, rgb, mask, ids["1.0"], ids["0.1"])
            frames.append((depth, rgb, mask))
    write_recording(doctored, header, frames, truth=frame_truth)
    assert symbols_from_recording(doctored, kit=KIT).symbols == truth     # main: 1.0-0→0.2-0 for the last two


def test_synth_cli_noise_preset_and_scene_options(tmp_path, capsys):
    seq = tmp_path / "seq.txt"
    seq.write_text('"1.0-0→0.0-0" "1.0-0→0.1-0"\n', encoding="utf-8")
    out = tmp_path / "k.npz"
    assert main(["vision", "synth", str(seq), "-o", str(out), "--noise", "kinect-v1", "--registration", "2,1",
                 "--table-colour", "150,110,70", "--parts-gap", "0.004", "--no-hand", "--carry-frames", "1",
                 "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out)["frames"] > 0
    from vision import open_recording
    with open_recording(out) as rec:
        noise = rec.header["noise"]
        assert noise["correlation_window"] == 9 and noise["registration"] == [2.0, 1.0]
        assert rec.header["table_colour"] == [150.0, 110.0, 70.0]
    assert main(["vision", "synth", str(seq), "-o", str(out), "--table-colour", "red", "--format", "json"]) == 1
    assert json.loads(capsys.readouterr().out)["diagnostics"][0]["code"] == "E814"
