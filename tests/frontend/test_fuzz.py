"""Fuzzing the front end: whatever the input, lower_file returns a LoweredProgram or
raises DiagnosticError — never another exception, never an internal error (E0001) —
and every diagnostic renders."""
from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ucc.diag import DiagnosticError, render
from ucc.frontend import compile_file, lower_file
from ucc.profile import default_profile
from tests.support.fuzz import PRELUDE, SEEDS, TOKENS

P = default_profile()
ROOT = Path(__file__).resolve().parents[2]
HOST = str(ROOT / "tests" / "cases" / "_fuzz_host.uc")   # never written: source= is given
FAST = settings(max_examples=120, deadline=None,
                suppress_health_check=list(HealthCheck))


def check(text: str, assemble: bool = False) -> None:
    try:
        if assemble:
            compile_file(HOST, P, text)
        else:
            lower_file(HOST, P, text)
    except DiagnosticError as e:
        assert e.diagnostics
        for d in e.diagnostics:
            assert d.code != "E0001", render(d)
            render(d)




@FAST
@given(st.text(max_size=300))
def test_random_text(text):
    check(text)


@FAST
@given(st.lists(st.sampled_from(TOKENS), max_size=60), st.booleans())
def test_token_soup(tokens, prelude):
    check((PRELUDE if prelude else "") + " ".join(tokens))


@FAST
@given(st.sampled_from(SEEDS), st.lists(st.tuples(st.integers(0, 10_000),
                                                  st.integers(0, 12),
                                                  st.sampled_from(TOKENS)), max_size=4))
def test_mutated_programs(seed, edits):
    text = seed
    for pos, cut, tok in edits:
        pos %= max(len(text), 1)
        text = text[:pos] + tok + text[pos + cut:]
    check(text, assemble=True)


@FAST
@given(st.sampled_from(SEEDS), st.integers(0, 10_000))
def test_truncated_programs(seed, n):
    check(seed[: n % (len(seed) + 1)], assemble=True)


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.binary(max_size=200))
def test_random_bytes(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("fuzz") / "bytes.uc"
    path.write_bytes(data)
    try:
        lower_file(str(path), P)
    except DiagnosticError as e:
        for d in e.diagnostics:
            assert d.code != "E0001", render(d)
            render(d)


def test_pathological_inputs():
    for text in ["", "\n" * 1000, "(" * 100_000, "x = " + "(" * 100_000,
                 "state x: i24\nx = " + "-" * 100_000 + "x",
                 "state x: i24\nx = " + "+".join(["x"] * 5000),
                 "state x: i24\nx = " + "9" * 50_000, "const A = 1" + "0" * 5000,
                 "const A = fx(1e999999999, 12)", "const A = 1 << 99999999999",
                 "const A = 2\nconst B = A" + " * A" * 150,
                 "if x {" * 300, "{" * 10000, "}" * 10000, "\"" * 1000, "/*" * 1000,
                 "\x00\x01\x02", "\ufeffend", 'include "a\x00b"', 'include "/"',
                 'include "' + "a/" * 3000 + '"', 'include "/dev/zero"', "end\r\nend\rend", "\u2028x = 1",
                 "state x: i24\n" + "x = x + 1\n" * 3000]:
        check(text)


def test_other_profile_limits_come_from_the_profile(tmp_path):
    """A small chip: every limit the front end applies follows the profile."""
    from ucc.profile import PROFILE_DIR, load_profile
    text = (PROFILE_DIR / "loihi2.toml").read_text(encoding="utf-8")
    for k, v in {"state_bits": 16, "payload_bits": 16, "registers": 8, "imm_bits": 8,
                 "wide_imm_bits": 12, "program_words": 64, "input_ports": 2,
                 "output_ports": 2, "traces": 1, "shift_bits": 4}.items():
        text = "\n".join(f"{k} = {v}" if line.split("=")[0].strip() == k else line
                         for line in text.splitlines())
    (tmp_path / "small.toml").write_text(text)
    small = load_profile(tmp_path / "small.toml")
    assert small.registers == 8 and small.imm_bits == 8
    lp = lower_file(str(tmp_path / "a.uc"), small,
                    "state x: i16\nx = x + 100\nx = x + 200\nx = 2000\nx = 30000\n")
    assert [i.mnemonic for i in lp.body] == ["addi", "ldi", "add", "ldi", "lui", "ori",
                                             "end"]
    for src, code in [("state x: i17\n", "E0309"), ("state x: i16\nx = x << 16\n", "E0302"),
                      ("in a\nin b\nin c\n", "E0403"), ("state x: i16\ntrace(2, x)\n", "E0405"),
                      ("const A = 40000\n", "E0307"),
                      ("state x: i16\n" + "".join(f"let t{i} = x\n" for i in range(8)) +
                       "x = " + " + ".join(f"t{i}" for i in range(8)) + "\n", "E0402"),
                      ("state x: i16\n" + "x = x + 1\n" * 65, "E0401")]:
        try:
            lower_file(str(tmp_path / "b.uc"), small, src)
            raise AssertionError(src)
        except DiagnosticError as e:
            assert code in {d.code for d in e.diagnostics}, (src, e)
    for seed in SEEDS:
        try:
            compile_file(HOST, small, seed)
        except DiagnosticError as e:
            assert all(d.code != "E0001" for d in e.diagnostics)


def test_exponential_inline_expansion_stops():
    src = "state x: i24\ninline fn f0(v) { return v + 1 }\n" + "".join(
        f"inline fn f{i}(v) {{ return f{i - 1}(v) + f{i - 1}(v) }}\n" for i in range(1, 31))
    try:
        lower_file(HOST, P, src + "x = f30(x)\nx = f30(x)\n")
        raise AssertionError("compiled")
    except DiagnosticError as e:
        assert {d.code for d in e.diagnostics} == {"E0401"}
