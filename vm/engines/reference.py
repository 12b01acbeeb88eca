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
from ..faults import fault_from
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
        st, prof, m = self.st, self.st.net.profile, self.m
        step = st.step
        ranges = S.learning_ranges(prof)
        for cs in st.conns:
            c = cs.conn
            if not c.plastic:
                continue
            pre, post = st.pops[c.pre], st.pops[c.post]
            for a in range(st.agents):
                seed = int(st.seeds[a])
                for j in range(post.pop.size):
                    for i in range(pre.pop.size):
                        if not c.mask[j, i]:
                            continue
                        val = {"t": int(cs.T[a, j, i]), "w": int(cs.W[a, j, i]),
                               "x0": 1 if pre.dsent[c.pre_port, a, i] else 0}
                        for k in range(1, prof.traces + 1):
                            val[f"y{k}"] = int(post.traces[k - 1, a, j])

                        def var(v, val=val):
                            if v[0] == "u":              # 1 at steps that are multiples of 2^K
                                return 1 if step % (1 << int(v[1:])) == 0 else 0
                            return val[v]

                        def bits(ri, d, seed=seed, conn=c.index, j=j, i=i):
                            return synapse_bits(seed, conn, ri, step, j, i, d)

                        new = {"t": val["t"], "w": val["w"]}
                        for ri, rule, v, clipped in S.learn_synapse(m, c.learning, ranges, var,
                                                                    bits):
                            if clipped:
                                cs.clips[a] += 1
                            new[rule.target] = v
                            if self.trace and v != (cs.T if rule.target == "t" else cs.W)[a, j, i]:
                                self.trace(f"  learn {c.name}[{j},{i}]: {rule.target} = {v}")
                        cs.T[a, j, i] = new["t"]
                        cs.W[a, j, i] = new["w"]
