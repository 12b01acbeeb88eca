"""vm.semantics, the step semantics every engine runs or generates its C from.

* The learning functions run by :class:`Scalar` equal an independent oracle written
  from docs/learning.md with exact fractions (rational sums, floor(S + 1/2) and
  floor(S + U) rounding, one saturation, tag rule before weight rule), on random rules
  and values, nearest and stochastic, with saturation; :class:`Array` (the batched
  engine's kernel, with "known zero" lookups) equals Scalar.
* The C that :class:`vm.codegen.cblock.CBlock` writes from the same functions, compiled
  with cc as scalar C and with c++ on GCC vectors (int64 lanes, int64 lanes with CLIPW,
  int32 lanes, x0 and uK as masks), gives Scalar's values and clip flags; so does the C
  of the accumulator bound (saturate and wrap).
"""
from __future__ import annotations

import dataclasses
import math
import random
import shutil
import subprocess
from fractions import Fraction

import numpy as np
import pytest

from ucc.diag import DiagnosticError
from ucc.isa.kernels import Array, CVal, Scalar
from ucc.profile import default_profile
from vm import semantics as sem
from vm.codegen.cblock import CBlock
from vm.codegen.cgen import rule_vars
from vm.codegen.width import rule_fits32
from vm.rule import parse_rule
from vm.spec import Learning

P = default_profile()
TRACES = P.traces
# factors of a term: every variable, products, the u's; coefficients with 2^-k parts;
# big ones saturate (|t|, |w| <= 128, |y| <= 64)
FACTORS = ["x0", "t", "w", "y1", "y2", "y3", "u0", "u1", "u3", "x0*t", "x0*y1", "u0*y1",
           "u0*t", "t*y2", "x0*w*y3", "u1*y2", "y1*y1", ""]
COEFS = ["", "2*", "2^-1*", "2^-2*", "3*", "2^-3*", "5*2^-2*", "7*2^-4*", "9*", "2^-5*",
         "2^3*", "-"]


def random_rule(rng: random.Random, target: str):
    terms = []
    for _ in range(rng.randint(1, 4)):
        f, c = rng.choice(FACTORS), rng.choice(COEFS)
        if not f:                              # a constant term
            terms.append((c.rstrip("*") or "1") if c != "-" else "-1")
        else:
            terms.append(c + f)
    text = f"d{target} = " + " + ".join(terms).replace("+ -", "- ")
    try:
        return parse_rule(text, P)
    except DiagnosticError:                    # e.g. every term cancelled
        return None


def random_learning(rng: random.Random, rounding: str) -> Learning:
    rules = []
    for target in ("t", "w"):
        r = None
        while r is None:
            r = random_rule(rng, target)
        rules.append(r)
    if rng.random() < 0.2:                     # the weight first (a test list, not a file)
        rules.reverse()
    return Learning(rules, rounding)


def random_values(rng: random.Random) -> dict:
    tlo, thi = P.tag_range
    wlo, whi = P.weight_range
    ylo, yhi = P.trace_range

    def pick(lo, hi):
        return rng.choice([lo, hi, 0, 1, -1, lo + 1, hi - 1] + [rng.randint(lo, hi)] * 6)
    v = {"t": pick(tlo, thi), "w": pick(wlo, whi), "x0": rng.randint(0, 1),
         "step": rng.choice([0, 1, 2, 4, 6, 8, 16, 24, rng.randint(0, 1000)])}
    for k in range(1, TRACES + 1):
        v[f"y{k}"] = pick(ylo, yhi)
    return v


def random_bits(rng: random.Random, learning: Learning) -> list[int]:
    """A synapse's random bits per rule, in [0, 2^D)."""
    return [rng.randrange(1 << r.denominator_bits) for r in learning.rules]


# --------------------------------------------------------------------------- the oracle
def oracle(learning: Learning, v: dict, bits: list[int]):
    """docs/learning.md with fractions: per rule in order, S = sum coef * prod(vars)
    exactly; nearest: floor(S + 1/2); stochastic: floor(S + U), U = bits / 2^D; then the
    target + delta clipped once to its range.  Returns [(target, new, clipped)]."""
    val = dict(v)
    ranges = {"t": P.tag_range, "w": P.weight_range}
    out = []
    for ri, rule in enumerate(learning.rules):
        S = Fraction(0)
        for term in rule.terms:
            prod = Fraction(term.coef)
            for name in term.vars:
                if name[0] == "u":
                    prod *= 1 if val["step"] % 2 ** int(name[1:]) == 0 else 0
                else:
                    prod *= val[name]
            S += prod
        if learning.rounding == "stochastic":
            # D: the largest negative exponent of 2 in the coefficients
            D = max([0] + [k for t in rule.terms for k in range(31)
                           if Fraction(t.coef).denominator == 2 ** k])
            delta = math.floor(S + Fraction(bits[ri], 2 ** D))
        else:
            delta = math.floor(S + Fraction(1, 2))
        lo, hi = ranges[rule.target]
        new = val[rule.target] + delta
        clipped = not lo <= new <= hi
        new = min(max(new, lo), hi)
        val[rule.target] = new
        out.append((rule.target, new, clipped))
    return out


def scalar(learning: Learning, v: dict, bits: list[int]):
    def var(name, dep=""):
        if name[0] == "u":
            return 1 if v["step"] % (1 << int(name[1:])) == 0 else 0
        return v[name]
    return [(rule.target, new, bool(clipped)) for ri, rule, new, clipped in
            sem.learn_synapse(Scalar.for_profile(P), learning, sem.learning_ranges(P), var,
                              lambda ri, d: bits[ri])]


@pytest.mark.parametrize("rounding", ["nearest", "stochastic"])
def test_scalar_learning_equals_the_fraction_oracle(rounding):
    rng = random.Random(7 if rounding == "nearest" else 8)
    clips = cases = 0
    for _ in range(300):
        lr = random_learning(rng, rounding)
        for _ in range(20):
            v, bits = random_values(rng), random_bits(rng, lr)
            want = oracle(lr, v, bits)
            assert scalar(lr, v, bits) == want, ([r.text for r in lr.rules], v, bits)
            clips += sum(c for _, _, c in want)
            cases += 1
    assert clips > cases // 10               # saturation was exercised


def test_the_integer_rounding_is_the_rational_one():
    """(S + 2^(D-1)) >> D = floor(S / 2^D + 1/2) and (S + u) >> D = floor((S + u) / 2^D)
    for every S, D and u (the module docstring's argument, on samples)."""
    m = Scalar(64)
    rng = random.Random(3)
    for _ in range(5000):
        d, S = rng.randint(0, 12), rng.randint(-10 ** 6, 10 ** 6)
        u = rng.randrange(1 << d)
        assert sem.round_sum(m, S, d, "nearest") == math.floor(Fraction(S, 1 << d)
                                                                + Fraction(1, 2))
        assert sem.round_sum(m, S, d, "stochastic", lambda u=u: u) == math.floor(
            Fraction(S + u, 1 << d))


def test_array_learning_equals_scalar():
    """The batched engine's kernel on many synapses at once, with "known zero" lookups
    (a variable that is zero everywhere says None)."""
    rng = random.Random(11)
    m = Array.for_profile(P)
    for rounding in ("nearest", "stochastic"):
        for _ in range(60):
            lr = random_learning(rng, rounding)
            samples = [random_values(rng) for _ in range(64)]
            step = samples[0]["step"]
            for s in samples:
                s["step"] = step
                if rng.random() < 0.5:
                    s["x0"] = 0
            bits = [random_bits(rng, lr) for _ in samples]
            arrays = {k: np.array([s[k] for s in samples], dtype=np.int64)
                      for k in samples[0] if k != "step"}

            def var(name, dep="", step=step, arrays=arrays):
                if name[0] == "u":
                    return 1 if step % (1 << int(name[1:])) == 0 else 0
                a = arrays[name]
                return a if a.any() else None

            got = list(sem.learn_synapse(
                m, lr, sem.learning_ranges(P), var,
                lambda ri, d, bits=bits: np.array([b[ri] for b in bits], dtype=np.int64)))
            for k, s in enumerate(samples):
                want = scalar(lr, s, bits[k])
                have = [(rule.target, int(np.broadcast_to(new, (64,))[k]),
                         bool(np.broadcast_to(cl, (64,))[k])) for _, rule, new, cl in got]
                assert have == want, ([r.text for r in lr.rules], s)


def test_step_clips_and_bounds():
    m, a = Scalar.for_profile(P), Array.for_profile(P)
    plo, phi = P.payload_range
    vals = [plo - 5, plo, plo + 1, -1, 0, 1, phi - 1, phi, phi + 1, 3 * phi, 5 * plo]
    arr = np.array(vals, dtype=np.int64)
    wrap = dataclasses.replace(P, accumulator="wrap")
    for v in vals:
        assert sem.send_payload(m, v, P) == min(max(v, plo), phi)
        r, c = sem.bound_accumulator(m, v, P)
        assert (r, c) == (min(max(v, plo), phi), not plo <= v <= phi)
        r, c = sem.bound_accumulator(m, v, wrap)
        assert r == ((v - plo) % (1 << P.payload_bits)) + plo and c == (r != v)
        lo, hi = P.trace_range
        assert sem.trace_value(m, v, P) == (min(max(v, lo), hi), not lo <= v <= hi)
    for prof in (P, wrap):
        r, c = sem.bound_accumulator(a, arr, prof)
        assert [(int(x), bool(y)) for x, y in zip(r, c)] == \
            [sem.bound_accumulator(m, v, prof) for v in vals]
    assert sem.spike_payload(m, False, 9) == 0 and sem.spike_payload(m, True, 9) == 9
    assert sem.synapse_input(m, -3, 7) == -21


def test_a_stochastic_rule_draws_bits_only_where_it_rounds():
    lr = Learning([parse_rule("dt = 2^-2*x0*y1", P), parse_rule("dw = 3*y1", P)],
                  "stochastic")
    drawn = []

    def var(name, dep=""):
        return {"x0": None, "y1": 5, "t": 1, "w": 2}[name]
    out = list(sem.learn_synapse(Scalar(64), lr, sem.learning_ranges(P), var,
                                 lambda ri, d: drawn.append((ri, d)) or 0))
    assert [(r.target, new) for _, r, new, _ in out] == [("t", 1), ("w", 17)]
    assert drawn == []          # x0 known zero: the tag rule's sum vanished; D = 0: none


# --------------------------------------------------------------------------- the C
SCALAR = r"""
typedef int64_t T;
#define W 1
#define LOAD(p) (*(p))
#define STORE(p, x) (*(p) = (x))
#define FLAG(c) ((c) & 1)
"""
VEC64 = r"""
typedef int64_t T __attribute__((vector_size(64)));
typedef int64_t E;
static const T ZV = {0};
#define W 8
#define LOAD(p) ({ T x_; memcpy(&x_, (p), 64); x_; })
#define STORE(p, x) do { const T y_ = (x); memcpy((p), &y_, 64); } while (0)
#define FLAG(c) ((c) & 1)
#define CLIPW(x, lo, hi) ((x) < (lo) ? (lo) : (x) > (hi) ? (hi) : (x))
"""
VEC32 = r"""
typedef int32_t T __attribute__((vector_size(64)));
typedef int32_t E;
static const T ZV = {0};
#define W 16
static inline T LOAD32(const int64_t *p) { T x; for (int l = 0; l < 16; l++) x[l] = (int32_t)p[l]; return x; }
#define LOAD(p) LOAD32(p)
static inline void STORE32(int64_t *p, T x) { for (int l = 0; l < 16; l++) p[l] = x[l]; }
#define STORE(p, x) STORE32((p), (x))
#define FLAG(c) ((c) & 1)
"""
INPUTS = ["t", "w", "x0", "y1", "y2", "y3", "u1", "u3", "b0", "b1", "acc"]


def _program(header: str, bodies: list[str], n: int) -> str:
    out = ["#include <stdint.h>\n#include <stdio.h>\n#include <stdlib.h>\n#include <string.h>",
           header, "int main(void) {",
           f"  const int n = {n}; int64_t *in[{len(INPUTS)}];",
           (f"  for (int k = 0; k < {len(INPUTS)}; k++) {{ in[k] = (int64_t *)malloc(8 * n); "
            "if (fread(in[k], 8, n, stdin) != (size_t)n) return 1; }"),
           f"  int64_t *o = (int64_t *)malloc(8 * n * 4 * {len(bodies)});"]
    for c, body in enumerate(bodies):
        out.append(f"  for (int j = 0; j < n; j += W) {{ int64_t *oc = o + {c * 4} * n + j;")
        out += [f"    const T {name} = LOAD(in[{k}] + j); (void){name};"
                for k, name in enumerate(INPUTS)]
        out.append(body)
        out.append("  }")
    out.append(f"  fwrite(o, 8, n * 4 * {len(bodies)}, stdout);\n  return 0;\n}}")
    return "\n".join(out)


def _learning_body(blk: CBlock, lr: Learning, binary: bool) -> str:
    """C of vm.semantics.learn_synapse: oc[0 .. 3n) = new t, new w, the rules' clip
    flags (as bits 0 and 1)."""
    var = rule_vars(binary)
    blk.emit("T t_ = t, w_ = w, cf_ = t - t;")
    look = {"t": CVal("t_"), "w": CVal("w_")}
    for ri, rule, new, clipped in sem.learn_synapse(
            blk, lr, sem.learning_ranges(P), lambda v, dep="": look[v] if v in look else var(v, dep),
            lambda ri, d: CVal(f"b{ri}")):
        blk.emit(f"cf_ |= FLAG({blk.flag(clipped)}) << {ri}; {rule.target}_ = {blk.num(new)};")
    blk.emit("STORE(oc, t_); STORE(oc + n, w_); STORE(oc + 2 * n, cf_);")
    return "    { " + "\n      ".join(blk.lines) + " }"


def _bound_body(blk: CBlock, prof) -> str:
    r, c = sem.bound_accumulator(blk, CVal("acc"), prof)
    blk.emit(f"STORE(oc, {blk.num(r)}); STORE(oc + n, FLAG({blk.flag(c)}));")
    return "    { " + " ".join(blk.lines) + " }"


def _run(cmd, src: str, data: bytes, tmp) -> np.ndarray:
    path, exe = tmp / "p.src", tmp / "p.exe"
    path.write_text(src)
    subprocess.run(cmd + ["-O1", "-o", str(exe), str(path)], check=True, capture_output=True)
    return np.frombuffer(subprocess.run([str(exe)], input=data, capture_output=True,
                                        check=True).stdout, dtype=np.int64)


@pytest.fixture(scope="module")
def compilers():
    cc = shutil.which("cc") or shutil.which("gcc")
    cxx = shutil.which("c++") or shutil.which("g++")
    if cc is None or cxx is None:
        pytest.skip("no C / C++ compiler")
    return {"scalar": [cc, "-x", "c", "-std=gnu99"],
            "vector": [cxx, "-x", "c++", "-Wno-psabi", "-march=native"]}


def test_generated_c_equals_scalar(compilers, tmp_path):
    rng = random.Random(21)
    n = 512
    lrs = [Learning([parse_rule("dt = 2*u0*y1 - u0*t", P), parse_rule("dw = 2^-1*x0*t", P)]),
           Learning([parse_rule("dt = 2*u0*y1 - u0*t", P), parse_rule("dw = 2^-1*x0*t", P)],
                    "stochastic"),
           Learning([parse_rule("dw = 2^-1*x0*t", P), parse_rule("dt = 2*u0*y1 - u0*t", P)]),
           Learning([parse_rule("dt = x0*y1 - 2^-2*t + 3*u1", P),
                     parse_rule("dw = 3*2^-2*x0*y1 + 2^-3*x0*w - 2^-5*u3*y2*y3", P)],
                    "stochastic"),
           Learning([parse_rule("dt = 9*t*y2 + 2^-1", P), parse_rule("dw = x0*t - 2^-3*w", P)],
                    "stochastic"),
           Learning([parse_rule("dt = 7*2^-4*y1*y1 - 2^3*x0*w*y3", P),
                     parse_rule("dw = 5*2^-2*u1*y2 - 9", P)])]
    for _ in range(6):
        lrs.append(random_learning(rng, rng.choice(["nearest", "stochastic"])))
    vs = [random_values(rng) for _ in range(n)]          # (uK are inputs too)
    bits = [[random_bits(rng, lr) for _ in vs] for lr in lrs]
    plo, phi = P.payload_range
    accs = [rng.choice([plo - 1, plo, phi, phi + 1, 0, rng.randint(-(1 << 26), 1 << 26),
                        rng.randint(plo, phi)]) for _ in vs]
    wrap = dataclasses.replace(P, accumulator="wrap")

    def data(lr_bits):
        cols = []
        for name in INPUTS:
            if name[0] == "b":
                cols.append([b[int(name[1:])] for b in lr_bits])
            elif name in ("u1", "u3"):
                cols.append([1 if v["step"] % (1 << int(name[1:])) == 0 else 0 for v in vs])
            elif name == "acc":
                cols.append(accs)
            else:
                cols.append([v[name] for v in vs])
        return np.array(cols, dtype=np.int64).tobytes()

    variants = {"scalar C": ("scalar", SCALAR, lambda: CBlock("T"), False),
                "scalar C, masks": ("scalar", SCALAR, lambda: CBlock("T"), True),
                "int64 lanes": ("vector", VEC64, lambda: CBlock("T", "ZV"), True),
                "int64 lanes, CLIPW": ("vector", VEC64, lambda: CBlock("T", "ZV", clipw=True),
                                       True),
                "int32 lanes": ("vector", VEC32, lambda: CBlock("T", "ZV"), True)}
    for name, (kind, header, block, binary) in variants.items():
        for k, lr in enumerate(lrs):
            if name == "int32 lanes" and not rule_fits32(lr, P):
                continue
            bodies = [_learning_body(block(), lr, binary)]
            if k == 0:
                bodies += [_bound_body(block(), P), _bound_body(block(), wrap)]
            out = _run(compilers[kind], _program(header, bodies, n), data(bits[k]), tmp_path)
            for j, v in enumerate(vs):
                want = scalar(lr, v, bits[k][j])
                new = {"t": v["t"], "w": v["w"]}
                flags = 0
                for ri, (target, val, clipped) in enumerate(want):
                    new[target] = val
                    flags |= int(clipped) << ri
                got = (int(out[j]), int(out[n + j]), int(out[2 * n + j]))
                assert got == (new["t"], new["w"], flags), \
                    (name, [r.text for r in lr.rules], lr.rounding, v, bits[k][j])
            if k == 0:
                for c, prof in ((1, P), (2, wrap)):
                    for j, a in enumerate(accs):
                        r, ch = sem.bound_accumulator(Scalar(64), a, prof)
                        got = (int(out[4 * c * n + j]), int(out[4 * c * n + n + j]))
                        assert got == (r, int(ch)), (name, prof.accumulator, a)


# --------------------------------------------------------------------------- engines
def _wrap_net():
    """A population whose sums leave the payload range: injections into port a, and
    its own payloads through weights of up to 127 into port b; the sum of both is sent."""
    from tests.support.vmbuild import add_pop, connect, network, obj
    prof = dataclasses.replace(P, accumulator="wrap")
    net = network(profile=prof)
    o = obj("x", [("rdin", 1, 0), ("rdin", 2, 1), ("add", 3, 1, 2), ("send", 3, 0), ("end",)],
            regs=["a", "b", "s"], inputs=["a", "b"], outputs=["p"], profile=prof)
    add_pop(net, "X", o, 3)
    connect(net, "X", "p", "X", "b", np.array([[127, -128, 3], [90, 90, 90], [-7, 0, 127]]))
    return net


def test_wrapping_accumulators_agree_with_the_reference(engine):
    """Under ``accumulator = "wrap"`` every engine wraps the sums to payload_bits and
    counts the sums it wrapped (vm.semantics.bound_accumulator)."""
    from tests.support.diff import assert_same
    from tests.support.vmbuild import run_engines
    rng = np.random.default_rng(4)
    hi = 1 << (P.payload_bits + 3)
    inj = [[("a", rng.integers(-hi, hi, size=(4, 3)))] for _ in range(6)]
    ref, other = run_engines(_wrap_net(), 6, inj, agents=4, engines=("reference", engine))
    assert ref[0][-1]["X.acc_clips"].sum() > 0          # (sums did wrap)
    assert_same(ref, other)


def test_what_the_semantics_read_changes_the_lanes_cache_key():
    """The lanes source is cached under vm.codegen.lanes.codegen_inputs: the inputs the
    semantics read beside ucc's own source (the rounding, the accumulator policy and the
    clip ranges of the profile) change it, as they change the source."""
    import copy

    from tests.support.vmbuild import connect
    from vm.codegen import lanes
    from vm.state import State

    def key_and_source(net):
        st = State(net, 2, 1)
        args = (net, list(st.pops.values()), list(st.conns))
        return lanes.codegen_inputs(*args, 32), lanes.generate(*args, 32)[0]

    net = _wrap_net()
    connect(net, "X", "p", "X", "a", np.full((3, 3), 2), name="plastic",
            learning=Learning([parse_rule("dt = 2^-1*x0*y1", P),
                               parse_rule("dw = 2^-2*t", P)], "nearest"))
    base = key_and_source(net)
    stoch = copy.deepcopy(net)
    stoch.connections[-1].learning.rounding = "stochastic"
    sat = copy.deepcopy(net)
    sat.profile = dataclasses.replace(net.profile, accumulator="saturate")
    tags = copy.deepcopy(net)
    tags.profile = dataclasses.replace(net.profile, tag_bits=net.profile.tag_bits - 1)
    for other in (stoch, sat, tags):
        k, src = key_and_source(other)
        assert src != base[1] and k != base[0]


WIDE = [("dt = 2^-13*t*w*y1*y1 + 2^-18*x0 - 2^-2*t", "dw = 2^-1*x0*t - 2^-3*w*y1", "nearest"),
        ("dt = 2^-13*t*w*y1*y1 + 2^-18*x0 - 2^-2*t", "dw = 2^-1*x0*t - 2^-3*w*y1",
         "stochastic")]


@pytest.mark.parametrize("rule", WIDE, ids=[r[2] for r in WIDE])
def test_rules_beyond_int32_agree_with_the_reference(rule):
    """Rules whose scaled sums may pass int32 run on int64 lanes inside an int32-lane
    library (VW values, CLIPW clips): the same values and clips as the reference."""
    from tests.support import diff as D
    from tests.support.vmbuild import lanes_available
    if not lanes_available():
        pytest.skip("no C++ compiler for the lanes engine")
    net = D.build(D.TRACE_PROG, [[0, 0, 0]] * D.NREGS, D.SIZE, rule)
    assert not rule_fits32(net.connections[-1].learning, P)
    ref, lanes, comp = D.final_states(net, ("reference", "lanes", "compiled"), 17,
                                      (1, 2, 30, 5), 5)
    assert ref[0] and any(s["plastic.clips"].any() for s in ref[0])
    D.assert_same(ref, lanes)
    D.assert_same(ref, comp)
