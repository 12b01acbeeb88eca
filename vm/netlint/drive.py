"""W1602, W1603: the drive into an input port can leave the port's declared range
(W1602; only for a range narrower than the payload range) or the accumulator (W1603:
the payload range, where the sum saturates or wraps).

The bound is per post neuron and exact for the given weights: the sum over its synapses
of 0 (the pre neuron sends nothing) or w x payload, each payload anywhere in its range
(the interval analysis of the pre population's ``send`` on that port, with the ranges
the network gives that population: flow.py; clipped to the payload range and to the
output port's declared range), plus the injections of the network file at one step.  A
plastic connection's weights may become anything in the weight range, so it counts with
that range.  The notes give each connection's max |w|, payload range and fan-in (the
most synapses into one post neuron).
"""
from __future__ import annotations

import numpy as np

from ucc.codes import emitted_by

from .context import Context, in_name, interval_text, out_name

CODES = emitted_by(__name__)        # W1602, W1603: summaries in ucc/codes.py


def check(ctx: Context):
    net, prof, flow = ctx.net, ctx.profile, ctx.flow
    alo, ahi = prof.payload_range
    for name, pop in net.populations.items():
        prog = pop.program
        for port in sorted(prog.obj.inputs, key=lambda p: p.index):
            conns = ctx.incoming(name, port.index)
            injs = [k for k, i in enumerate(net.injects)
                    if i.pop == name and i.port == port.index]
            if not conns and not injs:
                continue
            lo, hi, parts, inj = flow.drive(name, port.index)
            notes = []
            for c, p, narrowed, clo, chi in parts:
                wr = prof.weight_range if c.plastic else None
                M = c.mask
                fan_in = int(M.sum(axis=1).max()) if M.size else 0
                wmax = max(abs(wr[0]), abs(wr[1])) if wr else \
                    int(np.abs(c.weights[M]).max()) if M.any() else 0
                pre = net.populations[c.pre].program
                how = (f"the declared range of output port '{out_name(pre, c.pre_port)}'"
                       if narrowed else "the interval analysis of its sends")
                line = ctx.where.connection(c.index, "to")
                notes.append(
                    f"connection '{c.name}'{f' (line {line.line})' if line else ''}: "
                    f"|w| <= {wmax}{' (plastic: the weight range)' if wr else ''} x payload "
                    f"{interval_text(p)} ({how} in "
                    f"'{c.pre}.{out_name(pre, c.pre_port)}') "
                    f"x fan-in {fan_in}: {interval_text((int(min(clo, default=0)), int(max(chi, default=0))))}"
                    f" per neuron")
            if inj is not None:
                notes.append(f"injections of the network file: up to "
                             f"{interval_text((int(min(inj[0])), int(max(inj[1]))))} in one step")
            total = (int(min(lo, default=0)), int(max(hi, default=0)))
            span = (ctx.where.connection(conns[0].index, "to") if conns
                    else ctx.where.inject(injs[0]))
            pname = f"'{name}.{in_name(prog, port.index)}'"
            narrow = port.lo > alo or port.hi < ahi
            # 0 (nothing arrived) never breaks a port's range (vm.semantics.outside_port_range)
            plo, phi = min(port.lo, 0), max(port.hi, 0)
            if narrow and (total[0] < plo or total[1] > phi):
                yield ctx.warning(
                    "W1602", f"input port {pname} may receive {interval_text(total)} in one "
                             f"step, outside its declared range {port.lo}..{port.hi}",
                    span, *notes,
                    "ucc run --strict stops there (E1503); lint's interval analysis of "
                    f"'{prog.name}' assumes the declared range")
            if total[0] < alo or total[1] > ahi:
                yield ctx.warning(
                    "W1603", f"input port {pname} may receive {interval_text(total)} in one "
                             f"step, beyond the accumulator's {alo}..{ahi} (it "
                             f"{'saturates' if prof.accumulator == 'saturate' else 'wraps'})",
                    span, *notes)
