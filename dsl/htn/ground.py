"""Grounding of lifted, typed schemas: unification of literals against a `State`, typing, affordances.

Operators and methods are lifted (seed 000, Section V.B): their variables are typed `Param`s, bound by
unifying positive literals against the state, and otherwise ranging over the objects of their type
(`Domain.objects_of_type`, with subtyping from `Domain.is_subtype`). Negative literals ``not p(x)`` are tested
once their variables are bound (negation as failure on the closed world of the state).

An atom argument that names a variable of the schema is a variable; any other name is an object constant.

Affordances (Section V.D): an action named by some type's affordance applies only when the type of the object
it acts on — its **first argument** — affords it (`Domain.affords`); actions no affordance names are
unrestricted, and actions without arguments are never restricted.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Iterator, Mapping, Sequence

from ..ir import Atom, Domain, Operator
from .state import GroundAtom, State


@dataclass
class Probe:
    """Records, during one unification, the literal at which it got furthest before failing.

    `satisfied` counts the literals that held before `literal` failed; `binding` is the partial binding then.
    A probe is a scratch value owned by one call; nothing global.
    """

    satisfied: int = -1
    literal: Atom | None = None
    binding: dict[str, str] = field(default_factory=dict)

    def note(self, satisfied: int, literal: Atom, binding: Mapping[str, str]) -> None:
        if satisfied > self.satisfied:
            self.satisfied, self.literal, self.binding = satisfied, literal, dict(binding)


class Typing:
    """Type facts of one domain, precomputed once per search (objects' type closures, objects by type)."""

    def __init__(self, domain: Domain):
        self.domain = domain
        self.object_types: dict[str, frozenset[str]] = {
            o.name: frozenset(domain.supertypes(o.type)) for o in domain.objects}
        self._of_type: dict[str, tuple[str, ...]] = {}
        self._affords: dict[tuple[str, str], bool] = {}

    def has_type(self, obj: str, type_name: str) -> bool:
        types = self.object_types.get(obj)
        return types is not None and type_name in types

    def objects_of_type(self, type_name: str) -> tuple[str, ...]:
        if type_name not in self._of_type:
            self._of_type[type_name] = self.domain.objects_of_type(type_name)
        return self._of_type[type_name]

    def object_type(self, obj: str) -> str | None:
        decl = self.domain.object_map.get(obj)
        return decl.type if decl else None

    def affords(self, action: str, args: Sequence[str]) -> bool:
        """True unless `action` is restricted by some affordance and its first argument's type does not afford it."""
        if not args:
            return True
        obj_type = self.object_type(args[0])
        if obj_type is None:
            return True
        key = (obj_type, action)
        if key not in self._affords:
            self._affords[key] = self.domain.affords(obj_type, action)
        return self._affords[key]


def ground_args(atom: Atom, binding: Mapping[str, str]) -> tuple[str, ...]:
    return tuple(binding.get(a, a) for a in atom.args)


def ground_atom(atom: Atom, binding: Mapping[str, str]) -> GroundAtom:
    return atom.predicate, ground_args(atom, binding)


def literal_holds(state: State, atom: Atom, binding: Mapping[str, str]) -> bool:
    """Truth of a literal whose variables are all bound."""
    return state.holds(atom.predicate, ground_args(atom, binding)) != atom.negated


def unify(state: State, typing: Typing, literals: Sequence[Atom], var_types: Mapping[str, str],
          binding: Mapping[str, str], probe: Probe | None = None) -> Iterator[dict[str, str]]:
    """Every extension of `binding` to all of `var_types` under which every literal holds in `state`.

    Positive literals are matched against the state (the one with most bound arguments first), each variable
    bound from the state is type-checked, negative literals are tested as soon as they are ground, and the
    variables no literal binds range over the objects of their type. Bindings come out in a deterministic
    order (state atoms sorted).
    """
    positives = [a for a in literals if not a.negated]
    negatives = [a for a in literals if a.negated]
    yield from _join(state, typing, positives, negatives, var_types, dict(binding), 0, probe)


def _is_ground(atom: Atom, var_types: Mapping[str, str], binding: Mapping[str, str]) -> bool:
    return all(a in binding or a not in var_types for a in atom.args)


def _join(state: State, typing: Typing, positives: list[Atom], negatives: list[Atom],
          var_types: Mapping[str, str], binding: dict[str, str], satisfied: int,
          probe: Probe | None) -> Iterator[dict[str, str]]:
    # Test every literal that is ground by now; keep the rest.
    open_neg: list[Atom] = []
    for atom in negatives:
        if _is_ground(atom, var_types, binding):
            if not literal_holds(state, atom, binding):
                if probe is not None:
                    probe.note(satisfied, atom, binding)
                return
            satisfied += 1
        else:
            open_neg.append(atom)
    if positives:
        # Most bound arguments first, then the smallest relation.
        def cost(atom: Atom) -> tuple[int, int]:
            unbound = sum(1 for a in atom.args if a in var_types and a not in binding)
            return unbound, len(state.atoms_of(atom.predicate))
        best = min(range(len(positives)), key=lambda i: cost(positives[i]))
        atom = positives[best]
        rest = positives[:best] + positives[best + 1:]
        pattern = [(a in var_types and a not in binding, binding.get(a, a)) for a in atom.args]
        if not any(is_var for is_var, _ in pattern):
            ground = tuple(value for _, value in pattern)
            candidates = [ground] if state.holds(atom.predicate, ground) else []
        else:
            candidates = sorted(state.atoms_of(atom.predicate))
        matched = False
        for args in candidates:
            extended = _extend(typing, var_types, atom.args, pattern, args, binding)
            if extended is not None:
                matched = True
                yield from _join(state, typing, rest, open_neg, var_types, extended, satisfied + 1, probe)
        if not matched and probe is not None:
            probe.note(satisfied, atom, binding)
        return
    unbound = [v for v in var_types if v not in binding]
    if not unbound:
        yield binding
        return
    domains = [typing.objects_of_type(var_types[v]) for v in unbound]
    for values in itertools.product(*domains):
        extended = dict(binding)
        extended.update(zip(unbound, values))
        failed = next((a for a in open_neg if not literal_holds(state, a, extended)), None)
        if failed is None:
            yield extended
        elif probe is not None:
            probe.note(satisfied, failed, extended)


def _extend(typing: Typing, var_types: Mapping[str, str], names: tuple[str, ...],
            pattern: list[tuple[bool, str]], args: tuple[str, ...],
            binding: dict[str, str]) -> dict[str, str] | None:
    """`binding` extended so that the atom's arguments `names` match the state tuple `args`, or None."""
    if len(args) != len(pattern):
        return None
    extended = dict(binding)
    for name, (is_var, value), arg in zip(names, pattern, args):
        if not is_var:
            if value != arg:
                return None
            continue
        bound = extended.get(name)
        if bound is None:
            if not typing.has_type(arg, var_types[name]):
                return None
            extended[name] = arg
        elif bound != arg:
            return None
    return extended


@dataclass(frozen=True)
class ActionCheck:
    """Why a ground action is not applicable: wrong arity/type, not afforded, or a precondition that fails."""

    reason: str
    literal: Atom | None = None


def operator_binding(op: Operator, args: Sequence[str]) -> dict[str, str]:
    return {p.name: a for p, a in zip(op.params, args)}


def check_action(state: State, typing: Typing, op: Operator, args: Sequence[str]) -> ActionCheck | None:
    """None when `op(args)` is applicable in `state`, else the first reason it is not."""
    if len(args) != len(op.params):
        return ActionCheck(f"{op.name} takes {len(op.params)} argument(s), got {len(args)}")
    for p, a in zip(op.params, args):
        if not typing.has_type(a, p.type):
            return ActionCheck(f"argument {p.name} of {op.name} must be a {p.type}, got {a!r}")
    if not typing.affords(op.name, args):
        return ActionCheck(f"{typing.object_type(args[0])} {args[0]} does not afford {op.name}")
    binding = operator_binding(op, args)
    for atom in op.pre:
        if not literal_holds(state, atom, binding):
            return ActionCheck(f"precondition {_show(atom, binding)} does not hold", atom)
    return None


def apply_action(state: State, op: Operator, args: Sequence[str]) -> State:
    """The STRIPS successor of an applicable ground action: ``(s − del) ∪ add``."""
    binding = operator_binding(op, args)
    return state.apply(delete=[ground_atom(a, binding) for a in op.delete],
                       add=[ground_atom(a, binding) for a in op.add])


def _show(atom: Atom, binding: Mapping[str, str]) -> str:
    text = f"{atom.predicate}({', '.join(ground_args(atom, binding))})"
    return f"not {text}" if atom.negated else text


def show_literal(atom: Atom, binding: Mapping[str, str]) -> str:
    """The literal with its bound variables replaced: ``not near(block1)``."""
    return _show(atom, binding)
