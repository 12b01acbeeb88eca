"""Random networks for differential tests (every engine against the reference, bit for
bit): programs drawn from the ISA table, initial registers, per-step injections and
random learning rules (hypothesis strategies), a one-population network of them
(:func:`build`), and the comparison of two runs (:func:`assert_same`)."""
from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from tests.support.vmbuild import P, add_pop, connect, network, obj
from ucc.isa.encoding import operand_range
from ucc.isa.table import INSTRUCTIONS
from vm.rule import parse_rule
from vm.spec import Learning

NREGS = 6
LO, HI = P.state_range
EDGE = [LO, LO + 1, -1, 0, 1, HI - 1, HI, 1 << 12, -(1 << 12), 255]
values = st.one_of(st.sampled_from(EDGE), st.integers(LO, HI))
small = st.one_of(st.sampled_from([0, 0, 1, -1, 2]), values)
SIZE = 3


@st.composite
def instr(draw, addr, length):
    ins = draw(st.sampled_from(INSTRUCTIONS))
    args = []
    for kind in ins.operands:
        if kind in ("rd", "ra", "rb"):
            args.append(draw(st.integers(0, NREGS - 1)))
        elif kind == "pin":
            args.append(draw(st.integers(0, 1)))
        elif kind == "pout":
            args.append(draw(st.integers(0, 1)))
        elif kind == "tr":
            args.append(draw(st.integers(1, P.traces)))
        elif kind == "target":
            args.append(draw(st.integers(addr + 1, length)))
        else:
            lo, hi = operand_range(kind, P)
            args.append(draw(st.one_of(st.sampled_from([lo, hi, 0, 1]), st.integers(lo, hi))))
    return (ins.mnemonic, *args)


@st.composite
def programs(draw):
    n = draw(st.integers(1, 24))
    return [draw(instr(a, n)) for a in range(n)]


TERMS = ["x0", "t", "w", "y1", "y2", "u0", "u1", "x0*t", "x0*y1", "u0*y1", "u0*t", "t*y2",
         "x0*w", "y1*y2"]
COEFS = ["", "2*", "2^-1*", "2^-2*", "3*", "2^-3*", "5*2^-2*"]


@st.composite
def rules(draw, target):
    terms = draw(st.lists(st.tuples(st.sampled_from(["+", "-"]), st.sampled_from(COEFS),
                                    st.sampled_from(TERMS)), min_size=1, max_size=4))
    body = " ".join(f"{s} {c}{t}" for s, c, t in terms)
    return f"d{target} = {body}"


def build(prog, regs, size, learn):
    net = network()
    o = obj("rand", prog, regs=[(f"r{k}x", "state", 0) for k in range(NREGS)],
            inputs=["a", "b"], outputs=["p", "q"])
    init = {f"r{k}x": regs[k] for k in range(NREGS - 1)}
    init[f"r{NREGS - 1}x"] = "(seed + i) % 3 - 1"          # differs per agent and neuron
    add_pop(net, "X", o, size, init=init)
    w = (np.arange(size * size).reshape(size, size) * 37 % 255) - 127
    connect(net, "X", "p", "X", "a", w)
    if learn is not None:
        dt, dw, rounding = learn
        rl = [parse_rule(dt, P), parse_rule(dw, P)]
        connect(net, "X", "q", "X", "b", np.full((size, size), 3),
                learning=Learning(rl, rounding, 5), name="plastic")
    return net


def assert_same(a, b):
    """Two runs (snapshots after every step, fault key) are the same, bit for bit."""
    (sa, fa), (sb, fb) = a, b
    assert fa == fb
    assert len(sa) == len(sb)
    for step, (x, y) in enumerate(zip(sa, sb)):
        for k in x:
            np.testing.assert_array_equal(x[k], y[k], err_msg=f"step {step}: {k}")


# the random networks' other inputs, shared by every engine's differential tests:
# initial registers, per-step injections, and no learning or a random (t, w) rule pair
REGS = st.lists(st.lists(small, min_size=SIZE, max_size=SIZE), min_size=NREGS,
                max_size=NREGS)
INJECTIONS = st.lists(st.lists(st.tuples(st.sampled_from(["a", "b"]), values), max_size=2),
                      min_size=4, max_size=4)
LEARN = st.one_of(st.none(), st.tuples(rules("t"), rules("w"),
                                       st.sampled_from(["nearest", "stochastic"])))

# r1 <- input a; a neuron with a non-zero input spikes on q (x0 of the plastic
# connection) and sets its trace y1 to the input; the last register differs per agent
TRACE_PROG = [("rdin", 1, 0), ("add", 1, 1, 5), ("bz", 1, 5), ("send", 1, 1),
              ("trace", 1, 1), ("end",)]


def final_states(net, engines, agents, chunks, value):
    """Each engine: inject once, then run the chunks (each one call: the skip memos of
    the C engines live through a call), snapshots after every chunk."""
    from vm import Simulation, VMFault
    out = []
    for engine in engines:
        sim = Simulation(net, agents=agents, seed=3, engine=engine)
        sim.inject("X", "a", value)
        snaps, fault = [], None
        try:
            for n in chunks:
                sim.run(n)
                snaps.append(sim.snapshot())
        except VMFault as f:          # the state after a fault is unspecified: key only
            fault, snaps = f.key(), snaps[:0]
        out.append((snaps, fault))
    return out
