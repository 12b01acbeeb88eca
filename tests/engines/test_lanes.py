"""The lanes engine (C++ by vm.codegen.lanes: agents in blocks of LB SIMD lanes)
against the reference interpreter and the compiled engine, bit for bit: every piece of
state after every step, and faults (kind, population, neuron, agent, step, word).

Agent counts are chosen around the block size (1, LB - 1... LB + 1, 2 LB + 1) so that
several blocks and a partial last block are exercised; per-agent inputs make the lanes of
a block diverge."""
from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from tests.support import conformance as T
from tests.support import diff as D
from tests.support import vmbuild
from tests.support.vmbuild import ROOT, P
from vm import Simulation, VMFault, load_network
from vm.codegen.lanes import LB

LO, HI = P.state_range
AGENTS = [1, 3, LB, LB + 1, 2 * LB + 1]          # one block, partial, several blocks


if not vmbuild.lanes_available():            # pragma: no cover
    pytest.skip("no C++ compiler for the lanes engine", allow_module_level=True)


def run_engines(net, steps, injections=None, strict=False, agents=2, seed=11,
                engines=("reference", "lanes"), pop="X"):
    return vmbuild.run_engines(net, steps, injections, strict, agents, seed, engines, pop)


def same_now(a, b):
    """The current state of two simulations is identical."""
    assert a.step_count == b.step_count
    D.assert_same(([a.snapshot()], None), ([b.snapshot()], None))


def per_agent(v, agents, s):
    """An injected value for every agent (shape (A, 1)): zero for some agents, so the
    lanes of a block diverge (and whole blocks may have no input)."""
    return np.array([[v if (7 * a + s) % 3 else 0] for a in range(agents)], dtype=np.int64)


def fault_of(sim, steps, one_call=False):
    """The fault key of ``steps`` steps (None: no fault), stepped or in one run() call."""
    try:
        if one_call:
            sim.run(steps)
        else:
            for _ in range(steps):
                sim.step()
    except VMFault as f:
        return f.key()
    return None


# ------------------------------------------------------------------ random programs
@settings(max_examples=14, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(prog=D.programs(),
       regs=D.REGS, inj=D.INJECTIONS, learn=D.LEARN, strict=st.booleans(),
       agents=st.sampled_from(AGENTS))
# a stochastic rule with unchanged inputs: its random bits still change every step
@example(prog=[("add", 0, 0, 0)], regs=[[0, 0, 0]] * 6, inj=[[], [], [], []],
         learn=("dt = + x0", "dw = + 2^-3*u0", "stochastic"), strict=False, agents=9)
def test_random_programs_agree_with_reference(prog, regs, inj, learn, strict, agents):
    net = D.build(prog, regs, D.SIZE, learn)
    inj = [[(port, per_agent(v, agents, s)) for port, v in step] for s, step in enumerate(inj)]
    D.assert_same(*run_engines(net, 4, inj, strict=strict, agents=agents))


# ------------------------------------------------------------------ faults
def test_cycle_budget_fault_agrees():
    net = D.build([("mulsh", 1, 1, 1, 1)] * 90, [[0] * 2] * D.NREGS, 2, None)
    ref, lanes = run_engines(net, 1, [[]], agents=LB + 1)
    assert ref[1] is not None and ref[1] == lanes[1] and ref[1][0] == "cycles"


# r1 != 0 takes the 90 x mulsh path (3 cycles each: over the 256-cycle budget); r0 counts
# up by one per step and overflows (strict) when it passes HI
BUDGET = [("bz", 1, 91)] + [("mulsh", 2, 2, 2, 0)] * 90 + [("end",)]
COUNT = [("addi", 0, 0, 1), ("send", 0, 0), ("end",)]


def _faulting(prog, agents, reg, values, strict):
    """Reference, lanes (stepped and in one run() call) and compiled, with register
    ``reg`` set per agent and neuron: their fault keys."""
    net = D.build(prog, [[0] * D.SIZE] * D.NREGS, D.SIZE, None)
    keys = []
    for engine, one_call in (("reference", False), ("lanes", False), ("lanes", True),
                             ("compiled", True)):
        sim = Simulation(net, agents=agents, seed=3, engine=engine, strict=strict)
        sim.set("X", f"r{reg}x", values)
        keys.append(fault_of(sim, 6, one_call))
    return keys


@pytest.mark.parametrize("who", [
    [(10, 0)],                       # one agent in the second block
    [(13, 2), (10, 1)],              # two agents of one block: the lower agent
    [(16, 0), (2, 2), (9, 1)],       # three blocks, the last one partial
    [(LB - 1, 2), (LB, 0)],          # the last lane of a block vs the first of the next
])
def test_cycle_budget_fault_reports_the_reference_agent(who):
    agents = 2 * LB + 1
    v = np.zeros((agents, D.SIZE), dtype=np.int64)
    for a, n in who:
        v[a, n] = 1
    ref, *others = _faulting(BUDGET, agents, 1, v, strict=False)
    assert ref is not None and ref[0] == "cycles"
    assert ref[3] == min(a for a, _ in who)
    assert others == [ref] * 3


@pytest.mark.parametrize("start", [
    {12: HI, 3: HI - 2},             # agent 12 overflows at step 0, agent 3 at step 2
    {3: HI - 1, 12: HI - 1},         # same step: the lower agent
    {LB: HI - 4, 2 * LB: HI - 1, 1: HI - 3},
])
def test_strict_overflow_fault_reports_the_reference_agent(start):
    agents = 2 * LB + 1
    v = np.zeros((agents, D.SIZE), dtype=np.int64)
    for a, x in start.items():
        v[a, 1] = x
    ref, *others = _faulting(COUNT, agents, 0, v, strict=True)
    assert ref is not None and ref[0] == "overflow"
    assert others == [ref] * 3


def test_strict_overflow_fault_agrees():
    prog = [("rdin", 1, 0), ("add", 0, 0, 1), ("send", 0, 0), ("end",)]
    net = D.build(prog, [[P.state_range[1] - 3] * 3] * D.NREGS, 3, None)
    inj = [[("a", 1)], [("a", 5)], [], []]
    ref, lanes = run_engines(net, 4, inj, strict=True, agents=LB + 1)
    assert ref[1] is not None and ref[1][0] == "overflow"
    D.assert_same(ref, lanes)


def test_non_strict_overflow_counts_agree():
    # wrapping without a fault: the overflow counters of every agent
    v = np.array([[HI - a % 5] * D.SIZE for a in range(2 * LB + 1)])
    net = D.build(COUNT, [[0] * D.SIZE] * D.NREGS, D.SIZE, None)
    sims = [Simulation(net, agents=2 * LB + 1, seed=1, engine=e) for e in ("reference", "lanes")]
    for sim in sims:
        sim.set("X", "r0x", v)
        sim.run(7)
    same_now(*sims)
    assert sims[1].state.pops["X"].ovf.sum() > 0


# ------------------------------------------------------------------ the networks
# (every network of programs/ vs reference, 3 agents: tests/vm/test_vm_diff.py, on every
# engine)
@pytest.fixture(scope="module")
def qlearn():
    return load_network(str(ROOT / "programs" / "qlearn.yaml"))


def test_qlearn_long_run_agrees_with_compiled(qlearn):
    # one call into C++ for the whole run, against the compiled engine in chunks
    agents, steps = 2 * LB + 3, 9 * 300
    a = Simulation(qlearn, agents=agents, seed=7, engine="lanes")
    b = Simulation(qlearn, agents=agents, seed=7, engine="compiled")
    c = Simulation(qlearn, agents=agents, seed=7, engine="lanes")
    a.run(steps)
    for chunk in (1, 8, 9, 100, 1, 2581):
        b.run(chunk)
        c.run(chunk)
        same_now(b, c)
    same_now(a, b)


def test_small_stages_out_of_line_run_the_same(qlearn, monkeypatch):
    # a network past INLINE_SMALL_MAX keeps its small stages out of line: same results
    from vm.codegen import lanes_step as cgen_lanes_step
    monkeypatch.setenv("UCC_LOAD_CACHE", "off")
    agents, steps = LB + 5, 9 * 40
    a = Simulation(qlearn, agents=agents, seed=5, engine="lanes")
    monkeypatch.setattr(cgen_lanes_step, "INLINE_SMALL_MAX", 0)
    b = Simulation(qlearn, agents=agents, seed=5, engine="lanes")
    assert "always_inline" in a.engine.source and "always_inline" not in b.engine.source
    a.run(steps)
    b.run(steps)
    same_now(a, b)


def test_run_equals_single_steps(qlearn):
    a = Simulation(qlearn, agents=LB + 2, seed=2, engine="lanes")
    b = Simulation(qlearn, agents=LB + 2, seed=2, engine="lanes")
    a.run(9 * 20)
    for _ in range(9 * 20):
        b.step()
    same_now(a, b)


def test_host_writes_between_runs(qlearn):
    a = Simulation(qlearn, agents=LB + 3, seed=3, engine="lanes")
    b = Simulation(qlearn, agents=LB + 3, seed=3, engine="compiled")
    plastic = next(cs.conn.name for cs in a.state.conns if cs.conn.plastic)
    for sim in (a, b):
        sim.run(9 * 30)
    same_now(a, b)
    for sim in (a, b):
        sim.set_weights(plastic, np.full(sim.weights(plastic).shape[1:], -5))
        sim.run(90)
    same_now(a, b)
    # a per-agent weight write (only some blocks change)
    w = a.weights(plastic)
    w[::4] = 7
    for sim in (a, b):
        sim.set_weights(plastic, w)
        sim.run(45)
    same_now(a, b)


def as_lanes(monkeypatch, module):
    """Make every Simulation(..., engine="compiled") of a test module a lanes one."""
    def simulation(net, engine="reference", **kw):
        return Simulation(net, engine="lanes" if engine == "compiled" else engine, **kw)
    monkeypatch.setattr(module, "Simulation", simulation)
    return module


def test_per_agent_host_writes_between_calls():
    net = load_network(str(ROOT / "programs" / "ring_relay.yaml"))
    agents = 2 * LB + 1
    sims = [Simulation(net, agents=agents, seed=2, engine=e) for e in ("reference", "lanes")]
    pop = next(iter(net.populations))
    reg = next(iter(net.populations[pop].program.reg_index))
    dst = next(n for n in net.populations if net.populations[n].program.inputs)
    port = next(iter(net.populations[dst].program.inputs))
    for s, chunk in enumerate((5, 1, 3, 1, 7, 2, 12)):
        for sim in sims:
            v = sim.get(pop, reg)
            v[(s * 5) % agents] = s % 3      # one agent, in a different block each time
            sim.set(pop, reg, v)
            sim.inject(dst, port, per_agent(s + 1, agents, s), neurons=[s % 2])
            sim.run(chunk)
        same_now(*sims)


def test_skipping_changes_nothing(qlearn):
    a = Simulation(qlearn, agents=LB + 1, seed=4, engine="lanes")
    b = Simulation(qlearn, agents=LB + 1, seed=4, engine="lanes", skip_idle=False)
    a.run(9 * 40)
    b.run(9 * 40)
    same_now(a, b)


def test_idle_skipping_is_exact():
    # some agents' input is zero (their block may skip), others not
    prog = [("rdin", 1, 0), ("bz", 1, 5), ("add", 0, 0, 1), ("send", 0, 0), ("end",),
            ("end",)]
    net = D.build(prog, [[0] * 3] * D.NREGS, 3, None)
    agents = 2 * LB + 1
    inj = [[("a", 5)], [], [], [("a", 7)], [], [], [], [("a", -2)]]
    inj = [[(p, per_agent(v, agents, s)) for p, v in step] for s, step in enumerate(inj)]
    for skip in (True, False):
        out = []
        for engine in ("reference", "lanes"):
            sim = Simulation(net, agents=agents, seed=11, engine=engine,
                             **({} if engine == "reference" else {"skip_idle": skip}))
            snaps = []
            for step in inj:
                for p, v in step:
                    sim.inject("X", p, v)
                sim.step()
                snaps.append(sim.snapshot())
            out.append((snaps, None))
        D.assert_same(*out)


# ------------------------------------------------------------------ conformance cases
# (one agent: tests/conformance on every engine).  Case k of every opcode in network k
# (one population per opcode, one compile each: the C++ of one network of all 3 x 54
# cases takes over a minute to compile); the first case by default, the first three
# with UCC_CONFORMANCE_ALL=1
CASES = range(3 if os.environ.get("UCC_CONFORMANCE_ALL") else 1)


@pytest.mark.skipif(not (T.CONF / "add.json").exists(), reason="no conformance data")
@pytest.mark.parametrize("k", CASES)
def test_conformance_cases_in_every_lane(k):
    # the cases in every lane of a partial second block, vs the reference
    net, todo = T.case_network(k)
    sims = [Simulation(net, agents=LB + 3, engine=e) for e in ("reference", "lanes")]
    for sim in sims:
        T.load_cases(sim, todo)
        sim.step()
    same_now(*sims)
    for name, mn, _, c in todo:
        regs = sims[1].state.pops[name].regs[:, :, 0]
        assert (regs == np.array(c["expect_regs"])[:, None]).all(), f"{mn} case {k}"


# ------------------------------------------------------------------ security
def test_user_names_never_reach_the_cpp_source(monkeypatch):
    # the compiled engine's test (hostile population, port, register, connection and file
    # names; none may appear in the source; then the run agrees with the reference)
    from tests.engines import test_compiled
    as_lanes(monkeypatch, test_compiled).test_user_names_never_reach_the_c_source()


def test_engine_is_registered():
    from vm.engines.lanes import LanesEngine
    sim = Simulation(network_of_one(), engine="lanes")
    assert isinstance(sim.engine, LanesEngine) and sim.engine.name == "lanes"


def network_of_one():
    return D.build([("addi", 0, 0, 1), ("end",)], [[0]] * D.NREGS, 1, None)
