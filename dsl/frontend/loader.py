"""Source text (or bytes, or a file) → checked `Domain` with every diagnostic: the front end's one door.

Any input gives diagnostics, never an exception other than `MgError`: bytes that are not UTF-8 (E006), a
file that cannot be read (E007), syntax errors (E0xx) and semantic errors (E1xx), at most `MAX_DIAGNOSTICS`.
"""
from __future__ import annotations

import os
import re
from pathlib import Path

from dsl.frontend.checker import check_module
from dsl.core import MAX_DIAGNOSTICS
from dsl.core import Diagnostic, MgError, Severity, Span, error
from dsl.core import cyclic_gc_paused
from dsl.core import Domain
from dsl.frontend.parser import parse_module


_LONE_CR = re.compile(r"\r(?!\n)")


_BOM = b"\xef\xbb\xbf"
_BYTE_LINE_END = re.compile(rb"\r\n|\r|\n")


def decode_source(data: bytes, path: str) -> tuple[str | None, list[Diagnostic]]:
    r"""UTF-8 text of `data` (a leading BOM dropped), or E006 at the first byte that is not UTF-8.

    The position of the bad byte is counted as the front end counts every position: lines end at ``\r\n``,
    ``\r`` or ``\n``; columns are code points, the BOM not one of them.

    >>> decode_source(b"\xef\xbb\xbfab\xff", "f.mg")[1][0].span.column
    3
    >>> decode_source(b"a\rb\rc\xff", "f.mg")[1][0].span.line
    3
    """
    body = len(_BOM) if data.startswith(_BOM) else 0
    try:
        return data[body:].decode("utf-8"), []
    except UnicodeDecodeError as exc:
        start = exc.start + body  # an offset into the file, BOM included
        ends = [m.end() for m in _BYTE_LINE_END.finditer(data, body, start)]
        line_start = ends[-1] if ends else body
        line = len(ends) + 1
        column = len(data[line_start:start].decode("utf-8", errors="replace")) + 1
        span = Span(path, line, column, line, column + 1)
        return None, [error("E006", f"file is not valid UTF-8 (byte 0x{data[start]:02x} at offset {start})",
                            span)]


def normalize_line_ends(text: str) -> str:
    """`text` with every lone carriage return (old Mac line ends) made a line feed, as editors, `open()` and LSP
    see it: one character for one, so every offset stays the same (``\\r\\n`` is left as it is).

    >>> normalize_line_ends("a\\rb\\r\\nc")
    'a\\nb\\r\\nc'
    """
    return _LONE_CR.sub("\n", text) if "\r" in text else text


def _limit(diagnostics: list[Diagnostic], path: str) -> list[Diagnostic]:
    if len(diagnostics) <= MAX_DIAGNOSTICS or any(d.code == "E008" for d in diagnostics):
        return diagnostics[:MAX_DIAGNOSTICS + 1]
    last = diagnostics[MAX_DIAGNOSTICS - 1].span
    stop = error("E008", f"too many errors ({len(diagnostics)}); only the first {MAX_DIAGNOSTICS} are shown",
                 Span(path, last.line, last.column, last.end_line, last.end_column))
    return diagnostics[:MAX_DIAGNOSTICS] + [stop]


def check_source(text: str | bytes, path: str = "<string>",
                 base_dir: str | os.PathLike | None = None) -> tuple[Domain | None, list[Diagnostic]]:
    """Parse and check `.mg` source. Returns the Domain (None if any error) and every diagnostic.

    Relative `learned from "file"` paths resolve against `base_dir`, by default the folder of `path`.
    """
    if isinstance(text, (bytes, bytearray)):
        decoded, diagnostics = decode_source(bytes(text), path)
        if decoded is None:
            return None, diagnostics
        text = decoded
    text = normalize_line_ends(text)
    if base_dir is None:
        base_dir = Path(path).parent if not path.startswith("<") else Path.cwd()
    with cyclic_gc_paused():
        module, diagnostics = parse_module(text, path)
        domain, semantic = check_module(module, Path(base_dir))
    diagnostics = sorted(diagnostics + semantic, key=lambda d: (d.span.line, d.span.column, d.code))
    if any(d.severity == Severity.ERROR for d in diagnostics):
        domain = None
    return domain, _limit(diagnostics, path)


def check_file(path: str | os.PathLike) -> tuple[Domain | None, list[Diagnostic]]:
    """`check_source` on a file's bytes; an unreadable file is E007."""
    name = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        return None, [error("E007", f"cannot read file: {exc.strerror or type(exc).__name__}",
                            Span(name, 1, 1, 1, 1))]
    return check_source(data, name)


def _raise_if_errors(domain: Domain | None, diagnostics: list[Diagnostic]) -> Domain:
    if domain is None:
        raise MgError([d for d in diagnostics if d.severity == Severity.ERROR] or diagnostics)
    return domain


def load(path: str | os.PathLike) -> Domain:
    """The checked Domain of a `.mg` file; raises `MgError` carrying every error."""
    return _raise_if_errors(*check_file(path))


def loads(text: str | bytes, path: str = "<string>") -> Domain:
    """The checked Domain of `.mg` source text; raises `MgError` carrying every error."""
    return _raise_if_errors(*check_source(text, path))
