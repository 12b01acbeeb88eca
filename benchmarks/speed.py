"""The speed targets, measured side by side in one run and printed as ratios.

    python -m benchmarks.speed            # targets 1, 2, 4, 5 (about two minutes, both cores)
    python -m benchmarks.speed --full     # also target 3: the full reproduction (~5 min more)

What a user compares ucc with is a plain tabular Q-learner in Python against
gymnasium's CartPole, written the usual way; this file carries its own copy
(:func:`plain_learner`) and measures it in every round, on the same machine, in the
same run.
Every ucc figure is a whole command (start-up included), timed from outside.
Not a timed test: the machine is shared and noisy, so read the ratios.  The two ratio
targets are measured in ``--rounds`` rounds (default 5), each the plain learner, the
ucc runs back to back, and the plain learner again; a round's learner figure is the mean
of its two samples (at least their combined rate, so conservative), and a target's
ratio is the median of its rounds' ratios (printed with their range, and with how many
rounds fell short when the median meets the target), so a slow or fast spell of the
machine moves both sides.

Target 1 is a training run: 10,000 agents (on the lanes engine, which ``ucc run``
picks) for the paper's smallest training budget, 10,000 updates each (``--updates``).
The issue fixes the agents and that start-up counts, not the run's length: the length
is this benchmark's choice.  The same agents for 300 updates, where start-up and the
State's first touch are about 40% of the process, are printed beside it (``--short``)
and are not the target: see docs/engines.md, "Measuring target 1".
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


def row(name: str, figure: str, ratio: float, need: float, unit: str = "x",
        spread: str = "", short_rounds: int = 0) -> None:
    ok = "met" if ratio >= need else "NOT met"
    if ratio >= need and short_rounds:
        ok += f" by the median; {short_rounds} round{'s' * (short_rounds > 1)} short"
    print(f"{name:<62} {figure:>26}   {ratio:8.2f}{unit} (target {need:g}{unit}: {ok})"
          + (f"  {spread}" if spread else ""))


def median(xs: list[float]) -> float:
    xs = sorted(xs)
    n = len(xs)
    return xs[n // 2] if n % 2 else (xs[n // 2 - 1] + xs[n // 2]) / 2


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--full", action="store_true", help="also run the full reproduction")
    ap.add_argument("--agents", type=int, default=10000)
    ap.add_argument("--updates", type=int, default=10000,
                    help="updates per agent of the batched training run (target 1)")
    ap.add_argument("--short", type=int, default=300,
                    help="updates per agent of the short batched run printed beside it "
                         "(0: not run)")
    ap.add_argument("--rounds", "--repeat", dest="rounds", type=int, default=5,
                    help="rounds of the ratio targets (each: the plain learner, the ucc "
                         "runs, the plain learner again); the ratio is the median of the "
                         "rounds' ratios")
    args = ap.parse_args()
    rounds = max(1, args.rounds)
    if args.agents < 1 or args.updates < 1 or args.short < 0:
        ap.error("--agents and --updates must be at least 1, --short at least 0")

    net = str(ROOT / "programs" / "qlearn.yaml")
    print(f"machine: {os.cpu_count()} cores; load {os.getloadavg()[0]:.2f}")
    timed(UCC + ["run", net, "--updates", "10"])       # warm the caches: compiled engine,
    timed(UCC + ["run", net, "--updates", "1", "--agents", "16"])   # lanes engine
    # 1 and 2 are ratios to the plain learner.  The machine's speed drifts (a shared VM:
    # the learner alone has measured 25,000-64,000 updates/s on one day), so each round
    # measures the learner, the ucc runs back to back and the learner again, and each
    # target's ratio is the median of its per-round ratios: a slow or fast spell moves
    # both sides.
    base, r1, r1s, r2, samples = [], [], [], [], []

    def batched(updates):
        dt = timed(UCC + ["run", net, "--agents", str(args.agents), "--updates",
                          str(updates)])[0]
        return args.agents * updates / dt

    for _ in range(rounds):
        b0 = plain_learner()
        r1.append(batched(args.updates))
        if args.short:
            r1s.append(batched(args.short))
        r2.append(20000 / timed(UCC + ["run", net, "--updates", "20000"])[0])
        b1 = plain_learner()
        samples += [b0, b1]
        base.append((b0 + b1) / 2)    # >= their combined rate (the harmonic mean): it
        #                               can only make ucc's ratios smaller
    b = median(base)
    print(f"plain Python + gymnasium Q-learner: {b:,.0f} updates/s ({1e6 / b:.1f} us per "
          f"update; median of {rounds} rounds, samples {min(samples):,.0f}-"
          f"{max(samples):,.0f})\n")

    def spread(q):
        return f"(rounds: {min(q):.1f}-{max(q):.1f}x)" if rounds > 1 else ""

    def ratio_row(name, rates, unit, need):
        q = [r / bb for r, bb in zip(rates, base)]
        row(name, f"{median(rates):,.0f} {unit}", median(q), need, spread=spread(q),
            short_rounds=sum(x < need for x in q))

    ratio_row(f"1. {args.agents:,} agents x {args.updates:,} updates (training), whole "
              "`ucc run`", r1, "agent-upd/s", 100)
    if args.short:
        q = [r / bb for r, bb in zip(r1s, base)]
        print(f"{f'   (short run: {args.agents:,} agents x {args.short:,} updates)':<62} "
              f"{f'{median(r1s):,.0f} agent-upd/s':>26}   {median(q):8.2f}x (start-up weighs in; "
              f"not the target)  {spread(q)}")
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
    ratio_row("2. one agent, 20,000 updates, whole `ucc run`", r2, "upd/s", 1)
    # 4. compiling programs/ (an absolute target: the best of three)
    code = ("import glob,time;t=time.perf_counter();from ucc.frontend import compile_file;"
            "from ucc.profile import load_profile;p=load_profile();"
            "[compile_file(f,p) for f in glob.glob('programs/**/*.uc',recursive=True) "
            "if '/lib/' not in f];print(time.perf_counter()-t)")
    sec = min(float(subprocess.run([sys.executable, "-c", code], cwd=ROOT,
                                   capture_output=True, text=True,
                                   check=True).stdout.strip()) for _ in range(3))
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
