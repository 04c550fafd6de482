"""Reading demonstrations: text (one per line, Fig. 8's quoted tokens or bare tokens) or JSON.

Text: one demonstration per line; blank lines and lines starting with ``#`` are skipped. A line is a
sequence of tokens separated by whitespace; a token is either quoted (``"1.0-0→0.0-0"``, with ``\\"`` and
``\\\\`` escapes) or bare (any run of characters without whitespace or quotes). Fig. 8 of seed 001 is
exactly this format. ``-`` alone is the empty demonstration (no symbols).

JSON: either a list of demonstrations, each a list of strings, or an object
``{"positive": [...], "negative": [...]}`` (negative demonstrations are for RPNI / EDSM).

Bad input raises `MgError` whose diagnostics point at ``file:line:column``.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

from dsl.automata import Word
from dsl.core import Diagnostic, MgError, Span, error

_FAST = re.compile(r'^[^"#\s][^"]*$')
_FIG8_LINE = re.compile(r'"[^"\\]*"(?: "[^"\\]*")*')  # quoted tokens, one space apart: Fig. 8 exactly
_QUOTED_LINE = re.compile(r'\s*"[^"\\]*"(?:\s+"[^"\\]*")*\s*')  # only quoted tokens, no escapes: Fig. 8
_TOKEN = re.compile(r'\s*(?:"((?:[^"\\]|\\.)*)"|([^\s"]+))')
_ESCAPE = re.compile(r"\\(.)")


@dataclass(frozen=True)
class Sample:
    """Positive (and optionally negative) demonstrations, each with the span of its line."""

    positive: tuple[Word, ...]
    negative: tuple[Word, ...] = ()
    positive_spans: tuple[Span, ...] = field(default=(), compare=False)
    negative_spans: tuple[Span, ...] = field(default=(), compare=False)
    source: str = "<memory>"

    @property
    def alphabet(self) -> tuple[str, ...]:
        return tuple(sorted({s for w in self.positive + self.negative for s in w}))


def _parse_line(line: str, number: int, path: str, symbols: dict[str, str]) -> Word:
    """One demonstration; `symbols` interns the tokens (a file of 10,000 lines has few distinct symbols)."""
    if _FAST.match(line):
        parts = line.split() if line.strip() != "-" else ()
    elif _FIG8_LINE.fullmatch(line):
        parts = line[1:-1].split('" "')
    elif _QUOTED_LINE.fullmatch(line):
        parts = line.split('"')[1::2]
    else:
        parts = _tokens(line, number, path)
    return tuple(map(symbols.setdefault, parts, parts))


def _tokens(line: str, number: int, path: str) -> list[str]:
    tokens: list[str] = []
    pos, end = 0, len(line.rstrip())
    while pos < end:
        m = _TOKEN.match(line, pos)
        if not m or m.end() == pos:
            column = pos + 1 + (len(line[pos:]) - len(line[pos:].lstrip()))
            quote = line.find('"', pos)
            message = "unterminated quoted symbol" if quote >= 0 else "unexpected character"
            raise MgError(error("E541", f"demonstration: {message}",
                                Span(path, number, column, number, len(line) + 1)))
        if m.group(1) is not None:
            tokens.append(_ESCAPE.sub(r"\1", m.group(1)))
            after = m.end()
            if after < len(line) and not line[after].isspace():
                raise MgError(error("E542", "demonstration: a quoted symbol must be followed by whitespace",
                                    Span(path, number, after + 1, number, after + 2)))
        else:
            tokens.append(m.group(2))
        pos = m.end()
    if tokens == ["-"] and '"' not in line:
        return []
    return tokens


def parse_demonstrations(text: str, path: str = "<string>") -> Sample:
    """Demonstrations from text (or JSON when it starts with ``[`` or ``{``)."""
    stripped = text.lstrip()
    if stripped.startswith(("[", "{")):
        return _parse_json(text, path)
    return _parse_lines(text.splitlines(), path)


def _parse_lines(lines, path: str) -> Sample:
    words: list[Word] = []
    spans: list[Span] = []
    diagnostics: list[Diagnostic] = []
    symbols: dict[str, str] = {}
    for number, line in enumerate(lines, start=1):
        line = line.rstrip("\r\n")
        body = line.strip()
        if not body or body.startswith("#"):
            continue
        try:
            words.append(_parse_line(line, number, path, symbols))
        except MgError as exc:
            diagnostics.extend(exc.diagnostics)
            continue
        spans.append(Span(path, number, 1, number, len(line) + 1))
    if diagnostics:
        raise MgError(diagnostics)
    return Sample(tuple(words), (), tuple(spans), (), path)


def _parse_json(text: str, path: str) -> Sample:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise MgError(error("E543", f"demonstrations: invalid JSON: {exc.msg}",
                            Span(path, exc.lineno, exc.colno, exc.lineno, exc.colno + 1))) from None
    at = Span(path, 1, 1, 1, 2)
    if isinstance(data, dict):
        unknown = set(data) - {"positive", "negative"}
        if unknown or "positive" not in data:
            raise MgError(error("E544", 'demonstrations: a JSON object needs "positive" (and may have "negative"), '
                                f"not {sorted(unknown) or 'nothing'}", at))
        pos, neg = data["positive"], data.get("negative", [])
    else:
        pos, neg = data, []

    def words(items, what: str) -> tuple[Word, ...]:
        if not isinstance(items, list):
            raise MgError(error("E544", f"demonstrations: {what} must be a list of lists of strings", at))
        out = []
        for i, item in enumerate(items, start=1):
            if not isinstance(item, list) or not all(isinstance(s, str) for s in item):
                raise MgError(error("E544", f"demonstrations: {what} demonstration {i} is not a list of strings",
                                    at))
            if any("\n" in s or "\r" in s for s in item):
                raise MgError(error("E544", f"demonstrations: {what} demonstration {i} has a symbol with a line "
                                    "break", at))
            out.append(tuple(item))
        return tuple(out)

    p, n = words(pos, "positive"), words(neg, "negative")
    return Sample(p, n, tuple(at for _ in p), tuple(at for _ in n), path)


def read_sample(path: str | Path, negative: str | Path | None = None) -> Sample:
    """Read a file of demonstrations (and optionally a file of negative ones)."""
    sample = _read(path)
    if negative is not None:
        neg = _read(negative)
        sample = Sample(sample.positive, sample.negative + neg.positive, sample.positive_spans,
                        sample.negative_spans + neg.positive_spans, sample.source)
    return sample


def _read(path: str | Path) -> Sample:
    """Text files are read line by line (no copy of the whole file); JSON files at once."""
    name = str(path)
    try:
        with open(path, encoding="utf-8", newline="") as fh:
            head = fh.read(4096)
            if name.endswith(".json") or head.lstrip().startswith(("[", "{")):
                return _parse_json(head + fh.read(), name)
            fh.seek(0)
            return _parse_lines(fh, name)
    except FileNotFoundError:
        raise MgError(error("E540", f"demonstrations: no such file {name}", Span.unknown(name))) from None
    except UnicodeDecodeError as exc:
        raise MgError(error("E540", f"demonstrations: not UTF-8 text ({exc.reason} at byte {exc.start})",
                            Span.unknown(name))) from None
    except IsADirectoryError:
        raise MgError(error("E540", f"demonstrations: {name} is a directory", Span.unknown(name))) from None
    except OSError as exc:
        raise MgError(error("E540", f"demonstrations: cannot read {name}: {exc.strerror}",
                            Span.unknown(name))) from None


def read_demonstrations(path: str | Path) -> tuple[Word, ...]:
    """The positive demonstrations of a file, each a tuple of symbols (the verifier's entry point)."""
    return _read(path).positive
