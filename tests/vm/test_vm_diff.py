"""Differential tests: every engine (the ``engine`` fixture) agrees with the reference
interpreter bit for bit on random programs generated from the ISA table (and random
rules and inputs), on faults, idle skipping, host writes between steps and the networks
of programs/.  The generators are tests/support/diff.py's."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from tests.support.diff import (
    INJECTIONS,
    LEARN,
    NREGS,
    REGS,
    SIZE,
    assert_same,
    build,
    programs,
)
from tests.support.vmbuild import NETWORKS, ROOT, P, run_engines, run_network

# random examples per engine: an example on a C engine builds its own C or C++ (a
# compile each; tests/engines/test_lanes.py adds lanes-specific agent counts)
EXAMPLES = {"compiled": 25, "lanes": 14}


def run_both(net, steps, injections, engine, strict=False, agents=2):
    """The reference and ``engine`` (run_engines)."""
    return run_engines(net, steps, injections, strict=strict, agents=agents,
                       engines=("reference", engine))


def test_random_programs_agree(engine):
    @settings(max_examples=EXAMPLES.get(engine, 150), deadline=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(prog=programs(), regs=REGS, inj=INJECTIONS, learn=LEARN, strict=st.booleans())
    # found by hypothesis: the batched engine skipped a stochastic rule whose inputs had
    # not changed, but its random bits change every step
    @example(prog=[("add", 0, 0, 0)], regs=[[0, 0, 0]] * 6, inj=[[], [], [], []],
             learn=("dt = + x0", "dw = + 2^-3*u0", "stochastic"), strict=False)
    def check(prog, regs, inj, learn, strict):
        net = build(prog, regs, SIZE, learn)
        assert_same(*run_both(net, 4, inj, engine, strict=strict))
    check()


def test_cycle_budget_fault_agrees(engine):
    # 90 x mulsh (3 cycles) > 256-cycle budget (short: the C++ of a long program takes
    # long to compile)
    prog = [("mulsh", 1, 1, 1, 1)] * 90
    net = build(prog, [[0] * 2] * NREGS, 2, None)
    ref, other = run_both(net, 1, [[]], engine)
    assert ref[1] is not None and ref[1] == other[1]
    assert ref[1][0] == "cycles"


def test_strict_overflow_fault_agrees(engine):
    prog = [("rdin", 1, 0), ("add", 0, 0, 1), ("send", 0, 0), ("end",)]
    net = build(prog, [[P.state_range[1] - 3] * 3] * NREGS, 3, None)
    inj = [[("a", 1)], [("a", 5)], [], []]
    ref, other = run_both(net, 4, inj, engine, strict=True)
    assert ref[1] is not None and ref[1][0] == "overflow"
    assert_same(ref, other)


def test_skip_idle_is_exact(engine):
    # a gate-like program that does nothing on zero input: skipped by the batched and
    # C engines
    prog = [("rdin", 1, 0), ("bz", 1, 5), ("add", 0, 0, 1), ("send", 0, 0), ("end",),
            ("end",)]
    net = build(prog, [[0] * 3] * NREGS, 3, None)
    inj = [[("a", 5)], [], [], [("a", 7)], [], [], [], [("a", -2)]]
    assert_same(*run_both(net, 8, inj, engine))


def test_host_interface_between_steps(engine):
    # inject and set between single steps (3 agents), after a first run() call
    from vm import Simulation, load_network
    net = load_network(str(ROOT / "programs" / "ring_relay.yaml"))
    sims = [Simulation(net, agents=3, seed=2, engine=e) for e in ("reference", engine)]
    pop = next(iter(net.populations))
    for sim in sims:
        sim.run(5)
    for s in range(30):
        for sim in sims:
            if s % 7 == 3:
                for name in net.populations:
                    p = net.populations[name].program
                    if p.inputs:
                        sim.inject(name, next(iter(p.inputs)), 3, neurons=[0])
            if s == 11:
                reg = next(iter(net.populations[pop].program.reg_index))
                sim.set(pop, reg, 1)
            sim.step()
        x, y = (sim.snapshot() for sim in sims)
        for k in x:
            np.testing.assert_array_equal(x[k], y[k], err_msg=f"step {s}: {k}")


@pytest.mark.parametrize("name", NETWORKS)
def test_every_network_agrees_step_by_step(name, engine):
    # every network of programs/ (found by glob), 3 agents, every state array after
    # every step (tests/vm/test_vm_cli.py: the same in one run() call, and the probes)
    assert_same(*run_network(name, engine, agents=3))
