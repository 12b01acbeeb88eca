"""The measurements of docs/beyond.md: qlearn-plus.yaml's ablation on the VM, the same
changes in the float64 baseline and its chip emulation, and CartPole-v1.

    python -m benchmarks.beyond ablation      # VM, 100 agents x 50k per row (~3 min)
    python -m benchmarks.beyond cpu           # CPU baseline, 100 agents x 50k per row (~1 min)
    python -m benchmarks.beyond v1 DIR        # DIR's 100k VM policies judged in CartPole-v1

Every row uses the measurement seeds 0..99 (evaluation seeds 1,000,000 + k); the design
was chosen on seeds 10000.. (docs/beyond.md).  Rows print as Markdown.
"""
from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAPER_LEVERS = {"reward": 8, "q_init": -127, "stochastic": False, "discretization": "tuned"}
# a lever's value in qlearn-plus.yaml; "exact" is the exact write (no value)
LEVERS = {"exact": None, "stochastic": True, "reward": 4, "q_init": 0,
          "discretization": "narrow"}
NAMES = {"exact": "exact write", "stochastic": "stochastic rounding of U",
         "reward": "reward ±4 (relay weight 4, not 8)", "q_init": "Q from 0 (not −127)",
         "discretization": "θ̇ edges over ±0.35 (not ±0.5)"}


def _generator():
    spec = importlib.util.spec_from_file_location("make_qlearn", ROOT / "programs" /
                                                  "make_qlearn.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _vm_row(label: str, exact: bool, levers: dict, work: Path, workers: int) -> str:
    from ucc.experiment.report import summarise
    from ucc.experiment.runner import read_rows
    name = f"{len(list(work.iterdir()))}"
    net = ROOT / "programs" / f".beyond-{name}.yaml"      # beside the programs it names
    levers = dict(levers)
    disc = levers.pop("discretization")
    _generator().main(net, exact=exact, discretization=disc, plus=levers)
    out = work / name
    try:
        cost = _map(net)
        subprocess.run([sys.executable, "-m", "ucc", "experiment", "--platform", "vm",
                        "--budgets", "50000", "--discretization", disc, "--network",
                        str(net), "--out", str(out), "--workers", str(workers),
                        "--no-progress"], check=True, capture_output=True, cwd=ROOT)
    finally:
        net.unlink()
    m = summarise(read_rows(out / "agents.csv"))[("vm", 50_000)]
    v, lo, hi = m["success"]
    return (f"| {label} | {v:.0f} [{lo:.0f}, {hi:.0f}] | {m['all'][0]:.2f} | "
            f"{cost} |")


def _map(net: Path) -> str:
    """`ucc map NET --turns 20`'s neurocores, words and instructions per update."""
    import re
    text = subprocess.run([sys.executable, "-m", "ucc", "map", str(net), "--turns", "20"],
                          check=True, capture_output=True, text=True, cwd=ROOT).stdout
    words = re.search(r"distinct programs: \d+, ([\d,]+) words", text).group(1)
    cores = re.search(r"neurocores: (\d+)", text).group(1)
    instr = re.search(r"per turn of the ring \(mean of \d+\): ([\d,]+)", text).group(1)
    return f"{cores} | {words} | {instr}"


def ablation(workers: int) -> None:
    print("| VM circuit (tuned θ edges), 50k | success % [95%] | all agents | neurocores | "
          "words | instructions / update |")
    print("|---|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        print(_vm_row("the paper's circuit (`qlearn-tuned.yaml`)", False, dict(PAPER_LEVERS),
                      work, workers), flush=True)
        for lever, value in LEVERS.items():
            levers = dict(PAPER_LEVERS)
            if lever != "exact":
                levers[lever] = value
            print(_vm_row(f"+ {NAMES[lever]} alone", lever == "exact", levers, work,
                          workers), flush=True)
        for lever in LEVERS:
            levers = dict(PAPER_LEVERS) | {k: v for k, v in LEVERS.items() if k != "exact"}
            if lever != "exact":
                levers[lever] = PAPER_LEVERS[lever]
            print(_vm_row(f"all but {NAMES[lever]}", lever != "exact", levers, work,
                          workers), flush=True)


def _cpu_configs() -> dict:
    plus = dict(discretization=LEVERS["discretization"], reward=LEVERS["reward"],
                q_init=LEVERS["q_init"])
    chip = dict(clamp=True, int_round="nearest", fixed_cartpole=True, lcg=True)
    return {"float64 baseline (tuned edges)": {},
            "float64 + plus's reward, Q start, θ̇ edges": plus,
            "chip emulation (tuned edges)": chip,
            "chip emulation + plus's changes (stochastic U)": chip | plus |
            {"int_round": "stochastic"}}


def _cpu_agent(args) -> float:
    from ucc.baseline.evaluate import evaluate
    from ucc.baseline.qlearn import Config, train
    name, seed = args
    cfg = {"discretization": "tuned"} | _cpu_configs()[name]
    r = train(Config(updates=50_000, **cfg), seed)
    return evaluate(r.policy(), 100, seed=1_000_000 + seed).mean


def cpu(workers: int) -> None:
    from multiprocessing import Pool

    import numpy as np

    from ucc.experiment.report import wilson
    print("| CPU (`ucc.baseline`), 50k | success % [95%] | all agents |")
    print("|---|---:|---:|")
    with Pool(workers) as pool:
        for name in _cpu_configs():
            m = np.array(pool.map(_cpu_agent, [(name, k) for k in range(100)]))
            k = int((m >= 195).sum())
            lo, hi = wilson(k, 100)
            print(f"| {name} | {k} [{100 * lo:.0f}, {100 * hi:.0f}] | {m.mean():.2f} |",
                  flush=True)


def v1(folder: Path, budget: int = 100_000) -> None:
    import numpy as np

    from ucc.baseline.evaluate import evaluate
    from ucc.experiment.report import wilson
    from ucc.policyfile import read
    files = sorted((folder / "policies" / "vm" / str(budget)).glob("seed-*.json"),
                   key=lambda p: int(p.stem.split("-")[1]))
    means = np.array([evaluate(read(p), trials=100, env_id="CartPole-v1",
                               seed=1_000_000 + int(p.stem.split("-")[1])).mean
                      for p in files])
    k = int((means >= 475).sum())
    lo, hi = wilson(k, len(means))
    print(f"CartPole-v1, {budget:,} updates: {k} of {len(means)} solved (mean >= 475) "
          f"[{100 * lo:.0f}, {100 * hi:.0f}], all-agent mean {means.mean():.2f}")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.beyond")
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name in ("ablation", "cpu"):
        sub.add_parser(name).add_argument("--workers", type=int, default=2)
    sub.add_parser("v1").add_argument("folder")
    args = ap.parse_args(argv)
    if args.cmd == "ablation":
        ablation(args.workers)
    elif args.cmd == "cpu":
        cpu(args.workers)
    else:
        v1(Path(args.folder))


if __name__ == "__main__":
    main()
