"""The step of the ``lanes`` engine's C++ (see vm.codegen.lanes): moving a block's
state in and out, spike delivery, accumulator bounds (learning:
vm.codegen.lanes_learn), and the block function
that runs the stages of every step in the reference's order (begin, injections,
deliver, bound, every population, learning).  Each stage is a function of its own, so
the compiler's time stays linear in the size of the network; the small ones (begin,
deliver) are inlined into the step loop while the network is small (SMALL_STAGE)."""
from __future__ import annotations

import os

from ucc.isa.kernels import I64_MAX, I64_MIN, C, CVal

from .. import semantics as sem
from .cblock import CBlock
from .cgen import CodegenError, carray, csr, injection_tables, lit, literal_tables
from .lanes_learn import learn_epochs_stage, learn_stage
from .plan import Buf, ConnPlan, PopPlan
from .width import PENDING_BOUND

# ucc_run's result bits beside 1 (a fault), and the fault kind of a refused agent (the
# generated code #defines them from here; vm.engines.lanes reads them from here)
NO_MEMORY = 2              # a block's buffer could not be allocated
REFUSED = 4                # int32 lanes: some blocks hold a value outside their ranges
OUT_OF_RANGE = 8           # int32 lanes: a weight outside their ranges (nothing ran)
REFUSED_MARK = -1          # faults[agent, 1] of an agent whose block was refused

# kinds of rows in the transfer table: (X, A, N) int64, (X, A, N) bool, (X, A) int64,
# plastic weights / tags (A, post, pre) through the connection's synapse list, and
# non-plastic weights (post, pre), which are only range-checked
X_NEURON, X_SENT, X_AGENT, X_SYN, X_WEIGHTS = 0, 1, 2, 3, 4


def _transfer_rows(pplans, cplans, S, prof) -> list[tuple]:
    """(kind, slot, x, offset, count, scatter_only, conn, wide, lo, hi, stride) per lane
    array to move; [lo, hi] is the range int32 lanes assume of it (ranges_block checks
    it before a block's gather), the int64 range where nothing is assumed.
    scatter_only 1: not gathered (cleared before use); 2: only checked; 3: gathered only
    (a register no instruction writes: its values go back unchanged).  stride 0: one lane array stands
    for every neuron (a uniform port)."""
    no = (I64_MIN, I64_MAX)
    rows = []
    for pp in pplans:
        s = S[("pop", pp.k)]
        rows += [(X_NEURON, s["regs"], r, off, pp.N, 0 if r in pp.written else 3, 0, 0,
                  *prof.state_range) for r, off in pp.reg.items()]
        rows += [(X_AGENT, s["ovf"], r, off, 1, 0, 0, 1, *no) for r, off in pp.ovf.items()]
        if pp.local_traces:
            rows += [(X_NEURON, s["traces"], t, off, pp.N, 0, 0, 0, *prof.trace_range)
                     for t, off in enumerate(pp.tr)]
        if pp.has_trace:
            rows += [(X_AGENT, s["trace_clips"], t, off, 1, 0, 0, 1, *no)
                     for t, off in enumerate(pp.trc)]
        rows += [(X_NEURON, s["acc"], q, off, pp.N, 1, 0, int(pp.accw[q]), *no,
                  0 if pp.accu[q] else 1) for q, off in enumerate(pp.acc)]
        if pp.lw.bits == 32:           # host injections: checked only (never gathered)
            rows += [(X_NEURON, s["pending"], q, 0, pp.N, 2, 0, 0, -PENDING_BOUND,
                      PENDING_BOUND) for q in range(pp.pin)]
        rows += [(X_AGENT, s["acc_clips"], q, off, 1, 0, 0, 1, *no)
                 for q, off in enumerate(pp.accc)]
        for b in (0, 1):
            rows += [(X_NEURON, s[f"out{b}"], q, off, pp.N, 0, 0, 0,
                      # (within the payload range too: the signed sums assume it)
                      *((max(prof.payload_range[0], -pp.pay[q]),
                         min(prof.payload_range[1], pp.pay[q])) if pp.lw.bits == 32
                        else prof.payload_range))
                     for q, off in enumerate(pp.out[b])]
            rows += [(X_SENT, s[f"sent{b}"], q, off, pp.N, 0, 0, 0, *no)
                     for q, off in enumerate(pp.sent[b])]
    for cp in cplans:
        if cp.plastic:
            s = S[("conn", cp.c)]
            rows += [(X_SYN, s[f], cp.Q * cp.Pn, off, len(cp.syn), 0, cp.c, 0, *r)
                     for f, off, r in (("W", cp.W, prof.weight_range), ("T", cp.Tg, prof.tag_range))]
            rows.append((X_AGENT, s["clips"], 0, cp.clips, 1, 0, 0, 1, *no))
            if cp.epochs:
                lr = cp.cn.learning
                if cp.delays is not None:
                    rows.append((X_SYN, s["D"], cp.Q * cp.Pn, cp.delays, len(cp.syn), 0, cp.c,
                                 0, *sem.learning_ranges(prof)["d"]))
                for name, off in cp.hist.items():
                    n = cp.trace_size(name)
                    rows += [(X_NEURON, s[f"H_{name}"], k, off + k * n * cp.pre.lw.LB, n, 0,
                              0, 0, 0, (1 << prof.trace_bits) - 1)
                             for k in range(lr.t_epoch + 1)]
                rows += [(X_NEURON, s["TX"], 0, cp.tx, cp.Pn, 0, 0, 0, 0, lr.t_epoch),
                         (X_NEURON, s["TY"], 0, cp.ty, cp.Q, 0, 0, 0, 0, lr.t_epoch)]
        elif cp.wrange is not None:    # non-plastic weights (read in place): checked only
            rows.append((X_WEIGHTS, S[("conn", cp.c)]["W"], 0, 0, cp.Q * cp.Pn, 2, 0, 0,
                         *cp.wrange))
    return [r + (1,) * (11 - len(r)) for r in rows]       # [10]: the neuron stride


def _uniform_checks(pplans, cplans, S) -> tuple[list[str], list[str]]:
    """The range checks' part for uniform ports: the rows of their connections still
    identical (host weight writes; for the whole call) and host injections the same for
    every neuron (per agent: for a block's agents a0 .. a0 + nv)."""
    calls, agents = [], []
    for cp in cplans:
        if cp.post.accu[int(cp.cn.post_port)]:
            calls.append(f"  {{ const i64 *w = (const i64 *)P[{S[('conn', cp.c)]['W']}]; "
                         f"for (int j = 1; j < {cp.Q}; j++) for (int i = 0; i < {cp.Pn}; i++) "
                         f"if (c{cp.c}_u0[i] >= 0 && w[j * {cp.Pn} + i] != w[i]) return 0; }}")
    for pp in pplans:
        for q in range(pp.pin):
            if pp.accu[q]:
                agents.append(f"  if (((const uint8_t *)P[{S['hp']}])[{pp.k}]) {{ const i64 *pd = "
                              f"(const i64 *)P[{S[('pop', pp.k)]['pending']}] + {q} * A * {pp.N}; "
                              f"for (i64 a = a0; a < a0 + nv; a++) for (int n = 1; n < {pp.N}; n++) "
                              f"if (pd[a * {pp.N} + n] != pd[a * {pp.N}]) return 0; }}")
    return calls, agents


def emit_transfer(pplans, cplans, S, prof) -> list[str]:
    """The transfer table, one function that gathers (or scatters) a block with it, and
    ranges_call and ranges_block: whether every value lies in the range its narrow lanes
    assume."""
    rows = _transfer_rows(pplans, cplans, S, prof)
    calls, agents = _uniform_checks(pplans, cplans, S)
    plastic = [cp for cp in cplans if cp.plastic]
    o = ["static const int64_t XFER[][11] = {"
         + ", ".join("{" + ", ".join(lit(v) for v in r) + "}" for r in rows) + "};",
         "static const int32_t *SFLAT(int c) {", "  switch (c) {"]
    o += [f"    case {cp.c}: return c{cp.c}_sflat;" for cp in plastic]
    o += ["    default: return 0;", "  }", "}",
          # agent by agent (the State's values of a block are contiguous per agent),
          # one loop per direction and width (no test inside the loops)
          "#define MOVE(G, E) do { if (gather) for (i64 l = 0; l < nv; l++) for (i64 n = 0; n < N; n++) E = G; \\",
          "  else for (i64 l = 0; l < nv; l++) for (i64 n = 0; n < N; n++) G = E; } while (0)",
          "static void transfer(void **P, i64 A, i64 a0, i64 nv, lane_t *L, int gather) {",
          f"  for (int r = 0; r < {len(rows)}; r++) {{",
          "    const int64_t *x = XFER[r]; const i64 kind = x[0], X = x[2], off = x[3], N = x[4];",
          "    if (gather ? x[5] == 1 || x[5] == 2 : x[5] >= 2) continue;",
          "    lane_t *ln = L + off; i64 *lw = (i64 *)(L + off); const i64 sn = x[10] * LB;",
          "    if (kind == 0) { i64 *g = (i64 *)P[x[1]] + (X * A + a0) * N;",
          "      if (x[7]) MOVE(g[l * N + n], lw[n * sn + l]); else MOVE(g[l * N + n], ln[n * sn + l]); }",
          "    else if (kind == 1) { uint8_t *g = (uint8_t *)P[x[1]] + (X * A + a0) * N;",
          "      if (gather) for (i64 l = 0; l < nv; l++) for (i64 n = 0; n < N; n++) ln[n * LB + l] = g[l * N + n];",
          "      else for (i64 l = 0; l < nv; l++) for (i64 n = 0; n < N; n++) g[l * N + n] = (uint8_t)(ln[n * LB + l] != 0); }",
          "    else if (kind == 2) { i64 *g = (i64 *)P[x[1]] + X * A + a0;",
          "      if (gather) for (i64 l = 0; l < nv; l++) lw[l] = g[l]; else for (i64 l = 0; l < nv; l++) g[l] = lw[l]; }",
          "    else { i64 *g = (i64 *)P[x[1]] + a0 * X; const int32_t *sf = SFLAT((int)x[6]);",
          "      MOVE(g[l * X + sf[n]], ln[n * LB + l]); }",
          "  }", "}",
          f"#define NO_MEMORY {NO_MEMORY}    /* ucc_run's result bits (see RUNNER) */",
          f"#define REFUSED {REFUSED}", f"#define OUT_OF_RANGE {OUT_OF_RANGE}",
          f"#define REFUSED_MARK ({REFUSED_MARK})    /* faults[agent][1] of a refused agent */",
          # whether every value lies in its range: the non-plastic weights once per call
          # (ranges_call), the per-agent arrays block by block (ranges_block, just before
          # the block's gather reads the same values)
          "static int ranges_call(void **P, i64 A) {",
          f"  for (int r = 0; r < {len(rows)}; r++) {{",
          "    const int64_t *x = XFER[r]; if (x[0] != 4) continue;",
          "    const i64 *g = (const i64 *)P[x[1]];",
          "    for (i64 n = 0; n < x[4]; n++) if (g[n] < x[8] || g[n] > x[9]) return 0;",
          "  }"] + calls + [
          "  (void)A; return 1;",
          "}",
          "static int ranges_block(void **P, i64 A, i64 a0, i64 nv) {",
          f"  for (int r = 0; r < {len(rows)}; r++) {{",
          "    const int64_t *x = XFER[r]; const i64 kind = x[0], X = x[2], N = x[4], lo = x[8], hi = x[9];",
          "    if (x[5] == 1 || (kind != 0 && kind != 3)) continue;",
          "    const i64 *g = (const i64 *)P[x[1]];",
          "    if (kind == 0) { const i64 *v = g + (X * A + a0) * N;",
          "      for (i64 k = 0; k < nv * N; k++) if (v[k] < lo || v[k] > hi) return 0; }",
          "    else { const int32_t *sf = SFLAT((int)x[6]);",
          "      for (i64 a = a0; a < a0 + nv; a++) for (i64 n = 0; n < N; n++) {",
          "        const i64 v = g[a * X + sf[n]]; if (v < lo || v > hi) return 0; } }",
          "  }"] + agents + [
          "  return 1;",
          "}",
          # the first call writes one value per page of every array it moves, on one
          # thread: the threads of the run then take no page faults (in a VM, the
          # copy-on-write of zero pages under several threads costs IPIs)
          "static void prefault(void **P, i64 A) {",
          f"  for (int r = 0; r < {len(rows)}; r++) {{",
          "    const int64_t *x = XFER[r]; const i64 kind = x[0], X = x[2], N = x[4];",
          "    if (x[5] >= 2) continue;                 /* never written by the run */",
          "    if (kind == 1) { volatile uint8_t *g = (uint8_t *)P[x[1]] + X * A * N;",
          "      for (i64 k = 0; k < A * N; k += 4096) g[k] = g[k]; continue; }",
          "    volatile i64 *g = (i64 *)P[x[1]] + (kind == 0 ? X * A * N : kind == 2 ? X * A : 0);",
          "    const i64 n = kind == 0 ? A * N : kind == 2 ? A : kind == 3 ? A * X : N;",
          "    for (i64 k = 0; k < n; k += 512) g[k] = g[k];",
          "  }",
          "}", ""]
    return o


def _deliver(cp: ConnPlan, S) -> list[str]:
    """Exact sums: into int64 accumulators, or narrow ones where vm.codegen.width proved that
    the sum fits."""
    cn, c = cp.cn, cp.c
    pre, post = cp.pre, cp.post
    pq, qq = int(cn.pre_port), int(cn.post_port)
    if not (0 <= pq < pre.pout and 0 <= qq < post.pin):
        raise CodegenError("connection port out of range")
    npre = int(cn.mask.any(axis=0).sum())
    o = [f"    {{ /* conn {c} (the step loop checked that the sender spiked) */",
         f"      const lane_t *DS = L + (par ? {pre.sent[0][pq]} : {pre.sent[1][pq]}), "
         f"*DP = L + (par ? {pre.out[0][pq]} : {pre.out[1][pq]});",
         f"      {post.acc_type(qq)} *AC = ({post.acc_type(qq)} *)(L + {post.acc[qq]});"]
    if not cp.plastic:
        o.append(f"      const i64 *W = (const i64 *)P[{S[('conn', c)]['W']}];")
    if pre.lists:                      # the neurons that spiked (a pre neuron without
        # synapses here has an empty synapse range, or -1 in c_u0)
        o.append(f"      const int32_t *SLD = (const int32_t *)(L + (par ? {pre.sl[0][pq]} : "
                 f"{pre.sl[1][pq]}));")
        head = "for (int i2 = 0; i2 < SLD[0]; i2++) { const int i = SLD[1 + i2]; "
    else:
        head = f"for (int i2 = 0; i2 < {npre}; i2++) {{ const int i = c{c}_pre[i2]; "
    o.append(f"      {head}"
             f"const V dp = LD(DP + i * LB), nz = (LD(DS + i * LB) != 0) & (dp != 0);")
    o.append("        if (!ANY(nz)) continue;")
    wide = post.accw[qq]
    m = C(64)
    pay = C.expr(sem.spike_payload(m, CVal("nz", cond=True), CVal("dp")))

    def add(w: str) -> str:                # the synapse's exact contribution
        return C.expr(sem.synapse_input(m, CVal(w), CVal("pay")))
    if post.accu[qq]:                  # one sum for all post neurons: row 0's synapses
        o.append(f"        const V pay = {pay};")
        o.append(f"        const int f0 = c{c}_u0[i]; if (f0 >= 0) ST(AC, LD(AC) + "
                 f"{add('(lane_t)W[f0]')});")
        o.append(f"        tch[{post.k}] = 1; }}")
        o.append("    }")
        return o
    o.append(f"        const {'VW' if wide else 'V'} pay = {'WID' if wide else ''}({pay});")
    o.append(f"        for (int s2 = c{c}_ptr[i]; s2 < c{c}_ptr[i + 1]; s2++) {{ "
             f"{'i64' if wide else 'lane_t'} *ac = AC + c{c}_post[s2] * LB;")
    w = (f"{'WID' if wide else ''}(LD(L + {cp.W} + c{c}_ls[s2] * LB))" if cp.plastic
         else f"({'i64' if wide else 'lane_t'})W[c{c}_flat[s2]]")
    if wide:
        o.append(f"          STW(ac, LDW(ac) + {add(w)}); }}")
    else:
        o.append(f"          ST(ac, LD(ac) + {add(w)}); }}")
    o.append(f"        tch[{post.k}] = 1; }}")
    o.append("    }")
    return o


def _bound_acc(pp: PopPlan, prof) -> list[str]:
    o = ["    {                    /* the step loop checked that input arrived */"]
    for q in range(pp.pin):
        wide = pp.accw[q]
        T, t, ld, st = ("VW", "i64", "LDW", "STW") if wide else ("V", "lane_t", "LD", "ST")
        # vm.semantics' bound (wide: clips as CLIPW, min/max; GCC splits ?: badly)
        blk = CBlock(T, "ZW" if wide else "ZV", clipw=wide)
        r, changed = sem.bound_accumulator(blk, CVal("v"), prof)
        b, ch = " ".join(blk.lines), blk.flag(changed)
        # clip events counted in cl (narrow lanes: this step's, added to the counter)
        cl0 = f"LDW(L + {pp.accc[q]})" if wide else "ZV"
        end = (f"STW(L + {pp.accc[q]}, cl); }}" if wide else
               f"STW(L + {pp.accc[q]}, LDW(L + {pp.accc[q]}) + WID(cl)); }}")
        n_arr, clip = ((1, f"cl += {ch} & {pp.N};") if pp.accu[q] else
                       (pp.N, f"cl -= {ch};"))     # a uniform sum: N neurons clip
        guard = f"if (s == 0 && hp[{pp.k}]) " if pp.noclip[q] else ""
        o.append(f"      {guard}{{ {t} *x = ({t} *)(L + {pp.acc[q]}); {T} cl = {cl0}; "
                 f"for (int n = 0; n < {n_arr}; n++) {{ const {T} v = {ld}(x + n * LB); "
                 f"{b} {clip} {st}(x + n * LB, {blk.num(r)}); }} " + end)
    o.append(f"      ad[{pp.k}] = 1; }}")
    return o


STATIC_TABLES = ("ptr", "post", "flat", "pre")


def emit_tables(cp: ConnPlan) -> list[str]:
    """A connection's synapse tables.  A static connection's are pointers, bound from the
    pointer table at the start of a run (bind_tables: cgen.synapse_tables' arrays, so a
    layer of millions of synapses costs the C++ compiler nothing); a plastic one's are
    literals (their lane-synapse order is the plan's)."""
    c = cp.c
    if not cp.plastic and not literal_tables(cp.cn.mask):
        o = ["static const int32_t " + ", ".join(f"*c{c}_{t}" for t in STATIC_TABLES) + ";"]
        if cp.post.accu[int(cp.cn.post_port)]:      # into a uniform port: row 0, per pre
            o.append(carray("int32_t", f"c{c}_u0", [i if cp.cn.mask[0, i] else -1
                                                      for i in range(cp.Pn)]))
        return o
    ptr, post, flat = csr(cp.cn.mask, "pre")
    o = [carray("int32_t", f"c{c}_ptr", ptr), carray("int32_t", f"c{c}_post", post),
         carray("int32_t", f"c{c}_flat", flat),
         carray("int32_t", f"c{c}_pre", [i for i in range(len(ptr) - 1) if ptr[i + 1] > ptr[i]])]
    if cp.plastic:
        Pn = cp.Pn
        o.append(carray("int32_t", f"c{c}_ls", [cp.sidx[(f // Pn, f % Pn)] for f in flat]))
        o.append(carray("int32_t", f"c{c}_sj", [j for j, _ in cp.syn]))
        o.append(carray("int32_t", f"c{c}_si", [i for _, i in cp.syn]))
        o.append(carray("int32_t", f"c{c}_sflat", [j * Pn + i for j, i in cp.syn]))
        # row pointers into the (row-major) synapse list, and (post, pre) -> synapse or -1
        o.append(carray("int32_t", f"c{c}_rp", [sum(1 for jj, _ in cp.syn if jj < j)
                                                   for j in range(cp.Q + 1)]))
        o.append(carray("int32_t", f"c{c}_sx", [cp.sidx.get((j, i), -1) for j in range(cp.Q)
                                                   for i in range(Pn)]))
    if cp.post.accu[int(cp.cn.post_port)]:      # into a uniform port: row 0, per pre
        o.append(carray("int32_t", f"c{c}_u0", [i if cp.cn.mask[0, i] else -1
                                                  for i in range(cp.Pn)]))
    return o


INLINE_SMALL_MAX = 160      # populations + connections up to which small stages inline


def profile_stages() -> bool:
    """``UCC_PROFILE_STAGES=1``: no stage is inlined, so that a profiler names each one
    (benchmarks.profile); the code computes the same, a little slower."""
    return os.environ.get("UCC_PROFILE_STAGES", "") not in ("", "0")


def _block_struct(pplans, cplans) -> list[str]:
    NP, NC = max(len(pplans), 1), max(len(cplans), 1)
    return [
        "typedef struct {",
        "  void **P; lane_t *L; i64 A, a0, nv, s, step; int par, strict, bad;",
        "  V VALID; i64 SEED[LB], F[5 * LB]; const uint8_t *hp;",
        f"  int sd[{NP}][2], ad[{NP}], idle[{NP}], tch[{NP}];",
        f"  int mv[{NC}], mz[{NC}], nd[{NC}], dp[{NC}]; i64 mu[{NC}];",
        "} blk_t;",
        # each stage of a step is a function of its own (small functions keep the C++
        # compiler's time linear in the network's size); BLK names the block's state.
        # The small stages (begin: clears; deliver: one connection's spikes) are inlined
        # into the step loop while there are few of them (qlearn.yaml, 92 of them: +3-6%
        # agent-updates/s in alternating runs, +0.6 s to a cold build; docs/engines.md)
        "#define STAGE static __attribute__((noinline)) void",
        "#define SMALL_STAGE static " + ("inline __attribute__((always_inline)) void"
                                         if len(pplans) + len(cplans) <= INLINE_SMALL_MAX
                                         and not profile_stages()
                                         else "__attribute__((noinline)) void"),
        "#define BLK void **P = b->P; lane_t *L = b->L; const i64 A = b->A, a0 = b->a0, "
        "nv = b->nv, s = b->s, step = b->step; const int par = b->par; const V VALID = "
        "b->VALID; const i64 *SEED = b->SEED; const uint8_t *hp = b->hp; int (*sd)[2] = "
        "b->sd; int *ad = b->ad, *tch = b->tch; (void)P; (void)L; (void)A; (void)a0; "
        "(void)nv; (void)s; (void)step; (void)par; (void)VALID; (void)SEED; (void)hp; "
        "(void)sd; (void)ad; (void)tch;",
        ""]


def _acc_elem(pp: PopPlan, q: int, n: str) -> str:
    """Lane l of neuron n of accumulator port q, as an lvalue (a uniform port holds one
    sum for all neurons)."""
    return f"(({pp.acc_type(q)} *)(L + {pp.acc[q]}))[{'0' if pp.accu[q] else n} * LB + l]"


def _stages(net, pplans, cplans, pindex, prof, S, buf: Buf) -> list[str]:
    o: list[str] = []
    for pp in pplans:
        k = pp.k
        o.append(f"SMALL_STAGE begin{k}(blk_t *b) {{ BLK")
        o.append(f"  if (sd[{k}][par]) {{ "
                 + "".join(f"memset(L + (par ? {pp.sent[1][q]} : {pp.sent[0][q]}), 0, "
                           f"{buf.bytes(pp.N)}); " for q in range(pp.pout))
                 + "".join(f"((int32_t *)(L + (par ? {pp.sl[1][q]} : {pp.sl[0][q]})))[0] = 0; "
                           for q in range(pp.pout) if pp.lists)
                 + f"sd[{k}][par] = 0; }}")
        o.append(f"  if (ad[{k}]) {{ "
                 + "".join(f"memset(L + {pp.acc[q]}, 0, "
                           f"{buf.bytes(1 if pp.accu[q] else pp.N, wide=pp.accw[q])}); "
                           for q in range(pp.pin))
                 + f"ad[{k}] = 0; }}")
        sl = S[("pop", k)]
        o.append(f"  if (s == 0 && hp[{k}]) {{ i64 *pend = (i64 *)P[{sl['pending']}];")
        for q in range(pp.pin):
            # (a uniform port's injections are the same for every neuron: ranges_block)
            add = f"if (n == 0) {_acc_elem(pp, q, 'n')} += *pv;" if pp.accu[q] else \
                f"{_acc_elem(pp, q, 'n')} += *pv;"
            o.append(f"    for (int n = 0; n < {pp.N}; n++) for (int l = 0; l < nv; l++) {{ "
                     f"i64 *pv = &pend[({q} * A + a0 + l) * {pp.N} + n]; if (*pv) {{ "
                     f"{add} *pv = 0; tch[{k}] = 1; }} }}")
        o.append("  }")
        o.append("}")
        o.append(f"STAGE bound{k}(blk_t *b) {{ BLK")
        o.extend(_bound_acc(pp, prof))
        o.append("}")
        o.append(f"STAGE run{k}(blk_t *b) {{ BLK")
        o.append("  int snd = 0, chg = 0;")
        o.append(f"  pop{k}(L, VALID, step, par, b->strict, b->F, &b->bad, &snd, &chg);")
        o.append(f"  if (snd) sd[{k}][par] = 1;")
        o.append(f"  b->idle[{k}] = g_skip && !tch[{k}] && !snd && !chg;")
        o.append("}")
    uniform = frozenset((pp.k, q) for pp in pplans for q in range(pp.pin) if pp.accu[q])
    tables = injection_tables(net, pindex, [pp.N for pp in pplans], [pp.pin for pp in pplans],
                              uniform)
    for t in tables:
        o += t.c_arrays()
    o.append("STAGE injections(blk_t *b) { BLK")
    for t in tables:
        pp = pplans[t.k]
        one = f"for (int l = 0; l < nv; l++) {_acc_elem(pp, t.port, 'n')} += v;"
        # a uniform port holds one sum for all neurons; its entries are all-neuron ones
        every = (f"{{ const i64 n = 0; {one} }}" if pp.accu[t.port] else
                 f"for (i64 n = 0; n < {pp.N}; n++) {{ {one} }}")
        o += t.c_entries("  ", every, one, f"tch[{pp.k}] = 1;")
    o.append("}")
    for cp in cplans:
        o.append(f"SMALL_STAGE deliver{cp.c}(blk_t *b) {{ BLK")
        o.extend(_deliver(cp, S))
        o.append("}")
        if cp.plastic:
            o.append(f"STAGE learn{cp.c}(blk_t *b) {{ BLK")
            o.extend(learn_epochs_stage(cp, prof) if cp.epochs else learn_stage(cp, prof))
            o.append("}")
    return o


RECORD = r"""
/* probes recorded in C (vm.engines.lanes.LanesEngine.run_probed): per probe a row (kind, off,
   off1, sent0, sent1, N) and an int32 output (steps, agents, N); kind 0 reads the lane
   array at off, kind 2 the int64 lane array at off, kind 3 a uniform accumulator (one
   value for all neurons), kind 1 an output port: the payload where it was sent this
   step, else 0 */
static const i64 *g_pt = 0; static i64 g_np = 0; static int32_t **g_outs = 0;
static __attribute__((noinline)) void record(blk_t *b, i64 s) {
  for (i64 p = 0; p < g_np; p++) {
    const i64 *r = g_pt + p * 6, N = r[5];
    const lane_t *x = b->L + (r[0] == 1 && b->par ? r[2] : r[1]);
    const i64 *xw = (const i64 *)x;
    const lane_t *sn = r[0] == 1 ? b->L + (b->par ? r[4] : r[3]) : 0;
    int32_t *o = g_outs[p];
    for (i64 n = 0; n < N; n++) for (i64 l = 0; l < b->nv; l++) {
      const i64 v = sn && !sn[n * LB + l] ? 0 : r[0] == 2 ? xw[n * LB + l]
                    : r[0] == 3 ? x[l] : x[n * LB + l];
      o[(s * b->A + b->a0 + l) * N + n] = (int32_t)v;
    }
  }
}
"""


def probe_rows(pplans) -> dict:
    """(population index, kind, index) -> the record row of a probe (see RECORD); only
    registers the program names are in the buffer (the others never change)."""
    rows = {}
    for pp in pplans:
        for r, off in pp.reg.items():
            rows[(pp.k, "reg", r)] = (0, off, 0, 0, 0, pp.N)
        for q, off in enumerate(pp.acc):
            rows[(pp.k, "in", q)] = (3 if pp.accu[q] else 2 if pp.accw[q] else 0, off, 0,
                                     0, 0, pp.N)
        for q in range(pp.pout):
            rows[(pp.k, "out", q)] = (1, pp.out[0][q], pp.out[1][q], pp.sent[0][q],
                                      pp.sent[1][q], pp.N)
    return rows


def emit_block(net, pplans, cplans, pindex, prof, S, buf: Buf) -> list[str]:
    o = _block_struct(pplans, cplans) + RECORD.split("\n")
    o += _stages(net, pplans, cplans, pindex, prof, S, buf)
    o += ["static int block(void **P, i64 A, i64 a0, i64 nv, i64 step0, i64 nsteps, int par, "
          "int strict, i64 *faults) {",
          "#if LANE_BITS == 32",
          "  if (!ranges_block(P, A, a0, nv)) {     /* refused: int64 lanes run these agents */",
          "    for (i64 l = 0; l < nv; l++) faults[(a0 + l) * 5 + 1] = REFUSED_MARK;",
          "    return REFUSED; }",
          "#endif",
          "  blk_t *b = (blk_t *)aligned_alloc(64, (sizeof(blk_t) + 63) / 64 * 64);",
          f"  lane_t *L = (lane_t *)aligned_alloc(64, {buf.bytes(buf.size // buf.lw.LB)});",
          "  if (!L || !b) { free(L); free(b); return NO_MEMORY; }",
          f"  memset(L, 0, {buf.bytes(buf.size // buf.lw.LB)}); memset(b, 0, sizeof *b);",
          "  b->P = P; b->L = L; b->A = A; b->a0 = a0; b->nv = nv; b->strict = strict;",
          f"  b->hp = (const uint8_t *)P[{S['hp']}];",
          "  for (int l = 0; l < LB; l++) { b->VALID[l] = l < nv ? -1 : 0; "
          f"b->SEED[l] = l < nv ? (i64)((const u64 *)P[{S['seeds']}])[a0 + l] : 0; }}",
          f"  for (int k = 0; k < {max(len(pplans), 1)}; k++) b->sd[k][0] = b->sd[k][1] = 1;",
          "  transfer(P, A, a0, nv, L, 1);"]
    for pp in pplans:                 # the spike lists of the gathered sent buffers
        if pp.lists:
            for b in (0, 1):
                for q in range(pp.pout):
                    o.append(f"  {{ int32_t *sl = (int32_t *)(L + {pp.sl[b][q]}); sl[0] = 0; "
                             f"for (int n = 0; n < {pp.N}; n++) if (ANY(LD(L + {pp.sent[b][q]} "
                             f"+ n * LB))) sl[1 + sl[0]++] = n; }}")
    o += [
          "  for (i64 s = 0; s < nsteps && !b->bad; s++) {",
          "    b->s = s; b->step = step0 + s; par ^= 1; b->par = par;"]
    # the cheap guards of every stage are here, so a stage with nothing to do costs no call
    o.append("    memset(b->tch, 0, sizeof b->tch);")
    o += [f"    if (b->sd[{pp.k}][par] || b->ad[{pp.k}] || (s == 0 && b->hp[{pp.k}])) "
          f"begin{pp.k}(b);" for pp in pplans]
    if net.injects:
        o.append("    injections(b);")
    for cp in cplans:
        cond = f"b->sd[{cp.pre.k}][par ^ 1]"
        pres = [i for i in range(cp.Pn) if cp.cn.mask[:, i].any()]
        if len(pres) == 1:            # one sender (a gate's fan-out): did it spike at all?
            pq = int(cp.cn.pre_port)
            cond += (f" && ANY(LD(L + (par ? {cp.pre.sent[0][pq]} : {cp.pre.sent[1][pq]}) + "
                     f"{pres[0]} * LB))")
        o.append(f"    if ({cond}) deliver{cp.c}(b);")
    # (a population whose every port never clips is bounded only when host injections
    # arrive; otherwise its sums just become "to clear" for the next step)
    o += [f"    if (b->tch[{pp.k}]) {{ if (s == 0 && b->hp[{pp.k}]) bound{pp.k}(b); "
          f"else b->ad[{pp.k}] = 1; }}" if all(pp.noclip) else
          f"    if (b->tch[{pp.k}]) bound{pp.k}(b);" for pp in pplans]
    o += [f"    if (!(g_skip && !b->tch[{pp.k}] && b->idle[{pp.k}])) {{ run{pp.k}(b); "
          f"if (b->bad) break; }}" for pp in pplans]
    o.append("    if (b->bad) break;")
    o += [f"    learn{cp.c}(b);" for cp in cplans if cp.plastic]
    o.append("    if (g_np) record(b, s);")
    o += ["  }",
          "  transfer(P, A, a0, nv, L, 0);",
          "  for (int l = 0; l < nv; l++) for (int x = 0; x < 5; x++) "
          "faults[(a0 + l) * 5 + x] = b->F[x * LB + l];",
          "  const int bad = b->bad;",
          "  free(L); free(b);",
          "  return bad;",
          "}"]
    return o


RUNNER = r"""
/* io: [0] step0, [1] parity, [2] strict, [3] threads, [4] agents, [5] nsteps, [6] skip,
   [7] first call (prefault the State), [8] run only the agents an int32 call refused;
   faults: agents x 5 (step, kind, pop, neuron, addr), kind 0 = none, REFUSED_MARK =
   refused (a value of the agent's block is outside the int32 lanes' ranges);
   returns bits: 1 a fault, NO_MEMORY, REFUSED some blocks refused (nothing of
   theirs ran), OUT_OF_RANGE a weight out of range (nothing ran) */
extern "C" int ucc_run(void **P, const i64 *io, i64 *faults);
extern "C" int ucc_run_probed(void **P, const i64 *io, i64 *faults, const i64 *pt, i64 np,
                              int32_t **outs) {
  g_pt = pt; g_np = np; g_outs = outs;
  const int bad = ucc_run(P, io, faults);
  g_pt = 0; g_np = 0; g_outs = 0;
  return bad;
}
extern "C" int ucc_run(void **P, const i64 *io, i64 *faults) {
  const i64 A = io[4], nsteps = io[5], nb = (A + LB - 1) / LB;
  const int par = (int)io[1], strict = (int)io[2];
  int nt = (int)io[3]; if (nt < 1) nt = 1;
  int bad = 0;
  g_skip = (int)io[6];
  bind_tables(P);
  if (io[7]) prefault(P, A);
#if LANE_BITS == 32
  if (!ranges_call(P, A)) return OUT_OF_RANGE;   /* a weight int32 lanes cannot hold */
#endif
  const int only = (int)io[8];
#ifdef _OPENMP
  #pragma omp parallel for schedule(dynamic, 1) num_threads(nt) if (nt > 1 && nb > 1) reduction(|:bad)
#endif
  for (i64 b = 0; b < nb; b++) {
    const i64 a0 = b * LB, nv = A - a0 < LB ? A - a0 : LB;
    if (only && faults[a0 * 5 + 1] != REFUSED_MARK) continue;
    bad |= block(P, A, a0, nv, io[0], nsteps, par, strict, faults);
  }
  return bad;
}
extern "C" int ucc_abi(void) { return 1; }
extern "C" int ucc_lanes(void) { return LB; }
"""

