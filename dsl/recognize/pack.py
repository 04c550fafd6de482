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


class Signatures:
    """Signatures as pairs of numbers, and a signature after a move found from its parent's numbers: what the
    recognizer's classes are keyed on (`Recognizer._packed`). Equal numbers ⇔ equal `signature`s: each
    distinct multiset of group keys (`Explanation.kinds`) and of finished roots (`done_key`) is numbered the
    first time it is seen, and what a move makes of a numbered multiset — a key number out, another in, or a
    finished root more — is found once (`kinds_after`, `done_key_with`) and then looked up by numbers, so a
    move costs no sorted tuple (a parent's multisets are the classes of the step before, and recur).

    >>> sig = Signatures()
    >>> sig.of(Explanation(kinds=(1, 3))) == sig.of(Explanation(kinds=(1, 3))) != sig.of(Explanation(kinds=(3,)))
    True
    """

    __slots__ = ("kinds", "kinds_number", "dones", "done_number", "kinds_moves", "done_moves")

    def __init__(self) -> None:
        self.kinds: list[tuple[int, ...]] = []
        self.kinds_number: dict[tuple[int, ...], int] = {}
        self.dones: list[tuple] = []
        self.done_number: dict[tuple, int] = {}
        self.kinds_moves: dict[tuple[int, int | None, int | None], int] = {}
        self.done_moves: dict[tuple[int, tuple], int] = {}

    def __len__(self) -> int:
        return len(self.kinds) + len(self.dones) + len(self.kinds_moves) + len(self.done_moves)

    def _kinds(self, kinds: tuple[int, ...]) -> int:
        n = self.kinds_number.get(kinds)
        if n is None:
            n = self.kinds_number[kinds] = len(self.kinds)
            self.kinds.append(kinds)
        return n

    def _done(self, done_key: tuple) -> int:
        n = self.done_number.get(done_key)
        if n is None:
            n = self.done_number[done_key] = len(self.dones)
            self.dones.append(done_key)
        return n

    def of(self, e: Explanation) -> tuple[int, int]:
        """The numbers of `signature(e)`."""
        return self._kinds(e.kinds), self._done(e.done_key)

    def after(self, numbers: tuple[int, int], e: Explanation, move: Move) -> tuple[int, int]:
        """The numbers of `signature_after(e, move)`, where `numbers` are `of(e)`."""
        placing = move.placing
        old = None if move.gi is None else e.groups[move.gi].kid
        new = None if placing.finished else placing.kid
        kn, dn = numbers
        at = (kn, old, new)
        kinds = self.kinds_moves.get(at)
        if kinds is None:
            kinds = self.kinds_moves[at] = self._kinds(kinds_after(e, move.gi, new))
        if not placing.finished:
            return kinds, dn
        at = (dn, placing.closed)
        done = self.done_moves.get(at)
        if done is None:
            done = self.done_moves[at] = self._done(done_key_with(e.done_key, placing.closed))
        return kinds, done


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
