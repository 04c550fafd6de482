"""``replay.html``: a 3D replay of what the arm did — arm, gripper, parts and scene — that plays offline.

`write_replay` builds the scene of `mgc.scene3d` in a viser server bound to 127.0.0.1 (never contacted by
anyone; it is how viser records), records one frame per `FRAME_PERIOD` of the trajectory (link poses from
`kinematics.fk`, object poses, the action under way as a caption) with viser's scene serializer, and writes
the result as one self-contained HTML file: viser's bundled client with the recording embedded — play/pause,
a time field, a scrub bar and playback speed — plus a timeline of the actions (or parse tokens) with their
times, which seeks the replay when clicked. Nothing is fetched from the network. `mgc replay DIR` opens it
in a browser through a local server (`serve_replay`), for browsers that refuse file:// pages.

The recording's frame times are kept in the page (``<script id="mgc-replay" type="application/json">``:
``frame_times``, ``timeline``, ``links``) so a reader — or a test — can map a time to the configuration the
viewer shows.
"""
from __future__ import annotations

import contextlib
import html
import io
import json
import os
import socket
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from dsl.core import atomic_write
from kinematics import Geometry, Model

from mgc.scene3d import OBJECT_COLOUR, Scene3D

FRAME_PERIOD = 1.0 / 25.0
"""Seconds of trajectory between two recorded frames (25 per second: smooth, and a 60 s run stays a few MB)."""


CAMERA_POSITION = (1.5, -1.3, 1.0)
"""Where the replay's camera starts (m, world): in front of the arm, to its right, looking down at the table."""

CAMERA_LOOK_AT = (0.4, 0.0, 0.15)
"""The point the camera looks at: the middle of the arm's workspace on the table."""


@dataclass(frozen=True, eq=False)
class ReplayObject:
    """An object of the replay: its shape, colour, and its pose at every sample (K, 4, 4)."""

    geometry: Geometry
    poses: np.ndarray
    colour: tuple[int, int, int] = OBJECT_COLOUR


@dataclass(frozen=True, eq=False)
class Replay:
    """What a replay shows: the robot (`model`, from `urdf`), samples (`times` (K,), `q` (K, dof)), the
    objects, and the timeline — (start, end, label) of each action or parse token."""

    model: Model
    urdf: Path
    times: np.ndarray
    q: np.ndarray
    objects: Mapping[str, ReplayObject] = field(default_factory=dict)
    timeline: Sequence[tuple[float, float, str]] = ()
    title: str = "mgc replay"
    package_dirs: Sequence[str | os.PathLike] = ()


def frame_indices(times: np.ndarray, period: float = FRAME_PERIOD) -> np.ndarray:
    """The samples recorded as frames: the first sample at or after each multiple of `period`, and the last."""
    times = np.asarray(times, dtype=float)
    if len(times) == 0:
        return np.zeros(0, dtype=int)
    marks = np.arange(times[0], times[-1] + 1e-12, period)
    picked = np.unique(np.searchsorted(times, marks - 1e-9))
    picked = picked[picked < len(times)]
    return np.unique(np.append(picked, len(times) - 1))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def record_html(replay: Replay) -> str:
    """The self-contained replay page (see the module docstring)."""
    import viser

    quiet = io.StringIO()
    with contextlib.redirect_stdout(quiet), contextlib.redirect_stderr(quiet):
        server = viser.ViserServer(host="127.0.0.1", port=_free_port(), verbose=False)
    try:
        server.initial_camera.position = CAMERA_POSITION
        server.initial_camera.look_at = CAMERA_LOOK_AT
        scene = Scene3D(server, replay.model, replay.urdf, package_dirs=replay.package_dirs)
        frames = frame_indices(replay.times)
        first = int(frames[0]) if len(frames) else 0
        for name, obj in replay.objects.items():
            scene.add_object(name, obj.geometry, obj.poses[first], obj.colour)
        if len(frames):
            scene.set_configuration(replay.q[first])
        serializer = server.get_scene_serializer()
        caption = None
        frame_times = []
        t0 = float(replay.times[first]) if len(frames) else 0.0
        previous = t0
        for k in frames:
            t = float(replay.times[k])
            serializer.insert_sleep(max(0.0, t - previous))
            previous = t
            scene.set_configuration(replay.q[k])
            for name, obj in replay.objects.items():
                scene.set_object_pose(name, obj.poses[k])
            label = _label_at(replay.timeline, t)
            if label != caption:
                scene.set_caption(label)
                caption = label
            frame_times.append(round(t - t0, 6))
        serializer.insert_sleep(FRAME_PERIOD)
        page = serializer.as_html()
    finally:
        with contextlib.redirect_stdout(quiet), contextlib.redirect_stderr(quiet):
            server.stop()
    meta = {"title": replay.title, "frame_times": frame_times, "links": list(replay.model.links),
            "timeline": [{"start": round(a - t0, 4), "end": round(b - t0, 4), "label": s} for a, b, s in replay.timeline]}
    return _with_timeline(page, meta)


def _label_at(timeline: Sequence[tuple[float, float, str]], t: float) -> str:
    current = ""
    for start, end, label in timeline:
        if start <= t + 1e-9:
            current = label if t <= end + 1e-9 else current
    return current


def _with_timeline(page: str, meta: dict) -> str:
    """Viser's page with the title, the replay's data and a clickable timeline of the actions injected."""
    rows = "".join(
        f'<li data-start="{e["start"]}"><span>{e["start"]:.2f}–{e["end"]:.2f} s</span> {html.escape(e["label"])}</li>'
        for e in meta["timeline"])
    data = json.dumps(meta).replace("</", "<\\/")
    overlay = f"""
<script id="mgc-replay" type="application/json">{data}</script>
<style>
#mgc-timeline {{ position: fixed; top: 0.6em; right: 0.6em; z-index: 20; max-height: 45vh; overflow: auto;
  background: rgba(255,255,255,0.88); border-radius: 6px; padding: 0.4em 0.7em; font: 12px/1.45 sans-serif;
  box-shadow: 0 1px 6px rgba(0,0,0,0.2); }}
#mgc-timeline h1 {{ font-size: 13px; margin: 0 0 0.2em 0; }}
#mgc-timeline ol {{ margin: 0; padding-left: 1.3em; }}
#mgc-timeline li {{ cursor: pointer; }}
#mgc-timeline li span {{ color: #666; font-variant-numeric: tabular-nums; }}
</style>
<div id="mgc-timeline"><h1>{html.escape(meta["title"])}</h1><ol>{rows}</ol></div>
<script>
document.getElementById("mgc-timeline").addEventListener("click", function (event) {{
  var item = event.target.closest("li"); if (!item) return;
  var field = document.querySelector("input.mantine-NumberInput-input");
  if (!field) return;
  var setter = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, "value").set;
  setter.call(field, item.dataset.start); field.dispatchEvent(new Event("input", {{ bubbles: true }}));
}});
</script>
"""
    page = page.replace("<title>Viser</title>", f"<title>{html.escape(meta['title'])}</title>", 1)
    at = page.rfind("</body>")
    return page[:at] + overlay + page[at:] if at >= 0 else page + overlay


def write_replay(replay: Replay, path: str | os.PathLike) -> Path:
    """Write ``replay.html`` (atomically) and return its path."""
    path = Path(path)
    atomic_write(path, record_html(replay))
    return path


def serve_replay(folder: str | os.PathLike, port: int = 0, open_browser: bool = True) -> None:
    """Serve `folder` (with its ``replay.html``) on 127.0.0.1 until interrupted, and open the page."""
    import functools
    import http.server
    import webbrowser

    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(folder))
    with http.server.ThreadingHTTPServer(("127.0.0.1", port), handler) as httpd:
        url = f"http://127.0.0.1:{httpd.server_address[1]}/replay.html"
        print(f"serving {folder} at {url} (Ctrl-C stops)", flush=True)
        if open_browser:
            webbrowser.open(url)
        try:
            httpd.serve_forever()
        except KeyboardInterrupt:
            pass
