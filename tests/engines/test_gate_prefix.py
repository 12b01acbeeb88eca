"""The gate-check shortcut of both C engines (cgen.gate_prefix): a program that starts
'rdin rX, gate; bz rX, <end>' or 'rdin rX, gate; bnz rX, L; end' (what
``if gate == 0 { end }`` lowers to) costs one test per neuron while its gate is zero,
and its only effect then is rX = 0.  Checked against the reference with some agents
and neurons gated on and others off, from registers that are not zero (on every engine:
the others must agree too)."""
from __future__ import annotations

import numpy as np
import pytest

from tests.support import diff as D
from tests.support import vmbuild
from tests.support.vmbuild import P, add_pop, network, obj
from vm.codegen.cgen import gate_prefix

# r0 = gate; a neuron let through adds its input to r1 and sends it
BODY = [("rdin", 2, 1), ("add", 1, 1, 2), ("send", 1, 0), ("end",)]
FORMS = {
    "bz": [("rdin", 0, 0), ("bz", 0, "out"), *BODY, "out:", ("end",)],
    "bnz-end": [("rdin", 0, 0), ("bnz", 0, "go"), ("end",), "go:", *BODY],
}


def _net(form):
    net = network()
    o = obj("gated", FORMS[form], regs=["g", "acc", "x"], inputs=["gate", "in"],
            outputs=["out"])
    add_pop(net, "X", o, 5, init={"g": 7, "acc": 3})
    return net


@pytest.mark.parametrize("form", FORMS)
def test_the_gate_check_is_recognised(form):
    net = _net(form)
    assert gate_prefix(net.populations["X"].program.ops, P) == (0, 0)


@pytest.mark.parametrize("form", FORMS)
def test_gated_off_neurons_agree_with_reference(form, engine):
    agents = 19
    net = _net(form)
    rng = np.random.default_rng(5)
    steps = 6
    inj = []
    for s in range(steps):
        gate = (rng.random((agents, 5)) < 0.3).astype(np.int64) * (s % 3)   # often zero
        inj.append([("gate", gate), ("in", rng.integers(-9, 9, (agents, 5)))])
    ref, other = vmbuild.run_engines(net, steps, inj, agents=agents,
                                     engines=("reference", engine))
    D.assert_same(ref, other)
