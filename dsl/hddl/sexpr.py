"""S-expressions of HDDL/PDDL text, every atom and list with its place (file:line:col).

`read_sexpr(text, file)` returns the one top-level list of the file (``(define …)``). Symbols keep their
spelling (HDDL is case-insensitive: callers compare ``sym.lower``); ``;`` starts a comment to the end of the
line. Unbalanced parentheses and stray text are `MgError` E951 with the place.

>>> read_sexpr("(define (domain d))", "d.hddl").items[1].items[1].text
'd'
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Union

from dsl.core import MgError, Span, error

MAX_SEXPR_DEPTH = 200
"""Deepest nesting of parentheses read: HDDL formulas are shallow (a few levels), and a deeper file is almost
certainly garbage; the limit keeps every recursive consumer far from Python's recursion limit."""

_TOKEN = re.compile(r"(?P<ws>[ \t\r\f]+)|(?P<nl>\n)|(?P<com>;[^\n]*)|(?P<open>\()|(?P<close>\))"
                    r"|(?P<sym>[^\s();]+)")


@dataclass(frozen=True)
class Sym:
    """An atom: a name, a variable (``?x``), a keyword (``:method``), ``-``, ``<`` or ``=``."""

    text: str
    span: Span

    @property
    def lower(self) -> str:
        return self.text.lower()


@dataclass(frozen=True)
class SList:
    """A parenthesized list; `span` covers its opening parenthesis."""

    items: tuple["Node", ...]
    span: Span

    def head(self) -> str | None:
        """The lower-cased first symbol, None for an empty list or one starting with a list."""
        return self.items[0].lower if self.items and isinstance(self.items[0], Sym) else None


Node = Union[Sym, SList]


def read_sexpr(text: str, file: str) -> SList:
    """The single top-level list of `text`; MgError E951 (located) on anything else."""
    stack: list[tuple[list, Span]] = []
    top: list[Node] = []
    line, line_start = 1, 0
    for m in _TOKEN.finditer(text):
        kind = m.lastgroup
        if kind == "nl":
            line, line_start = line + 1, m.end()
            continue
        if kind in ("ws", "com"):
            continue
        col = m.start() - line_start + 1
        span = Span(file, line, col, line, col + len(m.group()))
        if kind == "open":
            if len(stack) >= MAX_SEXPR_DEPTH:
                raise MgError(error("E951", f"parentheses nested deeper than {MAX_SEXPR_DEPTH}", span))
            stack.append(([], span))
        elif kind == "close":
            if not stack:
                raise MgError(error("E951", "unbalanced ')'", span))
            items, opened = stack.pop()
            node = SList(tuple(items), opened)
            (stack[-1][0] if stack else top).append(node)
        else:
            (stack[-1][0] if stack else top).append(Sym(m.group(), span))
    if stack:
        raise MgError(error("E951", "unbalanced '(': the list opened here is never closed", stack[-1][1]))
    if not top:
        raise MgError(error("E951", "empty file: expected (define …)", Span(file, 1, 1, 1, 1)))
    if len(top) > 1 or not isinstance(top[0], SList):
        extra = top[1] if len(top) > 1 else top[0]
        raise MgError(error("E951", "expected exactly one (define …) in the file", extra.span))
    return top[0]
