"""The reference interpreter: plain Python, one neuron at a time — the oracle.

It executes the decoded words with the :class:`ucc.isa.kernels.Scalar` kernel and the
ISA table's semantics functions, and the rest of a step -- delivery, the accumulator
bound, the send and trace clips, the learning rules -- with the same kernel and the step
semantics of :mod:`vm.semantics`, with explicit loops over agents, neurons and synapses.
(Learning rules are exact rationals; their integer form there is the same value:
vm/semantics.py shows it, tests/vm/test_semantics.py checks it against fractions.)  It
is written to be read, not to be fast; the other engines must agree with it bit for
bit.
"""
from __future__ import annotations

from ucc.isa.kernels import Scalar
from ucc.isa.table import ALU, BRANCH, END, JUMP, READ, SEND, TRACE

from .. import semantics as S
from ..faults import fault_from, port_fault_code
from ..rng import synapse_bits
from ..state import State


class ReferenceEngine:
    name = "reference"

    def __init__(self, state: State, strict: bool = False, trace=None):
        self.st = state
        self.strict = strict
        self.trace = trace                   # callable(str) or None
        self.executed = 0                    # instructions executed (all neurons, agents)
        p = state.net.profile
        self.m = Scalar.for_profile(p)
        # input ports whose declared range --strict checks, per population
        self.checked = {name: S.checked_ports(ps.prog, p) for name, ps in state.pops.items()}

    # ------------------------------------------------------------ one step
    def step(self) -> None:
        st = self.st
        st.begin_step()
        if self.trace:
            self.trace(f"step {st.step}")
        self.deliver()
        for ps in st.pops.values():
            for a in range(st.agents):
                for n in range(ps.pop.size):
                    self.run_neuron(ps, a, n)
        self.learn()
        st.step += 1

    def deliver(self) -> None:
        st, prof, m = self.st, self.st.net.profile, self.m
        sums = {}
        for name, ps in st.pops.items():
            for port in range(ps.acc.shape[0]):
                for a in range(st.agents):
                    for n in range(ps.pop.size):
                        sums[(name, port, a, n)] = int(ps.pending[port, a, n])
            ps.pending[...] = 0
            ps.has_pending = False
        for cs in st.conns:
            c = cs.conn
            pre = st.pops[c.pre]
            for a in range(st.agents):
                for i in range(pre.pop.size):
                    sent = bool(pre.dsent[c.pre_port, a, i])
                    if not sent:                     # it delivers nothing
                        continue
                    payload = S.spike_payload(m, sent, int(pre.dout[c.pre_port, a, i]))
                    for j in range(st.pops[c.post].pop.size):
                        if c.mask[j, i]:
                            w = int(cs.W[a, j, i] if c.plastic else cs.W[j, i])
                            sums[(c.post, c.post_port, a, j)] += S.synapse_input(m, w, payload)
        for (name, port, a, n), v in sums.items():
            ps = st.pops[name]
            r, ov = S.bound_accumulator(m, v, prof)
            if ov:
                ps.acc_clips[port, a] += 1
            ps.acc[port, a, n] = r

    def run_neuron(self, ps, a: int, n: int) -> None:
        st, m, prof = self.st, self.m, self.st.net.profile
        prog = ps.prog
        if self.strict:     # a neuron's step begins with its ports in their declared ranges
            for q, lo, hi in self.checked[ps.pop.name]:
                v = int(ps.acc[q, a, n])
                if S.outside_port_range(m, v, lo, hi):
                    raise fault_from("port", ps, n, a, st.step, port_fault_code(v, q), prof)
        R = [int(x) for x in ps.regs[:, a, n]]
        before = list(R)
        names = prog.reg_names() if self.trace else None
        pnames = prog.port_names() if self.trace else None
        tr = self.trace
        if tr:
            tr(f"  {ps.pop.name}[{n}]" + (f" agent {a}" if st.agents > 1 else ""))
        pc, cycles, L = 0, 0, len(prog.ops)
        while pc < L:
            op = prog.ops[pc]
            cycles += op.cycles
            self.executed += 1
            if cycles > prof.cycle_budget:
                raise fault_from("cycles", ps, n, a, st.step, pc, prof)
            nxt = pc + 1
            note = ""
            k = op.klass
            if k == ALU:
                v = op.ins.sem(m, R[op.ra], R[op.rb], op.imm)
                r, ov = m.bound(v, op.ins.policy)
                R[op.rd] = r
                if ov:
                    ps.ovf[op.rd, a] += 1
                    note = "  (overflow)"
                    if self.strict:
                        raise fault_from("overflow", ps, n, a, st.step, pc, prof)
                if tr:
                    note = f"  {names.get(op.rd, f'r{op.rd}')} = {r}" + note
            elif k == BRANCH:
                taken = op.ins.sem(m, R[op.ra], R[op.rb], op.imm)
                if taken:
                    nxt = op.target
                note = "  taken" if taken else "  not taken"
            elif k == JUMP:
                nxt = op.target
            elif k == READ:
                R[op.rd] = int(ps.acc[op.port, a, n])
                if tr:
                    note = f"  {names.get(op.rd, f'r{op.rd}')} = {R[op.rd]}"
            elif k == SEND:
                v = S.send_payload(m, R[op.ra], prof)
                ps.out[op.port, a, n] = v
                ps.sent[op.port, a, n] = True
                note = f"  spike {v}"
            elif k == TRACE:
                v, clipped = S.trace_value(m, R[op.ra], prof)
                if clipped:
                    ps.trace_clips[op.port - 1, a] += 1
                ps.traces[op.port - 1, a, n] = v
                note = f"  y{op.port} = {v}"
            elif k == END:
                if tr:
                    tr(f"    @{pc:<3} {op.text(names, pnames):<24}{'':<22} ; {prog.where(pc)}")
                break
            if tr:
                src = prog.where(pc)
                tr(f"    @{pc:<3} {op.text(names, pnames):<24}{note:<22} ; {src}")
            pc = nxt
        if R != before:
            for idx, v in enumerate(R):
                ps.regs[idx, a, n] = v

    # ------------------------------------------------------------ learning
    def learn(self) -> None:
        st, prof = self.st, self.st.net.profile
        step = st.step
        ranges = S.learning_ranges(prof)
        top = (1 << prof.trace_bits) - 1
        for cs in st.conns:
            c = cs.conn
            if not c.plastic:
                continue
            lr = c.learning
            pre, post = st.pops[c.pre], st.pops[c.post]
            T = lr.t_epoch
            now = S.epoch_time(step, T)
            for a in range(st.agents):
                self.update_traces(cs, pre, post, a, now, top)
            if now < T:
                continue                        # the rules apply at the epoch's end
            for a in range(st.agents):
                seed = int(st.seeds[a])
                for j in range(post.pop.size):
                    for i in range(pre.pop.size):
                        if c.mask[j, i]:
                            self.learn_synapse(cs, post, a, j, i, seed, ranges)
            for H in cs.H.values():              # the next epoch starts from this one's end
                H[0] = H[T]
            cs.TX[...] = 0
            cs.TY[...] = 0

    def update_traces(self, cs, pre, post, a: int, now: int, top: int) -> None:
        """One step of connection ``cs``'s spike-driven traces for agent ``a``: each
        decays and rises on its neuron's spike (vm.semantics.trace_step); the spike times
        within the epoch are noted."""
        c, st, m = cs.conn, self.st, self.m
        lr = c.learning
        seed = int(st.seeds[a])
        xs = [bool(pre.dsent[c.pre_port, a, i]) for i in range(pre.pop.size)]
        ys = [lr.post_port is not None and bool(post.sent[lr.post_port, a, j])
              for j in range(post.pop.size)]
        for name, tr in lr.spike_traces.items():
            H = cs.H[name]
            for n, spiked in enumerate(xs if name[0] == "x" else ys):
                def bits(n=n, name=name):
                    return synapse_bits(seed, c.index, S.trace_stream(name), st.step, n, 0,
                                        S.DECAY_BITS)
                H[now, a, n] = S.trace_step(m, int(H[now - 1, a, n]), spiked, tr, top, bits)
        for i, spiked in enumerate(xs):
            if spiked:
                cs.TX[a, i] = now
        for j, spiked in enumerate(ys):
            if spiked:
                cs.TY[a, j] = now

    def learn_synapse(self, cs, post, a: int, j: int, i: int, seed: int, ranges) -> None:
        """Every rule of the connection on synapse (j, i) of agent ``a``, at the end of
        an epoch (vm.semantics.learn_synapse)."""
        c, st, m = cs.conn, self.st, self.m
        lr, step = c.learning, st.step
        T = lr.t_epoch
        tx, ty = int(cs.TX[a, i]), int(cs.TY[a, j])
        syn = {"t": cs.T, "w": cs.W, "d": cs.D}

        def var(v, dep=""):
            if v[0] == "u":                      # 1 in epochs that are multiples of 2^K
                return S.decimation(step, T, int(v[1:]))
            if v == "x0":
                return 1 if tx else 0
            if v == "y0":
                return 1 if ty else 0
            if v in cs.H:                        # read at the dependency's spike
                k = tx if dep == "x0" else ty if dep == "y0" else T
                return int(cs.H[v][k, a, i if v[0] == "x" else j])
            if v[0] == "y":                      # a trace the post program sets
                return int(post.traces[int(v[1:]) - 1, a, j])
            return int(syn[v][a, j, i])

        def bits(ri, d):
            return synapse_bits(seed, c.index, ri, step, j, i, d)

        for ri, rule, v, clipped in S.learn_synapse(m, lr, ranges, var, bits):
            if clipped:
                cs.clips[a] += 1
            arr = syn[rule.target]
            if self.trace and v != arr[a, j, i]:
                self.trace(f"  learn {c.name}[{j},{i}]: {rule.target} = {v}")
            arr[a, j, i] = v
