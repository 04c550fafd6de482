"""The canonical layout of a `.mg` file (`mgc fmt`, the language server's formatting request).

The formatter never changes what a file means: it re-emits exactly the tokens of the file, in order, with
their comments, and decides only the white space between them. The rules, one layout for every file:

- every declaration starts on its own line at column 0; at most one blank line anywhere; no blank line at the
  start, one newline at the end, no trailing white space, no tabs;
- line breaks inside a declaration are the author's (as in gofmt), the formatter re-indents them: list
  declarations (`types`, `objects`, `predicates`, `init`, `categories`, `raisable`, `affordance`) continue
  under their first item, block items (lexicon and recognition entries, grammar productions, operator clauses,
  method bodies, automaton strings) are indented 2, an item's own continuation 4, and a production's `|`
  alternatives sit under its `->`;
- spacing inside a line: one space between tokens except none inside brackets, before `,` `;` `:` `)`, after a
  λ, around `*` `/` `^` and CCG slashes of the lexicon (recognition categories keep ` \\ `), after unary `-`;
  ` : ` in lexicon and recognition entries;
- consecutive one-line lexicon entries align their `:` and `:=`, recognition entries their `:`, productions
  their `->`; consecutive trailing comments align two spaces after the longest line.

`format_source` refuses (raises `MgError` with the syntax diagnostics) a file that does not parse.
Laws (tests/test_fmt.py): the token sequence is unchanged, and formatting is idempotent.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

from lark import Token, Tree

from dsl.core import MgError, Severity
from dsl.frontend.lexer import Source
from dsl.frontend.parser import grammar, parse_module, split_declarations

_GAP = re.compile(r"#[^\n]*|\n")
"""Comments and newlines in the text between two tokens (the rest there is spaces and tabs)."""

LIST_DECLS = {"types_decl": 6, "objects_decl": 8, "predicates_decl": 11, "init_decl": 5,
              "categories_decl": 11, "raisable_decl": 9, "affordance_decl": 11, "domain_decl": 7}
"""Declarations whose continuation lines align under the first item: the column of that item (0-based)."""

_OPEN = {"(", "[", "{"}
_CLOSE = {")", "]", "}"}
_CALL_RULES = {"name_args", "pred_sig", "params", "cat_params", "expr_args", "term_call", "cat_features"}
_ANGLE_RULES = {"nt_head", "nt_ref", "diamond_claim"}
_POSTFIX_RULES = {"re_star", "re_plus", "re_opt"}
_BLOCKS = {"lexicon_decl", "recognize_decl", "grammar_decl"}
"""Declarations whose items (entries, productions) each start a line."""


@dataclass(frozen=True)
class _Tok:
    """A token with the grammar rule it belongs to and the declaration it is in."""

    text: str
    type: str
    start: int
    end: int
    rule: str
    index: int          # position among the rule's children
    siblings: int       # number of the rule's children
    decl: str
    item: bool = False  # first token of a block item (entry, production, clause…)


@dataclass
class _Line:
    decl: int                       # ordinal of the declaration
    indent: int = 0
    cells: list[str] = field(default_factory=list)
    anchors: tuple[str, ...] = ()   # kinds of the anchor tokens that start cells[1:]
    comment: str | None = None
    under_arrow: int | None = None  # indent = the column of the production's `->` plus this
    blank_before: bool = False


_ITEMS = {"lex_entry", "rec_entry", "rec_goals", "production", "pre_clause", "add_clause", "del_clause",
          "method_pre", "method_vars", "subtasks", "method_order", "string_list"}
"""Rules whose first token starts a block item."""


def _tokens(tree: Tree) -> list[_Tok]:
    """The tokens of one declaration's parse tree, in order, with their rules."""
    firsts: set[int] = set()
    for sub in tree.iter_subtrees():
        if sub.data in _ITEMS:
            first = next(sub.scan_values(lambda v: isinstance(v, Token)), None)
            if first is not None:
                firsts.add(first.start_pos)
    out: list[_Tok] = []
    work: list = [tree]
    while work:
        node = work.pop()
        if isinstance(node, tuple):  # (token, parent, index)
            tok, parent, i = node
            out.append(_Tok(str(tok), tok.type, tok.start_pos, tok.end_pos, parent.data, i,
                            len(parent.children), tree.data, tok.start_pos in firsts))
            continue
        for i in range(len(node.children) - 1, -1, -1):
            child = node.children[i]
            work.append(child if isinstance(child, Tree) else (child, node, i))
    return out


def _space(prev: _Tok, cur: _Tok) -> bool:
    """Whether one space separates `prev` and `cur` on a line."""
    p, c = prev.text, cur.text
    lexicon = cur.decl == "lexicon_decl"
    # no space after
    if p in _OPEN or prev.type in ("LAMBDA", "SUB"):
        return False
    if p == "<" and prev.rule in _ANGLE_RULES:
        return False
    if p == "|" and prev.rule == "norm" and prev.index == 0:
        return False
    if prev.type in ("MUL", "POW") or (prev.type == "SLASH" and lexicon):
        return False
    # no space before
    if c in _CLOSE or c == ",":
        return False
    if c == ";":
        return cur.rule == "production"
    if c == ":":
        return cur.rule in ("lex_entry", "rec_entry")
    if c == "." and cur.rule == "lam":
        return False
    if c == ">" and cur.rule in _ANGLE_RULES:
        return False
    if c == "|" and cur.rule == "norm" and cur.index == cur.siblings - 1:
        return False
    if cur.rule in _POSTFIX_RULES and c in "*+?":
        return False
    if cur.type in ("MUL", "POW") or (cur.type == "SLASH" and lexicon):
        return False
    if c in ("(", "[") and cur.rule in _CALL_RULES and prev.type in ("NAME", "RPAR"):
        return False
    return True


def _anchor(tok: _Tok) -> str | None:
    """The alignment anchor a token starts, if any."""
    if tok.rule == "lex_entry" and tok.text in (":", ":="):
        return "lex" + tok.text
    if tok.rule == "rec_entry" and tok.text == ":":
        return "rec:"
    if tok.rule == "production" and tok.text == "->":
        return "->"
    return None


def _indent(tok: _Tok) -> tuple[int, int | None]:
    """(indent, offset under the production's `->`) of a token that starts a continuation line."""
    if tok.decl in LIST_DECLS:
        return LIST_DECLS[tok.decl], None
    if tok.decl == "grammar_decl":
        if tok.item:
            return 2, None
        return 0, (0 if tok.text == "|" and tok.rule == "production" else 3)
    if tok.decl in ("lexicon_decl", "recognize_decl"):
        return (2 if tok.item else 4), None
    return 2, None


@dataclass(frozen=True)
class _Comment:
    text: str
    column: int          # in the source, 0-based
    top: bool            # between declarations (not between two tokens of one)


def _events(text: str) -> list[tuple[int, object]]:
    """(newlines before it, token or comment) for the whole file, in order."""
    events: list[tuple[int, object]] = []
    pos = 0
    newlines = 0

    def gap(a: int, b: int, top: bool) -> None:
        nonlocal newlines
        for m in _GAP.finditer(text, a, b):
            if m.group() == "\n":
                newlines += 1
                continue
            column = m.start() - (text.rfind("\n", 0, m.start()) + 1)
            events.append((newlines, _Comment(m.group().rstrip(), column, top)))
            newlines = 0

    starts = split_declarations(text)
    for a, b in zip(starts, starts[1:] + [len(text)]):
        tree = grammar().parse(Source(text, a, b), start="decl")
        toks = _tokens(tree)
        for k, tok in enumerate(toks):
            gap(pos, tok.start, k == 0)
            events.append((newlines if k else max(newlines, 1), tok if k else ("first", tok)))
            newlines = 0
            pos = tok.end
    gap(pos, len(text), True)
    return events


def format_source(text: str, path: str = "<string>") -> str:
    """The canonical layout of `text`; raises `MgError` with the syntax errors when the file does not parse.

    >>> format_source("types  object,block<object\\n")
    'types object, block < object\\n'
    """
    _, diagnostics = parse_module(text, path)
    errors = [d for d in diagnostics if d.severity == Severity.ERROR]
    if errors:
        raise MgError(errors)
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    lines: list[_Line] = []
    pending: list[tuple[_Comment, bool]] = []
    cur: _Line | None = None
    prev: _Tok | None = None
    ordinal = -1
    for newlines, ev in _events(text):
        blank = newlines >= 2
        if isinstance(ev, _Comment):
            if newlines == 0 and cur is not None:
                cur.comment = ev.text
            elif ev.top:
                indent = 0 if ev.column == 0 else 2
                lines.append(_Line(ordinal, indent, [], (), ev.text, None, blank))
                cur = None
            else:
                pending.append((ev, blank))
                cur = None
            continue
        first = isinstance(ev, tuple)
        tok: _Tok = ev[1] if first else ev
        if first:
            ordinal += 1
        if first or newlines or (tok.item and tok.decl in _BLOCKS and prev.rule != tok.decl):
            indent, under = (0, None) if first else _indent(tok)
            for comment, was_blank in pending:
                lines.append(_Line(ordinal, indent, [], (), comment.text, under, was_blank))
            pending.clear()
            cur = _Line(ordinal, indent, [tok.text], (), None, under, blank)
            lines.append(cur)
        else:
            anchor = _anchor(tok)
            if anchor:
                cur.cells.append(tok.text)
                cur.anchors += (anchor,)
            else:
                cur.cells[-1] += (" " if _space(prev, tok) else "") + tok.text
        prev = tok
    for comment, was_blank in pending:  # pragma: no cover - a declaration never ends with a comment inside it
        lines.append(_Line(ordinal, 0, [], (), comment.text, None, was_blank))
    return _render(lines)


def _render(lines: list[_Line]) -> str:
    _align_cells(lines)
    arrow: int | None = None
    for line in lines:
        if line.under_arrow is not None:
            line.indent = (arrow if arrow is not None else 2) + line.under_arrow
        if line.anchors and line.anchors[0] == "->":
            arrow = line.indent + len(line.cells[0]) + 1
    codes = [" " * line.indent + " ".join(line.cells) if line.cells else "" for line in lines]
    out: list[str] = []
    i = 0
    while i < len(lines):
        j = i
        if lines[i].cells and lines[i].comment is not None:
            while j + 1 < len(lines) and lines[j + 1].cells and lines[j + 1].comment is not None \
                    and not lines[j + 1].blank_before:
                j += 1
            width = max(len(codes[k].rstrip()) for k in range(i, j + 1)) + 2
            for k in range(i, j + 1):
                if lines[k].blank_before and out:
                    out.append("")
                out.append(codes[k].rstrip().ljust(width) + lines[k].comment)
        else:
            line = lines[i]
            if line.blank_before and out:
                out.append("")
            out.append(codes[i] if line.cells else " " * line.indent + (line.comment or ""))
        i = j + 1
    return "".join(s.rstrip() + "\n" for s in out)


def _align_cells(lines: list[_Line]) -> None:
    """Pad the cells of runs of consecutive lines with the same anchors so that the anchors line up."""
    i = 0
    while i < len(lines):
        line = lines[i]
        if not line.anchors:
            i += 1
            continue
        j = i
        while j + 1 < len(lines) and lines[j + 1].anchors == line.anchors \
                and not lines[j + 1].blank_before and lines[j + 1].indent == line.indent:
            j += 1
        run = lines[i:j + 1]
        for c in range(len(line.anchors)):
            width = max(len(x.cells[c]) for x in run)
            for x in run:
                x.cells[c] = x.cells[c].ljust(width)
        i = j + 1


def is_formatted(text: str, path: str = "<string>") -> bool:
    """Whether `text` is already in the canonical layout (raises `MgError` when it does not parse)."""
    return format_source(text, path) == text
