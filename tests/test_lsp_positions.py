"""Position encodings: code-point columns ↔ UTF-16 / UTF-8 / UTF-32 units, unit by unit and through a client
that negotiates UTF-8; published diagnostics carry the document version."""
from __future__ import annotations

import asyncio
import sys
from pathlib import Path

import pytest
import pytest_lsp
from hypothesis import given, strategies as st
from lsprotocol import types as lsp
from pytest_lsp import ClientServerConfig, LanguageClient, client_capabilities

from mgc.lsp.positions import from_client, to_client

ROOT = Path(__file__).parent.parent
TEXT = st.text(alphabet=st.sampled_from(list("ab →😋é\t")), max_size=20)


@given(TEXT, st.data())
def test_round_trip_every_encoding(line, data):
    column = data.draw(st.integers(1, len(line) + 1))
    for enc, codec in (("utf-16", "utf-16-le"), ("utf-8", "utf-8"), ("utf-32", "utf-32-le")):
        units = to_client(line, column, enc)
        width = {"utf-16": 2, "utf-8": 1, "utf-32": 4}[enc]
        assert units == len(line[:column - 1].encode(codec)) // width
        assert from_client(line, units, enc) == column


def test_arrow_is_one_utf16_unit_and_three_utf8_bytes():
    line = '"1.0-0→0.0-0" $'
    col = line.index("$") + 1
    assert to_client(line, col, "utf-16") == col - 1
    assert to_client(line, col, "utf-8") == col - 1 + 2
    assert to_client("😋$", 2, "utf-16") == 2


def _utf8_capabilities() -> lsp.ClientCapabilities:
    caps = client_capabilities("visual-studio-code")
    caps.general = lsp.GeneralClientCapabilities(position_encodings=[lsp.PositionEncodingKind.Utf8,
                                                                     lsp.PositionEncodingKind.Utf16])
    return caps


VERSIONS: dict[str, list[int | None]] = {}


@pytest_lsp.fixture(scope="module", config=ClientServerConfig(server_command=[sys.executable, "-m", "mgc", "lsp"]))
async def client(lsp_client: LanguageClient):
    result = await lsp_client.initialize_session(lsp.InitializeParams(capabilities=_utf8_capabilities()))
    assert result.capabilities.position_encoding == lsp.PositionEncodingKind.Utf8
    features = lsp_client.protocol.fm.features
    default = features[lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS]

    def record(params: lsp.PublishDiagnosticsParams):
        VERSIONS.setdefault(params.uri, []).append(params.version)
        return default(params)
    features[lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS] = record
    yield
    await lsp_client.shutdown_session()


async def _wait(predicate, timeout: float = 20.0):
    for _ in range(int(timeout / 0.02)):
        if predicate():
            return
        await asyncio.sleep(0.02)
    raise AssertionError("timed out")


@pytest.mark.asyncio(loop_scope="module")
async def test_utf8_client_columns_and_versions(client: LanguageClient):
    text = ('automaton a strings ["1.0-0→0.0-0"] $\nobjects b: nothing\ncategories S\n'
            'lexicon "→ → →" : S := b\n')
    uri = (ROOT / "tests" / "fixtures" / "utf8.mg").as_uri()
    client.text_document_did_open(lsp.DidOpenTextDocumentParams(lsp.TextDocumentItem(uri, "mg", 7, text)))
    await _wait(lambda: len(client.diagnostics.get(uri, ())) == 2)
    first = sorted(client.diagnostics[uri], key=lambda d: d.range.start.line)[0]
    assert first.range.start.character == len(text[:text.index("$")].encode("utf-8"))
    assert VERSIONS[uri][-1] == 7
    # an incremental change given in UTF-8 bytes: replace `nothing` (line 1) by `object`
    start = len("objects b: ")
    client.text_document_did_change(lsp.DidChangeTextDocumentParams(
        text_document=lsp.VersionedTextDocumentIdentifier(uri=uri, version=8),
        content_changes=[lsp.TextDocumentContentChangePartial(
            range=lsp.Range(lsp.Position(1, start), lsp.Position(1, start + len("nothing"))), text="object")]))
    await _wait(lambda: len(client.diagnostics.get(uri, ())) == 1)
    assert VERSIONS[uri][-1] == 8
    # a burst of changes: diagnostics for the last version, and fewer checks than changes (debounced)
    published = len(VERSIONS[uri])
    for version in range(9, 14):
        client.text_document_did_change(lsp.DidChangeTextDocumentParams(
            text_document=lsp.VersionedTextDocumentIdentifier(uri=uri, version=version),
            content_changes=[lsp.TextDocumentContentChangePartial(
                range=lsp.Range(lsp.Position(2, 0), lsp.Position(2, 0)), text=" ")]))
    await _wait(lambda: VERSIONS[uri][-1] == 13)
    assert len(VERSIONS[uri]) - published < 5
    # hover on the object `b` after three arrows, in UTF-8 units
    line = text.split("\n")[3]
    h = await client.text_document_hover_async(lsp.HoverParams(
        lsp.TextDocumentIdentifier(uri), lsp.Position(3, len(line[:line.rindex("b")].encode("utf-8")))))
    assert h is not None and "object b: object" in h.contents.value
    assert h.range.start.character == len(line[:line.rindex("b")].encode("utf-8"))
