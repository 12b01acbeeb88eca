"""ucc lsp, driven by pygls's LanguageClient over a pipe (tests/support/lsp.py):
diagnostics on open and on change, hover with the ISA table's doc, go to definition of
labels, consts, lets and inline fns (also into an included file), formatting; a
document that does not parse gets its diagnostics, never a crash."""
from __future__ import annotations

import re

import pytest

pytest.importorskip("pygls")

from lsprotocol import types as T  # noqa: E402

from tests.support.golden import run_cli  # noqa: E402
from tests.support.lsp import Session  # noqa: E402
from tests.support.sources import ROOT  # noqa: E402
from ucc.isa.table import BY_NAME  # noqa: E402

PROGRAM = """\
include <fixed.uc>
in  a: 0..10
out o
state x: 0..1000 = 0
const LIMIT = 100          // — a comment with a non-ASCII dash
inline fn twice(v) {
    let w = v + v
    return w
}
let t = twice(x) + a
if t > LIMIT {
    bz t, skip
    t = clamp(t, 0, LIMIT)
skip:
    send(o, t)
}
x = min(x, 999)
addi x, x, 1
"""


@pytest.fixture(scope="module")
def session():
    s = Session(cwd=str(ROOT))
    yield s
    s.close()


def position(text: str, line: int, word: str, nth: int = 0) -> tuple[int, int]:
    """The 0-based LSP position of the nth whole ``word`` on 1-based ``line``."""
    src = text.split("\n")[line - 1]
    return line - 1, [m.start() for m in re.finditer(rf"\b{word}\b", src)][nth]


def test_diagnostics_on_open_and_on_change(session, tmp_path):
    uri = session.open(tmp_path / "broken.uc", "state x\nif x > {\n")
    (d,) = session.diagnostics(uri, 1)
    assert d.code == "E0101" and d.severity == T.DiagnosticSeverity.Error
    assert d.source == "ucc" and d.message.startswith("unexpected '{'")
    assert (d.range.start.line, d.range.start.character) == (1, 7)
    session.change(uri, 2, "state x\nx = y + 1\n")
    (d,) = session.diagnostics(uri, 2)
    assert d.code == "E0202" and d.range.start == T.Position(1, 4)
    session.change(uri, 3, "in p\nstate x\nx = p >> 1\n")
    (d,) = session.diagnostics(uri, 3)
    assert d.code == "W0301" and d.severity == T.DiagnosticSeverity.Warning
    session.change(uri, 4, PROGRAM)
    assert not session.diagnostics(uri, 4)


def test_hover_shows_the_isa_doc(session, tmp_path):
    uri = session.open(tmp_path / "hover.uc", PROGRAM)
    session.diagnostics(uri, 1)
    for line, word in [(18, "addi"), (12, "bz")]:
        h = session.hover(uri, *position(PROGRAM, line, word))
        assert BY_NAME[word].doc in h.contents.value
        assert h.range.start == T.Position(*position(PROGRAM, line, word))
    h = session.hover(uri, *position(PROGRAM, 15, "send"))
    assert "builtin, lowers to `send`" in h.contents.value
    assert BY_NAME["send"].doc in h.contents.value
    h = session.hover(uri, *position(PROGRAM, 11, "LIMIT"))
    assert "const LIMIT = 100" in h.contents.value
    assert session.hover(uri, *position(PROGRAM, 5, "comment")) is None


def test_hover_on_an_instruction_of_a_document_that_does_not_parse(session, tmp_path):
    text = "state x\naddi x, x, 1\nif {\n"
    uri = session.open(tmp_path / "half.uc", text)
    assert session.diagnostics(uri, 1)[0].code == "E0101"
    assert BY_NAME["addi"].doc in session.hover(uri, 1, 1).contents.value
    assert session.definition(uri, 1, 5) is None


@pytest.mark.parametrize("line,word,nth,target_line,target_word", [
    (12, "skip", 0, 14, "skip"),          # a label
    (11, "LIMIT", 0, 5, "LIMIT"),         # a const
    (13, "LIMIT", 0, 5, "LIMIT"),
    (13, "t", 1, 10, "t"),                # a let of the main body
    (8, "w", 0, 7, "w"),                  # a let of an inline fn
    (7, "v", 1, 6, "v"),                  # an inline fn's parameter
    (10, "twice", 0, 6, "twice"),         # an inline fn
    (18, "x", 0, 4, "x"),                 # a state
    (15, "o", 0, 3, "o"),                 # an output port
])
def test_definition(session, tmp_path, line, word, nth, target_line, target_word):
    uri = session.open(tmp_path / "defs.uc", PROGRAM)
    found = session.definition(uri, *position(PROGRAM, line, word, nth))
    assert found.uri == uri
    start = position(PROGRAM, target_line, target_word)
    assert found.range == T.Range(T.Position(*start),
                                  T.Position(start[0], start[1] + len(target_word)))


def test_definition_in_an_included_file(session, tmp_path):
    uri = session.open(tmp_path / "inc.uc", PROGRAM)
    found = session.definition(uri, *position(PROGRAM, 13, "clamp"))
    fixed = ROOT / "ucc" / "stdlib" / "fixed.uc"
    assert found.uri == fixed.as_uri()
    line = next(i for i, s in enumerate(fixed.read_text().split("\n"))
                if s.startswith("inline fn clamp("))
    assert found.range.start == T.Position(line, len("inline fn "))


def test_formatting(session, tmp_path):
    uri = session.open(tmp_path / "fmt.uc", "state x\nx=x+1 // c\n")
    (edit,) = session.formatting(uri)
    assert edit.new_text == "state x\nx = x + 1  // c\n"
    uri = session.open(tmp_path / "fmt_broken.uc", "x = (\n")
    assert session.formatting(uri) is None


def test_without_pygls_ucc_lsp_names_the_extra(monkeypatch):
    import importlib.util
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "pygls" else real(name, *a))
    out = run_cli(["lsp"])
    assert out.exit_code == 1
    assert out.stderr == ("error[E0918]: ucc lsp needs pygls, which is not installed: "
                          "pip install 'ucc[lsp]'\n")


def test_positions_are_in_the_clients_utf16_units(session, tmp_path):
    text = "state x\n/* 🧠 */ x = y\n"            # the emoji is 2 UTF-16 units
    uri = session.open(tmp_path / "utf16.uc", text)
    (d,) = session.diagnostics(uri, 1)
    assert d.code == "E0202" and d.range.start == T.Position(1, 13)
    found = session.definition(uri, 1, 9)          # x
    assert found.range.start == T.Position(0, 6)
