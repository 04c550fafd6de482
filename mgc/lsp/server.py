"""`mgc lsp`: the language server (pygls 2, stdio) giving editors the compiler's knowledge of `.mg` files.

Diagnostics are those of `dsl.check_source` (every independent error, thanks to its error recovery; computed
by `mgc.lsp.incremental`, which re-parses only the declarations that changed), published with the document's
version after open and after each change (debounced: `DEBOUNCE_SECONDS`), cleared on close. When the file
checks and has `check` claims and no change came for `CLAIM_DELAY_SECONDS`, the claims are verified with small
bounds (`CLAIM_BOUNDS`) and the failing ones are added at the claim. Requests — hover, definition,
references, prepareRename/rename (a refusal says why: a keyword, an existing name, not a name), code actions
(quick fixes replacing a misspelled name by each did-you-mean suggestion of its diagnostic), completion,
document symbols, semantic tokens, folding ranges, formatting (`dsl.frontend.fmt`, refused when the file does
not parse) — are answered from the file's `Index`. Lines end at ``\\r\\n``, ``\\r`` or ``\\n``. Positions: the
project counts code points; `mgc.lsp.positions` converts to the negotiated encoding (UTF-16 unless the client
offers UTF-8 or UTF-32).
"""
from __future__ import annotations

import asyncio
import logging
import os
import re
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from lsprotocol import types as lsp
from pygls.exceptions import JsonRpcInvalidParams
from pygls.lsp.server import LanguageServer
from pygls.uris import to_fs_path

from dsl.frontend import BUILTIN_CONSTANTS, ClaimNode, Module, normalize_line_ends
from dsl.core import Domain
from dsl.core import Diagnostic, MgError, Severity, Span, error, suggestions
from dsl.core import DECLARATION_KEYWORDS

from mgc.lsp import describe
from mgc.lsp.complete import complete
from mgc.lsp.incremental import ParseCache, check_incremental
from mgc.lsp.index import Index, build_index, iter_lex_entries
from mgc.lsp.positions import Lines
from mgc.lsp.stream import BoundedInput

DEBOUNCE_SECONDS = 0.03
"""Quiet time after a change before the file is checked again. The first change after a quiet period is
checked at once (leading edge); the changes of a burst wait, so a burst of keystrokes costs two checks."""

CLAIM_DELAY_SECONDS = 0.3
"""Quiet time after a check before the claims are verified: typing does not start a verification per key."""

CLAIM_BOUNDS = {"plan_length": 8, "max_plans": 50, "max_instances": 8, "ambiguity_bound": 6}
"""`verify.VerifyOptions` for claims checked while typing: small bounds so an answer comes in well under a
second (`mgc verify` uses the full defaults)."""

_SEVERITY = {Severity.ERROR: lsp.DiagnosticSeverity.Error, Severity.WARNING: lsp.DiagnosticSeverity.Warning,
             Severity.NOTE: lsp.DiagnosticSeverity.Information}
_RESERVED = set(DECLARATION_KEYWORDS)
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_COMPLETION_KIND = {"keyword": lsp.CompletionItemKind.Keyword, "type": lsp.CompletionItemKind.Class,
                    "object": lsp.CompletionItemKind.Constant, "predicate": lsp.CompletionItemKind.Function,
                    "action": lsp.CompletionItemKind.Method, "label": lsp.CompletionItemKind.Field,
                    "category": lsp.CompletionItemKind.TypeParameter, "reccat": lsp.CompletionItemKind.Event,
                    "nonterminal": lsp.CompletionItemKind.Struct, "automaton": lsp.CompletionItemKind.Module,
                    "variable": lsp.CompletionItemKind.Variable}


@dataclass
class Analysis:
    """One version of one document, checked; its AST and index are built when a request needs them."""

    text: str
    path: str
    version: int | None
    module: Module
    domain: Domain | None
    diagnostics: list[Diagnostic]
    claims: list[Diagnostic] = field(default_factory=list)
    claim_results: list[tuple[Span, str, str]] = field(default_factory=list)  # (claim, status, message)

    @cached_property
    def index(self) -> Index:
        return build_index(self.module)


@dataclass
class Document:
    """What the server keeps for one open document: its parse cache (one thread at a time) and analysis."""

    cache: ParseCache = field(default_factory=ParseCache)
    lock: threading.Lock = field(default_factory=threading.Lock)
    analysis: Analysis | None = None

    def analyse(self, text: str, path: str, version: int | None) -> Analysis:
        """Check `text` (only the declarations that changed since the last call are parsed again; lone carriage
        returns end lines). An unexpected failure of the checker is one diagnostic at 1:1, never silence."""
        text = normalize_line_ends(text)
        try:
            with self.lock:
                module, domain, diagnostics = check_incremental(text, path, self.cache)
        except Exception as exc:  # noqa: BLE001 - the editor must still show something
            self.cache = ParseCache()
            problem = error("E012", f"internal error while checking: {type(exc).__name__} (a bug; please report "
                                    "it with the file)", Span.unknown(path))
            return Analysis(text, path, version, Module(path, ()), None, [problem])
        return Analysis(text, path, version, module, domain, diagnostics)


def verify_claims(domain: Domain, base_dir: str | None) -> tuple[list[Diagnostic], list[tuple[Span, str, str]]]:
    """The `check` claims of a checked domain verified with small bounds (no built-ins): the failing ones as
    errors at the claim, and every result as (claim span, status, message) for hovers."""
    import verify

    from mgc import shipped

    options = shipped.verify_options(builtins=False, base_dir=base_dir, **CLAIM_BOUNDS)
    try:
        report = verify.run(domain, options)
    except MgError as exc:
        return list(exc.diagnostics), []
    out = []
    for r in report.results:
        if r.status == verify.Status.FAIL:
            counter = f" (counterexample: {' '.join(r.counterexample)})" if r.counterexample else ""
            out.append(Diagnostic(Severity.ERROR, r.rule, f"claim fails: {r.message}{counter}", r.span))
    return out, [(r.span, r.status.value, r.message) for r in report.results]


_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _not_renamable(a: Analysis, line: int, column: int) -> str:
    """Why nothing at (`line`, `column`) can be renamed."""
    here = Lines.of(a.text, "utf-32").line(line)
    name = next((m.group(0) for m in _WORD.finditer(here) if m.start() < column <= m.end() + 1), None)
    before = re.sub(r'"(?:[^"\\]|\\.)*"', "", here[:column])  # strings hide their '#'
    if "#" in before:
        return "cannot rename inside a comment"
    if name in _RESERVED:
        return f"cannot rename {name!r}: it is a declaration keyword of the language"
    if name in BUILTIN_CONSTANTS:
        return f"cannot rename {name!r}: it is a built-in constant of λ-terms (docs/language.md)"
    if name:
        return (f"cannot rename {name!r}: it is not a name this file declares (a word of the syntax, or in a "
                "declaration that does not parse)")
    return "nothing to rename here: put the cursor on a name the file declares"


def _claim_hover(a: Analysis, span: Span) -> str:
    results = [(status, message) for s, status, message in a.claim_results if (s.line, s.column) == (span.line,
                                                                                                    span.column)]
    if not results:
        return "**claim** — not verified (the file has errors, or the verification has not finished)"
    status, message = results[0]
    return f"**claim {status}** (bounds: {', '.join(f'{k} {v}' for k, v in CLAIM_BOUNDS.items())})\n\n{message}"


def _encoding(ls: LanguageServer) -> str:
    enc = ls.workspace.position_encoding
    return str(getattr(enc, "value", enc) or "utf-16")


def _range(lines: Lines, span: Span) -> lsp.Range:
    (l0, c0), (l1, c1) = lines.range(span)
    return lsp.Range(lsp.Position(l0, c0), lsp.Position(l1, c1))


def _path(uri: str) -> str:
    return to_fs_path(uri) or uri


class MgServer(LanguageServer):
    """The `.mg` language server: per-document analyses, debounced checks, one thread for each kind of work."""

    def __init__(self) -> None:
        super().__init__("mgc-lsp", "0.1.0")
        self.documents: dict[str, Document] = {}
        self.tasks: dict[str, asyncio.Task] = {}
        self.last_change: dict[str, float] = {}
        self.check_pool = ThreadPoolExecutor(1, thread_name_prefix="mg-check")
        self.verify_pool = ThreadPoolExecutor(1, thread_name_prefix="mg-verify")

    # -- analyses
    def current(self, uri: str) -> tuple[Analysis, Lines]:
        """The analysis of the document's current text (re-checked now if a change has not been yet)."""
        doc = self.workspace.get_text_document(uri)
        state = self.documents.setdefault(uri, Document())
        a = state.analysis
        if a is None or a.text != normalize_line_ends(doc.source):
            a = state.analyse(doc.source, _path(uri), doc.version)
            state.analysis = a
        return a, Lines.of(a.text, _encoding(self))

    def schedule(self, uri: str, delay: float) -> None:
        old = self.tasks.pop(uri, None)
        if old is not None:
            old.cancel()
        self.tasks[uri] = asyncio.ensure_future(self.refresh(uri, delay))

    async def refresh(self, uri: str, delay: float) -> None:
        try:
            await self._refresh(uri, delay)
        except asyncio.CancelledError:
            raise
        except Exception as exc:  # noqa: BLE001 - a bug must not silence the server; the editor shows the log
            self.window_log_message(lsp.LogMessageParams(lsp.MessageType.Error,
                                                         f"mgc lsp: checking {uri} failed: {exc!r}"))

    async def _refresh(self, uri: str, delay: float) -> None:
        if delay:
            await asyncio.sleep(delay)
        if uri not in self.workspace.text_documents:
            return
        doc = self.workspace.get_text_document(uri)
        text, version = doc.source, doc.version
        loop = asyncio.get_running_loop()
        state = self.documents.setdefault(uri, Document())
        a = await loop.run_in_executor(self.check_pool, state.analyse, text, _path(uri), version)
        if not self._is_current(uri, version):
            return
        state.analysis = a
        self.publish(uri, a)
        if a.domain is not None and a.domain.claims:
            await asyncio.sleep(CLAIM_DELAY_SECONDS)
            base = str(Path(a.path).parent) if not a.path.startswith("<") else None
            a.claims, a.claim_results = await loop.run_in_executor(self.verify_pool, verify_claims, a.domain, base)
            if a.claims and self._is_current(uri, version):
                self.publish(uri, a)

    def _is_current(self, uri: str, version: int | None) -> bool:
        return uri in self.workspace.text_documents and \
            self.workspace.get_text_document(uri).version == version

    def publish(self, uri: str, a: Analysis) -> None:
        lines = Lines.of(a.text, _encoding(self))
        diagnostics = [lsp.Diagnostic(range=_range(lines, d.span), message="\n".join((d.message, *d.notes)),
                                      severity=_SEVERITY[d.severity], code=d.code, source="mgc")
                       for d in a.diagnostics + a.claims]
        self.text_document_publish_diagnostics(lsp.PublishDiagnosticsParams(uri, diagnostics, a.version))

    def clear(self, uri: str) -> None:
        task = self.tasks.pop(uri, None)
        if task is not None:
            task.cancel()
        self.documents.pop(uri, None)
        self.last_change.pop(uri, None)
        self.text_document_publish_diagnostics(lsp.PublishDiagnosticsParams(uri, []))


def make_server() -> MgServer:
    """A server with every feature registered (one per process; tests start it with `mgc lsp`)."""
    server = MgServer()

    @server.feature(lsp.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: MgServer, params: lsp.DidOpenTextDocumentParams) -> None:
        ls.schedule(params.text_document.uri, 0)

    @server.feature(lsp.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(ls: MgServer, params: lsp.DidChangeTextDocumentParams) -> None:
        uri = params.text_document.uri
        now = time.monotonic()
        busy = uri in ls.tasks and not ls.tasks[uri].done()
        quiet = now - ls.last_change.get(uri, float("-inf")) > DEBOUNCE_SECONDS
        ls.last_change[uri] = now
        ls.schedule(uri, 0 if quiet and not busy else DEBOUNCE_SECONDS)

    @server.feature(lsp.TEXT_DOCUMENT_DID_SAVE)
    def did_save(ls: MgServer, params: lsp.DidSaveTextDocumentParams) -> None:
        ls.schedule(params.text_document.uri, 0)

    @server.feature(lsp.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: MgServer, params: lsp.DidCloseTextDocumentParams) -> None:
        ls.clear(params.text_document.uri)

    def locate(ls: MgServer, uri: str, pos: lsp.Position):
        a, lines = ls.current(uri)
        line, column = lines.from_position(pos.line, pos.character)
        return a, lines, line, column, a.index.at(line, column)

    @server.feature(lsp.TEXT_DOCUMENT_HOVER)
    def hover(ls: MgServer, params: lsp.HoverParams) -> lsp.Hover | None:
        a, lines, line, column, occ = locate(ls, params.text_document.uri, params.position)
        if occ is not None:
            text, span = describe.hover_text(a.index, occ, a.domain), occ.span
        else:
            found = [e for _, e in iter_lex_entries(a.index.module) if e.phrase_span.line == line
                     and e.phrase_span.column <= column < e.phrase_span.end_column]
            claims = [c for c in a.index.module.decls if isinstance(c, ClaimNode)
                      and c.span.line <= line <= c.span.end_line]
            if found:
                text, span = describe.lexicon_hover(found[0], a.domain), found[0].phrase_span
            elif claims:
                text, span = _claim_hover(a, claims[0].span), claims[0].span
            else:
                return None
        return lsp.Hover(lsp.MarkupContent(lsp.MarkupKind.Markdown, text), _range(lines, span))

    @server.feature(lsp.TEXT_DOCUMENT_DEFINITION)
    def definition(ls: MgServer, params: lsp.DefinitionParams) -> list[lsp.Location] | None:
        a, lines, _, _, occ = locate(ls, params.text_document.uri, params.position)
        if occ is None:
            return None
        return [lsp.Location(params.text_document.uri, _range(lines, o.span)) for o in a.index.definitions(occ)]

    @server.feature(lsp.TEXT_DOCUMENT_REFERENCES)
    def references(ls: MgServer, params: lsp.ReferenceParams) -> list[lsp.Location] | None:
        a, lines, _, _, occ = locate(ls, params.text_document.uri, params.position)
        if occ is None:
            return None
        keep = params.context.include_declaration
        return [lsp.Location(params.text_document.uri, _range(lines, o.span)) for o in a.index.same(occ)
                if keep or not o.definition]

    @server.feature(lsp.TEXT_DOCUMENT_PREPARE_RENAME)
    def prepare_rename(ls: MgServer, params: lsp.PrepareRenameParams):
        a, lines, line, column, occ = locate(ls, params.text_document.uri, params.position)
        if occ is None:
            raise JsonRpcInvalidParams(_not_renamable(a, line, column))
        return lsp.PrepareRenamePlaceholder(_range(lines, occ.span), occ.name)

    @server.feature(lsp.TEXT_DOCUMENT_RENAME)
    def rename(ls: MgServer, params: lsp.RenameParams) -> lsp.WorkspaceEdit | None:
        a, lines, line, column, occ = locate(ls, params.text_document.uri, params.position)
        if occ is None:
            raise JsonRpcInvalidParams(_not_renamable(a, line, column))
        new = params.new_name
        if new in _RESERVED:
            raise JsonRpcInvalidParams(f"cannot rename {occ.name!r} to {new!r}: {new!r} is a declaration keyword")
        if not _IDENT.match(new):
            raise JsonRpcInvalidParams(f"cannot rename {occ.name!r} to {new!r}: a name is a letter or '_' followed "
                                       "by letters, digits and '_'")
        if occ.kind != "variable" and new != occ.name and new in a.index.declared(occ.kind, occ.scope):
            raise JsonRpcInvalidParams(f"cannot rename {occ.name!r} to {new!r}: {new!r} is already declared "
                                       f"(a {occ.kind}); renaming would merge the two")
        edits = [lsp.TextEdit(_range(lines, o.span), new) for o in a.index.same(occ)]
        return lsp.WorkspaceEdit(changes={params.text_document.uri: edits})

    @server.feature(lsp.TEXT_DOCUMENT_CODE_ACTION,
                    lsp.CodeActionOptions(code_action_kinds=[lsp.CodeActionKind.QuickFix]))
    def code_action(ls: MgServer, params: lsp.CodeActionParams) -> list[lsp.CodeAction]:
        """Quick fixes: replace a misspelled name by each name its did-you-mean note suggests."""
        a, lines = ls.current(params.text_document.uri)
        want = params.range
        actions = []
        for d in a.diagnostics:
            names = [n for note in d.notes for n in suggestions(note)]
            if not names:
                continue
            r = _range(lines, d.span)
            if (r.end.line, r.end.character) < (want.start.line, want.start.character) or \
                    (r.start.line, r.start.character) > (want.end.line, want.end.character):
                continue
            wrong = lines.line(d.span.line)[d.span.column - 1:d.span.end_column - 1] \
                if d.span.line == d.span.end_line else ""
            published = lsp.Diagnostic(range=r, message="\n".join((d.message, *d.notes)),
                                       severity=_SEVERITY[d.severity], code=d.code, source="mgc")
            for i, name in enumerate(names):
                actions.append(lsp.CodeAction(
                    title=f"Replace '{wrong}' with '{name}'" if wrong else f"Replace with '{name}'",
                    kind=lsp.CodeActionKind.QuickFix, diagnostics=[published], is_preferred=i == 0,
                    edit=lsp.WorkspaceEdit(changes={params.text_document.uri: [lsp.TextEdit(r, name)]})))
        return actions

    @server.feature(lsp.TEXT_DOCUMENT_COMPLETION, lsp.CompletionOptions(trigger_characters=[":", "(", "<", " "]))
    def completion(ls: MgServer, params: lsp.CompletionParams) -> lsp.CompletionList:
        a, lines, line, column, _ = locate(ls, params.text_document.uri, params.position)
        offset = lines.offset(line, column)
        items = [lsp.CompletionItem(c.label, kind=_COMPLETION_KIND.get(c.kind), detail=c.detail or c.kind)
                 for c in complete(a.text, offset, a.index)]
        return lsp.CompletionList(is_incomplete=False, items=items)

    @server.feature(lsp.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    def symbols(ls: MgServer, params: lsp.DocumentSymbolParams) -> list[lsp.DocumentSymbol]:
        a, lines = ls.current(params.text_document.uri)

        def convert(s: describe.Symbol) -> lsp.DocumentSymbol:
            whole = describe._cover(s.span, [s.selection])
            return lsp.DocumentSymbol(s.name, lsp.SymbolKind[s.kind], _range(lines, whole),
                                      _range(lines, s.selection), children=[convert(c) for c in s.children])
        return [convert(s) for s in describe.document_symbols(a.index)]

    @server.feature(lsp.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL,
                    lsp.SemanticTokensLegend(token_types=list(describe.TOKEN_TYPES), token_modifiers=[]))
    def semantic_tokens(ls: MgServer, params: lsp.SemanticTokensParams) -> lsp.SemanticTokens:
        a, lines = ls.current(params.text_document.uri)
        data: list[int] = []
        last_line = last_char = 0
        for line, column, length, kind in describe.semantic_tokens(a.index, a.text):
            l0, c0 = lines.position(line, column)
            _, c1 = lines.position(line, column + length)
            data += [l0 - last_line, c0 - (last_char if l0 == last_line else 0), c1 - c0, kind, 0]
            last_line, last_char = l0, c0
        return lsp.SemanticTokens(data=data)

    @server.feature(lsp.TEXT_DOCUMENT_FOLDING_RANGE)
    def folding(ls: MgServer, params: lsp.FoldingRangeParams) -> list[lsp.FoldingRange]:
        a, _ = ls.current(params.text_document.uri)
        kinds = {"region": lsp.FoldingRangeKind.Region, "comment": lsp.FoldingRangeKind.Comment}
        return [lsp.FoldingRange(start - 1, end - 1, kind=kinds[k])
                for start, end, k in describe.folding_ranges(a.index, a.text)]

    @server.feature(lsp.TEXT_DOCUMENT_FORMATTING)
    def formatting(ls: MgServer, params: lsp.DocumentFormattingParams) -> list[lsp.TextEdit] | None:
        from dsl.frontend import format_source
        a, lines = ls.current(params.text_document.uri)
        try:
            new = format_source(a.text, a.path)
        except MgError as exc:
            first = exc.diagnostics[0]
            ls.window_show_message(lsp.ShowMessageParams(
                lsp.MessageType.Warning, f"not formatted: the file does not parse ({first})"))
            return None
        if new == a.text:
            return []
        end = lsp.Position(len(lines.lines) - 1, len(lines.lines[-1].encode("utf-16-le")) // 2
                           if lines.encoding == "utf-16" else len(lines.lines[-1].encode())
                           if lines.encoding == "utf-8" else len(lines.lines[-1]))
        return [lsp.TextEdit(lsp.Range(lsp.Position(0, 0), end), new)]

    return server


class _OneLineFormatter(logging.Formatter):
    """A log record in one line, ``mgc lsp: message (ExceptionType: text)``: no traceback (unless
    ``MGC_TRACEBACK`` is set), as everywhere else in mgc."""

    def format(self, record: logging.LogRecord) -> str:
        text = f"mgc lsp: {record.getMessage()}"
        if record.exc_info and record.exc_info[1] is not None:
            if os.environ.get("MGC_TRACEBACK"):
                return text + "\n" + self.formatException(record.exc_info)
            exc = record.exc_info[1]
            text += f" ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})"
        return text


def _log_to_stderr() -> None:
    """pygls logs a message it cannot handle (a body that is not JSON) with its traceback through Python's
    last-resort handler; the client is told in a window message already, so stderr (the editor's log) gets
    one line per problem."""
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_OneLineFormatter())
    handler.setLevel(logging.WARNING)
    log = logging.getLogger("pygls")
    log.addHandler(handler)
    log.propagate = False


def serve() -> None:
    """Run the language server over stdio until the client exits it; MgError (E015) when the client sent a
    message over the bounds of `mgc.lsp.stream` (the session ends there)."""
    _log_to_stderr()
    stdin = BoundedInput(sys.stdin.buffer)
    make_server().start_io(stdin)
    if stdin.refused is not None:
        raise MgError(stdin.refused)
