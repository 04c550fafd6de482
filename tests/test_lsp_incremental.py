"""The language server's incremental check equals `dsl.check_source` on every version of an edited file."""
from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from dsl.frontend.loader import check_source
from dsl.frontend.parser import parse_module
from mgc.lsp.incremental import MAX_SEPARATE_PARSES, ParseCache, check_incremental, parse_incremental

GRAMMARS = sorted((Path(__file__).parent.parent / "grammars").glob("*.mg"))
PICK_UP = GRAMMARS[[p.name for p in GRAMMARS].index("pick_up.mg")].read_text(encoding="utf-8")
SNIPPETS = ["", " ", "\n", "$", "(", "pre ", "x", "near(o)", "task t(o: object)\n", "lexicon \"a\" : S := b\n",
            "#", "\"", "→", "init", " order a < b", ":"]


def same(text: str, cache: ParseCache, path: str = "grammars/x.mg") -> None:
    module, domain, diagnostics = check_incremental(text, path, cache)
    want_domain, want = check_source(text, path)
    assert diagnostics == want
    assert [(d.span.line, d.span.column, d.span.end_line, d.span.end_column) for d in diagnostics] == \
        [(d.span.line, d.span.column, d.span.end_line, d.span.end_column) for d in want]
    assert (domain is None) == (want_domain is None)
    whole = parse_module(text, path)[0]
    assert module.decls == whole.decls
    assert [d.span for d in module.decls] == [d.span for d in whole.decls]


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(0, len(PICK_UP)), st.integers(0, 12), st.sampled_from(SNIPPETS)),
                min_size=1, max_size=6))
def test_every_version_of_an_edited_file_checks_as_a_whole(edits):
    cache = ParseCache()
    text = PICK_UP
    same(text, cache)
    for at, cut, snippet in edits:
        text = text[:at] + snippet + text[at + cut:]
        same(text, cache)


def test_only_the_changed_declaration_is_parsed_again(monkeypatch):
    cache = ParseCache()
    parse_incremental(PICK_UP, "x.mg", cache)
    calls = []
    import mgc.lsp.incremental as inc
    real = inc.parse_module
    monkeypatch.setattr(inc, "parse_module", lambda text, path: calls.append(text) or real(text, path))
    edited = PICK_UP.replace("add lifted(o)", "add lifted(o), near(o)")
    parse_incremental(edited, "x.mg", cache)
    assert len(calls) == 1 and "operator MOVE_HAND_UP" in calls[0]
    moved = "\n" * 3 + edited  # every declaration moves: one whole-file parse
    calls.clear()
    parse_incremental(moved, "x.mg", cache)
    assert len(calls) == 1 and calls[0] == moved
    assert MAX_SEPARATE_PARSES < len(cache.chunks)


@pytest.mark.parametrize("path", GRAMMARS, ids=lambda p: p.name)
def test_shipped_grammars(path):
    same(path.read_text(encoding="utf-8"), ParseCache(), str(path))
