"""Code-point columns (the project's) ↔ the client's position encoding (LSP: UTF-16 unless negotiated).

Inside the project a column counts Unicode code points from 1 (DESIGN.md); an LSP `Position.character`
counts code units of the negotiated encoding from 0: UTF-16 by default, UTF-8 or UTF-32 when the client
offers them in `general.positionEncodings` (pygls picks the first it supports). `→` is one code point,
one UTF-16 unit and three UTF-8 bytes; a character outside the BMP (😋) is two UTF-16 units.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from dsl.core import Span

LINE_END = re.compile(r"\r\n|\r|\n")
"""What ends a line, for LSP as for the front end: ``\\r\\n``, ``\\r`` and ``\\n``."""

ENCODINGS = ("utf-16", "utf-8", "utf-32")


def units(char: str, encoding: str) -> int:
    """Code units of one character."""
    if encoding == "utf-32":
        return 1
    code = ord(char)
    if encoding == "utf-8":
        return 1 if code < 0x80 else 2 if code < 0x800 else 3 if code < 0x10000 else 4
    return 2 if code > 0xFFFF else 1


def to_client(line: str, column: int, encoding: str) -> int:
    """0-based client units of the 1-based code-point `column` on `line` (clamped to the line's end)."""
    prefix = line[:max(column - 1, 0)]
    if encoding == "utf-32" or prefix.isascii():
        return len(prefix)
    return sum(units(c, encoding) for c in prefix)


def from_client(line: str, character: int, encoding: str) -> int:
    """1-based code-point column of the 0-based client `character` on `line` (inside a character: after it)."""
    if encoding == "utf-32" or line.isascii():
        return min(character, len(line)) + 1
    count = 0
    for i, c in enumerate(line):
        if count >= character:
            return i + 1
        count += units(c, encoding)
    return len(line) + 1


@dataclass(frozen=True)
class Lines:
    """A text's lines (ended as LSP ends them: ``\\r\\n``, ``\\r``, ``\\n``) and where each starts, for position
    conversion."""

    lines: tuple[str, ...]
    encoding: str
    starts: tuple[int, ...] = ()

    @staticmethod
    def of(text: str, encoding: str) -> "Lines":
        """The lines of `text`, ended as LSP ends them (CR-only documents have lines too)."""
        starts = (0, *(m.end() for m in LINE_END.finditer(text)))
        return Lines(tuple(LINE_END.split(text)), encoding, starts)

    def line(self, n: int) -> str:
        """Line `n` (1-based), "" past the end."""
        return self.lines[n - 1] if 0 < n <= len(self.lines) else ""

    def offset(self, line: int, column: int) -> int:
        """The code-point offset into the text of 1-based (`line`, `column`)."""
        if not self.starts:
            return sum(len(x) + 1 for x in self.lines[:line - 1]) + column - 1
        return self.starts[min(max(line, 1), len(self.starts)) - 1] + column - 1

    def position(self, line: int, column: int) -> tuple[int, int]:
        """(0-based line, client character)."""
        return line - 1, to_client(self.line(line), column, self.encoding)

    def range(self, span: Span) -> tuple[tuple[int, int], tuple[int, int]]:
        return self.position(span.line, span.column), self.position(span.end_line, span.end_column)

    def from_position(self, line: int, character: int) -> tuple[int, int]:
        """1-based (line, code-point column) of an LSP position."""
        return line + 1, from_client(self.line(line + 1), character, self.encoding)
