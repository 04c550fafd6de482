"""Exact packing of explanations (docs/recognition.md, "Packing"): the class signature of an explanation.

Two explanations of the same observations are *equivalent* when there is a bijection between their goal
instances (groups), and for each pair a bijection between their roots and a strictly increasing map of the
observation indices, that keep every root's kind, category (with its parameters) and awaited layers and map
its indices (`lo`, `hi`, and a waiting root's `bound` and `layer_hi`); and their finished roots have the same
multiset of categories. Everything the recognizer does with indices compares two indices *of one group* —
consumption and filling take roots of one instance only, the analysis of an instance reads its own roots —
or compares one with a later observation's index, and all of that commutes with an increasing map per group;
lexical choices and group weights depend only on categories and those comparisons. So equivalent
explanations have, for every future observation, extensions that correspond one to one, with equal weight
changes, into equivalent explanations, and equal reports: the recognizer keeps one *packed* explanation per
class with the summed weight (as a packed CKY chart keeps one item per span and category).

The signature is the multiset of the groups' canonical keys (`keys.group_key`: roots by start, indices
replaced by their ranks within the group; compared by the number the recognizer gives each distinct key) and
the finished roots' multiset: equal signatures ⇔ equivalent explanations.
"""
from __future__ import annotations

import math
from typing import Hashable

from dsl.recognize.explain import done_key_after, done_key_with, Explanation, kinds_after, Move


def signature(e: Explanation) -> Hashable:
    """The class of `e`: equal signatures ⇔ equivalent explanations (see the module docstring)."""
    return e.kinds, e.done_key


def signature_after(e: Explanation, move: Move) -> Hashable:
    """`signature(build(e, move, …))` without building it: a class the recognizer already has costs no new
    explanation."""
    placing = move.placing
    if placing.finished:
        return kinds_after(e, move.gi, None), done_key_after(e, placing.placed)
    return kinds_after(e, move.gi, placing.kid), e.done_key


_MASK = (1 << 64) - 1


def _mixed(n: int) -> int:
    """A key number's 64-bit hash (splitmix64's finalizer): sums of them tell multisets apart."""
    z = (n + 0x9E3779B97F4A7C15) & _MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
    return z ^ (z >> 31)


class Signatures:
    """Signatures as pairs of numbers, and a signature after a move found from its parent's numbers in O(1):
    what the recognizer's classes are looked up by (`Classes`). The group keys' multiset (`Explanation.kinds`)
    is told by the sum of its key numbers' 64-bit hashes (a move takes one out and puts one in: no sorted tuple
    is made), the finished roots' (`done_key`) by a number given the first time it is seen, and what a
    finished root makes of it is found once. Equal signatures give equal numbers; different multisets of
    keys may, rarely, give equal sums, so `Classes` compares the multisets where the numbers meet.

    >>> sig = Signatures()
    >>> sig.of(Explanation(kinds=(1, 3))) == sig.of(Explanation(kinds=(1, 3))) != sig.of(Explanation(kinds=(3,)))
    True
    """

    __slots__ = ("mixed", "dones", "done_number", "done_moves")

    def __init__(self) -> None:
        self.mixed: list[int] = []
        """`_mixed` of every key number so far, by number."""
        self.dones: list[tuple] = []
        self.done_number: dict[tuple, int] = {}
        self.done_moves: dict[tuple[int, tuple], int] = {}

    def __len__(self) -> int:
        return len(self.dones) + len(self.done_moves)

    def _mix(self, kid: int) -> int:
        mixed = self.mixed
        while len(mixed) <= kid:
            mixed.append(_mixed(len(mixed)))
        return mixed[kid]

    def _done(self, done_key: tuple) -> int:
        n = self.done_number.get(done_key)
        if n is None:
            n = self.done_number[done_key] = len(self.dones)
            self.dones.append(done_key)
        return n

    def of(self, e: Explanation) -> tuple[int, int]:
        """The numbers of `signature(e)`."""
        kinds = e.kinds
        if kinds and kinds[-1] >= len(self.mixed):
            self._mix(kinds[-1])
        mixed = self.mixed
        return sum(mixed[k] for k in kinds) & _MASK, self._done(e.done_key)

    def after(self, numbers: tuple[int, int], e: Explanation, move: Move) -> tuple[int, int]:
        """The numbers of `signature_after(e, move)`, where `numbers` are `of(e)`."""
        placing = move.placing
        kinds, dn = numbers
        if move.gi is not None:
            kinds -= self.mixed[e.groups[move.gi].kid]
        if not placing.finished:
            kid = placing.kid
            return (kinds + (self.mixed[kid] if kid < len(self.mixed) else self._mix(kid))) & _MASK, dn
        at = (dn, placing.closed)
        done = self.done_moves.get(at)
        if done is None:
            done = self.done_moves[at] = self._done(done_key_with(e.done_key, placing.closed))
        return kinds & _MASK, done


def kinds_of(e: Explanation, move: Move) -> tuple[int, ...]:
    """`Explanation.kinds` of what `move` makes of `e`."""
    return kinds_after(e, move.gi, None if move.placing.finished else move.placing.kid)


class Classes:
    """One step's classes in the order they arose, each [parent, move, log weights, count, kinds, numbers]: the
    first explanation of the class as its parent and move, the log weights and the count of its explanations,
    its multiset of group keys (None until compared) and its `Signatures` numbers. Looked up by `Signatures` numbers; where numbers meet,
    the multisets of keys are compared (`kinds_of`), so a class holds exactly the explanations of one
    signature."""

    __slots__ = ("kept", "index", "more")

    def __init__(self) -> None:
        self.kept: list[list] = []
        self.index: dict[tuple[int, int], int] = {}
        self.more: dict[tuple[int, int], list[int]] = {}
        """Further classes whose numbers are another's (their multisets of keys differ)."""

    def add(self, numbers: tuple[int, int], parent: Explanation, move: Move, lw: float, count: int) -> None:
        """Count an explanation (`move` of `parent`, log weight `lw`, standing for `count`) in its class."""
        at = self.index.get(numbers)
        if at is None:
            self.index[numbers] = len(self.kept)
            self.kept.append([parent, move, [lw], count, None, numbers])
            return
        kinds = kinds_of(parent, move)
        for i in (at, *self.more.get(numbers, ())):
            c = self.kept[i]
            if c[4] is None:
                c[4] = kinds_of(c[0], c[1])
            if c[4] == kinds:
                c[2].append(lw)
                c[3] += count
                return
        self.more.setdefault(numbers, []).append(len(self.kept))
        self.kept.append([parent, move, [lw], count, kinds, numbers])


def log_sum(logs: list[float]) -> float:
    """log Σ exp(x) over `logs` (not empty): a class's log weight from its explanations' (the largest factored
    out, so nothing overflows).

    >>> round(log_sum([math.log(1.0), math.log(3.0)]), 12) == round(math.log(4.0), 12)
    True
    """
    top = max(logs)
    if len(logs) == 1 or top == -math.inf:
        return top
    return top + math.log(sum(math.exp(x - top) for x in logs))
