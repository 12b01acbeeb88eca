"""int32 lanes (vm.codegen.width): the proofs that intermediates fit, the payload
and accumulator analysis, and the int64 fallback when the State holds a value int32
lanes cannot (host writes).  The random-program tests of test_lanes.py run on int32
lanes, with wide accumulators (random payloads into a fan-in of three)."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from tests.support import diff as D
from tests.support import vmbuild
from tests.support.vmbuild import ROOT, P, add_pop, connect, network, obj
from ucc.isa.encoding import operand_range
from ucc.isa.kernels import Magnitude, Scalar
from ucc.isa.table import ALU, INSTRUCTIONS
from vm import Simulation, load_network
from vm.codegen import width as LW
from vm.state import State

if not vmbuild.lanes_available():            # pragma: no cover
    pytest.skip("no C++ compiler for the lanes engine", allow_module_level=True)

LO, HI = P.state_range
A = 1 << (P.state_bits - 1)
CORNERS = [LO, LO + 1, -1, 0, 1, HI - 1, HI]


def _imms(ins):
    kind = ins.imm_kind
    if kind is None:
        return [0]
    lo, hi = operand_range(kind, P)
    return sorted({lo, lo + 1, -1 if lo < 0 else 0, 0, 1, hi // 2, hi - 1, hi} & set(range(lo, hi + 1)))


@pytest.mark.parametrize("ins", [i for i in INSTRUCTIONS if i.klass == ALU],
                         ids=lambda i: i.mnemonic)
def test_magnitude_bounds_the_exact_result(ins):
    """The interval kernel bounds every ALU instruction, and the exact result of the ISA
    table's semantics never exceeds its bound at the operand corners."""
    m = Scalar.for_profile(P)
    for i in _imms(ins):
        bound = Magnitude.for_profile(P).max_intermediate(ins, P.state_range, i)
        assert bound is not None, (ins.mnemonic, i)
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
    wide, pay, wrange, _ = LW.accumulator_plan(net, list(st.pops.values()), list(st.conns), P)
    assert len(wide) > 10 and not any(wide.values())
    plastic = [c for c, cs in enumerate(st.conns) if cs.conn.plastic]
    wmax = max(max(-lo, hi) for lo, hi in wrange.values())      # the largest |w|
    assert plastic and not set(plastic) & set(wrange) and wmax == 8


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
    wide, _, _, _ = LW.accumulator_plan(net, list(st.pops.values()), list(st.conns), P)
    assert wide[(1, 0)]
    agents = 17
    v = np.array([[HI, HI] if a % 2 else [LO, HI] for a in range(agents)], dtype=np.int64)
    sims = [Simulation(net, agents=agents, seed=1, engine=e) for e in ("reference", "lanes")]
    for sim in sims:
        sim.inject("S", "a", v)
        sim.run(3)
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))
    assert sims[1].engine.bits == 32 and 64 not in sims[1].engine.libs


def test_host_weights_within_the_bound_keep_sums_exact():
    """Found in review: the accumulator bound took a row's weights as generated; a host
    write within the per-weight bound then made the row sum overflow int32.  The bound
    is now the per-weight bound times the row's synapses."""
    net = network()
    src = obj("src", [("send", 0, 0), ("end",)], regs=["v"], outputs=["p"])
    dst = obj("dst", [("rdin", 0, 0), ("end",)], regs=["v"], inputs=["a"])
    add_pop(net, "S", src, 3, init={"v": HI})
    add_pop(net, "T", dst, 1)
    connect(net, "S", "p", "T", "a", np.array([[127, 0, 0]]), mask=np.ones((1, 3), bool))
    sims = [Simulation(net, agents=17, seed=1, engine=e) for e in ("reference", "lanes")]
    for sim in sims:
        sim.set_weights(net.connections[0].name, np.array([[127, 127, 127]]))
        sim.run(3)
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))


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


# ------------------------------------------------------------ sums that never clip
def _relay_net(weight=1, senders=1):
    """S relays its input (any payload) into T's port a with ``weight``; T reads a."""
    net = network()
    relay = [("rdin", 0, 0), ("send", 0, 0), ("end",)]
    add_pop(net, "S", obj("s", relay, regs=["v"], inputs=["a"], outputs=["p"]), senders)
    add_pop(net, "T", obj("t", [("rdin", 0, 0), ("end",)], regs=["x"], inputs=["a"]), 1)
    connect(net, "S", "p", "T", "a", np.full((1, senders), weight))
    return net


def _plan(net):
    st = State(net, 1, 1)
    return LW.accumulator_plan(net, list(st.pops.values()), list(st.conns), P)


def test_signed_sums_of_ports():
    plo, phi = P.payload_range
    plan = _plan(_relay_net())
    assert plan.sums[(1, 0)] == (plo, phi) and LW.never_clips(plan.sums, (1, 0), P)
    assert plan.wrange[0] == (1, 1)                # what ranges_call accepts of the weights
    plan = _plan(_relay_net(weight=-1))            # -1 * -2^23 leaves the range
    assert plan.sums[(1, 0)] == (-phi, -plo) and not LW.never_clips(plan.sums, (1, 0), P)
    assert not LW.never_clips(_plan(_relay_net(senders=2)).sums, (1, 0), P)
    net = load_network(str(ROOT / "programs" / "qlearn.yaml"))
    pops = list(State(net, 1, 1).pops.values())
    sums = _plan(net).sums
    proven = {ps.pop.name for k, ps in enumerate(pops)
              if all(LW.never_clips(sums, (k, q), P) for q in range(ps.acc.shape[0]))}
    # the others sum two relayed values (Ip's theta: the cartpole's and S_t's angles;
    # Wu's v0: U + Q), or 8 x one (Tg's reward)
    assert {ps.pop.name for ps in pops} - proven == {"Ip", "St1", "As", "Tg", "Wu"}


@pytest.mark.parametrize("where", ["first call", "later call"])
def test_host_injections_into_a_port_that_never_clips_are_clipped(where):
    """A port whose sum is proven in range is still bounded at a call's first step when
    host injections arrive (the only way its sum can leave the range)."""
    net = _relay_net()
    sims = [Simulation(net, agents=17, seed=1, engine=e) for e in ("reference", "lanes")]
    big = np.array([[(1 << 28) if a % 3 else -(1 << 28)] for a in range(17)], np.int64)
    for sim in sims:
        if where == "later call":
            sim.run(2)
        sim.inject("S", "a", np.full((17, 1), HI, dtype=np.int64))
        sim.inject("T", "a", big)
        sim.run(3)
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))
    assert sims[0].state.pops["T"].acc_clips.any()
    assert sims[1].engine.bits == 32 and 64 not in sims[1].engine.libs


def test_a_host_payload_outside_the_payload_range_runs_on_int64_lanes():
    """Found in review: the proof that T's port never clips takes the sender's payloads
    in the payload range (sends clip them), but the check of the State's output buffers
    was only |payload| <= its bound (2^23 for a relay); a host write of 2^23 with its
    sent flag passed it and was delivered unclipped.  The check is now both."""
    net = _relay_net()
    sims = [Simulation(net, agents=2, seed=1, engine=e) for e in ("reference", "lanes")]
    for sim in sims:
        sim.run(1)
        ps = sim.state.pops["S"]
        ps.out[0, :, 0] = 1 << 23
        ps.sent[0, :, 0] = True
        sim.run(1)
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))
    assert sims[0].state.pops["T"].acc_clips.any()
    assert sims[1].engine.refused == 2


def test_a_host_weight_outside_the_generated_range_runs_on_int64_lanes():
    """The proof that T's port never clips rests on its weight being 1: a host write of
    -1 (within |w| <= 1) lets -1 * -2^23 reach 2^23, which must clip; ranges_call checks
    the weights' range, so that call runs on int64 lanes, exactly."""
    net = _relay_net()
    sims = [Simulation(net, agents=17, seed=1, engine=e) for e in ("reference", "lanes")]
    for sim in sims:
        sim.set_weights(net.connections[0].name, np.array([[-1]]))
        sim.inject("S", "a", np.full((17, 1), LO, dtype=np.int64))
        sim.run(3)
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))
    assert sims[0].state.pops["T"].acc_clips.any()
    assert 64 in sims[1].engine.libs


def test_only_the_refused_blocks_run_on_int64_lanes():
    """The int32 library checks each block's values just before its gather: the blocks
    with a value outside their ranges are refused and their agents alone run on the
    int64 library, probes included; every agent ends as the reference's."""
    net = load_network(str(ROOT / "programs" / "qlearn.yaml"))
    agents, probes = 50, ["Cp.theta", "Ip.theta", "Op.qout"]    # blocks 0-15 ... 48-49
    sims = [Simulation(net, agents=agents, seed=3, engine=e, probes=probes)
            for e in ("reference", "lanes")]
    for sim in sims:
        sim.run(20)
        r = sim.state.pops["Cp"].prog.reg_index["theta"]
        sim.state.pops["Cp"].regs[r, 20, 0] = 1 << 26       # blocks 1 and 3
        sim.state.pops["Cp"].regs[r, 49, 0] = -(1 << 27)
        sim.run(30)
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))
    ref, got = sims[0].probe_arrays(), sims[1].probe_arrays()
    for k in ref:
        np.testing.assert_array_equal(ref[k], got[k], err_msg=k)
    assert sims[1].engine.refused == 16 + 2
    sims[1].run(9)                       # back in range (the VM clips): int32 lanes again
    assert sims[1].engine.refused == 0


def test_int64_lanes_on_request(monkeypatch):
    monkeypatch.setenv("UCC_LANES", "64")
    net = load_network(str(ROOT / "programs" / "qlearn.yaml"))
    a = Simulation(net, agents=9, seed=2, engine="lanes")
    assert a.engine.bits == 64
    b = Simulation(net, agents=9, seed=2, engine="compiled")
    a.run(90)
    b.run(90)
    D.assert_same(([a.snapshot()], None), ([b.snapshot()], None))


# ------------------------------------------------------------------ uniform ports
def _broadcast_net(inject_neurons="all"):
    """S (1 neuron) and S2 (2) relay their input into every neuron of T's port a with the
    same weights (a uniform port); T keeps a running sum of a and its own b (so every
    input stays visible in the state) and sends it."""
    from vm.spec import Inject
    net = network()
    relay = [("rdin", 0, 0), ("send", 0, 0), ("end",)]
    add_pop(net, "S", obj("s", relay, regs=["v"], inputs=["a"], outputs=["p"]), 1)
    add_pop(net, "S2", obj("s2", relay, regs=["v"], inputs=["a"], outputs=["p"]), 2)
    t = obj("t", [("rdin", 0, 0), ("rdin", 1, 1), ("add", 2, 2, 0), ("add", 2, 2, 1),
                  ("send", 2, 0), ("end",)],
            regs=["x", "y", "tot"], inputs=["a", "b"], outputs=["p"])
    add_pop(net, "T", t, 5)
    connect(net, "S", "p", "T", "a", np.full((5, 1), 3))
    connect(net, "S2", "p", "T", "a", np.tile([[2, -7]], (5, 1)))
    if inject_neurons is not None:
        net.injects.append(Inject(1, "T", 0, None if inject_neurons == "all"
                                  else inject_neurons, 11))
    return net


def _uniform(net):
    st = State(net, 1, 1)
    pops, conns = list(st.pops.values()), list(st.conns)
    wide, _, _, _ = LW.accumulator_plan(net, pops, conns, P)
    return LW.uniform_ports(net, pops, conns, wide)


def test_uniform_ports_found():
    net = load_network(str(ROOT / "programs" / "qlearn.yaml"))
    names = list(State(net, 1, 1).pops)
    u = {(names[k], q) for k, q in _uniform(net)}
    assert {("Ip", 0), ("Ip", 1), ("Ip", 2)} <= u
    assert ("Op", 2) not in u                     # the plastic Q-table's port
    assert (2, 0) in _uniform(_broadcast_net("all"))
    assert (2, 0) not in _uniform(_broadcast_net([1, 3]))   # an injection into some


def _run_both(net, agents, steps, host=None, big=50):
    rng = np.random.default_rng(2)
    sims = [Simulation(net, agents=agents, seed=1, engine=e) for e in ("reference", "lanes")]
    for s in range(steps):
        a = rng.integers(-big, big, (agents, 1))
        a2 = rng.integers(-big, big, (agents, 2))
        b = rng.integers(-5, 5, (agents, 5))
        for sim in sims:
            sim.inject("S", "a", a)
            sim.inject("S2", "a", a2)
            sim.inject("T", "b", b)
            if host is not None:
                host(sim, s)
            sim.run(1 + s % 3)
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))
    return sims[1]


@pytest.mark.parametrize("big", [50, HI])      # HI: the sums clip (every neuron counts)
@pytest.mark.parametrize("neurons", ["all", [1, 3], None])
def test_uniform_ports_agree_with_reference(neurons, big):
    lanes = _run_both(_broadcast_net(neurons), 19, 8, big=big)
    assert 64 not in lanes.engine.libs
    if big == HI:
        assert lanes.state.pops["T"].acc_clips.sum() > 0


def test_uniform_port_host_injections():
    same = _run_both(_broadcast_net(None), 17, 6,
                     lambda sim, s: sim.inject("T", "a", np.full((17, 5), s)))
    assert 64 not in same.engine.libs             # the same for every neuron: stays
    diff = _run_both(_broadcast_net(None), 17, 6,
                     lambda sim, s: sim.inject("T", "a", np.arange(17 * 5).reshape(17, 5)))
    assert 64 in diff.engine.libs                 # per neuron: int64 lanes hold them


def test_uniform_port_weight_write_falls_back():
    def write(sim, s):
        if s == 3:
            sim.set_weights("S->T#0", np.arange(5).reshape(5, 1))   # rows now differ
    lanes = _run_both(_broadcast_net(None), 17, 6, write)
    assert 64 in lanes.engine.libs
