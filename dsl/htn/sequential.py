"""Totally ordered forward decomposition: the search of `dsl.htn.search` when every network it can reach is a chain.

When the task network is totally ordered and so is every method that can decompose a task reachable from it,
partial-order forward decomposition has one ready task at every node — the first of the chain — and the
network is a sequence (SHOP's TFD, Nau et al. 2003; the "total-order" track of the IPC). This module runs
that same search on a sequence instead of the general ``(T, α, ≺)``: the network is a tuple with its first
task last (so that taking it off and putting a method's subtasks on are one slice and one concatenation),
and subtask symbols are integers. Nothing else changes — successors in the same order, the same node
counting and limits, the same loop cutting on (state, network) pairs, the same failures (through
`_Search.bindings` and `_Search._explain_action`), the same tree — so both loops return identical plans; a
property test runs them side by side.
"""
from __future__ import annotations

from typing import Iterator

from ..network import TaskInstance, TaskNetwork
from .compiled import CompiledDomain, chain_order
from .result import GroundAction, Plan, TreeNode


class _SeqNode:
    """A search node whose network is a sequence: `tasks` (TaskInstance) and `symbols`, first task last."""

    __slots__ = ("state", "symbols", "tasks", "prims", "plan", "length", "events", "branch", "nbranch",
                 "depth", "keyed", "next_id")

    def __init__(self, state, symbols: tuple, tasks: tuple, prims: int, plan, length: int, events, branch,
                 nbranch: int, depth: int, keyed: bool, next_id: int):
        self.state, self.symbols, self.tasks, self.prims = state, symbols, tasks, prims
        self.plan = plan            # cons list ((name, args), rest), as `_Node.plan`
        self.length = length        # actions in `plan`
        self.events = events        # cons list: ("a", symbol, step) | ("d", symbol, method, binding, at, first id)
        self.branch = branch        # cons list of (task, method name), as `_Node.branch`
        self.nbranch = nbranch
        self.depth = depth
        self.keyed = keyed          # right after a decomposition (or the root): keyed for loop cutting
        self.next_id = next_id      # the subtasks of the next decomposition are next_id, next_id + 1, …


def sequential_order(compiled: CompiledDomain, network: TaskNetwork) -> list[str] | None:
    """The network's labels in order when the search can run on sequences (the network is a chain and so is
    every method of every task reachable from it), else None."""
    chain = chain_order(list(network.labels), network.order)
    if chain is None:
        return None
    todo = [network.alpha[l].name for l in network.labels]
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        for cm in compiled.methods.get(name, ()):
            if cm.sequence is None:
                return None
            todo.extend(s.task for s in cm.method.subtasks)
    return chain


def run_sequential(search, chain: list[str], enumerate_all: bool, max_length: int | None) -> Iterator[Plan]:
    """`_Search.run` on sequences (see the module docstring); `chain` is `sequential_order`'s value."""
    ops = search.ops
    typing = search.typing
    network = search.network
    max_nodes, max_depth = search.limits.max_nodes, search.limits.max_depth
    seen: set = set()
    on_path: dict = {}
    stack: list[tuple[_SeqNode, Iterator[_SeqNode] | None, object]] = []

    def admit(node: _SeqNode) -> bool:
        search.nodes += 1
        if search.nodes > max_nodes:
            search.limit_exceeded()
        if node.depth > max_depth:
            search.depth_cut = True
            search.fail(node, search._failure(node, "depth", TaskInstance("search"),
                                              f"branch longer than {max_depth} steps"))
            return False
        return max_length is None or node.length + node.prims <= max_length

    def step(node: _SeqNode) -> _SeqNode | None:
        task = node.tasks[-1]
        cop = ops[task.name]
        if not cop.applicable(node.state, typing, task.args):
            if search.deeper(node):
                search._explain_action(node, task)
            return None
        length = node.length
        return _SeqNode(cop.apply(node.state, task.args), node.symbols[:-1], node.tasks[:-1], node.prims - 1,
                        ((task.name, task.args), node.plan), length + 1,
                        (("a", node.symbols[-1], length), node.events), node.branch, node.nbranch,
                        node.depth + 1, False, node.next_id)

    def decompositions(node: _SeqNode) -> Iterator[_SeqNode]:
        task = node.tasks[-1]
        symbol = node.symbols[-1]
        rest_symbols, rest_tasks = node.symbols[:-1], node.tasks[:-1]
        state, next_id = node.state, node.next_id
        for cm, binding in search.bindings(node, task):
            sequence = cm.sequence
            name = cm.method.name
            yield _SeqNode(state, rest_symbols + tuple([next_id + k for k, _, _ in sequence]),
                           rest_tasks + tuple([TaskInstance(t, get(binding)) for _, t, get in sequence]),
                           node.prims + cm.primitives, node.plan, node.length,
                           (("d", symbol, name, binding, node.length, next_id), node.events),
                           ((task, name), node.branch), node.nbranch + 1, node.depth + 1, True,
                           next_id + len(sequence))

    def enter(node: _SeqNode) -> None:
        while True:
            key = None
            if node.keyed:
                if enumerate_all:
                    key = (node.length, node.state, node.tasks)
                    if key in on_path:
                        return
                else:
                    size = len(seen)
                    seen.add((node.state, node.tasks))     # one hash of the key: added, or seen before
                    if len(seen) == size:
                        return
            if node.tasks and node.tasks[-1].name in ops:
                child = step(node)      # the only ready task is primitive: a forced step
                if child is None or not admit(child):
                    return
                node = child
                continue
            if enumerate_all and key is not None:
                on_path[key] = True
            stack.append((node, decompositions(node) if node.tasks else None, key))
            return

    tasks = tuple(network.alpha[l] for l in reversed(chain))
    enter(_SeqNode(search.init, tuple(reversed(chain)), tasks, sum(1 for t in tasks if t.name in ops), None, 0,
                   None, None, 0, 0, True, 0))
    while stack:
        node, children, key = stack[-1]
        if children is None:
            stack.pop()
            on_path.pop(key, None)
            yield _result(search, node)
            continue
        child = next(children, None)
        if child is None:
            stack.pop()
            on_path.pop(key, None)
            continue
        if admit(child):
            enter(child)


def _result(search, node: _SeqNode) -> Plan:
    """The plan and its decomposition tree from the events of the branch that reached `node`."""
    decompositions: dict = {}
    steps: dict = {}
    events = node.events
    while events is not None:
        event = events[0]
        if event[0] == "d":
            decompositions[event[1]] = event
        else:
            steps[event[1]] = event[2]
        events = events[1]
    methods = search.method_map
    make = TreeNode.make

    def tree(symbol, label: str, task: TaskInstance) -> TreeNode:
        d = decompositions.get(symbol)
        if d is None:
            return make(label, task, None, (), None, steps[symbol], ())
        _, _, name, binding, at, first = d
        get = binding.get
        kids = tuple([tree(first + k, s.label, TaskInstance(s.task, tuple([get(a, a) for a in s.args])))
                      for k, s in enumerate(methods[name].subtasks)])
        return make(label, task, name, tuple(sorted(binding.items())), at, None, kids)

    network = search.network
    roots = tuple(tree(l, l, network.alpha[l]) for l in network.labels)
    plan, actions = node.plan, []
    while plan is not None:
        actions.append(GroundAction(*plan[0]))
        plan = plan[1]
    actions.reverse()
    return Plan(tuple(actions), roots, network, False, search.nodes)

