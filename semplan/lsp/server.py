"""The pygls wiring: LSP requests in, :mod:`semplan.lsp.analysis` answers out.

Open and change (once typing pauses) compile the buffer and publish its
diagnostics; save re-checks every open buffer against the files on disk and
runs the solver (in a child process, so typing stays responsive; an edit stops
it) and adds the rules of the unrealizable core. Initialization options may set
``{"semantics": "robotics"}`` for the realizability check.

Analyses run on a worker thread, never on the event loop. Hover, completion
and definitions about a small buffer wait (at most REQUEST_PATIENCE) for the
analysis of its current text; about a large one they answer at once from the
last finished analysis. Buffers over
MAX_ANALYSED_BYTES get one diagnostic saying so instead of an analysis.
"""

from __future__ import annotations

import asyncio
import logging
import os
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from urllib.parse import unquote

from lsprotocol import types
from pygls.exceptions import JsonRpcInvalidParams
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path
from pygls.workspace import ServerTextPosition, ServerTextRange, TextDocument

from semplan import __version__
from semplan.errors import Diagnostic, SourceSpan
from semplan.logic.gr1 import GR1Spec
from semplan.lsp import analysis
from semplan.lsp.background import RealizabilityChecks
from semplan.lsp.transport import OVERSIZED, CappedStdin, ClientStdout, UnreadableDocument, readable_file

logger = logging.getLogger(__name__)

#: seconds without an edit before a changed buffer is analysed
CHANGE_PAUSE = 0.2
#: a request about a buffer up to this size (characters; about 500 lines) waits for the analysis of
#: its current text, which takes milliseconds; about a larger one it answers from the last analysis
WAIT_FOR_SMALL_BUFFERS = 20_000
#: seconds even such a request waits at most (the worker may be busy with another, large buffer)
REQUEST_PATIENCE = 1.0
#: buffers larger than this (bytes of UTF-8) are not analysed; 10,000 lines are about 110 KB
MAX_ANALYSED_BYTES = 2 * 1024 * 1024

_SEVERITY = {
    "error": types.DiagnosticSeverity.Error,
    "warning": types.DiagnosticSeverity.Warning,
    "note": types.DiagnosticSeverity.Information,
}
_COMPLETION_KIND = {
    "keyword": types.CompletionItemKind.Keyword,
    "region": types.CompletionItemKind.Module,
    "group": types.CompletionItemKind.Module,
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
        #: one worker, so the floorplan cache and the parser see one analysis at a time
        self.analysis_pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="semplan-analysis")
        #: (uri, version, reread) -> the analysis of that text, running or done
        self.analyses: dict[tuple[str, int | None, bool], asyncio.Future] = {}
        #: the process's exit code: 1 only after an exit notification without a shutdown request first,
        #: as the protocol says; the end of stdin or a client gone is a normal end
        self.exit_code = 0
        self.shut_down = False

    def serve_stdio(self) -> None:
        """Serve on stdin/stdout until stdin closes or the client says exit; then stop everything at once."""
        for name in ("pygls.protocol.json_rpc", "asyncio"):
            logging.getLogger(name).addFilter(_without_expected_ends)
        try:
            self.start_io(
                stdin=CappedStdin(sys.stdin.buffer, on_close=self.checks.stop_all),
                stdout=ClientStdout(sys.stdout.buffer, on_lost=self.checks.stop_all),
            )
        finally:
            self.checks.stop_all()
            sys.stderr.flush()  # stdout is flushed after every message (and closed at exit)
            # a running analysis thread would keep the interpreter alive until it ends; nobody waits for it
            os._exit(self.exit_code)

    def document(self, uri: str) -> TextDocument:
        """The open buffer of ``uri``; an unopened one only when it is a regular file in the workspace
        (anything else is a JSON-RPC error, not a read of a device, a FIFO or a file elsewhere)."""
        opened = self.workspace.text_documents.get(unquote(uri))
        if opened is not None:
            return opened
        path = to_fs_path(uri)
        if path is None:
            raise JsonRpcInvalidParams(f"{uri} is not open and is not a file: URI")
        roots = [self.workspace.root_path] if self.workspace.root_path else []
        roots += [p for p in (to_fs_path(f.uri) for f in self.workspace.folders.values()) if p]
        try:
            text = readable_file(path, roots)
        except UnreadableDocument as exc:
            raise JsonRpcInvalidParams(str(exc)) from None
        return TextDocument(uri, source=text)

    @property
    def feature_names(self) -> list[str]:
        return list(self.protocol.fm.features)

    def filename(self, doc: TextDocument) -> str:
        return doc.path or to_fs_path(doc.uri) or f"<{doc.uri}>"

    def analyse(self, text: str, filename: str, version: int | None) -> DocumentState:
        """The analysis of one buffer's text (on the worker thread: it reads includes and maps from disk)."""
        size = len(text.encode("utf-8", errors="surrogatepass"))
        if size > MAX_ANALYSED_BYTES:
            message = (
                f"this buffer is {size / 1e6:.1f} MB; the language server analyses buffers up to "
                f"{MAX_ANALYSED_BYTES / 1e6:.1f} MB"
            )
            return DocumentState(version, diagnostics=[
                Diagnostic(message, SourceSpan(filename, 1, 1), "warning", hint="check it with `semplan check syntax`")
            ])
        table = analysis.symbol_table(text, filename, self.floorplans)
        spec, found = analysis.compile_buffer(text, filename, table)
        diagnostics = [analysis.place_in_buffer(d, filename, table) for d in found]
        return DocumentState(version, table, spec, diagnostics)

    def analysis_of(self, doc: TextDocument, reread: bool = False) -> asyncio.Future:
        """The analysis of the buffer's text as it is now, started unless it already runs; ``reread``
        starts a new one though the text is the same (a file it includes may have changed on disk)."""
        key = (doc.uri, doc.version, reread)
        if reread or key not in self.analyses:
            for old in [k for k in self.analyses if k[0] == doc.uri]:
                del self.analyses[old]  # earlier versions; their futures still finish
            loop = asyncio.get_running_loop()
            future = loop.run_in_executor(self.analysis_pool, self.analyse, doc.source, self.filename(doc), doc.version)
            self.analyses[key] = future

            def keep(done: asyncio.Future, uri: str = doc.uri) -> None:
                if done.cancelled() or done.exception() is not None:
                    return
                state = done.result()
                known = self.documents.get(uri)
                if known is None or known.version is None or (state.version or 0) >= known.version:
                    self.documents[uri] = state

            future.add_done_callback(keep)
        return self.analyses[key]

    async def latest(self, doc: TextDocument) -> DocumentState:
        """The analysis of the buffer as it is now when it is small (and done within REQUEST_PATIENCE),
        else the last finished one."""
        state = self.documents.get(doc.uri)
        if state is not None and state.version == doc.version:
            return state
        # started now, not after the pause; a refresh waiting for the pause stays, to publish this
        # analysis (editors such as eglot send a hover after every edit)
        current = self.analysis_of(doc)
        if len(doc.source) > WAIT_FOR_SMALL_BUFFERS:
            return state or DocumentState()
        try:
            return await asyncio.wait_for(asyncio.shield(current), REQUEST_PATIENCE)
        except Exception:  # too slow (TimeoutError), or the analysis failed: the last one will do
            return state or DocumentState()

    async def refresh(self, uri: str, reread: bool = False) -> DocumentState | None:
        """Analyse the buffer and publish its diagnostics, unless the buffer changed meanwhile."""
        doc = self.workspace.get_text_document(uri)
        try:
            state = await self.analysis_of(doc, reread)
        except Exception:  # an analysis bug must not take the editor's server down
            logger.exception("analysis of %s failed", uri)
            return None
        current = self.workspace.text_documents.get(unquote(uri))
        if current is None or current.version != state.version:
            return None  # closed, or edited: the newer text gets its own analysis
        self.publish(current, state.diagnostics)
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
            await self.refresh(uri)

        self.pending[uri] = asyncio.get_running_loop().create_task(later())

    def publish(self, doc: TextDocument, diagnostics: list[Diagnostic]) -> None:
        self.text_document_publish_diagnostics(
            types.PublishDiagnosticsParams(
                uri=doc.uri, version=doc.version, diagnostics=[to_lsp_diagnostic(doc, d) for d in diagnostics]
            )
        )


def _without_expected_ends(record: logging.LogRecord) -> bool:
    """Drop the tracebacks pygls and asyncio would print for a request refused on purpose
    (JsonRpcInvalidParams: a URI the server may not read, a buffer too large to format; the client
    has the reason in the error answer) and for handlers cut short when stdin ends (CancelledError)."""
    return not (record.exc_info and isinstance(record.exc_info[1], (JsonRpcInvalidParams, asyncio.CancelledError)))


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

    @server.feature(OVERSIZED)
    def oversized(ls: SemplanLanguageServer, params) -> None:
        # the dropped message's id is unknown, so the error has a null id, as JSON-RPC says
        size, limit = getattr(params, "bytes", "?"), getattr(params, "limit", "?")
        error = types.ResponseError(code=-32600, message=f"message of {size} bytes skipped: the limit is {limit} bytes")
        ls.protocol._send_data(types.ResponseErrorMessage(id=None, error=error))

    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    async def did_open(ls: SemplanLanguageServer, params: types.DidOpenTextDocumentParams) -> None:
        await ls.refresh(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    async def did_change(ls: SemplanLanguageServer, params: types.DidChangeTextDocumentParams) -> None:
        ls.checks.stop(params.text_document.uri)  # its verdict would be about text that is gone
        ls.refresh_after_pause(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: SemplanLanguageServer, params: types.DidCloseTextDocumentParams) -> None:
        ls.cancel_pending(params.text_document.uri)
        ls.checks.stop(params.text_document.uri)
        ls.documents.pop(params.text_document.uri, None)
        for key in [k for k in ls.analyses if k[0] == params.text_document.uri]:
            del ls.analyses[key]
        ls.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=params.text_document.uri, diagnostics=[]))

    @server.feature(types.TEXT_DOCUMENT_DID_SAVE, types.SaveOptions(include_text=False))
    async def did_save(ls: SemplanLanguageServer, params: types.DidSaveTextDocumentParams) -> None:
        doc = ls.document(params.text_document.uri)
        ls.cancel_pending(doc.uri)
        state = await ls.refresh(doc.uri, reread=True)
        for uri in [u for u in ls.documents if u != doc.uri]:
            await ls.refresh(uri, reread=True)  # the saved file may be included by (or be the map of) this buffer
        if state is None or state.spec is None:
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
        ls.shut_down = True
        ls.checks.stop_all()

    @server.feature(types.EXIT)
    def exit_(ls: SemplanLanguageServer, params: None) -> None:
        ls.exit_code = 0 if ls.shut_down else 1

    @server.feature(types.TEXT_DOCUMENT_COMPLETION)
    async def completion(ls: SemplanLanguageServer, params: types.CompletionParams) -> types.CompletionList:
        doc = ls.document(params.text_document.uri)
        state = await ls.latest(doc)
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
    async def hover(ls: SemplanLanguageServer, params: types.HoverParams) -> types.Hover | None:
        doc = ls.document(params.text_document.uri)
        state = await ls.latest(doc)
        text, line, col = _cursor(doc, params.position)
        spec = state.spec if state.version == doc.version else None  # an older text's clauses sit on other lines
        markdown = analysis.hover_text(spec, state.table, ls.filename(doc), text, line, col)
        if markdown is None:
            return None
        return types.Hover(contents=types.MarkupContent(kind=types.MarkupKind.Markdown, value=markdown))

    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    async def definition(ls: SemplanLanguageServer, params: types.DefinitionParams) -> types.Location | None:
        doc = ls.document(params.text_document.uri)
        state = await ls.latest(doc)
        text, line, col = _cursor(doc, params.position)
        span = analysis.definition(state.table, text, line, col)
        return _location(span) if span else None

    @server.feature(types.TEXT_DOCUMENT_FORMATTING)
    async def formatting(ls: SemplanLanguageServer, params: types.DocumentFormattingParams) -> list[types.TextEdit] | None:
        from semplan.errors import SemplanError
        from semplan.spec.format import format_text

        doc = ls.document(params.text_document.uri)
        if len(doc.source) > MAX_ANALYSED_BYTES:
            raise JsonRpcInvalidParams(f"{doc.uri} is over the {MAX_ANALYSED_BYTES}-byte limit for formatting")
        loop = asyncio.get_running_loop()
        try:
            formatted = await loop.run_in_executor(ls.analysis_pool, format_text, doc.source, ls.filename(doc))
        except SemplanError:
            return None  # the diagnostics already show the syntax error
        if formatted == doc.source:
            return []
        # from the start to past the last line: character 0 is the same in every position encoding
        whole = types.Range(types.Position(0, 0), types.Position(len(doc.lines), 0))
        return [types.TextEdit(range=whole, new_text=formatted)]

    return server
