"""The combinators of seed 000, Section IV, each building the λ-term of its result and β-normalizing it.

=======  ==========================  ==============================  ==========================
rule     left          right         result                          semantics
=======  ==========================  ==============================  ==========================
``>``    ``X/Y`` f     ``Y`` a       ``X``                           ``f(a)``
``<``    ``Y`` a       ``X\\Y`` f     ``X``                           ``f(a)``
``>B``   ``X/Y`` f     ``Y/Z`` g     ``X/Z``                         ``λz. f(g(z))``
``<B``   ``Y\\Z`` g     ``X\\Y`` f     ``X\\Z``                         ``λz. f(g(z))``
``<Bx``  ``Y/Z`` g     ``X\\Y`` f     ``X/Z``  (backward crossed)      ``λz. f(g(z))``
``>T``   ``X`` a                     ``T/(T\\X)``                     ``λF. F(a)``
``<T``   ``X`` a                     ``T\\(T/X)``                     ``λF. F(a)``
=======  ==========================  ==============================  ==========================

Backward crossed composition is restricted, as in Steedman's grammar of English, to a functor Y (the
verb-phrase case ``(S\\NP)/NP  (S\\NP)\\(S\\NP) ⇒ (S\\NP)/NP``): with an atomic Y a modifier such as
``NP\\NP`` ("and the ball") could cross into a function still waiting for its argument, which permutes
arguments and reorders conjuncts. (The chart further keeps type-raised categories out of it.)

Set arguments ``X/{A,B}`` and ``X\\{A,B}`` take part in application: any member may be consumed first, the
rest remains a set (a plain functor once one member is left). The λ-term of a set functor takes its members'
meanings in the order the members are written, whatever order they arrive in. Composition and raising apply
to plain functors only. Type raising is restricted to the lexicon's raisable categories and to the targets
``T`` that some lexical category can consume (`raise_targets`), so the chart stays finite.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from dsl.core import Atomic, Category, Functor, SetFunctor
from dsl.core import App, Lam, Term, Var, apply, fresh_name, names, normalize_lf

from dsl.ccg.unify import normal_category, result_chain, unify

FORWARD, BACKWARD = "/", "\\"


@dataclass(frozen=True)
class Sign:
    """A category paired with its (normalized) logical form."""

    category: Category
    lf: Term


def _sign(category: Category, lf: Term) -> Sign:
    return Sign(normal_category(category), normalize_lf(lf))


def _consume(functor: Category, direction: str, argument: Category) -> list[tuple[Category, int, int]]:
    """Ways `functor` (looking in `direction`) takes `argument`: (remaining category, member index, members)."""
    if isinstance(functor, Functor) and functor.direction == direction:
        return [(functor.result, 0, 1)] if unify(functor.argument, argument) is not None else []
    if isinstance(functor, SetFunctor) and functor.direction == direction:
        out, seen = [], set()
        for i, member in enumerate(functor.arguments):
            if unify(member, argument) is None:
                continue
            rest = functor.arguments[:i] + functor.arguments[i + 1:]
            if rest in seen:
                continue
            seen.add(rest)
            remaining = normal_category(SetFunctor(functor.result, direction, rest))
            out.append((remaining, i, len(functor.arguments)))
        return out
    return []


def _apply_member(f: Term, a: Term, index: int, count: int) -> Term:
    """``λv…. f(v_0, …, a, …, v_{count-1})`` with `a` in position `index`: the set functor's remaining λ."""
    if count == 1:
        return apply(f, a)
    avoid = set(names(f) | names(a))
    holes = []
    for _ in range(count - 1):
        v = fresh_name("v", avoid)
        avoid.add(v)
        holes.append(v)
    args: list[Term] = [Var(v) for v in holes]
    args.insert(index, a)
    body: Term = apply(f, *args)
    for v in reversed(holes):
        body = Lam(v, body)
    return body


def forward_application(left: Sign, right: Sign) -> list[Sign]:
    return [_sign(rest, _apply_member(left.lf, right.lf, i, n))
            for rest, i, n in _consume(left.category, FORWARD, right.category)]


def backward_application(left: Sign, right: Sign) -> list[Sign]:
    return [_sign(rest, _apply_member(right.lf, left.lf, i, n))
            for rest, i, n in _consume(right.category, BACKWARD, left.category)]


_TEMP = "%z"
"""Binder of the λ a combinator builds. Not an identifier of the language, so it occurs in no normalized
term (`normalize_lf` renames every binder canonically); it never survives normalization."""


def _compose(f: Term, g: Term) -> Term:
    return Lam(_TEMP, apply(f, apply(g, Var(_TEMP))))


def forward_composition(left: Sign, right: Sign) -> list[Sign]:
    """``X/Y  Y/Z ⇒ X/Z``."""
    x, y = left.category, right.category
    if not (isinstance(x, Functor) and x.direction == FORWARD and isinstance(y, Functor) and y.direction == FORWARD):
        return []
    if unify(x.argument, y.result) is None:
        return []
    return [_sign(Functor(x.result, FORWARD, y.argument), _compose(left.lf, right.lf))]


def backward_composition(left: Sign, right: Sign) -> list[Sign]:
    """``Y\\Z  X\\Y ⇒ X\\Z``."""
    y, x = left.category, right.category
    if not (isinstance(x, Functor) and x.direction == BACKWARD and isinstance(y, Functor)
            and y.direction == BACKWARD):
        return []
    if unify(x.argument, y.result) is None:
        return []
    return [_sign(Functor(x.result, BACKWARD, y.argument), _compose(right.lf, left.lf))]


def backward_crossed_composition(left: Sign, right: Sign) -> list[Sign]:
    """``Y/Z  X\\Y ⇒ X/Z``, only when Y is itself a functor (see the module docstring)."""
    y, x = left.category, right.category
    if not (isinstance(x, Functor) and x.direction == BACKWARD and isinstance(y, Functor)
            and y.direction == FORWARD and not isinstance(x.argument, Atomic)):
        return []
    if unify(x.argument, y.result) is None:
        return []
    return [_sign(Functor(x.result, FORWARD, y.argument), _compose(right.lf, left.lf))]


BINARY_RULES = {
    ">": forward_application,
    "<": backward_application,
    ">B": forward_composition,
    "<B": backward_composition,
    "<Bx": backward_crossed_composition,
}
"""Binary combinators by the seed's names, in the order the chart tries them."""


def _raise_term(a: Term) -> Term:
    return Lam(_TEMP, App(Var(_TEMP), (a,)))


def forward_raise(sign: Sign, target: Category) -> Sign:
    """``X ⇒ T/(T\\X)``, ``λF. F(a)``."""
    return _sign(Functor(target, FORWARD, Functor(target, BACKWARD, sign.category)), _raise_term(sign.lf))


def backward_raise(sign: Sign, target: Category) -> Sign:
    """``X ⇒ T\\(T/X)``, ``λF. F(a)``."""
    return _sign(Functor(target, BACKWARD, Functor(target, FORWARD, sign.category)), _raise_term(sign.lf))


@dataclass(frozen=True)
class RaiseTargets:
    """For each raisable atomic name, the ``T`` of ``>T`` (forward) and ``<T`` (backward) worth building."""

    forward: dict[str, tuple[Category, ...]]
    backward: dict[str, tuple[Category, ...]]

    def __hash__(self) -> int:
        return hash((tuple(sorted(self.forward.items())), tuple(sorted(self.backward.items()))))

    def for_category(self, c: Category, direction: str) -> tuple[Category, ...]:
        if not isinstance(c, Atomic):
            return ()
        table = self.forward if direction == FORWARD else self.backward
        return table.get(c.name, ())


def raise_targets(categories: Iterable[Category], raisable: Iterable[str]) -> RaiseTargets:
    """Targets ``T`` for raising `raisable` categories: those of some ``T\\X`` (``>T``) or ``T/X`` (``<T``)
    on the result chain of a lexical category, X a raisable atomic category.

    Raising to any other ``T`` could never combine with anything in the lexicon except by application, which
    the normal form forbids (a raised category is never the primary functor of the matching application).
    """
    names_ = set(raisable)
    forward: dict[str, list[Category]] = {n: [] for n in names_}
    backward: dict[str, list[Category]] = {n: [] for n in names_}
    for category in categories:
        for c in result_chain(normal_category(category)):
            if isinstance(c, Functor) and isinstance(c.argument, Atomic) and c.argument.name in names_:
                table = forward if c.direction == BACKWARD else backward
                if c.result not in table[c.argument.name]:
                    table[c.argument.name].append(c.result)
    return RaiseTargets({k: tuple(v) for k, v in forward.items() if v},
                        {k: tuple(v) for k, v in backward.items() if v})
