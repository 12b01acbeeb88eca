"""``ucc experiment``: the paper's grid of budgets x platforms (docs/experiment.md)."""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import click

from ucc.cli import fail, guarded

from . import runner
from .runner import ExperimentError, Params

CODES = {"E0930": "bad experiment parameters or output folder"}


@click.command("experiment")
@click.option("--agents", type=int, default=100, show_default=True,
              help="Agents per platform and budget; agent k has seed S+k.")
@click.option("--budgets", default="10000:100000:10000", show_default=True,
              help="Training budgets in updates: START:STOP:STEP (inclusive) or a comma "
                   "list.")
@click.option("--platform", "platforms", default="vm,cpu", show_default=True,
              help="Comma list of vm (the circuit in the compiled VM) and cpu (the float64 "
                   "baseline).")
@click.option("--out", "out_dir", default="runs/experiment", show_default=True,
              help="Folder for experiment.json, agents.csv and policies/.")
@click.option("--workers", type=int, default=None,
              help="Worker processes (default: all cores; 1 = in this process).")
@click.option("--seed", type=int, default=0, show_default=True, help="First seed S.")
@click.option("--trials", type=int, default=100, show_default=True,
              help="Greedy evaluation episodes per agent in CartPole-v0.")
@click.option("--network", default="programs/qlearn.yaml", show_default=True,
              help="The VM's Q-learning network.")
@click.option("--chunk", type=int, default=20, show_default=True,
              help="VM agents per task (one compiled Simulation).")
@click.option("--executor", type=click.Choice(["local", "dask"]), default="local",
              show_default=True, help="A local process pool, or a dask cluster.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="The dask scheduler (tcp://host:8786) for --executor dask.")
@click.option("--progress/--no-progress", default=None,
              help="A progress bar on stderr (default: when stderr is a terminal).")
@guarded
def experiment_cmd(agents, budgets, platforms, out_dir, workers, seed, trials, network,
                   chunk, executor, scheduler, progress):
    """Train fresh agents for each budget on each platform, judge each in CartPole-v0,
    and append one row per agent to OUT/agents.csv (resumable: run the same command
    again after an interruption).  Summarise with `ucc report OUT`."""
    try:
        if agents < 1:
            raise ExperimentError(f"--agents {agents}: need at least one agent")
        if trials < 1:
            raise ExperimentError(f"--trials {trials}: need at least one trial")
        if seed < 0:
            raise ExperimentError(f"--seed {seed}: seeds are non-negative")
        if chunk < 1:
            raise ExperimentError(f"--chunk {chunk}: need at least one agent per task")
        if workers is not None and workers < 1:
            raise ExperimentError(f"--workers {workers}: need at least one worker")
        if executor == "dask" and not scheduler:
            raise ExperimentError("--executor dask needs --scheduler ADDRESS")
        if executor == "local" and scheduler:
            raise ExperimentError("--scheduler is for --executor dask")
        params = Params(agents=agents, budgets=runner.parse_budgets(budgets),
                        platforms=runner.parse_platforms(platforms), seed=seed,
                        trials=trials, network=network)
        runner.resolve_network(network)
        if "vm" in params.platforms:
            from vm.engines.compiled import compiler
            compiler()                                  # a C compiler, before any work
        client = None
        if executor == "dask":
            from .executors import connect_dask
            client = connect_dask(scheduler)
        out = Path(out_dir)
        done_rows = runner.prepare(out, params)
    except ExperimentError as e:
        raise fail("E0930", str(e)) from None
    except RuntimeError as e:                           # vm.engines.compiled.CompilerUnavailable
        raise fail("E0930", f"--platform vm: {e}") from None

    done = {(r["platform"], r["budget"], r["seed"]) for r in done_rows}
    total = (len(params.platforms) * len(params.budgets) + 1) * params.agents
    n_workers = workers or (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
                            else os.cpu_count() or 1)
    threads = 1 if (executor == "dask" or n_workers > 1) else 0
    tasks = runner.plan(params, done, out, vm_chunk=chunk, threads=threads)
    todo = sum(len(t.seeds) for t in tasks)
    click.echo(f"{out}: {total} agents ({', '.join(params.platforms)} x "
               f"{len(params.budgets)} budgets x {params.agents}, and the random policy), "
               f"{total - todo} done, "
               f"{todo} to do in {len(tasks)} tasks on "
               + (f"{n_workers} worker{'s' if n_workers > 1 else ''}" if executor == "local"
                  else f"dask {scheduler}"), err=True)
    if not tasks:
        click.echo(f"nothing to do; `ucc report {out}`", err=True)
        return
    from tqdm import tqdm
    show = progress if progress is not None else sys.stderr.isatty()
    from .executors import dask as dask_exec, local
    stream = local(tasks, n_workers) if executor == "local" else dask_exec(tasks, client)
    rec = runner.Record(out / "agents.csv")
    t0 = time.perf_counter()
    try:
        with tqdm(total=total, initial=total - todo, unit="agent", file=sys.stderr,
                  dynamic_ncols=True, disable=not show) as bar:
            for rows in stream:
                for r in rows:
                    key = (r["platform"], r["budget"], r["seed"])
                    if key in done:
                        continue
                    rec.append(r)
                    done.add(key)
                bar.update(len(rows))
    finally:
        rec.close()
        if client is not None:
            client.close()
    click.echo(f"done: {todo} agents in {time.perf_counter() - t0:.1f} s; "
               f"`ucc report {out}`", err=True)
