"""HDDL's IPC fragment (Höller et al., AAAI 2020) → the Domain IR, with the problem's `:htn` as its network.

`import_hddl(domain_text, problem_text, domain_file, problem_file) -> Imported`. The fragment read — every
construct the IPC 2020 domains use: ``:types`` (a type listed under several supertypes has them all;
``(either a b)`` as a type is a union type, a supertype of each member), ``:constants``, ``:predicates``,
``:task``, ``:method`` (``:parameters``, ``:task``, ``:precondition``, ``:subtasks`` / ``:tasks`` /
``:ordered-subtasks`` / ``:ordered-tasks``, ``:ordering``, ``:constraints`` with ``=`` and ``not =``),
``:action`` (``:parameters``, ``:precondition`` — literals, (in)equalities, ``forall`` / ``exists`` over
conjunctions, nested —, ``:effect`` with ``and``, ``not``, ``forall``; action costs (``increase``,
``:functions``) read and ignored), and the problem's ``:objects``, ``:htn`` (with its own ``:ordering``; with
``:parameters`` / ``:constraints`` a lifted network, compiled to the task `TOP_TASK` with one method, as
PANDA's parser does), ``:init`` and optional ``:goal``. White space, case, comments and a ``-`` touching its
type (``?x -t``) are as free as the official parser allows. Anything else — ``or``, ``imply``, ``when``,
numeric conditions, ``:derived`` — is MgError E952 naming the construct and its place; undefined or
ill-typed references are E953–E955; a problem whose ``:domain`` names another domain is warning W961, not a
failure.

Mapping: constants and objects become objects; a method head that repeats a variable or names a constant
gets a fresh variable and an ``==`` constraint; a method parameter typed more narrowly than its task's
parameter becomes a narrowed method variable; the ``:goal`` becomes a final action `GOAL_ACTION` ordered
after every task of the network (the last subtask of the top method for a lifted network), hidden from the
IPC plan output.

long module: one importer of one fragment — each construct is a method of `_Importer`, and all of them share
its name tables, scopes and type hierarchy; split, they would pass that state around.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from dsl.core import (Atom, Condition, Constraint, Domain, ForallEffect, Method, ObjectDecl, Operator, Param,
    PredicateDecl, Quantified, Subtask, TaskDecl, TypeDecl)
from dsl.core import Diagnostic, MgError, Span, error, warning
from dsl.core import TaskInstance, TaskNetwork
from dsl.hddl.names import RESERVED, NameTable, VarScope, safe_name
from dsl.hddl.sexpr import Node, SList, Sym, read_sexpr

TOP_TASK = "__top"
"""The compound task standing for a lifted initial network (as PANDA's parser names it)."""

GOAL_ACTION = "hddl_goal"
"""The primitive action that stands for a problem's ``:goal`` (its precondition), last in the network."""

ROOT = "object"

_UNSUPPORTED_FORMULA = {"or", "imply", "exists", "forall", "when", "either", ">", "<", ">=", "<=", "increase",
                        "decrease", "assign", "scale-up", "scale-down"}


@dataclass(frozen=True)
class Imported:
    """The imported domain, warnings, and the HDDL spelling of each `.mg` name (for HDDL-facing output)."""

    domain: Domain
    warnings: tuple[Diagnostic, ...] = ()
    hddl_names: tuple[tuple[str, str], ...] = ()
    goal_action: str | None = None

    mg_names: tuple[tuple[str, str], ...] = ()
    """(lower-cased HDDL symbol, `.mg` name) for every declared symbol."""

    def hddl(self, name: str) -> str:
        """The HDDL spelling of a `.mg` name (itself when it came from nowhere)."""
        return dict(self.hddl_names).get(name, name)

    def mg(self, symbol: str) -> str:
        """The `.mg` name of an HDDL symbol, case-insensitively (itself when undeclared)."""
        return dict(self.mg_names).get(symbol.lower(), symbol)


def _err(code: str, message: str, node: Node) -> MgError:
    return MgError(error(code, message, node.span))


def _unsupported(what: str, node: Node) -> MgError:
    return _err("E952", f"{what} is outside the HDDL fragment mgc reads (see docs/language.md, HDDL)", node)


def _sym(node: Node, what: str) -> Sym:
    if not isinstance(node, Sym):
        raise _err("E952", f"expected {what}, got a list", node)
    return node


def _list(node: Node, what: str) -> SList:
    if not isinstance(node, SList):
        raise _err("E952", f"expected {what}, got {node.text!r}", node)
    return node


def _keywords(items: tuple[Node, ...], allowed: set[str], owner: str) -> dict[str, Node]:
    """``:key value`` pairs; an unknown key is E952."""
    out: dict[str, Node] = {}
    i = 0
    while i < len(items):
        key = _sym(items[i], f"a keyword of {owner}")
        if key.lower not in allowed:
            raise _unsupported(f"{key.text} in {owner}", key)
        if i + 1 >= len(items):
            raise _err("E952", f"{key.text} without a value in {owner}", key)
        out[key.lower] = items[i + 1]
        i += 2
    return out


TypeRef = Union[Sym, SList, None]
"""The type of a typed-list entry: a name, ``(either t1 t2 …)``, or None (untyped: ``object``)."""


def _typed(items: tuple[Node, ...], what: str) -> list[tuple[Sym, TypeRef]]:
    """``a b - t c`` → ``[(a, t), (b, t), (c, None)]``; a type may be ``(either t1 t2 …)``. The ``-`` may touch
    the type (``?x -t``), as the official parser's lexer allows."""
    out: list[tuple[Sym, TypeRef]] = []
    pending: list[Sym] = []
    i = 0
    items = _split_dashes(items)
    while i < len(items):
        node = items[i]
        if isinstance(node, Sym) and node.text == "-":
            if i + 1 >= len(items):
                raise _err("E952", f"'-' without a type in {what}", node)
            t = items[i + 1]
            if isinstance(t, SList) and (t.head() != "either" or len(t.items) < 2
                                         or not all(isinstance(x, Sym) for x in t.items[1:])):
                raise _unsupported(f"({t.head() or '…'} …) as a type in {what}", t)
            out.extend((p, t) for p in pending)
            pending = []
            i += 2
            continue
        pending.append(_sym(node, f"a name in {what}"))
        i += 1
    out.extend((p, None) for p in pending)
    return out


def _negate(c: Condition) -> Condition:
    """The negation of a literal or an (in)equality."""
    if isinstance(c, Atom):
        return Atom(c.predicate, c.args, not c.negated, c.span)
    return Constraint(c.left, c.right, not c.negated, c.span)


def _split_dashes(items: tuple[Node, ...]) -> tuple[Node, ...]:
    """``-t`` (a dash touching the type name) as ``-`` and ``t``."""
    if not any(isinstance(x, Sym) and len(x.text) > 1 and x.text.startswith("-") for x in items):
        return items
    out: list[Node] = []
    for x in items:
        if isinstance(x, Sym) and len(x.text) > 1 and x.text.startswith("-"):
            sp = x.span
            out.append(Sym("-", Span(sp.file, sp.line, sp.column, sp.line, sp.column + 1)))
            out.append(Sym(x.text[1:], Span(sp.file, sp.line, sp.column + 1, sp.end_line, sp.end_column)))
        else:
            out.append(x)
    return tuple(out)


class _Importer:
    def __init__(self) -> None:
        self.names = NameTable()
        self.types: dict[str, list[str]] = {}           # mg type → its direct supertypes (not ROOT)
        self.type_spans: dict[str, Span] = {}
        self.objects: dict[str, str] = {}               # mg object → mg type
        self.object_list: list[ObjectDecl] = []
        self.predicates: dict[str, tuple[Param, ...]] = {}
        self.predicate_list: list[PredicateDecl] = []
        self.schemas: dict[str, tuple[Param, ...]] = {}   # tasks and actions
        self.tasks: list[TaskDecl] = []
        self.operators: list[Operator] = []
        self.methods: list[Method] = []
        self.warnings: list[Diagnostic] = []
        self.top: str | None = None                     # the task standing for a lifted initial network

    # ------------------------------------------------------------------ types and objects

    def type_of(self, ref: TypeRef) -> str:
        """The `.mg` type of a typed-list entry's type; ``(either a b)`` is a union type, declared on first use as
        a supertype of each member (so that an object of any member is one of the union)."""
        if ref is None or (isinstance(ref, Sym) and ref.lower == ROOT):
            return ROOT
        if isinstance(ref, SList):
            members = sorted({self.type_of(m) for m in ref.items[1:]})
            if ROOT in members:
                return ROOT
            if len(members) == 1:
                return members[0]
            name = self.names.declare("type", "either_" + "_".join(members))
            if name not in self.types:
                self.types[name] = []
                self.type_spans[name] = ref.span
                for m in members:
                    self.types[m].append(name)
            return name
        name = self.names.get("type", ref.text)
        if name is None:
            raise _err("E953", f"undefined type {ref.text}", ref)
        return name

    def is_subtype(self, sub: str, sup: str) -> bool:
        if sup == ROOT:
            return True
        seen: set[str] = set()
        todo = [sub]
        while todo:
            current = todo.pop()
            if current == sup:
                return True
            if current not in seen:
                seen.add(current)
                todo.extend(self.types.get(current, ()))
        return False

    def read_types(self, node: SList) -> None:
        """``:types`` entries; a type listed under several supertypes (``t - a`` and ``t - b``) has them all."""
        entries = _typed(node.items[1:], ":types")
        for sym, _ in entries:
            if sym.lower != ROOT:
                name = self.names.declare("type", sym.text)
                if name not in self.types:
                    self.types[name] = []
                    self.type_spans[name] = sym.span
        for sym, parent in entries:
            if sym.lower == ROOT:
                continue
            name = self.names.get("type", sym.text)
            if isinstance(parent, Sym) and parent.lower != ROOT and self.names.get("type", parent.text) is None:
                pname = self.names.declare("type", parent.text)          # a supertype only named after '-'
                self.types[pname] = []
                self.type_spans[pname] = parent.span
            mg_parent = self.type_of(parent)
            if mg_parent != ROOT and mg_parent not in self.types[name]:
                self.types[name].append(mg_parent)
        for name in self.types:
            if self.is_subtype_strict(name, name):
                raise _err("E953", f"cycle in the type hierarchy at {name}", node)

    def is_subtype_strict(self, sub: str, sup: str) -> bool:
        """Is `sup` a proper ancestor of `sub`?"""
        return any(self.is_subtype(p, sup) for p in self.types.get(sub, ()))

    def type_decls(self, span: Span) -> tuple[TypeDecl, ...]:
        """The root type and every declared type with its supertypes (the first as `parent`)."""
        out = [TypeDecl(ROOT, None, span)]
        for name, parents in self.types.items():
            out.append(TypeDecl(name, parents[0] if parents else ROOT, self.type_spans[name], tuple(parents[1:])))
        return tuple(out)

    def read_objects(self, items: tuple[Node, ...], what: str) -> None:
        for sym, type_sym in _typed(items, what):
            type_name = self.type_of(type_sym)
            name = self.names.declare("object", sym.text)
            if name in self.objects:
                if self.objects[name] != type_name:
                    raise _err("E953", f"object {sym.text} declared again with another type", sym)
                continue
            self.objects[name] = type_name
            self.object_list.append(ObjectDecl(name, type_name, sym.span))

    # ------------------------------------------------------------------ signatures

    def params(self, node: Node, scope: VarScope, owner: str) -> list[Param]:
        out = []
        for sym, type_sym in _typed(_list(node, f"the parameters of {owner}").items, owner):
            if not sym.text.startswith("?"):
                raise _err("E952", f"parameter {sym.text} of {owner} is not a variable (?name)", sym)
            type_name = self.type_of(type_sym)
            name = scope.declare(sym.text, type_name)
            if name is None:
                raise _err("E953", f"duplicate parameter {sym.text} of {owner}", sym)
            out.append(Param(name, type_name, sym.span))
        return out

    def read_predicates(self, node: SList) -> None:
        for sig in node.items[1:]:
            sig = _list(sig, "a predicate signature (p ?x - t …)")
            head = _sym(sig.items[0] if sig.items else sig, "a predicate name")
            name = self.names.declare("predicate", head.text)
            scope = VarScope(set())
            params = tuple(self.params(SList(sig.items[1:], sig.span), scope, f"predicate {head.text}"))
            self.predicates[name] = params
            self.predicate_list.append(PredicateDecl(name, params, sig.span))

    def declare_schema(self, node: SList, kind: str) -> None:
        head = _sym(node.items[1] if len(node.items) > 1 else node, f"the name of a {kind}")
        if self.names.get("schema", head.text) is not None:
            raise _err("E953", f"duplicate task or action {head.text}", head)
        name = self.names.declare("schema", head.text)
        keys = _keywords(node.items[2:], {":parameters"} if kind == ":task" else
                         {":parameters", ":precondition", ":effect"}, f"{kind} {head.text}")
        scope = VarScope(set(self.objects))
        params = tuple(self.params(keys.get(":parameters", SList((), node.span)), scope, f"{kind} {head.text}"))
        self.schemas[name] = params
        if kind == ":task":
            self.tasks.append(TaskDecl(name, params, node.span))

    # ------------------------------------------------------------------ formulas

    def argument(self, sym: Node, scope: VarScope, owner: str) -> tuple[str, str]:
        """``(name, type)`` of a variable or a constant."""
        sym = _sym(sym, f"an argument in {owner}")
        if sym.text.startswith("?"):
            found = scope.get(sym.text)
            if found is None:
                raise _err("E954", f"undeclared variable {sym.text} in {owner}", sym)
            return found
        name = self.names.get("object", sym.text)
        if name is None:
            raise _err("E954", f"undefined constant or object {sym.text} in {owner}", sym)
        return name, self.objects[name]

    def check_args(self, what: str, params: tuple[Param, ...], args: list[tuple[str, str]], node: Node) -> None:
        if len(params) != len(args):
            raise _err("E955", f"{what} takes {len(params)} argument(s), got {len(args)}", node)
        for p, (a, t) in zip(params, args):
            if not self.is_subtype(t, p.type):
                raise _err("E955", f"{a} is a {t}, but {what} needs a {p.type}", node)

    def atom(self, node: SList, scope: VarScope, owner: str, negated: bool = False) -> Atom:
        head = _sym(node.items[0], "a predicate") if node.items else node
        if not isinstance(head, Sym):
            raise _err("E952", f"expected a literal in {owner}", node)
        name = self.names.get("predicate", head.text)
        if name is None:
            raise _err("E953", f"undefined predicate {head.text} in {owner}", head)
        args = [self.argument(a, scope, owner) for a in node.items[1:]]
        self.check_args(f"predicate {head.text}", self.predicates[name], args, node)
        return Atom(name, tuple(a for a, _ in args), negated, node.span)

    def condition(self, node: Node, scope: VarScope, owner: str, atoms: list[Atom], constraints: list[Constraint],
                  quantified: list[Quantified]) -> None:
        """A conjunction of literals, (in)equalities and quantified conditions (``forall`` / ``exists`` over
        such conjunctions), sorted into the three lists."""
        for c in self.conditions(node, scope, owner):
            (atoms if isinstance(c, Atom) else constraints if isinstance(c, Constraint) else quantified).append(c)

    def conditions(self, node: Node, scope: VarScope, owner: str) -> list[Condition]:
        """The conjuncts of a precondition formula, in order."""
        node = _list(node, f"a formula in {owner}")
        head = node.head()
        out: list[Condition] = []
        if not node.items or (head == "and"):
            for part in node.items[1:]:
                out.extend(self.conditions(part, scope, owner))
        elif head == "not":
            inner = _list(node.items[1] if len(node.items) == 2 else node, f"(not (…)) in {owner}")
            if inner.head() == "=":
                out.append(self.equality(inner, scope, owner, True))
            elif inner.head() == "exists":            # not exists x. φ  =  forall x. not φ, for one literal φ
                body = self.quantified(inner, scope, owner)
                if len(body.conditions) != 1 or isinstance(body.conditions[0], Quantified):
                    raise _unsupported(f"(not (exists … (and …))) (a disjunction) in {owner}", inner)
                out.append(Quantified("forall", body.params, (_negate(body.conditions[0]),), inner.span))
            elif inner.head() in _UNSUPPORTED_FORMULA or inner.head() in ("and", "not"):
                raise _unsupported(f"(not ({inner.head()} …)) in {owner}", inner)
            else:
                out.append(self.atom(inner, scope, owner, True))
        elif head == "=":
            out.append(self.equality(node, scope, owner, False))
        elif head in ("forall", "exists"):
            out.append(self.quantified(node, scope, owner))
        elif head in _UNSUPPORTED_FORMULA:
            raise _unsupported(f"({head} …) in {owner}", node)
        else:
            out.append(self.atom(node, scope, owner))
        return out

    def quantified(self, node: SList, scope: VarScope, owner: str) -> Quantified:
        """``(forall (?x - t …) φ)`` / ``(exists …)``, φ a conjunction (nested quantifiers allowed)."""
        head = node.head()
        if len(node.items) != 3:
            raise _err("E952", f"({head} (?x - t) formula) in {owner}", node)
        inner = scope.child()
        params = self.params(node.items[1], inner, f"a {head} of {owner}")
        if not params:
            raise _err("E952", f"({head} ()) without variables in {owner}", node)
        return Quantified(head, tuple(params), tuple(self.conditions(node.items[2], inner, owner)), node.span)

    def equality(self, node: SList, scope: VarScope, owner: str, negated: bool) -> Constraint:
        if len(node.items) != 3:
            raise _err("E952", f"(= a b) takes two arguments in {owner}", node)
        (left, _), (right, _) = (self.argument(a, scope, owner) for a in node.items[1:])
        return Constraint(left, right, negated, node.span)

    def effect(self, node: Node, scope: VarScope, owner: str, out: dict, params: tuple = ()) -> None:
        node = _list(node, f"an effect in {owner}")
        head = node.head()
        if not node.items or head == "and":
            for part in node.items[1:]:
                self.effect(part, scope, owner, out, params)
        elif head == "forall":
            if len(node.items) != 3:
                raise _err("E952", f"(forall (?x - t) effect) in {owner}", node)
            inner = scope.child()
            more = self.params(node.items[1], inner, f"a forall of {owner}")
            self.effect(node.items[2], inner, owner, out, params + tuple(more))
        elif head == "not":
            inner = _list(node.items[1] if len(node.items) == 2 else node, f"(not (…)) in {owner}")
            if inner.head() in _UNSUPPORTED_FORMULA or inner.head() in ("and", "not", "="):
                raise _unsupported(f"(not ({inner.head()} …)) in the effect of {owner}", inner)
            self._effect_atom(self.atom(inner, scope, owner), True, params, out, node)
        elif head in ("increase", "decrease"):
            return          # action costs (``:action-costs``): they do not change what a plan is; not optimised
        elif head in _UNSUPPORTED_FORMULA or head == "=":
            raise _unsupported(f"({head} …) in the effect of {owner}", node)
        else:
            self._effect_atom(self.atom(node, scope, owner), False, params, out, node)

    @staticmethod
    def _effect_atom(atom: Atom, delete: bool, params: tuple, out: dict, node: Node) -> None:
        if params:
            out["forall"].append(ForallEffect(params, atom, delete, node.span))
        else:
            out["del" if delete else "add"].append(atom)

    # ------------------------------------------------------------------ actions, methods, networks

    def read_action(self, node: SList) -> None:
        head = _sym(node.items[1], "an action name")
        name = self.names.get("schema", head.text)
        keys = _keywords(node.items[2:], {":parameters", ":precondition", ":effect"}, f":action {head.text}")
        scope = VarScope(set(self.objects))
        params = self.params(keys.get(":parameters", SList((), node.span)), scope, f":action {head.text}")
        owner = f"action {head.text}"
        atoms: list[Atom] = []
        constraints: list[Constraint] = []
        quantified: list[Quantified] = []
        if ":precondition" in keys:
            self.condition(keys[":precondition"], scope, owner, atoms, constraints, quantified)
        effects: dict[str, list] = {"add": [], "del": [], "forall": []}
        if ":effect" in keys:
            self.effect(keys[":effect"], scope, owner, effects)
        self.operators.append(Operator(name, tuple(params), tuple(atoms), tuple(effects["add"]),
                                          tuple(effects["del"]), node.span, tuple(constraints),
                                          tuple(effects["forall"]), tuple(quantified)))

    def subtasks(self, node: Node, scope: VarScope, owner: str,
                 prefix: str) -> tuple[list[Subtask], dict[str, str]]:
        """The subtasks and ``lower-cased HDDL label → .mg label`` (labels made safe and unique; unlabelled
        subtasks get `prefix` + their position)."""
        node = _list(node, f"the subtasks of {owner}")
        parts = node.items[1:] if node.head() == "and" else ((node,) if node.items else ())
        out = []
        labels: dict[str, str] = {}
        used: set[str] = set()
        for i, part in enumerate(parts):
            part = _list(part, f"a subtask of {owner}")
            if len(part.items) == 2 and isinstance(part.items[0], Sym) and isinstance(part.items[1], SList):
                label_sym, call = part.items[0], part.items[1]
                if label_sym.lower in labels:
                    raise _err("E953", f"duplicate subtask label {label_sym.text} in {owner}", label_sym)
                text = label_sym.text
            else:
                label_sym, call, text = None, part, f"{prefix}{i}"
            label = safe_name(text)
            while label in used or label in RESERVED:
                label += "_"
            used.add(label)
            if label_sym is not None:
                labels[label_sym.lower] = label
            head = _sym(call.items[0] if call.items else call, f"a task name in {owner}")
            task = self.names.get("schema", head.text)
            if task is None:
                raise _err("E953", f"undefined task or action {head.text} in {owner}", head)
            args = [self.argument(a, scope, owner) for a in call.items[1:]]
            self.check_args(head.text, self.schemas[task], args, call)
            out.append(Subtask(label, task, tuple(a for a, _ in args), part.span))
        return out, labels

    def ordering(self, node: Node, labels: dict[str, str], owner: str) -> list[tuple[str, str]]:
        node = _list(node, f"the ordering of {owner}")
        parts = node.items[1:] if node.head() == "and" else ((node,) if node.items else ())
        out = []
        for part in parts:
            part = _list(part, f"an ordering constraint (< a b) of {owner}")
            if part.head() not in ("<", ">") or len(part.items) != 3:
                raise _unsupported(f"ordering constraint ({part.head() or '…'} …) in {owner}", part)
            a, b = (_sym(x, "a subtask label") for x in part.items[1:])
            for x in (a, b):
                if x.lower not in labels:
                    raise _err("E954", f"ordering names {x.text}, which is not a subtask of {owner}", x)
            pair = (labels[a.lower], labels[b.lower])
            out.append(pair if part.head() == "<" else pair[::-1])
        return out

    def network_parts(self, keys: dict[str, Node], scope: VarScope, owner: str, node: Node):
        sub_keys = [k for k in (":subtasks", ":tasks", ":ordered-subtasks", ":ordered-tasks") if k in keys]
        if len(sub_keys) > 1:
            raise _err("E952", f"{owner} has both {sub_keys[0]} and {sub_keys[1]}", node)
        subtasks: list[Subtask] = []
        labels: dict[str, str] = {}
        order: list[tuple[str, str]] = []
        if sub_keys:
            subtasks, labels = self.subtasks(keys[sub_keys[0]], scope, owner, "task")
            if sub_keys[0].startswith(":ordered"):
                order = [(a.label, b.label) for a, b in zip(subtasks, subtasks[1:])]
        if ":ordering" in keys:
            if sub_keys and sub_keys[0].startswith(":ordered") and _list(keys[":ordering"], ":ordering").items:
                raise _err("E952", f"{owner}: :ordering with ordered subtasks", keys[":ordering"])
            order += self.ordering(keys[":ordering"], labels, owner)
        return subtasks, order

    def read_method(self, node: SList) -> None:
        head = _sym(node.items[1] if len(node.items) > 1 else node, "a method name")
        if self.names.get("method", head.text) is not None:
            raise _err("E953", f"duplicate method {head.text}", head)
        name = self.names.declare("method", head.text)
        owner = f"method {head.text}"
        keys = _keywords(node.items[2:], {":parameters", ":task", ":precondition", ":subtasks", ":tasks",
                                          ":ordered-subtasks", ":ordered-tasks", ":ordering", ":constraints"},
                         f":method {head.text}")
        scope = VarScope(set(self.objects))
        params = self.params(keys.get(":parameters", SList((), node.span)), scope, f":method {head.text}")
        if ":task" not in keys:
            raise _err("E952", f"{owner} has no :task", node)
        call = _list(keys[":task"], f"the :task of {owner}")
        task_sym = _sym(call.items[0] if call.items else call, "a task name")
        task = self.names.get("schema", task_sym.text)
        if task is None or task not in {t.name for t in self.tasks}:
            raise _err("E953", f"{owner} decomposes {task_sym.text}, which is not a declared :task", task_sym)
        task_params = self.schemas[task]
        args = [self.argument(a, scope, owner) for a in call.items[1:]]
        if len(args) != len(task_params):
            raise _err("E955", f"task {task_sym.text} takes {len(task_params)} argument(s), got {len(args)}", call)
        types = {p.name: p.type for p in params}
        constraints: list[Constraint] = []
        head_vars: list[str] = []
        for (a, t), p, sym in zip(args, task_params, call.items[1:]):
            if a in types and a not in head_vars:
                if self.is_subtype(t, p.type):
                    types[a] = t                       # the method narrows the task's type
                elif self.is_subtype(p.type, t):
                    types[a] = p.type
                else:
                    self.warnings.append(warning("W962", f"{owner} can never apply: {sym.text} is a {t}, "
                                                         f"the task needs a {p.type}", sym.span))
                    return
                head_vars.append(a)
            else:                                      # a constant or a repeated variable in the head
                fresh = scope.declare(f"?{p.name}_head", p.type)
                types[fresh] = p.type
                head_vars.append(fresh)
                constraints.append(Constraint(fresh, a, False, sym.span))
        atoms: list[Atom] = []
        quantified: list[Quantified] = []
        if ":precondition" in keys:
            self.condition(keys[":precondition"], scope, owner, atoms, constraints, quantified)
        if ":constraints" in keys:
            extra: list[Atom] = []
            self.condition(keys[":constraints"], scope, owner, extra, constraints, quantified)
            if extra:
                raise _unsupported(f"a literal ({extra[0]}) in :constraints of {owner}", keys[":constraints"])
        subtasks, order = self.network_parts(keys, scope, owner, node)
        ordered_params = [Param(v, types[v], node.span) for v in head_vars] + \
            [p for p in params if p.name not in head_vars]
        ordered_params = [Param(p.name, types.get(p.name, p.type), p.span) for p in ordered_params]
        self.methods.append(Method(name, task, tuple(head_vars), tuple(ordered_params), tuple(atoms),
                                      tuple(subtasks), tuple(order), node.span, tuple(constraints),
                                      tuple(quantified)))

    # ------------------------------------------------------------------ files

    def read_domain(self, root: SList) -> tuple[str, Span]:
        if root.head() != "define" or len(root.items) < 2:
            raise _err("E952", "expected (define (domain NAME) …)", root)
        decl = _list(root.items[1], "(domain NAME)")
        if decl.head() != "domain" or len(decl.items) != 2:
            raise _err("E952", "expected (domain NAME) after define (is this a problem file?)", decl)
        sections = [_list(s, "a domain section") for s in root.items[2:]]
        order = {":requirements": 0, ":functions": 0, ":types": 1, ":constants": 2, ":predicates": 3, ":task": 4, ":action": 4,
                 ":method": 5}
        for s in sections:
            if s.head() not in order:
                raise _unsupported(f"({s.head() or '…'} …) in a domain", s)
        for rank in range(6):
            for s in sections:
                if order[s.head()] != rank:
                    continue
                if s.head() == ":types":
                    self.read_types(s)
                elif s.head() == ":constants":
                    self.read_objects(s.items[1:], ":constants")
                elif s.head() == ":predicates":
                    self.read_predicates(s)
                elif s.head() in (":task", ":action"):
                    self.declare_schema(s, s.head())
                elif s.head() == ":method":
                    self.read_method(s)
        for s in sections:
            if s.head() == ":action":
                self.read_action(s)
        return _sym(decl.items[1], "a domain name").text, decl.span

    def read_problem(self, root: SList, domain_name: str) -> tuple[TaskNetwork | None, list[Atom], list[Atom]]:
        if root.head() != "define" or len(root.items) < 2:
            raise _err("E952", "expected (define (problem NAME) …)", root)
        decl = _list(root.items[1], "(problem NAME)")
        if decl.head() != "problem":
            raise _err("E952", "expected (problem NAME) after define (is this a domain file?)", decl)
        sections = [_list(s, "a problem section") for s in root.items[2:]]
        known = {":domain", ":requirements", ":objects", ":htn", ":init", ":goal", ":metric"}
        for s in sections:
            if s.head() not in known:
                raise _unsupported(f"({s.head() or '…'} …) in a problem", s)
        for s in sections:
            if s.head() == ":domain":
                named = _sym(s.items[1] if len(s.items) > 1 else s, "a domain name")
                if named.lower != domain_name.lower():
                    self.warnings.append(warning("W961", f"the problem is for domain {named.text}, the domain "
                                                         f"file defines {domain_name}; reading it anyway",
                                                 named.span))
            elif s.head() == ":objects":
                self.read_objects(s.items[1:], ":objects")
        scope = VarScope(set(self.objects))
        network = None
        init: list[Atom] = []
        goal: list[Condition] = []
        for s in sections:
            if s.head() == ":htn":
                keys = _keywords(s.items[1:], {":parameters", ":subtasks", ":tasks", ":ordered-subtasks",
                                               ":ordered-tasks", ":ordering", ":constraints"}, ":htn")
                params = self.params(keys[":parameters"], scope, "the problem's :htn") if ":parameters" in keys else []
                constraints: list[Constraint] = []
                quantified: list[Quantified] = []
                extra: list[Atom] = []
                if ":constraints" in keys:
                    self.condition(keys[":constraints"], scope, "the problem's :htn", extra, constraints, quantified)
                    if extra or quantified:
                        raise _unsupported(f"{extra[0] if extra else quantified[0]} in :constraints of the "
                                           f"problem's :htn (only (= …) and (not (= …)))", keys[":constraints"])
                subtasks, order = self.network_parts(keys, scope, "the problem's :htn", s)
                if params or constraints:
                    network = self.top_method(params, constraints, subtasks, order, s)
                else:
                    network = TaskNetwork.build([(t.label, TaskInstance(t.task, t.args)) for t in subtasks], order)
            elif s.head() == ":init":
                for fact in s.items[1:]:
                    fact = _list(fact, "a ground atom in :init")
                    if fact.head() in ("not", "=", "and") or fact.head() in _UNSUPPORTED_FORMULA:
                        raise _unsupported(f"({fact.head()} …) in :init", fact)
                    init.append(self.atom(fact, scope, ":init"))
            elif s.head() == ":goal":
                goal.extend(self.conditions(s.items[1] if len(s.items) > 1 else SList((), s.span), scope, ":goal"))
        return network, init, goal

    def top_method(self, params: list[Param], constraints: list[Constraint], subtasks: list[Subtask],
                   order: list[tuple[str, str]], node: SList) -> TaskNetwork:
        """A lifted initial network (``:htn :parameters …``) as a fresh compound task with one method whose
        variables are the network's (the compilation of PANDA's parser): the network is that one task."""
        task = self.names.declare("schema", TOP_TASK)
        method = self.names.declare("method", TOP_TASK + "_method")
        self.top = task
        self.schemas[task] = ()
        self.tasks.append(TaskDecl(task, (), node.span))
        self.methods.append(Method(method, task, (), tuple(params), (), tuple(subtasks), tuple(order), node.span,
                                   tuple(constraints)))
        return TaskNetwork.build([("top", TaskInstance(task))])


def import_hddl(domain_text: str, problem_text: str | None, domain_file: str = "<domain>",
                problem_file: str = "<problem>") -> Imported:
    """The Domain IR of an HDDL domain and (optionally) problem; MgError (located) outside the fragment."""
    imp = _Importer()
    name, span = imp.read_domain(read_sexpr(domain_text, domain_file))
    network = None
    init: list[Atom] = []
    goal_action = None
    operators = list(imp.operators)
    if problem_text is not None:
        network, init, goal = imp.read_problem(read_sexpr(problem_text, problem_file), name)
        if goal:
            network = network or TaskNetwork.build([])
            goal_action = imp.names.declare("schema", GOAL_ACTION)
            operators.append(Operator(goal_action, (), tuple(g for g in goal if isinstance(g, Atom)), (), (),
                                      goal[0].span, tuple(g for g in goal if isinstance(g, Constraint)), (),
                                      tuple(g for g in goal if isinstance(g, Quantified))))
            if imp.top is not None:         # a lifted network: the goal is the last subtask of its method
                k, top = next((k, m) for k, m in enumerate(imp.methods) if m.task == imp.top)
                label = "goal"
                while label in {sub.label for sub in top.subtasks}:
                    label += "_"
                imp.methods[k] = Method(top.name, top.task, top.task_args, top.params, top.pre,
                                        top.subtasks + (Subtask(label, goal_action, (), goal[0].span),),
                                        top.order + tuple((sub.label, label) for sub in top.subtasks), top.span,
                                        top.constraints, top.quantified)
            else:
                label = "goal"
                while label in network.alpha:
                    label += "_"
                network = TaskNetwork.build([*network.alpha.items(), (label, TaskInstance(goal_action))],
                                            [*network.order, *((l, label) for l in network.labels)])
    types = imp.type_decls(span)
    domain = Domain(safe_name(name), types=types, objects=tuple(imp.object_list),
                       predicates=tuple(imp.predicate_list), init=tuple(init), operators=tuple(operators),
                       tasks=tuple(imp.tasks), methods=tuple(imp.methods), source=domain_file, span=span,
                       network=network, top_task=imp.top)
    hddl_names = tuple((mg, text) for (kind, mg), text in imp.names.original.items()
                       if kind in ("schema", "method", "object") and mg != text)
    mg_names = tuple(sorted({lower: mg for (_, lower), mg in imp.names.by_lower().items()}.items()))
    return Imported(domain, tuple(imp.warnings), hddl_names, goal_action, mg_names)
