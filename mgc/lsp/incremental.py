"""Re-parse only the declarations an edit touched: the language server's check in tens of milliseconds.

`dsl.frontend.parser.parse_module` already parses a file declaration by declaration (split at the declaration
keywords); a keystroke changes one of them. `ParseCache` keeps, for every declaration of the last version,
its text and where it starts (line, column) with the AST nodes and diagnostics it gave; a declaration of the
new version with the same text at the same place is taken from there, the others are parsed on their own —
as `parse_module` of the declaration's text placed at the same line and column, so every span is what a
whole-file parse gives (tests/test_lsp_incremental.py checks the equality). When most declarations moved
(a line inserted near the top), the whole file is parsed at once and the cache refilled from it.
"""
from __future__ import annotations

import gc
import os
from bisect import bisect_right
from dataclasses import dataclass, field
from pathlib import Path

from dsl.frontend import Decl, Module
from dsl.frontend import check_module
from dsl.core import MAX_DIAGNOSTICS
from dsl.core import Diagnostic, Severity
from dsl.core import Domain
from dsl.frontend import normalize_line_ends, parse_module, split_declarations

MAX_SEPARATE_PARSES = 16
"""Changed declarations parsed one by one; beyond this many the whole file is parsed (each separate parse
pays for the lines before its declaration)."""

Key = tuple[str, int, int]   # (declaration text, 1-based line, 1-based column)


@dataclass
class ParseCache:
    """The declarations of the last parsed version of one document (not shared between threads)."""

    chunks: dict[Key, tuple[tuple[Decl, ...], tuple[Diagnostic, ...]]] = field(default_factory=dict)


def _keys(text: str) -> list[tuple[Key, int, int]]:
    starts = split_declarations(text)
    out = []
    line, last = 1, 0
    for a, b in zip(starts, starts[1:] + [len(text)]):
        line += text.count("\n", last, a)
        last = a
        column = a - (text.rfind("\n", 0, a) + 1) + 1
        out.append(((text[a:b], line, column), a, b))
    return out


def parse_incremental(text: str, path: str, cache: ParseCache) -> tuple[Module, list[Diagnostic]]:
    """`parse_module(text, path)`, reusing the unchanged declarations of `cache` (which is then updated)."""
    keys = _keys(text)
    missing = [k for k, _, _ in keys if k not in cache.chunks]
    if len(missing) > MAX_SEPARATE_PARSES or not cache.chunks:
        module, diagnostics = parse_module(text, path)
        cache.chunks = _distribute(keys, module, diagnostics)
        return module, diagnostics
    new: dict[Key, tuple[tuple[Decl, ...], tuple[Diagnostic, ...]]] = {}
    decls: list[Decl] = []
    diagnostics: list[Diagnostic] = []
    for key, _, _ in keys:
        hit = cache.chunks.get(key)
        if hit is None:
            chunk, line, column = key
            padded = "\n" * (line - 1) + " " * (column - 1) + chunk
            module, diags = parse_module(padded, path)
            hit = (module.decls, tuple(diags))
        new[key] = hit
        decls.extend(hit[0])
        diagnostics.extend(hit[1])
        if len(diagnostics) >= MAX_DIAGNOSTICS:  # the limit is the whole-file parser's business
            module, diagnostics = parse_module(text, path)
            cache.chunks = _distribute(keys, module, diagnostics)
            return module, diagnostics
    cache.chunks = new
    return Module(path, tuple(decls)), diagnostics


def _distribute(keys: list[tuple[Key, int, int]], module: Module, diagnostics: list[Diagnostic]):
    """Assign the declarations and diagnostics of a whole-file parse to the declaration they start in."""
    starts = [(k[1], k[2]) for k, _, _ in keys]
    decls: list[list] = [[] for _ in keys]
    diags: list[list] = [[] for _ in keys]

    def slot(line: int, column: int) -> int:
        return max(0, bisect_right(starts, (line, column)) - 1)

    for d in module.decls:
        decls[slot(d.span.line, d.span.column)].append(d)
    for g in diagnostics:
        diags[slot(g.span.line, g.span.column)].append(g)
    out = {}
    for (key, _, _), ds, gs in zip(keys, decls, diags):
        out[key] = (tuple(ds), tuple(gs))
    return out


def check_incremental(text: str, path: str, cache: ParseCache,
                      base_dir: str | os.PathLike | None = None) -> tuple[Module, Domain | None, list[Diagnostic]]:
    """What `dsl.check_source(text, path)` gives — the domain (None on any error) and the diagnostics, in
    order — with the AST as well, parsing only what changed since the last call with `cache`."""
    if base_dir is None:
        base_dir = Path(path).parent if not path.startswith("<") else Path.cwd()
    text = normalize_line_ends(text)  # a lone CR ends a line, as for the whole-file checker and LSP
    enabled = gc.isenabled()
    gc.disable()  # as dsl.frontend.loader does: the front end's many small objects are acyclic
    try:
        module, syntax = parse_incremental(text, path, cache)
        domain, semantic = check_module(module, Path(base_dir))
    finally:
        if enabled:
            gc.enable()
    diagnostics = sorted(syntax + semantic, key=lambda d: (d.span.line, d.span.column, d.code))
    if any(d.severity == Severity.ERROR for d in diagnostics):
        domain = None
    return module, domain, diagnostics[:MAX_DIAGNOSTICS + 1]
