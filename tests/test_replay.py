"""The 3D replay (`mgc.replay`, `mgc.scene3d`): replay.html written by `mgc run/simulate --out`, offline, and —
in headless Chromium when it is installed — the viewer's link poses at a time equal FK of the trajectory."""
from __future__ import annotations

import json
import re
import time
from pathlib import Path

import numpy as np
import pytest

import browser  # tests/browser.py

import grammars
from kinematics import fk, load_urdf
from mgc.cli import main
from mgc.replay import FRAME_PERIOD, frame_indices

PICK_UP = str(grammars.path("pick_up.mg"))
COMMAND = "robot pick up the wooden block from the ground"



def replay_meta(page: str) -> dict:
    found = re.search(r'<script id="mgc-replay" type="application/json">(.*?)</script>', page, re.S)
    assert found, "replay.html carries its frame times"
    return json.loads(found.group(1).replace("<\\/", "</"))


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("run")
    assert main(["run", PICK_UP, COMMAND, "--out", str(out), "--no-progress", "--format", "json"]) == 0
    return out


def test_frame_indices_take_one_sample_per_period_and_the_last():
    times = np.arange(0, 101) / 100.0                       # 100 Hz for one second
    picked = frame_indices(times)
    assert picked[0] == 0 and picked[-1] == 100 and np.all(np.diff(times[picked]) <= FRAME_PERIOD + 0.011)
    assert len(frame_indices(np.zeros(0))) == 0


def test_run_writes_a_self_contained_replay(run_dir):
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["files"]["replay"].endswith("replay.html")
    page = (run_dir / "replay.html").read_text()
    meta = replay_meta(page)
    assert [e["label"] for e in meta["timeline"]][:2] == ["GO_TO(block1)", "SEARCH(block1)"]
    assert meta["links"][:2] == ["world", "table"] and meta["frame_times"][0] == 0.0
    assert "__VISER_EMBED_DATA__" in page                  # the recording is inside the page
    assert not re.search(r'<script[^>]+src="https?:', page) and not re.search(r'<link[^>]+href="https?:', page)


@pytest.mark.slow
def test_replay_in_headless_chromium_shows_fk_of_the_trajectory(run_dir):
    sync = browser.playwright_sync()
    page_path = run_dir / "replay.html"
    meta = replay_meta(page_path.read_text())
    log = json.loads((run_dir / "trajectory.json").read_text())
    model = load_urdf(grammars.path("robots", "lwa3.urdf"))
    times = np.array([s["time"] for s in log["samples"]])
    q = np.array([s["q"] for s in log["samples"]])
    frames = frame_indices(times)
    assert len(frames) == len(meta["frame_times"])
    with sync.sync_playwright() as p:
        window = p.chromium.launch(executable_path=browser.CHROMIUM,
                                    args=browser.CHROMIUM_FLAGS)
        try:
            page = window.new_page()
            page.set_default_timeout(180_000)          # a loaded machine renders slowly
            errors, remote = [], []
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.on("request", lambda r: remote.append(r.url) if not r.url.startswith(("file:", "data:", "blob:"))
                    else None)
            page.goto(page_path.as_uri())
            page.wait_for_function("() => window.__viserMutable && window.__viserMutable.nodeRefFromName['/robot/tcp']",
                                   timeout=180_000)
            field = page.locator("input.mantine-NumberInput-input")
            field.wait_for(timeout=180_000)
            for k in (len(frames) // 3, 2 * len(frames) // 3):
                t = 0.5 * (meta["frame_times"][k] + meta["frame_times"][k + 1])   # between two frames: frame k shows
                field.fill(f"{t:.3f}")
                expected = fk(model, q[frames[k]])
                deadline = time.time() + 60
                while True:
                    shown = page.evaluate("""() => {
                        const nodes = window.__viserMutable.nodeRefFromName, root = nodes[''];
                        root.updateWorldMatrix(true, true);
                        const inverse = root.matrixWorld.clone().invert(), out = {};
                        for (const [name, node] of Object.entries(nodes)) {
                            if (!/^\\/robot\\/[^/]+$/.test(name)) continue;
                            node.updateWorldMatrix(true, false);
                            out[name.slice(7)] = inverse.clone().multiply(node.matrixWorld).elements;
                        }
                        return out; }""")
                    gap = max(float(np.abs(np.array(shown[link]).reshape(4, 4).T - expected[i]).max())
                              for i, link in enumerate(model.links))
                    if gap < 1e-5 or time.time() > deadline:
                        break
                    time.sleep(0.2)
                assert gap < 1e-5, f"link poses in the viewer at t = {t:.3f} s differ from FK by {gap:.2e}"
            assert errors == [] and remote == []
        finally:
            window.close()


def test_scene_reads_visuals_with_meshes_and_materials_through_yourdfpy(tmp_path):
    from mgc.scene3d import _visuals

    from test_kin_urdf import TETRA

    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "tetra.obj").write_text(TETRA)
    (tmp_path / "r.urdf").write_text("""<robot name="r">
  <material name="red"><color rgba="1 0 0 1"/></material>
  <link name="base">
    <visual><geometry><mesh filename="meshes/tetra.obj" scale="2 2 2"/></geometry><material name="red"/></visual>
    <visual><origin xyz="0 0 1"/><geometry><box size="0.1 0.2 0.3"/></geometry></visual>
    <visual><geometry><mesh filename="package://absent/x.stl"/></geometry></visual>
  </link>
</robot>""")
    (mesh, colour), (box, none) = _visuals(tmp_path / "r.urdf", [])["base"]
    assert mesh.kind == "mesh" and mesh.faces.shape == (4, 3) and mesh.vertices.max() == pytest.approx(0.2)
    assert box.kind == "box" and box.size == (0.1, 0.2, 0.3) and box.origin[2, 3] == 1.0 and none is None
    assert colour in ((255, 0, 0), None)          # yourdfpy resolves named materials of the robot or not
