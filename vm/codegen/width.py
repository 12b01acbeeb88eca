"""Which values of the lanes engine fit int32 lanes (vm.codegen.lanes).

int32 lanes hold 16 agents per 512-bit vector, int64 lanes 8.  Registers, traces,
weights, tags and payloads are profile-width values, so they always fit int32; what may
not fit is an *intermediate*: a product, a wide shift, a dendritic sum, a learning
rule's sum of products.  This module proves, per instruction, per accumulator port and
per learning rule, that every intermediate fits int32; what it cannot prove runs on
int64 lanes (``VW``) exactly as the int64 engine does.

The proofs assume that the State's values lie in their ranges (registers in the state
range, payloads within their port's bound, weights within the bounds seen here);
the generated code checks that (``ranges_call`` once per call, ``ranges_block`` before
each block's gather), and the engine runs what fails it on int64 lanes (vm.engines.lanes).
"""
from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np

from ucc.isa.kernels import Magnitude

from .cgen import CodegenError

INT32_MAX = (1 << 31) - 1
PENDING_BOUND = 1 << 29     # host injections (Simulation.inject) int32 lanes accept


class Width:
    """Lane width: ``bits`` 32 (16 agents per 512-bit vector) or 64 (8 agents)."""

    def __init__(self, bits: int):
        if bits not in (32, 64):
            raise CodegenError(f"lanes of {bits} bits are not supported")
        self.bits = bits
        self.LB = 512 // bits
        self.es = bits // 8                # bytes per narrow lane value
        self.wide = 8 // self.es           # narrow units per int64 lane value
        self.ctype = f"int{bits}_t"


def fits32(prof) -> bool:
    """Whether the profile's widths allow int32 lanes at all."""
    return max(prof.state_bits, prof.payload_bits, prof.weight_bits, prof.tag_bits,
               prof.trace_bits) <= 28 and prof.payload_bits <= prof.state_bits


def native32(op, prof) -> bool:
    """Whether an ALU instruction computes exactly on int32 lanes: every intermediate
    of its semantics function (bounded by the interval kernel, :class:`ucc.isa.kernels.
    Magnitude`, with register operands in the state range), plus the offset its bound
    policy adds, fits int32."""
    peak = Magnitude(prof.state_bits, prof.imm_bits).max_intermediate(
        op.ins, prof.state_range, int(op.imm))
    return peak is not None and peak + (1 << (prof.state_bits - 1)) <= INT32_MAX


def rule_fits32(lr, prof) -> bool:
    """Whether a connection's rules compute exactly on int32 lanes: every sum of
    products (scaled by 2^D), plus rounding and the target's own value, fits int32."""
    ranges = {"t": prof.tag_range, "w": prof.weight_range,
              "d": (0, (1 << prof.delay_bits) - 1)}
    for rule in lr.rules:
        lo, hi = ranges[rule.target]
        if rule.worst_total(prof) + (1 << rule.denominator_bits) + max(-lo, hi) > INT32_MAX:
            return False
    return True


def payload_bounds(prog, prof) -> list[int]:
    """Per output port, the largest payload magnitude the program can send: the lint's
    interval analysis (ucc.analysis.intervals) of the register at each ``send``, with every
    declared range widened to what the VM actually enforces (registers: the state
    range, inputs: the payload range), clipped to the payload range."""
    from ucc.analysis.intervals import analyze
    from ucc.analysis.unit import from_object
    unit = from_object(prog.obj, prof)
    slo, shi = prof.state_range
    plo, phi = prof.payload_range
    unit.registers = [dataclasses.replace(r, lo=slo, hi=shi) for r in unit.registers]
    unit.inputs = [dataclasses.replace(q, lo=plo, hi=phi) for q in unit.inputs]
    res = analyze(unit)
    n_out = max([int(op.port) + 1 for op in prog.ops if op.klass == "send"] or [0])
    bound = [0] * n_out
    for op in unit.ops:
        if op.ins.klass != "send":
            continue
        s = res.before[op.addr]
        if s is None:                      # unreachable
            continue
        lo, hi = s.regs.get(op.get("ra"), (slo, shi))
        lo, hi = min(max(lo, plo), phi), min(max(hi, plo), phi)
        q = op.get("pout")
        bound[q] = max(bound[q], abs(lo), abs(hi))
    return bound


class AccPlan(NamedTuple):
    """accumulator_plan's answer, keyed by (population index, input port) or (population
    index, output port) for ``pay``, connection index for ``wrange``."""
    wide: dict      # the port's sum needs int64 lanes
    pay: dict       # the payload bound of an output port
    wrange: dict    # [lo, hi] of its weight matrix: ranges_call checks it (host writes)
    sums: dict      # [lo, hi] of a port's sum without host injections


def _term(w: tuple, p: tuple) -> tuple:
    """[lo, hi] of one synapse's term: weight in w times payload in p, or 0 (no spike)."""
    prods = [a * b for a in w for b in p]
    return min(0, *prods), max(0, *prods)


def accumulator_plan(net, pops, conns, prof) -> AccPlan:
    """Which accumulator ports need int64 lanes, the payload bound of every (population,
    output port), the weight bounds of every non-plastic connection and the interval of
    every port's sum.

    A port's dendritic sum is bounded by, over its connections, the largest
    sum_i |w_ji| * payload bound of the sender, plus the network file's injections
    into it; int32 lanes also accept host injections (PENDING_BOUND) into any port.
    The signed interval (``sums``) is the same sum over terms w * p, w in the weights'
    range (the weight range of the profile for a plastic connection) and p in the
    sender's payloads: the send clips them to the payload range, so they lie in it and
    within the payload bound."""
    pindex = {ps.pop.name: k for k, ps in enumerate(pops)}
    plo, phi = prof.payload_range
    pay = {}
    for k, ps in enumerate(pops):
        for q, b in enumerate(payload_bounds(ps.prog, prof)):
            pay[(k, q)] = b
    wlo, whi = prof.weight_range
    wrange = {}
    total: dict = {}
    sums: dict = {}
    for c, cs in enumerate(conns):
        cn = cs.conn
        k1, k2 = pindex[cn.pre], pindex[cn.post]
        if cn.plastic:
            w = max(-wlo, whi)
            wr = (wlo, whi)
        else:
            # the bound ranges_call checks is per weight (the host may write weights), so
            # a row's sum is bounded by the synapses' count times their weights' bound
            dense = cn.mask.all()
            used = np.asarray(cs.W) if dense else np.asarray(cs.W)[cn.mask]   # no copy
            if not dense:
                used = np.append(used, 0)
            lo_w, hi_w = (int(used.min()), int(used.max())) if used.size else (0, 0)
            w = max(-lo_w, hi_w, 0) if cn.mask.any() else 0       # |w| bound
            wrange[c] = wr = (lo_w, hi_w)
        n = int(cn.mask.sum(axis=1).max()) if cn.mask.size else 0
        key = (k2, int(cn.post_port))
        b = pay.get((k1, int(cn.pre_port)), 0)
        total[key] = total.get(key, 0) + w * n * b
        lo, hi = _term(wr, (max(plo, -b), min(phi, b)))
        slo, shi = sums.get(key, (0, 0))
        sums[key] = (slo + lo * n, shi + hi * n)
    for inj in net.injects:
        key = (pindex[inj.pop], int(inj.port))
        total[key] = total.get(key, 0) + abs(int(inj.value))
        slo, shi = sums.get(key, (0, 0))
        sums[key] = (slo + min(0, int(inj.value)), shi + max(0, int(inj.value)))
    wide = {key: t + PENDING_BOUND > INT32_MAX for key, t in total.items()}
    return AccPlan(wide, pay, wrange, sums)


def never_clips(sums: dict, key, prof) -> bool:
    """Whether port ``key``'s sum (without host injections) always lies in the payload
    range, so its bound clips nothing: the step code then bounds it only at a call's
    first step when host injections arrive (docs/engines.md)."""
    lo, hi = sums.get(key, (0, 0))
    plo, phi = prof.payload_range
    return plo <= lo and hi <= phi


def _rows_equal(W, row_mask) -> bool:
    """Whether every row of W holds row 0's weights where ``row_mask`` has synapses,
    one row at a time (no temporary of W's size)."""
    first = W[0][row_mask]
    return all(np.array_equal(W[r][row_mask], first) for r in range(1, W.shape[0]))


def uniform_ports(net, pops, conns, wide: dict) -> set:
    """Accumulator ports whose sum is the same for every neuron of the population: every
    connection into the port is non-plastic with identical rows (each post neuron sees
    the same senders with the same weights: a broadcast, like the gates and the state
    fanned out to the input layer), and no network-file injection reaches only some of
    its neurons.  Such a port is held once per population (int32 lanes, narrow ports
    only).  ranges_call and ranges_block check that the rows are still identical and
    host injections uniform, else the call runs on int64 lanes, which hold every
    neuron's sum."""
    from .cgen import injection_neurons
    pindex = {ps.pop.name: k for k, ps in enumerate(pops)}
    ok: dict = {}
    for cs in conns:
        cn = cs.conn
        key = (pindex[cn.post], int(cn.post_port))
        rows = cn.mask.shape[0]
        same = (not cn.plastic and rows > 1
                and bool((cn.mask == cn.mask[0]).all())
                and _rows_equal(cs.W, cn.mask[0]))
        ok[key] = ok.get(key, True) and same
    for inj in net.injects:
        k = pindex[inj.pop]
        key = (k, int(inj.port))
        N = int(pops[k].pop.size)
        if len(injection_neurons(inj, N, pops[k].acc.shape[0])) != N:
            ok[key] = False
    return {key for key, v in ok.items() if v and not wide.get(key, False)}
