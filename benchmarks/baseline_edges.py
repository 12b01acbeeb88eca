"""Sweep of the bin edges for the CartPole Q-learning baseline (one core, sequential).

    python benchmarks/baseline_edges.py [--agents 40] [--updates 50000]

Seeds 10000.. are used here so the choice is not made on the measurement seeds (0..)
of ``python -m ucc.baseline sweep``.
"""
from __future__ import annotations

import argparse

import numpy as np

from ucc.baseline.evaluate import evaluate
from ucc.baseline.qlearn import DEFAULT_THETA_EDGES, Config, theta_dot_edges, train

THETA_SETS = {
    "uniform6": DEFAULT_THETA_EDGES,                      # 6 equal bins over +-0.2095
    # round() buckets over +-0.418, as digitize edges rounded to 6 places: the sweep
    # that led to the named `paper` discretization (ucc.discretization.PAPER, whose
    # bound is gymnasium's float32 0.41887903 and whose theta_dot is not a sweep of L);
    # kept as it was run, so benchmarks/results/baseline_edges_*.txt stay its output
    "muetsch": [round(v, 6) for v in np.linspace(-0.418, 0.418, 11)[1::2]],
}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--agents", type=int, default=40)
    ap.add_argument("--updates", type=int, default=50_000)
    ap.add_argument("--L", type=float, nargs="*", default=[0.5, 0.75, 1.0, 1.5, 2.0, 3.0])
    ap.add_argument("--modes", nargs="*", default=["float", "div8", "chip"])
    args = ap.parse_args()
    for mode in args.modes:
        chip = mode == "chip"
        for tname, te in THETA_SETS.items():
            for L in args.L:
                cfg = Config(updates=args.updates, theta_edges=list(te),
                             theta_dot_edges=theta_dot_edges(L))
                cfg.div8 = mode == "div8"
                if chip:
                    cfg.div8 = cfg.clamp = cfg.fixed_cartpole = cfg.lcg = True
                    cfg.int_round = "nearest"
                means = []
                for k in range(args.agents):
                    r = train(cfg, 10_000 + k)
                    means.append(evaluate(r.policy(), 100, seed=20_000 + k).mean)
                m = np.array(means)
                print(f"{mode:5s} theta={tname:8s} L={L:<5} "
                      f"success={np.mean(m >= 195):.2f} mean={m.mean():7.2f}", flush=True)


if __name__ == "__main__":
    main()
