"""Lark trees → the typed AST of `dsl.frontend.ast` with spans: one method per rule (or alias) of `mg.lark`,
called bottom-up without recursion (`AstBuilder`); Lark values never leave the front end."""
from __future__ import annotations

import dataclasses
import re
from typing import Any, NamedTuple

from lark import Token, Tree

from dsl.core import MAX_NESTING_DEPTH
from dsl.core import (Assign, BinOp, Call, Expr, Guard, Name,
                      NonterminalRef, Num, Production, SemanticAction, Span, Terminal, UnOp)
from dsl.frontend import ast
from dsl.frontend.lexer import LineIndex

_ESCAPE = re.compile(r"\\(.)")
_ESCAPES = {"n": "\n", "t": "\t"}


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


class TooDeep(Exception):
    """An expression chain nests deeper than MAX_NESTING_DEPTH (raised while building, reported as E005)."""

    def __init__(self, span: Span):
        super().__init__("expression too deep")
        self.span = span


class _Tag(NamedTuple):
    tag: str
    value: Any


# ----------------------------------------------------------------------------------------------- tree → AST


class AstBuilder:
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

    def multi_type_item(self, meta, c):
        return ast.TypeItem(self._id(c[0]), self._id(c[1]), self._span(meta), tuple(self._id(t) for t in c[2:]))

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
        pre = fields.get("pre", ())
        return ast.InitTasksNode(fields.get("subtasks", ()), fields.get("order", ()), self._span(meta),
                                 fields.get("vars", ()), tuple(x for x in pre if isinstance(x, ast.ConstraintNode)))

    def conditions(self, meta, c):
        return tuple(c)

    def neq_constraint(self, meta, c):
        return ast.ConstraintNode(self._id(c[0]), self._id(c[1]), True, self._span(meta))

    def eq_constraint(self, meta, c):
        return ast.ConstraintNode(self._id(c[0]), self._id(c[1]), False, self._span(meta))

    def forall_condition(self, meta, c):
        return ast.QuantifiedNode("forall", c[0], c[1], self._span(meta))

    def exists_condition(self, meta, c):
        return ast.QuantifiedNode("exists", c[0], c[1], self._span(meta))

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
                                tuple(clauses["del"]), self._span(meta), constraints, tuple(clauses["forall"]),
                                tuple(x for x in clauses["pre"] if isinstance(x, ast.QuantifiedNode)))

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
                              tuple(x for x in pre if isinstance(x, ast.ConstraintNode)),
                              tuple(x for x in pre if isinstance(x, ast.QuantifiedNode)))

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
            raise TooDeep(self._tok(item) if isinstance(item, Token) else item.span)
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
                raise TooDeep(self._tok(op))
        if height > MAX_NESTING_DEPTH:
            raise TooDeep(left.span)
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


_HANDLERS = {name: fn for name, fn in vars(AstBuilder).items() if not name.startswith("_") and name != "build"
             and callable(fn)}
"""Rule (or alias) name of mg.lark → the `AstBuilder` method that builds its value."""
