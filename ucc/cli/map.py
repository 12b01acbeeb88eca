"""``ucc map NET.yaml``: the neurons, program sizes and neurocores a network needs
(the computation: :mod:`vm.mapping`)."""
from __future__ import annotations

import click

from vm.mapping import cores_packed, cores_per_population, instructions_per_turn, usage
from vm.spec import MAX_AGENTS, MAX_STEPS
from . import (CONTEXT, check_stdin_filename, chip_option, complete_network, diag_format_option,
               guarded, load_chip, stdin_filename_option)
from .network import load_net


@click.command("map", context_settings=CONTEXT)
@click.argument("net", metavar="NET.yaml", type=click.Path(allow_dash=True),
                shell_complete=complete_network)
@click.option("--turns", type=click.IntRange(1), default=None,
              help="Also count instructions executed per turn of the gating ring "
                   "(reference interpreter, one agent).")
@click.option("--agents", type=click.IntRange(1, MAX_AGENTS), default=None,
              help="Agents of the run the cost is given for (default: 'agents' in the file).")
@click.option("--steps", type=click.IntRange(0, MAX_STEPS), default=None,
              help="Steps of that run, for the probes' records (default: 'steps' in the file).")
@chip_option
@stdin_filename_option
@diag_format_option
@guarded
def map_cmd(net, turns, agents, steps, chip, stdin_filename, diag_format):
    """Show the neurons, program sizes and neurocores a network NET.yaml needs ('-':
    stdin; a built-in network by name: 'ucc map qlearn')."""
    check_stdin_filename([net], stdin_filename)
    network = load_net(net, "map", stdin_filename, load_chip(chip) if chip else None)
    net = network.file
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
    for line in cost_lines(network, agents or network.agents,
                           network.steps if steps is None else steps):
        click.echo(line)
    if turns:
        if network.gating is None:
            raise click.UsageError("--turns needs a network with a 'gating' section")
        ipt = instructions_per_turn(network, turns)
        click.echo(f"instructions executed per turn of the ring (mean of {turns}): {ipt:,.0f}")


def cost_lines(network, agents: int, steps: int) -> list[str]:
    """What a run of ``agents`` agents for ``steps`` steps costs (vm.cost, computed before
    anything is allocated; the same figures Simulation checks against the machine)."""
    from vm.cost import estimate, gib, machine_memory
    from vm.engines import ENGINES
    probes = list(network.probes)
    c = estimate(network, agents, steps, probes, list(network.connection_probes))
    have, where = machine_memory()
    out = [f"cost of a run of {agents:,} agent(s) x {steps:,} steps (estimated before "
           f"anything is allocated):",
           f"  synapses: {c.synapses:,} ({c.plastic_synapses:,} plastic)",
           f"  memory: {gib(c.state_per_agent)} per agent, {gib(c.shared)} shared by all, "
           f"{gib(c.probes)} of probe records",
           "  by engine: " + ", ".join(f"{e} {gib(c.total(e))}" for e in ENGINES)
           + f"; this machine allows {gib(have)} ({where})",
           "  generated source: " + ", ".join(
               f"{e} {c.code[e] / 1e3:,.0f} kB (about {c.compile_seconds(e):.1f} s to build)"
               for e in c.code)]
    big = [f"{what} {gib(n)}" for n, what in c.parts[:3] if n]
    if big:
        out.append("  largest: " + "; ".join(big))
    return out
