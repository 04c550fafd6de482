"""The language server on careless input (issue 21): a refused rename says why, did-you-mean diagnostics come
with quick fixes, CR-only documents get right positions, and a file the checker cannot look into (a
`learned from` name of 300 characters) still gets its diagnostics."""
from __future__ import annotations

import pytest
from lsprotocol import types as lsp
from pytest_lsp import LanguageClient

from test_lsp_server import apply, at, client, diagnostics, open_doc, PICK_UP  # noqa: F401 (client: the server fixture)

pytestmark = pytest.mark.asyncio(loop_scope="module")


async def test_a_refused_rename_says_why(client: LanguageClient):
    uri = open_doc(client, "rename_why.mg", PICK_UP)
    await diagnostics(client, uri, 0)
    doc = lsp.TextDocumentIdentifier(uri)
    for new, reason in (("hand_at", "already declared"), ("2x", "a name is a letter"),
                        ("lexicon", "declaration keyword")):
        with pytest.raises(Exception, match=reason):
            await client.text_document_rename_async(lsp.RenameParams(doc, at(PICK_UP, "near(o)"), new))
    for needle, reason in (("operator GO_TO", "declaration keyword"), ("# move the robot", "comment"),
                           ("the(block)", "built-in constant")):
        with pytest.raises(Exception, match=reason):
            await client.text_document_prepare_rename_async(lsp.PrepareRenameParams(doc, at(PICK_UP, needle)))


async def test_did_you_mean_diagnostics_have_quick_fixes(client: LanguageClient):
    text = PICK_UP.replace("pre near(o), located(o), hand_empty", "pre near(o), locatd(o), hand_empty")
    uri = open_doc(client, "quickfix.mg", text)
    [found] = await diagnostics(client, uri, 1)
    assert found.code == "E102" and "did you mean 'located'?" in found.message
    actions = await client.text_document_code_action_async(lsp.CodeActionParams(
        lsp.TextDocumentIdentifier(uri), found.range, lsp.CodeActionContext([found])))
    [fix] = actions
    assert fix.title == "Replace 'locatd' with 'located'" and fix.kind == lsp.CodeActionKind.QuickFix
    assert apply(text, fix.edit.changes[uri]) == PICK_UP


async def test_a_misspelled_keyword_costs_one_diagnostic_and_has_a_fix(client: LanguageClient):
    text = PICK_UP.replace("\noperator GO_TO", "\noperater GO_TO")
    uri = open_doc(client, "keyword.mg", text)
    [found] = await diagnostics(client, uri, 1)
    assert found.range.start == at(text, "operater GO_TO")
    actions = await client.text_document_code_action_async(lsp.CodeActionParams(
        lsp.TextDocumentIdentifier(uri), found.range, lsp.CodeActionContext([found])))
    assert apply(text, actions[0].edit.changes[uri]) == PICK_UP


async def test_cr_only_documents_have_right_positions(client: LanguageClient):
    text = "domain d\rtypes block\robjects b1: blok\r"
    uri = open_doc(client, "cr_only.mg", text)
    [found] = await diagnostics(client, uri, 1)
    assert found.code == "E101" and "did you mean 'block'?" in found.message
    assert (found.range.start.line, found.range.start.character) == (2, 12)
    hover = await client.text_document_hover_async(lsp.HoverParams(lsp.TextDocumentIdentifier(uri),
                                                                   lsp.Position(1, 7)))
    assert hover is not None and "block" in hover.contents.value


async def test_a_learned_from_name_too_long_for_the_system_still_gets_diagnostics(client: LanguageClient):
    text = 'domain d\nautomaton a learned from "' + "x" * 300 + '"\n'
    uri = open_doc(client, "long_name.mg", text)
    [found] = await diagnostics(client, uri, 1)
    assert found.code == "E119" and "cannot be looked up" in found.message
