"""``ucc lsp``: the language server of ``.uc`` on pygls (docs/editors.md).

* diagnostics when a document is opened, changed or saved: the compiler's errors, else
  the linter's warnings (what ``ucc lint`` prints), with their codes;
* hover: an instruction's doc from the ISA table, a builtin's (and the instruction it
  lowers to), the declaration of a name;
* go to definition: labels, consts, lets, inline fns and their parameters, states,
  params and ports, through includes;
* formatting: ``ucc fmt``'s layout (nothing while the document does not parse).

The work is :mod:`ucc.editor.symbols`, :mod:`ucc.editor.fmt` and :func:`ucc.lint.lint_source`;
this module translates to and from LSP (positions in the client's units).
"""
from __future__ import annotations

import os

from lsprotocol import types as T
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path
from pygls.workspace import TextDocument

from ..diag import Diagnostic, DiagnosticError, Span
from ..lint import lint_source
from ..profile import Profile
from ..syntax.parser import parse
from .fmt import format_source
from .symbols import Index, hover

SOURCE = "ucc"


def _range(doc: TextDocument, span: Span) -> T.Range:
    """An LSP range of a span of ``doc`` (1-based, exclusive end, characters)."""
    end_line, end_col = (span.end_line, span.end_col) if span.end_line and span.end_col \
        else (span.line, span.col + 1)
    chars = T.Range(T.Position(span.line - 1, span.col - 1),
                    T.Position(end_line - 1, max(end_col - 1, 0)))
    return doc.position_codec.range_to_client_units(doc.lines, chars)


def _where(doc: TextDocument, position: T.Position) -> tuple[int, int]:
    """(line, column), 1-based in characters, of an LSP position in ``doc``."""
    p = doc.position_codec.position_from_client_units(doc.lines, position)
    return p.line + 1, p.character + 1


def lsp_diagnostic(doc: TextDocument, d: Diagnostic) -> T.Diagnostic:
    """A diagnostic in ``doc``; one about another file (an include) or about no place
    sits on the document's first line and names its place."""
    message = "\n".join([d.message, *d.notes])
    if d.span is not None and os.path.abspath(d.span.file) == os.path.abspath(doc.path):
        where = _range(doc, d.span)
    else:
        where = T.Range(T.Position(0, 0), T.Position(0, 0))
        if d.span is not None:
            message = f"{d.span}: {message}"
    severity = T.DiagnosticSeverity.Error if d.severity == "error" else \
        T.DiagnosticSeverity.Warning
    return T.Diagnostic(where, message, severity=severity, code=d.code, source=SOURCE)


def _index(doc: TextDocument, include_dirs) -> Index | None:
    try:
        return Index(parse(doc.source, doc.path), include_dirs)
    except DiagnosticError:
        return None


def server(profile: Profile, include_dirs=(), version: str = "") -> LanguageServer:
    """A language server for ``profile`` and the include folders ``include_dirs``
    (``version``: what it tells the client it is)."""
    ls = LanguageServer("ucc", version)

    def publish(uri: str) -> None:
        doc = ls.workspace.get_text_document(uri)
        diags = lint_source(doc.path, profile, doc.source, include_dirs)
        ls.text_document_publish_diagnostics(T.PublishDiagnosticsParams(
            uri=uri, version=doc.version, diagnostics=[lsp_diagnostic(doc, d)
                                                       for d in diags]))

    @ls.feature(T.TEXT_DOCUMENT_DID_OPEN)
    def did_open(params: T.DidOpenTextDocumentParams) -> None:
        publish(params.text_document.uri)

    @ls.feature(T.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(params: T.DidChangeTextDocumentParams) -> None:
        publish(params.text_document.uri)

    @ls.feature(T.TEXT_DOCUMENT_DID_SAVE)
    def did_save(params: T.DidSaveTextDocumentParams) -> None:
        publish(params.text_document.uri)

    @ls.feature(T.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(params: T.DidCloseTextDocumentParams) -> None:
        ls.text_document_publish_diagnostics(T.PublishDiagnosticsParams(
            uri=params.text_document.uri, diagnostics=[]))

    @ls.feature(T.TEXT_DOCUMENT_HOVER)
    def on_hover(params: T.HoverParams) -> T.Hover | None:
        doc = ls.workspace.get_text_document(params.text_document.uri)
        line, col = _where(doc, params.position)
        found = hover(doc.source, doc.path, line, col, _index(doc, include_dirs))
        if found is None:
            return None
        text, span = found
        return T.Hover(T.MarkupContent(T.MarkupKind.Markdown, text), _range(doc, span))

    @ls.feature(T.TEXT_DOCUMENT_DEFINITION)
    def on_definition(params: T.DefinitionParams) -> T.Location | None:
        doc = ls.workspace.get_text_document(params.text_document.uri)
        index = _index(doc, include_dirs)
        if index is None:
            return None
        found = index.definition(*_where(doc, params.position))
        if found is None:
            return None
        if os.path.abspath(found.span.file) == os.path.abspath(doc.path):
            return T.Location(doc.uri, _range(doc, found.span))
        target = ls.workspace.get_text_document(from_fs_path(
            os.path.abspath(found.span.file)))
        return T.Location(target.uri, _range(target, found.span))

    @ls.feature(T.TEXT_DOCUMENT_FORMATTING)
    def on_formatting(params: T.DocumentFormattingParams) -> list[T.TextEdit] | None:
        doc = ls.workspace.get_text_document(params.text_document.uri)
        try:
            formatted = format_source(doc.source, doc.path)
        except DiagnosticError:
            return None
        if formatted == doc.source:
            return []
        everything = T.Range(T.Position(0, 0), T.Position(len(doc.lines), 0))
        return [T.TextEdit(everything, formatted)]

    return ls
