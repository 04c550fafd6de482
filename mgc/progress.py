"""Progress bars on stderr for every long step (`mgc demo`, `mgc run`, `mgc learn --rgbd`): a bar for steps with a count, a clock for steps without one.

Bars are drawn only on a terminal (``stream.isatty()``) and never with ``--format json`` (`command_progress`
decides it for every command); otherwise every call is a no-op, so logs and pipes stay clean. A step without a count of its own (a simulation that reports
nothing until it returns) shows its elapsed seconds, redrawn by a daemon thread while the step runs.
"""
from __future__ import annotations

import sys
import threading
import time
from contextlib import contextmanager
from typing import Callable, Iterator, TextIO

BAR_WIDTH = 24
"""Characters of a progress bar."""

CLOCK_PERIOD = 0.25
"""Seconds between redraws of a step without a count."""


def command_progress(fmt: str | None = "text", no_progress: bool = False, stream: TextIO | None = None) -> "Progress":
    """The progress of one command's long work: drawn only when `stream` (stderr) is a terminal, and never with
    ``--format json`` (a program reads the output) or ``--no-progress``."""
    return Progress(stream, enabled=False if no_progress or fmt == "json" else None)


class Progress:
    """Draws one line per step on `stream` when `enabled`; `bar(label)` and `clock(label)` are the steps."""

    def __init__(self, stream: TextIO | None = None, enabled: bool | None = None):
        self.stream = stream or sys.stderr
        if enabled is None:
            isatty = getattr(self.stream, "isatty", None)
            enabled = bool(isatty and isatty())
        self.enabled = enabled
        self._lock = threading.Lock()

    def _draw(self, text: str, final: bool = False) -> None:
        """Redraw the line; a finished step's line is erased (the caller prints the step's result)."""
        if not self.enabled:
            return
        with self._lock:
            self.stream.write("\r\x1b[K" + ("" if final else text))
            self.stream.flush()

    def bar(self, label: str) -> Callable[[int, int, str], None]:
        """An update function ``(done, total, text)`` that draws ``label [####....] done/total text``."""

        def update(done: int, total: int, text: str = "") -> None:
            filled = BAR_WIDTH * min(done, total) // max(total, 1)
            line = f"  {label} [{'#' * filled}{'.' * (BAR_WIDTH - filled)}] {done}/{total} {text}".rstrip()
            self._draw(line, final=done >= total)
        return update

    @contextmanager
    def clock(self, label: str) -> Iterator[None]:
        """While the body runs: ``label | 3.2 s``, redrawn; erased when it ends."""
        if not self.enabled:
            yield
            return
        start = time.perf_counter()
        stop = threading.Event()

        def tick() -> None:
            spin = "|/-\\"
            n = 0
            while not stop.wait(CLOCK_PERIOD):
                self._draw(f"  {label} {spin[n % 4]} {time.perf_counter() - start:5.1f} s")
                n += 1

        thread = threading.Thread(target=tick, daemon=True)
        thread.start()
        try:
            yield
        finally:
            stop.set()
            thread.join()
            self._draw("", final=True)
