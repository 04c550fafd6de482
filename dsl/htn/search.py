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
(graph search: a pair seen before either led to a plan or to none); `iter_plans` cuts only pairs repeated on
the current branch without an action in between, so that distinct plans are not lost, and explores
decompositions done at the same state in one canonical order (their labels increase), since decompositions
of distinct tasks at one state commute.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, Mapping

from ..diagnostics import LimitExceeded, MgError, Span, error
from ..ir import Domain, Method
from ..network import TaskInstance, TaskNetwork
from .canon import network_key
from .decompose import decompose, subtask_labels
from .ground import Probe, Typing, apply_action, check_action, show_literal, unify
from .result import Decomposition, Failure, GroundAction, Plan, build_tree
from .state import State

MAX_NODES = 200_000
"""Search nodes (actions applied plus decompositions made) before the search gives up with "no plan within
N nodes". Recursive HTN domains can have unbounded search spaces; 200,000 nodes take a few seconds in
CPython and solve the shipped domains and 40-block blocks worlds with room to spare. ``--max-nodes``."""

MAX_DEPTH = 10_000
"""Steps on one branch (actions plus decompositions): cuts recursion that grows the network forever without
repeating a (state, network) pair. Also bounds the memory of one branch. ``--max-depth``."""


@dataclass(frozen=True)
class Limits:
    max_nodes: int = MAX_NODES
    max_depth: int = MAX_DEPTH


class NoPlan(MgError):
    """No plan exists within the search (or none at all); `failure` is the deepest failure found."""

    def __init__(self, message: str, failure: Failure | None, notes: tuple[str, ...] = (),
                 span: Span | None = None):
        self.failure = failure
        super().__init__(error("E302", message, span or Span.unknown(), *notes))


class PlanLimitExceeded(LimitExceeded):
    """The node limit was reached before a plan was found; `failure` is the deepest failure so far."""

    def __init__(self, message: str, failure: Failure | None, notes: tuple[str, ...] = (),
                 span: Span | None = None):
        self.failure = failure
        super().__init__(error("E303", message, span or Span.unknown(), *notes))


@dataclass(frozen=True)
class _Node:
    state: State
    network: TaskNetwork
    plan: tuple | None          # cons list (GroundAction, rest)
    length: int                 # actions in `plan`
    events: tuple | None        # cons list of search events (for the tree)
    branch: tuple | None        # cons list of "task by method" strings
    depth: int
    last: str | None            # label decomposed at this same state (iter_plans' canonical order)


def _cons_list(cons: tuple | None) -> list:
    out = []
    while cons is not None:
        out.append(cons[0])
        cons = cons[1]
    out.reverse()
    return out


class _Search:
    """One search over one problem; scratch state lives here, never at module level."""

    def __init__(self, domain: Domain, network: TaskNetwork, limits: Limits, init: State | None):
        self.domain = domain
        self.network = network
        self.limits = limits
        self.typing = Typing(domain)
        self.init = init if init is not None else State.from_atoms(
            (a.predicate, tuple(a.args)) for a in domain.init if not a.negated)
        self.nodes = 0
        self.best: Failure | None = None
        self.depth_cut = False
        self._var_types: dict[str, dict[str, str]] = {}

    # ------------------------------------------------------------------ failures

    def fail(self, node: _Node, failure: Failure) -> None:
        if self.best is None or failure.rank() > self.best.rank():
            self.best = failure

    def _failure(self, node: _Node, kind: str, task: TaskInstance, message: str, **kw) -> Failure:
        return Failure(kind, task, message, branch=tuple(_cons_list(node.branch)),
                       done=tuple(_cons_list(node.plan)), depth=node.depth, **kw)

    # ------------------------------------------------------------------ successors

    def var_types(self, method: Method) -> dict[str, str]:
        if method.name not in self._var_types:
            types: dict[str, str] = {}
            decl = self.domain.task_map.get(method.task)
            if decl is not None:
                for var, p in zip(method.task_args, decl.params):
                    types[var] = p.type
            types.update({p.name: p.type for p in method.params})
            self._var_types[method.name] = types
        return self._var_types[method.name]

    def successors(self, node: _Node, canonical_order: bool) -> Iterator[_Node]:
        network = node.network
        has_pred = {b for _, b in network.order}
        ready = [l for l in network.labels if l not in has_pred]
        ops = self.domain.operator_map
        ready.sort(key=lambda l: network.alpha[l].name not in ops)   # primitives first (stable)
        for label in ready:
            task = network.alpha[label]
            if task.name in ops:
                yield from self._apply(node, label, task)
            elif canonical_order and node.last is not None and label <= node.last:
                continue
            else:
                yield from self._decompose(node, label, task)

    def _apply(self, node: _Node, label: str, task: TaskInstance) -> Iterator[_Node]:
        op = self.domain.operator_map[task.name]
        problem = check_action(node.state, self.typing, op, task.args)
        if problem is not None:
            kind = "affordance" if "afford" in problem.reason else (
                "precondition" if problem.literal is not None else "argument")
            self.fail(node, self._failure(node, kind, task, f"{task} is not applicable: {problem.reason}",
                                          literal=problem.literal and show_literal(
                                              problem.literal, dict(zip((p.name for p in op.params), task.args)))))
            return
        action = GroundAction(task.name, task.args)
        yield _Node(apply_action(node.state, op, task.args), _remove(node.network, label),
                    (action, node.plan), node.length + 1, (("a", label, node.length), node.events),
                    node.branch, node.depth + 1, None)

    def _decompose(self, node: _Node, label: str, task: TaskInstance) -> Iterator[_Node]:
        methods = self.domain.methods_by_task.get(task.name, ())
        if not methods:
            self.fail(node, self._failure(node, "no-method", task, f"no method decomposes {task}"))
            return
        for method in methods:
            var_types = self.var_types(method)
            head = _bind_head(method, task, var_types, self.typing)
            if isinstance(head, str):
                self.fail(node, self._failure(node, "argument", task, head, method=method.name))
                continue
            probe = Probe()
            found = False
            for binding in unify(node.state, self.typing, method.pre, var_types, head, probe):
                found = True
                refusal = self._affordance_refusal(method, binding)
                if refusal is not None:
                    self.fail(node, self._failure(node, "affordance", task, refusal, method=method.name))
                    continue
                fresh = subtask_labels(node.network, label, method)
                network = decompose(node.network, label, method, binding, fresh)
                bound = tuple(sorted(binding.items()))
                children = tuple((s.label, fresh[s.label]) for s in method.subtasks)
                born = tuple((fresh[s.label], network.alpha[fresh[s.label]]) for s in method.subtasks)
                event = ("d", Decomposition(label, method.name, bound, node.length, children), born)
                yield _Node(node.state, network, node.plan, node.length, (event, node.events),
                            (f"{task} by {method.name}", node.branch), node.depth + 1, label)
            if not found:
                literal = probe.literal
                text = show_literal(literal, probe.binding) if literal is not None else None
                why = f"precondition {text} of method {method.name} does not hold" if text else \
                    f"no binding of method {method.name}'s variables"
                self.fail(node, self._failure(node, "method", task, f"{task} cannot use method {method.name}: {why}",
                                              literal=text, method=method.name))

    def _affordance_refusal(self, method: Method, binding: Mapping[str, str]) -> str | None:
        ops = self.domain.operator_map
        for sub in method.subtasks:
            if sub.task in ops:
                args = tuple(binding.get(a, a) for a in sub.args)
                if not self.typing.affords(sub.task, args):
                    kind = self.typing.object_type(args[0])
                    return (f"method {method.name} needs {sub.task}({', '.join(args)}), "
                            f"but {kind} {args[0]} does not afford {sub.task}")
        return None

    # ------------------------------------------------------------------ driver

    def root(self) -> _Node:
        return _Node(self.init, self.network, None, 0, None, None, 0, None)

    def run(self, enumerate_all: bool, max_length: int | None) -> Iterator[Plan]:
        """Depth-first search, yielding each plan found (as a `Plan` not yet verified)."""
        seen: set = set()
        on_path: dict = {}
        root = self.root()
        stack: list[tuple[_Node, Iterator[_Node], object]] = []

        def enter(node: _Node) -> bool:
            key = (node.state, network_key(node.network)) if not enumerate_all else \
                (node.length, node.state, network_key(node.network))
            if enumerate_all:
                if key in on_path:
                    return False
                on_path[key] = True
            else:
                if key in seen:
                    return False
                seen.add(key)
            stack.append((node, self.successors(node, enumerate_all), key))
            return True

        enter(root)
        while stack:
            node, children, key = stack[-1]
            if not node.network.labels:
                stack.pop()
                on_path.pop(key, None)
                yield self.result(node)
                continue
            child = next(children, None)
            if child is None:
                stack.pop()
                on_path.pop(key, None)
                continue
            self.nodes += 1
            if self.nodes > self.limits.max_nodes:
                self.limit_exceeded()
            if child.depth > self.limits.max_depth:
                self.depth_cut = True
                self.fail(child, self._failure(child, "depth", TaskInstance("search"),
                                               f"branch longer than {self.limits.max_depth} steps"))
                continue
            if max_length is not None and child.length + _primitive_count(self.domain, child.network) > max_length:
                continue
            enter(child)

    def result(self, node: _Node) -> Plan:
        decompositions: dict[str, Decomposition] = {}
        steps: dict[str, int] = {}
        alphas: dict[str, TaskInstance] = dict(self.network.alpha)
        events = _cons_list(node.events)
        for event in events:
            if event[0] == "d":
                decompositions[event[1].label] = event[1]
                alphas.update(event[2])
            else:
                steps[event[1]] = event[2]
        actions = tuple(_cons_list(node.plan))
        tree = build_tree(self.network, decompositions, steps, alphas)
        return Plan(actions, tree, self.network, False, self.nodes)

    def limit_exceeded(self) -> None:
        notes = (f"deepest failure: {self.best.describe()}",) if self.best else ()
        raise PlanLimitExceeded(
            f"no plan within {self.limits.max_nodes} nodes for {_show_network(self.network)} "
            f"(raise the limit with --max-nodes)", self.best, notes, Span.unknown(self.domain.source))

    def no_plan(self) -> NoPlan:
        target = _show_network(self.network)
        if self.best is None:
            return NoPlan(f"no plan for {target}", None, span=Span.unknown(self.domain.source))
        prefix = f"no plan within depth {self.limits.max_depth} for {target} (raise it with --max-depth)" \
            if self.depth_cut and self.best.kind == "depth" else f"no plan for {target}"
        return NoPlan(f"{prefix}: {self.best.describe()}", self.best, span=Span.unknown(self.domain.source))


def _bind_head(method: Method, task: TaskInstance, var_types: Mapping[str, str],
               typing: Typing) -> dict[str, str] | str:
    """The binding of the method's head to the task's arguments, or why it does not match."""
    if len(method.task_args) != len(task.args):
        return f"method {method.name} takes {len(method.task_args)} argument(s), {task} has {len(task.args)}"
    binding: dict[str, str] = {}
    for var, value in zip(method.task_args, task.args):
        if var in var_types:
            if binding.get(var, value) != value:
                return f"method {method.name} needs equal arguments for {var}"
            if not typing.has_type(value, var_types[var]):
                return f"method {method.name} needs {var}: {var_types[var]}, got {value!r}"
            binding[var] = value
        elif var != value:
            return f"method {method.name} applies to {var}, not {value}"
    return binding


def _remove(network: TaskNetwork, label: str) -> TaskNetwork:
    alpha = dict(network.alpha)
    del alpha[label]
    return TaskNetwork(tuple(l for l in network.labels if l != label), alpha,
                       frozenset(p for p in network.order if label not in p))


def _primitive_count(domain: Domain, network: TaskNetwork) -> int:
    ops = domain.operator_map
    return sum(1 for l in network.labels if network.alpha[l].name in ops)


def _show_network(network: TaskNetwork) -> str:
    return ", ".join(str(network.alpha[l]) for l in network.labels) or "the empty network"
