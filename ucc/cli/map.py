"""``ucc map NET.yaml``: the neurons, program sizes and neurocores a network needs
(the computation: :mod:`ucc.mapping`)."""
from __future__ import annotations

import click

from ..mapping import cores_packed, cores_per_population, instructions_per_turn, usage
from . import (CONTEXT, check_stdin_filename, chip_option, complete_network, diag_format_option,
               guarded, load_chip, stdin_filename_option)
from .network import load_net


@click.command("map", context_settings=CONTEXT)
@click.argument("net", metavar="NET.yaml", type=click.Path(allow_dash=True),
                shell_complete=complete_network)
@click.option("--turns", type=click.IntRange(1), default=None,
              help="Also count instructions executed per turn of the gating ring "
                   "(reference interpreter, one agent).")
@chip_option
@stdin_filename_option
@diag_format_option
@guarded
def map_cmd(net, turns, chip, stdin_filename, diag_format):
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
    if turns:
        if network.gating is None:
            raise click.UsageError("--turns needs a network with a 'gating' section")
        ipt = instructions_per_turn(network, turns)
        click.echo(f"instructions executed per turn of the ring (mean of {turns}): {ipt:,.0f}")
