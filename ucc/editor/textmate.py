"""The TextMate grammar of ``.uc`` (VS Code, Sublime Text, Zed, GitHub's linguist and the
other editors that read ``.tmLanguage.json``; docs/editors.md), generated from
:mod:`ucc.editor.vocabulary`: the grammar's terminals, the ISA table's mnemonics, the
builtins.  The committed copy is ``editors/vscode/syntaxes/uc.tmLanguage.json``::

    python -m ucc.editor.textmate --write     # regenerate it
    python -m ucc.editor.textmate --check     # exit 1 if it is stale (a test does this)

TextMate matches one line at a time with Oniguruma regular expressions, so a block
comment is a begin/end rule and every other rule is one regular expression of the
subset that Oniguruma and Python's ``re`` read alike.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from .vocabulary import (BUILTIN_FUNCTIONS, CONTROL_KEYWORDS, DECLARATION_KEYWORDS,
                         INSTRUCTIONS, OPERATORS, PATTERNS, PUNCTUATION, REGISTER,
                         TYPE_NAME)

OUTPUT = Path(__file__).resolve().parents[2] / "editors" / "vscode" / "syntaxes" / \
    "uc.tmLanguage.json"

NAME = PATTERNS["NAME"]
_AFTER_WORD = r"(?![A-Za-z0-9_])"
_PUNCTUATION_SCOPES = {"LPAR": "punctuation.section.parens.begin",
                       "RPAR": "punctuation.section.parens.end",
                       "LBRACE": "punctuation.section.braces.begin",
                       "RBRACE": "punctuation.section.braces.end",
                       "COMMA": "punctuation.separator.comma",
                       "COLON": "punctuation.separator.colon",
                       "_SEMI": "punctuation.terminator.statement"}


def _words(words, after: str = _AFTER_WORD) -> str:
    """Any of ``words`` as a whole word (longest first), followed by ``after``."""
    return r"\b(?:" + "|".join(sorted(words, key=lambda w: (-len(w), w))) + ")" + after


def _line_pattern(pattern: str) -> str:
    """A grammar terminal for a matcher that sees one line: ``[^\\n]`` is then ``.``."""
    return pattern.replace(r"[^\n]", ".")


def _match(scope: str, pattern: str) -> dict:
    return {"name": f"{scope}.uc", "match": pattern}


def grammar() -> dict:
    """The TextMate grammar as a JSON-ready dict."""
    repository = {
        "comments": {"patterns": [
            _match("comment.line.double-slash", _line_pattern(PATTERNS["COMMENT"])),
            # BLOCK_COMMENT spans lines: TextMate needs its delimiters apart
            {"name": "comment.block.uc", "begin": r"/\*", "end": r"\*/"}]},
        "strings": {"patterns": [
            _match("string.quoted.other.lt-gt.include", PATTERNS["LIBPATH"]),
            _match("string.quoted.double", _line_pattern(PATTERNS["STRING"]))]},
        "numbers": {"patterns": [
            _match("constant.numeric.float", rf"\b(?:{PATTERNS['FLOAT']})"),
            _match("constant.numeric.integer", rf"\b{PATTERNS['INT']}")]},
        "labels": {"match": rf"^\s*({NAME})\s*(:)",
                   "captures": {"1": {"name": "entity.name.label.uc"},
                                "2": {"name": "punctuation.separator.label.uc"}}},
        "functions": {"match": rf"\b(fn)\s+({NAME})",
                      "captures": {"1": {"name": "storage.type.uc"},
                                   "2": {"name": "entity.name.function.uc"}}},
        "keywords": {"patterns": [
            _match("storage.type", _words(DECLARATION_KEYWORDS)),
            _match("keyword.control", _words(CONTROL_KEYWORDS))]},
        "builtins": _match("support.function.builtin",
                           _words(BUILTIN_FUNCTIONS, after=r"(?=\s*\()")),
        "instructions": _match("keyword.other.instruction", _words(INSTRUCTIONS)),
        "registers": _match("variable.language.register", rf"\b{REGISTER}{_AFTER_WORD}"),
        "types": _match("support.type", rf"\b{TYPE_NAME}{_AFTER_WORD}"),
        "calls": _match("entity.name.function.call", rf"\b{NAME}(?=\s*\()"),
        "names": _match("variable.other", rf"\b{NAME}"),
        "operators": _match("keyword.operator", "|".join(OPERATORS.values())),
        "punctuation": {"patterns": [_match(_PUNCTUATION_SCOPES[name], pattern)
                                     for name, pattern in PUNCTUATION.items()]},
    }
    return {
        "name": "uc",
        "scopeName": "source.uc",
        "fileTypes": ["uc"],
        "comment": "Generated from ucc/grammar/uc.lark and the ISA table by "
                   "python -m ucc.editor.textmate --write; do not edit.",
        "patterns": [{"include": f"#{rule}"} for rule in repository],
        "repository": repository,
    }


def text() -> str:
    return json.dumps(grammar(), indent=2, ensure_ascii=False) + "\n"


def main(argv: list[str]) -> int:
    if argv == ["--write"]:
        OUTPUT.parent.mkdir(parents=True, exist_ok=True)
        OUTPUT.write_text(text(), encoding="utf-8")
        return 0
    if argv == ["--check"]:
        current = OUTPUT.read_text(encoding="utf-8") if OUTPUT.exists() else ""
        if current != text():
            print(f"{OUTPUT}: stale; run python -m ucc.editor.textmate --write",
                  file=sys.stderr)
            return 1
        return 0
    if not argv:
        sys.stdout.write(text())
        return 0
    print("usage: python -m ucc.editor.textmate [--write | --check]", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
