"""Logical form → HTN task network (seed 000, Sections III.B and V.C; Definition 3).

- ``seq(a, b, …)`` (from "then", ",", ";") orders every task of `a` before every task of `b`, and so on;
  ``and(a, b, …)`` joins networks without ordering them.
- A task term ``T(np, …)`` whose head is an operator or a compound task of the domain becomes one task of the
  network (labels ``t1``, ``t2``, … in the order the command mentions them). A conjoined argument
  (``pick_up(and(the(a), the(b)))``) distributes: one unordered task per conjunct.
- A task named without its object ("then close fingers") takes it from the nearest task before it in the
  command that has an argument of a fitting type (ellipsis); with none it is an error.

Noun phrases are resolved against the domain's objects and ``init`` facts:

- ``the(D)`` is the unique object satisfying the description D, ``a(D)`` the first one (declaration order),
  ``every(D)``/``all(D)`` all of them (one task each); a bare description or an object name stands for
  itself; ``it`` is the first object of the task before it in the command;
- a noun phrase modified by a relation, ``from(the(D), np)`` or ``R(the(D), np)`` (lexicon entries of
  category ``(NP\\NP)/NP``), is ``the(and(D, from(np)))``;
- descriptions: a type name (``block``: objects of that type or a subtype), a unary predicate (``wooden``:
  objects with the fact ``wooden(o)``), an object name, ``and(D1, D2, …)`` (all of them), ``not(D)``,
  ``R(np)`` for a binary predicate R (``on(the(ground))``: objects o with ``on(o, ground)``; with a
  conjoined np, ``R(o, x)`` for every x of it) and the built-in ``from(np)`` which means ``on(o, np)``
  ("from the ground").

No match and several matches are errors naming the phrase and the candidates; several matches for a definite
noun phrase are also returned as an `Ambiguity` (the phrase, its column, the candidates) so that a front end can
ask the operator, and `referents` (column → object) settles them when the command is translated again. Each task's arguments must fit
its parameter types, and each object's type must afford the task (``affordance`` declarations, Section V.D).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from itertools import product
from typing import Mapping, NamedTuple

from dsl.core import Diagnostic, MgError, Span, error
from dsl.core import Domain, Param
from dsl.core import App, Const, Term, format_term
from dsl.core import TaskInstance, TaskNetwork

DEFINITE = ("the",)
INDEFINITE = ("a", "an", "some")
UNIVERSAL = ("every", "all")
PRONOUNS = ("it",)


class Ambiguity(NamedTuple):
    """A definite noun phrase that several objects satisfy: its words, the column where it starts in the command
    (1-based, code points: the key of `referents`), and the matching objects in declaration order."""

    phrase: str
    column: int
    candidates: tuple[str, ...]


class Translation(NamedTuple):
    """What `translate` found: the network (None when there are problems), every problem, every ambiguity."""

    network: TaskNetwork | None
    problems: tuple[Diagnostic, ...]
    ambiguities: tuple[Ambiguity, ...]


@dataclass
class _Context:
    domain: Domain
    phrases: Mapping[Term, tuple[str, Span]]
    span: Span
    referents: Mapping[int, str] = field(default_factory=dict)
    problems: list[Diagnostic] = field(default_factory=list)
    created: list[tuple[str, TaskInstance]] = field(default_factory=list)
    ambiguities: list[Ambiguity] = field(default_factory=list)

    def where(self, term: Term) -> tuple[str, Span]:
        return self.phrases.get(term, (format_term(term), self.span))

    def fail(self, code: str, message: str, term: Term | None, *notes: str) -> None:
        span = self.where(term)[1] if term is not None else self.span
        self.problems.append(error(code, message, span, *notes))


@dataclass(frozen=True)
class _Net:
    labels: tuple[str, ...]
    order: frozenset[tuple[str, str]]


def to_task_network(domain: Domain, lf: Term, phrases: Mapping[Term, tuple[str, Span]] | None = None,
                    span: Span | None = None) -> TaskNetwork:
    """The task network ``(T, ≺, α)`` a logical form asks for; MgError with every problem found otherwise.

    `phrases` maps sub-terms (noun phrases) to the words they came from and their span, for messages.
    """
    found = translate(domain, lf, phrases, span)
    if found.network is None:
        raise MgError(list(found.problems))
    return found.network


def translate(domain: Domain, lf: Term, phrases: Mapping[Term, tuple[str, Span]] | None = None,
              span: Span | None = None, referents: Mapping[int, str] | None = None) -> Translation:
    """`to_task_network` without raising: the network or the problems, and the ambiguous noun phrases.

    `referents` maps the start column of an ambiguous definite noun phrase (`Ambiguity.column`) to the object
    the operator chose among its candidates; a referent that is not a candidate leaves the phrase ambiguous.
    """
    ctx = _Context(domain, phrases or {}, span or Span.unknown("<command>"), dict(referents or {}))
    net = _network(ctx, lf)
    if not ctx.problems and not net.labels:
        ctx.fail("E608", f"the command asks for no task: {format_term(lf)}", None)
    if ctx.problems:
        return Translation(None, tuple(ctx.problems), tuple(ctx.ambiguities))
    return Translation(TaskNetwork.build(ctx.created, net.order), (), ())


def _network(ctx: _Context, term: Term) -> _Net:
    if isinstance(term, App) and isinstance(term.fn, Const) and term.fn.name == "seq":
        parts = [_network(ctx, a) for a in term.args]
        order = set().union(*(p.order for p in parts))
        for before, after in zip(parts, parts[1:]):
            order |= {(a, b) for a in before.labels for b in after.labels}
        return _Net(tuple(l for p in parts for l in p.labels), frozenset(order))
    if isinstance(term, App) and isinstance(term.fn, Const) and term.fn.name in ("and", "par"):
        parts = [_network(ctx, a) for a in term.args]
        return _Net(tuple(l for p in parts for l in p.labels), frozenset().union(*(p.order for p in parts)))
    return _task(ctx, term)


def _task(ctx: _Context, term: Term) -> _Net:
    head, args = (term.fn, term.args) if isinstance(term, App) else (term, ())
    name = head.name if isinstance(head, Const) else None
    domain = ctx.domain
    params: tuple[Param, ...] | None = None
    if name in domain.operator_map:
        params = domain.operator_map[name].params
    elif name in domain.task_map:
        params = domain.task_map[name].params
    if params is None:
        tasks = sorted(set(domain.operator_map) | set(domain.task_map))
        ctx.fail("E608", f"'{ctx.where(term)[0]}' does not name a task of domain {domain.name}: "
                 f"{format_term(term)}", term, f"tasks: {', '.join(tasks)}")
        return _Net((), frozenset())
    if len(args) > len(params):
        ctx.fail("E611", f"{name} takes {len(params)} argument(s), the command gives {len(args)}: "
                 f"{format_term(term)}", term)
        return _Net((), frozenset())
    choices: list[list[str]] = []
    for arg in args:
        objects = _resolve(ctx, arg)
        if objects is None:
            return _Net((), frozenset())
        choices.append(objects)
    missing = params[len(args):]
    for p in missing:
        found = _from_context(ctx, p)
        if found is None:
            ctx.fail("E610", f"{name} needs its argument '{p.name}: {p.type}' and no earlier task of the "
                     f"command mentions one", term)
            return _Net((), frozenset())
        choices.append([found])
    labels = []
    for combo in product(*choices):
        if not _check_args(ctx, term, name, params, combo):
            continue
        label = f"t{len(ctx.created) + 1}"
        ctx.created.append((label, TaskInstance(name, tuple(combo))))
        labels.append(label)
    return _Net(tuple(labels), frozenset())


def _from_context(ctx: _Context, param: Param) -> str | None:
    for _, instance in reversed(ctx.created):
        for obj in instance.args:
            decl = ctx.domain.object_map.get(obj)
            if decl is not None and ctx.domain.is_subtype(decl.type, param.type):
                return obj
    return None


def _check_args(ctx: _Context, term: Term, name: str, params: tuple[Param, ...], args: tuple[str, ...]) -> bool:
    ok = True
    for p, obj in zip(params, args):
        decl = ctx.domain.object_map[obj]
        if not ctx.domain.is_subtype(decl.type, p.type):
            ctx.fail("E613", f"{name} expects '{p.name}' of type {p.type}, but {obj} is a {decl.type}", term)
            ok = False
        elif not ctx.domain.affords(decl.type, name):
            affording = sorted(a.type for a in ctx.domain.affordances if name in a.actions)
            ctx.fail("E606", f"'{ctx.where(term)[0]}': {obj} (a {decl.type}) does not afford {name}", term,
                     f"{name} is afforded by: {', '.join(affording)}")
            ok = False
    return ok


# ----------------------------------------------------------------------------------------------- noun phrases


def _resolve(ctx: _Context, np: Term) -> list[str] | None:
    """The objects a noun phrase denotes (several for a conjunction), or None after reporting why not."""
    if isinstance(np, App) and isinstance(np.fn, Const):
        head = np.fn.name
        if head == "and":
            out: list[str] = []
            for part in np.args:
                objects = _resolve(ctx, part)
                if objects is None:
                    return None
                out.extend(objects)
            return out
        if head in DEFINITE + INDEFINITE and len(np.args) == 1:
            return _select(ctx, np, np.args[0], definite=head in DEFINITE)
        if len(np.args) == 2 and _is_relation(ctx.domain, head):
            inner = np.args[0]  # a noun-phrase modifier: from(the(D), L) is the(and(D, from(L)))
            modifier = App(Const(head), (np.args[1],))
            if (isinstance(inner, App) and isinstance(inner.fn, Const) and inner.fn.name in DEFINITE + INDEFINITE
                    and len(inner.args) == 1):
                return _select(ctx, np, App(Const("and"), (inner.args[0], modifier)),
                               definite=inner.fn.name in DEFINITE)
            return _select(ctx, np, App(Const("and"), (inner, modifier)), definite=True)
        if head in UNIVERSAL and len(np.args) == 1:
            matches = _satisfying(ctx, np.args[0], np)
            if matches is not None and not matches:
                ctx.fail("E604", f"no object matches '{ctx.where(np)[0]}'", np, _candidates(ctx, np.args[0]))
            return matches or None
    if isinstance(np, Const) and np.name in ctx.domain.object_map:
        return [np.name]
    if isinstance(np, Const) and np.name in PRONOUNS:
        if ctx.created and ctx.created[-1][1].args:
            return [ctx.created[-1][1].args[0]]
        ctx.fail("E610", f"'{ctx.where(np)[0]}' refers to no earlier object of the command", np)
        return None
    return _select(ctx, np, np, definite=True)


def _select(ctx: _Context, np: Term, description: Term, definite: bool) -> list[str] | None:
    matches = _satisfying(ctx, description, np)
    if matches is None:
        return None
    phrase = ctx.where(np)[0]
    if not matches:
        ctx.fail("E604", f"no object matches '{phrase}'", np, _candidates(ctx, description))
        return None
    if definite and len(matches) > 1:
        column = ctx.where(np)[1].column
        chosen = ctx.referents.get(column)
        if chosen in matches:
            return [chosen]
        ctx.ambiguities.append(Ambiguity(phrase, column, tuple(matches)))
        ctx.fail("E605", f"'{phrase}' is ambiguous: {len(matches)} objects match ({', '.join(matches)})", np,
                 _candidates(ctx, description, matches), "add an adjective or a prepositional phrase to pick one")
        return None
    return [matches[0]]


def _is_relation(domain: Domain, head: str) -> bool:
    pred = domain.predicate_map.get("on" if head == "from" else head)
    return pred is not None and len(pred.params) == 2


def _satisfying(ctx: _Context, d: Term, np: Term) -> list[str] | None:
    """Objects (declaration order) satisfying description `d`, or None after reporting a bad description."""
    domain = ctx.domain
    universe = [o.name for o in domain.objects]
    if isinstance(d, Const):
        if d.name in domain.type_map:
            return list(domain.objects_of_type(d.name))
        if d.name in domain.object_map:
            return [d.name]
        pred = domain.predicate_map.get(d.name)
        if pred is not None and len(pred.params) <= 1:
            held = {a.args[0] for a in domain.init if a.predicate == d.name and a.args and not a.negated}
            return [o for o in universe if o in held]
    if isinstance(d, App) and isinstance(d.fn, Const):
        head = d.fn.name
        if head == "and":
            sets = [_satisfying(ctx, part, np) for part in d.args]
            if any(s is None for s in sets):
                return None
            return [o for o in universe if all(o in s for s in sets)]
        if head == "not" and len(d.args) == 1:
            inner = _satisfying(ctx, d.args[0], np)
            return None if inner is None else [o for o in universe if o not in inner]
        relation = "on" if head == "from" else head
        pred = domain.predicate_map.get(relation)
        if pred is not None and len(d.args) == 1 and len(pred.params) in (0, 2):
            others = _resolve(ctx, d.args[0])
            if others is None:
                return None
            facts = {(a.args[0], a.args[1]) for a in domain.init
                     if a.predicate == relation and len(a.args) == 2 and not a.negated}
            return [o for o in universe if all((o, other) in facts for other in others)]
    ctx.fail("E608", f"'{ctx.where(np)[0]}' is not a description of objects: {format_term(d)}", np,
             "descriptions are types, unary predicates, objects, and(...), not(...) and relations R(np)")
    return None


def _types_in(d: Term) -> list[str]:
    if isinstance(d, Const):
        return [d.name]
    if isinstance(d, App):
        return [n for a in d.args for n in _types_in(a)] if isinstance(d.fn, Const) and d.fn.name == "and" else []
    return []


def _candidates(ctx: _Context, description: Term, only: list[str] | None = None) -> str:
    """A note listing the objects of the description's type with the facts that tell them apart."""
    domain = ctx.domain
    types = [t for t in _types_in(description) if t in domain.type_map]
    pool = only or [o for t in types for o in domain.objects_of_type(t)] or [o.name for o in domain.objects]
    described = []
    for obj in dict.fromkeys(pool):
        facts = [str(a) for a in domain.init if obj in a.args and not a.negated]
        described.append(f"{obj}: {domain.object_map[obj].type}" + (f" ({', '.join(facts)})" if facts else ""))
    label = "matching" if only else "candidates"
    return f"{label}: " + "; ".join(described)
