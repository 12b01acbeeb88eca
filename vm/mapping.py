"""What a network needs of the chip (``ucc map NET.yaml``, :mod:`ucc.cli.map`).

Per population: neurons, program words, registers in use, worst-case cycles per step;
then the neurocores it occupies under the chip profile, two ways:

* ``per-population`` (the default, how Lava maps processes): every population gets
  cores of its own, as many as its neurons need;
* ``packed``: populations share cores (first fit, largest first) as long as a core's
  program memory, state memory and neuron count allow.

A core holds at most ``neurons_per_core`` neurons and ``core_state_words`` register
words (neurons x registers per neuron: the trade-off of Loihi 2's state memory), and
``core_program_words`` of program memory shared by the programs it hosts.

With ``--turns K`` it also runs the network for K turns of its gating ring in the
reference interpreter and reports the instructions executed per turn (for the training
network: per weight update).
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class PopUse:
    name: str
    program: str
    neurons: int
    words: int
    registers: int
    cycles: int


def usage(net) -> list[PopUse]:
    out = []
    for name, pop in net.populations.items():
        prog = pop.program
        regs = {getattr(op, k) for op in prog.ops for k in op.ins.operands
                if k in ("rd", "ra", "rb")}
        regs |= {r.index for r in prog.obj.registers}
        out.append(PopUse(name, prog.obj.name, pop.size, len(prog.obj.words),
                          max(regs) + 1 if regs else 0, prog.max_cycles))
    return out


def cores_per_population(uses: list[PopUse], prof) -> dict[str, int]:
    res = {}
    for u in uses:
        per_core = min(prof.neurons_per_core, prof.core_state_words // max(u.registers, 1))
        res[u.name] = max(1, math.ceil(u.neurons / per_core))
    return res


def cores_packed(uses: list[PopUse], prof) -> int:
    """First-fit decreasing over (neurons, state words, program words)."""
    cores: list[dict] = []
    for u in sorted(uses, key=lambda u: -u.neurons * max(u.registers, 1)):
        left = u.neurons
        while left:
            placed = False
            for c in cores:
                prog_words = c["words"] + (0 if u.program in c["programs"] else u.words)
                if prog_words > prof.core_program_words:
                    continue
                room = min(prof.neurons_per_core - c["neurons"],
                           (prof.core_state_words - c["state"]) // max(u.registers, 1))
                if room <= 0:
                    continue
                k = min(room, left)
                c["neurons"] += k
                c["state"] += k * max(u.registers, 1)
                c["words"] = prog_words
                c["programs"].add(u.program)
                left -= k
                placed = True
                break
            if not placed:
                cores.append({"neurons": 0, "state": 0, "words": 0, "programs": set()})
    return len(cores)


def instructions_per_turn(net, turns: int) -> float:
    from .sim import Simulation
    sim = Simulation(net, agents=1, engine="reference")
    period = net.gating.period
    sim.run(period)                                    # warm up one turn
    start = sim.engine.executed
    sim.run(period * turns)
    return (sim.engine.executed - start) / turns
