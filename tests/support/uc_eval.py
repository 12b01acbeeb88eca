"""A tiny evaluator of lowered programs with the ISA semantics (for front-end tests).

Runs a LoweredProgram's body once (one time step): forward branches, ``Instr.sem`` with
``ucc.isa.kernels.Scalar`` and each instruction's overflow policy.  The real VM lives in
vm/; this one exists so front-end tests do not depend on it.
"""
from __future__ import annotations

from ucc.frontend import lower_file
from ucc.ir import Label, MInstr
from ucc.isa.kernels import Scalar
from ucc.isa.table import BY_NAME


def run(prog, profile, regs: dict[str, int] | None = None,
        inputs: dict[str, int] | None = None, max_steps: int = 100000):
    m = Scalar.for_profile(profile)
    r = [0] * profile.registers
    for reg in prog.registers:
        r[reg.index] = reg.init
    byname = {reg.name: reg.index for reg in prog.registers}
    for k, v in (regs or {}).items():
        r[byname[k]] = v
    acc = [0] * profile.input_ports
    for p in prog.inputs:
        acc[p.index] = (inputs or {}).get(p.name, 0)
    body = [it for it in prog.body]
    labels = {}
    code: list[MInstr] = []
    for it in body:
        if isinstance(it, Label):
            labels[it.name] = len(code)
        else:
            code.append(it)
    sent: dict[int, int] = {}
    traces: dict[int, int] = {}
    pc = 0
    steps = 0
    while pc < len(code):
        steps += 1
        assert steps < max_steps
        mi = code[pc]
        ins = BY_NAME[mi.mnemonic]
        ops = dict(zip(ins.operands, mi.args))
        a = r[ops["ra"]] if "ra" in ops else 0
        b = r[ops["rb"]] if "rb" in ops else 0
        i = next((ops[k] for k in ("simm", "uimm", "wimm", "hi", "sh") if k in ops), 0)
        pc += 1
        if ins.klass == "alu":
            r[ops["rd"]] = m.bound(ins.sem(m, a, b, i), ins.policy)[0]
        elif ins.klass == "branch":
            if ins.sem(m, a, b, i):
                pc = labels[ops["target"]]
        elif ins.klass == "jump":
            pc = labels[ops["target"]]
        elif ins.klass == "read":
            r[ops["rd"]] = acc[ops["pin"]]
        elif ins.klass == "send":
            sent[ops["pout"]] = a
        elif ins.klass == "trace":
            traces[ops["tr"]] = a
        elif ins.klass == "end":
            break
    state = {reg.name: r[reg.index] for reg in prog.registers}
    outs = {p.name: sent[p.index] for p in prog.outputs if p.index in sent}
    return state, outs, traces


def run_source(path: str, source: str, profile, regs=None, inputs=None):
    return run(lower_file(path, profile, source), profile, regs, inputs)
