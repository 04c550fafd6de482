"""``mgc demo``: both seed scenarios end to end on the shipped defaults, with a report (`mgc.demo.pipeline`).

Public names:

- `run_demo`: run every stage (skipping those whose dependencies failed), then write the report directory
- `stages`: the demo's stages in order, with their dependencies
- `stage_grammars`: the first stage: check and compile every grammar of the grammars folder
- `DemoOptions`: where the report goes, which grammars and recordings, how many frames, verbosity, jobs
- `DemoContext`: one run's options, progress and the results of the stages so far
- `DemoResult`: every stage's outcome; ``summary()`` is the JSON of ``mgc demo --format json``
- `Stage`: a stage: name, part, title, the stages it needs, its function
- `StageOutcome`: one stage's status, time, key numbers, message and details
- `StageFailed`: raised by a stage that cannot do its job
- `DEFAULT_OUT`: the report folder when ``--out`` is not given
- `DEFAULT_FRAMES`: video frames per phase of each demonstrated move of the synthetic recordings
- `FORMAT`: the version tag of the summary JSON
"""
from __future__ import annotations

from .context import (DEFAULT_FRAMES, DEFAULT_OUT, FORMAT, DemoContext, DemoOptions, DemoResult, Stage,
                      StageFailed, StageOutcome)
from .pipeline import run_demo, stage_grammars, stages

__all__ = ["DEFAULT_FRAMES", "DEFAULT_OUT", "FORMAT", "DemoContext", "DemoOptions", "DemoResult", "Stage",
           "StageFailed", "StageOutcome", "run_demo", "stage_grammars", "stages"]
