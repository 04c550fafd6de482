"""Properties of the HTN domain (seed 000, Definitions 1–7): static checks of the methods and, through the
planner (`dsl.htn.enumerate_plans`), decomposability from ``init``, planner/recognizer agreement and the
dynamic-logic claims of Section V.C.

Static (no search): every compound task has a method (``methods``), the orderings of every method are
acyclic (``acyclic``), parameters are typed consistently (``typed``: arities, declared names, and every
argument's type compatible with the parameter it fills — two types are compatible when one is a subtype of
the other, since only then can one object have both).

Bounded (by `VerifyOptions.plan_length` actions and `max_plans` plans): ``decomposable`` — some ground
instance of the task has a plan from ``init``, or, for a task that methods use as a subtask, decomposes inside a
plan of a task that uses it (``grasp`` needs ``GO_TO`` and ``SEARCH`` first, inside ``pick_up``); ``recognized`` — the recognizer explains every plan of the task
as one complete goal; ``[t] φ`` — every plan of t ends in a state satisfying φ; ``<t> φ`` — some plan does. A
bound that cuts the enumeration short makes the claim an error (undecided), never a pass.
"""
from __future__ import annotations

import itertools
from typing import Iterable, Iterator

import networkx as nx

from dsl.core import LimitExceeded, MgError, Span
from dsl.core import Atom, BinOp, Call, Claim, Domain, Expr, Method, Name, Param, UnOp
from dsl.core import TaskInstance

from verify.context import Context, error_result, result
from verify.result import Artefact, Result, Rule, Status

RULES = (
    Rule("htn.methods", "every compound task has at least one method", "check TASK methods"),
    Rule("htn.acyclic", "the ordering constraints of every method are acyclic", "check TASK acyclic"),
    Rule("htn.typed", "arities and argument types are consistent across tasks, methods, operators and "
                      "predicates", "check TASK typed"),
    Rule("htn.decomposable", "some ground instance of the task has a plan from init within the bound, or — for "
                             "a subtask — decomposes inside a plan of a task that uses it", "check TASK decomposable"),
    Rule("htn.recognized", "the plan recognizer explains every plan of the task (within the bound) as one "
                           "complete goal", "check TASK recognized"),
    Rule("htn.box", "every plan of the program (within the bound) ends in a state satisfying φ", "check [t] φ"),
    Rule("htn.diamond", "some plan of the program (within the bound) ends in a state satisfying φ",
         "check <t> φ"),
)

_TASK_PROPERTIES = ("methods", "acyclic", "typed", "decomposable", "recognized")


# ----------------------------------------------------------------------------------------------- static checks


def missing_methods(domain: Domain, tasks: Iterable[str] | None = None) -> list[tuple[str, Span]]:
    """Compound tasks without a method, and methods of undeclared tasks."""
    names = set(tasks) if tasks is not None else None
    out = [(f"task {t.name} has no method", t.span) for t in domain.tasks
           if t.name not in domain.methods_by_task and (names is None or t.name in names)]
    out += [(f"method {m.name} decomposes {m.task}, which is not a declared task", m.span) for m in domain.methods
            if m.task not in domain.task_map and (names is None or m.task in names)]
    return out


def ordering_cycles(domain: Domain, tasks: Iterable[str] | None = None) -> list[tuple[str, Span, tuple[str, ...]]]:
    """Methods whose order names unknown subtask labels or has a cycle (with the cycle's labels)."""
    names = set(tasks) if tasks is not None else None
    out = []
    for m in domain.methods:
        if names is not None and m.task not in names:
            continue
        labels = {s.label for s in m.subtasks}
        unknown = sorted({x for pair in m.order for x in pair} - labels)
        if unknown:
            out.append((f"method {m.name} orders unknown subtask(s) {', '.join(unknown)}", m.span, ()))
            continue
        g = nx.DiGraph(list(m.order))
        try:
            cycle = nx.find_cycle(g)
        except nx.NetworkXNoCycle:
            continue
        labels_in = tuple(a for a, _ in cycle) + (cycle[0][0],)
        out.append((f"method {m.name} has a cyclic order {' < '.join(labels_in)}", m.span, labels_in))
    return out


def _compatible(domain: Domain, a: str, b: str) -> bool:
    return domain.is_subtype(a, b) or domain.is_subtype(b, a)


def _arg_type(domain: Domain, arg: str, var_types: dict[str, str]) -> str | None:
    if arg in var_types:
        return var_types[arg]
    obj = domain.object_map.get(arg)
    return obj.type if obj else None


def _check_args(domain: Domain, what: str, params: tuple[Param, ...], args: tuple[str, ...],
                var_types: dict[str, str], span: Span) -> list[tuple[str, Span]]:
    if len(params) != len(args):
        return [(f"{what}: {len(args)} argument(s) for {len(params)} parameter(s)", span)]
    out = []
    for p, a in zip(params, args):
        t = _arg_type(domain, a, var_types)
        if t is None:
            out.append((f"{what}: {a} is neither a parameter nor an object", span))
        elif p.type and not _compatible(domain, t, p.type):
            out.append((f"{what}: {a} is a {t}, but {p.name} must be a {p.type}", span))
    return out


def _check_atoms(domain: Domain, where: str, atoms: Iterable[Atom], var_types: dict[str, str],
                 span: Span) -> list[tuple[str, Span]]:
    out = []
    for atom in atoms:
        decl = domain.predicate_map.get(atom.predicate)
        if decl is None:
            out.append((f"{where}: predicate {atom.predicate} is not declared", atom.span if atom.span.line > 1
                        or atom.span.column > 1 else span))
            continue
        out += _check_args(domain, f"{where}: {atom}", decl.params, atom.args, var_types, span)
    return out


def typing_problems(domain: Domain, tasks: Iterable[str] | None = None) -> list[tuple[str, Span]]:
    """Every arity or type inconsistency among methods (and, for the whole domain, operators and init)."""
    names = set(tasks) if tasks is not None else None
    out: list[tuple[str, Span]] = []
    for m in domain.methods:
        if names is not None and m.task not in names:
            continue
        out += _method_typing(domain, m)
    for t in domain.tasks:
        if names is not None and t.name not in names:
            continue
        for p in t.params:
            if p.type and p.type not in domain.type_map:
                out.append((f"task {t.name}: parameter {p.name} has undeclared type {p.type}", t.span))
    if names is None:
        for pred in domain.predicates:
            for p in pred.params:
                if p.type and p.type not in domain.type_map:
                    out.append((f"predicate {pred.name}: parameter {p.name} has undeclared type {p.type}",
                                pred.span))
        for op in domain.operators:
            var_types = {p.name: p.type for p in op.params}
            for p in op.params:
                if p.type and p.type not in domain.type_map:
                    out.append((f"operator {op.name}: parameter {p.name} has undeclared type {p.type}", op.span))
            out += _check_atoms(domain, f"operator {op.name}", op.pre + op.add + op.delete, var_types, op.span)
        out += _check_atoms(domain, "init", domain.init, {}, domain.span)
    return out


def _method_typing(domain: Domain, m: Method) -> list[tuple[str, Span]]:
    out: list[tuple[str, Span]] = []
    var_types = {p.name: p.type for p in m.params}
    for p in m.params:
        if p.type and p.type not in domain.type_map:
            out.append((f"method {m.name}: variable {p.name} has undeclared type {p.type}", m.span))
    task = domain.task_map.get(m.task)
    if task is not None:
        out += _check_args(domain, f"method {m.name} head {m.task}({', '.join(m.task_args)})", task.params,
                           m.task_args, var_types, m.span)
    out += _check_atoms(domain, f"method {m.name} precondition", m.pre, var_types, m.span)
    for s in m.subtasks:
        callee = domain.operator_map.get(s.task) or domain.task_map.get(s.task)
        if callee is None:
            out.append((f"method {m.name}: subtask {s.label} calls {s.task}, neither a task nor an operator",
                        s.span if s.span.line > 1 else m.span))
            continue
        out += _check_args(domain, f"method {m.name}: subtask {s.label}: {s.task}({', '.join(s.args)})",
                           callee.params, s.args, var_types, m.span)
    return out


def abstract_decomposable(domain: Domain) -> frozenset[str]:
    """Compound tasks with some method whose subtasks are all operators or (recursively) such tasks, ignoring
    preconditions: a task outside this set can never be decomposed, from any state."""
    ok: set[str] = set()
    changed = True
    while changed:
        changed = False
        for m in domain.methods:
            if m.task in ok or m.task not in domain.task_map:
                continue
            if all(s.task in domain.operator_map or s.task in ok for s in m.subtasks):
                ok.add(m.task)
                changed = True
    return frozenset(ok)


# ----------------------------------------------------------------------------------------------- the planner


def _plans(ctx: Context, tasks: list[TaskInstance]) -> Iterator:
    """Every plan (up to ``max_plans + 1``) of the task sequence with at most ``plan_length`` actions."""
    from dsl.htn import enumerate_plans, task_network  # the planner is loaded by the claims that search

    network = task_network(ctx.domain, tasks, ordered=True)
    yield from enumerate_plans(ctx.domain, network, ctx.options.max_plans + 1, max_length=ctx.options.plan_length)


def final_state(domain: Domain, actions) -> object:
    """Replay the plan's actions from ``init`` (STRIPS semantics) and return the last state."""
    from dsl.htn import State, apply_action

    state = State.from_atoms((a.predicate, a.args) for a in domain.init)
    for act in actions:
        state = apply_action(state, domain.operator_map[act.name], act.args)
    return state


def plan_trace(domain: Domain, actions) -> list[dict]:
    """The plan replayed from ``init``: each action with the facts it adds and deletes (the states a
    counterexample goes through, for the reports)."""
    from dsl.htn import State, apply_action

    state = State.from_atoms((a.predicate, a.args) for a in domain.init)
    out = []
    for act in actions:
        after = apply_action(state, domain.operator_map[act.name], act.args)
        before_facts, after_facts = set(state.to_json()), set(after.to_json())
        out.append({"action": str(act), "add": sorted(after_facts - before_facts),
                    "del": sorted(before_facts - after_facts)})
        state = after
    return out


def check_formula(domain: Domain, formula: Expr) -> None:
    """MgError (E901) when the formula names a predicate the domain does not declare, or uses a wrong arity:
    such a formula would be silently false in every state."""
    if isinstance(formula, Call):
        decl = domain.predicate_map.get(formula.name)
        if decl is None:
            raise MgError(f"formula: {formula.name} is not a declared predicate", formula.span, code="E901")
        if len(decl.params) != len(formula.args):
            raise MgError(f"formula: {formula.name} takes {len(decl.params)} argument(s)", formula.span,
                          code="E901")
    elif isinstance(formula, Name) and formula.name not in ("true", "false"):
        if formula.name not in domain.predicate_map:
            raise MgError(f"formula: {formula.name} is not a declared predicate", formula.span, code="E901")
    elif isinstance(formula, UnOp):
        check_formula(domain, formula.operand)
    elif isinstance(formula, BinOp):
        check_formula(domain, formula.left)
        check_formula(domain, formula.right)


def holds(formula: Expr, state) -> bool:
    """Truth of a formula (predicates over objects with ``and``, ``or``, ``not``) in a STRIPS state."""
    if isinstance(formula, Call):
        args = []
        for a in formula.args:
            if not isinstance(a, Name):
                raise MgError("formula: predicate arguments must be object names", formula.span, code="E901")
            args.append(a.name)
        return state.holds(formula.name, tuple(args))
    if isinstance(formula, Name):
        if formula.name in ("true", "false"):
            return formula.name == "true"
        return state.holds(formula.name, ())
    if isinstance(formula, UnOp) and formula.op == "not":
        return not holds(formula.operand, state)
    if isinstance(formula, BinOp) and formula.op in ("and", "or"):
        left = holds(formula.left, state)
        if formula.op == "and":
            return left and holds(formula.right, state)
        return left or holds(formula.right, state)
    raise MgError("formula: only predicates, `and`, `or` and `not` are allowed in dynamic-logic claims",
                  getattr(formula, "span", None), code="E901")


def _program(text: str) -> list[TaskInstance]:
    from dsl.htn import parse_task

    return [parse_task(part.strip(), where="check") for part in text.split(";") if part.strip()]


def _instances(domain: Domain, task: str, limit: int) -> list[TaskInstance]:
    decl = domain.task_map.get(task) or domain.operator_map.get(task)
    pools = [domain.objects_of_type(p.type) for p in decl.params]
    return [TaskInstance(task, args) for args in itertools.islice(itertools.product(*pools), limit)]


def _show_plan(actions) -> tuple[str, ...]:
    return tuple(str(a) for a in actions)


# ----------------------------------------------------------------------------------------------- properties


def _static(prop: str, ctx: Context, subject: str, tasks: list[str] | None, claim: Claim | None,
            span: Span) -> list[Result]:
    d = ctx.domain
    rule = f"htn.{prop}"
    scope = f"task {subject}" if tasks is not None else f"domain {d.name}"
    if prop == "methods":
        problems = [(m, s, ()) for m, s in missing_methods(d, tasks)]
        ok_text = (f"task {subject} has a method" if tasks is not None
                   else f"every compound task of domain {d.name} has a method")
    elif prop == "acyclic":
        problems = ordering_cycles(d, tasks)
        ok_text = f"the orderings of the methods of {scope} are acyclic"
    else:
        problems = [(m, s, ()) for m, s in typing_problems(d, tasks)]
        ok_text = f"{scope} is typed consistently"
    if not problems:
        return [result(rule, subject, True, ok_text, span, claim)]
    if claim is not None:  # one result per claim, every problem in its message
        text = "; ".join(m for m, _, _ in problems)
        return [result(rule, subject, False, text, span, claim, problems[0][2] or None)]
    return [result(rule, subject, False, m, s, None, cex or None) for m, s, cex in problems]


def _decomposable(ctx: Context, task: str, claim: Claim | None, span: Span) -> Result:
    d = ctx.domain
    rule = "htn.decomposable"
    if task not in abstract_decomposable(d):
        return result(rule, task, False, f"task {task} cannot be decomposed into primitive actions by any "
                                         "method (whatever the state)", span, claim)
    from dsl.htn import enumerate_plans, task_network

    instances = _instances(d, task, ctx.options.max_instances)
    undecided = 0
    for inst in instances:
        network = task_network(d, [inst], ordered=True)
        try:
            for plan in enumerate_plans(d, network, 1, max_length=ctx.options.plan_length):
                return result(rule, task, True, f"{inst} decomposes from init into {len(plan.actions)} "
                                                f"action(s): {', '.join(_show_plan(plan.actions))}", span, claim,
                              instance=str(inst), plan=list(_show_plan(plan.actions)))
        except LimitExceeded:
            undecided += 1
    inside = _decomposed_inside(ctx, task, span, claim)
    if inside is not None and inside.status is Status.PASS:
        return inside
    if undecided or inside is not None:
        return error_result(rule, task, f"no plan found for {task}; the search limit cut "
                                        f"{undecided or 'the plans of the tasks that use it'} of "
                                        f"{len(instances)} instance(s) short (raise --plan-length or the "
                                        "planner's --max-nodes)", span, claim)
    users = sorted(_users(d).get(task, ()))
    where = f", nor inside a plan of {', '.join(users)}, which use it" if users else ""
    return result(rule, task, False, f"no instance of {task} ({len(instances)} tried) has a plan of at most "
                                     f"{ctx.options.plan_length} actions from init{where}", span, claim)


def _users(domain: Domain) -> dict[str, set[str]]:
    """Task → the compound tasks whose methods have it as a subtask."""
    out: dict[str, set[str]] = {}
    for m in domain.methods:
        for s in m.subtasks:
            if s.task != m.task:
                out.setdefault(s.task, set()).add(m.task)
    return out


def _decomposed_node(plan, task: str):
    """The first compound node of `plan`'s tree that decomposes `task`, or None."""
    todo = list(reversed(plan.tree))
    while todo:
        node = todo.pop()
        if node.method is not None:
            if node.task.name == task:
                return node
            todo.extend(reversed(node.children))
    return None


def _decomposed_inside(ctx: Context, task: str, span: Span, claim: Claim | None) -> Result | None:
    """A subtask need not be plannable from init alone: SEARCH and GO_TO come before grasp in pick_up. Pass when
    some plan of a task that uses `task` (nearest users first, at most ``max_plans`` plans in all) decomposes
    it; an error result when a limit cut that search short; None when no such plan exists."""
    d = ctx.domain
    from dsl.htn import enumerate_plans, task_network

    users = _users(d)
    seen, level, budget, cut = {task}, sorted(users.get(task, ())), ctx.options.max_plans, False
    while level and budget > 0:
        for parent in level:
            for inst in _instances(d, parent, ctx.options.max_instances):
                try:
                    for plan in enumerate_plans(d, task_network(d, [inst], ordered=True), budget,
                                                max_length=ctx.options.plan_length):
                        budget -= 1
                        node = _decomposed_node(plan, task)
                        if node is not None:
                            return result("htn.decomposable", task, True,
                                          f"{node.task} decomposes inside the plan of {inst} "
                                          f"({', '.join(_show_plan(plan.actions))}); from init alone it has no "
                                          "plan", span, claim, instance=str(node.task), inside=str(inst),
                                          plan=list(_show_plan(plan.actions)))
                        if budget <= 0:
                            break
                except LimitExceeded:
                    cut = True
                if budget <= 0:
                    break
        seen.update(level)
        level = sorted({u for t in level for u in users.get(t, ())} - seen)
    if cut or budget <= 0:
        return error_result("htn.decomposable", task, "the search was cut short", span, claim)
    return None


def _recognized(ctx: Context, task: str, claim: Claim | None, span: Span) -> Result:
    rule = "htn.recognized"
    from dsl.recognize import Recognizer  # loaded only when a task's plans are recognized

    recognizer = Recognizer(ctx.domain)
    checked = 0
    for inst in _instances(ctx.domain, task, ctx.options.max_instances):
        for plan in _plans(ctx, [inst]):
            checked += 1
            if checked > ctx.options.max_plans:
                return error_result(rule, task, f"more than {ctx.options.max_plans} plans: raise --max-plans",
                                    span, claim)
            state = recognizer.initial()
            for i, act in enumerate(plan.actions):
                state = recognizer.observe(state, recognizer.parse(str(act), i))
            if not recognizer.complete_as(state):
                return result(rule, task, False, f"the recognizer does not explain the plan of {inst} as one "
                                                 "complete goal", span, claim, _show_plan(plan.actions),
                              trace=plan_trace(ctx.domain, plan.actions))
    if not checked:
        return result(rule, task, True, f"{task} has no plan of at most {ctx.options.plan_length} actions "
                                        "(nothing to disagree on)", span, claim)
    return result(rule, task, True, f"the recognizer explains all {checked} plan(s) of {task} as one complete "
                                    "goal", span, claim)


def _modal(claim: Claim, ctx: Context) -> Result:
    rule = f"htn.{claim.property}"
    box = claim.property == "box"
    program = claim.subject
    shown = f"[{program}] {claim.argument}" if box else f"<{program}> {claim.argument}"
    from dsl.frontend import parse_expr

    formula = parse_expr(claim.argument or "", claim.span.file)
    check_formula(ctx.domain, formula)
    tasks = _program(program)
    n = 0
    try:
        for plan in _plans(ctx, tasks):
            n += 1
            if n > ctx.options.max_plans:
                return error_result(rule, program, f"{shown}: more than {ctx.options.max_plans} plans of at most "
                                                   f"{ctx.options.plan_length} actions; raise --max-plans",
                                    claim.span, claim)
            state = final_state(ctx.domain, plan.actions)
            ok = holds(formula, state)
            if box and not ok:
                return result(rule, program, False, f"{shown} fails: this plan ends where {claim.argument} is "
                                                    "false", claim.span, claim, _show_plan(plan.actions),
                              final_state=state.to_json(), trace=plan_trace(ctx.domain, plan.actions))
            if not box and ok:
                return result(rule, program, True, f"{shown} holds: a plan of {len(plan.actions)} action(s) "
                                                   f"reaches it", claim.span, claim, None,
                              plan=list(_show_plan(plan.actions)))
    except LimitExceeded as exc:
        return error_result(rule, program, exc, claim.span, claim)
    bound = f"of at most {ctx.options.plan_length} actions"
    if box:
        text = (f"{shown} holds for all {n} plan(s) {bound}" if n else
                f"{shown} holds vacuously: {program} has no plan {bound}")
        return result(rule, program, True, text, claim.span, claim, plans=n)
    return result(rule, program, False, f"{shown} fails: none of the {n} plan(s) {bound} ends where "
                                        f"{claim.argument} holds", claim.span, claim, plans=n)


def evaluate(claim: Claim, ctx: Context) -> Result | None:
    d = ctx.domain
    if claim.property in ("box", "diamond"):
        try:
            return _modal(claim, ctx)
        except MgError as exc:
            return error_result(f"htn.{claim.property}", claim.subject, exc, claim.span, claim)
    is_task = claim.subject in d.task_map
    if not is_task and claim.subject != d.name:
        return None
    prop = claim.property
    tasks = [claim.subject] if is_task else None
    try:
        if prop in ("methods", "acyclic", "typed"):
            return _static(prop, ctx, claim.subject, tasks, claim, claim.span)[0]
        if prop in ("decomposable", "recognized"):
            names = tasks or [t.name for t in d.tasks]
            check = _decomposable if prop == "decomposable" else _recognized
            results = [check(ctx, t, claim, claim.span) for t in names]
            worst = next((r for s in (Status.FAIL, Status.ERROR, Status.SKIPPED) for r in results
                          if r.status is s), None)
            if worst is not None or len(results) == 1:
                return worst or results[0]
            return result(f"htn.{prop}", claim.subject, True, f"all {len(results)} tasks: {prop}", claim.span,
                          claim)
    except MgError as exc:
        return error_result(f"htn.{prop}", claim.subject, exc, claim.span, claim)
    return error_result(f"htn.{prop}", claim.subject, f"unknown property {prop!r} of task {claim.subject} "
                                                      f"(known: {', '.join(_TASK_PROPERTIES)})", claim.span, claim)


def builtins(ctx: Context) -> Iterable[Result]:
    d = ctx.domain
    if not d.tasks and not d.methods:
        return
    where = d.span if d.span.file != "<unknown>" else Span(d.source, 1, 1, 1, 1)
    for prop in ("methods", "acyclic", "typed"):
        yield from _static(prop, ctx, d.name, None, None, where)
    for t in d.tasks:
        for prop, check in (("decomposable", _decomposable), ("recognized", _recognized)):
            try:
                yield check(ctx, t.name, None, t.span)
            except MgError as exc:
                yield error_result(f"htn.{prop}", t.name, exc, t.span, None)


def artefacts(ctx: Context) -> Iterable[Artefact]:
    d = ctx.domain
    if not d.tasks:
        return
    yield Artefact("htn", d.name, {
        "tasks": [{"task": t.name, "params": [f"{p.name}: {p.type}" for p in t.params],
                   "methods": [m.name for m in d.methods_by_task.get(t.name, ())]} for t in d.tasks],
        "operators": [o.name for o in d.operators],
        "objects": [f"{o.name}: {o.type}" for o in d.objects],
    })
