"""What a search may spend and the meter that watches it: nodes, CPU time, resident memory.

`SearchBudget` is the limit; `BudgetMeter.check(nodes, pause_time)` is called by a search every `CHECK_EVERY`
nodes and raises `BudgetExhausted` past a limit. The clock is read at each check (a few hundred nanoseconds),
so the CPU deadline holds to within `CHECK_EVERY` nodes however slow a node is (a partial-order node with a
large network may take milliseconds); the memory (a read of ``/proc/self/statm``, some microseconds) is read
at a check once `MEMORY_EVERY` CPU seconds have passed since the last read — as often as the clock in a slow
search, every few thousand nodes in a fast one.
"""
from __future__ import annotations

import os
import time
from typing import NamedTuple

CHECK_EVERY = 32
"""Nodes between two looks at the budget (the CPU clock, and the memory when `MEMORY_EVERY` has passed): a
node takes microseconds to milliseconds, so the deadline holds to well within a second."""

MEMORY_EVERY = 0.05
"""CPU seconds between two reads of the process's resident memory: a search allocates at most some tens of
MB in that time, so the ceiling holds to within that."""


class SearchBudget(NamedTuple):
    """What a search may spend: nodes, a deadline in CPU seconds of the process (a `time.process_time()` value;
    None: no deadline), bytes of resident memory of the whole process (None: no ceiling), and steps on one
    branch (a deeper node is cut, as in the depth-first search)."""

    max_nodes: int
    deadline: float | None = None
    max_memory: int | None = None
    max_depth: int | None = None


class BudgetExhausted(Exception):
    """The search stopped at a limit: `which` is ``"nodes"``, ``"time"`` or ``"memory"``."""

    def __init__(self, which: str, nodes: int):
        super().__init__(which)
        self.which, self.nodes = which, nodes


def resident_bytes() -> int | None:
    """The process's resident memory now (Linux ``/proc/self/statm``), None where it cannot be read."""
    try:
        with open("/proc/self/statm", "rb") as fh:
            return int(fh.read().split()[1]) * _PAGE
    except (OSError, ValueError, IndexError):
        return None


try:
    _PAGE = os.sysconf("SC_PAGE_SIZE")
except (AttributeError, ValueError, OSError):       # (not a POSIX system: no memory ceiling is read)
    _PAGE = 4096


class BudgetMeter:
    """The looks of one search at its `SearchBudget` (see the module docstring)."""

    __slots__ = ("budget", "next_memory")

    def __init__(self, budget: SearchBudget):
        self.budget = budget
        self.next_memory = 0.0

    def check(self, nodes: int, pause_time: float | None = None) -> bool:
        """Raise `BudgetExhausted` when the nodes, the time or the memory is spent; else whether the CPU
        clock is past `pause_time` (a portfolio's turn is over)."""
        budget = self.budget
        if nodes > budget.max_nodes:
            raise BudgetExhausted("nodes", nodes)
        now = time.process_time()
        if budget.deadline is not None and now > budget.deadline:
            raise BudgetExhausted("time", nodes)
        if budget.max_memory is not None and now >= self.next_memory:
            self.next_memory = now + MEMORY_EVERY
            used = resident_bytes()
            if used is not None and used > budget.max_memory:
                raise BudgetExhausted("memory", nodes)
        return pause_time is not None and now >= pause_time


def check_budget(budget: SearchBudget, nodes: int) -> None:
    """Raise `BudgetExhausted` when the nodes, the time or the memory is spent (one look, memory included)."""
    BudgetMeter(budget).check(nodes)
