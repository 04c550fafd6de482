"""Real recordings in (issue 18, item 4): a generated recording exported as a TUM RGB-D folder, PNG pairs, a ROS 1
bag and a ROS 2 bag (tests/rgbd_export.py) and brought back with `mgc vision import` gives the same symbols."""
from __future__ import annotations

import json

import numpy as np
import pytest

import grammars
from dsl.assembly import load_kit
from dsl.core import MgError
from mgc.cli import main
from rgbd_export import TOPICS, export_png_pairs, export_ros_bag, export_tum
from seed_fig8 import FAST_SCRIPT, FIG8
from vision import ScriptOptions, import_recording, open_recording, symbols_from_recording, synthesize
from vision.importers import associate, depth_to_mm

KIT = load_kit(grammars.path("kit.json"))


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    folder = tmp_path_factory.mktemp("import")
    path = folder / "fig8.npz"
    truth = synthesize(FIG8[0], path, seed=3, options=ScriptOptions(seed=3, **FAST_SCRIPT), kit=KIT).symbols
    return folder, path, truth


@pytest.mark.parametrize("kind", ["tum", "png", "ros1", "ros2"])
def test_exported_and_imported_recording_gives_the_same_symbols(generated, kind, capsys):
    folder, path, truth = generated
    source = {"tum": lambda: export_tum(path, folder / "tum"),
              "png": lambda: export_png_pairs(path, folder / "png"),
              "ros1": lambda: export_ros_bag(path, folder / "rec.bag", ros1=True),
              "ros2": lambda: export_ros_bag(path, folder / "ros2", ros1=False, depth_metres=True)}[kind]()
    out = folder / f"{kind}.npz"
    assert main(["vision", "import", str(source), "-o", str(out), "--format", "json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    with open_recording(path) as original, open_recording(out) as imported:
        assert summary["kind"] == kind and summary["frames"] == original.frames == imported.frames
        assert imported.header["intrinsics"] == original.header["intrinsics"]
        for i in (0, original.frames // 2):
            d0, c0 = original.frame(i)
            d1, c1 = imported.frame(i)
            assert np.array_equal(d0, d1) and np.array_equal(c0, c1)
        assert np.allclose(imported.stamps(), original.stamps(), atol=2e-3)
    if kind.startswith("ros"):
        assert summary["topics"] == list(TOPICS)
    assert symbols_from_recording(out, kit=KIT).symbols == truth


def test_topics_and_intrinsics_options(generated, capsys):
    folder, path, _ = generated
    bag = export_ros_bag(path, folder / "opts.bag", ros1=True)
    out = folder / "opts.npz"
    assert main(["vision", "import", str(bag), "-o", str(out), "--topics", f"{TOPICS[0]},{TOPICS[1]}",
                 "--intrinsics", "500,501,320,240", "--format", "json"]) == 0
    k = json.loads(capsys.readouterr().out)["intrinsics"]
    assert (k["fx"], k["fy"], k["cx"], k["cy"]) == (500, 501, 320, 240)
    assert main(["vision", "import", str(bag), "-o", str(out), "--topics", "/nope,/none", "--format", "json"]) == 1
    d = json.loads(capsys.readouterr().out)["diagnostics"][0]
    assert d["code"] == "E819" and "/nope" in d["message"]
    assert main(["vision", "import", str(bag), "-o", str(out), "--intrinsics", "0,1,2,3", "--format", "json"]) == 1
    assert json.loads(capsys.readouterr().out)["diagnostics"][0]["file"] == "<command line>"


@pytest.mark.parametrize("given", ["500,500,5000,240", "500,500,320,1e308", "1e9,500,320,240"])
def test_intrinsics_the_reader_refuses_are_refused_at_import(generated, given, capsys):
    """No import writes a recording that `open_recording` rejects (E817); an earlier output stays as it was."""
    folder, path, _ = generated
    source = export_tum(path, folder / f"tum-{given.replace(',', '_')}")
    out = folder / "refused.npz"
    out.write_bytes(b"earlier")
    assert main(["vision", "import", str(source), "-o", str(out), "--intrinsics", given, "--format", "json"]) == 1
    d = json.loads(capsys.readouterr().out)["diagnostics"][0]
    assert (d["code"], d["file"]) == ("E817", "<command line>")
    assert out.read_bytes() == b"earlier"


def test_bad_sources_are_diagnostics(tmp_path):
    with pytest.raises(MgError, match="no such file"):
        import_recording(tmp_path / "missing", tmp_path / "o.npz")
    (tmp_path / "empty").mkdir()
    with pytest.raises(MgError, match="not a recording folder"):
        import_recording(tmp_path / "empty", tmp_path / "o.npz")
    tum = tmp_path / "tum"
    tum.mkdir()
    (tum / "rgb.txt").write_text("# c\n0.0 rgb/0.png\n", encoding="utf-8")
    (tum / "depth.txt").write_text("0.0 depth/0.png\nnot-a-time x\n", encoding="utf-8")
    with pytest.raises(MgError) as exc:
        import_recording(tum, tmp_path / "o.npz")
    d = exc.value.diagnostics[0]
    assert d.code == "E819" and d.span.file.endswith("depth.txt") and d.span.line == 2
    (tum / "depth.txt").write_text("0.0 ../../etc/passwd\n", encoding="utf-8")
    with pytest.raises(MgError, match="outside the folder"):
        import_recording(tum, tmp_path / "o.npz")
    assert not (tmp_path / "o.npz").exists()


def _png_claiming(path, width, height):
    """A real 1×1 16-bit PNG whose IHDR then claims `width`×`height` (with a valid CRC, so only the size lies)."""
    import struct
    import zlib

    import cv2
    ok, data = cv2.imencode(".png", np.zeros((1, 1), np.uint16))
    data = bytearray(data.tobytes())
    ihdr = bytes(data[12:16]) + struct.pack(">II", width, height) + bytes(data[24:29])
    data[12:29] = ihdr
    data[29:33] = struct.pack(">I", zlib.crc32(ihdr) & 0xFFFFFFFF)
    path.write_bytes(bytes(data))


def test_an_image_header_claiming_a_huge_size_is_refused_before_decoding(tmp_path, capsys):
    tum = tmp_path / "tum"
    for sub in ("rgb", "depth"):
        (tum / sub).mkdir(parents=True)
    (tum / "rgb.txt").write_text("0.0 rgb/0.png\n", encoding="utf-8")
    (tum / "depth.txt").write_text("0.0 depth/0.png\n", encoding="utf-8")
    (tum / "camera.json").write_text('{"fx": 50, "fy": 50, "cx": 0.5, "cy": 0.5}', encoding="utf-8")
    _png_claiming(tum / "rgb" / "0.png", 1, 1)
    _png_claiming(tum / "depth" / "0.png", 30000, 30000)   # under OpenCV's own limit: it would allocate 1.8 GB
    assert main(["vision", "import", str(tum), "-o", str(tmp_path / "o.npz")]) == 1
    err = capsys.readouterr().err
    assert "depth/0.png:1:1: error[E819]: its header claims" in err and "8192" in err
    (tum / "depth" / "0.png").unlink()
    assert main(["vision", "import", str(tum), "-o", str(tmp_path / "o.npz")]) == 1
    err = capsys.readouterr().err
    assert "no such image file" in err and "WARN" not in err        # no decoder noise on stderr
    assert not (tmp_path / "o.npz").exists()


def test_association_and_depth_units():
    assert associate([0.0, 0.033, 0.066, 0.1], [0.034, 0.002, 0.5]) == [(0, 1), (1, 0)]
    metres = np.array([[1.0, np.nan], [0.5, 2.0]], np.float32)
    assert depth_to_mm(metres, 1.0).tolist() == [[1000, 0], [500, 2000]]
    assert depth_to_mm(np.array([[5000, 2500]], np.uint16), 5000).tolist() == [[1000, 500]]
