"""W0401: possible overflow, by interval analysis over declared widths and ranges;
W0403: a value that may lie outside a state register's declared range is stored there.

A ``wrap`` or ``sat`` instruction warns when its exact result interval exceeds the
range of its destination: the declared range of a state register, the full state
width for a temporary.  ``mod`` instructions are intended wraps and never warn;
``exact`` instructions cannot overflow.
"""
from __future__ import annotations

from ..analysis.intervals import analyze
from ..analysis.unit import Unit
from ..codes import emitted_by

CODES = emitted_by(__name__)        # W0401, W0403: summaries in ucc/codes.py


def check(unit: Unit):
    res = analyze(unit)
    yield from _stores(unit, res)
    for op in unit.ops:
        if op.ins.policy not in ("wrap", "sat") or op.addr not in res.exact:
            continue
        (lo, hi), (alo, ahi) = res.exact[op.addr], res.allowed[op.addr]
        if alo <= lo and hi <= ahi:
            continue
        rd = op.get("rd")
        what = f"the range of {unit.reg_name(rd)} ({alo}..{ahi})"
        if not unit.is_declared(rd):
            what = f"the {unit.profile.state_bits}-bit state range"
        how = ("it wraps around" if op.ins.policy == "wrap"
               else "it saturates at the state limits")
        if op.ins.policy == "sat" and unit.is_declared(rd) and \
                (alo, ahi) != unit.profile.state_range:
            how = "it saturates at the state limits, not at the declared range"
        yield unit.warning(
            "W0401", f"possible overflow in '{op.ins.mnemonic}': the result may be "
                     f"{lo}..{hi}, outside {what}", op.span,
            f"{op.ins.mnemonic} is '{op.ins.policy}': {how}",
            "narrow the operands' declared ranges, clamp with min/max, or use a 'mod' "
            "instruction (mod_add, mod_mul) if the wrap is intended")


def _stores(unit: Unit, res):
    """Moves, loads, selects and reads (policy 'exact', and rdin) into a state register
    whose declared range the value may leave: the range is a promise lint relies on."""
    from ..isa.table import ALU, READ
    for op in unit.ops:
        rd = op.get("rd")
        dst = unit.reg(rd) if rd is not None else None
        if dst is None or dst.kind != "state" or res.before[op.addr] is None:
            continue
        if op.ins.klass == READ:
            port = next((p for p in unit.inputs if p.index == op.get("pin")), None)
            lo, hi = (port.lo, port.hi) if port else unit.profile.payload_range
        elif op.ins.klass == ALU and op.ins.policy == "exact" and op.addr in res.exact:
            lo, hi = res.exact[op.addr]
        else:
            continue
        if dst.lo <= lo and hi <= dst.hi:
            continue
        yield unit.warning(
            "W0403", f"'{op.ins.mnemonic}' may store {lo}..{hi} in {unit.reg_name(rd)}, "
                     f"outside its declared range {dst.lo}..{dst.hi}", op.span,
            "clamp the value (min/max), or widen the declaration")
