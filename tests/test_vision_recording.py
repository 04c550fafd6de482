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
    assert d["code"] == "E011" and d["file"] == str(blocker / "rec.npz")  # the one writer's code for outputs


def _with_header(tmp_path, name, **changes):
    path = tmp_path / name
    header = dict(_header(1), **changes)
    write_recording(path, header, _frames(1))
    return path


@pytest.mark.parametrize("change, text", [
    ({"intrinsics": {"fx": 0.0, "fy": 10.0, "cx": 7.5, "cy": 5.5}}, "intrinsics.fx"),
    ({"intrinsics": {"fx": 10.0, "fy": float("nan"), "cx": 7.5, "cy": 5.5}}, "intrinsics.fy"),
    ({"intrinsics": {"fx": 10.0, "fy": 10.0, "cx": 1e9, "cy": 5.5}}, "intrinsics.cx"),
    ({"width": 99999}, "'width'"),
    ({"frames": -1}, "'frames'"),
])
def test_unusable_header_is_E817_before_anything_is_allocated(tmp_path, change, text, capsys):
    path = tmp_path / "bad.npz"
    header = dict(_header(1), format=FORMAT, version=VERSION, **change)
    np.savez(path, header=np.frombuffer(json.dumps(header).encode(), np.uint8))
    assert main(["vision", str(path), "--format", "json"]) == 1
    d = json.loads(capsys.readouterr().out)["diagnostics"][0]
    assert d["code"] == "E817" and text in d["message"] and d["file"] == str(path)


def test_member_claiming_a_huge_array_is_E818_without_allocating(tmp_path, capsys):
    """A depth member whose .npy header claims 99999 × 99999 (18.6 GiB) is refused from its header."""
    path = tmp_path / "huge.npz"
    header = dict(_header(1), format=FORMAT, version=VERSION)
    fake = io.BytesIO()
    np.lib.format.write_array_header_1_0(fake, {"descr": "<u2", "fortran_order": False, "shape": (99999, 99999)})
    with zipfile.ZipFile(path, "w") as zf:
        with zf.open("header.npy", "w") as fh:
            np.lib.format.write_array(fh, np.frombuffer(json.dumps(header).encode(), np.uint8))
        zf.writestr("depth_000000.npy", b"\x93NUMPY" + fake.getvalue()[6:] + b"\0" * 64)
        with zf.open("rgb_000000.npy", "w") as fh:
            np.lib.format.write_array(fh, np.zeros((H, W, 3), np.uint8))
    assert main(["vision", str(path), "--format", "json"]) == 1
    d = json.loads(capsys.readouterr().out)["diagnostics"][0]
    assert d["code"] == "E818" and "depth_000000.npy" in d["message"] and "frame 0" in d["message"]
    with open_recording(path) as rec:                      # the right shape and a wrong dtype: E818 too
        assert rec.frames == 1
    wrong = tmp_path / "wrong.npz"
    with zipfile.ZipFile(wrong, "w") as zf:
        with zf.open("header.npy", "w") as fh:
            np.lib.format.write_array(fh, np.frombuffer(json.dumps(header).encode(), np.uint8))
        for name, array in (("depth_000000", np.zeros((H, W), np.float64)), ("rgb_000000", np.zeros((H, W, 3), np.uint8))):
            with zf.open(name + ".npy", "w") as fh:
                np.lib.format.write_array(fh, array)
    assert "float64" in _error_code(wrong, "E818")


def _error_code(path, code) -> str:
    with pytest.raises(MgError) as exc:
        with open_recording(path) as rec:
            rec.frame(0)
    assert exc.value.diagnostics[0].code == code
    return exc.value.diagnostics[0].message


def test_text_diagnostics_on_a_binary_file_print_no_bytes(recording, tmp_path, capsys):
    cut = tmp_path / "cut.npz"
    cut.write_bytes(recording.read_bytes()[:200])
    assert main(["vision", str(cut)]) == 1
    err = capsys.readouterr().err
    assert "error[E810]" in err and "PK" not in err and "\ufffd" not in err and len(err.splitlines()) == 1


def test_learn_rgbd_reports_recordings_without_symbols(tmp_path, capsys):
    path = tmp_path / "table.npz"
    frames = [(np.full((120, 160), 1000, np.uint16), np.full((120, 160, 3), 180, np.uint8), None)] * 3
    write_recording(path, {"frames": 3, "width": 160, "height": 120,
                           "intrinsics": {"fx": 131.0, "fy": 131.0, "cx": 79.5, "cy": 59.5}}, frames)
    assert main(["learn", "--rgbd", str(path), "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [w["code"] for w in out["warnings"]] == ["W820"] and out["warnings"][0]["file"] == str(path)
    assert main(["learn", "--rgbd", str(path), "--strict", "--format", "json"]) == 1
    d = json.loads(capsys.readouterr().out)["diagnostics"][0]
    assert d["code"] == "E820" and d["file"] == str(path)
