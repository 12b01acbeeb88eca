"""W0301: an unrounded signed right shift (``a >> n``) whose operand may be negative;
W0302: a shift by the state width or more."""
from __future__ import annotations

from ..isa.table import G_SHIFT
from ..analysis.intervals import analyze
from ..analysis.unit import Unit
from ..codes import emitted_by

CODES = emitted_by(__name__)        # W0301, W0302: summaries in ucc/codes.py


def check(unit: Unit):
    res = analyze(unit)
    width = unit.profile.state_bits
    for op in unit.ops:
        s = res.before[op.addr]
        if s is None:
            continue
        if "unrounded-shr" in op.flags:
            ra = op.get("ra")
            lo = s.regs.get(ra, (0, 0))[0] if ra is not None else 0
            if lo < 0:
                yield unit.warning(
                    "W0301", "signed right shift rounds toward -inf; say shr_floor or "
                             "shr_round", op.span,
                    f"the shifted value may be as low as {lo}",
                    "shr_floor(a, n) keeps this rounding and silences the warning; "
                    "shr_round(a, n) rounds to nearest")
        if op.ins.group != G_SHIFT:
            continue
        if op.ins.imm_kind == "sh":
            amt = (op.imm, op.imm)
        else:
            amt = s.regs.get(op.get("rb"), (0, 31))
            if not (0 <= amt[0] and amt[1] <= 31):
                continue
        if amt[0] >= width:
            yield unit.warning(
                "W0302", f"'{op.ins.mnemonic}' shifts by {amt[0]}"
                         f"{'' if amt[0] == amt[1] else f'..{amt[1]}'}, at least the "
                         f"{width}-bit state width", op.span,
                "the result is defined (0, or -1 for a negative arithmetic shift) but "
                "is rarely what was meant")
