"""The Pygments lexer of ``.uc`` (``pygmentize -l uc``; docs/editors.md).

Registered as the entry point ``uc`` of the group ``pygments.lexers``, so Pygments (and
Sphinx, MkDocs and the other tools that highlight with it) finds it once ucc is
installed.  Its rules are built at import from :mod:`ucc.editor.vocabulary`: the
grammar's terminals, the ISA table's mnemonics, the builtins.
"""
from __future__ import annotations

from pygments.lexer import RegexLexer, bygroups, words
from pygments.token import (Comment, Keyword, Name, Number, Operator, Punctuation,
                            String, Whitespace)

from .vocabulary import (BUILTIN_FUNCTIONS, CONTROL_KEYWORDS, DECLARATION_KEYWORDS,
                         INSTRUCTIONS, OPERATORS, PATTERNS, PUNCTUATION, REGISTER,
                         TYPE_NAME)

NAME = PATTERNS["NAME"]
_AFTER_WORD = r"(?![A-Za-z0-9_])"


def _alternatives(patterns) -> str:
    return "|".join(patterns)


class UcLexer(RegexLexer):
    """ucc's neuron-program language ``.uc`` (docs/language.md)."""

    name = "uc"
    aliases = ["uc", "ucc"]
    filenames = ["*.uc"]
    mimetypes = ["text/x-uc"]

    tokens = {
        "root": [
            (r"\s+", Whitespace),
            (PATTERNS["COMMENT"], Comment.Single),
            (PATTERNS["BLOCK_COMMENT"], Comment.Multiline),
            (PATTERNS["LIBPATH"], String),
            (PATTERNS["STRING"], String),
            (PATTERNS["FLOAT"], Number.Float),
            (PATTERNS["INT"], Number.Integer),
            (rf"^(\s*)({NAME})(\s*)(:)", bygroups(Whitespace, Name.Label, Whitespace,
                                                  Punctuation)),
            (rf"(fn)(\s+)({NAME})", bygroups(Keyword.Declaration, Whitespace,
                                             Name.Function)),
            (words(DECLARATION_KEYWORDS, prefix=r"\b", suffix=_AFTER_WORD),
             Keyword.Declaration),
            (words(CONTROL_KEYWORDS, prefix=r"\b", suffix=_AFTER_WORD), Keyword),
            (words(BUILTIN_FUNCTIONS, prefix=r"\b", suffix=r"(?=\s*\()"), Name.Builtin),
            (words(INSTRUCTIONS, prefix=r"\b", suffix=_AFTER_WORD), Keyword.Pseudo),
            (rf"\b{REGISTER}{_AFTER_WORD}", Name.Builtin.Pseudo),
            (rf"\b{TYPE_NAME}{_AFTER_WORD}", Keyword.Type),
            (rf"{NAME}(?=\s*\()", Name.Function),
            (NAME, Name),
            (_alternatives(OPERATORS.values()), Operator),
            (_alternatives(PUNCTUATION.values()), Punctuation),
        ],
    }
