"""C code generation for the ``compiled`` VM engine (vm/engines/compiled.py).

:func:`generate` turns a loaded network (its decoded programs, connections, learning
rules, injections and chip profile) into one C translation unit.  Per population there is
one function that runs the program for the neurons of one agent: every decoded
instruction becomes a few lines of straight-line C on ``int64_t`` locals, branches
(forward only) become ``goto`` labels.  Spike delivery uses sparse synapse lists per
connection, learning evaluates the rule's integer sum of products once per synapse.

The C of an instruction is its ISA table semantics function run by the C-expression
kernel (:class:`ucc.isa.kernels.C`, :func:`instruction_c`): for an ALU instruction the
C of its *exact* result, bounded by the C of its policy (``C.bound``, the C of
``Scalar.bound``); for a branch its condition.  There is no second table: an
instruction added to the ISA table runs here as it is.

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

import re
from dataclasses import dataclass, field

from ucc.isa.kernels import C, CExprError, CVal, c_int
from ucc.isa.table import ALU, BRANCH, END, JUMP, NOP, READ, SEND, TRACE

from .. import semantics as sem
from ..faults import PORT_CODE
from ..rule import TRACE_NAMES, factor_parts
from .cblock import CBit, CBlock


class CodegenError(Exception):
    """The network cannot be compiled (the caller may fall back to another engine)."""


def lit(v) -> str:
    """An integer literal for C; refuses anything that is not an int in int64 range."""
    try:
        return c_int(v)
    except CExprError as e:
        raise CodegenError(str(e)) from None


# --------------------------------------------------------------------------- instructions
def kernel(prof) -> C:
    """The C-expression kernel of the profile's state width."""
    return C(prof.state_bits, prof.imm_bits)


def instruction_c(op, m: C, a: str, b: str) -> str:
    """The C of a decoded ALU instruction's exact result (or a branch's condition) with
    source registers ``a`` and ``b``: its ISA table semantics function run by ``m``."""
    if op.ins.sem is None or op.ins.klass not in (ALU, BRANCH):
        raise CodegenError(f"'{op.ins.mnemonic}' has no semantics function")
    try:
        return m.expr(op.ins.sem(m, CVal(a), CVal(b), int(op.imm)))
    except (CExprError, TypeError) as e:
        raise CodegenError(f"word {int(op.addr)}: '{op.ins.mnemonic}' has no C: {e}") from None


def instruction_signature(progs, m: C) -> list[tuple]:
    """What the generated C of these programs' instructions depends on beyond their
    words: each instruction's table entry and, per immediate used, its C (a cache key
    of generated source holds it, so a changed ISA table entry changes the key)."""
    used = {(op.ins.opcode, int(op.imm)): op for prog in progs for op in prog.ops}
    out = []
    for op in used.values():                   # each (instruction, immediate) once
        ins = op.ins
        c = instruction_c(op, m, "a", "b") if ins.klass in (ALU, BRANCH) else ""
        out.append((ins.mnemonic, ins.opcode, ins.operands, ins.klass, ins.cycles,
                    ins.policy, int(op.imm), c))
    return sorted(out)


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
# the synapse tables (int32, from synapse_tables): pointer-table slots, so a connection
# of millions of synapses costs the C compiler nothing
TABLES = ("ptr", "post", "flat", "pre", "sj", "si")
# up to this many synapses a connection's tables are C literals (the compiler sees their
# values and sizes); above it, pointer-table arrays bound at the start of a run
LITERAL_SYNAPSES = 4096


def literal_tables(mask) -> bool:
    return int(mask.sum()) <= LITERAL_SYNAPSES
CONN_FIELDS = (("W", "T", "clips", "D", "TX", "TY") + tuple(f"H_{n}" for n in TRACE_NAMES)
               + tuple(f"t_{t}" for t in TABLES))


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


@dataclass
class InjectionTable:
    """The network file's injections into one (population, port), as C data instead of
    code: entry ``e`` adds ``values[e]`` at step ``steps[e]`` (ascending) to every neuron
    when ``lo[e] < 0``, else to neurons ``nid[lo[e]:hi[e]]``.  The generated code finds a
    step's entries by binary search, so its size does not grow with the entries."""
    g: int
    k: int
    port: int
    steps: list = field(default_factory=list)
    values: list = field(default_factory=list)
    lo: list = field(default_factory=list)
    hi: list = field(default_factory=list)
    nid: list = field(default_factory=list)

    def c_arrays(self) -> list[str]:
        g = self.g
        return [f"static const i64 inj{g}_step[] = {{{', '.join(map(lit, self.steps))}}};",
                f"static const i64 inj{g}_value[] = {{{', '.join(map(lit, self.values))}}};",
                carray("int32_t", f"inj{g}_lo", self.lo), carray("int32_t", f"inj{g}_hi", self.hi),
                carray("int32_t", f"inj{g}_nid", self.nid)]

    def c_entries(self, indent: str, add_all: str, add_one: str, touched: str) -> list[str]:
        """C that runs this step's entries: ``add_all`` adds ``v`` to every neuron,
        ``add_one`` to neuron ``n`` (both may use ``v`` and ``n``); ``touched`` marks the
        port as fed when the step has entries."""
        g, E = self.g, len(self.steps)
        return [f"{indent}{{ i64 lo = 0, hi = {E};",
                f"{indent}  while (lo < hi) {{ i64 m = (lo + hi) >> 1; "
                f"if (inj{g}_step[m] < step) lo = m + 1; else hi = m; }}",
                f"{indent}  for (i64 e = lo; e < {E} && inj{g}_step[e] == step; e++) {{ "
                f"const i64 v = inj{g}_value[e];",
                f"{indent}    if (inj{g}_lo[e] < 0) {{ {add_all} }}",
                f"{indent}    else for (i64 j = inj{g}_lo[e]; j < inj{g}_hi[e]; j++) {{ "
                f"const i64 n = inj{g}_nid[j]; {add_one} }}",
                f"{indent}    (void)v;",
                f"{indent}  }}",
                f"{indent}  if (lo < {E} && inj{g}_step[lo] == step) {{ {touched} }}",
                f"{indent}}}"]


def injection_tables(net, pindex: dict, sizes: list[int], ports: list[int],
                     whole: frozenset = frozenset()) -> list[InjectionTable]:
    """The network file's injections grouped by (population, port), entries by step
    (file order within a step: addition, so the order does not change a sum).  An entry
    into a port of ``whole`` ((population, port) pairs that hold one sum for all their
    neurons: the lanes engine's uniform ports, where every entry lists every neuron) is
    an all-neuron entry: one addition to that sum."""
    tables: dict = {}
    for inj in sorted(net.injects, key=lambda x: x.step):
        k = pindex[inj.pop]
        ns = injection_neurons(inj, sizes[k], ports[k])
        t = tables.get((k, int(inj.port)))
        if t is None:
            t = tables[(k, int(inj.port))] = InjectionTable(len(tables), k, int(inj.port))
        t.steps.append(int(inj.step))
        t.values.append(int(inj.value))
        if inj.neurons is None or (k, int(inj.port)) in whole:
            t.lo.append(-1)
            t.hi.append(-1)
        else:
            t.lo.append(len(t.nid))
            t.nid.extend(ns)
            t.hi.append(len(t.nid))
    return list(tables.values())


def _emit_op(op, k: int, nops: int, prof, m: C, track: bool, out: list[str]) -> None:
    nregs = prof.registers
    for f in ("rd", "ra", "rb"):
        if not 0 <= getattr(op, f) < nregs:
            raise CodegenError(f"word {op.addr}: register {getattr(op, f)} out of range")
    kind = op.klass
    a, b = f"r{op.ra}", f"r{op.rb}"
    addr = int(op.addr)
    out.append(f"L{addr}:")
    if track:
        out.append(f"  cyc += {int(op.cycles)}; if (cyc > {lit(prof.cycle_budget)}) "
                   f"FAULT(2, {addr});")
    if kind == ALU:
        bound, event = m.bound("v", op.ins.policy)
        s = f"  {{ i64 v = {instruction_c(op, m, a, b)}, r; {bound}"
        if event:
            s += (f" if (r != v) {{ ovf[{int(op.rd)} * A + a]++; chg = 1; "
                  f"if (strict) FAULT(1, {addr}); }}")
        s += f" r{op.rd} = r; }}"
        out.append(s)
    elif kind == BRANCH:
        t = int(op.target)
        out.append(f"  if ({instruction_c(op, m, a, b)}) goto L{t if t < nops else 'end'};")
    elif kind == JUMP:
        t = int(op.target)
        out.append(f"  goto L{t if t < nops else 'end'};")
    elif kind == READ:
        out.append(f"  r{op.rd} = acc[{int(op.port)} * AN + lane];")
    elif kind == SEND:
        blk = CBlock()
        w = blk.num(sem.send_payload(blk, CVal(a), prof))
        out.append(f"  {{ {' '.join(blk.lines)} out[{int(op.port)} * AN + lane] = {w}; "
                   f"sent[{int(op.port)} * AN + lane] = 1; snd = 1; }}")
    elif kind == TRACE:
        idx = trace_index(op, max(prof.traces, 1))
        blk = CBlock()
        v, clipped = sem.trace_value(blk, CVal(a), prof)
        v = blk.num(v)
        out.append(f"  {{ {' '.join(blk.lines)} if ({blk.flag(clipped)}) {{ trc[{idx} * A + a]++; "
                   f"chg = 1; }} if (tr[{idx} * AN + lane] != {v}) {{ tr[{idx} * AN + lane] = "
                   f"{v}; chg = 1; }} }}")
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


def _pop_function(k: int, ps, prof, m: C, S: dict, out: list[str]) -> None:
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
    for q, lo, hi in sem.checked_ports(prog, prof):
        # --strict: the neuron's step begins with its ports in their declared ranges
        v = f"acc[{int(q)} * AN + lane]"
        bad = CBlock().flag(sem.outside_port_range(CBlock(), CVal(v), lo, hi))
        out.append(f"    if (strict && {bad}) FAULT(3, {v} * {lit(PORT_CODE)} + {int(q)});")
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
        _emit_op(op, k, len(ops), prof, m, track, body)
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


def pointer_table(prof, pops, conns, pop_fields, conn_fields):
    """The pointer table both C engines pass their arrays through: (its layout, the slot
    of each (kind, index) and field, population name -> index), after refusing the
    widths the generated code does not support."""
    if prof.state_bits > 32 or prof.payload_bits > 32:
        raise CodegenError("state and payload widths above 32 bits are not supported")
    if prof.shift_bits > 5:
        raise CodegenError("shift immediates above 31 are not supported")
    L = Layout()
    S: dict = {}
    for k in range(len(pops)):
        S[("pop", k)] = {f: L.add("pop", k, f) for f in pop_fields}
    for c in range(len(conns)):
        S[("conn", c)] = {f: L.add("conn", c, f) for f in conn_fields}
    S["seeds"] = L.add("seeds")
    S["hp"] = L.add("hp")
    return L, S, {ps.pop.name: k for k, ps in enumerate(pops)}


def generate(net, pops: list, conns: list) -> tuple[str, Layout]:
    """C source for ``net`` plus the pointer-table layout.

    ``pops`` are the PopStates in network order, ``conns`` the ConnStates (their shapes
    fix the port counts); the agent count is a run-time argument, so one compiled
    library serves any number of agents."""
    prof = net.profile
    m = kernel(prof)
    L, S, pindex = pointer_table(prof, pops, conns, POP_FIELDS, CONN_FIELDS)
    out = [HEADER]
    out.append("#define KPOP kpop")
    for k, ps in enumerate(pops):
        out.append(f"#undef KPOP\n#define KPOP {k}")
        out.append(_fault_macro())
        _pop_function(k, ps, prof, m, S, out)
        out.append("#undef FAULT")
    out.append(_agent_function(net, pops, conns, pindex, prof, S))
    out.append(RUNNER)
    return "\n".join(out) + "\n", L


def synapse_tables(mask, plastic: bool = True) -> dict:
    """A (post, pre) mask's synapses as int32 arrays: ``ptr``, ``post``, ``flat`` (grouped
    by pre, posts ascending: what csr gives), ``pre`` (the pre neurons with synapses),
    and for a plastic connection ``sj``, ``si`` (every synapse in (post, pre) order, for
    learning; one zero otherwise).  Every array has one element at least: a zero-length
    array has no address to pass."""
    import numpy as np
    mask = np.asarray(mask, dtype=bool)
    Q, Pn = mask.shape
    if Q * Pn >= 1 << 31:
        raise CodegenError(f"a connection of {Q:,} x {Pn:,} is too large for 32-bit "
                           f"synapse indices")

    def i32(v):
        return np.ascontiguousarray(v if len(v) else np.zeros(1), dtype=np.int32)

    counts = mask.sum(axis=0)
    ptr = np.zeros(Pn + 1, np.int64)
    np.cumsum(counts, out=ptr[1:])
    if mask.all():                                  # dense: no index arrays to search
        post = np.tile(np.arange(Q, dtype=np.int32), Pn)
        flat = (np.arange(Q, dtype=np.int32)[None, :] * np.int32(Pn)
                + np.arange(Pn, dtype=np.int32)[:, None]).ravel()
    else:
        pre_of, post = (i32(v) for v in np.nonzero(mask.T))    # by pre, then post
        flat = post * np.int32(Pn) + pre_of
        del pre_of
    out = {"ptr": i32(ptr), "post": i32(post), "pre": i32(np.nonzero(counts)[0]),
           "flat": i32(flat)}
    if plastic:
        sj, si = np.nonzero(mask)                   # by post, then pre
        out.update(sj=i32(sj), si=i32(si))
    else:
        out.update(sj=i32([]), si=i32([]))
    return out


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
    # synapse tables: literals for a small connection; for a large one, slots of the
    # pointer table (synapse_tables), bound before a run
    bound = []
    for c, cs in enumerate(conns):
        if literal_tables(cs.conn.mask):
            t = synapse_tables(cs.conn.mask, cs.conn.plastic)
            o += [carray("int32_t", f"c{c}_{k}", t[k].tolist()) for k in TABLES]
        else:
            o.append("static const int32_t " + ", ".join(f"*c{c}_{t}" for t in TABLES) + ";")
            bound.append(c)
    o.append("static void bind_tables(void **P) {")
    for c in bound:
        o += [f"  c{c}_{t} = (const int32_t *)P[{S[('conn', c)]['t_' + t]}];" for t in TABLES]
    o.append("  (void)P;")
    o.append("}")
    # injections of the network file, as tables
    tables = injection_tables(net, pindex, [int(ps.pop.size) for ps in pops],
                              [ps.acc.shape[0] for ps in pops])
    for t in tables:
        o += t.c_arrays()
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
    for t in tables:
        N = int(pops[t.k].pop.size)
        o.append(f"    {{ /* injections into pop {t.k}, port {t.port} */ i64 *acc = "
                 f"(i64 *)P[{S[('pop', t.k)]['acc']}] + {t.port} * A * {N} + a * {N};")
        o += t.c_entries("      ", f"for (i64 n = 0; n < {N}; n++) acc[n] += v;",
                         "acc[n] += v;", f"tch[{t.k}] = 1; tq[{base[t.k] + t.port}] = 1;")
        o.append("    }")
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
        add = C.expr(sem.synapse_input(C(64), CVal(f"W[c{c}_flat[s2]]"), CVal("pay")))
        o.append(f"        for (int s2 = c{c}_ptr[i]; s2 < c{c}_ptr[i + 1]; s2++) "
                 f"acc[c{c}_post[s2]] += {add};")
        o.append(f"        tch[{k2}] = 1; tq[{base[k2] + int(cn.post_port)}] = 1; }}")
        o.append("    }")
    # bound the sums once per accumulator (a port nothing reached is zero: nothing to do)
    blk = CBlock("i64")
    r, changed = sem.bound_accumulator(blk, CVal("v"), prof)
    b = " ".join(blk.lines + [f"c += {blk.flag(changed)}; x[n] = {blk.num(r)};"])
    for k, ps in enumerate(pops):
        p = S[("pop", k)]
        N, pin = int(ps.pop.size), ps.acc.shape[0]
        o.append(f"    if (tch[{k}]) {{ i64 *acc = (i64 *)P[{p['acc']}]; "
                 f"i64 *cl = (i64 *)P[{p['acc_clips']}]; const i64 AN = A * {N};")
        o.append(f"      for (int q = 0; q < {pin}; q++) {{ if (!tq[{base[k]} + q]) continue; "
                 f"i64 *x = acc + q * AN + a * {N}, c = 0; "
                 f"for (int n = 0; n < {N}; n++) {{ i64 v = x[n]; {b} }} "
                 f"cl[q * A + a] += c; }}")
        o.append(f"      ((uint8_t *)P[{p['dirty']}])[a] = 1; }}")
    # run every population
    for k in range(np_):
        o.append(f"    if (pop{k}(P, A, a, step, par, strict, tch[{k}], fault)) return 1;")
    # learning
    for c, cs in enumerate(conns):
        if cs.conn.plastic:
            learn = _learn if cs.conn.learning.plain else learn_epochs
            o.extend(learn(c, cs, pops, pindex, prof, S))
    o.append("  }")
    o.append("  return 0;")
    o.append("}")
    return "\n".join(o)


def rule_vars(binary: bool = False, zero=()):
    """The variable lookup of vm.semantics' learning functions in generated C: every
    variable is the C local of its name (names come from the rule parser's whitelist),
    u0 the constant 1 (``step % 1 == 0``), a name in ``zero`` known zero.  ``binary``:
    x0 and uK are known 0 / 1 (:class:`CBit`), so products with them become masks."""
    def var(v: str, dep: str = ""):
        if not re.fullmatch(r"x0|t|w|d|y[0-9]+|u[0-9]+", v):
            raise CodegenError(f"unknown rule variable {v!r}")
        if v in zero:
            return None
        if v == "u0":
            return 1
        return CBit(v) if binary and v[0] in "xu" else CVal(v)
    return var


def rule_inputs(lr, prof) -> tuple[set, list[int], list[int]]:
    """The variables a connection's rules read, the K of its uK and its trace numbers."""
    names = lr.reads()
    us = sorted({int(v[1:]) for v in names if v[0] == "u"})
    ys = sorted({int(v[1:]) for v in names if v[0] == "y" and v != "y0"})
    for y in ys:
        if not 1 <= y <= prof.traces:
            raise CodegenError(f"trace y{y} does not exist")
    return names, us, ys


def _learning_slots(c, cs, pops, pindex, S):
    """A plastic connection's learning and where its arrays are: (connection, learning,
    pre, post and connection slots, pre and post sizes, post x pre shape)."""
    cn = cs.conn
    k1, k2 = pindex[cn.pre], pindex[cn.post]
    return (cn, cn.learning, S[("pop", k1)], S[("pop", k2)], S[("conn", c)],
            int(pops[k1].pop.size), int(pops[k2].pop.size), *cn.mask.shape)


def _learn(c, cs, pops, pindex, prof, S) -> list[str]:
    """A plastic connection's learning stage: every synapse, every step, the rules of
    vm.semantics.learn_synapse (tag first, then weight).  It keeps no memo of quiet
    synapses: a network that learns runs on the lanes engine by default (vm.sim)."""
    cn, lr, p1, p2, pc, N1, N2, Q, Pn = _learning_slots(c, cs, pops, pindex, S)
    _, us, ys = rule_inputs(lr, prof)
    o = [f"    {{ /* learning, conn {c} */"]
    o.append(f"      const uint8_t *xv = (const uint8_t *)P[par ? {p1['sent0']} : "
             f"{p1['sent1']}] + {int(cn.pre_port)} * A * {N1} + a * {N1};")
    o.append(f"      i64 *Tg = (i64 *)P[{pc['T']}] + a * {Q * Pn}; "
             f"i64 *Wg = (i64 *)P[{pc['W']}] + a * {Q * Pn};")
    o.append(f"      const i64 *trs = (const i64 *)P[{p2['traces']}]; (void)trs;")
    for y in ys:
        o.append(f"      const i64 *yv{y} = trs + {y - 1} * A * {N2} + a * {N2};")
    for K in us:
        o.append(f"      const i64 u{K} = (step & {lit((1 << K) - 1)}) == 0;")
    o.append(f"      i64 *clips = (i64 *)P[{pc['clips']}];")
    o.append(f"      for (int s2 = 0; s2 < {int(cn.mask.sum())}; s2++) {{")
    o.append(f"        const int j = c{c}_sj[s2], i = c{c}_si[s2], f = j * {Pn} + i;")
    o.append("        i64 t = Tg[f], w = Wg[f], x0 = xv[i]; (void)x0; (void)j;")
    for y in ys:
        o.append(f"        const i64 y{y} = yv{y}[j];")
    blk = CBlock("i64")

    def bits(ri: int, d: int) -> CVal:
        return CVal(f"synapse_bits(seed, {int(cn.index)}ULL, {ri}ULL, (u64)step, (u64)j, "
                    f"(u64)i, {int(d)})")

    for ri, rule, new, clipped in sem.learn_synapse(blk, lr, sem.learning_ranges(prof),
                                                    rule_vars(), bits):
        blk.emit(f"clips[a] += {blk.flag(clipped)}; {rule.target} = {blk.num(new)};")
    o.extend("        " + x for x in blk.lines)
    o.append("        Tg[f] = t; Wg[f] = w;")
    o.append("      }")
    o.append("    }")
    return o


def epoch_vars(lr):
    """The variable lookup of a connection that keeps traces or epochs (docs/learning.md):
    a kept trace read at dependency ``dep`` is the C local ``{name}_{dep}`` (``_e``: at
    the epoch's end), uK a local ``u{K}``, x0 / y0 the locals of the epoch's spikes, and
    the rest as :func:`rule_vars`."""
    plain = rule_vars()

    def var(v: str, dep: str = ""):
        if v in lr.spike_traces:
            return CVal(f"{v}_{dep if dep in ('x0', 'y0') else 'e'}")
        if v == "y0" or v[0] == "u":            # (u0 too: a local, 1 in every epoch)
            return CVal(v)
        return plain(v)
    return var


def trace_reads(lr) -> list[tuple[str, str]]:
    """(trace, dependency) of every kept trace a connection's rules read: the C locals
    of :func:`epoch_vars`."""
    out = set()
    for rule in lr.rules:
        for term in rule.terms:
            for f in term.vars:
                name = factor_parts(f)[0]
                if name in lr.spike_traces:
                    out.add((name, term.dep if term.dep in ("x0", "y0") else "e"))
    return sorted(out)


def trace_step_c(blk: CBlock, name: str, lr, prof, v: str, spiked: str, seed: str,
                 conn: int, neuron: str) -> object:
    """The C of vm.semantics.trace_step for trace ``name`` of value ``v``."""
    tr = lr.spike_traces[name]

    def bits():
        return CVal(f"synapse_bits({seed}, {int(conn)}ULL, {sem.trace_stream(name)}ULL, "
                    f"(u64)step, (u64)({neuron}), 0ULL, {sem.DECAY_BITS})")
    return sem.trace_step(blk, CVal(v), CVal(spiked, cond=True), tr,
                          (1 << prof.trace_bits) - 1, bits)


def learn_epochs(c, cs, pops, pindex, prof, S) -> list[str]:
    """The learning stage of a connection that keeps traces, epochs, y0 or delays: its
    traces step every step, and at the end of each epoch every synapse's rules apply
    (vm.semantics; the reference's ReferenceEngine.learn)."""
    cn, lr, p1, p2, pc, N1, N2, Q, Pn = _learning_slots(c, cs, pops, pindex, S)
    T = int(lr.t_epoch)
    names, us, ys = rule_inputs(lr, prof)
    o = [f"    {{ /* learning with epochs and traces, conn {c} */",
         f"      const uint8_t *xs = (const uint8_t *)P[par ? {p1['sent0']} : "
         f"{p1['sent1']}] + {int(cn.pre_port)} * A * {N1} + a * {N1};"]
    if lr.post_port is not None:
        o.append(f"      const uint8_t *ys = (const uint8_t *)P[par ? {p2['sent1']} : "
                 f"{p2['sent0']}] + {int(lr.post_port)} * A * {N2} + a * {N2};")
    o.append(f"      i64 *TX = (i64 *)P[{pc['TX']}] + a * {Pn}, *TY = (i64 *)P[{pc['TY']}] "
             f"+ a * {Q}; (void)TY;")
    o.append(f"      const i64 now = step % {T} + 1;")
    for name in lr.spike_traces:
        n = Pn if name[0] == "x" else Q
        sp = "xs[n]" if name[0] == "x" else "ys[n]"
        o.append(f"      {{ i64 *H = (i64 *)P[{pc['H_' + name]}] + a * {n}; "
                 f"const i64 AN = A * {n};")
        blk = CBlock("i64")
        r = trace_step_c(blk, name, lr, prof, "v", sp, "seed", cn.index, "n")
        o.append(f"        for (int n = 0; n < {n}; n++) {{ const i64 v = H[(now - 1) * AN + n]; "
                 + " ".join(blk.lines) + f" H[now * AN + n] = {blk.num(r)}; }} }}")
    o.append(f"      for (int i = 0; i < {Pn}; i++) if (xs[i]) TX[i] = now;")
    if lr.post_port is not None:
        o.append(f"      for (int j = 0; j < {Q}; j++) if (ys[j]) TY[j] = now;")
    o.append(f"      if (now == {T}) {{")
    o.append(f"        i64 *Tg = (i64 *)P[{pc['T']}] + a * {Q * Pn}, *Wg = (i64 *)P[{pc['W']}]"
             f" + a * {Q * Pn}, *Dg = (i64 *)P[{pc['D']}] + a * {Q * Pn}; (void)Dg;")
    o.append(f"        const i64 *trs = (const i64 *)P[{p2['traces']}]; (void)trs;")
    for y in ys:
        if f"y{y}" not in lr.spike_traces:
            o.append(f"        const i64 *yv{y} = trs + {y - 1} * A * {N2} + a * {N2};")
    for K in us:
        o.append(f"        const i64 u{K} = ((step / {T}) & {lit((1 << K) - 1)}) == 0;")
    o.append(f"        i64 *clips = (i64 *)P[{pc['clips']}];")
    o.append(f"        for (int s2 = 0; s2 < {int(cn.mask.sum())}; s2++) {{")
    o.append(f"          const int j = c{c}_sj[s2], i = c{c}_si[s2], f = j * {Pn} + i;")
    o.append("          i64 t = Tg[f], w = Wg[f], d = " + ("Dg[f]" if cs.D is not None else "0")
             + "; (void)d; const i64 x0 = TX[i] > 0, y0 = TY[j] > 0; (void)x0; (void)y0;")
    for y in ys:
        if f"y{y}" not in lr.spike_traces:
            o.append(f"          const i64 y{y} = yv{y}[j];")
    for name, dep in trace_reads(lr):
        n, k = (Pn, "i") if name[0] == "x" else (Q, "j")
        at = {"x0": "TX[i]", "y0": "TY[j]", "e": str(T)}[dep]
        o.append(f"          const i64 {name}_{dep} = ((const i64 *)P[{pc['H_' + name]}])"
                 f"[({at}) * A * {n} + a * {n} + {k}];")
    blk = CBlock("i64")

    def bits(ri: int, d: int) -> CVal:
        return CVal(f"synapse_bits(seed, {int(cn.index)}ULL, {ri}ULL, (u64)step, (u64)j, "
                    f"(u64)i, {int(d)})")

    for ri, rule, new, clipped in sem.learn_synapse(blk, lr, sem.learning_ranges(prof),
                                                    epoch_vars(lr), bits):
        blk.emit(f"clips[a] += {blk.flag(clipped)}; {rule.target} = {blk.num(new)};")
    o.extend("          " + x for x in blk.lines)
    o.append("          Tg[f] = t; Wg[f] = w;" + (" Dg[f] = d;" if cs.D is not None else ""))
    o.append("        }")
    for name in lr.spike_traces:
        n = Pn if name[0] == "x" else Q
        o.append(f"        {{ i64 *H = (i64 *)P[{pc['H_' + name]}] + a * {n}; "
                 f"memcpy(H, H + {T} * A * {n}, {n} * sizeof(i64)); }}")
    o.append(f"        memset(TX, 0, {Pn} * sizeof(i64)); memset(TY, 0, {Q} * sizeof(i64));")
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
  bind_tables(P);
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
