"""The depth-first loop shared by the partial-order search (`dsl.htn.search`) and the totally ordered one
(`dsl.htn.sequential`): each keeps its own nodes, successors and loop keys, and hands them to this."""
from __future__ import annotations

from typing import Callable, Iterator

from dsl.htn.result import Plan


def depth_first(stack: list, on_path: dict, admit: Callable, enter: Callable, result: Callable,
                search=None) -> Iterator[Plan | None]:
    """The depth-first loop of both searches: `stack` holds ``(node, successors, key)``, successors None for a
    node whose network is empty (a plan: ``result(node)``); a child `admit` lets through is `enter`ed (which
    pushes it, or follows its forced steps); `key` leaves `on_path` with its node. Whenever ``search.nodes``
    reaches ``search.pause_at`` it yields None first (a pause: the caller resumes it later, or drops it)."""
    while stack:
        if search is not None and search.nodes >= search.pause_at:
            yield None
        node, children, key = stack[-1]
        if children is None:
            stack.pop()
            on_path.pop(key, None)
            yield result(node)
            continue
        child = next(children, None)
        if child is None:
            stack.pop()
            on_path.pop(key, None)
            continue
        if admit(child):
            enter(child)
