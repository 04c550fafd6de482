"""Values the planner returns: ground actions, the decomposition tree, the plan, and failure explanations.

JSON shapes (documented in docs/cli.md, read back by `dsl.htn.checker`)::

    plan:  {"plan": [{"action": "GO_TO", "args": ["block1"]}, …],
            "network": {"tasks": [{"id", "task", "args"}], "order": [[a, b], …]},
            "tree": [NODE, …],                       # one root per task of the network
            "verified": true}
    NODE (compound): {"label", "task", "args", "method", "binding": {var: object}, "at": k, "children": [NODE…]}
    NODE (primitive): {"label", "task", "args", "step": i}

`label` is the task symbol: the network's id for a root, the method's subtask label for a child. `at` is the
number of plan actions executed when the method was applied (its preconditions hold in that state); `step`
is the leaf's index in the plan. Roots and children are **listed in an order consistent with every ordering
constraint** (of the network, of the node's method): `linear_order` fixes it, the plan checkers refuse any
other, and the IPC plan format prints it (the competition's verifier reads a method's subtasks in the order
they are listed).
"""
from __future__ import annotations

import heapq
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Mapping, NamedTuple

from dsl.core import Span
from dsl.core import TaskInstance, TaskNetwork


class GroundAction(NamedTuple):
    """One action of a plan, ``GO_TO(block1)`` (a named tuple: ``(name, args)``)."""

    name: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return f"{self.name}({', '.join(self.args)})"

    def to_json(self) -> dict:
        return {"action": self.name, "args": list(self.args)}


class TreeNode(NamedTuple):
    """A node of the decomposition tree: a compound task with its method, binding and children, or a leaf.

    A named tuple (like `TaskInstance`): the planner builds one per task of a plan, and a tuple is built in C."""

    label: str
    task: TaskInstance
    method: str | None = None
    binding: tuple[tuple[str, str], ...] = ()
    at: int | None = None
    step: int | None = None
    children: tuple["TreeNode", ...] = ()

    @staticmethod
    def make(label: str, task: TaskInstance, method: str | None = None, binding: tuple = (), at: int | None = None,
             step: int | None = None, children: tuple = ()) -> "TreeNode":
        """`TreeNode(…)` with every field given by position (the planner's inner loop)."""
        return _new_node(TreeNode, (label, task, method, binding, at, step, children))

    @property
    def primitive(self) -> bool:
        return self.method is None

    def leaves(self) -> tuple["TreeNode", ...]:
        """The primitive nodes under this one, left to right (iterative: recursive plans make deep trees)."""
        out, todo = [], [self]
        while todo:
            node = todo.pop()
            if node.method is None:
                out.append(node)
            else:
                todo.extend(reversed(node.children))
        return tuple(out)

    def to_json(self) -> dict:
        """The node in the JSON shape of the module docstring (built top-down without recursion)."""
        out = _json_shell(self)
        todo = [(self, out)]
        while todo:
            node, shell = todo.pop()
            if node.method is not None:
                kids = shell["children"]
                for child in node.children:
                    kid = _json_shell(child)
                    kids.append(kid)
                    todo.append((child, kid))
        return out


_new_node = tuple.__new__


def linear_order(labels: Iterable[str], order: Iterable[tuple[str, str]]) -> tuple[str, ...]:
    """`labels` in an order consistent with `order` (pairs ``(a, b)``: a before b), ties in the given order;
    labels on a cycle of `order` (never in a checked domain) are appended in the given order.

    >>> linear_order(["t0", "t1", "t2"], [("t1", "t0")])
    ('t1', 't0', 't2')
    """
    labels = list(labels)
    rank = {l: k for k, l in enumerate(labels)}
    preds: dict[str, int] = dict.fromkeys(labels, 0)
    succs: dict[str, list[str]] = {l: [] for l in labels}
    for a, b in set(order):
        if a in rank and b in rank and a != b:
            succs[a].append(b)
            preds[b] += 1
    if not any(preds.values()):
        return tuple(labels)
    ready = [(rank[l], l) for l in labels if preds[l] == 0]
    heapq.heapify(ready)
    out: list[str] = []
    while ready:
        _, l = heapq.heappop(ready)
        out.append(l)
        for b in succs[l]:
            preds[b] -= 1
            if preds[b] == 0:
                heapq.heappush(ready, (rank[b], b))
    if len(out) < len(labels):
        done = set(out)
        out.extend(l for l in labels if l not in done)
    return tuple(out)


def _json_shell(node: TreeNode) -> dict:
    """The node's JSON without its children's (an empty list to fill)."""
    task = node.task
    if node.method is None:
        return {"label": node.label, "task": task.name, "args": list(task.args), "step": node.step}
    return {"label": node.label, "task": task.name, "args": list(task.args), "method": node.method,
            "binding": dict(node.binding), "at": node.at, "children": []}


def build_tree(roots: Iterable[tuple], expand: Callable[[Any], tuple | None],
               steps: Mapping[Any, int]) -> tuple[TreeNode, ...]:
    """The decomposition forest from a search's record of one branch, without recursion.

    `roots` are ``(symbol, label, task)`` of the network's tasks; ``expand(symbol)`` is None for a task that was
    executed (its plan step is ``steps[symbol]``) and ``(method, binding pairs, at, children)`` for one that
    was decomposed, `children` as ``(symbol, label, task)`` in the method's order. Both searches
    (`dsl.htn.search`, `dsl.htn.sequential`) build their trees through this."""
    make = TreeNode.make
    labels: list[str] = []
    tasks: list[TaskInstance] = []
    info: list = []
    kids: list[list[int] | None] = []
    top: list[int] = []
    todo = [(symbol, label, task, -1) for symbol, label, task in reversed(list(roots))]
    while todo:
        symbol, label, task, parent = todo.pop()
        index = len(labels)
        labels.append(label)
        tasks.append(task)
        (top if parent < 0 else kids[parent]).append(index)
        decomposition = expand(symbol)
        if decomposition is None:
            info.append(steps[symbol])
            kids.append(None)
        else:
            name, binding, at, children = decomposition
            info.append((name, binding, at))
            kids.append([])
            todo.extend([(s, l, t, index) for s, l, t in reversed(children)])
    built: list = [None] * len(labels)
    for index in range(len(labels) - 1, -1, -1):      # children before their parents
        mine = kids[index]
        if mine is None:
            built[index] = make(labels[index], tasks[index], None, (), None, info[index], ())
        else:
            name, binding, at = info[index]
            built[index] = make(labels[index], tasks[index], name, binding, at, None,
                                tuple([built[k] for k in mine]))
    return tuple([built[k] for k in top])


@dataclass(frozen=True)
class Plan:
    """A plan (the ground actions in order) with its decomposition tree and the network it solves.

    `verified` is True once `dsl.htn.checker` has accepted it; `nodes` is the number of search nodes used;
    `search` the search of the portfolio that found it (``depth-first`` or ``progression``) and `ground` the
    ground model's size when it was built (facts, actions, methods, tasks, seconds).
    """

    actions: tuple[GroundAction, ...]
    tree: tuple[TreeNode, ...]
    network: TaskNetwork
    verified: bool = False
    nodes: int = 0
    search: str = "depth-first"
    ground: Mapping[str, Any] | None = field(default=None, compare=False)

    def __repr__(self) -> str:
        """One line: the length, whether it is verified, and its first actions (a plan's tree is long)."""
        shown = ", ".join(map(str, self.actions[:4])) + (", …" if len(self.actions) > 4 else "")
        return f"<Plan: {len(self.actions)} actions{', verified' if self.verified else ''}: {shown or 'empty'}>"

    def _repr_html_(self) -> str:
        """The notebook display: the actions in order, and the decomposition tree's roots with their methods."""
        from html import escape

        steps = "".join(f"<li><code>{escape(str(a))}</code></li>" for a in self.actions[:200])
        more = f"<p>… {len(self.actions) - 200} more</p>" if len(self.actions) > 200 else ""
        roots = ", ".join(f"{escape(n.label)}: {escape(str(n.task))}" + (f" by {escape(n.method)}" if n.method else "")
                          for n in self.tree)
        return (f"<div><b>plan</b> of {len(self.actions)} actions"
                f"{' (verified)' if self.verified else ''}<ol>{steps}</ol>{more}<p>{roots}</p></div>")

    def to_json(self) -> dict:
        return {"plan": [a.to_json() for a in self.actions],
                "tree": [n.to_json() for n in self.tree],
                "network": self.network.to_json(),
                "verified": self.verified}


TRAIL_SHOWN = 6
"""Decompositions and actions a failure's description shows (the last ones; the others are counted)."""


@dataclass(frozen=True)
class Failure:
    """Why one branch of the search failed.

    `kind`: ``precondition`` (an action's precondition), ``method`` (no binding satisfies a method's
    preconditions), ``affordance`` (an action, or a method needing it, on an object that does not afford it),
    ``no-method`` (a compound task without methods), ``argument`` (wrong arity or type), ``depth``.
    `branch` lists the decompositions leading here (``pick_up(block1) by pick_up_1``); `done` the actions
    already executed on this branch.
    """

    kind: str
    task: TaskInstance
    message: str
    literal: str | None = None
    method: str | None = None
    branch: tuple[str, ...] = ()
    done: tuple[GroundAction, ...] = ()
    depth: int = 0
    span: Span | None = field(default=None, compare=False)
    """Where in the .mg file: the failing literal, the method, or the affordance declaration."""

    def rank(self) -> tuple[int, int, int]:
        """Deeper is better: more actions executed, then more decompositions, then more search depth."""
        return len(self.done), len(self.branch), self.depth

    def describe(self) -> str:
        """The message with the branch and the actions before it — their last `TRAIL_SHOWN` only, the rest
        counted, so that the note stays short however deep the failure."""
        branch = list(self.branch)
        where = " > ".join(branch[-TRAIL_SHOWN:]) if branch else "the top-level network"
        if len(branch) > TRAIL_SHOWN:
            where = f"{len(branch) - TRAIL_SHOWN} decompositions > " + where
        done = ", ".join(str(a) for a in self.done[-TRAIL_SHOWN:]) or "none"
        if len(self.done) > TRAIL_SHOWN:
            done = f"{len(self.done)} actions, the last: " + done
        return f"{self.message} (branch: {where}; actions before it: {done})"

    def to_json(self) -> dict:
        return {"kind": self.kind, "task": str(self.task), "message": self.message, "literal": self.literal,
                "method": self.method, "branch": list(self.branch), "done": [a.to_json() for a in self.done]}
