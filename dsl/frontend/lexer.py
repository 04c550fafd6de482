"""The `.mg` lexer: one regular expression over the whole text, keywords resolved by the LALR parser state.

Lark's own contextual lexer tries a regex per parser state for every token; for a 10,000-line file that
is most of the parse time. This lexer matches every token with one compiled pattern (the C regex engine
walks the text) and asks the parser state only when a lexeme can be several terminals: a word that is a
keyword (``and`` is the keyword AND in a guard but an ordinary NAME in ``\\p. and(p, q)``), ``-`` (binary
or unary), ``/`` and ``\\`` (CCG slash, division, λ), ``<`` and ``>`` (brackets or comparison). That is
the same contract as Lark's contextual lexer: a keyword is a keyword only where the grammar expects it.

Positions are code-point offsets into the whole file; `LineIndex` turns them into 1-based lines and columns.
"""
from __future__ import annotations

import re
from bisect import bisect_right
from typing import Iterator, NamedTuple

from lark import Token
from lark.lexer import Lexer

from dsl.core import Span

_TOKEN = re.compile(r"""
   (?P<ws>(?:[ \t\r\n\f]+|\#[^\n]*)+)
  |(?P<STRING>"(?:[^"\\\n]|\\.)*")
  |(?P<NUMBER>[0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?)
  |(?P<word>[A-Za-z_][A-Za-z0-9_]*)
  |(?P<op>:=|->|<=|>=|==|!=|[()\[\]{},;:.=<>+\-*/\\^|@?λ∅])
  |(?P<bad>.)
""", re.VERBOSE | re.DOTALL)

_new_object = object.__new__
_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_GENERIC = ("NAME", "STRING", "NUMBER", "COMMENT", "WS")


class Source(NamedTuple):
    """The part ``text[start:end]`` of a file that one parse reads (no copy is made)."""

    text: str
    start: int
    end: int


class LexError(Exception):
    """A character that starts no token, at code-point offset `pos`."""

    def __init__(self, pos: int, char: str):
        super().__init__(f"unexpected character {char!r} at offset {pos}")
        self.pos = pos
        self.char = char


class LineIndex:
    """Offsets → 1-based (line, column) in code points, by bisection over the line starts."""

    def __init__(self, text: str, file: str):
        self.file = file
        self.starts = [0]
        self.starts.extend(m.end() for m in re.finditer("\n", text))

    def position(self, offset: int) -> tuple[int, int]:
        i = bisect_right(self.starts, offset) - 1
        return i + 1, offset - self.starts[i] + 1

    def span(self, start: int, end: int) -> Span:
        starts = self.starts
        i = bisect_right(starts, start) - 1
        line_start = starts[i]
        if i + 1 == len(starts) or end < starts[i + 1]:  # the common case: one line
            end_line, end_column = i + 1, end - line_start + 1
        else:
            end_line, end_column = self.position(end)
        # A Span built field by field: the same frozen value as Span(...), three times cheaper, and every
        # token and node of a file gets one.
        span = _new_object(Span)
        fields = span.__dict__
        fields["file"] = self.file
        fields["line"] = i + 1
        fields["column"] = start - line_start + 1
        fields["end_line"] = end_line
        fields["end_column"] = end_column
        return span


class MgLexer(Lexer):
    """A Lark lexer (interface 2: it sees the parser state) over `Source` inputs."""

    __future_interface__ = 2

    def __init__(self, lexer_conf):
        terminals = list(lexer_conf.terminals)
        literal: dict[str, list[str]] = {}
        patterns = []
        for t in terminals:
            if type(t.pattern).__name__ == "PatternStr":
                literal.setdefault(t.pattern.value, []).append(t.name)
            elif t.name not in _GENERIC:
                patterns.append((t.name, re.compile(t.pattern.to_regexp())))
        self.keywords: dict[str, tuple[str, ...]] = {
            word: tuple(names) + ("NAME",) for word, names in literal.items() if _WORD.match(word)}
        self.operators: dict[str, tuple[str, ...]] = {}
        for op in (":=", "->", "<=", ">=", "==", "!=", *"()[]{},;:.=<>+-*/\\^|@?λ∅"):
            names = list(literal.get(op, ()))
            names += [name for name, rx in patterns if rx.fullmatch(op) and name not in names]
            self.operators[op] = tuple(names) or ("$UNKNOWN",)

    def lex(self, lexer_state, parser_state) -> Iterator[Token]:
        source: Source = lexer_state.text
        states = parser_state.parse_conf.states
        keywords, operators = self.keywords, self.operators
        new_str = str.__new__
        for m in _TOKEN.finditer(source.text, source.start, source.end):
            kind = m.lastgroup
            if kind == "ws":
                continue
            value = m.group()
            if kind == "word":
                options = keywords.get(value)
                if options is None:
                    kind = "NAME"
                else:
                    accepted = states[parser_state.position]
                    kind = next((o for o in options if o in accepted), "NAME")
            elif kind == "op":
                options = operators[value]
                if len(options) == 1:
                    kind = options[0]
                else:
                    accepted = states[parser_state.position]
                    kind = next((o for o in options if o in accepted), options[0])
            elif kind == "bad":
                raise LexError(m.start(), value)
            tok = new_str(Token, value)  # Token(kind, value, start, …) without its argument juggling
            tok.type, tok.value, tok.start_pos, tok.end_pos = kind, value, m.start(), m.end()
            tok.line = tok.column = tok.end_line = tok.end_column = None
            yield tok
