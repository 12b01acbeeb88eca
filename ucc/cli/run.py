"""``ucc run NET.yaml``: run a network in the VM.

Exit 0 on success; 1 on a bad network file or a run-time fault (overflow under
--strict, a program over its cycle budget), with a diagnostic naming population,
neuron, program line and step; 2 on bad usage.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import click
import numpy as np

from vm.faults import VMFault

from ..diag import Diagnostic, Span, render_all
from . import CONTEXT, diag_format_option, guarded

PROGRESS_MIN_UPDATES = 2_000_000      # show a progress bar when steps*agents*neurons exceeds


def _fault_diag(f: VMFault, sim) -> Diagnostic:
    ps = sim.state.pops[f.pop]
    loc = ps.prog.obj.source_map[f.addr] if f.addr < len(ps.prog.obj.source_map) else None
    span = Span(loc.file, loc.line, loc.col) if loc else None
    if span is not None:
        from ..diag import SOURCES
        text = ps.prog.obj.source_line(f.addr)
        if text is not None:
            SOURCES.supply(loc.file, loc.line, text)
    code = "E1501" if f.kind == "overflow" else "E1502"
    return Diagnostic("error", code,
                      f"run-time fault: {f.detail} in population '{f.pop}' neuron "
                      f"{f.neuron} (agent {f.agent}) at step {f.step}", span,
                      [f"program {ps.prog.path}, word {f.addr}: {f.where}"])


@click.command("run", context_settings=CONTEXT)
@click.argument("net", metavar="NET.yaml")
@click.option("--steps", type=click.IntRange(0), default=None,
              help="Time steps to run (default: 'steps' in the file).")
@click.option("--updates", type=click.IntRange(0), default=None,
              help="Turns of the gating ring to run (steps = updates x gating.period).")
@click.option("--seed", type=click.IntRange(0), default=None,
              help="Seed S; agent k gets S+k (default: 'seed' in the file, else 0).")
@click.option("--agents", type=click.IntRange(1), default=None,
              help="Independent agents run side by side (default: 'agents' in the file).")
@click.option("--engine", type=click.Choice(["auto", "reference", "batched", "compiled",
                                            "lanes"]),
              default="auto", show_default=True,
              help="auto: the fastest that works (lanes from 2 agents, with probes or learning, "
                   "else compiled, "
                   "else batched; reference with --trace); reference: the plain oracle; "
                   "batched: all agents on numpy arrays; compiled: the network as C, one "
                   "agent at a time; lanes: the network as C++, 16 agents per 512-bit vector "
                   "(int32 lanes; 8 where a value needs int64).")
@click.option("--probe", "probes", multiple=True, metavar="POP.REG",
              help="Record a register or port every step (repeatable).")
@click.option("--trace", is_flag=True, help="Print every instruction, register write and "
              "spike per step, with source lines (reference engine).")
@click.option("--strict", is_flag=True, help="Stop at the first overflow event.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Write probes.npz, weights.npz and summary.json here.")
@click.option("--progress/--no-progress", default=None,
              help="Progress bar (default: on for long runs on a terminal).")
@click.option("--chip", metavar="FILE_OR_NAME", default=None,
              help="Chip profile (default: 'profile' in the file, else loihi2).")
@click.option("--save-policy", "save_policy", metavar="P", default=None,
              help="After the run, write each agent's Q-table as a ucc-policy/1 file: P "
                   "itself for one agent, P/seed-<S>.json for several.")
@click.option("--policy", "policy", metavar="P.json", default=None,
              type=click.Path(dir_okay=False),
              help="Before the run, load this ucc-policy/1 Q-table into the network's "
                   "policy connection (for inference networks).")
@diag_format_option
@guarded
def run(net, steps, updates, seed, agents, engine, probes, trace, strict, out_dir,
        progress, chip, save_policy, policy, diag_format):
    """Run the network NET.yaml in the VM and print a summary."""
    from vm.loader import load_network
    from vm.sim import Simulation

    from ..profile import load_profile

    if steps is not None and updates is not None:
        raise click.UsageError("give --steps or --updates, not both")
    if trace and engine not in ("auto", "reference"):
        raise click.UsageError("--trace prints the reference interpreter's execution; "
                               "use --engine reference")
    network = load_network(net, load_profile(chip) if chip else None)
    if updates is not None:
        if network.gating is None:
            raise _user(f"{net}: --updates needs a 'gating' section (population and "
                        f"period of the gating ring)")
        steps = updates * network.gating.period
    if steps is None:
        steps = network.steps
        if not steps:
            raise _user(f"{net}: no run length: give --steps or --updates, or set 'steps'")
    try:
        sim = Simulation(network, agents=agents, seed=seed, engine=engine, strict=strict,
                         trace=click.echo if trace else None, probes=list(probes))
    except KeyError as e:
        raise _user(f"--probe: {e.args[0]}") from None
    except RuntimeError as e:                  # vm.engines.compiled.CompilerUnavailable
        raise _user(f"--engine {engine}: {e}") from None
    engine = sim.engine.name
    if policy is not None:
        from vm.policy import load_policy
        load_policy(sim, network, policy)
    if save_policy is not None:                    # diagnose now, not after a long run
        from vm.policy import check_target, export_policies
        export_policies(sim, network, {})
        check_target(save_policy, sim.agents)
    work = steps * sim.agents * network.neurons()
    show = progress if progress is not None else \
        (work >= PROGRESS_MIN_UPDATES and sys.stderr.isatty() and not trace)
    t0 = time.perf_counter()
    fault = None
    try:
        if show:
            from tqdm import tqdm
            with tqdm(total=steps, unit="step", file=sys.stderr, dynamic_ncols=True) as bar:
                sim.run(steps, progress=bar.update)
        else:
            sim.run(steps)
    except VMFault as f:
        fault = f
    dt = time.perf_counter() - t0
    if fault is not None:
        click.echo(render_all([_fault_diag(fault, sim)], diag_format), err=True)
        sys.exit(1)
    _summary(net, network, sim, steps, dt, out_dir, engine)
    if save_policy is not None:
        from vm.policy import export_policies, save_policies
        meta = {"platform": "vm", "network": str(net), "engine": engine,
                "turns_requested": steps // network.gating.period if network.gating
                else None}
        names = save_policies(export_policies(sim, network, meta), save_policy)
        click.echo(f"wrote {len(names)} polic{'y' if len(names) == 1 else 'ies'}: "
                   + (names[0] if len(names) == 1 else f"{save_policy}/seed-*.json"))
    if network.policy and network.policy.get("rate"):
        from vm.policy import training_summary
        for line in training_summary(sim, network):
            click.echo(line)
        if save_policy is None:
            click.echo("(save the learned Q-tables with --save-policy P.json; judge them "
                       "with `ucc eval P.json`)")
    if network.policy and network.policy.get("score"):
        from vm.policy import episode_scores
        for line in episode_scores(sim, network):
            click.echo(line)


def _user(msg: str):
    from ..diag import error
    return error("E1130", msg)


def _summary(path, network, sim, steps, dt, out_dir, engine) -> None:
    n = network.neurons()
    updates = steps * sim.agents * n
    rate = updates / dt if dt > 0 else float("inf")
    click.echo(f"ran {path}: {steps} steps x {sim.agents} agent(s) x {n} neurons "
               f"({engine} engine) in {dt:.3f} s = {rate:,.0f} neuron-updates/s")
    ov = sim.overflows()
    if ov:
        click.echo("overflow events (total over agents):")
        for k, v in sorted(ov.items()):
            click.echo(f"  {k}: {int(v.sum())}")
    else:
        click.echo("overflow events: none")
    arrays = sim.probe_arrays()
    for k, a in arrays.items():
        last = a[-1, 0] if len(a) else np.zeros(0)
        click.echo(f"probe {k}: shape {tuple(a.shape)}, last (agent 0): "
                   f"{np.array2string(last, max_line_width=100, threshold=20)}")
    if out_dir is not None:
        d = Path(out_dir)
        d.mkdir(parents=True, exist_ok=True)
        if arrays:
            np.savez_compressed(d / "probes.npz", **arrays)
        plastic = {cs.conn.name: cs.W for cs in sim.state.conns if cs.conn.plastic}
        if plastic:
            np.savez_compressed(d / "weights.npz", **plastic)
        summary = {"network": str(path), "engine": engine, "steps": steps,
                   "agents": sim.agents, "seed": sim.seed, "neurons": n, "seconds": dt,
                   "overflows": {k: v.tolist() for k, v in ov.items()},
                   "probes": {k: list(a.shape) for k, a in arrays.items()}}
        (d / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
        click.echo(f"wrote {d}/" + ", ".join(
            x for x, c in (("probes.npz", arrays), ("weights.npz", plastic),
                           ("summary.json", True)) if c))

