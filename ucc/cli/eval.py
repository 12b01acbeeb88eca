"""``ucc eval POLICY.json...``: greedy play of ucc-policy/1 files in a CartPole env.

Each policy plays ``--trials`` episodes greedily (ties at random) through
:func:`ucc.baseline.evaluate.evaluate`, every policy from the same seed (so the same
start states); it is *solved* when its mean score reaches the environment's
``reward_threshold`` (195 for CartPole-v0: the paper's criterion over 100 trials; 475
for v1).  A folder argument stands for every ``*.json`` in it.  All files are read and
validated before anything is played; a bad file is reported by name (E0910: cannot
read it, E0920: not a ucc-policy/1 file) and the exit status is 1.  docs/env.md.
"""
from __future__ import annotations

import json
from pathlib import Path

import click

from ..diag import Diagnostic, Span
from . import (CONTEXT, UserError, check_stdin_filename, guarded, input_name, read_source,
               stdin_filename_option)

ENVS = ("CartPole-v0", "CartPole-v1", "ucc/CartPole-v0", "ucc/CartPole-v1")


def policy_files(args) -> tuple[list[str], list[Diagnostic]]:
    """Expand folders into their *.json files (sorted); report empty folders."""
    files, diags = [], []
    for a in args:
        p = Path(a)
        if p.is_dir():
            found = sorted(str(f) for f in p.glob("*.json") if f.is_file())
            if not found:
                diags.append(Diagnostic("error", "E0920",
                                        f"{a}: no *.json policy files in this folder"))
            files.extend(found)
        else:
            files.append(a)
    return files, diags


def load_policy(path: str, stdin_filename: str | None = None):
    """Read and validate one policy file (``-``: stdin); raises UserError with a
    diagnostic."""
    from ..policyfile import PolicyError, validate
    text = read_source(path, stdin_filename)        # E0910: missing, folder, not UTF-8
    path = input_name(path, stdin_filename)
    try:
        d = json.loads(text)
    except json.JSONDecodeError as e:
        raise UserError([Diagnostic("error", "E0920", f"not valid JSON: {e.msg}",
                                    Span(path, e.lineno, e.colno))]) from None
    except RecursionError:
        raise UserError([Diagnostic("error", "E0920",
                                    f"{path}: JSON nested too deeply")]) from None
    except ValueError as e:                         # an integer of thousands of digits
        raise UserError([Diagnostic("error", "E0920",
                                    f"{path}: not a policy (an integer of thousands of "
                                    f"digits: {str(e)[:60]})")]) from None
    try:
        policy = validate(d, path)
        from ..discretization import of_policy
        try:
            of_policy(policy)                       # a known name; paper: its edges
        except ValueError as e:
            raise PolicyError(f"{path}: {e}") from None
        return policy
    except PolicyError as e:
        raise UserError([Diagnostic("error", "E0920", str(e), None,
                                    ["a ucc-policy/1 file: {\"format\": \"ucc-policy/1\", "
                                     "\"features\": [\"theta\", \"theta_dot\"], \"edges\": "
                                     "[[5 numbers], [11 numbers]], \"q\": [[72 numbers], "
                                     "[72 numbers]]} (docs/env.md)"])]) from None


def reward_threshold(env_id: str) -> float:
    import gymnasium as gym
    import ucc.envs
    ucc.envs.register()
    return float(gym.spec(env_id).reward_threshold)


@click.command("eval", context_settings=CONTEXT)
@click.argument("policies", nargs=-1, required=True, metavar="POLICY.json...",
                type=click.Path(allow_dash=True))
@click.option("--trials", type=click.IntRange(1, 1_000_000), default=100, show_default=True,
              help="Episodes per policy.")
@click.option("--seed", type=click.IntRange(0, None), default=0, show_default=True,
              help="Seeds the environment (the same start states for every policy) and "
                   "the tie-breaking.")
@click.option("--env", "env_id", type=click.Choice(ENVS), default="CartPole-v0",
              show_default=True,
              help="gymnasium's CartPole, or ucc/...: the VM running programs/cartpole.uc.")
@click.option("--format", "diag_format", type=click.Choice(["text", "json"]), default="text",
              show_default=True, help="Results as text or as JSON (ucc-eval/1) on stdout; "
                                      "diagnostics as text on stderr or one JSON document "
                                      "on stdout (docs/diagnostics.md).")
@stdin_filename_option
@guarded
def eval_cmd(policies, trials, seed, env_id, diag_format, stdin_filename):
    """Play each POLICY.json (ucc-policy/1) greedily and report mean/min/max scores.

    A folder stands for every *.json inside it; '-' reads one from stdin. A policy is solved when its mean
    score reaches the environment's reward threshold (195 for CartPole-v0 over 100
    trials: the paper's criterion; 475 for CartPole-v1). Exit status 1 if any file
    is not a readable ucc-policy/1 file (nothing is played then).
    """
    check_stdin_filename(policies, stdin_filename)
    files, diags = policy_files(policies)
    loaded = []
    for f in files:
        try:
            loaded.append((input_name(f, stdin_filename), load_policy(f, stdin_filename)))
        except UserError as e:
            diags.extend(e.diagnostics)
    if diags:
        raise UserError(diags)
    from ..baseline.evaluate import evaluate
    threshold = reward_threshold(env_id)
    text = diag_format == "text"
    if text:
        click.echo(f"{env_id}: {trials} trials per policy, seed {seed}, "
                   f"solved = mean >= {threshold:g}")
    results = []
    width = max(len(f) for f, _ in loaded)
    for f, pol in loaded:
        ev = evaluate(pol, trials=trials, seed=seed, env_id=env_id)
        r = {"file": f, "trials": trials, "mean": ev.mean, "min": int(min(ev.scores)),
             "max": int(max(ev.scores)), "solved": ev.mean >= threshold,
             "discretization": pol.discretization}
        results.append(r)
        if text:
            click.echo(f"{f:<{width}}  mean {r['mean']:7.2f}  min {r['min']:4d}  "
                       f"max {r['max']:4d}  {'solved' if r['solved'] else 'not solved'}")
    n_solved = sum(r["solved"] for r in results)
    mean_of_means = sum(r["mean"] for r in results) / len(results)
    if text:
        n = len(results)
        click.echo(f"{n} polic{'y' if n == 1 else 'ies'}: {n_solved} solved "
                   f"({100.0 * n_solved / n:.0f}%), mean of means {mean_of_means:.2f}")
    else:
        click.echo(json.dumps({
            "format": "ucc-eval/1", "env": env_id, "trials": trials, "seed": seed,
            "reward_threshold": threshold, "policies": results,
            "summary": {"policies": len(results), "solved": n_solved,
                        "mean_of_means": mean_of_means}}, indent=1))
