"""Public entry points: one recording → its symbols, and many recordings in parallel.

Recordings are independent, so `symbols_from_recordings` runs them on the machine's cores
(`concurrent.futures.ProcessPoolExecutor`). Results come back in the order of `paths`; a recording that cannot
be read does not stop the others, and all such errors are raised together at the end as one `MgError`. A batch
on a Dask cluster, resumable, is the application's (`mgc.batch.symbols_batch`, ``mgc learn --rgbd --cluster``):
it runs `symbols_from_recording` on each worker.
"""
from __future__ import annotations

import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_context
from typing import Callable, Sequence

from dsl.assembly import Kit
from dsl.core import Diagnostic, MgError, Span, error

from vision.pipeline import PipelineOptions, Processor
from vision.result import Result
from vision.recording import open_recording

Progress = Callable[[str, int, int], None]
"""``progress(path, done, total)``: called after each recording is finished."""


def symbols_from_recording(path: str | os.PathLike, *, kit: Kit,
                           options: PipelineOptions = PipelineOptions(), debug=None,
                           progress: Callable[[int, int], None] | None = None) -> Result:
    """Run the pipeline over every frame of a recording, reading parts with the geometry of `kit`
    (`dsl.assembly.load_kit`; the shipped kit is ``grammars/kit.json``).

    `debug` (a `vision.debug.DebugWriter`) receives each frame's view; `progress(done, total)` is called
    after each frame. A bad recording raises `MgError` (E810 naming the file and the damaged member, E817/E818
    for unusable sizes); running out of memory is E818, never a `MemoryError`. ``Result.fps`` counts
    processing time only (not reading and decompressing the file).
    """
    try:
        return _symbols(path, kit, options, debug, progress)
    except MemoryError:
        raise MgError("the recording does not fit in memory", Span.unknown(str(path)), code="E818") from None


def _symbols(path, kit: Kit, options: PipelineOptions, debug, progress) -> Result:
    with open_recording(path) as rec:
        proc = Processor(rec.header, kit, options)
        busy = 0.0
        for i in range(rec.frames):
            depth, rgb = rec.frame(i)
            t0 = time.perf_counter()
            try:
                view = proc.process(depth, rgb)
            except MgError as exc:
                raise MgError([error(d.code, d.message, Span.unknown(str(path))) for d in exc.diagnostics]) \
                    from None
            busy += time.perf_counter() - t0
            if debug is not None:            # drawn on the colour as the pipeline saw it (registered)
                debug.frame(view, proc.registration.apply(rgb))
            if progress is not None:
                progress(i + 1, rec.frames)
        proc.finish()
        if debug is not None:
            debug.finish()
        return Result(str(path), proc.symbols(), rec.frames, busy, dict(proc.stages), tuple(proc.events),
                      proc.planes.fits)


def _init_worker() -> None:
    import cv2

    cv2.setNumThreads(1)  # one recording per core; OpenCV's own threads would only compete


def _work(path: str, kit: Kit, options: PipelineOptions):
    try:
        return "ok", symbols_from_recording(path, kit=kit, options=options)
    except MgError as exc:
        return "error", exc.diagnostics


def symbols_from_recordings(paths: Sequence[str | os.PathLike], jobs: int | None = None,
                            progress: Progress | None = None, *, kit: Kit,
                            options: PipelineOptions = PipelineOptions()) -> list[Result]:
    """Symbols of many recordings, in parallel: `jobs` processes (default: one per core)."""
    paths = [str(p) for p in paths]
    total = len(paths)
    outcome: dict[int, tuple] = {}

    def done(i: int, value) -> None:
        outcome[i] = value
        if progress is not None:
            progress(paths[i], len(outcome), total)

    if total <= 1 or (jobs or os.cpu_count() or 1) <= 1:
        for i, p in enumerate(paths):
            done(i, _work(p, kit, options))
    else:
        workers = min(jobs or os.cpu_count() or 1, total)
        try:
            # spawn, not fork: the parent may hold OpenCV's or a caller's threads, and a forked child can
            # inherit their locks taken
            with ProcessPoolExecutor(workers, mp_context=get_context("spawn"),
                                     initializer=_init_worker) as pool:
                futures = {pool.submit(_work, p, kit, options): i for i, p in enumerate(paths)}
                for fut in as_completed(futures):
                    done(futures[fut], fut.result())
        except BrokenProcessPool as exc:
            raise MgError(f"a worker process died while processing recordings ({exc}); retry with jobs=1",
                          code="E813") from None
    diagnostics: list[Diagnostic] = []
    results: list[Result] = []
    for i in range(total):
        status, value = outcome[i]
        if status == "ok":
            results.append(value)
        else:
            diagnostics.extend(value)
    if diagnostics:
        raise MgError(diagnostics)
    return results
