"""``ucc fmt``: the one layout of ``.uc`` source (docs/editors.md, "The formatter").

The formatter rewrites only the spaces between tokens; every token, comment and line
break of the source stays, so a formatted program compiles to the same words.  Rules:

* indentation: 4 spaces per open ``{``; a line starting with ``}`` closes first; a line
  starting with a label is one level out (labels stand out of the code they mark);
* a line inside parentheses (a continued expression) lines up one column right of its
  open ``(``, or 4 spaces in from the line of the ``(`` when nothing follows it there;
* one space between tokens, except: none inside ``( )``, before ``, ; :`` and ``)``,
  around ``..``, between a called name and its ``(`` and after a unary ``- ~ !``;
* a comment after code keeps its column when at least two spaces are left before it
  (else it moves to two spaces after the code): aligned comments stay aligned; a
  comment on its own line is indented as code there, unless it stands in the column
  of the comment that ends the line above (it continues that comment and stays);
* the gap after the first word of a line (``in  gate``, ``bz   t0, skip``) is kept when
  it is wider than one space, so columns aligned by hand stay aligned;
* no trailing spaces (in a line comment neither), at most one blank line in a row, none at the start or the end,
  one newline at the end; ``\\r\\n`` becomes ``\\n``.

:func:`format_source` checks its own result: the formatted text must lex to the same
tokens as the source (newline runs counted once), else it raises E0001 rather than
change a program.
"""
from __future__ import annotations

import dataclasses

from lark import Token

from ..diag import Diagnostic, DiagnosticError, Span
from ..syntax import ast as A
from ..syntax.parser import IGNORED, lex, parse
from .vocabulary import KEYWORD_TERMINALS

INDENT = 4
COMMENT_GAP = 2           # spaces at least between code and a comment after it
MAX_BLANK_LINES = 1

_NO_SPACE_BEFORE = {"RPAR", "COMMA", "_SEMI", "COLON", "DOTDOT"}
_NO_SPACE_AFTER = {"LPAR", "DOTDOT", "TILDE", "BANG"}
_KEYWORDS = set(KEYWORD_TERMINALS)


def normalize(text: str) -> str:
    """The text the compiler reads: no byte-order mark, ``\\n`` line ends."""
    return text.replace("\r\n", "\n").replace("\r", "\n").lstrip("\ufeff")


def unary_positions(module: A.Module) -> set[tuple[int, int]]:
    """(line, column) of every unary operator of the module."""
    return {(n.op_span.line, n.op_span.col) for n in A.walk(module.items)
            if isinstance(n, A.Unary)}


@dataclasses.dataclass
class _Paren:
    """An open '(' on the way: where its continuation lines start, and the indentation
    of the line it is on (where a line starting with its ')' goes)."""
    continuation: int
    line_indent: int


class _Layout:
    """The formatted text, built one logical line (the tokens from one line break of
    the source to the next) at a time."""

    def __init__(self, unary: set[tuple[int, int]]):
        self.unary = unary
        self.lines: list[str] = []
        self.depth = 0                      # open '{'
        self.parens: list[_Paren] = []
        # (source column, output column) of the comment that ended the last line
        self.comment_column: tuple[int, int] | None = None

    def space_between(self, prev: Token, tok: Token) -> str:
        if tok.type in _NO_SPACE_BEFORE or prev.type in _NO_SPACE_AFTER:
            return ""
        if prev.type == "MINUS" and (prev.line, prev.column) in self.unary:
            return ""
        if tok.type == "LPAR" and prev.type == "NAME":
            return ""                       # a call (as the post-lexer reads it)
        return " "

    def indent(self, first: Token, second: Token | None) -> int:
        if self.parens:
            p = self.parens[-1]
            return p.line_indent if first.type == "RPAR" else p.continuation
        depth = self.depth - (first.type == "RBRACE")
        if first.type == "NAME" and second is not None and second.type == "COLON":
            depth -= 1                      # a label
        return INDENT * max(depth, 0)

    def gap_after_first_word(self, first: Token, second: Token) -> str | None:
        """The source's own gap after a line's first word when it aligns a column."""
        if first.type != "NAME" and first.type not in _KEYWORDS or \
                second.type in IGNORED or self.space_between(first, second) != " ":
            return None
        gap = second.column - first.end_column
        return " " * gap if gap > 1 else None

    def add_line(self, toks: list[Token], blank: int) -> None:
        first = toks[0]
        second = toks[1] if len(toks) > 1 else None
        # a comment alone on its line, in the column of the comment after the code of
        # the line above, continues that comment: it keeps that column
        continued = first.type == "COMMENT" and second is None and not blank and \
            self.comment_column is not None and self.comment_column[0] == first.column
        line_indent = self.comment_column[1] if continued else self.indent(first, second)
        self.comment_column = (first.column, line_indent) if continued else None
        out = " " * line_indent
        for i, tok in enumerate(toks):
            if i > 0:
                prev = toks[i - 1]
                if tok.type == "COMMENT":
                    col = len(out.rsplit("\n", 1)[-1])
                    out += " " * max(tok.column - 1 - col, COMMENT_GAP)
                    self.comment_column = (tok.column, len(out.rsplit("\n", 1)[-1]))
                elif i == 1 and (gap := self.gap_after_first_word(first, tok)):
                    out += gap
                elif prev.type in IGNORED:
                    out += " "
                else:
                    out += self.space_between(prev, tok)
            out += _text(tok)
            self.track(tok, toks[i + 1:], out, line_indent)
        self.lines.append(out.rstrip(" "))

    def track(self, tok: Token, rest: list[Token], out: str, line_indent: int) -> None:
        """Brace depth and open parentheses after ``tok`` (the last of ``out``)."""
        t = tok.type
        if t == "LBRACE":
            self.depth += 1
        elif t == "RBRACE":
            self.depth = max(self.depth - 1, 0)
        elif t == "LPAR":
            col = len(out.rsplit("\n", 1)[-1])
            followed = any(r.type not in IGNORED for r in rest)
            self.parens.append(_Paren(col if followed else line_indent + INDENT,
                                      line_indent))
        elif t == "RPAR" and self.parens:
            self.parens.pop()

    def blank(self, n: int) -> None:
        if self.lines:
            self.lines.extend([""] * min(n, MAX_BLANK_LINES))

    def text(self) -> str:
        while self.lines and not self.lines[-1]:
            self.lines.pop()
        return "\n".join(self.lines) + "\n" if self.lines else ""


def logical_lines(tokens: list[Token]) -> list[tuple[int, list[Token]]]:
    """The tokens in groups that start on a new source line (a block comment over several
    lines joins the tokens after it on its last line), each with the number of blank
    source lines before it."""
    groups: list[tuple[int, list[Token]]] = []
    end_line = 0
    for tok in tokens:
        if groups and tok.line == end_line:
            groups[-1][1].append(tok)
        else:
            groups.append((tok.line - end_line - 1 if groups else 0, [tok]))
        end_line = tok.end_line
    return groups


def format_source(text: str, path: str = "<stdin>") -> str:
    """``text`` in the one layout; raises :class:`~ucc.diag.DiagnosticError` when it
    does not parse (the parser's diagnostics), or E0001 if the layout would change its
    tokens (a bug of the formatter: the file is then left as it is)."""
    text = normalize(text)
    module = parse(text, path)
    tokens = [t for t in lex(text) if t.type != "_NL"]
    layout = _Layout(unary_positions(module))
    for blank, toks in logical_lines(tokens):
        layout.blank(blank)
        layout.add_line(toks, blank)
    result = layout.text()
    if _signature(result) != _signature(text):
        raise DiagnosticError(Diagnostic(
            "error", "E0001", "internal error of the formatter: the formatted text would "
            "not read as the same tokens; the file is left as it is", Span(path, 1, 1),
            ["please report this with the source file"]))
    return result


def _text(tok: Token) -> str:
    """A token as written out: a line comment without the spaces that end it."""
    return str(tok.value).rstrip() if tok.type == "COMMENT" else str(tok.value)


def _signature(text: str) -> list[tuple[str, str]]:
    """The tokens as the parser and the comments' readers see them: a run of newlines
    is one, none at the start or the end."""
    out: list[tuple[str, str]] = []
    for t in lex(text):
        if t.type == "_NL" and (not out or out[-1][0] == "_NL"):
            continue
        out.append((t.type, _text(t)))
    while out and out[-1][0] == "_NL":
        out.pop()
    return out
