"""int32 lanes (ucc.backend.lanes_width): the proofs that intermediates fit, the payload
and accumulator analysis, and the int64 fallback when the State holds a value int32
lanes cannot (host writes).  The random-program tests of test_lanes.py run on int32
lanes, with wide accumulators (random payloads into a fan-in of three)."""
from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "vm"))

from ucc.backend import lanes_width as LW  # noqa: E402
from ucc.isa.encoding import operand_range  # noqa: E402
from ucc.isa.kernels import Scalar  # noqa: E402
from ucc.isa.table import ALU, INSTRUCTIONS  # noqa: E402
from vm import Simulation, load_network  # noqa: E402
from vm.state import State  # noqa: E402

import test_vm_diff as D  # noqa: E402
import vmbuild  # noqa: E402
from vmbuild import P, add_pop, connect, network, obj  # noqa: E402

if not vmbuild.lanes_available():            # pragma: no cover
    pytest.skip("no C++ compiler for the lanes engine", allow_module_level=True)

LO, HI = P.state_range
A = 1 << (P.state_bits - 1)
CORNERS = [LO, LO + 1, -1, 0, 1, HI - 1, HI]
ALWAYS_WIDE = {"sll", "srar"}


def _imms(ins):
    kind = ins.imm_kind
    if kind is None:
        return [0]
    lo, hi = operand_range(kind, P)
    return sorted({lo, lo + 1, -1 if lo < 0 else 0, 0, 1, hi // 2, hi - 1, hi} & set(range(lo, hi + 1)))


@pytest.mark.parametrize("ins", [i for i in INSTRUCTIONS if i.klass == ALU],
                         ids=lambda i: i.mnemonic)
def test_magnitude_bounds_the_exact_result(ins):
    """_magnitude covers every ALU instruction (or it is always widened), and the exact
    result of the ISA table's semantics never exceeds it at the operand corners."""
    m = Scalar.for_profile(P)
    for i in _imms(ins):
        op = SimpleNamespace(ins=ins, imm=i)
        bound = LW._magnitude(op, A, P)
        if bound is None:
            assert ins.mnemonic in ALWAYS_WIDE
            continue
        for a in CORNERS:
            for b in CORNERS:
                assert abs(ins.sem(m, a, b, i)) <= bound, (ins.mnemonic, a, b, i)


def test_which_instructions_run_natively():
    def native(mn, imm=0):
        ins = next(i for i in INSTRUCTIONS if i.mnemonic == mn)
        return LW.native32(SimpleNamespace(ins=ins, imm=imm), P)
    assert native("add") and native("addi", 1000) and native("slt") and native("srai", 3)
    assert native("slli", 6) and not native("slli", 8)      # 2^23 << 8 needs 32 bits
    assert not native("mul") and not native("mulshr", 12) and not native("sll")


def test_payload_bounds_of_the_input_layer():
    net = load_network(str(ROOT / "programs" / "qlearn.yaml"))
    st = State(net, 1, 1)
    assert LW.payload_bounds(st.pops["Ip"].prog, P) == [1]          # send(s, 1)
    assert LW.payload_bounds(st.pops["St"].prog, P) == [A]          # a relay: anything


def test_qlearn_accumulates_on_int32_lanes():
    net = load_network(str(ROOT / "programs" / "qlearn.yaml"))
    st = State(net, 1, 1)
    wide, pay, wmax = LW.accumulator_plan(net, list(st.pops.values()), list(st.conns), P)
    assert len(wide) > 10 and not any(wide.values())
    plastic = [c for c, cs in enumerate(st.conns) if cs.conn.plastic]
    assert plastic and not set(plastic) & set(wmax) and max(wmax.values()) == 8


def _fan_in_net():
    """Two relays sending anything into one port, weight 127: the sum needs int64."""
    net = network()
    src = obj("src", [("rdin", 0, 0), ("send", 0, 0), ("end",)], regs=["v"],
              inputs=["a"], outputs=["p"])
    dst = obj("dst", [("rdin", 0, 0), ("send", 0, 0), ("end",)], regs=["v"],
              inputs=["a"], outputs=["p"])
    add_pop(net, "S", src, 2)
    add_pop(net, "T", dst, 1)
    connect(net, "S", "p", "T", "a", np.full((1, 2), 127))
    return net


def test_a_sum_that_needs_int64_is_wide_and_exact():
    net = _fan_in_net()
    st = State(net, 1, 1)
    wide, _, _ = LW.accumulator_plan(net, list(st.pops.values()), list(st.conns), P)
    assert wide[(1, 0)]
    agents = 17
    v = np.array([[HI, HI] if a % 2 else [LO, HI] for a in range(agents)], dtype=np.int64)
    sims = [Simulation(net, agents=agents, seed=1, engine=e) for e in ("reference", "lanes")]
    for sim in sims:
        sim.inject("S", "a", v)
        sim.run(3)
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))
    assert sims[1].engine.bits == 32 and 64 not in sims[1].engine.libs


@pytest.mark.parametrize("where", ["register", "weight", "pending"])
def test_a_value_int32_lanes_cannot_hold_runs_on_int64_lanes(where):
    """Host writes can put values outside the ranges int32 lanes assume; such a call
    runs on the int64 library, so the results stay the reference's."""
    net = load_network(str(ROOT / "programs" / "qlearn.yaml"))
    agents = 17
    sims = [Simulation(net, agents=agents, seed=3, engine=e) for e in ("reference", "lanes")]
    for sim in sims:
        sim.run(20)
        if where == "register":
            r = sim.state.pops["Cp"].prog.reg_index["theta"]
            sim.state.pops["Cp"].regs[r, 5, 0] = 1 << 26       # outside the state range
        elif where == "weight":
            c = next(c for c in sim.state.conns if not c.conn.plastic and c.W.size)
            c.W[...] = np.where(c.W != 0, 1 << 33, 0)
        else:
            sim.inject("Ip", "theta", np.full((agents, 72), 1 << 35, dtype=np.int64))
        sim.run(30)
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))
    assert 64 in sims[1].engine.libs


def test_int64_lanes_on_request(monkeypatch):
    monkeypatch.setenv("UCC_LANES", "64")
    net = load_network(str(ROOT / "programs" / "qlearn.yaml"))
    a = Simulation(net, agents=9, seed=2, engine="lanes")
    assert a.engine.bits == 64
    b = Simulation(net, agents=9, seed=2, engine="compiled")
    a.run(90)
    b.run(90)
    D.assert_same(([a.snapshot()], None), ([b.snapshot()], None))
