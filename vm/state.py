"""Run-time state: arrays per population and per connection, never one object per neuron.

Shapes (A = agents, N = population size): registers ``regs`` (R, A, N); input
accumulators ``acc`` (P_in, A, N); the spikes emitted this step ``out``/``sent``
(P_out, A, N) and the ones being delivered this step ``dout``/``dsent``; traces
``traces`` (T, A, N) for y1..yT; overflow counters ``ovf`` (R, A).  Static connections
keep one (post, pre) matrix; plastic ones keep weights and tags (and delays, when their
rules use d) per agent (A, post, pre), and the spike-driven traces of their learning
rules over the current epoch.
"""
from __future__ import annotations

import numpy as np

from . import initexpr
from .spec import Network, Population

I64 = np.int64


def port_counts(prog) -> tuple[int, int]:
    """The accumulators and output buffers a population of ``prog`` holds: only as many
    as the program can touch."""
    pin = max([len(prog.inputs)] + [op.port + 1 for op in prog.ops if op.klass == "read"]
              + [1])
    pout = max([len(prog.outputs)] + [op.port + 1 for op in prog.ops if op.klass == "send"]
               + [1])
    return pin, pout


class PopState:
    def __init__(self, pop: Population, agents: int, net: Network, seeds: np.ndarray):
        p = net.profile
        prog = pop.program
        A, N = agents, pop.size
        self.pop = pop
        self.prog = prog
        self.regs = np.zeros((p.registers, A, N), dtype=I64)
        for idx, v in prog.init.items():
            self.regs[idx] = v
        for idx, init in pop.init.items():
            if init.kind == "scalar":
                self.regs[idx] = init.value
            elif init.kind == "list":
                self.regs[idx] = np.asarray(init.value, dtype=I64)[None, :]
            else:
                try:
                    self.regs[idx] = initexpr.evaluate(init.value, seeds, N, p.state_bits)
                except initexpr.InitExprError as e:
                    from ucc.diag import error
                    raise error("E1116", f"{init.key or pop.name}: {e}", init.span) from None
        pin, pout = port_counts(prog)
        self.acc = np.zeros((pin, A, N), dtype=I64)
        self.pending = np.zeros((pin, A, N), dtype=I64)      # injected for the next step
        self.has_pending = False
        self.out = np.zeros((pout, A, N), dtype=I64)
        self.sent = np.zeros((pout, A, N), dtype=bool)
        self.dout = np.zeros((pout, A, N), dtype=I64)
        self.dsent = np.zeros((pout, A, N), dtype=bool)
        self.traces = np.zeros((max(p.traces, 1), A, N), dtype=I64)
        self.ovf = np.zeros((p.registers, A), dtype=I64)
        self.acc_clips = np.zeros((pin, A), dtype=I64)
        self.trace_clips = np.zeros((max(p.traces, 1), A), dtype=I64)
        self.acc_zero = np.ones(pin, dtype=bool)     # batched engine: port is all zero
        self.idle = False            # batched engine: last run with zero input changed nothing


class ConnState:
    def __init__(self, conn, agents: int, net: Network):
        self.conn = conn
        self.mask = conn.mask
        self.D = self.TX = self.TY = None
        self.H: dict[str, np.ndarray] = {}
        if conn.plastic:
            lr = conn.learning
            self.W = np.broadcast_to(conn.weights, (agents,) + conn.weights.shape).copy()
            self.T = np.where(conn.mask, lr.tag_init, 0).astype(I64)
            self.T = np.broadcast_to(self.T, self.W.shape).copy()
            if lr.uses_delay:
                self.D = np.broadcast_to(np.where(conn.mask, lr.delay_init, 0).astype(I64),
                                         self.W.shape).copy()
            # spike-driven traces: H[name][k] is the trace after step k of the current
            # epoch (k = 0: its value when the epoch began), (t_epoch + 1, A, neurons);
            # TX / TY the within-epoch time of each neuron's last spike (0: none yet)
            post, pre = conn.weights.shape
            for name in lr.spike_traces:
                n = pre if name[0] == "x" else post
                self.H[name] = np.zeros((lr.t_epoch + 1, agents, n), dtype=I64)
            self.TX = np.zeros((agents, pre), dtype=I64)
            self.TY = np.zeros((agents, post), dtype=I64)
        else:
            self.W = conn.weights.copy()
            self.T = None
        self.refresh(net)
        self.clips = np.zeros(agents, dtype=I64)

    @property
    def Wt(self) -> np.ndarray:
        """The static W transposed, as float64, for the batched engine's product; made
        on first use (the C engines never need it: for a dense layer of 16.7M synapses
        it is 134 MB)."""
        if self._Wt is None:
            self._Wt = np.ascontiguousarray(self.W.T.astype(np.float64))
        return self._Wt

    def refresh(self, net: Network) -> None:
        """Recompute derived views after a static weight matrix changed."""
        p = net.profile
        pre = self.conn.weights.shape[1]
        bound = pre * (1 << (p.weight_bits - 1)) * (1 << (p.payload_bits - 1))
        self.exact_f64 = not self.conn.plastic and bound < (1 << 53)
        self.gather = None
        self._Wt = None
        if not self.conn.plastic:
            if (self.mask.sum(axis=1) <= 1).all():
                # at most one synapse per post neuron (one_to_one, ring): a gather
                src = np.where(self.mask.any(axis=1), self.mask.argmax(axis=1), 0)
                w = self.W[np.arange(self.W.shape[0]), src] * self.mask.any(axis=1)
                self.gather = (src, w.astype(I64))


class State:
    def __init__(self, net: Network, agents: int, seed: int):
        self.net = net
        self.agents = agents
        self.seed = seed
        self.seeds = np.array([seed + k for k in range(agents)], dtype=object)
        self.step = 0
        self.injects_at: dict[int, list] = {}       # the network file's injections by step
        for inj in net.injects:
            self.injects_at.setdefault(inj.step, []).append(inj)
        self.pops = {name: PopState(pop, agents, net, self.seeds)
                     for name, pop in net.populations.items()}
        self.conns = [ConnState(c, agents, net) for c in net.connections]

    def begin_step(self) -> None:
        """Spikes emitted last step become the ones delivered now; injections from the
        network file for this step are queued."""
        for ps in self.pops.values():
            ps.dout, ps.out = ps.out, ps.dout
            ps.dsent, ps.sent = ps.sent, ps.dsent
            ps.sent[...] = False            # payloads count only where sent is set
        for inj in self.injects_at.get(self.step, ()):
            ps = self.pops[inj.pop]
            if inj.neurons is None:
                ps.pending[inj.port] += inj.value
            else:
                ps.pending[inj.port][:, inj.neurons] += inj.value
            ps.has_pending = True
