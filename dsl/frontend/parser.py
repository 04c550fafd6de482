"""The `.mg` parser: text → Lark LALR trees → the typed AST of `dsl.frontend.ast` (built by `dsl.frontend.builder`),
with spans, and syntax diagnostics.

One Lark grammar (`mg.lark`) with several start symbols serves the whole language and its pieces:
`parse_term` (λ-terms), `parse_category` (CCG categories), `parse_expr` and `parse_regex` parse a fragment;
`parse_module` parses a file. A file is split at the reserved declaration keywords (`dsl.core.DECLARATION_KEYWORDS`)
and every declaration is parsed on its own, so one run reports every independent syntax error (lexicon and recognition blocks are
further split into entries when they fail). Lark objects never leave this module.
"""
from __future__ import annotations

import dataclasses
import re
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterator

from lark import Lark, Token
from lark.exceptions import LarkError, UnexpectedInput, UnexpectedToken

from dsl.core import (DECLARATION_KEYWORDS, MAX_DIAGNOSTICS, App, Atomic, Category, Const, Diagnostic, Expr,
                      Functor, Lam, MgError, SetFunctor, Span, Term, Var, error, nearest)
from dsl.frontend import ast
from dsl.frontend.builder import MAX_NESTING_DEPTH, AstBuilder, TooDeep
from dsl.frontend.lexer import LexError, LineIndex, MgLexer, Source

# Syntax diagnostic codes (documented in docs/language.md).
E_SYNTAX = "E001"
E_CHARACTER = "E002"
E_EOF = "E003"
E_STRING = "E004"
E_NESTING = "E005"

_START = ["decl", "lex_entry", "rec_item", "term_input", "category_input", "expr_input", "regex_input"]
_SCAN = re.compile(
    r'(?P<str>"(?:[^"\\\n]|\\.)*"?)|(?P<com>#[^\n]*)|(?<![A-Za-z0-9_])(?P<kw>'
    + "|".join(DECLARATION_KEYWORDS) + r")(?![A-Za-z0-9_])")
_LEX_SPLIT = re.compile(r'(?P<str>"(?:[^"\\\n]|\\.)*"?)|(?P<com>#[^\n]*)')
_REC_SPLIT = re.compile(r"(?m)^[ \t]*(?:goals\b|[A-Za-z_][A-Za-z0-9_]*[ \t]*[(:])")


@lru_cache(maxsize=1)
def grammar() -> Lark:
    """The one Lark LALR parser of the language (built once per process), fed by `dsl.frontend.lexer.MgLexer`."""
    text = (Path(__file__).with_name("mg.lark")).read_text(encoding="utf-8")
    return Lark(text, parser="lalr", lexer=MgLexer, start=_START, keep_all_tokens=True,
                maybe_placeholders=False)




# ----------------------------------------------------------------------------------------------- parsing one chunk


def _expected(names) -> str:
    """The terminals a parser state accepts, as a reader would write them: `'add'`, `':='`, `a name`."""
    literals = grammar_literals()
    pretty = sorted({_TOKEN_NAMES.get(n) or (f"'{literals[n]}'" if n in literals else n.lower()) for n in names})
    if len(pretty) > 8:
        pretty = pretty[:8] + ["…"]
    return ", ".join(pretty)


@lru_cache(maxsize=1)
def grammar_literals() -> dict[str, str]:
    """Terminal name → its literal text, for the grammar's keyword and punctuation terminals."""
    return {t.name: t.pattern.value for t in grammar().terminals if type(t.pattern).__name__ == "PatternStr"}


_TOKEN_NAMES = {
    "NAME": "a name", "STRING": "a string", "NUMBER": "a number", "LPAR": "'('", "RPAR": "')'",
    "LSQB": "'['", "RSQB": "']'", "LBRACE": "'{'", "RBRACE": "'}'", "COMMA": "','", "COLON": "':'",
    "SEMICOLON": "';'", "DOT": "'.'", "EQUAL": "'='", "LESSTHAN": "'<'", "MORETHAN": "'>'", "SLASH": "'/' or '\\'",
    "LAMBDA": "'\\'", "VBAR": "'|'", "STAR": "'*'", "PLUS": "'+'", "QMARK": "'?'", "AT": "'@'", "CMP": "a comparison",
    "ADD": "'+' or '-'", "SUB": "'-'", "MUL": "'*' or '/'", "POW": "'^'", "NOT": "'not'", "AND": "'and'",
    "OR": "'or'", "$END": "end of input",
}


def _syntax_diagnostic(exc: Exception, source: Source, index: LineIndex) -> Diagnostic:
    if isinstance(exc, LexError):
        span = index.span(exc.pos, exc.pos + 1)
        if exc.char == '"':
            return error(E_STRING, "unterminated string (a string ends with '\"' on the same line)", span)
        shown = repr(exc.char) if exc.char.isprintable() else f"U+{ord(exc.char):04X}"
        return error(E_CHARACTER, f"unexpected character {shown}", span)
    if isinstance(exc, UnexpectedToken) and exc.token.type != "$END":
        tok = exc.token
        span = index.span(tok.start_pos, tok.end_pos)
        shown = str(tok) if len(str(tok)) <= 40 else str(tok)[:40] + "…"
        return error(E_SYNTAX, f"unexpected {shown!r}; expected {_expected(exc.expected)}", span)
    tok = getattr(exc, "token", None)
    at = tok.end_pos if tok is not None and tok.end_pos is not None else source.start
    at = max(source.start, min(at, source.end))
    expected = getattr(exc, "expected", None) or ()
    return error(E_EOF, f"unexpected end of input; expected {_expected(expected)}", index.span(at, at))


def _parse_chunk(source: Source, builder: AstBuilder, start: str):
    """Parse `source` from symbol `start`: (AST value, None) or (None, diagnostic)."""
    try:
        tree = grammar().parse(source, start=start)
    except (UnexpectedInput, LexError) as exc:
        return None, _syntax_diagnostic(exc, source, builder.index)
    except LarkError as exc:  # pragma: no cover - Lark internals; report rather than crash
        return None, error(E_SYNTAX, f"cannot parse: {type(exc).__name__}",
                           builder.index.span(source.start, source.start))
    try:
        value, too_deep = builder.build(tree)
    except TooDeep as exc:
        return None, error(E_NESTING, f"expression nested deeper than {MAX_NESTING_DEPTH} levels", exc.span)
    if too_deep is not None:
        first = next((t for t in too_deep.scan_values(lambda v: isinstance(v, Token))), None)
        at = first.start_pos if first is not None else source.start
        return None, error(E_NESTING, f"nesting deeper than {MAX_NESTING_DEPTH} levels",
                           builder.index.span(at, at + 1))
    return value, None


# ----------------------------------------------------------------------------------------------- chunks


def split_declarations(text: str) -> list[int]:
    """Offsets where top-level declarations start (a declaration keyword outside strings and comments).

    Offset 0 is included when the file has anything but comments before the first keyword, so stray
    text there is reported too.
    """
    starts = [m.start() for m in _SCAN.finditer(text) if m.lastgroup == "kw"]
    if _meaningful(text[:starts[0]] if starts else text):
        starts.insert(0, 0)
    return starts


def _meaningful(prefix: str) -> bool:
    """True when `prefix` holds more than whitespace and comments."""
    return any(line.split("#", 1)[0].strip() for line in prefix.split("\n"))


def _entry_starts(text: str, a: int, b: int, head: str) -> Iterator[int]:
    """Offsets of entry starts inside a lexicon (its phrase strings) or recognize block (line-initial items),
    found lazily (the caller may stop early)."""
    if head == "lexicon":
        return (m.start() for m in _LEX_SPLIT.finditer(text, a, b) if m.lastgroup == "str")
    return (at for m in _REC_SPLIT.finditer(text, a, b)
            for at in (m.start() + len(m.group(0)) - len(m.group(0).lstrip()),) if at > a + len(head))


def _parse_block(source: Source, builder: AstBuilder, head: str,
                 budget: int = MAX_DIAGNOSTICS) -> tuple[Any, list[Diagnostic]]:
    """Re-parse a failed lexicon/recognize block entry by entry so that each bad entry is reported — at most
    `budget` of them, then E008 (a megabyte of ``"`` is half a million one-character entries)."""
    text, a, b = source
    start = "lex_entry" if head == "lexicon" else "rec_item"
    offsets = _entry_starts(text, a, b, head)
    diagnostics: list[Diagnostic] = []
    items = []
    lo = next(offsets, b)
    if _meaningful(text[a + len(head):lo]):
        _, diag = _parse_chunk(Source(text, a + len(head), lo), builder, start)
        if diag:
            diagnostics.append(diag)
    while lo < b:
        hi = next(offsets, b)
        if len(diagnostics) >= budget:
            diagnostics.append(error("E008", f"too many errors; stopped after {len(diagnostics)}",
                                     builder.index.span(lo, lo)))
            break
        value, diag = _parse_chunk(Source(text, lo, hi), builder, start)
        if diag:
            diagnostics.append(diag)
        else:
            items.append(value)
        lo = hi
    span = builder.index.span(a, a + len(head))
    node = ast.LexiconNode(tuple(items), span) if head == "lexicon" else ast.RecognizeNode(tuple(items), span)
    return node, diagnostics


_LINE_WORD = re.compile(r"(?m)^([A-Za-z_][A-Za-z0-9_]*)(?![A-Za-z0-9_])")

KEYWORD_CUTOFF = 0.75
"""Least nearness (`dsl.core.nearest`) for a line-initial word to be taken as a misspelled declaration keyword:
``operater``, ``lexicn`` and ``predicate`` are, ``order`` and ``located`` are not."""


def _misspelled_keyword(text: str, a: int, b: int) -> tuple[int, str, str] | None:
    """The first line-initial word of ``text[a:b]`` (after its first character) that is a near miss of a
    declaration keyword: (offset, the word, the keyword), or None."""
    for m in _LINE_WORD.finditer(text, a + 1, b):
        word = m.group(1)
        if word in DECLARATION_KEYWORDS:
            continue
        near = nearest(word, DECLARATION_KEYWORDS, n=1, cutoff=KEYWORD_CUTOFF)
        if near:
            return m.start(), word, near[0]
    if a < b:  # the chunk itself may start with one (the first declaration of a file)
        m = _LINE_WORD.match(text, a, b)
        if m and m.group(1) not in DECLARATION_KEYWORDS:
            near = nearest(m.group(1), DECLARATION_KEYWORDS, n=1, cutoff=KEYWORD_CUTOFF)
            if near:
                return a, m.group(1), near[0]
    return None


class _Parsed:
    """What `parse_module` collects: the declarations and the syntax diagnostics."""

    def __init__(self, text: str, path: str):
        self.text, self.path = text, path
        self.builder = AstBuilder(text, LineIndex(text, path))
        self.decls: list = []
        self.diagnostics: list[Diagnostic] = []

    def chunk(self, a: int, b: int, recover: bool = True) -> None:
        """Parse ``text[a:b]`` as one declaration; on failure, recover at a misspelled keyword or entry by
        entry (lexicon, recognize)."""
        text, builder = self.text, self.builder
        source = Source(text, a, b)
        value, diag = _parse_chunk(source, builder, "decl")
        if diag is None:
            self.decls.append(value)
            return
        cut = _misspelled_keyword(text, a, b) if recover and diag.code != E_NESTING else None
        if cut is not None:
            at, word, keyword = cut
            if at > a and _meaningful(text[a:at]):
                self.chunk(a, at, recover=False)
            self.misspelled(at, b, word, keyword)
            return
        head = _LINE_WORD.match(text, a, b)
        for block in ("lexicon", "recognize"):
            if head and head.group(1) == block and diag.code != E_NESTING:
                value, diags = _parse_block(source, builder, block, max(1, MAX_DIAGNOSTICS - len(self.diagnostics)))
                self.decls.append(value)
                self.diagnostics.extend(diags or [diag])
                return
        self.diagnostics.append(diag)

    def misspelled(self, a: int, b: int, word: str, keyword: str) -> None:
        """``operater GO_TO(…)``: one error at the word, and the declaration read as the keyword's, so that what
        it declares is known to the checker (no false 'undefined GO_TO' follows)."""
        span = self.builder.index.span(a, a + len(word))
        self.diagnostics.append(error(E_SYNTAX, f"unknown declaration keyword '{word}'", span,
                                      f"did you mean '{keyword}'?"))
        # the declaration with its keyword mended, after a stand-in prefix that puts it at the same line and
        # column (columns after the word on its line shift by the length difference)
        prefix = "\n" * (span.line - 1) + " " * (span.column - 1)
        fixed = prefix + keyword + self.text[a + len(word):b]
        builder = AstBuilder(fixed, LineIndex(fixed, self.path))
        value, diag = _parse_chunk(Source(fixed, len(prefix), len(fixed)), builder, "decl")
        if diag is None:
            self.decls.append(value)
        elif diag.code != E_SYNTAX or diag.span.line != span.line:
            self.diagnostics.append(_unmended(diag, span, len(keyword) - len(word)))


def _unmended(diag: Diagnostic, word: Span, shift: int) -> Diagnostic:
    """`diag`, found in a declaration whose misspelled keyword at `word` was mended into one `shift` characters
    longer, placed back in the file as written: columns after the keyword on its line move back by `shift`,
    columns inside it stay inside the word.

    >>> from dsl.core import error
    >>> at = Span("f.mg", 3, 1, 3, 4)                  # 'typ' mended into 'types'
    >>> str(_unmended(error("E003", "x", Span("f.mg", 3, 6, 3, 6)), at, 2).span)
    'f.mg:3:4'
    """
    start, keyword_end = word.column, word.column + (word.end_column - word.column) + shift

    def back(line: int, column: int) -> int:
        if line != word.line or column <= start:
            return column
        if column < keyword_end:                      # inside the mended keyword: inside the word
            return min(column, word.end_column)
        return column - shift

    s = diag.span
    moved = Span(s.file, s.line, back(s.line, s.column), s.end_line, back(s.end_line, s.end_column))
    return dataclasses.replace(diag, span=moved)


def parse_module(text: str, path: str = "<string>") -> tuple[ast.Module, list[Diagnostic]]:
    """Parse a whole file: every declaration that parses, and a diagnostic for every one that does not.

    A declaration that does not parse is recovered where it can be: at a line that starts with a misspelled
    declaration keyword (``operater``: one error with a did-you-mean, and the declaration read as meant), or
    entry by entry in a lexicon or recognize block. Parsing stops after `MAX_DIAGNOSTICS` syntax errors (a
    many-megabyte garbage file would otherwise take minutes to report millions of errors).
    """
    parsed = _Parsed(text, path)
    starts = split_declarations(text)
    for a, b in zip(starts, starts[1:] + [len(text)]):
        if len(parsed.diagnostics) >= MAX_DIAGNOSTICS:
            parsed.diagnostics.append(error("E008", f"too many errors; stopped after {len(parsed.diagnostics)}",
                                            parsed.builder.index.span(a, a)))
            break
        parsed.chunk(a, b)
    return ast.Module(path, tuple(parsed.decls)), parsed.diagnostics


# ----------------------------------------------------------------------------------------------- fragments


def _fragment(text: str, path: str, start: str):
    builder = AstBuilder(text, LineIndex(text, path))
    value, diag = _parse_chunk(Source(text, 0, len(text)), builder, start)
    if diag is not None:
        raise MgError([diag])
    return value


def term_value(node: ast.TermNode, bound: frozenset[str] = frozenset(), depth: int = 0) -> Term:
    """The `dsl.core.lam` term of a syntax tree: names bound by an enclosing λ become `Var`, others `Const`.

    ``\\x y. t`` becomes ``Lam(x, Lam(y, t))``. Raises `MgError` (E005) past `MAX_NESTING_DEPTH`.
    """
    if depth > MAX_NESTING_DEPTH:
        raise MgError([error(E_NESTING, f"λ-term nested deeper than {MAX_NESTING_DEPTH} levels", node.span)])
    if isinstance(node, ast.TName):
        return Var(node.name) if node.name in bound else Const(node.name)
    if isinstance(node, ast.TLam):
        if depth + len(node.params) > MAX_NESTING_DEPTH:
            raise MgError([error(E_NESTING, f"λ-term nested deeper than {MAX_NESTING_DEPTH} levels "
                                            f"({len(node.params)} binders here)", node.span)])
        inner = bound | {p.name for p in node.params}
        body = term_value(node.body, inner, depth + len(node.params))
        for p in reversed(node.params):
            body = Lam(p.name, body)
        return body
    return App(term_value(node.fn, bound, depth + 1),
               tuple(term_value(a, bound, depth + 1) for a in node.args))


def category_value(node: ast.CategoryNode) -> Category:
    """The `dsl.core.category` value of a syntax tree (features already sorted by the parser)."""
    if isinstance(node, ast.CAtomic):
        return Atomic(node.name, tuple(f.name for f in node.features), tuple(p.name for p in node.params))
    if isinstance(node, ast.CFunctor):
        return Functor(category_value(node.result), node.direction, category_value(node.argument))
    return SetFunctor(category_value(node.result), node.direction,
                      tuple(category_value(a) for a in node.arguments))


def parse_term_node(text: str, path: str = "<string>") -> ast.TermNode:
    """The syntax tree (with spans) of a λ-term."""
    return _fragment(text, path, "term_input")


def parse_term(text: str, path: str = "<string>") -> Term:
    """Parse a λ-term: ``\\x. pick_up(x)``, ``λx y. and(x, y)``, ``t @ s``. Raises `MgError` when malformed.

    >>> parse_term(r"\\x. f(x, c)")
    Lam(var='x', body=App(fn=Const(name='f'), args=(Var(name='x'), Const(name='c'))))
    """
    return term_value(parse_term_node(text, path))


def parse_category(text: str, path: str = "<string>") -> Category:
    r"""Parse a CCG category: ``S\NP/NP`` (= ``(S\NP)/NP``), ``A\{B, C}``, ``Grasp(o)``, ``NP[sg]``.

    >>> str(parse_category(r"S\NP/NP"))
    '(S\\NP)/NP'
    """
    return category_value(_fragment(text, path, "category_input"))


def parse_expr(text: str, path: str = "<string>") -> Expr:
    """Parse a guard/rule expression: ``|x - x_r| < eps``, ``x_0 + 0.5*a_m*t^2``."""
    return _fragment(text, path, "expr_input")


def parse_regex(text: str, path: str = "<string>") -> ast.RegexNode:
    """Parse an automaton regular expression over opaque tokens: ``("a" | b)* "c"? eps``."""
    return _fragment(text, path, "regex_input")
