"""Task networks (seed 000, Definition 3): ``tn = (T, ≺, α)`` with task symbols as labels.

A `TaskNetwork` is the common currency of the translator (operator command → network), the planner
(network → plan) and the recognizer's reports. Decomposition (Definition 5) lives in `dsl.htn`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Mapping, NamedTuple


class TaskInstance(NamedTuple):
    """α(t): a task name with ground (or variable) arguments, ``pick_up(block1)``.

    A named tuple rather than a frozen dataclass: the planner builds one per subtask and hashes networks of
    them for loop cutting, and a tuple is built, hashed and compared in C."""

    name: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return f"{self.name}({', '.join(self.args)})"

    def to_json(self) -> dict:
        return {"task": self.name, "args": list(self.args)}


@dataclass(frozen=True)
class TaskNetwork:
    """T (the labels, in a stable order), α (label → `TaskInstance`) and ≺ (pairs of labels).

    `order` need not be transitively closed; `precedes` answers on the closure.
    """

    labels: tuple[str, ...]
    alpha: Mapping[str, TaskInstance] = field(hash=False)
    order: frozenset[tuple[str, str]] = frozenset()

    def __post_init__(self) -> None:
        if set(self.labels) != set(self.alpha):
            raise ValueError("TaskNetwork: labels and alpha disagree")
        for a, b in self.order:
            if a not in self.alpha or b not in self.alpha:
                raise ValueError(f"TaskNetwork: ordering ({a}, {b}) names an unknown task symbol")

    @staticmethod
    def build(tasks: Iterable[tuple[str, TaskInstance]], order: Iterable[tuple[str, str]] = ()) -> "TaskNetwork":
        pairs = list(tasks)
        return TaskNetwork(tuple(l for l, _ in pairs), dict(pairs), frozenset(order))

    def __hash__(self) -> int:
        return hash((self.labels, tuple(self.alpha[l] for l in self.labels), self.order))

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, TaskNetwork) and self.labels == other.labels
                and all(self.alpha[l] == other.alpha[l] for l in self.labels) and self.order == other.order)

    def closure(self) -> frozenset[tuple[str, str]]:
        """The transitive closure of ≺."""
        succ: dict[str, set[str]] = {l: set() for l in self.labels}
        for a, b in self.order:
            succ[a].add(b)
        out: set[tuple[str, str]] = set()
        for start in self.labels:
            stack, seen = list(succ[start]), set()
            while stack:
                n = stack.pop()
                if n in seen:
                    continue
                seen.add(n)
                out.add((start, n))
                stack.extend(succ[n])
        return frozenset(out)

    def precedes(self, a: str, b: str) -> bool:
        return (a, b) in self.closure()

    def to_json(self) -> dict:
        return {
            "tasks": [{"id": l, **self.alpha[l].to_json()} for l in self.labels],
            "order": [list(p) for p in sorted(self.order)],
        }
