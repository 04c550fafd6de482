"""Partial-order forward decomposition (seed 000, Section V.B; Ghallab, Nau & Traverso's PFD).

A search node is a state and a task network. Its successors: pick a task with no predecessor in ≺; a
primitive one is applied to the state (if applicable) and removed; a compound one is replaced by each method
under each binding of its variables that satisfies the method's preconditions in the current state
(Definition 5). Every unconstrained task is a choice point, so the steps of unordered subtasks interleave.
The search is depth-first with backtracking and stops at the first empty network (`find_plan`) or keeps
going (`iter_plans`).

Termination: HTN planning with recursion is undecidable in general, so the search is bounded by
`MAX_NODES` and `MAX_DEPTH` (raised by the caller, ``--max-nodes`` / ``--max-depth``) and cuts loops of
identical (state, network) pairs (`dsl.htn.canon.network_key`). `find_plan` keeps every pair it has expanded
(graph search: a pair seen before either led to a plan or to none), as a 64-bit hash of the pair (a network
is as large as itself; a collision could only prune a branch, and every plan found is verified); `iter_plans` cuts only pairs repeated on
the current branch without an action in between, so that distinct plans are not lost, and explores
decompositions done at the same state in one canonical order (by task creation), since decompositions
of distinct tasks at one state commute.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Iterator, Mapping

from dsl.core import LimitExceeded, MgError, Span, error
from dsl.core import Domain, Method
from dsl.core import TaskInstance, TaskNetwork
from dsl.htn.canon import parts_key
from dsl.htn.decompose import decompose_parts
from dsl.htn.compiled import CompiledOperator, compile_domain
from dsl.htn.ground import Probe, check_action, quantified_holds, run_join, show_condition, show_literal
from dsl.htn.result import Failure, GroundAction, Plan, build_tree, linear_order
from dsl.htn.depth_first import depth_first
from dsl.htn.budget import CHECK_EVERY, BudgetExhausted, BudgetMeter, SearchBudget
from dsl.htn.sequential import run_sequential, sequential_order
from dsl.htn.state import State

MAX_NODES = 200_000
"""Search nodes (actions applied plus decompositions made) before the search gives up with "no plan within
N nodes". Recursive HTN domains can have unbounded search spaces; 200,000 nodes take seconds to a minute in
CPython (more when the network keeps growing) and solve the shipped domains and 40-block blocks worlds with
room to spare. ``--max-nodes``."""

MAX_DEPTH = 10_000
"""Steps on one branch (actions plus decompositions): cuts recursion that grows the network forever without
repeating a (state, network) pair. Also bounds the memory of one branch. ``--max-depth``."""


MAX_MEMORY_MB = 4096
"""Resident memory of the process (MiB) past which a search stops with E306, checked every few thousand nodes:
well under a development machine's memory, so that two planners side by side never take it down, and far
above what the IPC 2020 problems need. ``--max-memory``."""


COPIED_CHECK = 1_000_000
"""Tasks and ordering pairs copied into new networks between two looks at the memory, besides every few
hundred nodes (large partial-order networks make a few nodes take much memory)."""


@dataclass(frozen=True)
class Limits:
    """The budget of one planning call: nodes, steps on a branch (the depth-first search), a deadline
    (a `time.process_time()` value: CPU seconds, which a loaded machine does not eat; None: none) and a ceiling on the process's resident memory in bytes."""

    max_nodes: int = MAX_NODES
    max_depth: int = MAX_DEPTH
    deadline: float | None = None
    max_memory: int | None = MAX_MEMORY_MB << 20


class NoPlan(MgError):
    """No plan exists within the search (or none at all); `failure` is the deepest failure found."""

    def __init__(self, message: str, failure: Failure | None, notes: tuple[str, ...] = (),
                 span: Span | None = None):
        self.failure = failure
        super().__init__(error("E302", message, span or Span.unknown(), *notes))


class PlanLimitExceeded(LimitExceeded):
    """A limit was reached before a plan was found — `which` is ``"nodes"`` (E303), ``"memory"`` (E306) or
    ``"time"`` (E307); `failure` is the deepest failure so far."""

    def __init__(self, message: str, failure: Failure | None, notes: tuple[str, ...] = (),
                 span: Span | None = None, which: str = "nodes"):
        self.failure = failure
        self.which = which
        super().__init__(error(LIMIT_CODES[which], message, span or Span.unknown(), *notes))


LIMIT_CODES = {"nodes": "E303", "memory": "E306", "time": "E307"}
"""The diagnostic code of each limit."""


class _Node:
    """A search node: the state and the network's parts ``(T, α, ≺)``, with the branch that led here."""

    __slots__ = ("state", "labels", "alpha", "order", "plan", "length", "events", "branch", "nbranch",
                 "depth", "last", "next_id")

    def __init__(self, state: State, labels: tuple, alpha: dict, order: frozenset, plan, length: int,
                 events, branch, nbranch: int, depth: int, last, next_id: int):
        self.state, self.labels, self.alpha, self.order = state, labels, alpha, order
        self.plan = plan            # cons list ((name, args), rest)
        self.length = length        # actions in `plan`
        self.events = events        # cons list of search events (for the tree)
        self.branch = branch        # cons list of (task, method name): "task by method" in failures
        self.nbranch = nbranch      # length of `branch`
        self.depth = depth
        self.last = last            # `_rank` of the task decomposed at this same state (canonical order)
        self.next_id = next_id      # fresh task symbols on this branch are ``<subtask label>@<id>``


def _cons_list(cons: tuple | None) -> list:
    out = []
    while cons is not None:
        out.append(cons[0])
        cons = cons[1]
    out.reverse()
    return out


_CompiledOperator = CompiledOperator     # the name this module used to define


_NO_PRUNE = (-2, "")
"""`_Node.last` after a decomposition by a method without subtasks: the node is keyed like any node after a
decomposition, but no task is skipped by the canonical order, because such a decomposition can make ready a
task that was not ready before it (its successors lose their last predecessor), and the commutation argument
of the canonical order holds only for tasks that were already ready."""


class _Search:
    """One search over one problem; scratch state lives here, never at module level."""

    def __init__(self, domain: Domain, network: TaskNetwork, limits: Limits, init: State | None,
                 sequential: bool = True):
        compiled = compile_domain(domain)
        # the totally ordered search (`dsl.htn.sequential`) when it applies and is not turned off
        self.chain = sequential_order(compiled, network) if sequential else None
        self.domain = domain
        self.network = network
        self.limits = limits
        self.typing = compiled.typing
        self.init = init if init is not None else compiled.init
        self.nodes = 0
        self._best_rank: tuple[int, int, int] | None = None
        self._best_make: Callable[[], Failure] | None = None
        self._best: Failure | None = None
        self.depth_cut = False
        self.ops = compiled.ops
        self.methods = compiled.methods
        self.method_map = compiled.method_map
        self._restricted = compiled.restricted
        self._listed: dict[str, tuple[str, ...]] = {}
        self._next_check = CHECK_EVERY
        self._meter: BudgetMeter | None = None      # (made at the first look: a portfolio sets max_memory first)
        self._copied = 0
        self.pause_at = limits.max_nodes + 1       # (no pause unless a portfolio sets one)
        self.pause_time: float | None = None      # a `time.process_time()` value: pause past it too
        self.max_memory = limits.max_memory         # (a portfolio gives this search a part of it)

    # ------------------------------------------------------------------ failures

    def deeper(self, node: _Node) -> bool:
        """Would a failure at `node` be deeper than the deepest so far? (Checked before describing it.)"""
        return self._best_rank is None or (node.length, node.nbranch, node.depth) > self._best_rank

    def fail(self, node: _Node, make: Callable[[], Failure]) -> None:
        """Keep the failure at `node` if it is the deepest so far; it is built only when reported."""
        rank = (node.length, node.nbranch, node.depth)
        if self._best_rank is None or rank > self._best_rank:
            self._best_rank, self._best_make, self._best = rank, make, None

    @property
    def best(self) -> Failure | None:
        if self._best is None and self._best_make is not None:
            self._best = self._best_make()
        return self._best

    @staticmethod
    def _failure(node: _Node, kind: str, task: TaskInstance, message: str, **kw) -> Callable[[], Failure]:
        """A maker of the failure at `node` (it refers to no search, so no reference cycle keeps one alive)."""
        return lambda: Failure(kind, task, message, branch=tuple(f"{t} by {m}" for t, m in _cons_list(node.branch)),
                               done=tuple(GroundAction(n, a) for n, a in _cons_list(node.plan)), depth=node.depth,
                               **kw)

    # ------------------------------------------------------------------ successors

    def ready(self, node: _Node) -> tuple[list[str], list[str]]:
        """The tasks without predecessor: (primitive ones, compound ones), in network order."""
        ops = self.ops
        alpha = node.alpha
        primitive: list[str] = []
        compound: list[str] = []
        if node.order:
            has_pred = {b for _, b in node.order}
            for l in node.labels:
                if l not in has_pred:
                    (primitive if alpha[l].name in ops else compound).append(l)
        else:
            for l in node.labels:
                (primitive if alpha[l].name in ops else compound).append(l)
        return primitive, compound

    def successors(self, node: _Node, canonical_order: bool,
                   ready: tuple[list[str], list[str]] | None = None) -> Iterator[_Node]:
        primitive, compound = ready if ready is not None else self.ready(node)
        alpha = node.alpha
        for label in primitive:                     # primitives first
            child = self._step(node, label, alpha[label])
            if child is not None:
                yield child
        for label in compound:
            if canonical_order and node.last is not None and _rank(label) <= node.last:
                continue
            yield from self._decompose(node, label, alpha[label])

    def _step(self, node: _Node, label: str, task: TaskInstance) -> _Node | None:
        """The node after executing primitive task `label`, or None (failure noted) when it is not applicable."""
        cop = self.ops[task.name]
        if not cop.applicable(node.state, self.typing, task.args):
            if self.deeper(node):
                self._explain_action(node, task)
            return None
        alpha = node.alpha.copy()
        del alpha[label]
        labels = node.labels
        i = labels.index(label)
        order = node.order
        if order:
            order = frozenset([p for p in order if p[0] != label])
        length = node.length
        return _Node(cop.apply(node.state, task.args), labels[:i] + labels[i + 1:], alpha, order,
                     ((task.name, task.args), node.plan), length + 1,
                     (("a", label, length), node.events), node.branch, node.nbranch, node.depth + 1, None,
                     node.next_id)

    def _explain_action(self, node: _Node, task: TaskInstance) -> None:
        op = self.domain.operator_map[task.name]
        problem = check_action(node.state, self.typing, op, task.args)
        if problem is None:
            return
        kind = "affordance" if "afford" in problem.reason else (
            "precondition" if problem.literal is not None else "argument")
        literal = problem.literal and show_literal(problem.literal, dict(zip((p.name for p in op.params), task.args)))
        span = problem.literal.span if problem.literal is not None else (
            self._affordance_span(op.name) if kind == "affordance" else op.span)
        self.fail(node, self._failure(node, kind, task, f"{task} is not applicable: {problem.reason}",
                                      literal=literal, span=span))

    def _affordance_span(self, action: str) -> Span:
        return next((a.span for a in self.domain.affordances if action in a.actions), self.domain.span)

    def _decompose(self, node: _Node, label: str, task: TaskInstance) -> Iterator[_Node]:
        state = node.state
        for cm, binding in self.bindings(node, task):
            method = cm.method
            fresh, next_id = _fresh_labels(node.alpha, method, node.next_id)
            labels, alpha, order = decompose_parts(node.labels, node.alpha, node.order, label, method,
                                                   binding, fresh)
            # a partial-order network is copied per node and can grow fast (every new subtask inherits every
            # ordering of the task it refines): the memory is looked at when much has been copied
            self._copied += len(order) + len(labels)
            if self._copied > COPIED_CHECK:
                self._copied = 0
                self._next_check = self.nodes
            event = ("d", label, method.name, binding, node.length, fresh, alpha)
            yield _Node(state, labels, alpha, order, node.plan, node.length, (event, node.events),
                        ((task, method.name), node.branch), node.nbranch + 1, node.depth + 1,
                        _rank(label) if method.subtasks else _NO_PRUNE, next_id)

    def bindings(self, node, task: TaskInstance) -> Iterator[tuple]:
        """``(compiled method, binding)`` for each way of decomposing `task` at `node`'s state, methods in
        declaration order, bindings in join order; each failure on the way is noted (`fail`). Both search
        loops (partial-order here, totally ordered in `dsl.htn.sequential`) decompose through this."""
        methods = self.methods.get(task.name, ())
        if not methods:
            if self.deeper(node):
                decl = self.domain.task_map.get(task.name)
                self.fail(node, self._failure(node, "no-method", task, f"no method decomposes {task}",
                                              span=decl.span if decl else None))
            return
        typing = self.typing
        state = node.state
        for cm in methods:
            method = cm.method
            head = {} if not cm.head and not task.args else cm.bind_head(task.args, typing)
            if isinstance(head, str):
                if self.deeper(node):
                    self.fail(node, self._failure(node, "argument", task, head, method=method.name,
                                                  span=method.span))
                continue
            found = False
            refused = None              # a quantified precondition that refused a binding
            for binding in run_join(cm.steps, 0, state, typing, head):
                if method.constraints and not _constraints_hold(method, binding):
                    continue
                if method.quantified:
                    refused = next((q for q in method.quantified if not quantified_holds(q, state, typing, binding)),
                                   None)
                    if refused is not None:
                        if self.deeper(node):
                            text = show_condition(refused, binding)
                            self.fail(node, self._failure(
                                node, "method", task, f"{task} cannot use method {method.name}: precondition "
                                                      f"{text} does not hold", literal=text, method=method.name,
                                span=refused.span))
                        continue
                found = True
                if cm.restricted_subtasks:
                    refusal = self._affordance_refusal(method, binding)
                    if refusal is not None:
                        if self.deeper(node):
                            self.fail(node, self._failure(node, "affordance", task, refusal[0], method=method.name,
                                                          span=refusal[1]))
                        continue
                yield cm, binding
            if not found and refused is None and self.deeper(node):
                self.fail(node, self._method_failure(node, task, cm, head))

    def _method_failure(self, node: _Node, task: TaskInstance, cm, head: dict) -> Callable[[], Failure]:
        """Why no binding of the method holds, found (when reported) by unifying again with a `Probe`: the state
        is immutable, so the second unification sees what the first one saw. (The maker refers to the search's
        typing, not to the search, which keeps it: no reference cycle.)"""
        typing, failure = self.typing, self._failure

        def make() -> Failure:
            method = cm.method
            probe = Probe()
            for _ in run_join(cm.steps, 0, node.state, typing, dict(head), probe):
                pass
            literal = probe.literal
            text = show_literal(literal, probe.binding) if literal is not None else None
            why = f"precondition {text} of method {method.name} does not hold" if text else \
                f"no binding of method {method.name}'s variables"
            return failure(node, "method", task, f"{task} cannot use method {method.name}: {why}",
                           literal=text, method=method.name,
                           span=literal.span if literal is not None else method.span)()
        return make

    def _affordance_refusal(self, method: Method, binding: Mapping[str, str]) -> tuple[str, Span] | None:
        if not self._restricted:
            return None
        for sub in method.subtasks:
            if sub.task in self._restricted:
                args = tuple(binding.get(a, a) for a in sub.args)
                if not self.typing.affords(sub.task, args):
                    kind = self.typing.object_type(args[0])
                    return (f"method {method.name} needs {sub.task}({', '.join(args)}), "
                            f"but {kind} {args[0]} does not afford {sub.task}", sub.span)
        return None

    # ------------------------------------------------------------------ driver

    def root(self) -> _Node:
        n = self.network
        return _Node(self.init, n.labels, dict(n.alpha), n.order, None, 0, None, None, 0, 0, None, 0)

    def admit(self, node, max_length: int | None, primitives: Callable[[object], int]) -> bool:
        """Count a new node and apply the limits; False when the branch ends at it (too deep, or — with
        `max_length` — more actions done and still to do, ``primitives(node)``, than allowed). Both search
        loops admit their nodes through this."""
        self.nodes += 1
        if self.nodes > self.limits.max_nodes:
            self.limit_exceeded()
        if self.nodes >= self._next_check:
            self._next_check = self.nodes + CHECK_EVERY
            if self._meter is None:
                self._meter = BudgetMeter(SearchBudget(self.limits.max_nodes, self.limits.deadline, self.max_memory))
            try:
                if self._meter.check(self.nodes, self.pause_time):
                    self.pause_at = self.nodes          # the slice's CPU time is spent: pause (see `run`)
            except BudgetExhausted as exc:
                self.limit_exceeded(exc.which)
        if node.depth > self.limits.max_depth:
            self.depth_cut = True
            self.fail(node, self._failure(node, "depth", TaskInstance("search"),
                                          f"branch longer than {self.limits.max_depth} steps"))
            return False
        return max_length is None or node.length + primitives(node) <= max_length

    def run(self, enumerate_all: bool, max_length: int | None) -> Iterator[Plan | None]:
        """Depth-first search, yielding each plan found (as a `Plan` not yet verified), and None at each pause:
        when `nodes` reaches `pause_at`, or `pause_time` has passed (looked at every few hundred nodes), both
        set by a portfolio."""
        if self.chain is not None:
            yield from run_sequential(self, self.chain, enumerate_all, max_length)
            return
        seen: set = set()
        on_path: dict = {}
        stack: list[tuple[_Node, Iterator[_Node], object]] = []
        ops = self.ops

        def primitives(node: _Node) -> int:
            return sum(1 for t in node.alpha.values() if t.name in ops)

        def admit(node: _Node) -> bool:
            return self.admit(node, max_length, primitives)

        def enter(node: _Node) -> None:
            while True:
                key = None
                # Every loop of the search graph contains a decomposition (an action shrinks the network), so
                # keying the nodes that follow decompositions is enough to cut every loop.
                if node.last is not None or node.depth == 0:
                    if enumerate_all:
                        key = (node.length, node.state, parts_key(node.labels, node.alpha, node.order))
                        if key in on_path:
                            return
                    else:
                        # (the key's 64-bit hash: a network's key is as large as the network, and a collision
                        # could only prune a branch — every plan is still verified)
                        key = hash((node.state, parts_key(node.labels, node.alpha, node.order)))
                        if key in seen:
                            return
                        seen.add(key)
                ready = self.ready(node)
                primitive, compound = ready
                if len(primitive) == 1 and not compound:
                    # A forced step: one successor at most, so the node need not stay on the stack. (A loop
                    # through it contains an action; iter_plans cuts only loops without one.)
                    child = self._step(node, primitive[0], node.alpha[primitive[0]])
                    if child is None or not admit(child):
                        return
                    node = child
                    continue
                if enumerate_all and key is not None:
                    on_path[key] = True
                stack.append((node, self.successors(node, enumerate_all, ready) if node.labels else None, key))
                return

        enter(self.root())
        yield from depth_first(stack, on_path, admit, enter, self.result, self)



    def result(self, node: _Node) -> Plan:
        """The plan and its decomposition tree, from the events of the branch that reached `node`."""
        decompositions: dict[str, tuple] = {}
        steps: dict[str, int] = {}
        events = node.events
        while events is not None:
            event = events[0]
            if event[0] == "d":
                decompositions[event[1]] = event
            else:
                steps[event[1]] = event[2]
            events = events[1]
        methods = self.method_map

        def expand(symbol: str):
            d = decompositions.get(symbol)
            if d is None:
                return None
            _, _, name, binding, at, fresh, alpha = d      # `alpha`: the network right after it
            return name, tuple(sorted(binding.items())), at, \
                [(fresh[label], label, alpha[fresh[label]]) for label in listed(name)]

        def listed(name: str) -> tuple[str, ...]:
            """The method's subtask labels in an order consistent with its ordering (as the tree lists them)."""
            labels = self._listed.get(name)
            if labels is None:
                m = methods[name]
                labels = self._listed[name] = linear_order([s.label for s in m.subtasks], m.order)
            return labels

        network = self.network
        roots = build_tree([(l, l, network.alpha[l]) for l in linear_order(network.labels, network.order)],
                           expand, steps)
        actions = tuple([GroundAction(name, args) for name, args in _cons_list(node.plan)])
        return Plan(actions, roots, network, False, self.nodes)

    def limit_exceeded(self, which: str = "nodes") -> None:
        notes = (f"deepest failure: {self.best.describe()}",) if self.best else ()
        limits = self.limits if self.max_memory == self.limits.max_memory else \
            Limits(self.limits.max_nodes, self.limits.max_depth, self.limits.deadline, self.max_memory)
        raise PlanLimitExceeded(limit_message(which, limits, self.network), self.best, notes,
                                Span.unknown(self.domain.source), which)

    def no_plan(self) -> NoPlan:
        target = _show_network(self.network)
        if self.best is None:
            return NoPlan(f"no plan for {target}", None, span=Span.unknown(self.domain.source))
        span = self.best.span if self.best.span is not None and self.best.span.file != "<unknown>" else \
            Span.unknown(self.domain.source)
        prefix = f"no plan within depth {self.limits.max_depth} for {target} (raise it with --max-depth)" \
            if self.depth_cut else f"no plan for {target}"
        return NoPlan(f"{prefix}: {self.best.describe()}", self.best, span=span)


def _constraints_hold(method: Method, binding: Mapping[str, str]) -> bool:
    """Every ``x == y`` / ``x != y`` of the method under a complete binding."""
    return all((binding.get(c.left, c.left) == binding.get(c.right, c.right)) != c.negated
               for c in method.constraints)


def _fresh_labels(alpha: Mapping[str, TaskInstance], method: Method, next_id: int) -> tuple[dict[str, str], int]:
    """Fresh task symbols ``label@id`` for the method's subtasks, unique on the branch (ids only grow).

    Short symbols keep hashing and comparing them O(1) however deep the recursion goes (path-like symbols
    such as `decompose`'s default ``g.rest.rest…`` grow with the depth)."""
    out: dict[str, str] = {}
    for sub in method.subtasks:
        fresh = f"{sub.label}@{next_id}"
        next_id += 1
        while fresh in alpha:
            fresh = f"{sub.label}@{next_id}"
            next_id += 1
        out[sub.label] = fresh
    return out, next_id


def _rank(label: str) -> tuple[int, str]:
    """Creation order of a task symbol: generated ``x@id`` by id, the network's own symbols first, by name.

    A subtask is always created after the task it refines, so decompositions sorted by rank are in a valid
    order; `iter_plans` explores decompositions done at one state only in increasing rank."""
    head, sep, tail = label.rpartition("@")
    if sep and tail.isdigit():
        return int(tail), label
    return -1, label


def _show_network(network: TaskNetwork) -> str:
    shown = ", ".join(str(network.alpha[l]) for l in network.labels[:SHOWN_TASKS]) or "the empty network"
    more = len(network.labels) - SHOWN_TASKS
    return shown + (f" and {more} more task(s)" if more > 0 else "")


SHOWN_TASKS = 8
"""Tasks of the network a failure message names (the rest are counted): messages stay short."""


def limit_message(which: str, limits: Limits, network: TaskNetwork) -> str:
    """The message of a limit reached before any plan (E303, E306, E307), naming the option that raises it."""
    target = _show_network(network)
    if which == "memory":
        mb = (limits.max_memory or 0) >> 20
        return f"no plan within the memory limit of {mb} MiB for {target} (raise it with --max-memory)"
    if which == "time":
        return f"no plan within the time limit for {target} (raise it with --timeout)"
    return f"no plan within {limits.max_nodes} nodes for {target} (raise the limit with --max-nodes)"
