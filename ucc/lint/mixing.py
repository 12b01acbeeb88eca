"""W0402: saturating and wrapping arithmetic mixed on one value.

A value produced by a saturating add/subtract (``adds subs addsi``) and then consumed by
a wrapping one (``add sub addi neg``), or the other way round, in one dependence chain
(``mov`` passes a value through).  Such a chain neither wraps consistently nor saturates
consistently: pick one.
"""
from __future__ import annotations

from ..analysis.unit import Op, Unit, forward
from ..codes import emitted_by

CODES = emitted_by(__name__)        # W0402: summaries in ucc/codes.py

SAT = frozenset({"adds", "subs", "addsi"})
WRAP = frozenset({"add", "sub", "addi", "neg"})


def _family(mn: str) -> str | None:
    return "sat" if mn in SAT else "wrap" if mn in WRAP else None


def check(unit: Unit):
    empty: dict[int, frozenset] = {}

    def step(op: Op, s: dict) -> dict:
        rd = op.get("rd")
        if rd is None:
            return s
        out = dict(s)
        fam = _family(op.ins.mnemonic)
        if op.ins.mnemonic == "mov":
            out[rd] = s.get(op.get("ra"), frozenset())
        else:
            out[rd] = frozenset({fam}) if fam else frozenset()
        return out

    def join(a: dict, b: dict) -> dict:
        return {k: a.get(k, frozenset()) | b.get(k, frozenset()) for k in set(a) | set(b)}

    before = forward(unit, empty, step, join)
    for op in unit.ops:
        s = before[op.addr]
        fam = _family(op.ins.mnemonic)
        if s is None or fam is None:
            continue
        other = "wrap" if fam == "sat" else "sat"
        for r in dict.fromkeys(op.reads):
            if other in s.get(r, ()):
                yield unit.warning(
                    "W0402", f"{'saturating' if fam == 'sat' else 'wrapping'} "
                             f"'{op.ins.mnemonic}' uses {unit.reg_name(r)}, which a "
                             f"{'wrapping' if fam == 'sat' else 'saturating'} instruction "
                             "produced", op.span,
                    "mixing saturating and wrapping arithmetic on one value: use "
                    "sat_add/sat_sub or + and - throughout the chain")
