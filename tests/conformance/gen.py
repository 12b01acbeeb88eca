"""Generate the per-opcode conformance cases in tests/conformance/<mnemonic>.json.

This is an *independent oracle*: every expected value below is computed from the
documented meaning of the instruction (docs/isa.md, the ISA table's one-line docs) with
plain Python integers.  It deliberately does not import the ISA table's semantics
functions, so a wrong semantics function makes tests/conformance fail.

    python tests/conformance/gen.py          # rewrite the JSON files
    python tests/conformance/gen.py --check  # exit 1 if they are stale

Widths are the loihi2 profile's: 24-bit state, 16-bit short immediates, 22-bit wide
immediate, 5-bit shift immediates, 7-bit signed traces, 16 registers, 8 ports.
"""
from __future__ import annotations

import json
import random
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
W = 24                      # state width
LO, HI = -(1 << (W - 1)), (1 << (W - 1)) - 1
IMM, WIMM, SH = 16, 22, 5
TRACE_LO, TRACE_HI = -64, 63
NREG, NPORT, NTRACE = 16, 8, 3
CASES = 24


def to_u(v: int) -> int:
    """The W-bit two's-complement bit pattern of v (as an unsigned number)."""
    return v % (1 << W)


def to_s(u: int) -> int:
    """The signed value of a W-bit pattern."""
    u %= 1 << W
    return u - (1 << W) if u >= (1 << (W - 1)) else u


def fits(v: int) -> bool:
    return LO <= v <= HI


def wrap(v):        # two's complement wrap-around; an overflow event when v did not fit
    return to_s(v), not fits(v)


def sat(v):         # saturation; an event when clipped
    r = min(max(v, LO), HI)
    return r, r != v


def mod(v):         # intended wrap-around: never an event
    return to_s(v), False


def exact(v):
    assert fits(v), v
    return v, False


def floor_div_pow2(v: int, s: int) -> int:
    return v // (2 ** s)


def round_div_pow2(v: int, s: int) -> int:
    """floor(v / 2^s + 1/2), ties toward +infinity."""
    return (2 * v + 2 ** s) // (2 ** (s + 1))


def sext(a: int, n: int) -> int:
    if n == 0:
        return 0
    if n >= W:
        return a
    low = to_u(a) % (2 ** n)
    return low - 2 ** n if low >= 2 ** (n - 1) else low


# mnemonic -> (operand kinds, function of (a, b, i) -> (value, event))
ALU = {
    "add":    ("rd ra rb", lambda a, b, i: wrap(a + b)),
    "sub":    ("rd ra rb", lambda a, b, i: wrap(a - b)),
    "adds":   ("rd ra rb", lambda a, b, i: sat(a + b)),
    "subs":   ("rd ra rb", lambda a, b, i: sat(a - b)),
    "addm":   ("rd ra rb", lambda a, b, i: mod(a + b)),
    "addi":   ("rd ra simm", lambda a, b, i: wrap(a + i)),
    "addsi":  ("rd ra simm", lambda a, b, i: sat(a + i)),
    "neg":    ("rd ra", lambda a, b, i: wrap(-a)),
    "abs":    ("rd ra", lambda a, b, i: sat(a if a >= 0 else -a)),
    "mul":    ("rd ra rb", lambda a, b, i: wrap(a * b)),
    "mulm":   ("rd ra rb", lambda a, b, i: mod(a * b)),
    "mulsh":  ("rd ra rb sh", lambda a, b, i: sat(floor_div_pow2(a * b, i))),
    "mulshr": ("rd ra rb sh", lambda a, b, i: sat(round_div_pow2(a * b, i))),
    "and":    ("rd ra rb", lambda a, b, i: exact(to_s(to_u(a) & to_u(b)))),
    "or":     ("rd ra rb", lambda a, b, i: exact(to_s(to_u(a) | to_u(b)))),
    "xor":    ("rd ra rb", lambda a, b, i: exact(to_s(to_u(a) ^ to_u(b)))),
    "not":    ("rd ra", lambda a, b, i: exact(to_s((1 << W) - 1 - to_u(a)))),
    "andi":   ("rd ra uimm", lambda a, b, i: exact(to_s(to_u(a) & i))),
    "ori":    ("rd ra uimm", lambda a, b, i: mod(to_s(to_u(a) | i))),
    "xori":   ("rd ra uimm", lambda a, b, i: mod(to_s(to_u(a) ^ i))),
    "zext":   ("rd ra sh", lambda a, b, i: mod(a if i >= W else to_u(a) % (2 ** i))),
    "sext":   ("rd ra sh", lambda a, b, i: mod(sext(a, i))),
    "sll":    ("rd ra rb", lambda a, b, i: wrap(a * 2 ** (to_u(b) % 32))),
    "srl":    ("rd ra rb", lambda a, b, i: mod(to_u(a) // 2 ** (to_u(b) % 32))),
    "sra":    ("rd ra rb", lambda a, b, i: exact(floor_div_pow2(a, to_u(b) % 32))),
    "srar":   ("rd ra rb", lambda a, b, i: sat(round_div_pow2(a, to_u(b) % 32))),
    "slli":   ("rd ra sh", lambda a, b, i: wrap(a * 2 ** i)),
    "srli":   ("rd ra sh", lambda a, b, i: mod(to_u(a) // 2 ** i)),
    "srai":   ("rd ra sh", lambda a, b, i: exact(floor_div_pow2(a, i))),
    "srari":  ("rd ra sh", lambda a, b, i: sat(round_div_pow2(a, i))),
    "slt":    ("rd ra rb", lambda a, b, i: exact(int(a < b))),
    "sle":    ("rd ra rb", lambda a, b, i: exact(int(a <= b))),
    "seq":    ("rd ra rb", lambda a, b, i: exact(int(a == b))),
    "sne":    ("rd ra rb", lambda a, b, i: exact(int(a != b))),
    "slti":   ("rd ra simm", lambda a, b, i: exact(int(a < i))),
    "min":    ("rd ra rb", lambda a, b, i: exact(a if a < b else b)),
    "max":    ("rd ra rb", lambda a, b, i: exact(a if a > b else b)),
    "mov":    ("rd ra", lambda a, b, i: exact(a)),
    "ldi":    ("rd wimm", lambda a, b, i: exact(i)),
    "lui":    ("rd hi", lambda a, b, i: mod(i * 2 ** IMM)),
}

BRANCH = {
    "beq":  ("ra rb target", lambda a, b: a == b),
    "bne":  ("ra rb target", lambda a, b: a != b),
    "blt":  ("ra rb target", lambda a, b: a < b),
    "bge":  ("ra rb target", lambda a, b: a >= b),
    "bz":   ("ra target", lambda a, b: a == 0),
    "bnz":  ("ra target", lambda a, b: a != 0),
    "bltz": ("ra target", lambda a, b: a < 0),
    "bgez": ("ra target", lambda a, b: a >= 0),
}

EDGE = [LO, HI, 0, -1, 1, LO + 1, HI - 1, 1 << 12, -(1 << 12), 0x5555, -0x5556, 255, 1 << 22]
IMM_RANGE = {"simm": (-(1 << (IMM - 1)), (1 << (IMM - 1)) - 1), "uimm": (0, (1 << IMM) - 1),
             "wimm": (-(1 << (WIMM - 1)), (1 << (WIMM - 1)) - 1), "hi": (0, (1 << (W - IMM)) - 1),
             "sh": (0, (1 << SH) - 1)}
MARK = 15      # register the harness sets to 1 on the fall-through path


def value(rng: random.Random, k: int) -> int:
    if k < len(EDGE):
        return EDGE[k]
    return rng.choice([rng.randint(LO, HI), rng.randint(-300, 300), rng.choice(EDGE)])


def imm_value(rng, kind, k):
    lo, hi = IMM_RANGE[kind]
    edges = [lo, hi, 0, 1, (lo + hi) // 2] + ([-1] if lo < 0 else []) + \
        ([23, 24, 31, 12] if kind == "sh" else [])
    return edges[k % len(edges)] if k < 2 * len(edges) and k % 2 == 0 else rng.randint(lo, hi)


def regs_for(rng):
    return [rng.choice([0, rng.randint(LO, HI)]) for _ in range(NREG)]


def cases_for(mn: str) -> list[dict]:
    rng = random.Random(mn)
    out = []
    for k in range(CASES):
        regs = regs_for(rng)
        regs[MARK] = 0
        acc = [0] * NPORT
        c = {"regs": None, "inputs": acc}
        if mn in ALU:
            kinds, fn = ALU[mn]
            rd, ra, rb = rng.randrange(NREG - 1), rng.randrange(NREG - 1), rng.randrange(NREG - 1)
            if k % 5 == 4:
                ra = rb                       # same register for both sources
            a, b = value(rng, k), value(rng, (k * 7 + 3) % (CASES + 6))
            regs[ra] = a
            regs[rb] = b if ra != rb else a
            b = regs[rb]
            imm = 0
            args = []
            for kind in kinds.split():
                if kind == "rd":
                    args.append(rd)
                elif kind == "ra":
                    args.append(ra)
                elif kind == "rb":
                    args.append(rb)
                else:
                    imm = imm_value(rng, kind, k)
                    args.append(imm)
            v, event = fn(a, b, imm)
            assert fits(v), (mn, a, b, imm, v)
            final = list(regs)
            final[rd] = v
            c.update(program=[[mn, *args], ["end"]], regs=regs, expect_regs=final,
                     overflow_events=int(event))
        elif mn in BRANCH:
            kinds, fn = BRANCH[mn]
            ra, rb = rng.randrange(NREG - 1), rng.randrange(NREG - 1)
            a = value(rng, k)
            b = a if k % 3 == 0 else value(rng, (k * 5 + 1) % (CASES + 6))
            if mn in ("bz", "bnz", "bltz", "bgez") and k % 4 == 0:
                a = 0
            regs[ra] = a
            if "rb" in kinds:
                regs[rb] = b
            b = regs[rb]
            a = regs[ra]
            args = [ra, rb, 2] if "rb" in kinds else [ra, 2]
            taken = fn(a, b)
            final = list(regs)
            final[MARK] = 0 if taken else 1
            c.update(program=[[mn, *args], ["ldi", MARK, 1], ["end"]], regs=regs,
                     expect_regs=final, taken=bool(taken), overflow_events=0)
        elif mn == "jmp":
            final = list(regs)
            c.update(program=[["jmp", 2], ["ldi", MARK, 1], ["end"]], regs=regs,
                     expect_regs=final, taken=True, overflow_events=0)
        elif mn in ("nop", "end"):
            final = list(regs)
            if mn == "nop":
                final[MARK] = 1
            c.update(program=[[mn], ["ldi", MARK, 1], ["end"]], regs=regs, expect_regs=final,
                     overflow_events=0)
        elif mn == "rdin":
            rd, pin = rng.randrange(NREG - 1), rng.randrange(NPORT)
            acc = [value(rng, (k + j) % CASES) for j in range(NPORT)]
            final = list(regs)
            final[rd] = acc[pin]
            c.update(program=[["rdin", rd, pin], ["end"]], regs=regs, inputs=acc,
                     expect_regs=final, overflow_events=0)
        elif mn == "send":
            ra, pout = rng.randrange(NREG - 1), rng.randrange(NPORT)
            regs[ra] = value(rng, k)
            c.update(program=[["send", pout, ra], ["end"]], regs=regs, expect_regs=list(regs),
                     expect_spikes={str(pout): regs[ra]}, overflow_events=0)
        elif mn == "trace":
            ra, tr = rng.randrange(NREG - 1), 1 + rng.randrange(NTRACE)
            regs[ra] = value(rng, k) if k % 2 else rng.randint(-80, 80)
            y = min(max(regs[ra], TRACE_LO), TRACE_HI)
            c.update(program=[["trace", tr, ra], ["end"]], regs=regs, expect_regs=list(regs),
                     expect_traces={str(tr): y}, overflow_events=0)
        else:
            raise KeyError(mn)
        c.setdefault("expect_spikes", {})
        c.setdefault("expect_traces", {})
        out.append(c)
    return out


MNEMONICS = list(ALU) + list(BRANCH) + ["jmp", "nop", "end", "rdin", "send", "trace"]


def render(mn: str) -> str:
    doc = {"mnemonic": mn, "profile": "loihi2",
           "about": "initial registers/inputs -> final registers/spikes/traces after one "
                    "step; generated by tests/conformance/gen.py (independent oracle)",
           "cases": cases_for(mn)}
    return json.dumps(doc, indent=1) + "\n"


def main(argv: list[str]) -> int:
    stale = []
    for mn in MNEMONICS:
        path = HERE / f"{mn}.json"
        text = render(mn)
        if "--check" in argv:
            if not path.exists() or path.read_text() != text:
                stale.append(mn)
        else:
            path.write_text(text)
    if stale:
        print("stale conformance files:", ", ".join(stale))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
