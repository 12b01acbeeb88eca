"""Interval abstract interpretation over the forward-only CFG.

Every register holds an interval ``(lo, hi)``.  At entry, state registers and parameters
hold their declared range, temporaries the full state range; ``rdin`` gives the port's
declared range.  Each ALU instruction's *exact* result interval is computed from its
operands (for the many instructions monotone in each operand, by evaluating the ISA
table's own semantics function at the corners), then bounded by the instruction's
policy.  Conditional branches refine their operands on each edge (also through a
register holding a comparison result, e.g. ``slt t, x, y; bz t, L``).

The result (cached on the unit) is used by the overflow and shift checks.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ..isa.kernels import IVal, Magnitude, Scalar
from ..isa.table import ALU, BRANCH, READ
from .unit import Op, Unit

Interval = tuple[int, int]

# monotone in each operand separately: extremes lie at the corners of the operand box
CORNERS = {"add", "sub", "adds", "subs", "addm", "addi", "addsi", "neg", "mul", "mulm",
           "mulsh", "mulshr", "slli", "srai", "srari", "slt", "sle", "slti", "min", "max",
           "mov", "not", "ldi", "lui"}
REG_SHIFTS = {"sll", "sra", "srar"}
COMPARES = {"slt", "sle", "seq", "sne", "slti"}


@dataclass
class AState:
    regs: dict[int, Interval]
    facts: dict[int, tuple] = field(default_factory=dict)   # reg -> (mnemonic, a, b|None, imm)

    def copy(self) -> "AState":
        return AState(dict(self.regs), dict(self.facts))


@dataclass
class Result:
    before: list            # AState | None per address (+ end)
    exact: dict[int, Interval]   # addr -> exact (unbounded) result interval of an ALU op
    allowed: dict[int, Interval]  # addr -> range the destination may hold


def _bits(v: int) -> int:
    """Bits n such that v lies in [-2^n, 2^n - 1]."""
    return (v if v >= 0 else ~v).bit_length()


def _bitwise(mn: str, a: Interval, b: Interval) -> Interval:
    n = max(_bits(a[0]), _bits(a[1]), _bits(b[0]), _bits(b[1]))
    if a[0] >= 0 and b[0] >= 0:
        if mn == "and":
            return 0, min(a[1], b[1])
        if mn == "or":
            return max(a[0], b[0]), (1 << n) - 1
        return 0, (1 << n) - 1
    if mn == "and" and (a[0] >= 0 or b[0] >= 0):
        return 0, a[1] if a[0] >= 0 else b[1]
    return -(1 << n), (1 << n) - 1


def exact_interval(op: Op, a: Interval, b: Interval, m: Scalar, width: int) -> Interval:
    mn, i = op.ins.mnemonic, op.imm
    sem = op.ins.sem
    if mn in CORNERS or mn in REG_SHIFTS:
        bs = [b[0], b[1]]
        if mn in REG_SHIFTS:
            bs = [b[0], b[1]] if 0 <= b[0] and b[1] <= 31 else [0, 31]
        vals = [sem(m, x, y, i) for x in (a[0], a[1]) for y in bs]
        return min(vals), max(vals)
    if mn == "abs":
        if a[0] >= 0:
            return a
        if a[1] <= 0:
            return -a[1], -a[0]
        return 0, max(-a[0], a[1])
    if mn in ("seq", "sne"):
        return 0, 1
    if mn in ("and", "or", "xor"):
        return _bitwise(mn, a, b)
    if mn in ("andi", "ori", "xori"):
        return _bitwise(mn[:-1], a, (i, i))
    if mn == "zext":
        if a[0] >= 0 and a[1] < (1 << i):
            return a
        return 0, (1 << i) - 1          # (sh >= width: the mod policy wraps it back)
    if mn == "sext":
        if i == 0:
            return 0, 0
        lo, hi = -(1 << (i - 1)), (1 << (i - 1)) - 1
        return a if i >= width or (lo <= a[0] and a[1] <= hi) else (lo, hi)
    if mn in ("srl", "srli"):
        s = [i, i] if mn == "srli" else ([b[0], b[1]] if 0 <= b[0] and b[1] <= 31 else [0, 31])
        if a[0] >= 0:
            return a[0] >> s[1], a[1] >> s[0]
        return 0, m.mask >> s[0]
    return _by_kernel(op, a, b, m)


def _by_kernel(op: Op, a: Interval, b: Interval, m: Scalar) -> Interval:
    """The result interval of any other instruction's semantics function, by the
    interval kernel; anything where the kernel cannot bound it."""
    k = Magnitude(m.bits, m.imm_bits)
    try:
        r = op.ins.sem(k, IVal(k, *a), IVal(k, *b), op.imm)
    except (TypeError, ValueError):
        return m.lo, m.hi
    return (r.lo, r.hi) if isinstance(r, IVal) else (int(r), int(r))


def _refine(mn: str, x: Interval, y: Interval, taken: bool):
    """Refine (x, y) under ``x <mn> y`` (taken) or its negation; None if infeasible."""
    if not taken:
        mn = {"blt": "bge", "bge": "blt", "beq": "bne", "bne": "beq"}[mn]
    (xl, xh), (yl, yh) = x, y
    if mn == "blt":
        xh, yl = min(xh, yh - 1), max(yl, xl + 1)
    elif mn == "bge":
        xl, yh = max(xl, yl), min(yh, xh)
    elif mn == "beq":
        xl, xh = max(xl, yl), min(xh, yh)
        yl, yh = xl, xh
    else:  # bne: only shrinks against a single point
        if yl == yh:
            xl, xh = xl + (xl == yl), xh - (xh == yl)
        if xl == xh:
            yl, yh = yl + (yl == xl), yh - (yh == xl)
    if xl > xh or yl > yh:
        return None
    return (xl, xh), (yl, yh)


def _apply(s: AState, mn: str, ra: int | None, rb: int | None, imm: int | None,
           taken: bool) -> AState | None:
    """Refine state s under the condition ``ra <mn> rb`` (rb None: against imm)."""
    x = s.regs[ra]
    y = s.regs[rb] if rb is not None else (imm, imm)
    r = _refine(mn, x, y, taken)
    if r is None:
        return None
    out = s.copy()
    out.regs[ra] = r[0]
    if rb is not None and rb != ra:
        out.regs[rb] = r[1]
    return out


_BR = {"beq": ("beq", True), "bne": ("bne", True), "blt": ("blt", True),
       "bge": ("bge", True), "bz": ("beq", False), "bnz": ("bne", False),
       "bltz": ("blt", False), "bgez": ("bge", False)}
_CMP = {"slt": "blt", "slti": "blt", "seq": "beq", "sne": "bne"}


def _branch_edges(op: Op, s: AState, n: int):
    if op.ins.mnemonic not in _BR:             # a branch refined by nothing
        return [(op.addr + 1, s), (op.get("target"), s)]
    mn, two = _BR[op.ins.mnemonic]
    ra = op.get("ra")
    rb = op.get("rb") if two else None
    target = op.get("target")
    outs = {}
    for taken in (True, False):
        t = _apply(s, mn, ra, rb, 0, taken)
        # bz/bnz on a register holding a comparison: refine the compared registers too
        if t is not None and not two and mn in ("beq", "bne") and ra in s.facts:
            cmn, ca, cb, cimm = s.facts[ra]
            cond_true = (mn == "bne") == taken          # branch taken iff result != 0
            if cmn == "sle":   # a <= b  <=>  !(b < a)
                t = _apply(t, "blt", cb, ca, None, not cond_true) if cb is not None else t
            elif cmn in _CMP:
                t = _apply(t, _CMP[cmn], ca, cb, cimm, cond_true)
        outs[taken] = t
    return [(op.addr + 1, outs[False]), (target, outs[True])]


def _join(a: AState, b: AState) -> AState:
    regs = {k: (min(a.regs[k][0], b.regs[k][0]), max(a.regs[k][1], b.regs[k][1]))
            for k in a.regs}
    facts = {k: v for k, v in a.facts.items() if b.facts.get(k) == v}
    return AState(regs, facts)


def analyze(unit: Unit) -> Result:
    if "intervals" in unit.cache:
        return unit.cache["intervals"]
    from .unit import forward
    p = unit.profile
    m = Scalar.for_profile(p)
    mlo, mhi = p.state_range
    regs = {i: (mlo, mhi) for i in range(p.registers)}
    for r in unit.registers:
        if r.kind in ("state", "param") and 0 <= r.index < p.registers:
            regs[r.index] = (max(r.lo, mlo), min(r.hi, mhi))
    ports = {q.index: (max(q.lo, mlo), min(q.hi, mhi)) for q in unit.inputs}
    exact: dict[int, Interval] = {}
    allowed: dict[int, Interval] = {}
    n = len(unit.ops)

    def kill(s: AState, rd: int) -> None:
        s.facts = {k: v for k, v in s.facts.items()
                   if k != rd and v[1] != rd and v[2] != rd}

    def edges(op: Op, s: AState):
        k = op.ins.klass
        if k == BRANCH:
            return _branch_edges(op, s, n)
        out = s
        if k in (ALU, READ):
            out = s.copy()
            rd = op.get("rd")
            if k == READ:
                val = ports.get(op.get("pin"), (mlo, mhi))
            else:
                a = s.regs.get(op.get("ra"), (0, 0)) if op.get("ra") is not None else (0, 0)
                b = s.regs.get(op.get("rb"), (0, 0)) if op.get("rb") is not None else (0, 0)
                ex = exact_interval(op, a, b, m, p.state_bits)
                exact[op.addr] = ex
                dst = unit.reg(rd)
                allowed[op.addr] = (max(dst.lo, mlo), min(dst.hi, mhi)) \
                    if dst is not None and dst.kind in ("state", "param") else (mlo, mhi)
                pol = op.ins.policy
                if mlo <= ex[0] and ex[1] <= mhi:
                    val = ex
                elif pol == "sat" or pol == "exact":
                    val = (min(max(ex[0], mlo), mhi), max(min(ex[1], mhi), mlo))
                else:
                    val = (mlo, mhi)
            kill(out, rd)
            out.regs[rd] = val
            if op.ins.mnemonic in COMPARES and rd not in (op.get("ra"), op.get("rb")):
                out.facts[rd] = (op.ins.mnemonic, op.get("ra"), op.get("rb"), op.imm)
        return [(succ, out) for succ in op.successors(n)]

    before = forward(unit, AState(regs), None, _join, edges)
    res = Result(before, exact, allowed)
    unit.cache["intervals"] = res
    return res
