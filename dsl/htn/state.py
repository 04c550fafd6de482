"""STRIPS states (seed 000, Definition 1): an immutable set of ground atoms, indexed by predicate.

A `State` maps each predicate name to the frozenset of its argument tuples. Applying an action copies only the
small top-level mapping and rebuilds only the predicates the action touches, so a search that keeps thousands
of states alive shares almost all of their storage. States are hashable and compare by their atoms, which is
what cycle cutting on (state, network) pairs needs.

>>> s = State.from_atoms([("on", ("a", "table")), ("clear", ("a",))])
>>> s.holds("clear", ("a",)), s.apply(delete=[("clear", ("a",))], add=[("held", ("a",))]).holds("clear", ("a",))
(True, False)
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Iterator, Mapping

GroundAtom = tuple[str, tuple[str, ...]]
"""``(predicate, (arg, …))``: one ground atom."""

_EMPTY: frozenset[tuple[str, ...]] = frozenset()


@dataclass(frozen=True, eq=False, slots=True)
class State:
    """A set of ground atoms; `facts` is never mutated (treat it as read-only), empty predicates are absent."""

    facts: Mapping[str, frozenset[tuple[str, ...]]]
    _hash: int | None = field(init=False, repr=False, compare=False, default=None)
    """Computed on first use: most states of a search are never hashed (only those after decompositions are
    keyed for loop cutting)."""

    @staticmethod
    def from_atoms(atoms: Iterable[GroundAtom]) -> "State":
        table: dict[str, set[tuple[str, ...]]] = {}
        for pred, args in atoms:
            table.setdefault(pred, set()).add(tuple(args))
        return State({p: frozenset(v) for p, v in table.items() if v})

    def holds(self, predicate: str, args: tuple[str, ...]) -> bool:
        return args in self.facts.get(predicate, _EMPTY)

    def atoms_of(self, predicate: str) -> frozenset[tuple[str, ...]]:
        """Every argument tuple of `predicate` that holds."""
        return self.facts.get(predicate, _EMPTY)

    def atoms(self) -> Iterator[GroundAtom]:
        for pred in sorted(self.facts):
            for args in sorted(self.facts[pred]):
                yield pred, args

    def apply(self, delete: Iterable[GroundAtom] = (), add: Iterable[GroundAtom] = ()) -> "State":
        """``(s − del) ∪ add``: the STRIPS successor (an atom both deleted and added holds afterwards)."""
        dels: dict[str, list] = {}
        adds: dict[str, list] = {}
        for pred, args in delete:
            if pred in dels:
                dels[pred].append(args)
            else:
                dels[pred] = [args]
        for pred, args in add:
            if pred in adds:
                adds[pred].append(args)
            else:
                adds[pred] = [args]
        if not dels and not adds:
            return self
        facts = dict(self.facts)
        for pred, gone in dels.items():
            new = facts.get(pred, _EMPTY).difference(gone)
            if pred in adds:
                new = new.union(adds[pred])
            if new:
                facts[pred] = new
            else:
                facts.pop(pred, None)
        for pred, more in adds.items():
            if pred not in dels:
                facts[pred] = facts.get(pred, _EMPTY).union(more)
        return State(facts)

    def __hash__(self) -> int:
        h = self._hash
        if h is None:
            h = hash(frozenset(self.facts.items()))
            object.__setattr__(self, "_hash", h)
        return h

    def __eq__(self, other: object) -> bool:
        return isinstance(other, State) and hash(self) == hash(other) and self.facts == other.facts

    def __len__(self) -> int:
        return sum(len(v) for v in self.facts.values())

    def to_json(self) -> list[str]:
        return [f"{p}({', '.join(a)})" for p, a in self.atoms()]
