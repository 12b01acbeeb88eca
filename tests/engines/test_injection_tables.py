"""The network file's injections are data in the generated C (vm.codegen.cgen
InjectionTable): many of them, on shared steps, to all or some neurons, repeated
neurons, into several ports and populations, agree with the reference bit for bit; and
thousands of them neither grow the generated code nor the C compiler's time."""
from __future__ import annotations

import random

from tests.support import diff as D
from tests.support.vmbuild import P, add_pop, connect, network, relay_obj
from vm import Simulation
from vm.codegen import cgen
from vm.spec import Inject
from vm.state import State


def _net(entries: int, seed: int):
    rng = random.Random(seed)
    net = network(P)
    relay = relay_obj()
    add_pop(net, "X", relay, 5)
    add_pop(net, "Y", relay, 3)
    connect(net, "X", "out", "Y", "data", [[1] * 5] * 3)
    for _ in range(entries):
        pop, size = rng.choice((("X", 5), ("Y", 3)))
        port = rng.randrange(2)
        who = None if rng.random() < 0.3 else [rng.randrange(size)
                                               for _ in range(rng.randint(1, 4))]
        net.injects.append(Inject(rng.randrange(40), pop, port, who,
                                  rng.randint(-3000, 3000)))
    return net


def test_many_injections_agree_with_the_reference(engine):
    net = _net(300, seed=4)
    sims = [Simulation(net, agents=3, seed=2, engine=e) for e in ("reference", engine)]
    for sim in sims:
        sim.run(45)
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))


def test_injections_stepped_one_at_a_time_agree_with_one_call(engine):
    net = _net(120, seed=9)
    one, stepped = (Simulation(net, agents=2, seed=5, engine=engine) for _ in range(2))
    one.run(41)
    for _ in range(41):
        stepped.run(1)
    D.assert_same(([one.snapshot()], None), ([stepped.snapshot()], None))


def test_the_generated_code_does_not_grow_with_the_entries():
    def code_lines(entries):
        net = _net(entries, seed=1)
        st = State(net, 1, 0)
        src, _ = cgen.generate(net, list(st.pops.values()), list(st.conns))
        return sum(1 for line in src.splitlines() if not line.startswith("static const"))
    assert code_lines(5000) == code_lines(40)


def test_an_entry_listing_every_neuron_of_a_uniform_port_adds_once(engine):
    # a port whose synapses are the same for every neuron holds one sum on the lanes
    # engine; an entry that lists all its neurons must add to that sum once, not N times
    net = network(P)
    relay = relay_obj()
    add_pop(net, "X", relay, 5)
    add_pop(net, "Y", relay, 3)
    connect(net, "X", "out", "Y", "data", [[1] * 5] * 3)
    net.injects.append(Inject(0, "Y", 0, None, 1))
    net.injects.append(Inject(0, "Y", 1, [0, 1, 2], 7))
    net.injects.append(Inject(2, "Y", 0, None, 1))
    net.injects.append(Inject(2, "Y", 1, [2, 0, 1, 1], -3))
    sims = [Simulation(net, agents=3, seed=2, engine=e) for e in ("reference", engine)]
    for sim in sims:
        sim.run(5)
    assert sims[0].get("Y", "value").tolist() == [[6, 6, 6]] * 3     # 7 + 1, then -3 + 1
    D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))
