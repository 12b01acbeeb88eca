"""Disassembler round trip, fuzzed with hypothesis and driven by the ISA table: random
raw programs over every instruction and operand range -> words -> disasm -> compile
-> identical words."""
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from ucc.backend.assemble import assemble
from ucc.backend.disasm import disassemble
from ucc.diag import SOURCES
from ucc.lint import lint_object, lint_program
from ucc.ir import LoweredProgram, MInstr, Port, Register
from ucc.isa.encoding import operand_range
from ucc.isa.table import END, INSTRUCTIONS, JUMP
from ucc.profile import default_profile

frontend = pytest.importorskip("ucc.frontend")
P = default_profile()
# end/jmp only last: code after them must start at a label, which random code lacks;
# the compiler ends every program with 'end' (it appends one), so objects do too
BODY = [i for i in INSTRUCTIONS if i.klass not in (END, JUMP)]


@st.composite
def programs(draw):
    n = draw(st.integers(1, 24))
    n_state = draw(st.integers(0, 4))
    n_in = draw(st.integers(1, P.input_ports))
    n_out = draw(st.integers(1, P.output_ports))
    body = []
    addr = 0
    while addr < n:
        if addr + 2 < n and draw(st.integers(0, 5)) == 0:
            # a mid-program end/jmp: the word after it must be a branch target
            body.append(MInstr("bz", [draw(st.integers(0, P.registers - 1)), addr + 2]))
            stop = draw(st.sampled_from(["end", "jmp"]))
            body.append(MInstr(stop, [draw(st.integers(addr + 2, n))] if stop == "jmp" else []))
            addr += 2
            continue
        ins = draw(st.sampled_from(BODY))
        args = []
        for k in ins.operands:
            lo, hi = operand_range(k, P)
            if k == "target":
                lo, hi = addr + 1, n
            elif k == "pin":
                hi = n_in - 1
            elif k == "pout":
                hi = n_out - 1
            args.append(draw(st.integers(lo, hi)))
        body.append(MInstr(ins.mnemonic, args))
        addr += 1
    body.append(MInstr("end", []))
    regs = []
    for i in range(n_state):
        lo = draw(st.integers(-100, 0))
        hi = draw(st.integers(0, 100))
        kind = draw(st.sampled_from(["state", "param"]))
        regs.append(Register(f"s{i}", i, kind, lo, hi, draw(st.integers(lo, hi))))
    return LoweredProgram(
        "fuzz", "fuzz.uc", regs,
        [Port(f"a{i}", i, "in", *P.payload_range) for i in range(n_in)],
        [Port(f"o{i}", i, "out", *P.payload_range) for i in range(n_out)], body)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(programs())
def test_disasm_compiles_back_to_identical_words(tmp_path_factory, prog):
    obj = assemble(prog, P)
    # lint never crashes, and sees the same program in the object as in the IR
    assert [d.code for d in lint_object(obj, P)] == [d.code for d in lint_program(prog, P)]
    text = disassemble(obj, P, "fuzz.ucx")
    path = str(tmp_path_factory.getbasetemp() / "fuzz_dis.uc")
    SOURCES.add(path, text)
    again = frontend.compile_file(path, P, source=text)
    assert again.words == obj.words, text
    assert [(r.name, r.index, r.kind, r.lo, r.hi, r.init) for r in again.registers
            if r.kind in ("state", "param")] == \
        [(r.name, r.index, r.kind, r.lo, r.hi, r.init) for r in obj.registers]
