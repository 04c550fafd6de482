"""Source spans and diagnostics: the one error currency of the project.

A `Diagnostic` travels unchanged from the checker to the CLI, the language server and SARIF reports.
Positions are 1-based lines and columns counted in Unicode code points (DESIGN.md, Conventions).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum


@dataclass(frozen=True)
class Span:
    """A region of a source file; `end_column` is exclusive, all counts 1-based in code points."""

    file: str
    line: int
    column: int
    end_line: int
    end_column: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"

    @staticmethod
    def unknown(file: str = "<unknown>") -> "Span":
        return Span(file, 1, 1, 1, 1)


class Severity(str, Enum):
    ERROR = "error"
    WARNING = "warning"
    NOTE = "note"


@dataclass(frozen=True)
class Diagnostic:
    """What went wrong and where; `code` is stable (e.g. ``E101``) and documented in docs/language.md."""

    severity: Severity
    code: str
    message: str
    span: Span
    notes: tuple[str, ...] = field(default=())
    text: str | None = field(default=None, compare=False)
    """The line the span points into when it is not in a file (a ``--task`` term on ``<command line>``), so
    that it can be shown with a caret; None for files (they are read when shown)."""

    def to_json(self) -> dict:
        return {
            "severity": self.severity.value,
            "code": self.code,
            "message": self.message,
            "line": self.span.line,
            "column": self.span.column,
            "end_line": self.span.end_line,
            "end_column": self.span.end_column,
            "notes": list(self.notes),
        }

    def __str__(self) -> str:
        return f"{self.span}: {self.severity.value}[{self.code}]: {self.message}"


def error(code: str, message: str, span: Span, *notes: str) -> Diagnostic:
    return Diagnostic(Severity.ERROR, code, message, span, tuple(notes))


def warning(code: str, message: str, span: Span, *notes: str) -> Diagnostic:
    return Diagnostic(Severity.WARNING, code, message, span, tuple(notes))


class MgError(Exception):
    """Raised by library entry points when input is bad; carries the diagnostics that say why and where.

    The CLI renders `diagnostics`, never `str(exc)` of some lower-level exception.
    """

    def __init__(self, diagnostics: list[Diagnostic] | Diagnostic | str, span: Span | None = None,
                 code: str = "E000"):
        if isinstance(diagnostics, str):
            diagnostics = [error(code, diagnostics, span or Span.unknown())]
        elif isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        self.diagnostics: list[Diagnostic] = list(diagnostics)
        super().__init__("; ".join(str(d) for d in self.diagnostics))


class LimitExceeded(MgError):
    """An exponential algorithm passed its documented limit (states, chart items, search nodes, steps)."""
