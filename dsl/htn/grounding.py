"""Grounding with reachability: a lifted HTN problem → a pruned ground model on integers (as PANDA's grounder does).

`ground(domain, network, limits) -> GroundModel`, in four passes (Behnke et al., "On Succinct Groundings of HTN
Planning Problems", AAAI 2020; Ramoul et al.'s grounding for GTOHP):

1. **Delete-relaxed state reachability.** Predicates no effect mentions are *static*: their facts are exactly
   the initial ones, so literals on them are decided here, exactly, and vanish from the model. From the
   initial facts, every operator whose positive preconditions can be matched (negative fluent ones are ignored
   — the relaxation) is instantiated and its add effects become reachable, until nothing new is reached. An
   action that is not reachable this way can never be executed.
2. **Bottom-up task-decomposition reachability.** A primitive task is reachable when its action is; a compound
   task instance is reachable when some method instance for it has a relaxed-reachable precondition and only
   reachable subtasks (the subtasks are joined like preconditions against the reachable task instances, which
   also binds every method variable). Repeated until nothing new is reached.
3. **Precise instances.** Each instance's preconditions, quantified ones included (``forall`` a conjunction,
   ``exists`` a disjunction over the objects: alternatives, at most `MAX_ALTERNATIVES`), become bit masks over
   the reachable fluent facts; an instance whose static part is false is dropped. The minimum number of actions
   each task needs (`GroundModel.cost`, a fixpoint over the methods) is computed; methods with an unreachable
   subtask get an infinite cost.
4. **Top-down reachability** from the initial network's tasks through methods of finite cost: what the network
   cannot reach is dropped, and the search sees only the rest.

A state is an `int` whose bit `k` is fluent fact `k`; an action or method applies when ``state & pre == pre``
and ``state & neg == 0``; an action's successor is ``(state & ~delete) | add``. Everything is bounded by
`MAX_GROUND` instances; past it grounding gives up (`GroundingTooLarge`) and the planner keeps to the lifted
search.
"""
from __future__ import annotations

import heapq
import time
from itertools import product
from typing import Callable, Mapping, NamedTuple

from dsl.core import Atom, Constraint, Domain, LimitExceeded, Method, Operator, Quantified, Span, TaskNetwork, error
from dsl.htn.compiled import chain_order
from dsl.htn.ground import Typing, binding_getter, unify
from dsl.htn.result import linear_order
from dsl.htn.state import State

MAX_GROUND = 300_000
"""Ground actions plus ground methods before grounding gives up: each costs a few hundred bytes and some
microseconds, and a problem past this is one the lifted depth-first search handles better (it instantiates
only what a branch uses). Not a user option: past it the planner falls back to the lifted search."""

MAX_ALTERNATIVES = 64
"""Alternatives (disjuncts) of one instance's ground precondition: an ``exists`` over n objects has n, nested
ones multiply. Past it grounding gives up, as for `MAX_GROUND`."""

INFINITE = 1 << 60
"""`GroundModel.cost` of a task that no decomposition into executable actions reaches."""

TASK_PREFIX = "\x00task "
"""Predicate names of reachable task instances in the joins of pass 2 (never a predicate of a domain)."""


class GroundingTooLarge(LimitExceeded):
    """Grounding passed `MAX_GROUND` or `MAX_ALTERNATIVES`, or its deadline."""


class ActionInstance(NamedTuple):
    """An action instance: ``pre``/``neg`` fact masks that must hold / not hold, ``add``/``delete`` masks;
    `more` holds further ``(pre, neg)`` alternatives of a disjunctive (``exists``) precondition."""

    name: str
    args: tuple[str, ...]
    pre: int
    neg: int
    add: int
    delete: int
    more: tuple[tuple[int, int], ...] = ()

    def applicable(self, state: int) -> bool:
        if state & self.pre == self.pre and not state & self.neg:
            return True
        return any(state & p == p and not state & n for p, n in self.more)


class MethodInstance(NamedTuple):
    """A method instance: the task it decomposes (an id), its subtasks (ids) with their labels, in an order
    consistent with the method's (`linear_order`), ordering pairs of positions in that tuple, precondition
    masks, the lifted method's name and the binding (sorted pairs) for the decomposition tree."""

    name: str
    binding: tuple[tuple[str, str], ...]
    task: int
    subtasks: tuple[int, ...]
    labels: tuple[str, ...]
    order: tuple[tuple[int, int], ...]
    pre: int
    neg: int
    totally_ordered: bool


class GroundModel(NamedTuple):
    """The pruned ground problem. Tasks are ids: ``tasks[i]`` is ``(name, args)``; ``action_of[i]`` the
    index of its action for a primitive task (-1 for a compound one), ``methods_of[i]`` its method indices.
    `root` holds the initial network's task ids by label, `root_order` its ordering, `cost` the minimum
    number of actions per task (`INFINITE`: none)."""

    facts: tuple[tuple[str, tuple[str, ...]], ...]
    init: int
    tasks: tuple[tuple[str, tuple[str, ...]], ...]
    action_of: tuple[int, ...]
    actions: tuple[ActionInstance, ...]
    methods: tuple[MethodInstance, ...]
    methods_of: tuple[tuple[int, ...], ...]
    root_labels: tuple[str, ...]
    root: tuple[int, ...]
    root_order: tuple[tuple[int, int], ...]
    cost: tuple[int, ...]
    seconds: float
    totally_ordered: bool

    def size(self) -> dict:
        """The model's size, for reports: facts, actions, methods, tasks."""
        return {"facts": len(self.facts), "actions": len(self.actions), "methods": len(self.methods),
                "tasks": len(self.tasks), "seconds": round(self.seconds, 3)}


class _Instances:
    """Scratch tables of one grounding (nothing at module level)."""

    def __init__(self, deadline: float | None):
        self.count = 0
        self.deadline = deadline

    def tick(self, n: int = 1) -> None:
        self.count += n
        if self.count > MAX_GROUND:
            raise GroundingTooLarge(error("E308", f"grounding passed {MAX_GROUND} instances", Span.unknown()))
        if self.deadline is not None and self.count % 512 == 0 and time.process_time() > self.deadline:
            raise GroundingTooLarge(error("E308", "grounding passed its deadline", Span.unknown()))


def _by_predicate(atoms) -> dict[str, list[tuple[str, ...]]]:
    out: dict[str, list[tuple[str, ...]]] = {}
    for predicate, args in atoms:
        out.setdefault(predicate, []).append(args)
    return out


class _Join:
    """The relaxed join of one schema's literals, evaluated semi-naively: in the first round against the whole
    state; later, once per literal whose predicate gained atoms (`delta`), starting from each new atom (the
    literal's variables bound from it) and joining the other literals against the whole state — every new
    binding uses some new atom, so nothing is missed (a binding found twice is deduplicated by the caller).
    Only literals whose predicate starts with `prefix` are grown (all positive ones when it is empty)."""

    def __init__(self, schema, literals: tuple[Atom, ...], var_types: dict[str, str], prefix: str = ""):
        self.schema, self.literals, self.var_types = schema, literals, var_types
        self.growing = [(j, a, literals[:j] + literals[j + 1:]) for j, a in enumerate(literals)
                        if not a.negated and a.predicate.startswith(prefix)]

    def bindings(self, state: State, typing: Typing, delta: dict[str, list[tuple[str, ...]]] | None):
        if delta is None:
            yield from unify(state, typing, self.literals, self.var_types, {})
            return
        types = self.var_types
        for _, atom, rest in self.growing:
            new = delta.get(atom.predicate)
            if not new:
                continue
            for values in new:
                if len(values) != len(atom.args):
                    continue
                binding: dict[str, str] = {}
                for name, value in zip(atom.args, values):
                    if name in types:
                        if binding.setdefault(name, value) != value or not typing.has_type(value, types[name]):
                            break
                    elif name != value:
                        break
                else:
                    yield from unify(state, typing, rest, types, binding)


def _static_predicates(domain: Domain) -> frozenset[str]:
    fluent = set()
    for op in domain.operators:
        fluent.update(a.predicate for a in op.add)
        fluent.update(a.predicate for a in op.delete)
        fluent.update(e.atom.predicate for e in op.forall)
    return frozenset(p.name for p in domain.predicates if p.name not in fluent)


def _relaxed_literals(pre: tuple[Atom, ...], static: frozenset[str]) -> tuple[Atom, ...]:
    """The literals the relaxed joins test: positive ones, and negative ones on static predicates (exact)."""
    return tuple(a for a in pre if not a.negated) + tuple(a for a in pre if a.negated and a.predicate in static)


def _method_types(domain: Domain, m: Method) -> dict[str, str]:
    types: dict[str, str] = {}
    decl = domain.task_map.get(m.task)
    if decl is not None:
        types.update({v: p.type for v, p in zip(m.task_args, decl.params)})
    types.update({p.name: p.type for p in m.params})
    return types


def _constraints_hold(constraints: tuple[Constraint, ...], binding: Mapping[str, str]) -> bool:
    return all((binding.get(c.left, c.left) == binding.get(c.right, c.right)) != c.negated for c in constraints)


def ground(domain: Domain, network: TaskNetwork, deadline: float | None = None) -> GroundModel:
    """The pruned ground model of `network` in `domain` (see the module docstring); `GroundingTooLarge` past
    `MAX_GROUND`, `MAX_ALTERNATIVES` or the `deadline` (a `time.process_time()` value: CPU seconds)."""
    started = time.process_time()
    budget = _Instances(deadline)
    typing = Typing(domain)
    static = _static_predicates(domain)
    init_atoms = {(a.predicate, tuple(a.args)) for a in domain.init if not a.negated}
    restricted = frozenset(a for aff in domain.affordances for a in aff.actions)

    # ---- pass 1: delete-relaxed reachability of facts and actions (semi-naive: after the first round, every
    # join starts from an atom new in the last round)
    reached: set[tuple[str, tuple[str, ...]]] = set(init_atoms)
    instances: dict[tuple[str, tuple[str, ...]], Operator] = {}
    joins = [_Join(op, _relaxed_literals(op.pre, static), {p.name: p.type for p in op.params})
             for op in domain.operators]
    state = State.from_atoms(reached)
    delta: dict[str, list[tuple[str, ...]]] | None = None
    while True:
        new: set[tuple[str, tuple[str, ...]]] = set()
        for join in joins:
            op = join.schema
            for binding in join.bindings(state, typing, delta):
                if op.constraints and not _constraints_hold(op.constraints, binding):
                    continue
                args = tuple(binding[p.name] for p in op.params)
                if (op.name, args) in instances:
                    continue
                if op.name in restricted and not typing.affords(op.name, args):
                    continue
                budget.tick()
                instances[(op.name, args)] = op
                for a in op.add:
                    fact = (a.predicate, tuple(binding.get(x, x) for x in a.args))
                    if fact not in reached:
                        new.add(fact)
                for e in op.forall:
                    if not e.delete:
                        for fact in _forall_facts(e, binding, typing):
                            if fact not in reached:
                                new.add(fact)
        if not new:
            break
        reached |= new
        state = state.apply(add=new)
        delta = _by_predicate(new)

    # ---- pass 2: bottom-up task reachability (method instances bind every variable by the join), semi-naive
    tasks_reached: set[tuple[str, tuple[str, ...]]] = set(instances)
    state = state.apply(add=[(TASK_PREFIX + name, args) for name, args in instances])
    joins = [_Join(m, _relaxed_literals(m.pre, static) + tuple(Atom(TASK_PREFIX + s.task, s.args) for s in m.subtasks),
                   _method_types(domain, m), TASK_PREFIX) for m in domain.methods]
    method_instances: dict[tuple[str, tuple], tuple[Method, dict[str, str]]] = {}
    delta = None
    while True:
        new_tasks: set[tuple[str, tuple[str, ...]]] = set()
        for join in joins:
            m = join.schema
            for binding in join.bindings(state, typing, delta):
                if m.constraints and not _constraints_hold(m.constraints, binding):
                    continue
                key = (m.name, tuple(sorted(binding.items())))
                if key in method_instances:
                    continue
                budget.tick()
                method_instances[key] = (m, binding)
                task = (m.task, tuple(binding.get(v, v) for v in m.task_args))
                if task not in tasks_reached:
                    new_tasks.add(task)
        if not new_tasks:
            break
        tasks_reached |= new_tasks
        added = [(TASK_PREFIX + name, args) for name, args in new_tasks]
        state = state.apply(add=added)
        delta = _by_predicate(added)

    # ---- pass 3: precise instances over the reachable fluent facts
    fluent_facts = sorted(f for f in reached if f[0] not in static)
    fact_id = {f: k for k, f in enumerate(fluent_facts)}
    truth = _Truth(static, init_atoms, fact_id, typing)
    task_ids: dict[tuple[str, tuple[str, ...]], int] = {}

    def task_id(task: tuple[str, tuple[str, ...]]) -> int:
        k = task_ids.get(task)
        if k is None:
            k = task_ids[task] = len(task_ids)
        return k

    actions: list[ActionInstance] = []
    action_of: dict[int, int] = {}
    op_shapes: dict[str, _Shape] = {}
    # (instances in a canonical order — actions by name and arguments, methods as declared and then by their
    # bindings — so that the model and the searches on it do not depend on the hash seed of strings)
    for (name, args), op in sorted(instances.items(), key=lambda item: item[0]):
        shape = op_shapes.get(name)
        if shape is None:
            shape = op_shapes[name] = _Shape(op, {p.name: p.type for p in op.params}, static, fact_id)
        binding = {p.name: a for p, a in zip(op.params, args)}
        alternatives = shape.precondition(truth, binding)
        if not alternatives:
            continue
        add, delete = shape.effects(binding, typing)
        action_of[task_id((name, args))] = len(actions)
        (pre, neg), more = alternatives[0], tuple(alternatives[1:])
        actions.append(ActionInstance(name, args, pre, neg, add, delete, more))

    methods: list[MethodInstance] = []
    m_shapes: dict[str, _Shape] = {}
    declared = {m.name: k for k, m in enumerate(domain.methods)}
    for _, (m, binding) in sorted(method_instances.items(), key=lambda item: (declared[item[0][0]], item[0][1])):
        shape = m_shapes.get(m.name)
        if shape is None:
            shape = m_shapes[m.name] = _Shape(m, _method_types(domain, m), static, fact_id)
        alternatives = shape.precondition(truth, binding)
        if not alternatives:
            continue
        subs = []
        for task in shape.subtasks(binding):
            if task not in tasks_reached:
                break
            subs.append(task_id(task))
        else:
            head = task_id((m.task, tuple([binding.get(v, v) for v in m.task_args])))
            pairs = tuple(sorted(binding.items()))
            for pre, neg in alternatives:
                budget.tick()
                methods.append(MethodInstance(m.name, pairs, head, tuple(subs), shape.labels, shape.order, pre, neg,
                                              shape.chain))
    root_labels = linear_order(network.labels, network.order)
    root = tuple(task_id((network.alpha[l].name, tuple(network.alpha[l].args))) for l in root_labels)
    position = {l: k for k, l in enumerate(root_labels)}
    root_order = tuple(sorted({(position[a], position[b]) for a, b in network.order}))

    n_tasks = len(task_ids)
    action_index = [-1] * n_tasks
    for tid, k in action_of.items():
        action_index[tid] = k
    cost = _costs(n_tasks, action_index, methods)

    # ---- pass 4: top-down reachability from the network through methods of finite cost
    by_task: list[list[int]] = [[] for _ in range(n_tasks)]
    for k, gm in enumerate(methods):
        if all(cost[s] < INFINITE for s in gm.subtasks):
            by_task[gm.task].append(k)
    keep_task = [False] * n_tasks
    keep_method: list[int] = []
    todo = [t for t in root if cost[t] < INFINITE]          # (a root of infinite cost: no plan, root id -1)
    while todo:
        t = todo.pop()
        if keep_task[t]:
            continue
        keep_task[t] = True
        for k in by_task[t]:
            keep_method.append(k)
            todo.extend(methods[k].subtasks)
    # renumber tasks, actions and methods densely
    new_task = {}
    inv = {v: k for k, v in task_ids.items()}
    for t in range(n_tasks):
        if keep_task[t]:
            new_task[t] = len(new_task)
    kept_actions: list[ActionInstance] = []
    new_action_of = [-1] * len(new_task)
    for t, nt in new_task.items():
        if action_index[t] >= 0:
            new_action_of[nt] = len(kept_actions)
            kept_actions.append(actions[action_index[t]])
    kept_methods = []
    for k in sorted(keep_method):
        gm = methods[k]
        kept_methods.append(gm._replace(task=new_task[gm.task], subtasks=tuple(new_task[s] for s in gm.subtasks)))
    methods_of: list[list[int]] = [[] for _ in range(len(new_task))]
    for k, gm in enumerate(kept_methods):
        methods_of[gm.task].append(k)
    # methods in ascending cost, then as declared (the search tries cheap decompositions first)
    new_cost = [cost[t] for t in sorted(new_task, key=new_task.get)]
    for t, ks in enumerate(methods_of):
        ks.sort(key=lambda k: (sum(new_cost[s] for s in kept_methods[k].subtasks), k))
    task_list = tuple(inv[t] for t in sorted(new_task, key=new_task.get))
    init = 0
    for f in init_atoms:
        k = fact_id.get(f)
        if k is not None:
            init |= 1 << k
    totally = all(gm.totally_ordered for gm in kept_methods) and \
        chain_order(list(root_labels), network.order) is not None
    return GroundModel(tuple(fluent_facts), init, task_list, tuple(new_action_of), tuple(kept_actions),
                       tuple(kept_methods), tuple(tuple(ks) for ks in methods_of), tuple(root_labels),
                       tuple(new_task.get(t, -1) for t in root), root_order, tuple(new_cost),
                       time.process_time() - started, totally)


def _costs(n_tasks: int, action_index: list[int], methods: list[MethodInstance]) -> list[int]:
    """The minimum number of actions of a decomposition of each task: the task-decomposition-graph estimate
    of Bercher et al. (exact when preconditions are ignored), by Knuth's generalisation of Dijkstra's
    algorithm to AND/OR graphs — tasks are settled in increasing cost, a method is costed once all its
    subtasks are settled — so each method is looked at once per subtask."""
    cost = [INFINITE] * n_tasks
    users: list[list[int]] = [[] for _ in range(n_tasks)]
    waiting = [0] * len(methods)
    heap: list[tuple[int, int]] = []
    for k, gm in enumerate(methods):
        waiting[k] = len(gm.subtasks)
        for s in gm.subtasks:
            users[s].append(k)
        if not gm.subtasks:
            heapq.heappush(heap, (0, gm.task))
    for t in range(n_tasks):
        if action_index[t] >= 0:
            heapq.heappush(heap, (1, t))
    settled = [False] * n_tasks
    while heap:
        c, t = heapq.heappop(heap)
        if settled[t]:
            continue
        settled[t] = True
        cost[t] = c
        for k in users[t]:              # (a task used twice by one method is listed twice: counted twice)
            waiting[k] -= 1
            if waiting[k] == 0:
                gm = methods[k]
                if not settled[gm.task]:
                    heapq.heappush(heap, (sum(cost[s] for s in gm.subtasks), gm.task))
    return cost


def _forall_facts(e, binding: Mapping[str, str], typing: Typing):
    names = [p.name for p in e.params]
    for values in product(*(typing.objects_of_type(p.type) for p in e.params)):
        local = dict(binding)
        local.update(zip(names, values))
        yield e.atom.predicate, tuple(local.get(x, x) for x in e.atom.args)


class _Shape:
    """What pass 3 needs of one lifted operator or method, computed once: its plain literals as (predicate,
    argument getter, negated, static), the rest of its precondition, effect getters, and (a method) its
    subtasks in listed order with getters, the ordering on their positions, whether it is totally ordered."""

    def __init__(self, schema, var_types: dict[str, str], static: frozenset[str], fact_id: Mapping):
        self.fact_id = fact_id
        pre = getattr(schema, "pre", ())
        self.literals = tuple((a.predicate, binding_getter(a.args, var_types), a.negated, a.predicate in static)
                              for a in pre)
        self.rest = tuple(schema.constraints) + tuple(schema.quantified)
        if isinstance(schema, Operator):
            self.add = tuple((a.predicate, binding_getter(a.args, var_types)) for a in schema.add)
            self.delete = tuple((a.predicate, binding_getter(a.args, var_types)) for a in schema.delete)
            self.forall = schema.forall
        else:
            labels = linear_order([sub.label for sub in schema.subtasks], schema.order)
            by_label = {sub.label: sub for sub in schema.subtasks}
            self.labels = tuple(labels)
            self.subs = tuple((by_label[l].task, binding_getter(by_label[l].args, var_types)) for l in labels)
            position = {l: k for k, l in enumerate(labels)}
            self.order = tuple(sorted({(position[a], position[b]) for a, b in schema.order
                                       if a in position and b in position}))
            self.chain = len(labels) < 2 or chain_order(list(labels), schema.order) is not None

    def precondition(self, truth: "_Truth", binding: Mapping[str, str]) -> list[tuple[int, int]]:
        """The instance's precondition as alternatives of (pre, neg) masks; [] when it can never hold."""
        pre = neg = 0
        fact_id, init = self.fact_id, truth.init
        for predicate, get, negated, static in self.literals:
            fact = (predicate, get(binding))
            if static:
                if (fact in init) == negated:
                    return []
                continue
            k = fact_id.get(fact)
            if k is None:
                if not negated:
                    return []
                continue
            if negated:
                neg |= 1 << k
            else:
                pre |= 1 << k
        if pre & neg:
            return []
        if not self.rest:
            return [(pre, neg)]
        out = []
        for p, n in truth.conjunction(self.rest, binding):
            if not ((p | pre) & (n | neg)):
                out.append((p | pre, n | neg))
        return out

    def effects(self, binding: Mapping[str, str], typing: Typing) -> tuple[int, int]:
        """(add, delete) masks of an action instance; an atom both deleted and added is added."""
        fact_id = self.fact_id
        add = delete = 0
        for predicate, get in self.add:
            k = fact_id.get((predicate, get(binding)))
            if k is not None:
                add |= 1 << k
        for predicate, get in self.delete:
            k = fact_id.get((predicate, get(binding)))
            if k is not None:
                delete |= 1 << k
        for e in self.forall:
            for fact in _forall_facts(e, binding, typing):
                k = fact_id.get(fact)
                if k is not None:
                    if e.delete:
                        delete |= 1 << k
                    else:
                        add |= 1 << k
        return add, delete & ~add

    def subtasks(self, binding: Mapping[str, str]):
        for task, get in self.subs:
            yield task, get(binding)


class _Truth:
    """Ground preconditions as alternatives of ``(pre, neg)`` masks; static literals decided on the spot."""

    def __init__(self, static: frozenset[str], init: set, fact_id: Mapping, typing: Typing):
        self.static, self.init, self.fact_id, self.typing = static, init, fact_id, typing

    def conjunction(self, conditions, binding: Mapping[str, str]) -> list[tuple[int, int]]:
        alternatives = [(0, 0)]
        for c in conditions:
            choices = self.condition(c, binding)
            if not choices:
                return []
            if choices == [(0, 0)]:
                continue
            alternatives = [(p | q, n | m) for p, n in alternatives for q, m in choices if not ((p | q) & (n | m))]
            if not alternatives:
                return []
            if len(alternatives) > MAX_ALTERNATIVES:
                raise GroundingTooLarge(error("E308", f"a precondition with more than {MAX_ALTERNATIVES} "
                                                      f"alternatives", Span.unknown()))
        return alternatives

    def condition(self, c, binding: Mapping[str, str]) -> list[tuple[int, int]]:
        if isinstance(c, Atom):
            fact = (c.predicate, tuple(binding.get(x, x) for x in c.args))
            if c.predicate in self.static:
                return [(0, 0)] if (fact in self.init) != c.negated else []
            k = self.fact_id.get(fact)
            if k is None:                       # never reachable: false, and its negation true
                return [(0, 0)] if c.negated else []
            return [(0, 1 << k)] if c.negated else [(1 << k, 0)]
        if isinstance(c, Constraint):
            return [(0, 0)] if _constraints_hold((c,), binding) else []
        return self.quantified(c, binding)

    def quantified(self, q: Quantified, binding: Mapping[str, str]) -> list[tuple[int, int]]:
        names = [p.name for p in q.params]
        out: list[tuple[int, int]] = [] if q.quantifier == "exists" else [(0, 0)]
        for values in product(*(self.typing.objects_of_type(p.type) for p in q.params)):
            local = dict(binding)
            local.update(zip(names, values))
            inner = self.conjunction(q.conditions, local)
            if q.quantifier == "exists":
                if (0, 0) in inner:
                    return [(0, 0)]
                out.extend(x for x in inner if x not in out)
                if len(out) > MAX_ALTERNATIVES:
                    raise GroundingTooLarge(error("E308", f"an exists with more than {MAX_ALTERNATIVES} "
                                                          f"alternatives", Span.unknown()))
            else:
                if not inner:
                    return []
                out = [(p | a, n | b) for p, n in out for a, b in inner if not ((p | a) & (n | b))]
                if not out:
                    return []
                if len(out) > MAX_ALTERNATIVES:
                    raise GroundingTooLarge(error("E308", f"a forall with more than {MAX_ALTERNATIVES} "
                                                          f"alternatives", Span.unknown()))
        return out


def describe(model: GroundModel) -> Callable[[int], str]:
    """``task id → "name(a, b)"`` for messages."""
    def show(t: int) -> str:
        name, args = model.tasks[t][0], model.tasks[t][1]
        return f"{name}({', '.join(args)})"
    return show
