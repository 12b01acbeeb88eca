"""The lanes engine's generated source through the start-up cache
(vm.codegen.lanes.generate_cached): a hit is the source generate() writes, and the
key changes with every input generate() reads."""
from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

from tests.support import diff as D
from tests.support import vmbuild
from tests.support.vmbuild import ROOT, add_pop, connect, network, obj
from vm import Simulation, load_network
from vm.codegen import lanes as cgen_lanes
from vm.spec import Inject
from vm.state import State

if not vmbuild.lanes_available():            # pragma: no cover
    pytest.skip("no C++ compiler for the lanes engine", allow_module_level=True)

RELAY = [("rdin", 0, 0), ("send", 0, 0), ("end",)]


def _net():
    net = network()
    add_pop(net, "S", obj("s", RELAY, regs=["v"], inputs=["a"], outputs=["p"]), 2)
    add_pop(net, "T", obj("t", [("rdin", 0, 0), ("rdin", 1, 1), ("add", 2, 0, 1),
                                ("send", 2, 0), ("end",)],
                          regs=["x", "y", "z"], inputs=["a", "b"], outputs=["p"]), 3)
    connect(net, "S", "p", "T", "a", np.array([[1, 2], [1, 2], [1, 2]]))
    connect(net, "T", "p", "T", "b", np.eye(3, dtype=np.int64) * 3)
    return net


def _key(net, bits=32, state=None):
    st = state or State(net, 2, 1)
    return cgen_lanes.codegen_inputs(net, list(st.pops.values()), list(st.conns), bits)


def test_a_hit_is_what_generate_writes(tmp_path, monkeypatch):
    monkeypatch.setenv("UCC_LOAD_CACHE", str(tmp_path))
    net = load_network(str(ROOT / "programs" / "qlearn.yaml"))
    st = State(net, 2, 1)
    args = (net, list(st.pops.values()), list(st.conns), 32)
    fresh = cgen_lanes.generate(*args)
    first = cgen_lanes.generate_cached(*args)              # a miss: generated, stored
    assert list((tmp_path / "lanes-source").glob("*.pickle"))
    again = cgen_lanes.generate_cached(*args)              # a hit
    for got in (first, again):
        assert got[0] == fresh[0] and got[1].slots == fresh[1].slots
        assert got[1].probe_rows == fresh[1].probe_rows


def _perturbations():
    """(what, function changing a copy of _net() or its State) pairs."""
    def weight(net, st):
        st.conns[0].W[0, 1] = 5                            # a host write before the engine

    def initial_weight(net, st):
        net.connections[0].weights[1, 0] = 7

    def mask(net, st):
        net.connections[1].mask[0, 1] = False

    def learning(net, st):
        from vm.loader import parse_rule
        net.connections[1].learning = _learning(parse_rule)

    def program(net, st):
        net.populations["S"].program = vmbuild.program(
            obj("s", [("rdin", 0, 0), ("addi", 0, 0, 1), ("send", 0, 0), ("end",)],
                regs=["v"], inputs=["a"], outputs=["p"]))

    def size(net, st):
        net.populations["T"].size = 4

    def port(net, st):
        net.connections[1].post_port = 0

    def inject(net, st):
        net.injects.append(Inject(2, "T", 1, None, 9))

    def profile(net, st):
        net.profile = dataclasses.replace(net.profile, payload_bits=net.profile.payload_bits - 1)

    return [weight, initial_weight, mask, learning, program, size, port, inject, profile]


def _learning(parse_rule):
    from vm.spec import Learning
    P = vmbuild.P
    return Learning([parse_rule("dt = 2*u0*y1 - u0*t", P), parse_rule("dw = 2^-1*x0*t", P)])


def test_the_key_does_not_depend_on_the_agents():
    """(A State's arrays hold every agent; the code holds none: one entry serves all.)"""
    net = load_network(str(ROOT / "programs" / "qlearn.yaml"))
    assert _key(net, state=State(net, 3, 1)) == _key(net, state=State(net, 40, 2))


@pytest.mark.parametrize("change", _perturbations(), ids=lambda f: f.__name__)
def test_every_input_changes_the_key(change):
    net = _net()
    base = _key(net)
    net2 = copy.deepcopy(net)
    st2 = None
    if change.__name__ == "weight":
        st2 = State(net2, 2, 1)
        change(net2, st2)
    else:
        change(net2, None)
    assert _key(net2, state=st2) != base
    assert _key(net, bits=64) != base


def test_a_cached_engine_runs_as_the_reference(tmp_path, monkeypatch):
    monkeypatch.setenv("UCC_LOAD_CACHE", str(tmp_path))
    net = _net()
    for _ in range(2):                                     # a miss, then a hit
        sims = [Simulation(net, agents=5, seed=2, engine=e) for e in ("reference", "lanes")]
        for sim in sims:
            sim.inject("S", "a", np.arange(10, dtype=np.int64).reshape(5, 2) - 4)
            sim.run(4)
        D.assert_same(([sims[0].snapshot()], None), ([sims[1].snapshot()], None))
