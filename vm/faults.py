"""Run-time faults: an overflow under --strict, a program over its cycle budget, or (under
--strict) an accumulator outside its input port's declared range."""
from __future__ import annotations

from ucc.isa.table import READ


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


# A "port" fault's ``addr`` as the engines report it: PORT_CODE * value + port (the value
# the neuron's step began with, the port's index); port_fault_parts takes it apart.
PORT_CODE = 256


def port_fault_code(value: int, port: int) -> int:
    """What an engine reports for a "port" fault: the value and the port in one int."""
    return value * PORT_CODE + port               # (also on numpy arrays of values)


def port_fault_parts(code: int) -> tuple[int, int]:
    """(value, port) of :func:`port_fault_code` (floor division: negative values too)."""
    return code // PORT_CODE, code % PORT_CODE


def fault_from(kind: str, ps, neuron: int, agent: int, step: int, addr: int, prof
               ) -> VMFault:
    """The fault an engine found: ``kind`` "overflow" or "cycles" at word ``addr``, or
    "port" with ``addr`` the :func:`port_fault_code` (the fault then names the first word
    that reads the port, or -1 when none does)."""
    prog = ps.prog
    if kind == "port":
        value, q = port_fault_parts(addr)
        port = next(p for p in prog.obj.inputs if p.index == q)
        detail = (f"input port '{port.name}' holds {value}, outside its declared range "
                  f"{port.lo}..{port.hi}")
        reads = [op.addr for op in prog.ops if op.klass == READ and op.port == q]
        at = reads[0] if reads else -1
        where = prog.where(at) if reads else f"{prog.path}: input port '{port.name}'"
        return VMFault(kind, ps.pop.name, neuron, agent, step, at, where, detail)
    op = prog.ops[addr]
    names = prog.reg_names()
    if kind == "overflow":
        reg = names.get(op.rd, f"r{op.rd}")
        detail = (f"overflow ({op.ins.policy}) writing register '{reg}' in "
                  f"'{op.ins.mnemonic}'")
    else:
        detail = f"cycle budget of {prof.cycle_budget} exceeded"
    return VMFault(kind, ps.pop.name, neuron, agent, step, addr, prog.where(addr), detail)
