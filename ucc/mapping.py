"""``ucc map NET.yaml``: what a network needs of the chip.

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

import click

from .cli import chip_option, diag_format_option, guarded, load_chip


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
    from vm.sim import Simulation
    sim = Simulation(net, agents=1, engine="reference")
    period = net.gating.period
    sim.run(period)                                    # warm up one turn
    start = sim.engine.executed
    sim.run(period * turns)
    return (sim.engine.executed - start) / turns


@click.command("map")
@click.argument("net", type=click.Path())
@click.option("--turns", type=click.IntRange(1), default=None,
              help="Also count instructions executed per turn of the gating ring "
                   "(reference interpreter, one agent).")
@chip_option
@diag_format_option
@guarded
def map_cmd(net, turns, chip, diag_format):
    """Show the neurons, program sizes and neurocores a network NET.yaml needs."""
    from vm.loader import load_network
    prof = load_chip(chip) if chip else None
    network = load_network(net, prof)
    prof = network.profile
    uses = usage(network)
    per = cores_per_population(uses, prof)
    click.echo(f"{net}: {sum(u.neurons for u in uses)} neurons in {len(uses)} populations, "
               f"chip profile {prof.name}")
    click.echo(f"{'population':<12}{'program':<18}{'neurons':>8}{'words':>7}{'regs':>6}"
               f"{'cycles':>8}{'cores':>7}")
    for u in uses:
        click.echo(f"{u.name:<12}{u.program:<18}{u.neurons:>8}{u.words:>7}{u.registers:>6}"
                   f"{u.cycles:>8}{per[u.name]:>7}")
    programs = {u.program: u.words for u in uses}
    click.echo(f"distinct programs: {len(programs)}, {sum(programs.values())} words")
    click.echo(f"neurocores: {sum(per.values())} with one population per core set "
               f"(as Lava maps processes), {cores_packed(uses, prof)} packed; the chip has "
               f"{prof.cores_per_chip}")
    if turns:
        if network.gating is None:
            raise click.UsageError("--turns needs a network with a 'gating' section")
        ipt = instructions_per_turn(network, turns)
        click.echo(f"instructions executed per turn of the ring (mean of {turns}): {ipt:,.0f}")
