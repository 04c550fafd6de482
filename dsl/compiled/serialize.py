"""A checked `Domain` as plain JSON data (what `mgc compile` writes; docs/cli.md documents the shape).

λ-terms are printed in β-normal form, categories and expressions in their concrete syntax, so the JSON reads
like the source; structured fields (names, arguments, orderings) are lists and objects, never Python reprs.
"""
from __future__ import annotations

from typing import Any

from dsl.core import (Assign, Atom, AutomatonDecl, Call, Condition, Constraint, Domain, Expr, Guard, Name,
    NonterminalRef, Num, Param, Recognition, Symbol, Terminal, TypeDecl, UnOp)
from dsl.cfg import expr_text
from dsl.core import beta_normal, format_term

FORMAT = "mgc-domain/1"
"""The `format` field of the JSON document; bumped when a field changes meaning."""


def _params(params: tuple[Param, ...]) -> list[dict]:
    return [{"name": p.name, "type": p.type} for p in params]


def _atom(a: Atom) -> dict:
    return {"predicate": a.predicate, "args": list(a.args), "negated": a.negated}


def _expr(e: Expr) -> Any:
    if isinstance(e, Num):
        return {"num": e.value}
    if isinstance(e, Name):
        return {"name": e.name}
    if isinstance(e, Call):
        return {"call": e.name, "args": [_expr(a) for a in e.args]}
    if isinstance(e, UnOp):
        return {"op": e.op, "args": [_expr(e.operand)]}
    return {"op": e.op, "args": [_expr(e.left), _expr(e.right)]}


def _symbol(s: Symbol) -> dict:
    if isinstance(s, NonterminalRef):
        return {"kind": "nonterminal", "name": s.name, "args": [expr_text(a) for a in s.args]}
    if isinstance(s, Terminal):
        return {"kind": "terminal", "name": s.name}
    if isinstance(s, Guard):
        return {"kind": "guard", "text": expr_text(s.expr), "expr": _expr(s.expr)}
    items = []
    for item in s.items:
        if isinstance(item, Assign):
            items.append({"assign": item.target, "text": expr_text(item.value), "expr": _expr(item.value)})
        else:
            items.append({"call": item.name, "args": [expr_text(a) for a in item.args]})
    return {"kind": "action", "items": items}


def _automaton(a: AutomatonDecl) -> dict:
    out: dict[str, Any] = {"name": a.name, "source": a.source}
    if a.source == "strings":
        out["strings"] = [list(s) for s in a.strings]
    elif a.source == "file":
        out["path"] = a.path
    else:
        out["regex"] = a.regex
    return out


def _recognition(rec: Recognition) -> dict:
    return {"entries": [{"action": e.action, "params": _params(e.params), "category": str(e.category)}
                        for e in rec.entries],
            "goals": list(rec.goals), "derived": rec.derived}


def _derived_recognition(domain: Domain) -> dict:
    """The recognition lexicon derived from the methods (the unified formalism), with what it cannot express."""
    from dsl.recognize import derive  # the recognizer package is heavier than the rest of serialization

    derivation = derive(domain)
    return dict(_recognition(derivation.recognition),
                warnings=[dict(d.to_json(), file=d.span.file) for d in derivation.diagnostics])


def _constraint(c: Constraint) -> list:
    return [c.left, "!=" if c.negated else "==", c.right]


def _condition(c: Condition) -> dict:
    """One conjunct of a precondition: a literal (as in ``pre``), ``{"constraint": [left, op, right]}`` or a
    quantified condition ``{"quantifier": "forall" | "exists", "params", "conditions": [condition]}``."""
    if isinstance(c, Atom):
        return _atom(c)
    if isinstance(c, Constraint):
        return {"constraint": _constraint(c)}
    return {"quantifier": c.quantifier, "params": _params(c.params), "conditions": [_condition(x) for x in c.conditions]}


def _hddl_parts(schema) -> dict:
    """``constraints`` (``[left, "!=" | "==", right]``), ``quantified`` preconditions and ``forall`` effects,
    present only when used."""
    out: dict = {}
    if schema.constraints:
        out["constraints"] = [_constraint(c) for c in schema.constraints]
    if schema.quantified:
        out["quantified"] = [_condition(q) for q in schema.quantified]
    for e in getattr(schema, "forall", ()):
        out.setdefault("forall", []).append({"params": _params(e.params), "atom": _atom(e.atom),
                                             "delete": e.delete})
    return out


def _type(t: TypeDecl) -> dict:
    """``{"name", "parent"}``, with ``more_parents`` for a type with several supertypes."""
    out: dict[str, Any] = {"name": t.name, "parent": t.parent}
    if t.more_parents:
        out["more_parents"] = list(t.more_parents)
    return out


def domain_to_json(domain: Domain) -> dict:
    """The JSON document of a checked Domain (key order is stable)."""
    rec = domain.recognition
    return {
        "format": FORMAT,
        "name": domain.name,
        "source": domain.source,
        "types": [_type(t) for t in domain.types],
        "objects": [{"name": o.name, "type": o.type} for o in domain.objects],
        "predicates": [{"name": p.name, "params": _params(p.params)} for p in domain.predicates],
        "init": [_atom(a) for a in domain.init],
        "operators": [{"name": o.name, "params": _params(o.params), "pre": [_atom(a) for a in o.pre],
                       "add": [_atom(a) for a in o.add], "del": [_atom(a) for a in o.delete], **_hddl_parts(o)}
                      for o in domain.operators],
        "tasks": [{"name": t.name, "params": _params(t.params)} for t in domain.tasks],
        "methods": [{"name": m.name, "task": m.task, "args": list(m.task_args), "params": _params(m.params),
                     "pre": [_atom(a) for a in m.pre],
                     "subtasks": [{"label": s.label, "task": s.task, "args": list(s.args)} for s in m.subtasks],
                     "order": [list(pair) for pair in m.order], **_hddl_parts(m)}
                    for m in domain.methods],
        **({"network": domain.network.to_json()} if domain.network is not None else {}),
        **({"top_task": domain.top_task} if domain.top_task is not None else {}),
        "categories": list(domain.categories),
        "raisable": list(domain.raisable),
        "lexicon": [{"phrase": e.text, "category": str(e.category),
                     "semantics": format_term(beta_normal(e.semantics))} for e in domain.lexicon],
        "recognition": None if rec is None else _recognition(rec),
        "derived_recognition": _derived_recognition(domain),
        "affordances": [{"type": a.type, "actions": list(a.actions)} for a in domain.affordances],
        "automata": [_automaton(a) for a in domain.automata],
        "grammars": [{"name": g.name, "start": g.start,
                      "productions": [{"lhs": p.lhs, "params": list(p.params),
                                       "rhs": [_symbol(s) for s in p.rhs]} for p in g.productions]}
                     for g in domain.grammars],
        "claims": [{"subject": c.subject, "property": c.property, "argument": c.argument, "line": c.span.line}
                   for c in domain.claims],
    }
