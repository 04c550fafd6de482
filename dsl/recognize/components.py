"""Independent components of explanations (docs/recognition.md, "Goals on different objects never mix"):
each component holds the explanations of the observations on one set of objects, and the explanations of
the whole history are the products of the components' (`product`)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from dsl.recognize.explain import Done, Explanation


@dataclass(frozen=True)
class Component:
    """Explanations (log weight, explanation) of the observations on one set of objects.

    Packed, each is a class of equivalent explanations: its summed log weight and a representative, with
    `counts` (how many explanations the class stands for), most probable first.

    When the lexicon relates only roots of one object, goals on different objects are independent: the
    explanations of the whole history are the products of the components' explanations, and each component
    keeps its own beam.
    """

    objects: frozenset[str]
    explanations: tuple[tuple[float, Explanation], ...]
    approximate: bool = False
    counts: tuple[int, ...] = ()

    def packed(self) -> tuple[tuple[float, Explanation, int], ...]:
        """(log weight of the class, representative, how many explanations the class stands for)."""
        counts = self.counts or (1,) * len(self.explanations)
        return tuple((lw, e, n) for (lw, e), n in zip(self.explanations, counts))

    @property
    def count(self) -> int:
        """How many explanations (unpacked) the component stands for."""
        return sum(self.counts) if self.counts else len(self.explanations)


def join(x: Explanation, y: Explanation) -> Explanation:
    """The explanation of two independent components' observations: `x`'s and `y`'s groups and finished roots
    together, their weights multiplied."""
    counts = dict(x.done_key)
    for k, n in y.done_key:
        counts[k] = counts.get(k, 0) + n
    done = x.done
    for node in y.finished:
        done = Done(node, done)
    fresh = [i for i, n in enumerate(y.done_names) if n not in x.done_names]
    return Explanation(x.groups + y.groups, done, x.log_choice + y.log_choice, x.log_done + y.log_done,
                       tuple(sorted(counts.items())), x.done_names + tuple(y.done_names[i] for i in fresh),
                       x.done_examples + tuple(y.done_examples[i] for i in fresh),
                       tuple(sorted(x.kinds + y.kinds)))


def product(components: Iterable[Component]) -> Component | None:
    """The product of components, most probable first."""
    out: Component | None = None
    for c in components:
        if out is None:
            out = c
            continue
        pairs = [(ax + ay, join(x, y), nx * ny)
                 for ax, x, nx in out.packed() for ay, y, ny in c.packed()]
        pairs.sort(key=lambda p: -p[0])
        packed = bool(out.counts or c.counts)
        out = Component(out.objects | c.objects, tuple((p[0], p[1]) for p in pairs),
                        out.approximate or c.approximate, tuple(p[2] for p in pairs) if packed else ())
    return out
