"""Agent-updates per second of the VM engines on the paper's training circuit.

    python benchmarks/engine_speed.py [--net programs/qlearn.yaml] [--budget 60]

An update is one turn of the gating ring (gating.period steps, 9 for qlearn.yaml).  For
each engine and agent count (1, 100, 10,000) the script first runs a short probe to
estimate the rate, skips combinations whose measured run would take longer than
--budget seconds, then times Simulation.run (no probes: the compiled engine stays in C)
after one warm-up update.
Compile time of the compiled and lanes engines is reported separately (cold: an empty
cache).  ``lanes64`` is the lanes engine on int64 lanes (8 agents per vector, as with
``UCC_LANES=64``); ``lanes`` uses int32 lanes (16) where the profile allows.  Ratios are
against the batched (numpy) engine, for lanes against compiled, and lanes/lanes64.
Not a test; numbers depend on the machine and its load.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vm import Simulation, load_network  # noqa: E402


def _sim(net, engine, agents, seed):
    """A Simulation; engine 'lanes64' is the lanes engine with UCC_LANES=64."""
    if engine != "lanes64":
        return Simulation(net, agents=agents, seed=seed, engine=engine)
    old = os.environ.get("UCC_LANES")
    os.environ["UCC_LANES"] = "64"
    try:
        return Simulation(net, agents=agents, seed=seed, engine="lanes")
    finally:
        if old is None:
            del os.environ["UCC_LANES"]
        else:
            os.environ["UCC_LANES"] = old


def rate(net, engine, agents, updates, seed=1):
    """Agent-updates per second of ``updates`` updates, after one warm-up update (the
    first call of a C engine takes the State's page faults: whole runs, start-up
    included, are benchmarks/speed.py's)."""
    sim = _sim(net, engine, agents, seed)
    period = net.gating.period if net.gating else 1
    if engine != "reference":
        sim.run(period)
    t0 = time.perf_counter()
    sim.run(updates * period)
    dt = time.perf_counter() - t0
    return agents * updates / dt, dt


def cold_build(net, engine: str) -> None:
    """Code generation + compile time of a C engine with an empty cache, then warm the
    real cache."""
    import vm.engines.compiled as C
    from vm.sim import ENGINES
    from vm.state import State
    cls = ENGINES[engine]
    with tempfile.TemporaryDirectory() as d:
        old = os.environ.get("UCC_CACHE")
        os.environ["UCC_CACHE"] = d
        C._LIBS.clear()
        t0 = time.perf_counter()
        eng = cls(State(net, 1, 0))
        total = time.perf_counter() - t0
        if old is None:
            del os.environ["UCC_CACHE"]
        else:
            os.environ["UCC_CACHE"] = old
        C._LIBS.clear()
    print(f"{engine} engine: code generation + compile {total:.2f} s "
          f"(cc {eng.compile_seconds:.2f} s, {eng.source.count(chr(10))} lines); "
          f"cached afterwards")
    cls(State(net, 1, 0))                       # warm the real cache


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--net", default=str(ROOT / "programs" / "qlearn.yaml"))
    ap.add_argument("--budget", type=float, default=60.0,
                    help="skip a combination expected to take longer (seconds)")
    ap.add_argument("--agents", default="1,100,10000")
    ap.add_argument("--max-updates", type=int, default=20_000,
                    help="cap per run (qlearn halts its ring at a score of 500, after which "
                         "updates are nearly free: keep runs shorter than that)")
    ap.add_argument("--engines", default="reference,batched,compiled,lanes64,lanes")
    args = ap.parse_args(argv)
    net = load_network(args.net)
    engines = args.engines.split(",")
    counts = [int(x) for x in args.agents.split(",")]

    for e in ("compiled", "lanes"):
        if e in engines:
            cold_build(net, e)

    results: dict[tuple[str, int], float | None] = {}
    last: dict[str, float] = {}
    for A in counts:
        for e in engines:
            if e in last and A / last[e] > args.budget / 2:
                results[(e, A)] = None         # one update would take too long
                continue
            # probe: a few updates, then size the timed run to ~budget/4
            probe_updates = 2 if e == "reference" else (5 if e == "batched" else 200)
            probe_updates = max(1, probe_updates // max(1, A // 100))
            r, dt = rate(net, e, A, probe_updates)
            want = int(r * args.budget / 4 / A)
            if A * 1 / r > args.budget:
                results[(e, A)] = None
                continue
            updates = max(probe_updates, min(want, args.max_updates))
            r, dt = rate(net, e, A, updates)
            results[(e, A)] = r
            last[e] = r
            print(f"  {e:<9} agents={A:<6} {updates:>7} updates in {dt:7.2f} s: "
                  f"{r:14,.0f} agent-updates/s", flush=True)

    print()
    pairs = [(a, b) for a, b in (("compiled", "batched"), ("lanes", "batched"),
                                 ("lanes", "compiled"), ("lanes", "lanes64"))
             if a in engines and b in engines]
    head = (f"{'agents':>7}" + "".join(f"{e:>16}" for e in engines)
            + "".join(f"{a + '/' + b:>20}" for a, b in pairs))
    print("agent-updates per second (" + Path(args.net).name + ")")
    print(head)
    for A in counts:
        row = f"{A:>7}"
        for e in engines:
            r = results.get((e, A))
            row += f"{'skipped' if r is None else f'{r:,.0f}':>16}"
        for a, b in pairs:
            x, y = results.get((a, A)), results.get((b, A))
            row += f"{'-' if not x or not y else f'{x / y:,.1f}x':>20}"
        print(row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
