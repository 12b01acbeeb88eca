"""Per-step cost of ``ucc/CartPole-v0`` against gymnasium's CartPole-v0 (docs/env.md).

    python -m ucc.envs.bench [--steps 5000]

Each line: microseconds per ``env.step`` (with gymnasium's wrappers from ``make``,
alternating actions, resets included when an episode ends), best of 3 runs, wall
clock and process CPU time (the latter is steadier on a shared machine); then the
vector environments (``gym.make_vec``) per sub-environment step.
"""
from __future__ import annotations

import argparse
import time
import warnings

import ucc  # noqa: F401  (registers the environments)


def per_step_us(env, steps: int) -> tuple[float, float]:
    """(wall, process CPU) microseconds per step, best of 3."""
    best, best_cpu = float("inf"), float("inf")
    for _ in range(3):
        env.reset(seed=0)
        t, c = time.perf_counter(), time.process_time()
        for i in range(steps):
            _, _, term, trunc, _ = env.step(i & 1)
            if term or trunc:
                env.reset()
        best = min(best, (time.perf_counter() - t) / steps * 1e6)
        best_cpu = min(best_cpu, (time.process_time() - c) / steps * 1e6)
    return best, best_cpu


def public_api_us(steps: int, engine: str) -> float:
    """The same VM step through Simulation.inject / Simulation.get (name lookups)."""
    from vm.sim import Simulation

    from .cartpole import OUT_PORTS, POP, network
    sim = Simulation(network(), agents=1, seed=0, engine=engine)
    sim.inject(POP, "gate", 1)
    sim.inject(POP, "restart", 1)
    sim.step()
    t = time.perf_counter()
    for i in range(steps):
        for port in ("gate", "hold"):
            sim.inject(POP, port, 1)
        sim.inject(POP, "action", 1 if i & 1 else -1)
        sim.step()
        [int(sim.get(POP, p)[0, 0]) for p in OUT_PORTS]
    return (time.perf_counter() - t) / steps * 1e6


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m ucc.envs.bench")
    ap.add_argument("--steps", type=int, default=5000)
    args = ap.parse_args(argv)
    import gymnasium as gym
    warnings.simplefilter("ignore")
    rows = [("gymnasium CartPole-v0", gym.make("CartPole-v0"))]
    for engine in ("reference", "batched"):
        rows.append((f"ucc/CartPole-v0, engine={engine}",
                     gym.make("ucc/CartPole-v0", engine=engine)))
    for name, env in rows:
        wall, cpu = per_step_us(env, args.steps)
        print(f"{name}: {wall:.1f} us/step ({cpu:.1f} us CPU)")
    for engine in ("reference", "batched"):
        print(f"VM step via Simulation.inject/get, engine={engine}: "
              f"{public_api_us(args.steps, engine):.1f} us/step")
    import numpy as np
    for env_id, mode in (("CartPole-v0", "vector_entry_point"), ("ucc/CartPole-v0", None)):
        for n in (16, 256, 1024):
            v = gym.make_vec(env_id, num_envs=n, vectorization_mode=mode)
            v.reset(seed=0)
            acts = [np.arange(n) % 2, 1 - np.arange(n) % 2]
            k = max(args.steps // 20, 20)
            t, c = time.perf_counter(), time.process_time()
            for i in range(k):
                v.step(acts[i & 1])
            wall = (time.perf_counter() - t) / k / n * 1e6
            cpu = (time.process_time() - c) / k / n * 1e6
            print(f"make_vec({env_id}, num_envs={n}): {wall:.2f} us per env-step "
                  f"({cpu:.2f} us CPU)")


if __name__ == "__main__":
    main()
