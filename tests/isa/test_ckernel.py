"""The C and Magnitude kernels derive C code and intermediate bounds from the sem functions.

One C program (and one C++ program on GCC int64 vectors) evaluates the C kernel's
expression and bound policy of every instruction of the ISA table, for two state widths,
every sampled immediate and many register operands; every result and overflow event
must equal :class:`Scalar`'s.  The Magnitude kernel's bound must hold for sampled
operands, recorded by a kernel that notes every value a sem produces or combines.
"""
from __future__ import annotations

import dataclasses
import random
import shutil
import subprocess

import numpy as np
import pytest

from ucc.isa.encoding import operand_range
from ucc.isa.kernels import (C, CExprError, CVal, IVal, Magnitude, Scalar, c_int,
                             max_intermediate)
from ucc.isa.table import ALU, BRANCH, INSTRUCTIONS, Instr
from ucc.profile import load_profile

P24 = load_profile("loihi2")
P32 = dataclasses.replace(P24, state_bits=32, payload_bits=32)
PROFILES = (P24, P32)
SEMS = [ins for ins in INSTRUCTIONS if ins.sem is not None]


def _made_up(name, operands, klass, policy, sem):
    return Instr(name, 0, operands, klass, 1, policy, "made up in a test", sem)


# instructions the table does not have: the kernels need no per-mnemonic knowledge
MADE_UP = [
    _made_up("x_maxmix", ("rd", "ra", "rb"), ALU, "sat",
             lambda m, a, b, i: m.max(a - b, (a ^ b) >> 2)),
    _made_up("x_where", ("rd", "ra", "rb", "simm"), ALU, "wrap",
             lambda m, a, b, i: m.where(a < b, abs(a) * 3, -b) + (i << 2)),
    _made_up("x_rshifts", ("rd", "ra", "rb", "simm"), ALU, "mod",
             lambda m, a, b, i: (-3 << (b & 7)) + m.min(a, i) - (100 >> (b & 3))
             + (~a & (a | b))),
    _made_up("x_conds", ("rd", "ra", "rb", "simm"), ALU, "exact",
             lambda m, a, b, i: m.b2i(((a < 0) & (b >= i)) | (a == b)) + (7 - a) * i),
    _made_up("x_branch", ("ra", "rb", "target"), BRANCH, "exact",
             lambda m, a, b, i: (a < b) ^ (b == 0)),
]


# --------------------------------------------------------------------------- samples
def _edges(lo: int, hi: int) -> list[int]:
    """0, +-1, the ends and +-2^k, +-2^k +- 1 (k up to 31), all within [lo, hi]."""
    vs = {0, 1, -1, 2, -2, lo, hi, lo + 1, hi - 1}
    for k in range(32):
        for d in (-1, 0, 1):
            vs |= {(1 << k) + d, -(1 << k) + d}
    return sorted(v for v in vs if lo <= v <= hi)


def _reg_values(prof, rng) -> list[int]:
    """Register operands: the state range's edges, the 32-bit edges (values beyond a
    24-bit state: the sems are exact integers) and random ones."""
    lo, hi = prof.state_range
    vs = set(_edges(lo, hi)) | set(_edges(-(1 << 31), (1 << 31) - 1))
    vs |= {rng.randint(lo, hi) for _ in range(60)}
    vs |= {rng.randint(-(1 << k), 1 << k) for k in (4, 8, 12, 16) for _ in range(8)}
    return sorted(vs)


def _imm_values(kind, prof, rng) -> list[int]:
    """Every shift amount; for the other immediates the ends, 0, +-1, +-2^k and 2^k - 1
    for every third k, and a few random ones."""
    if kind is None:
        return [0]
    lo, hi = operand_range(kind, prof)
    if kind == "sh":
        return list(range(lo, hi + 1))
    vs = {lo, lo + 1, -1, 0, 1, hi - 1, hi}
    for k in range(1, 32, 3):
        vs |= {1 << k, (1 << k) - 1, -(1 << k)}
    return sorted({v for v in vs if lo <= v <= hi} | {rng.randint(lo, hi) for _ in range(3)})


def _regions(prof, rng) -> dict[str, list[tuple[int, int]]]:
    """Operand pairs (a, b) by how many the instruction's operands call for."""
    vals = _reg_values(prof, rng)
    lo, hi = prof.state_range
    small = sorted(set(_edges(lo, hi)[::6]) | set(rng.sample(vals, 8))
                   | {0, 1, -1, lo, hi, -(1 << 31), (1 << 31) - 1})
    tiny = small[::4]
    shift_b = list(range(-2, 36)) + [-33, -32, -31, 63, 64, 65]
    rnd = [(rng.choice(vals), rng.choice(vals)) for _ in range(800)]
    return {
        "rr": ([(x, y) for x in small for y in small] + [(x, y) for x in small for y in shift_b]
               + rnd),
        "rr_small": [(x, y) for x in tiny for y in tiny] + rnd[:300],
        "r": [(x, rng.choice(vals)) for x in vals],
        "none": [(0, 0)],
    }


def _region_of(ins) -> str:
    if not ins.reads:
        return "none"
    if ins.reads == ("ra",):
        return "r"
    return "rr_small" if ins.imm_kind else "rr"


# --------------------------------------------------------------------------- C programs
SCALAR_HEADER = r"""
#define SHL(x, s) ((i64)((u64)(x) << (s)))
#define BOOL(c) ((i64)(c))
#define LOAD(j) const i64 a = A[j], b = B[j]; (void)a; (void)b;
#define T i64
#define STEP 1
#define STORE(p, x) (*(p) = (x))
"""
VECTOR_HEADER = r"""
typedef int64_t V __attribute__((vector_size(64)));
typedef uint64_t U __attribute__((vector_size(64)));
static const V ZV = {0};
#define BOOL(c) (-(c))
static inline V SHL(V x, V s) { return (V)((U)x << (U)s); }
static inline V SHL(V x, long long s) { return (V)((U)x << s); }
#define LOAD(j) V a, b; memcpy(&a, A + (j), 64); memcpy(&b, B + (j), 64); (void)a; (void)b;
#define T V
#define STEP 8
#define STORE(p, x) do { const V x_ = (x); memcpy((p), &x_, 64); } while (0)
"""


@dataclasses.dataclass
class Case:
    ins: Instr
    prof: object
    i: int
    off: int            # first operand pair in the pool
    n: int              # pairs (a multiple of 8)
    expr: str


def _case_body(c: Case, at: int) -> str:
    """C of one case at pair j: o[at + j] = the bounded result (a branch: the condition
    as 0 / 1), o[at + n + j] = the overflow event (0 where the policy has none)."""
    r, e = f"o + {at} + j", f"o + {at} + n + j"
    if c.ins.klass == BRANCH:
        return f"    STORE({r}, BOOL({c.expr})); STORE({e}, (T){{0}});"
    bound, event = C.for_profile(c.prof).bound("v", c.ins.policy)
    ev = "BOOL(r != v)" if event else "(T){0}"
    return (f"    {{ const T v = (T){{0}} + ({c.expr}); T r; {bound} "
            f"STORE({r}, r); STORE({e}, {ev}); }}")


def _program(cases: list[Case], header: str) -> str:
    """One loop per operand region running every case of that region (one function per
    case compiles far slower); the outputs of the cases follow each other, 2n each."""
    out = ["#include <stdint.h>\n#include <stdio.h>\n#include <stdlib.h>\n#include <string.h>",
           "typedef int64_t i64; typedef uint64_t u64;", header]
    groups: dict[tuple[int, int], list[str]] = {}
    at = 0
    for c in cases:
        groups.setdefault((c.off, c.n), []).append(_case_body(c, at))
        at += 2 * c.n
    for k, ((off, n), bodies) in enumerate(groups.items()):
        out.append(f"static void g{k}(const i64 *A, const i64 *B, i64 *o) {{\n"
                   f"  const i64 n = {n}; A += {off}; B += {off};\n"
                   f"  for (i64 j = 0; j < n; j += STEP) {{ LOAD(j)")
        out += bodies
        out.append("  }\n}")
    out.append("int main(void) {\n  i64 n;\n  if (fread(&n, 8, 1, stdin) != 1) return 1;\n"
               "  i64 *A = (i64 *)malloc(8 * n), *B = (i64 *)malloc(8 * n), "
               f"*o = (i64 *)malloc(8 * {at});\n"
               "  if (fread(A, 8, n, stdin) != (size_t)n || fread(B, 8, n, stdin) != (size_t)n)"
               " return 1;")
    out += [f"  g{k}(A, B, o);" for k in range(len(groups))]
    out.append(f"  fwrite(o, 8, {at}, stdout);\n  return 0;\n}}")
    return "\n".join(out)


def _expected(c: Case, pairs) -> tuple[list[int], list[int]]:
    m = Scalar(c.prof.state_bits, c.prof.imm_bits)
    rs, es = [], []
    for a, b in pairs:
        v = c.ins.sem(m, a, b, c.i)
        if c.ins.klass == BRANCH:
            rs.append(1 if v else 0)
            es.append(0)
        else:
            r, e = m.bound(v, c.ins.policy)
            rs.append(r)
            es.append(1 if e else 0)
    return rs, es


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    """(cases, pool pairs, {"C": outputs, "C++ vectors": outputs}) of one run of each
    program over every instruction (and the made-up ones)."""
    cc = shutil.which("cc") or shutil.which("gcc")
    cxx = shutil.which("c++") or shutil.which("g++")
    if cc is None or cxx is None:
        pytest.skip("no C / C++ compiler (cc, gcc, c++, g++) on PATH")
    rng = random.Random(1234)
    pool, cases = [], []
    for prof in PROFILES:
        regions = {}
        for name, pairs in _regions(prof, rng).items():
            pairs = pairs + [(0, 0)] * (-len(pairs) % 8)
            regions[name] = (len(pool), len(pairs))
            pool += pairs
        ck = C(prof.state_bits, prof.imm_bits)
        for ins in SEMS + MADE_UP:
            imms = _imm_values(ins.imm_kind, prof, rng)
            if ins in MADE_UP:
                imms = imms[::4]
            for i in imms:
                off, n = regions[_region_of(ins)]
                expr = ck.expr(ins.sem(ck, CVal("a"), CVal("b"), i))
                cases.append(Case(ins, prof, i, off, n, expr))
    d = tmp_path_factory.mktemp("ckernel")
    data = np.array([len(pool)], dtype=np.int64).tobytes() + np.array(
        [p[0] for p in pool] + [p[1] for p in pool], dtype=np.int64).tobytes()
    # -march=native: without AVX-512, GCC splits the 512-bit vectors and compiles 4x slower
    builds = {"C": ("scalar", [cc, "-x", "c", "-std=c99"], SCALAR_HEADER),
              "C++ vectors": ("vector", [cxx, "-x", "c++", "-Wno-psabi", "-march=native"],
                              VECTOR_HEADER)}
    procs = {}
    for name, (stem, cmd, header) in builds.items():
        src, exe = d / f"{stem}.src", d / f"{stem}.exe"
        src.write_text(_program(cases, header))
        procs[name] = (subprocess.Popen(cmd + ["-O1", "-o", str(exe), str(src)],
                                        stderr=subprocess.PIPE, text=True), exe)
    outs = {}
    for name, (p, exe) in procs.items():
        err = p.communicate()[1]
        assert p.returncode == 0, f"{name} compile failed:\n{err[:4000]}"
        run = subprocess.run([str(exe)], input=data, capture_output=True, check=True)
        outs[name] = np.frombuffer(run.stdout, dtype=np.int64)
    return cases, pool, outs


def _mismatches(evaluated, which) -> list[str]:
    cases, pool, outs = evaluated
    bad, at = [], 0
    for c in cases:
        if c.ins in which:
            pairs = pool[c.off:c.off + c.n]
            rs, es = _expected(c, pairs)
            want = np.array(rs + es, dtype=np.int64)
            for name, o in outs.items():
                got = o[at:at + 2 * c.n]
                if not np.array_equal(got, want):
                    j = int(np.flatnonzero(got != want)[0]) % c.n
                    bad.append(f"{name} {c.ins.mnemonic} bits={c.prof.state_bits} i={c.i} "
                               f"a={pairs[j][0]} b={pairs[j][1]}: C r={got[j]} event="
                               f"{got[c.n + j]}, Scalar r={rs[j]} event={es[j]}  [{c.expr}]")
        at += 2 * c.n
    return bad


def test_every_instruction_c_matches_scalar(evaluated):
    cases = evaluated[0]
    assert {c.ins.mnemonic for c in cases} >= {ins.mnemonic for ins in SEMS}
    bad = _mismatches(evaluated, SEMS)
    assert not bad, "\n".join(bad[:20])


def test_made_up_instructions_c_matches_scalar(evaluated):
    bad = _mismatches(evaluated, MADE_UP)
    assert not bad, "\n".join(bad[:20])


# --------------------------------------------------------------------------- C kernel units
def test_c_kernel_spelling():
    m = C(24, 16)
    a, b = CVal("a"), CVal("b")
    assert m.expr(m.b2i(a < b)) == "BOOL(a < b)"
    assert m.expr(a << (b & 31)) == "SHL(a, (b & 31LL))"
    assert m.expr(1 << (b & 31)) == "(1LL << (b & 31LL))"
    assert m.expr(m.min(a, b)) == "(a <= b ? a : b)"
    assert m.expr(abs(a)) == "(a < 0LL ? -a : a)"
    assert m.expr(7) == "7LL" and m.expr(-7) == "(-7LL)" and m.expr(True) == "1LL"
    assert c_int(-(1 << 63)) == "(-9223372036854775807LL - 1)"
    assert CVal("r3 + 1").s == "(r3 + 1)"
    sat = "r = v < (-8388608LL) ? (-8388608LL) : v > 8388607LL ? 8388607LL : v;"
    assert m.bound("v", "sat") == (sat, True)
    assert m.bound("v", "wrap") == ("r = ((v + 8388608LL) & 16777215LL) - 8388608LL;", True)
    assert m.bound("v", "mod") == ("r = ((v + 8388608LL) & 16777215LL) - 8388608LL;", False)
    assert m.bound("v", "exact") == ("r = v;", False)


def test_c_kernel_refuses_what_c_would_not_mean():
    m = C(24, 16)
    a, b = CVal("a"), CVal("b")
    for bad in (lambda: bool(a < b), lambda: (a < b) + 1, lambda: m.b2i(a),
                lambda: m.where(a, a, b), lambda: a >> 64, lambda: a << -1):
        with pytest.raises((TypeError, ValueError)):
            bad()
    for v in (1 << 63, -(1 << 63) - 1, 1.5, True, "3"):
        with pytest.raises(CExprError):
            c_int(v)


# --------------------------------------------------------------------------- magnitudes
def _binary(f):
    return (lambda s, y: s._op(y, f)), (lambda s, y: s._op(y, f, True))


def _compare(f):
    return lambda s, y: s._cmp(y, f)


def _unary(f):
    return lambda s: s._un(f)


class Rec:
    """A Python int that notes in ``log`` (a one-element list) the magnitude of every
    operand and result of the operations it takes part in."""

    __slots__ = ("v", "log")

    def __init__(self, v, log):
        self.v, self.log = v, log

    def _note(self, *vs):
        self.log[0] = max(self.log[0], *(abs(int(v)) for v in vs))

    def _op(self, y, f, swap=False):
        x, y = self.v, (y.v if isinstance(y, Rec) else y)
        r = int(f(y, x) if swap else f(x, y))
        self._note(x, y, r)
        return Rec(r, self.log)

    def _un(self, f):
        r = f(self.v)
        self._note(self.v, r)
        return Rec(r, self.log)

    def _cmp(self, y, f):
        y = y.v if isinstance(y, Rec) else y
        self._note(self.v, y, 1)
        return bool(f(self.v, y))

    __add__, __radd__ = _binary(int.__add__)
    __sub__, __rsub__ = _binary(int.__sub__)
    __mul__, __rmul__ = _binary(int.__mul__)
    __and__, __rand__ = _binary(int.__and__)
    __or__, __ror__ = _binary(int.__or__)
    __xor__, __rxor__ = _binary(int.__xor__)
    __lshift__, __rlshift__ = _binary(int.__lshift__)
    __rshift__, __rrshift__ = _binary(int.__rshift__)
    __lt__, __le__, __gt__, __ge__, __eq__, __ne__ = (
        _compare(f) for f in (int.__lt__, int.__le__, int.__gt__, int.__ge__, int.__eq__,
                              int.__ne__))
    __neg__, __invert__, __abs__ = (_unary(f) for f in (int.__neg__, int.__invert__, abs))
    __hash__ = None


def _recorded(ins, prof, a, b, i) -> tuple[int, int]:
    """(exact result as an int, largest magnitude any value of the evaluation had)."""
    log = [0]
    m = Scalar(prof.state_bits, prof.imm_bits)
    r = ins.sem(m, Rec(a, log), Rec(b, log), i)
    r = r.v if isinstance(r, Rec) else int(r)
    return r, max(log[0], abs(r))


@pytest.mark.parametrize("prof", PROFILES, ids=lambda p: f"{p.state_bits}bit")
def test_magnitude_bound_holds(prof):
    rng = random.Random(99)
    M = Magnitude(prof.state_bits, prof.imm_bits)
    for ins in SEMS + MADE_UP:
        imms = _imm_values(ins.imm_kind, prof, rng)
        if len(imms) > 8:
            imms = sorted(set(imms[::len(imms) // 6]) | {imms[0], imms[-1]})
        for A in (1 << (prof.state_bits - 1), 1000, 5):
            vals = sorted(set(_edges(-A, A)) | {rng.randint(-A, A) for _ in range(6)})
            ends = [v for v in vals if abs(v) in (0, 1, A - 1, A)]
            for i in imms:
                res, peak = M.evaluate(ins, -A, A, i)
                assert peak == max_intermediate(ins, A, i, prof)
                lo, hi = (res.lo, res.hi) if isinstance(res, IVal) else (int(res), int(res))
                pairs = [(x, y) for x in ends for y in ends]
                pairs += [(rng.choice(vals), rng.choice(vals)) for _ in range(60)]
                pairs += [(x, y) for x in (-A, A) for y in range(33) if y <= A]
                for a, b in pairs:
                    r, seen = _recorded(ins, prof, a, b, i)
                    assert seen <= peak, (ins.mnemonic, A, i, a, b, seen, peak)
                    assert lo <= r <= hi, (ins.mnemonic, A, i, a, b, r, (lo, hi))


def test_magnitude_bitwise_intervals_sound():
    """& | ^ on every pair of intervals in [-8, 7] (bits 0..3) contain every result."""
    M = Magnitude(24)
    vals = np.arange(-8, 8)
    ivs = [(lo, hi) for lo in range(-8, 8) for hi in range(lo, 8)]
    for op, f in (("&", np.bitwise_and), ("|", np.bitwise_or), ("^", np.bitwise_xor)):
        table = f.outer(vals, vals)
        for xl, xh in ivs:
            for yl, yh in ivs:
                r = {"&": IVal.__and__, "|": IVal.__or__, "^": IVal.__xor__}[op](
                    IVal(M, xl, xh), IVal(M, yl, yh))
                sub = table[xl + 8:xh + 9, yl + 8:yh + 9]
                assert r.lo <= sub.min() and sub.max() <= r.hi, (op, (xl, xh), (yl, yh))


def test_magnitude_refuses_unbounded():
    M = Magnitude(24)
    assert M.max_intermediate(_made_up("x", ("rd", "ra", "rb"), ALU, "wrap",
                                       lambda m, a, b, i: a << b), 8, 0) is None
    assert M.max_intermediate(_made_up("x", ("rd", "ra", "rb"), ALU, "wrap",
                                       lambda m, a, b, i: (a < b) + 1), 8, 0) is None
