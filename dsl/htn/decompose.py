"""Task decomposition (seed 000, Definition 5, with the erratum of DESIGN.md) as a pure function.

``tn1 --(t, m)--> tn2``: the task symbol `t` is replaced by fresh symbols for the method's subtasks;

* ``≺1′ = {(t1, t2) ∈ ≺1 | t1 ≠ t ∧ t2 ≠ t}`` — every other constraint is kept unchanged;
* the method's own order ``≺m`` is added on the new symbols;
* the inherited orderings go **only to the new subtasks** (the erratum: the paper's ``T2`` would order `t`'s
  predecessors before unrelated old tasks too):
  ``{(t1, t2) ∈ T1′ × Tm | (t1, t) ∈ ≺1}`` and ``{(t2, t1) ∈ Tm × T1′ | (t, t1) ∈ ≺1}``.

Definition 3 takes ≺ to be a partial order (transitively closed). `TaskNetwork.order` need not be closed, so
when the method has no subtasks the pairs ``t1 ≺ t ≺ t2`` are kept as ``t1 ≺ t2``; then the closure of the
result restricted to the old tasks always equals the closure of the input restricted to them.

New symbols are ``<t>.<subtask label>`` (``g.take``), so the labels of a decomposition say where they came
from; a clash with an existing symbol gets a ``#n`` suffix.

>>> from dsl.core.network import TaskInstance, TaskNetwork
>>> from dsl.core.ir import Method, Param, Subtask
>>> tn = TaskNetwork.build([("g", TaskInstance("grasp", ("b",))), ("up", TaskInstance("UP", ("b",)))], [("g", "up")])
>>> m = Method("grasp_1", "grasp", ("o",), (Param("o", "block"),),
...            subtasks=(Subtask("reach", "REACH", ("o",)), Subtask("close", "CLOSE", ("o",))),
...            order=(("reach", "close"),))
>>> sorted(decompose(tn, "g", m, {"o": "b"}).order)
[('g.close', 'up'), ('g.reach', 'g.close'), ('g.reach', 'up')]
"""
from __future__ import annotations

from typing import Mapping

from dsl.core import Method
from dsl.core import TaskInstance, TaskNetwork


def subtask_labels(network: TaskNetwork, label: str, method: Method) -> dict[str, str]:
    """The fresh task symbol of each of the method's subtasks (method label → network label)."""
    taken = set(network.labels) - {label}
    out: dict[str, str] = {}
    for sub in method.subtasks:
        fresh = f"{label}.{sub.label}"
        n = 2
        while fresh in taken:
            fresh = f"{label}.{sub.label}#{n}"
            n += 1
        taken.add(fresh)
        out[sub.label] = fresh
    return out


def decompose(network: TaskNetwork, label: str, method: Method, binding: Mapping[str, str],
              labels: Mapping[str, str] | None = None) -> TaskNetwork:
    """Replace task symbol `label` of `network` by `method`'s subtasks under `binding` (Definition 5).

    `binding` maps the method's variables to objects; a subtask argument that is not bound stays as written
    (a constant). `labels` may give the fresh symbols (default `subtask_labels`). Raises ValueError when
    `label` is not a task of the network. The input is not changed.
    """
    if label not in network.alpha:
        raise ValueError(f"decompose: {label!r} is not a task symbol of the network")
    fresh = labels if labels is not None else subtask_labels(network, label, method)
    new_labels, alpha, order = decompose_parts(network.labels, network.alpha, network.order, label, method,
                                               binding, fresh)
    return TaskNetwork(new_labels, alpha, order)


def decompose_parts(labels: tuple[str, ...], alpha: Mapping[str, TaskInstance], order: frozenset,
                    label: str, method: Method, binding: Mapping[str, str],
                    fresh: Mapping[str, str]) -> tuple[tuple[str, ...], dict[str, TaskInstance], frozenset]:
    """Definition 5 on the parts ``(T, α, ≺)`` of a network: what `decompose` computes, without building a
    `TaskNetwork` (the planner calls this directly, so both use one implementation)."""
    new_alpha = dict(alpha)
    del new_alpha[label]
    get = binding.get
    new_labels = []
    for sub in method.subtasks:
        n = fresh[sub.label]
        new_labels.append(n)
        new_alpha[n] = TaskInstance(sub.task, tuple([get(a, a) for a in sub.args]))
    before = [a for a, b in order if b == label] if order else None
    after = [b for a, b in order if a == label] if order else None
    if before or after:
        new_order = [(a, b) for a, b in order if a != label and b != label]
        for n in new_labels:
            new_order.extend([(p, n) for p in before])
            new_order.extend([(n, s) for s in after])
        if not new_labels:
            new_order.extend([(p, s) for p in before for s in after])
    else:
        new_order = list(order)
    if method.order:
        new_order.extend([(fresh[a], fresh[b]) for a, b in method.order])
    position = labels.index(label)
    return labels[:position] + tuple(new_labels) + labels[position + 1:], new_alpha, frozenset(new_order)
