"""RGBD recordings of assembly demonstrations → connection symbol strings (seed 001, Section IV).

Public API:

* `symbols_from_recording(path) -> Result` and `symbols_from_recordings(paths, jobs=None, cluster=None,
  progress=None) -> list[Result]` — the pipeline (`vision.pipeline`).
* `synthesize(sequence, path, seed=…, noise=…, camera=…, options=…)` — synthetic Kinect-like recordings
  with ground truth (`vision.synth`), `read_sequence(path)` for SEQUENCE.txt files.
* `open_recording(path)` — the recording format (`vision.recording`, docs/recordings.md).
"""
from vision.api import symbols_from_recording, symbols_from_recordings
from vision.camera import CameraPose, Intrinsics
from vision.noise import NoiseModel
from vision.pipeline import PipelineOptions, Result
from vision.recording import Recording, open_recording
from vision.scene import ScriptOptions, random_sequence
from vision.synth import SynthSummary, read_sequence, synthesize

__all__ = [
    "CameraPose", "Intrinsics", "NoiseModel", "PipelineOptions", "Recording", "Result", "ScriptOptions",
    "SynthSummary", "open_recording", "random_sequence", "read_sequence", "symbols_from_recording",
    "symbols_from_recordings", "synthesize",
]
