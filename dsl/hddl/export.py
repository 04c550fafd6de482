"""The planning part of a Domain IR as HDDL (a domain file and a problem file), for other HTN planners.

`export_hddl(domain, strict=False) -> Exported`. Written: types with supertypes (a type with several listed
once under each), the objects schemas name as
``:constants`` (the rest as the problem's ``:objects``), predicates, tasks, methods (``:parameters`` with the
narrowed types, ``:precondition`` including the (in)equality constraints as ``(not (= …))`` — which HDDL
readers without ``:constraints`` accept too —, ``:subtasks`` with their labels, ``:ordering`` pair by pair), actions (preconditions with ``(not (= …))`` and ``forall`` / ``exists``, effects with ``forall``), and the
problem's ``:htn`` (the initial network; a lifted one, `Domain.top_task`, with its ``:parameters`` and
``:constraints``), ``:init``, and ``:goal`` when the network ends with an imported goal action
(`dsl.hddl.reader.GOAL_ACTION`).

Affordances (seed 000, Section V.D) have no HDDL construct; they are compiled into a static predicate
``affords_ACTION`` per restricted action — a precondition on the action's first argument, true in ``:init``
for exactly the objects whose type affords the action — which admits the same plans. Constructs without
planning meaning (lexicon, categories, recognition lexicon, automata, grammars, claims) are left out with
warning W963 naming each (error E959 with ``strict``). Names that differ only in case, which HDDL cannot tell
apart, are error E959.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

from dsl.core import Atom, Constraint, Domain, Operator, TaskNetwork
from dsl.core import Diagnostic, MgError, Span, error, warning

ROOT = "object"
AFFORDS = "affords_"
"""Prefix of the static predicates that carry affordances into HDDL."""


@dataclass(frozen=True)
class Exported:
    domain_text: str
    problem_text: str
    warnings: tuple[Diagnostic, ...] = ()


def _var(name: str, variables: set[str]) -> str:
    return f"?{name}" if name in variables else name


def _atom(a: Atom, variables: set[str]) -> str:
    inner = " ".join([a.predicate, *(_var(x, variables) for x in a.args)])
    return f"(not ({inner}))" if a.negated else f"({inner})"


def _constraint(c: Constraint, variables: set[str]) -> str:
    inner = f"(= {_var(c.left, variables)} {_var(c.right, variables)})"
    return f"(not {inner})" if c.negated else inner


def _condition(c, variables: set[str]) -> str:
    """A precondition conjunct as HDDL: a literal, ``(= …)`` / ``(not (= …))``, ``(forall|exists (…) (and …))``."""
    if isinstance(c, Atom):
        return _atom(c, variables)
    if isinstance(c, Constraint):
        return _constraint(c, variables)
    inner = variables | {p.name for p in c.params}
    return f"({c.quantifier} {_params(c.params)} {_and([_condition(x, inner) for x in c.conditions])})"


def _quantified_names(c, variables: set[str]) -> list[str]:
    """The names a quantified condition's literals and constraints use that are not variables (constants)."""
    inner = variables | {p.name for p in c.params}
    out: list[str] = []
    for x in c.conditions:
        if isinstance(x, Atom):
            out.extend(a for a in x.args if a not in inner)
        elif isinstance(x, Constraint):
            out.extend(a for a in (x.left, x.right) if a not in inner)
        else:
            out.extend(_quantified_names(x, inner))
    return out


def _and(parts: list[str]) -> str:
    return "()" if not parts else f"(and {' '.join(parts)})"


def _params(params) -> str:
    return "(" + " ".join(f"?{p.name} - {p.type}" for p in params) + ")"


def _call(name: str, args, variables: set[str]) -> str:
    return "(" + " ".join([name, *(_var(a, variables) for a in args)]) + ")"


def _check_case(domain: Domain) -> None:
    groups = {"type": [t.name for t in domain.types], "object": [o.name for o in domain.objects],
              "predicate": [p.name for p in domain.predicates],
              "task or action": [o.name for o in domain.operators] + [t.name for t in domain.tasks],
              "method": [m.name for m in domain.methods]}
    problems = []
    for kind, names in groups.items():
        seen: dict[str, str] = {}
        for n in names:
            other = seen.setdefault(n.lower(), n)
            if other != n:
                problems.append(error("E959", f"{kind} names {other} and {n} differ only in case, which HDDL "
                                              f"does not distinguish", Span.unknown(domain.source)))
    if problems:
        raise MgError(problems)


def _left_out(domain: Domain, strict: bool) -> list[Diagnostic]:
    found: list[tuple[str, Span]] = []
    if domain.lexicon:
        found.append(("the lexicon", domain.lexicon[0].span))
    if domain.categories:
        found.append(("categories", domain.span))
    if domain.recognition is not None and not domain.recognition.derived:
        found.append(("the recognition lexicon (recognize)", domain.recognition.span))
    for a in domain.automata:
        found.append((f"automaton {a.name}", a.span))
    for g in domain.grammars:
        found.append((f"grammar {g.name}", g.span))
    for c in domain.claims:
        found.append((f"claim 'check {c.subject} …'", c.span))
    make = error if strict else warning
    code = "E959" if strict else "W963"
    out = [make(code, f"{what} has no HDDL counterpart and is left out", span) for what, span in found]
    if strict and out:
        raise MgError(out)
    return out


def _goal_task(domain: Domain) -> tuple[str, Operator] | None:
    """The network's imported goal (`GOAL_ACTION`, last, without parameters or effects), written back as
    ``:goal``."""
    from dsl.hddl.reader import GOAL_ACTION

    n = domain.network
    op = domain.operator_map.get(GOAL_ACTION)
    if n is None or op is None or op.params or op.add or op.delete or op.forall:
        return None
    if domain.top_task is not None:       # a lifted network: the goal is its method's last subtask
        top = next((m for m in domain.methods if m.task == domain.top_task), None)
        subs = [sub.label for sub in top.subtasks if sub.task == GOAL_ACTION] if top is not None else []
        if len(subs) == 1 and {(sub.label, subs[0]) for sub in top.subtasks if sub.label != subs[0]} == \
                {p for p in top.order if p[1] == subs[0]} and not any(p[0] == subs[0] for p in top.order) and \
                not any(sub.task == GOAL_ACTION for m in domain.methods if m is not top for sub in m.subtasks):
            return subs[0], op
        return None
    labels = [l for l in n.labels if n.alpha[l].name == GOAL_ACTION]
    if len(labels) != 1 or any(s.task == GOAL_ACTION for m in domain.methods for s in m.subtasks):
        return None
    goal = labels[0]
    if {(l, goal) for l in n.labels if l != goal} != {p for p in n.order if p[1] == goal} or \
            any(p[0] == goal for p in n.order):
        return None
    return goal, op


def export_hddl(domain: Domain, strict: bool = False, network: TaskNetwork | None = None) -> Exported:
    """HDDL domain and problem text for `domain`; see the module docstring. The problem's ``:htn`` is `network`
    (``mgc export-hddl --task``) or else the domain's initial network (``init tasks``); without either it has
    none, with warning W964. The texts are read back with `dsl.hddl.import_hddl` before they are returned: a
    problem whose ``:htn`` does not read back as the network written is error E960 (a bug of the exporter)."""
    if network is not None:
        domain = replace(domain, network=network, top_task=None)    # a lifted `init tasks` is then one more task
    exported = _export(domain, strict)
    if domain.network is None:
        exported = replace(exported, warnings=(*exported.warnings, warning(
            "W964", "the problem has no :htn, so HTN planners have nothing to do: give the file `init tasks …` "
                    "or export with --task", Span.unknown(domain.source))))
    _read_back(domain, exported)
    return exported


def _written_network(domain: Domain, goal: str | None) -> tuple[frozenset, frozenset] | None:
    """The initial network as the problem's ``:htn`` lists it: (label, task, args) triples and orderings, the
    goal task left out (it is the ``:goal``); the lifted network's method subtasks when there is one."""
    top = next((m for m in domain.methods if m.task == domain.top_task), None) if domain.top_task else None
    if top is not None:
        tasks = {(s.label, s.task, tuple(s.args)) for s in top.subtasks if s.label != goal}
        order = {p for p in top.order if goal not in p}
    elif domain.network is not None:
        n = domain.network
        tasks = {(l, n.alpha[l].name, tuple(n.alpha[l].args)) for l in n.labels if l != goal}
        order = {p for p in n.order if goal not in p}
    else:
        return None
    return frozenset(tasks), frozenset(order)


def _read_back(domain: Domain, exported: Exported) -> None:
    """E960 unless the exported texts read back (`import_hddl`) with the network that was written."""
    from dsl.hddl.reader import import_hddl

    goal = _goal_task(domain)
    try:
        back = import_hddl(exported.domain_text, exported.problem_text, f"<export of {domain.source}>",
                           f"<export of {domain.source}: problem>")
    except MgError as exc:
        first = exc.diagnostics[0] if exc.diagnostics else None
        raise MgError(error("E960", f"the exported HDDL does not read back ({first}; a bug of the exporter, "
                                    f"please report it)", Span.unknown(domain.source))) from None
    back_goal = _goal_task(back.domain)
    written, read = _written_network(domain, goal and goal[0]), _written_network(back.domain, back_goal and back_goal[0])
    if written is not None and read is not None:
        rename = back.mg
        written = (frozenset((l, rename(t), tuple(rename(a) for a in args)) for l, t, args in written[0]), written[1])
    if written != read or (goal is None) != (back_goal is None):
        raise MgError(error("E960", "the exported problem's :htn does not read back as the network written (a bug "
                                    "of the exporter, please report it)", Span.unknown(domain.source)))


def _export(domain: Domain, strict: bool) -> Exported:
    _check_case(domain)
    goal = _goal_task(domain)
    warnings = _left_out(domain, strict)
    restricted: dict[str, list[str]] = {}
    for aff in domain.affordances:
        for action in aff.actions:
            restricted.setdefault(action, []).append(aff.type)
    constants: set[str] = set()
    objects = {o.name for o in domain.objects}

    def note_constants(args, variables: set[str]) -> None:
        constants.update(a for a in args if a not in variables and a in objects)

    requirements = [":negative-preconditions", ":hierarchy", ":typing", ":method-preconditions"]
    if any(m.constraints for m in domain.methods) or any(o.constraints for o in domain.operators):
        requirements.append(":equality")
    if any(o.forall for o in domain.operators):
        requirements.append(":conditional-effects")       # PDDL's requirement that covers forall effects
    quantifiers = {q.quantifier for x in (*domain.operators, *domain.methods) for q in x.quantified}
    if "forall" in quantifiers:
        requirements.append(":universal-preconditions")
    if "exists" in quantifiers:
        requirements.append(":existential-preconditions")
    top = next((m for m in domain.methods if m.task == domain.top_task), None) if domain.top_task else None
    lines = [f"(define (domain {domain.name})", f"  (:requirements {' '.join(requirements)})"]
    types = [t for t in domain.types if t.name != ROOT]
    if types:
        lines.append("  (:types " + " ".join(f"{t.name} - {p}" for t in types for p in (t.parents or (ROOT,)))
                     + ")")
    body: list[str] = []
    for t in domain.tasks:
        if top is not None and t.name == top.task:
            continue
        body.append(f"  (:task {t.name} :parameters {_params(t.params)})")
    for m in domain.methods:
        variables = {p.name for p in m.params}
        if m is top:
            for sub in m.subtasks:
                note_constants(sub.args, variables)
            continue
        # constraints as equalities in the precondition (what :constraints means; more readers accept it)
        pre = [_atom(a, variables) for a in m.pre] + [_constraint(c, variables) for c in m.constraints] + \
            [_condition(q, variables) for q in m.quantified]
        for q in m.quantified:
            note_constants(_quantified_names(q, variables), set())
        for a in m.pre:
            note_constants(a.args, variables)
        note_constants(m.task_args, variables)
        for c in m.constraints:
            note_constants((c.left, c.right), variables)
        text = [f"  (:method {m.name}", f"    :parameters {_params(m.params)}",
                f"    :task {_call(m.task, m.task_args, variables)}"]
        if pre:
            text.append(f"    :precondition {_and(pre)}")
        subs = []
        for s in m.subtasks:
            note_constants(s.args, variables)
            subs.append(f"({s.label} {_call(s.task, s.args, variables)})")
        text.append(f"    :subtasks {_and(subs)}")
        if m.order:
            text.append("    :ordering " + _and([f"(< {a} {b})" for a, b in m.order]))
        body.append("\n".join(text) + ")")
    for op in domain.operators:
        if goal is not None and op is goal[1]:
            continue
        variables = {p.name for p in op.params}
        pre = [_atom(a, variables) for a in op.pre] + [_constraint(c, variables) for c in op.constraints] + \
            [_condition(q, variables) for q in op.quantified]
        for q in op.quantified:
            note_constants(_quantified_names(q, variables), set())
        for a in (*op.pre, *op.add, *op.delete):
            note_constants(a.args, variables)
        for c in op.constraints:
            note_constants((c.left, c.right), variables)
        if op.name in restricted and op.params:
            pre.append(f"({AFFORDS}{op.name} ?{op.params[0].name})")
        effects = [_atom(a, variables) for a in op.add] + \
            [_atom(Atom(a.predicate, a.args, True), variables) for a in op.delete]
        for e in op.forall:
            inner = variables | {p.name for p in e.params}
            note_constants(e.atom.args, inner)
            literal = _atom(Atom(e.atom.predicate, e.atom.args, e.delete), inner)
            effects.append(f"(forall {_params(e.params)} {literal})")
        text = [f"  (:action {op.name}", f"    :parameters {_params(op.params)}"]
        if pre:
            text.append(f"    :precondition {_and(pre)}")
        text.append(f"    :effect {_and(effects)})")
        body.append("\n".join(text))
    const_decls = [o for o in domain.objects if o.name in constants]
    if const_decls:
        lines.append("  (:constants " + " ".join(f"{o.name} - {o.type}" for o in const_decls) + ")")
    preds = [f"({p.name}{''.join(f' ?{q.name} - {q.type}' for q in p.params)})" for p in domain.predicates]
    preds += [f"({AFFORDS}{a} ?o - {ROOT})" for a in restricted
              if a in domain.operator_map and domain.operator_map[a].params]
    lines.append("  (:predicates " + "\n               ".join(preds) + ")" if preds else "  (:predicates)")
    lines.extend(body)
    lines.append(")")

    problem = [f"(define (problem {domain.name}_problem)", f"  (:domain {domain.name})"]
    rest = [o for o in domain.objects if o.name not in constants]
    if rest:
        problem.append("  (:objects " + " ".join(f"{o.name} - {o.type}" for o in rest) + ")")
    n = domain.network
    if top is not None:
        variables = {p.name for p in top.params}
        subs = [f"({sub.label} {_call(sub.task, sub.args, variables)})" for sub in top.subtasks
                if goal is None or sub.label != goal[0]]
        order = sorted(p for p in top.order if goal is None or goal[0] not in p)
        htn = [f"  (:htn :parameters {_params(top.params)}", f"    :subtasks {_and(subs)}"]
        if order:
            htn.append("    :ordering " + _and([f"(< {a} {b})" for a, b in order]))
        if top.constraints:
            htn.append("    :constraints " + _and([_constraint(c, variables) for c in top.constraints]))
        problem.append("\n".join(htn) + ")")
    elif n is not None:
        labels = [l for l in n.labels if goal is None or l != goal[0]]
        order = sorted(p for p in n.order if goal is None or goal[0] not in p)
        subs = [f"({l} {_call(n.alpha[l].name, n.alpha[l].args, set())})" for l in labels]
        htn = ["  (:htn :parameters ()", f"    :subtasks {_and(subs)}"]
        if order:
            htn.append("    :ordering " + _and([f"(< {a} {b})" for a, b in order]))
        problem.append("\n".join(htn) + ")")
    facts = [_atom(a, set()) for a in domain.init]
    for action, types_ in restricted.items():
        op = domain.operator_map.get(action)
        if op is None or not op.params:
            continue
        for o in domain.objects:
            if any(domain.is_subtype(o.type, t) for t in types_):
                facts.append(f"({AFFORDS}{action} {o.name})")
    problem.append("  (:init " + "\n         ".join(facts) + ")" if facts else "  (:init)")
    if goal is not None:
        problem.append(f"  (:goal {_and([_atom(a, set()) for a in goal[1].pre] + [_constraint(c, set()) for c in goal[1].constraints] + [_condition(q, set()) for q in goal[1].quantified])})")
    problem.append(")")
    return Exported("\n".join(lines) + "\n", "\n".join(problem) + "\n", tuple(warnings))
