"""Recursion on an explicit stack, for walks over trees as deep as their input is long (a recursive domain's
decomposition tree is as deep as its plan): the plan checker and the IPC plan reader use it.

A walk is written as a generator function that *yields* each recursive call's arguments and is *sent* its
result; `trampoline` runs it without Python recursion.

>>> def depth(tree):
...     best = 0
...     for child in tree:
...         best = max(best, (yield (child,)))
...     return best + 1
>>> tree = ()
>>> for _ in range(5000):
...     tree = (tree,)
>>> trampoline(depth, (tree,))
5001
"""
from __future__ import annotations

from typing import Any, Callable, Generator


def trampoline(make: Callable[..., Generator[tuple, Any, Any]], request: tuple) -> Any:
    """Run the generator ``make(*request)`` to its return value, running the generators of the requests it
    yields the same way and sending each one's value back: recursion on an explicit stack."""
    stack = [make(*request)]
    value = None
    while stack:
        try:
            request = stack[-1].send(value)
        except StopIteration as done:
            stack.pop()
            value = done.value
            continue
        stack.append(make(*request))
        value = None
    return value
