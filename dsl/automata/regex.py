"""Regular expressions over opaque tokens: the AST, a parser and a printer that round-trip.

Syntax (docs/language.md, "Regular expressions and automata"): a token is a quoted string
(``"1.0-0→0.0-0"``, escapes ``\\"`` and ``\\\\``) or an identifier ``[A-Za-z_][A-Za-z0-9_]*``; ``eps`` is ε
and ``∅`` the empty language; juxtaposition is concatenation; ``|`` union; postfix ``*``, ``+``, ``?``;
parentheses group. Precedence: postfix > concatenation > union. ``a b`` is two symbols, ``ab`` one.

The parser builds a *normal* AST: `Concat` and `Union` are n-ary with at least two items and never
directly nested in themselves (associativity), so ``format_regex`` then ``parse_regex`` gives back an
equal value. Build ASTs with `concat` and `union`, which keep that normal form.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Union as _U

from dsl.core import MAX_NESTING_DEPTH, MgError, Span, error


@dataclass(frozen=True)
class Sym:
    """One symbol (an opaque token)."""

    name: str


@dataclass(frozen=True)
class Eps:
    """The empty word ε (written ``eps``)."""


@dataclass(frozen=True)
class Empty:
    """The empty language ∅ (written ``∅``); only state elimination of an empty automaton produces it."""


@dataclass(frozen=True)
class Concat:
    items: tuple["Regex", ...]


@dataclass(frozen=True)
class Union:
    items: tuple["Regex", ...]


@dataclass(frozen=True)
class Star:
    item: "Regex"


@dataclass(frozen=True)
class Plus:
    item: "Regex"


@dataclass(frozen=True)
class Optional:
    item: "Regex"


Regex = _U[Sym, Eps, Empty, Concat, Union, Star, Plus, Optional]


def concat(*items: Regex) -> Regex:
    """Concatenation in normal form (nested concatenations flattened; one item is itself; none is ε)."""
    flat: list[Regex] = []
    for item in items:
        flat.extend(item.items if isinstance(item, Concat) else (item,))
    if not flat:
        return Eps()
    return flat[0] if len(flat) == 1 else Concat(tuple(flat))


def union(*items: Regex) -> Regex:
    """Union in normal form (nested unions flattened; one item is itself; none is ∅)."""
    flat: list[Regex] = []
    for item in items:
        flat.extend(item.items if isinstance(item, Union) else (item,))
    if not flat:
        return Empty()
    return flat[0] if len(flat) == 1 else Union(tuple(flat))


def word_regex(word) -> Regex:
    """The regular expression of one word: its symbols concatenated (ε for the empty word)."""
    return concat(*(Sym(s) for s in word))


def symbols_of(regex: Regex) -> frozenset[str]:
    """Every symbol that occurs in `regex`."""
    if isinstance(regex, Sym):
        return frozenset({regex.name})
    if isinstance(regex, (Concat, Union)):
        return frozenset().union(*(symbols_of(r) for r in regex.items))
    if isinstance(regex, (Star, Plus, Optional)):
        return symbols_of(regex.item)
    return frozenset()


# ----------------------------------------------------------------------------------------------- printer

IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
RESERVED = frozenset({"eps"})


def format_symbol(name: str, quote_all: bool = False) -> str:
    """A symbol as written in a regex or `.mg` file: bare when it is an identifier, else quoted."""
    if not quote_all and IDENT.match(name) and name not in RESERVED:
        return name
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def format_regex(regex: Regex, quote_all: bool = False) -> str:
    """The text of `regex`, with the fewest parentheses the precedence needs.

    `quote_all` quotes every symbol (as the `.mg` writer does, so no symbol can read as a keyword).
    """
    return _fmt(regex, 0, quote_all)


def _fmt(r: Regex, context: int, q: bool = False) -> str:
    # context: 0 = anywhere, 1 = inside a concatenation, 2 = operand of a postfix operator
    if isinstance(r, Sym):
        return format_symbol(r.name, q)
    if isinstance(r, Eps):
        return "eps"
    if isinstance(r, Empty):
        return "∅"
    if isinstance(r, Union):
        text = " | ".join(_fmt(x, 0, q) for x in r.items)
        return f"({text})" if context >= 1 else text
    if isinstance(r, Concat):
        text = " ".join(_fmt(x, 1, q) for x in r.items)
        return f"({text})" if context >= 2 else text
    op = {Star: "*", Plus: "+", Optional: "?"}[type(r)]
    return _fmt(r.item, 2, q) + op


# ----------------------------------------------------------------------------------------------- parser

_TOKEN = re.compile(r'''
    (?P<ws>\s+)
  | (?P<str>"(?:[^"\\\n]|\\.)*")
  | (?P<ident>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<empty>∅)
  | (?P<op>[|*+?()])
''', re.VERBOSE)


def _tokenize(text: str, path: str, line: int, column: int) -> list[tuple[str, str, int, int]]:
    tokens: list[tuple[str, str, int, int]] = []
    pos, ln, col = 0, line, column
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            bad = text[pos]
            what = "an unterminated string" if bad == '"' else f"unexpected character {bad!r}"
            raise MgError(error("E501", f"regular expression: {what}", Span(path, ln, col, ln, col + 1)))
        kind, value = m.lastgroup, m.group()
        if kind != "ws":
            tokens.append((kind, value, ln, col))
        for ch in value:
            if ch == "\n":
                ln, col = ln + 1, 1
            else:
                col += 1
        pos = m.end()
    tokens.append(("end", "", ln, col))
    return tokens


def _unquote(text: str) -> str:
    return re.sub(r"\\(.)", r"\1", text[1:-1])


def parse_regex(text: str, path: str = "<regex>", line: int = 1, column: int = 1) -> Regex:
    """Parse `text` into a normal-form `Regex`; errors are `MgError` located at ``path:line:column``.

    `line` and `column` say where `text` starts in its file, so that diagnostics point into the `.mg`. A regex
    nested deeper than `dsl.core.MAX_NESTING_DEPTH` (groups, repeated postfix operators, unions inside
    concatenations) is E005, as in a `.mg` file: the printer and the constructions recurse on its tree.

    >>> format_regex(parse_regex('("1.0-0→0.0-0" | b)* b'))
    '("1.0-0→0.0-0" | b)* b'
    """
    tokens = _tokenize(text, path, line, column)
    pos = 0
    groups = 0      # parentheses open at `pos`: the parser's own recursion

    def fail(message: str, code: str = "E502") -> MgError:
        _, value, ln, col = tokens[pos]
        return MgError(error(code, f"regular expression: {message}",
                             Span(path, ln, col, ln, col + max(1, len(value)))))

    def too_deep() -> MgError:
        return fail(f"nested deeper than {MAX_NESTING_DEPTH} levels", "E005")

    # Each parse function returns the node and the height of the syntax tree it read (a group is a level).
    def parse_union() -> tuple[Regex, int]:
        nonlocal pos
        items = [parse_concat()]
        while tokens[pos][1] == "|" and tokens[pos][0] == "op":
            pos += 1
            items.append(parse_concat())
        return union(*(n for n, _ in items)), max(h for _, h in items) + (len(items) > 1)

    def parse_concat() -> tuple[Regex, int]:
        items = []
        while True:
            kind, value, _, _ = tokens[pos]
            if kind in ("str", "ident", "empty") or (kind == "op" and value == "("):
                items.append(parse_postfix())
            else:
                break
        if not items:
            found = "the end" if tokens[pos][0] == "end" else repr(tokens[pos][1])
            raise fail(f"expected a symbol, 'eps' or '(' but found {found}")
        return concat(*(n for n, _ in items)), max(h for _, h in items) + (len(items) > 1)

    def parse_postfix() -> tuple[Regex, int]:
        nonlocal pos
        node, height = parse_atom()
        while tokens[pos][0] == "op" and tokens[pos][1] in "*+?":
            if height >= MAX_NESTING_DEPTH:
                raise too_deep()
            node, height = {"*": Star, "+": Plus, "?": Optional}[tokens[pos][1]](node), height + 1
            pos += 1
        return node, height

    def parse_atom() -> tuple[Regex, int]:
        nonlocal pos, groups
        kind, value, _, _ = tokens[pos]
        if kind == "op":  # "("
            if groups >= MAX_NESTING_DEPTH:
                raise too_deep()
            pos += 1
            groups += 1
            inner, height = parse_union()
            if tokens[pos][1] != ")" or tokens[pos][0] != "op":
                raise fail("expected ')'")
            pos += 1
            groups -= 1
            if height >= MAX_NESTING_DEPTH:
                raise too_deep()
            return inner, height + 1
        pos += 1
        if kind == "empty":
            return Empty(), 1
        if kind == "ident":
            return (Eps() if value == "eps" else Sym(value)), 1
        return Sym(_unquote(value)), 1

    result, height = parse_union()
    if tokens[pos][0] != "end":
        raise fail(f"unexpected {tokens[pos][1]!r}")
    if height > MAX_NESTING_DEPTH:
        raise too_deep()
    return result
