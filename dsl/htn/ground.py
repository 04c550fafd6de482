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

from dataclasses import dataclass, field
from functools import lru_cache
from itertools import product
from operator import itemgetter
from typing import Callable, Iterator, Mapping, NamedTuple, Sequence

from dsl.core import Atom, Condition, Constraint, Domain, Operator, Quantified
from dsl.htn.state import GroundAtom, State


Getter = Callable[[Mapping[str, str]], tuple]
"""A binding → a literal's argument tuple (or one argument's value), compiled once per literal."""


class TestStep(NamedTuple):
    """A literal whose variables are all bound when it is reached: look its argument tuple up in the state."""

    kind: str                  # "test"
    atom: Atom
    predicate: str
    args: Getter
    negated: bool


class FastTest(NamedTuple):
    """A test after a binding step in the form the join loop reads it: its fact set is looked up once per
    loop; `direct` when its arguments are just the one variable the step binds (no getter call)."""

    predicate: str
    args: Getter
    negated: bool
    direct: bool


class MatchStep(NamedTuple):
    """Match a positive literal against the state: look up by argument `key` (or scan when -1; a tuple of
    positions when several arguments are bound: a composite index, `key_value` then gives the tuple), compare
    the other bound arguments (`checks`: position and getter; empty since composite keys), bind `fresh` (position, variable, type), compare
    repeated variables (`same`); then the ground `tests` that follow (index, `TestStep`), also as `fast`;
    `unary` = (predicates that must hold, that must not) when the step is a scan of a one-argument literal
    whose tests are all on that variable alone (then it is set algebra on the facts)."""

    kind: str                  # "pos"
    atom: Atom
    predicate: str
    key: int
    key_value: Callable | None
    checks: tuple
    fresh: tuple
    same: tuple
    tests: tuple
    fast: tuple
    unary: tuple | None


class EnumStep(NamedTuple):
    """A variable no positive literal binds: it ranges over the objects of its type, then the `tests`."""

    kind: str                  # "enum"
    variable: str
    type: str
    tests: tuple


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
        # Scratch caches of this search (keyed by the identity of a predicate's frozenset, which states share
        # until an action changes that predicate): sorted atoms, and atoms by the value of one argument.
        self._sorted: dict[str, tuple[frozenset, list]] = {}
        self._index: dict[tuple[str, int], tuple[frozenset, dict]] = {}
        self._joins: dict[tuple, tuple] = {}

    def join_plan(self, literals: tuple[Atom, ...], var_types: Mapping[str, str], bound: frozenset[str]) -> tuple:
        """The compiled join for these literals and variables bound on entry (compiled once per search)."""
        key = (id(literals), id(var_types), bound)
        cached = self._joins.get(key)
        if cached is None or cached[0] is not literals or cached[1] is not var_types:
            # keep the keyed objects alive so that their ids stay theirs
            compiled = _compile_cached(literals, tuple(var_types.items()), bound)
            cached = self._joins[key] = (literals, var_types, compiled)
        return cached[2]

    def sorted_atoms(self, state: State, predicate: str) -> list[tuple[str, ...]]:
        facts = state.atoms_of(predicate)
        cached = self._sorted.get(predicate)
        if cached is None or cached[0] is not facts:
            cached = self._sorted[predicate] = (facts, sorted(facts))
        return cached[1]

    def lookup(self, state: State, predicate: str, position: "int | tuple[int, ...]", value) -> list[tuple[str, ...]]:
        """The atoms of `predicate` whose argument `position` is `value`, sorted; with a tuple of positions
        (a composite key: every argument the join has bound), those whose arguments there are the tuple
        `value`."""
        facts = state.atoms_of(predicate)
        cached = self._index.get((predicate, position))
        if cached is None or cached[0] is not facts:
            table = _patched_index(cached, facts, position) if cached is not None else None
            if table is None:
                table = {}
                key_of, width = _key_reader(position)
                for args in self.sorted_atoms(state, predicate):
                    if len(args) > width:
                        table.setdefault(key_of(args), []).append(args)
            cached = self._index[(predicate, position)] = (facts, table)
        return cached[1].get(value, [])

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


INDEX_PATCH_LIMIT = 8
"""An argument index is patched from the previous version of its predicate's facts when they differ by at most
this many atoms (an action changes a few), else rebuilt; either way the same table."""


def _key_reader(position: "int | tuple[int, ...]"):
    """(atom arguments → index key, the largest position read) for a position or a tuple of positions."""
    if isinstance(position, tuple):
        return itemgetter(*position), max(position)
    return itemgetter(position), position


def _patched_index(cached: tuple[frozenset, dict], facts: frozenset, position: "int | tuple[int, ...]") -> dict | None:
    """The index of `facts` by argument `position` (or a tuple of positions), from the cached index of other
    facts of the same predicate; None when they differ too much. The cached table and its lists are not changed
    (older states may still be searched): changed entries get new lists, kept sorted."""
    old_facts, old_table = cached
    removed = old_facts - facts
    added = facts - old_facts
    if len(removed) + len(added) > INDEX_PATCH_LIMIT:
        return None
    key_of, width = _key_reader(position)
    table = dict(old_table)
    for args in removed:
        if len(args) > width:
            key = key_of(args)
            rest = [a for a in table[key] if a != args]
            if rest:
                table[key] = rest
            else:
                del table[key]
    for args in added:
        if len(args) > width:
            key = key_of(args)
            entry = table.get(key)
            table[key] = [args] if entry is None else sorted(entry + [args])
    return table


def ground_args(atom: Atom, binding: Mapping[str, str]) -> tuple[str, ...]:
    return tuple(binding.get(a, a) for a in atom.args)


def ground_atom(atom: Atom, binding: Mapping[str, str]) -> GroundAtom:
    return atom.predicate, ground_args(atom, binding)


_EMPTY_FACTS: frozenset = frozenset()


def literal_holds(state: State, atom: Atom, binding: Mapping[str, str]) -> bool:
    """Truth of a literal whose variables are all bound."""
    return state.holds(atom.predicate, ground_args(atom, binding)) != atom.negated


def unify(state: State, typing: Typing, literals: Sequence[Atom], var_types: Mapping[str, str],
          binding: Mapping[str, str], probe: Probe | None = None) -> Iterator[dict[str, str]]:
    """Every extension of `binding` to all of `var_types` under which every literal holds in `state`.

    Positive literals are matched against the state (a join, in the order `compile_join` fixes: most bound
    arguments first, indexed on a bound argument), each variable bound from the state is type-checked,
    negative literals are tested as soon as they are ground, and the variables no literal binds range over the
    objects of their type. Bindings come out in a deterministic order (state atoms sorted).
    """
    steps = typing.join_plan(literals if isinstance(literals, tuple) else tuple(literals), var_types,
                             frozenset(binding))
    yield from run_join(steps, 0, state, typing, dict(binding), probe)


def binding_getter(names: tuple[str, ...], var_types: Mapping[str, str]):
    """A function of the binding giving an atom's (or a subtask's) argument tuple: variables looked up (in one
    C call when all are), constants as written."""
    if all(a in var_types for a in names):
        if not names:
            return lambda b: ()
        if len(names) == 1:
            name = names[0]
            return lambda b: (b[name],)
        return itemgetter(*names)
    return lambda b: tuple(b[a] if a in var_types else a for a in names)


@lru_cache(maxsize=4096)
def _compile_cached(literals: tuple[Atom, ...], var_items: tuple[tuple[str, str], ...], bound: frozenset[str]) -> tuple:
    """`compile_join` memoized across searches: it is a pure function of its (hashable) arguments, and
    compiling costs more than a small search (a bounded cache, like `re`'s)."""
    return compile_join(literals, dict(var_items), bound)


def compile_join(literals: Sequence[Atom], var_types: Mapping[str, str], bound: frozenset[str]) -> tuple:
    """The steps by which `unify` tests the literals, given the variables bound on entry.

    Positive literals go most-bound-first, ties in the order written (so a domain author controls the join:
    the most selective literal first), ground ones as tests; negative ones as soon as they are ground; variables that no
    positive literal binds are enumerated over their type, last. Steps:

    `TestStep` (a ground literal), `MatchStep` (a positive literal matched against the state) and `EnumStep`
    (a variable ranging over its type). Every binding step ends with the ground tests that follow it,
    ``((index, TestStep), …)``, so that a candidate failing them costs no recursion.
    """
    bound_now = set(bound)
    positives = [a for a in literals if not a.negated]
    negatives = [a for a in literals if a.negated]
    steps: list[tuple] = []

    def value_of(name: str):
        if name in var_types:
            return lambda b: b[name]
        return lambda b: name

    def flush_negatives() -> None:
        for atom in list(negatives):
            if all(a in bound_now or a not in var_types for a in atom.args):
                steps.append(TestStep("test", atom, atom.predicate, binding_getter(atom.args, var_types), True))
                negatives.remove(atom)

    flush_negatives()
    while positives:
        def unbound(atom: Atom) -> int:
            return len({a for a in atom.args if a in var_types and a not in bound_now})
        atom = min(positives, key=unbound)
        positives.remove(atom)
        if unbound(atom) == 0:
            steps.append(TestStep("test", atom, atom.predicate, binding_getter(atom.args, var_types), False))
            continue
        fresh, same, checks = [], [], []
        first: dict[str, int] = {}
        key = -1
        for i, a in enumerate(atom.args):
            if a in var_types and a not in bound_now:
                if a in first:
                    same.append((first[a], i))
                else:
                    first[a] = i
                    fresh.append((i, a, var_types[a]))
            elif key < 0:
                key = i
            else:
                checks.append((i, value_of(a)))
        key_getter = value_of(atom.args[key]) if key >= 0 else None
        if checks:
            # several bound arguments: look the literal up by all of them at once (a composite index), so that
            # no candidate is fetched only to be thrown away by a comparison
            positions = (key,) + tuple(pos for pos, _ in checks)
            key, checks = positions, []
            key_getter = binding_getter(tuple(atom.args[p] for p in positions), var_types)
        steps.append(("pos", atom, atom.predicate, key, key_getter, tuple(checks), tuple(fresh), tuple(same)))
        bound_now.update(first)
        flush_negatives()
    for var in var_types:
        if var not in bound_now:
            steps.append(("enum", var, var_types[var]))
            bound_now.add(var)
            flush_negatives()
    # Each binding step carries the ground tests that follow it, run inline on every candidate.
    out: list[tuple] = []
    i = 0
    while i < len(steps):
        step = steps[i]
        i += 1
        if step[0] == "test":
            out.append(step)
            continue
        tests = []
        while i < len(steps) and steps[i][0] == "test":
            tests.append((i, steps[i]))
            i += 1
        # For `run_join`: each test as (predicate, getter, negated, direct), `direct` when the test's arguments
        # are just the one variable this step binds (then the argument tuple is ``(value,)``, no getter call).
        if step[0] == "enum":
            out.append(EnumStep(*step, tuple(tests)))
            continue
        _, atom, pred, key, key_getter, checks, fresh, same = step
        single = fresh[0][1] if len(fresh) == 1 else None
        fast = tuple(FastTest(t.predicate, t.args, t.negated, single is not None and t.atom.args == (single,))
                     for _, t in tests)
        # A scan of a one-argument literal whose tests are all on that same variable alone (``clear(y),
        # done(y), not held(y)``) is set algebra on the facts: (predicates that must hold, that must not).
        unary = None
        if key == -1 and len(atom.args) == 1 and single is not None and all(t.direct for t in fast):
            unary = (tuple(t.predicate for t in fast if not t.negated), tuple(t.predicate for t in fast if t.negated))
        out.append(MatchStep("pos", atom, pred, key, key_getter, checks, fresh, same, tuple(tests), fast, unary))
    return tuple(out)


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
    for c in op.constraints:
        left, right = binding.get(c.left, c.left), binding.get(c.right, c.right)
        if (left == right) == c.negated:
            return ActionCheck(f"constraint {left} {'!=' if c.negated else '=='} {right} does not hold")
    for q in op.quantified:
        if not quantified_holds(q, state, typing, binding):
            return ActionCheck(f"precondition {show_condition(q, binding)} does not hold")
    return None


def quantified_holds(q: Quantified, state: State, typing: Typing, binding: Mapping[str, str]) -> bool:
    """Truth of ``forall``/``exists (x: t, …) (c1, …)`` in `state` under a binding of the other variables: the
    conditions over every (some) tuple of objects of the variables' types."""
    names = [p.name for p in q.params]
    forall = q.quantifier == "forall"
    local = dict(binding)
    for values in product(*(typing.objects_of_type(p.type) for p in q.params)):
        local.update(zip(names, values))
        if all(condition_holds(c, state, typing, local) for c in q.conditions) != forall:
            return not forall
    return forall


def condition_holds(c: Condition, state: State, typing: Typing, binding: Mapping[str, str]) -> bool:
    """Truth of one conjunct (a literal, an (in)equality, a quantified condition) under a complete binding."""
    if isinstance(c, Atom):
        return literal_holds(state, c, binding)
    if isinstance(c, Constraint):
        return (binding.get(c.left, c.left) == binding.get(c.right, c.right)) != c.negated
    return quantified_holds(c, state, typing, binding)


def show_condition(c: Condition, binding: Mapping[str, str]) -> str:
    """A conjunct with the bound variables of the enclosing schema replaced (``forall (x: t) (not p(x, b1))``)."""
    if isinstance(c, Atom):
        return _show(c, binding)
    if isinstance(c, Constraint):
        return f"{binding.get(c.left, c.left)} {'!=' if c.negated else '=='} {binding.get(c.right, c.right)}"
    inner = {k: v for k, v in binding.items() if k not in {p.name for p in c.params}}
    return (f"{c.quantifier} ({', '.join(f'{p.name}: {p.type}' for p in c.params)}) "
            f"({', '.join(show_condition(x, inner) for x in c.conditions)})")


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


def run_join(steps: tuple, i: int, state: State, typing: Typing, binding: dict[str, str],
             probe: Probe | None = None) -> Iterator[dict[str, str]]:
    """The join loop: every extension of `binding` by the steps from `i` on (`compile_join`), in a deterministic
    order. `binding` is extended in place and restored; copies are yielded.

    With a `probe`, the literal at which the join got furthest before failing is recorded (to explain a
    failure); the shortcuts that skip candidates without testing each one (set algebra on one-argument scans,
    the peek at the next look-up) are then off, so the probe sees every failure. The bindings, and their
    order, are the same either way."""
    n = len(steps)
    facts = state.facts
    empty = _EMPTY_FACTS
    while i < n:
        step = steps[i]
        if step[0] != "test":
            break
        if (step.args(binding) in facts.get(step.predicate, empty)) == step.negated:
            if probe is not None:
                probe.note(i, step.atom, binding)
            return
        i += 1
    if i == n:
        yield dict(binding)
        return
    after = i + 1
    last = after == n
    if step[0] == "enum":
        _, var, type_name, tests = step
        for value in typing.objects_of_type(type_name):
            binding[var] = value
            for index, test in tests:
                if (test.args(binding) in facts.get(test.predicate, empty)) == test.negated:
                    if probe is not None:
                        probe.note(index, test.atom, binding)
                    break
            else:
                if last:
                    yield dict(binding)
                else:
                    yield from run_join(steps, after, state, typing, binding, probe)
        binding.pop(var, None)
        return
    _, atom, pred, key, key_getter, checks, fresh, same, tests, fast, unary = step
    # `Typing.lookup` / `Typing.sorted_atoms` with their cache hit inlined
    pred_facts = facts.get(pred)
    if not pred_facts:           # (a state keeps no empty predicate)
        if probe is not None:
            probe.note(i, atom, binding)
        return
    if unary is not None and fast and probe is None:
        # the candidates that pass every test, found by intersections and differences of fact sets, in the
        # order the loop below would meet them (sorted): the same bindings, without a test per candidate
        passing = pred_facts
        for t_pred in unary[0]:
            passing = passing & facts.get(t_pred, empty)
        for t_pred in unary[1]:
            passing = passing - facts.get(t_pred, empty)
        if not passing:
            return
        candidates = sorted(passing)
        fast = ()
    elif key != -1:
        cached = typing._index.get((pred, key))
        if cached is not None and cached[0] is pred_facts:
            candidates = cached[1].get(key_getter(binding), ())
        else:
            candidates = typing.lookup(state, pred, key, key_getter(binding))
    else:
        cached = typing._sorted.get(pred)
        candidates = cached[1] if cached is not None and cached[0] is pred_facts else typing.sorted_atoms(state, pred)
    if not candidates:
        if probe is not None:
            probe.note(i, atom, binding)
        return
    arity = len(atom.args)
    object_types = typing.object_types
    # the tests' fact sets do not change during the loop: look them up once (with the test's index and literal,
    # for the probe)
    checks_now = [(facts.get(f.predicate, empty), f.args, f.negated, f.direct, index, test.atom)
                  for f, (index, test) in zip(fast, tests)]
    # When the next step looks a literal up by a bound argument, an empty look-up (in the cached index) is seen
    # here, before a nested join is started for nothing.
    peek = None
    if not last and probe is None:
        nxt = steps[after]
        if nxt[0] == "pos" and nxt.key != -1:
            next_facts = facts.get(nxt.predicate)
            if not next_facts:
                return
            cached = typing._index.get((nxt.predicate, nxt.key))
            if cached is not None and cached[0] is next_facts:
                peek = (cached[1], nxt.key_value)
    matched = False
    if len(fresh) == 1 and not checks and not same:
        # the common case: one new variable, nothing else to compare
        pos, var, type_name = fresh[0]
        for values in candidates:
            if len(values) != arity:
                continue
            value = values[pos]
            types = object_types.get(value)
            if types is None or type_name not in types:
                continue
            binding[var] = value
            matched = True
            one = (value,)
            for t_facts, getter, negated, direct, index, t_atom in checks_now:
                if ((one if direct else getter(binding)) in t_facts) == negated:
                    if probe is not None:
                        probe.note(index, t_atom, binding)
                    break
            else:
                if last:
                    yield dict(binding)
                elif peek is None or peek[1](binding) in peek[0]:
                    yield from run_join(steps, after, state, typing, binding, probe)
        binding.pop(var, None)
    else:
        for values in candidates:
            if len(values) != arity:
                continue
            if checks and any(values[pos] != get(binding) for pos, get in checks):
                continue
            if same and any(values[a] != values[b] for a, b in same):
                continue
            for pos, var, type_name in fresh:
                types = object_types.get(values[pos])
                if types is None or type_name not in types:
                    break
            else:
                for pos, var, _ in fresh:
                    binding[var] = values[pos]
                matched = True
                for t_facts, getter, negated, _, index, t_atom in checks_now:
                    if (getter(binding) in t_facts) == negated:
                        if probe is not None:
                            probe.note(index, t_atom, binding)
                        break
                else:
                    if last:
                        yield dict(binding)
                    elif peek is None or peek[1](binding) in peek[0]:
                        yield from run_join(steps, after, state, typing, binding, probe)
        for _, var, _ in fresh:
            binding.pop(var, None)
    if not matched and probe is not None:
        probe.note(i, atom, binding)
