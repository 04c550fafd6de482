"""RGBD recordings of assembly demonstrations → connection symbol strings (seed 001, Section IV).

Public API:

* `symbols_from_recording(path) -> Result` and `symbols_from_recordings(paths, jobs=None,
  progress=None) -> list[Result]` — the pipeline (`vision.pipeline`).
* `synthesize(sequence, path, seed=…, noise=…, camera=…, options=…)` — synthetic Kinect-like recordings
  with ground truth (`vision.synth`), `read_sequence(path)` for SEQUENCE.txt files.
* `open_recording(path)` — the recording format (`vision.recording`, docs/recordings.md).
* `import_recording(source, output)` — TUM RGB-D folders, PNG pairs, ROS 1/2 bags in (`vision.importers`).
* `evaluate(count, seed, kit=…, noise=…)` — random assemblies recorded and read back (`vision.evaluate`).

Public names:

- `CameraPose`: Where the camera hangs
- `Intrinsics`: Pinhole intrinsics in pixels (the Kinect's by default) and the image size
- `NoiseModel`: the synthetic recordings' depth, colour and lighting noise
- `PipelineOptions`: Tuning of the pipeline (never of the noise model)
- `Recording`: an open recording: header, frames, ground truth
- `Result`: Symbols of one recording, with how long each stage took
- `ScriptOptions`: Timing of the scripted demonstration, in frames, and the seed of its random placements
- `SynthSummary`: what `synthesize` wrote: path, frames, the true symbols
- `open_recording`: Open and check a recording
- `random_sequence`: A random connected assembly of `bars` (inclusive range) default bars as a canonical symbol string
- `read_sequence`: The demonstration in a SEQUENCE.txt file (symbols in the Fig
- `symbols_from_recording`: Run the pipeline over every frame of a recording
- `symbols_from_recordings`: Symbols of many recordings, in parallel
- `synthesize`: Write a recording of one scripted demonstration of `sequence`
- `DebugWriter`: Receives every frame's view
- `import_recording`: Convert a TUM RGB-D folder, PNG pairs or a ROS 1/2 bag into a recording
- `ImportSummary`: What `import_recording` converted
- `parse_intrinsics`: ``"FX,FY,CX,CY"`` → four numbers with positive focal lengths
- `evaluate`: Random assemblies recorded with a noise model and read back, compared with the truth
- `evaluation_summary`: Exact-string rate, missed/extra/misordered symbols and fps of an evaluation
- `Outcome`: One evaluated recording: truth, found string, condition
- `PRESETS`: Names of the noise presets (`NoiseModel.preset`)
"""
from __future__ import annotations

from .api import symbols_from_recording, symbols_from_recordings
from .camera import CameraPose, Intrinsics
from .debug import DebugWriter
from .evaluate import evaluate, Outcome, summary as evaluation_summary
from .importers import import_recording, ImportSummary, parse_intrinsics
from .noise import NoiseModel, PRESETS
from .pipeline import PipelineOptions
from .result import Result
from .recording import open_recording, Recording
from .scene import random_sequence, ScriptOptions
from .synth import read_sequence, synthesize, SynthSummary

__all__ = [
    "CameraPose", "DebugWriter", "evaluate", "evaluation_summary", "import_recording", "ImportSummary", "Outcome",
    "parse_intrinsics", "PRESETS", "Intrinsics", "NoiseModel", "open_recording", "PipelineOptions",
    "random_sequence", "read_sequence", "Recording", "Result", "ScriptOptions", "symbols_from_recording",
    "symbols_from_recordings", "synthesize", "SynthSummary",
]
