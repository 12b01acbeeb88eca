"""C++ code generation for the ``lanes`` VM engine (vm/engines/lanes.py): agents in SIMD lanes.

The ``compiled`` engine (vm.codegen.cgen) runs one agent at a time.  This generator
runs a *block* of agents in lockstep: every register, port, trace and weight of the
block is a vector ``V`` with one lane per agent (GCC's vector extensions, compiled as C++
so that ``c ? a : b`` works on vectors), and every decoded instruction is one vector
operation.  Two widths (:class:`Width`): lanes of int32, 16 agents per 512-bit vector
(the default), or of int64, 8 agents.  With int32 lanes an instruction runs natively
only when :func:`native32` proves that every intermediate of its C fits int32 for any
operands in the state range; the others (multiplies, wide shifts) widen their
operands to int64 (``VW``), compute exactly as the int64 lanes do, and narrow the bounded
result.  Accumulators and event counters are int64 in both widths.  The instruction's
expression is the compiled engine's: both run its ISA table semantics function through
the C-expression kernel (:func:`vm.codegen.cgen.instruction_c`) and bound it with the
kernel's ``bound`` (the two macros that C uses, SHL and BOOL, have a scalar and a vector
definition), so the ISA table is the one source of instruction semantics.

Control flow is predicated.  Each lane has an active mask ``m`` and a pending branch
target ``tg``: a taken branch parks the lane (m = 0, tg = target), a label re-activates
the lanes parked on it, ``end`` parks a lane for good.  Branches only go forward, so one
pass in address order runs every lane's own path.  When no lane is active the code jumps
straight to the next label (a gated-off neuron costs a few vector operations).

A block gathers its agents' state from the State arrays (layout (., A, N)) into an
aligned buffer once per ``ucc_run`` call, runs all requested steps, and scatters it
back, so the host interface works between calls exactly as for the other engines.
Skipping is exact and block-wide (docs/engines.md): a population is skipped when no
lane received input and its last run without input changed no state; learning
evaluates only the synapses its last evaluation changed and those whose x0 column or
trace row changed.  These memos live in the block, so they start fresh each call.

The per-instruction code is here; the step around it (gather and scatter, delivery,
bounds, learning, the block function) is in :mod:`vm.codegen.lanes_step`.

Faults: a lane records its first fault; the block stops after the population in which
one of its lanes faulted, so the earliest (step, population, agent, neuron) is the
reference's.  Identifiers are made from indices only and every pasted value goes through
:func:`vm.codegen.cgen.lit`.
"""
from __future__ import annotations

from ucc.isa.kernels import CVal
from ucc.isa.table import ALU, BRANCH, END, JUMP, NOP, READ, SEND, TRACE

from .. import semantics as sem
from ..faults import PORT_CODE
from .cblock import CBlock
from .cgen import (CONN_FIELDS, HEADER, CodegenError, Layout, gate_prefix, instruction_c,
                   instruction_signature, kernel, lit, literal_tables, pointer_table,
                   trace_index, written_before_read)
from .lanes_step import (RUNNER, STATIC_TABLES, emit_block, emit_tables, emit_transfer,
                         probe_rows, profile_stages)
from .plan import Buf, ConnPlan, PopPlan
from .width import Width, accumulator_plan, fits32, native32, uniform_ports

LB = Width(32).LB                  # agents per block with int32 lanes (the default)

POP_SLOTS = ("regs", "acc", "pending", "out0", "out1", "sent0", "sent1", "traces", "ovf",
             "acc_clips", "trace_clips")
CONN_SLOTS = CONN_FIELDS

VECTOR_HEADER = r"""
/* lane_t: a narrow lane value (LANE_BITS); V one per lane; VW the same lanes as int64 */
typedef lane_t V __attribute__((vector_size(sizeof(lane_t) * LB)));
typedef ulane_t U __attribute__((vector_size(sizeof(lane_t) * LB)));
#if LANE_BITS == 32
typedef int64_t VW __attribute__((vector_size(8 * LB), aligned(64)));
typedef uint64_t UW __attribute__((vector_size(8 * LB), aligned(64)));
#else
typedef V VW;
typedef U UW;
#endif
static const V ZV = {0};
static const VW ZW = {0};
#define LD(p) (*(const V *)(p))                  /* lane arrays are 64-byte aligned */
#define ST(p, v) (*(V *)(p) = (v))
#define LDW(p) (*(const VW *)(p))                 /* int64 lane arrays (i64 *) */
#define STW(p, v) (*(VW *)(p) = (v))
#define BOOL(c) (-(c))                           /* a lane comparison (-1 / 0) as 1 / 0 */
#if LANE_BITS == 32 && defined(__AVX512F__)
#include <immintrin.h>
/* int32 lanes to int64 and back (vpmovsxdq / vpmovqd: GCC's generic conversions of a
   1024-bit vector go lane by lane) */
typedef union { V v; __m256i h[2]; } V_halves;
typedef union { VW w; __m512i q[2]; } VW_halves;
static inline VW WID(V x) {
  V_halves u; u.v = x; VW_halves r;
  r.q[0] = _mm512_cvtepi32_epi64(u.h[0]); r.q[1] = _mm512_cvtepi32_epi64(u.h[1]);
  return r.w;
}
static inline V NAR(VW x) {
  VW_halves u; u.w = x; V_halves r;
  r.h[0] = _mm512_cvtepi64_epi32(u.q[0]); r.h[1] = _mm512_cvtepi64_epi32(u.q[1]);
  return r.v;
}
static inline V NEQW(VW a, VW b) {         /* a != b as narrow lanes (-1 / 0) */
  VW_halves x, y; x.w = a; y.w = b;
  const __mmask16 k = (__mmask16)(_mm512_cmpneq_epi64_mask(x.q[0], y.q[0])
                                  | (_mm512_cmpneq_epi64_mask(x.q[1], y.q[1]) << 8));
  return (V)_mm512_maskz_set1_epi32(k, -1);
}
static inline VW CLIPW(VW x, long long lo, long long hi) {   /* min/max per half */
  VW_halves u; u.w = x;
  const __m512i l = _mm512_set1_epi64(lo), h = _mm512_set1_epi64(hi);
  u.q[0] = _mm512_min_epi64(_mm512_max_epi64(u.q[0], l), h);
  u.q[1] = _mm512_min_epi64(_mm512_max_epi64(u.q[1], l), h);
  return u.w;
}
#elif LANE_BITS == 32
#define WID(x) __builtin_convertvector((x), VW)   /* int32 lanes to int64 and back */
#define NAR(x) __builtin_convertvector((x), V)
#define CLIPW(x, lo, hi) ((x) < (lo) ? (lo) : (x) > (hi) ? (hi) : (x))
#define NEQW(a, b) NAR((a) != (b))
#else
#define WID(x) (x)
#define NAR(x) (x)
#define CLIPW(x, lo, hi) ((x) < (lo) ? (lo) : (x) > (hi) ? (hi) : (x))
#define NEQW(a, b) ((a) != (b))
#endif
#if LANE_BITS == 32
static inline VW SHL(VW x, VW s) { return (VW)((UW)x << (UW)s); }
static inline VW SHL(VW x, long long s) { return (VW)((UW)x << s); }
#endif
static inline V SHL(V x, V s) { return (V)((U)x << (U)s); }
static inline V SHL(V x, long long s) { return (V)((U)x << s); }
#if defined(__AVX512F__) && LANE_BITS == 32
#include <immintrin.h>
static inline int ANY(V m) { return _mm512_test_epi32_mask((__m512i)m, (__m512i)m) != 0; }
#elif defined(__AVX512F__) && LANE_BITS == 64
#include <immintrin.h>
static inline int ANY(V m) { return _mm512_test_epi64_mask((__m512i)m, (__m512i)m) != 0; }
#else
static inline int ANY(V m) {                     /* any lane non-zero */
  lane_t t = 0;
  for (int l = 0; l < LB; l++) t |= m[l];
  return t != 0;
}
#endif
"""


# --------------------------------------------------------------------------- programs
def _labels(ops) -> list[int]:
    """Addresses that some branch or jump targets (inside the program)."""
    n = len(ops)
    return sorted({int(op.target) for op in ops if op.klass in (BRANCH, JUMP)
                   and op.target < n})


def _emit_op(op, nxt: str, pp: PopPlan, prof, kern, track: bool, o: list[str]) -> None:
    """One instruction on all lanes: V values, m the active lanes (-1 / 0)."""
    kind = op.klass
    addr = int(op.addr)
    if track:
        o.append(f"  cyc += m & {int(op.cycles)}; {{ const V e = m & (cyc > "
                 f"{lit(prof.cycle_budget)}); if (ANY(e)) FAULTS(2, {addr}, e); }}")
    ab = f"const V a = r{op.ra}, b = r{op.rb}; (void)a; (void)b;"
    if kind == ALU:
        bound, event = kern.bound("v", op.ins.policy)
        if pp.lw.bits == 64 or native32(op, prof):
            T, Z, ab2, narrow = "V", "ZV", ab, ""
        else:                    # widened: int64 lanes, exactly as the 64-bit engine
            T, Z, narrow = "VW", "ZW", "NAR"
            ab2 = f"const VW a = WID(r{op.ra}), b = WID(r{op.rb}); (void)a; (void)b;"
            if op.ins.policy == "sat":     # the same bound, as min/max (see CLIPW)
                bound = f"r = CLIPW(v, {lit(kern.lo)}, {lit(kern.hi)});"
        s = f"  {{ {ab2} const {T} v = {Z} + {instruction_c(op, kern, 'a', 'b')}; {T} r; {bound}"
        if event:
            ne = "NEQW(r, v)" if narrow else "(r != v)"
            s += (f" const V e = m & {ne}; if (ANY(e)) {{ STW(O{op.rd}, "
                  f"LDW(O{op.rd}) - WID(e)); chg = 1; if (strict) FAULTS(1, {addr}, e); }}")
        s += f" r{op.rd} = m ? {narrow}(r) : r{op.rd}; }}"
        o.append(s)
    elif kind == BRANCH:
        t = int(op.target)
        o.append(f"  {{ {ab} const V c = m & {instruction_c(op, kern, 'a', 'b')}; "
                 f"tg = c ? ZV + {t} : tg; m &= ~c; }} if (!ANY(m)) goto {nxt};")
    elif kind == JUMP:
        o.append(f"  tg = m ? ZV + {int(op.target)} : tg; m = ZV; goto {nxt};")
    elif kind == END:
        o.append(f"  m = ZV; goto {nxt};")
    elif kind == READ:
        q = int(op.port)
        o.append(f"  r{op.rd} = m ? {pp.acc_now(q)} : r{op.rd};")
    elif kind == SEND:
        q = int(op.port)
        blk = CBlock("V")
        w = blk.num(sem.send_payload(blk, CVal(f"r{op.ra}"), prof))
        push = (f" if (ANY(m) && !ANY(s0)) SL{q}[1 + SL{q}[0]++] = n;" if pp.lists else "")
        o.append(f"  {{ {' '.join(blk.lines)} const V s0 = LD(SNT{q}); "
                 f"ST(OUT{q}, m ? {w} : LD(OUT{q})); ST(SNT{q}, s0 | (m & 1)); "
                 f"snd |= ANY(m);{push} }}")
    elif kind == TRACE:
        idx = trace_index(op, pp.T)
        blk = CBlock("V")
        w, clipped = sem.trace_value(blk, CVal(f"r{op.ra}"), prof)
        w = blk.num(w)
        o.append(f"  {{ {' '.join(blk.lines)} const V old = LD(Y{idx}), c = m & "
                 f"{blk.flag(clipped)}; STW(YC{idx}, LDW(YC{idx}) - WID(c)); "
                 f"chg |= ANY(c | (m & ({w} != old))); ST(Y{idx}, m ? {w} : old); }}")
    elif kind == NOP:
        o.append("  ;")


def branch_chains(ops, labels) -> dict:
    """addr -> the run of conditional branches starting there that all go to the same
    target with nothing between them and no label inside the run (the short-circuit
    '&&' of an 'if').  A lane takes the target if any condition holds for it, as
    branch by branch (conditions have no effects); only without cycle tracking, which
    counts each branch a lane executes."""
    out, k = {}, 0
    while k < len(ops):
        run = [ops[k]]
        while (run[-1].klass == BRANCH and k + len(run) < len(ops)
               and ops[k + len(run)].klass == BRANCH
               and int(ops[k + len(run)].target) == int(run[0].target)
               and int(ops[k + len(run)].addr) not in labels):
            run.append(ops[k + len(run)])
        if len(run) > 1:
            out[int(run[0].addr)] = run
        k += len(run)
    return out


def _pop_function(pp: PopPlan, prof, kern) -> list[str]:
    ops = pp.prog.ops
    n_ops = len(ops)
    track = pp.prog.max_cycles > prof.cycle_budget
    labels = _labels(ops)
    written = sorted(pp.written)
    k, N = pp.k, pp.N
    o = [f"/* population {k}: {n_ops} words, {N} neurons */",
         f"static void pop{k}(lane_t *L, const V VALID, i64 step, int par, int strict, "
         f"i64 *F, int *bad, int *snd_out, int *chg_out) {{",
         "  int snd = 0, chg = 0; (void)step; (void)strict; (void)F; (void)bad;"]
    for r in pp.used:
        o.append(f"  lane_t *R{r} = L + {pp.reg[r]}; i64 *O{r} = (i64 *)(L + {pp.ovf[r]}); "
                 f"(void)O{r};")
    for q in range(pp.pin):
        t = pp.acc_type(q)
        o.append(f"  const {t} *ACC{q} = (const {t} *)(L + {pp.acc[q]});")
        if pp.accu[q]:           # one value for every neuron: read once, not per neuron
            o.append(f"  const V UA{q} = {pp.acc_read(q, f'ACC{q}')}; (void)UA{q};")
    for q in range(pp.pout):
        o.append(f"  lane_t *OUTB{q} = L + (par ? {pp.out[1][q]} : {pp.out[0][q]}), "
                 f"*SNTB{q} = L + (par ? {pp.sent[1][q]} : {pp.sent[0][q]});")
        if pp.lists:
            o.append(f"  int32_t *SL{q} = (int32_t *)(L + (par ? {pp.sl[1][q]} : "
                     f"{pp.sl[0][q]}));")
    if pp.has_trace:
        for t in range(pp.T):
            o.append(f"  lane_t *YB{t} = L + {pp.tr[t]}; i64 *YC{t} = (i64 *)(L + {pp.trc[t]}); (void)YB{t}; "
                     f"(void)YC{t};")
    checked = sem.checked_ports(pp.prog, prof)
    temps = written_before_read(ops)        # temporaries cannot keep a population awake
    g = gate_prefix(ops, prof)
    gate_off = ""
    if g is not None:
        # 'rdin rX, gate; bz rX, <end>' with the gate 0 on every lane: only rX = 0
        x, port = g
        mark = "" if x in temps else " chg |= ANY(nw != old);"
        gate_off = (f"{{ lane_t *px = R{x} + n * LB; const V old = LD(px), "
                    f"nw = VALID ? ZV : old;{mark} ST(px, nw); continue; }}")
        if pp.accu[port]:        # one gate for all neurons: tested once, before the loop
            # (not under --strict when a port is checked: every neuron's ports are)
            unless = "!strict && " if checked else ""
            o.append(f"  if ({unless}!ANY(UA{port} & VALID)) {{ for (int n = 0; n < {N}; n++) "
                     f"{gate_off} *snd_out = 0; *chg_out = chg; return; }}")
            gate_off = ""
    o.append(f"  for (int n = 0; n < {N}; n++) {{")
    for q, lo, hi in checked:
        # --strict: the neuron's step begins with its ports in their declared ranges; a
        # lane keeps its first fault (its value and port in the address slot, as cgen's)
        blk = CBlock("V", "ZV")
        bad = blk.flag(sem.outside_port_range(blk, CVal("pv"), lo, hi))
        o.append(f"    if (strict) {{ const V pv = {pp.acc_now(q)}, e = VALID & {bad}; "
                 f"if (ANY(e)) for (int l2 = 0; l2 < LB; l2++) if (e[l2] && !F[LB + l2]) {{ "
                 f"F[l2] = step; F[LB + l2] = 3; F[2 * LB + l2] = KPOP; F[3 * LB + l2] = n; "
                 f"F[4 * LB + l2] = (i64)pv[l2] * {lit(PORT_CODE)} + {int(q)}; *bad = 1; }} }}")
    if gate_off:
        o.append(f"    if (!ANY({pp.acc_now(port)} & VALID)) {gate_off}")
    for r in pp.used:
        o.append(f"    V r{r} = LD(R{r} + n * LB);")
    for q in range(pp.pout):
        o.append(f"    lane_t *OUT{q} = OUTB{q} + n * LB, *SNT{q} = SNTB{q} + n * LB; "
                 f"(void)OUT{q}; (void)SNT{q};")
    if pp.has_trace:
        for t in range(pp.T):
            o.append(f"    lane_t *Y{t} = YB{t} + n * LB; (void)Y{t};")
    o.append("    V m = VALID, tg = ZV - 1; (void)tg;")
    if track:
        o.append("    V cyc = ZV;")
    body: list[str] = []
    chains = {} if track else branch_chains(ops, labels)
    skip = set()
    for op in ops:
        a = int(op.addr)
        if a in skip:
            continue
        nl = next((x for x in labels if x > a), None)
        nxt = f"L{nl}" if nl is not None else "Lend"
        if a in labels:
            body.append(f"L{a}: m |= VALID & (tg == {a}); if (!ANY(m)) goto {nxt};")
        if a in chains:                 # branches to one target, back to back: one test
            run = chains[a]
            conds = " | ".join(instruction_c(x, kern, f"r{x.ra}", f"r{x.rb}") for x in run)
            t = int(op.target)
            body.append(f"  {{ const V c = m & ({conds}); tg = c ? ZV + {t} : tg; m &= ~c; }} "
                        f"if (!ANY(m)) goto {nxt};")
            skip.update(int(x.addr) for x in run[1:])
            continue
        _emit_op(op, nxt, pp, prof, kern, track, body)
    o.extend("    " + line for line in body)
    o.append("    Lend:")
    # a run changed something: a state register, counter, trace or send.  Temporaries
    # (written before read on every path) do not count: a second run without input from
    # the same state registers computes the same temporaries (docs/engines.md).
    for r in written:
        if r in temps:
            o.append(f"    ST(R{r} + n * LB, r{r});")
        else:
            o.append(f"    chg |= ANY(LD(R{r} + n * LB) != r{r}); ST(R{r} + n * LB, r{r});")
    o.append("    ;")
    o.append("  }")
    o.append("  *snd_out = snd; *chg_out = chg;")
    o.append("}")
    o.append("")
    return o


FAULTS_MACRO = ("#define FAULTS(kind, addr, E) do { for (int l2 = 0; l2 < LB; l2++) "
                "if (E[l2] && !F[LB + l2]) { F[l2] = step; F[LB + l2] = (kind); "
                "F[2 * LB + l2] = KPOP; F[3 * LB + l2] = n; F[4 * LB + l2] = (addr); "
                "*bad = 1; } } while (0)")


def generate(net, pops: list, conns: list, bits: int = 32) -> tuple[str, Layout]:
    """C source for ``net`` (agents in blocks of ``Width(bits).LB`` lanes) plus the
    pointer-table layout (the same for both widths)."""
    prof = net.profile
    lw = Width(bits)
    if bits == 32 and not fits32(prof):
        raise CodegenError("the profile's widths are too large for int32 lanes")
    kern = kernel(prof)
    L, S, pindex = pointer_table(prof, pops, conns, POP_SLOTS, CONN_SLOTS)
    plastic_post = {pindex[cs.conn.post] for cs in conns if cs.conn.plastic}
    buf = Buf(lw)
    plan = accumulator_plan(net, pops, conns, prof) if bits == 32 else None
    wide_acc, pay, wrange = (plan.wide, plan.pay, plan.wrange) if plan else ({}, {}, {})
    uniform = uniform_ports(net, pops, conns, wide_acc) if bits == 32 else set()
    pplans = [PopPlan(k, ps, prof, buf, k in plastic_post, wide_acc, pay, uniform,
                      plan.sums if plan else None)
              for k, ps in enumerate(pops)]
    T = max(prof.traces, 1)
    cplans = [ConnPlan(c, cs, buf, pplans[pindex[cs.conn.pre]], pplans[pindex[cs.conn.post]], T)
              for c, cs in enumerate(conns)]
    for cp in cplans:
        cp.wrange = wrange.get(cp.c)      # the weights int32 lanes assume (non-plastic)
    out = ["#define UCC_VECTOR 1",
           HEADER.replace("#include <string.h>", "#include <string.h>\n#include <stdlib.h>"),
           f"#define LB {lw.LB}", f"#define LANE_BITS {bits}",
           f"typedef {lw.ctype} lane_t; typedef u{lw.ctype} ulane_t;", VECTOR_HEADER,
           FAULTS_MACRO]
    for cp in cplans:
        out.extend(emit_tables(cp))
    out.append("static void bind_tables(void **P) {")
    out += [f"  c{cp.c}_{t} = (const int32_t *)P[{S[('conn', cp.c)]['t_' + t]}];"
            for cp in cplans if not cp.plastic and not literal_tables(cp.cn.mask)
            for t in STATIC_TABLES]
    out += ["  (void)P;", "}"]
    for pp in pplans:
        out.append(f"#define KPOP {pp.k}")
        out.extend(_pop_function(pp, prof, kern))
        out.append("#undef KPOP")
    out.extend(emit_transfer(pplans, cplans, S, prof))
    out.extend(emit_block(net, pplans, cplans, pindex, prof, S, buf))
    out.append(RUNNER)
    L.probe_rows = probe_rows(pplans)          # for vm.engines.lanes.LanesEngine.run_probed
    return "\n".join(out) + "\n", L


def codegen_inputs(net, pops: list, conns: list, bits: int) -> bytes:
    """Everything :func:`generate` reads, as bytes (the start-up cache's key): the chip
    profile, the network file's injections, the ISA table entries and C of the
    instructions used (:func:`vm.codegen.cgen.instruction_signature`), per population its
    name, size and program (the object, with the names and initial values the loader
    added), per connection
    its ends, mask, current and initial weights and learning.  A test perturbs each of
    them and checks that the key changes (tests/engines/test_lanes_cache.py)."""
    import pickle
    from ucc.cache import array_digest, profile_fingerprint

    parts = [b"bits %d stages %d" % (bits, profile_stages()),
             profile_fingerprint(net.profile).encode(),
             repr([(i.step, i.pop, i.port, i.neurons, i.value) for i in net.injects]).encode(),
             repr(instruction_signature([ps.prog for ps in pops], kernel(net.profile))).encode()]
    objs: dict = {}
    for ps in pops:
        pr = ps.prog
        if id(pr.obj) not in objs:
            objs[id(pr.obj)] = pickle.dumps(pr.obj, protocol=pickle.HIGHEST_PROTOCOL)
        parts += [objs[id(pr.obj)], repr((ps.pop.name, ps.pop.size, pr.path, pr.init,
                                          pr.reg_index, pr.reg_kind, pr.inputs, pr.outputs,
                                          ps.acc.shape[0], ps.out.shape[0])).encode()]
    for cs in conns:
        cn = cs.conn
        # (a plastic connection's cs.W is per-agent state, which the code never holds)
        W = None if cn.plastic else cs.W
        parts += [repr((cn.name, cn.pre, cn.pre_port, cn.post, cn.post_port, cn.index,
                        cn.mask.shape, cn.weights.shape, W is None or W.shape)).encode(),
                  array_digest(cn.mask), array_digest(cn.weights),
                  b"" if W is None else array_digest(W),
                  pickle.dumps(cn.learning, protocol=pickle.HIGHEST_PROTOCOL)]
    return b"\0".join(b"%d:" % len(x) + x for x in parts)


def generate_cached(net, pops: list, conns: list, bits: int = 32) -> tuple[str, Layout]:
    """:func:`generate` through the start-up cache (ucc/cache.py): the same source and
    layout, read back in ~1 ms instead of generated in ~25-45 ms (qlearn.yaml)."""
    from ucc import cache

    k = cache.key("lanes-source", codegen_inputs(net, pops, conns, bits))
    hit = cache.load("lanes-source", k)
    if isinstance(hit, tuple) and len(hit) == 2 and isinstance(hit[0], str):
        return hit
    out = generate(net, pops, conns, bits)
    cache.store("lanes-source", k, out)
    return out

