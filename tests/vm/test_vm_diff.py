"""Differential tests: the reference interpreter and the batched engine agree bit for bit
on random programs generated from the ISA table (and random rules and inputs)."""
from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from ucc.isa.encoding import operand_range
from ucc.isa.table import INSTRUCTIONS
from vm.rule import parse_rule
from vm.spec import Learning
from vmbuild import P, add_pop, connect, network, obj, run_engines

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


def run_both(net, steps, injections, strict=False, agents=2):
    return run_engines(net, steps, injections, strict=strict, agents=agents)


def assert_same(a, b):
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


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(prog=programs(), regs=REGS, inj=INJECTIONS, learn=LEARN, strict=st.booleans())
# found by hypothesis: the batched engine skipped a stochastic rule whose inputs had
# not changed, but its random bits change every step
@example(prog=[("add", 0, 0, 0)], regs=[[0, 0, 0]] * 6, inj=[[], [], [], []],
         learn=("dt = + x0", "dw = + 2^-3*u0", "stochastic"), strict=False)
def test_random_programs_agree(prog, regs, inj, learn, strict):
    net = build(prog, regs, SIZE, learn)
    assert_same(*run_both(net, 4, inj, strict=strict))


def test_cycle_budget_fault_agrees():
    # 200 x mul (2 cycles) > 256-cycle budget
    prog = [("mul", 1, 1, 1)] * 200
    net = build(prog, [[0] * 2] * NREGS, 2, None)
    ref, bat = run_both(net, 1, [[]])
    assert ref[1] is not None and ref[1] == bat[1]
    assert ref[1][0] == "cycles"


def test_skip_idle_is_exact():
    # a gate-like program that does nothing on zero input: skipped by the batched engine
    prog = [("rdin", 1, 0), ("bz", 1, 5), ("add", 0, 0, 1), ("send", 0, 0), ("end",),
            ("end",)]
    net = build(prog, [[0] * 3] * NREGS, 3, None)
    inj = [[("a", 5)], [], [], [("a", 7)], [], []]
    ref, bat = run_both(net, 6, inj)
    assert_same(ref, bat)
