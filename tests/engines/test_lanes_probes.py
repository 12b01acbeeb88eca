"""Probes recorded inside the lanes engine's C++ (LanesEngine.run_probed) equal the
reference's step-by-step records: registers (also ones no instruction names), input
ports, output ports (payload where sent), over partial blocks, in chunks, and up to a
fault."""
from __future__ import annotations

import numpy as np
import pytest

from tests.support import diff as D
from tests.support.vmbuild import ROOT, lanes_available
from vm import Simulation, VMFault, load_network

if not lanes_available():                    # pragma: no cover
    pytest.skip("no C++ compiler for the lanes engine", allow_module_level=True)

QLEARN = ["Rc.eps", "Op.qout", "Ip.theta", "Up.du", "Cp.action", "Wu.y"]


def probes_of(net, engine, agents, steps, probes, chunks=None):
    sim = Simulation(net, agents=agents, seed=4, engine=engine, probes=probes)
    if chunks is None:
        sim.run(steps)
    else:
        for k in chunks:
            sim.run(k)
    return sim.probe_arrays(), sim


@pytest.mark.parametrize("agents", [1, 9, 17])
def test_qlearn_probes_equal_the_reference(agents):
    net = load_network(str(ROOT / "programs" / "qlearn.yaml"))
    ref, _ = probes_of(net, "reference", agents, 40, QLEARN)
    got, sim = probes_of(net, "lanes", agents, 40, QLEARN, chunks=(1, 12, 27))
    assert sim.engine.name == "lanes"
    assert ref.keys() == got.keys()
    for k in ref:
        np.testing.assert_array_equal(ref[k], got[k], err_msg=k)


def test_file_probes_and_a_progress_bar():
    net = load_network(str(ROOT / "programs" / "ring_relay.yaml"))
    ref, _ = probes_of(net, "reference", 3, 60, None)
    sim = Simulation(net, agents=3, seed=4, engine="lanes")
    seen = []
    sim.run(60, progress=seen.append)
    assert sum(seen) == 60
    got = sim.probe_arrays()
    for k in ref:
        np.testing.assert_array_equal(ref[k], got[k], err_msg=k)


def test_probes_up_to_a_fault():
    # agent-dependent overflow under --strict: the run stops; the probes of the steps
    # before the faulting one are recorded, as the reference records them
    prog = [("rdin", 1, 0), ("add", 0, 0, 1), ("add", 0, 0, 5), ("send", 0, 0), ("end",)]
    regs = [[D.HI - 40] * D.SIZE] * D.NREGS
    net = D.build(prog, regs, D.SIZE, None)
    out = {}
    for engine in ("reference", "lanes"):
        sim = Simulation(net, agents=9, seed=4, engine=engine, strict=True,
                         probes=["X.r0x", "X.r1x", "X.p", "X.a", "X.r4x"])
        sim.inject("X", "a", 7)
        with pytest.raises(VMFault) as e:
            sim.run(20)
        out[engine] = (e.value.key(), sim.probe_arrays())
    (kr, pr), (kl, pl) = out["reference"], out["lanes"]
    assert kr == kl
    assert pr["X.r0x"].shape[0] >= 1
    for k in pr:
        np.testing.assert_array_equal(pr[k], pl[k], err_msg=k)
