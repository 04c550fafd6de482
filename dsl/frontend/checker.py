"""The semantic checker: a parsed `dsl.frontend.ast.Module` → a checked `dsl.core.ir.Domain` and every diagnostic.

Two passes. The first collects every declared name (types, objects, predicates, operators, tasks,
categories, automata, grammars), reporting duplicates; the second resolves every reference against those
tables and builds the IR, so declaration order never matters. Each check reports and carries on: one run
gives every independent error. Codes are in `dsl.core.codes` and docs/language.md. The CCG, recognition,
automata, grammar and claim checks live in `dsl.frontend.check_language`; the symbol tables both
share are `dsl.frontend.scope.Scope`.
"""
from __future__ import annotations

from pathlib import Path

from dsl.frontend import ast
from dsl.core import (Atom, Constraint, Domain, ForallEffect, Method, ObjectDecl, Operator, Param, PredicateDecl,
    Quantified, Subtask, TaskDecl, TypeDecl)
from dsl.core import Diagnostic, Severity, Span
from dsl.frontend.check_language import check_language
from dsl.frontend.scope import ROOT_TYPE, Scope, check_args

LIFTED_TOP = "__top"
"""The task standing for a lifted initial network (``init tasks vars …``), as HDDL's importer names it."""

# ----------------------------------------------------------------------------------------------- pass 1


def _declare(scope: Scope, table: dict, ident: ast.Ident, value, what: str, *others: tuple[dict, str]) -> bool:
    """Enter `ident` into `table`; report E105 if it is already there (or in one of `others`)."""
    if ident.name in table:
        scope.report("E105", f"duplicate {what} '{ident.name}'", ident.span)
        return False
    for other, other_what in others:
        if ident.name in other:
            scope.report("E105", f"'{ident.name}' is already declared as {other_what}", ident.span)
            return False
    table[ident.name] = value
    return True


def _params(scope: Scope, params, owner: str) -> tuple[Param, ...]:
    """Typed parameters; undefined types (E101) and repeated names (E105) are reported."""
    out: list[Param] = []
    seen: set[str] = set()
    for p in params:
        if p.name.name in seen:
            scope.report("E105", f"duplicate parameter '{p.name.name}' of {owner}", p.name.span)
        seen.add(p.name.name)
        _require_type(scope, p.type)
        out.append(Param(p.name.name, p.type.name, p.span))
    return tuple(out)


def _require_type(scope: Scope, ident: ast.Ident) -> None:
    if not scope.known_type(ident.name):
        scope.undefined("E101", "type", ident.name, ident.span, scope.type_names())


def _collect(scope: Scope, decls) -> None:
    for d in decls:
        if isinstance(d, ast.TypesNode):
            for item in d.items:
                if item.name.name == ROOT_TYPE and item.parent is None and ROOT_TYPE not in scope.types:
                    scope.types[ROOT_TYPE] = item
                    continue
                _declare(scope, scope.types, item.name, item, "type")
        elif isinstance(d, ast.ObjectsNode):
            for group in d.groups:
                for name in group.names:
                    _declare(scope, scope.objects, name, group.type, "object")
        elif isinstance(d, ast.OperatorNode):
            _declare(scope, scope.operators, d.name, (), "operator", (scope.tasks, "a task"))
        elif isinstance(d, ast.TaskNode):
            _declare(scope, scope.tasks, d.name, (), "task", (scope.operators, "an operator"))
        elif isinstance(d, ast.PredicatesNode):
            for sig in d.sigs:
                _declare(scope, scope.predicates, sig.name, (), "predicate")
        elif isinstance(d, ast.NamesNode) and d.kind == "categories":
            for name in d.names:
                _declare(scope, scope.categories, name, name, "category")
        elif isinstance(d, ast.AutomatonNode):
            _declare(scope, scope.automata, d.name, d.name, "automaton", (scope.grammars, "a grammar"))
        elif isinstance(d, ast.GrammarNode):
            _declare(scope, scope.grammars, d.name, d.name, "grammar", (scope.automata, "an automaton"))


def _check_type_hierarchy(scope: Scope) -> tuple[TypeDecl, ...]:
    out = []
    if ROOT_TYPE not in scope.types or scope.types[ROOT_TYPE].parent is None:
        root = scope.types.get(ROOT_TYPE)
        out.append(TypeDecl(ROOT_TYPE, None, root.span if root else Span(scope.path, 1, 1, 1, 1)))
    for name, item in scope.types.items():
        if name == ROOT_TYPE and item.parent is None:
            continue
        parent = item.parent.name if item.parent else ROOT_TYPE  # as in PDDL, every type is an object
        if item.parent is not None:
            _require_type(scope, item.parent)
        more = getattr(item, "more", ())
        for extra in more:
            _require_type(scope, extra)
        out.append(TypeDecl(name, parent, item.span,
                            tuple(dict.fromkeys(t.name for t in more if t.name not in (parent, ROOT_TYPE)))))
    for name, item in scope.types.items():
        cycle = _type_cycle(scope, name)
        if cycle:
            scope.report("E116", f"type '{name}' is its own supertype ({' < '.join(cycle)})", item.name.span)
    return tuple(out)


def _type_cycle(scope: Scope, name: str) -> list[str] | None:
    """A chain of supertypes from `name` back to itself, None when there is none (depth first over parents)."""
    def parents(t: str) -> list[str]:
        item = scope.types.get(t)
        if item is None or item.parent is None:
            return []
        return [item.parent.name] + [m.name for m in getattr(item, "more", ())]

    todo = [(p, [name, p]) for p in parents(name)]
    seen: set[str] = set()
    while todo:
        current, path = todo.pop()
        if current == name:
            return path
        if current in seen:
            continue
        seen.add(current)
        todo.extend((p, path + [p]) for p in parents(current))
    return None


def _resolve_params(scope: Scope, decls) -> None:
    """Fill in the parameter lists of predicates, operators and tasks (types are known by now)."""
    first_pred: set[str] = set()
    for d in decls:
        if isinstance(d, ast.PredicatesNode):
            for sig in d.sigs:
                if sig.name.name in first_pred:
                    continue
                first_pred.add(sig.name.name)
                params = []
                for i, p in enumerate(sig.params, start=1):
                    _require_type(scope, p.type)
                    params.append(Param(p.name.name if p.name else f"a{i}", p.type.name, p.span))
                scope.predicates[sig.name.name] = tuple(params)
        elif isinstance(d, ast.OperatorNode) and scope.operators.get(d.name.name) == ():
            scope.operators[d.name.name] = _params(scope, d.params, f"operator {d.name.name}")
        elif isinstance(d, ast.TaskNode) and scope.tasks.get(d.name.name) == ():
            scope.tasks[d.name.name] = _params(scope, d.params, f"task {d.name.name}")


# ----------------------------------------------------------------------------------------------- references


def _literal(scope: Scope, lit: ast.LiteralNode, env: dict[str, str], where: str,
             allow_negative: bool) -> Atom:
    if lit.negated and not allow_negative:
        scope.report("E115", f"negative literal 'not {lit.name.name}' is not allowed in {where}", lit.span)
    params = scope.predicates.get(lit.name.name)
    if params is None:
        scope.undefined("E102", "predicate", lit.name.name, lit.name.span, scope.predicates)
    else:
        check_args(scope, f"predicate {lit.name.name}", params, lit.args, env, lit.span)
    return Atom(lit.name.name, tuple(a.name for a in lit.args), lit.negated, lit.span)


def _literals(scope, lits, env, where, allow_negative=True) -> tuple[Atom, ...]:
    return tuple(_literal(scope, lit, env, where, allow_negative) for lit in lits)


def _constraints(scope: Scope, nodes, env: dict[str, str]) -> tuple[Constraint, ...]:
    """``x != y`` / ``x == y``: each side a variable of `env` or an object (E104)."""
    out = []
    for c in nodes:
        for side in (c.left, c.right):
            if side.name not in env and side.name not in scope.objects:
                scope.report("E104", f"constraint side '{side.name}' is neither a variable nor an object",
                             side.span, *scope.hint(side.name, env, scope.objects))
        out.append(Constraint(c.left.name, c.right.name, c.negated, c.span))
    return tuple(out)


def _quantified(scope: Scope, node: ast.QuantifiedNode, env: dict[str, str], owner: str) -> Quantified:
    """``forall|exists (x: t, …) (conditions)``: variables must not shadow the enclosing schema's (E105); the
    conditions are checked with them in scope."""
    params = _params(scope, node.params, f"a {node.quantifier} condition of {owner}")
    for p, n in zip(params, node.params):
        if p.name in env:
            scope.report("E105", f"{node.quantifier} variable '{p.name}' shadows a variable of {owner}", n.name.span)
    inner = dict(env, **{p.name: p.type for p in params})
    return Quantified(node.quantifier, params, _conditions(scope, node.conditions, inner, owner), node.span)


def _conditions(scope: Scope, nodes, env: dict[str, str], owner: str) -> tuple:
    """Literals, constraints and quantified conditions, in order."""
    out = []
    for c in nodes:
        if isinstance(c, ast.LiteralNode):
            out.append(_literal(scope, c, env, "a precondition", True))
        elif isinstance(c, ast.ConstraintNode):
            out.extend(_constraints(scope, (c,), env))
        else:
            out.append(_quantified(scope, c, env, owner))
    return tuple(out)


def _forall(scope: Scope, node: ast.ForallNode, env: dict[str, str], owner: str) -> tuple[ForallEffect, ...]:
    """``add|del forall (x: t) p(x, …)``: variables must not shadow the operator's (E105)."""
    params = _params(scope, node.params, f"a forall effect of {owner}")
    for p, n in zip(params, node.params):
        if p.name in env:
            scope.report("E105", f"forall variable '{p.name}' shadows a parameter of {owner}", n.name.span)
    inner = dict(env, **{p.name: p.type for p in params})
    where = "a forall delete list" if node.delete else "a forall add list"
    return tuple(ForallEffect(params, atom, node.delete, node.span)
                 for atom in _literals(scope, node.literals, inner, where, allow_negative=False))


def _operator(scope: Scope, d: ast.OperatorNode) -> Operator:
    params = scope.operators.get(d.name.name) or _params(scope, d.params, f"operator {d.name.name}")
    env = {p.name: p.type for p in params}
    return Operator(d.name.name, params,
                       _literals(scope, d.pre, env, "a precondition"),
                       _literals(scope, d.add, env, "an add list", allow_negative=False),
                       _literals(scope, d.delete, env, "a delete list", allow_negative=False), d.span,
                       _constraints(scope, d.constraints, env),
                       tuple(e for f in d.forall for e in _forall(scope, f, env, f"operator {d.name.name}")),
                       tuple(_quantified(scope, q, env, f"operator {d.name.name}") for q in d.quantified))


def _init_tasks(scope: Scope, d: ast.InitTasksNode, taken: set[str]):
    """``init tasks …``: the initial task network: ``(network, None)`` for ground tasks (objects only), labels
    and an acyclic order; for a lifted one (``vars …:``), ``(network of one task, (TaskDecl, Method))``: the
    network's tasks become the subtasks of the one method of a fresh task (`LIFTED_TOP`, made unique against
    `taken`), whose variables the planner binds (`Domain.top_task`)."""
    from dsl.core import TaskInstance, TaskNetwork

    if d.vars:
        top = LIFTED_TOP
        while top in taken or f"{top}_method" in taken:
            top += "_"
        method = _method(scope, ast.MethodNode(ast.Ident(f"{top}_method", d.span), ast.Ident(top, d.span), (),
                                               d.vars, (), d.subtasks, d.order, d.span, d.constraints),
                         f"{top}_method", ())
        return TaskNetwork.build([("top", TaskInstance(top))]), (TaskDecl(top, (), d.span), method)

    labels: dict[str, ast.SubtaskNode] = {}
    items = []
    for i, st in enumerate(d.subtasks, start=1):
        label = st.label.name if st.label else f"t{i}"
        if label in labels:
            scope.report("E117", f"duplicate task label '{label}' in the initial task network",
                         st.label.span if st.label else st.span)
            continue
        labels[label] = st
        schema = scope.schema(st.task.name)
        if schema is None:
            scope.undefined("E103", "task or operator", st.task.name, st.task.span, scope.tasks, scope.operators)
        else:
            check_args(scope, st.task.name, schema, st.args, {}, st.span)
        items.append((label, TaskInstance(st.task.name, tuple(a.name for a in st.args))))
    order = _order(scope, d.order, labels, "the initial task network")
    return TaskNetwork.build(items, order), None


def _order(scope: Scope, pairs, labels, owner: str, label_kind: str = "task label") -> list[tuple[str, str]]:
    """Ordering pairs over known labels (E109), without cycles (E110): methods and the initial network."""
    import networkx as nx

    order = []
    graph = nx.DiGraph()
    for a, b in pairs:
        ok = True
        for ident in (a, b):
            if ident.name not in labels:
                scope.report("E109", f"order names '{ident.name}', which is not a {label_kind} of {owner}",
                             ident.span)
                ok = False
        if ok:
            order.append((a.name, b.name))
            graph.add_edge(a.name, b.name, span=a.span)
    try:
        cycle = nx.find_cycle(graph)
    except nx.NetworkXNoCycle:
        cycle = None
    if cycle:
        names = [u for u, _ in cycle] + [cycle[0][0]]
        first = min((graph.edges[u, v]["span"] for u, v in cycle), key=lambda s: (s.line, s.column))
        scope.report("E110", f"ordering cycle in {owner}: {' < '.join(names)}", first)
    return order


def _method(scope: Scope, d: ast.MethodNode, name: str, task_params: tuple[Param, ...] | None = None) -> Method:
    task_params = scope.tasks.get(d.task.name) if task_params is None else task_params
    params: list[Param] = []
    if task_params is None:
        hint = " (it is an operator; methods decompose compound tasks)" if d.task.name in scope.operators else ""
        scope.report("E108", f"method for undeclared task '{d.task.name}'{hint}", d.task.span,
                     *(() if hint else scope.hint(d.task.name, scope.tasks)))
    elif len(task_params) != len(d.args):
        scope.report("E106", f"task {d.task.name} takes {len(task_params)} argument"
                             f"{'s' * (len(task_params) != 1)}, got {len(d.args)}", d.task.span)
    else:
        params = [Param(a.name, p.type, a.span) for a, p in zip(d.args, task_params)]
    seen = set()
    for a in d.args:
        if a.name in seen:
            scope.report("E105", f"duplicate parameter '{a.name}' of method {name}", a.span)
        seen.add(a.name)
    heads = {p.name: i for i, p in enumerate(params)}
    for v in _params(scope, d.vars, f"method {name}"):
        if v.name in heads and v.name in seen and scope.known_type(v.type) \
                and scope.is_subtype(v.type, params[heads[v.name]].type):
            params[heads[v.name]] = v          # narrowing a task argument's type to a subtype (HDDL)
            heads.pop(v.name)
            continue
        if v.name in seen:
            scope.report("E105", f"duplicate parameter '{v.name}' of method {name}", v.span)
        seen.add(v.name)
        params.append(v)
    env = {p.name: p.type for p in params}
    if task_params is None or len(task_params) != len(d.args):
        env.update({a.name: ROOT_TYPE for a in d.args if a.name not in env})
    pre = _literals(scope, d.pre, env, "a method precondition")
    subtasks = []
    labels: dict[str, ast.SubtaskNode] = {}
    for i, st in enumerate(d.subtasks, start=1):
        label = st.label.name if st.label else f"t{i}"
        if label in labels:
            scope.report("E117", f"duplicate subtask label '{label}' in method {name}",
                         st.label.span if st.label else st.span)
        labels[label] = st
        schema = scope.schema(st.task.name)
        if schema is None:
            scope.undefined("E103", "task or operator", st.task.name, st.task.span, scope.tasks, scope.operators)
        else:
            check_args(scope, st.task.name, schema, st.args, env, st.span)
        subtasks.append(Subtask(label, st.task.name, tuple(a.name for a in st.args), st.span))
    order = _order(scope, d.order, labels, f"method {name}", "subtask label")
    return Method(name, d.task.name, tuple(a.name for a in d.args), tuple(params), pre, tuple(subtasks),
                     tuple(order), d.span, _constraints(scope, d.constraints, env),
                     tuple(_quantified(scope, q, env, f"method {name}") for q in d.quantified))


# ----------------------------------------------------------------------------------------------- driver


def check_module(module: ast.Module, base_dir: Path | None = None) -> tuple[Domain | None, list[Diagnostic]]:
    """Check a parsed file. Returns the Domain (None when there is any error) and every diagnostic, sorted
    by position. `base_dir` is the folder against which `learned from "file"` paths resolve."""
    scope = Scope(module.path)
    decls = module.decls
    _collect(scope, decls)
    types = _check_type_hierarchy(scope)
    _resolve_params(scope, decls)

    domain_name = None
    domain_span = Span(module.path, 1, 1, 1, 1)
    objects, predicates, init, operators, tasks, methods = [], [], [], [], [], []
    method_names: dict[str, Span] = {}
    network = None
    lifted = None
    counters: dict[str, int] = {}
    for d in decls:
        if isinstance(d, ast.DomainNode):
            if domain_name is not None:
                scope.report("E105", f"duplicate domain declaration '{d.name.name}'", d.span)
            else:
                domain_name, domain_span = d.name.name, d.span
        elif isinstance(d, ast.ObjectsNode):
            for group in d.groups:
                _require_type(scope, group.type)
                objects.extend(ObjectDecl(n.name, group.type.name, n.span) for n in group.names)
        elif isinstance(d, ast.PredicatesNode):
            predicates.extend(PredicateDecl(s.name.name, scope.predicates.get(s.name.name, ()), s.span)
                              for s in d.sigs)
        elif isinstance(d, ast.InitNode):
            init.extend(_literals(scope, d.literals, {}, "init", allow_negative=False))
        elif isinstance(d, ast.InitTasksNode):
            if network is not None:
                scope.report("E105", "duplicate initial task network ('init tasks')", d.span)
            else:
                network, lifted = _init_tasks(scope, d, set(scope.tasks) | set(scope.operators) |
                                              {m.name.name for m in decls if isinstance(m, ast.MethodNode) and m.name})
        elif isinstance(d, ast.OperatorNode):
            operators.append(_operator(scope, d))
        elif isinstance(d, ast.TaskNode):
            tasks.append(TaskDecl(d.name.name, scope.tasks.get(d.name.name, ()), d.span))
        elif isinstance(d, ast.MethodNode):
            if d.name is not None:
                name = d.name.name
            else:
                counters[d.task.name] = counters.get(d.task.name, 0) + 1
                name = f"{d.task.name}_{counters[d.task.name]}"
            if name in method_names:
                scope.report("E105", f"duplicate method '{name}'", d.name.span if d.name else d.span)
            method_names[name] = d.span
            methods.append(_method(scope, d, name))

    seen_objects: set[str] = set()
    objects = [o for o in objects if not (o.name in seen_objects or seen_objects.add(o.name))]
    lang = check_language(scope, decls, base_dir)
    diagnostics = sorted(scope.diagnostics, key=lambda x: (x.span.line, x.span.column, x.code))
    if any(x.severity == Severity.ERROR for x in diagnostics):
        return None, diagnostics
    domain = Domain(
        name=domain_name or Path(module.path).stem, types=types, objects=tuple(objects),
        predicates=_first_of_each_name(predicates),
        init=tuple(init), operators=tuple(operators), tasks=tuple(tasks) + ((lifted[0],) if lifted else ()),
        methods=tuple(methods) + ((lifted[1],) if lifted else ()),
        source=module.path, span=domain_span, network=network, top_task=lifted[0].name if lifted else None, **lang)
    return domain, diagnostics


def _first_of_each_name(predicates: list) -> tuple:
    """The first declaration of each predicate name, in declaration order (duplicates were reported)."""
    first: dict[str, object] = {}
    for p in predicates:
        first.setdefault(p.name, p)
    return tuple(first.values())
