"""Unification of CCG categories (seed 000, Section IV) with features and set arguments.

Features: an atomic category without features is underspecified and unifies with any feature set of the same
name (``NP`` ~ ``NP[sg]`` → ``NP[sg]``); two feature sets unify when one contains the other (``NP[sg]`` ~
``NP[pl]`` fails). Parameters (plan recognition's ``Grasp(o)``) must be equal. Set arguments ``A\\{B,C}`` unify
member by member under some pairing, so the order in which members are written is immaterial.
"""
from __future__ import annotations

from itertools import permutations

from dsl.core import Atomic, Category, Functor, SetFunctor


def normal_category(c: Category) -> Category:
    """`c` with set functors of one member written as plain functors and empty sets removed, recursively."""
    if isinstance(c, Atomic):
        return c
    if isinstance(c, Functor):
        return Functor(normal_category(c.result), c.direction, normal_category(c.argument))
    result = normal_category(c.result)
    members = tuple(normal_category(a) for a in c.arguments)
    if not members:
        return result
    if len(members) == 1:
        return Functor(result, c.direction, members[0])
    return SetFunctor(result, c.direction, members)


def unify(a: Category, b: Category) -> Category | None:
    """The most specific category both `a` and `b` describe, or None when they clash.

    >>> str(unify(Atomic("NP", ("sg",)), Atomic("NP")))
    'NP[sg]'
    >>> unify(Atomic("NP", ("sg",)), Atomic("NP", ("pl",))) is None
    True
    """
    return _unify(normal_category(a), normal_category(b))


def _unify(a: Category, b: Category) -> Category | None:
    if isinstance(a, Atomic) and isinstance(b, Atomic):
        if a.name != b.name or (a.params and b.params and a.params != b.params):
            return None
        fa, fb = set(a.features), set(b.features)
        if not (fa <= fb or fb <= fa):
            return None
        return Atomic(a.name, tuple(sorted(fa | fb)), a.params or b.params)
    if isinstance(a, Functor) and isinstance(b, Functor):
        if a.direction != b.direction:
            return None
        result = _unify(a.result, b.result)
        argument = _unify(a.argument, b.argument) if result is not None else None
        return None if argument is None else Functor(result, a.direction, argument)
    if isinstance(a, SetFunctor) and isinstance(b, SetFunctor):
        if a.direction != b.direction or len(a.arguments) != len(b.arguments):
            return None
        result = _unify(a.result, b.result)
        if result is None:
            return None
        for order in permutations(b.arguments):
            members = [_unify(x, y) for x, y in zip(a.arguments, order)]
            if all(m is not None for m in members):
                return SetFunctor(result, a.direction, tuple(members))
        return None
    return None


def unifies(a: Category, b: Category) -> bool:
    return unify(a, b) is not None


def result_chain(c: Category) -> list[Category]:
    """`c`, its result, its result's result, … down to an atomic category."""
    out = [c]
    while not isinstance(c, Atomic):
        c = c.result
        out.append(c)
    return out
