"""What the language server knows of a ``.uc`` document, without any LSP machinery: the
word at a position, where a name is declared (labels, consts, lets, inline fns and
their parameters, states, params, ports; through includes), and the hover text of a
word (an instruction's doc from the ISA table, a builtin's, a declaration's line).

Positions are 1-based lines and columns in characters, as :class:`ucc.diag.Span`.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass

from lark.exceptions import LarkError

from ..diag import DiagnosticError, Span
from ..library import find_include, search_path
from ..syntax import ast as A
from ..syntax.parser import lex, parse
from .vocabulary import BUILTIN_FUNCTIONS, PATTERNS, builtin_doc, instruction_doc

_NAME = re.compile(PATTERNS["NAME"])
_WORD_TOKENS = ("NAME", "END")     # tokens a hover or a definition can be about


@dataclass(frozen=True)
class Word:
    text: str
    span: Span
    called: bool                   # directly followed by '(' (a call)


@dataclass(frozen=True)
class Definition:
    name: str
    kind: str                      # label, const, let, fn, fn parameter, state, param, in, out
    span: Span                     # the name where it is declared


def word_at(text: str, path: str, line: int, col: int) -> Word | None:
    """The name or keyword at (line, col), or None (a comment, a number, a space...).
    A text that does not lex is read as plain words."""
    try:
        tokens = [t for t in lex(text) if t.line == line]
    except LarkError:
        return _plain_word_at(text, path, line, col)
    for i, t in enumerate(tokens):
        if t.column <= col < t.end_column:
            if t.type not in _WORD_TOKENS:
                return None
            called = i + 1 < len(tokens) and tokens[i + 1].type == "LPAR"
            return Word(str(t), Span(path, line, t.column, line, t.end_column), called)
    return None


def _plain_word_at(text: str, path: str, line: int, col: int) -> Word | None:
    lines = text.split("\n")
    if not 1 <= line <= len(lines):
        return None
    src = lines[line - 1]
    for m in _NAME.finditer(src):
        if m.start() < col <= m.end():
            called = src[m.end():].lstrip().startswith("(")
            return Word(m.group(), Span(path, line, m.start() + 1, line, m.end() + 1),
                        called)
    return None


def _contains(span: Span, line: int, col: int) -> bool:
    end_line = span.end_line or span.line
    end_col = span.end_col or span.col + 1
    return (span.line, span.col) <= (line, col) < (end_line, end_col)


class Index:
    """The declarations of a parsed document and of the files it includes."""

    def __init__(self, module: A.Module, include_dirs=()):
        self.module = module
        self.include_dirs = include_dirs
        self.globals: dict[str, Definition] = {}
        self._read_declarations(module, set())

    def _read_declarations(self, module: A.Module, seen: set[str]) -> None:
        seen.add(os.path.realpath(module.path))
        for item in module.items:
            if isinstance(item, A.Include):
                self._read_include(module.path, item, seen)
            elif isinstance(item, (A.ConstDecl, A.FnDecl, A.RegDecl, A.PortDecl)):
                kind = {A.ConstDecl: "const", A.FnDecl: "fn"}.get(type(item)) or \
                    getattr(item, "kind", None) or item.direction
                self.globals.setdefault(item.name, Definition(item.name, kind,
                                                              item.name_span))

    def _read_include(self, including: str, inc: A.Include, seen: set[str]) -> None:
        found, _ = find_include(inc.path, including, inc.library,
                                search_path(self.include_dirs))
        if found is None or os.path.realpath(found) in seen:
            return
        try:
            with open(found, encoding="utf-8") as f:
                self._read_declarations(parse(f.read(), found), seen)
        except (OSError, UnicodeDecodeError, DiagnosticError):
            pass                   # the compiler's diagnostics say what is wrong there

    def definition(self, line: int, col: int) -> Definition | None:
        """The declaration of the name at (line, col) of the document, or None."""
        for item in self.module.items:
            if isinstance(item, A.FnDecl):
                params = {n: Definition(n, "fn parameter", s) for n, s in item.params}
                found = next((params[n] for n, s in item.params if _contains(s, line, col)),
                             None) or self._in_declaration(item, line, col) or \
                    self._in_body(item.body.stmts, [params], line, col)
            elif isinstance(item, A.Decl):
                found = self._in_declaration(item, line, col)
            else:
                continue
            if found is not None:
                return found
        main = [item for item in self.module.items if isinstance(item, A.Stmt)]
        return self._in_body(main, [{}], line, col)

    def _in_declaration(self, decl: A.Decl, line: int, col: int) -> Definition | None:
        name_span = getattr(decl, "name_span", None)
        if name_span is not None and _contains(name_span, line, col):
            return self.globals.get(decl.name)
        if isinstance(decl, A.FnDecl):
            return None                       # its body has scopes of its own
        return self._in_expressions(decl, [], line, col)

    def _in_body(self, stmts: list, scopes: list[dict], line: int,
                 col: int) -> Definition | None:
        labels = {n.name: Definition(n.name, "label", n.span) for n in A.walk(stmts)
                  if isinstance(n, A.LabelDef)}
        return self._in_block(stmts, scopes, labels, line, col)

    def _in_block(self, stmts: list, scopes: list[dict], labels: dict, line: int,
                  col: int) -> Definition | None:
        scopes = scopes + [{}]
        for stmt in stmts:
            if isinstance(stmt, A.If):
                for cond, block in stmt.arms:
                    found = self._in_expressions(cond, scopes, line, col, labels) or \
                        self._in_block(block.stmts, scopes, labels, line, col)
                    if found is not None:
                        return found
                if stmt.orelse is not None:
                    found = self._in_block(stmt.orelse.stmts, scopes, labels, line, col)
                    if found is not None:
                        return found
                continue
            if isinstance(stmt, A.LabelDef) and _contains(stmt.span, line, col):
                return labels[stmt.name]
            found = self._in_expressions(stmt, scopes, line, col, labels)
            if found is not None:
                return found
            if isinstance(stmt, A.Let):
                scopes[-1][stmt.name] = Definition(stmt.name, "let", stmt.name_span)
                if _contains(stmt.name_span, line, col):
                    return scopes[-1][stmt.name]
            elif isinstance(stmt, A.Assign) and _contains(stmt.name_span, line, col):
                return self._lookup(stmt.name, scopes, {})
        return None

    def _in_expressions(self, node, scopes: list[dict], line: int, col: int,
                        labels: dict | None = None) -> Definition | None:
        """The declaration of a name at (line, col) among the expressions of ``node``
        (not descending into blocks: their scopes are the caller's business)."""
        stack = [node]
        while stack:
            n = stack.pop()
            if isinstance(n, (list, tuple)):
                stack.extend(n)
            elif isinstance(n, A.Name) and _contains(n.span, line, col):
                return self._lookup(n.id, scopes, labels or {})
            elif isinstance(n, A.Call) and _contains(n.name_span, line, col):
                return self.globals.get(n.name) if n.name not in BUILTIN_FUNCTIONS \
                    else None
            elif isinstance(n, A.Node) and not isinstance(n, A.Block):
                stack.extend(getattr(n, f) for f in n.__dataclass_fields__)
        return None

    def _lookup(self, name: str, scopes: list[dict], labels: dict) -> Definition | None:
        for scope in reversed(scopes):
            if name in scope:
                return scope[name]
        return labels.get(name) or self.globals.get(name)


def hover(text: str, path: str, line: int, col: int,
          index: Index | None = None) -> tuple[str, Span] | None:
    """Markdown about the word at (line, col) and the word's span, or None: an
    instruction's doc (the ISA table's), a builtin's, a declared name's declaration."""
    word = word_at(text, path, line, col)
    if word is None:
        return None
    doc = None
    if word.called:
        doc = builtin_doc(word.text)
    if doc is None and index is not None:
        found = index.definition(line, col)
        if found is not None:
            doc = _declaration_doc(found, text, path)
    if doc is None:
        doc = instruction_doc(word.text)
    return (doc, word.span) if doc is not None else None


def _declaration_doc(d: Definition, text: str, path: str) -> str:
    if d.span.file == path:
        source = text.split("\n")
    else:
        try:
            with open(d.span.file, encoding="utf-8") as f:
                source = f.read().split("\n")
        except (OSError, UnicodeDecodeError):
            source = []
    decl = source[d.span.line - 1].strip() if d.span.line <= len(source) else d.name
    where = "" if d.span.file == path else f"\n\n{d.span.file}:{d.span.line}"
    return f"```uc\n{decl}\n```\n{d.kind}{where}"
