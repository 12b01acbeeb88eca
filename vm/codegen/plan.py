"""Where a network's state lives in a block of the lanes engine: the block buffer's
layout (:class:`Buf`) and, per population and connection, the offsets of its lane
arrays (:class:`PopPlan`, :class:`ConnPlan`).  The lanes code generators
(:mod:`vm.codegen.lanes`, :mod:`vm.codegen.lanes_step`, :mod:`vm.codegen.lanes_learn`)
read these plans; they hold no code."""
from __future__ import annotations

from ucc.isa.table import ALU, READ, TRACE

from .cgen import CodegenError
from .width import Width, never_clips

SPIKE_LIST_MIN = 16                # populations this large keep lists of who spiked


class Buf:
    """Offsets (in narrow lane values) of the lane arrays in a block's buffer; a wide
    array holds int64 lanes (accumulators, event counters)."""

    def __init__(self, lw: Width):
        self.lw = lw
        self.size = 0

    def take(self, arrays: int, wide: bool = False) -> int:
        off = self.size
        self.size += arrays * self.lw.LB * (self.lw.wide if wide else 1)
        return off

    def take_ints(self, n: int) -> int:
        """Room for n int32 (spike lists)."""
        return self.take(-(-4 * n // (self.lw.es * self.lw.LB)))

    def bytes(self, arrays: int, wide: bool = False) -> int:
        """Bytes of ``arrays`` lane arrays (memset and memcpy sizes)."""
        return arrays * self.lw.LB * (8 if wide else self.lw.es)


def _regs_used(prog) -> list[int]:
    """Every register an instruction names (operand or not: the C names them all)."""
    return sorted({0} | {getattr(op, f) for op in prog.ops for f in ("rd", "ra", "rb")})


class PopPlan:
    """Where one population's lane arrays live in the block buffer."""

    def __init__(self, k, ps, prof, buf: Buf, need_traces: bool, wide_acc, pay,
                 uniform=frozenset(), sums=None):
        self.k, self.ps, self.lw = k, ps, buf.lw
        self.N = N = int(ps.pop.size)
        self.prog = ps.prog
        self.used = _regs_used(ps.prog)
        self.written = {op.rd for op in ps.prog.ops if op.klass in (ALU, READ)}
        for r in self.used:
            if not 0 <= r < prof.registers:
                raise CodegenError(f"register {r} out of range")
        self.pin, self.pout = ps.acc.shape[0], ps.out.shape[0]
        self.T = max(prof.traces, 1)
        self.has_trace = any(op.klass == TRACE for op in ps.prog.ops)
        self.local_traces = self.has_trace or need_traces
        self.reg = {r: buf.take(N) for r in self.used}
        self.ovf = {r: buf.take(1, wide=True) for r in self.used}
        self.tr = [buf.take(N) for _ in range(self.T)] if self.local_traces else []
        self.trc = [buf.take(1, wide=True) for _ in range(self.T)] if self.has_trace else []
        # int64 accumulators only where the dendritic sum may not fit the lanes
        self.accw = [buf.lw.bits == 64 or wide_acc.get((k, q), False) for q in range(self.pin)]
        # a uniform port (width.uniform_ports) holds one sum for all its neurons
        self.accu = [(k, q) in uniform for q in range(self.pin)]
        self.acc = [buf.take(1 if u else N, wide=w) for w, u in zip(self.accw, self.accu)]
        # a port whose sum never leaves the payload range is bounded only when host
        # injections arrive (int32 lanes: ranges_call and ranges_block check the bounds
        # this rests on)
        self.noclip = [sums is not None and never_clips(sums, (k, q), prof)
                       for q in range(self.pin)]
        self.pay = [pay.get((k, q), 0) for q in range(self.pout)]     # payload bounds
        self.accc = [buf.take(1, wide=True) for _ in range(self.pin)]
        self.out = [[buf.take(N) for _ in range(self.pout)] for _ in (0, 1)]
        self.sent = [[buf.take(N) for _ in range(self.pout)] for _ in (0, 1)]
        # a large population also lists, per port and buffer, the neurons that sent on
        # any lane ([0] the count): deliveries and learning visit those, not all N
        self.lists = N >= SPIKE_LIST_MIN
        self.sl = ([[buf.take_ints(N + 1) for _ in range(self.pout)] for _ in (0, 1)]
                   if self.lists else [])

    def acc_type(self, q: int) -> str:
        """C type of accumulator port q's lane array (int64 where the sum may not fit)."""
        return "i64" if self.accw[q] else "lane_t"

    def acc_read(self, q: int, ptr: str) -> str:
        """The narrow lanes of port q at ``ptr`` (an int64 sum is bounded: narrowing is exact)."""
        return f"NAR(LDW({ptr}))" if self.accw[q] else f"LD({ptr})"

    def acc_now(self, q: int) -> str:
        """Neuron n's narrow lanes of port q inside a population's function (a uniform
        port's were read once, into ``UA{q}``, before the neuron loop)."""
        return f"UA{q}" if self.accu[q] else self.acc_read(q, f"ACC{q} + n * LB")


class ConnPlan:
    @property
    def syn(self) -> list[tuple[int, int]]:
        """The synapses as (post, pre) in row-major order; made on first use (a static
        connection's generated code never needs the list)."""
        if self._syn is None:
            import numpy as np
            self._syn = [(int(j), int(i)) for j, i in zip(*np.nonzero(self.cn.mask))]
        return self._syn

    @property
    def sidx(self) -> dict[tuple[int, int], int]:
        """(post, pre) -> the synapse's index in :attr:`syn`."""
        if self._sidx is None:
            self._sidx = {ji: s for s, ji in enumerate(self.syn)}
        return self._sidx

    def __init__(self, c, cs, buf: Buf, pre: PopPlan, post: PopPlan, T: int):
        self.c, self.cs, self.cn = c, cs, cs.conn
        self.pre, self.post = pre, post
        self.plastic = cs.conn.plastic
        mask = cs.conn.mask
        self.Q, self.Pn = mask.shape
        self._syn = self._sidx = None
        if self.plastic:
            n = len(self.syn)
            self.W = buf.take(n)
            self.Tg = buf.take(n)
            self.clips = buf.take(1, wide=True)
            self.mx = buf.take(self.Pn)            # memo: x0 as at the last quiet evaluation
            self.ml = buf.take_ints(self.Pn + 1) if pre.lists else None   # its spike list
            self.my = buf.take(T * self.Q)         # memo: traces as then
            # two lists of the synapses the last evaluation changed (int32 indices)
            self.D = buf.take(-(-2 * 4 * len(self.syn) // (buf.lw.es * buf.lw.LB)) or 1)
        self.epochs = self.plastic and not cs.conn.learning.plain
        if self.epochs:
            # learning with epochs and kept traces (lanes_learn.learn_epochs_stage): the
            # delays, each kept trace over the epoch (t_epoch + 1 rows of its neurons),
            # and the within-epoch spike times TX (pre) and TY (post)
            lr = cs.conn.learning
            self.delays = buf.take(len(self.syn)) if cs.D is not None else None
            self.hist = {name: buf.take((lr.t_epoch + 1) * self.trace_size(name))
                         for name in lr.spike_traces}
            self.tx = buf.take(self.Pn)
            self.ty = buf.take(self.Q)

    def trace_size(self, name: str) -> int:
        """Neurons of kept trace ``name``: the pre-synaptic (x) or post-synaptic (y) ones."""
        return self.Pn if name[0] == "x" else self.Q
