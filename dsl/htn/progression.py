"""Heuristic progression search on a ground model (`dsl.htn.grounding`): greedy best-first, visited pruning.

A node is a state (an `int` of fact bits) and a task network. Progression (Höller et al., "HTN planning as
heuristic progression search", JAIR 2020) works on the tasks without predecessor: a primitive one is
executed, a compound one is decomposed by each of its applicable methods. When every method reachable from
the network is totally ordered, the network is a sequence and only its first task is ready (SHOP's order);
otherwise every ready primitive task is a branch, and so are the methods of **one** ready compound task (the
one with fewest applicable methods): decompositions of different tasks commute, so this loses no plan.

**Heuristic**: the task-decomposition-graph estimate (Bercher et al., IJCAI 2017): the sum, over the tasks
of the network, of the fewest actions any decomposition of the task needs (`GroundModel.cost`); when the
problem has a goal (`dsl.htn.relaxed`: the precondition of the network's last primitive task, an HDDL
``:goal``) and that task is still to do, the larger of it and the length of FF's relaxed plan from the state
to the goal (both estimate the actions still to come; their sum would count the goal's twice), and a state
from which no relaxed plan reaches the goal is pruned. Greedy best-first on it, ties to the newest node (depth first on plateaus); a node whose (state, network) was seen
before is not searched again, so the search ends on every finite space.

**Memory linear in the depth**: a totally ordered network is a cons list of task ids, *hash-consed* — a cell
``(task, rest)`` is an int made once, and a network is the int of its first cell — so a decomposition adds one
cell per subtask, shares the rest with its parent, and a (state, network) key is two ints. Nodes are rows in
flat lists (parent, event, state, network): the plan is read back from the parents. A partial-order network
is a tuple of ``(id, task)`` with its ordering pairs, copied per node; a decomposed task with several subtasks
and several successors stays as a *marker* between them (subtasks before it, it before the successors) where
that saves pairs — k subtasks and s successors make k + s pairs through a marker, k·s without — so the pairs
grow with the tasks, not with their square.

Limits: the node budget, a deadline and a memory ceiling (`SearchBudget`) are watched by a `BudgetMeter` every
`CHECK_EVERY` nodes (`dsl.htn.budget`); past one of them `BudgetExhausted` says which.
"""
from __future__ import annotations

import heapq
from typing import Callable, NamedTuple

from dsl.htn.budget import CHECK_EVERY, BudgetMeter, SearchBudget
from dsl.htn.grounding import INFINITE, GroundModel
from dsl.htn.relaxed import DEAD_END, goal_estimate, goal_tasks


class Found(NamedTuple):
    """A plan found by the search: its events in order (an action index ``a >= 0``, or ``~m`` for method m;
    in a partial-order search ``(task id in the network, a or ~m, first new id)``), and the nodes used."""

    events: list
    nodes: int
    totally_ordered: bool


class Progression:
    """One greedy best-first progression search on a model, run in slices: `run` yields None whenever the
    search has used `pause_at` nodes (the caller raises it and resumes: a portfolio shares the budget this
    way), then the `Found` plan, or ends without one when the whole (pruned) space holds no plan. `nodes`
    counts the nodes generated; the `budget` is checked as it grows (`BudgetExhausted`)."""

    def __init__(self, model: GroundModel, budget: SearchBudget):
        self.model, self.budget = model, budget
        self.nodes = 0
        self.pause_at = budget.max_nodes
        self.pause_time: float | None = None      # a `time.process_time()` value: pause past it too
        self.depth_cut = False          # a node was cut at the budget's max_depth (then "no plan" is not proved)

    def run(self):
        if any(t < 0 for t in self.model.root):
            return                  # a task of the network is unreachable: grounding proved there is no plan
        if self.model.totally_ordered:
            yield from _sequential(self)
        else:
            yield from _partial_order(self)


def search(model: GroundModel, budget: SearchBudget) -> Found | None:
    """Greedy best-first progression on the model in one go; None when the whole space holds no plan."""
    for found in Progression(model, budget).run():
        if found is not None:
            return found
    return None


def _sequential(run: Progression):
    model, budget = run.model, run.budget
    actions, methods, methods_of, action_of, cost = (model.actions, model.methods, model.methods_of,
                                                     model.action_of, model.cost)
    # hash-consed cons cells: cell 0 is the empty network
    cell_task: list[int] = [-1]
    cell_next: list[int] = [0]
    cell_h: list[int] = [0]
    intern: dict[int, int] = {}
    shift = max(1, len(model.tasks)).bit_length()

    def cons(task: int, rest: int) -> int:
        key = (rest << shift) | task
        c = intern.get(key)
        if c is None:
            c = intern[key] = len(cell_task)
            cell_task.append(task)
            cell_next.append(rest)
            cell_h.append(cost[task] + cell_h[rest])
        return c

    options: dict[int, tuple] = {}          # task → its methods as (index, pre, neg, subtasks last first)
    net = 0
    for t in reversed(model.root):
        net = cons(t, net)
    # node rows
    parent: list[int] = [-1]
    event: list[int] = [0]
    n_state: list[int] = [model.init]
    n_net: list[int] = [net]
    n_depth: list[int] = [0]
    max_depth = budget.max_depth if budget.max_depth is not None else INFINITE
    seen: set[tuple[int, int]] = set()
    heap: list[tuple[int, int]] = []
    nodes = 0
    next_check = nodes + CHECK_EVERY
    meter = BudgetMeter(budget)

    def forced(node: int) -> int:
        """Follow the primitive tasks at the front of the node's network; the node reached (-1: dead end)."""
        nonlocal nodes
        state, net, depth = n_state[node], n_net[node], n_depth[node]
        if depth > max_depth:
            run.depth_cut = True
            return -1
        while net:
            task = cell_task[net]
            a = action_of[task]
            if a < 0:
                break
            action = actions[a]
            if not (state & action.pre == action.pre and not state & action.neg) and not action.applicable(state):
                return -1
            depth += 1
            if depth > max_depth:
                run.depth_cut = True
                return -1
            state = (state & ~action.delete) | action.add
            net = cell_next[net]
            nodes += 1
            parent.append(node)
            event.append(a)
            n_state.append(state)
            n_net.append(net)
            n_depth.append(depth)
            node = len(parent) - 1
        return node

    start = forced(0)
    if start < 0:
        return
    if not n_net[start]:
        run.nodes = nodes
        yield Found(_events(parent, event, start), nodes, True)
        return
    goal = goal_estimate(model)         # (None without goal facts: the estimate is the decomposition cost alone)
    seen.add((n_state[start], n_net[start]))
    h = max(cell_h[n_net[start]], goal(n_state[start]) if goal is not None else 0)
    if h >= DEAD_END:
        return
    heapq.heappush(heap, (h, -start))
    due = False             # the meter said the turn's CPU time is over
    while heap:
        if due or nodes >= run.pause_at:
            due = False
            run.nodes = nodes
            yield None
        _, negative = heapq.heappop(heap)
        node = -negative
        state, net = n_state[node], n_net[node]
        task, rest = cell_task[net], cell_next[net]
        choices = options.get(task)
        if choices is None:
            choices = options[task] = _options(model, methods_of[task])
        for k, pre, neg, backwards in choices:
            if state & pre != pre or state & neg:
                continue
            child_net = rest
            for s in backwards:         # `cons`, inlined
                key = (child_net << shift) | s
                c = intern.get(key)
                if c is None:
                    c = intern[key] = len(cell_task)
                    cell_task.append(s)
                    cell_next.append(child_net)
                    cell_h.append(cost[s] + cell_h[child_net])
                child_net = c
            nodes += 1
            parent.append(node)
            event.append(~k)
            n_state.append(state)
            n_net.append(child_net)
            n_depth.append(n_depth[node] + 1)
            child = forced(len(parent) - 1)
            if nodes >= next_check:
                next_check = nodes + CHECK_EVERY
                due = meter.check(nodes, run.pause_time)
            if child < 0:
                continue
            key = (n_state[child], n_net[child])
            if key in seen:
                continue
            seen.add(key)
            if not n_net[child]:
                run.nodes = nodes
                yield Found(_events(parent, event, child), nodes, True)
                return
            h = cell_h[n_net[child]]
            if goal is not None:
                g = goal(n_state[child])
                if g >= DEAD_END:
                    continue
                if g > h:
                    h = g
            heapq.heappush(heap, (h, -child))
    run.nodes = nodes


def _options(model: GroundModel, indices) -> tuple:
    """A task's methods in the form the sequential loop reads them (no attribute look-ups per test):
    ``(index, pre, neg, subtasks last first)``.

    On a sequence, a method's first subtask, when it is primitive, runs in the state the method is applied in
    (a decomposition changes no fact): its precondition is folded into the method's, so that a method whose
    first action could not run is not made into a node (the move of a robot from every room but the one it is
    in). An action with alternative preconditions (``exists``) is left to the step that runs it."""
    methods, actions, action_of = model.methods, model.actions, model.action_of
    out = []
    for k in indices:
        m = methods[k]
        pre, neg = m.pre, m.neg
        if m.subtasks and action_of[m.subtasks[0]] >= 0:
            first = actions[action_of[m.subtasks[0]]]
            if not first.more:
                pre, neg = pre | first.pre, neg | first.neg
                if pre & neg:
                    continue            # (never applicable)
        out.append((k, pre, neg, tuple(reversed(m.subtasks))))
    return tuple(out)


def _events(parent: list[int], event: list[int], node: int) -> list:
    out = []
    while node > 0:
        out.append(event[node])
        node = parent[node]
    out.reverse()
    return out


class _PoNode(NamedTuple):
    """An open node of the partial-order search (its row — parent and event — is kept apart, for the plan)."""

    state: int
    tasks: tuple            # ((id, task), …)
    order: frozenset        # (id, id) pairs: the first before the second
    next_id: int
    row: int
    depth: int


def _partial_order(run: Progression):
    model, budget = run.model, run.budget
    actions, methods, methods_of, action_of, cost = (model.actions, model.methods, model.methods_of,
                                                     model.action_of, model.cost)
    tasks0 = tuple(enumerate(model.root))      # (id, task), a marker ``(id, ~task)`` (see `_without`)
    parent: list[int] = [-1]
    event: list = [None]
    max_depth = budget.max_depth if budget.max_depth is not None else INFINITE
    seen: set[int] = set()
    heap: list[tuple[int, int, _PoNode]] = []
    nodes = 0
    next_check = nodes + CHECK_EVERY
    meter = BudgetMeter(budget)

    def admit(state: int, tasks: tuple, order) -> bool:
        """First visit of this (state, network)? Networks are keyed without their ids when every task occurs
        once (then the key is exact up to renaming); kept as 64-bit hashes (a collision only prunes)."""
        names = [t for _, t in tasks]
        if len(set(names)) == len(names):
            of = dict(tasks)
            k = hash((state, frozenset(names), frozenset([(of[a], of[b]) for a, b in order])))
        else:
            k = hash((state, tasks, order))
        if k in seen:
            return False
        seen.add(k)
        return True

    if not tasks0:
        yield Found([], nodes, False)
        return
    goal = goal_estimate(model)
    pending = frozenset(goal_tasks(model))      # while one of these is in the network, the goal counts

    def estimate(state: int, tasks: tuple) -> int:
        h = sum(cost[t] for _, t in tasks if t >= 0)
        if goal is not None and any(i in pending for i, _ in tasks):
            g = goal(state)
            return g if g > h else h
        return h

    order0 = frozenset(model.root_order)
    admit(model.init, tasks0, order0)
    h = estimate(model.init, tasks0)
    if h >= DEAD_END:
        return
    heapq.heappush(heap, (h, 0, _PoNode(model.init, tasks0, order0, len(tasks0), 0, 0)))
    due = False             # the meter said the turn's CPU time is over
    while heap:
        if due or nodes >= run.pause_at:
            due = False
            run.nodes = nodes
            yield None
        _, _, n = heapq.heappop(heap)
        blocked = {b for _, b in n.order}
        children: list[tuple] = []          # (state, tasks, order, next id, event)
        best: list | None = None
        for i, t in n.tasks:
            if i in blocked or t < 0:
                continue
            a = action_of[t]
            if a >= 0:
                action = actions[a]
                if action.applicable(n.state):
                    tasks, order = _without(n.tasks, n.order, i)
                    children.append(((n.state & ~action.delete) | action.add, tasks, order, n.next_id,
                                     (i, a, n.next_id)))
            else:
                usable = [k for k in methods_of[t] if n.state & methods[k].pre == methods[k].pre
                          and not n.state & methods[k].neg]
                if best is None or len(usable) < len(best[2]):
                    best = [i, t, usable]
        if best is not None:
            i, t, usable = best
            successors = [b for a, b in n.order if a == i]
            rest_tasks = tuple(x for x in n.tasks if x[0] != i)
            if successors:
                rest_order = frozenset([p for p in n.order if p[0] != i])
            for k in usable:
                m = methods[k]
                first = n.next_id
                new = tuple((first + j, s) for j, s in enumerate(m.subtasks))
                inner = [(first + a, first + b) for a, b in m.order]
                if not new:
                    tasks, order = _without(n.tasks, n.order, i)
                elif not successors:
                    tasks, order = rest_tasks + new, n.order.union(inner)
                elif len(new) * len(successors) <= len(new) + len(successors):
                    # every subtask inherits the task's successors: no more pairs than through a marker
                    tasks = rest_tasks + new
                    order = rest_order.union(inner, [(uid, b) for uid, _ in new for b in successors])
                else:                       # the task stays as a marker after its subtasks, before its successors
                    tasks = rest_tasks + ((i, ~t),) + new
                    order = n.order.union(inner, [(uid, i) for uid, _ in new])
                children.append((n.state, tasks, order, first + len(new), (i, ~k, first)))
        depth = n.depth + 1
        for state, tasks, order, next_id, what in children:
            nodes += 1
            if nodes >= next_check:
                next_check = nodes + CHECK_EVERY
                due = meter.check(nodes, run.pause_time)
            if depth > max_depth:
                run.depth_cut = True
                continue
            if not admit(state, tasks, order):
                continue
            parent.append(n.row)
            event.append(what)
            row = len(parent) - 1
            if not tasks:
                run.nodes = nodes
                yield Found(_po_events(parent, event, row), nodes, False)
                return
            h = estimate(state, tasks)
            if h >= DEAD_END:
                continue
            heapq.heappush(heap, (h, -row, _PoNode(state, tasks, order, next_id, row, depth)))
    run.nodes = nodes


def _without(tasks: tuple, order: frozenset, i: int) -> tuple[tuple, frozenset]:
    """The network without task `i` (which has no predecessor), and without the markers that no longer
    follow anything (a marker — a decomposed task's id with a negative task, ``~t`` — only orders the
    subtasks of ``t`` before the successors of ``t``; once they are all done it goes, in a cascade)."""
    gone = {i}
    while True:
        rest = [p for p in order if p[0] not in gone]
        freed = {b for a, b in order if a in gone} - {b for _, b in rest}
        tasks = tuple(x for x in tasks if x[0] not in gone)
        order = frozenset(rest)
        gone = {x for x, t in tasks if t < 0 and x in freed}
        if not gone:
            return tasks, order


def _po_events(parent: list[int], event: list, row: int) -> list:
    out = []
    while row > 0:
        out.append(event[row])
        row = parent[row]
    out.reverse()
    return out


def infinite(model: GroundModel) -> Callable[[int], bool]:
    """Is a task's cost infinite (no decomposition into actions)?"""
    return lambda t: model.cost[t] >= INFINITE
