"""The front end's public API: dsl.load / loads / check_source / check_file, and the IR they build."""
from __future__ import annotations

import pytest

import dsl
from dsl.core import ir
from dsl.core.category import Atomic, Functor
from dsl.core.lam import App, Const, Lam, Var

SMALL = r"""
domain tiny
types object, block < object, table < object
objects b: block; t: table
predicates on(x: block, y: table), clear(object)
init on(b, t)
operator TAKE(x: block, y: table) pre on(x, y) add clear(y) del on(x, y)
task tidy(x: block)
method tidy(x) vars y: table pre on(x, y): TAKE(x, y)
method tidy(x): take: TAKE(x, t), again: tidy(x)
  order take < again
categories S, NP
lexicon "tidy" : S/NP := \x. tidy(x)
automaton a strings ["p", "q"] [q]
automaton spec regex (p | q)* eps
grammar g <S(n)> -> [n > 0] {step(n); n = n - 1} <S(n)> | done ;
check a within spec
check [tidy(b)] clear(t) and not on(b, t)
check <TAKE(b, t); tidy(b)> clear(t)
"""


def test_loads_builds_the_whole_domain():
    d = dsl.loads(SMALL, "tiny.mg")
    assert d.name == "tiny" and d.source == "tiny.mg"
    assert d.supertypes("block") == ("block", "object") and d.objects_of_type("object") == ("b", "t")
    assert d.predicate_map["clear"].params[0] == ir.Param("a1", "object")
    op = d.operator_map["TAKE"]
    assert [str(a) for a in op.pre] == ["on(x, y)"] and [str(a) for a in op.delete] == ["on(x, y)"]
    first, second = d.methods_by_task["tidy"]
    assert (first.name, second.name) == ("tidy_1", "tidy_2")  # unnamed methods are numbered per task
    assert first.params == (ir.Param("x", "block"), ir.Param("y", "table"))
    assert first.subtasks == (ir.Subtask("t1", "TAKE", ("x", "y")),)  # unlabelled: t1, t2, …
    assert second.order == (("take", "again"),)
    entry = d.lexicon[0]
    assert entry.phrase == ("tidy",) and entry.category == Functor(Atomic("S"), "/", Atomic("NP"))
    assert entry.semantics == Lam("x", App(Const("tidy"), (Var("x"),)))
    assert d.automaton_map["a"].strings == (("p", "q"), ("q",))
    assert d.automaton_map["spec"].regex == "(p | q)* eps"
    prod = d.grammar_map["g"].productions
    assert [p.lhs for p in prod] == ["S", "S"] and prod[0].params == ("n",) and prod[1].rhs == (ir.Terminal("done"),)
    guard, action, ref = prod[0].rhs
    assert guard.expr == ir.BinOp(">", ir.Name("n"), ir.Num(0.0))
    assert action.items == (ir.Call("step", (ir.Name("n"),)),
                            ir.Assign("n", ir.BinOp("-", ir.Name("n"), ir.Num(1.0))))
    assert ref == ir.NonterminalRef("S", (ir.Name("n"),))
    assert [(c.subject, c.property, c.argument) for c in d.claims] == [
        ("a", "within", "spec"),
        ("tidy(b)", "box", "clear(t) and not on(b, t)"),
        ("TAKE(b, t); tidy(b)", "diamond", "clear(t)")]


def test_spans_point_at_the_source():
    d = dsl.loads(SMALL, "tiny.mg")
    op = d.operator_map["TAKE"]
    assert (op.span.line, op.span.column) == (7, 1)
    assert (op.params[1].span.line, op.params[1].span.column) == (7, 25)
    assert (d.claims[1].span.line, d.claims[1].span.column, d.claims[1].span.end_column) == (18, 1, 42)


def test_loads_raises_with_every_error():
    with pytest.raises(dsl.MgError) as info:
        dsl.loads("init far(x)\nobjects y: nothing\n", "bad.mg")
    assert [d.code for d in info.value.diagnostics] == ["E102", "E101"]


def test_check_source_never_raises_and_accepts_bytes():
    domain, found = dsl.check_source(b"\xff\xfe", "x.mg")
    assert domain is None and found[0].code == "E006"
    domain, found = dsl.check_source("\ufeffdomain bom\n".encode("utf-8"), "x.mg")
    assert found == [] and domain.name == "bom"


def test_load_resolves_learned_paths_against_the_file(tmp_path):
    (tmp_path / "demos").mkdir()
    (tmp_path / "demos" / "d.txt").write_text('"a" "b"\n', encoding="utf-8")
    (tmp_path / "t.mg").write_text('automaton a learned from "demos/d.txt"\n', encoding="utf-8")
    d = dsl.load(tmp_path / "t.mg")
    assert d.automata[0].path == str(tmp_path / "demos" / "d.txt")
    with pytest.raises(dsl.MgError) as info:
        dsl.loads('automaton a learned from "demos/d.txt"\n', str(tmp_path / "elsewhere" / "t.mg"))
    assert info.value.diagnostics[0].code == "E119"


def test_warnings_do_not_stop_loading():
    d = dsl.loads('automaton a strings ["x"]\ncheck a sparkles\n')
    assert d.claims[0].property == "sparkles"
