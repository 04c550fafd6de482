"""The `.mg` parser: Lark LALR trees → the typed AST of `dsl.frontend.ast`, with spans, and syntax diagnostics.

One Lark grammar (`mg.lark`) with several start symbols serves the whole language and its pieces:
`parse_term` (λ-terms), `parse_category` (CCG categories), `parse_expr` and `parse_regex` parse a fragment;
`parse_module` parses a file. A file is split at the reserved declaration keywords and every declaration is
parsed on its own, so one run reports every independent syntax error (lexicon and recognition blocks are
further split into entries when they fail). Lark objects never leave this module.
"""
from __future__ import annotations

import dataclasses
import re
from functools import lru_cache
from pathlib import Path
from typing import Any, NamedTuple

from lark import Lark, Token, Tree
from lark.exceptions import LarkError, UnexpectedInput, UnexpectedToken

from dsl.frontend import ast
from dsl.core import (Assign, BinOp, Call, Expr, Guard, Name, NonterminalRef, Num, Production, SemanticAction,
    Terminal, UnOp)
from dsl.core import Atomic, Category, Functor, SetFunctor
from dsl.core import MAX_DIAGNOSTICS
from dsl.core import Diagnostic, MgError, Span, error
from dsl.frontend.lexer import LexError, LineIndex, MgLexer, Source
from dsl.core import App, Const, Lam, Term, Var

MAX_NESTING_DEPTH = 100
"""Deepest nesting (parse-tree levels inside one declaration, or λ-binders/applications inside one term)
accepted. Every later stage (β-reduction, category unification, expression evaluation) walks these trees
recursively; the limit keeps them far from Python's recursion limit. Exceeding it is error E005."""

DECLARATION_KEYWORDS = ("domain", "types", "objects", "predicates", "init", "operator", "task", "method",
                        "categories", "raisable", "lexicon", "recognize", "affordance", "automaton", "grammar",
                        "check")
"""Reserved words that start a top-level declaration; the parser resynchronises at each of them."""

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
_ESCAPE = re.compile(r"\\(.)")
_ESCAPES = {"n": "\n", "t": "\t"}


@lru_cache(maxsize=1)
def grammar() -> Lark:
    """The one Lark LALR parser of the language (built once per process), fed by `dsl.frontend.lexer.MgLexer`."""
    text = (Path(__file__).with_name("mg.lark")).read_text(encoding="utf-8")
    return Lark(text, parser="lalr", lexer=MgLexer, start=_START, keep_all_tokens=True,
                maybe_placeholders=False)


_KEPT = frozenset({"NAME", "STRING", "NUMBER", "OR", "AND", "NOT", "CMP", "ADD", "SUB", "MUL", "POW", "SLASH",
                   "LAMBDA"})
"""Terminals the AST builder sees; keywords and punctuation only contribute their positions to spans."""


class _Meta(NamedTuple):
    """Code-point offsets of a node's first and last token (None, None for an empty node)."""

    start: int | None
    end: int | None

    @property
    def empty(self) -> bool:
        return self.start is None


def unquote(token: str) -> str:
    """The text of a string literal: quotes removed, ``\\"`` ``\\\\`` ``\\n`` ``\\t`` decoded (never `eval`)."""
    return _ESCAPE.sub(lambda m: _ESCAPES.get(m.group(1), m.group(1)), token[1:-1])


_BINARY = {"OR": 1, "AND": 2, "CMP": 4, "ADD": 5, "MUL": 6, "POW": 8}
"""Binding strength of the binary operators of an expression chain (prefix `not` is 3, prefix `-` is 7)."""


class _TooDeep(Exception):
    """An expression chain nests deeper than MAX_NESTING_DEPTH (raised while building, reported as E005)."""

    def __init__(self, span: Span):
        super().__init__("expression too deep")
        self.span = span


class _Tag(NamedTuple):
    tag: str
    value: Any


# ----------------------------------------------------------------------------------------------- tree → AST


class _Builder:
    """Turns Lark trees of one file into `dsl.frontend.ast` values with spans.

    Each rule (or alias) of mg.lark has a method ``rule(meta, children)`` where `meta` holds the node's
    offsets and `children` are the built children and the kept tokens; `build` calls them bottom-up without
    recursion and refuses trees nested deeper than `MAX_NESTING_DEPTH`.
    """

    def __init__(self, text: str, index: LineIndex):
        self.text = text
        self.index = index
        self.heights: dict[int, int] = {}  # id(expression) → its height, for the nesting limit

    def build(self, root: Tree) -> tuple[Any, Tree | None]:
        """(value, None), or (None, the first subtree nested deeper than MAX_NESTING_DEPTH).

        The depth is measured first without recursion; only a tree within the limit is built (recursively,
        at most MAX_NESTING_DEPTH frames deep).
        """
        work = [(root, 1)]
        while work:
            node, depth = work.pop()
            if depth > MAX_NESTING_DEPTH:
                return None, node
            depth += 1
            work.extend((c, depth) for c in node.children if type(c) is Tree)
        return self._node(root)[0], None

    def _node(self, node: Tree) -> tuple[Any, int | None, int | None]:
        kids = []
        first = last = None
        for c in node.children:
            if type(c) is Tree:
                value, lo, hi = self._node(c)
                kids.append(value)
            else:
                lo, hi = c.start_pos, c.end_pos
                if c.type in _KEPT:
                    kids.append(c)
            if lo is not None:
                if first is None:
                    first = lo
                last = hi
        return _HANDLERS[node.data](self, _Meta(first, last), kids), first, last

    def _span(self, meta: _Meta) -> Span:
        if meta.start is None:
            return self.index.span(0, 0)
        return self.index.span(meta.start, meta.end)

    def _tok(self, tok: Token) -> Span:
        return self.index.span(tok.start_pos, tok.end_pos)

    def _id(self, tok: Token) -> ast.Ident:
        return ast.Ident(str(tok), self._tok(tok))

    def _slice(self, meta: _Meta) -> str:
        return "" if meta.start is None else self.text[meta.start:meta.end]

    # -- fragments
    def term_input(self, meta, c):
        return c[0]

    category_input = expr_input = regex_input = term_input

    def term_atom(self, meta, c):  # a parenthesized term, category, regex or expression: "(" x ")"
        return c[0]

    cat_primary = regex_atom = expr_atom = term_atom

    def name_args(self, meta, c):
        return tuple(self._id(t) for t in c)

    def literals(self, meta, c):
        return tuple(c)

    def literal(self, meta, c):
        negated = isinstance(c[0], Token) and c[0].type == "NOT"
        if negated:
            c = c[1:]
        args = c[1] if len(c) > 1 else ()
        return ast.LiteralNode(self._id(c[0]), args, negated, self._span(meta))

    def param(self, meta, c):
        return ast.ParamNode(self._id(c[0]), self._id(c[1]), self._span(meta))

    def params(self, meta, c):
        return tuple(c)

    # -- STRIPS / HTN
    def domain_decl(self, meta, c):
        return ast.DomainNode(self._id(c[0]), self._span(meta))

    def type_item(self, meta, c):
        return ast.TypeItem(self._id(c[0]), self._id(c[1]) if len(c) > 1 else None, self._span(meta))

    def types_decl(self, meta, c):
        return ast.TypesNode(tuple(c), self._span(meta))

    def object_group(self, meta, c):
        return ast.ObjectGroup(tuple(self._id(t) for t in c[:-1]), self._id(c[-1]), self._span(meta))

    def objects_decl(self, meta, c):
        return ast.ObjectsNode(tuple(c), self._span(meta))

    def pred_param(self, meta, c):
        if len(c) == 1:
            return ast.PredParam(None, self._id(c[0]), self._span(meta))
        return ast.PredParam(self._id(c[0]), self._id(c[1]), self._span(meta))

    def pred_sig(self, meta, c):
        return ast.PredSig(self._id(c[0]), tuple(c[1:]), self._span(meta))

    def predicates_decl(self, meta, c):
        return ast.PredicatesNode(tuple(c), self._span(meta))

    def init_decl(self, meta, c):
        return ast.InitNode(c[0] if c else (), self._span(meta))

    def init_tasks_decl(self, meta, c):
        fields = {child.tag: child.value for child in c if isinstance(child, _Tag)}
        return ast.InitTasksNode(fields.get("subtasks", ()), fields.get("order", ()), self._span(meta))

    def conditions(self, meta, c):
        return tuple(c)

    def neq_constraint(self, meta, c):
        return ast.ConstraintNode(self._id(c[0]), self._id(c[1]), True, self._span(meta))

    def eq_constraint(self, meta, c):
        return ast.ConstraintNode(self._id(c[0]), self._id(c[1]), False, self._span(meta))

    def pre_clause(self, meta, c):
        return _Tag("pre", c[0])

    def add_clause(self, meta, c):
        return _Tag("add", c[0])

    def del_clause(self, meta, c):
        return _Tag("del", c[0])

    def add_forall_clause(self, meta, c):
        return _Tag("forall", (ast.ForallNode(c[0], c[1], False, self._span(meta)),))

    def del_forall_clause(self, meta, c):
        return _Tag("forall", (ast.ForallNode(c[0], c[1], True, self._span(meta)),))

    def operator_decl(self, meta, c):
        params: tuple = ()
        clauses: dict[str, list] = {"pre": [], "add": [], "del": [], "forall": []}
        for child in c[1:]:
            if isinstance(child, _Tag):
                clauses[child.tag].extend(child.value)
            else:
                params = child
        pre = tuple(x for x in clauses["pre"] if isinstance(x, ast.LiteralNode))
        constraints = tuple(x for x in clauses["pre"] if isinstance(x, ast.ConstraintNode))
        return ast.OperatorNode(self._id(c[0]), params, pre, tuple(clauses["add"]),
                                tuple(clauses["del"]), self._span(meta), constraints, tuple(clauses["forall"]))

    def task_decl(self, meta, c):
        return ast.TaskNode(self._id(c[0]), c[1] if len(c) > 1 else (), self._span(meta))

    def method_name(self, meta, c):
        return _Tag("name", self._id(c[0]))

    def method_vars(self, meta, c):
        return _Tag("vars", tuple(c))

    def method_pre(self, meta, c):
        return _Tag("pre", c[0])

    def subtasks(self, meta, c):
        return _Tag("subtasks", tuple(c))

    def method_order(self, meta, c):
        return _Tag("order", tuple(pair for chain in c for pair in chain))

    def chain(self, meta, c):
        ids = [self._id(t) for t in c]
        return [(a, b) for a, b in zip(ids, ids[1:])]

    def subtask_label(self, meta, c):
        return _Tag("label", self._id(c[0]))

    def subtask(self, meta, c):
        label = None
        if isinstance(c[0], _Tag):
            label, c = c[0].value, c[1:]
        return ast.SubtaskNode(label, self._id(c[0]), c[1] if len(c) > 1 else (), self._span(meta))

    def method_decl(self, meta, c):
        fields: dict[str, Any] = {}
        task = None
        args: tuple = ()
        for child in c:
            if isinstance(child, _Tag):
                fields[child.tag] = child.value
            elif isinstance(child, Token):
                task = self._id(child)
            else:
                args = child
        pre = fields.get("pre", ())
        return ast.MethodNode(fields.get("name"), task, args, fields.get("vars", ()),
                              tuple(x for x in pre if isinstance(x, ast.LiteralNode)),
                              fields.get("subtasks", ()), fields.get("order", ()), self._span(meta),
                              tuple(x for x in pre if isinstance(x, ast.ConstraintNode)))

    # -- CCG
    def categories_decl(self, meta, c):
        return ast.NamesNode("categories", tuple(self._id(t) for t in c), self._span(meta))

    def raisable_decl(self, meta, c):
        return ast.NamesNode("raisable", tuple(self._id(t) for t in c), self._span(meta))

    def lex_entry(self, meta, c):
        return ast.LexEntryNode(unquote(str(c[0])), self._tok(c[0]), c[1], c[2], self._span(meta))

    def lexicon_decl(self, meta, c):
        return ast.LexiconNode(tuple(c), self._span(meta))

    def rec_entry(self, meta, c):
        args = c[1] if len(c) > 2 else ()
        return ast.RecEntryNode(self._id(c[0]), args, c[-1], self._span(meta))

    def rec_goals(self, meta, c):
        return ast.RecGoalsNode(tuple(self._id(t) for t in c), self._span(meta))

    def recognize_decl(self, meta, c):
        return ast.RecognizeNode(tuple(c), self._span(meta))

    def affordance_decl(self, meta, c):
        return ast.AffordanceNode(self._id(c[0]), tuple(self._id(t) for t in c[1:]), self._span(meta))

    def cat_params(self, meta, c):
        return _Tag("params", tuple(self._id(t) for t in c))

    def cat_features(self, meta, c):
        return _Tag("features", tuple(sorted((self._id(t) for t in c), key=lambda i: i.name)))

    def cat_atomic(self, meta, c):
        tags = {t.tag: t.value for t in c[1:]}
        return ast.CAtomic(str(c[0]), tags.get("params", ()), tags.get("features", ()), self._span(meta))

    def cat_set(self, meta, c):
        return _Tag("set", tuple(c))

    def cat_functor(self, meta, c):
        result, slash, argument = c
        if isinstance(argument, _Tag):
            return ast.CSet(result, str(slash), argument.value, self._span(meta))
        return ast.CFunctor(result, str(slash), argument, self._span(meta))

    def lam(self, meta, c):
        return ast.TLam(tuple(self._id(t) for t in c[1:-1]), c[-1], self._span(meta))

    def term_at(self, meta, c):
        return ast.TApp(c[0], (c[1],), self._span(meta))

    def term_name(self, meta, c):
        return ast.TName(str(c[0]), self._span(meta))

    def term_call(self, meta, c):
        return ast.TApp(c[0], tuple(c[1:]), self._span(meta))

    # -- automata
    def string_list(self, meta, c):
        return tuple(unquote(str(t)) if t.type == "STRING" else str(t) for t in c)

    def auto_strings(self, meta, c):
        return _Tag("strings", tuple(c))

    def auto_file(self, meta, c):
        return _Tag("file", (unquote(str(c[0])), self._tok(c[0])))

    def auto_regex(self, meta, c):
        text = self._slice(meta)
        text = text[len("regex"):].strip() if text.startswith("regex") else text.strip()
        return _Tag("regex", (c[0], text))

    def automaton_decl(self, meta, c):
        name, body = self._id(c[0]), c[1]
        span = self._span(meta)
        if body.tag == "strings":
            return ast.AutomatonNode(name, "strings", strings=body.value, span=span)
        if body.tag == "file":
            return ast.AutomatonNode(name, "file", path=body.value[0], path_span=body.value[1], span=span)
        regex, text = body.value
        return ast.AutomatonNode(name, "regex", regex=regex, regex_text=text, regex_span=regex.span, span=span)

    def re_alt(self, meta, c):
        return ast.RAlt(tuple(c), self._span(meta))

    def re_cat(self, meta, c):
        return ast.RCat(tuple(c), self._span(meta))

    def re_star(self, meta, c):
        return ast.RRepeat("*", c[0], self._span(meta))

    def re_plus(self, meta, c):
        return ast.RRepeat("+", c[0], self._span(meta))

    def re_opt(self, meta, c):
        return ast.RRepeat("?", c[0], self._span(meta))

    def re_sym(self, meta, c):
        tok = c[0]
        return ast.RSym(unquote(str(tok)) if tok.type == "STRING" else str(tok), self._span(meta))

    def re_eps(self, meta, c):
        return ast.REps(self._span(meta))

    def re_empty(self, meta, c):
        return ast.REmpty(self._span(meta))

    # -- Motion Grammars
    def grammar_decl(self, meta, c):
        productions = tuple(p for group in c[1:] for p in group)
        return ast.GrammarNode(self._id(c[0]), productions, self._span(meta))

    def nt_head(self, meta, c):
        params = tuple(i.name for i in c[1]) if len(c) > 1 else ()
        return (str(c[0]), params, self._span(meta))

    def alternative(self, meta, c):
        return (tuple(c), None if getattr(meta, "empty", True) else self._span(meta))

    def production(self, meta, c):
        name, params, head_span = c[0]
        out = []
        for rhs, span in c[1:]:
            start = head_span
            end = span or head_span
            out.append(Production(name, params, rhs, Span(start.file, start.line, start.column,
                                                                  end.end_line, end.end_column)))
        return tuple(out)

    def expr_args(self, meta, c):
        return tuple(c)

    def nt_ref(self, meta, c):
        return NonterminalRef(str(c[0]), c[1] if len(c) > 1 else (), self._span(meta))

    def terminal(self, meta, c):
        tok = c[0]
        return Terminal(unquote(str(tok)) if tok.type == "STRING" else str(tok), self._span(meta))

    def guard(self, meta, c):
        return Guard(c[0], self._span(meta))

    def action(self, meta, c):
        return SemanticAction(tuple(c), self._span(meta))

    def assign(self, meta, c):
        return Assign(str(c[0]), c[1], self._span(meta))

    def action_call(self, meta, c):
        return Call(str(c[0]), c[1] if len(c) > 1 else (), self._span(meta))

    # -- claims
    def check_decl(self, meta, c):
        return dataclasses.replace(c[0], span=self._span(meta))

    def prop_claim(self, meta, c):
        arg = None
        if len(c) > 2:
            tok = c[2]
            arg = ast.Ident(unquote(str(tok)) if tok.type == "STRING" else str(tok), self._tok(tok))
        return ast.ClaimNode("property", subject=self._id(c[0]), property=self._id(c[1]), argument=arg,
                             span=self._span(meta))

    def task_call(self, meta, c):
        return ast.TaskCall(self._id(c[0]), c[1] if len(c) > 1 else (), self._span(meta))

    def program(self, meta, c):
        return (tuple(c), self._slice(meta))

    def _dynamic(self, kind: str, closer: str, meta, c):
        calls, text = c[0]
        whole = self._slice(meta)
        formula_text = whole.split(closer, 1)[1].strip() if closer in whole else ""
        return ast.ClaimNode(kind, program=calls, program_text=" ".join(text.split()), formula=c[1],
                             formula_text=" ".join(formula_text.split()), span=self._span(meta))

    def box_claim(self, meta, c):
        return self._dynamic("box", "]", meta, c)

    def diamond_claim(self, meta, c):
        return self._dynamic("diamond", ">", meta, c)

    # -- expressions
    def expr_chain(self, meta, c):
        expr, _ = self._climb(c, 0, 0, 0)
        return expr

    def _climb(self, items: list, i: int, min_prec: int, depth: int) -> tuple[Expr, int]:
        """Precedence climbing over a flat chain: the expression starting at `items[i]` whose binary
        operators bind at least as tightly as `min_prec`, and the index after it."""
        if depth > MAX_NESTING_DEPTH:
            item = items[i]
            raise _TooDeep(self._tok(item) if isinstance(item, Token) else item.span)
        first = items[i]
        if isinstance(first, Token):  # a prefix operator: `not` (3) or unary `-` (7)
            operand, i = self._climb(items, i + 1, 3 if first.type == "NOT" else 7, depth + 1)
            left = UnOp(str(first), operand, self._join(self._tok(first), operand.span))
            height = self._height(operand) + 1
        else:
            left, i, height = first, i + 1, self._height(first)
        while i < len(items):
            op = items[i]
            prec = _BINARY[op.type]
            if prec < min_prec:
                break
            right, i = self._climb(items, i + 1, prec if op.type == "POW" else prec + 1, depth + 1)
            height = max(height, self._height(right)) + 1
            left = BinOp(str(op), left, right, self._join(left.span, right.span))
            if height > MAX_NESTING_DEPTH:
                raise _TooDeep(self._tok(op))
        if height > MAX_NESTING_DEPTH:
            raise _TooDeep(left.span)
        self.heights[id(left)] = height
        return left, i

    def _height(self, expr: Expr) -> int:
        return self.heights.get(id(expr), 1)

    @staticmethod
    def _join(a: Span, b: Span) -> Span:
        return Span(a.file, a.line, a.column, b.end_line, b.end_column)

    def norm(self, meta, c):
        out = UnOp("norm", c[0], self._span(meta))
        self.heights[id(out)] = self._height(c[0]) + 1
        return out

    def num(self, meta, c):
        return Num(float(str(c[0])), self._span(meta))

    def name(self, meta, c):
        return Name(str(c[0]), self._span(meta))

    def call(self, meta, c):
        out = Call(str(c[0]), c[1], self._span(meta))
        self.heights[id(out)] = 1 + max((self._height(a) for a in c[1]), default=0)
        return out


_HANDLERS = {name: fn for name, fn in vars(_Builder).items() if not name.startswith("_") and name != "build"
             and callable(fn)}
"""Rule (or alias) name of mg.lark → the `_Builder` method that builds its value."""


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


def _parse_chunk(source: Source, builder: _Builder, start: str):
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
    except _TooDeep as exc:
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


def _entry_starts(text: str, a: int, b: int, head: str) -> list[int]:
    """Offsets of entry starts inside a lexicon (its phrase strings) or recognize block (line-initial items)."""
    if head == "lexicon":
        return [m.start() for m in _LEX_SPLIT.finditer(text, a, b) if m.lastgroup == "str"]
    out = []
    for m in _REC_SPLIT.finditer(text, a, b):
        at = m.start() + len(m.group(0)) - len(m.group(0).lstrip())
        if at > a + len(head):
            out.append(at)
    return out


def _parse_block(source: Source, builder: _Builder, head: str) -> tuple[Any, list[Diagnostic]]:
    """Re-parse a failed lexicon/recognize block entry by entry so that each bad entry is reported."""
    text, a, b = source
    start = "lex_entry" if head == "lexicon" else "rec_item"
    offsets = _entry_starts(text, a, b, head)
    diagnostics: list[Diagnostic] = []
    items = []
    first = offsets[0] if offsets else b
    if _meaningful(text[a + len(head):first]):
        _, diag = _parse_chunk(Source(text, a + len(head), first), builder, start)
        if diag:
            diagnostics.append(diag)
    bounds = offsets + [b]
    for lo, hi in zip(bounds, bounds[1:]):
        value, diag = _parse_chunk(Source(text, lo, hi), builder, start)
        if diag:
            diagnostics.append(diag)
        else:
            items.append(value)
    span = builder.index.span(a, a + len(head))
    node = ast.LexiconNode(tuple(items), span) if head == "lexicon" else ast.RecognizeNode(tuple(items), span)
    return node, diagnostics


def parse_module(text: str, path: str = "<string>") -> tuple[ast.Module, list[Diagnostic]]:
    """Parse a whole file: every declaration that parses, and a diagnostic for every one that does not.

    Parsing stops after `MAX_DIAGNOSTICS` syntax errors (a many-megabyte garbage file would otherwise take
    minutes to report millions of errors).
    """
    builder = _Builder(text, LineIndex(text, path))
    starts = split_declarations(text)
    decls = []
    diagnostics: list[Diagnostic] = []
    for a, b in zip(starts, starts[1:] + [len(text)]):
        if len(diagnostics) >= MAX_DIAGNOSTICS:
            diagnostics.append(error("E008", f"too many errors; stopped after {len(diagnostics)}",
                                     builder.index.span(a, a)))
            break
        source = Source(text, a, b)
        value, diag = _parse_chunk(source, builder, "decl")
        if diag is None:
            decls.append(value)
            continue
        head = text[a:a + 9]
        for block in ("lexicon", "recognize"):
            if head.startswith(block) and diag.code != E_NESTING:
                value, diags = _parse_block(source, builder, block)
                decls.append(value)
                diagnostics.extend(diags or [diag])
                break
        else:
            diagnostics.append(diag)
    return ast.Module(path, tuple(decls)), diagnostics


# ----------------------------------------------------------------------------------------------- fragments


def _fragment(text: str, path: str, start: str):
    builder = _Builder(text, LineIndex(text, path))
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
