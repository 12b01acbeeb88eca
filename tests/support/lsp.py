"""``ucc lsp`` in a subprocess, driven by pygls's own ``LanguageClient`` over its stdio
pipe: an event loop in a thread runs the client, and :class:`Session` offers the few
requests the tests make as plain calls (each waits for its answer)."""
from __future__ import annotations

import asyncio
import sys
import threading
from pathlib import Path

from lsprotocol import types as T
from pygls.lsp.client import LanguageClient
from pygls.uris import from_fs_path

TIMEOUT = 60         # seconds for an answer (the server compiles on 2 busy cores)


class Session:
    def __init__(self, *args: str, cwd: str | None = None):
        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, daemon=True)
        self.thread.start()
        self.published: dict[str, T.PublishDiagnosticsParams] = {}
        self.changed = threading.Condition()
        self.client = self.run(self._start(args, cwd))

    async def _start(self, args, cwd) -> LanguageClient:
        client = LanguageClient("ucc-tests", "1")

        @client.feature(T.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        def published(params: T.PublishDiagnosticsParams) -> None:
            with self.changed:
                self.published[params.uri] = params
                self.changed.notify_all()

        await client.start_io(sys.executable, "-m", "ucc", "lsp", *args, cwd=cwd)
        await client.initialize_async(T.InitializeParams(capabilities=T.ClientCapabilities()))
        client.initialized(T.InitializedParams())
        return client

    def run(self, coroutine):
        return asyncio.run_coroutine_threadsafe(coroutine, self.loop).result(TIMEOUT)

    def notify(self, method, params) -> None:
        self.loop.call_soon_threadsafe(method, params)

    def diagnostics(self, uri: str, version: int) -> list[T.Diagnostic]:
        """The diagnostics the server publishes for version ``version`` of ``uri``."""
        with self.changed:
            ok = self.changed.wait_for(lambda: uri in self.published and
                                       self.published[uri].version == version, TIMEOUT)
            assert ok, f"no diagnostics for {uri} version {version}"
            return self.published[uri].diagnostics

    def open(self, path: Path, text: str) -> str:
        uri = from_fs_path(str(path))
        self.notify(self.client.text_document_did_open, T.DidOpenTextDocumentParams(
            T.TextDocumentItem(uri=uri, language_id="uc", version=1, text=text)))
        return uri

    def change(self, uri: str, version: int, text: str) -> None:
        self.notify(self.client.text_document_did_change, T.DidChangeTextDocumentParams(
            T.VersionedTextDocumentIdentifier(uri=uri, version=version),
            [T.TextDocumentContentChangeWholeDocument(text=text)]))

    def hover(self, uri: str, line: int, character: int) -> T.Hover | None:
        return self.run(self.client.text_document_hover_async(T.HoverParams(
            T.TextDocumentIdentifier(uri), T.Position(line, character))))

    def definition(self, uri: str, line: int, character: int):
        return self.run(self.client.text_document_definition_async(T.DefinitionParams(
            T.TextDocumentIdentifier(uri), T.Position(line, character))))

    def formatting(self, uri: str):
        return self.run(self.client.text_document_formatting_async(
            T.DocumentFormattingParams(T.TextDocumentIdentifier(uri),
                                       T.FormattingOptions(tab_size=4,
                                                           insert_spaces=True))))

    def close(self) -> None:
        try:
            self.run(self.client.shutdown_async(None))
            self.client.exit(None)
            self.run(self.client.stop())
        finally:
            self.loop.call_soon_threadsafe(self.loop.stop)
            self.thread.join(TIMEOUT)
