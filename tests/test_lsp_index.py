"""The language server's model of a file (`mgc.lsp.index`, `mgc.lsp.describe`, `mgc.lsp.complete`), unit by
unit: every kind of name finds its definition and references; hovers, outline, folding, completion."""
from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from dsl.frontend.loader import check_source
from dsl.frontend.parser import parse_module
from mgc.lsp.complete import complete
from mgc.lsp.describe import TOKEN_TYPES, document_symbols, folding_ranges, hover_text, semantic_tokens
from mgc.lsp.index import build_index

GRAMMARS = Path(__file__).parent.parent / "grammars"
PICK_UP = (GRAMMARS / "pick_up.mg").read_text(encoding="utf-8")
ASSEMBLY = (GRAMMARS / "assembly.mg").read_text(encoding="utf-8")


def position(text: str, needle: str, nth: int = 0) -> tuple[int, int]:
    """1-based (line, code-point column) of the nth occurrence of `needle` outside comments."""
    code = "\n".join(line.split("#")[0] for line in text.split("\n"))
    offset = -1
    for _ in range(nth + 1):
        offset = code.index(needle, offset + 1)
    return code.count("\n", 0, offset) + 1, offset - (code.rfind("\n", 0, offset) + 1) + 1


def index_of(text: str):
    return build_index(parse_module(text, "x.mg")[0])


@pytest.mark.parametrize("text, use, definition, kind", [
    (PICK_UP, ("block < object", 0), ("block < object", 0), "type"),
    (PICK_UP, ("location)", 0), ("location\n", 0), "type"),
    (PICK_UP, ("block1, ground", 0), ("block1: block", 0), "object"),
    (PICK_UP, ("grasped(o)", 1), ("grasped(o: object)", 0), "predicate"),
    (PICK_UP, ("GO_TO(o),", 0), ("GO_TO(o: object)", 0), "action"),
    (PICK_UP, ("grasp(o),", 0), ("grasp(o: object)", 0), "action"),
    (PICK_UP, ("search < grasp", 0), ("search: SEARCH", 0), "label"),
    (PICK_UP, ("S/NP", 0), ("S, NP", 0), "category"),
    (PICK_UP, ("PreGrasp(o)\n", 0), ("PreGrasp(o) \\", 0), "reccat"),
    (ASSEMBLY, ("<T2> ;", 0), ("<T2> ", 1), "nonterminal"),
    (ASSEMBLY, ("first_and_last", 1), ("first_and_last regex", 0), "automaton"),
    (ASSEMBLY, ("pick_place ll1", 0), ("pick_place\n", 0), "automaton"),
])
def test_definition_of_every_kind_of_name(text, use, definition, kind):
    index = index_of(text)
    line, col = position(text, *use)
    occ = index.at(line, col + (1 if use[0].startswith("<") else 0))
    assert occ is not None and occ.kind == kind
    d_line, d_col = position(text, *definition)
    d_col += 1 if definition[0].startswith("<") else 0
    assert [(o.span.line, o.span.column) for o in index.definitions(occ)][:1] == [(d_line, d_col)]
    assert all(o.name == occ.name for o in index.same(occ))


def test_nonterminals_are_scoped_by_grammar():
    index = index_of(ASSEMBLY)
    line, col = position(ASSEMBLY, "<T1>", 0)
    trapezoid = index.same(index.at(line, col + 1))
    line, col = position(ASSEMBLY, "<T1>", 2)  # in pick_place
    pick_place = index.same(index.at(line, col + 1))
    assert trapezoid and pick_place and not set(map(id, trapezoid)) & set(map(id, pick_place))
    assert {o.scope for o in trapezoid} == {"g:trapezoid"}


def test_lambda_variables_are_local_and_constants_resolve():
    index = index_of(PICK_UP)
    line, col = position(PICK_UP, "\\x. pick_up(x)")
    bound = index.at(line, col + 1)
    assert bound.kind == "variable" and len(index.same(bound)) == 2
    line, col = position(PICK_UP, "pick_up(x)")
    assert index.at(line, col).kind == "action"


def test_hover_texts():
    domain, _ = check_source(PICK_UP, str(GRAMMARS / "pick_up.mg"))
    index = index_of(PICK_UP)
    at = lambda needle, nth=0: index.at(*position(PICK_UP, needle, nth))  # noqa: E731
    assert "pre near(o), located(o), hand_empty" in hover_text(index, at("MOVE_HAND_TO(o: object)"), domain)
    task = hover_text(index, at("grasp(o: object)"), domain)
    assert "1 method" in task and "reach_out: MOVE_HAND_TO(o), close_fingers: CLOSE_FINGERS(o)" in task
    assert "Grasp" not in task or "derived" in task
    assert "object block1: block" in hover_text(index, at("block1: block"), domain)
    assert "predicate on(o: object, l: location)" in hover_text(index, at("on(o: object"), domain)


def test_outline_folding_and_tokens():
    index = index_of(ASSEMBLY)
    names = [s.name for s in document_symbols(index)]
    assert names[:4] == ["assembly", "fig8", "fig8_learned", "first_and_last"]
    grammar = next(s for s in document_symbols(index) if s.name == "pick_place")
    assert [c.name for c in grammar.children][:3] == ["<connect>", "<P>", "<pick>"]
    folds = folding_ranges(index, ASSEMBLY)
    assert (1, 8, "comment") in folds
    tokens = semantic_tokens(index, ASSEMBLY)
    assert tokens == sorted(tokens) and all(length > 0 for _, _, length, _ in tokens)
    ends = [(line, col + length) for line, col, length, _ in tokens]
    assert all(ends[i] <= tokens[i + 1][:2] for i in range(len(tokens) - 1) if tokens[i][0] == tokens[i + 1][0])
    lines = ASSEMBLY.split("\n")
    shown = {(lines[ln - 1][col - 1:col - 1 + length], TOKEN_TYPES[k]) for ln, col, length, k in tokens}
    assert {("grammar", "keyword"), ('"1.0-0→0.0-0"', "string"), ("0.5", "number"), ("T1", "struct"),
            ("fig8", "namespace")} <= shown


@pytest.mark.parametrize("prefix, expected, unexpected", [
    ("operator X(o: ", {"object", "block", "location"}, {"near"}),
    ("operator X(o: object) pre ", {"near", "hand_empty", "not"}, {"GO_TO", "block1"}),
    ("operator X(o: object) pre near(", {"o", "block1"}, {"near"}),
    ("method m = pick_up(o): a: ", {"GO_TO", "grasp"}, {"near"}),
    ("method m = pick_up(o): a: GO_TO(o), b: SEARCH(o) order ", {"a", "b"}, {"GO_TO"}),
    ("affordance ", {"block", "location"}, {"GO_TO"}),
    ("affordance block: ", {"GO_TO", "MOVE_HAND_UP"}, {"block"}),
    ("lexicon \"a\" : S/", {"S", "NP"}, {"near"}),
    ("operator X(o: object) ", {"pre", "add", "del", "task", "lexicon"}, {"near"}),
    ("", {"domain", "operator", "check"}, {"pre"}),
])
def test_completion_in_context(prefix, expected, unexpected):
    text = prefix + "\n" + PICK_UP
    labels = {c.label for c in complete(text, len(prefix), index_of(text))}
    assert expected <= labels and not unexpected & labels


def test_completion_of_claims():
    def labels(prefix: str) -> set[str]:
        text = prefix + "\n" + ASSEMBLY
        return {c.label for c in complete(text, len(prefix), index_of(text))}
    assert {"fig8", "pick_place", "trapezoid"} <= labels("check ")
    assert {"within", "equivalent", "deterministic", "ll1"} <= labels("check fig8 ") - {"fig8"}
    assert {"fig8_learned", "first_and_last"} <= labels("check fig8 within ")
    nonterminals = labels("grammar g2 <A> -> <B> ;\n  <B> -> <")  # this grammar's, not trapezoid's
    assert {"A", "B"} <= nonterminals and "T1" not in nonterminals


SNIPPETS = ["", "(", ")", ":", "$", "\"", "\\", "<", ">", "{", "lexicon ", "order ", "pre ", "→", "\n", "x, y"]


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(st.integers(0, len(PICK_UP)), st.integers(0, 8), st.sampled_from(SNIPPETS)),
                max_size=4), st.integers(0, len(PICK_UP)))
def test_the_model_never_fails_on_edited_text(edits, cursor):
    """Whatever the edits, every request's answer is computed without an exception."""
    text = PICK_UP
    for at, cut, snippet in edits:
        text = text[:at] + snippet + text[at + cut:]
    index = index_of(text)
    domain, _ = check_source(text, "x.mg")
    for occ in index.occurrences[::7]:
        assert hover_text(index, occ, domain)
        assert index.definitions(occ)
    document_symbols(index)
    folding_ranges(index, text)
    semantic_tokens(index, text)
    complete(text, min(cursor, len(text)), index)
