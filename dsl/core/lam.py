"""The λ-calculus of lexicon semantics (seed 000, Section V.C): terms, printing, substitution, β-normal forms.

Terms: variables, constants, abstraction ``\\x. t``, application ``f(a, b)`` and ``t @ s``.

Concrete syntax (what `format_term` prints; the parser is `dsl.frontend.parser.parse_term`)::

    term := "\\" NAME "." term            # the body extends as far right as possible
          | term "@" app                 # application, left-associative: t @ s @ u = (t @ s) @ u
          | app
    app  := NAME "(" term ("," term)* ")" # a named head applied to arguments
          | NAME | "(" term ")"

A name bound by an enclosing λ is a `Var`, every other name a `Const`.

**One canonical shape for application.** ``App(App(f, (a,)), (b,))`` and ``App(f, (a, b))`` mean the same;
the canonical representation flattens nested applications whose head is a name (`Const` or `Var`) into one
``App(f, (a, b))``, printed ``f(a, b)``. An application whose head is not a name (a λ, or an application
with a λ head) is kept curried, one argument per `App`, printed ``(\\x. t) @ s``. `flatten_apps` turns any term
into this shape; `beta_normal` returns it; ``parse_term(format_term(t)) == t`` holds for every term in this
shape whose `Var`s are all bound and whose bound names never coincide with a `Const` name (the parser decides
Var/Const by scope).
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Iterable, Union

from dsl.core.diagnostics import LimitExceeded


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

BETA_STEP_LIMIT = 10_000
"""Most β-reductions `beta_normal` performs before giving up.

Untyped λ-terms need not have a normal form (Ω = (λx. x x)(λx. x x) reduces to itself forever), and lexicon
semantics are written by users; lexical λ-terms of a CCG need a handful of steps per combination, so ten
thousand means a runaway term, not a hard one. Callers pass a larger ``max_steps`` to raise it.
"""

ASSOCIATIVE = ("seq", "and")
"""Connectives whose nesting is immaterial: ``seq(seq(a, b), c)`` and ``seq(a, seq(b, c))`` are ``seq(a, b, c)``."""


# ----------------------------------------------------------------------------------------------- printing


def _is_name(t: Term) -> bool:
    return isinstance(t, (Var, Const))


def format_term(t: Term) -> str:
    """The concrete syntax of `t` with minimal parentheses: ``\\x. \\y. and(x, y)``, ``(\\x. x) @ a``."""
    if isinstance(t, (Var, Const)):
        return t.name
    if isinstance(t, Lam):
        return f"\\{t.var}. {format_term(t.body)}"
    if _is_name(t.fn):
        return f"{t.fn.name}({', '.join(format_term(a) for a in t.args)})"
    text = _format_left(t.fn)
    for a in t.args:
        text += f" @ {_format_right(a)}"
    return text


def _format_left(t: Term) -> str:
    """The left operand of ``@``: a λ needs parentheses (its body would swallow the ``@``)."""
    return f"({format_term(t)})" if isinstance(t, Lam) else format_term(t)


def _format_right(t: Term) -> str:
    """The right operand of ``@`` is an `app`: names and named calls bare, everything else parenthesized."""
    if _is_name(t) or (isinstance(t, App) and _is_name(t.fn)):
        return format_term(t)
    return f"({format_term(t)})"


# ----------------------------------------------------------------------------------------------- structure


def free_vars(t: Term) -> frozenset[str]:
    """Names of the `Var`s of `t` not bound by an enclosing λ (constants are not variables)."""
    if isinstance(t, Var):
        return frozenset((t.name,))
    if isinstance(t, Const):
        return frozenset()
    if isinstance(t, Lam):
        return free_vars(t.body) - {t.var}
    out = free_vars(t.fn)
    for a in t.args:
        out |= free_vars(a)
    return out


def names(t: Term) -> frozenset[str]:
    """Every name written in `t`: variables (free or bound), binders and constants."""
    if isinstance(t, (Var, Const)):
        return frozenset((t.name,))
    if isinstance(t, Lam):
        return names(t.body) | {t.var}
    out = names(t.fn)
    for a in t.args:
        out |= names(a)
    return out


def constants(t: Term) -> frozenset[str]:
    """Names of the `Const`s of `t` (what the checker resolves against the domain)."""
    if isinstance(t, Const):
        return frozenset((t.name,))
    if isinstance(t, Var):
        return frozenset()
    if isinstance(t, Lam):
        return constants(t.body)
    out = constants(t.fn)
    for a in t.args:
        out |= constants(a)
    return out


def term_size(t: Term) -> int:
    """Number of nodes of `t`."""
    if isinstance(t, (Var, Const)):
        return 1
    if isinstance(t, Lam):
        return 1 + term_size(t.body)
    return 1 + term_size(t.fn) + sum(term_size(a) for a in t.args)


def size_exceeds(t: Term, limit: int) -> bool:
    """True when `t` has more than `limit` nodes; stops counting there, so it costs O(limit) even on a
    term whose shared subterms would make a full traversal exponential."""
    count = 0
    stack = [t]
    while stack:
        node = stack.pop()
        count += 1
        if count > limit:
            return True
        if isinstance(node, Lam):
            stack.append(node.body)
        elif isinstance(node, App):
            stack.append(node.fn)
            stack.extend(node.args)
    return False


def fresh_name(base: str, avoid: Iterable[str]) -> str:
    """`base` itself if not in `avoid`, else `base` with the smallest numeric suffix that is: ``x`` → ``x1``."""
    taken = set(avoid)
    if base not in taken:
        return base
    stem = base.rstrip("0123456789") or base
    for i in itertools.count(1):
        candidate = f"{stem}{i}"
        if candidate not in taken:
            return candidate
    raise AssertionError("unreachable")


def apply(fn: Term, *args: Term) -> Term:
    """``fn(args…)`` in canonical shape (flattened when the head is a name, curried otherwise); no β."""
    if not args:
        return fn
    if isinstance(fn, App) and _is_name(fn.fn):
        return App(fn.fn, fn.args + tuple(args))
    if _is_name(fn):
        return App(fn, tuple(args))
    out = fn
    for a in args:
        out = App(out, (a,))
    return out


def flatten_apps(t: Term) -> Term:
    """`t` in the canonical application shape of this module's docstring (no β-reduction)."""
    if isinstance(t, (Var, Const)):
        return t
    if isinstance(t, Lam):
        return Lam(t.var, flatten_apps(t.body))
    return apply(flatten_apps(t.fn), *(flatten_apps(a) for a in t.args))


# ----------------------------------------------------------------------------------------------- substitution


def substitute(t: Term, name: str, value: Term) -> Term:
    """``t[name := value]``: replace the free `Var`s `name` of `t`, renaming binders so nothing is captured.

    >>> format_term(substitute(Lam("y", App(Const("f"), (Var("x"), Var("y")))), "x", Var("y")))
    '\\\\y1. f(y, y1)'
    """
    return _subst(t, name, value, free_vars(value))


def _subst(t: Term, name: str, value: Term, value_free: frozenset[str]) -> Term:
    """Substitution that returns `t` itself (not a copy) where nothing changes."""
    if isinstance(t, Var):
        return value if t.name == name else t
    if isinstance(t, Const):
        return t
    if isinstance(t, App):
        fn = _subst(t.fn, name, value, value_free)
        args = tuple(_subst(a, name, value, value_free) for a in t.args)
        if fn is t.fn and all(x is y for x, y in zip(args, t.args)):
            return t
        return App(fn, args)
    if t.var == name:
        return t
    if t.var in value_free and name in free_vars(t.body):  # the binder would capture a free name of value
        new = fresh_name(t.var, names(t.body) | names(value) | {name})
        body = _subst(t.body, t.var, Var(new), frozenset((new,)))
        return Lam(new, _subst(body, name, value, value_free))
    body = _subst(t.body, name, value, value_free)
    return t if body is t.body else Lam(t.var, body)


# ----------------------------------------------------------------------------------------------- β


def beta_normal(t: Term, max_steps: int = BETA_STEP_LIMIT) -> Term:
    """The β-normal form of `t` by normal-order (leftmost-outermost) reduction, in canonical application shape.

    A λ applied to several arguments takes them one at a time. Raises `LimitExceeded` after `max_steps`
    β-steps (a term without a normal form, such as Ω, would otherwise loop forever).
    """
    budget = [max_steps]
    try:
        return _normal(t, budget, max_steps)
    except RecursionError:
        raise LimitExceeded("λ-term too deeply nested to normalize (deeper than Python's recursion limit)") \
            from None


def _normal(t: Term, budget: list[int], limit: int) -> Term:
    """Normal-order reduction; returns `t` itself where it is already normal and canonically shaped."""
    if isinstance(t, (Var, Const)):
        return t
    if isinstance(t, Lam):
        body = _normal(t.body, budget, limit)
        return t if body is t.body else Lam(t.var, body)
    head: Term = t
    args: list[Term] = []
    reshaped = False
    while True:
        unwrapped = 0
        while isinstance(head, App):
            args[:0] = head.args
            head = head.fn
            unwrapped += 1
        if unwrapped > 1:
            reshaped = True
        if isinstance(head, Lam) and args:
            if budget[0] <= 0:
                raise LimitExceeded(
                    f"β-normalization did not terminate within {limit} steps (BETA_STEP_LIMIT); the term may "
                    f"have no normal form, such as (\\x. x @ x) @ (\\x. x @ x); pass a larger max_steps to "
                    f"beta_normal to raise the limit")
            budget[0] -= 1
            head = substitute(head.body, head.var, args.pop(0))
            reshaped = True
            continue
        break
    if not args:
        return _normal(head, budget, limit)
    new_args = tuple(_normal(a, budget, limit) for a in args)
    if not reshaped and head is t.fn and all(x is y for x, y in zip(new_args, t.args)):
        return t
    return App(head, new_args)


def is_beta_normal(t: Term) -> bool:
    """True when `t` contains no redex ``(\\x. b) @ a``."""
    if isinstance(t, (Var, Const)):
        return True
    if isinstance(t, Lam):
        return is_beta_normal(t.body)
    head = t.fn
    while isinstance(head, App):
        if not all(is_beta_normal(a) for a in head.args):
            return False
        head = head.fn
    if isinstance(head, Lam):
        return False
    return all(is_beta_normal(a) for a in t.args)


# ----------------------------------------------------------------------------------------------- α


def alpha_equal(a: Term, b: Term) -> bool:
    """True when `a` and `b` differ only in the names of bound variables."""
    return _alpha(a, b, {}, {}, 0)


def _alpha(a: Term, b: Term, env_a: dict[str, int], env_b: dict[str, int], depth: int) -> bool:
    if isinstance(a, Var) and isinstance(b, Var):
        la, lb = env_a.get(a.name), env_b.get(b.name)
        return la == lb and (la is not None or a.name == b.name)
    if isinstance(a, Const) and isinstance(b, Const):
        return a.name == b.name
    if isinstance(a, Lam) and isinstance(b, Lam):
        return _alpha(a.body, b.body, {**env_a, a.var: depth}, {**env_b, b.var: depth}, depth + 1)
    if isinstance(a, App) and isinstance(b, App):
        return (len(a.args) == len(b.args) and _alpha(a.fn, b.fn, env_a, env_b, depth)
                and all(_alpha(x, y, env_a, env_b, depth) for x, y in zip(a.args, b.args)))
    return False


_CANONICAL_NAMES = ("x", "y", "z", "w", "v", "u")


def _level_name(level: int, avoid: frozenset[str]) -> str:
    """The name of the binder at λ-depth `level` (x, y, z, w, v, u, x1, y1, …), skipping names in `avoid`."""
    count = 0
    for i in itertools.count():
        stem = _CANONICAL_NAMES[i % len(_CANONICAL_NAMES)]
        candidate = stem if i < len(_CANONICAL_NAMES) else f"{stem}{i // len(_CANONICAL_NAMES)}"
        if candidate in avoid:
            continue
        if count == level:
            return candidate
        count += 1
    raise AssertionError("unreachable")


def canonical(t: Term) -> Term:
    """`t` with every binder renamed by its λ-depth (x, y, z, …), so α-equal terms are ``==`` and hash equal.

    Names of free variables and constants are avoided, and binders on one path get different names, so the
    result never shadows and prints unambiguously.
    """
    avoid: list[frozenset[str]] = []  # collected on the first binder only: most logical forms have none
    level_names: dict[int, str] = {}

    def name_at(depth: int) -> str:
        if depth not in level_names:
            if not avoid:
                avoid.append(free_vars(t) | constants(t))
            level_names[depth] = _level_name(depth, avoid[0])
        return level_names[depth]

    return _canon(t, {}, 0, name_at)


def _canon(t: Term, env: dict[str, str], depth: int, name_at) -> Term:
    if isinstance(t, Var):
        name = env.get(t.name, t.name)
        return t if name == t.name else Var(name)
    if isinstance(t, Const):
        return t
    if isinstance(t, Lam):
        new = name_at(depth)
        body = _canon(t.body, {**env, t.var: new} if new != t.var or t.var in env else env, depth + 1, name_at)
        return t if new == t.var and body is t.body else Lam(new, body)
    fn = _canon(t.fn, env, depth, name_at)
    args = tuple(_canon(a, env, depth, name_at) for a in t.args)
    return t if fn is t.fn and all(x is y for x, y in zip(args, t.args)) else App(fn, args)


# ----------------------------------------------------------------------------------------------- logical forms


def flatten_associative(t: Term, associative: Iterable[str] = ASSOCIATIVE) -> Term:
    """Splice nested applications of the associative connectives: ``seq(seq(a, b), c)`` → ``seq(a, b, c)``."""
    ops = frozenset(associative)
    return _flatten(t, ops)


def _flatten(t: Term, ops: frozenset[str]) -> Term:
    if isinstance(t, (Var, Const)):
        return t
    if isinstance(t, Lam):
        body = _flatten(t.body, ops)
        return t if body is t.body else Lam(t.var, body)
    fn = _flatten(t.fn, ops)
    args = tuple(_flatten(a, ops) for a in t.args)
    if isinstance(fn, Const) and fn.name in ops and any(isinstance(a, App) and a.fn == fn for a in args):
        spliced: list[Term] = []
        for a in args:
            if isinstance(a, App) and a.fn == fn:
                spliced.extend(a.args)
            else:
                spliced.append(a)
        return App(fn, tuple(spliced))
    return t if fn is t.fn and all(x is y for x, y in zip(args, t.args)) else App(fn, args)


def normalize_lf(t: Term, associative: Iterable[str] = ASSOCIATIVE, max_steps: int = BETA_STEP_LIMIT) -> Term:
    """A logical form's normal form: β-normal, associative connectives n-ary, binders canonically named.

    Two logical forms mean the same (up to α, β and the associativity of `associative`) iff their
    `normalize_lf` are ``==``; the CCG chart packs derivations by it.
    """
    return canonical(flatten_associative(beta_normal(t, max_steps), associative))
