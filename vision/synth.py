"""Synthetic Kinect-like recordings of scripted assembly demonstrations, with per-frame ground truth.

`synthesize` = `vision.scene.script` (what lies where) → `vision.render.Renderer` (z-buffer) →
`vision.noise.apply_noise` (the documented noise model) → `vision.recording.write_recording`.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Iterator, Sequence

import numpy as np

from dsl.assembly import Connection, Kit, canonical_symbols, parse_symbols

from vision.camera import CameraPose, Intrinsics
from vision.noise import NoiseModel, apply_noise
from vision.recording import write_recording
from vision.render import HAND_ID, Renderer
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

    try:
        text = open(path, encoding="utf-8").read()
    except OSError as exc:
        raise MgError(f"cannot read sequence: {exc.strerror or exc}", Span.unknown(str(path)), code="E812") \
            from None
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
    """Rendered, noisy frames (depth mm uint16, rgb uint8, instance mask uint8)."""
    rng = np.random.default_rng([seed, 7])
    for i, state in enumerate(scene.frames):
        depth, rgb, ids = renderer.render(state, scene.objects, kit, scene.shoulder)
        d, c = apply_noise(depth, rgb, i, renderer.intrinsics.fx, noise, rng)
        yield d, c, ids


E_OPTION = "E814"
"""A generator option out of its range."""


def _validate(noise: NoiseModel, camera: CameraPose, options: ScriptOptions) -> None:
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
    ]
    for ok, message in checks:
        if not ok:
            raise MgError(message, code=E_OPTION)


def synthesize(sequence: Sequence[Connection | str], path: str | os.PathLike, *, seed: int = 0,
               noise: NoiseModel = NoiseModel(), camera: CameraPose = CameraPose(),
               options: ScriptOptions | None = None, kit: Kit,
               intrinsics: Intrinsics = Intrinsics(), kinds=None) -> SynthSummary:
    """Write a recording of one scripted demonstration of `sequence`; returns its ground-truth string.

    `kinds` maps bars (`dsl.assembly.ObjectId`) to kinds of the kit other than its default bar."""
    options = options or ScriptOptions(seed=seed)
    _validate(noise, camera, options)
    scene = script(sequence, kit, camera, intrinsics, options, kinds)
    renderer = Renderer.make(intrinsics, camera)
    truth_symbols = canonical_symbols(scene.sequence, kit, dict(scene.objects))
    header = {
        "frames": len(scene.frames), "width": intrinsics.width, "height": intrinsics.height,
        "fps": RECORDING_FPS, "intrinsics": intrinsics.to_json(),
        "generator": "mgc vision synth", "seed": seed,
        "camera": {"height": camera.height, "tilt_deg": math.degrees(camera.tilt)},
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
    write_recording(path, header, frames_of(scene, kit, renderer, noise, seed), truth)
    return SynthSummary(str(path), len(scene.frames), truth_symbols)
