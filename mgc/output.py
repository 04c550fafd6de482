"""Rendering shared by every subcommand: diagnostics (gcc style or JSON), JSON results, atomic files."""
from __future__ import annotations

import json
import sys
from typing import Any, Iterable

from dsl.diagnostics import Diagnostic
from dsl.files import atomic_write

__all__ = ["atomic_write", "emit_json", "format_diagnostic", "print_diagnostics"]


def emit_json(value: Any, stream=None) -> None:
    """Print `value` as JSON (UTF-8, non-ASCII kept, stable key order as given)."""
    stream = stream or sys.stdout
    json.dump(value, stream, ensure_ascii=False, indent=2)
    stream.write("\n")


def _source_line(path: str, line: int) -> str | None:
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            for number, text in enumerate(fh, start=1):
                if number == line:
                    return text.rstrip("\n")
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
