"""Synthetic Kinect-like recordings of scripted assembly demonstrations, with per-frame ground truth.

`synthesize` = `vision.scene.script` (what lies where) → `vision.render.Renderer` (z-buffer) →
`vision.noise.apply_noise` (the documented noise model) → `vision.recording.write_recording`.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Callable, Iterator, Sequence

import numpy as np

from dsl.assembly import Connection, Kit, canonical_symbols, parse_symbols

from vision.camera import CameraPose, Intrinsics
from vision.noise import NoiseModel, apply_noise, shift_image
from vision.recording import write_recording
from vision.render import HAND_ID, TABLE_COLOUR, Renderer
from vision.scene import Scene, ScriptOptions, script

RECORDING_FPS = 30.0


@dataclass(frozen=True)
class SynthSummary:
    path: str
    frames: int
    symbols: tuple[str, ...]

    def to_json(self) -> dict:
        return {"path": self.path, "frames": self.frames, "symbols": list(self.symbols)}


def read_sequence(path: str | os.PathLike) -> tuple[Connection, ...]:
    """The demonstration in a SEQUENCE.txt file (symbols in the Fig. 8 format, one line)."""
    from dsl.core import MgError, Span, error
    from dsl.frontend import decode_source

    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise MgError(f"cannot read sequence: {exc.strerror or exc}", Span.unknown(str(path)), code="E812") \
            from None
    text, problems = decode_source(data, str(path))        # E006 at the first byte that is not UTF-8
    if text is None:
        raise MgError(problems)
    lines = [(n, line) for n, line in enumerate(text.splitlines(), 1) if line.split("#", 1)[0].strip()]
    if len(lines) > 1:
        n = lines[1][0]
        raise MgError([error("E812", "a sequence file holds one demonstration on one line; found a second",
                             Span(str(path), n, 1, n, 2))])
    symbols = parse_symbols(text, str(path))
    if not symbols:
        raise MgError([error("E812", "the sequence file holds no symbol", Span(str(path), 1, 1, 1, 1))])
    return symbols


def frames_of(scene: Scene, kit: Kit, renderer: Renderer, noise: NoiseModel, seed: int
              ) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Rendered, noisy frames (depth mm uint16, rgb uint8, instance mask uint8 of the depth image).

    The colour of frame i is that of frame ``i − colour_lag`` (the first frame's for the first ones),
    shifted by the model's registration error."""
    rng = np.random.default_rng([seed, 7])
    late: list[np.ndarray] = []
    dx, dy = noise.registration
    for i, state in enumerate(scene.frames):
        depth, rgb, ids = renderer.render(state, scene.objects, kit, scene.shoulder)
        d, c = apply_noise(depth, rgb, i, renderer.intrinsics.fx, noise, rng)
        c = shift_image(c, dx, dy)
        if noise.colour_lag > 0:
            late.append(c)
            c = late[0]
            if len(late) > noise.colour_lag:
                late.pop(0)
        yield d, c, ids


def _counted(frames: Iterator, total: int, progress: Callable[[int, int], None]) -> Iterator:
    for i, frame in enumerate(frames):
        yield frame
        progress(i + 1, total)


E_OPTION = "E814"
"""A generator option out of its range."""


def _validate(noise: NoiseModel, camera: CameraPose, options: ScriptOptions,
              table_colour: tuple[float, float, float] = TABLE_COLOUR) -> None:
    from dsl.core import MgError

    checks = [
        (options.start_frames >= 0, "--start-frames must be 0 or more"),
        (options.idle_frames >= 0, "--idle-frames must be 0 or more"),
        (min(options.approach_frames, options.carry_frames, options.retract_frames) >= 1,
         "--approach-frames, --carry-frames and --retract-frames must be 1 or more"),
        (0.5 <= camera.height <= 2.5, "--camera-height must be between 0.5 and 2.5 m"),
        (abs(camera.tilt) <= math.radians(20), "--camera-tilt must be within ±20 degrees"),
        (min(noise.depth_sigma, noise.disparity_subpixel, noise.edge_threshold, noise.colour_sigma,
             noise.lighting, noise.lighting_gradient) >= 0, "noise options must not be negative"),
        (0 <= noise.edge_dropout <= 1 and 0 <= noise.dropout <= 1,
         "--edge-dropout and --dropout are probabilities between 0 and 1"),
        (noise.lighting < 1 and noise.lighting_period > 0,
         "--lighting must be below 1 and --lighting-period positive"),
        (1 <= noise.correlation_window <= 31, "--correlation-window must be between 1 and 31 pixels"),
        (min(noise.lateral_sigma, noise.min_range, noise.max_range) >= 0 and noise.baseline > 0,
         "--lateral-sigma, --min-range and --max-range must not be negative, the baseline positive"),
        (max(abs(noise.registration[0]), abs(noise.registration[1])) <= 32,
         "--registration must be within ±32 pixels"),
        (0 <= noise.colour_lag <= 10, "--colour-lag must be between 0 and 10 frames"),
        (len(table_colour) == 3 and all(0 <= c <= 255 for c in table_colour),
         "--table-colour is three numbers 0–255"),
        (options.parts_gap is None or 0 <= options.parts_gap <= 0.2, "--parts-gap must be 0–0.2 m"),
    ]
    for ok, message in checks:
        if not ok:
            raise MgError(message, code=E_OPTION)


def synthesize(sequence: Sequence[Connection | str], path: str | os.PathLike, *, seed: int = 0,
               noise: NoiseModel = NoiseModel(), camera: CameraPose = CameraPose(),
               options: ScriptOptions | None = None, kit: Kit,
               intrinsics: Intrinsics = Intrinsics(), kinds=None,
               table_colour: tuple[float, float, float] = TABLE_COLOUR,
               progress: Callable[[int, int], None] | None = None) -> SynthSummary:
    """Write a recording of one scripted demonstration of `sequence`; returns its ground-truth string.

    `kinds` maps bars (`dsl.assembly.ObjectId`) to kinds of the kit other than its default bar;
    `table_colour` is the table's sRGB colour; `progress(done, total)` is called after each frame."""
    options = options or ScriptOptions(seed=seed)
    _validate(noise, camera, options, table_colour)
    scene = script(sequence, kit, camera, intrinsics, options, kinds)
    renderer = Renderer.make(intrinsics, camera, table_colour)
    truth_symbols = canonical_symbols(scene.sequence, kit, dict(scene.objects))
    header = {
        "frames": len(scene.frames), "width": intrinsics.width, "height": intrinsics.height,
        "fps": RECORDING_FPS, "intrinsics": intrinsics.to_json(),
        "generator": "mgc vision synth", "seed": seed,
        "camera": {"height": camera.height, "tilt_deg": math.degrees(camera.tilt)},
        "table_colour": [float(c) for c in table_colour],
        "noise": noise.to_json(),
        "script": {k: getattr(options, k) for k in ("start_frames", "approach_frames", "carry_frames",
                                                    "retract_frames", "idle_frames", "hand")},
        "kit": os.path.basename(kit.source),
        "objects": [{"id": str(o), "kind": k, "mask_id": i + 1} for i, (o, k) in enumerate(scene.objects)],
        "hand_mask_id": HAND_ID,
        "sequence": list(scene.sequence),
        "truth_symbols": list(truth_symbols),
    }
    truth = [{"connections": list(f.connections), "symbol": f.symbol, "carried": list(f.carried),
              "hand": None if f.hand is None else [round(f.hand.x, 5), round(f.hand.y, 5),
                                                   round(f.hand.height, 5)],
              "poses": [[round(p.x, 6), round(p.y, 6), round(p.theta, 6), round(p.z, 6)] for p in f.poses]}
             for f in scene.frames]
    frames = frames_of(scene, kit, renderer, noise, seed)
    if progress is not None:
        frames = _counted(frames, len(scene.frames), progress)
    write_recording(path, header, frames, truth)
    return SynthSummary(str(path), len(scene.frames), truth_symbols)
