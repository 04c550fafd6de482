"""Task terms from text (``pick_up(block1)``) and the check of a network against a domain.

`mgc plan --task` uses these; the translator (`dsl.ccg.translate`) builds networks itself and they are checked
the same way before planning.
"""
from __future__ import annotations

import re
from typing import Iterable

from dsl.core import MgError, Span, error
from dsl.core import Domain
from dsl.core import TaskInstance, TaskNetwork

_TASK = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\(\s*(.*?)\s*\))?\s*$")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def parse_task(text: str, where: str = "--task") -> TaskInstance:
    """``name(arg, …)`` or a bare ``name`` → `TaskInstance`; MgError (E301) naming `where` otherwise."""
    match = _TASK.match(text)
    args: list[str] = []
    if match and match.group(2):
        args = [a.strip() for a in match.group(2).split(",")]
    if not match or not all(_NAME.match(a) for a in args):
        raise MgError(error("E301", f"{where}: expected a task like pick_up(block1), got {text!r}",
                            Span(where, 1, 1, 1, len(text) + 1)))
    return TaskInstance(match.group(1), tuple(args))


def task_network(domain: Domain, tasks: Iterable[TaskInstance], ordered: bool = True) -> TaskNetwork:
    """A network of the tasks with symbols ``t1, t2, …``, in sequence (``ordered``) or unordered; checked."""
    items = [(f"t{i}", t) for i, t in enumerate(tasks, start=1)]
    order = [(items[i][0], items[i + 1][0]) for i in range(len(items) - 1)] if ordered else []
    network = TaskNetwork.build(items, order)
    check_network(domain, network)
    return network


def check_network(domain: Domain, network: TaskNetwork) -> None:
    """MgError (E301) listing every task that names nothing, has the wrong arity or ill-typed arguments."""
    problems = []
    where = Span.unknown(domain.source)
    for label in network.labels:
        task = network.alpha[label]
        if task.name in domain.operator_map:
            params = domain.operator_map[task.name].params
        elif task.name in domain.task_map:
            params = domain.task_map[task.name].params
        else:
            known = ", ".join(sorted(domain.task_map)) or "none"
            problems.append(error("E301", f"task {task}: {task.name} is neither a task nor an operator of "
                                          f"domain {domain.name} (tasks: {known})", where))
            continue
        if len(params) != len(task.args):
            problems.append(error("E301", f"task {task}: {task.name} takes {len(params)} argument(s)", where))
            continue
        for p, a in zip(params, task.args):
            decl = domain.object_map.get(a)
            if decl is None:
                problems.append(error("E301", f"task {task}: {a} is not an object of domain {domain.name}", where))
            elif not domain.is_subtype(decl.type, p.type):
                problems.append(error("E301", f"task {task}: {a} is a {decl.type}, but {p.name} must be a "
                                              f"{p.type}", where))
    if problems:
        raise MgError(problems)
