"""Run-time faults: an overflow under --strict, or a program over its cycle budget."""
from __future__ import annotations


class VMFault(Exception):
    """Stops a run; names the population, neuron, agent, program line and step."""

    def __init__(self, kind: str, pop: str, neuron: int, agent: int, step: int, addr: int,
                 where: str, detail: str):
        self.kind, self.pop, self.neuron, self.agent = kind, pop, neuron, agent
        self.step, self.addr, self.where, self.detail = step, addr, where, detail
        super().__init__(self.render())

    def key(self) -> tuple:
        return (self.kind, self.pop, self.neuron, self.agent, self.step, self.addr,
                self.detail)

    def render(self) -> str:
        return (f"run-time fault: {self.detail} in population '{self.pop}' neuron "
                f"{self.neuron} (agent {self.agent}) at step {self.step}\n"
                f"  --> {self.where} (word {self.addr})")


def fault_from(kind: str, ps, neuron: int, agent: int, step: int, addr: int, prof
               ) -> VMFault:
    prog = ps.prog
    op = prog.ops[addr]
    names = prog.reg_names()
    if kind == "overflow":
        reg = names.get(op.rd, f"r{op.rd}")
        detail = (f"overflow ({op.ins.policy}) writing register '{reg}' in "
                  f"'{op.ins.mnemonic}'")
    else:
        detail = f"cycle budget of {prof.cycle_budget} exceeded"
    return VMFault(kind, ps.pop.name, neuron, agent, step, addr, prog.where(addr), detail)
