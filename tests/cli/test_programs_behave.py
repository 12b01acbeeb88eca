"""The programs do what their comments say, run word by word from the object (decoded
through the ISA table, executed with the table's semantics and policies)."""
import pytest

from tests.support.golden import ROOT
from ucc.backend.disasm import decode_all
from ucc.isa.kernels import Scalar
from ucc.isa.table import ALU, BRANCH, END, JUMP, READ, SEND
from ucc.profile import default_profile

frontend = pytest.importorskip("ucc.frontend")
P = default_profile()


class Neuron:
    def __init__(self, rel):
        self.obj = frontend.compile_file(str(ROOT / rel), P)
        self.code = decode_all(self.obj, P)
        self.regs = [0] * P.registers
        for r in self.obj.registers:
            self.regs[r.index] = r.init
        self.m = Scalar.for_profile(P)

    def reg(self, name):
        return self.regs[self.obj.register(name).index]

    def step(self, **inputs):
        acc = {self.obj.input(k).index: v for k, v in inputs.items()}
        sent, pc, r, m = {}, 0, self.regs, self.m
        while pc < len(self.code):
            ins, vals = self.code[pc]
            ops = dict(zip(ins.operands, vals))
            a, b = r[ops.get("ra", 0)], r[ops.get("rb", 0)]
            imm = next((ops[k] for k in ins.operands if k in ("simm", "uimm", "wimm", "hi", "sh")), 0)
            pc += 1
            if ins.klass == ALU:
                r[ops["rd"]] = m.bound(ins.sem(m, a, b, imm), ins.policy)[0]
            elif ins.klass == READ:
                r[ops["rd"]] = acc.get(ops["pin"], 0)
            elif ins.klass == SEND:
                sent[self.obj.outputs[ops["pout"]].name] = r[ops["ra"]]
            elif ins.klass == BRANCH and ins.sem(m, a, b, imm):
                pc = ops["target"]
            elif ins.klass == JUMP:
                pc = ops["target"]
            elif ins.klass == END:
                break
        return sent


def test_relay_stores_and_emits_when_gated():
    n = Neuron("programs/relay.uc")
    assert n.step(value=42) == {}                  # not gated: nothing happens
    assert n.step(value=42, store=1) == {}         # stored
    assert n.step(value=7) == {}                   # ungated input is ignored
    assert n.step(emit=1) == {"held_out": 42}
    assert n.step(value=9, store=1, emit=1) == {"held_out": 42}   # emits old, keeps new
    assert n.step(emit=1) == {"held_out": 9}


def test_gate_ring_of_nine_passes_one_spike_around():
    gates = [Neuron("programs/gate.uc") for _ in range(9)]
    gates[0].regs[gates[0].obj.register("kick").index] = 1
    spikes = [0] * 9          # spike of gate k delivered to gate k+1 next step
    fired = []
    for t in range(27):
        new = [bool(g.step(prev=spikes[(k - 1) % 9] * 64)) for k, g in enumerate(gates)]
        fired.append([k for k, f in enumerate(new) if f])
        spikes = [int(f) for f in new]
    assert fired == [[t % 9] for t in range(27)]
    # inhibition at G2 halts the chain
    g = Neuron("programs/gate.uc")
    assert g.step(prev=64, inhibit=-127) == {}
    assert g.step(prev=64) == {"fire": 1}


@pytest.mark.parametrize("num, den", [(4096, 4096), (4096, 2048), (-4096, 3000),
                                      (1234, 2049), (0, 3333), (-2000, 4095)])
def test_ratio_divides_by_newton(num, den):
    n = Neuron("programs/examples/ratio.uc")
    q = n.step(num=num, den=den)["q"]
    assert abs(q - num * 4096 / den) <= 3
