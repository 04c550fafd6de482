"""The λ-calculus of seed 000, Section V.C: printing, substitution, β-normal forms, α-equivalence, LF normal form."""
from __future__ import annotations

import importlib

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from dsl.core.diagnostics import LimitExceeded, MgError
from dsl.core.lam import (BETA_STEP_LIMIT, App, Const, Lam, Var, alpha_equal, apply, beta_normal, canonical,
                     flatten_apps, format_term, free_vars, is_beta_normal, names, normalize_lf, substitute)

VAR_NAMES = ("x", "y", "z", "p")
CONST_NAMES = ("f", "g", "a", "b", "seq", "and")


def terms(scope: tuple[str, ...] = (), depth: int = 4, closed: bool = True) -> st.SearchStrategy:
    """Terms in canonical application shape whose `Var`s are bound (when `closed`) and named apart from Consts."""
    leaves = [st.sampled_from(CONST_NAMES).map(Const)]
    pool = scope if closed else scope + ("q", "x")
    if pool:
        leaves.append(st.sampled_from(pool).map(Var))
    leaf = st.one_of(*leaves)
    if depth <= 0:
        return leaf
    sub = st.deferred(lambda: terms(scope, depth - 1, closed))
    lam = st.sampled_from(VAR_NAMES).flatmap(lambda v: terms(scope + (v,), depth - 1, closed).map(
        lambda body, v=v: Lam(v, body)))
    app = st.builds(lambda fn, args: apply(fn, *args), st.one_of(leaf, lam, sub),
                    st.lists(sub, min_size=1, max_size=3))
    return st.one_of(leaf, lam, app)


def f(*args):
    return App(Const("f"), tuple(args))


I = Lam("x", Var("x"))
K = Lam("x", Lam("y", Var("x")))
S = Lam("x", Lam("y", Lam("z", apply(Var("x"), Var("z"), apply(Var("y"), Var("z"))))))
OMEGA_HALF = Lam("x", App(Var("x"), (Var("x"),)))


def test_format_uses_minimal_parentheses():
    assert format_term(Lam("x", App(Const("pick_up"), (Var("x"),)))) == "\\x. pick_up(x)"
    assert format_term(App(I, (Const("a"),))) == "(\\x. x) @ a"
    assert format_term(f(Lam("x", Var("x")), Const("b"))) == "f(\\x. x, b)"
    assert format_term(App(App(I, (I,)), (Const("a"),))) == "(\\x. x) @ (\\x. x) @ a"
    assert format_term(App(I, (App(I, (Const("a"),)),))) == "(\\x. x) @ ((\\x. x) @ a)"
    assert format_term(Lam("b", Lam("a", App(Const("seq"), (Var("a"), Var("b")))))) == "\\b. \\a. seq(a, b)"


def test_canonical_application_shape_flattens_named_heads():
    nested = App(App(Const("f"), (Const("a"),)), (Const("b"),))
    assert flatten_apps(nested) == f(Const("a"), Const("b"))
    assert format_term(flatten_apps(nested)) == "f(a, b)"
    curried = App(I, (Const("a"), Const("b")))
    assert flatten_apps(curried) == App(App(I, (Const("a"),)), (Const("b"),))


def test_free_vars_and_names():
    t = Lam("x", f(Var("x"), Var("y")))
    assert free_vars(t) == {"y"}
    assert names(t) == {"x", "y", "f"}


def test_substitution_renames_to_avoid_capture():
    t = Lam("y", f(Var("x"), Var("y")))
    out = substitute(t, "x", Var("y"))
    assert isinstance(out, Lam) and out.var != "y"
    assert out.body == f(Var("y"), Var(out.var))
    assert substitute(Lam("x", Var("x")), "x", Const("a")) == Lam("x", Var("x"))


@settings(max_examples=100, deadline=None)
@given(terms(closed=False), st.sampled_from(("q", "x")), terms(closed=False, depth=2))
def test_substitution_never_captures(t, name, value):
    out = substitute(t, name, value)
    expected = free_vars(t) - {name} | (free_vars(value) if name in free_vars(t) else frozenset())
    assert free_vars(out) == expected


@settings(max_examples=100, deadline=None)
@given(terms(closed=False), st.sampled_from(("q", "x")), terms(closed=False, depth=2))
def test_substitution_agrees_with_beta(t, name, value):
    substituted, reduced = _normal(substitute(t, name, value)), _normal(App(Lam(name, t), (value,)))
    assume(substituted is not None and reduced is not None)   # terms without a normal form (within the limit)
    assert alpha_equal(substituted, reduced)


def _normal(term):
    """β-normal form, or None when normalization stops at its step limit (the term may have none)."""
    try:
        return beta_normal(term)
    except MgError:
        return None


def test_closed_combinators_normal_forms():
    a, b, c = Const("a"), Const("b"), Const("c")
    assert beta_normal(App(I, (a,))) == a
    assert beta_normal(App(K, (a, b))) == a
    assert alpha_equal(beta_normal(apply(S, K, K)), I)
    # B f g x = f (g x)
    B = Lam("f", Lam("g", Lam("x", App(Var("f"), (App(Var("g"), (Var("x"),)),)))))
    assert beta_normal(apply(B, Const("p"), Const("q"), c)) == App(Const("p"), (App(Const("q"), (c,)),))
    # K I diverging argument: normal order finds the normal form
    omega = App(OMEGA_HALF, (OMEGA_HALF,))
    assert beta_normal(App(App(K, (I,)), (omega,))) == I


def test_table_I_close_fingers_type_raised_semantics():
    # Table I: CLOSE_FINGERS : λx. x@CLOSE_FINGERS applied to an action-taking function
    close = Lam("x", App(Var("x"), (Const("CLOSE_FINGERS"),)))
    do = Lam("a", App(Const("do"), (Var("a"),)))
    assert beta_normal(App(close, (do,))) == App(Const("do"), (Const("CLOSE_FINGERS"),))


def test_multiple_arguments_to_lambda_reduce_one_by_one():
    t = App(Lam("x", Lam("y", f(Var("y"), Var("x")))), (Const("a"), Const("b")))
    assert beta_normal(t) == f(Const("b"), Const("a"))
    partial = App(Lam("x", Var("x")), (Const("f"), Const("a"), Const("b")))
    assert beta_normal(partial) == f(Const("a"), Const("b"))


def test_omega_hits_the_step_limit():
    omega = App(OMEGA_HALF, (OMEGA_HALF,))
    with pytest.raises(LimitExceeded) as info:
        beta_normal(omega)
    assert str(BETA_STEP_LIMIT) in str(info.value) and "max_steps" in str(info.value)
    with pytest.raises(LimitExceeded):
        beta_normal(omega, max_steps=5)


class _Diverged(Exception):
    pass


def _reduce_innermost(t, budget=None):
    """An applicative-order (innermost-first) reducer, to compare against normal order."""
    budget = [300] if budget is None else budget
    if isinstance(t, (Var, Const)):
        return t
    if isinstance(t, Lam):
        return Lam(t.var, _reduce_innermost(t.body, budget))
    fn = _reduce_innermost(t.fn, budget)
    args = [_reduce_innermost(a, budget) for a in t.args]
    while args and isinstance(fn, Lam):
        budget[0] -= 1
        if budget[0] < 0:
            raise _Diverged
        fn = _reduce_innermost(substitute(fn.body, fn.var, args.pop(0)), budget)
    return apply(fn, *args) if args else fn


@settings(max_examples=100, deadline=None)
@given(terms())
def test_normal_forms_unique_up_to_alpha(t):
    try:
        normal = beta_normal(t, max_steps=200)
    except LimitExceeded:
        return
    assert is_beta_normal(normal)
    try:
        other = _reduce_innermost(t)
    except (RecursionError, _Diverged):
        return
    assert alpha_equal(normal, flatten_apps(other))
    assert canonical(normal) == canonical(flatten_apps(other))


@settings(max_examples=100, deadline=None)
@given(terms(), st.sampled_from(VAR_NAMES))
def test_canonical_makes_alpha_equal_terms_equal(t, new):
    renamed = _rename_outer(t, new)
    assert alpha_equal(t, renamed)
    assert canonical(t) == canonical(renamed) and hash(canonical(t)) == hash(canonical(renamed))
    assert alpha_equal(canonical(t), t)


def _rename_outer(t, new):
    if isinstance(t, Lam) and new not in names(t.body):
        return Lam(new, substitute(t.body, t.var, Var(new)))
    return t


def test_alpha_equal_distinguishes_binding_structure():
    assert alpha_equal(Lam("x", Lam("y", Var("x"))), Lam("a", Lam("b", Var("a"))))
    assert not alpha_equal(Lam("x", Lam("y", Var("x"))), Lam("a", Lam("b", Var("b"))))
    assert not alpha_equal(Var("x"), Var("y"))
    assert not alpha_equal(Lam("x", Var("x")), Lam("x", Const("x")))


def test_normalize_lf_flattens_associative_connectives():
    seq = lambda *xs: App(Const("seq"), tuple(xs))  # noqa: E731
    a, b, c, d = (Const(n) for n in "abcd")
    assert normalize_lf(seq(seq(a, b), c)) == normalize_lf(seq(a, seq(b, c))) == seq(a, b, c)
    assert normalize_lf(seq(seq(a, b), seq(c, d))) == seq(a, b, c, d)
    then = Lam("b", Lam("a", seq(Var("a"), Var("b"))))
    assert normalize_lf(apply(then, apply(then, c, b), a)) == seq(a, b, c)
    mixed = App(Const("and"), (seq(a, b), App(Const("and"), (c, d))))
    assert normalize_lf(mixed) == App(Const("and"), (seq(a, b), c, d))
    assert normalize_lf(seq(seq(a, b), c), associative=()) == seq(seq(a, b), c)


def test_canonical_names_avoid_constants():
    t = Lam("q", App(Const("x"), (Var("q"),)))
    out = canonical(t)
    assert out.var != "x" and format_term(out) == "\\y. x(y)"


def _parse_term():
    try:
        module = importlib.import_module("dsl.frontend.parser")
    except ImportError:
        return None
    return getattr(module, "parse_term", None)


@pytest.mark.skipif(_parse_term() is None, reason="dsl.frontend.parser.parse_term has not landed yet")
@settings(max_examples=100, deadline=None)
@given(terms())
def test_format_then_parse_is_identity(t):
    assert _parse_term()(format_term(t)) == t
