"""Both networks of the circuit run identically on every engine (the ``engine``
fixture) and the reference, long enough to cover failures, resets, exploration and
weight writes."""
import functools
from pathlib import Path

import numpy as np
import pytest

from vm.loader import load_network
from vm.sim import Simulation

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"
RUNS = [("qlearn.yaml", 9 * 60), ("qlearn-exact.yaml", 9 * 60), ("qlearn-fresh.yaml", 9 * 60),
        ("qlearn-infer.yaml", 4 * 120)]


def final_state(name, steps, engine):
    net = load_network(PROGRAMS / name)
    sim = Simulation(net, agents=2, seed=21, engine=engine)
    if name == "qlearn-infer.yaml":          # a random Q-table, some ties
        rng = np.random.default_rng(3)
        sim.set_weights("qtable", rng.integers(-3, 3, (2, 72)))
    sim.run(steps)
    return sim.snapshot()


@functools.cache
def reference_state(name, steps):
    """The reference's run, once per network: the oracle of every engine's test (the
    reference's own test checks this run)."""
    return final_state(name, steps, "reference")


@pytest.mark.parametrize("name,steps", RUNS)
def test_engines_agree_with_reference(name, steps, engine):
    a = reference_state(name, steps)
    b = a if engine == "reference" else final_state(name, steps, engine)
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    if name != "qlearn-infer.yaml":
        assert np.any(a["qtable.W"] != -127)           # weights were written
