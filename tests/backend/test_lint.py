"""Lint checks on hand-built lowered programs (raw instruction level)."""
import pytest

from ucc.diag import Span
from ucc.ir import Label, LoweredProgram, MInstr, Port, Register
from ucc.lint import CODES, lint_object, lint_program
from ucc.lint.cycles import worst_case_cycles
from ucc.analysis.unit import from_program
from ucc.backend.assemble import assemble
from ucc.profile import default_profile

P = default_profile()
FULL = P.state_range


def prog(body, regs=(), ins=(), outs=(("o", FULL),)):
    registers = [Register(n, i, k, lo, hi, 0) for i, (n, k, lo, hi) in enumerate(regs)]
    items = []
    for line, it in enumerate(body, 1):
        if isinstance(it, str) and it.endswith(":"):
            items.append(Label(it[:-1]))
            continue
        mn, *args = it if isinstance(it, tuple) else (it,)
        flags = ()
        if args and isinstance(args[-1], set):
            flags = tuple(args.pop())
        items.append(MInstr(mn, list(args), Span("t.uc", line, 1), flags))
    return LoweredProgram(
        "t", "t.uc", registers,
        [Port(n, i, "in", lo, hi) for i, (n, (lo, hi)) in enumerate(ins)],
        [Port(n, i, "out", lo, hi) for i, (n, (lo, hi)) in enumerate(outs)], items)


def codes(p):
    return [d.code for d in lint_program(p, P)]


def test_clean_program_has_no_warnings():
    p = prog([("rdin", 1, 0), ("add", 0, 0, 1), ("send", 0, 0), "end"],
             regs=[("v", "state", -100, 100)], ins=[("a", (0, 0))])
    # v + a with a in 0..0 stays in v's range
    assert codes(p) == []


def test_unused_port_state_param():
    p = prog([("send", 0, 0), "end"], regs=[("v", "state", 0, 5), ("k", "param", 0, 5),
                                            ("w", "state", *FULL)],
             ins=[("a", FULL)])
    p.body[0].args = [0, 2]
    assert sorted(codes(p)) == ["W0101", "W0102", "W0103"]


def test_temp_read_before_write_on_one_path():
    p = prog([("rdin", 1, 0), ("bz", 1, "skip"), ("ldi", 2, 5), "skip:",
              ("send", 0, 2), "end"], regs=[("v", "state", *FULL)], ins=[("a", FULL)])
    p.registers.append(Register("t", 1, "temp", *FULL))
    assert "W0201" in codes(p)
    # written on both paths: clean
    q = prog([("ldi", 2, 0), ("rdin", 1, 0), ("bz", 1, "skip"), ("ldi", 2, 5), "skip:",
              ("send", 0, 2), ("mov", 0, 2), "end"], regs=[("v", "state", *FULL)],
             ins=[("a", FULL)])
    assert "W0201" not in codes(q)


def test_overflow_interval_analysis():
    regs = [("x", "state", 0, 600)]
    inc = prog([("addi", 0, 0, 1), ("send", 0, 0), "end"], regs=regs)
    assert codes(inc) == ["W0401"]
    # guarded by a compare + branch: refined, clean
    guarded = prog([("slti", 1, 0, 600), ("bz", 1, "skip"), ("addi", 0, 0, 1), "skip:",
                    ("send", 0, 0), "end"], regs=regs)
    assert codes(guarded) == []
    direct = prog([("ldi", 1, 600), ("bge", 0, 1, "skip"), ("addi", 0, 0, 1), "skip:",
                   ("send", 0, 0), "end"], regs=regs)
    assert codes(direct) == []


def test_mod_ops_never_warn_and_mul_does():
    regs = [("s", "state", *FULL)]
    lcg = prog([("ldi", 1, 65793), ("mulm", 0, 0, 1), ("addm", 0, 0, 1), ("send", 0, 0), "end"],
               regs=regs)
    assert codes(lcg) == []
    wrap = prog([("ldi", 1, 65793), ("mul", 0, 0, 1), ("send", 0, 0), "end"], regs=regs)
    assert codes(wrap) == ["W0401"]


def test_sat_op_outside_declared_range_warns():
    p = prog([("rdin", 1, 0), ("adds", 0, 0, 1), ("send", 0, 0), "end"],
             regs=[("x", "state", -10, 10)], ins=[("a", (-5, 5))])
    d = lint_program(p, P)
    assert [x.code for x in d] == ["W0401"]
    assert "-15..15" in d[0].message


def test_unrounded_shr_of_possibly_negative_value():
    neg = prog([("rdin", 1, 0), ("srai", 0, 1, 2, {"unrounded-shr"}), ("send", 0, 0), "end"],
               regs=[("x", "state", *FULL)], ins=[("a", (-8, 8))])
    d = lint_program(neg, P)
    assert [x.code for x in d] == ["W0301"]
    assert "shr_floor or shr_round" in d[0].message
    pos = prog([("rdin", 1, 0), ("srai", 0, 1, 2, {"unrounded-shr"}), ("send", 0, 0), "end"],
               regs=[("x", "state", *FULL)], ins=[("a", (0, 8))])
    assert codes(pos) == []
    chosen = prog([("rdin", 1, 0), ("srai", 0, 1, 2), ("send", 0, 0), "end"],
                  regs=[("x", "state", *FULL)], ins=[("a", (-8, 8))])
    assert codes(chosen) == []


def test_shift_by_width_or_more():
    p = prog([("srai", 0, 0, 24), ("send", 0, 0), "end"], regs=[("x", "state", *FULL)])
    assert codes(p) == ["W0302"]
    q = prog([("ldi", 1, 30), ("sra", 0, 0, 1), ("send", 0, 0), "end"],
             regs=[("x", "state", *FULL)])
    assert codes(q) == ["W0302"]


def test_mixing_sat_and_wrap():
    p = prog([("rdin", 1, 0), ("adds", 2, 1, 1), ("mov", 3, 2), ("addi", 0, 3, 1),
              ("send", 0, 0), "end"], regs=[("x", "state", *FULL)], ins=[("a", (0, 10))])
    assert codes(p) == ["W0402"]


def test_cycle_budget():
    body = [("mulshr", 0, 0, 0, 4)] * 90 + [("send", 0, 0), "end"]
    p = prog(body, regs=[("x", "state", -16, 16)])
    assert worst_case_cycles(from_program(p, P)) == 90 * 3 + 2 + 1
    assert "W0501" in codes(p)
    # longest path, not the sum: a branch around the long part counts only once
    q = prog([("bz", 0, "skip")] + [("mulshr", 0, 0, 0, 4)] * 80 + ["skip:", "end"],
             regs=[("x", "state", -16, 16)])
    assert worst_case_cycles(from_program(q, P)) == 1 + 240 + 1


def test_two_sends_on_one_path():
    p = prog([("send", 0, 0), ("bz", 0, "skip"), ("send", 0, 0), "skip:", "end"],
             regs=[("x", "state", *FULL)])
    assert codes(p) == ["W0601"]
    q = prog([("bz", 0, "b"), ("send", 0, 0), "end", "b:", ("send", 0, 0), "end"],
             regs=[("x", "state", *FULL)])
    assert codes(q) == []


def test_object_and_program_agree():
    p = prog([("rdin", 1, 0), ("srai", 0, 1, 2, {"unrounded-shr"}), ("addi", 2, 3, 1),
              ("send", 0, 0), ("send", 0, 0), "end"],
             regs=[("x", "state", *FULL)], ins=[("a", (-8, 8))])
    obj = assemble(p, P)
    assert [d.code for d in lint_object(obj, P)] == codes(p)


def test_every_code_is_documented():
    from pathlib import Path
    path = Path(__file__).parents[2] / "docs" / "diagnostics.md"
    if not path.exists():
        pytest.skip("docs/diagnostics.md not written yet")
    doc = path.read_text()
    for code in CODES:
        assert code in doc, code


def test_store_outside_declared_range():
    regs = [("n", "state", 0, 7)]
    assert codes(prog([("ldi", 0, 9), ("send", 0, 0), "end"], regs=regs)) == ["W0403"]
    assert codes(prog([("ldi", 0, 7), ("send", 0, 0), "end"], regs=regs)) == []
    assert codes(prog([("rdin", 0, 0), ("send", 0, 0), "end"], regs=regs,
                      ins=[("a", (0, 100))])) == ["W0403"]
    assert codes(prog([("rdin", 0, 0), ("send", 0, 0), "end"], regs=regs,
                      ins=[("a", (0, 7))])) == []
