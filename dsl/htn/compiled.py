"""A domain compiled once for the search: typing tables, operators as argument getters, methods with their joins.

`compile_domain(domain)` is what every `dsl.htn.plan` call starts from. It is a pure function of the (frozen,
immutable) `Domain`, so its value is cached on the domain value itself (`Domain.memo`): a
domain loaded once and planned on many times pays for the compilation once, and nothing at module level can
go stale. The join caches inside `Typing` are keyed by the identity of the state's per-predicate frozensets,
which they keep alive, so they stay valid across searches.
"""
from __future__ import annotations

from itertools import product
from operator import itemgetter
from typing import Callable, Mapping

from dsl.core import Atom, Domain, Method, Operator
from dsl.htn.ground import Typing, binding_getter, quantified_holds
from dsl.htn.state import State

_EMPTY: frozenset = frozenset()


def _getter(spec: tuple) -> Callable[[tuple], tuple]:
    """Builds an atom's argument tuple from an action's arguments: `spec[i]` is a parameter index or a constant."""
    if all(isinstance(x, int) for x in spec):
        if not spec:
            return lambda args: ()
        if len(spec) == 1:
            i = spec[0]
            return lambda args: (args[i],)
        return itemgetter(*spec)
    return lambda args: tuple(args[x] if isinstance(x, int) else x for x in spec)


class CompiledOperator:
    """An operator with its literals turned into argument getters: applying it builds no binding dict."""

    __slots__ = ("op", "types", "pre", "add", "delete", "same", "forall", "restricted", "effects")

    def __init__(self, op: Operator, domain: Domain | None = None, restricted: bool = True):
        index = {p.name: i for i, p in enumerate(op.params)}
        self.op = op
        self.types = tuple(p.type for p in op.params)
        self.restricted = restricted   # named by some affordance (else `Typing.affords` is always True)

        def compile_atoms(atoms: tuple[Atom, ...]) -> tuple:
            return tuple((a.predicate, _getter(tuple(index.get(x, x) for x in a.args)), a.negated) for a in atoms)

        self.pre = compile_atoms(op.pre)
        self.add = compile_atoms(op.add)
        self.delete = compile_atoms(op.delete)
        # (in)equality constraints: (getter of both sides, negated)
        self.same = tuple((_getter((index.get(c.left, c.left), index.get(c.right, c.right))), c.negated)
                          for c in op.constraints)
        # forall effects expanded over the (fixed) objects: (delete?, predicate, [getter per value tuple])
        self.forall = tuple(_expand_forall(e, index, domain) for e in op.forall) if domain is not None else ()
        # the effects grouped by predicate: (predicate, (delete getters, add getters))
        grouped: dict[str, tuple[list, list]] = {}
        for pred, get, _ in self.delete:
            grouped.setdefault(pred, ([], []))[0].append(get)
        for pred, get, _ in self.add:
            grouped.setdefault(pred, ([], []))[1].append(get)
        self.effects = tuple((p, (tuple(d), tuple(a))) for p, (d, a) in grouped.items())

    def applicable(self, state: State, typing: Typing, args: tuple[str, ...]) -> bool:
        if len(args) != len(self.types):
            return False
        object_types = typing.object_types
        for a, t in zip(args, self.types):
            types = object_types.get(a)
            if types is None or t not in types:
                return False
        if self.restricted and not typing.affords(self.op.name, args):
            return False
        facts = state.facts
        for pred, get, negated in self.pre:
            f = facts.get(pred)
            if (f is not None and get(args) in f) == negated:
                return False
        for get, negated in self.same:
            left, right = get(args)
            if (left == right) == negated:
                return False
        if self.op.quantified:
            binding = {p.name: a for p, a in zip(self.op.params, args)}
            return all(quantified_holds(q, state, typing, binding) for q in self.op.quantified)
        return True

    def apply(self, state: State, args: tuple[str, ...]) -> State:
        """``(s − del) ∪ add`` (what `State.apply` computes), touching only the effects' predicates."""
        if self.forall:
            return self._apply_general(state, args)
        facts = dict(state.facts)
        for pred, (dels, adds) in self.effects:
            old = facts.get(pred, _EMPTY)
            # (one atom deleted or added is the common case: no list built for it)
            if not dels:
                new = old
            elif len(dels) == 1:
                new = old.difference((dels[0](args),))
            else:
                new = old.difference([g(args) for g in dels])
            if adds:
                new = new.union((adds[0](args),) if len(adds) == 1 else [g(args) for g in adds])
            if new:
                facts[pred] = new
            elif pred in facts:
                del facts[pred]
        return State(facts)

    def _apply_general(self, state: State, args: tuple[str, ...]) -> State:
        delete = [(p, g(args)) for p, g, _ in self.delete]
        add = [(p, g(args)) for p, g, _ in self.add]
        for is_delete, pred, getters in self.forall:
            (delete if is_delete else add).extend((pred, g(args)) for g in getters)
        return state.apply(delete=delete, add=add)


def _expand_forall(effect, index: Mapping[str, int], domain: Domain) -> tuple:
    """A forall effect as one argument getter per tuple of objects of its variables' types."""
    names = [p.name for p in effect.params]
    getters = []
    for values in product(*(domain.objects_of_type(p.type) for p in effect.params)):
        local = dict(zip(names, values))
        getters.append(_getter(tuple(local[x] if x in local else index.get(x, x) for x in effect.atom.args)))
    return effect.delete, effect.atom.predicate, tuple(getters)


class CompiledMethod:
    """A method with its variable types, its head matcher and its join compiled for the head's bound variables."""

    __slots__ = ("method", "var_types", "head", "bound", "steps", "restricted_subtasks", "sequence",
                 "declared", "primitives")

    def __init__(self, method: Method, domain: Domain, typing: Typing, restricted: frozenset[str]):
        self.method = method
        types: dict[str, str] = {}
        decl = domain.task_map.get(method.task)
        if decl is not None:
            for var, p in zip(method.task_args, decl.params):
                types[var] = p.type
        types.update({p.name: p.type for p in method.params})
        self.var_types = types
        # head: per task argument, (variable, its type) or (None, the constant it must equal)
        self.head = tuple((v, types[v]) if v in types else (None, v) for v in method.task_args)
        self.bound = frozenset(v for v in method.task_args if v in types)
        self.steps = typing.join_plan(method.pre, types, self.bound)
        self.restricted_subtasks = any(s.task in restricted for s in method.subtasks)
        # totally ordered subtasks, for `dsl.htn.sequential`: (declaration index, task name, argument getter
        # from the binding) in the order they run, last first; None when the subtasks are not a chain
        chain = chain_order([s.label for s in method.subtasks], method.order)
        index = {s.label: k for k, s in enumerate(method.subtasks)}
        self.sequence = None if chain is None else tuple(
            (index[l], method.subtasks[index[l]].task, binding_getter(method.subtasks[index[l]].args, types))
            for l in reversed(chain))
        # per subtask in the order they run (the order the tree lists them): (index, label, its position in
        # `sequence`)
        self.declared = None if chain is None else tuple(
            (index[l], l, len(chain) - 1 - k) for k, l in enumerate(chain))
        self.primitives = 0             # subtasks that are actions (set by `CompiledDomain`)

    def bind_head(self, args: tuple[str, ...], typing: Typing) -> dict[str, str] | str:
        """The binding of the method's head to the task's arguments, or why it does not match."""
        method, head = self.method, self.head
        if len(head) != len(args):
            return f"method {method.name} takes {len(head)} argument(s), {_show(method.task, args)} has {len(args)}"
        binding: dict[str, str] = {}
        object_types = typing.object_types
        for (var, type_name), value in zip(head, args):
            if var is not None:
                if binding.get(var, value) != value:
                    return f"method {method.name} needs equal arguments for {var}"
                types = object_types.get(value)
                if types is None or type_name not in types:
                    return f"method {method.name} needs {var}: {type_name}, got {value!r}"
                binding[var] = value
            elif type_name != value:
                return f"method {method.name} applies to {type_name}, not {value}"
        return binding


def chain_order(labels: list[str], order) -> list[str] | None:
    """The labels in the order ≺ fixes when ≺ (transitively closed) is a total order on them, else None."""
    after: dict[str, set[str]] = {l: set() for l in labels}
    for a, b in order:
        if a in after and b in after:
            after[a].add(b)
    reach: dict[str, set[str]] = {}
    for start in labels:
        seen: set[str] = set()
        todo = list(after[start])
        while todo:
            l = todo.pop()
            if l not in seen:
                seen.add(l)
                todo.extend(after[l])
        reach[start] = seen
    ranked = sorted(labels, key=lambda l: -len(reach[l]))
    for k, l in enumerate(ranked):
        if l in reach[l] or len(reach[l]) != len(labels) - 1 - k:
            return None          # a cycle, or two tasks left unordered
    return ranked


def _show(name: str, args: tuple[str, ...]) -> str:
    return f"{name}({', '.join(args)})"


class CompiledDomain:
    """Everything the search needs of one domain, computed once (see the module docstring)."""

    def __init__(self, domain: Domain):
        self.domain = domain
        self.typing = Typing(domain)
        self.restricted = frozenset(a for aff in domain.affordances for a in aff.actions)
        self.ops = {o.name: CompiledOperator(o, domain, o.name in self.restricted) for o in domain.operators}
        self.methods = {task: tuple(CompiledMethod(m, domain, self.typing, self.restricted) for m in ms)
                        for task, ms in domain.methods_by_task.items()}
        self.method_map = {m.name: m for m in domain.methods}
        for compiled_methods in self.methods.values():
            for cm in compiled_methods:
                cm.primitives = sum(1 for s in cm.method.subtasks if s.task in self.ops)
        self.init = State.from_atoms((a.predicate, tuple(a.args)) for a in domain.init if not a.negated)
        self._chains: dict[frozenset[str], bool] = {}

    def only_chains_below(self, tasks: frozenset[str]) -> bool:
        """Is every method of every task reachable from `tasks` (through methods' subtasks) totally ordered?
        (Memoized per set of task names: a pure function of the domain.)"""
        answer = self._chains.get(tasks)
        if answer is None:
            answer, todo, seen = True, list(tasks), set()
            while todo and answer:
                name = todo.pop()
                if name not in seen:
                    seen.add(name)
                    for cm in self.methods.get(name, ()):
                        if cm.sequence is None:
                            answer = False
                        todo.extend(s.task for s in cm.method.subtasks)
            self._chains[tasks] = answer
        return answer


def compile_domain(domain: Domain) -> CompiledDomain:
    """The compiled domain, cached on the domain value (computed on first use)."""
    return domain.memo("htn.compiled", CompiledDomain)
