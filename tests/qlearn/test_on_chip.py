"""Training runs entirely inside the VM: nothing on the host between steps.

The training network has no injections and no host hooks; one uninterrupted
``Simulation.run`` (no host code between steps) gives the same Q-table as a run that
stops after every step to read every register, and as ``ucc run --save-policy``.
"""
import json
from pathlib import Path

import numpy as np
from click.testing import CliRunner

from ucc.cli import main
from vm.loader import load_network
from vm.sim import Simulation

NET = Path(__file__).resolve().parents[2] / "programs" / "qlearn.yaml"
TURNS = 150


def test_training_needs_no_host(tmp_path):
    net = load_network(NET)
    assert not net.injects and not net.probes
    a = Simulation(net, agents=2, seed=5)
    a.run(9 * TURNS)                               # one call: the VM alone
    b = Simulation(net, agents=2, seed=5)
    for _ in range(9 * TURNS):                     # stop, look at everything, go on
        b.step()
        for name, ps in b.state.pops.items():
            for reg in ps.prog.reg_index:
                b.get(name, reg)
    assert np.array_equal(a.weights("qtable"), b.weights("qtable"))
    assert (a.weights("qtable") != -127).sum() > 0         # it did learn something
    r = CliRunner().invoke(main, ["run", str(NET), "--updates", str(TURNS), "--seed", "5",
                                  "--agents", "2", "--save-policy", str(tmp_path / "p")])
    assert r.exit_code == 0, r.output
    for k, seed in enumerate((5, 6)):
        pol = json.loads((tmp_path / "p" / f"seed-{seed}.json").read_text())
        assert np.array_equal(np.array(pol["q"]), a.weights("qtable")[k])
        assert pol["platform"] == "vm" and pol["updates"] == TURNS
        assert pol["early_stop"] is False
