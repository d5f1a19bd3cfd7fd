"""The pygls wiring: LSP requests in, :mod:`semplan.lsp.analysis` answers out.

Open and change (once typing pauses) compile the buffer and publish its
diagnostics; save re-checks every open buffer against the files on disk and
runs the solver (in a child process, so typing stays responsive; an edit stops
it) and adds the rules of the unrealizable core. Initialization options may set
``{"semantics": "robotics"}`` for the realizability check.
"""

from __future__ import annotations

import asyncio
import logging
from dataclasses import dataclass, field

from lsprotocol import types
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path
from pygls.workspace import ServerTextPosition, ServerTextRange, TextDocument

from semplan import __version__
from semplan.errors import Diagnostic, SourceSpan
from semplan.logic.gr1 import GR1Spec
from semplan.lsp import analysis
from semplan.lsp.background import RealizabilityChecks

logger = logging.getLogger(__name__)

#: seconds without an edit before a changed buffer is analysed
CHANGE_PAUSE = 0.2

_SEVERITY = {
    "error": types.DiagnosticSeverity.Error,
    "warning": types.DiagnosticSeverity.Warning,
    "note": types.DiagnosticSeverity.Information,
}
_COMPLETION_KIND = {
    "keyword": types.CompletionItemKind.Keyword,
    "region": types.CompletionItemKind.Module,
    "door": types.CompletionItemKind.Field,
    "container": types.CompletionItemKind.Class,
    "object": types.CompletionItemKind.Value,
    "sensor": types.CompletionItemKind.Variable,
    "memory": types.CompletionItemKind.Variable,
    "variable": types.CompletionItemKind.Variable,
    "open-state": types.CompletionItemKind.Variable,
    "value": types.CompletionItemKind.EnumMember,
    "action": types.CompletionItemKind.Function,
}


@dataclass
class DocumentState:
    """What the last analysis of one open buffer found."""

    #: the buffer version analysed
    version: int | None = None
    table: analysis.SymbolTable = field(default_factory=analysis.SymbolTable)
    spec: GR1Spec | None = None
    diagnostics: list[Diagnostic] = field(default_factory=list)


class SemplanLanguageServer(LanguageServer):
    def __init__(self) -> None:
        super().__init__("semplan", __version__, text_document_sync_kind=types.TextDocumentSyncKind.Full)
        self.floorplans = analysis.FloorplanCache()
        self.documents: dict[str, DocumentState] = {}
        self.semantics = "default"
        self.checks = RealizabilityChecks()
        #: uri -> the analysis waiting for typing to pause
        self.pending: dict[str, asyncio.Task] = {}

    @property
    def feature_names(self) -> list[str]:
        return list(self.protocol.fm.features)

    def filename(self, doc: TextDocument) -> str:
        return doc.path or to_fs_path(doc.uri) or f"<{doc.uri}>"

    def analyse(self, doc: TextDocument) -> DocumentState:
        filename = self.filename(doc)
        table = analysis.symbol_table(doc.source, filename, self.floorplans)
        spec, found = analysis.compile_buffer(doc.source, filename, table)
        diagnostics = [analysis.place_in_buffer(d, filename, table) for d in found]
        state = DocumentState(doc.version, table, spec, diagnostics)
        self.documents[doc.uri] = state
        return state

    def current(self, doc: TextDocument) -> DocumentState:
        """The analysis of the buffer as it is now (a request may come before the pause after typing)."""
        state = self.documents.get(doc.uri)
        if state is None or state.version != doc.version:
            state = self.analyse(doc)
        return state

    def refresh(self, uri: str, reread: bool = False) -> DocumentState:
        """Publish the buffer's diagnostics; ``reread`` analyses again though the buffer is unchanged
        (a file it includes may have changed on disk)."""
        doc = self.workspace.get_text_document(uri)
        state = self.analyse(doc) if reread else self.current(doc)
        self.publish(doc, state.diagnostics)
        return state

    def cancel_pending(self, uri: str) -> None:
        task = self.pending.pop(uri, None)
        if task is not None:
            task.cancel()

    def refresh_after_pause(self, uri: str) -> None:
        """Analyse once typing pauses for CHANGE_PAUSE seconds, not on every keystroke."""
        self.cancel_pending(uri)

        async def later() -> None:
            await asyncio.sleep(CHANGE_PAUSE)
            del self.pending[uri]
            self.refresh(uri)

        self.pending[uri] = asyncio.get_running_loop().create_task(later())

    def publish(self, doc: TextDocument, diagnostics: list[Diagnostic]) -> None:
        self.text_document_publish_diagnostics(
            types.PublishDiagnosticsParams(
                uri=doc.uri, version=doc.version, diagnostics=[to_lsp_diagnostic(doc, d) for d in diagnostics]
            )
        )


def _line_length(doc: TextDocument, line: int) -> int:
    lines = doc.lines
    return len(lines[line].rstrip("\r\n")) if 0 <= line < len(lines) else 0


def span_to_range(doc: TextDocument, span: SourceSpan) -> types.Range:
    """A span (from 1, code points) as an LSP range in the client's units; no end means the rest of the word."""
    line = max(span.line - 1, 0)
    start = max(span.col - 1, 0)
    if span.end_line is not None and span.end_col is not None:
        end_line, end = span.end_line - 1, span.end_col - 1
    else:
        text = doc.lines[line] if line < len(doc.lines) else ""
        found = analysis.word_at(text, span.col)
        end_line = line
        end = found[1] - 1 + len(found[0]) if found and found[1] == span.col else _line_length(doc, line)
        end = max(end, start)
    server_range = ServerTextRange(ServerTextPosition(line, start), ServerTextPosition(end_line, end))
    return doc.range_to_client_units(server_range)


def to_lsp_diagnostic(doc: TextDocument, d: Diagnostic) -> types.Diagnostic:
    span = d.span or SourceSpan(doc.path or doc.uri, 1, 1)
    message = d.message + (f"\nhint: {d.hint}" if d.hint else "")
    return types.Diagnostic(
        range=span_to_range(doc, span), message=message, severity=_SEVERITY.get(d.severity), source="semplan"
    )


def _cursor(doc: TextDocument, position: types.Position) -> tuple[str, int, int]:
    """The line's text, line number and column (both from 1, code points) of a client position."""
    server = doc.position_from_client_units(position)
    text = doc.lines[server.line].rstrip("\r\n") if server.line < len(doc.lines) else ""
    return text, server.line + 1, server.character + 1


def _location(span: SourceSpan) -> types.Location:
    line, col = max(span.line - 1, 0), max(span.col - 1, 0)
    end_line = span.end_line - 1 if span.end_line else line
    end_col = span.end_col - 1 if span.end_col else col
    return types.Location(
        uri=from_fs_path(span.file) or span.file,
        range=types.Range(types.Position(line, col), types.Position(end_line, end_col)),
    )


def build_server() -> SemplanLanguageServer:
    server = SemplanLanguageServer()

    @server.feature(types.INITIALIZE)
    def initialize(ls: SemplanLanguageServer, params: types.InitializeParams) -> None:
        options = params.initialization_options or {}
        if isinstance(options, dict) and options.get("semantics") in ("default", "robotics"):
            ls.semantics = options["semantics"]

    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: SemplanLanguageServer, params: types.DidOpenTextDocumentParams) -> None:
        ls.refresh(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    async def did_change(ls: SemplanLanguageServer, params: types.DidChangeTextDocumentParams) -> None:
        ls.checks.stop(params.text_document.uri)  # its verdict would be about text that is gone
        ls.refresh_after_pause(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: SemplanLanguageServer, params: types.DidCloseTextDocumentParams) -> None:
        ls.cancel_pending(params.text_document.uri)
        ls.checks.stop(params.text_document.uri)
        ls.documents.pop(params.text_document.uri, None)
        ls.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=params.text_document.uri, diagnostics=[]))

    @server.feature(types.TEXT_DOCUMENT_DID_SAVE, types.SaveOptions(include_text=False))
    async def did_save(ls: SemplanLanguageServer, params: types.DidSaveTextDocumentParams) -> None:
        doc = ls.workspace.get_text_document(params.text_document.uri)
        ls.cancel_pending(doc.uri)
        state = ls.refresh(doc.uri, reread=True)
        for uri in [u for u in ls.documents if u != doc.uri]:
            ls.refresh(uri, reread=True)  # the saved file may be included by (or be the map of) this buffer
        if state.spec is None:
            return
        filename = ls.filename(doc)
        try:
            verdict = await ls.checks.run(doc.uri, state.spec, filename, ls.semantics)
        except RuntimeError:  # a solver failure must not take the editor's server down
            logger.exception("realizability check failed")
            return
        if verdict is not None and ls.documents.get(doc.uri) is state:  # the buffer did not change meanwhile
            placed = [analysis.place_in_buffer(d, filename, state.table) for d in verdict]
            ls.publish(doc, state.diagnostics + placed)

    @server.feature(types.SHUTDOWN)
    def shutdown(ls: SemplanLanguageServer, params: None) -> None:
        ls.checks.stop_all()

    @server.feature(types.TEXT_DOCUMENT_COMPLETION)
    def completion(ls: SemplanLanguageServer, params: types.CompletionParams) -> types.CompletionList:
        doc = ls.workspace.get_text_document(params.text_document.uri)
        state = ls.current(doc)
        text, _line, col = _cursor(doc, params.position)
        items = [
            types.CompletionItem(
                label=s.name,
                kind=_COMPLETION_KIND.get(s.kind),
                detail=f"{s.kind}" + (f" — {s.detail}" if s.detail else ""),
            )
            for s in analysis.completions(state.table, text, col)
        ]
        return types.CompletionList(is_incomplete=False, items=items)

    @server.feature(types.TEXT_DOCUMENT_HOVER)
    def hover(ls: SemplanLanguageServer, params: types.HoverParams) -> types.Hover | None:
        doc = ls.workspace.get_text_document(params.text_document.uri)
        state = ls.current(doc)
        text, line, col = _cursor(doc, params.position)
        markdown = analysis.hover_text(state.spec, state.table, ls.filename(doc), text, line, col)
        if markdown is None:
            return None
        return types.Hover(contents=types.MarkupContent(kind=types.MarkupKind.Markdown, value=markdown))

    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    def definition(ls: SemplanLanguageServer, params: types.DefinitionParams) -> types.Location | None:
        doc = ls.workspace.get_text_document(params.text_document.uri)
        state = ls.current(doc)
        text, line, col = _cursor(doc, params.position)
        span = analysis.definition(state.table, text, line, col)
        return _location(span) if span else None

    @server.feature(types.TEXT_DOCUMENT_FORMATTING)
    def formatting(ls: SemplanLanguageServer, params: types.DocumentFormattingParams) -> list[types.TextEdit] | None:
        from semplan.errors import SemplanError
        from semplan.spec.format import format_text

        doc = ls.workspace.get_text_document(params.text_document.uri)
        try:
            formatted = format_text(doc.source, ls.filename(doc))
        except SemplanError:
            return None  # the diagnostics already show the syntax error
        if formatted == doc.source:
            return []
        # from the start to past the last line: character 0 is the same in every position encoding
        whole = types.Range(types.Position(0, 0), types.Position(len(doc.lines), 0))
        return [types.TextEdit(range=whole, new_text=formatted)]

    return server
