"""Values the planner returns: ground actions, the decomposition tree, the plan, and failure explanations.

JSON shapes (documented in docs/cli.md, read back by `dsl.plancheck`)::

    plan:  {"plan": [{"action": "GO_TO", "args": ["block1"]}, …],
            "network": {"tasks": [{"id", "task", "args"}], "order": [[a, b], …]},
            "tree": [NODE, …],                       # one root per task of the network
            "verified": true}
    NODE (compound): {"label", "task", "args", "method", "binding": {var: object}, "at": k, "children": [NODE…]}
    NODE (primitive): {"label", "task", "args", "step": i}

`label` is the task symbol: the network's id for a root, the method's subtask label for a child. `at` is the
number of plan actions executed when the method was applied (its preconditions hold in that state); `step`
is the leaf's index in the plan.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ..diagnostics import Span
from ..network import TaskInstance, TaskNetwork


@dataclass(frozen=True)
class GroundAction:
    name: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return f"{self.name}({', '.join(self.args)})"

    def to_json(self) -> dict:
        return {"action": self.name, "args": list(self.args)}


@dataclass(frozen=True)
class TreeNode:
    """A node of the decomposition tree: a compound task with its method, binding and children, or a leaf."""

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
        """`TreeNode(…)` for the planner's inner loop: the same frozen value, built without the frozen
        dataclass's per-field ``object.__setattr__`` (a third of the cost; a plan has one node per task)."""
        node = object.__new__(TreeNode)
        node.__dict__.update(label=label, task=task, method=method, binding=binding, at=at, step=step,
                             children=children)
        return node

    @property
    def primitive(self) -> bool:
        return self.method is None

    def leaves(self) -> tuple["TreeNode", ...]:
        if self.primitive:
            return (self,)
        return tuple(leaf for c in self.children for leaf in c.leaves())

    def to_json(self) -> dict:
        out: dict = {"label": self.label, "task": self.task.name, "args": list(self.task.args)}
        if self.primitive:
            out["step"] = self.step
        else:
            out.update(method=self.method, binding=dict(self.binding), at=self.at,
                       children=[c.to_json() for c in self.children])
        return out


@dataclass(frozen=True)
class Plan:
    """A plan (the ground actions in order) with its decomposition tree and the network it solves.

    `verified` is True once `dsl.plancheck` has accepted it; `nodes` is the number of search nodes used.
    """

    actions: tuple[GroundAction, ...]
    tree: tuple[TreeNode, ...]
    network: TaskNetwork
    verified: bool = False
    nodes: int = 0

    def to_json(self) -> dict:
        return {"plan": [a.to_json() for a in self.actions],
                "tree": [n.to_json() for n in self.tree],
                "network": self.network.to_json(),
                "verified": self.verified}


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
        where = " > ".join(self.branch) if self.branch else "the top-level network"
        done = ", ".join(str(a) for a in self.done) or "none"
        return f"{self.message} (branch: {where}; actions before it: {done})"

    def to_json(self) -> dict:
        return {"kind": self.kind, "task": str(self.task), "message": self.message, "literal": self.literal,
                "method": self.method, "branch": list(self.branch), "done": [a.to_json() for a in self.done]}
