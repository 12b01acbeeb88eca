"""The paper's metrics from ``DIR/agents.csv`` alone (``ucc report DIR``, the command in
:mod:`ucc.cli.experiment`).

Per platform and budget (the random policy is the 0-update point of both platforms):

success rate   the fraction of agents whose mean over the trials is >= 195 (solved);
               95% Wilson interval
best agent     the highest mean score, and that agent's seed; no interval (see below)
top 50%        the mean score of the best half (n // 2, at least 1) of the agents;
               95% bootstrap interval
all agents     the mean score of all agents; 95% bootstrap interval

Bootstrap intervals are percentile intervals of 2000 resamples from a generator
seeded from (0, platform, budget), so the report is a pure function of agents.csv.  The paper's numbers are
those its text gives (section IV); the others are marked "—".

The best agent has no interval.  It is the sample maximum, an order statistic: a
bootstrap resample never holds a value above it, so a percentile interval of it always
ends at the observed best (and is [200, 200] once a few agents reach the ceiling of
200) -- it does not measure any uncertainty.  An interval that would mean something,
for that agent's own expected score, needs its per-trial scores (and would still be
biased upward by the selection of the best of n); agents.csv keeps only each agent's
mean, min and max.  ``metrics`` gives the best agent as (value, nan, nan); the table
shows its value and seed (the lowest seed among ties), the figure no band.
"""
from __future__ import annotations

import math
import zlib
from pathlib import Path

import numpy as np

from .runner import ExperimentError, read_rows

METRICS = ("success", "best", "top50", "all")
TITLES = {"success": "Success rate (%)", "best": "Best agent (no interval)",
          "top50": "Top 50% of agents", "all": "All agents"}
# how each metric's 95% interval is made; None: the metric is reported without one
INTERVALS = {"success": "Wilson", "best": None, "top50": "bootstrap", "all": "bootstrap"}
PLATFORM_NAMES = {"cpu": "CPU", "vm": "VM (Loihi 2 in the paper)"}
# the numbers the paper's text states (section IV-A); (platform, metric) -> {budget: text}
PAPER = {
    ("cpu", "success"): {90_000: 62.0, 100_000: 61.0},
    ("cpu", "best"): {10_000: 200.0},
    ("cpu", "top50"): {40_000: 197.74, 80_000: 200.0, 90_000: 200.0},
    ("cpu", "all"): {90_000: 182.94},
    ("vm", "success"): {50_000: 36.0, **{b: "≈30" for b in range(60_000, 100_001, 10_000)}},
    ("vm", "best"): {40_000: 200.0},
    ("vm", "top50"): {50_000: 193.01},
    ("vm", "all"): {50_000: 167.03},
}
SOLVED = 195.0
B = 2000


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (0.0 if k == 0 else max(0.0, c - h), 1.0 if k == n else min(1.0, c + h))


def _top50(x: np.ndarray, axis=-1) -> np.ndarray:
    n = x.shape[axis]
    k = max(1, n // 2)
    return np.sort(x, axis=axis)[..., n - k:].mean(axis=axis)


def metrics(scores: list[float], solved: list[bool], rng) -> dict:
    x = np.asarray(scores, dtype=float)
    n = len(x)
    k = int(np.sum(solved))
    idx = rng.integers(0, n, size=(B, n))
    boot = x[idx]
    out = {"n": n, "solved": k}
    lo, hi = wilson(k, n)
    out["success"] = (100.0 * k / n, 100.0 * lo, 100.0 * hi)
    out["best"] = (float(x.max()), math.nan, math.nan)      # no interval: see the docstring
    for name, f in (("top50", _top50), ("all", lambda a: a.mean(axis=-1))):
        v = float(f(x[None, :])[0])
        b = f(boot)
        out[name] = (v, float(np.percentile(b, 2.5)), float(np.percentile(b, 97.5)))
    return out


def summarise(rows: list[dict]) -> dict:
    """{(platform, budget): metrics}; the random policy under ("random", 0)."""
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["platform"], r["budget"]), []).append(r)
    out = {}
    for key in sorted(groups, key=lambda k: (k[0], k[1])):
        g = sorted(groups[key], key=lambda r: r["seed"])
        rng = np.random.default_rng([0, zlib.crc32(key[0].encode()), key[1]])
        m = metrics([r["mean_score"] for r in g], [r["solved"] for r in g], rng)
        m["early_stops"] = sum(r["early_stop"] for r in g)
        m["best_seed"] = max(g, key=lambda r: (r["mean_score"], -r["seed"]))["seed"]
        out[key] = m
    return out


def _paper(platform: str, metric: str, budget: int) -> str:
    v = PAPER.get((platform, metric), {}).get(budget)
    if v is None:
        return "—"
    return v if isinstance(v, str) else (f"{v:.0f}" if metric == "success" else f"{v:.2f}")


def _val(m, metric):
    v, lo, hi = m[metric]
    if INTERVALS[metric] is None:
        return (f"{v:.2f} (seed {m['best_seed']})" if "best_seed" in m else f"{v:.2f}")
    if metric == "success":
        return f"{v:.0f} [{lo:.0f}, {hi:.0f}]"
    return f"{v:.2f} [{lo:.1f}, {hi:.1f}]"


def markdown(summary: dict, source: str = "agents.csv",
             discretization: str | None = None) -> str:
    lines = [f"Metrics from `{source}`: ours with 95% intervals (success rate: Wilson; "
             f"top 50% and all agents: bootstrap), the paper's where its text gives them "
             f"(— where it does not).  Scores are means over each agent's greedy "
             f"CartPole-v0 trials; solved = mean >= {SOLVED:g}.  Best agent: the highest "
             f"agent mean and that agent's seed, with no interval — it is the sample "
             f"maximum (a bootstrap interval of it always ends at the observed best), and "
             f"`{source}` keeps no per-trial scores for an interval of that agent's own "
             f"mean.", ""]
    if discretization:
        lines += [f"Discretization: `{discretization}` ({_disc_summary(discretization)}).", ""]
    rnd = summary.get(("random", 0))
    platforms = [p for p in ("cpu", "vm") if any(k[0] == p for k in summary)]
    platforms += sorted({k[0] for k in summary} - set(platforms) - {"random"})
    for p in platforms:
        lines += [f"### {PLATFORM_NAMES.get(p, p)}", "",
                  "| updates | agents | success % | paper | best agent | paper | "
                  "top 50% | paper | all agents | paper | early stops |",
                  "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        keys = ([("random", 0)] if rnd else []) + sorted(k for k in summary if k[0] == p)
        for k in keys:
            m = summary[k]
            label = "0 (random)" if k[0] == "random" else f"{k[1]:,}"
            cells = [label, str(m["n"])]
            for metric in METRICS:
                cells += [_val(m, metric), _paper(p, metric, k[1]) if k[0] != "random"
                          else "—"]
            cells.append(str(m["early_stops"]))
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
        peak = max((k for k in summary if k[0] == p),
                   key=lambda k: (summary[k]["success"][0], -k[1]), default=None)
        if peak:
            m = summary[peak]
            lines += [f"Peak success rate {m['success'][0]:.0f}% at {peak[1]:,} updates; "
                      f"highest all-agent mean "
                      + "{:.2f} at {:,} updates.".format(
                          *max(((summary[k]["all"][0], k[1]) for k in summary
                                if k[0] == p), key=lambda t: (t[0], -t[1]))), ""]
    return "\n".join(lines)


def _disc_summary(name: str) -> str:
    from ucc.discretization import DISCRETIZATIONS
    d = DISCRETIZATIONS.get(name)
    return d.summary if d else "not a known discretization"


def experiment_discretization(folder: Path) -> str | None:
    """The discretization experiment.json names; ``tuned`` for one written before
    discretizations were named; None without an experiment.json."""
    import json
    p = folder / "experiment.json"
    try:
        return str(json.loads(p.read_text(encoding="utf-8")).get("discretization", "tuned"))
    except (OSError, ValueError, AttributeError):
        return None


def figure(summary: dict, path: Path, dpi: int = 100,
           discretization: str | None = None) -> None:
    """Fig. 5: rows success rate / best agent / top 50% / all agents; columns CPU, VM."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cols = [p for p in ("cpu", "vm")]
    fig, axes = plt.subplots(len(METRICS), 2, figsize=(9, 12), dpi=dpi, sharex=True,
                             squeeze=False)
    rnd = summary.get(("random", 0))
    for j, p in enumerate(cols):
        keys = sorted(k for k in summary if k[0] == p)
        if rnd:
            keys = [("random", 0)] + keys
        xs = np.array([k[1] for k in keys], dtype=float) / 1000.0
        for i, metric in enumerate(METRICS):
            ax = axes[i][j]
            if keys:
                v = np.array([summary[k][metric][0] for k in keys])
                if INTERVALS[metric] is not None:
                    lo = np.array([summary[k][metric][1] for k in keys])
                    hi = np.array([summary[k][metric][2] for k in keys])
                    ax.fill_between(xs, lo, hi, color="C0", alpha=0.25, linewidth=0,
                                    label="95% interval")
                ax.plot(xs, v, "o-", color="C0", ms=4, label="ours")
            pap = PAPER.get((p, metric), {})
            px = [b / 1000.0 for b, val in pap.items() if not isinstance(val, str)]
            py = [val for val in pap.values() if not isinstance(val, str)]
            approx = sorted(b / 1000.0 for b, val in pap.items() if isinstance(val, str))
            if approx:                                  # "near 30% from 60,000 onward"
                ax.plot(approx, [float(pap[int(b * 1000)].lstrip("≈")) for b in approx],
                        "--", color="C3", lw=1.2, label="paper: ≈")
            if px:
                ax.plot(px, py, "s", color="C3", ms=6, mfc="none", mew=1.5,
                        label="paper (text)")
            if metric == "success":
                ax.set_ylim(-2, 102)
            else:
                ax.axhline(SOLVED, color="0.5", ls=":", lw=1)
                ax.set_ylim(0, 210)
            ax.grid(alpha=0.3)
            ax.set_title(f"{PLATFORM_NAMES.get(p, p)}: {TITLES[metric]}", fontsize=10)
            if i == len(METRICS) - 1:
                ax.set_xlabel("weight updates (thousands); 0 = random policy")
            if j == 0:
                ax.set_ylabel("% solved" if metric == "success" else "mean score")
            if i == 0 and j == 0:
                ax.legend(fontsize=8, loc="upper left")
    fig.suptitle("Agent performance on CartPole-v0 (cf. the paper's Fig. 5)"
                 + (f"; discretization {discretization}" if discretization else ""),
                 fontsize=12)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(".tmp-" + path.name)
    fig.savefig(tmp, format="png")
    plt.close(fig)
    tmp.replace(path)


def report(folder: Path, md_path: Path | None = None, fig_path: Path | None = None,
           figures: bool = True) -> str:
    csv_path = folder / "agents.csv"
    if not csv_path.exists():
        raise ExperimentError(f"{folder}: no agents.csv (run `ucc experiment --out "
                              f"{folder}` first)")
    rows = read_rows(csv_path)
    if not rows:
        raise ExperimentError(f"{csv_path}: no finished agents yet")
    summary = summarise(rows)
    disc = experiment_discretization(folder)
    text = markdown(summary, discretization=disc)
    (md_path or folder / "report.md").write_text(text + "\n", encoding="utf-8")
    if figures:
        figure(summary, fig_path or folder / "figures" / "fig5.png", discretization=disc)
    return text
