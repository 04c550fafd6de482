"""The expression language of Motion Grammar guards and semantic rules, evaluated without `eval`.

`compile_expr(expr, functions)` turns a `dsl.core.ir` expression into a plain Python closure once, so that the
online parser evaluates guards and Fig. 12's rules every control tick at the cost of a few function calls.
Values are floats, booleans, numpy vectors (positions) or whatever the application's functions return
(object identities). Semantics:

* ``+ - * /`` and unary ``-`` are numpy arithmetic (a vector plus a vector, a scalar times a vector);
  ``^`` is power; comparisons ``< <= > >= == !=`` compare scalars; ``and`` / ``or`` short-circuit and
  ``not`` negates (Python truthiness of a scalar or boolean).
* ``|e|`` is the Euclidean norm of a vector and the absolute value of a scalar.
* A name is looked up in the environment at evaluation time (`Scope.lookup`); a name the environment
  does not bind but the registry does is a call without arguments (``[closed]``); any other unbound name
  is an `EvalError`, never a silent default.
* ``f(a, b)`` calls ``functions["f"]`` — a registry the application passes in — with the evaluated
  arguments. A name missing from the registry is reported when the expression is compiled (`unbound`).

>>> from dsl.core.ir import BinOp, Name, Num
>>> f = compile_expr(BinOp("+", Name("x_0"), BinOp("*", Num(0.5), BinOp("^", Name("t"), Num(2.0)))), {})
>>> f(Scope({"x_0": 1.0, "t": 2.0}))
3.0
"""
from __future__ import annotations

import math
import operator
from typing import Any, Callable, Iterator, Mapping

import numpy as np

from dsl.core import BinOp, Call, Expr, Name, Num, UnOp

Evaluator = Callable[["Scope"], Any]


class EvalError(Exception):
    """An expression could not be evaluated (unbound name, a vector compared with <, a failing call).

    The online parser turns it into a fault; it never reaches the user as a traceback."""


class Scope:
    """Name look-up through a chain of mappings, innermost first (production parameters, the controller's
    variables, the sensor readings, the constants)."""

    __slots__ = ("maps",)

    def __init__(self, *maps: Mapping[str, Any]):
        self.maps = maps

    def lookup(self, name: str) -> Any:
        for m in self.maps:
            if name in m:
                return m[name]
        raise EvalError(f"unbound name {name!r}")


def _norm(value: Any) -> float:
    if isinstance(value, np.ndarray):
        return float(np.linalg.norm(value))
    if isinstance(value, (list, tuple)):
        return float(np.linalg.norm(np.asarray(value, dtype=float)))
    return abs(value)


def _truth(value: Any) -> bool:
    if isinstance(value, np.ndarray):
        if value.size != 1:
            raise EvalError("a vector has no truth value: compare its norm |v| instead")
        return bool(value.reshape(()))
    return bool(value)


def _compare(op: Callable[[Any, Any], Any], symbol: str) -> Callable[[Any, Any], bool]:
    def compare(a: Any, b: Any) -> bool:
        if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
            if symbol in ("==", "!="):
                equal = bool(np.array_equal(np.asarray(a), np.asarray(b)))
                return equal if symbol == "==" else not equal
            if np.size(a) != 1 or np.size(b) != 1:
                raise EvalError(f"cannot compare vectors with {symbol}: compare norms |v| instead")
            a, b = float(np.asarray(a).reshape(())), float(np.asarray(b).reshape(()))
        return bool(op(a, b))
    return compare


_ARITHMETIC: dict[str, Callable[[Any, Any], Any]] = {
    "+": operator.add, "-": operator.sub, "*": operator.mul, "/": operator.truediv, "^": operator.pow,
}
_COMPARISON: dict[str, Callable[[Any, Any], bool]] = {
    s: _compare(f, s) for s, f in (("<", operator.lt), ("<=", operator.le), (">", operator.gt),
                                    (">=", operator.ge), ("==", operator.eq), ("!=", operator.ne))
}


def calls(expr: Expr) -> Iterator[Call]:
    """Every call in an expression (to check the registry binds their names)."""
    if isinstance(expr, Call):
        yield expr
        for a in expr.args:
            yield from calls(a)
    elif isinstance(expr, BinOp):
        yield from calls(expr.left)
        yield from calls(expr.right)
    elif isinstance(expr, UnOp):
        yield from calls(expr.operand)


def unbound(expr: Expr, functions: Mapping[str, Callable]) -> list[Call]:
    """The calls of `expr` whose function the registry does not bind."""
    return [c for c in calls(expr) if c.name not in functions]


def compile_expr(expr: Expr, functions: Mapping[str, Callable[..., Any]]) -> Evaluator:
    """A closure ``f(scope) -> value`` computing `expr`; raises `EvalError` when called on bad values.

    Calls whose name the registry lacks compile to a closure that raises `EvalError` (callers check
    `unbound` first to report them with their source location)."""
    if isinstance(expr, Num):
        value = float(expr.value)
        return lambda _s: value
    if isinstance(expr, Name):
        name = expr.name
        nullary = functions.get(name)
        if nullary is None:
            return lambda s: s.lookup(name)

        def name_or_call(s: Scope) -> Any:  # ``[closed]``: a registry predicate without arguments
            try:
                return s.lookup(name)
            except EvalError:
                return nullary()
        return name_or_call
    if isinstance(expr, UnOp):
        inner = compile_expr(expr.operand, functions)
        if expr.op == "norm":
            return lambda s: _norm(inner(s))
        if expr.op == "not":
            return lambda s: not _truth(inner(s))
        if expr.op == "-":
            return lambda s: -inner(s)
        raise ValueError(f"unknown unary operator {expr.op!r}")
    if isinstance(expr, BinOp):
        left, right = compile_expr(expr.left, functions), compile_expr(expr.right, functions)
        op = expr.op
        if op == "and":
            return lambda s: _truth(left(s)) and _truth(right(s))
        if op == "or":
            return lambda s: _truth(left(s)) or _truth(right(s))
        if op in _COMPARISON:
            cmp = _COMPARISON[op]
            return lambda s: cmp(left(s), right(s))
        if op in _ARITHMETIC:
            fn = _ARITHMETIC[op]

            def arithmetic(s: Scope) -> Any:
                try:
                    return fn(left(s), right(s))
                except (TypeError, ValueError, ZeroDivisionError, OverflowError) as exc:
                    raise EvalError(f"{op}: {exc}") from None
            return arithmetic
        raise ValueError(f"unknown binary operator {op!r}")
    if isinstance(expr, Call):
        name = expr.name
        args = tuple(compile_expr(a, functions) for a in expr.args)
        fn = functions.get(name)
        if fn is None:
            def missing(_s: Scope) -> Any:
                raise EvalError(f"no function {name!r} is bound")
            return missing

        def call(s: Scope) -> Any:
            values = [a(s) for a in args]
            try:
                return fn(*values)
            except EvalError:
                raise
            except (TypeError, ValueError, KeyError, ArithmeticError) as exc:
                raise EvalError(f"{name}: {exc}") from None
        return call
    raise TypeError(f"not an expression: {expr!r}")


def evaluate(expr: Expr, scope: Scope | Mapping[str, Any],
             functions: Mapping[str, Callable[..., Any]] | None = None) -> Any:
    """Evaluate once (compiles on the fly; the runtime compiles once and reuses the closure)."""
    if not isinstance(scope, Scope):
        scope = Scope(scope)
    return compile_expr(expr, functions or {})(scope)


def is_finite(value: Any) -> bool:
    """True for a finite scalar or a vector of finite values (a rule output fit for Eq. (2))."""
    if isinstance(value, np.ndarray):
        return bool(np.all(np.isfinite(value)))
    if isinstance(value, (int, float)):
        return math.isfinite(value)
    return True
