"""Totally ordered forward decomposition: the search of `dsl.htn.search` when every network it can reach is a chain.

When the task network is totally ordered and so is every method that can decompose a task reachable from it,
partial-order forward decomposition has one ready task at every node — the first of the chain — and the
network is a sequence (SHOP's TFD, Nau et al. 2003; the "total-order" track of the IPC). This module runs
that same search on a sequence instead of the general ``(T, α, ≺)``: the network is a hash-consed cons list
(`_Cells`: taking the first task off and putting a method's subtasks on share the rest, so memory grows
linearly with the depth), tasks need no symbols, and one cons list records the branch (the tree is rebuilt from it when a plan is
found, by replaying it on the sequence). Nothing else changes — successors in the same order, the same node
counting and limits, the same loop cutting on (state, network) pairs, the same failures (through
`_Search.bindings` and `_Search._explain_action`), the same tree — so both loops return identical plans; a
property test runs them side by side.
"""
from __future__ import annotations

from typing import Iterator

from dsl.core import TaskInstance, TaskNetwork
from dsl.htn.compiled import CompiledDomain, chain_order
from dsl.htn.depth_first import depth_first
from dsl.htn.result import GroundAction, Plan, TreeNode


_new = tuple.__new__
"""Builds a named tuple from a tuple of its fields in C (the generated ``__new__`` is a Python call)."""


class _SeqNode:
    """A search node whose network is a sequence: `tasks` is a hash-consed cons cell (`_Cells`) whose task is
    the first of the sequence (0: the empty sequence).

    `trail` is everything done on the branch, latest first, as a cons list ``(event, rest)``: an executed
    action is its `TaskInstance`, a decomposition is ``(compiled method, binding, subtasks as in tasks, the task
    decomposed)``.
    Since a totally ordered search always works on the first task, the trail alone rebuilds the tree."""

    __slots__ = ("state", "tasks", "prims", "trail", "length", "branch", "nbranch", "depth", "keyed")

    def __init__(self, state, tasks: tuple, prims: int, trail, length: int, branch, nbranch: int, depth: int,
                 keyed: bool):
        self.state, self.tasks, self.prims, self.trail = state, tasks, prims, trail
        self.length = length        # actions in `trail`
        self.branch = branch        # cons list of (task, method name), as `_Node.branch`
        self.nbranch = nbranch
        self.depth = depth
        self.keyed = keyed          # right after a decomposition (or the root): keyed for loop cutting

    @property
    def plan(self):
        """The actions on the branch as `_Node.plan`'s cons list ((name, args), rest) (for failures)."""
        actions = []
        trail = self.trail
        while trail is not None:
            if type(trail[0]) is TaskInstance:
                actions.append((trail[0].name, trail[0].args))
            trail = trail[1]
        plan = None
        for action in reversed(actions):
            plan = (action, plan)
        return plan


def sequential_order(compiled: CompiledDomain, network: TaskNetwork) -> list[str] | None:
    """The network's labels in order when the search can run on sequences (the network is a chain and so is
    every method of every task reachable from it), else None."""
    chain = chain_order(list(network.labels), network.order)
    if chain is None or not compiled.only_chains_below(frozenset(t.name for t in network.alpha.values())):
        return None
    return chain


class _Cells:
    """Hash-consed cons cells of one search: cell ``c`` is ``(task[c], rest[c])``, made once per distinct pair,
    so that a sequence is one int, a decomposition adds one cell per subtask and shares the rest, and a
    (state, sequence) key costs O(1) to hash and to keep — memory linear in the depth of the search, not in
    its square. Cell 0 is the empty sequence."""

    __slots__ = ("task", "rest", "index")

    def __init__(self) -> None:
        self.task: list = [None]
        self.rest: list[int] = [0]
        self.index: dict[tuple, int] = {}

    def cons(self, task: TaskInstance, rest: int) -> int:
        key = (task, rest)
        c = self.index.get(key)
        if c is None:
            c = self.index[key] = len(self.task)
            self.task.append(task)
            self.rest.append(rest)
        return c


def run_sequential(search, chain: list[str], enumerate_all: bool, max_length: int | None) -> Iterator[Plan]:
    """`_Search.run` on sequences (see the module docstring); `chain` is `sequential_order`'s value."""
    ops = search.ops
    typing = search.typing
    network = search.network
    cells = _Cells()
    cons, cell_task, cell_rest, cell_index = cells.cons, cells.task, cells.rest, cells.index
    index_get = cell_index.get
    seen: set = set()
    on_path: dict = {}
    stack: list[tuple[_SeqNode, Iterator[_SeqNode] | None, object]] = []

    def admit(node: _SeqNode) -> bool:
        return search.admit(node, max_length, _primitives)

    def step(node: _SeqNode) -> _SeqNode | None:
        task = cell_task[node.tasks]
        cop = ops[task.name]
        if not cop.applicable(node.state, typing, task.args):
            if search.deeper(node):
                search._explain_action(node, task)
            return None
        return _SeqNode(cop.apply(node.state, task.args), cell_rest[node.tasks], node.prims - 1,
                        (task, node.trail), node.length + 1, node.branch, node.nbranch, node.depth + 1, False)

    def decompositions(node: _SeqNode) -> Iterator[_SeqNode]:
        task = cell_task[node.tasks]
        rest = cell_rest[node.tasks]
        for cm, binding in search.bindings(node, task):
            subtasks = tuple([_new(TaskInstance, (t, get(binding))) for _, t, get in cm.sequence])
            sequence = rest
            for sub in subtasks:                # (last first: the first subtask ends up in front; `cons` inline)
                key = (sub, sequence)
                cell = index_get(key)
                if cell is None:
                    cell = cell_index[key] = len(cell_task)
                    cell_task.append(sub)
                    cell_rest.append(sequence)
                sequence = cell
            yield _SeqNode(node.state, sequence, node.prims + cm.primitives,
                           ((cm, binding, subtasks, task), node.trail), node.length,
                           ((task, cm.method.name), node.branch), node.nbranch + 1, node.depth + 1, True)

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
                    # one hash of the key: added, or seen before; the set keeps the hash, not the state (a
                    # collision could only prune a branch — every plan is verified)
                    seen.add(hash((node.state, node.tasks)))
                    if len(seen) == size:
                        return
            if node.tasks and cell_task[node.tasks].name in ops:
                child = step(node)      # the only ready task is primitive: a forced step
                if child is None or not admit(child):
                    return
                node = child
                continue
            if enumerate_all and key is not None:
                on_path[key] = True
            stack.append((node, decompositions(node) if node.tasks else None, key))
            return

    tasks = 0
    for label in reversed(chain):
        tasks = cons(network.alpha[label], tasks)
    enter(_SeqNode(search.init, tasks, sum(1 for l in chain if network.alpha[l].name in ops), None, 0, None, 0, 0,
                   True))
    yield from depth_first(stack, on_path, admit, enter, lambda node: _result(search, node, chain), search)


def _primitives(node: _SeqNode) -> int:
    return node.prims


def _result(search, node: _SeqNode, chain: list[str]) -> Plan:
    """The plan and its decomposition tree from the trail of the branch that reached `node`, in one pass.

    Each event worked on the first task, so the trail (latest first) is the tree in reverse pre-order, the
    children of a decomposition in chain order: walking it, an action is a leaf and a decomposition takes
    its subtasks' subtrees off a stack — they are on top, last subtask deepest, which is the order of
    `CompiledMethod.sequence`. Subtrees wait on the stack without their labels, which their parent gives."""
    make = TreeNode.make
    step = node.length
    actions: list = [None] * step
    built: list[tuple] = []         # (task, method, binding, at, step, children) of subtrees not yet placed
    trail = node.trail
    while trail is not None:
        event, trail = trail
        if type(event) is TaskInstance:
            step -= 1
            actions[step] = _new(GroundAction, event)        # (name, args), as the task
            built.append((event, None, (), None, step, ()))
            continue
        cm, binding, subtasks, task = event
        if subtasks:
            parts = built[-len(subtasks):]
            del built[-len(subtasks):]
            children = tuple([make(label, *parts[position]) for _, label, position in cm.declared])
        else:
            children = ()
        built.append((task, cm.method.name, tuple(sorted(binding.items())), step, None, children))
    network = search.network
    by_label = {label: built[-1 - i] for i, label in enumerate(chain)}
    roots = tuple([make(label, *by_label[label]) for label in chain])       # listed in the order they run
    return Plan(tuple(actions), roots, network, False, search.nodes)
