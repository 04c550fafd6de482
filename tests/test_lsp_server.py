"""`mgc lsp` end to end with a real LSP client (pytest-lsp): diagnostics, positions, every request."""
from __future__ import annotations

import asyncio
import sys
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types as lsp
from pytest_lsp import ClientServerConfig, LanguageClient, client_capabilities

from dsl.frontend.fmt import format_source
from dsl.frontend.loader import check_source

pytestmark = pytest.mark.asyncio(loop_scope="module")

ROOT = Path(__file__).parent.parent
PICK_UP = (ROOT / "grammars" / "pick_up.mg").read_text(encoding="utf-8")
SERVER = ClientServerConfig(server_command=[sys.executable, "-m", "mgc", "lsp"])


@pytest_lsp.fixture(scope="module", config=SERVER)
async def client(lsp_client: LanguageClient):
    await lsp_client.initialize_session(lsp.InitializeParams(
        capabilities=client_capabilities("visual-studio-code"), root_uri=ROOT.as_uri()))
    yield
    await lsp_client.shutdown_session()


def uri_of(name: str) -> str:
    return (ROOT / "tests" / "fixtures" / name).as_uri()


def open_doc(client: LanguageClient, name: str, text: str, version: int = 1) -> str:
    uri = uri_of(name)
    client.text_document_did_open(lsp.DidOpenTextDocumentParams(lsp.TextDocumentItem(uri, "mg", version, text)))
    return uri


async def diagnostics(client: LanguageClient, uri: str, count: int, timeout: float = 20.0) -> list[lsp.Diagnostic]:
    """Wait until the client holds `count` diagnostics for `uri`."""
    for _ in range(int(timeout / 0.02)):
        found = client.diagnostics.get(uri)
        if found is not None and len(found) == count:
            return sorted(found, key=lambda d: (d.range.start.line, d.range.start.character))
        await asyncio.sleep(0.02)
    raise AssertionError(f"expected {count} diagnostics for {uri}, have {client.diagnostics.get(uri)}")


def at(text: str, needle: str, nth: int = 0) -> lsp.Position:
    """The LSP position (UTF-16) of the nth occurrence of `needle` in `text`."""
    offset = -1
    for _ in range(nth + 1):
        offset = text.index(needle, offset + 1)
    line = text.count("\n", 0, offset)
    prefix = text[text.rfind("\n", 0, offset) + 1:offset]
    return lsp.Position(line, len(prefix.encode("utf-16-le")) // 2)


def span_range(text: str, needle: str, nth: int = 0) -> lsp.Range:
    start = at(text, needle, nth)
    return lsp.Range(start, lsp.Position(start.line, start.character + len(needle.encode("utf-16-le")) // 2))


THREE_ERRORS = ("types object, block < object\n"
                "objects b1: block; b2: thing\n"
                "init far(b1)\n"
                "operator GO(o: object) pre , near(o)\n"
                "predicates near(o: object)\n")


async def test_three_errors_then_an_incremental_fix_leaves_two(client: LanguageClient):
    uri = open_doc(client, "three.mg", THREE_ERRORS)
    found = await diagnostics(client, uri, 3)
    assert [d.code for d in found] == ["E101", "E102", "E001"]
    assert found[0].range == span_range(THREE_ERRORS, "thing")
    assert found[1].range == span_range(THREE_ERRORS, "far")
    assert found[2].range == span_range(THREE_ERRORS, ",", 1)
    assert all(d.source == "mgc" and d.severity == lsp.DiagnosticSeverity.Error for d in found)
    fix = span_range(THREE_ERRORS, "thing")
    client.text_document_did_change(lsp.DidChangeTextDocumentParams(
        lsp.VersionedTextDocumentIdentifier(uri=uri, version=2),
        [lsp.TextDocumentContentChangePartial(range=fix, text="block")]))
    found = await diagnostics(client, uri, 2)
    assert [d.code for d in found] == ["E102", "E001"]
    client.text_document_did_close(lsp.DidCloseTextDocumentParams(lsp.TextDocumentIdentifier(uri)))
    await diagnostics(client, uri, 0)


async def test_utf16_columns_after_arrow_and_astral_characters(client: LanguageClient):
    text = 'automaton a strings ["1.0-0→0.0-0", "😋"] $\n'
    uri = open_doc(client, "arrow.mg", text)
    (d,) = await diagnostics(client, uri, 1)
    assert d.code == "E002"
    column = text.index("$")  # code points before `$`; 😋 is two UTF-16 units
    assert d.range.start == lsp.Position(0, column + 1)
    assert d.range.end == lsp.Position(0, column + 2)


async def test_failing_claim_is_a_diagnostic_at_its_line(client: LanguageClient):
    text = PICK_UP + "check [pick_up(block1)] near(block1) and on(block1, ground)\n"
    uri = open_doc(client, "claim.mg", text)
    (d,) = await diagnostics(client, uri, 1, timeout=60)
    assert d.range.start.line == text.count("\n") - 1
    assert "claim fails" in d.message
    h = await client.text_document_hover_async(lsp.HoverParams(lsp.TextDocumentIdentifier(uri),
                                                                lsp.Position(d.range.start.line, 2)))
    assert "claim fail" in h.contents.value


async def test_hover_operator_task_phrase_and_recognition_category(client: LanguageClient):
    uri = open_doc(client, "hover.mg", PICK_UP)
    await diagnostics(client, uri, 0)

    async def hover(needle: str, nth: int = 0) -> str:
        h = await client.text_document_hover_async(lsp.HoverParams(lsp.TextDocumentIdentifier(uri),
                                                                    at(PICK_UP, needle, nth)))
        assert h is not None, needle
        return h.contents.value

    op = await hover("CLOSE_FINGERS(o: object)")
    assert "operator CLOSE_FINGERS(o: object)" in op
    assert "pre hand_at(o), hand_empty" in op and "add grasped(o)" in op and "del hand_empty" in op
    task = await hover("pick_up(o: object)")
    assert "2 methods" in task and "m_pickup = pick_up(o)" in task and "m_pickup_near" in task
    assert "derived from the methods" in task
    phrase = await hover('"wooden"')
    assert r"N/N" in phrase and r"\p. and(p, wooden)" in phrase.replace("λ", "\\")
    cat = await hover("PreGrasp(o) \\")
    assert "recognition category PreGrasp" in cat and "MOVE_HAND_TO(o)" in cat


async def test_definition_references_and_rename(client: LanguageClient):
    uri = open_doc(client, "names.mg", PICK_UP)
    await diagnostics(client, uri, 0)
    doc = lsp.TextDocumentIdentifier(uri)
    defs = await client.text_document_definition_async(lsp.DefinitionParams(doc, at(PICK_UP, "hand_at(o)", 1)))
    assert [d.range for d in defs] == [span_range(PICK_UP, "hand_at")]
    label = await client.text_document_definition_async(lsp.DefinitionParams(doc, at(PICK_UP, "grasp < lift_up")))
    assert [d.range.start for d in label] == [at(PICK_UP, "grasp: grasp(o)")]
    refs = await client.text_document_references_async(lsp.ReferenceParams(
        text_document=doc, position=at(PICK_UP, "block1: block"), context=lsp.ReferenceContext(include_declaration=True)))
    assert len(refs) == sum(line.split("#")[0].count("block1") for line in PICK_UP.split("\n"))
    nt = await client.text_document_references_async(lsp.ReferenceParams(
        text_document=doc, position=at(PICK_UP, "Grasp(o) \\ PreGrasp"),
        context=lsp.ReferenceContext(include_declaration=True)))
    assert len(nt) == 2
    prep = await client.text_document_prepare_rename_async(lsp.PrepareRenameParams(doc, at(PICK_UP, "near(o)")))
    assert prep.placeholder == "near"
    edit = await client.text_document_rename_async(lsp.RenameParams(doc, at(PICK_UP, "near(o)"), "close_to"))
    edits = edit.changes[uri]
    assert len(edits) == len([1 for line in PICK_UP.split("\n") for w in line.split("#")[0].replace("(", " ").split()
                              if w == "near"])
    renamed = apply(PICK_UP, edits)
    assert "near(" not in renamed.split("lexicon")[0] and check_source(renamed, "x.mg")[0] is not None
    for bad in ("lexicon", "2x", "hand_at"):  # a keyword, not a name, an existing predicate
        with pytest.raises(Exception):
            await client.text_document_rename_async(lsp.RenameParams(doc, at(PICK_UP, "near(o)"), bad))


def apply(text: str, edits: list[lsp.TextEdit]) -> str:
    lines = text.split("\n")
    for e in sorted(edits, key=lambda e: (e.range.start.line, e.range.start.character), reverse=True):
        s, t = e.range.start, e.range.end
        assert s.line == t.line
        line = lines[s.line]
        lines[s.line] = line[:s.character] + e.new_text + line[t.character:]
    return "\n".join(lines)


async def test_completion_in_context(client: LanguageClient):
    text = PICK_UP + "\noperator NEW(o: object, l: loc) pre hand_ add near(o)\nmethod m3 = grasp(o): x: \n"
    uri = open_doc(client, "complete.mg", text)
    doc = lsp.TextDocumentIdentifier(uri)

    async def labels(needle: str, shift: int) -> set[str]:
        pos = at(text, needle)
        got = await client.text_document_completion_async(
            lsp.CompletionParams(doc, lsp.Position(pos.line, pos.character + shift)))
        return {i.label for i in got.items}

    types = await labels("loc)", 3)
    assert {"location", "block", "object"} <= types and "near" not in types
    preds = await labels("hand_ add", 5)
    assert {"hand_empty", "hand_at"} <= preds and "GO_TO" not in preds
    keywords = await labels("near(o)\nmethod m3", 7)
    assert {"pre", "add", "del", "operator", "method"} <= keywords
    subtasks = await labels("x: \n", 3)
    assert {"GO_TO", "pick_up", "grasp", "MOVE_HAND_UP"} <= subtasks and "near" not in subtasks


async def test_symbols_tokens_folding(client: LanguageClient):
    uri = open_doc(client, "outline.mg", PICK_UP)
    doc = lsp.TextDocumentIdentifier(uri)
    syms = await client.text_document_document_symbol_async(lsp.DocumentSymbolParams(doc))
    names = [s.name for s in syms]
    for n in ("pick_up", "GO_TO", "m_pickup", "m_grasp", "lexicon", "recognize", "block1", "near"):
        assert n in names
    method = next(s for s in syms if s.name == "m_pickup")
    assert [c.name for c in method.children] == ["move_to", "search", "grasp", "lift_up"]
    tokens = await client.text_document_semantic_tokens_full_async(lsp.SemanticTokensParams(doc))
    assert len(tokens.data) % 5 == 0 and len(tokens.data) // 5 > 100
    line = 0
    for i in range(0, len(tokens.data), 5):
        line += tokens.data[i]
    assert line <= PICK_UP.count("\n")
    folds = await client.text_document_folding_range_async(lsp.FoldingRangeParams(doc))
    lexicon_line = PICK_UP.split("\n").index("lexicon")
    assert any(f.start_line == lexicon_line and f.end_line > lexicon_line + 20 for f in folds)
    assert any(f.kind == lsp.FoldingRangeKind.Comment for f in folds)


async def test_formatting_and_refusal(client: LanguageClient):
    messy = "types  object,block<object\nobjects b1 :block\n"
    uri = open_doc(client, "fmt.mg", messy)
    opts = lsp.FormattingOptions(tab_size=2, insert_spaces=True)
    edits = await client.text_document_formatting_async(
        lsp.DocumentFormattingParams(lsp.TextDocumentIdentifier(uri), opts))
    assert len(edits) == 1 and edits[0].new_text == format_source(messy)
    assert edits[0].range.start == lsp.Position(0, 0) and edits[0].range.end == lsp.Position(2, 0)
    bad = open_doc(client, "fmt_bad.mg", "init on(\n")
    assert await client.text_document_formatting_async(
        lsp.DocumentFormattingParams(lsp.TextDocumentIdentifier(bad), opts)) is None


async def test_a_2000_line_file(client: LanguageClient):
    body = "".join(f"objects o{i}: block\npredicates p{i}(x: block)\n" for i in range(999))
    text = "types object, block < object\n" + body + "init p5(o5), p998(nowhere)\n"
    assert text.count("\n") == 2000
    uri = open_doc(client, "big.mg", text)
    (d,) = await diagnostics(client, uri, 1)
    assert d.code == "E104" and d.range.start.line == 1999
    h = await client.text_document_hover_async(lsp.HoverParams(lsp.TextDocumentIdentifier(uri), at(text, "o5)")))
    assert "object o5: block" in h.contents.value
