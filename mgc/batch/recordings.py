"""The vision batch of `mgc learn --rgbd`: each RGBD recording's connection symbols (`vision.symbols_from_recording`,
seed 001 Section IV) computed on the batch runner — a Dask cluster, a local one by default — with a results
file that a re-run resumes.

A line of the results file (``--results FILE.jsonl``) is ``{"recording", "outcome", "symbols", "frames", "fps"}``
for a recording read (outcome ``done``), or ``{"recording", "outcome": "error" | "crashed", "diagnostics"}``.
A recording already ``done`` is not read again; one that failed is, so that a recording replaced after an
error is picked up. The key is the recording's absolute path.
"""
from __future__ import annotations

import os
from typing import TYPE_CHECKING, NamedTuple, Sequence

from dsl.core import Diagnostic, MgError, Severity, Span, error

from mgc.batch.results import ResultsLog
from mgc.batch.runner import CONNECT_TIMEOUT, Progress, run_batch

if TYPE_CHECKING:  # the kit's module pulls in scipy: a child planning one problem should not pay for it
    from dsl.assembly import Kit


class RecordingSymbols(NamedTuple):
    """One recording's symbols, as the learner needs them."""

    path: str
    symbols: tuple[str, ...]
    frames: int


def _symbols(argument: tuple[str, Kit]) -> dict:
    """The runner's task: one recording (module level, so that Dask workers can import it)."""
    from vision import symbols_from_recording

    path, kit = argument
    try:
        result = symbols_from_recording(path, kit=kit)
    except MgError as exc:
        return {"outcome": "error", "diagnostics": [dict(d.to_json(), file=d.span.file) for d in exc.diagnostics]}
    return {"outcome": "done", "symbols": list(result.symbols), "frames": result.frames, "fps": round(result.fps, 2)}


def _diagnostics(line: dict) -> list[Diagnostic]:
    """The diagnostics of a failed recording's line."""
    found = []
    for d in line.get("diagnostics") or [{"code": line.get("code", "E314"), "message": line.get("message", "")}]:
        span = Span(d.get("file") or line["recording"], d.get("line", 1), d.get("column", 1),
                    d.get("end_line", 1), d.get("end_column", 1))
        found.append(Diagnostic(Severity.ERROR, d.get("code", "E314"), d.get("message", ""), span))
    return found


def symbols_batch(paths: Sequence[str | os.PathLike], *, kit: Kit, results: str | os.PathLike | None = None,
                  cluster: str | None = None, workers: int | None = None, progress: Progress | None = None,
                  connect_timeout: float = CONNECT_TIMEOUT) -> list[RecordingSymbols]:
    """The symbols of every recording of `paths` in their order, the ones not yet ``done`` in `results` computed
    on the cluster at `cluster` or a local one of `workers`. Every recording that cannot be read is reported
    together, as one `MgError`, after the others are recorded."""
    keys = [os.path.abspath(os.fspath(p)) for p in paths]
    if len(set(keys)) != len(keys):
        twice = next(k for k in keys if keys.count(k) > 1)
        raise MgError(error("E540", f"the recording {twice} is given twice", Span.unknown("<command line>")))
    log = ResultsLog.open(results, key="recording")
    run = run_batch([(k, (k, kit)) for k in keys], _symbols, log, cluster=cluster, workers=workers,
                    processes=True, progress=progress, redo=lambda line: line.get("outcome") != "done",
                    connect_timeout=connect_timeout)
    failed = [d for line in run.results if line.get("outcome") != "done" for d in _diagnostics(line)]
    if failed:
        raise MgError(failed)
    return [RecordingSymbols(os.fspath(given), tuple(line["symbols"]), line["frames"])
            for given, line in zip(paths, run.results)]
