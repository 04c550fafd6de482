"""The STRIPS/HTN part of a Domain IR as `.mg` source (what `mgc import-hddl` writes).

`write_mg(domain)` covers types (several supertypes too), objects, predicates, init, operators (with
constraints, quantified preconditions and forall effects), tasks, methods (narrowed variables, constraints,
quantified preconditions, labelled subtasks, order) and the initial task network (``init tasks``, lifted
with ``vars`` when `Domain.top_task` is set); `dsl.load` of the text gives back an equal domain (spans aside).
"""
from __future__ import annotations

from dsl.core import Atom, Domain, Method, Operator, Param, Quantified

ROOT = "object"


def _atom(a: Atom) -> str:
    text = f"{a.predicate}({', '.join(a.args)})" if a.args else a.predicate
    return f"not {text}" if a.negated else text


def _params(params: tuple[Param, ...]) -> str:
    return "(" + ", ".join(f"{p.name}: {p.type}" for p in params) + ")"


def _call(name: str, args: tuple[str, ...]) -> str:
    return f"{name}({', '.join(args)})" if args else name


def _type(t) -> str:
    parents = [p for p in t.parents if p != ROOT] if t.more_parents else ([t.parent] if t.parent and t.parent != ROOT else [])
    if not parents:
        return t.name
    return f"{t.name} < {parents[0]}" if len(parents) == 1 else f"{t.name} < ({', '.join(parents)})"


def _chains(order: tuple[tuple[str, str], ...] | frozenset) -> str:
    return ", ".join(f"{a} < {b}" for a, b in sorted(order) if True)


def _condition(c) -> str:
    """A precondition conjunct in `.mg` syntax: a literal, ``x != y``, ``forall (x: t) (…)``."""
    if isinstance(c, Atom):
        return _atom(c)
    if isinstance(c, Quantified):
        return f"{c.quantifier} {_params(c.params)} ({', '.join(_condition(x) for x in c.conditions)})"
    return str(c)


def _operator(op: Operator) -> str:
    lines = [f"operator {op.name}{_params(op.params)}"]
    pre = [_atom(a) for a in op.pre] + [str(c) for c in op.constraints] + [_condition(q) for q in op.quantified]
    if pre:
        lines.append("  pre " + ", ".join(pre))
    if op.add:
        lines.append("  add " + ", ".join(_atom(a) for a in op.add))
    if op.delete:
        lines.append("  del " + ", ".join(_atom(a) for a in op.delete))
    for e in op.forall:
        lines.append(f"  {'del' if e.delete else 'add'} forall {_params(e.params)} {_atom(e.atom)}")
    return "\n".join(lines)


def _method(domain: Domain, m: Method) -> str:
    task = domain.task_map.get(m.task)
    head_types = {v: p.type for v, p in zip(m.task_args, task.params)} if task else {}
    extra = [p for p in m.params if p.name not in head_types or head_types[p.name] != p.type]
    text = f"method {m.name} = {_call(m.task, m.task_args)}"
    if extra:
        text += " vars " + ", ".join(f"{p.name}: {p.type}" for p in extra)
    pre = [_atom(a) for a in m.pre] + [str(c) for c in m.constraints] + [_condition(q) for q in m.quantified]
    if pre:
        text += "\n  pre " + ", ".join(pre)
    text += "\n  :"
    if m.subtasks:
        text += " " + ", ".join(f"{s.label}: {_call(s.task, s.args)}" for s in m.subtasks)
    if m.order:
        text += "\n  order " + _chains(m.order)
    return text


def write_mg(domain: Domain, header: str = "") -> str:
    """`.mg` source for the domain's STRIPS/HTN declarations (and its initial network)."""
    out: list[str] = []
    if header:
        out.extend(f"# {line}" if line else "#" for line in header.splitlines())
    out.append(f"domain {domain.name}")
    types = [t for t in domain.types if t.name != ROOT]
    if types:
        out.append("types " + ", ".join(_type(t) for t in types))
    if domain.objects:
        groups: dict[str, list[str]] = {}
        for o in domain.objects:
            groups.setdefault(o.type, []).append(o.name)
        out.append("objects " + "; ".join(f"{', '.join(names)}: {t}" for t, names in groups.items()))
    if domain.predicates:
        out.append("predicates " + ", ".join(
            _call(p.name, tuple(f"{q.name}: {q.type}" for q in p.params)) for p in domain.predicates))
    if domain.init:
        out.append("init " + ", ".join(_atom(a) for a in domain.init))
    out.append("")
    for op in domain.operators:
        out.append(_operator(op))
    top = domain.top_task
    top_method = next((m for m in domain.methods if m.task == top), None) if top else None
    tasks = [t for t in domain.tasks if top_method is None or t.name != top]
    if tasks:
        out.append("")
    for t in tasks:
        out.append(f"task {t.name}{_params(t.params) if t.params else ''}")
    for m in domain.methods:
        if m is top_method:
            continue
        out.append("")
        out.append(_method(domain, m))
    if top_method is not None:             # a lifted initial network: its variables, constraints and tasks
        out.append("")
        text = "init tasks vars " + ", ".join(f"{p.name}: {p.type}" for p in top_method.params)
        if top_method.constraints:
            text += " pre " + ", ".join(str(c) for c in top_method.constraints)
        text += " :"
        if top_method.subtasks:
            text += " " + ", ".join(f"{s.label}: {_call(s.task, s.args)}" for s in top_method.subtasks)
        if top_method.order:
            text += "\n  order " + _chains(top_method.order)
        out.append(text)
    elif domain.network is not None:
        n = domain.network
        out.append("")
        text = "init tasks"
        if n.labels:
            text += " " + ", ".join(f"{l}: {_call(n.alpha[l].name, n.alpha[l].args)}" for l in n.labels)
        if n.order:
            text += "\n  order " + _chains(n.order)
        out.append(text)
    return "\n".join(out) + "\n"
