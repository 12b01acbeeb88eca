"""VM speed: neuron-updates per second of both engines at 1, 100 and 10,000 agents.

    python benchmarks/vm_speed.py [--net programs/qloop_demo.yaml] [--agents 1,100,10000]

A neuron-update is one neuron running its program for one time step (plus its share of
spike delivery and learning).  The reference interpreter is timed on fewer steps at
large agent counts (its rate does not depend on the step count).  Not a test.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vm import Simulation, load_network  # noqa: E402


def rate(net, engine: str, agents: int, budget_updates: int, min_steps: int = 2) -> float:
    n = net.neurons()
    steps = max(min_steps, budget_updates // (agents * n))
    sim = Simulation(net, agents=agents, seed=1, engine=engine, probes=[])
    sim.probes = []
    sim.run(1)                                   # warm-up (allocations, first divergence)
    t0 = time.perf_counter()
    sim.run(steps)
    dt = time.perf_counter() - t0
    return steps * agents * n / dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--net", default=str(ROOT / "programs" / "qloop_demo.yaml"))
    ap.add_argument("--agents", default="1,100,10000")
    ap.add_argument("--ref-updates", type=int, default=300_000,
                    help="neuron-updates to time on the reference engine per row")
    ap.add_argument("--bat-updates", type=int, default=20_000_000,
                    help="neuron-updates to time on the batched engine per row")
    args = ap.parse_args()
    net = load_network(args.net)
    print(f"network {args.net}: {net.neurons()} neurons, "
          f"{len(net.connections)} connections")
    print(f"{'agents':>8} {'reference':>16} {'batched':>16} {'batched/ref':>12}")
    for a in (int(x) for x in args.agents.split(",")):
        r = rate(net, "reference", a, args.ref_updates, min_steps=1)
        b = rate(net, "batched", a, args.bat_updates, min_steps=9)
        print(f"{a:>8} {r:>16,.0f} {b:>16,.0f} {b / r:>11.1f}x", flush=True)
    print("(neuron-updates per second)")


if __name__ == "__main__":
    main()
