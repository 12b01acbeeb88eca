"""What the network lets each population's registers and input ports hold: a fixpoint
of the compiler's interval analysis over the whole network.

One program's analysis alone starts from the declared ranges of its state registers,
parameters and input ports, so a relay whose ``held`` is declared ``i24`` sends any i24
value as far as it knows.  Here each *population* is analysed with entry ranges the
network gives it, and the analyses are iterated until nothing grows:

* a state register or parameter holds its initial values (the program's ``= init``,
  or the population's ``init`` / ``params``; an init expression: its declared range) or
  a value some run of the program leaves in it (the register's interval where the
  program ends: at an ``end`` or at its last word);
* an input port that a connection or an injection of the network file feeds holds the
  sum, per post neuron, over its synapses of 0 or ``w x payload`` (a pre neuron may send
  nothing), plus the file's injections at one step, bounded like the accumulator
  (saturated to the payload range, or anything in it where it wraps); the payload is
  the interval of the pre population's ``send`` on that port (clipped to the payload
  range and to the output port's declared range); a plastic connection's weights are
  anywhere in the weight range;
* an input port nothing feeds keeps its declared range (host code may inject into it).

Each interval is also kept inside its declared range (what the analysis of one program
assumes, and what W1602 reports where the drive can leave it).  The iteration starts
from the initial values and only injections, and takes the hull with the previous
round, so each interval only grows; one that has grown ``WIDEN_AFTER`` times jumps to
its declared range (so a counter costs a few rounds, not its range).  The result is an
invariant of every run of the network file: host code that writes registers
(``Simulation.set``) or injects into a fed port is outside it.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ucc.analysis.intervals import analyze
from ucc.analysis.unit import Unit, from_object
from ucc.diag import Span
from ucc.isa.table import ALU, END, READ, SEND, TRACE

Interval = tuple[int, int]

WIDEN_AFTER = 3          # growths of one interval before it is widened to its top
MAX_ROUNDS = 1000        # a guard only: widening ends the iteration long before


@dataclass
class Facts:
    """What one population's program does, from the interval analysis of its object
    with the entry ranges the network gives it (``entry``: state registers and
    parameters; ``inputs``: input ports)."""
    sends: dict[int, list[tuple[int, Interval]]] = field(default_factory=dict)  # port -> (addr, value)
    traces: dict[int, list[tuple[int, Interval]]] = field(default_factory=dict)  # K -> (addr, value)
    written: set[int] = field(default_factory=set)     # registers some instruction writes
    spans: dict[int, Span | None] = field(default_factory=dict)    # addr -> source span
    exit: dict[int, Interval] = field(default_factory=dict)    # declared reg -> where it ends
    entry: dict[int, Interval] = field(default_factory=dict)   # declared reg -> assumed
    inputs: dict[int, Interval] = field(default_factory=dict)  # input port -> assumed


def hull(a: Interval | None, b: Interval | None) -> Interval | None:
    if a is None:
        return b
    if b is None:
        return a
    return min(a[0], b[0]), max(a[1], b[1])


def meet(a: Interval, top: Interval) -> Interval:
    """``a`` inside ``top``; ``top`` itself where they do not overlap."""
    lo, hi = max(a[0], top[0]), min(a[1], top[1])
    return (lo, hi) if lo <= hi else top


def declared(r, profile) -> Interval:
    lo, hi = profile.state_range
    return meet((r.lo, r.hi), (lo, hi))


def port_top(q, profile) -> Interval:
    """What an input port may hold: its declared range, within the accumulator's."""
    return meet(declared(q, profile), profile.payload_range)


def facts_of_unit(unit: Unit, profile) -> Facts:
    """:class:`Facts` of an analysed unit (only words the analysis reaches count)."""
    res = analyze(unit)
    f = Facts()
    full = profile.state_range
    regs = {r.index for r in unit.registers if r.kind in ("state", "param")}
    ends = [len(unit.ops)]
    for op in unit.ops:
        s = res.before[op.addr] if op.addr < len(res.before) else None
        if s is None:                                  # unreachable
            continue
        f.spans[op.addr] = op.span
        k = op.ins.klass
        if k in (ALU, READ):
            f.written.add(op.get("rd"))
        elif k == SEND:
            f.sends.setdefault(op.get("pout"), []).append(
                (op.addr, s.regs.get(op.get("ra"), full)))
        elif k == TRACE:
            f.traces.setdefault(op.get("tr"), []).append(
                (op.addr, s.regs.get(op.get("ra"), full)))
        elif k == END:
            ends.append(op.addr)
    for a in ends:
        s = res.before[a] if a < len(res.before) else None
        if s is not None:
            for i in regs:
                f.exit[i] = hull(f.exit.get(i), s.regs.get(i, full))
    return f


def payload(facts: Facts, prog, port: int, profile) -> tuple[Interval, bool] | None:
    """(the payload range of ``port``, whether the output port's declared range narrowed
    it), or None when the program never sends on it."""
    sends = facts.sends.get(port)
    if not sends:
        return None
    p = meet((min(iv[0] for _, iv in sends), max(iv[1] for _, iv in sends)),
             profile.payload_range)
    decl = next((q for q in prog.obj.outputs if q.index == port), None)
    if decl is not None and decl.lo <= decl.hi and (decl.lo > p[0] or decl.hi < p[1]):
        return meet(p, (decl.lo, decl.hi)), True
    return p, False


def synapse_sums(W, M, p: Interval, w: Interval | None):
    """Per post neuron, the least and greatest sum over its synapses of 0 (no spike) or
    w x payload (``w`` None: the given weights; else each weight anywhere in that range)."""
    plo, phi = p
    if w is None:
        a, b = W * plo, W * phi
        lo, hi = np.minimum(np.minimum(a, b), 0), np.maximum(np.maximum(a, b), 0)
    else:
        corners = [0, w[0] * plo, w[0] * phi, w[1] * plo, w[1] * phi]
        lo = np.full(W.shape, min(corners), dtype=object)
        hi = np.full(W.shape, max(corners), dtype=object)
    lo = np.where(M, lo, 0).astype(object).sum(axis=1)
    hi = np.where(M, hi, 0).astype(object).sum(axis=1)
    return lo, hi


def injection_sums(net, pop: str, port: int):
    """Per neuron, the least and greatest the file's injections (with 0) add to ``port``
    in one step; None without injections."""
    size = net.populations[pop].size
    by_step: dict[int, np.ndarray] = {}
    for i in net.injects:
        if i.pop != pop or i.port != port:
            continue
        v = by_step.setdefault(i.step, np.zeros(size, dtype=object))
        for n in (range(size) if i.neurons is None else i.neurons):
            v[n] += i.value
    if not by_step:
        return None
    vals = np.stack(list(by_step.values()))
    return np.minimum(0, np.min(vals, axis=0)), np.maximum(0, np.max(vals, axis=0))


def accumulator(iv: Interval, profile) -> Interval:
    """What the accumulator holds for an exact sum in ``iv``."""
    plo, phi = profile.payload_range
    if plo <= iv[0] and iv[1] <= phi:
        return iv
    if profile.accumulator == "saturate":
        return min(max(iv[0], plo), phi), max(min(iv[1], phi), plo)
    return plo, phi


class Flow:
    """The network's fixpoint: per population its entry ranges and :class:`Facts`."""

    def __init__(self, net):
        self.net = net
        self.profile = net.profile
        self._units: dict[int, Unit] = {}
        self.facts: dict[str, Facts] = {}
        self.rounds = 0
        self._solve()

    # ---------------------------------------------------------------- per population
    def unit(self, prog) -> Unit:
        if id(prog) not in self._units:
            self._units[id(prog)] = from_object(prog.obj, self.profile, prog.path)
        return self._units[id(prog)]

    def fed(self, pop: str, port: int) -> bool:
        return any(c.post == pop and c.post_port == port for c in self.net.connections) \
            or any(i.pop == pop and i.port == port for i in self.net.injects)

    def initial(self, pop) -> dict[int, Interval]:
        """The hull of each state register's and parameter's initial values."""
        prof, out = self.profile, {}
        for r in pop.program.obj.registers:
            if r.kind not in ("state", "param"):
                continue
            init = pop.init.get(r.index)
            if init is None:
                v = pop.program.init.get(r.index, 0)
                iv = (v, v)
            elif init.kind == "scalar":
                iv = (init.value, init.value)
            elif init.kind == "list":
                iv = (min(init.value), max(init.value))
            else:                                   # an expression: any declared value
                iv = declared(r, prof)
            out[r.index] = meet(iv, declared(r, prof))
        return out

    def analyse(self, pop, regs: dict[int, Interval], ins: dict[int, Interval]) -> Facts:
        base = self.unit(pop.program)
        unit = replace(
            base, cache={},
            registers=[replace(r, lo=regs[r.index][0], hi=regs[r.index][1])
                       if r.index in regs else r for r in base.registers],
            inputs=[replace(q, lo=ins[q.index][0], hi=ins[q.index][1])
                    if q.index in ins else q for q in base.inputs])
        f = facts_of_unit(unit, self.profile)
        f.entry, f.inputs = dict(regs), dict(ins)
        return f

    # ---------------------------------------------------------------- the drive
    def payload(self, pop: str, port: int):
        prog = self.net.populations[pop].program
        return payload(self.facts[pop], prog, port, self.profile)

    def drive(self, pop: str, port: int):
        """Per neuron of ``pop``, the least and greatest exact sum into input ``port``
        in one step; per incoming connection (it, its payload, whether the output
        port's declared range narrowed that, its per-neuron sums); the injections' sums."""
        net, prof = self.net, self.profile
        size = net.populations[pop].size
        lo = np.zeros(size, dtype=object)
        hi = np.zeros(size, dtype=object)
        parts = []
        for c in net.connections:
            if c.post != pop or c.post_port != port:
                continue
            pr = self.payload(c.pre, c.pre_port) if c.pre in self.facts else None
            if pr is None:
                continue
            p, narrowed = pr
            wr = prof.weight_range if c.plastic else None
            clo, chi = synapse_sums(c.weights.astype(object), c.mask, p, wr)
            lo, hi = lo + clo, hi + chi
            parts.append((c, p, narrowed, clo, chi))
        inj = injection_sums(net, pop, port)
        if inj is not None:
            lo, hi = lo + inj[0], hi + inj[1]
        return lo, hi, parts, inj

    def port_value(self, pop: str, q) -> Interval:
        """What input port ``q`` holds when the program reads it."""
        top = port_top(q, self.profile)
        if not self.fed(pop, q.index):
            return top
        lo, hi, _, _ = self.drive(pop, q.index)
        total = (int(min(lo, default=0)), int(max(hi, default=0)))
        return meet(accumulator(total, self.profile), top)

    # ---------------------------------------------------------------- the fixpoint
    def settle(self, name: str, regs: dict[int, Interval], ins: dict[int, Interval]) -> Facts:
        """Analyse population ``name`` until its registers hold (its own loop: a counter,
        a physics state), with the input ranges ``ins``; ``regs`` grows in place."""
        pop, prof = self.net.populations[name], self.profile
        tops = {r.index: declared(r, prof) for r in pop.program.obj.registers}
        grown: dict[int, int] = {}
        while True:
            f = self.analyse(pop, regs, ins)
            changed = False
            for i, iv in f.exit.items():
                if i not in regs:
                    continue
                new = hull(regs[i], meet(iv, tops[i]))
                if new != regs[i]:
                    grown[i] = grown.get(i, 0) + 1
                    regs[i] = tops[i] if grown[i] >= WIDEN_AFTER else new
                    changed = True
            if not changed:
                return f

    def _solve(self) -> None:
        """Each round settles the populations whose entry ranges changed, then computes
        every fed port's range from the payloads; until no port grows.  A port that has
        grown ``WIDEN_AFTER`` times (a loop through connections that keeps adding) is
        widened to its declared range."""
        net, prof = self.net, self.profile
        regs = {name: self.initial(pop) for name, pop in net.populations.items()}
        ins: dict[str, dict[int, Interval]] = {}
        for name, pop in net.populations.items():
            ins[name] = {}
            for q in pop.program.obj.inputs:
                top = port_top(q, prof)
                if not self.fed(name, q.index):
                    ins[name][q.index] = top
                    continue
                inj = injection_sums(net, name, q.index)
                iv = (int(min(inj[0])), int(max(inj[1]))) if inj is not None else (0, 0)
                ins[name][q.index] = meet(accumulator(iv, prof), top)
        grown: dict[tuple[str, int], int] = {}
        dirty = set(net.populations)
        while dirty and self.rounds < MAX_ROUNDS:
            self.rounds += 1
            for name in dirty:
                self.facts[name] = self.settle(name, regs[name], ins[name])
            dirty = set()
            for name, pop in net.populations.items():
                for q in pop.program.obj.inputs:
                    if not self.fed(name, q.index):
                        continue
                    old = ins[name][q.index]
                    new = hull(old, self.port_value(name, q))
                    if new == old:
                        continue
                    grown[(name, q.index)] = grown.get((name, q.index), 0) + 1
                    ins[name][q.index] = (port_top(q, prof)
                                          if grown[(name, q.index)] >= WIDEN_AFTER else new)
                    dirty.add(name)
        if dirty:                     # the guard: fall back to the declared ranges
            self.facts = {name: self.alone(name) for name in net.populations}

    def alone(self, name: str) -> Facts:
        """The facts of population ``name``'s program taken alone: from the declared
        ranges of its registers and ports (what ``ucc lint PROG.uc`` assumes)."""
        pop, prof = self.net.populations[name], self.profile
        return self.analyse(
            pop, {r.index: declared(r, prof) for r in pop.program.obj.registers
                  if r.kind in ("state", "param")},
            {q.index: port_top(q, prof) for q in pop.program.obj.inputs})
