"""The batch runner: independent items (planning problems, recordings) run on a Dask cluster — the one at
``--cluster ADDRESS``, or a `distributed.LocalCluster` of ``--workers N`` started for the batch — each result
recorded in a `ResultsLog` as soon as it arrives, items already recorded skipped.

One worker (and no address) — or a single item left to run — runs the items one after the other in this
process, without Dask: a small batch does not pay for starting a cluster. A task that raises, or whose worker dies (Dask's ``KilledWorker``), is a
``crashed`` result (E314), never the end of the batch. The items' files must be readable at the same paths on
the workers (a shared file system), as for every Dask job that reads files.
"""
from __future__ import annotations

import logging
import os
from contextlib import contextmanager
from typing import Any, Callable, Iterator, NamedTuple, Sequence

from dsl.core import MgError, Span, error

from mgc.batch.results import ResultsLog

E_CLUSTER = "E312"
"""The Dask cluster cannot be reached (or Dask distributed is not installed)."""

CONNECT_TIMEOUT = 10.0
"""Seconds to wait for the scheduler at ``--cluster ADDRESS`` before giving up with E312: a scheduler that
answers at all answers in well under a second; a wrong address should not keep the user waiting
(``--connect-timeout`` raises it for a scheduler that is still starting)."""

Task = Callable[[Any], dict]
"""A task: one item's argument → its result (a JSON-ready dict)."""

Progress = Callable[[int, int, "dict | None"], None]
"""``progress(done, total, result)``: called once before the first item (`result` None) and after each item
with the line recorded for it."""


class BatchRun(NamedTuple):
    """What a batch did."""

    results: list[dict]
    """Every item's result in the order of the items: those of earlier runs and this run's."""
    skipped: int
    """Items whose results were already in the results file."""
    ran: int
    """Items this run computed."""


def _guarded(task: Task, key_name: str, key: str, argument: Any) -> dict:
    """`task(argument)` with its key set; an exception is a crashed result (this runs on a worker)."""
    try:
        result = dict(task(argument))
    except Exception as exc:  # noqa: BLE001 - one item's failure is its result, not the batch's end
        result = {"outcome": "crashed", "code": "E314", "message": f"{type(exc).__name__}: {exc}"[:500]}
    result[key_name] = key
    return result


@contextmanager
def dask_client(cluster: str | None, workers: int, processes: bool = True,
                connect_timeout: float = CONNECT_TIMEOUT) -> Iterator[Any]:
    """A `distributed.Client` of the scheduler at `cluster`, or of a `LocalCluster` of `workers` one-thread
    workers (processes, or threads of this process when `processes` is False) that lives for the block."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise MgError(error(E_CLUSTER, "a batch on several workers needs Dask distributed: "
                                       "pip install 'dask[distributed]'", Span.unknown("<command line>"))) from None
    if cluster is None:
        # the scheduler's HTTP server listens even with no dashboard: on this machine only, any free port
        only_here = {"host": "127.0.0.1"} if processes else {}      # (in-process clusters have no sockets)
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=processes,
                          dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR, **only_here) as local, \
                Client(local) as client:
            yield client
        return
    try:
        client = Client(cluster, timeout=connect_timeout)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise MgError(error(E_CLUSTER, f"cannot reach the Dask cluster at {cluster!r}: {reason}",
                            Span.unknown("<command line>"),
                            "give the scheduler's address, e.g. tcp://host:8786, or leave --cluster out for a "
                            "local cluster")) from None
    try:
        yield client
    finally:
        client.close()


def run_batch(items: Sequence[tuple[str, Any]], task: Task, log: ResultsLog, *, cluster: str | None = None,
              workers: int | None = None, processes: bool = True, progress: Progress | None = None,
              record: Callable[[dict], dict] | None = None, redo: Callable[[dict], bool] | None = None,
              connect_timeout: float = CONNECT_TIMEOUT) -> BatchRun:
    """Run `task` on every ``(key, argument)`` of `items` whose key `log` has not recorded, on the cluster at
    `cluster` or a local one of `workers` (default: one per core); each result, passed through `record` (which
    may write files and return the line to keep), is appended to `log` as soon as it arrives. A recorded result
    for which `redo` is true is run again (its new line, appended later, is the one a re-run reads).

    >>> log = ResultsLog.open(None, key="n")
    >>> run = run_batch([("a", 2), ("b", 3)], lambda x: {"square": x * x}, log, workers=1)
    >>> [r["square"] for r in run.results], run.ran
    ([4, 9], 2)
    >>> run_batch([("a", 2), ("c", 0)], lambda x: {"inverse": 1 / x}, log, workers=1).results[1]["outcome"]
    'crashed'
    """
    keys = [key for key, _ in items]
    if len(set(keys)) != len(keys):
        raise ValueError("the keys of a batch's items must be distinct")
    todo = [(key, argument) for key, argument in items
            if key not in log.done or redo is not None and redo(log.done[key])]
    total, done = len(items), len(items) - len(todo)
    skipped = done
    if progress is not None:
        progress(done, total, None)

    def finish(result: dict) -> None:
        nonlocal done
        line = record(result) if record is not None else result
        log.append(line)
        done += 1
        if progress is not None:
            progress(done, total, line)

    workers = min(workers or os.cpu_count() or 1, max(len(todo), 1))
    if todo and cluster is None and workers == 1:
        for key, argument in todo:
            finish(_guarded(task, log.key, key, argument))
    elif todo:
        with dask_client(cluster, workers, processes, connect_timeout) as client:
            from distributed import as_completed

            futures = {client.submit(_guarded, task, log.key, key, argument, pure=False): key
                       for key, argument in todo}
            for future in as_completed(futures):
                try:
                    result = future.result()
                except Exception as exc:  # noqa: BLE001 - a worker that died (KilledWorker) or was lost
                    result = {log.key: futures[future], "outcome": "crashed", "code": "E314",
                              "message": f"{type(exc).__name__}: {exc}"[:500]}
                finish(result)
    return BatchRun([log.done[key] for key in keys if key in log.done], skipped, len(todo))
