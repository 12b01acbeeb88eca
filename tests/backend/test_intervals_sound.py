"""The interval analysis is sound: running random programs on random inputs within the
declared ranges, every register value seen before an instruction lies in the interval
lint computed for it (and every exact ALU result in its exact interval)."""
from hypothesis import given, settings, strategies as st

from ucc.ir import LoweredProgram, MInstr, Port, Register
from ucc.isa.encoding import operand_range
from ucc.isa.kernels import Scalar
from ucc.isa.table import ALU, BRANCH, END, INSTRUCTIONS, JUMP, READ
from ucc.analysis.intervals import analyze
from ucc.analysis.unit import from_program
from ucc.profile import default_profile

P = default_profile()
M = Scalar.for_profile(P)
OPS = [i for i in INSTRUCTIONS if i.klass in (ALU, BRANCH, READ)]
small = st.integers(-300, 300)


@st.composite
def cases(draw):
    n = draw(st.integers(1, 16))
    body = []
    for addr in range(n):
        ins = draw(st.sampled_from(OPS))
        args = []
        for k in ins.operands:
            lo, hi = operand_range(k, P)
            if k == "target":
                lo, hi = addr + 1, n
            elif k in ("rd", "ra", "rb"):
                hi = 5
            elif k == "pin":
                hi = 1
            elif k in ("simm", "wimm", "uimm"):
                v = draw(small | st.integers(lo, hi))
                args.append(min(abs(v), hi) if k == "uimm" else v)
                continue
            args.append(draw(st.integers(lo, hi)))
        body.append(MInstr(ins.mnemonic, args))
    body.append(MInstr("end", []))
    regs = []
    for i in range(3):
        lo, hi = sorted((draw(small), draw(small)))
        regs.append(Register(f"s{i}", i, "state", lo, hi, lo))
    ports = []
    for i in range(2):
        lo, hi = sorted((draw(small), draw(small)))
        ports.append(Port(f"a{i}", i, "in", lo, hi))
    prog = LoweredProgram("s", "s.uc", regs, ports, [Port("o", 0, "out", 0, 0)], body)
    init = [draw(st.integers(r.lo, r.hi)) for r in regs] + \
        [draw(st.integers(*P.state_range)) for _ in range(P.registers - 3)]
    inputs = [draw(st.integers(p.lo, p.hi)) for p in ports]
    return prog, init, inputs


@settings(max_examples=300, deadline=None)
@given(cases())
def test_intervals_contain_every_concrete_value(case):
    prog, regs, inputs = case
    unit = from_program(prog, P)
    res = analyze(unit)
    pc = 0
    while pc < len(unit.ops):
        op = unit.ops[pc]
        state = res.before[pc]
        assert state is not None, f"reached {pc}, which the analysis calls unreachable"
        for i, v in enumerate(regs):
            lo, hi = state.regs[i]
            assert lo <= v <= hi, (pc, i, v, (lo, hi))
        ops = dict(zip(op.ins.operands, op.args))
        a, b = regs[ops.get("ra", 0)], regs[ops.get("rb", 0)]
        imm = op.imm or 0
        pc += 1
        if op.ins.klass == ALU:
            exact = op.ins.sem(M, a, b, imm)
            lo, hi = res.exact[op.addr]
            assert lo <= exact <= hi, (op.ins.mnemonic, a, b, imm, exact, (lo, hi))
            regs[ops["rd"]] = M.bound(exact, op.ins.policy)[0]
        elif op.ins.klass == READ:
            regs[ops["rd"]] = inputs[ops["pin"]]
        elif op.ins.klass == BRANCH and op.ins.sem(M, a, b, imm):
            pc = ops["target"]
        elif op.ins.klass in (JUMP, END):
            break
