"""The resumable results file of a batch: one JSON object a line (``results.jsonl``), appended as each problem
finishes, read back by a re-run so that problems already done are skipped.

A line is appended with one ``write`` on a file opened with ``O_APPEND`` and synced before the next problem is
recorded, so a killed run loses at most the problems in flight. A kill in the middle of that ``write`` can
leave a *torn last line* (no line end, or not JSON): it is ignored when the file is read and cut off before the
next line is appended. A damaged line anywhere else is refused (E313, with its line), never guessed at.

The file itself follows the output policy of `dsl.core.files` (links followed; folders, devices, FIFOs and
sockets refused; operating-system errors as E011).

    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "results.jsonl"
    >>> log = ResultsLog.open(path, key="problem")
    >>> log.append({"problem": "p01.hddl", "outcome": "solved"})
    >>> with open(path, "a") as fh:                       # a run killed in the middle of a line
    ...     _ = fh.write('{"problem": "p02.hd')
    >>> log = ResultsLog.open(path, key="problem")
    >>> sorted(log.done), log.torn
    (['p01.hddl'], True)
    >>> log.append({"problem": "p02.hddl", "outcome": "timeout"})
    >>> [line["problem"] for line in read_results(path)]
    ['p01.hddl', 'p02.hddl']
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dsl.core import MgError, Span, error, os_error_text, output_error, output_target

E_RESULTS = "E313"
"""A line of a results file that is not a result (and not a torn last line)."""


def _parse(text: str, path: str, number: int, key: str) -> dict | None:
    """One line as a result, or None when it is not JSON or has no `key` (the caller decides if that is torn)."""
    try:
        value = json.loads(text)
    except json.JSONDecodeError:
        return None
    if not isinstance(value, dict) or not isinstance(value.get(key), str):
        return None
    return value


def read_results(path: str | os.PathLike, key: str = "problem") -> list[dict]:
    """The results recorded in `path` in file order (a torn last line ignored); [] when there is no file.

    MgError E313 (at the line) for a damaged line that is not the last, E011 when the file cannot be read."""
    return _read(Path(path), key)[0]


def _read(path: Path, key: str) -> tuple[list[dict], int, bool]:
    """``(results, bytes of the good lines, torn)``."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return [], 0, False
    except IsADirectoryError:
        raise output_error(path, "it is a folder, not a results file") from None
    except OSError as exc:
        raise MgError(error("E011", f"cannot read {path}: {os_error_text(exc)}", Span.unknown(str(path)))) from None
    results: list[dict] = []
    good = 0
    lines = data.split(b"\n")
    complete, tail = lines[:-1], lines[-1]    # `tail` is what follows the last line end (b"" when none)
    for number, raw in enumerate(complete, start=1):
        if not raw.strip():
            good += len(raw) + 1
            continue
        value = _parse(raw.decode("utf-8", errors="replace"), str(path), number, key)
        if value is None:
            if number == len(complete) and not tail:
                return results, good, True       # the last line, damaged by a kill while it was written
            raise MgError(error(E_RESULTS, f"line {number} is not a result of this batch (a JSON object with "
                                           f"{key!r}); fix or remove the line, or start a new results file",
                                Span(str(path), number, 1, number, 2)))
        results.append(value)
        good += len(raw) + 1
    return results, good, bool(tail.strip())


@dataclass
class ResultsLog:
    """An open results file: the results already in it (`done`, by `key`) and `append` for new ones."""

    path: Path
    key: str
    done: dict[str, dict] = field(default_factory=dict)
    torn: bool = False
    """True when the file ended in a torn line (it is cut off before the next append)."""
    _good: int = 0

    @classmethod
    def open(cls, path: str | os.PathLike | None, key: str = "problem") -> "ResultsLog":
        """The log at `path` (created on the first append; its folders now); `path` None keeps results in
        memory only (a batch that is not resumable)."""
        if path is None:
            return cls(Path(os.devnull), key, _good=-1)
        target = output_target(path).path
        results, good, torn = _read(target, key)
        return cls(target, key, {r[key]: r for r in results}, torn, good)

    def append(self, result: dict[str, Any]) -> None:
        """Record one result: one line, appended with a single write and synced."""
        self.done[result[self.key]] = result
        if self._good < 0:
            return
        # ASCII (non-ASCII escaped): no reader can take U+2028 or NEL inside a message for a line end
        line = (json.dumps(result, ensure_ascii=True, separators=(", ", ": ")) + "\n").encode("ascii")
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o666)
            try:
                if self.torn:
                    os.ftruncate(fd, self._good)
                    self.torn = False
                view = memoryview(line)
                while view:
                    view = view[os.write(fd, view):]
                os.fsync(fd)
            finally:
                os.close(fd)
        except OSError as exc:
            raise output_error(self.path, os_error_text(exc)) from None
        self._good += len(line)
