"""`dsl.frontend.fmt` and `mgc fmt`: one canonical layout that keeps every token and comment, idempotent."""
from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from dsl.frontend import ast
from dsl.core.diagnostics import MgError
from dsl.frontend.fmt import format_source, is_formatted
from dsl.frontend.parser import parse_module
from mgc.cli import main

GRAMMARS = sorted((Path(__file__).parent.parent / "grammars").glob("*.mg"))
_PIECES = re.compile(r'"(?:[^"\\\n]|\\.)*"|#[^\n]*|[ \t]+|[^"# \t]+|.', re.S)


def comments(text: str) -> list[str]:
    return [p.rstrip() for p in _PIECES.findall(text) if p.startswith("#")]


def decls(text: str) -> list:
    """The declarations, without the source-text copies that claims and regexes keep (spans do not take part
    in equality)."""
    out = []
    for d in parse_module(text)[0].decls:
        if isinstance(d, ast.ClaimNode):
            d = dataclasses.replace(d, program_text=" ".join(d.program_text.replace(" ,", ",").split()),
                                    formula_text=" ".join(d.formula_text.replace(" ,", ",").split()))
        if isinstance(d, ast.AutomatonNode):
            d = dataclasses.replace(d, regex_text=None)
        out.append(d)
    return out


def same_program(a: str, b: str) -> bool:
    """Equal ASTs and equal comments."""
    return decls(a) == decls(b) and comments(a) == comments(b)


@pytest.mark.parametrize("path", GRAMMARS, ids=lambda p: p.name)
def test_shipped_grammars_are_formatted(path):
    text = path.read_text(encoding="utf-8")
    assert format_source(text, str(path)) == text


@pytest.mark.parametrize("path", GRAMMARS, ids=lambda p: p.name)
def test_format_keeps_program_and_comments_and_is_idempotent(path):
    messy = re.sub(r"(?m)^(\S)", r"   \1", path.read_text(encoding="utf-8").replace(", ", " ,  "))
    once = format_source(messy)
    assert same_program(messy, once)
    assert format_source(once) == once


@settings(max_examples=25, deadline=None)
@given(st.data())
def test_layout_is_canonical_under_changed_spacing(data):
    """Any spacing of the same tokens on the same lines formats to the same text."""
    text = GRAMMARS[0].read_text(encoding="utf-8")
    pieces = _PIECES.findall(text)
    out = []
    for p in pieces:
        if p and p.strip(" \t") == "" and "\n" not in p:
            p = data.draw(st.sampled_from([" ", "  ", "\t", "    "]))
        out.append(p)
    assert format_source("".join(out)) == format_source(text)


def test_layout_rules():
    src = ("domain d  types object,block<object\n"
           "predicates near(o:object),on(o: object, l: object)\n"
           "  ,held\n"
           "operator GO(o : object)   pre not near( o )  add near(o)   # go\n"
           "task t(o: object)\n"
           "method m=t(o) :a:GO(o),b : GO(o) order a<b\n"
           "categories S,NP\n"
           "lexicon \"go\":S/NP:=\\x. GO(x)\n"
           "  \"the thing\" : S\\(S/NP) := \\x.x@ the(block)\n"
           "grammar g <A>->[|x-y|<-1]{x_r=x_0+0.5*a*t^2}<B>\n"
           "   |done;<B>->;\n"
           "check <t(block)> near(block)\n")
    assert format_source(src) == (
        "domain d\n"
        "types object, block < object\n"
        "predicates near(o: object), on(o: object, l: object)\n"
        "           , held\n"
        "operator GO(o: object) pre not near(o) add near(o)  # go\n"
        "task t(o: object)\n"
        "method m = t(o): a: GO(o), b: GO(o) order a < b\n"
        "categories S, NP\n"
        "lexicon \"go\" : S/NP := \\x. GO(x)\n"
        "  \"the thing\" : S\\(S/NP) := \\x. x @ the(block)\n"
        "grammar g <A> -> [|x - y| < -1] {x_r = x_0 + 0.5*a*t^2} <B>\n"
        "              | done ;\n"
        "  <B> -> ;\n"
        "check <t(block)> near(block)\n")


def test_alignment_and_comments():
    src = ("# head\n\n\n\nlexicon\n  # group\n  \"a\" : S := x   # one\n  \"bcd\" : S/NP := \\y. y # two\n\n"
           "  \"e\" : N := z\nrecognize\n  GO(o) : Go(o)\n  LONGER_NAME(o) : Done(o) \\ Go(o)\n  goals Done\n")
    assert format_source(src) == (
        "# head\n\nlexicon\n  # group\n  \"a\"   : S    := x      # one\n  \"bcd\" : S/NP := \\y. y  # two\n\n"
        "  \"e\" : N := z\nrecognize\n  GO(o)          : Go(o)\n  LONGER_NAME(o) : Done(o) \\ Go(o)\n"
        "  goals Done\n")
    assert is_formatted(format_source(src))


def test_arrow_symbol_and_unicode_strings_keep_their_columns():
    src = 'automaton a strings\n  ["1.0-0→0.0-0",  "x"]\n'
    assert format_source(src) == 'automaton a strings\n  ["1.0-0→0.0-0", "x"]\n'


def test_refuses_a_file_that_does_not_parse():
    with pytest.raises(MgError) as info:
        format_source("operator X(o: object) pre\n")
    assert [d.code for d in info.value.diagnostics] == ["E003"]


def test_cli_check_write_and_json(tmp_path, capsys):
    f = tmp_path / "x.mg"
    f.write_text("types  object,block<object\n", encoding="utf-8")
    assert main(["fmt", "--check", str(f)]) == 1
    assert f.read_text() == "types  object,block<object\n"
    assert main(["fmt", str(f)]) == 0
    assert f.read_text() == "types object, block < object\n"
    assert main(["fmt", "--check", "--format", "json", str(f)]) == 0
    out = capsys.readouterr().out
    assert json.loads(out[out.index("{"):])["files"][0]["changed"] is False
    bad = tmp_path / "bad.mg"
    bad.write_text("init on(\n", encoding="utf-8")
    assert main(["fmt", "--format", "json", str(bad)]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["files"][0]["diagnostics"][0]["code"] == "E003"
    assert bad.read_text() == "init on(\n"


FIXTURES = sorted((Path(__file__).parent / "fixtures").rglob("*.mg")) + \
    sorted((Path(__file__).parent.parent / "editors" / "vscode" / "tests" / "syntax").glob("*.mg"))


@pytest.mark.parametrize("path", FIXTURES, ids=lambda p: p.name)
def test_formatting_laws_on_every_fixture(path):
    text = path.read_text(encoding="utf-8")
    try:
        once = format_source(text, str(path))
    except MgError:
        pytest.skip("does not parse (formatting is refused)")
    assert format_source(once) == once
    assert same_program(text, once)


def test_cli_standard_input(monkeypatch, capsys):
    import io
    import sys
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"objects  b1 :block\n")))
    assert main(["fmt", "-"]) == 0
    assert capsys.readouterr().out == "objects b1: block\n"
