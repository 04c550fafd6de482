"""CCG categories as values (seed 000, Section IV): atomic, ``A/B``, ``A\\B`` and set arguments ``A\\{B,C}``.

Atomic categories may carry features (``NP[sg]``) and, in plan recognition, parameters (``Grasp(o)``).
The combinators, unification and the chart parser live in `dsl.ccg`; this module only defines the values.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Union


class Atomic(NamedTuple):
    """An atomic category; `features` are sorted, `params` are variable or object names (recognition).

    A named tuple, not a dataclass: plan recognition makes and hashes millions of these, and a tuple's
    constructor, hash and equality run in C (a frozen dataclass's are Python calls, 4× the cost of building
    one). Copies with changed fields are made by ``_replace``; compared with an `Atomic` only (a plain tuple of the
    same fields is equal to one, so the two are not mixed as keys).

    >>> Atomic("Grasp", params=("o",)) == Atomic("Grasp", (), ("o",)), str(Atomic("NP", ("sg",)))
    (True, 'NP[sg]')
    """

    name: str
    features: tuple[str, ...] = ()
    params: tuple[str, ...] = ()

    def __str__(self) -> str:
        text = self.name
        if self.params:
            text += "(" + ", ".join(self.params) + ")"
        if self.features:
            text += "[" + ",".join(self.features) + "]"
        return text


@dataclass(frozen=True)
class Functor:
    """``result/argument`` (direction ``"/"``, looks right) or ``result\\argument`` (``"\\"``, looks left)."""

    result: "Category"
    direction: str
    argument: "Category"

    def __str__(self) -> str:
        return f"{_wrap(self.result)}{self.direction}{_wrap(self.argument)}"


@dataclass(frozen=True)
class SetFunctor:
    """``result\\{A, B}``: consumes every member of `arguments`, in any order, from one direction."""

    result: "Category"
    direction: str
    arguments: tuple["Category", ...]

    def __str__(self) -> str:
        inner = ", ".join(str(a) for a in self.arguments)
        return f"{_wrap(self.result)}{self.direction}{{{inner}}}"


Category = Union[Atomic, Functor, SetFunctor]


def _wrap(c: Category) -> str:
    return f"({c})" if isinstance(c, Functor) else str(c)


def atoms(c: Category) -> tuple[Atomic, ...]:
    """Every atomic category occurring in `c`, left to right."""
    if isinstance(c, Atomic):
        return (c,)
    if isinstance(c, Functor):
        return atoms(c.result) + atoms(c.argument)
    out = atoms(c.result)
    for a in c.arguments:
        out += atoms(a)
    return out
