"""W0401: possible overflow, by interval analysis over declared widths and ranges.

A ``wrap`` or ``sat`` instruction warns when its exact result interval exceeds the
range of its destination: the declared range of a state register, the full state
width for a temporary.  ``mod`` instructions are intended wraps and never warn;
``exact`` instructions cannot overflow.
"""
from __future__ import annotations

from .intervals import analyze
from .unit import Unit

CODES = {"W0401": "possible overflow: result may exceed the destination's range"}


def check(unit: Unit):
    res = analyze(unit)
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
