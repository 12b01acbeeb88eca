"""The measured causes of docs/reproduction.md: the paper grid with one switch changed.

    python -m benchmarks.causes run [--only NAME ...] [--workers 2]   # the grids, resumable
    python -m benchmarks.causes table                                # the document's table

Each cause is the committed paper grid (``docs/figures/paper``: 100 agents x 10 budgets,
the ``paper`` discretization, paired seeds, ties at random) trained again with one thing
switched, on the platform where it applies; its record goes to
``docs/figures/causes/NAME`` (experiment.json and agents.csv; the policies are left in
``runs/``).  ``table`` compares every record with the paper grid at the budgets where
the paper states its numbers (the VM at 50,000 and 60,000-100,000, the CPU at 90,000 and
100,000): the success rate with the difference and Fisher's exact p, the all-agent mean
with the difference's bootstrap interval (``ucc report --against``).
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASE = ROOT / "docs" / "figures" / "paper"
RECORDS = ROOT / "docs" / "figures" / "causes"


@dataclass(frozen=True)
class Cause:
    name: str
    platform: str
    args: tuple[str, ...]
    what: str


# what a switch that both platforms have changes, in the table's words
TIES_LEFT = "greedy evaluation breaks ties to the left (numpy.argmax)"
EPS_LAST = "epsilon = alpha from the last episode's score"
INDEPENDENT = "independent seeds per budget"
NO_STOP = "no early stop at 500"

CAUSES = [
    Cause("vm-exact", "vm", ("--network", "programs/qlearn-exact.yaml"),
          "the stale read repaired: the exact Q write"),
    Cause("vm-fresh", "vm", ("--network", "programs/qlearn-fresh.yaml"),
          "the stale read repaired: Q(s_t, .) read afresh"),
    Cause("vm-ties-left", "vm", ("--ties", "left"), TIES_LEFT),
    Cause("vm-eps-last", "vm", ("--network", "programs/qlearn-eps-last.yaml"), EPS_LAST),
    Cause("vm-independent", "vm", ("--seeding", "independent"), INDEPENDENT),
    Cause("vm-no-stop", "vm", ("--network", "programs/qlearn-no-stop.yaml"), NO_STOP),
    Cause("vm-xorshift", "vm", ("--network", "programs/qlearn-xorshift.yaml"),
          "exploration and ties on xorshift instead of the LCG"),
    Cause("cpu-ties-left", "cpu", ("--ties", "left"), TIES_LEFT),
    Cause("cpu-eps-last", "cpu", ("--cpu", "epsilon_score=last"), EPS_LAST),
    Cause("cpu-independent", "cpu", ("--seeding", "independent"), INDEPENDENT),
    Cause("cpu-no-stop", "cpu", ("--cpu", "early_stop=off"), NO_STOP),
    Cause("cpu-resets-chip", "cpu", ("--cpu", "resets=chip"),
          "resets: the chip's Q12 LCG draws on +-0.0498"),
    Cause("cpu-lcg", "cpu", ("--cpu", "lcg=on"),
          "the LCG for exploration, ties and resets"),
    Cause("cpu-chip", "cpu", ("--cpu", "clamp=on", "--cpu", "int_round=nearest",
                              "--cpu", "fixed_cartpole=on", "--cpu", "lcg=on"),
          "all the chip's constraints (8-bit clamp, integer Q, fixed-point CartPole, LCG)"),
]
# the budgets where the paper states a number, per platform
KEY_BUDGETS = {"vm": (50_000, 60_000, 70_000, 80_000, 90_000, 100_000),
               "cpu": (90_000, 100_000)}


def run(names, workers: int, runs: Path) -> None:
    for c in CAUSES:
        if names and c.name not in names:
            continue
        out = runs / c.name
        cmd = [sys.executable, "-m", "ucc", "experiment", "--platform", c.platform,
               "--out", str(out), "--workers", str(workers), "--no-progress", *c.args]
        print("$", " ".join(cmd[2:]), flush=True)
        subprocess.run(cmd, check=True, cwd=ROOT)
        dest = RECORDS / c.name
        dest.mkdir(parents=True, exist_ok=True)
        for f in ("experiment.json", "agents.csv"):
            shutil.copyfile(out / f, dest / f)


def table() -> str:
    """The Markdown table of every committed cause record against the paper grid."""
    from ucc.experiment.report import compare, summarise
    from ucc.experiment.runner import read_rows
    base = summarise(read_rows(BASE / "agents.csv"))
    lines = ["| cause | platform | switched | updates | success % (Δ, Fisher p) | "
             "all agents (Δ [95%]) |", "|---|---|---|---:|---:|---:|"]
    for c in CAUSES:
        path = RECORDS / c.name / "agents.csv"
        if not path.exists():
            lines.append(f"| `{c.name}` | {c.platform.upper()} | {c.what} | — | not run | |")
            continue
        rows = {r["budget"]: r for r in compare(base, summarise(read_rows(path)))
                if r["platform"] == c.platform}
        for i, b in enumerate(KEY_BUDGETS[c.platform]):
            r = rows[b]
            p = f"{r['p']:.3f}" if r["p"] >= 0.001 else "<0.001"
            head = (f"| `{c.name}` | {c.platform.upper()} | {c.what}" if i == 0 else "| | |")
            lines.append(f"{head} | {b:,} | {r['base_success']:.0f} → {r['success']:.0f} "
                         f"({r['d_success']:+.0f}, p {p}) | {r['base_all']:.1f} → "
                         f"{r['all']:.1f} ({r['d_all']:+.1f} [{r['d_all_lo']:+.1f}, "
                         f"{r['d_all_hi']:+.1f}]) |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.causes")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="train and judge the cause grids (resumable)")
    r.add_argument("--only", nargs="*", default=[], choices=[c.name for c in CAUSES])
    r.add_argument("--workers", type=int, default=2)
    r.add_argument("--runs", default=str(ROOT / "runs" / "causes"),
                   help="the experiment folders (policies included)")
    sub.add_parser("table", help="print the Markdown table of the committed records")
    args = ap.parse_args(argv)
    if args.cmd == "run":
        run(set(args.only), args.workers, Path(args.runs))
    else:
        print(table(), end="")


if __name__ == "__main__":
    main()
