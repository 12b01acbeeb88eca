"""The TextMate grammar: the committed file is a fresh generation, its regular
expressions compile in Oniguruma (VS Code's engine; Python's re where onigurumacffi is
missing), and tokenizing every shipped .uc, ok_ case and ```uc block of the docs puts
each token in its category (tests/support/highlighting.py): every instruction a keyword,
every comment a comment, ..."""
from __future__ import annotations

import json
import re

import pytest

from tests.support.highlighting import expected, samples
from tests.support.sources import ROOT
from tests.support.textmate import ENGINE, Tokenizer, compile_regex, regexes
from ucc.editor import textmate

GRAMMAR = json.loads(textmate.OUTPUT.read_text(encoding="utf-8"))
TOKENIZER = Tokenizer(GRAMMAR)
SCOPES = {"comment": ("comment.",), "number": ("constant.numeric.",),
          "string": ("string.",), "keyword": ("keyword.control.", "storage.type."),
          "instruction": ("keyword.other.instruction.",),
          "builtin": ("support.function.builtin.",), "label": ("entity.name.label.",),
          "operator": ("keyword.operator.",)}
SAMPLES = samples()


def test_the_committed_grammar_is_a_fresh_generation():
    assert textmate.main(["--check"]) == 0, "run python -m ucc.editor.textmate --write"
    assert GRAMMAR == textmate.grammar()


@pytest.mark.parametrize("pattern", sorted(set(regexes(GRAMMAR))))
def test_every_regex_compiles_in_both_engines(pattern):
    compile_regex(pattern)
    re.compile(pattern)
    assert "(?P" not in pattern, "named groups are written differently in Oniguruma"


def test_the_vscode_extension_names_the_grammar():
    package = json.loads((ROOT / "editors" / "vscode" / "package.json").read_text())
    (grammar,) = package["contributes"]["grammars"]
    assert grammar["scopeName"] == GRAMMAR["scopeName"]
    assert (ROOT / "editors" / "vscode" / grammar["path"]).resolve() == textmate.OUTPUT
    (language,) = package["contributes"]["languages"]
    assert language["id"] == grammar["language"] and language["extensions"] == [".uc"]


@pytest.mark.parametrize("name,text", SAMPLES, ids=[n for n, _ in SAMPLES])
def test_every_token_in_its_category(name, text):
    scopes = TOKENIZER.scopes(text)
    unscoped = [i for i, ch in enumerate(text) if not ch.isspace() and len(scopes[i]) < 2]
    assert not unscoped, f"{name}: no scope at offsets {unscoped[:5]} ({ENGINE})"
    for pos, value, what in expected(text):
        line = text.count("\n", 0, pos) + 1
        inner = scopes[pos][-1]
        assert inner.startswith(SCOPES[what]), \
            f"{name}:{line}: {value!r} is {inner}, not {what} ({ENGINE})"
