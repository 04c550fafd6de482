"""The λ-calculus of lexicon semantics (seed 000, Section V.C): terms, parsing, printing, β-normal forms.

Terms: variables, constants, abstraction ``\\x. t``, application ``f(a, b)`` and ``t @ s``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Union


@dataclass(frozen=True)
class Var:
    name: str


@dataclass(frozen=True)
class Const:
    """A constant: a declared object, type, predicate, task/operator, or a built-in (``seq``, ``and``, ``the``…)."""

    name: str


@dataclass(frozen=True)
class Lam:
    var: str
    body: "Term"


@dataclass(frozen=True)
class App:
    """``fn(args…)``; ``t @ s`` is ``App(t, (s,))``."""

    fn: "Term"
    args: tuple["Term", ...]


Term = Union[Var, Const, Lam, App]
