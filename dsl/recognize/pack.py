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

from dsl.recognize.explain import done_key_with, Explanation, kinds_after, Move


def signature(e: Explanation) -> Hashable:
    """The class of `e`: equal signatures ⇔ equivalent explanations (see the module docstring)."""
    return e.kinds, e.done_key


def signature_after(e: Explanation, move: Move) -> Hashable:
    """`signature(build(e, move, …))` without building it: a class the recognizer already has costs no new
    explanation (nor a replayed placing's roots: a finished root's category is its recipe's, `Placing.closed`).
    It is what `build` is given as the new explanation's `kinds` and `done_key`."""
    placing = move.placing
    if placing.finished:
        return kinds_after(e, move.gi, None), done_key_with(e.done_key, placing.closed)
    return kinds_after(e, move.gi, placing.kid), e.done_key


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
