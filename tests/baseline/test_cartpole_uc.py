"""programs/cartpole.uc against its Python model ucc.fixedpoint.cartpole, bit for bit.

The program is compiled with ucc's front end and assembler, decoded with the VM's
loader (``vm.program.load_program``: the words, not the AST) and run one time step at a
time by a small straight-line evaluator built on the ISA table's semantics functions
and ``ucc.isa.kernels.Scalar`` (in strict mode: any overflow event fails the test).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ucc.fixedpoint import cartpole as fc
from ucc.isa.kernels import Scalar
from ucc.isa.table import ALU, BRANCH, END, JUMP, READ, SEND

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "programs" / "cartpole.uc"
REGS = ("x", "x_dot", "theta", "theta_dot", "seed", "fresh")
OUTS = ("theta", "theta_dot", "reward", "x", "x_dot")


@pytest.fixture(scope="module")
def prog():
    from ucc.frontend import compile_file
    from ucc.profile import default_profile
    from vm.program import load_program
    p = default_profile()
    obj = compile_file(str(SRC), p)
    return load_program(obj, p, str(SRC)), p


class Neuron:
    def __init__(self, prog, profile, regs):
        self.prog, self.p = prog, profile
        self.m = Scalar.for_profile(profile)
        self.R = [0] * profile.registers
        for idx, v in prog.init.items():
            self.R[idx] = v
        for k, v in regs.items():
            self.R[prog.reg_index[k]] = v
        self.cycles = 0

    def regs(self):
        return {k: self.R[self.prog.reg_index[k]] for k in REGS}

    def step(self, inputs):
        prog, m, R = self.prog, self.m, self.R
        acc = [0] * self.p.input_ports
        for k, v in inputs.items():
            acc[prog.inputs[k]] = v
        names = {i: n for n, i in prog.outputs.items()}
        out, pc, cycles = {}, 0, 0
        while pc < len(prog.ops):
            op = prog.ops[pc]
            cycles += op.cycles
            pc += 1
            if op.klass == ALU:
                v, ovf = m.bound(op.ins.sem(m, R[op.ra], R[op.rb], op.imm), op.ins.policy)
                assert not ovf, f"overflow at word {op.addr}: {prog.where(op.addr)}"
                R[op.rd] = v
            elif op.klass == BRANCH:
                if op.ins.sem(m, R[op.ra], R[op.rb], op.imm):
                    pc = op.target
            elif op.klass == JUMP:
                pc = op.target
            elif op.klass == READ:
                R[op.rd] = acc[op.port]
            elif op.klass == SEND:
                out[names[op.port].removesuffix("_out")] = R[op.ra]
            elif op.klass == END:
                break
            else:
                raise AssertionError(f"unexpected {op.ins.mnemonic}")
        self.cycles = max(self.cycles, cycles)
        return out


def test_fits_the_chip(prog):
    pr, p = prog
    assert len(pr.ops) <= p.program_words and pr.max_cycles <= p.cycle_budget
    assert set(REGS) <= set(pr.reg_index) and set(pr.inputs) == {"gate", "action", "restart", "hold"}


def test_first_step_and_gate(prog):
    pr, p = prog
    n = Neuron(pr, p, {"seed": 1})
    assert n.regs()["fresh"] == 1
    assert n.step({"gate": 0, "action": 1}) == {} and n.regs()["fresh"] == 1
    model = fc.neuron_step({**{k: 0 for k in REGS}, "seed": 1, "fresh": 1}, 1)
    assert n.step({"gate": 1, "action": 1}) == model["out"]
    assert n.regs() == model["regs"]


def test_trajectories_bit_exact(prog):
    """Long runs with random actions (several conventions for the action payload),
    through many failures and resets, plus random and extreme start states."""
    pr, p = prog
    rng = np.random.default_rng(11)
    for trial in range(6):
        regs = {"x": 0, "x_dot": 0, "theta": 0, "theta_dot": 0,
                "seed": int(rng.integers(0, 1 << 23)), "fresh": 1}
        if trial >= 3:   # random states, some near or past the thresholds
            regs.update(x=int(rng.integers(-9830, 9831)), x_dot=int(rng.integers(-20000, 20000)),
                        theta=int(rng.integers(-900, 900)),
                        theta_dot=int(rng.integers(-20000, 20000)), fresh=0)
        n = Neuron(pr, p, regs)
        fails = 0
        for t in range(400):
            a = int(rng.choice([0, 1, -1, 2]))
            model = fc.neuron_step(regs, a)
            got = n.step({"gate": 1, "action": a})
            assert got == model["out"], (trial, t, regs, a)
            regs = model["regs"]
            assert n.regs() == regs, (trial, t)
            fails += model["out"]["reward"] == -1
        assert fails >= 3
    assert n.cycles <= p.cycle_budget


def test_extreme_states_saturate_like_the_model(prog):
    pr, p = prog
    for st in [(16384, 65536, 2048, 65536), (-16384, -65536, -2048, -65536),
               (9830, 65536, 857, -65536), (0, 0, 1712, 65536)]:
        for a in (0, 1):
            regs = dict(zip(("x", "x_dot", "theta", "theta_dot"), st), seed=7, fresh=0)
            n = Neuron(pr, p, regs)
            assert n.step({"gate": 1, "action": a}) == fc.neuron_step(regs, a)["out"]


def test_restart_and_hold_bit_exact(prog):
    """`restart` starts a new episode at once; `hold` keeps a failed state for one step
    (the gymnasium environment's terminal observation) and resets at the next step."""
    pr, p = prog
    rng = np.random.default_rng(5)
    regs = {"x": 0, "x_dot": 0, "theta": 0, "theta_dot": 0, "seed": 99, "fresh": 1}
    n = Neuron(pr, p, regs)
    held = restarts = 0
    for t in range(600):
        a = int(rng.choice([0, 1]))
        restart = int(rng.random() < 0.02)
        hold = int(rng.random() < 0.5)
        model = fc.neuron_step(regs, a, restart=restart, hold=hold)
        got = n.step({"gate": 1, "action": a, "restart": restart, "hold": hold})
        assert got == model["out"], (t, regs, a, restart, hold)
        if hold and model["out"]["reward"] == -1:
            held += 1
            assert model["regs"]["fresh"] == 1
            assert abs(got["theta"]) > fc.TH_LIM or abs(got["x"]) > fc.X_LIM
        restarts += restart
        regs = model["regs"]
        assert n.regs() == regs, t
    assert held >= 3 and restarts >= 3
