"""Branch chains of the lanes engine (vm.codegen.lanes.branch_chains): conditional branches
back to back to one target (an 'if' with '&&') are tested at once.  Lanes diverge on
every condition; a label inside the run, or cycle tracking, keeps the branches apart."""
from __future__ import annotations

import numpy as np
import pytest

from tests.support import diff as D
from tests.support import vmbuild
from tests.support.vmbuild import add_pop, network, obj, program
from vm.codegen.lanes import branch_chains

if not vmbuild.lanes_available():            # pragma: no cover
    pytest.skip("no C++ compiler for the lanes engine", allow_module_level=True)

# r0, r1 <- inputs; skip to 'out' if r0 < r1, r0 == 0 or r1 >= 0 (three branches)
CHAIN = [("rdin", 0, 0), ("rdin", 1, 1), ("blt", 0, 1, "out"), ("bz", 0, "out"),
         ("bgez", 1, "out"), ("add", 2, 2, 0), ("send", 0, 2), "out:", ("add", 3, 3, 1),
         ("end",)]
# the same, but a jump lands between the branches (a label inside the run)
SPLIT = [("rdin", 0, 0), ("rdin", 1, 1), ("bnz", 1, "mid"), ("blt", 0, 1, "out"), "mid:",
         ("bz", 0, "out"), ("bgez", 1, "out"), ("add", 2, 2, 0), ("send", 0, 2), "out:",
         ("add", 3, 3, 1), ("end",)]


def _net(body):
    net = network()
    o = obj("br", body, regs=["a", "b", "acc", "n"], inputs=["x", "y"], outputs=["p"])
    add_pop(net, "X", o, 4)
    return net


def test_chains_found():
    ops = program(obj("br", CHAIN, regs=["a", "b", "acc", "n"], inputs=["x", "y"],
                      outputs=["p"])).ops
    labels = sorted({int(op.target) for op in ops if op.klass == "branch"})
    assert [int(x.addr) for x in branch_chains(ops, labels)[2]] == [2, 3, 4]
    ops = program(obj("br", SPLIT, regs=["a", "b", "acc", "n"], inputs=["x", "y"],
                      outputs=["p"])).ops
    labels = sorted({int(op.target) for op in ops if op.klass == "branch"})
    chains = branch_chains(ops, labels)
    assert all(4 not in [int(x.addr) for x in run[1:]] for run in chains.values())


@pytest.mark.parametrize("body", [CHAIN, SPLIT], ids=["chain", "label-inside"])
def test_branch_chains_agree_with_reference(body):
    agents = 21
    rng = np.random.default_rng(4)
    inj = [[("x", rng.integers(-3, 4, (agents, 4))), ("y", rng.integers(-3, 4, (agents, 4)))]
           for _ in range(6)]
    ref, lanes = vmbuild.run_engines(_net(body), 6, inj, agents=agents,
                                     engines=("reference", "lanes"))
    D.assert_same(ref, lanes)
