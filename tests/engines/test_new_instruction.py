"""An instruction added to the ISA table runs on every engine with no other edit.

Three made-up instructions (an ALU op on two registers, one with an immediate, a
branch) are added with ``ucc.isa.table.extended``: their table entries and semantics
functions are all there is of them.  A program using them runs on every engine of the
registry, bit-exactly with the reference, and the values it sends are checked against
the semantics function evaluated here on plain ints (the Scalar kernel).
"""
from __future__ import annotations

import numpy as np
import pytest

from ucc.isa.kernels import Scalar
from ucc.isa.table import ALU, BRANCH, Instr, extended
from vm import Simulation
from vm.engines.compiled import CompilerUnavailable

from tests.support.vmbuild import P, add_pop, network, obj


def _spread(m, a, b, i):
    return m.max(a - b, (a ^ b) >> 2) * 3


def _scale(m, a, b, i):
    return a * i - (a >> 3)


def _above(m, a, b, i):
    return a > b


NEW = (Instr("spread", 0x0E, ("rd", "ra", "rb"), ALU, 2, "sat", "made up", _spread),
       Instr("scale", 0x0F, ("rd", "ra", "simm"), ALU, 1, "wrap", "made up", _scale),
       Instr("bgt", 0x19, ("ra", "rb", "target"), BRANCH, 1, "exact", "made up", _above))
SCALE = 300


def _net():
    # out0 = spread(x, y); out1 = scale(x, SCALE); out2 = 1 if x > y else 0
    prog = obj("novel", [
        ("rdin", 0, 0), ("rdin", 1, 1),
        ("spread", 2, 0, 1), ("send", 0, 2),
        ("scale", 3, 0, SCALE), ("send", 1, 3),
        ("ldi", 4, 0), ("bgt", 1, 0, "no"), ("ldi", 4, 1), "no:", ("send", 2, 4),
        ("end",)],
        regs=[("x", "temp", 0), ("y", "temp", 0), "s", "c", ("g", "temp", 0)],
        inputs=["x", "y"], outputs=["s", "c", "g"])
    net = network()
    add_pop(net, "X", prog, 3)
    return net


def _expected(x, y):
    """The registers s and c after one run with inputs x and y."""
    m = Scalar.for_profile(P)
    return [m.bound(_spread(m, x, y, 0), "sat")[0], m.bound(_scale(m, x, 0, SCALE), "wrap")[0]]


def test_a_made_up_instruction_runs_on_every_engine(engine):
    rng = np.random.default_rng(3)
    lo, hi = P.payload_range
    agents = 19
    with extended(*NEW):
        net = _net()
        sims = {}
        for e in ("reference", engine):
            try:
                sims[e] = Simulation(net, agents=agents, seed=2, engine=e)
            except CompilerUnavailable as err:       # pragma: no cover
                pytest.skip(f"{e}: {err}")
        for step in range(6):
            xs = rng.integers(lo, hi + 1, size=(agents, 3))
            ys = rng.integers(lo, hi + 1, size=(agents, 3))
            xs[0, 0], ys[0, 0] = hi, lo                  # saturates
            for sim in sims.values():
                sim.inject("X", "x", xs)
                sim.inject("X", "y", ys)
                sim.run(1)                               # read by this step
            ref = sims["reference"].snapshot()
            got = sims[engine].snapshot()
            assert ref.keys() == got.keys()
            for k in ref:
                np.testing.assert_array_equal(got[k], ref[k], err_msg=f"{k} at {step}")
            out = sims[engine].get("X", "s"), sims[engine].get("X", "c")
            for a in range(agents):
                for n in range(3):
                    want = _expected(int(xs[a, n]), int(ys[a, n]))
                    assert [int(out[0][a, n]), int(out[1][a, n])] == want, (a, n)


def test_the_table_is_restored():
    from ucc.isa.table import BY_NAME, BY_OPCODE
    with extended(*NEW):
        assert "spread" in BY_NAME
    assert "spread" not in BY_NAME and 0x0E not in BY_OPCODE
    with pytest.raises(ValueError):
        with extended(Instr("add2", 0x01, ("rd", "ra", "rb"), ALU, 1, "wrap", "", _spread)):
            pass


def test_the_generated_source_cache_key_holds_the_semantics():
    """Same words, another meaning of the opcode: the lanes source cache must miss."""
    from vm.codegen.lanes import codegen_inputs
    from vm.state import State

    def key(sem):
        with extended(Instr("spread", 0x0E, ("rd", "ra", "rb"), ALU, 2, "sat", "", sem),
                      *NEW[1:]):
            net = _net()
            st = State(net, 1, 1)
            return codegen_inputs(net, list(st.pops.values()), list(st.conns), 32)
    assert key(_spread) == key(_spread)
    assert key(_spread) != key(lambda m, a, b, i: a - b)
