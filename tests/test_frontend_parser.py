"""The λ-term and category parts of the `.mg` grammar (dsl.frontend.parser.parse_term / parse_category)."""
from __future__ import annotations

import pytest

from dsl.core.category import Atomic, Functor, SetFunctor
from dsl.core.diagnostics import MgError
from dsl.core.lam import App, Const, Lam, Var
from dsl.frontend.parser import MAX_NESTING_DEPTH, parse_category, parse_expr, parse_regex, parse_term
from dsl.frontend import ast
from dsl.core import ir


def test_bound_names_are_vars_and_free_names_consts():
    assert parse_term(r"\x. pick_up(x)") == Lam("x", App(Const("pick_up"), (Var("x"),)))


def test_multi_binder_sugar_and_unicode_lambda():
    expected = Lam("b", Lam("a", App(Const("seq"), (Var("a"), Var("b")))))
    assert parse_term(r"\b a. seq(a, b)") == expected
    assert parse_term(r"λb. λa. seq(a, b)") == expected
    assert parse_term(r"λb a.seq(a,b)") == expected


def test_at_application_is_left_associative_and_extends_lambda_body():
    assert parse_term("f @ a @ b") == App(App(Const("f"), (Const("a"),)), (Const("b"),))
    assert parse_term(r"\x. f @ x") == Lam("x", App(Const("f"), (Var("x"),)))
    assert parse_term(r"(\x. x) @ c") == App(Lam("x", Var("x")), (Const("c"),))
    assert parse_term(r"f @ \x. x") == App(Const("f"), (Lam("x", Var("x")),))


def test_keywords_are_names_inside_terms():
    t = parse_term(r"\p. and(p, not(wooden), from(x))")
    assert t.body.fn == Const("and") and t.body.args[1] == App(Const("not"), (Const("wooden"),))


def test_shadowing_inner_binder():
    assert parse_term(r"\x. f(x, \x. x)") == Lam("x", App(Const("f"), (Var("x"), Lam("x", Var("x")))))


def test_category_slashes_are_left_associative():
    np, s = Atomic("NP"), Atomic("S")
    assert parse_category(r"S\NP/NP") == Functor(Functor(s, "\\", np), "/", np)
    assert parse_category(r"S\(NP/NP)") == Functor(s, "\\", Functor(np, "/", np))
    assert parse_category(r"(S\S)/S") == Functor(Functor(s, "\\", s), "/", s)


def test_category_set_arguments_params_and_sorted_features():
    c = parse_category(r"PreGrasp(o) \ {MoveTo(o), Search(o)}")
    assert c == SetFunctor(Atomic("PreGrasp", params=("o",)), "\\",
                           (Atomic("MoveTo", params=("o",)), Atomic("Search", params=("o",))))
    assert parse_category("NP[sg, acc]") == Atomic("NP", ("acc", "sg"))


@pytest.mark.parametrize("text, line, column, code", [
    (r"\x. ", 1, 4, "E003"),  # right after the last token
    ("f(a,, b)", 1, 5, "E001"),
    ("f(a) $", 1, 6, "E002"),
    ('f("x', 1, 3, "E004"),
    ("f(a\n  → b)", 2, 3, "E002"),
])
def test_bad_terms_raise_located_diagnostics(text, line, column, code):
    with pytest.raises(MgError) as info:
        parse_term(text, path="t.mg")
    d = info.value.diagnostics[0]
    assert (d.code, d.span.file, d.span.line, d.span.column) == (code, "t.mg", line, column)


def test_bad_category_is_located():
    with pytest.raises(MgError) as info:
        parse_category(r"S\ /NP")
    assert info.value.diagnostics[0].span.column == 4


def test_too_many_binders_hit_nesting_limit():
    text = "\\" + " ".join(f"x{i}" for i in range(MAX_NESTING_DEPTH + 5)) + ". x0"
    with pytest.raises(MgError) as info:
        parse_term(text)
    assert info.value.diagnostics[0].code == "E005"


def test_expressions_and_regexes():
    e = parse_expr("|x - x_r| < eps")
    assert isinstance(e, ir.BinOp) and e.op == "<" and isinstance(e.left, ir.UnOp) and e.left.op == "norm"
    r = parse_regex('("1.0-0→0.0-0" | b)* "c"?')
    assert isinstance(r, ast.RCat) and r.items[0].inner.items[0].symbol == "1.0-0→0.0-0"
    assert r.items[1].span.column == 22  # code points, not bytes (→ is 3 bytes)


def _parenthesized(e) -> str:
    if isinstance(e, ir.Num):
        return repr(e.value)
    if isinstance(e, ir.Name):
        return e.name
    if isinstance(e, ir.Call):
        return e.name + "(" + ", ".join(_parenthesized(a) for a in e.args) + ")"
    if isinstance(e, ir.UnOp):
        return f"|{_parenthesized(e.operand)}|" if e.op == "norm" else f"({e.op} {_parenthesized(e.operand)})"
    return f"({_parenthesized(e.left)} {e.op} {_parenthesized(e.right)})"


@pytest.mark.parametrize("text, tree", [
    ("a + b * c", "(a + (b * c))"), ("a * b + c", "((a * b) + c)"), ("a - b - c", "((a - b) - c)"),
    ("a / b / c", "((a / b) / c)"), ("a ^ b ^ c", "(a ^ (b ^ c))"), ("-a ^ 2", "(- (a ^ 2.0))"),
    ("a ^ -b", "(a ^ (- b))"), ("-a * b", "((- a) * b)"), ("- - a", "(- (- a))"),
    ("not a < b", "(not (a < b))"), ("not a and b", "((not a) and b)"), ("a or b and c", "(a or (b and c))"),
    ("a and not b or c", "((a and (not b)) or c)"), ("a < b + 1", "(a < (b + 1.0))"),
    ("|x - x_r| < eps", "(|(x - x_r)| < eps)"),
    ("x_0 + 0.5*a_m*t^2", "(x_0 + ((0.5 * a_m) * (t ^ 2.0)))"),
    ("x_n - 0.5*a_m*(t_n - t)^2", "(x_n - ((0.5 * a_m) * ((t_n - t) ^ 2.0)))"),
    ("f(a + b, -c) * 2", "(f((a + b), (- c)) * 2.0)"), ("2 ^ 3 * 4", "((2.0 ^ 3.0) * 4.0)"),
    ("a - -b", "(a - (- b))"), ("not not a", "(not (not a))"), ("(a or b) and c", "((a or b) and c)"),
    ("a == b or c != d", "((a == b) or (c != d))"), ("-(a + b)", "(- (a + b))"),
    ("a * |b - c| ^ 2", "(a * (|(b - c)| ^ 2.0))"),
])
def test_expression_precedence(text, tree):
    assert _parenthesized(parse_expr(text)) == tree


def test_expression_spans_cover_the_operands():
    e = parse_expr("x_0 + 0.5 * t")
    assert (e.span.column, e.span.end_column) == (1, 14) and (e.right.span.column, e.right.span.end_column) == (7, 14)


@pytest.mark.parametrize("text", ["x" + " + x" * 150, "-" * 150 + "x", "x" + " ^ x" * 150, "(" * 150 + "x" + ")" * 150])
def test_long_operator_chains_hit_the_nesting_limit(text):
    with pytest.raises(MgError) as info:
        parse_expr(text)
    assert info.value.diagnostics[0].code == "E005"
