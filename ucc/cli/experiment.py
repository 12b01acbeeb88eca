"""``ucc experiment``, ``ucc report``, ``ucc render``: the paper's grid of budgets x
platforms, its metrics, and episodes as GIFs (docs/experiment.md).  The work is done in
:mod:`ucc.experiment` (runner, executors, report, render)."""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import click

from ..experiment import runner
from ..experiment.runner import ExperimentError, Params
from . import (CONTEXT, check_stdin_filename, complete_network, diag_format_option, emit, fail,
               guarded, stdin_filename_option)
from .eval import ENVS, load_policy

PLOT = "pip install 'ucc[plot]'"


def needs_plot(module: str, what: str, *notes: str) -> None:
    """E0911 naming the ``plot`` extra when ``module`` (matplotlib, PIL) is missing."""
    import importlib
    try:
        importlib.import_module(module)
    except ImportError:
        package = {"PIL": "pillow"}.get(module, module)
        raise fail("E0911", f"{what} needs {package}, which is not installed: {PLOT}",
                   *notes) from None


@click.command("experiment", context_settings=CONTEXT)
@click.option("--agents", type=int, default=100, show_default=True,
              help="Agents per platform and budget; agent k has seed S+k.")
@click.option("--budgets", default="10000:100000:10000", show_default=True,
              help="Training budgets in updates: START:STOP:STEP (inclusive) or a comma "
                   "list.")
@click.option("--platform", "platforms", default="vm,cpu", show_default=True,
              help="Comma list of vm (the circuit in the compiled VM) and cpu (the float64 "
                   "baseline).")
@click.option("--out", "out_dir", default="runs/experiment", show_default=True,
              type=click.Path(file_okay=False),
              help="Folder for experiment.json, agents.csv and policies/.")
@click.option("--workers", type=int, default=None,
              help="Worker processes (default: all cores; 1 = in this process).")
@click.option("--seed", type=int, default=0, show_default=True, help="First seed S.")
@click.option("--trials", type=int, default=100, show_default=True,
              help="Greedy evaluation episodes per agent in CartPole-v0.")
@click.option("--discretization", type=click.Choice(["paper", "tuned", "narrow"]),
              default="paper",
              show_default=True,
              help="The state bucketing of both platforms (docs/baseline.md): the paper's "
                   "source's round() bins, or the edges tuned on the float baseline.")
@click.option("--network", default=None, type=click.Path(), shell_complete=complete_network,
              help="The VM's Q-learning network (default: the discretization's, "
                   "programs/qlearn.yaml or programs/qlearn-tuned.yaml).")
@click.option("--seeding", type=click.Choice(runner.SEEDINGS), default="paired",
              show_default=True,
              help="paired: agent k has seed S+k at every budget; independent: the i-th "
                   "budget's agents have seeds S+i*agents+k (docs/experiment.md).")
@click.option("--ties", type=click.Choice(["random", "left"]), default="random",
              show_default=True,
              help="How greedy evaluation breaks a tie of the two Q-values: a coin, or "
                   "always action 0 (push left, numpy.argmax's choice).")
@click.option("--cpu", "cpu_switches", multiple=True, metavar="KEY=VALUE",
              help="A CPU baseline switch (repeatable): " + ", ".join(
                  f"{k}={'on|off' if v == 'bool' else '|'.join(v)}"
                  for k, v in runner.CPU_SWITCHES.items()) + " (docs/baseline.md).")
@click.option("--chunk", type=int, default=20, show_default=True,
              help="VM agents per task (one compiled Simulation).")
@click.option("--executor", type=click.Choice(["local", "dask"]), default="local",
              show_default=True, help="A local process pool, or a dask cluster.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="The dask scheduler (tcp://host:8786) for --executor dask.")
@click.option("--progress/--no-progress", default=None,
              help="A progress bar on stderr (default: when stderr is a terminal).")
@diag_format_option
@guarded
def experiment_cmd(agents, budgets, platforms, out_dir, workers, seed, trials,
                   discretization, network, seeding, ties, cpu_switches, chunk, executor,
                   scheduler, progress, diag_format):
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
        cores = os.cpu_count() or 1
        if workers is not None and workers > runner.MAX_WORKERS_PER_CORE * cores and \
                executor == "local":
            raise ExperimentError(f"--workers {workers}: more than "
                                  f"{runner.MAX_WORKERS_PER_CORE} worker processes per core "
                                  f"({cores} cores here) only slows the run down")
        if agents > runner.MAX_AGENTS:
            raise ExperimentError(f"--agents {agents:,}: at most {runner.MAX_AGENTS:,} "
                                  f"agents per platform and budget")
        if executor == "dask" and not scheduler:
            raise ExperimentError("--executor dask needs --scheduler ADDRESS")
        if executor == "local" and scheduler:
            raise ExperimentError("--scheduler is for --executor dask")
        discretization = runner.parse_discretization(discretization)
        network = network or runner.NETWORKS[discretization]
        params = Params(agents=agents, budgets=runner.parse_budgets(budgets),
                        platforms=runner.parse_platforms(platforms), seed=seed,
                        trials=trials, network=network, discretization=discretization,
                        seeding=seeding, ties=ties,
                        cpu=runner.parse_cpu_switches(cpu_switches))
        runner.resolve_network(network)
        fingerprint = None
        if "vm" in params.platforms:
            runner.check_network(network, discretization)
            fingerprint = runner.network_fingerprint(network)    # its diagnostics, first
        if "vm" in params.platforms:
            from vm.engines.compiled import compiler
            compiler()                                  # a C compiler, before any work
        client = None
        if executor == "dask":
            from ..experiment.executors import connect_dask
            client = connect_dask(scheduler)
        out = Path(out_dir)
        done_rows, lock = runner.prepare(out, params, fingerprint)
    except ExperimentError as e:
        raise fail("E0930", str(e)) from None
    except RuntimeError as e:                           # vm.engines.compiled.CompilerUnavailable
        raise fail("E0930", f"--platform vm: {e}") from None

    try:
        _run(params, out, done_rows, workers, executor, scheduler, client, chunk, progress)
    finally:
        lock.release()


def _run(params, out, done_rows, workers, executor, scheduler, client, chunk, progress):
    """Train and judge what ``done_rows`` lacks, appending to OUT/agents.csv."""
    done = {(r["platform"], r["budget"], r["seed"]) for r in done_rows}
    total = (len(params.platforms) * len(params.budgets) + 1) * params.agents
    n_workers = workers or (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
                            else os.cpu_count() or 1)
    threads = 1 if (executor == "dask" or n_workers > 1) else 0
    tasks = runner.plan(params, done, out, vm_chunk=chunk, threads=threads)
    todo = sum(len(t.seeds) for t in tasks)
    click.echo(f"{out}: {total} agents ({', '.join(params.platforms)} x "
               f"{len(params.budgets)} budgets x {params.agents}, and the random policy; "
               f"discretization {params.discretization}"
               + "".join(f", {k} {v}" for k, v in (("seeding", params.seeding),
                                                  ("ties", params.ties)) if v != Params.__dataclass_fields__[k].default)
               + "".join(f", cpu {k}={runner.switch_text(v)}" for k, v in params.cpu.items())
               + "), "
               f"{total - todo} done, "
               f"{todo} to do in {len(tasks)} tasks on "
               + (f"{n_workers} worker{'s' if n_workers > 1 else ''}" if executor == "local"
                  else f"dask {scheduler}"), err=True)
    if not tasks:
        click.echo(f"nothing to do; `ucc report {out}`", err=True)
        return
    from tqdm import tqdm
    show = progress if progress is not None else sys.stderr.isatty()
    from ..experiment.executors import dask as dask_exec, local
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


@click.command("report", context_settings=CONTEXT)
@click.argument("folder", type=click.Path(file_okay=False))
@click.option("--md", "md_path", default=None, type=click.Path(dir_okay=False),
              help="Write the table here "
              "(default FOLDER/report.md).")
@click.option("--figure", "fig_path", default=None, type=click.Path(dir_okay=False),
              help="Write the Fig. 5-like PNG here (default FOLDER/figures/fig5.png).")
@click.option("--no-figures", is_flag=True, help="Only the table.")
@click.option("--against", "against", default=None, type=click.Path(file_okay=False),
              metavar="BASE",
              help="Add the differences from experiment folder BASE per platform and "
                   "budget (success rate with Fisher's exact p, all-agent mean with a "
                   "bootstrap interval).")
@click.option("--drop-bad-rows", is_flag=True,
              help="Leave out rows of agents.csv that are not valid (repeated agents, "
                   "garbage), with a warning naming each line, instead of refusing.")
@diag_format_option
@guarded
def report_cmd(folder, md_path, fig_path, no_figures, against, drop_bad_rows, diag_format):
    """The paper's metrics per platform and budget from FOLDER/agents.csv: a Markdown
    table (stdout and FOLDER/report.md) beside the paper's numbers, and Fig. 5-like
    PNG panels with 95% intervals."""
    from ..experiment.report import report
    if not no_figures:
        needs_plot("matplotlib", "ucc report's figures",
                   "--no-figures writes only the table, without matplotlib")
    dropped: list | None = [] if drop_bad_rows else None
    try:
        text = report(Path(folder), Path(md_path) if md_path else None,
                      Path(fig_path) if fig_path else None, figures=not no_figures,
                      against=Path(against) if against else None, dropped=dropped)
    except ExperimentError as e:
        raise fail("E0930", str(e),
                   "" if drop_bad_rows else "--drop-bad-rows leaves such rows out, "
                                            "with a warning for each") from None
    except OSError as e:
        raise fail("E0930", f"{e.filename or folder}: cannot write: {e.strerror or e}") \
            from None
    if dropped:
        from ..diag import Diagnostic, Span
        csv_path = str(Path(folder) / "agents.csv")
        emit([Diagnostic("warning", "W0931", f"row left out: {reason}", Span(csv_path, line, 1))
              for line, reason in dropped], diag_format)
    click.echo(text)


@click.command("render", context_settings=CONTEXT)
@click.argument("policy_path", metavar="POLICY.json", type=click.Path(allow_dash=True))
@click.option("-o", "--out", "out_path", required=True, type=click.Path(dir_okay=False),
              help="The GIF to write.")
@click.option("--env", "env_id", type=click.Choice(ENVS), default="CartPole-v0",
              show_default=True, help="gymnasium's CartPole or the VM's ucc/CartPole.")
@click.option("--random", "random_fraction", type=click.FloatRange(0.0, 1.0), default=0.0,
              show_default=True, help="Fraction of actions replaced by random ones.")
@click.option("--seed", type=click.IntRange(0, None), default=0, show_default=True,
              help="Seeds the start state, ties and random actions.")
@click.option("--max-steps", type=click.IntRange(1, None), default=None,
              help="Stop after this many steps (default: the environment's limit).")
@click.option("--fps", type=click.IntRange(1, 50), default=50, show_default=True)
@click.option("--scale", type=click.FloatRange(0.1, 2.0), default=0.5, show_default=True,
              help="Frame size relative to the environment's 600 x 400.")
@stdin_filename_option
@diag_format_option
@guarded
def render_cmd(policy_path, out_path, env_id, random_fraction, seed, max_steps, fps, scale,
               stdin_filename, diag_format):
    """Write an animated GIF of one episode of POLICY.json ('-': stdin; greedy, ties at
    random)."""
    from ..experiment.render import episode_frames, save_gif
    check_stdin_filename([policy_path], stdin_filename)
    policy = load_policy(policy_path, stdin_filename)
    out = Path(out_path)
    if out.suffix.lower() != ".gif":
        raise fail("E0911", f"-o {out_path}: the output must be a .gif file")
    if not out.parent.exists() and str(out.parent):
        raise fail("E0911", f"-o {out_path}: no such folder '{out.parent}'")
    needs_plot("PIL", "ucc render")
    frames, score = episode_frames(policy, env_id, seed, random_fraction, max_steps)
    try:
        save_gif(frames, out, fps=fps, scale=scale,
                 label=f"{env_id}  random {random_fraction:g}  " if random_fraction else
                 f"{env_id}  ")
    except OSError as e:
        raise fail("E0911", f"-o {out_path}: cannot write: {e.strerror or e}") from None
    click.echo(f"{out}: {len(frames)} frames, score {score} ({env_id}, random actions "
               f"{random_fraction:g}, seed {seed})")
