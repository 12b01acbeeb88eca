"""W0601: two sends on one output port on one path (only the last payload arrives)."""
from __future__ import annotations

from ..isa.table import SEND
from ..analysis.unit import Op, Unit, forward
from ..codes import emitted_by

CODES = emitted_by(__name__)        # W0601: summaries in ucc/codes.py


def check(unit: Unit):
    def step(op: Op, s: frozenset) -> frozenset:
        return s | {op.get("pout")} if op.ins.klass == SEND else s

    before = forward(unit, frozenset(), step, lambda a, b: a | b)
    names = {p.index: p.name for p in unit.outputs}
    for op in unit.ops:
        s = before[op.addr]
        if s is not None and op.ins.klass == SEND and op.get("pout") in s:
            port = op.get("pout")
            yield unit.warning(
                "W0601", f"output port '{names.get(port, port)}' may be sent twice in one "
                         "time step", op.span,
                "sending twice on one port in a step keeps only the last payload")
