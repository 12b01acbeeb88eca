"""W1608: a probe of a value that never changes during a run (host writes aside):

* a register no reachable instruction of the program writes (it keeps its initial value);
* an output port no reachable instruction sends on (always 0);
* an input port no connection reaches and no injection of the network file feeds
  (always 0).

Other probes (of connections: weights, tags, traces) are not checked."""
from __future__ import annotations

from ucc.codes import emitted_by

from .context import Context, in_name, out_name

CODES = emitted_by(__name__)        # W1608: summaries in ucc/codes.py


def check(ctx: Context):
    net = ctx.net
    for p in net.probes:
        pop = net.populations.get(p.pop)
        if pop is None:
            continue
        prog, facts = pop.program, ctx.facts(p.pop)
        why = None
        if p.kind == "reg" and p.index not in facts.written:
            why = (f"no instruction of program '{prog.name}' writes register "
                   f"'{prog.reg_names().get(p.index, f'r{p.index}')}': it keeps its initial "
                   f"value")
        elif p.kind == "out" and p.index not in facts.sends:
            why = (f"program '{prog.name}' never sends on output port "
                   f"'{out_name(prog, p.index)}': it is always 0")
        elif p.kind == "in" and not ctx.incoming(p.pop, p.index) \
                and not ctx.injected(p.pop, p.index):
            why = (f"no connection reaches input port '{in_name(prog, p.index)}' and no "
                   f"injection feeds it: it is always 0")
        if why is not None:
            yield ctx.warning("W1608", f"probe '{p.key}' records a value that never "
                                       f"changes: {why}", ctx.where.probe(p.key))
