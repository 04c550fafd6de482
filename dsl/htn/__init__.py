"""HTN planning (seed 000, Section V.B; Definitions 1–7 with DESIGN.md's errata).

Public entry points (plain functions over IR values):

``plan(domain, network, *, max_nodes=MAX_NODES, max_depth=MAX_DEPTH) -> Plan``
    Partial-order forward decomposition with backtracking (`dsl.htn.search`; on sequences, `dsl.htn.sequential`,
    when the network and its methods are totally ordered — the same search). Returns the first plan found,
    with its decomposition tree, **after `dsl.htn.checker` has verified it** (``plan.verified`` is True). Raises
    `NoPlan` (an `MgError`, ``.failure`` = the deepest failure: which action or method, which precondition,
    which branch) when no plan exists, and `PlanLimitExceeded` (a `LimitExceeded`) when the node limit is
    reached first ("no plan within N nodes").

``enumerate_plans(domain, network, limit, *, max_length=None, max_nodes=MAX_NODES, max_depth=MAX_DEPTH)``
    Yields up to `limit` plans with **distinct action sequences**, each verified, in depth-first order. With
    `max_length`, only plans of at most that many actions (branches that cannot fit are pruned), which makes
    the enumeration exhaustive for recursive domains as long as the node limit holds: when it yields fewer
    than `limit` plans and does not raise, those are all the plans of at most `max_length` actions (up to
    branches that repeat a (state, network) pair with no action in between, which yield nothing new).
    Raises `PlanLimitExceeded` when the node limit is reached; plans yielded before stay valid. Used by the
    verifier and by the recognizer's round-trip tests.

``decompose(network, label, method, binding) -> TaskNetwork``
    Definition 5 (inherited orderings only to the new subtasks), a pure function.

``parse_task(text) -> TaskInstance`` / ``task_network(domain, tasks) -> TaskNetwork``
    ``pick_up(block1)`` → a one-task (or sequential) network, checked against the domain.

Values: `State`, `Plan`, `TreeNode`, `GroundAction`, `Failure` (all with ``to_json``). Semantics, limits and
affordances are described in docs/language.md, section "HTN planning".

Public names:

- `plan`: The first plan for `network` in `domain`, verified
- `enumerate_plans`: Up to `limit` verified plans with distinct action sequences
- `decompose`: Replace task symbol `label` of `network` by `method`'s subtasks under `binding` (Definition 5)
- `parse_task`: ``name(arg, …)`` or a bare ``name`` → `TaskInstance`
- `read_task`: ``name(arg, …)`` → `TaskTerm` (the task with the columns of its names in the text)
- `TaskTerm`: a task term read from text, with the columns where its name and each argument start
- `task_network`: A network of the tasks with symbols ``t1, t2, …``, in sequence (``ordered``) or unordered
- `typed_task_network`: The network of task terms a user typed, checked, every problem at the column of its name with a did-you-mean
- `check_network`: MgError (E301) listing every task that names nothing, has the wrong arity or ill-typed arguments
- `State`: a set of ground atoms (a STRIPS state)
- `Plan`: A plan (the ground actions in order) with its decomposition tree and the network it solves
- `TreeNode`: A node of the decomposition tree
- `GroundAction`: One action of a plan, ``GO_TO(block1)`` (a named tuple
- `Failure`: Why one branch of the search failed
- `NoPlan`: No plan exists within the search (or none at all)
- `PlanLimitExceeded`: The node limit was reached before a plan was found
- `MAX_NODES`: Search nodes (actions applied plus decompositions made) before the search gives up with "no plan within N nodes"
- `MAX_MEMORY_MB`: Resident memory (MiB) past which a search stops with E306
- `STRATEGIES`: `plan`'s ``strategy`` values: portfolio, depth-first, progression
- `MAX_DEPTH`: Steps on one branch (actions plus decompositions)
- `Limits`: the search's node and depth limits
- `Typing`: Type facts of one domain, precomputed once per search (objects' type closures, objects by type)
- `apply_action`: The STRIPS successor of an applicable ground action
- `linear_order`: Task labels in an order consistent with ordering pairs, ties in the given order
- `quantified_holds`: Truth of a ``forall``/``exists`` precondition in a state under a binding
- `check_plan`: Every problem of the plan document against `domain`
- `unify`: Every extension of `binding` to all of `var_types` under which every literal holds in `state`
"""
from __future__ import annotations

from .checker import check_plan
from .decompose import decompose
from .ground import apply_action, quantified_holds, Typing, unify
from .result import Failure, GroundAction, linear_order, Plan, TreeNode
from .planner import enumerate_plans, plan, STRATEGIES
from .search import Limits, MAX_DEPTH, MAX_MEMORY_MB, MAX_NODES, NoPlan, PlanLimitExceeded
from .state import State
from .tasks import check_network, parse_task, read_task, task_network, TaskTerm, typed_task_network

__all__ = [
    "apply_action", "check_network", "check_plan", "decompose", "enumerate_plans", "Failure",
    "GroundAction", "Limits", "linear_order", "MAX_DEPTH", "MAX_MEMORY_MB", "MAX_NODES", "NoPlan", "parse_task", "Plan", "plan",
    "PlanLimitExceeded", "quantified_holds", "read_task", "State", "STRATEGIES", "task_network", "TaskTerm", "TreeNode",
    "typed_task_network", "Typing", "unify",
]
