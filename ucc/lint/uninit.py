"""W0201: a temporary (a register that is neither state nor parameter) read before it
is written on some path through this time step's program."""
from __future__ import annotations

from ..analysis.unit import Op, Unit, forward
from ..codes import emitted_by

CODES = emitted_by(__name__)        # W0201: summaries in ucc/codes.py


def check(unit: Unit):
    declared = frozenset(r.index for r in unit.registers if r.kind in ("state", "param"))

    def step(op: Op, s: frozenset) -> frozenset:
        rd = op.get("rd")
        return s | {rd} if rd is not None else s

    before = forward(unit, declared, step, lambda a, b: a & b)
    for op in unit.ops:
        s = before[op.addr]
        if s is None:
            continue
        for r in dict.fromkeys(op.reads):
            if r not in s:
                yield unit.warning(
                    "W0201", f"{unit.reg_name(r)} is read before it is written on some path",
                    op.span, "temporaries start each step with whatever the last step left; "
                    "declare it as state if that is the intent")
