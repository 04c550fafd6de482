"""The expression language of Motion Grammar guards and rules (dsl.mg.expr): evaluated without eval."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dsl
from dsl.mg import EvalError, Scope, compile_expr, evaluate
from dsl.mg.expr import unbound


def expr(text: str):
    """The IR of a guard expression, through the real front end (a one-production grammar)."""
    d = dsl.loads(f"grammar g\n  <A> -> [{text}] ;\n")
    return d.grammars[0].productions[0].rhs[0].expr


def test_fig12_rule_arithmetic_with_power():
    e = expr("x_0 + 0.5*a_m*t^2")
    assert evaluate(e, {"x_0": 1.0, "a_m": 2.0, "t": 3.0}) == pytest.approx(10.0)


def test_power_is_right_associative():
    assert evaluate(expr("2^3^2"), {}) == 2 ** 9


def test_vectors_and_norm():
    scope = {"x": np.array([1.0, 2.0, 2.0]), "x_r": np.zeros(3), "eps": 3.5}
    assert evaluate(expr("|x - x_r| < eps"), scope) is True
    assert evaluate(expr("|x - x_r|"), scope) == pytest.approx(3.0)
    assert evaluate(expr("|0 - 4|"), {}) == 4.0
    out = evaluate(expr("x_r + 0.5*x"), scope)
    assert np.allclose(out, [0.5, 1.0, 1.0])


def test_logic_short_circuits():
    calls = []

    def placed(o):
        calls.append(o)
        return o == "a"

    reg = {"placed": placed}
    assert evaluate(expr("placed(o) and not placed(p)"), {"o": "a", "p": "b"}, reg) is True
    calls.clear()
    assert evaluate(expr("placed(p) and placed(o)"), {"o": "a", "p": "b"}, reg) is False
    assert calls == ["b"]  # the right operand was never evaluated
    assert evaluate(expr("placed(p) or placed(o)"), {"o": "a", "p": "b"}, reg) is True


def test_comparisons():
    for text, want in (("1 < 2", True), ("2 <= 2", True), ("3 > 4", False), ("4 >= 5", False),
                       ("1 == 1", True), ("1 != 1", False)):
        assert evaluate(expr(text), {}) is want, text


def test_unbound_name_and_bad_values_are_eval_errors():
    with pytest.raises(EvalError, match="unbound name 'nope'"):
        evaluate(expr("nope + 1"), {})
    with pytest.raises(EvalError, match="compare"):
        evaluate(expr("x < 1"), {"x": np.ones(3)})
    with pytest.raises(EvalError):
        evaluate(expr("1 / z"), {"z": 0.0})
    with pytest.raises(EvalError, match="no function"):
        evaluate(expr("f(1)"), {})


def test_unbound_lists_calls_missing_from_the_registry():
    e = expr("placed(o) and near(o)")
    assert [c.name for c in unbound(e, {"placed": lambda o: True})] == ["near"]


def test_no_python_evaluation_of_names():
    # a name that means something to Python is still only looked up in the scope
    with pytest.raises(EvalError):
        evaluate(expr("__import__ > 0"), {})


def test_scope_looks_up_innermost_first():
    s = Scope({"a": 1}, {"a": 2, "b": 3})
    assert s.lookup("a") == 1 and s.lookup("b") == 3


finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(finite, finite, finite)
def test_arithmetic_agrees_with_python(a, b, c):
    e = expr("a*b + c - a/2")
    assert evaluate(e, {"a": a, "b": b, "c": c}) == pytest.approx(a * b + c - a / 2)
    assert evaluate(expr("not (a < b) == (a >= b)"), {"a": a, "b": b}) is (not ((a < b) == (a >= b)))


@settings(max_examples=40, deadline=None)
@given(st.lists(finite, min_size=3, max_size=3), st.lists(finite, min_size=3, max_size=3))
def test_norm_is_euclidean_distance(u, v):
    got = evaluate(expr("|u - v|"), {"u": np.array(u), "v": np.array(v)})
    assert got == pytest.approx(math.dist(u, v), abs=1e-9)


def test_compiled_closure_is_reusable():
    f = compile_expr(expr("t >= t1"), {})
    assert [f(Scope({"t": t, "t1": 0.5})) for t in (0.0, 0.5, 1.0)] == [False, True, True]
