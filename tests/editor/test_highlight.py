"""The Pygments lexer: found by name through its entry point, no Error token on any
shipped program, ok_ case or ```uc block of the docs, and each token in the category
ucc's own lexer and parser give it (tests/support/highlighting.py)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pygments = pytest.importorskip("pygments")

from pygments.lexers import get_lexer_by_name, get_lexer_for_filename  # noqa: E402
from pygments.token import (Comment, Error, Keyword, Name, Number, Operator,  # noqa: E402
                            String)

from tests.support.highlighting import expected, samples  # noqa: E402
from tests.support.sources import ROOT  # noqa: E402
from ucc.editor.highlight import UcLexer  # noqa: E402

CATEGORY = {"comment": Comment, "number": Number, "string": String, "keyword": Keyword,
            "instruction": Keyword.Pseudo, "builtin": Name.Builtin, "label": Name.Label,
            "operator": Operator}
SAMPLES = samples()


def test_the_entry_point_names_the_lexer():
    assert isinstance(get_lexer_by_name("uc"), UcLexer)
    assert isinstance(get_lexer_for_filename("programs/gate.uc"), UcLexer)


def test_pygmentize_dash_l_uc():
    pygmentize = Path(sys.executable).with_name("pygmentize")    # the script pip made
    r = subprocess.run([str(pygmentize), "-l", "uc", "-f", "html", "programs/gate.uc"],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert '<span class="kd">neuron</span>' in r.stdout


@pytest.mark.parametrize("name,text", SAMPLES, ids=[n for n, _ in SAMPLES])
def test_every_token_in_its_category(name, text):
    tokens = list(UcLexer().get_tokens_unprocessed(text))
    errors = [(pos, value) for pos, kind, value in tokens if kind in Error]
    assert not errors, f"{name}: Error tokens {errors[:5]}"
    kind_at = {pos: kind for pos, kind, _ in tokens}
    for pos, value, what in expected(text):
        line = text.count("\n", 0, pos) + 1
        assert kind_at.get(pos) in CATEGORY[what], \
            f"{name}:{line}: {value!r} is {kind_at.get(pos)}, not {what}"
