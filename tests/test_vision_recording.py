"""The recording format (docs/recordings.md): round trip, and clear errors for damaged files."""
from __future__ import annotations

import io
import json
import zipfile

import numpy as np
import pytest

from dsl.core.diagnostics import MgError
from mgc.cli import main
from vision.recording import FORMAT, VERSION, open_recording, write_recording

H, W = 12, 16


def _frames(n):
    rng = np.random.default_rng(0)
    for _ in range(n):
        yield (rng.integers(0, 3000, (H, W)).astype(np.uint16), rng.integers(0, 255, (H, W, 3)).astype(np.uint8),
               np.zeros((H, W), np.uint8))


def _header(n):
    return {"frames": n, "width": W, "height": H, "intrinsics": {"fx": 10.0, "fy": 10.0, "cx": 7.5, "cy": 5.5}}


@pytest.fixture()
def recording(tmp_path):
    path = tmp_path / "rec.npz"
    write_recording(path, _header(3), _frames(3), truth=[{"connections": []}] * 3)
    return path


def test_round_trip_and_header(recording):
    with open_recording(recording) as rec:
        assert rec.header["format"] == FORMAT and rec.header["version"] == VERSION
        assert rec.frames == 3 and rec.shape == (H, W)
        frames = list(rec)
        assert len(frames) == 3 and frames[0][0].dtype == np.uint16 and frames[0][1].shape == (H, W, 3)
        expected = next(_frames(1))
        assert np.array_equal(frames[0][0], expected[0]) and np.array_equal(frames[0][1], expected[1])
        assert rec.truth() == [{"connections": []}] * 3
        assert rec.mask(2).shape == (H, W)
    assert not list(recording.parent.glob(".rec.npz.*"))  # no temporary left behind


def test_frame_count_mismatch_leaves_no_file(tmp_path):
    with pytest.raises(ValueError):
        write_recording(tmp_path / "bad.npz", _header(5), _frames(2))
    assert list(tmp_path.iterdir()) == []


def _error(path) -> str:
    with pytest.raises(MgError) as exc:
        with open_recording(path) as rec:
            for i in range(rec.frames):
                rec.frame(i)
    d = exc.value.diagnostics[0]
    assert d.code == "E810" and d.span.file == str(path)
    return d.message


def test_truncated_recording_is_a_clear_error(recording, tmp_path):
    data = recording.read_bytes()
    cut = tmp_path / "cut.npz"
    cut.write_bytes(data[: len(data) // 2])
    assert "truncated" in _error(cut)


def test_corrupt_frame_is_located(recording, tmp_path):
    data = bytearray(recording.read_bytes())
    with zipfile.ZipFile(io.BytesIO(bytes(data))) as zf:
        info = zf.getinfo("rgb_000001.npy")
    start = info.header_offset + 30 + len(info.filename) + 20
    for k in range(start, start + 40):
        data[k] ^= 0x5A
    bad = tmp_path / "bad.npz"
    bad.write_bytes(bytes(data))
    message = _error(bad)
    assert "rgb_000001.npy" in message and "frame 1" in message


def test_not_a_recording(tmp_path):
    text = tmp_path / "text.npz"
    text.write_text("hello", encoding="utf-8")
    assert "truncated or not an .npz" in _error(text)
    other = tmp_path / "other.npz"
    np.savez(other, header=np.frombuffer(json.dumps({"format": "else"}).encode(), np.uint8))
    assert "not an mgc-rgbd recording" in _error(other)
    newer = tmp_path / "newer.npz"
    np.savez(newer, header=np.frombuffer(json.dumps(dict(_header(0), format=FORMAT, version=VERSION + 1))
                                         .encode(), np.uint8))
    assert "newer" in _error(newer)
    missing = tmp_path / "missing.npz"
    np.savez(missing, header=np.frombuffer(json.dumps(dict(_header(2), format=FORMAT, version=1)).encode(),
                                           np.uint8))
    assert "depth_000000.npy" in _error(missing)


def test_pickled_member_is_refused(tmp_path):
    evil = tmp_path / "evil.npz"
    np.savez(evil, header=np.array([{"format": FORMAT}], dtype=object))
    assert "pickled" in _error(evil)


def test_cli_reports_corrupt_recording_without_traceback(recording, tmp_path, capsys):
    cut = tmp_path / "cut.npz"
    cut.write_bytes(recording.read_bytes()[:100])
    assert main(["vision", str(cut), "--format", "json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["diagnostics"][0]["code"] == "E810" and out["diagnostics"][0]["file"] == str(cut)


def test_a_recording_without_a_table_is_a_clear_error(tmp_path, capsys):
    path = tmp_path / "dark.npz"
    frames = [(np.zeros((48, 64), np.uint16), np.zeros((48, 64, 3), np.uint8), None)]
    header = {"frames": 1, "width": 64, "height": 48,
              "intrinsics": {"fx": 52.5, "fy": 52.5, "cx": 31.5, "cy": 23.5}}
    write_recording(path, header, frames)
    assert main(["vision", str(path), "--format", "json"]) == 1
    d = json.loads(capsys.readouterr().out)["diagnostics"][0]
    assert d["code"] == "E815" and d["file"] == str(path) and "frame 0" in d["message"]


def test_cli_unwritable_output_is_a_diagnostic(tmp_path, capsys):
    seq = tmp_path / "seq.txt"
    seq.write_text('"1.0-0→0.0-0"\n', encoding="utf-8")
    blocker = tmp_path / "file"
    blocker.write_text("", encoding="utf-8")
    assert main(["vision", "synth", str(seq), "-o", str(blocker / "rec.npz"), "--format", "json"]) == 1
    d = json.loads(capsys.readouterr().out)["diagnostics"][0]
    assert d["code"] == "E816" and d["file"] == str(blocker / "rec.npz")
