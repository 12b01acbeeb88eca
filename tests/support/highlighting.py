"""What a highlighter of .uc must make of a source, as ucc's own lexer and parser read
it: the category of each token (comment, number, string, keyword, instruction, builtin,
label, operator), by offset, for the Pygments and TextMate tests to compare their
highlighters with.  Names that are none of these (user names, registers, types) are
left out: a highlighter may colour them as it likes."""
from __future__ import annotations

import re
from pathlib import Path

from tests.support.sources import CASES, ROOT, SHIPPED
from ucc.editor.vocabulary import BUILTIN_FUNCTIONS, KEYWORD_TERMINALS, OPERATORS
from ucc.syntax import ast as A
from ucc.syntax.parser import lex, parse

_BY_TERMINAL = {"COMMENT": "comment", "BLOCK_COMMENT": "comment", "INT": "number",
                "FLOAT": "number", "STRING": "string", "LIBPATH": "string",
                **{k: "keyword" for k in KEYWORD_TERMINALS},
                **{o: "operator" for o in OPERATORS}}


def _names(module: A.Module) -> dict[tuple[int, int], str]:
    """(line, column) -> category of the names that are instructions, builtins, labels."""
    out: dict[tuple[int, int], str] = {}
    for node in A.walk(module.items):
        if isinstance(node, A.Raw):
            out[(node.mnem_span.line, node.mnem_span.col)] = "instruction"
        elif isinstance(node, A.Call) and node.name in BUILTIN_FUNCTIONS:
            out[(node.name_span.line, node.name_span.col)] = "builtin"
        elif isinstance(node, A.LabelDef):
            out[(node.span.line, node.span.col)] = "label"
    return out


def expected(text: str) -> list[tuple[int, str, str]]:
    """(offset, token text, category) of every token a highlighter must classify."""
    names = _names(parse(text, "x.uc"))
    out = []
    for t in lex(text):
        what = _BY_TERMINAL.get(t.type) or names.get((t.line, t.column))
        if what:
            out.append((t.start_pos, str(t), what))
    return out


def _doc_blocks() -> list[tuple[str, str]]:
    found = []
    for md in sorted((ROOT / "docs").glob("*.md")):
        text = md.read_text(encoding="utf-8")
        for m in re.finditer(r"^```uc\n(.*?)^```", text, re.S | re.M):
            line = text.count("\n", 0, m.start()) + 1
            found.append((f"{md.relative_to(ROOT)}:{line}", m.group(1)))
    return found


def samples() -> list[tuple[str, str]]:
    """(name, text) of every shipped .uc, every ok_ case and every ```uc block of the
    docs: the texts a highlighter is tested on."""
    files = SHIPPED + [c for c in CASES if Path(c).name.startswith("ok_")]
    return [(f, (ROOT / f).read_text(encoding="utf-8")) for f in files] + _doc_blocks()
