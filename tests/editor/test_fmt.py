"""ucc fmt: idempotent, comments kept, the same words as the source for every shipped
program and every front-end case that compiles; a file that does not parse gives its
diagnostics (never a traceback) and is left as it is."""
from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.support.fuzz import PRELUDE, SEEDS, TOKENS
from tests.support.golden import ROOT, run_cli
from tests.support.sources import CASES, SHIPPED
from ucc.diag import DiagnosticError, render
from ucc.editor.fmt import format_source
from ucc.frontend import compile_file
from ucc.profile import default_profile
from ucc.syntax.parser import IGNORED, lex

P = default_profile()


def words(path: str, text: str) -> list[int] | None:
    """The program's words, or None when it does not compile."""
    try:
        return compile_file(str(ROOT / path), P, text).words
    except DiagnosticError:
        return None


def comments(text: str) -> list[str]:
    return [str(t).rstrip() for t in lex(text) if t.type in IGNORED]


@pytest.mark.parametrize("path", SHIPPED + CASES)
def test_formatting_keeps_words_and_comments_and_is_idempotent(path):
    text = (ROOT / path).read_text(encoding="utf-8", errors="replace")
    try:
        formatted = format_source(text, path)
    except DiagnosticError as e:
        assert path in CASES and path.startswith("tests/cases/err_"), e
        return
    assert format_source(formatted, path) == formatted
    assert comments(formatted) == comments(text)
    before = words(path, text)
    assert words(path, formatted) == before
    if path in SHIPPED:
        assert before is not None, f"{path} does not compile"


def test_every_shipped_file_is_formatted():
    out = run_cli(["fmt", "--check", "programs", "ucc/stdlib"])
    assert out.exit_code == 0, out.stdout


MESSY = """\
neuron  demo
in  gate: 0..127      // a spike
out o
state x:i24=-1        // aligned
state y : 0 .. 100 = 1
const K = 3*(1+2)
inline fn clamp( v,lo , hi ){
return min( max(v,lo),hi )
}


if x>0&&gate!=0{
let t=-x+~y
   // inside
x = clamp(t,
-5, 5)
}
else
{
  send(o , x)
}
  addi x, x, -1
bz   x, skip
  skip:
y = 1   ;   end
"""

TIDY = """\
neuron  demo
in  gate: 0..127      // a spike
out o
state x: i24 = -1     // aligned
state y: 0..100 = 1
const K = 3 * (1 + 2)
inline fn clamp(v, lo, hi) {
    return min(max(v, lo), hi)
}

if x > 0 && gate != 0 {
    let t = -x + ~y
    // inside
    x = clamp(t,
              -5, 5)
}
else
{
    send(o, x)
}
addi x, x, -1
bz   x, skip
skip:
y = 1; end
"""


def test_the_style_rules():
    assert format_source(MESSY) == TIDY
    assert words("a.uc", MESSY) == words("a.uc", TIDY) is not None


def test_continued_comments_hanging_parentheses_and_block_comments():
    src = ("x = 1        // one\n"
           "             // two\n"
           "    // own line\n"
           "/* a block\n   comment */ in p\n"
           "state s\n"
           "s = max(\n"
           "p, 1\n"
           ")\n\r\n")
    assert format_source(src) == ("x = 1        // one\n"
                                  "             // two\n"
                                  "// own line\n"
                                  "/* a block\n   comment */ in p\n"
                                  "state s\n"
                                  "s = max(\n"
                                  "    p, 1\n"
                                  ")\n")


def test_check_stdin_and_in_place(tmp_path):
    f = tmp_path / "a.uc"
    f.write_bytes(b"state x:i8\r\nx=x+1\r\n")
    out = run_cli(["fmt", "--check", str(f)])
    assert out.exit_code == 1
    assert f"--- {f} (as it is)" in out.stdout and "+x = x + 1" in out.stdout
    assert "1 would change" in out.stderr
    assert f.read_bytes() == b"state x:i8\r\nx=x+1\r\n"
    out = run_cli(["fmt", str(f)])
    assert out.exit_code == 0 and "1 changed" in out.stderr
    assert f.read_bytes() == b"state x: i8\nx = x + 1\n"
    assert run_cli(["fmt", "--check", str(f)]).exit_code == 0
    out = run_cli(["fmt", "-"], input="state x:i8\nx=x+1\n")
    assert out.exit_code == 0 and out.stdout == "state x: i8\nx = x + 1\n"
    assert out.stderr == ""


def test_a_file_that_does_not_parse_is_reported_and_left_alone(tmp_path):
    bad = tmp_path / "bad.uc"
    bad.write_text("state x\nif x > {\n")
    good = tmp_path / "good.uc"
    good.write_text("x=1\n")
    out = run_cli(["fmt", str(bad), str(good)])
    assert out.exit_code == 1
    assert f"{bad}:2:8: error[E0101]: unexpected '{{'" in out.stderr
    assert "Traceback" not in out.stderr + out.stdout
    assert bad.read_text() == "state x\nif x > {\n" and good.read_text() == "x = 1\n"
    out = run_cli(["fmt", "-"], input="x = (1\n")
    assert out.exit_code == 1 and out.stdout == ""
    assert out.stderr.startswith("<stdin>:1:7: error[E0106]")
    out = run_cli(["fmt", str(tmp_path / "missing.uc")])
    assert out.exit_code == 1 and "error[E0910]" in out.stderr


FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))


def check(text: str) -> None:
    """Formatting any text gives diagnostics or an idempotent layout with the same
    words; never another exception, never the formatter's own E0001."""
    try:
        formatted = format_source(text, "fuzz.uc")
    except DiagnosticError as e:
        for d in e.diagnostics:
            assert d.code != "E0001", render(d)
        return
    assert format_source(formatted, "fuzz.uc") == formatted
    assert words("fuzz.uc", formatted) == words("fuzz.uc", text)


@FUZZ
@given(st.lists(st.sampled_from(TOKENS), max_size=60), st.booleans(),
       st.sampled_from([" ", "", "  ", "\t"]))
def test_token_soup(tokens, prelude, sep):
    check((PRELUDE if prelude else "") + sep.join(tokens))


@FUZZ
@given(st.sampled_from(SEEDS), st.lists(st.tuples(st.integers(0, 10_000),
                                                  st.integers(0, 12),
                                                  st.sampled_from(TOKENS + [" ", "\n"])),
                                        max_size=4))
def test_mutated_programs(seed, edits):
    text = seed
    for pos, cut, tok in edits:
        pos %= max(len(text), 1)
        text = text[:pos] + tok + text[pos + cut:]
    check(text)
