"""C code generation for the ``compiled`` VM engine (vm/engines/compiled.py).

:func:`generate` turns a loaded network (its decoded programs, connections, learning
rules, injections and chip profile) into one C translation unit.  Per population there is
one function that runs the program for the neurons of one agent: every decoded
instruction becomes a few lines of straight-line C on ``int64_t`` locals, branches
(forward only) become ``goto`` labels.  Spike delivery uses sparse synapse lists per
connection, learning evaluates the rule's integer sum of products once per synapse.

The C for an instruction comes from ONE table, :data:`TEMPLATES`, keyed by mnemonic (a
test checks that every mnemonic of ``ucc.isa.table.INSTRUCTIONS`` has an entry).  ALU
templates give the *exact* result (as the table's semantics function does); the
instruction's policy (wrap / sat / mod / exact) then bounds it exactly as
``ucc.isa.kernels.Scalar.bound`` does.

Nothing the user wrote is pasted into the C source: identifiers are made from indices
(``p3``, ``c7``, ``L12``), and the only values written are Python ints checked by
:func:`lit` (so a crafted population or program name cannot inject code).

The generated code is agent-major: ``ucc_run`` loops over agents (OpenMP, when there are
enough of them) and runs all requested steps of one agent before the next, since agents
never interact.  The order of events inside a step is the reference interpreter's:
begin_step (swap spike buffers, clear ``sent``, injections), deliver (exact int64 sums,
bounded once per accumulator), every population's program in network order, learning
(tag rule then weight rule, per synapse).
"""
from __future__ import annotations

import numbers
from dataclasses import dataclass, field

from ucc.isa.table import ALU, BRANCH, END, INSTRUCTIONS, JUMP, NOP, READ, SEND, TRACE

I64_MIN, I64_MAX = -(1 << 63), (1 << 63) - 1


class CodegenError(Exception):
    """The network cannot be compiled (the caller may fall back to another engine)."""


def lit(v) -> str:
    """An integer literal for C; refuses anything that is not an int in int64 range."""
    if isinstance(v, bool) or not isinstance(v, numbers.Integral):
        raise CodegenError(f"not an integer: {v!r}")
    v = int(v)                 # numpy integers
    if not I64_MIN <= v <= I64_MAX:
        raise CodegenError(f"integer {v} does not fit int64")
    if v == I64_MIN:
        return "(-9223372036854775807LL - 1)"
    return f"{v}LL" if v >= 0 else f"({v}LL)"


# --------------------------------------------------------------------------- templates
# ALU: fn(a, b, i, K) -> C expression of the exact result; a, b are C expressions (the
# source registers), i the immediate (a Python int), K the profile constants.
# BRANCH: fn(a, b, i, K) -> C condition.  Other classes: the class's fixed C (see
# _emit_op); their entry only records that the mnemonic is known.
def _shl(x, s):
    return f"SHL({x}, {s})"


def _sext(a, b, i, K):
    if i == 0:
        return "0LL"
    return f"((({a}) & {lit((1 << i) - 1)}) ^ {lit(1 << (i - 1))}) - {lit(1 << (i - 1))}"


TEMPLATES: dict[str, tuple[str, object]] = {
    # arithmetic
    "add":    (ALU, lambda a, b, i, K: f"{a} + {b}"),
    "sub":    (ALU, lambda a, b, i, K: f"{a} - {b}"),
    "adds":   (ALU, lambda a, b, i, K: f"{a} + {b}"),
    "subs":   (ALU, lambda a, b, i, K: f"{a} - {b}"),
    "addm":   (ALU, lambda a, b, i, K: f"{a} + {b}"),
    "addi":   (ALU, lambda a, b, i, K: f"{a} + {lit(i)}"),
    "addsi":  (ALU, lambda a, b, i, K: f"{a} + {lit(i)}"),
    "neg":    (ALU, lambda a, b, i, K: f"-{a}"),
    "abs":    (ALU, lambda a, b, i, K: f"({a} < 0 ? -{a} : {a})"),
    # multiply (operands are at most 32 bits: the exact product fits int64)
    "mul":    (ALU, lambda a, b, i, K: f"{a} * {b}"),
    "mulm":   (ALU, lambda a, b, i, K: f"{a} * {b}"),
    "mulsh":  (ALU, lambda a, b, i, K: f"({a} * {b}) >> {i}"),
    "mulshr": (ALU, lambda a, b, i, K: f"({a} * {b} + {lit((1 << i) >> 1)}) >> {i}"),
    # bitwise
    "and":    (ALU, lambda a, b, i, K: f"{a} & {b}"),
    "or":     (ALU, lambda a, b, i, K: f"{a} | {b}"),
    "xor":    (ALU, lambda a, b, i, K: f"{a} ^ {b}"),
    "not":    (ALU, lambda a, b, i, K: f"~{a}"),
    "andi":   (ALU, lambda a, b, i, K: f"{a} & {lit(i)}"),
    "ori":    (ALU, lambda a, b, i, K: f"{a} | {lit(i)}"),
    "xori":   (ALU, lambda a, b, i, K: f"{a} ^ {lit(i)}"),
    "zext":   (ALU, lambda a, b, i, K: f"{a} & {lit((1 << i) - 1)}"),
    "sext":   (ALU, _sext),
    # shifts (register amounts use the low 5 bits of rb, as the table says)
    "sll":    (ALU, lambda a, b, i, K: _shl(a, f"({b} & 31)")),
    "srl":    (ALU, lambda a, b, i, K: f"({a} & {lit(K.mask)}) >> ({b} & 31)"),
    "sra":    (ALU, lambda a, b, i, K: f"{a} >> ({b} & 31)"),
    "srar":   (ALU, lambda a, b, i, K: f"({a} + ((1LL << ({b} & 31)) >> 1)) >> ({b} & 31)"),
    "slli":   (ALU, lambda a, b, i, K: _shl(a, str(i))),
    "srli":   (ALU, lambda a, b, i, K: f"({a} & {lit(K.mask)}) >> {i}"),
    "srai":   (ALU, lambda a, b, i, K: f"{a} >> {i}"),
    "srari":  (ALU, lambda a, b, i, K: f"({a} + {lit((1 << i) >> 1)}) >> {i}"),
    # compare / select
    "slt":    (ALU, lambda a, b, i, K: f"BOOL({a} < {b})"),
    "sle":    (ALU, lambda a, b, i, K: f"BOOL({a} <= {b})"),
    "seq":    (ALU, lambda a, b, i, K: f"BOOL({a} == {b})"),
    "sne":    (ALU, lambda a, b, i, K: f"BOOL({a} != {b})"),
    "slti":   (ALU, lambda a, b, i, K: f"BOOL({a} < {lit(i)})"),
    "min":    (ALU, lambda a, b, i, K: f"({a} <= {b} ? {a} : {b})"),
    "max":    (ALU, lambda a, b, i, K: f"({a} >= {b} ? {a} : {b})"),
    # moves and constants
    "mov":    (ALU, lambda a, b, i, K: f"{a}"),
    "ldi":    (ALU, lambda a, b, i, K: lit(i)),
    "lui":    (ALU, lambda a, b, i, K: lit(i << K.imm_bits)),
    # ports and traces (fixed C per class, see _emit_op)
    "rdin":   (READ, None),
    "send":   (SEND, None),
    "trace":  (TRACE, None),
    # control
    "beq":    (BRANCH, lambda a, b, i, K: f"{a} == {b}"),
    "bne":    (BRANCH, lambda a, b, i, K: f"{a} != {b}"),
    "blt":    (BRANCH, lambda a, b, i, K: f"{a} < {b}"),
    "bge":    (BRANCH, lambda a, b, i, K: f"{a} >= {b}"),
    "bz":     (BRANCH, lambda a, b, i, K: f"{a} == 0"),
    "bnz":    (BRANCH, lambda a, b, i, K: f"{a} != 0"),
    "bltz":   (BRANCH, lambda a, b, i, K: f"{a} < 0"),
    "bgez":   (BRANCH, lambda a, b, i, K: f"{a} >= 0"),
    "jmp":    (JUMP, None),
    "nop":    (NOP, None),
    "end":    (END, None),
}


def missing_templates() -> list[str]:
    """Mnemonics of the ISA table without a C template (or with the wrong class)."""
    return [ins.mnemonic for ins in INSTRUCTIONS
            if ins.mnemonic not in TEMPLATES or TEMPLATES[ins.mnemonic][0] != ins.klass]


@dataclass
class K:
    """Profile constants the templates need."""
    bits: int
    imm_bits: int
    mask: int = field(init=False)
    lo: int = field(init=False)
    hi: int = field(init=False)

    def __post_init__(self):
        self.mask = (1 << self.bits) - 1
        self.lo = -(1 << (self.bits - 1))
        self.hi = (1 << (self.bits - 1)) - 1


# --------------------------------------------------------------------------- layout
@dataclass
class Layout:
    """Which array each slot of the pointer table holds (the engine fills it)."""
    slots: list[tuple] = field(default_factory=list)

    def add(self, *key) -> int:
        self.slots.append(key)
        return len(self.slots) - 1


POP_FIELDS = ("regs", "acc", "pending", "out0", "out1", "sent0", "sent1", "traces", "ovf",
              "acc_clips", "trace_clips", "idle", "dirty", "sdirty")
CONN_FIELDS = ("W", "T", "clips", "mvalid", "mu", "mx", "my")


def bound_policy(policy: str, K: K) -> tuple[str, bool]:
    """C statement computing r from v under policy; whether an event is possible."""
    if policy == "exact":
        return "r = v;", False
    if policy == "sat":
        return f"r = v < {lit(K.lo)} ? {lit(K.lo)} : v > {lit(K.hi)} ? {lit(K.hi)} : v;", True
    wrap = f"r = ((v + {lit(1 << (K.bits - 1))}) & {lit(K.mask)}) - {lit(1 << (K.bits - 1))};"
    return wrap, policy == "wrap"


def template(op) -> tuple[str, object]:
    """(class, C template) of a decoded instruction; both C engines take it from here."""
    kind, tpl = TEMPLATES.get(op.ins.mnemonic, (None, None))
    if kind is None or kind != op.klass:
        raise CodegenError(f"no C template for '{op.ins.mnemonic}'")
    return kind, tpl


def trace_index(op, traces: int) -> int:
    """The trace array a 'trace yK' writes (y0 reads as the last trace, as numpy
    indexes)."""
    idx = int(op.port) - 1
    if idx < -traces or idx >= traces:
        raise CodegenError(f"word {int(op.addr)}: trace y{op.port} does not exist")
    return idx % traces


def injection_neurons(inj, size: int, ports: int) -> list[int]:
    """The neurons a network-file injection reaches (all of them when it names none)."""
    if not 0 <= int(inj.port) < ports:
        raise CodegenError("injection port out of range")
    if inj.neurons is None:
        return list(range(size))
    ns = sorted({int(x) % size if -size <= int(x) < size else -1 for x in inj.neurons})
    if ns and ns[0] < 0:
        raise CodegenError("injection neuron out of range")
    return ns


def _emit_op(op, k: int, nops: int, prof, Kc: K, track: bool, out: list[str]) -> None:
    nregs = prof.registers
    for f in ("rd", "ra", "rb"):
        if not 0 <= getattr(op, f) < nregs:
            raise CodegenError(f"word {op.addr}: register {getattr(op, f)} out of range")
    kind, tpl = template(op)
    a, b, i = f"r{op.ra}", f"r{op.rb}", int(op.imm)
    addr = int(op.addr)
    out.append(f"L{addr}:")
    if track:
        out.append(f"  cyc += {int(op.cycles)}; if (cyc > {lit(prof.cycle_budget)}) "
                   f"FAULT(2, {addr});")
    if kind == ALU:
        bound, event = bound_policy(op.ins.policy, Kc)
        s = f"  {{ i64 v = {tpl(a, b, i, Kc)}, r; {bound}"
        if event:
            s += (f" if (r != v) {{ ovf[{int(op.rd)} * A + a]++; chg = 1; "
                  f"if (strict) FAULT(1, {addr}); }}")
        s += f" r{op.rd} = r; }}"
        out.append(s)
    elif kind == BRANCH:
        t = int(op.target)
        out.append(f"  if ({tpl(a, b, i, Kc)}) goto L{t if t < nops else 'end'};")
    elif kind == JUMP:
        t = int(op.target)
        out.append(f"  goto L{t if t < nops else 'end'};")
    elif kind == READ:
        out.append(f"  r{op.rd} = acc[{int(op.port)} * AN + lane];")
    elif kind == SEND:
        plo, phi = prof.payload_range
        out.append(f"  {{ i64 v = {a}; v = v < {lit(plo)} ? {lit(plo)} : v > {lit(phi)} ? "
                   f"{lit(phi)} : v; out[{int(op.port)} * AN + lane] = v; "
                   f"sent[{int(op.port)} * AN + lane] = 1; snd = 1; }}")
    elif kind == TRACE:
        idx = trace_index(op, max(prof.traces, 1))
        lo, hi = prof.trace_range
        out.append(f"  {{ i64 v = {a}; v = v < {lit(lo)} ? {lit(lo)} : v > {lit(hi)} ? "
                   f"{lit(hi)} : v; if (v != {a}) {{ trc[{idx} * A + a]++; chg = 1; }} "
                   f"if (tr[{idx} * AN + lane] != v) {{ tr[{idx} * AN + lane] = v; chg = 1; }} }}")
    elif kind == END:
        out.append("  goto Lend;")
    elif kind == NOP:
        out.append("  ;")


def written_before_read(ops) -> set[int]:
    """Registers that every path writes before it reads them (temporaries): their value
    at the start of a run cannot influence it.  Forward-only code, so one pass in
    address order computes the registers definitely written at each instruction."""
    n = len(ops)
    into: list[frozenset | None] = [None] * (n + 1)
    into[0] = frozenset()
    read_first: set[int] = set()
    written: set[int] = set()
    for pc, op in enumerate(ops):
        have = into[pc]
        if have is None:                       # unreachable
            continue
        for f in ("ra", "rb"):
            if f in op.ins.operands and getattr(op, f) not in have:
                read_first.add(getattr(op, f))
        out = have
        if op.klass in (ALU, READ):
            out = have | {op.rd}
            written.add(op.rd)
        succ = []
        if op.klass in (BRANCH, JUMP):
            succ.append(min(int(op.target), n))
        if op.klass not in (JUMP, END):
            succ.append(pc + 1)
        if op.klass == END:
            succ.append(n)
        for t in succ:
            into[t] = out if into[t] is None else into[t] & out
    return written - read_first


def _pop_function(k: int, ps, prof, Kc: K, S: dict, out: list[str]) -> None:
    prog = ps.prog
    N = int(ps.pop.size)
    ops = prog.ops
    track = prog.max_cycles > prof.cycle_budget
    used = sorted({r for op in ops for f, r in (("rd", op.rd), ("ra", op.ra), ("rb", op.rb))
                   if f in op.ins.operands} | {0})
    written = sorted({op.rd for op in ops if op.klass in (ALU, READ)})
    p = S[("pop", k)]
    out.append(f"/* population {k} ({len(ops)} words, {N} neurons) */")
    out.append(f"static int pop{k}(void **P, i64 A, i64 a, i64 step, int par, int strict, "
               f"int touched, i64 *fault) {{")
    out.append(f"  const i64 N = {N}, AN = A * N; (void)step;")
    out.append(f"  uint8_t *idle = (uint8_t *)P[{p['idle']}];")
    out.append("  if (g_skip && !touched && idle[a]) return 0;")
    out.append(f"  i64 *regs = (i64 *)P[{p['regs']}]; i64 *acc = (i64 *)P[{p['acc']}];")
    out.append(f"  i64 *out = (i64 *)P[par ? {p['out1']} : {p['out0']}];")
    out.append(f"  uint8_t *sent = (uint8_t *)P[par ? {p['sent1']} : {p['sent0']}];")
    out.append(f"  i64 *tr = (i64 *)P[{p['traces']}]; i64 *ovf = (i64 *)P[{p['ovf']}];")
    out.append(f"  i64 *trc = (i64 *)P[{p['trace_clips']}];")
    out.append("  (void)acc; (void)out; (void)sent; (void)tr; (void)ovf; (void)trc;")
    out.append("  int chg = 0, snd = 0;")
    out.append("  for (i64 n = 0; n < N; n++) {")
    out.append("    i64 lane = a * N + n;")
    if track:
        out.append("    i64 cyc = 0;")
    temps = written_before_read(ops)        # temporaries cannot keep a population awake
    g = gate_prefix(ops, prof)
    if g is not None:
        # 'rdin rX, gate; bz rX, <end>': with a zero gate the lane only sets rX = 0
        x, port = g
        mark = "" if x in temps else " chg = 1;"
        out.append(f"    if (acc[{port} * AN + lane] == 0) {{ if (regs[{x} * AN + lane] != 0) "
                   f"{{ regs[{x} * AN + lane] = 0;{mark} }} continue; }}")
    for r in used:
        out.append(f"    i64 r{r} = regs[{r} * AN + lane];")
    body: list[str] = []
    for op in ops:
        _emit_op(op, k, len(ops), prof, Kc, track, body)
    out.extend("    " + line for line in body)
    out.append("    Lend:")
    for r in written:
        if r in temps:
            out.append(f"    regs[{r} * AN + lane] = r{r};")
        else:
            out.append(f"    if (r{r} != regs[{r} * AN + lane]) {{ regs[{r} * AN + lane] = r{r}; "
                       f"chg = 1; }}")
    for r in used:
        if r not in written:
            out.append(f"    (void)r{r};")
    out.append("  }")
    out.append(f"  if (snd) ((uint8_t *)P[{p['sdirty']}])[a * 2 + par] = 1;")
    out.append("  idle[a] = !touched && !chg && !snd;")
    out.append("  return 0;")
    out.append("}")
    out.append("")


def gate_prefix(ops, prof):
    """(rX, port) if the program starts with the usual gate check: 'rdin rX, port;
    bz rX, T' where T ends the program, or 'rdin rX, port; bnz rX, T; end' (what
    ``if gate == 0 { end }`` lowers to), within the cycle budget; else None.  With the
    port at zero such a program's only effect is rX = 0."""
    if len(ops) < 2 or ops[0].klass != READ or ops[1].ra != ops[0].rd:
        return None
    x, mn = ops[0].rd, ops[1].ins.mnemonic
    if mn == "bz":
        t = ops[1].target
        if not (t >= len(ops) or ops[t].klass == END):
            return None
    elif mn == "bnz" and len(ops) > 2 and ops[2].klass == END:
        t = 2
    else:
        return None
    cyc = ops[0].cycles + ops[1].cycles + (ops[t].cycles if t < len(ops) else 0)
    if cyc > prof.cycle_budget:
        return None
    return int(x), int(ops[0].port)


def _fault_macro() -> str:
    return ("#define FAULT(kind, addr) do { fault[0] = step; fault[1] = (kind); "
            "fault[2] = KPOP; fault[3] = n; fault[4] = (addr); return 1; } while (0)")


HEADER = r"""/* generated by vm.codegen.cgen: do not edit */
#include <stdint.h>
#include <string.h>
typedef int64_t i64;
typedef uint64_t u64;
#ifndef UCC_VECTOR
#define SHL(x, s) ((i64)((u64)(x) << (s)))  /* templates: left shift without UB */
#define BOOL(c) ((i64)(c))                   /* templates: a comparison as 0 / 1 */
#endif
static int g_skip = 1;            /* skip idle populations and unchanged learning */
static inline u64 splitmix(u64 x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}
static inline i64 synapse_bits(u64 seed, u64 c, u64 r, u64 step, u64 j, u64 i, int d) {
  u64 h = splitmix(seed);
  h = splitmix(h ^ c); h = splitmix(h ^ r); h = splitmix(h ^ step);
  h = splitmix(h ^ j); h = splitmix(h ^ i);
  return d ? (i64)(h >> (64 - d)) : 0;
}
"""


def generate(net, pops: list, conns: list) -> tuple[str, Layout]:
    """C source for ``net`` plus the pointer-table layout.

    ``pops`` are the PopStates in network order, ``conns`` the ConnStates (their shapes
    fix the port counts); the agent count is a run-time argument, so one compiled
    library serves any number of agents."""
    prof = net.profile
    if prof.state_bits > 32 or prof.payload_bits > 32:
        raise CodegenError("state and payload widths above 32 bits are not supported")
    if prof.shift_bits > 5:
        raise CodegenError("shift immediates above 31 are not supported")
    Kc = K(prof.state_bits, prof.imm_bits)
    L = Layout()
    S: dict = {}
    for k, ps in enumerate(pops):
        S[("pop", k)] = {f: L.add("pop", k, f) for f in POP_FIELDS}
    for c, cs in enumerate(conns):
        S[("conn", c)] = {f: L.add("conn", c, f) for f in CONN_FIELDS}
    S["seeds"] = L.add("seeds")
    S["hp"] = L.add("hp")
    pindex = {ps.pop.name: k for k, ps in enumerate(pops)}
    out = [HEADER]
    out.append("#define KPOP kpop")
    for k, ps in enumerate(pops):
        out.append(f"#undef KPOP\n#define KPOP {k}")
        out.append(_fault_macro())
        _pop_function(k, ps, prof, Kc, S, out)
        out.append("#undef FAULT")
    out.append(_agent_function(net, pops, conns, pindex, prof, S))
    out.append(RUNNER)
    return "\n".join(out) + "\n", L


def csr(mask, by: str):
    """Synapses of a (post, pre) mask grouped by pre (by='pre') as (ptr, post, flat)."""
    Q, Pn = mask.shape
    ptr, post, flat = [0], [], []
    for i in range(Pn):
        for j in range(Q):
            if mask[j, i]:
                post.append(j)
                flat.append(j * Pn + i)
        ptr.append(len(post))
    return ptr, post, flat


def carray(ctype: str, name: str, vals: list[int]) -> str:
    body = ", ".join(str(int(v)) for v in vals) or "0"
    return f"static const {ctype} {name}[] = {{{body}}};"


def _agent_function(net, pops, conns, pindex, prof, S) -> str:
    o: list[str] = []
    np_ = len(pops)
    # synapse tables
    for c, cs in enumerate(conns):
        ptr, post, flat = csr(cs.conn.mask, "pre")
        o.append(carray("int32_t", f"c{c}_ptr", ptr))
        o.append(carray("int32_t", f"c{c}_post", post))
        o.append(carray("int32_t", f"c{c}_flat", flat))
        # the pre-synaptic neurons that have synapses at all (gate fan-outs use one)
        o.append(carray("int32_t", f"c{c}_pre", [i for i in range(len(ptr) - 1)
                                                 if ptr[i + 1] > ptr[i]]))
        if cs.conn.plastic:
            Q, Pn = cs.conn.mask.shape
            sj, si = [], []
            for j in range(Q):
                for i in range(Pn):
                    if cs.conn.mask[j, i]:
                        sj.append(j)
                        si.append(i)
            o.append(carray("int32_t", f"c{c}_sj", sj))
            o.append(carray("int32_t", f"c{c}_si", si))
            rp = [0]
            for j in range(Q):
                rp.append(rp[-1] + int(cs.conn.mask[j].sum()))
            o.append(carray("int32_t", f"c{c}_rp", rp))
            o.append(carray("uint8_t", f"c{c}_m", [int(x) for x in cs.conn.mask.ravel()]))
    # injections of the network file, by step
    injs = sorted(net.injects, key=lambda x: x.step)
    o.append("static int agent(void **P, i64 A, i64 a, i64 step0, i64 nsteps, int par, "
             "int strict, i64 *fault) {")
    o.append(f"  const u64 seed = ((const u64 *)P[{S['seeds']}])[a];")
    o.append(f"  const uint8_t *hp = (const uint8_t *)P[{S['hp']}];")
    o.append("  (void)seed;")
    o.append("  for (i64 s = 0; s < nsteps; s++) {")
    o.append("    const i64 step = step0 + s; (void)step;")
    base, nq = [], 0                     # per-port touch flags: tq[base[k] + port]
    for ps in pops:
        base.append(nq)
        nq += ps.acc.shape[0]
    o.append(f"    int tch[{max(np_, 1)}]; uint8_t tq[{max(nq, 1)}]; memset(tq, 0, sizeof tq);")
    o.append("    par ^= 1;")
    # begin_step: clear the new 'sent' buffer; zero accumulators that may hold values
    for k, ps in enumerate(pops):
        p = S[("pop", k)]
        N = int(ps.pop.size)
        pout, pin = ps.out.shape[0], ps.acc.shape[0]
        o.append(f"    {{ /* pop {k}: clear sent, zero acc, pending */")
        o.append(f"      const i64 N = {N}, AN = A * N;")
        o.append(f"      uint8_t *sd = (uint8_t *)P[{p['sdirty']}];")
        o.append(f"      if (sd[a * 2 + par]) {{ uint8_t *sent = (uint8_t *)P[par ? "
                 f"{p['sent1']} : {p['sent0']}]; for (int q = 0; q < {pout}; q++) "
                 f"memset(sent + q * AN + a * N, 0, N); sd[a * 2 + par] = 0; }}")
        o.append(f"      uint8_t *dirty = (uint8_t *)P[{p['dirty']}];")
        o.append(f"      i64 *acc = (i64 *)P[{p['acc']}];")
        o.append(f"      if (dirty[a]) {{ for (int q = 0; q < {pin}; q++) {{ i64 *z = acc + q * AN + "
                 f"a * N; for (int n = 0; n < {N}; n++) z[n] = 0; }} dirty[a] = 0; }}")
        o.append(f"      tch[{k}] = 0;")
        o.append(f"      if (s == 0 && hp[{k}]) {{ i64 *pend = (i64 *)P[{p['pending']}]; "
                 f"for (int q = 0; q < {pin}; q++) for (i64 n = 0; n < N; n++) {{ "
                 f"i64 v = pend[q * AN + a * N + n]; if (v) {{ acc[q * AN + a * N + n] += v; "
                 f"pend[q * AN + a * N + n] = 0; tch[{k}] = 1; tq[{base[k]} + q] = 1; }} }} }}")
        o.append("      (void)AN;")
        o.append("    }")
    for inj in injs:
        k = pindex[inj.pop]
        p = S[("pop", k)]
        N = int(pops[k].pop.size)
        port = int(inj.port)
        ns = injection_neurons(inj, N, pops[k].acc.shape[0])
        o.append(f"    if (step == {lit(inj.step)}) {{ i64 *acc = (i64 *)P[{p['acc']}]; "
                 f"i64 AN = A * {N};")
        if inj.neurons is None:
            o.append(f"      for (i64 n = 0; n < {N}; n++) acc[{port} * AN + a * {N} + n] += "
                     f"{lit(inj.value)};")
        else:
            for n in ns:
                o.append(f"      acc[{port} * AN + a * {N} + {n}] += {lit(inj.value)};")
        o.append(f"      tch[{k}] = 1; tq[{base[k] + port}] = 1; }}")
    # deliver
    for c, cs in enumerate(conns):
        cn = cs.conn
        k1, k2 = pindex[cn.pre], pindex[cn.post]
        p1, p2, pc = S[("pop", k1)], S[("pop", k2)], S[("conn", c)]
        N1, N2 = int(pops[k1].pop.size), int(pops[k2].pop.size)
        Q, Pn = cn.mask.shape
        o.append(f"    if (((uint8_t *)P[{p1['sdirty']}])[a * 2 + (par ^ 1)]) {{ /* conn {c} */")
        o.append(f"      const uint8_t *ds = (const uint8_t *)P[par ? {p1['sent0']} : "
                 f"{p1['sent1']}] + {int(cn.pre_port)} * A * {N1} + a * {N1};")
        o.append(f"      const i64 *dp = (const i64 *)P[par ? {p1['out0']} : {p1['out1']}] + "
                 f"{int(cn.pre_port)} * A * {N1} + a * {N1};")
        o.append(f"      i64 *acc = (i64 *)P[{p2['acc']}] + {int(cn.post_port)} * A * {N2} "
                 f"+ a * {N2};")
        wofs = f" + a * {Q * Pn}" if cn.plastic else ""
        o.append(f"      const i64 *W = (const i64 *)P[{pc['W']}]{wofs};")
        npre = int(cn.mask.any(axis=0).sum())
        o.append(f"      for (int i2 = 0; i2 < {npre}; i2++) {{ const int i = c{c}_pre[i2]; "
                 f"if (!ds[i]) continue; i64 pay = dp[i]; if (!pay) continue;")
        o.append(f"        for (int s2 = c{c}_ptr[i]; s2 < c{c}_ptr[i + 1]; s2++) "
                 f"acc[c{c}_post[s2]] += W[c{c}_flat[s2]] * pay;")
        o.append(f"        tch[{k2}] = 1; tq[{base[k2] + int(cn.post_port)}] = 1; }}")
        o.append("    }")
    # bound the sums once per accumulator (a port nothing reached is zero: nothing to do)
    plo, phi = prof.payload_range
    sat = prof.accumulator == "saturate"
    for k, ps in enumerate(pops):
        p = S[("pop", k)]
        N, pin = int(ps.pop.size), ps.acc.shape[0]
        if sat:
            b = f"i64 r = v < {lit(plo)} ? {lit(plo)} : v > {lit(phi)} ? {lit(phi)} : v;"
        else:
            b = (f"i64 r = ((v - ({lit(plo)})) & {lit((1 << prof.payload_bits) - 1)}) + "
                 f"({lit(plo)});")
        o.append(f"    if (tch[{k}]) {{ i64 *acc = (i64 *)P[{p['acc']}]; "
                 f"i64 *cl = (i64 *)P[{p['acc_clips']}]; const i64 AN = A * {N};")
        o.append(f"      for (int q = 0; q < {pin}; q++) {{ if (!tq[{base[k]} + q]) continue; "
                 f"i64 *x = acc + q * AN + a * {N}, c = 0; "
                 f"for (int n = 0; n < {N}; n++) {{ i64 v = x[n]; {b} c += r != v; x[n] = r; }} "
                 f"cl[q * A + a] += c; }}")
        o.append(f"      ((uint8_t *)P[{p['dirty']}])[a] = 1; }}")
    # run every population
    for k in range(np_):
        o.append(f"    if (pop{k}(P, A, a, step, par, strict, tch[{k}], fault)) return 1;")
    # learning
    for c, cs in enumerate(conns):
        if cs.conn.plastic:
            o.extend(_learn(c, cs, pops, pindex, prof, S))
    o.append("  }")
    o.append("  return 0;")
    o.append("}")
    return "\n".join(o)


def rule_total(rule, binary=()) -> str:
    """C expression of a rule's exact sum of products, scaled by 2^D (D: the rule's
    denominator bits).  Variable names come from the rule parser's whitelist.  Variables
    in ``binary`` are known to be 0 or 1 (x0: a spike or none): a product with them
    becomes a mask (``-x0 & rest``) instead of a multiplication."""
    d = rule.denominator_bits
    parts = []
    for term in rule.terms:
        coef = term.coef * (1 << d)
        if coef.denominator != 1:
            raise CodegenError("rule coefficient is not an integer after scaling")
        rest = [v for v in term.vars if v not in binary]
        p = "(" + " * ".join([lit(int(coef))] + rest) + ")"
        for v in sorted(set(term.vars) & set(binary)):
            p = f"(-{v} & {p})"
        parts.append(p)
    return " + ".join(parts) or "0LL"


def rule_inputs(lr, prof) -> tuple[set, list[int], list[int]]:
    """The variables a connection's rules read, the K of its uK and its trace numbers."""
    names = set()
    for rule in lr.rules:
        names |= rule.variables()
    us = sorted({int(v[1:]) for v in names if v[0] == "u"})
    ys = sorted({int(v[1:]) for v in names if v[0] == "y"})
    for y in ys:
        if not 1 <= y <= prof.traces:
            raise CodegenError(f"trace y{y} does not exist")
    return names, us, ys


def _learn(c, cs, pops, pindex, prof, S) -> list[str]:
    cn = cs.conn
    lr = cn.learning
    k1, k2 = pindex[cn.pre], pindex[cn.post]
    p1, p2, pc = S[("pop", k1)], S[("pop", k2)], S[("conn", c)]
    N1, N2 = int(pops[k1].pop.size), int(pops[k2].pop.size)
    Q, Pn = cn.mask.shape
    T = max(prof.traces, 1)
    stoch = lr.rounding == "stochastic"
    names, us, ys = rule_inputs(lr, prof)
    o = [f"    {{ /* learning, conn {c} */"]
    o.append(f"      const uint8_t *xv = (const uint8_t *)P[par ? {p1['sent0']} : "
             f"{p1['sent1']}] + {int(cn.pre_port)} * A * {N1} + a * {N1};")
    o.append(f"      i64 *Tg = (i64 *)P[{pc['T']}] + a * {Q * Pn}; "
             f"i64 *Wg = (i64 *)P[{pc['W']}] + a * {Q * Pn};")
    o.append(f"      const i64 *trs = (const i64 *)P[{p2['traces']}];")
    for y in ys:
        o.append(f"      const i64 *yv{y} = trs + {y - 1} * A * {N2} + a * {N2};")
    o.append("      (void)xv; (void)trs;")
    upat = "0LL"
    for K in us:
        o.append(f"      const i64 u{K} = (step & {lit((1 << K) - 1)}) == 0;")
        upat += f" | (u{K} << {us.index(K)})"
    o.append(f"      const i64 upat = {upat};")
    o.append(f"      uint8_t *mv = (uint8_t *)P[{pc['mvalid']}]; "
             f"i64 *mu = (i64 *)P[{pc['mu']}];")
    o.append(f"      uint8_t *mx = (uint8_t *)P[{pc['mx']}] + a * {N1}; "
             f"i64 *my = (i64 *)P[{pc['my']}] + a * {T * N2};")
    o.append("      (void)mx; (void)my;")
    same = ["mv[a]", "mu[a] == upat"]
    if "x0" in names:
        same.append(f"memcmp(mx, xv, {N1}) == 0")
    for y in ys:
        same.append(f"memcmp(my + {(y - 1) * N2}, yv{y}, {N2 * 8}) == 0")
    o.append(f"      if (!g_skip || !({' && '.join(same)})) {{")
    o.append("        int changed = 0;")
    o.append(f"        i64 *clips = (i64 *)P[{pc['clips']}];")
    # The last evaluation changed nothing (memo valid, same uK pattern, t and w as then):
    # a synapse whose x0 and traces are also as then would change nothing again, so
    # only synapses in a column whose x0 changed or a row whose traces changed run.
    full = "1" if stoch else "!g_skip || !(mv[a] && mu[a] == upat)"
    o.append(f"        const int full = {full};")
    o.append(f"        uint8_t cx[{N1}], ry[{N2}];")
    o.append("        if (!full) {")
    if "x0" in names:
        o.append(f"          for (int i = 0; i < {N1}; i++) cx[i] = mx[i] != xv[i];")
    else:
        o.append(f"          memset(cx, 0, {N1});")
    o.append(f"          for (int j = 0; j < {N2}; j++) ry[j] = 0"
             + "".join(f" || my[{(y - 1) * N2} + j] != yv{y}[j]" for y in ys) + ";")
    o.append("        }")
    top = len(o)
    o.append(f"          const int j__ = (j_), i__ = (i_); const int j = j__, i = i__, "
             f"f = j * {Pn} + i;")
    o.append("          i64 t = Tg[f], w = Wg[f], x0 = xv[i]; (void)x0; (void)j;")
    for y in ys:
        o.append(f"          const i64 y{y} = yv{y}[j];")
    ranges = {"t": prof.tag_range, "w": prof.weight_range}

    def apply(flag: str, count: bool) -> None:
        """The rules once on t and w (tag first); flag = 1 when something changed."""
        for ri, rule in enumerate(lr.rules):
            d = rule.denominator_bits
            tot = rule_total(rule)
            o.append(f"          {{ i64 tot = {tot}, dl;")
            if stoch and d:
                o.append(f"            dl = (tot + synapse_bits(seed, {int(cn.index)}ULL, "
                         f"{ri}ULL, (u64)step, (u64)j, (u64)i, {d})) >> {d};")
            elif d:
                o.append(f"            dl = (tot + {lit(1 << (d - 1))}) >> {d};")
            else:
                o.append("            dl = tot;")
            lo, hi = ranges[rule.target]
            tv = rule.target
            inc = "clips[a]++; " if count else ""
            o.append(f"            i64 nv = {tv} + dl;")
            o.append(f"            if (nv < {lit(lo)}) {{ nv = {lit(lo)}; {inc}{flag} = 1; }}"
                     f" else if (nv > {lit(hi)}) {{ nv = {lit(hi)}; {inc}{flag} = 1; }}")
            o.append(f"            if (nv != {tv}) {flag} = 1; {tv} = nv; }}")

    if stoch:
        apply("changed", True)
    else:
        # a synapse that changed is applied once more (in locals): unchanged then, its
        # next evaluation with the same x0, traces and uK would change nothing either,
        # so it leaves the memo valid (the step after a trace write needs no sweep)
        o.append("          int cs_ = 0;")
        apply("cs_", True)
        o.append("          if (cs_) { const i64 t_1 = t, w_1 = w; int c2_ = 0; "
                 "{ i64 t = t_1, w = w_1;")
        apply("c2_", False)
        o.append("          } if (c2_) changed = 1; }")
    o.append("          Tg[f] = t; Wg[f] = w;")
    body = o[top:]
    del o[top:]
    # one synapse's update as a macro, used by the full and the partial sweep
    o.append(f"#define SYN{c}(j_, i_) do {{ \\")
    o.extend(line + " \\" for line in body)
    o.append("  } while (0)")
    nsyn = int(cn.mask.sum())
    o.append(f"        if (full) {{ for (int s2 = 0; s2 < {nsyn}; s2++) "
             f"SYN{c}(c{c}_sj[s2], c{c}_si[s2]); }}")
    o.append(f"        else {{ int nc = 0, cols[{N1}]; for (int i = 0; i < {N1}; i++) "
             f"if (cx[i]) cols[nc++] = i;")
    o.append(f"          for (int j = 0; j < {Q}; j++) {{ if (ry[j]) {{ for (int s2 = c{c}_rp[j]; "
             f"s2 < c{c}_rp[j + 1]; s2++) SYN{c}(j, c{c}_si[s2]); }} else for (int k = 0; "
             f"k < nc; k++) {{ const int i = cols[k]; if (c{c}_m[j * {Pn} + i]) SYN{c}(j, i); }} }}")
    o.append("        }")
    o.append(f"#undef SYN{c}")
    if stoch:
        o.append("        mv[a] = 0;")
    else:
        o.append("        if (changed) mv[a] = 0; else { mv[a] = 1; mu[a] = upat;")
        if "x0" in names:
            o.append(f"          memcpy(mx, xv, {N1});")
        for y in ys:
            o.append(f"          memcpy(my + {(y - 1) * N2}, yv{y}, {N2 * 8});")
        o.append("        }")
    o.append("      }")
    o.append("    }")
    return o


RUNNER = r"""
/* io: [0] step0, [1] parity, [2] strict, [3] threads, [4] agents, [5] nsteps, [6] skip;
   faults: agents x 5 (step, kind, pop, neuron, addr), kind 0 = none */
int ucc_run(void **P, const i64 *io, i64 *faults) {
  const i64 A = io[4], nsteps = io[5];
  const int par = (int)io[1], strict = (int)io[2];
  int nt = (int)io[3]; if (nt < 1) nt = 1;
  int bad = 0;
  g_skip = (int)io[6];
#ifdef _OPENMP
  #pragma omp parallel for schedule(dynamic, 64) num_threads(nt) if (nt > 1 && A >= 128) reduction(|:bad)
#endif
  for (i64 a = 0; a < A; a++) {
    i64 *f = faults + a * 5;
    f[1] = 0;
    if (agent(P, A, a, io[0], nsteps, par, strict, f)) bad = 1;
  }
  return bad;
}
int ucc_abi(void) { return 1; }
"""


def clip_expr(v: str, lo: int, hi: int) -> str:
    return f"{v} < {lit(lo)} ? {lit(lo)} : {v} > {lit(hi)} ? {lit(hi)} : {v}"
