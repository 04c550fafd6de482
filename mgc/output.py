"""Rendering shared by every subcommand: diagnostics (gcc style or JSON), JSON results, atomic files."""
from __future__ import annotations

import json
import sys
from contextlib import contextmanager
from typing import Any, Iterable

from dsl.core import Diagnostic, MgError, Span, error
from dsl.core import atomic_write

__all__ = ["atomic_write", "emit_json", "format_diagnostic", "json_text", "print_diagnostics", "read_json"]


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


def _source_line(path: str, line: int) -> str | None:
    """Line `line` of a text file; None for a binary file (a NUL byte or bytes that are not UTF-8 in its
    first 8 KiB, or in the line itself), so a diagnostic on an archive never prints raw bytes."""
    try:
        with open(path, "rb") as fh:
            if b"\x00" in fh.read(8192):
                return None
            fh.seek(0)
            for number, raw in enumerate(fh, start=1):
                if number == line:
                    try:
                        return raw.decode("utf-8").rstrip("\r\n")
                    except UnicodeDecodeError:
                        return None
    except OSError:
        return None
    return None


def format_diagnostic(d: Diagnostic, source: str | None = None) -> str:
    """``file:line:col: error[E101]: message`` followed by the source line and a caret under the span."""
    head = f"{d.span.file}:{d.span.line}:{d.span.column}: {d.severity.value}[{d.code}]: {d.message}"
    lines = [head]
    text = None
    if source is not None:
        all_lines = source.splitlines()
        if 1 <= d.span.line <= len(all_lines):
            text = all_lines[d.span.line - 1]
    else:
        text = _source_line(d.span.file, d.span.line)
    if text is not None and len(text) <= 400:
        width = max(1, (d.span.end_column - d.span.column) if d.span.end_line == d.span.line else 1)
        lines.append(f"  {text}")
        lines.append("  " + " " * (d.span.column - 1) + "^" + "~" * (width - 1))
    for note in d.notes:
        lines.append(f"  note: {note}")
    return "\n".join(lines)


def print_diagnostics(diagnostics: Iterable[Diagnostic], fmt: str = "text", stream=None) -> None:
    """Print diagnostics to stderr as text, or to stdout as ``{"diagnostics": [...]}`` when `fmt` is json."""
    diagnostics = list(diagnostics)
    if fmt == "json":
        emit_json({"diagnostics": [dict(d.to_json(), file=d.span.file) for d in diagnostics]},
                  stream or sys.stdout)
        return
    stream = stream or sys.stderr
    for d in diagnostics:
        stream.write(format_diagnostic(d) + "\n")
