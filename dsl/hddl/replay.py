"""States along a plan and late method bindings, for rebuilding a plan document from the IPC format.

The IPC format names each method and its children but not the values of variables that occur only in the
method's precondition, nor the state in which it was applied; `complete_binding` finds both, as late as
possible before the method's first step. (The result is then checked by `dsl.htn.checker`, which shares no
code with this module or the planner.)
"""
from __future__ import annotations

from itertools import product
from typing import Mapping, Sequence

from dsl.htn import quantified_holds, Typing, unify
from dsl.htn import State
from dsl.core import Domain, Method


def states_of(domain: Domain, actions: Sequence[tuple[str, tuple[str, ...]]]) -> list[State]:
    """s0 … sn: the STRIPS states along the actions (no applicability test: the checker does that)."""
    state = State.from_atoms((a.predicate, tuple(a.args)) for a in domain.init if not a.negated)
    out = [state]
    for name, args in actions:
        op = domain.operator_map.get(name)
        if op is None or len(op.params) != len(args):
            out.append(state)
            continue
        binding = {p.name: a for p, a in zip(op.params, args)}
        delete = [(a.predicate, tuple(binding.get(x, x) for x in a.args)) for a in op.delete]
        add = [(a.predicate, tuple(binding.get(x, x) for x in a.args)) for a in op.add]
        for e in op.forall:
            names = [p.name for p in e.params]
            for values in product(*(domain.objects_of_type(p.type) for p in e.params)):
                local = dict(binding, **dict(zip(names, values)))
                (delete if e.delete else add).append((e.atom.predicate, tuple(local.get(x, x) for x in e.atom.args)))
        state = state.apply(delete=delete, add=add)
        out.append(state)
    return out


def complete_binding(domain: Domain, method: Method, binding: Mapping[str, str], states: Sequence[State],
                     latest: int) -> tuple[int, dict[str, str]] | None:
    """The latest ``at <= latest`` and a full binding extending `binding` under which the method's
    preconditions and constraints hold in ``states[at]``; None if there is none."""
    typing = Typing(domain)
    types: dict[str, str] = {}
    decl = domain.task_map.get(method.task)
    if decl is not None:
        types.update({v: p.type for v, p in zip(method.task_args, decl.params)})
    types.update({p.name: p.type for p in method.params})
    for at in range(min(latest, len(states) - 1), -1, -1):
        for full in unify(states[at], typing, method.pre, types, dict(binding)):
            if all((full.get(c.left, c.left) == full.get(c.right, c.right)) != c.negated for c in method.constraints) \
                    and all(quantified_holds(q, states[at], typing, full) for q in method.quantified):
                return at, full
    return None
