"""The combinators of seed 000, Section IV: which categories they join (`BINARY_OUTCOMES`) and the λ-terms they build.

Each combinator is a function on categories returning `Outcome`s (the result category and how its λ-term is
made from the two signs'); `BINARY_RULES` are the same combinators on `Sign`s, with the λ-term built and
β-normalized by `dsl.core.normalize_lf` (`NamedSemantics`). The chart combines categories once per pair
and builds logical forms through a `Semantics` (by default the hash-consed `dsl.ccg.lf.TermStore`).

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
from typing import Callable, Iterable, NamedTuple, Protocol, TypeVar

from dsl.core import Atomic, Category, Functor, SetFunctor
from dsl.core import App, Lam, Term, Var, apply, fresh_name, names, normalize_lf, size_exceeds

from dsl.ccg.unify import normal_category, result_chain, unify

FORWARD, BACKWARD = "/", "\\"


@dataclass(frozen=True)
class Sign:
    """A category paired with its (normalized) logical form."""

    category: Category
    lf: Term


class Outcome(NamedTuple):
    """One way a binary combinator joins two categories: the result category, which sign's λ-term is the
    function (`functor` 0: the left one, 1: the right one), and whether the λ-term is the composition
    ``λz. f(g(z))`` or the application of the function to the other sign's λ-term (as member `index` of
    `count`, for set arguments: `application_term`)."""

    category: Category
    functor: int
    composition: bool = False
    index: int = 0
    count: int = 1


H = TypeVar("H")


class Semantics(Protocol[H]):
    """How a chart builds, packs and measures logical forms: handles `H` equal exactly when the normalized
    logical forms (`dsl.core.normalize_lf`) are. `NamedSemantics` normalizes whole `dsl.core` terms;
    `dsl.ccg.lf.TermStore`, the chart's default, keeps them hash-consed and normalizes as it builds."""

    def lexical(self, term: Term) -> H: ...
    def combine(self, outcome: Outcome, left: H, right: H) -> H: ...
    def type_raise(self, a: H) -> H: ...
    def exceeds(self, lf: H, limit: int) -> bool: ...
    def term(self, lf: H) -> Term: ...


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


def application_term(f: Term, a: Term, index: int = 0, count: int = 1) -> Term:
    """``f(a)``, or ``λv…. f(v_0, …, a, …, v_{count-1})`` with `a` in position `index`: what is left of a set
    functor of `count` members once one is consumed (not normalized)."""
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


_TEMP = "%z"
"""Binder of the λ a combinator builds. Not an identifier of the language, so it occurs in no normalized
term (`normalize_lf` renames every binder canonically); it never survives normalization."""


def composition_term(f: Term, g: Term) -> Term:
    """``λz. f(g(z))`` (not normalized)."""
    return Lam(_TEMP, apply(f, apply(g, Var(_TEMP))))


def forward_application_outcomes(x: Category, y: Category) -> list[Outcome]:
    """``X/Y  Y ⇒ X``."""
    return [Outcome(normal_category(rest), 0, False, i, n) for rest, i, n in _consume(x, FORWARD, y)]


def backward_application_outcomes(y: Category, x: Category) -> list[Outcome]:
    """``Y  X\\Y ⇒ X``."""
    return [Outcome(normal_category(rest), 1, False, i, n) for rest, i, n in _consume(x, BACKWARD, y)]


def forward_composition_outcomes(x: Category, y: Category) -> list[Outcome]:
    """``X/Y  Y/Z ⇒ X/Z``."""
    if not (isinstance(x, Functor) and x.direction == FORWARD and isinstance(y, Functor) and y.direction == FORWARD):
        return []
    if unify(x.argument, y.result) is None:
        return []
    return [Outcome(normal_category(Functor(x.result, FORWARD, y.argument)), 0, True)]


def backward_composition_outcomes(y: Category, x: Category) -> list[Outcome]:
    """``Y\\Z  X\\Y ⇒ X\\Z``."""
    if not (isinstance(x, Functor) and x.direction == BACKWARD and isinstance(y, Functor)
            and y.direction == BACKWARD):
        return []
    if unify(x.argument, y.result) is None:
        return []
    return [Outcome(normal_category(Functor(x.result, BACKWARD, y.argument)), 1, True)]


def backward_crossed_composition_outcomes(y: Category, x: Category) -> list[Outcome]:
    """``Y/Z  X\\Y ⇒ X/Z``, only when Y is itself a functor (see the module docstring)."""
    if not (isinstance(x, Functor) and x.direction == BACKWARD and isinstance(y, Functor)
            and y.direction == FORWARD and not isinstance(x.argument, Atomic)):
        return []
    if unify(x.argument, y.result) is None:
        return []
    return [Outcome(normal_category(Functor(x.result, FORWARD, y.argument)), 1, True)]


BINARY_OUTCOMES: dict[str, Callable[[Category, Category], list[Outcome]]] = {
    ">": forward_application_outcomes,
    "<": backward_application_outcomes,
    ">B": forward_composition_outcomes,
    "<B": backward_composition_outcomes,
    "<Bx": backward_crossed_composition_outcomes,
}
"""Binary combinators by the seed's names, in the order the chart tries them, on categories."""


def raised_category(category: Category, target: Category, direction: str) -> Category:
    """``T/(T\\X)`` (forward) or ``T\\(T/X)`` (backward) for X = `category`."""
    inner = BACKWARD if direction == FORWARD else FORWARD
    return normal_category(Functor(target, direction, Functor(target, inner, category)))


class NamedSemantics:
    """Logical forms as `dsl.core` terms, each combination built whole and normalized by `normalize_lf`:
    the definition the chart's `dsl.ccg.lf.TermStore` must agree with (the tests run both)."""

    def lexical(self, term: Term) -> Term:
        return normalize_lf(term)

    def combine(self, outcome: Outcome, left: Term, right: Term) -> Term:
        f, a = (left, right) if outcome.functor == 0 else (right, left)
        if outcome.composition:
            return normalize_lf(composition_term(f, a))
        return normalize_lf(application_term(f, a, outcome.index, outcome.count))

    def type_raise(self, a: Term) -> Term:
        return normalize_lf(raise_term(a))

    def exceeds(self, lf: Term, limit: int) -> bool:
        return size_exceeds(lf, limit)

    def term(self, lf: Term) -> Term:
        return lf


def _signs(rule: str, left: Sign, right: Sign) -> list[Sign]:
    named = NamedSemantics()
    return [Sign(o.category, named.combine(o, left.lf, right.lf))
            for o in BINARY_OUTCOMES[rule](left.category, right.category)]


def forward_application(left: Sign, right: Sign) -> list[Sign]:
    return _signs(">", left, right)


def backward_application(left: Sign, right: Sign) -> list[Sign]:
    return _signs("<", left, right)


def forward_composition(left: Sign, right: Sign) -> list[Sign]:
    """``X/Y  Y/Z ⇒ X/Z``."""
    return _signs(">B", left, right)


def backward_composition(left: Sign, right: Sign) -> list[Sign]:
    """``Y\\Z  X\\Y ⇒ X\\Z``."""
    return _signs("<B", left, right)


def backward_crossed_composition(left: Sign, right: Sign) -> list[Sign]:
    """``Y/Z  X\\Y ⇒ X/Z``, only when Y is itself a functor (see the module docstring)."""
    return _signs("<Bx", left, right)


BINARY_RULES = {
    ">": forward_application,
    "<": backward_application,
    ">B": forward_composition,
    "<B": backward_composition,
    "<Bx": backward_crossed_composition,
}
"""Binary combinators by the seed's names, in the order the chart tries them, on signs."""


def raise_term(a: Term) -> Term:
    """``λF. F(a)`` (not normalized)."""
    return Lam(_TEMP, App(Var(_TEMP), (a,)))


def forward_raise(sign: Sign, target: Category) -> Sign:
    """``X ⇒ T/(T\\X)``, ``λF. F(a)``."""
    return Sign(raised_category(sign.category, target, FORWARD), normalize_lf(raise_term(sign.lf)))


def backward_raise(sign: Sign, target: Category) -> Sign:
    """``X ⇒ T\\(T/X)``, ``λF. F(a)``."""
    return Sign(raised_category(sign.category, target, BACKWARD), normalize_lf(raise_term(sign.lf)))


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
