"""Run one neuron program of programs/ in the VM with given inputs (test helper)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from vm.loader import loads_network
from vm.sim import Simulation

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"


class Neuron:
    """A population of ``size`` neurons of one program, stepped with injected inputs."""

    def __init__(self, program: str, size: int = 1, params: dict | None = None,
                 init: dict | None = None, agents: int = 1, seed: int = 1,
                 engine: str = "batched"):
        lines = ["populations:", "  P:", f"    program: {program}", f"    size: {size}"]
        for key, vals in (("params", params), ("init", init)):
            if vals:
                lines.append(f"    {key}:")
                lines += [f"      {k}: {v}" for k, v in vals.items()]
        lines.append("connections: []")
        net = loads_network("\n".join(lines) + "\n", file=str(PROGRAMS / "_test.yaml"))
        self.sim = Simulation(net, agents=agents, seed=seed, engine=engine)

    def step(self, **inputs) -> dict[str, np.ndarray]:
        """Inject ``inputs`` (port -> scalar or (agents, size) array), run one step,
        return what was sent on every output port: port -> (agents, size) array, with
        a boolean mask under key ``port + '?'`` (True where a spike was sent)."""
        for port, v in inputs.items():
            self.sim.inject("P", port, np.broadcast_to(np.asarray(v, dtype=np.int64),
                                                       self.shape))
        self.sim.step()
        ps = self.sim.state.pops["P"]
        out = {}
        for name, k in ps.prog.outputs.items():
            out[name + "?"] = ps.sent[k].copy()
            out[name] = np.where(ps.sent[k], ps.out[k], 0)
        return out

    @property
    def shape(self):
        ps = self.sim.state.pops["P"]
        return (self.sim.agents, ps.pop.size)

    def reg(self, name: str) -> np.ndarray:
        return self.sim.get("P", name)
