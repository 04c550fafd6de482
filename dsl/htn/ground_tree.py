"""A plan found on a ground model (`dsl.htn.progression.Found`) as the planner's `Plan`: actions and tree.

The search records only its events — the actions executed and the method instances applied, in order —; the
decomposition tree is rebuilt from them here: each event works on one task (the first of the sequence, or
the task id it names in a partial-order search), an action becomes a leaf with its plan step, a method a node
with its lifted name, its binding, ``at`` (the actions executed before it) and its subtasks as children, in
the order the method lists them (consistent with its ordering, as the plan checkers require).
"""
from __future__ import annotations

from dsl.core import TaskInstance, TaskNetwork
from dsl.htn.grounding import GroundModel
from dsl.htn.progression import Found
from dsl.htn.result import GroundAction, Plan, TreeNode


def plan_of(model: GroundModel, found: Found, network: TaskNetwork, nodes: int) -> Plan:
    """The `Plan` (not yet verified) of a ground search's events."""
    tasks = model.tasks
    # entries: [label, task, method, binding, at, step, children], created parents first
    entries: list[list] = []

    def entry(label: str, task_id: int) -> int:
        name, args = tasks[task_id]
        entries.append([label, TaskInstance(name, tuple(args)), None, (), None, None, []])
        return len(entries) - 1

    roots = [entry(label, t) for label, t in zip(model.root_labels, model.root)]
    actions: list[GroundAction] = []
    if found.totally_ordered:
        stack = list(reversed(roots))
        for e in found.events:
            index = stack.pop()
            _apply(model, entries, index, e, actions, lambda label, t: entry(label, t), stack)
    else:
        where = {i: index for i, index in enumerate(roots)}
        for i, e, first in found.events:
            index = where.pop(i)
            kids: list[int] = []
            _apply(model, entries, index, e, actions, lambda label, t: entry(label, t), kids)
            for j, kid in enumerate(reversed(kids)):       # (`_apply` pushes them last first)
                where[first + j] = kid
    built: list[TreeNode | None] = [None] * len(entries)
    make = TreeNode.make
    for index in range(len(entries) - 1, -1, -1):
        label, task, method, binding, at, step, children = entries[index]
        built[index] = make(label, task, method, binding, at, step, tuple(built[k] for k in children))
    return Plan(tuple(actions), tuple(built[k] for k in roots), network, False, nodes)


def _apply(model: GroundModel, entries: list[list], index: int, e: int, actions: list, entry, stack: list) -> None:
    """Event `e` on entry `index`: an action (a leaf and its step) or a method (a node; its children, listed in
    the method's order, pushed on `stack` last first so that the first is on top)."""
    node = entries[index]
    if e >= 0:
        a = model.actions[e]
        node[5] = len(actions)
        actions.append(GroundAction(a.name, tuple(a.args)))
        return
    m = model.methods[~e]
    node[2], node[3], node[4] = m.name, m.binding, len(actions)
    kids = [entry(label, t) for label, t in zip(m.labels, m.subtasks)]
    node[6] = kids
    stack.extend(reversed(kids))
