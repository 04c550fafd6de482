"""Every name of a parsed `.mg` file, where it is defined and where it is used: the language server's model.

`build_index(module)` walks the AST of `dsl.frontend.parser.parse_module` (which exists even when the file has errors:
declarations that parsed are kept) and records an `Occurrence` for every name — types, objects, predicates,
operators and tasks (one namespace, "action"), method names, subtask labels (per method), CCG categories,
recognition categories, grammar nonterminals (per grammar), automata and grammars (one namespace), and the
variables of operators, methods and λ-terms (per scope). Definition, references and rename are lookups in it.
Positions are the project's: 1-based lines and code-point columns (`Span`).
"""
from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass
from functools import cached_property
from typing import Iterable, Iterator

from dsl.frontend import (AffordanceNode, AutomatonNode, CAtomic, CFunctor, CategoryNode, ClaimNode, Decl,
    GrammarNode, Ident, InitNode, LexEntryNode, LexiconNode, LiteralNode, MethodNode, Module, NamesNode,
    ObjectsNode, OperatorNode, ParamNode, PredicatesNode, RecGoalsNode, RecognizeNode, TLam, TName, TaskNode,
    TermNode, TypesNode)
from dsl.core import BinOp, Call, Expr, Name, NonterminalRef, UnOp
from dsl.core import Span

KINDS = ("type", "object", "predicate", "action", "method", "label", "category", "reccat", "nonterminal",
         "automaton", "variable")
"""Namespaces of names; `Occurrence.scope` separates local names (labels, nonterminals, variables)."""


@dataclass(frozen=True)
class Occurrence:
    """One written name: what it names (`kind`, `scope`), where (the name's own span) and whether it defines."""

    name: str
    kind: str
    scope: str
    span: Span
    definition: bool
    decl: int  # ordinal of the declaration in the module

    @property
    def key(self) -> tuple[str, str, str]:
        return (self.kind, self.scope, self.name)

    def contains(self, line: int, column: int) -> bool:
        s = self.span
        return s.line == line and s.column <= column <= s.end_column


def name_span(span: Span, name: str, skip: int = 0) -> Span:
    """The span of `name` written at the start of `span` (after `skip` characters, e.g. the `<` of `<N>`)."""
    col = span.column + skip
    return Span(span.file, span.line, col, span.line, col + len(name))


@dataclass(frozen=True)
class Index:
    module: Module
    occurrences: tuple[Occurrence, ...]  # sorted by position

    @cached_property
    def _starts(self) -> list[tuple[int, int]]:
        return [(o.span.line, o.span.column) for o in self.occurrences]

    def at(self, line: int, column: int) -> Occurrence | None:
        """The occurrence under (line, column), the character before it counting too (a cursor after a name)."""
        i = bisect_right(self._starts, (line, column))
        for o in self.occurrences[max(0, i - 2):i + 1]:
            if o.contains(line, column):
                return o
        return None

    def same(self, occ: Occurrence) -> list[Occurrence]:
        return [o for o in self.occurrences if o.key == occ.key]

    def definitions(self, occ: Occurrence) -> list[Occurrence]:
        same = self.same(occ)
        return [o for o in same if o.definition] or same[:1]

    def declared(self, kind: str, scope: str = "") -> list[str]:
        """Names defined in a namespace, in file order, without repeats."""
        seen: dict[str, None] = {}
        for o in self.occurrences:
            if o.definition and o.kind == kind and o.scope == scope:
                seen.setdefault(o.name)
        return list(seen)

    def decl_of(self, occ: Occurrence) -> Decl:
        return self.module.decls[occ.decl]


class _Walker:
    def __init__(self, module: Module):
        self.module = module
        self.out: list[Occurrence] = []
        self.decl = 0
        self.objects: set[str] = set()
        self.types: set[str] = {"object"}
        self.predicates: set[str] = set()
        self.actions: set[str] = set()
        self.automata: set[str] = set()
        for d in module.decls:  # names declared anywhere (declarations may come in any order)
            if isinstance(d, ObjectsNode):
                self.objects.update(n.name for g in d.groups for n in g.names)
            elif isinstance(d, TypesNode):
                self.types.update(t.name.name for t in d.items)
            elif isinstance(d, PredicatesNode):
                self.predicates.update(s.name.name for s in d.sigs)
            elif isinstance(d, (OperatorNode, TaskNode)):
                self.actions.add(d.name.name)
            elif isinstance(d, (AutomatonNode, GrammarNode)):
                self.automata.add(d.name.name)

    def add(self, ident: Ident | None, kind: str, definition: bool = False, scope: str = "") -> None:
        if ident is not None and ident.name:
            self.out.append(Occurrence(ident.name, kind, scope, ident.span, definition, self.decl))

    def add_name(self, name: str, span: Span, kind: str, definition: bool = False, scope: str = "",
                 skip: int = 0) -> None:
        self.out.append(Occurrence(name, kind, scope, name_span(span, name, skip), definition, self.decl))

    def arg(self, ident: Ident, variables: set[str], scope: str) -> None:
        if ident.name in variables:
            self.add(ident, "variable", scope=scope)
        else:
            self.add(ident, "object")

    def literals(self, lits: Iterable[LiteralNode], variables: set[str], scope: str) -> None:
        for lit in lits:
            self.add(lit.name, "predicate")
            for a in lit.args:
                self.arg(a, variables, scope)

    def constraints(self, d, variables: set[str], scope: str) -> None:
        """`x != y` / `x == y` in a precondition (when the language has them)."""
        for c in getattr(d, "constraints", ()):
            self.arg(c.left, variables, scope)
            self.arg(c.right, variables, scope)

    def params(self, params: Iterable[ParamNode], scope: str) -> set[str]:
        names = set()
        for p in params:
            self.add(p.name, "variable", True, scope)
            self.add(p.type, "type")
            names.add(p.name.name)
        return names

    def category(self, node: CategoryNode, kind: str, scope: str, variables: set[str],
                 result_defines: bool = False) -> None:
        if isinstance(node, CAtomic):
            self.add_name(node.name, node.span, kind, result_defines)
            for p in node.params:
                self.arg(p, variables, scope)
        elif isinstance(node, CFunctor):
            self.category(node.result, kind, scope, variables, result_defines)
            self.category(node.argument, kind, scope, variables)
        else:
            self.category(node.result, kind, scope, variables, result_defines)
            for a in node.arguments:
                self.category(a, kind, scope, variables)

    def term(self, node: TermNode, bound: dict[str, str], scope: str) -> None:
        if isinstance(node, TName):
            if node.name in bound:
                self.add_name(node.name, node.span, "variable", scope=bound[node.name])
                return
            for kind, names in (("object", self.objects), ("type", self.types), ("predicate", self.predicates),
                                ("action", self.actions)):
                if node.name in names:
                    self.add_name(node.name, node.span, kind)
                    return
        elif isinstance(node, TLam):
            inner = dict(bound)
            for p in node.params:
                s = f"{scope}@{p.span.line}:{p.span.column}"
                self.add(p, "variable", True, s)
                inner[p.name] = s
            self.term(node.body, inner, scope)
        else:
            self.term(node.fn, bound, scope)
            for a in node.args:
                self.term(a, bound, scope)

    def expr(self, e: Expr) -> None:
        """A claim formula: calls name predicates, names are objects."""
        if isinstance(e, Call):
            if e.name in self.predicates:
                self.add_name(e.name, e.span, "predicate")
            for a in e.args:
                self.expr(a)
        elif isinstance(e, Name):
            if e.name in self.objects:
                self.add_name(e.name, e.span, "object")
        elif isinstance(e, BinOp):
            self.expr(e.left)
            self.expr(e.right)
        elif isinstance(e, UnOp):
            self.expr(e.operand)

    def decl_node(self, d: Decl) -> None:
        scope = f"d{self.decl}"
        if isinstance(d, TypesNode):
            for t in d.items:
                self.add(t.name, "type", True)
                self.add(t.parent, "type")
        elif isinstance(d, ObjectsNode):
            for g in d.groups:
                for n in g.names:
                    self.add(n, "object", True)
                self.add(g.type, "type")
        elif isinstance(d, PredicatesNode):
            for s in d.sigs:
                self.add(s.name, "predicate", True)
                for p in s.params:
                    self.add(p.name, "variable", True, f"{scope}:{s.name.name}")
                    self.add(p.type, "type")
        elif isinstance(d, InitNode):
            self.literals(d.literals, set(), scope)
        elif isinstance(d, OperatorNode):
            self.add(d.name, "action", True)
            variables = self.params(d.params, scope)
            self.literals(d.pre + d.add + d.delete, variables, scope)
            self.constraints(d, variables, scope)
            for q in getattr(d, "forall", ()):  # `add forall (x: t) p(x)`
                inner = variables | self.params(q.params, f"{scope}@{q.span.line}:{q.span.column}")
                self.literals(q.literals, inner, f"{scope}@{q.span.line}:{q.span.column}")
        elif isinstance(d, TaskNode):
            self.add(d.name, "action", True)
            self.params(d.params, scope)
        elif isinstance(d, MethodNode):
            self.add(d.name, "method", True)
            self.add(d.task, "action")
            variables = set()
            for a in d.args:
                first = a.name not in variables
                self.add(a, "variable", first, scope)
                variables.add(a.name)
            variables |= self.params(d.vars, scope)
            self.literals(d.pre, variables, scope)
            self.constraints(d, variables, scope)
            for s in d.subtasks:
                self.add(s.label, "label", True, scope)
                self.add(s.task, "action")
                for a in s.args:
                    self.arg(a, variables, scope)
            for a, b in d.order:
                self.add(a, "label", False, scope)
                self.add(b, "label", False, scope)
        elif type(d).__name__ == "InitTasksNode":  # `init tasks t1: deliver(p1, l2), … order t1 < t2`
            for s in d.subtasks:
                self.add(s.label, "label", True, scope)
                self.add(s.task, "action")
                for a in s.args:
                    self.add(a, "object")
            for a, b in d.order:
                self.add(a, "label", False, scope)
                self.add(b, "label", False, scope)
        elif isinstance(d, NamesNode):
            for n in d.names:
                self.add(n, "category", d.kind == "categories")
        elif isinstance(d, LexiconNode):
            for i, e in enumerate(d.entries):
                self.category(e.category, "category", scope, set())
                self.term(e.term, {}, f"{scope}.{i}")
        elif isinstance(d, RecognizeNode):
            for i, item in enumerate(d.items):
                if isinstance(item, RecGoalsNode):
                    for n in item.names:
                        self.add(n, "reccat")
                    continue
                s = f"{scope}.{i}"
                self.add(item.action, "action")
                for a in item.args:
                    self.add(a, "variable", True, s)
                self.category(item.category, "reccat", s, {a.name for a in item.args}, result_defines=True)
        elif isinstance(d, AffordanceNode):
            self.add(d.type, "type")
            for a in d.actions:
                self.add(a, "action")
        elif isinstance(d, AutomatonNode):
            self.add(d.name, "automaton", True)
        elif isinstance(d, GrammarNode):
            self.add(d.name, "automaton", True)
            gscope = f"g:{d.name.name}"
            heads = set()
            for p in d.productions:
                head = (p.span.line, p.span.column)
                if head not in heads:
                    heads.add(head)
                    self.add_name(p.lhs, p.span, "nonterminal", True, gscope, skip=1)
                for sym in p.rhs:
                    if isinstance(sym, NonterminalRef):
                        self.add_name(sym.name, sym.span, "nonterminal", False, gscope, skip=1)
        elif isinstance(d, ClaimNode):
            if d.kind == "property":
                for ident in (d.subject, d.argument):
                    if ident is None:
                        continue
                    if ident.name in self.automata:
                        self.add(ident, "automaton")
                    elif ident.name in self.actions:
                        self.add(ident, "action")
            else:
                for call in d.program:
                    self.add(call.name, "action")
                    for a in call.args:
                        self.add(a, "object")
                if d.formula is not None:
                    self.expr(d.formula)


def build_index(module: Module) -> Index:
    """The occurrences of every name in `module`, sorted by position."""
    w = _Walker(module)
    for i, d in enumerate(module.decls):
        w.decl = i
        w.decl_node(d)
    occ = sorted(w.out, key=lambda o: (o.span.line, o.span.column))
    return Index(module, tuple(occ))


def iter_lex_entries(module: Module) -> Iterator[tuple[int, LexEntryNode]]:
    for i, d in enumerate(module.decls):
        if isinstance(d, LexiconNode):
            for e in d.entries:
                yield i, e
