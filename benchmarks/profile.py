"""Where a step's time goes: a sampling profile of a whole ``ucc run``, by part.

    python -m benchmarks.profile                       # qlearn.yaml at 1 and 10,000 agents
    python -m benchmarks.profile --agents 1 --updates 200000 --network programs/qlearn.yaml

Each case is one ``ucc run NET --agents A --updates U`` (the engine ``ucc run`` picks:
lanes for this network), recorded by ``perf record -e cpu-clock`` (a software clock: it
needs no hardware counters, which this kind of machine does not expose), with
``UCC_PROFILE_STAGES=1`` so that the generated C++ inlines no stage and every stage is a
function perf can name.  The build is cached first, so no compile is in the profile.
The samples are then summed by part:

* **population programs**: ``run{k}``/``pop{k}`` (its program over its neurons) and
  ``bound{k}`` (bounding its accumulators), named by the population;
* **delivery**: ``deliver{c}``, named by the connection; **learning**: ``learn{c}``;
* **per-step bookkeeping**: ``block`` (the step loop itself), ``begin{k}`` (clearing a
  population's spike buffers), ``injections``, ``ranges_*`` (the checks that choose
  int32 lanes), libc's memset and memcpy;
* **transfers**: ``transfer`` (gathering agents into SIMD blocks and back);
* **Python and set-up**: the interpreter, numpy, ctypes, the dynamic loader, start-up;
* **kernel**: page faults (the first touch of the State) and the rest of the kernel.

The profile costs the run a few percent (no inlined stages); its shares, not its
seconds, are the result.  Needs ``perf`` (Debian's linux-perf).
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
UCC = [sys.executable, "-m", "ucc.cli"]
STAGE = re.compile(r"^(run|pop|bound|begin|deliver|learn)(\d+)$")


def classify(symbol: str, dso: str, pops: list[str], conns: list[str]) -> tuple[str, str]:
    """(part, item) of one sample's symbol and shared object."""
    m = STAGE.match(symbol)
    if m and dso.startswith("ucc-"):
        kind, i = m.group(1), int(m.group(2))
        if kind in ("run", "pop", "bound"):
            name = pops[i] if i < len(pops) else f"population {i}"
            return "population programs", name + (" (bound)" if kind == "bound" else "")
        if kind == "begin":
            return "per-step bookkeeping", "begin (clear spike buffers)"
        name = conns[i] if i < len(conns) else f"connection {i}"
        return ("delivery" if kind == "deliver" else "learning"), name
    if dso.startswith("ucc-"):
        if symbol == "transfer":
            return "transfers", "transfer"
        return "per-step bookkeeping", symbol
    if dso.startswith("libc"):
        for name in ("memset", "memcpy", "memmove"):
            if name in symbol:
                return "per-step bookkeeping", "libc " + name
    if dso.startswith("[kernel") or dso == "[unknown]" and symbol.startswith("0xffff"):
        return "kernel", "page faults" if "fault" in symbol or "clear_page" in symbol \
            else "other"
    return "Python and set-up", dso


def record(net: str, agents: int, updates: int, out: Path) -> list[tuple[float, str, str]]:
    """(percent, shared object, symbol) of every symbol perf sampled in one run."""
    env = {**os.environ, "UCC_PROFILE_STAGES": "1"}
    args = ["run", net, "--agents", str(agents), "--updates", str(updates)]
    subprocess.run(UCC + args[:2] + ["--agents", str(agents), "--updates", "1"], env=env,
                   cwd=ROOT, capture_output=True, check=True)               # build, cached
    data = out / f"perf-{agents}.data"
    r = subprocess.run(["perf", "record", "-e", "cpu-clock", "-F", "2999", "-o", str(data),
                        "--", *UCC, *args], env=env, cwd=ROOT, capture_output=True,
                       text=True)
    if r.returncode != 0:
        sys.exit(f"perf record failed: {r.stderr[-500:]}")
    rep = subprocess.run(["perf", "report", "-i", str(data), "--stdio", "--sort",
                          "dso,symbol", "--percent-limit", "0"], capture_output=True,
                         text=True, check=True).stdout
    rows = []
    for line in rep.splitlines():
        m = re.match(r"\s*([\d.]+)%\s+(\S+)\s+\[[.k]\]\s+(\S+)", line)
        if m:
            rows.append((float(m.group(1)), m.group(2), m.group(3)))
    return rows


def summary(rows, pops, conns) -> tuple[dict, dict]:
    parts: dict[str, float] = defaultdict(float)
    items: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
    for pct, dso, sym in rows:
        part, item = classify(sym, dso, pops, conns)
        parts[part] += pct
        items[part][item] += pct
    return parts, items


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.profile")
    ap.add_argument("--network", default="programs/qlearn.yaml")
    ap.add_argument("--agents", type=int, nargs="+", default=[1, 10000])
    ap.add_argument("--updates", type=int, nargs="+", default=None,
                    help="updates per case (default: 200,000 at one agent, 2,000 at more)")
    args = ap.parse_args(argv)
    if shutil.which("perf") is None:
        sys.exit("benchmarks.profile needs perf (Debian: apt install linux-perf)")
    sys.path.insert(0, str(ROOT))
    from vm.loader import load_network
    net = load_network(ROOT / args.network)
    pops = list(net.populations)
    conns = [c.name for c in net.connections]
    updates = args.updates or [200000 if a == 1 else 2000 for a in args.agents]
    with tempfile.TemporaryDirectory() as tmp:
        for agents, n in zip(args.agents, updates):
            rows = record(args.network, agents, n, Path(tmp))
            parts, items = summary(rows, pops, conns)
            print(f"\n{args.network}, {agents:,} agent(s) x {n:,} updates "
                  f"(`ucc run`, perf cpu-clock samples):\n")
            print("| part | share | largest items |")
            print("| --- | ---: | --- |")
            for part, pct in sorted(parts.items(), key=lambda x: -x[1]):
                top = sorted(items[part].items(), key=lambda x: -x[1])[:4]
                print(f"| {part} | {pct:.1f}% | "
                      + ", ".join(f"{name} {p:.1f}%" for name, p in top) + " |")


if __name__ == "__main__":
    main()
