"""Where deliberation runs: inline (tests, replays) or in a worker process with a hard time limit (the console).

Parsing and planning are exponential in the worst case; the control loop must not wait on them and an operator
must not be able to stall the robot with one command. `ProcessDeliberator` keeps one worker process (started
with ``spawn``, so it shares no threads or locks with the server) that loads the `.mg` file once and answers
`Request` values with `Decision` values; a request that takes longer than the time limit gets an E972 decision,
and the worker is killed and started afresh. `InlineDeliberator` decides at once in the calling thread (the
planner's own node limits still apply). Both hand out `Job` handles that the session polls between ticks.
"""
from __future__ import annotations

import multiprocessing
import time
from dataclasses import dataclass, field
from typing import Callable

from dsl.core import Domain

from mgc.teleop.deliberation import Decision, Request, deliberate

DELIBERATION_TIME = 10.0
"""Seconds one command may spend in the parser and planner together before it is answered with E972; the
worker is then restarted. ``mgc teleop --time-limit S`` changes it."""


@dataclass(eq=False)
class Job:
    """A request being decided: `done()` polls without blocking, `result()` is the decision once done."""

    request: Request
    poll: Callable[["Job"], bool]
    decision: Decision | None = None
    cancelled: bool = False
    started: float = field(default_factory=time.monotonic)

    def done(self) -> bool:
        return self.decision is not None or self.poll(self)

    def result(self) -> Decision:
        while not self.done():
            time.sleep(0.002)
        return self.decision


class InlineDeliberator:
    """Decides every request at once, in the calling thread."""

    def __init__(self, domain: Domain):
        self.domain = domain

    def submit(self, request: Request) -> Job:
        return Job(request, lambda job: True, deliberate(self.domain, request))

    def close(self) -> None:
        pass


def _serve(connection, path: str) -> None:
    import dsl

    domain = dsl.load(path)
    connection.send(("ready", None))
    while True:
        try:
            message = connection.recv()
        except EOFError:
            return
        if message is None:
            return
        number, request = message
        connection.send((number, deliberate(domain, request)))


class ProcessDeliberator:
    """Decides requests in a worker process, one at a time, each within `time_limit` seconds."""

    def __init__(self, path: str, time_limit: float = DELIBERATION_TIME):
        self.path = path
        self.time_limit = time_limit
        self._context = multiprocessing.get_context("spawn")
        self._process = None
        self._connection = None
        self._number = 0
        self._waiting: dict[int, Job] = {}
        self._start()

    def _start(self) -> None:
        ours, theirs = self._context.Pipe()
        self._process = self._context.Process(target=_serve, args=(theirs, self.path), daemon=True,
                                              name="mgc-teleop-deliberation")
        self._process.start()
        theirs.close()
        self._connection = ours
        tag, _ = ours.recv()            # the file is loaded: the time limit measures deliberation only
        assert tag == "ready"

    def submit(self, request: Request) -> Job:
        self._number += 1
        job = Job(request, self._poll)
        job.number = self._number
        self._waiting[job.number] = job
        self._connection.send((job.number, request))
        return job

    def _poll(self, job: Job) -> bool:
        while self._connection.poll():
            number, decision = self._connection.recv()
            done = self._waiting.pop(number, None)
            if done is not None:
                done.decision = decision
        if job.decision is not None:
            return True
        oldest = min(self._waiting.values(), key=lambda j: j.number, default=None)
        if oldest is not None and time.monotonic() - oldest.started > self.time_limit:
            self._restart(oldest)
        return job.decision is not None

    def _restart(self, late: Job) -> None:
        """Abandon `late` (E972), kill the worker, and hand the requests queued behind it to a new one."""
        late.decision = Decision("error", errors=({
            "severity": "error", "code": "E972",
            "message": f"deliberation took longer than {self.time_limit:g} s: the command was abandoned",
            "notes": ["give a shorter or more specific command, or raise --time-limit"],
            "line": 1, "column": 1, "end_line": 1, "end_column": 1},))
        queued = [j for j in self._waiting.values() if j is not late]
        self._waiting.clear()
        self._process.kill()
        self._process.join()
        self._connection.close()
        self._start()
        for job in queued:
            job.started = time.monotonic()
            self._waiting[job.number] = job
            self._connection.send((job.number, job.request))

    def close(self) -> None:
        if self._process is not None and self._process.is_alive():
            try:
                self._connection.send(None)
            except (OSError, BrokenPipeError):
                pass
            self._process.join(timeout=2)
            if self._process.is_alive():
                self._process.kill()
        self._process = None
