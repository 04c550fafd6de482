"""The checked Domain IR: frozen dataclasses, no Lark objects inside.

Source text → AST (with spans) → this IR → algorithms. Every node carries the `Span` it came from so that
any later stage (planner, verifier, language server) can point back at the source. Nothing here mutates.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Callable, Union

from dsl.core.category import Category
from dsl.core.diagnostics import Span
from dsl.core.lam import Term
from dsl.core.network import TaskNetwork

NO_SPAN = Span.unknown()


# ----------------------------------------------------------------------------------------------- STRIPS


@dataclass(frozen=True)
class TypeDecl:
    """A type; `parent` is its supertype (``block < object``), None for a root type; `more_parents` are further
    direct supertypes of a type with several (``regular_truck < (regular_vehicle, truck)``, HDDL's type
    declared under two parents)."""

    name: str
    parent: str | None = None
    span: Span = field(default=NO_SPAN, compare=False)
    more_parents: tuple[str, ...] = ()

    @property
    def parents(self) -> tuple[str, ...]:
        """Every direct supertype, `parent` first."""
        return ((self.parent,) if self.parent is not None else ()) + self.more_parents


@dataclass(frozen=True)
class ObjectDecl:
    name: str
    type: str
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class Param:
    """A typed parameter of a predicate, operator, task or method variable: ``o: object``."""

    name: str
    type: str
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class PredicateDecl:
    name: str
    params: tuple[Param, ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class Atom:
    """A literal ``[not] p(a1, …)``; each argument is a variable name (of the enclosing schema) or an object."""

    predicate: str
    args: tuple[str, ...] = ()
    negated: bool = False
    span: Span = field(default=NO_SPAN, compare=False)

    def __str__(self) -> str:
        text = f"{self.predicate}({', '.join(self.args)})"
        return f"not {text}" if self.negated else text


@dataclass(frozen=True)
class Constraint:
    """An equality ``x == y`` or inequality ``x != y`` (`negated`) between two variables or objects (HDDL's
    ``(= ?x ?y)`` / ``(not (= ?x ?y))``), tested once both sides are bound."""

    left: str
    right: str
    negated: bool = True
    span: Span = field(default=NO_SPAN, compare=False)

    def __str__(self) -> str:
        return f"{self.left} {'!=' if self.negated else '=='} {self.right}"


@dataclass(frozen=True)
class Quantified:
    """``forall (x: t, …) (c1, c2, …)`` / ``exists …`` in a precondition: the conditions (literals, (in)equalities,
    nested quantified conditions; all must hold) hold for every / for some object of the variables' types
    (HDDL's ``:universal-preconditions`` and ``:existential-preconditions``). The other names are the enclosing
    schema's variables or objects."""

    quantifier: str                     # "forall" | "exists"
    params: tuple[Param, ...]
    conditions: tuple["Condition", ...]
    span: Span = field(default=NO_SPAN, compare=False)

    def __str__(self) -> str:
        inner = ", ".join(str(c) for c in self.conditions)
        return f"{self.quantifier} ({', '.join(f'{p.name}: {p.type}' for p in self.params)}) ({inner})"


Condition = Union[Atom, Constraint, Quantified]
"""One conjunct of a precondition."""


@dataclass(frozen=True)
class ForallEffect:
    """``add forall (x: t) p(x, y)`` / ``del forall …`` (`delete`): the atom for every object of the
    variables' types (HDDL's ``(forall (?x - t) …)`` effects); the other arguments are the operator's."""

    params: tuple[Param, ...]
    atom: Atom
    delete: bool = False
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class Operator:
    """A STRIPS operator (seed 000, Definition 1) with typed parameters: ``(pre, add, del)``.

    `constraints` are (in)equalities between its parameters, part of the precondition; `forall` effects
    are applied after ``del`` and before ``add`` like the plain ones (``(s − del) ∪ add``); `quantified`
    preconditions (forall / exists) are part of the precondition too."""

    name: str
    params: tuple[Param, ...] = ()
    pre: tuple[Atom, ...] = ()
    add: tuple[Atom, ...] = ()
    delete: tuple[Atom, ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)
    constraints: tuple[Constraint, ...] = ()
    forall: tuple[ForallEffect, ...] = ()
    quantified: tuple[Quantified, ...] = ()


# ----------------------------------------------------------------------------------------------- HTN


@dataclass(frozen=True)
class TaskDecl:
    """A compound task (seed 000, Definition 2); primitive tasks are the operators."""

    name: str
    params: tuple[Param, ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class Subtask:
    """A labelled subtask of a method: ``take: grasp(o)``; `task` names a compound task or an operator."""

    label: str
    task: str
    args: tuple[str, ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class Method:
    """A method (Definition 4): decomposes `task(task_args…)` into a partially ordered network of subtasks.

    `params` types every variable of the method (the task's arguments first, then any extra variables bound
    by unification against the state); `order` holds pairs of subtask labels ``(a, b)`` meaning a ≺ b.
    """

    name: str
    task: str
    task_args: tuple[str, ...]
    params: tuple[Param, ...] = ()
    pre: tuple[Atom, ...] = ()
    subtasks: tuple[Subtask, ...] = ()
    order: tuple[tuple[str, str], ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)
    constraints: tuple[Constraint, ...] = ()
    """(In)equalities between the method's variables (``pre x != y``), part of its precondition."""
    quantified: tuple[Quantified, ...] = ()
    """Quantified preconditions (``pre forall (x: t) (…)``), part of its precondition."""


# ----------------------------------------------------------------------------------------------- CCG


@dataclass(frozen=True)
class LexEntry:
    """A lexicon entry: a (multi-word, lower-case) phrase, its CCG category and its λ-term (Table I)."""

    phrase: tuple[str, ...]
    category: Category
    semantics: Term
    span: Span = field(default=NO_SPAN, compare=False)

    @property
    def text(self) -> str:
        return " ".join(self.phrase)


@dataclass(frozen=True)
class RecEntry:
    """A plan-recognition lexicon entry (seed 000, Section V.A): ``MOVE_HAND_TO : PreGrasp \\ {MoveTo, Search}``."""

    action: str
    category: Category
    params: tuple[Param, ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class Recognition:
    """The recognition lexicon and its goal categories; `derived` is True when built from the methods."""

    entries: tuple[RecEntry, ...] = ()
    goals: tuple[str, ...] = ()
    derived: bool = False
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class Affordance:
    """The actions an object type affords (seed 000, Section V.D)."""

    type: str
    actions: tuple[str, ...]
    span: Span = field(default=NO_SPAN, compare=False)


# ----------------------------------------------------------------------------------------------- automata


@dataclass(frozen=True)
class AutomatonDecl:
    """An automaton over opaque symbols, given as inline strings, a file of demonstrations, or a regex.

    Exactly one of `strings`, `path`, `regex` is meaningful, as `source` says ("strings" | "file" | "regex").
    `regex` is the source text of the regular expression; `regex_span` locates it for diagnostics.
    """

    name: str
    source: str
    strings: tuple[tuple[str, ...], ...] = ()
    path: str | None = None
    regex: str | None = None
    regex_span: Span | None = field(default=None, compare=False)
    span: Span = field(default=NO_SPAN, compare=False)


# ----------------------------------------------------------------------------------------------- expressions


@dataclass(frozen=True)
class Num:
    value: float
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class Name:
    name: str
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class BinOp:
    """Arithmetic ``+ - * / ^``, comparison ``< <= > >= == !=``, logic ``and or``."""

    op: str
    left: "Expr"
    right: "Expr"
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class UnOp:
    """``-e``, ``not e`` and the norm ``|e|`` (op ``"norm"``)."""

    op: str
    operand: "Expr"
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class Call:
    """A call of a named function or predicate, resolved through a registry, never `eval`."""

    name: str
    args: tuple["Expr", ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)


Expr = Union[Num, Name, BinOp, UnOp, Call]


# ----------------------------------------------------------------------------------------------- Motion Grammars


@dataclass(frozen=True)
class NonterminalRef:
    """``<P(x_i, x_ws)>`` on the right of a production (or its head on the left, with parameter names)."""

    name: str
    args: tuple[Expr, ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class Terminal:
    """A token the sensors produce (a time event, an assembly symbol)."""

    name: str
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class Guard:
    """``[expr]``: a predicate over the sensor state, read as a token when it holds."""

    expr: Expr
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class Assign:
    target: str
    value: Expr
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class SemanticAction:
    """``{close}``, ``{trapezoid(x0, xn)}`` (calls) or ``{x_r = …; v_r = …}`` (assignments): Fig. 12's rules."""

    items: tuple[Union[Assign, Call], ...]
    span: Span = field(default=NO_SPAN, compare=False)


Symbol = Union[NonterminalRef, Terminal, Guard, SemanticAction]


@dataclass(frozen=True)
class Production:
    lhs: str
    params: tuple[str, ...]
    rhs: tuple[Symbol, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class GrammarDecl:
    """A Motion Grammar: a CFG whose productions carry guards and semantic rules; `start` is the first lhs."""

    name: str
    productions: tuple[Production, ...]
    span: Span = field(default=NO_SPAN, compare=False)

    @property
    def start(self) -> str:
        return self.productions[0].lhs


# ----------------------------------------------------------------------------------------------- claims


@dataclass(frozen=True)
class Claim:
    """A verification claim ``check SUBJECT PROPERTY [ARGUMENT]``, evaluated by `verify`.

    For dynamic-logic claims (seed 000, Section V.C) `property` is ``"box"`` (``[task] φ``) or ``"diamond"``
    (``<task> φ``), `subject` the task term's text and `argument` the formula's text.
    """

    subject: str
    property: str
    argument: str | None = None
    span: Span = field(default=NO_SPAN, compare=False)


# ----------------------------------------------------------------------------------------------- domain


_MISSING = object()


REPR_NAMES = 12
"""Names listed per kind in a domain's notebook display before ``… (N more)``."""


@dataclass(frozen=True)
class Domain:
    """Everything one `.mg` file declares, checked. Look-ups by name are cached properties."""

    name: str
    types: tuple[TypeDecl, ...] = ()
    objects: tuple[ObjectDecl, ...] = ()
    predicates: tuple[PredicateDecl, ...] = ()
    init: tuple[Atom, ...] = ()
    operators: tuple[Operator, ...] = ()
    tasks: tuple[TaskDecl, ...] = ()
    methods: tuple[Method, ...] = ()
    categories: tuple[str, ...] = ()
    raisable: tuple[str, ...] = ("NP",)
    lexicon: tuple[LexEntry, ...] = ()
    recognition: Recognition | None = None
    affordances: tuple[Affordance, ...] = ()
    automata: tuple[AutomatonDecl, ...] = ()
    grammars: tuple[GrammarDecl, ...] = ()
    claims: tuple[Claim, ...] = ()
    source: str = "<memory>"
    span: Span = field(default=NO_SPAN, compare=False)
    network: TaskNetwork | None = None
    """The initial task network (``init tasks …``, HDDL's ``:htn``) planned when no task is given."""
    top_task: str | None = None
    """When the initial network is lifted (``init tasks vars x: t : …``, HDDL's ``:htn :parameters``): the
    compound task that stands for it, with one method binding the network's variables (both named here and
    declared in `tasks` / `methods`); `network` is then that one task. None otherwise. Plan output for HDDL
    tools lists the method's subtasks as the roots."""

    def counts(self) -> dict[str, int]:
        """How many of each kind of declaration the domain holds (its short description)."""
        return {"types": len(self.types), "objects": len(self.objects), "predicates": len(self.predicates),
                "operators": len(self.operators), "tasks": len(self.tasks), "methods": len(self.methods),
                "lexicon": len(self.lexicon), "automata": len(self.automata), "grammars": len(self.grammars),
                "claims": len(self.claims)}

    def __repr__(self) -> str:
        """A one-line summary (the dataclass's own repr of a real domain runs to tens of thousands of
        characters).

        >>> Domain("d", source="d.mg")
        <Domain d (d.mg): nothing declared>
        """
        counts = ", ".join(f"{n} {k}" for k, n in self.counts().items() if n)
        return f"<Domain {self.name} ({self.source}): {counts or 'nothing declared'}>"

    def _repr_html_(self) -> str:
        """The notebook display: what the domain declares, by kind, each list cut at `REPR_NAMES` names."""
        from html import escape

        def names(values) -> str:
            shown = [str(getattr(v, "name", None) or getattr(v, "phrase", v)) for v in values]
            more = len(shown) - REPR_NAMES
            text = ", ".join(shown[:REPR_NAMES]) + (f", … ({more} more)" if more > 0 else "")
            return escape(text) or "—"

        rows = [("types", self.types), ("objects", self.objects), ("predicates", self.predicates),
                ("operators", self.operators), ("tasks", self.tasks), ("methods", self.methods),
                ("lexicon", self.lexicon), ("automata", self.automata), ("grammars", self.grammars),
                ("claims", [f"{c.subject} {c.property}" for c in self.claims])]
        body = "".join(f"<tr><th style='text-align:left'>{k}</th><td>{len(v)}</td><td>{names(v)}</td></tr>"
                       for k, v in rows if v)
        return (f"<div><b>domain {escape(self.name)}</b> <code>{escape(self.source)}</code>"
                f"<table>{body}</table></div>")

    def memo(self, key: str, build: Callable[["Domain"], Any]) -> Any:
        """A value derived from this domain by `build`, computed on first use and kept on the (frozen) value the
        way `functools.cached_property` keeps `object_map`: in the instance's ``__dict__``, invisible to ``==``
        and ``hash``. `key` names the algorithm deriving it (``"htn.compiled"``); `build` must be a pure
        function of the domain, so a cached value is never stale (a copy of the domain starts afresh).

        >>> d = Domain("d")
        >>> d.memo("name length", lambda domain: len(domain.name)), d.memo("name length", lambda domain: -1)
        (1, 1)
        """
        slot = self.__dict__.get("_memo")
        if slot is None or slot[0] is not self:        # (a `copy.copy` of a domain shares no derived values)
            slot = self.__dict__["_memo"] = (self, {})
        table = slot[1]
        value = table.get(key, _MISSING)
        if value is _MISSING:
            value = table[key] = build(self)
        return value

    @cached_property
    def type_map(self) -> dict[str, TypeDecl]:
        return {t.name: t for t in self.types}

    @cached_property
    def object_map(self) -> dict[str, ObjectDecl]:
        return {o.name: o for o in self.objects}

    @cached_property
    def predicate_map(self) -> dict[str, PredicateDecl]:
        return {p.name: p for p in self.predicates}

    @cached_property
    def operator_map(self) -> dict[str, Operator]:
        return {o.name: o for o in self.operators}

    @cached_property
    def task_map(self) -> dict[str, TaskDecl]:
        return {t.name: t for t in self.tasks}

    @cached_property
    def methods_by_task(self) -> dict[str, tuple[Method, ...]]:
        out: dict[str, list[Method]] = {}
        for m in self.methods:
            out.setdefault(m.task, []).append(m)
        return {k: tuple(v) for k, v in out.items()}

    @cached_property
    def automaton_map(self) -> dict[str, AutomatonDecl]:
        return {a.name: a for a in self.automata}

    @cached_property
    def grammar_map(self) -> dict[str, GrammarDecl]:
        return {g.name: g for g in self.grammars}

    def supertypes(self, type_name: str) -> tuple[str, ...]:
        """The type and its ancestors, nearest first (breadth first over several parents): ``block`` →
        ``(block, object)``."""
        chain: list[str] = [type_name]
        seen: set[str] = {type_name}
        k = 0
        while k < len(chain):
            decl = self.type_map.get(chain[k])
            k += 1
            if decl is not None:
                for parent in decl.parents:
                    if parent not in seen:
                        seen.add(parent)
                        chain.append(parent)
        return tuple(chain)

    def is_subtype(self, sub: str, sup: str) -> bool:
        return sup in self.supertypes(sub)

    def objects_of_type(self, type_name: str) -> tuple[str, ...]:
        """Objects whose type is `type_name` or one of its subtypes, in declaration order."""
        return tuple(o.name for o in self.objects if self.is_subtype(o.type, type_name))

    def affords(self, type_name: str, action: str) -> bool:
        """True when no affordance names `action` (unrestricted) or some supertype of the type affords it."""
        restricted = [a for a in self.affordances if action in a.actions]
        if not restricted:
            return True
        chain = set(self.supertypes(type_name))
        return any(a.type in chain for a in restricted)
