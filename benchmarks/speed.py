"""The speed targets, measured side by side in one run and printed as ratios.

    python -m benchmarks.speed            # targets 1, 2, 4, 5 (about a minute)
    python -m benchmarks.speed --full     # also target 3: the full reproduction (~15 min)

What a user compares ucc with is a plain tabular Q-learner in Python against
gymnasium's CartPole, written the usual way; this file carries its own copy
(:func:`plain_learner`) and measures it first, on the same machine, in the same run.
Every ucc figure is a whole command (start-up included), timed from outside.
Not a timed test: the machine is shared and noisy, so read the ratios.  Each figure,
the plain learner's included, is the best of ``--repeat`` runs (default 3), the same
treatment for both sides.
"""
from __future__ import annotations

import argparse
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
UCC = [sys.executable, "-m", "ucc.cli"]


def plain_learner(updates: int = 20000, seed: int = 0) -> float:
    """Tabular Q-learning of CartPole the usual way; returns updates per second."""
    import numpy as np
    from gymnasium.envs.classic_control.cartpole import CartPoleEnv
    env = CartPoleEnv()
    rng = np.random.default_rng(seed)
    th = np.linspace(-0.2095, 0.2095, 7)[1:-1]
    om = np.linspace(-0.5, 0.5, 11)
    q = np.full((72, 2), -127.0)

    def state(o):
        return int(np.digitize(o[2], th)) * 12 + int(np.digitize(o[3], om))

    obs, _ = env.reset(seed=seed)
    s, score = state(obs), 0
    t = time.perf_counter()
    for _ in range(updates):
        eps = max(0.1, min(1.0, 1.0 - math.log10((score + 1) / 25)))
        a = int(rng.integers(2)) if rng.random() < eps else int(np.argmax(q[s]))
        obs, _, term, _, _ = env.step(a)
        s2 = state(obs)
        r = -8.0 if term else 8.0
        target = r if term else r + 0.99 * q[s2].max()
        q[s, a] += eps * (target - q[s, a]) / 8
        score = 0 if term else score + 1
        if term:
            obs, _ = env.reset()
            s2 = state(obs)
        s = s2
    return updates / (time.perf_counter() - t)


def timed(cmd: list[str]) -> tuple[float, int]:
    """Wall seconds and peak resident KiB of a whole command."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    t = time.perf_counter()
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    dt = time.perf_counter() - t
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{r.stdout}{r.stderr}")
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return dt, max(peak, before)


def row(name: str, figure: str, ratio: float, need: float, unit: str = "x") -> None:
    ok = "met" if ratio >= need else "NOT met"
    print(f"{name:<58} {figure:>26}   {ratio:8.2f}{unit} (target {need:g}{unit}: {ok})")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--full", action="store_true", help="also run the full reproduction")
    ap.add_argument("--agents", type=int, default=10000)
    ap.add_argument("--updates", type=int, default=300, help="updates for the batched run")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs per figure")
    args = ap.parse_args()

    def best(f):
        return min(f() for _ in range(max(1, args.repeat)))

    net = str(ROOT / "programs" / "qlearn.yaml")
    print(f"machine: {os.cpu_count()} cores; load {os.getloadavg()[0]:.2f}")
    base = -best(lambda: -plain_learner())
    print(f"plain Python + gymnasium Q-learner: {base:,.0f} updates/s "
          f"({1e6 / base:.1f} us per update)\n")
    timed(UCC + ["run", net, "--updates", "10"])       # warm the caches: compiled engine,
    timed(UCC + ["run", net, "--updates", "1", "--agents", "16"])   # lanes engine
    # 1. batched training
    dt = best(lambda: timed(UCC + ["run", net, "--agents", str(args.agents), "--updates",
                                   str(args.updates)])[0])
    rate = args.agents * args.updates / dt
    row(f"1. {args.agents:,} agents x {args.updates} updates, whole `ucc run`",
        f"{rate:,.0f} agent-upd/s", rate / base, 100)
    # 5. memory of that run, measured alone
    r = subprocess.run(["/usr/bin/time", "-f", "%M", *UCC, "run", net, "--agents",
                        str(args.agents), "--updates", "2"], cwd=ROOT,
                       capture_output=True, text=True)
    try:
        kib = int(r.stderr.strip().splitlines()[-1])
        row(f"5. resident memory, {args.agents:,} agents", f"{kib / 1024:,.0f} MiB",
            2048 / (kib / 1024), 1)
    except (ValueError, IndexError):
        print("5. resident memory: /usr/bin/time is not available")
    # 2. one agent
    dt = best(lambda: timed(UCC + ["run", net, "--updates", "20000"])[0])
    rate = 20000 / dt
    row("2. one agent, 20,000 updates, whole `ucc run`", f"{rate:,.0f} upd/s",
        rate / base, 1)
    # 4. compiling programs/
    code = ("import glob,time;t=time.perf_counter();from ucc.frontend import compile_file;"
            "from ucc.profile import load_profile;p=load_profile();"
            "[compile_file(f,p) for f in glob.glob('programs/**/*.uc',recursive=True) "
            "if '/lib/' not in f];print(time.perf_counter()-t)")
    sec = best(lambda: float(subprocess.run([sys.executable, "-c", code], cwd=ROOT,
                                            capture_output=True, text=True,
                                            check=True).stdout.strip()))
    row("4. compile all of programs/ (fresh process)", f"{sec:.3f} s", 0.5 / sec, 1)
    # 3. the full reproduction
    if args.full:
        with tempfile.TemporaryDirectory() as d:
            dt, _ = timed(UCC + ["experiment", "--agents", "100", "--budgets",
                                 "10000:100000:10000", "--platform", "vm,cpu", "--out", d])
        row("3. full reproduction (100 agents x 10 budgets x 2)", f"{dt / 60:.1f} min",
            600 / dt, 1)
    else:
        print("3. full reproduction: not run (python -m benchmarks.speed --full)")


if __name__ == "__main__":
    main()
