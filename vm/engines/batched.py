"""The batched engine: A agents x N neurons of a population in lockstep on int64 arrays.

The same ISA semantics functions as the reference interpreter run here with the
:class:`ucc.isa.kernels.Array` kernel.  Branches are forward-only, so one walk over the
word addresses in order executes every lane: while all lanes agree on the pc the walk is
unmasked (and a uniform branch simply skips ahead); after a divergent branch each
address runs predicated on ``pc == addr``.  A population whose last run with all-zero
input changed nothing is skipped while its input stays zero (its program is a function
of registers and inputs only, so it would do nothing again).
"""
from __future__ import annotations

import numpy as np

from ucc.isa.kernels import Array
from ucc.isa.table import ALU, BRANCH, END, JUMP, NOP, READ, SEND, TRACE

from .. import semantics as S
from ..faults import fault_from, port_fault_code
from ..rng import synapse_bits
from ..state import State

I64 = np.int64


class BatchedEngine:
    name = "batched"

    def __init__(self, state: State, strict: bool = False, trace=None, skip_idle: bool = True):
        self.st = state
        self.strict = strict
        self.skip_idle = skip_idle
        p = state.net.profile
        self.m = Array.for_profile(p)
        self.prof = p
        plo, phi = p.srange(p.payload_bits)
        self.plo, self.phi = plo, phi
        self.writes, self.traced = {}, {}
        for name, ps in state.pops.items():
            w = sorted({op.rd for op in ps.prog.ops if op.klass in (ALU, READ)})
            self.writes[name] = w
            self.traced[name] = any(op.klass == TRACE for op in ps.prog.ops)
        self.seeds_u64 = np.array([int(s) & ((1 << 64) - 1) for s in state.seeds],
                                  dtype=np.uint64)
        self.skipped = 0
        self._vars: dict[int, frozenset] = {}
        # per plastic connection: whether its rules take the skipping stage (Learning.plain)
        self.plain = {cs.conn.index: cs.conn.learning.plain for cs in state.conns
                      if cs.conn.plastic}

    # ------------------------------------------------------------ one step
    def step(self) -> None:
        st = self.st
        st.begin_step()
        zero_in = self.deliver()
        for name, ps in st.pops.items():
            if self.skip_idle and ps.idle and zero_in[name]:
                self.skipped += 1
                continue
            if self.skip_idle and zero_in[name]:
                w = self.writes[name]
                before = ps.regs[w].copy()
                tr0 = ps.traces.copy() if self.traced[name] else None
                ov0 = int(ps.ovf.sum()) + int(ps.trace_clips.sum())
                self.run_pop(ps)
                ps.idle = (not ps.sent.any() and np.array_equal(before, ps.regs[w])
                           and (tr0 is None or np.array_equal(tr0, ps.traces))
                           and ov0 == int(ps.ovf.sum()) + int(ps.trace_clips.sum()))
            else:
                ps.idle = False
                self.run_pop(ps)
        self.learn()
        st.step += 1

    def deliver(self) -> dict[str, bool]:
        """Accumulate this step's input per (population, port); returns, per population,
        whether all of its input is zero."""
        st, prof, m = self.st, self.prof, self.m
        total: dict[tuple[str, int], np.ndarray] = {}

        def add(key, arr):
            cur = total.get(key)
            total[key] = arr if cur is None else cur + arr

        for name, ps in st.pops.items():
            if ps.has_pending:
                for k in range(ps.pending.shape[0]):
                    if ps.pending[k].any():
                        add((name, k), ps.pending[k].copy())
                ps.pending[...] = 0
                ps.has_pending = False
        any_sent: dict[tuple[str, int], bool] = {}
        payloads: dict[tuple[str, int], np.ndarray] = {}
        floats: dict[tuple[str, int], np.ndarray] = {}
        for cs in st.conns:
            c = cs.conn
            pre = st.pops[c.pre]
            sent = pre.dsent[c.pre_port]
            k = (c.pre, c.pre_port)
            if k not in any_sent:
                any_sent[k] = bool(sent.any())
            if not any_sent[k]:
                continue
            payload = payloads.get(k)
            if payload is None:
                payload = payloads[k] = S.spike_payload(m, sent, pre.dout[c.pre_port])  # (A, P)
            # the sums of S.synapse_input (w x payload) over the pre neurons, exactly
            if c.plastic:
                contrib = np.einsum("aqp,ap->aq", cs.W, payload)
            elif cs.gather is not None:
                src, w = cs.gather
                contrib = S.synapse_input(m, w, payload[:, src])
            elif cs.exact_f64:
                pf = floats.get(k)
                if pf is None:
                    pf = floats[k] = payload.astype(np.float64)
                contrib = (pf @ cs.Wt).astype(I64)
            else:
                contrib = payload @ cs.W.T
            add((c.post, c.post_port), contrib)
        zero = {}
        for name, ps in st.pops.items():
            for k in range(ps.acc.shape[0]):
                t = total.get((name, k))
                if t is None:
                    if not ps.acc_zero[k]:
                        ps.acc[k] = 0
                        ps.acc_zero[k] = True
                    continue
                lo, hi = int(t.min()), int(t.max())
                if lo < self.plo or hi > self.phi:      # (else the bound changes nothing)
                    t, changed = S.bound_accumulator(m, t, prof)
                    ps.acc_clips[k] += changed.sum(axis=1)
                    lo, hi = int(t.min()), int(t.max())
                ps.acc[k] = t
                ps.acc_zero[k] = lo == 0 and hi == 0
            zero[name] = bool(ps.acc_zero.all())
        return zero

    # ------------------------------------------------------------ programs
    def run_pop(self, ps) -> None:
        m, prof, st = self.m, self.prof, self.st
        prog = ps.prog
        ops = prog.ops
        L = len(ops)
        R = ps.regs
        A, N = R.shape[1], R.shape[2]
        track = prog.max_cycles > prof.cycle_budget
        uniform = True          # all lanes at the same pc
        skip_to = 0             # uniform mode: next address to execute
        pc = None               # masked mode: (A, N) int64
        cycles = 0
        fault_addr = None       # (A, N) first faulting address, or None
        fault_kind = None       # (A, N) 1 = overflow, 2 = cycles, 3 = port
        if self.strict:         # a neuron's step begins with its ports in their declared ranges
            for q, lo, hi in S.checked_ports(prog, prof):
                bad = S.outside_port_range(m, ps.acc[q], lo, hi)
                if bad.any():
                    fault_addr, fault_kind = self._note(fault_addr, fault_kind, bad,
                                                        port_fault_code(ps.acc[q], q), 3)
        for op in ops:
            addr = op.addr
            if uniform:
                if addr < skip_to:
                    continue
                lanes = None
            else:
                lanes = pc == addr
                if not lanes.any():
                    continue
                if lanes.all():
                    uniform, lanes = True, None
            if track:
                if uniform:
                    cycles = cycles + op.cycles
                    over = cycles > prof.cycle_budget
                    if np.any(over):
                        bad = np.broadcast_to(over, (A, N))
                        fault_addr, fault_kind = self._note(fault_addr, fault_kind, bad, addr, 2)
                else:
                    cycles = np.where(lanes, cycles + op.cycles, cycles)
                    bad = lanes & (cycles > prof.cycle_budget)
                    if bad.any():
                        fault_addr, fault_kind = self._note(fault_addr, fault_kind, bad, addr, 2)
            k = op.klass
            if k == ALU:
                v = op.ins.sem(m, R[op.ra], R[op.rb], op.imm)
                r, ov = m.bound(v, op.ins.policy)
                if op.ins.policy in ("wrap", "sat"):
                    if lanes is not None:
                        ov = ov & lanes
                    if ov.any():
                        ps.ovf[op.rd] += ov.sum(axis=1)
                        if self.strict:
                            fault_addr, fault_kind = self._note(fault_addr, fault_kind, ov,
                                                                addr, 1)
                R[op.rd] = r if lanes is None else np.where(lanes, r, R[op.rd])
            elif k == BRANCH:
                c = op.ins.sem(m, R[op.ra], R[op.rb], op.imm)
                if lanes is None:
                    if c.all():
                        skip_to = op.target
                    elif c.any():
                        uniform = False
                        pc = np.where(c, op.target, addr + 1)
                        if track:
                            cycles = np.broadcast_to(np.asarray(cycles, dtype=I64), (A, N)).copy()
                else:
                    pc = np.where(lanes & c, op.target, np.where(lanes, addr + 1, pc))
                continue
            elif k == JUMP:
                if lanes is None:
                    skip_to = op.target
                else:
                    pc = np.where(lanes, op.target, pc)
                continue
            elif k == READ:
                a = ps.acc[op.port]
                R[op.rd] = a if lanes is None else np.where(lanes, a, R[op.rd])
            elif k == SEND:
                v = S.send_payload(m, R[op.ra], prof)
                if lanes is None:
                    ps.out[op.port] = v
                    ps.sent[op.port] = True
                else:
                    ps.out[op.port] = np.where(lanes, v, ps.out[op.port])
                    ps.sent[op.port] |= lanes
            elif k == TRACE:
                v, cl = S.trace_value(m, R[op.ra], prof)
                if lanes is not None:
                    cl &= lanes
                if cl.any():
                    ps.trace_clips[op.port - 1] += cl.sum(axis=1)
                t = ps.traces[op.port - 1]
                ps.traces[op.port - 1] = v if lanes is None else np.where(lanes, v, t)
            elif k == END:
                if lanes is None:
                    break
                pc = np.where(lanes, L, pc)
                continue
            elif k == NOP:
                pass
            # fall through to the next address
            if lanes is not None:
                pc = np.where(lanes, addr + 1, pc)
        if fault_addr is not None:
            hit = np.argwhere(fault_addr < np.iinfo(I64).max)
            a, n = (int(x) for x in hit[0])          # lowest agent, then lowest neuron
            kind = {1: "overflow", 2: "cycles", 3: "port"}[int(fault_kind[a, n])]
            raise fault_from(kind, ps, n, a, st.step, int(fault_addr[a, n]), prof)

    @staticmethod
    def _note(fault_addr, fault_kind, bad, addr, kind):
        big = np.iinfo(I64).max
        if fault_addr is None:
            fault_addr = np.full(bad.shape, big, dtype=I64)
            fault_kind = np.zeros(bad.shape, dtype=np.int8)
        new = bad & (fault_addr == big)
        return np.where(new, addr, fault_addr), np.where(new, kind, fault_kind)

    # ------------------------------------------------------------ learning
    def learn(self) -> None:
        """Evaluate every plastic connection's rules (vm.semantics, in its order: tag
        first, then weight), rule by rule over all agents and synapses at once.

        A rule is a function of (t, w, x0, y1..yT, uK).  When its last evaluation changed
        nothing and none of the variables it reads has changed since (x0 all zero both
        times), this evaluation would change nothing either, and it is skipped.  Terms
        with a factor that is zero everywhere (x0 without spikes, a uK off this step, a
        trace that is zero) are skipped too (the lookup says "known zero").  A rule with
        stochastic rounding is never skipped: its random bits change every step."""
        st, prof, m = self.st, self.prof, self.m
        step = st.step
        ranges = S.learning_ranges(prof)
        for cs in st.conns:
            c = cs.conn
            if not c.plastic:
                continue
            if not self.plain[c.index]:
                self.learn_epochs(cs)
                continue
            pre, post = st.pops[c.pre], st.pops[c.post]
            x0 = pre.dsent[c.pre_port]
            x0_any = bool(x0.any())
            arrays = {"t": cs.T, "w": cs.W}
            versions = cs.__dict__.setdefault("versions", {"t": 0, "w": 0})
            memo = cs.__dict__.setdefault("memo", {})
            dense = bool(c.mask.all())
            var = self._lookup(x0, x0_any, post, arrays, step)
            for ri, rule in S.rules_in_order(c.learning):
                names = self._vars.get(id(rule))
                if names is None:
                    names = self._vars[id(rule)] = frozenset(rule.variables())
                ys = sorted(v for v in names if v[0] == "y")
                key = (tuple(step % (1 << int(v[1:])) == 0 for v in sorted(names)
                             if v[0] == "u"),
                       x0_any if "x0" in names else None,
                       versions["t"] if "t" in names else None,
                       versions["w"] if "w" in names else None,
                       versions["t"] if rule.target == "t" else versions["w"])
                last = memo.get(ri)
                # stochastic rounding draws new bits every step: never skip it
                d = rule.denominator_bits
                fresh_bits = c.learning.rounding == "stochastic" and d
                if not fresh_bits and last is not None and last[0] == key and \
                        ("x0" not in names or not x0_any) and \
                        all(np.array_equal(last[1][v], post.traces[int(v[1:]) - 1]) for v in ys):
                    continue
                delta = S.rule_delta(m, rule, c.learning.rounding, var,
                                     lambda cs=cs, ri=ri, d=d: self._uniform(cs, ri, step, d))
                changed = bool(np.any(delta))      # (else the rule changes nothing)
                if changed:
                    old = arrays[rule.target]
                    new, clipped = S.target_update(m, old, delta, *ranges[rule.target])
                    if not dense:
                        clipped &= c.mask
                    cs.clips += clipped.sum(axis=(1, 2))
                    if dense:
                        old[...] = new
                    else:
                        old[...] = np.where(c.mask, new, old)
                    versions[rule.target] += 1
                key = key[:4] + (versions["t"] if rule.target == "t" else versions["w"],)
                memo[ri] = None if changed else \
                    (key, {v: post.traces[int(v[1:]) - 1].copy() for v in ys})

    def learn_epochs(self, cs) -> None:
        """A connection whose learning keeps traces, epochs, y0 or delays: its traces
        step every step (vm.semantics.trace_step), and at each epoch's end every rule
        is evaluated over all agents and synapses (no skipping)."""
        st, prof, m = self.st, self.prof, self.m
        c, step = cs.conn, st.step
        lr = c.learning
        pre, post = st.pops[c.pre], st.pops[c.post]
        T = lr.t_epoch
        now = S.epoch_time(step, T)
        A = st.agents
        xs = pre.dsent[c.pre_port]
        ys = post.sent[lr.post_port] if lr.post_port is not None else \
            np.zeros((A, post.pop.size), dtype=bool)
        top = (1 << prof.trace_bits) - 1
        for name, tr in lr.spike_traces.items():
            H = cs.H[name]
            n = H.shape[2]

            def bits(name=name, n=n):
                return synapse_bits(self.seeds_u64[:, None], np.uint64(c.index),
                                    np.uint64(S.trace_stream(name)), np.uint64(step),
                                    np.arange(n, dtype=np.uint64)[None, :], np.uint64(0),
                                    S.DECAY_BITS).astype(I64)
            H[now] = S.trace_step(m, H[now - 1], xs if name[0] == "x" else ys, tr, top, bits)
        cs.TX[xs] = now
        cs.TY[ys] = now
        if now < T:
            return
        TX, TY = cs.TX, cs.TY
        arrays = {"t": cs.T, "w": cs.W, "d": cs.D}
        ai = np.arange(A)[:, None]
        Q, Pn = c.mask.shape

        def var(v, dep=""):
            if v[0] == "u":
                return S.decimation(step, T, int(v[1:]))
            if v == "x0":
                return (TX > 0).astype(I64)[:, None, :]
            if v == "y0":
                return (TY > 0).astype(I64)[:, :, None]
            if v in cs.H:                          # read at the dependency's spike
                H = cs.H[v]
                if v[0] == "x":
                    if dep == "x0":
                        return H[TX, ai, np.arange(Pn)[None, :]][:, None, :]
                    if dep == "y0":                # (A, post, pre): x_i at post j's spike
                        return H[TY[:, :, None], ai[:, :, None], np.arange(Pn)[None, None, :]]
                    return H[T][:, None, :]
                if dep == "x0":                    # y_j at pre i's spike
                    return H[TX[:, None, :], ai[:, :, None], np.arange(Q)[None, :, None]]
                if dep == "y0":
                    return H[TY, ai, np.arange(Q)[None, :]][:, :, None]
                return H[T][:, :, None]
            if v[0] == "y":
                return post.traces[int(v[1:]) - 1][:, :, None]
            return arrays[v]

        def bits(ri, d):
            return self._uniform(cs, ri, step, d)

        ranges = S.learning_ranges(prof)
        for ri, rule, new, clipped in S.learn_synapse(m, lr, ranges, var, bits):
            old = arrays[rule.target]
            cs.clips += (clipped & c.mask).sum(axis=(1, 2))
            old[...] = np.where(c.mask, new, old)
        for H in cs.H.values():
            H[0] = H[T]
        TX[...] = 0
        TY[...] = 0

    @staticmethod
    def _lookup(x0, x0_any: bool, post, arrays: dict, step: int):
        """The variables of a connection's rules over (agents, post, pre), broadcastable,
        for vm.semantics; None: zero everywhere."""
        x0v = []

        def var(v, dep=""):
            if v[0] == "u":
                return 1 if step % (1 << int(v[1:])) == 0 else 0
            if v == "x0":
                if not x0_any:
                    return None
                if not x0v:
                    x0v.append(x0.astype(I64)[:, None, :])
                return x0v[0]
            if v[0] == "y":
                a = post.traces[int(v[1:]) - 1][:, :, None]
                return a if a.any() else None
            return arrays[v]
        return var

    def _uniform(self, cs, ri: int, step: int, d: int) -> np.ndarray:
        Q, P = cs.conn.mask.shape
        u = synapse_bits(self.seeds_u64[:, None, None], np.uint64(cs.conn.index),
                         np.uint64(ri), np.uint64(step),
                         np.arange(Q, dtype=np.uint64)[None, :, None],
                         np.arange(P, dtype=np.uint64)[None, None, :], d)
        return u.astype(I64)
