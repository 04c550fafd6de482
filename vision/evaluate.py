"""An evaluation over random assemblies: random scenes recorded with a noise model, read back by the pipeline,
each string compared with the ground truth (`benchmarks/bench_vision.py --random N --seed S`).

A random condition (`random_condition`) draws, within the documented ranges (docs/recordings.md): an assembly
of 2–6 bars with screws at any hole (`vision.random_sequence`), the parts area packed with parts a few
millimetres apart or spread out, a table of any colour, the camera height, and the lighting. The
pipeline sees only the recording's depth, colour, intrinsics and timestamps; the comparison alone uses the
ground truth.
"""
from __future__ import annotations

import os
import tempfile
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np

from dsl.assembly import Kit, graph_from_symbols, same_assembly
from dsl.core import MgError

from vision.api import symbols_from_recording
from vision.camera import CameraPose
from vision.noise import NoiseModel
from vision.pipeline import PipelineOptions
from vision.scene import ScriptOptions, random_sequence
from vision.synth import synthesize

CAMERA_HEIGHTS = (0.8, 1.6)
"""Camera heights (m) drawn from; with a minimum range the lowest is 0.1 m beyond it."""
LIGHTING = (0.0, 0.45)
"""Amplitude of the brightness change over a recording (the default model's is 0.15)."""
LIGHTING_GRADIENT = (0.0, 0.3)
"""Brightness gradient across the image (the default model's is 0.1)."""
PARTS_GAP = (0.003, 0.012)
"""Gap (m) between neighbouring parts in a packed parts area (half the conditions; the others spread out)."""
BARS = (2, 6)
"""Bars per assembly (inclusive)."""
ATTEMPTS = 20
"""Assemblies drawn per condition before giving up when none fits in view."""


@dataclass(frozen=True)
class Condition:
    """One random recording's scene: what was built and how it was seen."""

    index: int
    sequence: tuple[str, ...]
    camera_height: float
    table_colour: tuple[int, int, int]
    lighting: float
    lighting_gradient: float
    parts_gap: float | None

    def to_json(self) -> dict:
        return {"index": self.index, "sequence": list(self.sequence), "camera_height": round(self.camera_height, 3),
                "table_colour": list(self.table_colour), "lighting": round(self.lighting, 3),
                "lighting_gradient": round(self.lighting_gradient, 3), "parts_gap": self.parts_gap}


@dataclass(frozen=True)
class Outcome:
    """The pipeline's string against the truth: exact, or how it differs."""

    condition: Condition
    truth: tuple[str, ...]
    found: tuple[str, ...]
    frames: int
    seconds: float
    error: str | None = None

    @property
    def exact(self) -> bool:
        return self.error is None and self.found == self.truth

    def breakdown(self, kit: Kit) -> dict:
        """Missed and extra symbols (multisets of canonical strings; a symbol missed early renumbers what
        follows, so it can count in both), and whether the same assembly came out in another order."""
        t, f = Counter(self.truth), Counter(self.found)
        misordered = False
        if not self.exact and self.error is None and len(self.found) == len(self.truth):
            try:
                misordered = same_assembly(graph_from_symbols(self.found, kit), graph_from_symbols(self.truth, kit),
                                           kit)
            except MgError:
                misordered = False
        return {"missed": 0 if misordered else sum((t - f).values()),
                "extra": 0 if misordered else sum((f - t).values()), "misordered": misordered}

    def to_json(self, kit: Kit) -> dict:
        return {**self.condition.to_json(), "truth": list(self.truth), "found": list(self.found),
                "exact": self.exact, "error": self.error, **self.breakdown(kit)}


def random_condition(rng: np.random.Generator, kit: Kit, index: int, noise: NoiseModel) -> Condition:
    """A random scene within the documented ranges (module docstring)."""
    low = max(CAMERA_HEIGHTS[0], noise.min_range + 0.1)
    height = float(rng.uniform(low, max(low, CAMERA_HEIGHTS[1])))
    colour = tuple(int(c) for c in rng.integers(30, 231, 3))
    gap = float(np.round(rng.uniform(*PARTS_GAP), 4)) if rng.random() < 0.5 else None
    sequence = random_sequence(rng, kit, BARS)
    return Condition(index, sequence, height, colour, float(rng.uniform(*LIGHTING)),
                     float(rng.uniform(*LIGHTING_GRADIENT)), gap)


def record(condition: Condition, path: str | os.PathLike, kit: Kit, noise: NoiseModel,
           timing: ScriptOptions = ScriptOptions()) -> tuple[str, ...]:
    """Write the recording of `condition`; returns its ground-truth string."""
    model = replace(noise, lighting=condition.lighting if noise.lighting > 0 else 0.0,
                    lighting_gradient=condition.lighting_gradient if noise.lighting_gradient > 0 else 0.0)
    options = replace(timing, seed=condition.index, parts_gap=condition.parts_gap)
    return synthesize(condition.sequence, path, seed=condition.index, noise=model,
                      camera=CameraPose(condition.camera_height), options=options, kit=kit,
                      table_colour=condition.table_colour).symbols


def evaluate(count: int, seed: int, *, kit: Kit, noise: NoiseModel, timing: ScriptOptions = ScriptOptions(),
             options: PipelineOptions = PipelineOptions(), folder: str | os.PathLike | None = None,
             progress: Callable[[Outcome, int, int], None] | None = None) -> list[Outcome]:
    """`count` random conditions from `seed`, each recorded with `noise` and read back by the pipeline.

    A drawn assembly that does not fit in view at the drawn height is drawn again (`ATTEMPTS` times)."""
    rng = np.random.default_rng(seed)
    outcomes: list[Outcome] = []
    with tempfile.TemporaryDirectory(dir=folder) as tmp:
        for i in range(count):
            path = Path(tmp) / f"random{i}.npz"
            for _ in range(ATTEMPTS):
                condition = random_condition(rng, kit, seed * 100_000 + i, noise)
                try:
                    truth = record(condition, path, kit, noise, timing)
                    break
                except MgError as exc:
                    if exc.diagnostics[0].code != "E811":
                        raise
            else:
                raise MgError(f"no random assembly of condition {i} fits in view", code="E811")
            try:
                result = symbols_from_recording(path, kit=kit, options=options)
                outcome = Outcome(condition, truth, result.symbols, result.frames, result.seconds)
            except MgError as exc:
                outcome = Outcome(condition, truth, (), 0, 0.0, exc.diagnostics[0].message)
            path.unlink()
            outcomes.append(outcome)
            if progress is not None:
                progress(outcome, i + 1, count)
    return outcomes


def summary(outcomes: list[Outcome], kit: Kit) -> dict:
    """Exact-string rate, the breakdown summed over recordings, and pipeline frames per second."""
    parts = [o.breakdown(kit) for o in outcomes]
    frames = sum(o.frames for o in outcomes)
    seconds = sum(o.seconds for o in outcomes)
    exact = sum(o.exact for o in outcomes)
    return {"recordings": len(outcomes), "exact": exact, "rate": exact / len(outcomes) if outcomes else 0.0,
            "missed": sum(p["missed"] for p in parts), "extra": sum(p["extra"] for p in parts),
            "misordered": sum(p["misordered"] for p in parts), "errors": sum(o.error is not None for o in outcomes),
            "frames": frames, "pipeline_fps": frames / seconds if seconds > 0 else 0.0,
            "mismatches": [o.to_json(kit) for o in outcomes if not o.exact]}
