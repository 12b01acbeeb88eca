"""W0101-W0104: declared input ports, state registers, parameters and output ports
never used."""
from __future__ import annotations

from ..isa.table import READ, SEND
from ..analysis.unit import Unit
from ..codes import emitted_by

CODES = emitted_by(__name__)        # W0101, W0102, W0103, W0104: summaries in ucc/codes.py


def check(unit: Unit):
    read_ports = {op.get("pin") for op in unit.ops if op.ins.klass == READ}
    sent_ports = {op.get("pout") for op in unit.ops if op.ins.klass == SEND}
    used_regs = {v for op in unit.ops for k, v in zip(op.ins.operands, op.args)
                 if k in ("rd", "ra", "rb")}
    read_regs = {v for op in unit.ops for v in op.reads}
    for p in unit.inputs:
        if p.index not in read_ports:
            yield unit.warning("W0101", f"input port '{p.name}' is never read", p.span,
                               "remove it, or read it with rdin")
    for r in unit.registers:
        if r.kind == "state" and r.index not in used_regs:
            yield unit.warning("W0102", f"state register '{r.name}' is never used", r.span)
        elif r.kind == "param" and r.index not in read_regs:
            yield unit.warning("W0103", f"parameter '{r.name}' is never read", r.span)
    for p in unit.outputs:
        if p.index not in sent_ports:
            yield unit.warning("W0104", f"output port '{p.name}' is never sent on", p.span,
                               "remove it, or send on it with send(port, value)")
