"""engine="auto" (the default of `ucc run`): lanes from 2 agents, with probes or with
learning, compiled otherwise, and a compiler that fails is a fallback, never a
traceback."""
from __future__ import annotations

import pytest

import vm.engines.compiled as C
import vm.engines.lanes as LN
from tests.support.vmbuild import ROOT, lanes_available
from vm import Simulation, load_network
from vm.engines.compiled import CompilerUnavailable, compiler
from vm.sim import LANES_MIN_AGENTS, auto_engines

NET = ROOT / "programs" / "ring_relay.yaml"

try:
    compiler()
except CompilerUnavailable:              # pragma: no cover
    pytest.skip("no C compiler", allow_module_level=True)


def test_auto_order():
    assert auto_engines(1) == ["compiled", "batched"]
    assert auto_engines(LANES_MIN_AGENTS) == ["lanes", "compiled", "batched"]
    assert auto_engines(1, probes=True) == ["lanes", "compiled", "batched"]
    assert auto_engines(1, plastic=True) == ["lanes", "compiled", "batched"]
    assert auto_engines(500, trace=print) == ["reference"]


@pytest.mark.skipif(not lanes_available(), reason="no C++ compiler for the lanes engine")
def test_auto_picks_by_agent_count_probes_and_learning():
    net = load_network(str(ROOT / "programs" / "qlearn-infer.yaml"))  # no probes, no learning
    assert not any(c.plastic for c in net.connections)
    assert Simulation(net, agents=LANES_MIN_AGENTS - 1, engine="auto").engine.name == "compiled"
    assert Simulation(net, agents=LANES_MIN_AGENTS, engine="auto").engine.name == "lanes"
    assert Simulation(net, agents=1, engine="auto", probes=["Op.qout"]).engine.name == "lanes"
    ring = load_network(str(NET))                          # probes in the network file
    assert Simulation(ring, agents=1, engine="auto").engine.name == "lanes"
    train = load_network(str(ROOT / "programs" / "qlearn.yaml"))       # the Q-table learns
    assert Simulation(train, agents=1, engine="auto").engine.name == "lanes"


def test_a_failing_cxx_build_falls_back(monkeypatch, tmp_path):
    monkeypatch.setenv("UCC_CACHE", str(tmp_path))
    monkeypatch.setattr(C, "_LIBS", {})
    monkeypatch.setattr(LN.LanesEngine, "flags", ["-x", "c++", "-no-such-flag"] + C.FLAGS)
    net = load_network(str(NET))
    sim = Simulation(net, agents=32, engine="auto")
    assert sim.engine.name == "compiled"
    with pytest.raises(CompilerUnavailable):          # asked for by name: the error
        Simulation(net, agents=32, engine="lanes")


def test_a_library_that_does_not_load_is_not_cached(monkeypatch, tmp_path):
    monkeypatch.setenv("UCC_CACHE", str(tmp_path))
    monkeypatch.setattr(C, "_LIBS", {})
    # links, but needs a symbol nothing provides: dlopen fails
    src = "extern int ucc_missing_symbol(void);\nint ucc_run(void){return ucc_missing_symbol();}\n"
    with pytest.raises(CompilerUnavailable, match="does not load"):
        C.build(src)
    assert list(tmp_path.glob("ucc-*.so")) == []
