"""Rendering shared by every subcommand: diagnostics (gcc style or JSON), JSON results, and the one output
writer (`dsl.core.atomic_write` / `ensure_folder`, re-exported here; its policy is in `dsl.core.files`)."""
from __future__ import annotations

import json
import os
import re
import stat
import sys
from contextlib import contextmanager
from typing import Any, Iterable, Iterator

from dsl.core import Diagnostic, MgError, Span, error
from dsl.core import atomic_write, ensure_folder

__all__ = ["atomic_write", "emit_json", "ensure_folder", "format_diagnostic", "format_diagnostics", "json_text",
           "print_diagnostics", "read_json", "source_lines"]


PRETTY_DEPTH = 200
"""JSON nested deeper than this (a recursive plan's decomposition tree nests two levels per decomposition) is
written compactly: indented, its size would grow with the square of the depth (a 3,000-level tree is 90 MB)."""

MAX_JSON_DEPTH = 40_000
"""Nesting that JSON is read and written to at most (the tree of a branch of `dsl.htn.MAX_DEPTH` steps nests
about 20,000 levels). Python's JSON encoder and decoder recurse once per level, within the interpreter's
recursion limit, which is raised to this bound for them only; beyond it a document is refused with a clear
message rather than risking the C stack."""


@contextmanager
def json_depth_allowed(depth: int = MAX_JSON_DEPTH):
    """Let `json` recurse `depth` levels (plus 1,000 for the caller's own stack) for the duration of the block —
    and no further, whatever the limit was: deeper than about 65,000 levels the C stack overflows."""
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(depth + 1_000)
    try:
        yield
    finally:
        sys.setrecursionlimit(old)


def json_nesting(value: Any) -> int:
    """How deep lists and dicts nest in `value` (computed without recursion)."""
    deepest, todo = 0, [(value, 1)]
    while todo:
        item, depth = todo.pop()
        if isinstance(item, dict):
            item = item.values()
        elif not isinstance(item, list):
            continue
        deepest = max(deepest, depth)
        todo.extend((v, depth + 1) for v in item if isinstance(v, (dict, list)))
    return deepest


def json_text(value: Any) -> str:
    """`value` as JSON text (UTF-8, non-ASCII kept, key order as given): indented by two spaces, or compact
    when it nests deeper than `PRETTY_DEPTH`. MgError (E010) when it nests deeper than `MAX_JSON_DEPTH`."""
    depth = json_nesting(value)
    if depth <= PRETTY_DEPTH:
        return json.dumps(value, ensure_ascii=False, indent=2)
    if depth > MAX_JSON_DEPTH:
        raise MgError(error("E010", f"the result nests {depth} levels deep, more than JSON is written to "
                                    f"({MAX_JSON_DEPTH})", Span.unknown("<output>")))
    with json_depth_allowed():
        return json.dumps(value, ensure_ascii=False, separators=(",", ":"))


def read_json(text: str, where: str) -> Any:
    """Parse JSON text read from `where`; MgError (E304) naming the place when it is not JSON, or nests deeper
    than `MAX_JSON_DEPTH`."""
    try:
        with json_depth_allowed():
            return json.loads(text)
    except json.JSONDecodeError as exc:
        if exc.pos == 0:  # not JSON at all: the file as a whole (its first line is not shown)
            raise MgError(error("E304", f"not JSON: {exc.msg}", Span.unknown(where))) from None
        raise MgError(error("E304", f"not JSON: {exc.msg}", Span(where, exc.lineno, exc.colno, exc.lineno,
                                                                  exc.colno + 1))) from None
    except RecursionError:
        raise MgError(error("E304", f"JSON nested more than {MAX_JSON_DEPTH} levels deep", Span.unknown(where))) \
            from None


def emit_json(value: Any, stream=None) -> None:
    """Print `value` as JSON (`json_text`)."""
    stream = stream or sys.stdout
    stream.write(json_text(value))
    stream.write("\n")


SOURCE_LINE_LIMIT = 400
"""Longest source line shown under a diagnostic (a minified file's one line would flood the terminal)."""


SOURCE_READ_LIMIT = 64 * 1024 * 1024
"""Largest file whose lines are shown under its diagnostics (it is read once for all of them)."""

_LINE_END = re.compile(r"\r\n|\r|\n")


def source_lines(path: str) -> list[str] | None:
    """The lines of the text file `path` as the front end counts them (``\\r\\n``, ``\\r`` and ``\\n`` end a line;
    a BOM dropped), or None when it is not a readable regular file of UTF-8 text no larger than
    `SOURCE_READ_LIMIT` (a FIFO would block, a device never end, and a binary recording has no lines)."""
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode) or info.st_size > SOURCE_READ_LIMIT:
            return None
        with open(path, "rb") as fh:
            data = fh.read(SOURCE_READ_LIMIT + 1)
        if b"\0" in data:
            return None
        return _LINE_END.split(data.decode("utf-8-sig"))
    except (OSError, ValueError):  # UnicodeDecodeError is a ValueError
        return None


def _shows_source(d: Diagnostic) -> bool:
    """A diagnostic points into a source text when its span is not the zero-width 1:1 that stands for a whole
    file (a file that cannot be read, an output, a robot model that is not one, a recording)."""
    s = d.span
    return not (s.line == s.end_line == 1 and s.column == s.end_column == 1) and not s.file.startswith("<")


def _shown(text: str) -> bool:
    return len(text) <= SOURCE_LINE_LIMIT and not any(c < " " and c != "\t" or c == "\x7f" for c in text)


def format_diagnostic(d: Diagnostic, source: str | list[str] | None = None) -> str:
    """``file:line:col: error[E101]: message`` followed by the source line and a caret under the span.

    The source line comes from `source` (the text, or its lines), or else from the file the span names (only
    when the span points into a text, `_shows_source`), or else from the diagnostic itself (`Diagnostic.text`,
    for a span into the command line); it is shown when it is short and printable."""
    head = f"{d.span.file}:{d.span.line}:{d.span.column}: {d.severity.value}[{d.code}]: {d.message}"
    lines = [head]
    text = None
    if isinstance(source, str):
        source = _LINE_END.split(source)
    if source is None and _shows_source(d):
        source = source_lines(d.span.file)
    if source and 1 <= d.span.line <= len(source):
        text = source[d.span.line - 1]
    elif d.text is not None:  # a span into text that is not a file (a --task term): the line travels with it
        text = d.text
    if text is not None and _shown(text):
        width = max(1, (d.span.end_column - d.span.column) if d.span.end_line == d.span.line else 1)
        lines.append(f"  {text}")
        lines.append("  " + " " * (d.span.column - 1) + "^" + "~" * (width - 1))
    for note in d.notes:
        lines.append(f"  note: {note}")
    return "\n".join(lines)


def format_diagnostics(diagnostics: Iterable[Diagnostic]) -> Iterator[str]:
    """`format_diagnostic` of each, reading every source file once."""
    cache: dict[str, list[str] | None] = {}
    for d in diagnostics:
        lines = None
        if _shows_source(d):
            if d.span.file not in cache:
                cache[d.span.file] = source_lines(d.span.file)
            lines = cache[d.span.file]
        yield format_diagnostic(d, lines if lines is not None else [])


def print_diagnostics(diagnostics: Iterable[Diagnostic], fmt: str = "text", stream=None) -> None:
    """Print diagnostics to stderr as text, or to stdout as ``{"diagnostics": [...]}`` when `fmt` is json."""
    diagnostics = list(diagnostics)
    if fmt == "json":
        emit_json({"diagnostics": [dict(d.to_json(), file=d.span.file) for d in diagnostics]},
                  stream or sys.stdout)
        return
    stream = stream or sys.stderr
    for text in format_diagnostics(diagnostics):
        stream.write(text + "\n")
