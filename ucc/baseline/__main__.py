"""``python -m ucc.baseline`` — train, evaluate and sweep the CPU Q-learning baseline.

    python -m ucc.baseline train --seed 0 --updates 50000 [--clamp ...] -o policy.json
    python -m ucc.baseline evaluate policy.json [--trials 100 --seed 0]
    python -m ucc.baseline sweep --agents 20 --updates 50000 [--configs ...] [-o out.json]

Everything runs sequentially in one process (one core).
"""
from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from .evaluate import evaluate
from ..policyfile import PolicyError, read, write, write_json_atomic
from ..discretization import NAMES
from .qlearn import Config, theta_dot_edges, train

CONFIGS = {
    "float": {},
    "no-div8": {"div8": False},
    "clamp": {"clamp": True},
    "int_nearest": {"int_round": "nearest"},
    "int_floor": {"int_round": "floor"},
    "fixed_cartpole": {"fixed_cartpole": True},
    "lcg": {"lcg": True},
    "chip": {"clamp": True, "int_round": "nearest", "fixed_cartpole": True, "lcg": True},
    "chip_floor": {"clamp": True, "int_round": "floor", "fixed_cartpole": True, "lcg": True},
}
EVAL_SEED_BASE = 1_000_000


def _add_switches(ap):
    ap.add_argument("--no-div8", dest="div8", action="store_false",
                    help="plain alpha instead of alpha/8")
    ap.add_argument("--clamp", action="store_true")
    ap.add_argument("--int-round", choices=["nearest", "floor", "stochastic"], default=None)
    ap.add_argument("--fixed-cartpole", action="store_true")
    ap.add_argument("--lcg", action="store_true")
    ap.add_argument("--no-early-stop", dest="early_stop", action="store_false",
                    help="train the whole budget (no stop at an episode of 500)")
    ap.add_argument("--epsilon-score", choices=["running", "last"], default="running",
                    help="epsilon = alpha from the current episode's score or the last one's")
    ap.add_argument("--resets", choices=["gym", "chip"], default="gym",
                    help="gymnasium's reset draws or the on-chip CartPole's Q12 LCG draws")


def _add_discretization(ap):
    ap.add_argument("--discretization", choices=list(NAMES), default="tuned",
                    help="the state bucketing (ucc.discretization; default tuned)")


def _cfg(args) -> Config:
    return Config(updates=args.updates, div8=args.div8, clamp=args.clamp,
                  int_round=args.int_round, fixed_cartpole=args.fixed_cartpole, lcg=args.lcg,
                  early_stop=args.early_stop, epsilon_score=args.epsilon_score,
                  resets=args.resets, discretization=args.discretization)


def run_config(cfg: Config, agents: int, seed0: int = 0, trials: int = 100):
    rows = []
    for k in range(agents):
        r = train(cfg, seed0 + k)
        ev = evaluate(r.policy(), trials, seed=EVAL_SEED_BASE + seed0 + k)
        rows.append({"seed": seed0 + k, "updates": r.updates, "early_stop": r.early_stop,
                     "episodes": r.episodes, "mean": ev.mean, "solved": ev.solved})
    means = np.array([r["mean"] for r in rows])
    top = np.sort(means)[::-1][: max(1, agents // 2)]
    summary = {"config": cfg.label(), "switches": cfg.switches(), "budget": cfg.updates,
               "agents": agents, "success_rate": float(np.mean(means >= 195)),
               "mean_all": float(means.mean()), "mean_top50": float(top.mean()),
               "best": float(means.max()),
               "early_stops": int(sum(r["early_stop"] for r in rows))}
    return summary, rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m ucc.baseline", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("train", help="train one agent and write a ucc-policy/1 file")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--updates", type=int, default=50_000)
    _add_switches(t)
    _add_discretization(t)
    t.add_argument("-o", "--output", required=True)
    e = sub.add_parser("evaluate", help="play a policy greedily in CartPole-v0")
    e.add_argument("policy")
    e.add_argument("--trials", type=int, default=100)
    e.add_argument("--seed", type=int, default=0)
    s = sub.add_parser("sweep", help="train and evaluate many agents per configuration")
    s.add_argument("--agents", type=int, default=20)
    s.add_argument("--updates", type=int, nargs="+", default=[50_000])
    s.add_argument("--seed0", type=int, default=0)
    s.add_argument("--configs", nargs="+", default=list(CONFIGS), choices=list(CONFIGS))
    s.add_argument("--theta-edges", type=float, nargs=5, default=None,
                   help="5 pole-angle edges, rad (default: 6 equal bins over +-0.2095)")
    s.add_argument("--theta-dot-L", type=float, default=None,
                   help="angular-velocity edges linspace(-L, L, 11), rad/s (default 0.5)")
    s.add_argument("-o", "--output")
    _add_discretization(s)
    args = ap.parse_args(argv)

    if args.cmd == "train":
        r = train(_cfg(args), args.seed)
        write(args.output, r.policy())
        print(json.dumps({"updates": r.updates, "early_stop": r.early_stop,
                          "episodes": r.episodes, "best_score": r.best_score,
                          "seconds": round(r.seconds, 3)}))
        return 0
    if args.cmd == "evaluate":
        try:
            pol = read(args.policy)
        except PolicyError as err:
            print(f"error: {err}", file=sys.stderr)
            return 1
        print(json.dumps(evaluate(pol, args.trials, args.seed).to_json()))
        return 0
    out = {"command": " ".join(["python -m ucc.baseline"] + (argv or sys.argv[1:])),
           "results": []}
    for budget in args.updates:
        for name in args.configs:
            t0 = time.perf_counter()
            cfg = Config(updates=budget, discretization=args.discretization,
                         **CONFIGS[name])
            if args.theta_edges:
                cfg.theta_edges = list(args.theta_edges)
            if args.theta_dot_L:
                cfg.theta_dot_edges = theta_dot_edges(args.theta_dot_L)
            summary, rows = run_config(cfg, args.agents, args.seed0)
            summary["name"] = name
            summary["seconds"] = round(time.perf_counter() - t0, 1)
            print(json.dumps(summary), flush=True)
            out["results"].append({**summary, "agents_detail": rows})
            if args.output:
                write_json_atomic(args.output, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
