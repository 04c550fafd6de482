"""The typed syntax tree of a `.mg` file: what was written, where, before any name is resolved.

`dsl.frontend.parser` turns Lark trees into these values at once (Lark objects never leave the parser); `dsl.frontend.checker`
resolves names and builds the `dsl.core.ir.Domain`. Every node carries the `Span` of its source text, so every
diagnostic can point at the exact place. Expressions and Motion Grammar productions are already `dsl.core.ir`
values (they carry spans and need no resolution beyond name checks).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from dsl.core import Expr, Production
from dsl.core import Span

NO_SPAN = Span.unknown()


@dataclass(frozen=True)
class Ident:
    """A name as written, with its place."""

    name: str
    span: Span = field(default=NO_SPAN, compare=False)


# ----------------------------------------------------------------------------------------------- λ-terms


@dataclass(frozen=True)
class TName:
    name: str
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class TLam:
    """``\\x y. body``: `params` are the bound names in order (sugar for nested abstractions)."""

    params: tuple[Ident, ...]
    body: "TermNode"
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class TApp:
    fn: "TermNode"
    args: tuple["TermNode", ...]
    span: Span = field(default=NO_SPAN, compare=False)


TermNode = Union[TName, TLam, TApp]


# ----------------------------------------------------------------------------------------------- categories


@dataclass(frozen=True)
class CAtomic:
    name: str
    params: tuple[Ident, ...] = ()
    features: tuple[Ident, ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class CFunctor:
    result: "CategoryNode"
    direction: str
    argument: "CategoryNode"
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class CSet:
    """``result\\{A, B}``."""

    result: "CategoryNode"
    direction: str
    arguments: tuple["CategoryNode", ...]
    span: Span = field(default=NO_SPAN, compare=False)


CategoryNode = Union[CAtomic, CFunctor, CSet]


# ----------------------------------------------------------------------------------------------- regular expressions


@dataclass(frozen=True)
class RSym:
    """One opaque token of an automaton regex (a string such as ``"1.0-0→0.0-0"`` or an identifier)."""

    symbol: str
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class REps:
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class REmpty:
    """The empty language ∅ (printed by state elimination of an empty automaton)."""

    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class RAlt:
    """``a | b | c``: the alternatives, flat."""

    items: tuple["RegexNode", ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class RCat:
    """``a b c``: the concatenated parts, flat (long learned strings never nest deeply)."""

    items: tuple["RegexNode", ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class RRepeat:
    """``inner*`` (op ``"*"``), ``inner+`` (``"+"``) or ``inner?`` (``"?"``)."""

    op: str
    inner: "RegexNode"
    span: Span = field(default=NO_SPAN, compare=False)


RegexNode = Union[RSym, REps, REmpty, RAlt, RCat, RRepeat]


# ----------------------------------------------------------------------------------------------- declarations


@dataclass(frozen=True)
class DomainNode:
    name: Ident
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class TypeItem:
    name: Ident
    parent: Ident | None = None
    span: Span = field(default=NO_SPAN, compare=False)
    more: tuple[Ident, ...] = ()
    """Further supertypes: ``regular_truck < (regular_vehicle, truck)`` has `parent` regular_vehicle."""


@dataclass(frozen=True)
class TypesNode:
    items: tuple[TypeItem, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class ObjectGroup:
    names: tuple[Ident, ...]
    type: Ident
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class ObjectsNode:
    groups: tuple[ObjectGroup, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class PredParam:
    """``object`` (type only) or ``o: object``."""

    name: Ident | None
    type: Ident
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class PredSig:
    name: Ident
    params: tuple[PredParam, ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class PredicatesNode:
    sigs: tuple[PredSig, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class LiteralNode:
    name: Ident
    args: tuple[Ident, ...] = ()
    negated: bool = False
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class InitNode:
    literals: tuple[LiteralNode, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class ConstraintNode:
    """``x != y`` (`negated`) or ``x == y`` in a precondition."""

    left: Ident
    right: Ident
    negated: bool = True
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class QuantifiedNode:
    """``forall (x: t) (c1, …)`` / ``exists (x: t) (c1, …)`` in a precondition; conditions are literals,
    constraints and nested quantified conditions."""

    quantifier: str
    params: tuple["ParamNode", ...]
    conditions: tuple[object, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class ForallNode:
    """``add forall (x: t) p(x)`` / ``del forall (x: t) p(x)`` (`delete`) in an operator."""

    params: tuple["ParamNode", ...]
    literals: tuple[LiteralNode, ...]
    delete: bool = False
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class ParamNode:
    name: Ident
    type: Ident
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class OperatorNode:
    name: Ident
    params: tuple[ParamNode, ...] = ()
    pre: tuple[LiteralNode, ...] = ()
    add: tuple[LiteralNode, ...] = ()
    delete: tuple[LiteralNode, ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)
    constraints: tuple[ConstraintNode, ...] = ()
    forall: tuple[ForallNode, ...] = ()
    quantified: tuple[QuantifiedNode, ...] = ()


@dataclass(frozen=True)
class TaskNode:
    name: Ident
    params: tuple[ParamNode, ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class SubtaskNode:
    label: Ident | None
    task: Ident
    args: tuple[Ident, ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class MethodNode:
    name: Ident | None
    task: Ident
    args: tuple[Ident, ...] = ()
    vars: tuple[ParamNode, ...] = ()
    pre: tuple[LiteralNode, ...] = ()
    subtasks: tuple[SubtaskNode, ...] = ()
    order: tuple[tuple[Ident, Ident], ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)
    constraints: tuple[ConstraintNode, ...] = ()
    quantified: tuple[QuantifiedNode, ...] = ()


@dataclass(frozen=True)
class InitTasksNode:
    """``init tasks t1: deliver(p1, l2), … order t1 < t2``: the initial task network (HDDL's ``:htn``); with
    ``vars x: t [pre x != y] :`` before the tasks, a lifted one (its variables are bound by the planner)."""

    subtasks: tuple[SubtaskNode, ...] = ()
    order: tuple[tuple[Ident, Ident], ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)
    vars: tuple["ParamNode", ...] = ()
    constraints: tuple[ConstraintNode, ...] = ()


@dataclass(frozen=True)
class NamesNode:
    """``categories S, NP`` (kind ``"categories"``) or ``raisable NP`` (kind ``"raisable"``)."""

    kind: str
    names: tuple[Ident, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class LexEntryNode:
    phrase: str
    phrase_span: Span
    category: CategoryNode
    term: TermNode
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class LexiconNode:
    entries: tuple[LexEntryNode, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class RecEntryNode:
    action: Ident
    args: tuple[Ident, ...]
    category: CategoryNode
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class RecGoalsNode:
    names: tuple[Ident, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class RecognizeNode:
    items: tuple[Union[RecEntryNode, RecGoalsNode], ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class AffordanceNode:
    type: Ident
    actions: tuple[Ident, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class AutomatonNode:
    """`source` is ``"strings"``, ``"file"`` or ``"regex"``; the matching field holds the content."""

    name: Ident
    source: str
    strings: tuple[tuple[str, ...], ...] = ()
    path: str | None = None
    path_span: Span | None = field(default=None, compare=False)
    regex: RegexNode | None = None
    regex_text: str | None = None
    regex_span: Span | None = field(default=None, compare=False)
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class GrammarNode:
    name: Ident
    productions: tuple[Production, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class TaskCall:
    name: Ident
    args: tuple[Ident, ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class ClaimNode:
    """``check SUBJECT PROPERTY [ARG]`` (kind ``"property"``) or ``check [prog] φ`` / ``check <prog> φ``
    (kind ``"box"`` / ``"diamond"``, with the program's calls and the formula as an expression)."""

    kind: str
    subject: Ident | None = None
    property: Ident | None = None
    argument: Ident | None = None
    program: tuple[TaskCall, ...] = ()
    program_text: str = ""
    formula: Expr | None = None
    formula_text: str = ""
    span: Span = field(default=NO_SPAN, compare=False)


Decl = Union[DomainNode, TypesNode, ObjectsNode, PredicatesNode, InitNode, OperatorNode, TaskNode, MethodNode,
             NamesNode, LexiconNode, RecognizeNode, AffordanceNode, AutomatonNode, GrammarNode, ClaimNode]


@dataclass(frozen=True)
class Module:
    """A parsed file: its declarations in source order (those that parsed)."""

    path: str
    decls: tuple[Decl, ...]
