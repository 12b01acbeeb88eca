"""Load time and peak memory against the synapse count, for every engine.

    python -m benchmarks.scaling [--sizes 32 100 316 1000 2048 4096] [--steps 100]
                                 [--kinds dense explicit]

Each row is one whole `ucc run` of a network of two relay populations of n neurons
joined by one static connection of n^2 synapses (1k ... 16.7M): ``dense``, or
``explicit`` with its pre and post index lists in .npy files beside the network (every
pair, in a shuffled order, and a weight per pair), 100 steps, in a
fresh process with an empty cache (so a C engine's build is included), timed from
outside; memory is the process's peak resident set (getrusage of the child).  The
lanes engine runs 2 agents (it is the default from 2), the others 1.  A run longer than
--timeout seconds is reported as such.  Printed as a Markdown table; the growth per
tenfold in synapses is the ratio between rows.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ENGINES = (("reference", 1), ("batched", 1), ("compiled", 1), ("lanes", 2))


def network(folder: Path, n: int, kind: str = "dense") -> Path:
    relay = ROOT / "programs" / "relay.uc"
    net = folder / f"{kind}-{n}.yaml"
    if kind == "dense":
        conn = "{from: A.held_out, to: B.value, type: dense, weight: 1}"
    else:
        import numpy as np
        order = np.random.default_rng(n).permutation(n * n).astype(np.int32)
        np.save(folder / f"pre-{n}.npy", order % n)
        np.save(folder / f"post-{n}.npy", order // n)
        np.save(folder / f"w-{n}.npy", (order % 7 - 3).astype(np.int8))
        conn = (f"{{from: A.held_out, to: B.value, type: explicit, pre: pre-{n}.npy, "
                f"post: post-{n}.npy, weight: w-{n}.npy}}")
    net.write_text(f"populations:\n  A: {{program: {relay}, size: {n}}}\n"
                   f"  B: {{program: {relay}, size: {n}}}\n"
                   f"connections:\n  - {conn}\n")
    return net


def one(net: Path, engine: str, agents: int, steps: int, timeout: float, cache: Path):
    """(seconds, peak MiB) of one run, or None when it timed out or failed."""
    script = ("import resource, subprocess, sys, time; t = time.monotonic(); "
              "r = subprocess.run(sys.argv[1:], capture_output=True); "
              "dt = time.monotonic() - t; "
              "m = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss; "
              "print(r.returncode, dt, m)")
    cmd = [sys.executable, "-c", script, sys.executable, "-m", "ucc", "run", str(net),
           "--steps", str(steps), "--engine", engine, "--agents", str(agents)]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                             env={**os.environ, "UCC_CACHE": str(cache)}).stdout.split()
    except subprocess.TimeoutExpired:
        return None
    rc, dt, kb = int(out[0]), float(out[1]), int(out[2])
    return (dt, kb / 1024) if rc == 0 else None


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.scaling")
    ap.add_argument("--sizes", type=int, nargs="+", default=[32, 100, 316, 1000, 2048, 4096])
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--engines", nargs="+", default=[e for e, _ in ENGINES])
    ap.add_argument("--kinds", nargs="+", default=["dense", "explicit"],
                    choices=["dense", "explicit"])
    args = ap.parse_args(argv)
    agents = dict(ENGINES)
    print("| connection | synapses | " + " | ".join(
        f"{e} ({agents[e]} agent{'s' * (agents[e] > 1)})" for e in args.engines) + " |")
    print("|---|---:|" + "---:|" * len(args.engines))
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for kind in args.kinds:
            for n in args.sizes:
                net = network(folder, n, kind)
                cells = []
                for e in args.engines:
                    cache = folder / f"cache-{e}-{kind}-{n}"
                    r = one(net, e, agents[e], args.steps, args.timeout, cache)
                    cells.append("over the timeout" if r is None
                                 else f"{r[0]:.2f} s, {r[1]:.0f} MiB")
                print(f"| {kind} | {n * n:,} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
