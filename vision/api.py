"""Public entry points: one recording → its symbols, and many recordings in parallel."""
from __future__ import annotations

import os
import time
from typing import Callable, Sequence

from dsl.assembly import Kit, load_kit
from dsl.diagnostics import Diagnostic, MgError

from .pipeline import PipelineOptions, Processor, Result
from .recording import open_recording


def symbols_from_recording(path: str | os.PathLike, *, kit: Kit | None = None,
                           options: PipelineOptions = PipelineOptions(), debug=None) -> Result:
    """Run the pipeline over every frame of a recording. `debug` (a `vision.debug.DebugWriter`) receives
    each frame's view. A bad recording raises `MgError` (E810)."""
    kit = kit or load_kit()
    with open_recording(path) as rec:
        proc = Processor(rec.header, kit, options)
        start = time.perf_counter()
        busy = 0.0
        for i in range(rec.frames):
            depth, rgb = rec.frame(i)
            t0 = time.perf_counter()
            view = proc.process(depth, rgb)
            busy += time.perf_counter() - t0
            if debug is not None:
                debug.frame(view, rgb)
        if debug is not None:
            debug.finish()
        del start
        return Result(str(path), proc.symbols(), rec.frames, busy, dict(proc.stages), tuple(proc.events),
                      proc.planes.fits)
