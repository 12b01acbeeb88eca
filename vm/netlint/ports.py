"""W1605-W1607: parts of a network nothing connects.

* W1605: an input port the program reads that no connection reaches and no injection
  of the network file feeds (it is always 0 -- unless host code injects into it:
  silence the warning there with ``# lint: allow W1605``);
* W1606: an output port the program sends on that no connection leaves, no probe
  records and no learning rule takes as its post-synaptic spikes (``bap``);
* W1607: a population nothing reads: no connection leaves it, no probe records it, it
  is not the gating population and not the post population of a plastic connection
  (whose traces drive the learning).
"""
from __future__ import annotations

from ucc.codes import emitted_by
from ucc.isa.table import READ

from .context import Context, out_name

CODES = emitted_by(__name__)        # W1605, W1606, W1607: summaries in ucc/codes.py


def check(ctx: Context):
    net = ctx.net
    probed = {p.pop for p in net.probes}
    probed_out = {(p.pop, p.index) for p in net.probes if p.kind == "out"}
    gating = net.gating.population if net.gating else None
    for name, pop in net.populations.items():
        prog = pop.program
        span = ctx.where.population(name, "program")
        reads = {op.port for op in prog.ops if op.klass == READ}
        for port, q in sorted(prog.inputs.items(), key=lambda x: x[1]):
            if q in reads and not ctx.incoming(name, q) and not ctx.injected(name, q):
                yield ctx.warning(
                    "W1605", f"input port '{name}.{port}' is read by program "
                             f"'{prog.name}' but no connection reaches it and no "
                             f"injection feeds it: it is always 0", span,
                    "if host code feeds it (Simulation.inject), say so with a comment "
                    "'# lint: allow W1605' on this line")
        leaving = {c.pre_port for c in net.connections if c.pre == name}
        bap = {getattr(c.learning, "post_port", None) for c in net.connections
               if c.plastic and c.post == name}
        for q in sorted(ctx.facts(name).sends):
            if q in leaving or (name, q) in probed_out or q in bap:
                continue
            yield ctx.warning(
                "W1606", f"output port '{name}.{out_name(prog, q)}' is sent on but no "
                         f"connection leaves it and no probe records it", span)
        read = (leaving or name in probed or name == gating
                or any(c.plastic and c.post == name for c in net.connections))
        if not read:
            yield ctx.warning(
                "W1607", f"population '{name}' is never read: no connection leaves it, "
                         f"no probe records it, and it is not the gating population",
                ctx.where.population(name),
                "add a probe or a connection from one of its output ports, or remove it")



