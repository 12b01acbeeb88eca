"""``ucc run NET.yaml``: run a network in the VM.

Exit 0 on success; 1 on a bad network file or a run-time fault (overflow under
--strict, a program over its cycle budget), with a diagnostic naming population,
neuron, program line and step; 2 on bad usage; 141 when the reader of stdout went away
(``| head -1``).  Every file (--out, --save-policy) is written before the summary is
printed, so a closed stdout loses only the rest of the summary.
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import click
import numpy as np

from vm.faults import VMFault
from vm.spec import MAX_AGENTS

from ..diag import Diagnostic, Span
from . import (CONTEXT, check_stdin_filename, chip_option_with, complete_network,
               diag_format_option, emit, guarded, include_option,
               stdin_filename_option, stdout_closed)
from .network import load_net

PROGRESS_MIN_UPDATES = 2_000_000      # show a progress bar when steps*agents*neurons exceeds
PROBE_NOTE_BYTES = 256 << 20          # state the probes' memory on stderr from this size on
OUT_FILES = ("probes.npz", "weights.npz", "summary.json")     # what --out DIR holds


def _fault_diag(f: VMFault, sim) -> Diagnostic:
    ps = sim.state.pops[f.pop]
    loc = ps.prog.obj.source_map[f.addr] if 0 <= f.addr < len(ps.prog.obj.source_map) \
        else None
    span = Span(loc.file, loc.line, loc.col) if loc else None
    if span is not None:
        from ..diag import SOURCES
        text = ps.prog.obj.source_line(f.addr)
        if text is not None:
            SOURCES.supply(loc.file, loc.line, text)
    code = {"overflow": "E1501", "cycles": "E1502", "port": "E1503"}[f.kind]
    return Diagnostic("error", code,
                      f"run-time fault: {f.detail} in population '{f.pop}' neuron "
                      f"{f.neuron} (agent {f.agent}) at step {f.step}", span,
                      [f"program {ps.prog.path}, word {f.addr}: {f.where}" if f.addr >= 0
                       else f.where])


@click.command("run", context_settings=CONTEXT)
@click.argument("net", metavar="NET.yaml", type=click.Path(allow_dash=True),
                shell_complete=complete_network)
@click.option("--steps", type=click.IntRange(0), default=None,
              help="Time steps to run (default: 'steps' in the file).")
@click.option("--updates", type=click.IntRange(0), default=None,
              help="Turns of the gating ring to run (steps = updates x gating.period).")
@click.option("--seed", type=click.IntRange(0), default=None,
              help="Seed S; agent k gets S+k (default: 'seed' in the file, else 0).")
@click.option("--agents", type=click.IntRange(1, MAX_AGENTS), default=None,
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
@click.option("--probe", "probes", multiple=True, metavar="POP.REG|CONN.VAR[@N]",
              help="Record a register or port every step, or a connection's weights (w), "
                   "tags (t), delays (d) or traces (x1, x2, y1..y3) every N steps "
                   "(repeatable).")
@click.option("--probe-memory", "probe_memory", type=click.FloatRange(0, min_open=True),
              default=8.0, show_default=True, metavar="GIB",
              help="Refuse a run whose probes would hold more than this many GiB.")
@click.option("--trace", is_flag=True, help="Print every instruction, register write and "
              "spike per step, with source lines (reference engine).")
@click.option("--strict", is_flag=True, help="Stop at the first overflow event, or at a "
              "value outside an input port's declared range.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Write probes.npz, weights.npz and summary.json here.")
@click.option("--progress/--no-progress", default=None,
              help="Progress bar (default: on for long runs on a terminal).")
@chip_option_with("Chip profile (default: 'profile' in the file, else loihi2).")
@click.option("--save-policy", "save_policy", metavar="P", default=None, type=click.Path(),
              help="After the run, write each agent's Q-table as a ucc-policy/1 file: P "
                   "itself for one agent, P/seed-<S>.json for several.")
@click.option("--policy", "policy", metavar="P.json", default=None,
              type=click.Path(dir_okay=False),
              help="Before the run, load this ucc-policy/1 Q-table into the network's "
                   "policy connection (for inference networks).")
@include_option
@stdin_filename_option
@diag_format_option
@guarded
def run(net, steps, updates, seed, agents, engine, probes, probe_memory, trace, strict,
        out_dir, progress, chip, save_policy, policy, include_dirs, stdin_filename,
        diag_format):
    """Run the network NET.yaml in the VM and print a summary.

    NET may be '-' (stdin) or a built-in network named without its folder ('ucc run
    qlearn': `ucc list` shows them); an existing path wins.
    """
    from vm.probes import ProbeError
    from vm.sim import Simulation

    from ..profile import load_profile

    if steps is not None and updates is not None:
        raise click.UsageError("give --steps or --updates, not both")
    if trace and engine not in ("auto", "reference"):
        raise click.UsageError("--trace prints the reference interpreter's execution; "
                               "use --engine reference")
    check_stdin_filename([net], stdin_filename)
    network = load_net(net, "run", stdin_filename, load_profile(chip) if chip else None,
                       include_dirs)
    net = network.file                # the file read: a built-in's path, stdin's name
    if updates is not None:
        if network.gating is None:
            raise _user(f"{net}: --updates needs a 'gating' section (population and "
                        f"period of the gating ring)")
        steps = updates * network.gating.period
    if steps is None:
        steps = network.steps
        if not steps:
            raise _user(f"{net}: no run length: give --steps or --updates, or set 'steps'")
    echo = _Echo(stop=out_dir is None and save_policy is None)
    try:
        sim = Simulation(network, agents=agents, seed=seed, engine=engine, strict=strict,
                         trace=echo if trace else None, probes=list(probes))
    except ProbeError as e:
        from ..diag import error
        raise error(e.code or "E1130", f"--probe: {e.message}", None, *e.notes) from None
    except KeyError as e:
        raise _user(f"--probe: {e.args[0]}") from None
    except RuntimeError as e:                  # vm.engines.compiled.CompilerUnavailable
        raise _user(f"--engine {engine}: {e} (the batched engine needs no compiler: "
                    f"--engine batched)") from None
    engine = sim.engine.name
    from vm.sim import fallback_note
    note = fallback_note(sim)
    if note:
        click.echo(note, err=True)
    if policy is not None:
        from vm.policy import load_policy
        load_policy(sim, network, policy)
    if save_policy is not None:                    # diagnose now, not after a long run
        from vm.policy import check_target, export_policies
        export_policies(sim, network, {})
        check_target(save_policy, sim.agents)
    sim.probe_limit = int(probe_memory * 2**30)
    sim.check_steps(steps)
    need = sim.check_probe_memory(steps)
    if need >= PROBE_NOTE_BYTES:
        click.echo(f"note: the probes of this run will hold {need / 2**20:,.0f} MiB",
                   err=True)
    if out_dir is not None:                        # diagnose now, not after a long run
        _out_dir(out_dir)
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
        emit([_fault_diag(fault, sim)], diag_format)
        sys.exit(1)
    # every file first: a reader of stdout that goes away (`| head -1`) loses nothing
    written = _write_out(net, sim, steps, dt, out_dir, engine) if out_dir is not None \
        else None
    names = None
    if save_policy is not None:
        from vm.policy import export_policies, save_policies
        meta = {"platform": "vm", "network": str(net), "engine": engine,
                "turns_requested": steps // network.gating.period if network.gating
                else None}
        names = save_policies(export_policies(sim, network, meta), save_policy)
    if echo.closed:
        stdout_closed()
    _summary(net, network, sim, steps, dt, engine)
    if written is not None:
        click.echo(f"wrote {Path(out_dir)}/" + ", ".join(written))
    if names is not None:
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


class _Echo:
    """click.echo for the output written while the run goes on (--trace).  When the
    reader of stdout goes away, the rest of that output is dropped; the run stops at once
    (exit 141) if it has no files to write (``stop``), else it runs on, writes its files,
    and then exits 141."""

    def __init__(self, stop: bool):
        self.stop = stop
        self.closed = False

    def __call__(self, message=None, **kw) -> None:
        if self.closed:
            return
        try:
            click.echo(message, **kw)
        except BrokenPipeError:
            if self.stop:
                raise
            self.closed = True
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())


def _out_dir(out_dir: str) -> Path:
    """The --out folder, made if missing; E0911 if it cannot be written."""
    from . import fail
    d = Path(out_dir)
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise fail("E0911", f"--out {out_dir}: cannot make the folder: "
                            f"{e.strerror or e}") from None
    if not os.access(d, os.W_OK | os.X_OK):
        raise fail("E0911", f"--out {out_dir}: the folder is not writable")
    return d


def _write_out(path, sim, steps, dt, out_dir, engine) -> list[str]:
    """Write --out DIR (docs/vm.md): each file atomically, summary.json last; a file of
    OUT_FILES that this run has nothing for is removed, so DIR describes this run only.
    Returns the names written."""
    import json

    from ..atomic import atomic_writer, write_atomic
    d = _out_dir(out_dir)
    neuron = sim.probe_arrays()
    arrays = dict(neuron)
    conn = sim.connection_probe_arrays()
    for k, (at, values) in conn.items():
        arrays[k] = values
        arrays[f"{k}.steps"] = at
    plastic = {cs.conn.name: cs.W for cs in sim.state.conns if cs.conn.plastic}
    written = []
    for name, content in (("probes.npz", arrays), ("weights.npz", plastic)):
        if content:
            with atomic_writer(d / name) as f:
                np.savez_compressed(f, **content)
            written.append(name)
        elif (d / name).is_file():
            (d / name).unlink()
    ov = sim.overflows()
    summary = {"network": str(path), "engine": engine, "steps": steps,
               "agents": sim.agents, "seed": sim.seed, "neurons": sim.net.neurons(),
               "seconds": dt, "overflows": {k: v.tolist() for k, v in ov.items()},
               "probes": {k: list(a.shape) for k, a in neuron.items()},
               "connection_probes": {
                   p.key: {"connection": p.conn, "var": p.var, "every": p.every,
                           "shape": list(conn[p.key][1].shape),
                           "dtype": str(conn[p.key][1].dtype)}
                   for p in sim.conn_probes}}
    write_atomic(d / "summary.json", json.dumps(summary, indent=1) + "\n")
    return written + ["summary.json"]


def _summary(path, network, sim, steps, dt, engine) -> None:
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
    for k, a in sim.probe_arrays().items():
        last = a[-1, 0] if len(a) else np.zeros(0)
        click.echo(f"probe {k}: shape {tuple(a.shape)}, last (agent 0): "
                   f"{np.array2string(last, max_line_width=100, threshold=20)}")
    every = {p.key: p.every for p in sim.conn_probes}
    for k, (at, values) in sim.connection_probe_arrays().items():
        last = values[-1, 0] if len(values) else np.zeros(0)
        often = "every step" if every[k] == 1 else f"every {every[k]} steps"
        click.echo(f"probe {k}: shape {tuple(values.shape)} ({often}), "
                   f"last (agent 0, step {int(at[-1]) if len(at) else '-'}): "
                   f"{np.array2string(last, max_line_width=100, threshold=20)}")

