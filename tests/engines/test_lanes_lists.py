"""Spike lists of the lanes engine: a population of SPIKE_LIST_MIN neurons or more lists,
per port and buffer, the neurons that sent on any lane; deliveries and the learning
sweep's x0 scans visit only those.  Random programs on such a population (sends on some
lanes, several sends per run, host writes of the sent buffers between calls), with and
without learning, against the reference over many steps per call."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.support import diff as D
from tests.support.diff import TRACE_PROG as PROG
from tests.support.diff import final_states
from tests.support.vmbuild import lanes_available
from vm.codegen.plan import SPIKE_LIST_MIN

if not lanes_available():                    # pragma: no cover
    pytest.skip("no C++ compiler for the lanes engine", allow_module_level=True)

SIZE = SPIKE_LIST_MIN + 4


def _regs(values):
    return [[v] * SIZE for v in values]


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(prog=D.programs(), values=st.lists(D.small, min_size=D.NREGS, max_size=D.NREGS),
       value=D.values, learn=D.LEARN)
def test_random_programs_on_a_listed_population(prog, values, value, learn):
    net = D.build(prog, _regs(values), SIZE, learn)
    ref, lanes = final_states(net, ("reference", "lanes"), 17, (3, 5), value)
    D.assert_same(ref, lanes)


# r1 <- a (+ r5, per agent and neuron); r2 sums the inputs; a non-zero r1 spikes on p
# (back into a, through weights) and on q (x0 of the plastic connection)
RELAY = [("rdin", 1, 0), ("add", 2, 2, 1), ("add", 1, 1, 5), ("bz", 1, 6), ("send", 0, 1),
         ("send", 1, 1), ("end",)]


@pytest.mark.parametrize("prog", [PROG, RELAY], ids=["trace", "relay"])
@pytest.mark.parametrize("rule", [None, ("dt = 2*u0*y1 - u0*t", "dw = 2^-1*x0*t", "nearest")])
def test_sparse_spikes_and_host_writes_between_calls(rule, prog):
    # spikes where the input is non-zero; the last register differs per agent and
    # neuron, so lanes of a block spike on different neurons; the spikes of a call's
    # last step are delivered by the next call (from the lists rebuilt at its gather)
    from vm import Simulation
    net = D.build(prog, _regs([0] * D.NREGS), SIZE, rule)
    sims = [Simulation(net, agents=19, seed=3, engine=e) for e in ("reference", "lanes")]
    rng = np.random.default_rng(1)
    for k in range(6):
        v = rng.integers(-3, 4, (19, SIZE)) * (rng.random((19, SIZE)) < 0.2)
        for sim in sims:
            sim.inject("X", "a", v)
            sim.run(1 + k % 3)
            if k == 3:                     # a host write of a sent buffer between calls
                sim.state.pops["X"].sent[0, 2, 5] ^= True
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))


@pytest.mark.parametrize("rule", [("dt = x0*y1 - 2^-2*t", "dw = 3*2^-2*x0*y1", "nearest"),
                                  ("dt = x0*y1 - 2^-2*t", "dw = 2^-3*x0*w", "nearest")])
def test_spikes_that_stop(rule):
    # a column spikes for 12 steps (its tags reach the fixed point t = 4*y1 and stop
    # changing), then stops: x0 falls to 0 with the traces unchanged, so only the
    # memo's spike list can tell the sweep which columns to evaluate again
    from vm import Simulation
    net = D.build(PROG, _regs([0] * D.NREGS), SIZE, rule)
    agents = 19
    v = np.zeros((agents, SIZE), dtype=np.int64)
    v[:, 3] = 8
    v[::2, 11] = -5
    sims = [Simulation(net, agents=agents, seed=3, engine=e) for e in ("reference", "lanes")]
    for sim in sims:
        sim.set("X", "r5x", 0)            # spikes exactly where injected
        for _ in range(12):
            sim.inject("X", "a", v)
            sim.run(1)
        sim.run(15)                       # spikes stop; one call: the memos live on
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))


def test_a_column_that_spikes_again_after_another_memo():
    # in one call (the memos live through it): neuron 3 spikes (the memo lists column
    # 3), a step with no spike, then only neuron 5 for long enough that column 3's tags
    # decay to rest, then neuron 3 again with the same lanes: its column changed against
    # the memo, which must not still hold column 3's old x0
    from vm import Simulation
    from vm.spec import Inject
    net = D.build(PROG, _regs([0] * D.NREGS), SIZE, ("dt = x0*y1 - 2^-2*t",
                                                     "dw = 3*2^-2*x0*y1", "nearest"))
    for s in range(0, 6):
        net.injects.append(Inject(s, "X", 0, [3], 8))
    for s in list(range(7, 30)) + list(range(30, 40)):
        net.injects.append(Inject(s, "X", 0, [5], 8))
    for s in range(30, 40):
        net.injects.append(Inject(s, "X", 0, [3], 8))
    sims = [Simulation(net, agents=17, seed=3, engine=e) for e in ("reference", "lanes")]
    for sim in sims:
        sim.set("X", "r5x", 0)
        sim.run(45)
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))
