"""Both networks of the circuit run identically on the reference and batched engines,
long enough to cover failures, resets, exploration and weight writes."""
from pathlib import Path

import numpy as np
import pytest

from vm.loader import load_network
from vm.sim import Simulation

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"


@pytest.mark.parametrize("name,steps", [("qlearn.yaml", 9 * 60), ("qlearn-exact.yaml", 9 * 60),
                                        ("qlearn-fresh.yaml", 9 * 60),
                                        ("qlearn-infer.yaml", 4 * 120)])
def test_reference_and_batched_agree(name, steps):
    net = load_network(PROGRAMS / name)
    snaps = []
    for engine in ("reference", "batched"):
        sim = Simulation(net, agents=2, seed=21, engine=engine)
        if name == "qlearn-infer.yaml":          # a random Q-table, some ties
            rng = np.random.default_rng(3)
            sim.set_weights("qtable", rng.integers(-3, 3, (2, 72)))
        sim.run(steps)
        snaps.append(sim.snapshot())
    a, b = snaps
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    if name != "qlearn-infer.yaml":
        assert np.any(a["qtable.W"] != -127)           # weights were written
